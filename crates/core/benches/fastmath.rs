//! `fastmath` against `libm` on the hot loop's own arguments: the joint angles, the trajectory
//! phase `w t`, the friction arguments `qd / v_s` and the decay exponents `-beta t` recorded in the
//! paper-1 and paper-3 runs, then wider random ranges (angles in [-10, 10], `w t` up to 1000 * 600,
//! `-beta t` down to -6e4, tanh over +-10^[-3, 3]). Each benchmark maps a whole array;
//! criterion reports the time per element. `mix` is one closed-loop evaluation's worth of calls
//! (three sincos, two tanh, one exp) per recorded sample.
//!
//! `cargo bench -p impedance-core --bench fastmath` (about a minute)

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use impedance_core::{fastmath, simulate, Params, Scenario};

/// The arguments of one run: angles (both joints), phases, friction arguments, decay exponents.
struct Args {
    q: Vec<f64>,
    wt: Vec<f64>,
    friction: Vec<f64>,
    decay: Vec<f64>,
}

fn run_args(s: Scenario) -> Args {
    let p = Params::preset(s);
    let run = simulate(&p).expect("preset runs");
    let smp = &run.samples;
    Args {
        q: smp.iter().flat_map(|x| x.q).collect(),
        wt: smp.iter().map(|x| p.trajectory.frequency * x.t).collect(),
        friction: smp
            .iter()
            .flat_map(|x| x.qd.map(|v| v / p.plant.coulomb_smoothing))
            .collect(),
        decay: smp.iter().map(|x| -p.controller.beta * x.t).collect(),
    }
}

/// SplitMix64 in [0, 1).
fn uniform(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        })
        .collect()
}

fn sum_sincos(xs: &[f64], f: fn(f64) -> (f64, f64)) -> f64 {
    xs.iter().fold(0.0, |acc, &x| {
        let (s, c) = f(black_box(x));
        acc + s + c
    })
}

fn sum(xs: &[f64], f: fn(f64) -> f64) -> f64 {
    xs.iter().fold(0.0, |acc, &x| acc + f(black_box(x)))
}

fn group<'a>(
    c: &'a mut Criterion,
    name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group(name);
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g
}

fn benches(c: &mut Criterion) {
    let p1 = run_args(Scenario::Paper1);
    let p3 = run_args(Scenario::Paper3);
    let n = 10_000;
    let (u, v) = (uniform(n, 1), uniform(n, 2));
    let wide_wt: Vec<f64> = u
        .iter()
        .zip(&v)
        .map(|(a, b)| 1000.0 * a * 600.0 * b)
        .collect();
    let wide_decay: Vec<f64> = u
        .iter()
        .zip(&v)
        .map(|(a, b)| -100.0 * a * 600.0 * b)
        .collect();
    // tanh over all its methods: +-10^[-3, 3] (a third each small/mid, plain, saturated).
    let wide_friction: Vec<f64> = u
        .iter()
        .zip(&v)
        .map(|(a, b)| libm::copysign(libm::pow(10.0, 6.0 * b - 3.0), a - 0.5))
        .collect();
    let wide_angles: Vec<f64> = u.iter().map(|a| 20.0 * a - 10.0).collect();

    let sincos_sets: [(&str, &[f64]); 5] = [
        ("q paper-1", &p1.q),
        ("q paper-3", &p3.q),
        ("w t paper-3", &p3.wt),
        ("angles [-10, 10] random", &wide_angles),
        ("w t <= 6e5 random", &wide_wt),
    ];
    let mut g = group(c, "sincos");
    for (name, xs) in sincos_sets {
        g.throughput(Throughput::Elements(xs.len() as u64));
        g.bench_with_input(BenchmarkId::new("libm", name), xs, |b, xs| {
            b.iter(|| sum_sincos(xs, libm::sincos))
        });
        g.bench_with_input(BenchmarkId::new("fastmath", name), xs, |b, xs| {
            b.iter(|| sum_sincos(xs, fastmath::sincos))
        });
    }
    g.finish();

    let tanh_sets: [(&str, &[f64]); 3] = [
        ("qd/v_s paper-1", &p1.friction),
        ("qd/v_s paper-3", &p3.friction),
        ("+-10^[-3, 3] random", &wide_friction),
    ];
    let mut g = group(c, "tanh");
    for (name, xs) in tanh_sets {
        g.throughput(Throughput::Elements(xs.len() as u64));
        g.bench_with_input(BenchmarkId::new("libm", name), xs, |b, xs| {
            b.iter(|| sum(xs, libm::tanh))
        });
        g.bench_with_input(BenchmarkId::new("fastmath", name), xs, |b, xs| {
            b.iter(|| sum(xs, fastmath::tanh))
        });
    }
    g.finish();

    let exp_sets: [(&str, &[f64]); 2] = [
        ("-beta t paper-3", &p3.decay),
        ("-beta t >= -6e4 random", &wide_decay),
    ];
    let mut g = group(c, "exp");
    for (name, xs) in exp_sets {
        g.throughput(Throughput::Elements(xs.len() as u64));
        g.bench_with_input(BenchmarkId::new("libm", name), xs, |b, xs| {
            b.iter(|| sum(xs, libm::exp))
        });
        g.bench_with_input(BenchmarkId::new("fastmath", name), xs, |b, xs| {
            b.iter(|| sum(xs, fastmath::exp))
        });
    }
    g.finish();

    // One closed-loop evaluation's calls per paper-3 sample: sincos(q1), sincos(q2), sincos(w t),
    // tanh of both friction arguments, exp of the decay.
    let samples = p3.wt.len();
    let mix = |sc: fn(f64) -> (f64, f64), th: fn(f64) -> f64, ex: fn(f64) -> f64| {
        let mut acc = 0.0;
        for i in 0..samples {
            let (a, b) = sc(black_box(p3.q[2 * i]));
            let (c, d) = sc(black_box(p3.q[2 * i + 1]));
            let (e, f) = sc(black_box(p3.wt[i]));
            acc += a + b + c + d + e + f;
            acc += th(black_box(p3.friction[2 * i])) + th(black_box(p3.friction[2 * i + 1]));
            acc += ex(black_box(p3.decay[i]));
        }
        acc
    };
    let mut g = group(c, "mix");
    g.throughput(Throughput::Elements(samples as u64));
    g.bench_function("libm/paper-3 evaluation", |b| {
        b.iter(|| mix(libm::sincos, libm::tanh, libm::exp))
    });
    g.bench_function("fastmath/paper-3 evaluation", |b| {
        b.iter(|| mix(fastmath::sincos, fastmath::tanh, fastmath::exp))
    });
    g.finish();
}

criterion_group!(fastmath_benches, benches);
criterion_main!(fastmath_benches);
