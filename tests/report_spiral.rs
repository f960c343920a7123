//! Spiral metrics: zero for a logarithmic spiral, known values for known offsets, errors
//! (not panics) for degenerate paths.
use dmocc::report::spiral::{spiral_metrics, SpiralError};

fn path(r: impl Fn(f64) -> f64, thetas: &[f64]) -> Vec<Vec<f64>> {
    thetas
        .iter()
        .map(|&th| vec![0.0, r(th) * th.cos(), r(th) * th.sin()])
        .collect()
}

fn thetas(n: usize, t0: f64, t1: f64) -> Vec<f64> {
    (0..=n)
        .map(|k| t0 + (t1 - t0) * k as f64 / n as f64)
        .collect()
}

#[test]
fn a_logarithmic_spiral_has_zero_differences() {
    // Non-uniform angles, a growing and a shrinking spiral, crossing theta = pi.
    for (r0, b, t0, t1) in [(0.09, -0.6, 0.0, 1.2), (0.05, 0.3, 2.5, 3.9)] {
        let th: Vec<f64> = (0..=50)
            .map(|k| {
                let s = k as f64 / 50.0;
                t0 + (t1 - t0) * s * s * (3.0 - 2.0 * s)
            })
            .collect();
        let tip = path(|t| r0 * (b * (t - t0)).exp(), &th);
        let m = spiral_metrics(&tip).unwrap();
        assert!((m.b - b).abs() < 1e-12, "b = {}", m.b);
        assert!((m.r0 - r0).abs() < 1e-15);
        assert!(
            (m.thetan - t1).abs() < 1e-12,
            "unwrapped theta_N {}",
            m.thetan
        );
        assert!(m.mean_radial_difference < 1e-12);
        assert!(m.max_radial_difference < 1e-12);
        assert!(
            m.mean_slope_difference < 1e-12,
            "{}",
            m.mean_slope_difference
        );
        assert_eq!(m.slope_nodes, 51);
    }
}

#[test]
fn a_radial_offset_of_the_interior_nodes_gives_its_value() {
    let (r0, b, n, c) = (0.09, -0.5, 40, 0.003);
    let th = thetas(n, 0.1, 1.1);
    let mut tip = path(|t| r0 * (b * (t - 0.1)).exp(), &th);
    for (k, row) in tip.iter_mut().enumerate().take(n).skip(1) {
        let r = r0 * (b * (th[k] - 0.1)).exp() + c;
        row[1] = r * th[k].cos();
        row[2] = r * th[k].sin();
    }
    let m = spiral_metrics(&tip).unwrap();
    let expected = c * (n - 1) as f64 / (n + 1) as f64;
    assert!((m.mean_radial_difference - expected).abs() < 1e-12);
    assert!((m.max_radial_difference - c).abs() < 1e-12);
    assert!(m.radial_differences[0] < 1e-15 && m.radial_differences[n] < 1e-15);
    // Slopes differ only next to the ends: at nodes 0, 1, N-1, N by c / dtheta (one-sided)
    // and c / (2 dtheta) (central).
    let h = 1.0 / n as f64;
    let expected_slope = (2.0 * c / h + 2.0 * c / (2.0 * h)) / (n + 1) as f64;
    assert!(
        (m.mean_slope_difference - expected_slope).abs() < 1e-9,
        "{} vs {expected_slope}",
        m.mean_slope_difference
    );
}

#[test]
fn a_quadratic_bump_gives_the_known_slope_difference() {
    // r = r_s(theta) + c (theta - theta0)(thetaN - theta): same spiral, central differences
    // of the quadratic are exact, one-sided ones are off by c h.
    let (r0, b, n, c, t0, t1) = (0.08, -0.4, 20, 0.01, 0.2, 1.2);
    let th = thetas(n, t0, t1);
    let tip = path(|t| r0 * (b * (t - t0)).exp() + c * (t - t0) * (t1 - t), &th);
    let m = spiral_metrics(&tip).unwrap();
    let h = (t1 - t0) / n as f64;
    let mut sum = 0.0;
    let mut radial = 0.0;
    for (k, &t) in th.iter().enumerate() {
        radial += c * (t - t0) * (t1 - t);
        sum += if k == 0 || k == n {
            (c * (t1 - t0 - h)).abs()
        } else {
            (c * (t1 + t0 - 2.0 * t)).abs()
        };
    }
    assert!((m.mean_radial_difference - radial / (n + 1) as f64).abs() < 1e-12);
    assert!((m.mean_slope_difference - sum / (n + 1) as f64).abs() < 1e-9);
}

#[test]
fn degenerate_paths_are_errors() {
    let same_angle = vec![vec![0.0, 0.05, 0.01], vec![0.0, 0.1, 0.02]];
    assert!(matches!(
        spiral_metrics(&same_angle),
        Err(SpiralError::DegenerateAngle(_))
    ));
    let at_pole = vec![
        vec![0.0, 0.05, 0.01],
        vec![0.0, 0.0, 0.0],
        vec![0.0, 0.0, 0.05],
    ];
    assert_eq!(spiral_metrics(&at_pole), Err(SpiralError::ZeroRadius(1)));
    assert_eq!(
        spiral_metrics(&[vec![0.0, 0.1, 0.0]]),
        Err(SpiralError::TooFewNodes(1))
    );
    assert_eq!(spiral_metrics(&[]), Err(SpiralError::TooFewNodes(0)));
    let bad_row = vec![vec![0.1, 0.0], vec![0.0, 0.0, 0.05]];
    assert!(matches!(
        spiral_metrics(&bad_row),
        Err(SpiralError::BadRow { node: 0, len: 2 })
    ));
    let nan = vec![vec![0.0, 0.1, 0.0], vec![0.0, f64::NAN, 0.05]];
    assert_eq!(spiral_metrics(&nan), Err(SpiralError::NonFinite(1)));
    // A full turn back to the start angle is not degenerate after unwrapping.
    let th = thetas(40, 0.0, 2.0 * std::f64::consts::PI);
    let turn = path(|_| 0.05, &th);
    let m = spiral_metrics(&turn).unwrap();
    assert!((m.thetan - 2.0 * std::f64::consts::PI).abs() < 1e-12);
    assert!(m.b.abs() < 1e-12 && m.mean_radial_difference < 1e-12);
}
