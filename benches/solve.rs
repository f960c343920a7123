//! Whole solves of the index finger (one start, the default guess) for each criterion at
//! N = 50 and 100 (criterion's repeated sampling, 10 samples). The larger
//! N = 200, 400 and 800, the iteration counts, the callback share and the fitted exponent of the time per
//! iteration come from `cargo run --release --example bench_solves`.
//! Run: `cargo bench --bench solve`.
use criterion::{criterion_group, criterion_main, Criterion};
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::solve::{solve_from, SolveOptions};
use dmocc::ocp::PAPER_CRITERIA;
use std::hint::black_box;
use std::time::Duration;

fn solves(c: &mut Criterion) {
    let settings = SolveOptions::default().settings;
    let mut group = c.benchmark_group("solve");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(3));
    for n in [50usize, 100] {
        for name in PAPER_CRITERIA {
            let problem = index_finger_problem(name, n).expect("known criterion");
            let guess = default_guess(&problem);
            group.bench_function(format!("{name}/N={n}"), |b| {
                b.iter(|| {
                    let sol =
                        solve_from(&problem, &guess, &settings, &mut |_| true).expect("solves");
                    black_box(sol.objective)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solves);
criterion_main!(benches);
