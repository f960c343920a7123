//! Reading input files with bounds: only regular files (a FIFO would block, `/dev/zero`
//! never ends), at most a documented size, UTF-8, a leading byte-order mark dropped.
use std::io::Read as _;
use std::path::Path;

/// Largest scenario file read \[bytes\] (4 MiB; a scenario of 2,000 bodies is about 0.5 MiB).
pub const SCENARIO_LIMIT: u64 = 4 << 20;
/// Largest solution or torque file read \[bytes\] (1 GiB).
pub const DATA_LIMIT: u64 = 1 << 30;

/// The text of the regular file `path`, of at most `limit` bytes, without a leading
/// UTF-8 byte-order mark. The error says what is wrong and what to give instead.
pub fn read_text(path: &Path, limit: u64) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a directory"
        } else {
            "not a regular file (a device, FIFO or socket)"
        };
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("{what} (fix: give the path of a regular file)"),
        ));
    }
    let too_large = || {
        Error::new(
            ErrorKind::InvalidInput,
            format!(
                "larger than the limit of {} (fix: give a smaller file)",
                size_text(limit)
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    let mut text = String::from_utf8(bytes).map_err(|e| {
        Error::new(
            ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {}) (fix: save the file as UTF-8)",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// `4 MiB`, `1 GiB`.
fn size_text(bytes: u64) -> String {
    if bytes >= 1 << 30 && bytes.is_multiple_of(1 << 30) {
        format!("{} GiB", bytes >> 30)
    } else {
        format!("{} MiB", bytes >> 20)
    }
}
