//! The transcription's exact first and second derivatives against central differences,
//! with the Ipopt layer's derivative checker, for every criterion at random points (and
//! with u_0 free and joint springs and dampers on, so that every code path is covered).
//! The check runs on the scaled NLP (objective and rows multiplied by the factors Ipopt
//! is given), where every entry is of order one and the checker's relative error
//! |a - fd| / max(1, |fd|) is meaningful.
use dmocc::ipopt::Scaled;
mod derivative_common;
use derivative_common::{assert_exact, perturbed_start};
use dmocc::mechanics::JointSprings;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{OptimalControlProblem, Transcription, CRITERION_NAMES};

fn check(p: OptimalControlProblem, label: &str, seed: u64) {
    let guess = default_guess(&p);
    let mut nlp = Scaled::new(Transcription::new(p, &guess).unwrap());
    let x = perturbed_start(&nlp.inner, 0.3, 0.05, seed);
    assert_exact(&mut nlp, &x, 1e-5, label);
}

#[test]
fn every_criterion_has_exact_derivatives_at_random_points() {
    for (k, name) in CRITERION_NAMES.iter().enumerate() {
        let p = index_finger_problem(name, 10).unwrap();
        check(p, name, 11 + k as u64);
    }
}

#[test]
fn free_initial_configuration_and_joint_springs_have_exact_derivatives() {
    for (k, name) in ["min_kinetic_energy", "min_jerk", "min_effort"]
        .iter()
        .enumerate()
    {
        let mut p = index_finger_problem(name, 8).unwrap();
        p.initial.free = true;
        p.initial.u = vec![0.1, 0.2, 0.1];
        p.system = p
            .system
            .clone()
            .with_springs(JointSprings {
                stiffness: vec![0.02, 0.01, 0.005],
                damping: vec![1e-3, 5e-4, 2e-4],
                rest: vec![0.1, 0.3, 0.2],
            })
            .unwrap();
        check(p, &format!("{name}, u_0 free, springs"), 101 + k as u64);
    }
}
