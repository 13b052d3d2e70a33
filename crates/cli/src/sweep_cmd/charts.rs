//! The sweep's figures: a heatmap of one metric over a two-axis grid (the base setup marked),
//! a line over a one-axis grid, a histogram of a Monte Carlo sweep, and the envelope of x1, x2
//! and fe1 over the runs; all drawn by [`impedance_plot`], the page's charts.

use std::path::Path;

use anyhow::Result;
use impedance_core::palette::{self, ColorScale};
use impedance_core::sweep::{Axis, Envelope, Metric, Plan, Spacing, Sweep, TracePoint};
use impedance_core::Run;
use impedance_plot::axis::short;
use impedance_plot::heatmap::{base_marks, cell_position, GridAxis, Heatmap, Key, Paint, NULL};
use impedance_plot::{Chart, Legend};

use super::{nominal_metrics, Cell};
use crate::plot::{figure, png, Band, Bars, Line, STYLE};

/// What a figure of one metric shows, for a planar or a URDF arm's sweep.
pub struct MetricFigure<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// The varied paths.
    pub paths: Vec<String>,
    /// The base's scenario.
    pub scenario: String,
    /// The metric's column name.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The base's value of each varied path.
    pub base_values: Vec<Option<f64>>,
    /// The metric of the base setup (a histogram marks it), if known.
    pub nominal: Option<f64>,
    /// Whether a null is a settle time that never comes.
    pub settle: bool,
}

impl MetricFigure<'_> {
    fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }
}

/// The figure of one metric over the sweep: a heatmap (two axes), a line (one axis) or a
/// histogram (Monte Carlo). `cells` holds one entry per run, in run order.
pub fn metric_png(path: &Path, sweep: &Sweep, metric: Metric, cells: &[Cell]) -> Result<()> {
    let monte_carlo = matches!(sweep.plan(), Plan::MonteCarlo { .. });
    let fig = MetricFigure {
        plan: sweep.plan(),
        paths: sweep.paths().iter().map(|p| p.to_string()).collect(),
        scenario: sweep.base().scenario.name().to_string(),
        name: metric.name().to_string(),
        unit: metric.unit().to_string(),
        base_values: sweep.base_values(),
        nominal: if monte_carlo {
            nominal_metrics(sweep).and_then(|m| metric.value(&m))
        } else {
            None
        },
        settle: metric == Metric::SettleTimeS1 || metric == Metric::SettleTimeS2,
    };
    figure_png(path, &fig, cells)
}

/// The figure of `fig`'s metric: a heatmap (two axes), a line (one axis) or a histogram
/// (Monte Carlo). `cells` holds one entry per run, in run order.
pub fn figure_png(path: &Path, fig: &MetricFigure, cells: &[Cell]) -> Result<()> {
    match fig.plan {
        Plan::Grid(axes) if axes.len() == 2 => heatmap(path, fig, axes, cells),
        Plan::Grid(axes) => line(path, fig, &axes[0], cells),
        Plan::MonteCarlo { .. } => histogram(path, fig, cells),
    }
}

fn counts(cells: &[Cell]) -> (usize, usize) {
    let failed = cells.iter().filter(|c| **c == Cell::Failed).count();
    let null = cells.iter().filter(|c| **c == Cell::Null).count();
    (failed, null)
}

fn spacing_note(axis: &Axis) -> &'static str {
    match axis.spacing {
        Spacing::Linear => "",
        Spacing::Log => ", log spacing",
    }
}

/// A grid axis of the map: its path and spacing, and each value's text.
fn grid_axis(axis: &Axis) -> GridAxis {
    GridAxis::of(axis, format!("{}{}", axis.path, spacing_note(axis)))
}

/// A heatmap of `metric` over a two-axis grid: the first axis across, the second up.
fn heatmap(path: &Path, fig: &MetricFigure, axes: &[Axis], cells: &[Cell]) -> Result<()> {
    let (ax, ay) = (&axes[0], &axes[1]);
    let colors = ColorScale::of(cells.iter().filter_map(|c| match c {
        Cell::Value(v) => Some(*v),
        _ => None,
    }));
    let (failed, null) = counts(cells);
    let base = &fig.base_values;
    let mut marks = Vec::new();
    // The base setup (the paper's setting for a preset), framed where it lies within the grid.
    if let (Some(x), Some(y)) = (
        cell_position(ax, base.first().copied().flatten()),
        cell_position(ay, base.get(1).copied().flatten()),
    ) {
        marks.extend(base_marks((x, y)));
    }
    let settle = fig.settle;
    let map = Heatmap {
        title: format!(
            "{} over {} x {} ({}, {} runs)",
            fig.label(),
            ax.path,
            ay.path,
            fig.scenario,
            cells.len()
        ),
        x: grid_axis(ax),
        y: Some(grid_axis(ay)),
        one_row: String::new(),
        cells: cells
            .iter()
            .map(|c| match *c {
                Cell::Value(v) => Paint::Value(v),
                Cell::Null => Paint::Null,
                Cell::Failed => Paint::Failed,
            })
            .collect(),
        colors,
        marks,
        key: Key::Bar {
            caption: if colors.log {
                format!("{} (log scale)", fig.unit)
            } else {
                fig.unit.clone()
            },
        },
        notes: vec![
            ("base setup".into(), palette::BLACK, 3.0),
            (format!("failed run ({failed})"), palette::RED, 3.0),
            (
                format!(
                    "{} ({null})",
                    if settle { "never within 1 mm" } else { "null" }
                ),
                NULL,
                8.0,
            ),
        ],
        null_text: "-".into(),
    };
    png(path, (1300, 1000), |root| {
        impedance_plot::heatmap::draw(root, &map, STYLE).map(|_| ())
    })
}

/// A line of `metric` over a one-axis grid, the base setup dashed.
fn line(path: &Path, fig: &MetricFigure, axis: &Axis, cells: &[Cell]) -> Result<()> {
    let (failed, null) = counts(cells);
    let points: Vec<(f64, f64)> = cells
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            Cell::Value(v) => Some((axis.value(i as u32), *v)),
            _ => None,
        })
        .collect();
    let mut chart = Chart::over_time(
        format!(
            "{} runs: {failed} failed, {null} null (not drawn)",
            cells.len()
        ),
        fig.label(),
    );
    chart.x_label = format!("{}{}", axis.path, spacing_note(axis));
    chart
        .lines
        .push(Line::solid(fig.name.clone(), palette::BLUE, points).width(3.0));
    if let Some(b) = fig.base_values.first().copied().flatten() {
        // Across the whole y range (a flat metric gave a line of no height).
        let (lo, hi) = chart.y_span();
        chart.lines.push(Line::dashed(
            format!("base setup, {} = {}", axis.path, short(b)),
            palette::BLACK,
            vec![(b, lo), (b, hi)],
        ));
    }
    figure(
        path,
        &format!("{} over {} ({})", fig.label(), axis.path, fig.scenario),
        &[chart],
        1300,
        800,
    )
}

/// A histogram of `metric` over the runs of a Monte Carlo sweep, the base setup's value dashed.
fn histogram(path: &Path, fig: &MetricFigure, cells: &[Cell]) -> Result<()> {
    let values: Vec<f64> = cells
        .iter()
        .filter_map(|c| match c {
            Cell::Value(v) => Some(*v),
            _ => None,
        })
        .collect();
    let (failed, null) = counts(cells);
    let nominal = fig.nominal;
    let mut lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if let Some(n) = nominal {
        lo = lo.min(n);
        hi = hi.max(n);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * hi.abs().max(1.0) {
        let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo, hi) = (lo - pad, hi + pad);
    }
    let bins = ((values.len() as f64).sqrt().round() as usize).clamp(10, 60);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u64; bins];
    for v in &values {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.15;
    let mut chart = Chart::over_time(
        format!(
            "{} drawn; {failed} failed and {null} null not drawn; sampled: {}",
            values.len(),
            fig.paths.join(", ")
        ),
        "runs",
    );
    chart.x_label = fig.label();
    chart.x_range = Some((lo, hi));
    chart.y_range = Some((0.0, top));
    chart.bars.push(Bars {
        label: String::new(),
        color: palette::BLUE,
        bars: counts
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let a = lo + width * k as f64;
                (a, a + width, c as f64)
            })
            .collect(),
    });
    if let Some(n) = nominal {
        chart.lines.push(Line::dashed(
            format!("base setup: {}", short(n)),
            palette::BLACK,
            vec![(n, 0.0), (n, top)],
        ));
    } else {
        chart.legend = Legend::Hidden;
    }
    figure(
        path,
        &format!(
            "{} over {} Monte Carlo runs ({})",
            fig.label(),
            cells.len(),
            fig.scenario
        ),
        &[chart],
        1300,
        800,
    )
}

/// From this time on (s) the envelope figure zooms in on x1 and fe1: after the impact, the
/// runs differ by far less than the transient's size.
const ZOOM_FROM: f64 = 0.3;

/// One panel of an envelope figure: its column (an index into the envelope's names), the
/// column's name, the axis label with its unit, what it is, and the time (s) from which it
/// zooms in (`None`: the whole run).
pub struct EnvelopePanel {
    /// The column, an index into [`Envelope::names`].
    pub column: usize,
    /// The column's name, as in the CSV.
    pub name: &'static str,
    /// The axis label with its unit.
    pub unit: &'static str,
    /// What it is.
    pub what: &'static str,
    /// From this time on only, s.
    pub zoom: Option<f64>,
}

/// The envelope of a Monte Carlo sweep: x1, x2 and fe1 over time, the min-max band, the mean,
/// the first runs as thin lines and the base setup dashed; x1 and fe1 again from
/// [`ZOOM_FROM`] on, where their spread is visible.
pub fn envelope_png(
    path: &Path,
    sweep: &Sweep,
    env: &Envelope,
    traces: &[Vec<TracePoint>],
    nominal: Option<&Run>,
) -> Result<()> {
    let panel = |column, name, unit, what, zoom| EnvelopePanel {
        column,
        name,
        unit,
        what,
        zoom,
    };
    let panels = [
        panel(0, "x1", "X1 (m)", "end-effector x", None),
        panel(0, "x1", "X1 (m)", "end-effector x", Some(ZOOM_FROM)),
        panel(1, "x2", "X2 (m)", "end-effector y", None),
        panel(2, "fe1", "Fe1 (N)", "contact force", None),
        panel(2, "fe1", "Fe1 (N)", "contact force", Some(ZOOM_FROM)),
    ];
    let nominal = nominal.map(impedance_core::sweep::trace);
    envelope_figure(
        path,
        &format!(
            "Envelope of {} Monte Carlo runs ({}; sampled: {})",
            env.runs(),
            sweep.base().scenario.name(),
            sweep.paths().join(", ")
        ),
        env,
        &panels,
        traces,
        nominal.as_deref(),
    )
}

/// An envelope figure of any arm: per panel the min-max band of its column over the runs, the
/// mean, the first runs (`traces`, rows `[t, one value per column]`) as thin lines and the base
/// setup (`nominal`, rows of the same shape) dashed.
pub fn envelope_figure<R: AsRef<[f64]>>(
    path: &Path,
    title: &str,
    env: &Envelope,
    panels: &[EnvelopePanel],
    traces: &[Vec<R>],
    nominal: Option<&[R]>,
) -> Result<()> {
    let end = env.times().last().copied().unwrap_or(1.0);
    let mut charts = Vec::new();
    for p in panels {
        let c = p.column;
        let mut panel = Chart::over_time(
            match p.zoom {
                None => format!("{} {}: {} runs", p.what, p.name, env.runs()),
                Some(t0) => format!("{} {} from t = {t0} s (zoom)", p.what, p.name),
            },
            p.unit.to_string(),
        );
        if let Some(t0) = p.zoom {
            panel.x_range = Some((t0, end));
        }
        panel.bands.push(Band {
            label: "min to max over the runs".into(),
            color: palette::BLUE,
            alpha: 0.3,
            points: (0..env.times().len())
                .map(|k| {
                    let [lo, _, hi] = env.at(k, c);
                    (env.times()[k], lo, hi)
                })
                .collect(),
        });
        for (k, t) in traces.iter().enumerate() {
            let label = if k == 0 {
                format!("the first {} runs", traces.len())
            } else {
                String::new()
            };
            panel.lines.push(
                Line::solid(
                    label,
                    palette::GREY,
                    t.iter()
                        .map(|r| (r.as_ref()[0], r.as_ref()[c + 1]))
                        .collect(),
                )
                .width(1.0)
                .alpha(0.7),
            );
        }
        panel.lines.push(Line::solid(
            "mean",
            palette::BLUE,
            (0..env.times().len())
                .map(|k| (env.times()[k], env.at(k, c)[1]))
                .collect(),
        ));
        if let Some(run) = nominal {
            panel.lines.push(Line::dashed(
                "base setup",
                palette::BLACK,
                run.iter()
                    .map(|r| (r.as_ref()[0], r.as_ref()[c + 1]))
                    .collect(),
            ));
        }
        charts.push(panel);
    }
    figure(path, title, &charts, 1400, 420)
}
