//! Folder names made from user text (scenario names, criterion names, sweep labels): one
//! safe path component each, so that default output paths stay under the output folder.

/// Longest component written \[characters\]; longer text keeps its first 40 characters and
/// gets a 16-digit hash of the whole (file systems allow 255 bytes).
pub const MAX_COMPONENT: usize = 64;

/// `text` as one path component: ASCII letters, digits and `.-+=_` kept, anything else
/// (`/`, `\`, spaces, `:`) replaced by `_`, leading dots replaced (never `.` or `..`),
/// empty text `unnamed`, long text shortened with a hash so that distinct texts stay
/// distinct.
pub fn component(text: &str) -> String {
    let mut s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '=' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let dots = s.len() - s.trim_start_matches('.').len();
    s.replace_range(..dots, &"_".repeat(dots));
    if s.is_empty() {
        s = "unnamed".into();
    }
    if s.len() > MAX_COMPONENT {
        s = format!("{}~{:016x}", &s[..40], fnv1a(text.as_bytes()));
    }
    s
}

/// The 64-bit FNV-1a hash (stable across runs and platforms).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::component;

    #[test]
    fn components_stay_inside() {
        for name in [
            "..",
            ".",
            "/tmp/absname",
            "../../x",
            "a/../b",
            "",
            "...",
            "C:\\x",
        ] {
            let c = component(name);
            assert!(
                !c.contains(['/', '\\']) && !c.starts_with('.') && !c.is_empty(),
                "{c}"
            );
            let p = std::path::Path::new("out").join(&c);
            assert_eq!(p.components().count(), 2, "{name} -> {c}");
        }
        let long = "0.3333333333333333*min_effort+".repeat(10);
        let other = format!("{long}x");
        assert!(component(&long).len() <= super::MAX_COMPONENT);
        assert_ne!(component(&long), component(&other));
        assert_eq!(component("index_finger"), "index_finger");
    }
}
