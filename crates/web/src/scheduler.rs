//! When to compute what: the page's scheduler as a pure state machine (no browser call, tested
//! natively).
//!
//! The policy: **newest input wins**. An edit bumps the parameters' *generation*. A *preview*
//! (a coarse run, [`crate::state::PREVIEW_DT`]) is queued as a task of its own, so that every
//! input event already waiting is applied first and one preview serves them all. Once it is drawn,
//! the *exact* run (the scenario's step) is asked for after [`SETTLE_MS`] of quiet, or at once
//! when the control was released. Exact runs go to the worker one at a time; while one is
//! computing, only the newest request waits (an older waiting one is dropped), and an answer that
//! is no longer for the newest generation is dropped as stale.
//!
//! The driver ([`crate::runner`]) feeds it events, in this order in a cycle:
//! [`Scheduler::edit`] → ([`Command::QueuePreview`]) → [`Scheduler::take_preview`] (the task
//! runs; the driver computes and draws the preview) → [`Scheduler::preview_drawn`] →
//! ([`Command::ArmExactTimer`]) → [`Scheduler::exact_timer_fired`] → ([`Command::SendExact`]) →
//! [`Scheduler::exact_answered`]; and it carries out the [`Command`]s each returns.

/// Quiet time after the last input before the exact run is asked for, ms.
pub const SETTLE_MS: u32 = 150;

/// A request id: the generation of the parameters it was made for.
pub type Generation = u64;

/// What the driver must do, in order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Queue a task that calls [`Scheduler::take_preview`] (after the waiting input events).
    QueuePreview,
    /// (Re)start the exact-run timer; it calls [`Scheduler::exact_timer_fired`].
    ArmExactTimer {
        /// Delay, ms.
        delay_ms: u32,
    },
    /// Stop the exact-run timer.
    CancelExactTimer,
    /// Compute the exact run of the parameters in force (generation `id`) and answer
    /// [`Scheduler::exact_answered`] with `id`.
    SendExact {
        /// The request id.
        id: Generation,
    },
    /// Write the parameters in force into the URL (costly: only when a control rests).
    WriteUrl,
}

/// The preview task's job: the newest generation and when the oldest input it answers arrived.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreviewJob {
    /// The generation the preview is for.
    pub generation: Generation,
    /// The time stamp of the earliest input it answers (for the latency record), ms.
    pub since: Option<f64>,
}

/// What to do with an exact run's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// It is for the newest parameters: show it (or its error).
    Show,
    /// Newer parameters came since: drop it.
    Stale,
}

/// Where the exact run of the newest generation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
enum Exact {
    /// Not asked for yet.
    #[default]
    Wanted,
    /// Asked for (computing or waiting for the worker).
    Asked,
    /// Drawn (or its error shown).
    Done,
}

/// The scheduler's state. Every fact here is about scheduling; the parameters themselves and
/// the runs live in [`crate::state::Lab`].
#[derive(Clone, Debug, Default)]
pub struct Scheduler {
    /// The generation of the newest parameters.
    newest: Generation,
    /// A preview task is queued; the earliest input time stamp it answers.
    preview: Option<Option<f64>>,
    /// The control was released since the last preview: ask for the exact run at once.
    released: bool,
    /// The exact-run timer is armed.
    timer: bool,
    /// The exact run of `newest`.
    exact: Exact,
    /// The request the worker is computing.
    running: Option<Generation>,
    /// The request waiting for the worker (always the newest asked for).
    waiting: Option<Generation>,
}

impl Scheduler {
    /// A scheduler whose first run is due: the page's first preview is queued (and the exact
    /// run follows at once, as after a release).
    pub fn starting() -> (Scheduler, Vec<Command>) {
        let mut s = Scheduler::default();
        let cmds = s.edit(true, true, None);
        (s, cmds)
    }

    /// An edit: `changed` when the parameters in force now differ from before, `released` when
    /// the control came to rest (a slider let go, a select or a button). `at` is the input's
    /// time stamp (ms), kept for the latency of the preview that answers it.
    pub fn edit(&mut self, changed: bool, released: bool, at: Option<f64>) -> Vec<Command> {
        let mut out = Vec::new();
        if released {
            out.push(Command::WriteUrl);
        }
        if !changed && !released {
            return out;
        }
        self.released |= released;
        if self.timer {
            self.timer = false;
            out.push(Command::CancelExactTimer);
        }
        if !changed {
            // Let go without a change: make sure the exact run follows, at once (the queued
            // preview asks for it, or the timer does now).
            if self.preview.is_none() {
                self.released = false;
                self.timer = true;
                out.push(Command::ArmExactTimer { delay_ms: 0 });
            }
            return out;
        }
        self.newest += 1;
        self.exact = Exact::Wanted;
        match &mut self.preview {
            Some(since) => {
                *since = min_time(*since, at);
            }
            None => {
                self.preview = Some(at);
                out.push(Command::QueuePreview);
            }
        }
        out
    }

    /// The queued preview task runs: the job to compute and draw now, or `None` when no preview
    /// is queued (a spurious task).
    pub fn take_preview(&mut self) -> Option<PreviewJob> {
        let since = self.preview.take()?;
        Some(PreviewJob {
            generation: self.newest,
            since,
        })
    }

    /// The preview of the newest generation is drawn (or its error shown). `was_exact` when the
    /// preview already was the exact run (the scenario's step is no finer than the preview's).
    pub fn preview_drawn(&mut self, was_exact: bool) -> Vec<Command> {
        let released = std::mem::take(&mut self.released);
        if was_exact {
            self.exact = Exact::Done;
            return vec![Command::WriteUrl];
        }
        self.timer = true;
        vec![Command::ArmExactTimer {
            delay_ms: if released { 0 } else { SETTLE_MS },
        }]
    }

    /// The exact-run timer fired.
    pub fn exact_timer_fired(&mut self) -> Vec<Command> {
        self.timer = false;
        if self.preview.is_some() {
            // Input came since: its preview re-arms the timer.
            return Vec::new();
        }
        let mut out = vec![Command::WriteUrl];
        if self.exact != Exact::Wanted {
            return out;
        }
        self.exact = Exact::Asked;
        if self.running.is_none() {
            self.running = Some(self.newest);
            out.push(Command::SendExact { id: self.newest });
        } else {
            // The worker is busy: this request waits, replacing an older waiting one.
            self.waiting = Some(self.newest);
        }
        out
    }

    /// The exact run `id` answered (a run or an error). Returns whether to show it and what to
    /// do next (the waiting request, if it is still the newest, goes to the worker).
    pub fn exact_answered(&mut self, id: Generation) -> (Verdict, Vec<Command>) {
        let mut out = Vec::new();
        if self.running == Some(id) {
            self.running = None;
            if let Some(next) = self.waiting.take() {
                if next == self.newest {
                    self.running = Some(next);
                    out.push(Command::SendExact { id: next });
                }
            }
        }
        let current = id == self.newest && self.preview.is_none() && self.exact == Exact::Asked;
        if current {
            self.exact = Exact::Done;
            (Verdict::Show, out)
        } else {
            (Verdict::Stale, out)
        }
    }

    /// The newest generation.
    pub fn newest(&self) -> Generation {
        self.newest
    }

    /// The request being computed, if any (to compute it elsewhere when the worker fails).
    pub fn running(&self) -> Option<Generation> {
        self.running
    }

    /// Nothing is queued, armed or computing: the page shows the final run of its parameters.
    pub fn idle(&self) -> bool {
        self.preview.is_none()
            && !self.timer
            && self.running.is_none()
            && self.waiting.is_none()
            && self.exact == Exact::Done
    }
}

fn min_time(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Command::*;

    /// A scheduler after its first cycle: the first exact run drawn, idle.
    fn settled() -> Scheduler {
        let (mut s, cmds) = Scheduler::starting();
        assert_eq!(cmds, vec![WriteUrl, QueuePreview]);
        s.take_preview().unwrap();
        assert_eq!(s.preview_drawn(false), vec![ArmExactTimer { delay_ms: 0 }]);
        assert_eq!(s.exact_timer_fired(), vec![WriteUrl, SendExact { id: 1 }]);
        assert_eq!(s.exact_answered(1), (Verdict::Show, vec![]));
        assert!(s.idle());
        s
    }

    #[test]
    fn a_drag_queues_one_preview_for_many_inputs_and_keeps_the_earliest_time() {
        let mut s = settled();
        assert_eq!(s.edit(true, false, Some(10.0)), vec![QueuePreview]);
        assert_eq!(s.edit(true, false, Some(12.0)), vec![]);
        assert_eq!(s.edit(true, false, Some(11.0)), vec![]);
        assert!(!s.idle());
        let job = s.take_preview().unwrap();
        assert_eq!(
            job,
            PreviewJob {
                generation: 4,
                since: Some(10.0)
            }
        );
        assert_eq!(s.take_preview(), None, "one task, one preview");
    }

    #[test]
    fn the_exact_run_follows_after_quiet_or_at_once_on_release() {
        let mut s = settled();
        s.edit(true, false, Some(1.0));
        s.take_preview();
        assert_eq!(
            s.preview_drawn(false),
            vec![ArmExactTimer {
                delay_ms: SETTLE_MS
            }]
        );
        // Input again before the timer: the timer stops, a new preview is queued.
        assert_eq!(
            s.edit(true, false, Some(2.0)),
            vec![CancelExactTimer, QueuePreview]
        );
        // Released with the last move: its preview asks for the exact run at once.
        assert_eq!(s.edit(true, true, Some(3.0)), vec![WriteUrl]);
        s.take_preview();
        assert_eq!(s.preview_drawn(false), vec![ArmExactTimer { delay_ms: 0 }]);
        assert_eq!(s.exact_timer_fired(), vec![WriteUrl, SendExact { id: 4 }]);
        assert_eq!(s.exact_answered(4).0, Verdict::Show);
        assert!(s.idle());
    }

    #[test]
    fn a_release_without_change_asks_for_the_exact_run_once() {
        let mut s = settled();
        assert_eq!(
            s.edit(false, false, Some(1.0)),
            vec![],
            "no change, no release: nothing"
        );
        assert_eq!(
            s.edit(false, true, None),
            vec![WriteUrl, ArmExactTimer { delay_ms: 0 }]
        );
        // The exact run of these parameters is already drawn: nothing is computed again.
        assert_eq!(s.exact_timer_fired(), vec![WriteUrl]);
        assert!(s.idle());
    }

    #[test]
    fn a_release_at_the_same_value_while_a_preview_is_queued_hurries_its_exact_run() {
        let mut s = settled();
        s.edit(true, false, Some(1.0));
        assert_eq!(s.edit(false, true, Some(2.0)), vec![WriteUrl]);
        s.take_preview();
        assert_eq!(s.preview_drawn(false), vec![ArmExactTimer { delay_ms: 0 }]);
    }

    #[test]
    fn a_preview_that_is_already_exact_needs_no_worker() {
        let mut s = settled();
        s.edit(true, true, Some(1.0));
        s.take_preview();
        assert_eq!(s.preview_drawn(true), vec![WriteUrl]);
        assert!(s.idle());
    }

    #[test]
    fn the_timer_does_nothing_while_a_preview_is_queued() {
        let mut s = settled();
        s.edit(true, false, Some(1.0));
        s.take_preview();
        s.preview_drawn(false);
        // A timer task already running when input arrives: the preview re-arms it later.
        s.preview = Some(Some(2.0));
        s.newest += 1;
        assert_eq!(s.exact_timer_fired(), vec![]);
    }

    #[test]
    fn a_stale_answer_is_dropped_and_only_the_newest_request_waits() {
        let mut s = settled();
        // Generation 2 goes to the worker.
        s.edit(true, true, Some(1.0));
        s.take_preview();
        s.preview_drawn(false);
        assert_eq!(s.exact_timer_fired(), vec![WriteUrl, SendExact { id: 2 }]);
        // Generations 3 and 4 ask while 2 is computing: only 4 waits.
        for g in [3, 4] {
            s.edit(true, true, Some(g as f64));
            s.take_preview();
            s.preview_drawn(false);
            assert_eq!(
                s.exact_timer_fired(),
                vec![WriteUrl],
                "generation {g} waits"
            );
        }
        assert_eq!(s.waiting, Some(4));
        // 2 answers: stale; 4 goes to the worker at once.
        assert_eq!(
            s.exact_answered(2),
            (Verdict::Stale, vec![SendExact { id: 4 }])
        );
        assert_eq!(s.exact_answered(4), (Verdict::Show, vec![]));
        assert!(s.idle());
    }

    #[test]
    fn a_waiting_request_made_stale_by_newer_input_is_not_sent() {
        let mut s = settled();
        s.edit(true, true, None);
        s.take_preview();
        s.preview_drawn(false);
        s.exact_timer_fired(); // 2 computing
        s.edit(true, true, None);
        s.take_preview();
        s.preview_drawn(false);
        s.exact_timer_fired(); // 3 waiting
        s.edit(true, false, None); // 4: a preview is queued, no request yet
        assert_eq!(
            s.exact_answered(2),
            (Verdict::Stale, vec![]),
            "3 is stale: not sent"
        );
        assert_eq!(s.running, None);
        s.take_preview();
        s.preview_drawn(false);
        assert_eq!(s.exact_timer_fired(), vec![WriteUrl, SendExact { id: 4 }]);
    }

    #[test]
    fn an_answer_while_a_preview_is_queued_is_stale() {
        let mut s = settled();
        s.edit(true, true, None);
        s.take_preview();
        s.preview_drawn(false);
        s.exact_timer_fired(); // 2 computing
        s.edit(true, false, Some(5.0)); // 3 queued
        assert_eq!(s.exact_answered(2).0, Verdict::Stale);
        assert!(!s.idle());
    }

    #[test]
    fn unknown_and_repeated_answers_are_dropped() {
        let mut s = settled();
        assert_eq!(s.exact_answered(99), (Verdict::Stale, vec![]));
        assert_eq!(
            s.exact_answered(1),
            (Verdict::Stale, vec![]),
            "answered twice"
        );
        assert!(s.idle());
    }

    #[test]
    fn a_spurious_preview_task_does_nothing() {
        let mut s = settled();
        assert_eq!(s.take_preview(), None);
        assert!(s.idle());
    }
}
