//! Second-order responses (docs/model.md §4): the damping ratio of the desired impedance, free
//! and against a wall, the response the desired impedance would give to a push or to the run's
//! own recorded force, and the step response of a recorded column (its overshoot and settling
//! time), which the lessons grade.

use nalgebra::Vector2;

use crate::environment::push_force;
use crate::impedance::filter_acceleration;
use crate::params::{InForce, Params};
use crate::record::{Column, Run};

/// The damping ratio `zeta = Bd / (2 sqrt(Md K))` of one axis of the desired impedance with
/// stiffness `K`: `Kd` in free space, `Kd + k_w` against a wall of stiffness `k_w` (docs/model.md
/// §4). `None` when `Md K` is not positive (no oscillator).
pub fn damping_ratio(mass: f64, damping: f64, stiffness: f64) -> Option<f64> {
    let mk = mass * stiffness;
    (mk > 0.0 && mk.is_finite()).then(|| damping / (2.0 * libm::sqrt(mk)))
}

/// The damping ratio per axis in free space, and along `x` against the wall when it is
/// enabled (its stiffness adds to `Kd`, docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampingRatios {
    /// Free space, per axis.
    pub free: [Option<f64>; 2],
    /// Along `x` in contact with the wall; `None` without a wall.
    pub contact: Option<f64>,
}

impl DampingRatios {
    /// The ratios of the impedance and the wall of `p`.
    pub fn of(p: &Params) -> DampingRatios {
        let i = &p.impedance;
        let free = [0, 1].map(|k| damping_ratio(i.mass[k], i.damping[k], i.stiffness[k]));
        let contact = p
            .wall
            .enabled
            .then(|| damping_ratio(i.mass[0], i.damping[0], i.stiffness[0] + p.wall.stiffness))
            .flatten();
        DampingRatios { free, contact }
    }
}

/// The response the desired impedance alone would give to the run's push (docs/model.md §§4
/// and 14): `X = Xd - y` with `Md yddot + Bd ydot + Kd y = F_push - F_ref` from rest, by RK4
/// at the run's step, sampled at the run's sample times, with the parameters in force at each
/// step (events, §8). What an ideal impedance does; the achieved `X` is drawn against it.
pub fn push_response(run: &Run) -> Vec<[f64; 2]> {
    let p = &run.params;
    let in_force = InForce::new(p);
    let dt = p.sim.dt;
    let (mut y, mut v) = (Vector2::<f64>::zeros(), Vector2::<f64>::zeros());
    let acc = |t: f64, q: &Params, y: &Vector2<f64>, v: &Vector2<f64>| {
        let f = push_force(&q.push, t).unwrap_or_else(Vector2::zeros);
        filter_acceleration(&q.impedance, y, v, &f)
    };
    let mut out = Vec::with_capacity(run.samples.len());
    let mut next = run.samples.iter().peekable();
    let mut k = 0u64;
    while let Some(s) = next.peek() {
        let t = k as f64 * dt;
        let q = in_force.at(t);
        if s.t <= t + 0.5 * dt {
            let d = crate::trajectory::desired(&q.trajectory, s.t);
            out.push([d.x[0] - y[0], d.x[1] - y[1]]);
            next.next();
            continue;
        }
        let h = 0.5 * dt;
        let (k1y, k1v) = (v, acc(t, q, &y, &v));
        let (k2y, k2v) = (v + k1v * h, acc(t + h, q, &(y + k1y * h), &(v + k1v * h)));
        let (k3y, k3v) = (v + k2v * h, acc(t + h, q, &(y + k2y * h), &(v + k2v * h)));
        let (k4y, k4v) = (
            v + k3v * dt,
            acc(t + dt, q, &(y + k3y * dt), &(v + k3v * dt)),
        );
        y += (k1y + k2y * 2.0 + k3y * 2.0 + k4y) * (dt / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
        k += 1;
    }
    out
}

/// The response the desired impedance alone would give to the run's own recorded force
/// (docs/model.md §4): `X = Xd - y`, m, at every sample, with
/// `Md yddot + Bd ydot + Kd y = Fe(t) - F_ref` (14) from rest at the first sample, `Fe` the
/// recorded force (N, linear between samples: the wall's, the push's, a hand's), integrated by
/// RK4 at the run's step `dt` with the parameters in force at each step (events, §8). What an
/// ideal mass-spring-damper `Md, Bd, Kd` does under the force the arm met; the achieved `X` is
/// drawn against it. For the paper's scheme it is its filter's `X~d` up to the sampling of `Fe`;
/// for a law without a filter (§19) it is the impedance the law aims at.
pub fn force_response(run: &Run) -> Vec<[f64; 2]> {
    let p = &run.params;
    let in_force = InForce::new(p);
    let dt = p.sim.dt;
    let (mut y, mut v) = (Vector2::<f64>::zeros(), Vector2::<f64>::zeros());
    let mut out = Vec::with_capacity(run.samples.len());
    let x_at = |q: &Params, t: f64, y: &Vector2<f64>| {
        let d = crate::trajectory::desired(&q.trajectory, t);
        [d.x[0] - y[0], d.x[1] - y[1]]
    };
    let Some(first) = run.samples.first() else {
        return out;
    };
    out.push(x_at(in_force.at(first.t), first.t, &y));
    for w in run.samples.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let span = b.t - a.t;
        // The run's steps between the two samples (at least one), and Fe linear across them.
        let steps = libm::round(span / dt).max(1.0);
        let h = span / steps;
        let fe = |t: f64| {
            let u = if span > 0.0 { (t - a.t) / span } else { 1.0 };
            Vector2::new(
                a.fe[0] + (b.fe[0] - a.fe[0]) * u,
                a.fe[1] + (b.fe[1] - a.fe[1]) * u,
            )
        };
        for k in 0..steps as u64 {
            let t = a.t + k as f64 * h;
            let q = &in_force.at(t).impedance;
            let acc =
                |t: f64, y: &Vector2<f64>, v: &Vector2<f64>| filter_acceleration(q, y, v, &fe(t));
            let m = 0.5 * h;
            let (k1y, k1v) = (v, acc(t, &y, &v));
            let (k2y, k2v) = (v + k1v * m, acc(t + m, &(y + k1y * m), &(v + k1v * m)));
            let (k3y, k3v) = (v + k2v * m, acc(t + m, &(y + k2y * m), &(v + k2v * m)));
            let (k4y, k4v) = (v + k3v * h, acc(t + h, &(y + k3y * h), &(v + k3v * h)));
            y += (k1y + k2y * 2.0 + k3y * 2.0 + k4y) * (h / 6.0);
            v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
        out.push(x_at(in_force.at(b.t), b.t, &y));
    }
    out
}

/// The step response of one recorded column over a window (docs/model.md §12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResponse {
    /// The value at the window's first sample.
    pub initial: f64,
    /// The value at its last sample, taken as the final value.
    pub final_value: f64,
    /// How far the response goes past the final value, per cent of the step
    /// `final - initial`; 0 when it never does.
    pub overshoot_pct: f64,
    /// From the window's start, s: the earliest time after which the column stays within
    /// `tolerance |final - initial|` of the final value for the rest of the window.
    pub settle_s: f64,
}

/// The step response of `column` over the samples with `from <= t <= to` (s), the settling band
/// `tolerance` a fraction of the step (0.02: 2 %). `None` with fewer than two samples in the
/// window or no step (`final = initial`, or not finite).
pub fn step_response(
    run: &Run,
    column: Column,
    from: f64,
    to: f64,
    tolerance: f64,
) -> Option<StepResponse> {
    let w: Vec<(f64, f64)> = run
        .samples
        .iter()
        .filter(|s| s.t >= from && s.t <= to)
        .map(|s| (s.t, s.get(column)))
        .collect();
    let (&(t0, initial), &(_, final_value)) = (w.first()?, w.last()?);
    let step = final_value - initial;
    if w.len() < 2 || step == 0.0 || !step.is_finite() {
        return None;
    }
    let beyond = w
        .iter()
        .map(|&(_, v)| (v - initial) / step - 1.0)
        .fold(0.0, f64::max);
    let band = tolerance * libm::fabs(step);
    let last_out = w
        .iter()
        .rposition(|&(_, v)| libm::fabs(v - final_value) > band);
    let settle_s = match last_out {
        None => 0.0,
        Some(i) => w[(i + 1).min(w.len() - 1)].0 - t0,
    };
    Some(StepResponse {
        initial,
        final_value,
        overshoot_pct: 100.0 * beyond,
        settle_s,
    })
}
