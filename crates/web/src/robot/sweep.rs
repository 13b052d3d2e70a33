//! A URDF arm's sweep (docs/model.md §§17, 18): a grid over one numeric parameter of the arm
//! in force, computed on the pool of Web Workers ([`crate::pool`], cells handed out by
//! [`crate::sweep::dispatch`]) from an [`ArmSpec`], one row per run with the arm's metrics: the
//! core's [`impedance_core::arm::ArmSweep`] rows, so its CSV is `impedance-lab sweep --scenario
//! panda-... --grid PATH=START:STOP:COUNT`'s, byte for byte. The planar arm's Sweep panel
//! ([`crate::sweep`]) is left as it is.

use std::rc::Rc;
use std::time::Duration;

use impedance_core::sweep::Axis;
use leptos::prelude::*;

use crate::pool::{self, Answer, Pool};
use crate::sweep::dispatch::Dispatch;
use crate::sweep::job::ArmSpec;
use crate::telemetry;

use super::runner::file_of;
use super::setup::ArmSetup;

/// The most runs of an arm's sweep on the page (each a full run of the arm).
pub const MAX_RUNS: u32 = 64;

/// What the panel shows of the arm's sweep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmSweepView {
    /// `idle`, `running`, `done`, `cancelled` or `failed`.
    pub state: &'static str,
    /// Cells answered, of `total`.
    pub done: u64,
    /// The number of runs.
    pub total: u64,
    /// The CSV header (with its newline), once started.
    pub header: String,
    /// The rows answered so far, in run order (each without its newline).
    pub rows: Vec<String>,
    /// Why it failed.
    pub message: String,
}

impl ArmSweepView {
    /// The CSV, as `impedance-lab sweep --out` writes it, once every row is in.
    pub fn csv(&self) -> Option<String> {
        (self.state == "done").then(|| {
            let mut out = self.header.clone();
            for r in &self.rows {
                out.push_str(r);
                out.push('\n');
            }
            out
        })
    }
}

/// The axis of a grid of `count` values of `path` from `start` to `stop`, read as the CLI's
/// `--grid PATH=START:STOP:COUNT` (the error in its words).
pub fn axis(path: &str, start: f64, stop: f64, count: u32) -> Result<Axis, String> {
    if count > MAX_RUNS {
        return Err(format!(
            "{count} runs: the page sweeps a URDF arm over at most {MAX_RUNS} (the CLI has no limit)"
        ));
    }
    Axis::parse_unchecked(&format!("{path}={start}:{stop}:{count}")).map_err(|e| e.to_string())
}

struct Inner {
    pool: Option<Pool>,
    dispatch: Option<Dispatch>,
    id: u64,
    spec: String,
    rows: Vec<Option<String>>,
}

/// The arm's sweep in the page (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct ArmSweeper {
    inner: StoredValue<Inner, LocalStorage>,
    /// What the panel shows.
    pub view: RwSignal<ArmSweepView>,
}

/// The arm's sweeper from the context.
pub fn use_arm_sweeper() -> ArmSweeper {
    expect_context::<ArmSweeper>()
}

impl ArmSweeper {
    /// A sweeper with nothing run.
    pub fn new() -> ArmSweeper {
        ArmSweeper {
            inner: StoredValue::new_local(Inner {
                pool: None,
                dispatch: None,
                id: 0,
                spec: String::new(),
                rows: Vec::new(),
            }),
            view: RwSignal::new(ArmSweepView {
                state: "idle",
                ..Default::default()
            }),
        }
    }

    /// Publishes `__impedanceLab.armSweep` (after [`telemetry::install`]).
    pub fn install_telemetry(self) {
        telemetry::install_arm_sweep(move || self.view.with_untracked(ArmSweepView::csv));
        self.report();
    }

    /// Gives the sweeper to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    fn report(self) {
        self.view
            .with_untracked(|v| telemetry::arm_sweep(v.state, v.done, v.total, &v.message));
    }

    fn fail(self, message: String) {
        self.view.update(|v| {
            v.state = "failed";
            v.message = message;
        });
        self.report();
    }

    /// Starts the grid `axis` over the setup `setup` (a running sweep is cancelled first).
    pub fn start(self, setup: &ArmSetup, axis: Axis) {
        self.cancel();
        let spec = ArmSpec {
            base: setup.params.clone(),
            urdf: file_of(setup).map(|f| (f.name.clone(), f.text.clone())),
            axes: vec![axis],
        };
        // The plan is checked here, once, as the workers will read it.
        let sweep = match spec.sweep() {
            Ok(s) => s,
            Err(e) => return self.fail(format!("the sweep: {e}")),
        };
        let total = sweep.len();
        let json = spec.to_json();
        let workers = pool::size().min(usize::try_from(total).unwrap_or(1)).max(1);
        let id = self.inner.with_value(|i| i.id) + 1;
        let on_answer: Rc<dyn Fn(Answer)> = Rc::new(move |a| self.answered(a));
        let on_lost: Rc<dyn Fn(usize, String)> = Rc::new(move |w, e| self.lost(w, e));
        let pool = Pool::start(workers, on_answer, on_lost);
        let live: Vec<bool> = (0..pool.len()).map(|w| pool.is_live(w)).collect();
        let mut dispatch = Dispatch::new(total, live);
        let first = dispatch.top_up();
        self.inner.update_value(|i| {
            i.id = id;
            i.spec = json;
            i.rows = vec![None; usize::try_from(total).unwrap_or(0)];
            i.pool = Some(pool);
            i.dispatch = Some(dispatch);
        });
        self.view.set(ArmSweepView {
            state: "running",
            done: 0,
            total,
            header: sweep.header(),
            rows: Vec::new(),
            message: String::new(),
        });
        self.report();
        if first.is_empty() {
            return self.fail("the browser could not start a worker".into());
        }
        self.send(first);
    }

    fn send(self, batches: Vec<(usize, Vec<u64>)>) {
        let refused = self.inner.with_value(|i| {
            batches.iter().any(|(w, cells)| {
                !i.pool
                    .as_ref()
                    .is_some_and(|p| p.send(*w, i.id, &i.spec, cells))
            })
        });
        if refused {
            self.fail("a worker refused the sweep's cells".into());
        }
    }

    fn answered(self, a: Answer) {
        let mine = self
            .inner
            .with_value(|i| i.id == a.sweep && i.dispatch.is_some());
        if !mine || self.view.with_untracked(|v| v.state != "running") {
            return;
        }
        let (Some(index), Ok(cell)) = (a.index, a.result.clone()) else {
            let why = a.result.err().unwrap_or_default();
            return self.fail(format!("the sweep: {why}"));
        };
        let step = self.inner.try_update_value(|i| {
            let d = i.dispatch.as_mut()?;
            let (new, next) = d.answered(a.worker, index);
            if new {
                if let Some(slot) = usize::try_from(index).ok().and_then(|k| i.rows.get_mut(k)) {
                    *slot = Some(cell.line.clone());
                }
            }
            let done: Vec<String> = i.rows.iter().flatten().cloned().collect();
            let complete = done.len() == i.rows.len();
            Some((next, done, complete))
        });
        let Some(Some((next, done, complete))) = step else {
            return;
        };
        self.view.update(|v| {
            v.done = done.len() as u64;
            if complete {
                v.rows = done;
                v.state = "done";
            } else {
                v.rows.clear();
            }
        });
        self.report();
        if complete {
            self.release();
        } else if let Some(cells) = next {
            self.send(vec![(a.worker, cells)]);
        }
    }

    fn lost(self, w: usize, e: String) {
        let again = self.inner.try_update_value(|i| {
            let d = i.dispatch.as_mut()?;
            let again = d.lost(w);
            Some((again, d.live()))
        });
        match again {
            Some(Some((_, 0))) => self.fail(format!("every worker was lost: {e}")),
            Some(Some((batches, _))) => self.send(batches),
            _ => {}
        }
    }

    /// Lets the workers go (after this task: a worker's own message may be running).
    fn release(self) {
        let old = self.inner.try_update_value(|i| {
            i.dispatch = None;
            i.pool.take()
        });
        set_timeout(move || drop(old), Duration::ZERO);
    }

    /// Stops a running sweep.
    pub fn cancel(self) {
        if self.view.with_untracked(|v| v.state == "running") {
            self.view.update(|v| v.state = "cancelled");
            self.report();
        }
        self.release();
    }
}

impl Default for ArmSweeper {
    fn default() -> Self {
        ArmSweeper::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_is_the_cli_s_and_the_csv_waits_for_every_row() {
        let a = axis("impedance.stiffness[2]", 100.0, 300.0, 3).unwrap();
        assert_eq!(a.to_string(), "impedance.stiffness[2]=100:300:3");
        assert!(axis("impedance.stiffness[2]", 1.0, 2.0, MAX_RUNS + 1).is_err());
        assert!(axis("impedance.stiffness[2]", 1.0, 2.0, 0).is_err());
        let mut v = ArmSweepView {
            state: "running",
            header: "index,x\n".into(),
            rows: vec!["0,1".into()],
            ..Default::default()
        };
        assert_eq!(v.csv(), None);
        v.state = "done";
        assert_eq!(v.csv().as_deref(), Some("index,x\n0,1\n"));
    }
}
