//! The muscle-finger page's sanity figures (section 7), two ways:
//! (a) the library against an independent evaluation of the page's formulas written out
//!     here (straight-line code from the equations of sections 2-4 and the table of
//!     section 2, no library curve, path or muscle function), to 1e-12 relative;
//! (b) that evaluation (and so the library) against the figures as the page prints them,
//!     to half a unit in the last printed digit.
//! The printed figures have 3 to 10 significant digits; the test prints the count of each.
// The written-out formulas index the table, the forces and the torques by muscle and joint.
#![allow(clippy::needless_range_loop)]
use dmocc::actuation::finger::index_finger_muscles;
use dmocc::actuation::ActivationDynamics;

/// The page's table (section 2): F_max [N], l_opt [m], alpha0 [rad], r (MCP, PIP, DIP) [m].
const TABLE: [(f64, f64, f64, [f64; 3]); 6] = [
    (197.3, 0.0749, 0.1222, [0.0101, 0.0098, 0.0065]),
    (162.5, 0.0835, 0.1047, [0.0121, 0.0083, 0.0]),
    (48.8, 0.0700, 0.0524, [-0.0087, -0.0052, -0.0036]),
    (47.3, 0.0589, 0.1047, [-0.0092, -0.0065, -0.0027]),
    (12.6, 0.0660, 0.0209, [0.0031, -0.0035, 0.0]),
    (84.0, 0.0150, 0.1606, [0.0036, -0.0025, 0.0]),
];

/// Section 3, written out: F of muscle m at joint angles u, joint velocities du, activation
/// a (l_MT - l_ts = l_opt cos(alpha0) - r . u, dl_MT/dt = -r . du).
fn force(m: usize, u: [f64; 3], du: [f64; 3], a: f64) -> f64 {
    let (f_max, l_opt, alpha0, r) = TABLE[m];
    let x = l_opt * alpha0.cos() - (r[0] * u[0] + r[1] * u[1] + r[2] * u[2]);
    let x_dot = -(r[0] * du[0] + r[1] * du[1] + r[2] * du[2]);
    let w = l_opt * alpha0.sin();
    let l_m = (x * x + w * w).sqrt();
    let cos_alpha = x / l_m;
    let l = l_m / l_opt;
    let v = x_dot * cos_alpha / (10.0 * l_opt);
    let f_l = 0.8150671134243542
        * (-0.5 * (l - 1.055033428970575).powi(2)
            / (0.162384573599574 + 0.063303448465465 * l).powi(2))
        .exp()
        + 0.433004984392647
            * (-0.5 * (l - 0.716775413397760).powi(2)
                / (-0.029947116970696 + 0.200356847296188 * l).powi(2))
            .exp()
        + 0.1 * (-0.5 * (l - 1.0).powi(2) / 0.353553390593274f64.powi(2)).exp();
    let c = (4.0 * (0.2 - 1.0) / 0.6f64).exp();
    let f_pe = ((4.0 * (l - 1.0) / 0.6).exp() - c) / (4.0f64.exp() - c);
    let s = -8.149 * v - 0.374;
    let f_v = -0.3211346127989808 * (s + (s * s + 1.0).sqrt()).ln() + 0.8825327733249912;
    f_max * (a * f_l * f_v + f_pe + 0.01 * v) * cos_alpha
}

/// Section 4, written out: the forces on the interval from u0 to u1 (midpoint angles,
/// difference velocity, midpoint activation) and the net torque sum_m r_m F_m.
fn interval(u0: [f64; 3], u1: [f64; 3], dt: f64, a0: f64, a1: f64) -> ([f64; 6], [f64; 3]) {
    let mid = [
        0.5 * (u0[0] + u1[0]),
        0.5 * (u0[1] + u1[1]),
        0.5 * (u0[2] + u1[2]),
    ];
    let du = [
        (u1[0] - u0[0]) / dt,
        (u1[1] - u0[1]) / dt,
        (u1[2] - u0[2]) / dt,
    ];
    let mut f = [0.0; 6];
    let mut tau = [0.0; 3];
    for m in 0..6 {
        f[m] = force(m, mid, du, 0.5 * (a0 + a1));
        for j in 0..3 {
            tau[j] += TABLE[m].3[j] * f[m];
        }
    }
    (f, tau)
}

/// Section 3's activation dynamics, written out (tau_a = 0.015, tau_d = 0.060, b = 10).
fn rate(e: f64, a: f64) -> f64 {
    let f = 0.5 * (10.0 * (e - a)).tanh();
    ((f + 0.5) / (0.015 * (0.5 + 1.5 * a)) + (0.5 + 1.5 * a) * (0.5 - f) / 0.060) * (e - a)
}

/// A printed figure: its value, half a unit in its last printed digit, and its number of
/// significant digits.
fn printed(text: &str) -> (f64, f64, usize) {
    let value: f64 = text.parse().unwrap();
    let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
    let digits = text
        .trim_start_matches('-')
        .replace('.', "")
        .trim_start_matches('0')
        .len();
    (value, 0.5 * 10f64.powi(-decimals), digits)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The page's three cases: (label, u0, u1, dt, a0, a1, printed forces, printed torques);
/// the two postures at rest are intervals with u0 = u1 and a0 = a1.
type Case = (
    &'static str,
    [f64; 3],
    [f64; 3],
    f64,
    f64,
    f64,
    [&'static str; 6],
    [&'static str; 3],
);

fn cases() -> [Case; 3] {
    let deg = std::f64::consts::PI / 180.0;
    let flexed = [20.0 * deg, 40.0 * deg, 30.0 * deg];
    [
        (
            "u = 0, a = 0.01",
            [0.0; 3],
            [0.0; 3],
            0.02,
            0.01,
            0.01,
            [
                "5.528014", "4.562064", "1.375676", "1.327912", "0.355605", "2.340707",
            ],
            ["0.09637768", "0.06915834", "0.0273943"],
        ),
        (
            "u = (20, 40, 30) deg, a = 0.1",
            flexed,
            flexed,
            0.02,
            0.1,
            0.1,
            [
                "17.717157",
                "16.137907",
                "6.524835",
                "6.547451",
                "1.524311",
                "10.165344",
            ],
            ["0.29852995", "0.20033674", "0.07399399"],
        ),
        (
            "u = 0 -> (1, 2, 1) deg in 0.02 s, a = 0.2 -> 0.3",
            [0.0; 3],
            [1.0 * deg, 2.0 * deg, 1.0 * deg],
            0.02,
            0.2,
            0.3,
            [
                "47.075486",
                "40.168742",
                "13.916501",
                "13.662741",
                "3.420165",
                "22.663216",
            ],
            ["0.8069235", "0.56493808", "0.21900185"],
        ),
    ]
}

#[test]
fn library_matches_the_written_out_formulas_to_1e12() {
    let set = index_finger_muscles();
    let mut worst: f64 = 0.0;
    for (label, u0, u1, dt, a0, a1, _, _) in cases() {
        let (f, tau) = interval(u0, u1, dt, a0, a1);
        for m in 0..6 {
            let got = set.midpoint_state(m, &u0, &u1, a0, a1, dt).force;
            worst = worst.max(rel(got, f[m]));
            assert!(rel(got, f[m]) < 1e-12, "{label}: F_{m} {got} vs {}", f[m]);
        }
        let got = set.interval_net_force(&u0, &u1, &[a0; 6], &[a1; 6], dt);
        for j in 0..3 {
            worst = worst.max(rel(got[j], tau[j]));
            assert!(
                rel(got[j], tau[j]) < 1e-12,
                "{label}: tau_{j} {} vs {}",
                got[j],
                tau[j]
            );
        }
        if u0 == u1 && a0 == a1 {
            // At rest the instantaneous force is the interval's.
            let got = set.net_force(&u0, &[0.0; 3], &[a0; 6]);
            for j in 0..3 {
                assert!(rel(got[j], tau[j]) < 1e-12, "{label}: tau_{j}");
            }
        }
    }
    let act = ActivationDynamics::default();
    for (e, a) in [(1.0, 0.01), (0.01, 1.0), (0.3, 0.7), (0.6, 0.2)] {
        let (got, want) = (act.rate(e, a), rate(e, a));
        worst = worst.max(rel(got, want));
        assert!(rel(got, want) < 1e-12, "da/dt({e}, {a}): {got} vs {want}");
    }
    println!("largest relative difference library / written-out formulas: {worst:.1e}");
}

#[test]
fn written_out_formulas_match_the_printed_figures() {
    let mut short = Vec::new();
    let mut check = |label: &str, what: String, value: f64, text: &str| {
        let (want, half_unit, digits) = printed(text);
        let err = (value - want).abs();
        println!(
            "{label}: {what} = {value:.12e}, printed {text} ({digits} significant digits), off by {:.2} of the last digit",
            err / (2.0 * half_unit)
        );
        assert!(
            err <= half_unit,
            "{label}: {what} = {value} vs printed {text}"
        );
        if digits < 10 {
            short.push(format!("{what} ({label}): {text}, {digits} digits"));
        }
    };
    for (label, u0, u1, dt, a0, a1, pf, pt) in cases() {
        let (f, tau) = interval(u0, u1, dt, a0, a1);
        for m in 0..6 {
            check(label, format!("F_{m}"), f[m], pf[m]);
        }
        for j in 0..3 {
            check(label, format!("tau_{j}"), tau[j], pt[j]);
        }
    }
    check(
        "e = 1, a = 0.01",
        "da/dt".into(),
        rate(1.0, 0.01),
        "128.1553395",
    );
    check("e = 0.01, a = 1", "da/dt".into(), rate(0.01, 1.0), "-33.0");
    println!(
        "figures printed with fewer than 10 significant digits ({}):",
        short.len()
    );
    for s in &short {
        println!("  {s}");
    }
    // All but da/dt(1, 0.01) (10 digits): 1e-9 relative against the printed digits is not
    // possible for them, hence (a) above.
    assert_eq!(short.len(), 28);
}
