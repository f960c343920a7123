//! Shared helpers of the report tests: synthetic solution files and an SVG checker.
#![allow(dead_code)]
use dmocc::ocp::checks::Residuals;
use dmocc::report::figures::{joint_positions, FINGER_SEGMENT_LENGTHS};
use dmocc::report::solution_file::{HistoryRow, Starts};
use dmocc::report::SolutionFile;
use std::collections::BTreeMap;

/// The four paper criteria.
pub const PAPER: [&str; 4] = [
    "min_effort",
    "min_torque_change",
    "min_kinetic_energy",
    "min_jerk",
];

/// A synthetic finger solution: a smooth rest-to-rest motion whose final angles depend on
/// `k`, tip by forward kinematics, criteria values smallest on the diagonal.
pub fn synthetic(criterion: &str, k: usize, n: usize) -> SolutionFile {
    let dt = 1.0 / n as f64;
    let t: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
    let fin = [
        0.3 + 0.1 * k as f64,
        1.0 - 0.1 * k as f64,
        0.5 + 0.05 * k as f64,
    ];
    let u: Vec<Vec<f64>> = t
        .iter()
        .map(|&s| {
            let w = s * s * (3.0 - 2.0 * s);
            fin.iter().map(|f| f * w).collect()
        })
        .collect();
    let tip: Vec<Vec<f64>> = u
        .iter()
        .map(|row| {
            let p = *joint_positions(row, &FINGER_SEGMENT_LENGTHS)
                .last()
                .unwrap();
            vec![0.0, p.0, p.1]
        })
        .collect();
    let tau: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let s = (i as f64 + 0.5) * dt;
            vec![
                0.01 * (1.0 + s * k as f64),
                0.002 * (6.0 * s).sin(),
                -0.0005 * s,
            ]
        })
        .collect();
    let mut criteria = BTreeMap::new();
    for (j, c) in PAPER.iter().enumerate() {
        let base = 10f64.powi(-(j as i32) - 4);
        let factor = if j == k {
            1.0
        } else {
            1.5 + 0.25 * (j + k) as f64
        };
        criteria.insert(c.to_string(), base * factor);
    }
    let jerk_t: Vec<f64> = (0..n + 3).map(|i| (i as f64 - 0.5) * dt).collect();
    let jerk: Vec<f64> = jerk_t
        .iter()
        .map(|&s| 1.0 + (s * 5.0 + k as f64).sin().abs())
        .collect();
    SolutionFile {
        scenario: "synthetic".into(),
        criterion: criterion.into(),
        status: "Solve_Succeeded".into(),
        objective: criteria[PAPER.get(k).copied().unwrap_or("min_effort")],
        iterations: 10 + k,
        solve_seconds: 0.5,
        dt,
        n,
        joints: vec!["alpha".into(), "beta".into(), "gamma".into()],
        t: t.clone(),
        u,
        tau,
        tip,
        criteria,
        momentum: vec![vec![0.0; 3]; n + 1],
        kinetic_energy: t
            .iter()
            .map(|s| 1e-4 * (std::f64::consts::PI * s).sin().powi(2))
            .collect(),
        jerk_t,
        jerk,
        residuals: Residuals {
            del_max: 1e-12,
            initial_momentum: 0.0,
            final_momentum: 0.0,
            target: 1e-13,
            bound_violation: 0.0,
            holonomic: 0.0,
            path: 0.0,
        },
        starts: Starts {
            tried: 1,
            converged: 1,
            reached_best: 1,
            best: 0,
            objectives: vec![Some(1.0)],
            interrupted: false,
            stopped_early: None,
        },
        history: (0..12)
            .map(|i| HistoryRow {
                iteration: i,
                objective: 1.0 / (1.0 + i as f64),
                inf_pr: 10f64.powi(-(i as i32)),
                inf_du: 10f64.powi(1 - i as i32),
                mu: 0.1,
                restoration: false,
            })
            .collect(),
        error: None,
        quality: None,
        refinement: None,
        scale_check: None,
        kkt: None,
        muscles: None,
        a: None,
        e: None,
        muscle_force: None,
        reserve: None,
        norm_fibre_length: None,
        norm_fibre_velocity: None,
        muscle_residuals: None,
        coordinate_kinds: Vec::new(),
        bodies: Vec::new(),
        points: Vec::new(),
        potential_energy: Vec::new(),
        report: Default::default(),
    }
}

/// Four synthetic solutions, one per paper criterion.
pub fn four() -> Vec<SolutionFile> {
    PAPER
        .iter()
        .enumerate()
        .map(|(k, c)| synthetic(c, k, 30))
        .collect()
}

/// Checks that `xml` is well formed (balanced, properly nested tags, quoted attributes);
/// returns the element names in document order.
pub fn check_well_formed(xml: &str) -> Result<Vec<String>, String> {
    let b = xml.as_bytes();
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut i = 0;
    let mut roots = 0;
    while i < b.len() {
        if b[i] != b'<' {
            if b[i] == b'>' {
                return Err(format!("stray '>' at byte {i}"));
            }
            i += 1;
            continue;
        }
        let rest = &xml[i..];
        if rest.starts_with("<!--") {
            i += rest.find("-->").ok_or("unterminated comment")? + 3;
            continue;
        }
        if rest.starts_with("<?") {
            i += rest.find("?>").ok_or("unterminated declaration")? + 2;
            continue;
        }
        if rest.starts_with("<!") {
            i += rest.find('>').ok_or("unterminated doctype")? + 1;
            continue;
        }
        // Find the end of the tag, skipping quoted attribute values.
        let mut j = i + 1;
        let mut quote: Option<u8> = None;
        while j < b.len() {
            match (quote, b[j]) {
                (None, b'"') | (None, b'\'') => quote = Some(b[j]),
                (Some(q), c) if c == q => quote = None,
                (Some(_), b'<') => return Err(format!("'<' inside an attribute at byte {j}")),
                (None, b'>') => break,
                _ => {}
            }
            j += 1;
        }
        if j >= b.len() {
            return Err(format!("unterminated tag at byte {i}"));
        }
        let inner = &xml[i + 1..j];
        if let Some(name) = inner.strip_prefix('/') {
            let name = name.trim();
            match stack.pop() {
                Some(open) if open == name => {}
                other => return Err(format!("</{name}> closes {other:?} at byte {i}")),
            }
            if stack.is_empty() {
                roots += 1;
            }
        } else {
            let self_closing = inner.ends_with('/');
            let name: String = inner
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            if name.is_empty() {
                return Err(format!("empty tag name at byte {i}"));
            }
            check_attributes(inner[name.len()..].trim_end_matches('/'))
                .map_err(|e| format!("<{name}> at byte {i}: {e}"))?;
            names.push(name.clone());
            if self_closing {
                if stack.is_empty() {
                    roots += 1;
                }
            } else {
                stack.push(name);
            }
        }
        i = j + 1;
    }
    if !stack.is_empty() {
        return Err(format!("unclosed elements {stack:?}"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(names)
}

fn check_attributes(s: &str) -> Result<(), String> {
    let mut rest = s.trim();
    while !rest.is_empty() {
        let eq = rest
            .find('=')
            .ok_or(format!("attribute without value: {rest}"))?;
        let name = rest[..eq].trim();
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(format!("bad attribute name {name:?}"));
        }
        let v = rest[eq + 1..].trim_start();
        let q = v.chars().next().ok_or("missing value")?;
        if q != '"' && q != '\'' {
            return Err(format!("unquoted value of {name}"));
        }
        let end = v[1..].find(q).ok_or("unterminated value")?;
        rest = v[end + 2..].trim_start();
    }
    Ok(())
}

/// Counts the elements whose start tag contains `needle`.
pub fn count_tags_with(svg: &str, element: &str, needle: &str) -> usize {
    svg.split('<')
        .filter(|t| {
            t.starts_with(&format!("{element} ")) && t.split('>').next().unwrap().contains(needle)
        })
        .count()
}

/// Every number in the coordinate attributes (points, d, x, y, x1, y1, x2, y2, cx, cy,
/// values): Err if one is not a finite number.
pub fn check_coordinates(svg: &str) -> Result<usize, String> {
    let mut count = 0;
    for attr in [
        "points", "d", "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "values", "width", "height",
    ] {
        let key = format!(" {attr}=\"");
        let mut from = 0;
        while let Some(k) = svg[from..].find(&key) {
            let start = from + k + key.len();
            let end = start + svg[start..].find('"').unwrap();
            let value = &svg[start..end];
            let lower = value.to_ascii_lowercase();
            if lower.contains("nan") || lower.contains("inf") {
                return Err(format!("{attr}: {value}"));
            }
            for tok in value
                .split(|c: char| {
                    c.is_whitespace()
                        || c == ','
                        || c == ';'
                        || c.is_ascii_alphabetic() && c != 'e' && c != 'E'
                })
                .filter(|t| !t.is_empty())
            {
                let v: f64 = tok
                    .parse()
                    .map_err(|_| format!("{attr}: not a number: {tok:?}"))?;
                if !v.is_finite() {
                    return Err(format!("{attr}: {tok}"));
                }
                count += 1;
            }
            from = end;
        }
    }
    Ok(count)
}
