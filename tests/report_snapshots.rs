//! Snapshot kinematics: the planar chain matches an independent forward-kinematics formula,
//! and for a solved finger the end of the last segment is the solution's fingertip.
use dmocc::ocp::checks::residuals;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::solve::{solve, SolveOptions};
use dmocc::ocp::Transcription;
use dmocc::report::figures::{joint_positions, snapshot_nodes, FINGER_SEGMENT_LENGTHS};
use dmocc::report::SolutionFile;

#[test]
fn the_chain_matches_forward_kinematics() {
    let [l1, l2, l3] = FINGER_SEGMENT_LENGTHS;
    for (a, b, g) in [(0.0, 0.0, 0.0), (0.3, 1.2, 0.7), (-0.7, 1.7, 1.2)] {
        let p = joint_positions(&[a, b, g], &FINGER_SEGMENT_LENGTHS);
        assert_eq!(p.len(), 4);
        assert_eq!(p[0], (0.0, 0.0));
        let tip_y = l1 * f64::cos(a) + l2 * f64::cos(a + b) + l3 * f64::cos(a + b + g);
        let tip_z = l1 * f64::sin(a) + l2 * f64::sin(a + b) + l3 * f64::sin(a + b + g);
        assert!((p[3].0 - tip_y).abs() < 1e-15 && (p[3].1 - tip_z).abs() < 1e-15);
        let pip = (l1 * a.cos(), l1 * a.sin());
        assert!((p[1].0 - pip.0).abs() < 1e-15 && (p[1].1 - pip.1).abs() < 1e-15);
    }
    let out = joint_positions(&[0.0; 3], &FINGER_SEGMENT_LENGTHS);
    assert!(
        (out[3].0 - 0.0922).abs() < 1e-15,
        "outstretched finger along +y"
    );
}

#[test]
fn snapshot_nodes_are_the_nearest() {
    let t: Vec<f64> = (0..=50).map(|k| k as f64 * 0.02).collect();
    assert_eq!(snapshot_nodes(&t), Some([0, 17, 33, 50]));
    let t: Vec<f64> = (0..=30).map(|k| k as f64 / 30.0).collect();
    assert_eq!(snapshot_nodes(&t), Some([0, 10, 20, 30]));
    assert_eq!(snapshot_nodes(&[]), None);
}

#[test]
fn the_last_segment_ends_at_the_solved_tip() {
    let p = index_finger_problem("min_kinetic_energy", 20).unwrap();
    let s = solve(&p, None, &SolveOptions::default(), &mut |_, _| true).unwrap();
    let nlp = Transcription::new(p.clone(), &s.trajectory).unwrap();
    let r = residuals(&nlp, &s.trajectory);
    let joints = ["alpha", "beta", "gamma"].map(String::from).to_vec();
    let file = SolutionFile::new("index_finger", &p, &s, &joints, r);
    assert_eq!(file.tip.len(), 21);
    let mut moved = 0.0f64;
    for (u, tip) in file.u.iter().zip(&file.tip) {
        let end = *joint_positions(u, &FINGER_SEGMENT_LENGTHS).last().unwrap();
        assert!(tip[0].abs() < 1e-15, "planar finger: x = {}", tip[0]);
        assert!((end.0 - tip[1]).abs() < 1e-12, "y: {} vs {}", end.0, tip[1]);
        assert!((end.1 - tip[2]).abs() < 1e-12, "z: {} vs {}", end.1, tip[2]);
        moved = moved.max((tip[1] - file.tip[0][1]).abs());
    }
    assert!(moved > 0.01, "the finger moves");
    let last = file.tip.last().unwrap();
    assert!((last[1] - 0.049).abs() < 1e-6 && (last[2] - 0.04).abs() < 1e-6);
}
