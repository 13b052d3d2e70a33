//! The Monte Carlo charts: X1 and Fe1 of every arm as thin lines (the first
//! [`TRACES_DRAWN`](crate::sweep::driver::TRACES_DRAWN) runs), the envelope over all of them as
//! a band, its mean, and the base setup's own arm dashed; drawn from the per-column reductions
//! of [`crate::sweep::family`], so a run costs the canvas' width in points however long it is.
//! Their legend is the page's (one for both charts, in HTML beside them: on a projector's
//! short charts a legend box would hide the arms).

use impedance_core::palette::{self, Rgb};
use impedance_core::Params;
use plotters::prelude::*;

use super::draw::{canvas_area, caption_font, err, grid, rgb, width, GridText};
use super::heatmap::{canvas, nice_step};
use super::kind::desired_force;
use super::spec::tick;
use crate::sweep::cells::short;
use crate::sweep::current::{Current, FamilyView};
use crate::sweep::family::{column_time, Columns, Signal};

/// The start of the "after the transient" view, s: from here on the arms differ by far less
/// than the transient's size (the CLI's envelope figure zooms in from the same time).
pub const AFTER_S: f64 = 0.3;

/// The points of one run's columns within `[t0, t_end]`: each column's minimum then maximum,
/// so that a spike one sample wide is drawn.
fn points(c: &Columns, t_end: f64, t0: f64) -> Vec<(f64, f64)> {
    let n = c.len();
    let mut out = Vec::with_capacity(2 * n);
    for k in 0..n {
        let t = column_time(k, t_end, n);
        if t < t0 || !(c.min[k].is_finite() && c.max[k].is_finite()) {
            continue;
        }
        out.push((t, c.min[k]));
        if c.max[k] != c.min[k] {
            out.push((t, c.max[k]));
        }
    }
    out
}

/// The y range of the band and the base arm over the columns in view, padded (`None`: no value).
fn y_range(c: &Current, k: usize, in_view: &dyn Fn(usize) -> bool) -> (f64, f64) {
    let band = &c.bands[k];
    let base_cols = c.base.as_ref().map(|b| &b[k]);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for j in (0..band.min.len()).filter(|&j| in_view(j)) {
        for v in [band.min[j], band.max[j]]
            .into_iter()
            .chain(base_cols.map(|b| b.min[j]))
            .chain(base_cols.map(|b| b.max[j]))
        {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !lo.is_finite() {
        (-1.0, 1.0)
    } else if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let d = hi.abs().max(1.0) * 0.1;
        (lo - d, hi + d)
    } else {
        let pad = (hi - lo) * 0.06;
        (lo - pad, hi + pad)
    }
}

/// A chart's reference level: the wall for X1 (when there is one), the desired force for Fe1;
/// its value, colour and name.
pub fn level_of(signal: Signal, p: &Params) -> Option<(f64, Rgb, &'static str)> {
    match signal {
        Signal::X1 => p
            .wall
            .enabled
            .then_some((p.wall.position, palette::LIMIT, "the wall x_w")),
        Signal::Fe1 => desired_force(p).map(|f| (f, palette::DESIRED, "the desired force")),
    }
}

/// Tick text over `[lo, hi]` with as many decimals as about six ticks need to differ (the
/// arms' X1 after contact spans micrometres: `0.250912`, not `0.2509` six times).
pub fn tick_digits(lo: f64, hi: f64) -> usize {
    let step = nice_step(hi - lo, 6);
    if !(step > 0.0 && step.is_finite()) {
        return 3;
    }
    (-step.log10().floor()).clamp(0.0, 10.0) as usize
}

/// Draws one signal of the Monte Carlo sweep on screen on its canvas.
pub fn draw_current(
    c: &Current,
    signal: Signal,
    view: FamilyView,
    scale: f64,
) -> Result<(), String> {
    let Some(cv) = canvas(signal.name(), scale) else {
        return Err(format!("no canvas for {}", signal.name()));
    };
    let k = signal as usize;
    let base = c.sweep.base();
    let t_end = base.sim.duration;
    let t0 = match view {
        FamilyView::After if t_end > 2.0 * AFTER_S => AFTER_S,
        _ => 0.0,
    };
    let band = &c.bands[k];
    let n = band.min.len();
    let mean = band.mean();
    let in_view = |j: usize| column_time(j, t_end, n) >= t0;
    let (lo, hi) = y_range(c, k, &in_view);
    let base_cols = c.base.as_ref().map(|b| &b[k]);
    // A reference level within the range: the wall for X1, the desired force for Fe1.
    let level = level_of(signal, base).filter(|(v, _, _)| *v >= lo && *v <= hi);

    let blue = rgb(palette::MEASURED);
    let line = rgb(palette::GREY).mix(0.45).stroke_width(width(1.0, scale));
    let mean_style = blue.stroke_width(width(2.5, scale));
    let base_style = BLACK.stroke_width(width(2.0, scale));
    let root = canvas_area(cv)?;
    let failed = c.cells.failed();
    let title = format!(
        "{} of {} of {} arms within ±{} % of the plant{}",
        signal.title(),
        band.runs,
        c.sweep.len(),
        short(c.settings.mc.spread_pct),
        if failed > 0 {
            format!(" ({failed} failed, not drawn)")
        } else {
            String::new()
        }
    );
    let digits = tick_digits(lo, hi);
    let y_tick = move |v: &f64| {
        if v.abs() < 1e-12 * (hi - lo).abs().max(1e-300) {
            "0".to_string()
        } else {
            format!("{v:.digits$}")
        }
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(&title, caption_font(&root, &title, scale))
        .margin(width(8.0, scale))
        .x_label_area_size(width(40.0, scale))
        .y_label_area_size(width(48.0 + 7.5 * digits as f64, scale))
        .build_cartesian_2d(t0..t_end, lo..hi)
        .map_err(err)?;
    grid(
        &mut chart,
        &GridText {
            x: "t (s)",
            y: signal.y_label(),
            labels: (6, 6),
            x_tick: &|v| tick(*v),
            y_tick: &y_tick,
        },
        scale,
    )?;
    // The band: above the greatest maximum, below the least minimum, of every arm.
    let upper = (0..n).filter(|&j| in_view(j) && band.max[j].is_finite());
    let lower = (0..n)
        .rev()
        .filter(|&j| in_view(j) && band.min[j].is_finite());
    let outline: Vec<(f64, f64)> = upper
        .map(|j| (column_time(j, t_end, n), band.max[j]))
        .chain(lower.map(|j| (column_time(j, t_end, n), band.min[j])))
        .collect();
    if outline.len() > 2 {
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                blue.mix(0.16).filled(),
            )))
            .map_err(err)?;
    }
    for (_, cols) in &c.traces {
        chart
            .draw_series(std::iter::once(PathElement::new(
                points(&cols[k], t_end, t0),
                line,
            )))
            .map_err(err)?;
    }
    let mean_pts: Vec<(f64, f64)> = (0..n)
        .filter(|&j| in_view(j) && mean[j].is_finite())
        .map(|j| (column_time(j, t_end, n), mean[j]))
        .collect();
    chart
        .draw_series(LineSeries::new(mean_pts, mean_style))
        .map_err(err)?;
    let dash = width(8.0, scale);
    if let Some(b) = base_cols {
        chart
            .draw_series(DashedLineSeries::new(
                points(b, t_end, t0),
                dash,
                dash / 2,
                base_style,
            ))
            .map_err(err)?;
    }
    if let Some((v, color, _)) = level {
        let style = rgb(color).stroke_width(width(2.0, scale));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t0, v), (t_end, v)],
                dash,
                dash / 2,
                style,
            ))
            .map_err(err)?;
    }
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runs_points_are_each_columns_min_then_max() {
        let c = Columns {
            min: vec![1.0, f64::NAN, 2.0, 5.0],
            max: vec![3.0, f64::NAN, 2.0, 6.0],
            mean: vec![2.0, f64::NAN, 2.0, 5.5],
        };
        let p = points(&c, 4.0, 0.0);
        assert_eq!(
            p,
            vec![(0.5, 1.0), (0.5, 3.0), (2.5, 2.0), (3.5, 5.0), (3.5, 6.0)]
        );
        assert_eq!(points(&c, 4.0, 3.0), vec![(3.5, 5.0), (3.5, 6.0)]);
    }

    #[test]
    fn ticks_have_the_digits_their_range_needs() {
        assert_eq!(tick_digits(0.0, 8.0), 0);
        assert_eq!(tick_digits(0.2, 0.26), 2);
        assert_eq!(tick_digits(0.250_900, 0.250_901), 7);
        assert_eq!(tick_digits(0.0, 0.9), 1);
        assert_eq!(tick_digits(0.0, 600.0), 0);
        assert_eq!(tick_digits(1.0, 1.0), 3);
    }
}
