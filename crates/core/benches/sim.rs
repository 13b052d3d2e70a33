//! Benchmarks of the core: one full paper-3 run (5 s at dt = 1e-4, 50,000 RK4 steps, 200,000
//! closed-loop evaluations) and one closed-loop evaluation.
//!
//! `cargo bench -p impedance-core --bench sim`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use impedance_core::sim::ClosedLoop;
use impedance_core::{simulate, Params, Scenario};

fn full_run(c: &mut Criterion) {
    let p = Params::preset(Scenario::Paper3);
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(15));
    g.bench_function("paper-3 full run (5 s, dt 1e-4)", |b| {
        b.iter(|| simulate(black_box(&p)).unwrap())
    });
    g.finish();
}

fn one_eval(c: &mut Criterion) {
    let p = Params::preset(Scenario::Paper3);
    let lp = ClosedLoop::new(&p);
    let s = lp.initial_state().unwrap();
    let mut g = c.benchmark_group("closed loop");
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    g.bench_function("eval (paper-3, t = 0.1)", |b| {
        b.iter(|| lp.eval(black_box(0.1), black_box(&s)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, full_run, one_eval);
criterion_main!(benches);
