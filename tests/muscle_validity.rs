//! A muscle-driven solution whose fibres leave the muscle model's valid ranges is said so
//! (`dmocc::ocp::muscle_driven::validity`): a fibre velocity below -1 (where the
//! force-velocity curve is negative and the active force pushes), above 1, or a fibre
//! length outside [0.2, 1.8]; a solution inside them gets no warning.
use dmocc::actuation::curves::force_velocity;
use dmocc::actuation::{FibreState, MidpointState};
use dmocc::ocp::muscle_driven::validity::fibre_warnings;

fn state(length: f64, velocity: f64) -> MidpointState {
    MidpointState {
        force: 1.0,
        fibre: FibreState {
            length,
            velocity,
            cos_pennation: 1.0,
        },
    }
}

/// Four intervals of two muscles, in range but for `(interval, muscle, l~, v~)`.
fn solution(changed: Option<(usize, usize, f64, f64)>) -> Vec<Vec<MidpointState>> {
    let mut rows: Vec<Vec<MidpointState>> = (0..4)
        .map(|n| {
            vec![
                state(1.0 + 0.1 * n as f64, -0.5),
                state(0.9, 0.25 * n as f64),
            ]
        })
        .collect();
    if let Some((n, m, l, v)) = changed {
        rows[n][m] = state(l, v);
    }
    rows
}

fn names() -> Vec<String> {
    vec!["FDP".into(), "EDC".into()]
}

#[test]
fn fibres_in_range_get_no_warning() {
    assert!(fibre_warnings(&names(), &solution(None)).is_empty());
    // The edges of the ranges are valid.
    assert!(fibre_warnings(&names(), &solution(Some((2, 0, 0.2, -1.0)))).is_empty());
    assert!(fibre_warnings(&names(), &solution(Some((2, 1, 1.8, 1.0)))).is_empty());
}

#[test]
fn a_fibre_faster_than_v_max_is_reported_as_pushing() {
    // Past v~ = -1 the active force a f_L f_V is negative: the muscle pushes.
    assert!(force_velocity::<f64>(-1.011) < 0.0);
    let w = fibre_warnings(&names(), &solution(Some((3, 0, 1.0, -1.011))));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].starts_with("muscle FDP:"), "{}", w[0]);
    assert!(w[0].contains("-1.0110 at interval 3"), "{}", w[0]);
    assert!(w[0].contains("not physical"), "{}", w[0]);
}

#[test]
fn lengthening_past_v_max_and_lengths_out_of_range_are_reported() {
    let w = fibre_warnings(&names(), &solution(Some((1, 1, 0.9, 1.2))));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("muscle EDC") && w[0].contains("1.2000 at interval 1"),
        "{}",
        w[0]
    );
    let w = fibre_warnings(&names(), &solution(Some((0, 1, 1.95, 0.0))));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("l~ = 1.9500 at interval 0"), "{}", w[0]);
    let w = fibre_warnings(&names(), &solution(Some((2, 0, 0.1, -1.5))));
    assert_eq!(w.len(), 2, "velocity and length of one muscle: {w:?}");
    let w = fibre_warnings(&names(), &solution(Some((2, 0, f64::NAN, -0.5))));
    assert_eq!(
        w.len(),
        0,
        "a NaN is the evaluation error's to report: {w:?}"
    );
}
