//! Shared helpers of the core's test suites: a tiny deterministic random generator (the same
//! numbers on every target), a generator of random valid parameters, and cached preset runs.
#![allow(dead_code)]

use std::sync::OnceLock;

use impedance_core::dynamics::Body;
use impedance_core::params::{ControllerKind, ForceMap, RegressorForm};
use impedance_core::{simulate, Params, Run, Scenario};
use nalgebra::{DVector, Vector2};

/// SplitMix64: small, seeded, identical on native and wasm32.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn vec2(&mut self, lo: f64, hi: f64) -> Vector2<f64> {
        Vector2::new(self.range(lo, hi), self.range(lo, hi))
    }

    /// A plausible rigid body (lengths 0.1..1 m, masses 0.1..5 kg, g 1..20).
    pub fn body(&mut self) -> Body {
        Body {
            l1: self.range(0.1, 1.0),
            l2: self.range(0.1, 1.0),
            m1: self.range(0.1, 5.0),
            m2: self.range(0.1, 5.0),
            g: self.range(1.0, 20.0),
        }
    }
}

/// Relative closeness: `|a - b| <= tol * max(1, |a|, |b|)`.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

/// Random *valid* parameters around a preset, from a stream of numbers in [0, 1): gains,
/// impedance, wall, estimates and options, with a short run (0.2 s at dt = 1e-3). The same
/// generator feeds proptest natively and the seeded sweep on wasm32.
pub fn random_params(mut u: impl FnMut() -> f64) -> Params {
    let mut r = |lo: f64, hi: f64| lo + (hi - lo) * u();
    let scenario = Scenario::ALL[(r(0.0, 4.0) as usize).min(3)];
    let mut p = Params::preset(scenario);
    let c = &mut p.controller;
    let kind = r(0.0, 3.0);
    c.kind = if kind < 1.0 {
        ControllerKind::Robust
    } else if kind < 2.0 {
        ControllerKind::Adaptive
    } else {
        ControllerKind::Classical
    };
    c.gamma = r(0.0, 400.0);
    c.alpha = r(0.0, 600.0);
    c.rho = r(0.0, 2.0);
    c.epsilon = r(0.0, 2.0);
    c.lambda = r(0.0, 50.0);
    c.beta = r(0.0, 1.0);
    c.eta = r(0.0, 20.0);
    c.adaptation_gain = r(0.0, 10.0);
    c.phi0 = [r(0.0, 5.0), r(0.0, 5.0)];
    c.force_map = if r(0.0, 1.0) < 0.5 {
        ForceMap::Transpose
    } else {
        ForceMap::Inverse
    };
    c.regressor = if r(0.0, 1.0) < 0.5 {
        RegressorForm::Christoffel
    } else {
        RegressorForm::Table3
    };
    c.torque_limit = if r(0.0, 1.0) < 0.3 {
        Some(r(1.0, 500.0))
    } else {
        None
    };
    let i = &mut p.impedance;
    i.mass = [r(0.05, 5.0), r(0.05, 5.0)];
    i.damping = [r(0.0, 200.0), r(0.0, 200.0)];
    i.stiffness = [r(0.0, 1000.0), r(0.0, 1000.0)];
    i.force_reference = r(-10.0, 10.0);
    let w = &mut p.wall;
    w.enabled = r(0.0, 1.0) < 0.5;
    w.position = r(0.2, 0.3);
    w.stiffness = r(0.0, 5000.0);
    w.damping = r(0.0, 50.0);
    let e = &mut p.estimate;
    e.l1 = r(0.2, 0.6);
    e.l2 = r(0.2, 0.6);
    e.m1 = r(0.0, 3.0);
    e.m2 = r(0.0, 3.0);
    e.g = r(0.0, 12.0);
    p.sim.duration = 0.2;
    p.sim.dt = 1e-3;
    p.sim.record_every = 1 + (r(0.0, 5.0) as u32).min(4);
    // An event mid-run: a payload, a stiffer wall or a new gain.
    if r(0.0, 1.0) < 0.4 {
        let (path, value) = match (r(0.0, 3.0) as usize).min(2) {
            0 => ("plant.m2", r(0.1, 3.0)),
            1 => ("wall.stiffness", r(0.0, 5000.0)),
            _ => ("controller.gamma", r(0.0, 400.0)),
        };
        p.events.push(impedance_core::params::Event {
            t: r(0.0, 0.2),
            path: path.into(),
            value: value.into(),
        });
    }
    p
}

/// The preset run of a scenario, simulated once per test binary.
pub fn preset_run(s: Scenario) -> &'static Run {
    static RUNS: [OnceLock<Run>; 4] = [
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
    ];
    let i = Scenario::ALL.iter().position(|&x| x == s).unwrap();
    RUNS[i].get_or_init(|| {
        simulate(&Params::preset(s)).unwrap_or_else(|e| panic!("{} failed: {e}", s.name()))
    })
}

/// What a hand-made sample carries: joints at rest at `q`, the measured `x`, the errors, the
/// force, the torques and eta; the rest is zero.
pub struct Made {
    pub q: [f64; 2],
    pub x: [f64; 2],
    pub e: [f64; 2],
    pub fe: [f64; 2],
    pub tau: [f64; 2],
    pub eta: f64,
}

impl Default for Made {
    fn default() -> Made {
        Made {
            q: [0.0; 2],
            x: [0.0; 2],
            e: [0.0; 2],
            fe: [0.0; 2],
            tau: [0.0; 2],
            eta: 0.0,
        }
    }
}

/// A run of hand-made samples at `times`, each from `f(t)`, over `params` (its `sim.duration`
/// set to the last time): for the metrics and fits whose answer a test works out by hand.
pub fn made_run(mut params: Params, times: &[f64], f: impl Fn(f64) -> Made) -> Run {
    params.sim.duration = *times.last().unwrap();
    let samples = times
        .iter()
        .map(|&t| {
            let m = f(t);
            impedance_core::Sample {
                t,
                q: m.q,
                qd: [0.0; 2],
                x: m.x,
                xd: [0.0; 2],
                xt: [0.0; 2],
                e: m.e,
                fe: m.fe,
                tau: m.tau,
                s: [0.0; 2],
                v: 0.0,
                eta: m.eta,
                terms: Default::default(),
            }
        })
        .collect();
    Run { params, samples }
}

/// `qp_ddot` against central differences of `qp_dot` along a run (docs/model.md §18.10): from
/// `(t, qp_dot, qp_ddot)` at every step, the worst error over +-h and over +-2h, relative to the
/// largest |qp_ddot|, and that scale. An exact `qp_ddot` leaves an O(h^2) error that shrinks about
/// 4 times from 2h to h; a wrong one leaves an error that does not shrink.
pub fn central_difference_errors(seen: &[(f64, DVector<f64>, DVector<f64>)]) -> (f64, f64, f64) {
    let scale = seen
        .iter()
        .flat_map(|(_, _, dd)| dd.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = |k: usize| {
        let mut worst = 0.0f64;
        for i in k..seen.len() - k {
            let (t0, a, _) = &seen[i - k];
            let (_, _, dd) = &seen[i];
            let (t2, b, _) = &seen[i + k];
            for j in 0..a.len() {
                let fd = (b[j] - a[j]) / (t2 - t0);
                worst = worst.max((fd - dd[j]).abs() / scale);
            }
        }
        worst
    };
    (worst(1), worst(2), scale)
}

/// The step response from rest of `m s'' + b s' + k s = k` (its final value 1) at `t`: the
/// closed form of both the under- and the overdamped case.
pub fn step_response(m: f64, b: f64, k: f64, t: f64) -> f64 {
    let disc = b * b - 4.0 * m * k;
    if disc > 0.0 {
        let r = disc.sqrt() / (2.0 * m);
        let (r1, r2) = (-b / (2.0 * m) + r, -b / (2.0 * m) - r);
        1.0 + (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r1 - r2)
    } else {
        let (sigma, wd) = (b / (2.0 * m), (-disc).sqrt() / (2.0 * m));
        1.0 - (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin())
    }
}
