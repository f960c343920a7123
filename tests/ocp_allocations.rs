//! The per-x work of the reduced transcription reuses its storage: an iterate moved to a
//! new x in place equals one built afresh, the in-place evaluations of the reduced
//! dynamics equal whole-matrix evaluations of their formulas (to the bit, with storage
//! reused across models of different sizes), and all five callbacks of the torque
//! criteria allocate nothing at a new x once they have run once. Heap allocations are
//! counted by a counting global allocator in this test binary.
use dmocc::ipopt::Problem;
use dmocc::mechanics::{Neighbourhood, ReducedDynamics, ReducedTerm};
use dmocc::nalgebra::{DMatrix, DVector};
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{Iterate, OptimalControlProblem, Transcription};
use dmocc::scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of the thread that switched counting on.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // try_with: the thread-locals may be gone while a thread shuts down.
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

/// The start x_a of a problem's NLP and a second point x_b that moves every variable.
fn two_points(nlp: &Transcription) -> (Vec<f64>, Vec<f64>) {
    let mut xa = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut xa);
    let xb = xa
        .iter()
        .enumerate()
        .map(|(i, v)| v + 1e-3 * ((i % 7) as f64 - 3.0))
        .collect();
    (xa, xb)
}

/// The five-finger hand with a spring and a damper on every joint.
fn sprung_hand() -> OptimalControlProblem {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/five_finger_hand.toml"
    );
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("intervals = 30", "intervals = 6")
        .replace(
            "type = \"revolute\"",
            "type = \"revolute\"\nstiffness = 0.05\ndamping = 0.002\nrest_deg = 10.0",
        );
    let problem = scenario::parse(&text, "sprung_hand.toml").unwrap().problem;
    assert!(problem.system.springs().is_some(), "the hand has springs");
    problem
}

fn hand(criterion: &str, spherical_wrist: bool) -> OptimalControlProblem {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/five_finger_hand.toml"
    );
    let mut text = std::fs::read_to_string(path)
        .unwrap()
        .replace("intervals = 30", "intervals = 6")
        .replace(
            "name = \"min_torque_change\"",
            &format!("name = \"{criterion}\""),
        );
    if spherical_wrist {
        text = text.replace("parent = \"base\"", "parent = \"palm\"");
        let first_joint = text.find("[[joints]]").unwrap();
        let palm =
            "[[bodies]]\nname = \"palm\"\nshape = { type = \"box\", size = [0.1, 0.02, 0.08] }\n\
                    density = 1100.0\n\n[[joints]]\nname = \"wrist\"\ntype = \"spherical\"\n\
                    parent = \"base\"\nchild = \"palm\"\n\n";
        text = format!("{}{palm}{}", &text[..first_joint], &text[first_joint..]);
    }
    scenario::parse(&text, "hand.toml").unwrap().problem
}

/// The finger, the five-finger hand (world-axis derivatives) and the hand on a spherical
/// wrist (hyper-dual derivatives), under min_effort on short grids.
fn three_models() -> [(&'static str, OptimalControlProblem); 3] {
    [
        (
            "index finger",
            index_finger_problem("min_effort", 8).unwrap(),
        ),
        ("five-finger hand", hand("min_effort", false)),
        ("hand on a spherical wrist", hand("min_effort", true)),
    ]
}

fn assert_same_iterate(a: &Iterate, b: &Iterate, label: &str) {
    assert_eq!(a.u, b.u, "{label}: u");
    assert_eq!(a.tau, b.tau, "{label}: tau");
    for (n, (na, nb)) in a.nodes.iter().zip(&b.nodes).enumerate() {
        assert_eq!(na.q, nb.q, "{label}: q at node {n}");
        assert_eq!(na.jacobian, nb.jacobian, "{label}: DF at node {n}");
        assert_eq!(na.hessian(), nb.hessian(), "{label}: D2F at node {n}");
    }
}

#[test]
fn an_iterate_moved_in_place_equals_one_built_afresh() {
    let cases = three_models();
    for (label, problem) in cases {
        let nlp = Transcription::new(problem.clone(), &default_guess(&problem)).unwrap();
        let (xa, xb) = two_points(&nlp);
        let mut moved = nlp.iterate(&xa);
        moved.update_from_x(&problem, nlp.layout(), &xb);
        assert_same_iterate(&moved, &nlp.iterate(&xb), label);
        assert_ne!(
            nlp.iterate(&xa).nodes[3].q,
            moved.nodes[3].q,
            "{label}: the two points differ"
        );
    }
}

/// e_n by whole-vector operations: P_n^T (beta grad V + sum_z alpha_z M q_{n+z}) plus
/// the spring, damper and torque terms (the reference for the in-place evaluation).
fn reference_value(dy: &ReducedDynamics, term: &ReducedTerm, at: &Neighbourhood) -> DVector<f64> {
    let mut y = &dy.potential_gradient * term.gravity;
    for &(z, alpha) in &term.mass {
        y += at.node(z).q.component_mul(&dy.mass) * alpha;
    }
    let mut value = at.node(0).jacobian.tr_mul(&y);
    for &(z, kappa) in &term.spring {
        value += DVector::from_column_slice(at.u(z)).component_mul(&dy.stiffness) * kappa;
    }
    value += dy.rest.component_mul(&dy.stiffness) * term.spring_rest;
    for &(z, c) in &term.damper {
        value += DVector::from_column_slice(at.u(z)).component_mul(&dy.damping) * c;
    }
    for &(z, b) in &term.torque {
        value += DVector::from_column_slice(at.tau(z)) * b;
    }
    value
}

/// de_n/du_{n+z} by whole-matrix operations: D^2F_n[y] + alpha_0 P_n^T M P_n at z = 0,
/// alpha_z P_n^T M P_{n+z} otherwise, plus kappa_z K + c_z C.
fn reference_block(
    dy: &ReducedDynamics,
    term: &ReducedTerm,
    at: &Neighbourhood,
    z: isize,
) -> DMatrix<f64> {
    let own = at.node(0);
    let mut y = &dy.potential_gradient * term.gravity;
    for &(zz, alpha) in &term.mass {
        y += at.node(zz).q.component_mul(&dy.mass) * alpha;
    }
    let d = own.dofs();
    let mut block = if z == 0 {
        own.hessian_contracted(&y)
    } else {
        DMatrix::zeros(d, d)
    };
    for &(zz, alpha) in &term.mass {
        if zz == z {
            block += own.mass_product(at.node(z), &dy.mass) * alpha;
        }
    }
    for (list, diagonal) in [(&term.spring, &dy.stiffness), (&term.damper, &dy.damping)] {
        for &(zz, c) in list {
            if zz == z {
                block += DMatrix::from_diagonal(diagonal) * c;
            }
        }
    }
    block
}

/// The Hessian blocks of mu . e_n by whole-matrix operations (the formulas of
/// `ReducedDynamics::hessian`'s documentation), in its order.
fn reference_hessian(
    dy: &ReducedDynamics,
    problem: &OptimalControlProblem,
    term: &ReducedTerm,
    at: &Neighbourhood,
    mu: &DVector<f64>,
) -> Vec<((isize, isize), DMatrix<f64>)> {
    let own = at.node(0);
    let mut y = &dy.potential_gradient * term.gravity;
    for &(z, alpha) in &term.mass {
        y += at.node(z).q.component_mul(&dy.mass) * alpha;
    }
    let ms = (&own.jacobian * mu).component_mul(&dy.mass);
    let mut centre = own.third_contracted(&problem.system, at.u(0), mu, &y);
    for &(z, alpha) in &term.mass {
        if z == 0 {
            let cross = own.hessian_times_mass_product(mu, own, &dy.mass);
            centre += (&cross + cross.transpose()) * alpha + own.hessian_contracted(&ms) * alpha;
        }
    }
    let mut blocks = vec![((0, 0), centre)];
    for &(z, alpha) in term.mass.iter().filter(|m| m.0 != 0) {
        let mixed = own.hessian_times_mass_product(mu, at.node(z), &dy.mass) * alpha;
        if z < 0 {
            blocks.push(((z, 0), mixed.transpose()));
        } else {
            blocks.push(((0, z), mixed));
        }
        blocks.push(((z, z), at.node(z).hessian_contracted(&ms) * alpha));
    }
    blocks
}

#[test]
fn in_place_dynamics_evaluations_equal_whole_matrix_ones_to_the_bit() {
    let mut cases = three_models().to_vec();
    cases.push(("hand with joint springs and dampers", sprung_hand()));
    // One set of storage for every model, so that it is reused across sizes.
    let mut blocks: [DMatrix<f64>; 3] = std::array::from_fn(|_| DMatrix::zeros(0, 0));
    let mut hessian = Vec::new();
    for (label, problem) in cases {
        let nlp = Transcription::new(problem.clone(), &default_guess(&problem)).unwrap();
        let (_, xb) = two_points(&nlp);
        let it = nlp.iterate(&xb);
        let dynamics = ReducedDynamics::new(&problem.system);
        let dt = problem.dt();
        let d = problem.system.dofs();
        let terms = [
            (ReducedTerm::discrete_euler_lagrange(dt), 3),
            (ReducedTerm::left_momentum(dt), 0),
            (ReducedTerm::right_momentum(dt), it.intervals()),
        ];
        for (term, n) in &terms {
            let at = it.around(*n, term);
            let mut value = vec![0.0; d];
            dynamics.value_into(term, &at, &mut value);
            let reference = reference_value(&dynamics, term, &at);
            assert_eq!(value, reference.as_slice(), "{label}: e_n");
            dynamics.du_blocks_into(term, &at, &mut blocks);
            for z in term.node_offsets() {
                assert_eq!(
                    blocks[(z + 1) as usize],
                    reference_block(&dynamics, term, &at, z),
                    "{label}: de/du at z = {z}"
                );
            }
            let mu = DVector::from_fn(d, |i, _| 0.3 + 0.1 * i as f64);
            let k = dynamics.hessian_into(&problem.system, term, &at, &mu, &mut hessian);
            assert_eq!(
                &hessian[..k],
                &reference_hessian(&dynamics, &problem, term, &at, &mu)[..],
                "{label}: Hessian blocks"
            );
        }
    }
}

#[test]
fn all_callbacks_allocate_nothing_at_a_new_x() {
    let cases = [
        (
            "index finger",
            index_finger_problem("min_effort", 50).unwrap(),
        ),
        (
            "index finger",
            index_finger_problem("min_torque_change", 50).unwrap(),
        ),
        ("five-finger hand", hand("min_torque_change", false)),
    ];
    for (label, problem) in cases {
        let name = problem.criterion.name();
        let mut nlp = Transcription::new(problem.clone(), &default_guess(&problem)).unwrap();
        let (xa, xb) = two_points(&nlp);
        let mut g = vec![0.0; nlp.num_constraints()];
        let mut grad = vec![0.0; nlp.num_variables()];
        let mut jac = vec![0.0; nlp.jacobian_structure().len()];
        let mut hess = vec![0.0; nlp.hessian_structure().len()];
        let lambda = vec![0.5; g.len()];
        // The first evaluation fills the storage; every later one, at a new x, reuses it.
        nlp.objective(&xa, true).unwrap();
        nlp.constraints(&xa, false, &mut g);
        nlp.objective_gradient(&xa, false, &mut grad);
        nlp.jacobian_values(&xa, false, &mut jac);
        nlp.hessian_values(&xa, false, 1.0, &lambda, &mut hess);
        let mut value = 0.0;
        let count = allocations(|| {
            value = nlp.objective(&xb, true).unwrap();
            nlp.constraints(&xb, false, &mut g);
            nlp.objective_gradient(&xb, false, &mut grad);
        });
        assert_eq!(count, 0, "{label} {name}: allocations in f, g, grad f");
        let count = allocations(|| {
            nlp.jacobian_values(&xa, true, &mut jac);
            nlp.hessian_values(&xb, true, 1.0, &lambda, &mut hess);
        });
        assert_eq!(
            count, 0,
            "{label} {name}: allocations in the Jacobian and Hessian"
        );
        // The callbacks worked at x_b: the same numbers as a transcription that never saw x_a.
        let mut fresh = Transcription::new(problem.clone(), &default_guess(&problem)).unwrap();
        let mut g_fresh = vec![0.0; g.len()];
        assert_eq!(
            fresh.objective(&xb, true).unwrap(),
            value,
            "{label} {name}: f"
        );
        fresh.constraints(&xb, false, &mut g_fresh);
        assert_eq!(g, g_fresh, "{label} {name}: g");
    }
}
