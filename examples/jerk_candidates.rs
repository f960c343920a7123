//! Measures candidate formulations of the finger's min_jerk on fine grids: status,
//! iterations, the inf_du floor, restoration iterations, regularisation, and the jerk part
//! of the objective against the continuous optimum 720 D^2 / T^5 scaled by (1 + 2/N)^5.
//!
//! Run: `cargo run --release --example jerk_candidates -- [--n 50 400] [--tol 1e-8]
//! [--candidates plain,effort:1e-6,...]`.
use dmocc::ocp::criteria::{criterion_by_name, Context, Criterion};
use dmocc::ocp::index_finger::{finger_tip_point, index_finger_problem, FINGER_TARGET};
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{solve_from, SolveOptions};
use std::sync::Arc;

fn main() {
    let mut ns = Vec::new();
    let mut tol = 1e-8;
    let mut trace = 0usize;
    let mut polish: Option<f64> = None;
    let mut extra: Vec<(String, String)> = Vec::new();
    let mut cands = vec!["plain".to_string()];
    let mut args = std::env::args().skip(1).peekable();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--n" => {
                while let Some(v) = args.peek().and_then(|v| v.parse().ok()) {
                    ns.push(v);
                    args.next();
                }
            }
            "--tol" => tol = args.next().unwrap().parse().unwrap(),
            "--opt" => {
                let kv = args.next().unwrap();
                let (k, v) = kv.split_once('=').unwrap();
                extra.push((k.to_string(), v.to_string()));
            }
            "--polish" => polish = Some(args.next().unwrap().parse().unwrap()),
            "--trace" => trace = args.next().unwrap().parse().unwrap(),
            "--candidates" => {
                cands = args
                    .next()
                    .unwrap()
                    .split(',')
                    .map(str::to_string)
                    .collect()
            }
            "--bench" => {}
            o => panic!("unknown {o}"),
        }
    }
    if ns.is_empty() {
        ns = vec![50, 100, 200, 400];
    }
    let tip = finger_tip_point();
    let system = dmocc::mechanics::models::index_finger();
    let x0 = tip.position(system.configuration_of(&[0.0; 3]).as_slice());
    let dist = (nalgebra::Vector3::from(FINGER_TARGET) - x0).norm();
    let continuous = 720.0 * dist * dist;
    let mut settings = SolveOptions::default().settings;
    settings.tol = tol;
    for (k, v) in extra {
        settings = if let Ok(f) = v.parse::<f64>() {
            if v.contains('.') || v.contains('e') {
                settings.with_option(k, f)
            } else {
                settings.with_option(k, v.parse::<i32>().unwrap())
            }
        } else {
            settings.with_option(k, v.as_str())
        };
    }
    println!("| candidate | N | status | iterations | restoration | J_jerk (1+2/N)^5 | rel. to 720 D^2/T^5 | min inf_du | max reg. |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for c in &cands {
        for &n in &ns {
            let mut p = index_finger_problem("min_jerk", n).unwrap();
            let jerk = criterion_by_name("min_jerk", Some(&tip)).unwrap();
            if let Some(name) = c.strip_prefix("only=") {
                p.criterion = Criterion::single(criterion_by_name(name, Some(&tip)).unwrap());
            } else if let Some((name, eps)) = c.split_once(':') {
                let eps: f64 = eps.parse().unwrap();
                let term = criterion_by_name(name, Some(&tip)).unwrap();
                let guess = default_guess(&p);
                let dynamics = dmocc::mechanics::ReducedDynamics::new(&p.system);
                let ctx = Context {
                    system: &p.system,
                    dynamics: &dynamics,
                };
                let one = |t: &Arc<dyn dmocc::ocp::criteria::CostTerm>| t.value(&ctx, &guess);
                let w = eps * one(&jerk) / one(&term).max(1e-300);
                p.criterion = Criterion {
                    terms: vec![(1.0, jerk.clone()), (w, term)],
                };
            }
            let mut guess = default_guess(&p);
            let t = std::time::Instant::now();
            let mut sol =
                solve_from(&p, &guess, &settings, &mut |r| {
                    if trace > 0 && r.iteration % trace == 0 {
                        eprintln!(
                        "  it {:4} f {:.6e} pr {:.1e} du {:.1e} mu {:.1e} reg {:.1e} a_pr {:.1e}{}",
                        r.iteration, r.objective, r.inf_pr, r.inf_du, r.mu, r.regularization,
                        r.alpha_pr, if r.restoration { " R" } else { "" }
                    );
                    }
                    true
                })
                .unwrap();
            if let Some(mu) = polish {
                println!("  stage 1: {} in {} iterations", sol.status, sol.iterations);
                let first = sol.iterations;
                guess = sol.trajectory.clone();
                let mut plain = p.clone();
                plain.criterion = Criterion::single(jerk.clone());
                let s2 = settings.clone().with_option("mu_init", mu);
                sol = solve_from(&plain, &guess, &s2, &mut |_| true).unwrap();
                println!("  stage 2: {} in {} iterations", sol.status, sol.iterations);
                sol.iterations += first;
            }
            let dynamics = dmocc::mechanics::ReducedDynamics::new(&p.system);
            let ctx = Context {
                system: &p.system,
                dynamics: &dynamics,
            };
            let j = jerk.value(&ctx, &sol.trajectory);
            let scaled = j * (1.0 + 2.0 / n as f64).powi(5);
            let restoration = sol.history.iter().filter(|r| r.restoration).count();
            let min_du = sol
                .history
                .iter()
                .map(|r| r.inf_du)
                .fold(f64::INFINITY, f64::min);
            let reg = sol
                .history
                .iter()
                .map(|r| r.regularization)
                .fold(0.0, f64::max);
            println!(
                "| {c} | {n} | {} | {} | {restoration} | {scaled:.9} | {:+.2e} | {min_du:.1e} | {reg:.1e} |  ({:.1} s)",
                sol.status,
                sol.iterations,
                scaled / continuous - 1.0,
                t.elapsed().as_secs_f64()
            );
        }
    }
}
