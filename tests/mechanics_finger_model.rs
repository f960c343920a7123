//! The canonical index finger against the sanity figures of spec section 3a.
use dmocc::mechanics::kinematics::body_point;
use dmocc::mechanics::models::{fingertip, index_finger, FINGER_LENGTHS};
use dmocc::mechanics::NodalKinematics;
use nalgebra::DVector;

#[test]
fn total_mass_matches_the_spec() {
    let f = index_finger();
    assert!(
        (f.total_mass() - 2.5074e-2).abs() < 5e-7,
        "{}",
        f.total_mass()
    );
    assert_eq!(f.coordinates(), 36);
    assert_eq!(f.constraint_count(), 33);
    assert_eq!(f.dofs(), 3);
}

#[test]
fn static_gravity_torque_at_rest_matches_hand_computation() {
    // tau_i = sum over bodies moved by joint i of m_k g (y_k - y_i): moment arms along y.
    let f = index_finger();
    let [l1, l2, l3] = FINGER_LENGTHS;
    let m: Vec<f64> = f.bodies().iter().map(|b| b.mass).collect();
    let g = 9.81;
    let com = [l1 / 2.0, l1 + l2 / 2.0, l1 + l2 + l3 / 4.0];
    let joint = [0.0, l1, l1 + l2];
    let hand: Vec<f64> = (0..3)
        .map(|i| (i..3).map(|k| m[k] * g * (com[k] - joint[i])).sum())
        .collect();
    let node = NodalKinematics::new(&f, &[0.0; 3]);
    let tau = node
        .jacobian
        .tr_mul(&DVector::from_vec(f.potential_gradient()));
    for i in 0..3 {
        assert!(
            (tau[i] - hand[i]).abs() < 1e-15,
            "joint {i}: {} vs {}",
            tau[i],
            hand[i]
        );
    }
    let spec = [9.2206e-3, 1.4390e-3, 6.121e-5];
    for i in 0..3 {
        assert!(
            (tau[i] - spec[i]).abs() < 1e-4 * spec[i] + 1e-8,
            "{} vs {}",
            tau[i],
            spec[i]
        );
    }
}

#[test]
fn reduced_inertia_first_row_matches_the_spec() {
    let f = index_finger();
    let node = NodalKinematics::new(&f, &[0.0; 3]);
    let mred = f.reduced_mass(&node);
    let spec = [4.8643e-5, 1.0269e-5, 5.1945e-7];
    for i in 0..3 {
        assert!(
            (mred[(0, i)] - spec[i]).abs() < 1e-4 * spec[i],
            "{} vs {}",
            mred[(0, i)],
            spec[i]
        );
    }
}

#[test]
fn fingertip_is_at_the_summed_lengths_when_outstretched() {
    let f = index_finger();
    let q = f.configuration_of(&[0.0; 3]);
    let (k, tip) = fingertip();
    let x = body_point(&q, k, &f.point_coordinates(k, &tip));
    let l: f64 = FINGER_LENGTHS.iter().sum();
    assert!((x - nalgebra::Vector3::new(0.0, l, 0.0)).norm() < 1e-15);
    // Flexing the MCP by 90 deg points the finger up (+z): R_x(t) e_y = (0, cos t, sin t).
    let q = f.configuration_of(&[std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    let x = body_point(&q, k, &f.point_coordinates(k, &tip));
    assert!((x - nalgebra::Vector3::new(0.0, 0.0, l)).norm() < 1e-15);
}
