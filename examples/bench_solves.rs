//! Whole solves of the index finger, one start from the default guess, for each criterion
//! and N: iterations, wall time, time per iteration, the share of the time spent in our
//! callbacks (measured in-process), the heap allocations our callbacks make, and the
//! fitted exponent of time per iteration against N (least squares in log-log).
//!
//! For min_jerk (solved in the lifted form, `dmocc::ocp::lifted_jerk`) it also prints the
//! rest-node check J_N (1 + 2/N)^5 against the continuous optimum 720 D^2 / T^5 of a
//! straight rest-to-rest tip path of length D (the N + 2 third differences make the
//! discrete optimum that of a movement of duration (N + 2) dt).
//!
//! Run: `cargo run --release --example bench_solves -- [--n 50 100 ...] [--criteria a,b]`
//! (default N = 50 100 200 400 800, the four criteria of the paper).
use dmocc::ipopt::Problem;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{solve_from, SolveOptions};
use dmocc::ocp::{OptimalControlProblem, Transcription, PAPER_CRITERIA};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts the Rust heap allocations (Ipopt's own, from C, are not seen).
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Peak resident set size of this process so far [MiB] (VmHWM), if readable.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Least-squares slope of log y against log x.
fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Heap allocations of each callback (f, grad f, g, jac g, h) on its second call, at a new
/// x (the first call at x_a warms the workspaces up, the second is at x_b).
fn callback_allocations(problem: &OptimalControlProblem, x_b: &[f64]) -> [usize; 5] {
    let guess = default_guess(problem);
    let mut nlp = Transcription::new(problem.clone(), &guess).expect("transcribes");
    let mut x_a = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x_a);
    let m = nlp.num_constraints();
    let mut grad = vec![0.0; x_a.len()];
    let mut g = vec![0.0; m];
    let mut jac = vec![0.0; nlp.jacobian_structure().len()];
    let mut hess = vec![0.0; nlp.hessian_structure().len()];
    let lambda = vec![0.5; m];
    let mut out = [0; 5];
    for x in [&x_a[..], x_b] {
        let mut count = |k: usize, f: &mut dyn FnMut()| {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            f();
            out[k] = ALLOCATIONS.load(Ordering::Relaxed) - before;
        };
        count(0, &mut || {
            nlp.objective(x, true);
        });
        count(1, &mut || {
            nlp.objective_gradient(x, false, &mut grad);
        });
        count(2, &mut || {
            nlp.constraints(x, false, &mut g);
        });
        count(3, &mut || {
            nlp.jacobian_values(x, false, &mut jac);
        });
        count(4, &mut || {
            nlp.hessian_values(x, false, 1.0, &lambda, &mut hess);
        });
    }
    out
}

/// (J_N (1 + 2/N)^5, 720 D^2 / T^5) with D the distance from the tip's start to its target.
fn jerk_formula(problem: &OptimalControlProblem, n: usize, objective: f64) -> (f64, f64) {
    let tip = dmocc::ocp::index_finger::finger_tip_point();
    let x0 = tip.position(&problem.system.configuration_of(&problem.initial.u));
    let target = nalgebra::Vector3::from(dmocc::ocp::index_finger::FINGER_TARGET);
    let d = (target - x0).norm();
    (
        objective * (1.0 + 2.0 / n as f64).powi(5),
        720.0 * d * d / problem.duration.powi(5),
    )
}

fn main() {
    let mut ns: Vec<usize> = Vec::new();
    let mut criteria: Vec<String> = PAPER_CRITERIA.iter().map(|s| s.to_string()).collect();
    let mut args = std::env::args().skip(1).peekable();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--n" => {
                while let Some(v) = args.peek().and_then(|v| v.parse().ok()) {
                    ns.push(v);
                    args.next();
                }
            }
            "--criteria" => {
                criteria = args
                    .next()
                    .expect("--criteria a,b")
                    .split(',')
                    .map(str::to_string)
                    .collect();
            }
            "--bench" => {}
            other => panic!("unknown argument {other}"),
        }
    }
    if ns.is_empty() {
        ns = vec![50, 100, 200, 400, 800];
    }
    let settings = SolveOptions::default().settings;
    println!(
        "| criterion | N | status | objective | iterations | wall [s] | per iteration [ms] | callbacks [s] | callback share | f/grad/g/jac/h calls | allocations f/grad/g/jac/h (2nd call) | peak RSS [MiB] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut fits = Vec::new();
    let mut jerk_checks = Vec::new();
    for name in &criteria {
        let mut points = Vec::new();
        for &n in &ns {
            let problem = index_finger_problem(name, n).expect("a known criterion");
            let guess = default_guess(&problem);
            let sol = solve_from(&problem, &guess, &settings, &mut |_| true).expect("solves");
            let nlp = Transcription::new(problem.clone(), &sol.trajectory).expect("same");
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            let allocations = callback_allocations(&problem, &x);
            let t = &sol.callback_times;
            let cb = t.total().as_secs_f64();
            let per_iter = sol.solve_seconds / sol.iterations.max(1) as f64;
            points.push((n as f64, per_iter));
            if name == "min_jerk" {
                jerk_checks.push((
                    n,
                    sol.status,
                    sol.objective,
                    jerk_formula(&problem, n, sol.objective),
                ));
            }
            println!(
                "| {name} | {n} | {} | {:.8e} | {} | {:.3} | {:.2} | {:.3} | {:.1} % | {}/{}/{}/{}/{} | {:?} | {:.0} |",
                sol.status,
                sol.objective,
                sol.iterations,
                sol.solve_seconds,
                1e3 * per_iter,
                cb,
                100.0 * cb / sol.solve_seconds,
                t.f.count,
                t.grad_f.count,
                t.g.count,
                t.jac_g.count,
                t.h.count,
                allocations,
                peak_rss_mib().unwrap_or(f64::NAN),
            );
        }
        if points.len() >= 2 {
            fits.push((name.clone(), loglog_slope(&points)));
        }
    }
    if !jerk_checks.is_empty() {
        println!();
        println!("| N | status | J_N | J_N (1 + 2/N)^5 | 720 D^2/T^5 | relative difference |");
        println!("|---|---|---|---|---|---|");
        for (n, status, j, (scaled, continuous)) in &jerk_checks {
            println!(
                "| {n} | {status} | {j:.9e} | {scaled:.9} | {continuous:.9} | {:+.2e} |",
                scaled / continuous - 1.0
            );
        }
    }
    println!();
    println!("| criterion | fitted exponent of time per iteration vs N |");
    println!("|---|---|");
    for (name, p) in fits {
        println!("| {name} | {p:.2} |");
    }
}
