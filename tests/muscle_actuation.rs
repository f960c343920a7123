//! The actuation room: forces against an evaluation by hand away from rest (the page's
//! sanity figures of section 7 are in `muscle_sanity.rs`), exact derivatives against
//! central differences, and the activation dynamics of one muscle against an accurate
//! integration of the ODE (second order in dt).
use dmocc::actuation::curves::{
    active_force_length, force_velocity, passive_force_length, with_derivatives,
};
use dmocc::actuation::finger::index_finger_muscles;
use dmocc::actuation::{ActivationDynamics, Monomial, MusclePath, MuscleSet, MuscleTendonUnit};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// F written out once more, by hand, from the page's formulas (not through the library).
fn force_by_hand(f_max: f64, l_opt: f64, alpha0: f64, x: f64, rate: f64, a: f64) -> f64 {
    let b = [
        [
            0.8150671134243542,
            1.055033428970575,
            0.162384573599574,
            0.063303448465465,
        ],
        [
            0.433004984392647,
            0.716775413397760,
            -0.029947116970696,
            0.200356847296188,
        ],
        [0.1, 1.0, 0.353553390593274, 0.0],
    ];
    let w = l_opt * alpha0.sin();
    let lm = (x * x + w * w).sqrt();
    let cos = x / lm;
    let l = lm / l_opt;
    let v = rate * cos / (10.0 * l_opt);
    let fl: f64 = b
        .iter()
        .map(|bi| bi[0] * (-0.5 * (l - bi[1]).powi(2) / (bi[2] + bi[3] * l).powi(2)).exp())
        .sum();
    let c = (4.0 * (0.2 - 1.0) / 0.6f64).exp();
    let fpe = ((4.0 * (l - 1.0) / 0.6).exp() - c) / (4.0f64.exp() - c);
    let s = -8.149 * v - 0.374;
    let fv = -0.3211346127989808 * (s + (s * s + 1.0).sqrt()).ln() + 0.8825327733249912;
    f_max * (a * fl * fv + fpe + 0.01 * v) * cos
}

#[test]
fn forces_match_an_evaluation_by_hand_to_1e12() {
    let set = index_finger_muscles();
    let deg = std::f64::consts::PI / 180.0;
    let cases = [
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.01),
        ([20.0 * deg, 40.0 * deg, 30.0 * deg], [0.0; 3], 0.1),
        ([-10.0 * deg, 80.0 * deg, 60.0 * deg], [1.5, -2.0, 3.0], 0.7),
    ];
    for (u, du, a) in cases {
        for m in &set.muscles {
            let MusclePath::ConstantMomentArms {
                length_at_zero,
                moment_arms,
            } = &m.path
            else {
                panic!("constant moment arms")
            };
            let x = length_at_zero - moment_arms.iter().zip(&u).map(|(r, q)| r * q).sum::<f64>();
            let rate = -moment_arms.iter().zip(&du).map(|(r, q)| r * q).sum::<f64>();
            let want = force_by_hand(
                m.max_isometric_force,
                m.optimal_fibre_length,
                m.pennation_at_optimal,
                x,
                rate,
                a,
            );
            let got = m.state(&u, &du, a).0;
            assert!(rel(got, want) < 1e-12, "{}: {got} vs {want}", m.name);
        }
    }
}

#[test]
fn curve_derivatives_against_central_differences() {
    let h = 1e-5;
    type Curve = fn(num_dual::Dual2_64) -> num_dual::Dual2_64;
    type Plain = fn(f64) -> f64;
    let curves: [(Curve, Plain, &[f64]); 3] = [
        (
            active_force_length,
            active_force_length,
            &[0.3, 0.8, 1.0, 1.3, 1.7],
        ),
        (passive_force_length, passive_force_length, &[0.5, 1.0, 1.5]),
        (force_velocity, force_velocity, &[-0.9, -0.2, 0.0, 0.5]),
    ];
    for (dual, plain, points) in curves {
        for &x in points {
            let (f, d1, d2) = with_derivatives(dual, x);
            assert_eq!(f, plain(x));
            let fd1 = (plain(x + h) - plain(x - h)) / (2.0 * h);
            let fd2 = (plain(x + h) - 2.0 * plain(x) + plain(x - h)) / (h * h);
            assert!(
                (d1 - fd1).abs() < 1e-8 * (1.0 + d1.abs()),
                "f' at {x}: {d1} vs {fd1}"
            );
            assert!(
                (d2 - fd2).abs() < 1e-4 * (1.0 + d2.abs()),
                "f'' at {x}: {d2} vs {fd2}"
            );
        }
    }
}

/// A set with a polynomial path too (posture-dependent moment arms), for the derivatives.
fn mixed_set() -> MuscleSet {
    let mut set = index_finger_muscles();
    let poly = MusclePath::Polynomial {
        terms: vec![
            Monomial {
                coefficient: 0.07,
                exponents: vec![0, 0, 0],
            },
            Monomial {
                coefficient: -0.01,
                exponents: vec![1, 0, 0],
            },
            Monomial {
                coefficient: -0.008,
                exponents: vec![0, 1, 0],
            },
            Monomial {
                coefficient: 0.002,
                exponents: vec![0, 2, 0],
            },
            Monomial {
                coefficient: -0.001,
                exponents: vec![1, 1, 0],
            },
            Monomial {
                coefficient: 0.0005,
                exponents: vec![0, 1, 3],
            },
        ],
    };
    set.muscles
        .push(MuscleTendonUnit::new("POLY", 100.0, 0.07, 0.1, poly));
    set
}

#[test]
fn polynomial_moment_arms_are_minus_the_length_gradient() {
    let set = mixed_set();
    let path = &set.muscles[6].path;
    let u = [0.3, 0.9, 0.5];
    let r: Vec<f64> = path.moment_arms(&u);
    for j in 0..3 {
        let h = 1e-6;
        let (mut up, mut um) = (u, u);
        up[j] += h;
        um[j] -= h;
        let fd = -(path.length::<f64>(&up) - path.length::<f64>(&um)) / (2.0 * h);
        assert!((r[j] - fd).abs() < 1e-10, "r_{j}: {} vs {fd}", r[j]);
    }
    assert!(path.crosses(2) && set.muscles[4].path.crosses(1) && !set.muscles[4].path.crosses(2));
}

#[test]
fn interval_derivatives_against_central_differences() {
    let set = mixed_set();
    let dt = 0.02;
    let u0 = [0.2, 0.5, 0.3];
    let u1 = [0.23, 0.56, 0.35];
    let (a0, a1) = (0.3, 0.45);
    let lambda = [0.7, -1.3, 2.1];
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for m in 0..set.len() {
        let vars = set.variables(m);
        let k = vars.crossed.len();
        let at = |z: &[f64]| {
            let (mut v0, mut v1) = (u0, u1);
            for (i, &j) in vars.crossed.iter().enumerate() {
                v0[j] = z[i];
                v1[j] = z[k + i];
            }
            (v0, v1, z[2 * k], z[2 * k + 1])
        };
        let mut z: Vec<f64> = vars.crossed.iter().map(|&j| u0[j]).collect();
        z.extend(vars.crossed.iter().map(|&j| u1[j]));
        z.extend([a0, a1]);
        let (q, jac) = set.interval_jacobian(m, &u0, &u1, a0, a1, dt);
        for (a, b) in q.iter().zip(set.interval_force(m, &u0, &u1, a0, a1, dt)) {
            assert!((a - b).abs() <= 1e-14 * b.abs().max(1.0), "{a} vs {b}");
        }
        let hess = set.interval_hessian(m, &u0, &u1, a0, a1, dt, &lambda);
        for c in 0..z.len() {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[c] += h;
            zm[c] -= h;
            let (p0, p1, pa0, pa1) = at(&zp);
            let (m0, m1, ma0, ma1) = at(&zm);
            let qp = set.interval_force(m, &p0, &p1, pa0, pa1, dt);
            let qm = set.interval_force(m, &m0, &m1, ma0, ma1, dt);
            for j in 0..3 {
                let fd = (qp[j] - qm[j]) / (2.0 * h);
                let err = (jac[(j, c)] - fd).abs() / (1.0 + fd.abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-6,
                    "muscle {m} dQ{j}/dz{c}: {} vs {fd}",
                    jac[(j, c)]
                );
            }
            let (_, jp) = set.interval_jacobian(m, &p0, &p1, pa0, pa1, dt);
            let (_, jm) = set.interval_jacobian(m, &m0, &m1, ma0, ma1, dt);
            for r in 0..z.len() {
                let fd: f64 = (0..3)
                    .map(|j| lambda[j] * (jp[(j, r)] - jm[(j, r)]) / (2.0 * h))
                    .sum();
                let err = (hess[(r, c)] - fd).abs() / (1.0 + fd.abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-5,
                    "muscle {m} H[{r},{c}]: {} vs {fd}",
                    hess[(r, c)]
                );
            }
        }
    }
    eprintln!("worst relative derivative error {worst:.1e}");
}

/// The chain rule through Q = r(u) F(l(u), -r . du, a) against one dual (hyper-dual)
/// evaluation of the whole force per variable (pair of variables), Q, dQ/dz and
/// d^2 (lambda . Q)/dz^2, on every muscle of the set (constant and
/// polynomial paths) at states from slow to fast shortening and lengthening, and with
/// multipliers on coordinates a muscle does not cross.
#[test]
fn interval_derivatives_by_the_chain_rule_equal_the_dual_ones() {
    let set = mixed_set();
    let mut worst: f64 = 0.0;
    let states = [
        ([0.2, 0.5, 0.3], [0.23, 0.56, 0.35], 0.3, 0.45, 0.02),
        ([1.1, -0.4, 0.9], [0.6, 0.2, 1.5], 0.9, 0.05, 0.01),
        ([-0.3, 1.4, 0.0], [-0.2, 1.1, 0.4], 0.0, 1.0, 0.1),
    ];
    for (u0, u1, a0, a1, dt) in states {
        for lambda in [[0.7, -1.3, 2.1], [0.0, 0.0, 1.0], [-5.0, 3.0, 0.5]] {
            for m in 0..set.len() {
                let chain = set.interval_hessian(m, &u0, &u1, a0, a1, dt, &lambda);
                let dual = set.interval_hessian_by_hyper_duals(m, &u0, &u1, a0, a1, dt, &lambda);
                let scale = dual.amax().max(1e-300);
                let err = (&chain - &dual).amax() / scale;
                worst = worst.max(err);
                assert!(
                    err < 1e-12,
                    "muscle {m} at u0 {u0:?}: relative difference {err:e}\n{chain}\n{dual}"
                );
                assert!((&chain - chain.transpose()).amax() <= 1e-14 * scale);
            }
        }
        for m in 0..set.len() {
            let (q, chain) = set.interval_jacobian(m, &u0, &u1, a0, a1, dt);
            let (q_dual, dual) = set.interval_jacobian_by_duals(m, &u0, &u1, a0, a1, dt);
            let scale = dual.amax().max(1e-300);
            let err = (&chain - &dual).amax() / scale;
            worst = worst.max(err);
            assert!(err < 1e-12, "muscle {m} dQ/dz: relative difference {err:e}");
            for (a, b) in q.iter().zip(&q_dual) {
                assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-300), "Q {a} vs {b}");
            }
        }
    }
    eprintln!("chain rule against (hyper-)duals: worst relative difference {worst:.1e}");
}

#[test]
fn activation_midpoint_derivatives_against_central_differences() {
    let act = ActivationDynamics::default();
    let dt = 0.02;
    let x = [0.2, 0.35, 0.8];
    let (v, g, hs) = act.midpoint_derivatives(dt, x[0], x[1], x[2]);
    assert_eq!(v, act.midpoint_residual(dt, x[0], x[1], x[2]));
    let h = 1e-6;
    let f = |y: [f64; 3]| act.midpoint_derivatives(dt, y[0], y[1], y[2]);
    for c in 0..3 {
        let (mut p, mut m) = (x, x);
        p[c] += h;
        m[c] -= h;
        let fd = (f(p).0 - f(m).0) / (2.0 * h);
        assert!(
            (g[c] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
            "{c}: {} vs {fd}",
            g[c]
        );
        for (r, row) in hs.iter().enumerate() {
            let fd = (f(p).1[r] - f(m).1[r]) / (2.0 * h);
            assert!(
                (row[c] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "{r},{c}: {} vs {fd}",
                row[c]
            );
        }
    }
}

/// One midpoint step of the activation dynamics solved by Newton's method.
fn midpoint_step(act: &ActivationDynamics, dt: f64, a0: f64, e: f64) -> f64 {
    let mut a1 = a0;
    for _ in 0..50 {
        let (r, g, _) = act.midpoint_derivatives(dt, a0, a1, e);
        let step = r / g[1];
        a1 -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    a1
}

/// The excitation: on, off, half (piecewise constant on 0.1 s pieces).
fn excitation(t: f64) -> f64 {
    if t < 0.1 {
        1.0
    } else if t < 0.2 {
        0.01
    } else {
        0.5
    }
}

/// a(0.3) by RK4 with 30,000 steps (aligned with the excitation's pieces).
fn reference_activation(act: &ActivationDynamics) -> f64 {
    let steps = 30_000;
    let h = 0.3 / steps as f64;
    let mut a = 0.01;
    for k in 0..steps {
        let e = excitation((k as f64 + 0.5) * h);
        let k1 = act.rate(e, a);
        let k2 = act.rate(e, a + 0.5 * h * k1);
        let k3 = act.rate(e, a + 0.5 * h * k2);
        let k4 = act.rate(e, a + h * k3);
        a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    a
}

#[test]
fn activation_midpoint_rule_is_second_order() {
    let act = ActivationDynamics::default();
    let reference = reference_activation(&act);
    let mut errors = Vec::new();
    for steps in [60usize, 120, 240, 480] {
        let dt = 0.3 / steps as f64;
        let mut a = 0.01;
        for k in 0..steps {
            a = midpoint_step(&act, dt, a, excitation((k as f64 + 0.5) * dt));
        }
        errors.push((a - reference).abs());
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("errors {errors:?}, observed orders {orders:.3?}");
    for p in &orders {
        assert!((p - 2.0).abs() < 0.15, "observed order {p}");
    }
}
