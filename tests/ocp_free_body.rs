//! A free rigid body reoriented by body torques (the redundant transcription: director
//! coordinates, no joint constraint, the null space built from the body's own axes so that
//! the controls are body-frame torques). Discrete Noether with forcing: on every interval
//! the world angular momentum L_{n+1/2} = sum_k q_n^k x M_k (q_{n+1}^k - q_n^k)/dt (about
//! the fixed centre of mass) is constant, and at node n it jumps by exactly the torque
//! impulse dt/2 (tau_{n-1} + tau_n) turned into the world frame by the node's axes d_i(q_n).
use dmocc::ipopt::{Problem, Solver, Status};
use dmocc::mechanics::builder::{SystemBuilder, BASE};
use dmocc::mechanics::kinematics::{axis_rotation, geometry_rotation};
use dmocc::mechanics::{JointKind, Matter, Shape};
use dmocc::ocp::builder::ProblemBuilder;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::redundant::RedundantTranscription;
use dmocc::ocp::solve::SolveOptions;
use dmocc::ocp::Target;
use nalgebra::{Matrix3, Vector3};

#[test]
fn free_body_reorientation_balances_angular_momentum() {
    let mut b = SystemBuilder::new([0.0, 0.0, 0.0]);
    let body = b
        .body(
            "box",
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            Matter::Mass(1.0),
        )
        .unwrap();
    let j = b.joint("free", JointKind::Free, BASE, body);
    b.joint_points(j, [0.0, 0.0, 0.0], [0.0, 0.1, 0.0]); // the joint point is the centre of mass
    let system = b.build().unwrap();
    assert_eq!((system.dofs(), system.constraint_count()), (6, 6));
    let n = 40;
    let mut p = ProblemBuilder::new(system, 2.0, n)
        .torque_bounds(&[
            (0.0, 0.0),
            (0.0, 0.0),
            (0.0, 0.0),
            (-0.2, 0.2),
            (-0.2, 0.2),
            (-0.2, 0.2),
        ])
        .criterion("min_effort")
        .build()
        .unwrap();
    let target = axis_rotation::<f64>(&Vector3::z(), 90f64.to_radians())
        * axis_rotation::<f64>(&Vector3::x(), 30f64.to_radians());
    p.target = Target::Orientation {
        body: 0,
        rotation: target,
    };
    let mut nlp = RedundantTranscription::new(p.clone(), &default_guess(&p)).unwrap();
    let sol = Solver::new(SolveOptions::default().settings)
        .solve(&mut nlp)
        .unwrap();
    println!(
        "{} J = {:.10e} in {} iterations",
        sol.status,
        nlp.criterion_value(&sol.x),
        sol.iterations
    );
    assert_eq!(sol.status, Status::Succeeded);
    // The trajectory: q_0 fixed, q_1..q_N and tau from x.
    let nq = 12;
    let q0 = p.system.configuration_of(&[0.0; 6]);
    let q: Vec<Vec<f64>> = std::iter::once(q0)
        .chain((0..n).map(|k| sol.x[k * nq..(k + 1) * nq].to_vec()))
        .collect();
    let tau: Vec<&[f64]> = (0..n)
        .map(|k| &sol.x[n * nq + 6 * k..n * nq + 6 * k + 6])
        .collect();
    let r_end = geometry_rotation(&p.system, &q[n], 0);
    let err = (r_end - target).abs().max();
    println!("final orientation error {err:.2e}");
    assert!(err < 1e-8);
    let ld = dmocc::mechanics::MidpointLagrangian::new(&p.system, p.dt());
    let dt = p.dt();
    let l_interval = |k: usize| -> Vector3<f64> {
        let a = nalgebra::DVector::from_column_slice(&q[k]);
        let b = nalgebra::DVector::from_column_slice(&q[k + 1]);
        ld.angular_momentum(&a, &b, &Vector3::zeros())
    };
    let scale = (0..n).map(|k| l_interval(k).norm()).fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for k in 1..n {
        let axes = Matrix3::from_columns(&[
            Vector3::from_column_slice(&q[k][3..6]),
            Vector3::from_column_slice(&q[k][6..9]),
            Vector3::from_column_slice(&q[k][9..12]),
        ]);
        let impulse =
            axes * Vector3::from_column_slice(&tau[k - 1][3..6]).add_scalar(0.0) * (dt / 2.0)
                + axes * Vector3::from_column_slice(&tau[k][3..6]) * (dt / 2.0);
        worst = worst.max((l_interval(k) - l_interval(k - 1) - impulse).norm() / scale);
    }
    // Rest to rest: no angular momentum before the first and after the last torque impulse.
    println!("max |L| = {scale:.3e} N m s; largest relative defect of the angular momentum balance {worst:.2e}");
    assert!(scale > 1e-3, "the body must turn");
    assert!(worst < 1e-12, "{worst:e}");
    let n_var = nlp.num_variables();
    assert_eq!(n_var, n * (12 + 6));
}

#[test]
fn orientation_rows_vanish_exactly_at_the_target() {
    use dmocc::ocp::problem::orientation_rows;
    let mut b = SystemBuilder::new([0.0, 0.0, 0.0]);
    let body = b
        .body(
            "box",
            Shape::Box {
                size: [0.3, 0.2, 0.1],
            },
            Matter::Mass(1.0),
        )
        .unwrap();
    b.joint("free", JointKind::Free, BASE, body);
    let system = b.build().unwrap();
    let target = axis_rotation::<f64>(&(Vector3::new(1.0, 2.0, 2.0) / 3.0), 1.1);
    let c = orientation_rows(&system, 0, &target);
    let theta = |r: &Matrix3<f64>| {
        let q = system.configuration_of(&{
            let mut u = vec![0.0; 6];
            let w = Vector3::new(
                r[(2, 1)] - r[(1, 2)],
                r[(0, 2)] - r[(2, 0)],
                r[(1, 0)] - r[(0, 1)],
            ) * 0.5;
            let angle = w.norm().atan2(0.5 * (r.trace() - 1.0));
            let axis = w / w.norm();
            u[3..6].copy_from_slice((axis * angle).as_slice());
            u
        });
        &c * nalgebra::DVector::from_vec(q)
    };
    assert!(theta(&target).amax() < 1e-15);
    // A small extra turn about z shows up as about half its angle in the z row of R_t^T R.
    let off = target * axis_rotation::<f64>(&Vector3::z(), 1e-3);
    let e = theta(&off);
    assert!((e[2] - 1e-3).abs() < 1e-8, "{e:?}");
}
