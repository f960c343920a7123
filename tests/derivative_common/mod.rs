//! Helpers of the derivative tests (`tests/ocp_*.rs`, `tests/muscle_*.rs`): a start moved
//! by seeded noise, and the derivative checker's verdict with patterned multipliers.
#![allow(dead_code)]
use dmocc::ipopt::{check_derivatives, CheckSettings, DerivativeReport, Problem};

/// x_0 of `nlp` with each entry moved to v + amplitude r (floor + |v|), r uniform in
/// [-1/2, 1/2) from an xorshift sequence seeded by `seed`.
pub fn perturbed_start<P: Problem + ?Sized>(
    nlp: &P,
    amplitude: f64,
    floor: f64,
    seed: u64,
) -> Vec<f64> {
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
    let mut s = seed | 1;
    for v in x.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        *v += amplitude * r * (floor + v.abs());
    }
    x
}

/// m multipliers in [-1, 1]: ((7919 i mod 13) - 6) / 6.
pub fn patterned_multipliers(m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| ((i * 7919 % 13) as f64 - 6.0) / 6.0)
        .collect()
}

/// Ipopt-layer derivative checker at `x` (central differences, h = 1e-6 max(1, |x_j|),
/// objective factor 0.8, [`patterned_multipliers`]): asserts every entry within
/// `tolerance` and no non-zero outside the sparsity pattern; returns the report.
pub fn assert_exact<P: Problem + ?Sized>(
    nlp: &mut P,
    x: &[f64],
    tolerance: f64,
    label: &str,
) -> DerivativeReport {
    let lambda = patterned_multipliers(nlp.num_constraints());
    let settings = CheckSettings {
        step: 1e-6,
        tolerance,
        ..CheckSettings::default()
    };
    let report = check_derivatives(nlp, x, &lambda, 0.8, &settings).unwrap();
    println!("{label}: {report}");
    assert!(report.is_ok(), "{label}: {report}");
    assert!(
        report.missing.is_empty(),
        "{label}: entries missing from the sparsity"
    );
    report
}
