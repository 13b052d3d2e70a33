//! The renderer: draws the state's runs on the canvases, on screen first, the others one per
//! task ([`sets`] decides which), fits each canvas to its size ([`observers`]) and counts every
//! finished redraw in the test contract.
//!
//! It reads the run on screen, the ghost, the views and the arm's time from the [`Lab`]; it
//! stores only drawing facts (visible and dirty sets, sizes, each canvas's last drawing time).

pub mod observers;
pub mod sets;

use std::collections::HashMap;
use std::time::Duration;

use leptos::prelude::*;

use crate::browser::now_ms;

use crate::plot::{arm, draw, spec, PlotKind};
use crate::state::Lab;
use crate::telemetry;
use observers::{canvas, Observers};
use sets::{Canvases, Finished, JobId};
pub use sets::{Reason, Scope};

/// Called when a redraw job finishes, with its drawing time, ms.
type Then = Box<dyn FnOnce(f64)>;

#[derive(Default)]
struct State {
    canvases: Canvases,
    /// Each canvas's CSS size, px, from the ResizeObserver.
    sizes: HashMap<PlotKind, (f64, f64)>,
    /// Each canvas's last drawing time, ms.
    plot_ms: Vec<(PlotKind, f64)>,
    /// What to do when a job finishes.
    then: Vec<(JobId, Then)>,
    /// A task drawing the next later canvas is queued.
    draining: bool,
    observers: Option<Observers>,
}

/// The renderer's handle (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct Render {
    lab: Lab,
    state: StoredValue<State, LocalStorage>,
}

/// The page's device pixel ratio, kept between 1 and 2.
fn dpr() -> f64 {
    web_sys::window()
        .map_or(1.0, |w| w.device_pixel_ratio())
        .clamp(1.0, 2.0)
}

/// The renderer from the context.
pub fn use_render() -> Render {
    expect_context::<Render>()
}

impl Render {
    /// A renderer of `lab`'s runs.
    pub fn new(lab: Lab) -> Render {
        Render {
            lab,
            state: StoredValue::new_local(State::default()),
        }
    }

    /// Gives the renderer to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Starts watching the canvases (call once they are in the page).
    pub fn observe(self) {
        let obs = Observers::start(
            move |changes| self.on_visible(changes),
            move |changes| self.on_resize(changes),
        );
        self.state.update_value(|s| s.observers = Some(obs));
    }

    /// Redraws `scope` for `reason`; `then` runs with the drawing time when the last canvas of
    /// the job is drawn (at once when all are on screen).
    pub fn redraw(self, reason: Reason, scope: Scope, then: Option<Then>) {
        let Some(plan) = self.state.try_update_value(|s| {
            let plan = s.canvases.plan(reason, scope);
            s.then.retain(|(id, _)| !plan.superseded.contains(id));
            if let Some(t) = then {
                s.then.push((plan.id, t));
            }
            plan
        }) else {
            return;
        };
        let mut finished = Vec::new();
        for k in plan.now {
            finished.extend(self.draw_one(k));
        }
        finished.extend(
            self.state
                .try_update_value(|s| s.canvases.finish_empty())
                .unwrap_or_default(),
        );
        self.finish(finished);
        self.drain_later();
    }

    /// Draws the arm at the scrubber's sample at once.
    pub fn draw_arm(self, reason: Reason) {
        self.redraw(reason, Scope::One(PlotKind::Arm), None);
    }

    /// Draws `kind` now if it shows older data (before its pixels are exported).
    pub fn ensure_drawn(self, kind: PlotKind) {
        let dirty = self.state.with_value(|s| s.canvases.is_dirty(kind));
        if dirty {
            self.redraw(Reason::Export, Scope::One(kind), None);
        }
    }

    /// Whether a redraw is still in progress.
    pub fn busy(self) -> bool {
        self.state.with_value(|s| !s.canvases.settled())
    }

    fn finish(self, finished: Vec<Finished>) {
        for f in finished {
            // A job left with nothing to draw (nothing was dirty) is no redraw.
            if !f.canvases.is_empty() {
                let plot_ms = self.state.with_value(|s| s.plot_ms.clone());
                telemetry::redraw(f.reason, f.ms, &f.canvases, &plot_ms);
            }
            let then = self.state.try_update_value(|s| {
                let i = s.then.iter().position(|(id, _)| *id == f.id)?;
                Some(s.then.remove(i).1)
            });
            if let Some(Some(then)) = then {
                then(f.ms);
            }
        }
    }

    /// Queues a task drawing the next canvas a job waits for (one per task).
    fn drain_later(self) {
        let queue = self.state.try_update_value(|s| {
            let queue = !s.draining && s.canvases.next_later().is_some();
            s.draining |= queue;
            queue
        });
        if queue == Some(true) {
            set_timeout(move || self.drain_one(), Duration::ZERO);
        }
    }

    fn drain_one(self) {
        let next = self.state.try_update_value(|s| {
            s.draining = false;
            s.canvases.next_later()
        });
        if let Some(Some(k)) = next {
            let finished = self.draw_one(k);
            self.finish(finished);
        }
        self.drain_later();
    }

    /// Draws one canvas with the state as it is now and reports it drawn. No borrow of the
    /// state is held while drawing: the runs are `Rc`s cloned out first.
    fn draw_one(self, kind: PlotKind) -> Vec<Finished> {
        let start = now_ms();
        if let Err(e) = self.paint(kind) {
            web_sys::console::warn_1(&format!("plot {}: {e}", kind.name()).into());
        }
        let ms = now_ms() - start;
        self.state
            .try_update_value(|s| {
                match s.plot_ms.iter_mut().find(|(k, _)| *k == kind) {
                    Some(slot) => slot.1 = ms,
                    None => s.plot_ms.push((kind, ms)),
                }
                s.canvases.drawn(kind, ms)
            })
            .unwrap_or_default()
    }

    fn paint(self, kind: PlotKind) -> Result<(), String> {
        let Some(c) = canvas(kind) else {
            return Ok(());
        };
        self.fit(&c, kind, dpr());
        // Presenter mode draws larger text and thicker lines on the same pixels.
        let scale = dpr() * self.lab.zoom();
        let Some(shown) = self.lab.shown_now() else {
            return draw::placeholder(c, kind.title(), scale);
        };
        let ghost = self.lab.ghost_now();
        match kind {
            PlotKind::Arm => {
                let index = self.lab.playback.index.get_untracked();
                arm::draw(c, &shown.run, ghost.as_deref(), index, scale)
            }
            _ => {
                let view = self.lab.views.with_untracked(|v| v.of(kind));
                let columns = (c.width() as usize).max(50);
                let chart = spec::chart(kind, &shown.run, ghost.as_deref(), view, columns);
                draw::chart(c, &chart, scale)
            }
        }
    }

    /// Matches the canvas's pixel size to its CSS box (times the pixel ratio).
    fn fit(self, c: &web_sys::HtmlCanvasElement, kind: PlotKind, scale: f64) {
        let size = self.state.with_value(|s| s.sizes.get(&kind).copied());
        let (cw, ch) =
            size.unwrap_or_else(|| (f64::from(c.client_width()), f64::from(c.client_height())));
        let w = (cw * scale).round() as u32;
        let h = (ch * scale).round() as u32;
        if w > 0 && h > 0 && (c.width() != w || c.height() != h) {
            c.set_width(w);
            c.set_height(h);
        }
    }

    fn on_visible(self, changes: Vec<(PlotKind, bool)>) {
        let stale: Vec<PlotKind> = self
            .state
            .try_update_value(|s| {
                changes
                    .into_iter()
                    .filter(|&(k, on)| s.canvases.seen(k, on))
                    .map(|(k, _)| k)
                    .collect()
            })
            .unwrap_or_default();
        for k in stale {
            self.redraw(Reason::Scroll, Scope::One(k), None);
        }
    }

    fn on_resize(self, changes: Vec<(PlotKind, f64, f64)>) {
        let resized: Vec<PlotKind> = self
            .state
            .try_update_value(|s| {
                changes
                    .into_iter()
                    .filter(|&(k, w, h)| s.sizes.insert(k, (w, h)).is_some_and(|o| o != (w, h)))
                    .map(|(k, _, _)| k)
                    .collect()
            })
            .unwrap_or_default();
        for k in resized {
            self.redraw(Reason::Resize, Scope::One(k), None);
        }
    }
}
