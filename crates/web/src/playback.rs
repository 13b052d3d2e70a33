//! The arm's animation: play and pause at a chosen speed, and the scrubber. Each frame moves
//! the scrubber's sample in the [`Lab`] and has the arm redrawn.

use leptos::prelude::*;

use crate::browser::now_ms;

use crate::render::{Reason, Render};
use crate::state::Lab;

/// Plays from the scrubber's sample (from the start when at the end), or pauses.
pub fn toggle(lab: Lab, render: Render) {
    let pb = lab.playback;
    if pb.playing.get_untracked() {
        pb.playing.set(false);
        return;
    }
    if pb.index.get_untracked() + 1
        >= lab
            .shown
            .with_untracked(|s| s.as_ref().map_or(0, |s| s.run.samples.len()))
    {
        pb.index.set(0);
    }
    pb.playing.set(true);
    let t = now_ms();
    request_animation_frame(move || step(lab, render, t));
}

/// Moves the scrubber to sample `index` and redraws the arm.
pub fn scrub(lab: Lab, render: Render, index: usize) {
    lab.playback.index.set(index);
    render.draw_arm(Reason::Scrub);
}

/// One animation frame: advances by the simulated time that `speed` makes of the real time
/// since the last frame (at least one sample).
fn step(lab: Lab, render: Render, last: f64) {
    let pb = lab.playback;
    if !pb.playing.get_untracked() {
        return;
    }
    let now = now_ms();
    let (n, dt_sample) = lab.shown.with_untracked(|s| {
        s.as_ref().map_or((0, 1e-3), |s| {
            let smp = &s.run.samples;
            let dt = match (smp.first(), smp.get(1)) {
                (Some(a), Some(b)) if b.t > a.t => b.t - a.t,
                _ => 1e-3,
            };
            (smp.len(), dt)
        })
    });
    let advance = ((now - last) * 1e-3 * pb.speed.get_untracked() / dt_sample).round() as usize;
    let next = pb.index.get_untracked() + advance.max(1);
    if next >= n {
        pb.index.set(n.saturating_sub(1));
        pb.playing.set(false);
    } else {
        pb.index.set(next);
    }
    render.draw_arm(Reason::Scrub);
    if pb.playing.get_untracked() {
        request_animation_frame(move || step(lab, render, now));
    }
}
