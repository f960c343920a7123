//! The cost of each Ipopt callback of the index finger's reduced NLP at the default guess,
//! each call at a new x (two points alternated): the best of REPS rounds of 5 calls, in
//! microseconds. The objective's column includes building the iterate (q_n, DF, D^2F at
//! every node); the other columns are the callback alone, the objective's cost subtracted.
//!
//! Run: `cargo run --release --example bench_callbacks` (N = 50 and 400, the four
//! criteria). Environment: `NS="50 400"`, `CRIT=min_effort` (one criterion), `REPS=7`.
//!
//! Instruction counts, which do not depend on the machine's load: with `REPS=1` each
//! callback runs 5 times (the objective 25 times), so under callgrind
//! `REPS=1 NS=400 CRIT=min_effort valgrind --tool=callgrind --callgrind-out-file=cg.out
//! target/release/examples/bench_callbacks` and `callgrind_annotate --inclusive=yes cg.out
//! | grep 'Problem>::'` give the instructions of 5 (25) calls of each callback.
use dmocc::ipopt::Problem;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{Transcription, PAPER_CRITERIA};
use std::time::Instant;

/// The best time of `reps` rounds of 5 calls of `f` [us per call].
fn best(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        for _ in 0..5 {
            f();
        }
        b = b.min(t.elapsed().as_secs_f64() / 5.0);
    }
    b * 1e6
}

fn env_or(name: &str, default: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| default.to_string())
}

fn main() {
    let reps: usize = env_or("REPS", "7").parse().expect("REPS: a count");
    let ns: Vec<usize> = env_or("NS", "50 400")
        .split_whitespace()
        .map(|v| v.parse().expect("NS: interval counts"))
        .collect();
    let only = std::env::var("CRIT").ok();
    println!("| criterion | N | f + iterate [us] | grad f | g | jac g | h |");
    println!("|---|---|---|---|---|---|---|");
    for &n in &ns {
        for name in PAPER_CRITERIA {
            if only.as_deref().is_some_and(|c| c != name) {
                continue;
            }
            let problem = index_finger_problem(name, n).expect("a paper criterion");
            let guess = default_guess(&problem);
            let mut nlp = Transcription::new(problem, &guess).expect("transcribes");
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            let mut y = x.clone();
            y.iter_mut().for_each(|v| *v *= 1.0 + 1e-9);
            let points = [x, y];
            let m = nlp.num_constraints();
            let lambda = vec![0.5; m];
            let (mut g, mut grad) = (vec![0.0; m], vec![0.0; nlp.num_variables()]);
            let mut jac = vec![0.0; nlp.jacobian_structure().len()];
            let mut hess = vec![0.0; nlp.hessian_structure().len()];
            let mut k = 0;
            let mut next = || {
                k ^= 1;
                k
            };
            let f = best(reps, || {
                nlp.objective(&points[next()], true);
            });
            let mut after_f = |call: &mut dyn FnMut(&mut Transcription, &[f64])| {
                best(reps, || {
                    let x = &points[next()];
                    nlp.objective(x, true);
                    call(&mut nlp, x);
                }) - f
            };
            let gr = after_f(&mut |p, x| {
                p.objective_gradient(x, false, &mut grad);
            });
            let gg = after_f(&mut |p, x| {
                p.constraints(x, false, &mut g);
            });
            let jj = after_f(&mut |p, x| {
                p.jacobian_values(x, false, &mut jac);
            });
            let hh = after_f(&mut |p, x| {
                p.hessian_values(x, false, 1.0, &lambda, &mut hess);
            });
            println!("| {name} | {n} | {f:.1} | {gr:.1} | {gg:.1} | {jj:.1} | {hh:.1} |");
        }
    }
}
