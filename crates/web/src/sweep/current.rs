//! The sweep on screen, as data: what was asked and what has arrived. The driver
//! ([`super::driver`]) fills it; the heatmap and the Monte Carlo charts (`crate::plot`) read it.

use std::rc::Rc;

use impedance_core::sweep::Sweep;

use super::cells::Cells;
use super::family::{Band, Columns};
use super::map::Shape;
use super::settings::{Mode, Settings};

/// The view of a Monte Carlo chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FamilyView {
    /// The whole run.
    Full,
    /// From `crate::plot::family::AFTER_S` on, where the arms differ by less than the transient.
    After,
}

/// The sweep on screen: what was asked and what arrived.
pub struct Current {
    /// The sweep's id (its workers' messages carry it).
    pub id: u64,
    /// The sweep.
    pub sweep: Rc<Sweep>,
    /// Grid or Monte Carlo.
    pub mode: Mode,
    /// The settings it was started with.
    pub settings: Settings,
    /// The base setup's own metrics, in [`impedance_core::sweep::Metric::ALL`] order (when its
    /// exact run was on screen at the start).
    pub base_metrics: Option<Vec<Option<f64>>>,
    /// The grid's shape (`None` for Monte Carlo).
    pub shape: Option<Shape>,
    /// The cells so far.
    pub cells: Cells,
    /// Monte Carlo: columns per trace.
    pub columns: usize,
    /// Monte Carlo: the envelope of X1 and Fe1 over the runs so far.
    pub bands: [Band; 2],
    /// Monte Carlo: the runs drawn as lines (the first `TRACES_DRAWN` of the driver, by index).
    pub traces: Vec<(u64, [Columns; 2])>,
    /// Monte Carlo: the base setup's own run, reduced like the others (when it was on screen).
    pub base: Option<[Columns; 2]>,
    /// The click on Start, ms (`performance.now()`).
    pub started: f64,
    /// The last cell's arrival, ms.
    pub finished: Option<f64>,
}
