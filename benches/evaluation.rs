//! Per-evaluation cost of the constraint Jacobian and the Hessian of the Lagrangian of the
//! index-finger NLP at N = 50 and N = 800, for each criterion, at the default guess.
//! Throughput is in nodes (N + 1 per evaluation): criterion's `elem/s` inverted is the
//! time per node. Each Jacobian and Hessian call is at a new x, so it includes the
//! iterate's nodal kinematics, which `iterate/N=..` measures alone. Run: `cargo bench --bench evaluation`.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dmocc::ipopt::Problem;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{Transcription, PAPER_CRITERIA};
use std::hint::black_box;
use std::time::Duration;

fn evaluation(c: &mut Criterion) {
    let mut group = c.benchmark_group("evaluation");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for n in [50usize, 800] {
        for name in PAPER_CRITERIA {
            let problem = index_finger_problem(name, n).expect("known criterion");
            let guess = default_guess(&problem);
            let mut nlp = Transcription::new(problem, &guess).expect("transcribes");
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            // Two points, alternated, so that every call sees a new x (no cached iterate).
            let mut y = x.clone();
            y.iter_mut().for_each(|v| *v *= 1.0 + 1e-9);
            let points = [x, y];
            let m = nlp.num_constraints();
            let lambda = vec![0.5; m];
            let mut jac = vec![0.0; nlp.jacobian_structure().len()];
            let mut hess = vec![0.0; nlp.hessian_structure().len()];
            group.throughput(Throughput::Elements(n as u64 + 1));
            if name == PAPER_CRITERIA[0] {
                // The per-x part that every callback shares: q_n, DF, D^2F at every node.
                group.bench_function(format!("iterate/N={n}"), |b| {
                    b.iter(|| black_box(nlp.iterate(&points[0])))
                });
                let mut k = 0;
                group.bench_function(format!("jacobian/N={n}"), |b| {
                    b.iter(|| {
                        k ^= 1;
                        black_box(nlp.jacobian_values(&points[k], true, &mut jac))
                    })
                });
            }
            let mut k = 0;
            group.bench_function(format!("hessian/{name}/N={n}"), |b| {
                b.iter(|| {
                    k ^= 1;
                    black_box(nlp.hessian_values(&points[k], true, 1.0, &lambda, &mut hess))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
