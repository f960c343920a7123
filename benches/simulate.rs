//! Forward simulation of the index finger with the reduced midpoint variational integrator:
//! steps per second (criterion's `elem/s`), 1000 steps at dt = 0.01 s under constant
//! torques. Run: `cargo bench --bench simulate`.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dmocc::mechanics::models::index_finger;
use dmocc::mechanics::{simulate, NewtonSettings};
use std::hint::black_box;
use std::time::Duration;

fn forward(c: &mut Criterion) {
    let system = index_finger();
    let steps = 1000;
    let torques = vec![vec![0.004, 0.001, 0.0001]; steps];
    let settings = NewtonSettings::default();
    let mut group = c.benchmark_group("simulate");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(steps as u64));
    group.bench_function("index_finger/1000_steps", |b| {
        b.iter(|| {
            black_box(
                simulate(&system, 0.01, &[0.0; 3], &[0.0; 3], &torques, &settings)
                    .expect("simulates"),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, forward);
criterion_main!(benches);
