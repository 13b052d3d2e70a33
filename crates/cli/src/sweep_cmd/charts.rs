//! The sweep's figures: a heatmap of one metric over a two-axis grid (the base setup marked),
//! a line over a one-axis grid, a histogram of a Monte Carlo sweep, and the envelope of x1, x2
//! and fe1 over the runs.

use std::path::Path;

use anyhow::{anyhow, Result};
use impedance_core::sweep::{Axis, Envelope, Metric, Plan, Spacing, Sweep, TracePoint};
use impedance_core::Run;
use plotters::prelude::*;

use super::{nominal_metrics, Cell};
use crate::plot::{
    figure, nice_ticks, register_font, tick_label, Band, Panel, Series, TickedAxis, FAMILY,
};

const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREY: RGBColor = RGBColor(150, 150, 150);
const FAILED: RGBColor = RGBColor(232, 232, 232);
const NULL: RGBColor = RGBColor(70, 70, 70);
const CROSS: RGBColor = RGBColor(214, 39, 40);

/// Viridis at nine stops (matplotlib's), interpolated linearly.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `f` in `[0, 1]`.
pub fn viridis(f: f64) -> RGBColor {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = f * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let t = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour scale of a set of values: linear, or logarithmic when every value is positive and
/// they span more than two decades.
#[derive(Clone, Copy, Debug)]
struct ColorScale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl ColorScale {
    fn of(values: impl Iterator<Item = f64> + Clone) -> ColorScale {
        let lo = values.clone().fold(f64::INFINITY, f64::min);
        let hi = values.fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return ColorScale {
                lo: 0.0,
                hi: 1.0,
                log: false,
            };
        }
        let log = lo > 0.0 && hi / lo > 100.0;
        let (lo, hi) = if log {
            (lo.log10(), hi.log10())
        } else {
            (lo, hi)
        };
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, hi + 0.5)
        };
        ColorScale { lo, hi, log }
    }

    fn fwd(self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    fn color(self, v: f64) -> RGBColor {
        viridis((self.fwd(v) - self.lo) / (self.hi - self.lo))
    }
}

/// A number in about three significant digits, for cells and ticks.
fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn label_of(metric: Metric) -> String {
    if metric.unit().is_empty() {
        metric.name().to_string()
    } else {
        format!("{} ({})", metric.name(), metric.unit())
    }
}

fn err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> anyhow::Error + '_ {
    move |e| anyhow!("{}: {e}", path.display())
}

/// The figure of one metric over the sweep: a heatmap (two axes), a line (one axis) or a
/// histogram (Monte Carlo). `cells` holds one entry per run, in run order.
pub fn metric_png(path: &Path, sweep: &Sweep, metric: Metric, cells: &[Cell]) -> Result<()> {
    match sweep.plan() {
        Plan::Grid(axes) if axes.len() == 2 => heatmap(path, sweep, axes, metric, cells),
        Plan::Grid(axes) => line(path, sweep, &axes[0], metric, cells),
        Plan::MonteCarlo { .. } => histogram(path, sweep, metric, cells),
    }
}

fn counts(cells: &[Cell]) -> (usize, usize) {
    let failed = cells.iter().filter(|c| **c == Cell::Failed).count();
    let null = cells.iter().filter(|c| **c == Cell::Null).count();
    (failed, null)
}

/// Tick labels of a grid axis at its points' indices (about 10 of them).
fn axis_ticks(axis: &Axis) -> (TickedAxis, impl Fn(&f64) -> String + '_) {
    let n = axis.count;
    let every = n.div_ceil(10).max(1);
    let ticks = (0..n)
        .filter(|i| i % every == 0 || *i == n - 1)
        .map(f64::from)
        .collect();
    let ax = TickedAxis {
        lo: -0.5,
        hi: f64::from(n) - 0.5,
        ticks,
    };
    let label = move |v: &f64| {
        let i = v.round();
        if (v - i).abs() < 1e-6 && i >= 0.0 && i < f64::from(axis.count) {
            short(axis.value(i as u32))
        } else {
            String::new()
        }
    };
    (ax, label)
}

fn spacing_note(axis: &Axis) -> &'static str {
    match axis.spacing {
        Spacing::Linear => "",
        Spacing::Log => ", log spacing",
    }
}

/// A heatmap of `metric` over a two-axis grid: the first axis across, the second up.
fn heatmap(
    path: &Path,
    sweep: &Sweep,
    axes: &[Axis],
    metric: Metric,
    cells: &[Cell],
) -> Result<()> {
    register_font()?;
    let (ax, ay) = (&axes[0], &axes[1]);
    let (nx, ny) = (ax.count, ay.count);
    let scale = ColorScale::of(cells.iter().filter_map(|c| match c {
        Cell::Value(v) => Some(*v),
        _ => None,
    }));
    let (failed, null) = counts(cells);
    let root = BitMapBackend::new(path, (1300, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(err(path))?;
    let (top, body) = root.split_vertically(90);
    top.draw(&Text::new(
        format!(
            "{} over {} x {} ({}, {} runs)",
            label_of(metric),
            ax.path,
            ay.path,
            sweep.base().scenario.name(),
            cells.len()
        ),
        (20, 12),
        (FAMILY, 30),
    ))
    .map_err(err(path))?;
    top.draw(&Text::new(
        format!(
            "framed: the base setup{}; light grey with a red x: the run failed ({failed}); dark grey: {} ({null}); colour scale {}",
            match sweep.base_values().as_slice() {
                [Some(a), Some(b)] => format!(" ({}, {})", short(*a), short(*b)),
                _ => String::new(),
            },
            if metric == Metric::SettleTimeS1 || metric == Metric::SettleTimeS2 { "never within 1 mm" } else { "null" },
            if scale.log { "logarithmic" } else { "linear" }
        ),
        (20, 56),
        (FAMILY, 18),
    ))
    .map_err(err(path))?;
    let (main, bar) = body.split_horizontally(1110);
    let (xa, xlabel) = axis_ticks(ax);
    let (ya, ylabel) = axis_ticks(ay);
    let mut chart = ChartBuilder::on(&main)
        .margin(16)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(xa, ya)
        .map_err(err(path))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("{}{}", ax.path, spacing_note(ax)))
        .y_desc(format!("{}{}", ay.path, spacing_note(ay)))
        .label_style((FAMILY, 17))
        .axis_desc_style((FAMILY, 20))
        .x_label_formatter(&xlabel)
        .y_label_formatter(&ylabel)
        .draw()
        .map_err(err(path))?;
    let text_in_cells = nx <= 16 && ny <= 16;
    for (index, cell) in cells.iter().enumerate() {
        let i = f64::from((index as u64 / u64::from(ny)) as u32);
        let j = f64::from((index as u64 % u64::from(ny)) as u32);
        let rect = [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)];
        let (fill, text, ink) = match *cell {
            Cell::Value(v) => {
                let c = scale.color(v);
                let light = scale.fwd(v) > scale.lo + 0.6 * (scale.hi - scale.lo);
                (c, short(v), if light { BLACK } else { WHITE })
            }
            Cell::Null => (NULL, "-".to_string(), WHITE),
            Cell::Failed => (FAILED, String::new(), BLACK),
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(rect, fill.filled())))
            .map_err(err(path))?;
        if *cell == Cell::Failed {
            let st = ShapeStyle::from(CROSS).stroke_width(2);
            chart
                .draw_series([
                    PathElement::new(vec![(i - 0.3, j - 0.3), (i + 0.3, j + 0.3)], st),
                    PathElement::new(vec![(i - 0.3, j + 0.3), (i + 0.3, j - 0.3)], st),
                ])
                .map_err(err(path))?;
        }
        if text_in_cells && !text.is_empty() {
            let style = TextStyle::from((FAMILY, 15).into_font()).color(&ink).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ),
            );
            chart
                .draw_series(std::iter::once(Text::new(text, (i, j), style)))
                .map_err(err(path))?;
        }
    }
    // The base setup (the paper's setting for a preset), where it lies within the grid.
    let base = sweep.base_values();
    if let (Some(bx), Some(by)) = (base[0], base[1]) {
        if let (Some(px), Some(py)) = (ax.position(bx), ay.position(by)) {
            let inside = |p: f64, n: u32| p >= -0.5 && p <= f64::from(n) - 0.5;
            if inside(px, nx) && inside(py, ny) {
                // A frame one cell wide around the base setup, so the cell's text stays legible.
                let frame = |c: RGBColor, w: u32| {
                    PathElement::new(
                        vec![
                            (px - 0.5, py - 0.5),
                            (px + 0.5, py - 0.5),
                            (px + 0.5, py + 0.5),
                            (px - 0.5, py + 0.5),
                            (px - 0.5, py - 0.5),
                        ],
                        ShapeStyle::from(c).stroke_width(w),
                    )
                };
                chart
                    .draw_series([frame(WHITE, 7), frame(BLACK, 3)])
                    .map_err(err(path))?;
            }
        }
    }
    colour_bar(&bar, scale, metric).map_err(err(path))?;
    root.present().map_err(err(path))?;
    Ok(())
}

/// Ticks of a log colour scale (in log10 units): 1, 2 and 5 times the powers of ten within
/// `[lo, hi]`, or the powers alone when that is too many.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let decades = (lo.floor() as i32)..=(hi.ceil() as i32);
    let within = |m: &[f64]| -> Vec<f64> {
        decades
            .clone()
            .flat_map(|d| m.iter().map(move |k| (k * 10f64.powi(d)).log10()))
            .filter(|v| *v >= lo - 1e-9 && *v <= hi + 1e-9)
            .collect()
    };
    let dense = within(&[1.0, 2.0, 5.0]);
    if dense.len() <= 10 {
        dense
    } else {
        within(&[1.0])
    }
}

/// The colour bar of a heatmap, labelled in the metric's values.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    scale: ColorScale,
    metric: Metric,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let ticks = if scale.log {
        log_ticks(scale.lo, scale.hi)
    } else {
        nice_ticks(scale.lo, scale.hi, 8)
    };
    let step = if ticks.len() > 1 {
        ticks[1] - ticks[0]
    } else {
        1.0
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(16)
        .margin_bottom(86)
        .margin_right(10)
        .y_label_area_size(90)
        .caption(metric.unit(), (FAMILY, 18))
        .build_cartesian_2d(
            0.0..1.0,
            TickedAxis {
                lo: scale.lo,
                hi: scale.hi,
                ticks,
            },
        )
        .map_err(|e| anyhow!("{e}"))?;
    let log = scale.log;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FAMILY, 16))
        .y_label_formatter(&|v| {
            if log {
                short(10f64.powf(*v))
            } else {
                tick_label(*v, step)
            }
        })
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    let n = 200;
    chart
        .draw_series((0..n).map(|k| {
            let a = scale.lo + (scale.hi - scale.lo) * f64::from(k) / f64::from(n);
            let b = scale.lo + (scale.hi - scale.lo) * f64::from(k + 1) / f64::from(n);
            let f = (f64::from(k) + 0.5) / f64::from(n);
            Rectangle::new([(0.0, a), (1.0, b)], viridis(f).filled())
        }))
        .map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// A line of `metric` over a one-axis grid, the base setup dashed.
fn line(path: &Path, sweep: &Sweep, axis: &Axis, metric: Metric, cells: &[Cell]) -> Result<()> {
    let (failed, null) = counts(cells);
    let points: Vec<(f64, f64)> = cells
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c {
            Cell::Value(v) => Some((axis.value(i as u32), *v)),
            _ => None,
        })
        .collect();
    let mut panel = Panel::over_time(
        format!(
            "{} runs: {failed} failed, {null} null (not drawn)",
            cells.len()
        ),
        label_of(metric),
    );
    panel.x_label = format!("{}{}", axis.path, spacing_note(axis));
    let mut s = Series::solid(metric.name(), BLUE, points.clone());
    s.width = 3;
    panel.series.push(s);
    if let Some(b) = sweep.base_values()[0] {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.1), h.max(p.1))
            });
        if lo.is_finite() {
            panel.series.push(Series::dashed(
                format!("base setup, {} = {}", axis.path, short(b)),
                BLACK,
                vec![(b, lo), (b, hi)],
            ));
        }
    }
    figure(
        path,
        &format!(
            "{} over {} ({})",
            label_of(metric),
            axis.path,
            sweep.base().scenario.name()
        ),
        &[panel],
        1300,
        800,
    )
}

/// A histogram of `metric` over the runs of a Monte Carlo sweep, the base setup's value dashed.
fn histogram(path: &Path, sweep: &Sweep, metric: Metric, cells: &[Cell]) -> Result<()> {
    register_font()?;
    let values: Vec<f64> = cells
        .iter()
        .filter_map(|c| match c {
            Cell::Value(v) => Some(*v),
            _ => None,
        })
        .collect();
    let (failed, null) = counts(cells);
    let nominal = nominal_metrics(sweep).and_then(|m| metric.value(&m));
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
    let root = BitMapBackend::new(path, (1300, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(err(path))?;
    let (title, body) = root.split_vertically(60);
    title
        .titled(
            &format!(
                "{} over {} Monte Carlo runs ({})",
                label_of(metric),
                cells.len(),
                sweep.base().scenario.name()
            ),
            (FAMILY, 28),
        )
        .map_err(err(path))?;
    let xt = nice_ticks(lo, hi, 10);
    let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { hi - lo };
    let yt = nice_ticks(0.0, top, 8)
        .into_iter()
        .filter(|v| v.fract() == 0.0)
        .collect();
    let mut chart = ChartBuilder::on(&body)
        .caption(
            format!(
                "{} drawn; {failed} failed and {null} null not drawn; sampled: {}",
                values.len(),
                sweep.paths().join(", ")
            ),
            (FAMILY, 20),
        )
        .margin(16)
        .margin_right(30)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(
            TickedAxis { lo, hi, ticks: xt },
            TickedAxis {
                lo: 0.0,
                hi: top,
                ticks: yt,
            },
        )
        .map_err(err(path))?;
    chart
        .configure_mesh()
        .x_desc(label_of(metric))
        .y_desc("runs")
        .label_style((FAMILY, 17))
        .axis_desc_style((FAMILY, 20))
        .x_label_formatter(&|v| tick_label(*v, xstep))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(err(path))?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let a = lo + width * k as f64;
            Rectangle::new([(a, 0.0), (a + width, c as f64)], BLUE.mix(0.8).filled())
        }))
        .map_err(err(path))?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let a = lo + width * k as f64;
            Rectangle::new([(a, 0.0), (a + width, c as f64)], WHITE.stroke_width(1))
        }))
        .map_err(err(path))?;
    if let Some(n) = nominal {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(n, 0.0), (n, top)],
                10,
                6,
                ShapeStyle::from(BLACK).stroke_width(2),
            ))
            .map_err(err(path))?
            .label(format!("base setup: {}", short(n)))
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 28, y)],
                    ShapeStyle::from(BLACK).stroke_width(2),
                )
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(err(path))?;
    }
    root.present().map_err(err(path))?;
    Ok(())
}

/// From this time on (s) the envelope figure zooms in on x1 and fe1: after the impact, the
/// runs differ by far less than the transient's size.
const ZOOM_FROM: f64 = 0.3;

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
    let names = [
        (0, "x1", "X1 (m)", "end-effector x", None),
        (0, "x1", "X1 (m)", "end-effector x", Some(ZOOM_FROM)),
        (1, "x2", "X2 (m)", "end-effector y", None),
        (2, "fe1", "Fe1 (N)", "contact force", None),
        (2, "fe1", "Fe1 (N)", "contact force", Some(ZOOM_FROM)),
    ];
    let end = env.times().last().copied().unwrap_or(1.0);
    let mut panels = Vec::new();
    for &(c, name, unit, what, zoom) in &names {
        let mut panel = Panel::over_time(
            match zoom {
                None => format!("{what} {name}: {} runs", env.runs()),
                Some(t0) => format!("{what} {name} from t = {t0} s (zoom)"),
            },
            unit.to_string(),
        );
        if let Some(t0) = zoom {
            panel.x_range = Some((t0, end));
        }
        panel.bands.push(Band {
            label: "min to max over the runs".into(),
            color: BLUE,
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
            let mut s = Series::solid(label, GREY, t.iter().map(|p| (p[0], p[c + 1])).collect());
            s.width = 1;
            panel.series.push(s);
        }
        panel.series.push(Series::solid(
            "mean",
            BLUE,
            (0..env.times().len())
                .map(|k| (env.times()[k], env.at(k, c)[1]))
                .collect(),
        ));
        if let Some(run) = nominal {
            let pick = |s: &impedance_core::Sample| [s.x[0], s.x[1], s.fe[0]][c];
            panel.series.push(Series::dashed(
                "base setup",
                BLACK,
                run.samples.iter().map(|s| (s.t, pick(s))).collect(),
            ));
        }
        panels.push(panel);
    }
    figure(
        path,
        &format!(
            "Envelope of {} Monte Carlo runs ({}; sampled: {})",
            env.runs(),
            sweep.base().scenario.name(),
            sweep.paths().join(", ")
        ),
        &panels,
        1400,
        420,
    )
}
