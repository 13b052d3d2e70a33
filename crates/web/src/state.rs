//! The page's state, in one place: the [`Lab`], given to every component through Leptos context
//! ([`Lab::provide`], [`use_lab`]) and to the runner and the renderer as a copy of its handles.
//!
//! Each fact is stored once. The parameters in force are [`Lab::params`] (the scheduler keeps
//! only their generation); the run on screen is [`Lab::shown`], with whether it is exact and its
//! metrics (the number of samples, the time under the scrubber and the export's run are read from
//! it, never copied). Runs are behind an [`Rc`]: a draw clones the `Rc` out of the signal and
//! holds no borrow of the state while it draws.

use std::cell::OnceCell;
use std::rc::Rc;

use impedance_core::{Metrics, Params, Run};
use leptos::prelude::*;

use crate::controls::DEFAULT_TORQUE_LIMIT;
use crate::lessons::{self, Step};
use crate::plot::{PlotKind, View};
use crate::robot::setup::ArmSetup;
use crate::robot::view3d::Camera;
use crate::switches::Memory;

/// The page's mode: the 5-second runs or hands-on. It is the lessons' type, since a lesson step
/// names the mode it runs in.
pub use crate::lessons::Mode as PageMode;

/// The step of the coarse preview run while a control moves, s.
pub const PREVIEW_DT: f64 = 1e-3;

/// How many messages the page keeps (the oldest go first).
const MAX_MESSAGES: usize = 8;

/// A run with what the page shows of it.
#[derive(Clone, Debug)]
pub struct Shown {
    /// The run.
    pub run: Rc<Run>,
    /// Its metrics, computed when first asked for (by the metrics panel, after the plots are
    /// drawn: they are not on the way from a slider to its redraw).
    metrics: Rc<OnceCell<Metrics>>,
    /// It is the exact run of its parameters (the scenario's step), not a preview.
    pub exact: bool,
}

impl Shown {
    /// A run to show.
    pub fn new(run: Run, exact: bool) -> Shown {
        Shown {
            run: Rc::new(run),
            metrics: Rc::default(),
            exact,
        }
    }

    /// The run's metrics.
    pub fn metrics(&self) -> &Metrics {
        self.metrics.get_or_init(|| Metrics::of(&self.run))
    }
}

/// How long the last finished run took to simulate and to draw, ms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Simulation, ms.
    pub sim_ms: f64,
    /// Drawing, every canvas it was drawn on, ms.
    pub draw_ms: f64,
    /// Drawing of the canvases on screen, what the page waited for, ms.
    pub screen_ms: f64,
}

/// The arm's animation.
#[derive(Clone, Copy)]
pub struct Playback {
    /// The sample under the scrubber.
    pub index: RwSignal<usize>,
    /// Playing.
    pub playing: RwSignal<bool>,
    /// Simulated seconds per second of play.
    pub speed: RwSignal<f64>,
}

/// The view each plot shows (its default until the user picks another).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Views(Vec<(PlotKind, View)>);

impl Views {
    /// The view of a plot.
    pub fn of(&self, kind: PlotKind) -> View {
        self.0
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(kind.default_view(), |(_, v)| *v)
    }

    /// Picks the view of a plot.
    pub fn set(&mut self, kind: PlotKind, view: View) {
        self.0.retain(|(k, _)| *k != kind);
        self.0.push((kind, view));
    }
}

/// The lesson step on screen: which lesson (and its variant), which step, and the answer picked
/// (counted from 0) or the number typed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LessonAt {
    /// Index into [`lessons::list`].
    pub lesson: usize,
    /// Index of the step.
    pub step: usize,
    /// The choice picked, once picked (for a numeric prediction: 0 once a number is typed).
    pub picked: Option<usize>,
    /// The variant's seed (`?seed=N`), if any ([`lessons::variant`]).
    pub seed: Option<u64>,
    /// The number typed, for a numeric prediction.
    pub typed: Option<f64>,
}

impl LessonAt {
    /// The lesson (its variant).
    pub fn lesson(&self) -> Option<&'static lessons::Lesson> {
        lessons::get(self.lesson, self.seed)
    }

    /// The step's data.
    pub fn step(&self) -> Option<&'static Step> {
        self.lesson()?.steps.get(self.step)
    }
}

/// The hands-on loop as the controls show it (updated a few times a second, not per frame).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LiveStatus {
    /// The loop's time, s.
    pub t: f64,
    /// Advancing (not paused, not stopped).
    pub running: bool,
    /// The error that stopped it.
    pub error: Option<String>,
    /// The impedance achieved over the window (docs/model.md §16), per axis.
    pub fit: [Option<impedance_core::apparent::Apparent>; 2],
}

/// A URDF arm's run on screen: the run, its arm's model (for the 3-D view) and its metrics.
#[derive(Clone, Debug)]
pub struct ArmShown {
    /// The run.
    pub run: impedance_core::arm::ArmRun,
    /// Its arm.
    pub model: impedance_core::multibody::Model,
    /// Its metrics.
    pub metrics: impedance_core::arm::ArmMetrics,
    /// The exact run of its setup; `false`: the coarser preview while a control moves
    /// ([`crate::robot::runner::preview_of`]).
    pub exact: bool,
}

/// A URDF arm on the page (docs/model.md §18); the planar state above is left as it is.
#[derive(Clone, Copy)]
pub struct ArmLab {
    /// The URDF arm's setup; `None`: the paper's planar arm.
    pub setup: RwSignal<Option<ArmSetup>, LocalStorage>,
    /// Its run on screen (the last good one when a run failed).
    pub shown: RwSignal<Option<Rc<ArmShown>>, LocalStorage>,
    /// The pinned run, drawn grey under the current one.
    pub ghost: RwSignal<Option<Rc<ArmShown>>, LocalStorage>,
    /// The last run's or the last file's error.
    pub error: RwSignal<Option<String>>,
    /// The sample the 3-D view shows (`usize::MAX`: the last).
    pub index: RwSignal<usize>,
    /// The 3-D view's camera.
    pub camera: RwSignal<Camera>,
    /// A run is being computed.
    pub busy: RwSignal<bool>,
}

impl ArmLab {
    fn new(setup: Option<ArmSetup>) -> ArmLab {
        ArmLab {
            setup: RwSignal::new_local(setup),
            shown: RwSignal::new_local(None),
            ghost: RwSignal::new_local(None),
            error: RwSignal::new(None),
            index: RwSignal::new(usize::MAX),
            camera: RwSignal::new(Camera::default()),
            busy: RwSignal::new(false),
        }
    }

    /// Whether a URDF arm is on the page (tracked).
    pub fn on(&self) -> bool {
        self.setup.with(Option::is_some)
    }
}

/// The page's reactive state. `Copy`: every field is a handle into Leptos' arena.
#[derive(Clone, Copy)]
pub struct Lab {
    /// The parameters in force: what the controls show and what the next run computes.
    pub params: RwSignal<Params>,
    /// The run on screen (the last good one when a run failed); `None` before the first.
    pub shown: RwSignal<Option<Shown>, LocalStorage>,
    /// The pinned run, drawn as a grey ghost under the current one.
    pub ghost: RwSignal<Option<Shown>, LocalStorage>,
    /// The last run's error, for the error line (`None`: it succeeded).
    pub error: RwSignal<Option<String>>,
    /// Messages about rejected input (URL values, typed numbers), newest last.
    pub messages: RwSignal<Vec<String>>,
    /// The last finished run's timings.
    pub timings: RwSignal<Timings>,
    /// The arm's animation.
    pub playback: Playback,
    /// The torque limit restored when the limit is switched back on, N m.
    pub torque_memory: RwSignal<f64>,
    /// Each plot's view.
    pub views: RwSignal<Views>,
    /// The mode: the 5-second runs (the default) or hands-on.
    pub mode: RwSignal<PageMode>,
    /// Presenter mode: large type, thick lines, the lesson step's controls only.
    pub present: RwSignal<bool>,
    /// The values the switches turned off ([`crate::switches`]).
    pub memory: RwSignal<Memory>,
    /// The lesson step on screen.
    pub lesson: RwSignal<Option<LessonAt>>,
    /// The list of lessons is open.
    pub lessons_open: RwSignal<bool>,
    /// The hands-on loop's status.
    pub live: RwSignal<LiveStatus>,
    /// The URDF arm, when one is picked.
    pub arm: ArmLab,
}

/// The page's state from the context (every component runs under [`Lab::provide`]).
pub fn use_lab() -> Lab {
    expect_context::<Lab>()
}

impl Lab {
    /// The state of a page opened with these parameters and messages (from the URL).
    pub fn new(params: Params, arm: Option<ArmSetup>, messages: Vec<String>) -> Lab {
        let torque = params
            .controller
            .torque_limit
            .unwrap_or(DEFAULT_TORQUE_LIMIT);
        Lab {
            params: RwSignal::new(params),
            shown: RwSignal::new_local(None),
            ghost: RwSignal::new_local(None),
            error: RwSignal::new(None),
            messages: RwSignal::new(messages),
            timings: RwSignal::new(Timings::default()),
            playback: Playback {
                index: RwSignal::new(0),
                playing: RwSignal::new(false),
                speed: RwSignal::new(0.5),
            },
            torque_memory: RwSignal::new(torque),
            views: RwSignal::new(Views::default()),
            mode: RwSignal::new(PageMode::Runs),
            present: RwSignal::new(false),
            memory: RwSignal::new(Memory::default()),
            lesson: RwSignal::new(None),
            lessons_open: RwSignal::new(false),
            live: RwSignal::new(LiveStatus::default()),
            arm: ArmLab::new(arm),
        }
    }

    /// Gives this state to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Adds a message (a repeat of the last one is dropped; the oldest go beyond eight).
    pub fn say(&self, m: String) {
        self.messages.update(|v| {
            if v.last() != Some(&m) {
                v.push(m);
            }
            if v.len() > MAX_MESSAGES {
                let extra = v.len() - MAX_MESSAGES;
                v.drain(..extra);
            }
        });
    }

    /// Puts a finished run on screen (its error line cleared). The scrubber stays where it is
    /// while playing within the run, else goes to the end.
    pub fn show_run(&self, run: Run, exact: bool) {
        let n = run.samples.len();
        self.shown.set(Some(Shown::new(run, exact)));
        let pb = self.playback;
        if !pb.playing.get_untracked() || pb.index.get_untracked() >= n {
            pb.index.set(n.saturating_sub(1));
        }
        if self.error.with_untracked(Option::is_some) {
            self.error.set(None);
        }
    }

    /// Shows a run's error (`text`, from [`crate::errors::describe`]); the last good run stays on screen.
    pub fn show_error(&self, text: &str, exact: bool) {
        let has_run = self.shown.with_untracked(Option::is_some);
        self.error.set(Some(error_line(text, exact, has_run)));
    }

    /// The run on screen (a clone of its handle: no borrow is held).
    pub fn shown_now(&self) -> Option<Shown> {
        self.shown.with_untracked(Clone::clone)
    }

    /// The pinned run.
    pub fn ghost_now(&self) -> Option<Rc<Run>> {
        self.ghost
            .with_untracked(|g| g.as_ref().map(|g| g.run.clone()))
    }

    /// The exact run of the parameters in force, when it is the one on screen.
    pub fn exact_run(&self) -> Option<Rc<Run>> {
        let shown = self.shown_now()?;
        let same = self.params.with_untracked(|p| *p == shown.run.params);
        (shown.exact && same).then_some(shown.run)
    }

    /// Pins the run on screen as the ghost.
    pub fn pin(&self) {
        self.ghost.set(self.shown_now());
    }

    /// Removes the ghost.
    pub fn unpin(&self) {
        self.ghost.set(None);
    }

    /// The lesson step on screen (tracked).
    pub fn step(&self) -> Option<&'static Step> {
        self.lesson.with(|l| l.and_then(|l| l.step()))
    }

    /// Whether the lesson step on screen asks to look at plot or panel `name` (tracked).
    pub fn looking(&self, name: &str) -> bool {
        self.step()
            .is_some_and(|s| s.look.iter().any(|n| n == name))
    }

    /// The zoom of fonts and lines on the canvases: 1.4 in presenter mode (readable on a
    /// projector, and the title, legend and axes leave the plot its room), 1 otherwise
    /// (untracked).
    pub fn zoom(&self) -> f64 {
        if self.present.get_untracked() {
            1.4
        } else {
            1.0
        }
    }

    /// Whether plot or panel `name` is veiled until the student picks an answer (tracked).
    pub fn veiled(&self, name: &str) -> bool {
        let unanswered = self.lesson.with(|l| l.is_some_and(|l| l.picked.is_none()));
        unanswered && self.step().is_some_and(|s| s.veils()) && self.looking(name)
    }

    /// Whether the control `name` (a slider path, a switch id, a menu path) is shown: always,
    /// but in presenter mode during a lesson, where only the step's controls are (tracked).
    pub fn control_shown(&self, name: &str) -> bool {
        if !self.present.get() {
            return true;
        }
        self.step().is_none_or(|s| s.shows_control(name))
    }

    /// The number of samples of the run on screen (untracked).
    pub fn shown_len(&self) -> usize {
        self.shown
            .with_untracked(|s| s.as_ref().map_or(0, |s| s.run.samples.len()))
    }

    /// The number of samples of the run on screen (tracked).
    pub fn samples(&self) -> usize {
        self.shown
            .with(|s| s.as_ref().map_or(0, |s| s.run.samples.len()))
    }

    /// The time of the sample under the scrubber, s (tracked).
    pub fn time_now(&self) -> f64 {
        let i = self.playback.index.get();
        self.shown.with(|s| {
            s.as_ref()
                .and_then(|s| {
                    let n = s.run.samples.len();
                    s.run.samples.get(i.min(n.saturating_sub(1)))
                })
                .map_or(0.0, |x| x.t)
        })
    }
}

/// The coarse preview of a run: the step raised to [`PREVIEW_DT`] (for a sampled loop, to the
/// largest step at most that long that is a whole fraction of the control period, so that the
/// preview of 2 kHz control is valid too), samples kept as far apart as the exact run's (at
/// least one step).
pub fn preview_of(p: &Params) -> Params {
    let mut c = p.clone();
    let coarse = match p.controller.rate_hz {
        Some(rate) if rate > 0.0 => {
            let period = 1.0 / rate;
            period / (period / PREVIEW_DT).ceil().max(1.0)
        }
        _ => PREVIEW_DT,
    };
    if p.sim.dt < coarse {
        let rec = p.sim.dt * f64::from(p.sim.record_every);
        c.sim.dt = coarse;
        c.sim.record_every = ((rec / coarse).round() as u32).max(1);
    }
    c
}

/// The error line: the error, whether it came from a preview, and what the plots show.
pub fn error_line(text: &str, exact: bool, has_run: bool) -> String {
    let note = if exact {
        String::new()
    } else {
        format!(
            " (in the {} ms preview; the exact run follows)",
            PREVIEW_DT * 1e3
        )
    };
    let tail = if has_run {
        " The plots show the last good run."
    } else {
        " There is no earlier good run to show: change a parameter or reset to the paper's values."
    };
    format!("{text}{note}.{tail}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::Scenario;

    #[test]
    fn the_preview_keeps_the_recording_interval() {
        let p = Params::preset(Scenario::Paper1);
        let c = preview_of(&p);
        assert_eq!(c.sim.dt, PREVIEW_DT);
        let rec = |q: &Params| q.sim.dt * f64::from(q.sim.record_every);
        assert!((rec(&c) - rec(&p)).abs() < 1e-12);
        let mut coarse = p.clone();
        coarse.sim.dt = 2e-3;
        assert_eq!(
            preview_of(&coarse),
            coarse,
            "already coarse: the preview is exact"
        );
    }

    #[test]
    fn the_preview_of_a_sampled_loop_is_valid_at_every_offered_rate() {
        let mut p = Params::preset(Scenario::Paper3);
        for rate in crate::controls::RATES {
            p.controller.rate_hz = Some(rate);
            p.controller.delay_ticks = 1;
            let c = preview_of(&p);
            assert!(c.validate().is_ok(), "{rate} Hz: {:?}", c.validate());
            assert!(
                c.sim.dt <= PREVIEW_DT && c.sim.dt >= p.sim.dt,
                "{rate} Hz: dt {}",
                c.sim.dt
            );
        }
        p.controller.rate_hz = Some(250.0);
        assert_eq!(preview_of(&p).sim.dt, PREVIEW_DT);
    }

    #[test]
    fn the_error_line_says_what_the_plots_show() {
        assert!(error_line("Divergence: x", false, true).contains("preview"));
        assert!(error_line("Divergence: x", true, true).ends_with("the last good run."));
        assert!(error_line("Unreachable start: y", true, false).contains("no earlier good run"));
    }

    #[test]
    fn views_default_per_plot() {
        let mut v = Views::default();
        assert_eq!(v.of(PlotKind::Torque), PlotKind::Torque.default_view());
        v.set(PlotKind::Torque, View::Full);
        v.set(PlotKind::Torque, View::After(0.1));
        assert_eq!(v.of(PlotKind::Torque), View::After(0.1));
        assert_eq!(v.of(PlotKind::X1), View::Full);
    }
}
