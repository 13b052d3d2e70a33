//! When to compute what: the page's scheduler as a pure state machine (no browser call, tested
//! natively).
//!
//! The policy: **newest input wins**, and **the exact run whenever it is fast enough**. An edit
//! bumps the parameters' *generation* and queues one *job* task, so that every input event
//! already waiting is applied first and one run serves them all. The job asks for a run of the
//! newest generation:
//!
//! - **live**: the exact run (the scenario's step) at once, when it is predicted to simulate
//!   within [`LIVE_BUDGET_MS`] ([`Scheduler::live`]: its steps times the cheapest cost per step
//!   of the last [`LIVE_WINDOW`] exact runs, so that runs slowed by previews drawn beside them,
//!   or by the JIT's first runs, do not drop a whole drag to previews, and parameters with more
//!   steps fall back at once): the page follows the slider with exact runs while they fit in
//!   two frames, and falls back to previews when they stop fitting;
//! - **preview** otherwise: a coarse run ([`crate::state::PREVIEW_DT`]), and the exact run after
//!   [`SETTLE_MS`] of quiet, or at once when the control comes to rest.
//!
//! Runs are computed one at a time (by the Web Worker); while one computes, only the newest
//! request waits (an older waiting one is replaced). An answer newer than the run on screen is
//! shown even when newer input has come since (the plots follow a fast drag at the worker's
//! pace); an older one, or an error that is no longer the newest generation's, is dropped as
//! stale. Runs are drawn on the canvases on screen only until the control has been quiet for
//! [`SETTLE_MS`]; then the exact run is drawn on every canvas ([`Command::DrawAll`] when it was
//! already on screen). Letting a moving control go only hurries the exact run after a preview:
//! the canvases off screen are nobody's wait (they are drawn when they scroll in), and a held
//! arrow key lets go at every step. A change made in one go (a select, a button, a typed value)
//! has its exact run drawn on every canvas at once.
//!
//! The driver ([`crate::runner`]) feeds it events and carries out the [`Command`]s each returns:
//! [`Scheduler::edit`] → ([`Command::QueueJob`]) → [`Scheduler::take_job`] (the job runs) →
//! ([`Command::Send`]) → [`Scheduler::answered`] → (show it; [`Command::ArmTimer`]) →
//! [`Scheduler::timer_fired`] → ([`Command::Send`] of the exact run, or [`Command::DrawAll`]).

use std::collections::VecDeque;

/// Quiet time after the last input before the control counts as at rest (the exact run after a
/// preview, the drawing of every canvas), ms.
pub const SETTLE_MS: u32 = 150;

/// The exact run is computed live while the slider moves when it is predicted to simulate within
/// this long, ms: two frames (docs/performance.md has the measurements behind the figure).
pub const LIVE_BUDGET_MS: f64 = 33.0;

/// How many of the last exact runs [`Scheduler::live`] takes the cheapest cost per step of.
pub const LIVE_WINDOW: usize = 5;

/// A parameter generation.
pub type Generation = u64;

/// A request for one run, computed by the worker (or the main thread without one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Request {
    /// The request's id (unique, increasing; echoed by the answer).
    pub id: u64,
    /// The generation of the parameters it is for (the newest when it was made).
    pub generation: Generation,
    /// The exact run (the scenario's step); `false`: its coarse preview.
    pub exact: bool,
}

/// What the driver must do, in order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Queue a job that calls [`Scheduler::take_job`] (after the input events of this task).
    QueueJob,
    /// Compute this run of the parameters in force and answer [`Scheduler::answered`] with its
    /// id. (Runs are sent only for the newest generation, so "the parameters in force" are
    /// its parameters.)
    Send(Request),
    /// (Re)start the timer; it calls [`Scheduler::timer_fired`].
    ArmTimer {
        /// Delay, ms.
        delay_ms: u32,
    },
    /// Stop the timer.
    CancelTimer,
    /// Draw the run on screen on every canvas (it was drawn on those on screen only).
    DrawAll,
}

/// Which canvases a shown answer is drawn on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrawOn {
    /// The canvases on screen (the others stay dirty): the control is moving.
    Screen,
    /// Every canvas: the exact run of the newest parameters after quiet.
    Every,
}

/// What to do with an answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Show it (the run, or its error).
    Show {
        /// Where to draw it.
        on: DrawOn,
        /// The time stamp of the earliest input it answers (for the latency record), ms; `None`
        /// when it answers none. An exact run answers every input up to its generation, those
        /// a preview answered first included (their latency to the exact run); a preview, the
        /// inputs no preview answered yet.
        since: Option<f64>,
    },
    /// Drop it: the screen already shows something newer, or it is an outdated error.
    Stale,
}

/// What the screen shows: the newest answer shown (a run or an error).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Screen {
    generation: Generation,
    exact: bool,
    /// Drawn on every canvas (or an error: nothing more to draw).
    all: bool,
}

/// The scheduler's state. Every fact here is about scheduling; the parameters themselves and
/// the runs live in [`crate::state::Lab`].
#[derive(Clone, Debug, Default)]
pub struct Scheduler {
    /// The generation of the newest parameters.
    newest: Generation,
    /// A job task is queued.
    queued: bool,
    /// The control was let go since the parameters last changed: the exact run after a preview
    /// is asked for at once.
    released: bool,
    /// The last change came with its release (a select, a button, a typed value, a slider set
    /// in one step): a change made in one go, whose exact run is drawn on every canvas at once.
    discrete: bool,
    /// No input for [`SETTLE_MS`] since the parameters last changed: the exact run is drawn on
    /// every canvas.
    rest: bool,
    /// The timer is armed.
    timer: bool,
    /// The request being computed.
    running: Option<Request>,
    /// The request waiting for it (always of the newest generation when it was made).
    waiting: Option<Request>,
    /// The inputs not yet answered on screen by an exact run: the generation each made, its
    /// time stamp, and whether a preview answered it.
    pending: VecDeque<(Generation, f64, bool)>,
    /// What the screen shows; `None` before the first answer.
    screen: Option<Screen>,
    /// The last exact runs' simulation times per step, ms, oldest first (at most
    /// [`LIVE_WINDOW`]).
    exact_ms: VecDeque<f64>,
    /// The steps of the exact run of the parameters in force ([`Scheduler::set_exact_steps`]).
    exact_steps: u64,
    /// The steps of the exact run of the parameters when the running request was sent.
    running_steps: u64,
    /// The last request id given.
    last_id: u64,
}

impl Scheduler {
    /// A scheduler whose first run is due (its job is queued, as after a release).
    pub fn starting() -> (Scheduler, Vec<Command>) {
        let mut s = Scheduler::default();
        let cmds = s.edit(true, true, None);
        (s, cmds)
    }

    /// An edit: `changed` when the parameters in force now differ from before, `released` when
    /// the control came to rest (a slider let go, a select or a button). `at` is the input's
    /// time stamp (ms), kept for the latency of the run that answers it.
    pub fn edit(&mut self, changed: bool, released: bool, at: Option<f64>) -> Vec<Command> {
        let mut out = Vec::new();
        if !changed && !released {
            return out;
        }
        if !changed {
            // Let go at the value in force.
            self.released = true;
            let exact_under_way = self.queued
                || self.exact_asked()
                || self
                    .screen
                    .is_some_and(|s| s.generation == self.newest && s.exact);
            if !exact_under_way {
                // A preview is on screen: its exact run at once.
                self.cancel(&mut out);
                self.arm(0, &mut out);
            }
            // (Else the job's or the run's answer follows; every canvas after quiet.)
            return out;
        }
        self.released = released;
        self.discrete = released;
        self.rest = false;
        self.cancel(&mut out);
        self.newest += 1;
        if let Some(t) = at {
            self.pending.push_back((self.newest, t, false));
        }
        if !self.queued {
            self.queued = true;
            out.push(Command::QueueJob);
        }
        out
    }

    /// The steps of the exact run of the parameters in force (`duration / dt`), for
    /// [`Scheduler::live`]'s prediction; 1 until set (a cost per run, as in most tests).
    pub fn set_exact_steps(&mut self, steps: u64) {
        self.exact_steps = steps;
    }

    /// Whether the exact run is computed at once while the control moves: its steps times the
    /// cheapest cost per step of the last [`LIVE_WINDOW`] exact runs is at most
    /// [`LIVE_BUDGET_MS`], or twice that while fewer are measured (docs/performance.md says
    /// why the cheapest, and why twice). `false` before any exact run.
    pub fn live(&self) -> bool {
        let cheapest = self.exact_ms.iter().copied().fold(f64::INFINITY, f64::min);
        let predicted = cheapest * self.exact_steps.max(1) as f64;
        predicted <= LIVE_BUDGET_MS
            || (self.exact_ms.len() < LIVE_WINDOW && predicted <= 2.0 * LIVE_BUDGET_MS)
    }

    /// Keeps an exact run's simulation time for [`Scheduler::live`].
    fn record_exact(&mut self, ms: f64, steps: u64) {
        if self.exact_ms.len() == LIVE_WINDOW {
            self.exact_ms.pop_front();
        }
        self.exact_ms.push_back(ms / steps.max(1) as f64);
    }

    /// The queued job task runs: asks for the run of the newest parameters. `coarse_is_exact`
    /// when their preview would be the exact run (their step is no finer than the preview's).
    pub fn take_job(&mut self, coarse_is_exact: bool) -> Vec<Command> {
        if !std::mem::take(&mut self.queued) {
            return Vec::new(); // a spurious task
        }
        let exact = coarse_is_exact || self.live();
        self.ask(exact)
    }

    /// Asks for a run of the newest generation: sent at once when nothing computes, else it
    /// waits (replacing an older waiting request).
    fn ask(&mut self, exact: bool) -> Vec<Command> {
        self.last_id += 1;
        let req = Request {
            id: self.last_id,
            generation: self.newest,
            exact,
        };
        if self.running.is_none() {
            self.running = Some(req);
            self.running_steps = self.exact_steps;
            vec![Command::Send(req)]
        } else {
            self.waiting = Some(req);
            Vec::new()
        }
    }

    /// The request `id` answered: `ok` with a run, else with an error; `sim_ms` is the
    /// simulation's time. Returns whether (and where) to show it, and what to do next (the
    /// waiting request goes to the worker first, so that it computes while this one is drawn).
    pub fn answered(&mut self, id: u64, ok: bool, sim_ms: f64) -> (Verdict, Vec<Command>) {
        let Some(req) = self.running.filter(|r| r.id == id) else {
            return (Verdict::Stale, Vec::new()); // unknown, or answered twice
        };
        self.running = None;
        let mut out = Vec::new();
        if req.exact && ok {
            self.record_exact(sim_ms, self.running_steps);
        }
        if let Some(next) = self.waiting.take() {
            // A waiting request made stale by newer input is not sent: the newer input's
            // queued job asks again.
            if next.generation == self.newest {
                self.running = Some(next);
                self.running_steps = self.exact_steps;
                out.push(Command::Send(next));
            }
        }
        let newest = req.generation == self.newest && !self.queued;
        let newer = match self.screen {
            None => true,
            Some(s) => {
                req.generation > s.generation
                    || (req.generation == s.generation && req.exact && !s.exact)
            }
        };
        // A run newer than the screen is shown; an error only when it is the newest word.
        if !newer || (!ok && !newest) {
            return (Verdict::Stale, out);
        }
        let all = !ok || (req.exact && newest && (self.rest || self.discrete));
        self.screen = Some(Screen {
            generation: req.generation,
            exact: req.exact,
            all,
        });
        let since = self.answer_inputs(req);
        if newest {
            if !req.exact {
                // Its exact run follows: after quiet, or at once when let go.
                self.arm(if self.released { 0 } else { SETTLE_MS }, &mut out);
            } else if !all {
                // Drawn on screen while the control moves: every canvas once it rests.
                self.arm(SETTLE_MS, &mut out);
            }
        }
        let on = if all { DrawOn::Every } else { DrawOn::Screen };
        (Verdict::Show { on, since }, out)
    }

    /// The inputs a shown run answers: an exact run, every input up to its generation; a
    /// preview, those no preview answered yet. Returns the earliest one's time stamp.
    fn answer_inputs(&mut self, req: Request) -> Option<f64> {
        let mut since = None;
        if req.exact {
            while let Some(&(g, t, _)) = self.pending.front() {
                if g > req.generation {
                    break;
                }
                since.get_or_insert(t);
                self.pending.pop_front();
            }
        } else {
            for (g, t, previewed) in &mut self.pending {
                if *g > req.generation {
                    break;
                }
                if !*previewed {
                    since.get_or_insert(*t);
                    *previewed = true;
                }
            }
        }
        since
    }

    /// The exact run of the newest generation is computing or waiting.
    fn exact_asked(&self) -> bool {
        [self.running, self.waiting]
            .iter()
            .flatten()
            .any(|r| r.generation == self.newest && r.exact)
    }

    fn cancel(&mut self, out: &mut Vec<Command>) {
        if std::mem::take(&mut self.timer) {
            out.push(Command::CancelTimer);
        }
    }

    fn arm(&mut self, delay_ms: u32, out: &mut Vec<Command>) {
        self.timer = true;
        out.push(Command::ArmTimer { delay_ms });
    }

    /// The timer fired: the control is at rest (quiet, or let go after a preview). Asks for the
    /// exact run of the newest parameters
    /// or has it drawn on every canvas, as far as that is not done or under way.
    pub fn timer_fired(&mut self) -> Vec<Command> {
        self.timer = false;
        if self.queued {
            // Input came since: its job asks, and its answer re-arms the timer.
            return Vec::new();
        }
        self.rest = true;
        let mut out = Vec::new();
        let asked = self.exact_asked();
        match self.screen {
            Some(s) if s.generation == self.newest && s.exact => {
                if !s.all {
                    self.screen = Some(Screen { all: true, ..s });
                    out.push(Command::DrawAll);
                }
            }
            _ if asked => {} // its answer comes at rest: drawn on every canvas
            _ => out.extend(self.ask(true)),
        }
        out
    }

    /// The newest generation.
    pub fn newest(&self) -> Generation {
        self.newest
    }

    /// The request being computed, if any (to compute it elsewhere when the worker fails).
    pub fn running(&self) -> Option<Request> {
        self.running
    }

    /// Nothing is queued, armed or computing: the page shows the exact run of its parameters
    /// (or its error) on every canvas.
    pub fn idle(&self) -> bool {
        !self.queued
            && !self.timer
            && self.running.is_none()
            && self.waiting.is_none()
            && self.screen
                == Some(Screen {
                    generation: self.newest,
                    exact: true,
                    all: true,
                })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Command::*;

    fn req(id: u64, generation: Generation, exact: bool) -> Request {
        Request {
            id,
            generation,
            exact,
        }
    }

    fn show(on: DrawOn, since: Option<f64>) -> Verdict {
        Verdict::Show { on, since }
    }

    /// A scheduler after its first cycle (a preview, then the exact run, which took `exact_ms`),
    /// idle; the next request id is 3.
    fn settled(exact_ms: f64) -> Scheduler {
        let (mut s, cmds) = Scheduler::starting();
        assert_eq!(cmds, vec![QueueJob]);
        assert_eq!(
            s.take_job(false),
            vec![Send(req(1, 1, false))],
            "no exact run measured yet: a preview"
        );
        assert_eq!(
            s.answered(1, true, 2.0),
            (show(DrawOn::Screen, None), vec![ArmTimer { delay_ms: 0 }])
        );
        assert_eq!(s.timer_fired(), vec![Send(req(2, 1, true))]);
        assert_eq!(
            s.answered(2, true, exact_ms),
            (show(DrawOn::Every, None), vec![])
        );
        assert!(s.idle());
        s
    }

    #[test]
    fn a_fast_exact_run_is_computed_live_while_the_slider_moves() {
        let mut s = settled(LIVE_BUDGET_MS);
        assert!(s.live());
        assert_eq!(s.edit(true, false, Some(10.0)), vec![QueueJob]);
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, true))]);
        // Drawn on screen while moving; every canvas once quiet.
        assert_eq!(
            s.answered(3, true, 20.0),
            (
                show(DrawOn::Screen, Some(10.0)),
                vec![ArmTimer {
                    delay_ms: SETTLE_MS
                }]
            )
        );
        assert!(!s.idle());
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    /// Slow exact runs do not end the live mode while one of the last five was fast; five slow
    /// ones do; the prediction scales with the steps of the parameters in force.
    #[test]
    fn the_live_mode_predicts_from_the_cheapest_recent_exact_run_per_step() {
        let budget = LIVE_BUDGET_MS;
        let mut s = settled(0.5 * budget);
        assert!(s.live());
        let steps = 50_000;
        s.set_exact_steps(steps);
        assert!(!s.live(), "that time was for a run of one step");
        let live_after = |s: &mut Scheduler, ms: f64| {
            s.record_exact(ms, steps);
            s.live()
        };
        assert!(live_after(&mut s, 0.9 * budget));
        for slow in [1.6, 1.4, 2.4, 1.2] {
            assert!(
                live_after(&mut s, slow * budget),
                "0.9 of it is one of the last five"
            );
        }
        assert!(
            !live_after(&mut s, 1.05 * budget),
            "the last five all over the budget"
        );
        assert!(live_after(&mut s, budget));
        s.set_exact_steps(2 * steps);
        assert!(!s.live(), "twice the steps: twice the budget predicted");
        s.set_exact_steps(steps / 2);
        assert!(s.live());
    }

    /// The first exact runs over the budget but within twice it keep the live mode while they
    /// measure the machine; five such runs end it.
    #[test]
    fn the_first_exact_runs_measure_the_machine_live() {
        let slow = 1.5 * LIVE_BUDGET_MS;
        let mut s = settled(slow);
        assert!(s.live(), "one run measured");
        for _ in 0..3 {
            s.record_exact(slow, 1);
            assert!(s.live(), "fewer than five");
        }
        s.record_exact(slow, 1);
        assert!(!s.live(), "five over the budget");
        assert!(
            !settled(2.0 * LIVE_BUDGET_MS + 0.1).live(),
            "beyond twice: previews at once"
        );
    }

    /// An exact run's cost is per step of the parameters it was sent with, even when the
    /// parameters in force changed while it computed.
    #[test]
    fn an_exact_runs_cost_is_per_step_of_the_run_sent() {
        let mut s = settled(1e-4); // a run of "one step": 1e-4 ms a step
        s.set_exact_steps(50_000);
        assert!(s.live(), "5 ms predicted");
        assert_eq!(s.edit(true, true, Some(10.0)), vec![QueueJob]);
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, true))]);
        s.set_exact_steps(1_000_000); // dt / 20 while the run computes
        s.answered(3, true, 10.0);
        // 10 ms for the 50,000 steps sent (2e-4 a step; 1e-4 is still the cheapest): 100 ms
        // predicted for 1,000,000. Taken per step of the parameters in force, it would be 1e-5.
        assert!(!s.live());
        s.set_exact_steps(50_000);
        assert!(s.live());
    }

    #[test]
    fn a_slow_exact_run_falls_back_to_a_preview_and_the_exact_run_after_quiet() {
        let mut s = settled(2.0 * LIVE_BUDGET_MS + 0.1);
        assert!(!s.live());
        s.edit(true, false, Some(10.0));
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, false))]);
        assert_eq!(
            s.answered(3, true, 3.0),
            (
                show(DrawOn::Screen, Some(10.0)),
                vec![ArmTimer {
                    delay_ms: SETTLE_MS
                }]
            )
        );
        assert_eq!(s.timer_fired(), vec![Send(req(4, 2, true))]);
        // Quiet counts as rest: the exact run is drawn everywhere. Its latency is from the
        // input the preview answered first.
        assert_eq!(
            s.answered(4, true, 20.0),
            (show(DrawOn::Every, Some(10.0)), vec![])
        );
        assert!(s.idle());
        assert!(s.live(), "measured again, per run: now it fits");
    }

    #[test]
    fn coarse_parameters_need_no_preview() {
        let mut s = settled(100.0);
        s.edit(true, false, Some(1.0));
        assert_eq!(s.take_job(true), vec![Send(req(3, 2, true))]);
        assert_eq!(
            s.answered(3, true, 100.0),
            (
                show(DrawOn::Screen, Some(1.0)),
                vec![ArmTimer {
                    delay_ms: SETTLE_MS
                }]
            )
        );
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    #[test]
    fn a_drag_queues_one_job_for_many_inputs_and_keeps_the_earliest_time() {
        let mut s = settled(10.0);
        assert_eq!(s.edit(true, false, Some(10.0)), vec![QueueJob]);
        assert_eq!(s.edit(true, false, Some(12.0)), vec![]);
        assert_eq!(s.edit(true, false, Some(13.0)), vec![]);
        assert_eq!(
            s.take_job(false),
            vec![Send(req(3, 4, true))],
            "one job, the newest"
        );
        assert_eq!(s.take_job(false), vec![], "a spurious task does nothing");
        assert_eq!(
            s.answered(3, true, 10.0).0,
            show(DrawOn::Screen, Some(10.0))
        );
    }

    #[test]
    fn while_one_run_computes_only_the_newest_waits_and_newer_answers_are_shown() {
        let mut s = settled(10.0);
        s.edit(true, false, Some(1.0)); // generation 2
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, true))]);
        for (g, t) in [(3, 2.0), (4, 3.0)] {
            s.edit(true, false, Some(t));
            assert_eq!(s.take_job(false), vec![], "generation {g} waits");
        }
        assert_eq!(s.waiting, Some(req(5, 4, true)));
        // 2 answers: newer than the screen, shown (the plots follow the drag); 4 goes at once.
        assert_eq!(
            s.answered(3, true, 10.0),
            (show(DrawOn::Screen, Some(1.0)), vec![Send(req(5, 4, true))])
        );
        // 4 answers: it also answers generation 3's input.
        assert_eq!(
            s.answered(5, true, 10.0),
            (
                show(DrawOn::Screen, Some(2.0)),
                vec![ArmTimer {
                    delay_ms: SETTLE_MS
                }]
            )
        );
        s.edit(false, true, None);
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    #[test]
    fn a_release_leaves_every_canvas_to_quiet() {
        let mut s = settled(10.0);
        s.edit(true, false, Some(1.0));
        s.take_job(false);
        s.answered(3, true, 10.0);
        assert_eq!(
            s.edit(false, true, Some(2.0)),
            vec![],
            "the timer stays armed"
        );
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    #[test]
    fn a_release_while_the_run_computes_waits_for_its_answer() {
        let mut s = settled(10.0);
        s.edit(true, false, Some(1.0));
        s.take_job(false);
        assert_eq!(s.edit(false, true, Some(2.0)), vec![]);
        assert_eq!(
            s.answered(3, true, 10.0),
            (
                show(DrawOn::Screen, Some(1.0)),
                vec![ArmTimer {
                    delay_ms: SETTLE_MS
                }]
            )
        );
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    #[test]
    fn a_change_made_in_one_go_is_drawn_on_every_canvas_at_once() {
        for exact_ms in [10.0, 100.0] {
            let mut s = settled(exact_ms);
            let live = s.live();
            assert_eq!(live, exact_ms == 10.0);
            assert_eq!(s.edit(true, true, Some(1.0)), vec![QueueJob]);
            let first = s.take_job(false);
            if live {
                assert_eq!(
                    first,
                    vec![Send(req(3, 2, true))],
                    "live: the exact run at once"
                );
            } else {
                assert_eq!(first, vec![Send(req(3, 2, false))], "a preview first");
                assert_eq!(s.answered(3, true, 2.0).1, vec![ArmTimer { delay_ms: 0 }]);
                assert_eq!(s.timer_fired(), vec![Send(req(4, 2, true))]);
            }
            let id = if live { 3 } else { 4 };
            assert_eq!(
                s.answered(id, true, exact_ms),
                (show(DrawOn::Every, Some(1.0)), vec![])
            );
            assert!(s.idle());
        }
    }

    #[test]
    fn arrow_key_steps_draw_on_screen_until_quiet() {
        // Each step of a held arrow key is an input and a release.
        let mut s = settled(10.0);
        for (i, t) in [10.0, 60.0, 110.0].into_iter().enumerate() {
            let id = 3 + i as u64;
            assert_eq!(s.edit(true, false, Some(t)).last(), Some(&QueueJob));
            assert_eq!(s.edit(false, true, Some(t)), vec![]);
            assert_eq!(s.take_job(false), vec![Send(req(id, 2 + i as u64, true))]);
            assert_eq!(s.answered(id, true, 10.0).0, show(DrawOn::Screen, Some(t)));
        }
        assert_eq!(s.timer_fired(), vec![DrawAll]);
        assert!(s.idle());
    }

    #[test]
    fn a_release_without_change_at_rest_computes_nothing() {
        let mut s = settled(10.0);
        assert_eq!(
            s.edit(false, false, Some(1.0)),
            vec![],
            "no change, no release: nothing"
        );
        assert_eq!(s.edit(false, true, None), vec![]);
        assert!(s.idle());
    }

    #[test]
    fn a_release_after_a_preview_asks_for_the_exact_run_at_once() {
        let mut s = settled(100.0);
        s.edit(true, false, Some(1.0));
        s.take_job(false);
        s.answered(3, true, 2.0);
        assert_eq!(
            s.edit(false, true, Some(2.0)),
            vec![CancelTimer, ArmTimer { delay_ms: 0 }]
        );
        assert_eq!(s.timer_fired(), vec![Send(req(4, 2, true))]);
        assert_eq!(s.answered(4, true, 100.0).0, show(DrawOn::Every, Some(1.0)));
    }

    #[test]
    fn a_release_while_a_job_is_queued_hurries_its_exact_run() {
        let mut s = settled(100.0);
        s.edit(true, false, Some(1.0));
        assert_eq!(s.edit(false, true, Some(2.0)), vec![]);
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, false))]);
        assert_eq!(
            s.answered(3, true, 2.0),
            (
                show(DrawOn::Screen, Some(1.0)),
                vec![ArmTimer { delay_ms: 0 }]
            )
        );
    }

    #[test]
    fn the_timer_does_nothing_while_a_job_is_queued() {
        let mut s = settled(100.0);
        s.edit(true, false, Some(1.0));
        s.take_job(false);
        s.answered(3, true, 2.0);
        // A timer task already running when input arrives: the input's answer re-arms it.
        s.edit(true, false, Some(2.0));
        assert_eq!(s.timer_fired(), vec![]);
        assert!(!s.idle());
    }

    #[test]
    fn an_older_answer_than_the_screen_is_dropped() {
        let mut s = settled(100.0);
        // Preview mode: generation 2's exact run computes after quiet ...
        s.edit(true, false, Some(1.0));
        s.take_job(false);
        s.answered(3, true, 2.0);
        assert_eq!(s.timer_fired(), vec![Send(req(4, 2, true))]);
        // ... input comes: generation 3's preview waits for it.
        s.edit(true, false, Some(5.0));
        assert_eq!(s.take_job(false), vec![]);
        // The exact run of 2 upgrades the screen's preview of 2 (it answers 2's input); then
        // 3's preview is shown.
        assert_eq!(
            s.answered(4, true, 100.0),
            (
                show(DrawOn::Screen, Some(1.0)),
                vec![Send(req(5, 3, false))]
            )
        );
        assert_eq!(s.answered(5, true, 2.0).0, show(DrawOn::Screen, Some(5.0)));
        // A repeated or unknown answer is dropped.
        assert_eq!(s.answered(5, true, 2.0), (Verdict::Stale, vec![]));
        assert_eq!(s.answered(99, true, 2.0), (Verdict::Stale, vec![]));
    }

    #[test]
    fn a_preview_after_the_exact_run_of_its_generation_is_dropped() {
        let mut s = settled(10.0);
        s.screen = Some(Screen {
            generation: 1,
            exact: true,
            all: true,
        });
        s.running = Some(req(7, 1, false));
        assert_eq!(s.answered(7, true, 1.0), (Verdict::Stale, vec![]));
    }

    #[test]
    fn an_error_is_shown_only_for_the_newest_generation() {
        let mut s = settled(10.0);
        s.edit(true, false, Some(1.0)); // 2
        s.take_job(false);
        s.edit(true, false, Some(2.0)); // 3 waits
        s.take_job(false);
        // 2 failed (a divergence at a value the drag passed): dropped, 3 goes on.
        assert_eq!(
            s.answered(3, false, 1.0),
            (Verdict::Stale, vec![Send(req(4, 3, true))])
        );
        // 3 failed too: it is the newest word, shown (on screen: nothing more to draw).
        assert_eq!(
            s.answered(4, false, 1.0),
            (show(DrawOn::Every, Some(1.0)), vec![])
        );
        assert!(s.idle());
        assert!(
            s.live(),
            "a failed run says nothing of the exact run's time"
        );
    }

    #[test]
    fn a_waiting_request_made_stale_by_newer_input_is_not_sent() {
        let mut s = settled(10.0);
        s.edit(true, false, None); // 2 computing
        s.take_job(false);
        s.edit(true, false, None); // 3 waiting
        s.take_job(false);
        s.edit(true, false, None); // 4: its job is queued, no request yet
                                   // 2 is newer than the screen: shown; 3 is stale: not sent.
        assert_eq!(
            s.answered(3, true, 10.0),
            (show(DrawOn::Screen, None), vec![])
        );
        assert_eq!(s.running, None);
        assert_eq!(s.take_job(false), vec![Send(req(5, 4, true))]);
    }

    /// Two inputs while a preview computes: the first preview answers the first input (its
    /// latency counts from it), the next preview the second, from its own time stamp.
    #[test]
    fn each_preview_answers_the_inputs_no_preview_answered_yet() {
        let mut s = settled(10.0 * LIVE_BUDGET_MS);
        assert!(!s.live());
        assert_eq!(s.edit(true, false, Some(10.0)), vec![QueueJob]);
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, false))]);
        assert_eq!(s.edit(true, false, Some(20.0)), vec![QueueJob]);
        assert_eq!(
            s.take_job(false),
            vec![],
            "it waits for the running preview"
        );
        assert_eq!(
            s.answered(3, true, 1.0),
            (
                show(DrawOn::Screen, Some(10.0)),
                vec![Send(req(4, 3, false))]
            )
        );
        let (shown, _) = s.answered(4, true, 1.0);
        assert_eq!(shown, show(DrawOn::Screen, Some(20.0)));
    }

    /// Let go at the value in force while the newest input's preview computes: no exact run is
    /// under way, so one is asked at once; it waits for the preview and goes out at its answer.
    #[test]
    fn let_go_during_the_newest_preview_asks_for_its_exact_run_at_once() {
        let mut s = settled(10.0 * LIVE_BUDGET_MS);
        assert_eq!(s.edit(true, false, Some(10.0)), vec![QueueJob]);
        assert_eq!(s.take_job(false), vec![Send(req(3, 2, false))]);
        // What a failed worker's recovery recomputes here.
        assert_eq!(s.running(), Some(req(3, 2, false)));
        assert!(!s.idle(), "a run computes");
        assert_eq!(s.edit(false, true, None), vec![ArmTimer { delay_ms: 0 }]);
        assert_eq!(s.timer_fired(), vec![], "it waits for the running preview");
        let (shown, cmds) = s.answered(3, true, 1.0);
        assert_eq!(shown, show(DrawOn::Screen, Some(10.0)));
        assert_eq!(cmds.first(), Some(&Send(req(4, 2, true))), "{cmds:?}");
        assert_eq!(s.newest(), 2);
        // The timer the preview's answer armed fires while that exact run computes: nothing
        // more is asked, and its answer (the exact latency from the input) is the last run.
        assert_eq!(s.timer_fired(), vec![]);
        assert_eq!(
            s.answered(4, true, 1.0),
            (show(DrawOn::Every, Some(10.0)), vec![])
        );
        assert!(s.idle());
    }
}
