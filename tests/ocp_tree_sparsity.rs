//! On a tree of branches (the five-finger hand; the same hand on a universal wrist) the
//! transcription hands Ipopt the Jacobian and Hessian entries of coordinates on one root
//! path only (`MultibodySystem::coordinate_coupling`): the derivative checker finds every
//! derivative exact and no non-zero outside that pattern, for every criterion and for
//! the lifted min_jerk, and the pattern is several times smaller than the dense one.
mod derivative_common;
use derivative_common::{assert_exact, perturbed_start};
use dmocc::ipopt::{Problem, Scaled};
use dmocc::mechanics::BodyPoint;
use dmocc::nalgebra::Vector3;
use dmocc::ocp::custom::{CustomCost, NodeCost, NodeValues, Real};
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::lifted_jerk::LiftedJerk;
use dmocc::ocp::{OptimalControlProblem, Transcription};
use dmocc::scenario;

fn hand_text() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/five_finger_hand.toml"
    );
    std::fs::read_to_string(path)
        .unwrap()
        .replace("intervals = 30", "intervals = 6")
}

/// The hand with a palm on a universal wrist: every finger's joints below one shared
/// root joint, so that the wrist couples with everything and the fingers not at all.
fn wristed_hand_text() -> String {
    let text = hand_text().replace("parent = \"base\"", "parent = \"palm\"");
    let first_joint = text.find("[[joints]]").unwrap();
    let palm =
        "[[bodies]]\nname = \"palm\"\nshape = { type = \"box\", size = [0.1, 0.02, 0.08] }\n\
                density = 1100.0\n\n[[joints]]\nname = \"wrist\"\ntype = \"universal\"\n\
                parent = \"base\"\nchild = \"palm\"\naxis = [1.0, 0.0, 0.0]\n\
                second_axis = [0.0, 1.0, 0.0]\nbounds_deg = [[-20.0, 20.0], [-20.0, 20.0]]\n\n";
    format!("{}{palm}{}", &text[..first_joint], &text[first_joint..])
}

/// The hand with a palm on a spherical wrist (three rotation coordinates shared by
/// every digit) and a fixed joint carrying an extra body on the palm.
fn spherical_hand_text() -> String {
    let text = hand_text().replace("parent = \"base\"", "parent = \"palm\"");
    let first_joint = text.find("[[joints]]").unwrap();
    let palm =
        "[[bodies]]\nname = \"palm\"\nshape = { type = \"box\", size = [0.1, 0.02, 0.08] }\n\
                density = 1100.0\n\n[[bodies]]\nname = \"ring\"\n\
                shape = { type = \"cylinder\", length = 0.01, radius = 0.02 }\ndensity = 7800.0\n\n\
                [[joints]]\nname = \"wrist\"\ntype = \"spherical\"\nparent = \"base\"\n\
                child = \"palm\"\n\n[[joints]]\nname = \"ring_on_palm\"\ntype = \"fixed\"\n\
                parent = \"palm\"\nchild = \"ring\"\nparent_point = [0.03, 0.0, 0.0]\n\n";
    format!("{}{palm}{}", &text[..first_joint], &text[first_joint..])
}

fn problem(text: &str, criterion: &str) -> OptimalControlProblem {
    let text = text.replace(
        "name = \"min_torque_change\"",
        &format!("name = \"{criterion}\""),
    );
    scenario::parse(&text, "hand.toml").unwrap().problem
}

/// The derivative checker at `x_0` + noise; `tolerance` 1e-5 but for the kinetic energy,
/// whose Hessian's central differences of a gradient through Mr^{-1} carry rounding of
/// about 1.5e-5 at h = 1e-6 on the wristed hand (5e-6 at h = 3e-6, 1.2e-6 at h = 1e-5:
/// error falling as the step grows, so rounding, not a wrong entry).
fn check<P: Problem>(nlp: P, label: &str, seed: u64, tolerance: f64) -> (usize, usize) {
    let mut nlp = Scaled::new(nlp);
    let x = perturbed_start(&nlp, 0.3, 0.05, seed);
    assert_exact(&mut nlp, &x, tolerance, label);
    (
        nlp.jacobian_structure().len(),
        nlp.hessian_structure().len(),
    )
}

#[test]
fn the_coupling_pattern_is_the_root_paths_of_the_tree() {
    let hand = problem(&hand_text(), "min_effort");
    let d = hand.system.dofs();
    let coupling = hand.system.coordinate_coupling();
    // Five separate chains of three: each coordinate couples with its own digit's three.
    assert_eq!(d, 15);
    for i in 0..d {
        let row: Vec<usize> = (0..d)
            .filter(|&j| coupling.on_one_root_path(i, j))
            .collect();
        let digit = i / 3;
        assert_eq!(row, (3 * digit..3 * digit + 3).collect::<Vec<_>>(), "{i}");
        let same: Vec<usize> = (0..d).filter(|&j| coupling.same_component(i, j)).collect();
        assert_eq!(same, row, "{i}: the digits are five components");
    }
    // On the wrist the wrist's two coordinates couple with all 17, the fingers' with the
    // wrist's and their own digit's; everything is one component.
    let wristed = problem(&wristed_hand_text(), "min_effort");
    let d = wristed.system.dofs();
    let coupling = wristed.system.coordinate_coupling();
    let count = |i: usize| (0..d).filter(|&j| coupling.on_one_root_path(i, j)).count();
    let wrist = wristed
        .system
        .dof_offset(wristed.system.joints().len() - 16);
    assert_eq!(d, 17);
    assert_eq!(count(wrist), 17);
    assert_eq!(count(wrist + 1), 17);
    let fingers = (0..d).filter(|&i| count(i) == 5).count();
    assert_eq!(fingers, 15);
    assert!((0..d).all(|i| (0..d).all(|j| coupling.same_component(i, j))));
}

#[test]
fn every_criterion_has_exact_derivatives_on_the_tree_pattern() {
    for (label, text) in [("hand", hand_text()), ("wristed hand", wristed_hand_text())] {
        for (k, criterion) in ["min_effort", "min_torque_change", "min_kinetic_energy"]
            .iter()
            .enumerate()
        {
            let p = problem(&text, criterion);
            let guess = default_guess(&p);
            let nodes = p.intervals + 1;
            let d = p.system.dofs();
            let (jac, _) = check(
                Transcription::new(p, &guess).unwrap(),
                &format!("{label}, {criterion}"),
                31 + k as u64,
                if *criterion == "min_kinetic_energy" {
                    3e-5
                } else {
                    1e-5
                },
            );
            // The dynamics alone would have 3 d^2 entries per interior node if dense; the
            // whole pattern (targets, step bounds and all) stays below that.
            let dense_dynamics = 3 * d * d * (nodes - 2);
            assert!(
                jac < dense_dynamics,
                "{label}, {criterion}: {jac} Jacobian entries against {dense_dynamics} dense"
            );
        }
        let p = problem(&text, "min_jerk");
        let guess = default_guess(&p);
        check(
            LiftedJerk::new(p, &guess).unwrap(),
            &format!("{label}, lifted min_jerk"),
            41,
            1e-5,
        );
    }
}

/// f = |x_thumb - x_index|^2 at every node: a custom term coupling two digits.
#[derive(Debug)]
struct Pinch(BodyPoint, BodyPoint);

impl NodeCost for Pinch {
    fn name(&self) -> String {
        "pinch".into()
    }
    fn eval<D: Real>(&self, v: &NodeValues<'_, D>) -> D {
        let d = v.point(&self.0) - v.point(&self.1);
        d.dot(&d)
    }
}

/// A custom term keeps every entry it emits (its coupling is `All`): a cost between the
/// thumb's and the index finger's tips couples two digits, and the checker finds no
/// non-zero outside the pattern and one entry per coupled pair at least.
/// A spherical wrist (rotation-vector coordinates) and a fixed joint: still exact and
/// nothing outside the pattern.
#[test]
fn a_spherical_wrist_and_a_fixed_joint_keep_exact_derivatives_on_the_pattern() {
    let text = spherical_hand_text();
    for (k, criterion) in ["min_effort", "min_torque_change"].iter().enumerate() {
        let p = problem(&text, criterion);
        assert_eq!(p.system.dofs(), 18);
        let guess = default_guess(&p);
        check(
            Transcription::new(p, &guess).unwrap(),
            &format!("spherical wrist, {criterion}"),
            61 + k as u64,
            1e-5,
        );
    }
    let p = problem(&text, "min_jerk");
    let guess = default_guess(&p);
    check(
        LiftedJerk::new(p, &guess).unwrap(),
        "spherical wrist, lifted min_jerk",
        71,
        1e-5,
    );
}

#[test]
fn a_custom_term_across_branches_keeps_its_couplings() {
    let mut p = problem(&hand_text(), "min_torque_change");
    let tip = |name: &str| {
        let b = p.system.body_index(name).unwrap();
        BodyPoint::new(&p.system, b, &Vector3::new(0.0, 0.015, 0.0))
    };
    let pinch = Pinch(tip("thumb_distal"), tip("index_distal"));
    p.criterion
        .terms
        .push((10.0, std::sync::Arc::new(CustomCost::sum(pinch))));
    let guess = default_guess(&p);
    let (_, hessian) = check(
        Transcription::new(p.clone(), &guess).unwrap(),
        "hand + pinch",
        51,
        1e-5,
    );
    let plain = problem(&hand_text(), "min_torque_change");
    let guess = default_guess(&plain);
    let (_, plain_hessian) = check(Transcription::new(plain, &guess).unwrap(), "hand", 52, 1e-5);
    // thumb x index coordinates (3 x 3) at each free node, lower triangle: 9 new entries.
    assert!(
        hessian >= plain_hessian + 9 * (p.intervals - 1),
        "{hessian} vs {plain_hessian}"
    );
}
