//! One-line summaries of a solution's discretisation quality (CLI lines, table cells).
use crate::ocp::Quality;

/// `balance 0.02 %, largest step 12.3 deg (body distal), replay 3.1e-10: resolved`, or the
/// same with `UNDER-RESOLVED` and the warnings' count.
pub fn quality_line(q: &Quality) -> String {
    let (body, deg) = largest_rotation(q);
    let verdict = if q.resolved {
        "resolved".to_string()
    } else {
        format!("UNDER-RESOLVED ({} warnings)", q.warnings.len())
    };
    format!(
        "quality: balance {:.2} %, largest body rotation {deg:.1} deg per step (body {body}), replay {:.1e}{}: {verdict}",
        100.0 * q.balance_rel,
        q.replay_deviation,
        if q.replay_failures > 0 {
            format!(" ({} windows without a root)", q.replay_failures)
        } else {
            String::new()
        }
    )
}

/// The body (index) and angle \[deg\] of the largest one-step rotation.
pub fn largest_rotation(q: &Quality) -> (usize, f64) {
    q.max_body_rotation_deg
        .iter()
        .copied()
        .enumerate()
        .fold(
            (0, 0.0),
            |best, (b, d)| if d > best.1 { (b, d) } else { best },
        )
}

/// The short verdict of a table cell: `yes`, or `no: balance 43 %, 70 deg/step`.
pub fn resolution_cell(q: Option<&Quality>) -> String {
    match q {
        None => "-".into(),
        Some(q) if q.resolved => "yes".into(),
        Some(q) => {
            let (_, deg) = largest_rotation(q);
            let step = q
                .max_joint_step
                .iter()
                .zip(&q.rotational)
                .filter(|(_, r)| **r)
                .map(|(s, _)| s.to_degrees())
                .fold(deg, f64::max);
            format!(
                "no: balance {:.2} %, {step:.0} deg/step{}",
                100.0 * q.balance_rel,
                if q.step_bound_active > 0 {
                    ", step bound active"
                } else {
                    ""
                }
            )
        }
    }
}
