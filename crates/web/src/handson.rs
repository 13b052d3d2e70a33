//! The hands-on mode's loop driver (pure, tested natively): a [`Stepper`] run in real time, a
//! frame at a time, with the hand's pull, the scrolling window of samples and the scene of the
//! arm it draws ([`Driver::scene`]). The browser glue (the frames, the pointer, the canvases) is
//! [`crate::live`]; nothing here touches the page.
//!
//! - **Real time**: each frame advances the loop by the wall-clock time since the last one
//!   times the speed (1x, 0.25x, 0.1x), in whole RK4 steps, the fraction carried to the next
//!   frame. A frame longer than [`MAX_FRAME_S`] (a tab in the background) is not caught up.
//! - **The hold**: by default the desired position stands still at the trajectory's centre
//!   (in the wall scenarios 1 cm behind the wall, as the paper's), and the arm starts at rest
//!   there (or against the wall), so that what the student feels is the impedance alone;
//!   [`Hold::Paper`] runs the paper's moving trajectory from its start instead.
//! - **The hand**: a spring and damper from the pointer to the end effector
//!   (docs/model.md §14), [`External::Spring`].
//! - **A divergence** stops the loop with its message; it stays stopped until a reset.

use impedance_core::environment::External;
use impedance_core::palette;
use impedance_core::{Params, Sample, Stepper};

use crate::errors::describe;
use crate::plot::arm::{arm_marks, elbow, ArmKey, ArmScene, Mark};
use crate::ring::Ring;

/// The longest frame that is simulated in full, s (a longer one is cut to this).
pub const MAX_FRAME_S: f64 = 0.05;
/// The most RK4 steps one frame takes (a tiny `dt` then runs slower than real time instead of
/// blocking the tab).
pub const MAX_STEPS_PER_FRAME: u64 = 20_000;
/// How many seconds the plots scroll over.
pub const WINDOW_S: f64 = 5.0;
/// The speeds offered.
pub const SPEEDS: [f64; 3] = [1.0, 0.25, 0.1];
/// The hand spring's default stiffness, N/m: stiff beside the desired 100 N/m, so the arm
/// follows the pointer when Kd is soft and resists when Kd is stiff.
pub const HAND_STIFFNESS: f64 = 500.0;
/// The hand's damping, N s/m.
pub const HAND_DAMPING: f64 = 5.0;

/// How many RK4 steps of `dt` a frame of `wall_s` wall-clock seconds takes at `speed` (the one
/// real-time rule of every live loop, the planar arm's and the URDF arms'): the frame is cut to
/// [`MAX_FRAME_S`], the fraction of a step is carried in `carry` to the next frame, and at most
/// [`MAX_STEPS_PER_FRAME`] are taken (the carry then dropped).
pub fn frame_steps(wall_s: f64, speed: f64, dt: f64, carry: &mut f64) -> u64 {
    let want = wall_s.clamp(0.0, MAX_FRAME_S) * speed / dt + *carry;
    let steps = want.floor().max(0.0);
    *carry = want - steps;
    if steps as u64 > MAX_STEPS_PER_FRAME {
        *carry = 0.0;
        return MAX_STEPS_PER_FRAME;
    }
    steps as u64
}

/// What the desired position does in the hands-on mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// It stands still at the trajectory's centre.
    Fixed,
    /// The paper's moving trajectory, from the paper's start.
    Paper,
}

/// The parameters the live loop runs: `p` with the desired position held still (for
/// [`Hold::Fixed`]): no amplitude, and the start at the centre, or against the wall when the
/// centre lies behind it.
pub fn live_params(p: &Params, hold: Hold) -> Params {
    let mut q = p.clone();
    if hold == Hold::Fixed {
        let c = p.trajectory.center;
        q.trajectory.amplitude = [0.0, 0.0];
        let x = if p.wall.enabled {
            c[0].min(p.wall.position)
        } else {
            c[0]
        };
        q.trajectory.start = [x, c[1]];
    }
    q
}

/// The hand: where the pointer holds the spring, m, with its stiffness and damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hand {
    /// The pointer, m.
    pub anchor: [f64; 2],
    /// N/m.
    pub stiffness: f64,
    /// N s/m.
    pub damping: f64,
}

impl Hand {
    /// The external force of this hand.
    pub fn external(&self) -> External {
        External::Spring {
            anchor: self.anchor,
            stiffness: self.stiffness,
            damping: self.damping,
        }
    }
}

/// What one frame advanced the loop by.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Advance {
    /// RK4 steps taken.
    pub steps: u64,
    /// Samples recorded.
    pub samples: usize,
}

/// The live loop: the stepper (none before the first reset or after a failed start), the
/// window of samples, the speed, pause and the error that stopped it.
pub struct Driver {
    stepper: Option<Stepper>,
    /// The parameters in force (as the page's controls set them, before the hold).
    params: Params,
    hold: Hold,
    /// The window of recent samples.
    pub ring: Ring,
    /// Simulated seconds per wall-clock second.
    pub speed: f64,
    /// Paused by the user.
    pub paused: bool,
    /// Steps owed from earlier frames (the fraction of a step).
    carry: f64,
    /// The error that stopped the loop.
    error: Option<String>,
    /// The first sample since the last reset (the pose the view is fitted to).
    pub start: Option<Sample>,
}

impl Driver {
    /// A driver of `p`, started at `t = 0` (see [`Driver::reset`]).
    pub fn new(p: &Params, hold: Hold) -> Driver {
        let mut d = Driver {
            stepper: None,
            params: p.clone(),
            hold,
            ring: Ring::new(ring_capacity(p)),
            speed: 1.0,
            paused: false,
            carry: 0.0,
            error: None,
            start: None,
        };
        d.reset();
        d
    }

    /// Starts again from rest at `t = 0` with the parameters in force.
    pub fn reset(&mut self) {
        let live = live_params(&self.params, self.hold);
        self.ring = Ring::new(ring_capacity(&live));
        self.carry = 0.0;
        match Stepper::new(&live) {
            Ok(mut s) => {
                self.error = None;
                self.start = s.sample_now(External::None).ok();
                if let Some(first) = self.start {
                    self.ring.push(first);
                }
                self.stepper = Some(s);
            }
            Err(e) => {
                self.error = Some(describe(&e));
                self.stepper = None;
            }
        }
    }

    /// New parameters for the running loop: they act at once, the state carries on. A loop
    /// stopped by an error keeps them for the next reset.
    pub fn set_params(&mut self, p: &Params) {
        self.params = p.clone();
        let live = live_params(p, self.hold);
        if self.error.is_some() {
            return;
        }
        if let Some(s) = self.stepper.as_mut() {
            if let Err(e) = s.set_params(&live) {
                self.error = Some(describe(&e));
            }
        }
    }

    /// Switches between the held point and the paper's trajectory (and starts again: the
    /// paper's trajectory starts elsewhere).
    pub fn set_hold(&mut self, hold: Hold) {
        if hold != self.hold {
            self.hold = hold;
            self.reset();
        }
    }

    /// The hold in force.
    pub fn hold(&self) -> Hold {
        self.hold
    }

    /// The parameters the loop runs (after the hold).
    pub fn live(&self) -> Params {
        live_params(&self.params, self.hold)
    }

    /// The parameters in force (before the hold).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The error that stopped the loop.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Whether the loop advances with the frames (not paused, not stopped by an error).
    pub fn running(&self) -> bool {
        !self.paused && self.error.is_none() && self.stepper.is_some()
    }

    /// The loop's time, s.
    pub fn time(&self) -> f64 {
        self.stepper.as_ref().map_or(0.0, Stepper::time)
    }

    /// The newest sample.
    pub fn last(&self) -> Option<&Sample> {
        self.ring.last()
    }

    /// How many steps a frame of `wall_s` seconds takes at this speed, with the carried
    /// fraction updated.
    fn steps_for(&mut self, wall_s: f64) -> u64 {
        frame_steps(wall_s, self.speed, self.params.sim.dt, &mut self.carry)
    }

    /// One animation frame `wall_s` seconds after the last, with the hand (if one pulls).
    pub fn frame(&mut self, wall_s: f64, hand: Option<Hand>) -> Advance {
        if !self.running() {
            return Advance::default();
        }
        let steps = self.steps_for(wall_s);
        let ext = hand.map_or(External::None, |h| h.external());
        let Some(s) = self.stepper.as_mut() else {
            return Advance::default();
        };
        let ring = &mut self.ring;
        let mut samples = 0;
        let result = s.advance(steps, ext, |smp| {
            ring.push(smp);
            samples += 1;
        });
        if let Err(e) = result {
            self.error = Some(describe(&e));
        }
        Advance { steps, samples }
    }
}

impl Driver {
    /// The live arm's scene: the wall, the path of the last two seconds, the held and modified
    /// points, the links, the end effector and the hand's spring (`hand`, when one pulls). The
    /// view is fitted to the base, the rest pose and a box around the held point, so that it
    /// stays still while the arm moves.
    pub fn scene(&self, hand: Option<Hand>) -> Option<ArmScene> {
        let now = *self.last()?;
        let p = self.live();
        let l1 = p.plant.l1;
        let hold = p.trajectory.center;
        let rest = self.start.map_or([0.0, 0.0], |s| s.x);
        let mut fit = vec![
            [0.0, 0.0],
            rest,
            [hold[0] - 0.12, hold[1] - 0.1],
            [hold[0] + 0.12, hold[1] + 0.1],
        ];
        if let Some(s) = &self.start {
            fit.push(elbow(l1, s));
        }
        let state = match (self.error(), self.paused) {
            (Some(_), _) => "stopped".to_string(),
            (None, true) => "paused".to_string(),
            _ => format!("{}×", self.speed),
        };
        let first = self.ring.first_at_or_after(self.time() - 2.0);
        let path: Vec<[f64; 2]> = self
            .ring
            .iter()
            .skip(first)
            .step_by(5)
            .map(|s| s.x)
            .collect();
        let mut marks = vec![Mark::path(path, palette::MEASURED, 1.5)];
        for (at, radius, fill) in [
            (now.xd, 6.0, palette::DESIRED),
            (now.xt, 4.0, palette::MODIFIED),
        ] {
            marks.push(Mark::Dot {
                at,
                radius,
                fill,
                ring: None,
            });
        }
        marks.extend(arm_marks(l1, &now, 8.0, (11.0, palette::MEASURED)));
        let mut keys = Vec::new();
        if p.wall.enabled {
            keys.push(ArmKey::line(
                format!("wall x_w = {} m", p.wall.position),
                palette::LIMIT,
                3.0,
                false,
            ));
        }
        keys.extend([
            ArmKey::dot("Xd, held", palette::DESIRED, 6.0),
            ArmKey::dot("X~d (15)", palette::MODIFIED, 4.0),
            ArmKey::dot("end effector: drag it", palette::MEASURED, 7.0),
        ]);
        match hand {
            Some(h) => {
                marks.push(Mark::Spring {
                    from: now.x,
                    to: h.anchor,
                    color: palette::LIMIT,
                });
                marks.push(Mark::Dot {
                    at: h.anchor,
                    radius: 8.0,
                    fill: palette::LIMIT,
                    ring: None,
                });
                let f = h.stiffness * (h.anchor[0] - now.x[0]).hypot(h.anchor[1] - now.x[1]);
                keys.push(ArmKey::dot(
                    format!("your hand pulls {f:.1} N"),
                    palette::LIMIT,
                    6.0,
                ));
            }
            None => keys.push(ArmKey::dot("your hand", palette::LIMIT, 6.0)),
        }
        Some(ArmScene {
            title: format!("The arm, live: t = {:.2} s ({state})", self.time()),
            wall: p.wall.enabled.then_some(p.wall.position),
            marks,
            keys,
            fit,
            pad: 0.03,
        })
    }
}

/// Enough samples for [`WINDOW_S`] seconds at the recording interval of `p`.
fn ring_capacity(p: &Params) -> usize {
    let every = p.sim.dt * f64::from(p.sim.record_every);
    ((WINDOW_S / every.max(1e-6)).ceil() as usize + 2).min(50_000)
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::Scenario;

    fn free() -> Params {
        Params::preset(Scenario::Paper1)
    }

    /// Runs `seconds` of frames of 1/60 s with a hand at `anchor` (or none).
    fn run(d: &mut Driver, seconds: f64, hand: Option<Hand>) {
        let frames = (seconds * 60.0).round() as usize;
        for _ in 0..frames {
            d.frame(1.0 / 60.0, hand);
        }
    }

    fn hand(at: [f64; 2]) -> Hand {
        Hand {
            anchor: at,
            stiffness: HAND_STIFFNESS,
            damping: HAND_DAMPING,
        }
    }

    #[test]
    fn the_hold_is_still_and_the_arm_starts_there() {
        let p = live_params(&free(), Hold::Fixed);
        assert_eq!(p.trajectory.amplitude, [0.0, 0.0]);
        assert_eq!(p.trajectory.start, free().trajectory.center);
        let wall = live_params(&Params::preset(Scenario::Paper3), Hold::Fixed);
        assert_eq!(wall.trajectory.start, [0.25, 0.403], "against the wall");
        assert_eq!(wall.trajectory.center, [0.26, 0.403], "held 1 cm behind it");
        assert_eq!(live_params(&free(), Hold::Paper), free());
    }

    #[test]
    fn real_time_at_each_speed_with_the_fraction_carried() {
        for speed in SPEEDS {
            let mut d = Driver::new(&free(), Hold::Fixed);
            d.speed = speed;
            run(&mut d, 1.0, None);
            assert!((d.time() - speed).abs() < 2e-4, "{speed}: {}", d.time());
        }
        let mut d = Driver::new(&free(), Hold::Fixed);
        d.frame(10.0, None);
        assert!((d.time() - MAX_FRAME_S).abs() < 1e-9, "a long frame is cut");
        let mut fine = free();
        fine.sim.dt = 1e-6;
        fine.sim.duration = 1.0;
        let mut f = Driver::new(&fine, Hold::Fixed);
        assert_eq!(
            f.frame(MAX_FRAME_S, None).steps,
            MAX_STEPS_PER_FRAME,
            "a tiny dt runs slower, never blocks"
        );
        d.paused = true;
        assert_eq!(d.frame(0.1, None), Advance::default());
        assert!(!d.running());
    }

    #[test]
    fn a_pull_moves_the_arm_and_it_springs_back() {
        let mut d = Driver::new(&free(), Hold::Fixed);
        run(&mut d, 0.5, None);
        let rest = d.last().unwrap().x;
        let anchor = [rest[0] + 0.05, rest[1]];
        run(&mut d, 2.0, Some(hand(anchor)));
        let pulled = d.last().unwrap().x[0] - rest[0];
        // In series with the 500 N/m hand, Kd = 100 N/m yields 500 / 600 of the 5 cm.
        assert!(
            (pulled - 0.05 * 500.0 / 600.0).abs() < 0.004,
            "displacement {pulled}"
        );
        assert!(
            d.last().unwrap().fe[0] < 0.0,
            "the arm is pulled towards +x"
        );
        run(&mut d, 2.0, None);
        let back = d.last().unwrap().x[0] - rest[0];
        assert!(back.abs() < 0.002, "springs back: {back}");
        assert!(d.ring.len() > 4000, "the window fills");
    }

    #[test]
    fn a_stiffer_k_yields_less_and_acts_at_once() {
        let mut d = Driver::new(&free(), Hold::Fixed);
        run(&mut d, 0.5, None);
        let rest = d.last().unwrap().x;
        let h = hand([rest[0] + 0.05, rest[1]]);
        run(&mut d, 2.0, Some(h));
        let soft = d.last().unwrap().x[0] - rest[0];
        let t = d.time();
        let mut p = free();
        p.impedance.stiffness = [1000.0, 1000.0];
        d.set_params(&p);
        assert_eq!(d.time(), t, "the time carries on");
        run(&mut d, 2.0, Some(h));
        let stiff = d.last().unwrap().x[0] - rest[0];
        assert!(stiff < soft / 2.0, "soft {soft}, stiff {stiff}");
    }

    #[test]
    fn a_divergence_stops_the_loop_until_a_reset() {
        let mut p = Params::preset(Scenario::Paper3);
        p.controller.rate_hz = Some(250.0);
        let mut d = Driver::new(&p, Hold::Paper);
        run(&mut d, 1.0, None);
        let e = d.error().unwrap_or_default().to_string();
        assert!(e.starts_with("Divergence"), "{e}");
        assert!(!d.running());
        let t = d.time();
        run(&mut d, 0.5, None);
        assert_eq!(d.time(), t, "stopped");
        p.controller.rate_hz = Some(1000.0);
        d.set_params(&p);
        assert!(d.error().is_some(), "kept for the reset");
        d.reset();
        assert!(d.error().is_none() && d.running());
        run(&mut d, 0.5, None);
        assert!(d.error().is_none());
    }

    #[test]
    fn an_unreachable_start_is_an_error_not_a_panic() {
        let mut p = free();
        p.trajectory.center = [2.0, 2.0];
        let d = Driver::new(&p, Hold::Fixed);
        assert!(d.error().unwrap_or_default().starts_with("Unreachable"));
        assert!(!d.running());
    }

    #[test]
    fn the_live_scene_shows_the_hand_and_its_pull() {
        let mut d = Driver::new(&Params::preset(Scenario::Paper3), Hold::Fixed);
        run(&mut d, 0.3, None);
        let calm = d.scene(None).unwrap();
        assert_eq!(calm.wall, Some(0.25));
        assert!(calm.keys.iter().any(|k| k.label == "your hand"));
        assert!(
            calm.title.starts_with("The arm, live: t = 0.30 s (1×)"),
            "{}",
            calm.title
        );
        let at = d.last().unwrap().x;
        let pulled = d.scene(Some(hand([at[0] - 0.02, at[1]]))).unwrap();
        assert!(
            pulled
                .keys
                .iter()
                .any(|k| k.label == "your hand pulls 10.0 N"),
            "{:?}",
            pulled.keys
        );
        assert!(pulled
            .marks
            .iter()
            .any(|m| matches!(m, Mark::Spring { .. })));
        assert_eq!(
            calm.fit, pulled.fit,
            "the view stays still while the hand pulls"
        );
    }
}
