//! The hands-on mode in the browser: the frames that drive the loop (asked of the frame
//! scheduler as [`Cause::HandsOn`]), the pointer's hand, the live canvases and the test
//! contract's `handsOn` field, for every arm: the planar arm's [`Driver`] is drawn through the
//! one arm drawing, [`crate::plot::arm`]; a URDF arm's [`ArmDriver`] through the one 3-D drawing,
//! [`crate::robot::draw::paint`], on the same canvas (`data-live="arm"`), where a press on the
//! tool grabs it (the pointer then moves the hand in the plane through the tool that faces the
//! camera) and a press elsewhere orbits the view. The view each was drawn with is what the
//! pointer and the contract's `ee_px`/`tool_px` use.
//!
//! Each frame: the parameters in force are handed to the running loop when they changed (the
//! sliders act at once), the loop advances by the frame's time times the speed, the arm is
//! drawn, and one of the scrolling plots in turn (so a frame draws at most two canvases). A
//! few times a second the status the controls show is updated, and once a second the
//! impedance achieved over the window is fitted (docs/model.md §16).

use impedance_core::apparent::apparent_impedance;
use impedance_core::Run;
use impedance_plot::Style;
use leptos::prelude::*;
use wasm_bindgen::JsCast;

use crate::browser::{device_pixel_ratio, now_ms};
use crate::canvas::{fit, CanvasId, Canvases};
use crate::frames::{Cause, Frames};
use crate::handson::{Driver, Hand, Hold, HAND_DAMPING, HAND_STIFFNESS, WINDOW_S};
use crate::plot::arm::{self, ArmView};
use crate::plot::{draw, spec, PlotKind};
use crate::robot::draw::{self as draw3d, HandMark};
use crate::robot::handson::{ArmDriver, ArmHand};
use crate::robot::plots::ArmPlot;
use crate::robot::setup::ArmSetup;
use crate::robot::view3d::{Projection, P3};
use crate::state::{Lab, LiveStatus, PageMode};
use crate::telemetry::{self, LineEnd};

/// How close to the end effector a press grabs it, CSS px.
const GRAB_PX: f64 = 44.0;
/// How often the controls' status is refreshed, ms.
const STATUS_MS: f64 = 200.0;
/// How often the achieved impedance is fitted, ms.
const FIT_MS: f64 = 1000.0;
/// How long a demonstration pull lasts, simulated s.
pub const DEMO_PULL_S: f64 = 2.0;

/// The pointer holding the hand spring: where, m (the planar arm's `z` is 0), and for a URDF arm
/// the point the plane it moves in goes through (the tool where it was grabbed).
#[derive(Clone, Copy, Debug)]
struct Grab {
    pointer: i32,
    anchor: P3,
    through: P3,
}

/// A scrolling plot of the hands-on mode: the planar arm's, or a URDF arm's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LiveChart {
    /// The planar arm's ([`PlotKind::LIVE`]).
    Planar(PlotKind),
    /// A URDF arm's ([`ArmPlot::LIVE`]).
    Arm(ArmPlot),
}

impl LiveChart {
    /// The scrolling plots of the arm on the page, in the order they are drawn in turn.
    pub fn all(arm: bool) -> Vec<LiveChart> {
        if arm {
            ArmPlot::LIVE.into_iter().map(LiveChart::Arm).collect()
        } else {
            PlotKind::LIVE.into_iter().map(LiveChart::Planar).collect()
        }
    }

    /// Its canvas.
    pub fn canvas(self) -> CanvasId {
        match self {
            LiveChart::Planar(k) => CanvasId::Live(k),
            LiveChart::Arm(k) => CanvasId::LiveArmPlot(k),
        }
    }

    /// Its name, as in `canvas[data-live="NAME"]` (a URDF arm's `arm-x`, `arm-torques`, ...).
    pub fn name(self) -> String {
        match self {
            LiveChart::Planar(k) => k.name().to_string(),
            LiveChart::Arm(k) => format!("arm-{}", k.name()),
        }
    }
}

/// The next plot to draw of `drawn` (each with the loop time of the samples it last showed):
/// the first in turn from `next` that does not show the newest samples at `now` yet, so that
/// the plots take turns while the loop runs and catch up once when it stops.
fn next_stale(drawn: &[(LiveChart, f64)], next: usize, now: f64) -> Option<usize> {
    let n = drawn.len();
    (0..n).map(|k| (next + k) % n).find(|&i| drawn[i].1 != now)
}

/// A scripted pull: the anchor `dx` to the right of the rest position until `until` (sim s).
#[derive(Clone, Copy, Debug)]
struct Demo {
    anchor: P3,
    until: f64,
}

struct Inner {
    driver: Option<Driver>,
    /// The URDF arm's loop, while a URDF arm is on the page.
    arm: Option<ArmDriver>,
    /// The 3-D view's projection as last drawn, CSS px.
    arm_view: Option<Projection>,
    /// A pointer orbiting the 3-D view: its id and last position, CSS px.
    orbit: Option<(i32, f64, f64)>,
    grab: Option<Grab>,
    demo: Option<Demo>,
    /// The hand spring's stiffness, N/m.
    hand_stiffness: f64,
    /// The arm canvas's view as last drawn, CSS px (refitted every frame to its size and the
    /// rest pose).
    view: Option<ArmView>,
    /// The time of the last frame, ms; `None` when the loop is not running.
    last: Option<f64>,
    frames: u64,
    /// The scrolling plots of the arm on the page, with the loop time each last showed.
    charts: Vec<(LiveChart, f64)>,
    /// Where each scrolling plot's lines ended when it was last drawn (the contract's
    /// `handsOn.plots`).
    ends: Vec<(String, Vec<LineEnd>)>,
    next_chart: usize,
    last_status: f64,
    last_fit: f64,
    /// The last frames' work, ms (simulation and drawing), newest last.
    work_ms: Vec<f64>,
    /// The last intervals between frames, ms, newest last.
    interval_ms: Vec<f64>,
}

/// The hands-on loop's handle (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct Live {
    lab: Lab,
    frames: Frames,
    canvases: Canvases,
    inner: StoredValue<Inner, LocalStorage>,
}

/// The hands-on loop from the context.
pub fn use_live() -> Live {
    expect_context::<Live>()
}

impl Live {
    /// A loop for `lab`, drawing on `canvases` in the frames of `frames` (nothing runs before
    /// [`Live::start`]).
    pub fn new(lab: Lab, frames: Frames, canvases: Canvases) -> Live {
        let live = Live {
            lab,
            frames,
            canvases,
            inner: StoredValue::new_local(Inner {
                driver: None,
                arm: None,
                arm_view: None,
                orbit: None,
                grab: None,
                demo: None,
                hand_stiffness: HAND_STIFFNESS,
                view: None,
                last: None,
                frames: 0,
                charts: Vec::new(),
                ends: Vec::new(),
                next_chart: 0,
                last_status: 0.0,
                last_fit: 0.0,
                work_ms: Vec::new(),
                interval_ms: Vec::new(),
            }),
        };
        frames.on(Cause::HandsOn, move |t| live.frame(t));
        live
    }

    /// Gives the loop to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// Starts the frames (the loop itself starts at `t = 0` the first time).
    pub fn start(self) {
        let params = self.lab.params.get_untracked();
        let setup = self.lab.arm.setup.get_untracked();
        let running = self.inner.try_update_value(|i| {
            if i.driver.is_none() {
                i.driver = Some(Driver::new(&params, Hold::Fixed));
            }
            if let (None, Some(s)) = (&i.arm, &setup) {
                i.arm = Some(ArmDriver::new(s, Hold::Fixed));
            }
            let was = i.last.is_some();
            i.last = Some(now_ms());
            was
        });
        if running == Some(false) {
            self.frames.request(Cause::HandsOn);
        }
    }

    /// Starts again from rest at `t = 0` with the parameters in force.
    pub fn reset(self) {
        let params = self.lab.params.get_untracked();
        let setup = self.lab.arm.setup.get_untracked();
        self.inner.update_value(|i| {
            i.demo = None;
            i.grab = None;
            i.arm = match (i.arm.take(), setup) {
                (Some(mut a), Some(s)) => {
                    a.set_setup(&s);
                    a.reset();
                    Some(a)
                }
                (None, Some(s)) => Some(ArmDriver::new(&s, Hold::Fixed)),
                (_, None) => None,
            };
            match i.driver.as_mut() {
                Some(d) => {
                    d.set_params(&params);
                    d.reset();
                }
                None => i.driver = Some(Driver::new(&params, Hold::Fixed)),
            }
        });
        self.refresh(true);
    }

    /// Pauses or resumes.
    pub fn toggle_pause(self) {
        let arm = self.arm_on();
        self.inner
            .update_value(|i| match (arm, i.arm.as_mut(), i.driver.as_mut()) {
                (true, Some(a), _) => a.paused = !a.paused,
                (false, _, Some(d)) => d.paused = !d.paused,
                _ => {}
            });
        self.refresh(false);
    }

    /// Sets the speed (simulated seconds per second), of every arm's loop.
    pub fn set_speed(self, speed: f64) {
        self.with_driver(|d| d.speed = speed);
        self.inner.update_value(|i| {
            if let Some(a) = i.arm.as_mut() {
                a.speed = speed;
            }
        });
    }

    /// Holds the desired position still, or follows the paper's trajectory (starting again).
    pub fn set_hold(self, hold: Hold) {
        self.with_driver(|d| d.set_hold(hold));
        self.inner.update_value(|i| {
            i.grab = None;
            i.demo = None;
            if let Some(a) = i.arm.as_mut() {
                a.set_hold(hold);
            }
        });
        self.refresh(true);
    }

    /// The hold in force.
    pub fn hold(self) -> Hold {
        let arm = self.arm_on();
        self.inner.with_value(|i| match (arm, &i.arm) {
            (true, Some(a)) => a.hold(),
            _ => i.driver.as_ref().map_or(Hold::Fixed, Driver::hold),
        })
    }

    /// Whether a URDF arm is on the page.
    fn arm_on(self) -> bool {
        self.lab.arm.setup.with_untracked(Option::is_some)
    }

    /// Sets the hand spring's stiffness, N/m.
    pub fn set_hand_stiffness(self, k: f64) {
        self.inner.update_value(|i| i.hand_stiffness = k);
    }

    /// Pulls the end effector for [`DEMO_PULL_S`] simulated seconds with the hand's anchor `dx`
    /// metres to the right of where it is now (for a URDF arm: to the right on screen).
    pub fn demo_pull(self, dx: f64) {
        let arm = self.arm_on();
        let camera = self.lab.arm.camera.get_untracked();
        self.inner.update_value(|i| {
            let (anchor, now) = if arm {
                let Some(a) = i.arm.as_ref() else { return };
                let Some(tool) = a.tool() else { return };
                let right = i.arm_view.map_or(camera.axes()[0], |v| v.right());
                let at = [0, 1, 2].map(|k| tool[k] + dx * right[k]);
                (at, a.time())
            } else {
                let Some(d) = i.driver.as_ref() else { return };
                let Some(now) = d.last() else { return };
                ([now.x[0] + dx, now.x[1], 0.0], d.time())
            };
            i.demo = Some(Demo {
                anchor,
                until: now + DEMO_PULL_S,
            });
        });
    }

    fn with_driver(self, f: impl FnOnce(&mut Driver)) {
        self.inner.update_value(|i| {
            if let Some(d) = i.driver.as_mut() {
                f(d);
            }
        });
    }

    /// Where the hand pulling now holds its spring: the pointer's, else a demonstration's.
    fn hand(i: &Inner, t: f64) -> Option<P3> {
        match (i.grab, i.demo) {
            (Some(g), _) => Some(g.anchor),
            (None, Some(d)) if t < d.until => Some(d.anchor),
            _ => None,
        }
    }

    /// The planar arm's hand at `anchor`.
    fn planar_hand(i: &Inner, anchor: P3) -> Hand {
        Hand {
            anchor: [anchor[0], anchor[1]],
            stiffness: i.hand_stiffness,
            damping: HAND_DAMPING,
        }
    }

    /// A URDF arm's hand at `anchor`.
    fn arm_hand(i: &Inner, anchor: P3) -> ArmHand {
        ArmHand {
            anchor,
            stiffness: i.hand_stiffness,
            damping: HAND_DAMPING,
        }
    }

    /// One frame, at `start` (ms).
    fn frame(self, start: f64) {
        if self.lab.mode.get_untracked() != PageMode::HandsOn {
            self.inner.update_value(|i| i.last = None);
            return;
        }
        let setup = self.lab.arm.setup.get_untracked();
        let Some((hand, t, chart)) = self
            .inner
            .try_update_value(|i| {
                let wall = i.last.map_or(0.0, |l| (start - l) / 1e3);
                if i.frames > 0 {
                    keep_last(&mut i.interval_ms, wall * 1e3);
                }
                i.last = Some(start);
                i.frames += 1;
                if let Some(setup) = &setup {
                    let (hand, t) = Self::arm_step(i, setup, wall)?;
                    let chart = Self::next_chart(i, true, t);
                    return Some((hand, t, chart));
                }
                i.arm = None;
                let hand = Self::hand(i, i.driver.as_ref()?.time());
                let planar = hand.map(|a| Self::planar_hand(i, a));
                let d = i.driver.as_mut()?;
                // The sliders act at once on the running loop.
                let changed = self.lab.params.with_untracked(|p| p != d.params());
                if changed {
                    let p = self.lab.params.get_untracked();
                    d.set_params(&p);
                }
                d.frame(wall, planar);
                let t = d.time();
                if i.demo.is_some_and(|demo| t >= demo.until) {
                    i.demo = None;
                }
                let now = d.ring.last().map_or(0.0, |s| s.t);
                let chart = Self::next_chart(i, false, now);
                Some((hand, t, chart))
            })
            .flatten()
        else {
            return;
        };
        if setup.is_some() {
            self.draw_arm3d(hand);
        } else {
            self.draw_arm(hand);
        }
        if let Some((k, now)) = chart {
            if self.draw_chart(k) {
                self.inner.update_value(|i| {
                    if let Some(c) = i.charts.iter_mut().find(|c| c.0 == k) {
                        c.1 = now;
                    }
                });
            }
        }
        let work = now_ms() - start;
        self.inner.update_value(|i| keep_last(&mut i.work_ms, work));
        self.publish(hand, t);
        if start - self.inner.with_value(|i| i.last_status) >= STATUS_MS {
            self.refresh(start - self.inner.with_value(|i| i.last_fit) >= FIT_MS);
        }
        self.frames.request(Cause::HandsOn);
    }

    /// The scrolling plot this frame draws (at most one), with the time of the newest sample it
    /// will show: the next in turn that does not show it yet (the plots of the arm on the page).
    fn next_chart(i: &mut Inner, arm: bool, now: f64) -> Option<(LiveChart, f64)> {
        let all = LiveChart::all(arm);
        if i.charts.len() != all.len() || i.charts.iter().zip(&all).any(|(c, k)| c.0 != *k) {
            i.charts = all.into_iter().map(|k| (k, f64::NAN)).collect();
            i.ends.clear();
            i.next_chart = 0;
        }
        let at = next_stale(&i.charts, i.next_chart, now)?;
        i.next_chart = at + 1;
        Some((i.charts[at].0, now))
    }

    /// A URDF arm's frame: its loop follows the setup in force (the sliders act at once; a new
    /// arm or scenario starts again) and advances `wall` seconds with the hand.
    fn arm_step(i: &mut Inner, setup: &ArmSetup, wall: f64) -> Option<(Option<P3>, f64)> {
        match i.arm.as_mut() {
            Some(a) => a.set_setup(setup),
            None => i.arm = Some(ArmDriver::new(setup, Hold::Fixed)),
        }
        let hand = Self::hand(i, i.arm.as_ref()?.time());
        let h = hand.map(|a| Self::arm_hand(i, a));
        let a = i.arm.as_mut()?;
        a.frame(wall, h);
        let t = a.time();
        if i.demo.is_some_and(|demo| t >= demo.until) {
            i.demo = None;
        }
        Some((hand, t))
    }

    /// Updates the controls' status (and the fitted impedance when `fit`).
    fn refresh(self, fit: bool) {
        let now = now_ms();
        let arm = self.arm_on();
        let Some(Some((status, run))) = self.inner.try_update_value(|i| {
            i.last_status = now;
            if arm {
                let a = i.arm.as_ref()?;
                let status = LiveStatus {
                    t: a.time(),
                    running: a.running(),
                    error: a.error().map(str::to_string),
                    fit: [None, None],
                };
                return Some((status, None));
            }
            let d = i.driver.as_ref()?;
            let run = fit.then(|| {
                i.last_fit = now;
                Run {
                    params: d.live(),
                    samples: d.ring.since(d.time() - WINDOW_S),
                }
            });
            Some((
                LiveStatus {
                    t: d.time(),
                    running: d.running(),
                    error: d.error().map(str::to_string),
                    fit: [None, None],
                },
                run,
            ))
        }) else {
            return;
        };
        let fit = match run {
            Some(r) => apparent_impedance(&r),
            None => self.lab.live.with_untracked(|l| l.fit),
        };
        let status = LiveStatus { fit, ..status };
        if self.lab.live.with_untracked(|l| *l != status) {
            self.lab.live.set(status);
        }
    }

    /// Publishes `window.__impedanceLab.handsOn`.
    fn publish(self, hand: Option<P3>, t: f64) {
        let robot = self.lab.arm.setup.with_untracked(|s| {
            s.as_ref()
                .map_or("planar".to_string(), |s| s.params.robot.model.clone())
        });
        self.inner.with_value(|i| {
            let (running, paused, error, x, fe, px) = match &i.arm {
                Some(a) => {
                    let (Some(x), Some(fe)) = (a.tool(), a.last3("fe")) else {
                        return;
                    };
                    let px = i.arm_view.map_or([f64::NAN; 2], |v| {
                        let (px, py, _) = v.project(x);
                        [px, py]
                    });
                    (
                        a.running(),
                        a.paused,
                        a.error(),
                        x.to_vec(),
                        fe.to_vec(),
                        px,
                    )
                }
                None => {
                    let Some(d) = i.driver.as_ref() else { return };
                    let Some(s) = d.last() else { return };
                    let px = i.view.map_or([f64::NAN; 2], |v| v.to_px(s.x));
                    (
                        d.running(),
                        d.paused,
                        d.error(),
                        s.x.to_vec(),
                        s.fe.to_vec(),
                        px,
                    )
                }
            };
            let tool = [x[0], x[1], x.get(2).copied().unwrap_or(0.0)];
            telemetry::hands_on(&telemetry::HandsOn {
                running,
                paused,
                t,
                x: &x,
                fe: &fe,
                ee_px: px,
                tool,
                tool_px: px,
                robot: &robot,
                plots: i
                    .ends
                    .iter()
                    .map(|(n, e)| (n.as_str(), e.as_slice()))
                    .collect(),
                grabbed: hand.is_some(),
                error,
                frames: i.frames,
                work_ms: &i.work_ms,
                interval_ms: &i.interval_ms,
            });
        });
    }

    /// A press on the arm canvas at `px` (CSS px): grabs the end effector when it is close; on
    /// a URDF arm's 3-D view a press elsewhere orbits it.
    pub fn press(self, ev: &web_sys::PointerEvent) {
        let px = [f64::from(ev.offset_x()), f64::from(ev.offset_y())];
        let arm = self.arm_on();
        let grabbed = self.inner.try_update_value(|i| {
            let (ee, grab) = if arm {
                let (view, tool) = (i.arm_view?, i.arm.as_ref()?.tool()?);
                let (x, y, _) = view.project(tool);
                let anchor = view.unproject((px[0], px[1]), tool);
                ([x, y], (anchor, tool))
            } else {
                let (view, d) = (i.view?, i.driver.as_ref()?);
                let m = view.to_m(px);
                (view.to_px(d.last()?.x), ([m[0], m[1], 0.0], [0.0; 3]))
            };
            let close = (ee[0] - px[0]).hypot(ee[1] - px[1]) <= GRAB_PX;
            if !close && arm {
                i.orbit = Some((ev.pointer_id(), px[0], px[1]));
                return Some(());
            }
            close.then(|| {
                i.grab = Some(Grab {
                    pointer: ev.pointer_id(),
                    anchor: grab.0,
                    through: grab.1,
                });
                i.demo = None;
            })
        });
        if matches!(grabbed, Some(Some(()))) {
            if let Some(t) = ev
                .target()
                .and_then(|t| t.dyn_into::<web_sys::Element>().ok())
            {
                let _ = t.set_pointer_capture(ev.pointer_id());
            }
            ev.prevent_default();
        }
    }

    /// The pointer moved: the hand follows it (a URDF arm's in the plane through the grabbed
    /// tool that faces the camera), or the 3-D view orbits.
    pub fn drag(self, ev: &web_sys::PointerEvent) {
        let px = [f64::from(ev.offset_x()), f64::from(ev.offset_y())];
        let arm = self.arm_on();
        let orbit = self.inner.try_update_value(|i| {
            if let Some(g) = i.grab.as_mut().filter(|g| g.pointer == ev.pointer_id()) {
                match (arm, i.view, i.arm_view) {
                    (true, _, Some(v)) => g.anchor = v.unproject((px[0], px[1]), g.through),
                    (false, Some(v), _) => {
                        let m = v.to_m(px);
                        g.anchor = [m[0], m[1], 0.0];
                    }
                    _ => {}
                }
                return None;
            }
            let o = i.orbit.as_mut().filter(|o| o.0 == ev.pointer_id())?;
            let d = (px[0] - o.1, px[1] - o.2);
            (o.1, o.2) = (px[0], px[1]);
            Some(d)
        });
        if let Some(Some((dx, dy))) = orbit {
            self.lab.arm.camera.update(|c| *c = c.orbit(dx, dy));
        }
    }

    /// The wheel over the live canvas zooms a URDF arm's 3-D view.
    pub fn wheel(self, ev: &web_sys::WheelEvent) {
        if self.arm_on() {
            ev.prevent_default();
            let k = libm::exp(-ev.delta_y() * 0.0015);
            self.lab.arm.camera.update(|c| *c = c.zoomed(k));
        }
    }

    /// The pointer let go (or was cancelled): the arm springs back.
    pub fn release(self, ev: &web_sys::PointerEvent) {
        self.inner.update_value(|i| {
            if i.grab.is_some_and(|g| g.pointer == ev.pointer_id()) {
                i.grab = None;
            }
            if i.orbit.is_some_and(|o| o.0 == ev.pointer_id()) {
                i.orbit = None;
            }
        });
    }

    /// Draws one scrolling plot (the planar arm's from its ring, a URDF arm's from its loop's
    /// window) and keeps where its lines end; whether it was drawn.
    fn draw_chart(self, kind: LiveChart) -> bool {
        let Some(c) = self.canvases.get(kind.canvas()) else {
            return false;
        };
        let dpr = device_pixel_ratio();
        let (w, _) = fit(&c, None, dpr);
        if w <= 0.0 {
            return false;
        }
        let columns = (c.width() as usize).max(50);
        let chart = self.inner.with_value(|i| match kind {
            LiveChart::Planar(k) => {
                let d = i.driver.as_ref()?;
                let view = self.lab.views.with_untracked(|v| v.of(k));
                Some(spec::live_chart(
                    k,
                    &d.ring,
                    &d.live(),
                    WINDOW_S,
                    view,
                    columns,
                ))
            }
            LiveChart::Arm(k) => Some(k.live_chart(i.arm.as_ref()?.window()?, WINDOW_S, columns)),
        });
        let Some(chart) = chart else {
            return false;
        };
        let ends: Vec<LineEnd> = chart
            .lines
            .iter()
            .filter(|l| !l.label.is_empty())
            .filter_map(|l| {
                l.points.last().map(|p| LineEnd {
                    label: l.label.clone(),
                    last: [p.0, p.1],
                })
            })
            .collect();
        let name = kind.name();
        if let Err(e) = draw::chart(c, &chart, Style::screen(dpr * self.lab.zoom())) {
            web_sys::console::warn_1(&format!("live plot {name}: {e}").into());
            return false;
        }
        self.inner
            .update_value(|i| match i.ends.iter_mut().find(|e| e.0 == name) {
                Some(e) => e.1 = ends,
                None => i.ends.push((name, ends)),
            });
        true
    }

    /// Draws a URDF arm's live 3-D view on the arm canvas (the camera of the run's view) and
    /// keeps the projection it was drawn with.
    fn draw_arm3d(self, hand: Option<P3>) {
        let Some(c) = self.canvases.get(CanvasId::LiveArm) else {
            return;
        };
        fit(&c, None, device_pixel_ratio());
        let camera = self.lab.arm.camera.get_untracked();
        let Some(Some((scene, caption, k))) = self.inner.try_update_value(|i| {
            let a = i.arm.as_mut()?;
            let state = match (a.error(), a.paused) {
                (Some(_), _) => "stopped".to_string(),
                (None, true) => "paused".to_string(),
                _ => format!("{}×", a.speed),
            };
            let caption = format!(
                "live: t = {:.2} s ({state}); drag the tool to pull it, the background to orbit",
                a.time()
            );
            Some((a.scene()?, caption, i.hand_stiffness))
        }) else {
            return;
        };
        let p = draw3d::projection(&c, &scene, camera);
        let tool = scene.tool.0;
        let mark = hand.map(|anchor| HandMark {
            tool,
            anchor,
            pull: k
                * (0..3)
                    .map(|j| (anchor[j] - tool[j]).powi(2))
                    .sum::<f64>()
                    .sqrt(),
        });
        draw3d::paint(&c, &scene, &p, &caption, mark);
        self.inner.update_value(|i| i.arm_view = Some(p));
    }

    /// Draws the arm canvas (the driver's scene) and keeps the view it was drawn with.
    fn draw_arm(self, hand: Option<P3>) {
        let Some(c) = self.canvases.get(CanvasId::LiveArm) else {
            return;
        };
        let dpr = device_pixel_ratio();
        fit(&c, None, dpr);
        let style = Style::screen(dpr * self.lab.zoom());
        let Some(scene) = self.inner.with_value(|i| {
            let hand = hand.map(|a| Self::planar_hand(i, a));
            i.driver.as_ref().and_then(|d| d.scene(hand))
        }) else {
            return;
        };
        let mut view = None;
        let drawn = draw::on(c, |area| {
            view = Some(arm::draw(area, &scene, style)?);
            Ok(())
        });
        match drawn {
            Ok(()) => self
                .inner
                .update_value(|i| i.view = view.map(|v| v.scaled(1.0 / dpr))),
            Err(e) => web_sys::console::warn_1(&format!("live arm: {e}").into()),
        }
    }
}

/// Appends a frame's figure, keeping the last 600.
fn keep_last(v: &mut Vec<f64>, x: f64) {
    v.push(x);
    if v.len() > 600 {
        v.drain(..100);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plots_take_turns_while_running_and_catch_up_once_when_stopped() {
        let mut drawn: Vec<(LiveChart, f64)> = LiveChart::all(true)
            .into_iter()
            .map(|k| (k, f64::NAN))
            .collect();
        let n = drawn.len();
        assert_eq!(n, ArmPlot::LIVE.len());
        // Running: every frame has newer samples, the plots go round one a frame.
        let mut order = Vec::new();
        let mut next = 0;
        for f in 0..2 * n {
            let now = f as f64 * 0.016;
            let i = next_stale(&drawn, next, now).unwrap();
            drawn[i].1 = now;
            next = i + 1;
            order.push(i);
        }
        assert_eq!(order, (0..2 * n).map(|f| f % n).collect::<Vec<_>>());
        // Stopped at `now`: each plot not showing it yet is drawn once more, then none.
        let now = 1.0;
        drawn[2].1 = now;
        let mut caught = Vec::new();
        while let Some(i) = next_stale(&drawn, next, now) {
            drawn[i].1 = now;
            next = i + 1;
            caught.push(i);
            assert!(caught.len() <= n, "{caught:?}");
        }
        caught.sort_unstable();
        assert_eq!(caught, (0..n).filter(|&i| i != 2).collect::<Vec<_>>());
        assert_eq!(next_stale(&[], 0, now), None);
    }
}
