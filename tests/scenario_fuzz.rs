//! Scenario files that cannot hurt: 5,000 mutants of `scenarios/index_finger.toml` (lines
//! deleted, duplicated, numbers swapped for negatives, zeros, nan, inf, huge values or
//! strings, truncation, flipped characters, renamed keys; seeded, so every run sees the
//! same mutants) all end in `Ok` or a clean error that names the file, never in a panic.
//! Those that parse also build their NLP (default guess and transcription) without a panic.
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::Transcription;
use dmocc::scenario::{self, ScenarioError};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// How many mutants the test feeds the parser (the environment variable
/// `SCENARIO_FUZZ_MUTANTS` overrides it, `SCENARIO_FUZZ_SEED` the seed 8, for longer hunts).
const MUTANTS: usize = 5_000;

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

const FILE: &str = "fuzz.toml";

fn base() -> String {
    include_str!("../scenarios/index_finger.toml").to_string()
}

/// Replacement values for a number.
const VALUES: &[&str] = &[
    "-1",
    "0",
    "-0.0",
    "0.0",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1e30",
    "999999999999",
    "9223372036854775807",
    "-9223372036854775808",
    "3",
    "\"abc\"",
    "\"\"",
    "true",
    "[]",
    "[1.0]",
    "{}",
    "1979-05-27",
    "0x10",
    "1_000",
];

/// Replacement values for a string.
const STRINGS: &[&str] = &[
    "\"revolute\"",
    "\"universal\"",
    "\"spherical\"",
    "\"fixed\"",
    "\"cylinder\"",
    "\"cone\"",
    "\"box\"",
    "\"sphere\"",
    "\"given\"",
    "\"base\"",
    "\"proximal\"",
    "\"medial\"",
    "\"distal\"",
    "\"rest\"",
    "\"free\"",
    "\"min_jerk\"",
    "\"min_kinetic_energy\"",
    "\"min_torque_change\"",
    "\"min_angular_jerk\"",
    "\"min_jerk_interior\"",
    "\"\"",
    "1.0",
    "[1.0, 2.0, 3.0]",
];

/// Lines to insert (optional fields, some of them wrong).
const EXTRA: &[&str] = &[
    "initial_free = true", "stiffness = 0.5", "damping = 0.01", "rest_deg = 10.0",
    "second_axis = [0.0, 0.0, 1.0]", "second_axis = [1.0, 0.0, 0.0]", "initial_deg = 10.0",
    "initial_deg = [10.0, 5.0]", "bounds_deg = [[-10.0, 10.0], [-5.0, 5.0]]",
    "torque_bounds = [-inf, inf]", "mass = 0.01", "apex_first = true",
    "point = [0.0, 1e300, 0.0]", "point = [0.0, 0.01, 0.0]", "parent_point = [0.0, 0.05, 0.0]",
    "child_point = [0.0, -1e-3, 0.0]", "configuration_deg = [0.0, 10.0, 10.0]",
    "dof_names = [\"a\", \"b\"]", "jerk_body = \"medial\"", "print_level = 0",
    "seed = 3", "options = { mu_init = 0.1 }", "options = { linear_solver = \"mumps\" }",
    "initial_momentum = [0.0, 0.0, 0.0]", "final_momentum = \"free\"",
    "terms = [{ name = \"min_effort\", weight = 1.0 }, { name = \"min_jerk\" }]",
    "shape = { type = \"sphere\", radius = 0.01 }",
    "shape = { type = \"box\", size = [0.01, 0.02, 0.01] }",
    "shape = { type = \"given\", centre_of_mass = [0.0, 0.01, 0.0], inertia = [[1e-7, 0.0, 0.0], [0.0, 1e-7, 0.0], [0.0, 0.0, 1e-7]] }",
    "gravity = [0.0, 0.0, 0.0]", "[[bodies]]", "[[joints]]", "[target]", "[boundary]",
];

/// Key names to rename to.
const KEYS: &[&str] = &[
    "name",
    "type",
    "length",
    "radius",
    "density",
    "mass",
    "parent",
    "child",
    "axis",
    "bounds_deg",
    "initial_deg",
    "torque_bounds",
    "duration",
    "intervals",
    "body",
    "position",
    "point",
    "configuration_deg",
    "tol",
    "starts",
    "size",
    "apex_first",
    "second_axis",
    "stiffness",
    "radiuss",
    "lenght",
    "x",
];

/// Byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit() || b[i] == b'-')
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE-+".contains(&b[j])) {
                j += 1;
            }
            if b[i..j].iter().any(|c| c.is_ascii_digit()) {
                out.push((i, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return text.to_string();
    }
    match rng.random_range(0..11) {
        8 => {
            // Swap a string value for another.
            let joined = lines.join("\n");
            let quotes: Vec<usize> = joined.match_indices(" = \"").map(|(i, _)| i + 3).collect();
            let Some(&a) = quotes.choose(rng) else {
                return joined;
            };
            let Some(len) = joined[a + 1..].find('"') else {
                return joined;
            };
            let v = STRINGS.choose(rng).expect("strings");
            return format!("{}{}{}", &joined[..a], v, &joined[a + len + 2..]);
        }
        9 | 10 => {
            let at = rng.random_range(0..=lines.len());
            lines.insert(at, EXTRA.choose(rng).expect("extra").to_string());
        }
        0 => {
            let k = rng.random_range(0..lines.len());
            lines.remove(k);
        }
        1 => {
            let k = rng.random_range(0..lines.len());
            let l = lines[k].clone();
            let at = rng.random_range(0..=lines.len());
            lines.insert(at, l);
        }
        2 | 3 => {
            let joined = lines.join("\n");
            let nums = numbers(&joined);
            let Some(&(a, b)) = nums.choose(rng) else {
                return joined;
            };
            let v = VALUES.choose(rng).expect("values");
            return format!("{}{}{}", &joined[..a], v, &joined[b..]);
        }
        4 => {
            let joined = lines.join("\n");
            let mut cut = rng.random_range(0..=joined.len());
            while !joined.is_char_boundary(cut) {
                cut -= 1;
            }
            return joined[..cut].to_string();
        }
        5 => {
            let joined: Vec<char> = lines.join("\n").chars().collect();
            let mut c = joined;
            if c.is_empty() {
                return String::new();
            }
            let k = rng.random_range(0..c.len());
            c[k] = match rng.random_range(0..4) {
                0 => rng.random_range(b' '..=b'~') as char,
                1 => '\n',
                2 => '"',
                _ => char::from_u32(rng.random_range(0x80..0x3000)).unwrap_or('?'),
            };
            return c.into_iter().collect();
        }
        6 => {
            let keyed: Vec<usize> = (0..lines.len())
                .filter(|&k| lines[k].contains(" = ") && !lines[k].starts_with('#'))
                .collect();
            let Some(&k) = keyed.choose(rng) else {
                return lines.join("\n");
            };
            let eq = lines[k].find(" = ").expect("=");
            let key = KEYS.choose(rng).expect("keys");
            lines[k] = format!("{key}{}", &lines[k][eq..]);
        }
        _ => {
            // Swap two lines.
            let a = rng.random_range(0..lines.len());
            let b = rng.random_range(0..lines.len());
            lines.swap(a, b);
        }
    }
    lines.join("\n")
}

/// A short name for the kind of an error.
fn kind(e: &ScenarioError) -> String {
    match e {
        ScenarioError::Io { .. } => "io".into(),
        ScenarioError::Syntax { message, .. } => {
            let words: Vec<&str> = message.split_whitespace().take(2).collect();
            format!("syntax: {}", words.join(" "))
        }
        ScenarioError::Invalid { field, .. } => {
            let mut f = String::new();
            let mut skip = false;
            for c in field.chars() {
                match c {
                    '[' => skip = true,
                    ']' => skip = false,
                    _ if !skip => f.push(c),
                    _ => {}
                }
            }
            format!("invalid: {f}")
        }
    }
}

#[test]
fn five_thousand_mutants_end_in_ok_or_a_clean_error() {
    let text = base();
    let mutants = env_or("SCENARIO_FUZZ_MUTANTS", MUTANTS as u64) as usize;
    let mut rng = ChaCha8Rng::seed_from_u64(env_or("SCENARIO_FUZZ_SEED", 8));
    let mut outcomes: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut ok = 0;
    let mut nlps = 0;
    let mut unlocated = Vec::new();
    for i in 0..mutants {
        let mut m = text.clone();
        for _ in 0..rng.random_range(1..=3) {
            m = mutate(&m, &mut rng);
        }
        let parsed = catch_unwind(AssertUnwindSafe(|| scenario::parse(&m, FILE)));
        let parsed = parsed.unwrap_or_else(|_| panic!("mutant {i} panicked in parse:\n{m}"));
        match parsed {
            Ok(s) => {
                ok += 1;
                let p = &s.problem;
                if p.intervals <= 2_000 {
                    let built = catch_unwind(AssertUnwindSafe(|| {
                        let guess = default_guess(p);
                        Transcription::new(p.clone(), &guess).map(|_| ())
                    }));
                    let built = built
                        .unwrap_or_else(|_| panic!("mutant {i} panicked building its NLP:\n{m}"));
                    // A problem whose own scales are not representable is refused when its
                    // NLP is built, with a clean error.
                    let refused = matches!(&built, Err(dmocc::ocp::ProblemError::Invalid(e)) if e.contains("representable"));
                    assert!(
                        built.is_ok() || refused,
                        "mutant {i} parsed but its NLP failed: {built:?}\n{m}"
                    );
                    nlps += 1;
                }
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.starts_with(FILE), "mutant {i}: {msg}");
                assert!(!msg.contains('\n'), "mutant {i}: a one-line message: {msg}");
                assert!(msg.contains("(fix: "), "mutant {i}: names no fix: {msg}");
                if e.position().is_none() {
                    unlocated.push(msg.clone());
                }
                let entry = outcomes.entry(kind(&e)).or_insert((0, msg));
                entry.0 += 1;
            }
        }
    }
    println!(
        "{mutants} mutants: {ok} Ok ({nlps} NLPs built), {} errors",
        mutants - ok
    );
    for (k, (n, example)) in &outcomes {
        println!("  {n:>5}  {k:<40} e.g. {example}");
    }
    println!("{} errors without a position", unlocated.len());
    for m in unlocated.iter().take(10) {
        println!("  {m}");
    }
    assert!(
        unlocated.is_empty(),
        "every error names its line and column: {unlocated:#?}"
    );
    assert!(ok > 0 && ok < mutants);
}

mod properties {
    //! Properties of single numbers: any f64 in a field is accepted exactly when it makes
    //! sense, and otherwise rejected at that field.
    use dmocc::scenario;
    use proptest::prelude::*;

    fn text_with(old: &str, new: &str) -> String {
        let t = super::base();
        assert!(t.contains(old), "{old}");
        t.replacen(old, new, 1)
    }

    /// A TOML float literal for any f64 (nan and inf included).
    fn literal(x: f64) -> String {
        if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.into()
        } else {
            format!("{x:e}")
        }
    }

    fn any_number() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(-0.0),
            -1e3..1e3f64,
            -1e-2..1e-2f64,
            any::<f64>(),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        #[test]
        fn radius_is_accepted_iff_positive_and_finite(x in any_number()) {
            let t = text_with("radius = 0.0090", &format!("radius = {}", literal(x)));
            match scenario::parse(&t, "p.toml") {
                Ok(_) => prop_assert!(x.is_finite() && x > 0.0),
                Err(e) => {
                    let field_ok = e.field() == "bodies[1].shape.radius"
                        || e.field() == "bodies[1].shape"
                        || e.field() == "target.position";
                    prop_assert!(field_ok, "{}", e);
                    prop_assert!(e.position().is_some(), "{}", e);
                    if !(x.is_finite() && x > 0.0) {
                        prop_assert_eq!(e.field(), "bodies[1].shape.radius");
                    }
                }
            }
        }

        #[test]
        fn duration_is_accepted_iff_positive_and_finite(x in any_number()) {
            // ... and within the documented range where the NLP is representable.
            let t = text_with("duration = 1.0", &format!("duration = {}", literal(x)));
            let (lo, hi) = dmocc::ocp::problem::DURATION_RANGE;
            match scenario::parse(&t, "p.toml") {
                Ok(s) => {
                    prop_assert!(x.is_finite() && (lo..=hi).contains(&x));
                    prop_assert_eq!(s.problem.duration, x);
                }
                Err(e) => {
                    prop_assert!(!(x.is_finite() && (lo..=hi).contains(&x)), "{}", e);
                    prop_assert_eq!(e.field(), "time.duration");
                }
            }
        }

        #[test]
        fn bounds_are_accepted_iff_ordered_and_not_nan(
            lo in any_number(),
            hi in any_number(),
        ) {
            let t = text_with(
                "bounds_deg = [0.0, 100.0]",
                &format!("bounds_deg = [{}, {}]", literal(lo), literal(hi)),
            );
            let sane = !lo.is_nan() && !hi.is_nan() && lo <= hi
                && lo != f64::INFINITY && hi != f64::NEG_INFINITY;
            match scenario::parse(&t, "p.toml") {
                Ok(_) => prop_assert!(sane && lo <= 0.0 && 0.0 <= hi),
                Err(e) => {
                    if !sane {
                        prop_assert_eq!(e.field(), "joints[1].bounds_deg", "{}", e);
                    } else {
                        // Ordered bounds can still exclude the initial angle 0 or make the
                        // target unreachable.
                        let f = e.field();
                        prop_assert!(f == "joints[1].initial_deg" || f == "target.position", "{}", e);
                    }
                }
            }
        }

        #[test]
        fn intervals_are_accepted_iff_4_to_a_million(n in prop_oneof![0i64..10, any::<i64>()]) {
            let t = text_with("intervals = 50", &format!("intervals = {n}"));
            match scenario::parse(&t, "p.toml") {
                Ok(s) => prop_assert!((4..=1_000_000).contains(&n) && s.problem.intervals as i64 == n),
                Err(e) => {
                    prop_assert!(!(4..=1_000_000).contains(&n), "{}", e);
                    prop_assert_eq!(e.field(), "time.intervals");
                }
            }
        }
    }
}
