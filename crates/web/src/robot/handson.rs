//! The hands-on loop of a URDF arm (pure, tested natively): the core's [`ArmStepper`] run in real
//! time a frame at a time, with the hand's spring on the tool (docs/model.md §§14, 18), the last
//! seconds of samples and the 3-D scene it draws ([`ArmDriver::scene`]). The planar arm's loop is
//! [`crate::handson::Driver`]; both take their steps from [`frame_steps`], hold the target still
//! the same way ([`Hold`]) and are driven by the one browser side, [`crate::live`].
//!
//! - **The hold**: [`Hold::Fixed`] zeroes the trajectory's amplitude, so that the desired pose
//!   stands still where the scenario starts (its centre), and the pull is felt against the
//!   impedance alone; [`Hold::Paper`] runs the scenario's trajectory.
//! - **The sliders act on the running loop** ([`ArmDriver::set_setup`], the core's
//!   [`ArmStepper::set_params`]); a change of what shapes the loop (the arm, the scenario's
//!   trajectory, the step) starts it again from rest.

use impedance_core::arm::{ArmExternal, ArmParams, ArmRun, ArmStepper, UrdfSource};
use impedance_core::multibody::Data;

use crate::handson::{frame_steps, Hold, WINDOW_S};

use super::setup::{ArmSetup, Robot};
use super::view3d::{Scene, P3};

/// How many seconds of the tool's path the live view draws.
pub const PATH_S: f64 = 2.0;
/// How many seconds of samples the live loop keeps at least: the path, and the window its
/// scrolling plots show ([`WINDOW_S`], as the planar arm's).
pub const KEEP_S: f64 = if PATH_S > WINDOW_S { PATH_S } else { WINDOW_S };

/// The parameters the live loop of `p` runs: with [`Hold::Fixed`] the trajectory's amplitude is
/// zero (the target holds still at the scenario's start, or its centre when one is set).
pub fn live_arm_params(p: &ArmParams, hold: Hold) -> ArmParams {
    let mut q = p.clone();
    if hold == Hold::Fixed {
        q.trajectory.amplitude = [0.0; 3];
    }
    q
}

/// The hand on a URDF arm's tool: a spring and damper from where the pointer holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmHand {
    /// Where the pointer holds the spring, m.
    pub anchor: P3,
    /// N/m.
    pub stiffness: f64,
    /// N s/m.
    pub damping: f64,
}

impl ArmHand {
    /// The external force of this hand.
    pub fn external(&self) -> ArmExternal {
        ArmExternal::Spring {
            anchor: self.anchor,
            stiffness: self.stiffness,
            damping: self.damping,
        }
    }
}

/// The live loop of a URDF arm.
pub struct ArmDriver {
    setup: ArmSetup,
    hold: Hold,
    stepper: Option<ArmStepper>,
    /// The samples of the last [`KEEP_S`] seconds or more, as a run of the loop's columns (the
    /// one window of the view's path, the scrolling plots and the contract).
    window: Option<ArmRun>,
    /// Rows kept after a trim.
    keep: usize,
    /// The scenes' workspace.
    data: Option<Data>,
    /// Simulated seconds per wall-clock second.
    pub speed: f64,
    /// Paused by the user.
    pub paused: bool,
    carry: f64,
    error: Option<String>,
    /// The view's fit: the first scene's centre and radius (the view stays still while the arm
    /// moves).
    fit: Option<(P3, f64)>,
}

impl ArmDriver {
    /// A driver of `setup`, started at `t = 0`.
    pub fn new(setup: &ArmSetup, hold: Hold) -> ArmDriver {
        let mut d = ArmDriver {
            setup: setup.clone(),
            hold,
            stepper: None,
            window: None,
            keep: 0,
            data: None,
            speed: 1.0,
            paused: false,
            carry: 0.0,
            error: None,
            fit: None,
        };
        d.reset();
        d
    }

    /// Starts again from rest at `t = 0` with the setup in force.
    pub fn reset(&mut self) {
        self.carry = 0.0;
        self.stepper = None;
        self.window = None;
        self.fit = None;
        let live = self.live();
        let src = match &self.setup.robot {
            Robot::File(f) => Some(UrdfSource {
                name: &f.name,
                text: &f.text,
            }),
            _ => None,
        };
        let started = ArmStepper::new(&live, src).and_then(|mut st| {
            let mut rows = Vec::new();
            st.sample_now(ArmExternal::None, &mut rows)?;
            Ok((st, rows))
        });
        match started {
            Ok((st, rows)) => {
                let every = live.sim.dt * f64::from(live.sim.record_every);
                self.keep = (KEEP_S / every.max(1e-6)).ceil() as usize + 2;
                self.data = Some(Data::new(st.closed_loop().model()));
                self.window = Some(ArmRun::new(st.closed_loop(), rows));
                self.stepper = Some(st);
                self.error = None;
                self.fit = self.scene_raw().map(|s| (s.centre, s.radius));
            }
            Err(e) => self.error = Some(format!("{}: {e}", self.setup.scenario)),
        }
    }

    /// A new setup for the running loop: the sliders act at once and the state carries on; a
    /// new arm, or a change of what shapes the loop (the scenario's trajectory, the step), starts
    /// again from rest. A loop stopped by an error keeps it for the next reset.
    pub fn set_setup(&mut self, setup: &ArmSetup) {
        if *setup == self.setup {
            return;
        }
        let same_arm = setup.robot == self.setup.robot;
        self.setup = setup.clone();
        if self.error.is_some() {
            return;
        }
        let live = self.live();
        let applied = same_arm
            && self
                .stepper
                .as_mut()
                .is_some_and(|s| s.set_params(&live).is_ok());
        if !applied {
            self.reset();
        }
    }

    /// Switches between the held target and the scenario's trajectory (and starts again).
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

    /// The setup in force (before the hold).
    pub fn setup(&self) -> &ArmSetup {
        &self.setup
    }

    /// The parameters the loop runs (after the hold).
    pub fn live(&self) -> ArmParams {
        live_arm_params(&self.setup.params, self.hold)
    }

    /// The error that stopped the loop.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Whether the loop advances with the frames.
    pub fn running(&self) -> bool {
        !self.paused && self.error.is_none() && self.stepper.is_some()
    }

    /// The loop's time, s.
    pub fn time(&self) -> f64 {
        self.stepper.as_ref().map_or(0.0, ArmStepper::time)
    }

    /// The recent samples.
    pub fn window(&self) -> Option<&ArmRun> {
        self.window.as_ref()
    }

    /// The newest sample's `p1..p3` columns (`x`: the tool, `fe`: the force on it).
    pub fn last3(&self, p: &str) -> Option<P3> {
        let w = self.window.as_ref().filter(|w| !w.is_empty())?;
        let row = w.row(w.len() - 1);
        let c = |i: usize| w.col(&format!("{p}{i}")).map(|c| row[c]);
        Some([c(1)?, c(2)?, c(3)?])
    }

    /// The tool's position now, m.
    pub fn tool(&self) -> Option<P3> {
        self.last3("x")
    }

    /// One animation frame `wall_s` seconds after the last, with the hand (if one pulls); the
    /// RK4 steps taken.
    pub fn frame(&mut self, wall_s: f64, hand: Option<ArmHand>) -> u64 {
        if !self.running() {
            return 0;
        }
        let dt = self.setup.params.sim.dt;
        let steps = frame_steps(wall_s, self.speed, dt, &mut self.carry);
        let ext = hand.map_or(ArmExternal::None, |h| h.external());
        let (Some(st), Some(w)) = (self.stepper.as_mut(), self.window.as_mut()) else {
            return 0;
        };
        if let Err(e) = st.advance(steps, ext, &mut w.data) {
            self.error = Some(format!("{}: {e}", self.setup.scenario));
        }
        let width = w.width();
        let rows = w.len();
        if rows > 2 * self.keep {
            w.data.drain(..(rows - self.keep) * width);
        }
        steps
    }

    fn scene_raw(&mut self) -> Option<Scene> {
        let (st, w, data) = (
            self.stepper.as_ref()?,
            self.window.as_ref()?,
            self.data.as_mut()?,
        );
        // The path of the last PATH_S seconds (the rows' times increase).
        let from = match (w.col("t"), w.len()) {
            (Some(c), n) if n > 0 => {
                let since = w.row(n - 1)[c] - PATH_S;
                crate::plot::spec::partition(n, |i| w.row(i)[c] < since)
            }
            _ => 0,
        };
        Scene::of_rows(w, st.closed_loop().model(), data, usize::MAX, from)
    }

    /// The live scene: the arm at the newest sample, the path of the last seconds, the targets,
    /// the table, the force; fitted to the rest pose.
    pub fn scene(&mut self) -> Option<Scene> {
        let mut s = self.scene_raw()?;
        if let Some((centre, radius)) = self.fit {
            s.centre = centre;
            s.radius = radius;
        }
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handson::{HAND_DAMPING, HAND_STIFFNESS};
    use serde_json::json;

    fn panda(sets: Vec<(String, serde_json::Value)>) -> ArmSetup {
        ArmSetup::new(Robot::Panda, "panda-free", sets).unwrap()
    }

    fn run(d: &mut ArmDriver, seconds: f64, hand: Option<ArmHand>) {
        for _ in 0..(seconds * 60.0).round() as usize {
            d.frame(1.0 / 60.0, hand);
        }
    }

    fn hand(at: P3) -> ArmHand {
        ArmHand {
            anchor: at,
            stiffness: HAND_STIFFNESS,
            damping: HAND_DAMPING,
        }
    }

    fn dist(a: P3, b: P3) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    #[test]
    fn the_panda_yields_like_springs_in_series_and_springs_back() {
        let mut d = ArmDriver::new(&panda(Vec::new()), Hold::Fixed);
        assert!(d.running(), "{:?}", d.error());
        run(&mut d, 0.5, None);
        let rest = d.tool().unwrap();
        let anchor = [rest[0], rest[1] + 0.05, rest[2]];
        run(&mut d, 2.0, Some(hand(anchor)));
        let pulled = d.tool().unwrap();
        // The hand's 500 N/m in series with Kd = 100 N/m: 500 / 600 of the 5 cm.
        let want = 0.05 * 500.0 / 600.0;
        let got = pulled[1] - rest[1];
        assert!(
            (got - want).abs() < 0.03 * want,
            "pulled {got}, want {want}"
        );
        assert!(dist(pulled, rest) < 1.02 * got.abs(), "along the pull");
        let fe = d.last3("fe").unwrap();
        assert!(
            (fe[1] + HAND_STIFFNESS * (anchor[1] - pulled[1])).abs() < 0.5,
            "Fe is the tool's pull back on the hand: {fe:?}"
        );
        // Md = 1 kg, Bd = 60 N s/m, Kd = 100 N/m: overdamped, the slow pole at 1.72 1/s.
        run(&mut d, 3.0, None);
        let back = dist(d.tool().unwrap(), rest);
        assert!(back < 0.001, "springs back: {back}");
        assert!((d.time() - 5.5).abs() < 2e-3, "real time: {}", d.time());
        let w = d.window().unwrap();
        assert!(w.len() > 2000 && w.len() <= 2 * d.keep, "{}", w.len());
    }

    #[test]
    fn a_stiffer_kd_acts_at_once_and_a_new_scenario_starts_again() {
        let mut d = ArmDriver::new(&panda(Vec::new()), Hold::Fixed);
        run(&mut d, 0.5, None);
        let rest = d.tool().unwrap();
        let h = hand([rest[0], rest[1] + 0.05, rest[2]]);
        let stiff = panda(vec![(
            "impedance.stiffness".into(),
            json!([1000.0, 1000.0, 1000.0]),
        )]);
        let t = d.time();
        d.set_setup(&stiff);
        assert_eq!(d.time(), t, "the loop carries on");
        run(&mut d, 2.0, Some(h));
        let got = d.tool().unwrap()[1] - rest[1];
        let want = 0.05 * 500.0 / 1500.0;
        assert!(
            (got - want).abs() < 0.05 * want,
            "pulled {got}, want {want}"
        );
        let table = ArmSetup::new(Robot::Panda, "panda-table", Vec::new()).unwrap();
        d.set_setup(&table);
        assert_eq!(d.time(), 0.0, "another trajectory starts again");
        assert!(d.running());
        d.paused = true;
        assert_eq!(d.frame(0.1, None), 0);
        d.paused = false;
        d.set_hold(Hold::Paper);
        assert_eq!(d.live(), table.params, "the scenario's own trajectory");
    }

    #[test]
    fn the_scene_stays_fitted_to_the_rest_pose() {
        let mut d = ArmDriver::new(&panda(Vec::new()), Hold::Fixed);
        let first = d.scene().unwrap();
        run(&mut d, 0.3, None);
        let rest = d.tool().unwrap();
        run(
            &mut d,
            1.0,
            Some(hand([rest[0] + 0.1, rest[1], rest[2] + 0.1])),
        );
        let s = d.scene().unwrap();
        assert_eq!((s.centre, s.radius), (first.centre, first.radius));
        assert!(
            dist(s.tool.0, d.tool().unwrap()) < 1e-12,
            "the tool is drawn where it is"
        );
        assert!(s.path.len() > 10);
    }

    #[test]
    fn the_scrolling_plots_end_where_the_tool_is_and_the_path_is_the_last_seconds() {
        use crate::robot::plots::ArmPlot;
        let mut d = ArmDriver::new(&panda(Vec::new()), Hold::Fixed);
        run(&mut d, 0.5, None);
        let rest = d.tool().unwrap();
        run(&mut d, 6.5, Some(hand([rest[0], rest[1] + 0.05, rest[2]])));
        let tool = d.tool().unwrap();
        let s = d.scene().unwrap();
        let w = d.window().unwrap();
        let t = w.series("t");
        // The newest sample's time (the loop's own may be a step further).
        let now = t[t.len() - 1];
        assert!((d.time() - now).abs() < 2e-3);
        assert!(
            now - t[0] >= WINDOW_S,
            "the window holds the plots' {WINDOW_S} s"
        );
        for (k, axis) in [(ArmPlot::X, 0), (ArmPlot::Y, 1), (ArmPlot::Z, 2)] {
            let c = k.live_chart(w, WINDOW_S, 300);
            assert_eq!(c.x_range, Some((now - WINDOW_S, now)), "{k:?} scrolls");
            let x = c.lines.iter().find(|l| l.label.starts_with("X (")).unwrap();
            let last = *x.points.last().unwrap();
            assert_eq!(last, (now, tool[axis] * 1e3), "{k:?} ends at the tool");
            assert!(x.points.iter().all(|p| p.0 >= now - WINDOW_S), "{k:?}");
            assert!(
                x.points.len() <= 2 * 300 + 1,
                "downsampled: {}",
                x.points.len()
            );
        }
        // The pull along y shows on the y plot: it rose by the tool's pull over the window.
        let y = ArmPlot::Y.live_chart(w, WINDOW_S, 300);
        let x = y.lines.iter().find(|l| l.label == "X (y)").unwrap();
        let top = x.points.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!(top - rest[1] * 1e3 > 35.0, "pulled some 42 mm: {top}");
        let fe = ArmPlot::Force.live_chart(w, WINDOW_S, 300);
        let norm = fe.lines.iter().find(|l| l.label == "|Fe|").unwrap();
        let f = d.last3("fe").unwrap();
        let want = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((norm.points.last().unwrap().1 - want).abs() < 1e-12);
        let tau = ArmPlot::Torques.live_chart(w, WINDOW_S, 300);
        assert_eq!(
            tau.lines
                .iter()
                .filter(|l| l.label.starts_with('τ'))
                .count(),
            7
        );
        let (_, top) = tau.y_range.unwrap();
        let limits: Vec<_> = tau.lines.iter().filter(|l| l.dashed).collect();
        assert!(!limits.is_empty() && limits.iter().all(|l| l.points[0].1.abs() <= top));
        assert_eq!(limits[0].label, "effort limits");
        assert!(
            y.lines.iter().all(|l| !l.dashed),
            "the scrolling series are solid"
        );
        // The view's path covers the last PATH_S seconds only: it starts at the tool's sample
        // of PATH_S seconds ago.
        let (x1, x2, x3) = (w.series("x1"), w.series("x2"), w.series("x3"));
        let start = (0..w.len())
            .find(|&i| [x1[i], x2[i], x3[i]] == s.path[0])
            .map(|i| t[i]);
        assert!(
            start.is_some_and(|s| s >= now - PATH_S && s < now - PATH_S + 0.01),
            "the path starts at {start:?}, now {now}"
        );
        assert!(dist(*s.path.last().unwrap(), tool) < 0.01);
    }
}
