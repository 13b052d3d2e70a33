//! The page's canvases, held by `NodeRef`s ([`Canvases`], in context): a component binds its
//! `<canvas>` with [`Canvases::node_ref`], and whoever draws asks [`Canvases::get`]; no canvas
//! is looked up by a CSS selector. [`fit`] matches a canvas's pixels to its box.

use leptos::html;
use leptos::prelude::*;

use crate::plot::PlotKind;
use crate::robot::plots::ArmPlot;

/// A canvas of the page.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CanvasId {
    /// A plot of the 5-second runs, or their arm (`canvas[data-plot]`).
    Plot(PlotKind),
    /// The hands-on mode's arm (`canvas[data-live="arm"]`).
    LiveArm,
    /// A scrolling plot of the hands-on mode (`canvas[data-live]`).
    Live(PlotKind),
    /// The Sweep panel's map (`canvas[data-sweep-plot="map"]`).
    SweepMap,
    /// A Monte Carlo chart of the Sweep panel, by its curve's index.
    SweepFamily(usize),
    /// A URDF arm's 3-D view (`canvas[data-arm-view]`).
    Arm3d,
    /// A URDF arm's plot (`canvas[data-arm-plot]`).
    ArmPlot(ArmPlot),
    /// A URDF arm's scrolling plot of the hands-on mode (`canvas[data-live="arm-NAME"]`).
    LiveArmPlot(ArmPlot),
}

impl CanvasId {
    /// Every canvas of the page.
    pub fn all() -> impl Iterator<Item = CanvasId> {
        PlotKind::ALL
            .into_iter()
            .map(CanvasId::Plot)
            .chain([CanvasId::LiveArm])
            .chain(PlotKind::LIVE.into_iter().map(CanvasId::Live))
            .chain([
                CanvasId::SweepMap,
                CanvasId::SweepFamily(0),
                CanvasId::SweepFamily(1),
                CanvasId::Arm3d,
            ])
            .chain(ArmPlot::ALL.into_iter().map(CanvasId::ArmPlot))
            .chain(ArmPlot::LIVE.into_iter().map(CanvasId::LiveArmPlot))
    }
}

/// Every canvas's `NodeRef` (`Copy`; provided through context).
#[derive(Clone, Copy)]
pub struct Canvases {
    refs: StoredValue<Vec<(CanvasId, NodeRef<html::Canvas>)>, LocalStorage>,
}

/// The canvases from the context.
pub fn use_canvases() -> Canvases {
    expect_context::<Canvases>()
}

impl Canvases {
    /// One `NodeRef` per canvas of the page (call under the page's owner).
    pub fn new() -> Canvases {
        Canvases {
            refs: StoredValue::new_local(CanvasId::all().map(|id| (id, NodeRef::new())).collect()),
        }
    }

    /// Gives the canvases to the components below the current owner.
    pub fn provide(self) {
        provide_context(self);
    }

    /// The `NodeRef` to bind canvas `id` with (`<canvas node_ref=...>`).
    pub fn node_ref(self, id: CanvasId) -> NodeRef<html::Canvas> {
        self.refs
            .with_value(|r| r.iter().find(|(i, _)| *i == id).map(|(_, n)| *n))
            .unwrap_or_default()
    }

    /// Canvas `id`, once it is in the page.
    pub fn get(self, id: CanvasId) -> Option<web_sys::HtmlCanvasElement> {
        self.node_ref(id).get_untracked()
    }
}

impl Default for Canvases {
    fn default() -> Canvases {
        Canvases::new()
    }
}

/// Matches a canvas's pixel size to its CSS box of `css` pixels (`None`: its client size)
/// times `scale` device pixels per CSS pixel. Returns the CSS size.
pub fn fit(c: &web_sys::HtmlCanvasElement, css: Option<(f64, f64)>, scale: f64) -> (f64, f64) {
    let (cw, ch) =
        css.unwrap_or_else(|| (f64::from(c.client_width()), f64::from(c.client_height())));
    let w = (cw * scale).round() as u32;
    let h = (ch * scale).round() as u32;
    if w > 0 && h > 0 && (c.width() != w || c.height() != h) {
        c.set_width(w);
        c.set_height(h);
    }
    (cw, ch)
}
