//! Forward simulation of the index finger with the reduced midpoint variational integrator:
//! steps per second (criterion's `elem/s`), 1000 steps of dt = 0.01 s of the unforced
//! finger swinging under gravity, released at rest 0.4 / 0.3 / 0.2 rad from the hanging
//! equilibrium (the pose of tests/mechanics_energy.rs). Run: `cargo bench --bench simulate`.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dmocc::mechanics::models::index_finger;
use dmocc::mechanics::{simulate, NewtonSettings};
use std::hint::black_box;
use std::time::Duration;

fn forward(c: &mut Criterion) {
    let system = index_finger();
    let steps = 1000;
    let torques = vec![vec![0.0; 3]; steps];
    let settings = NewtonSettings::default();
    let u0 = [-std::f64::consts::FRAC_PI_2 + 0.4, 0.3, 0.2];
    let mut group = c.benchmark_group("simulate");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(steps as u64));
    group.bench_function("index_finger/1000_steps", |b| {
        b.iter(|| {
            black_box(
                simulate(&system, 0.01, &u0, &[0.0; 3], &torques, &settings).expect("simulates"),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, forward);
criterion_main!(benches);
