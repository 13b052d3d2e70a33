//! PNG figures drawn with plotters' bitmap backend.
//!
//! Text is rendered with DejaVu Sans, embedded in the binary (`assets/DejaVuSans.ttf`) and
//! registered with plotters' `ab_glyph` font support, so no system font and no C library is
//! needed.

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use impedance_core::palette::{self, Rgb};
use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans (Bitstream Vera licence, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family name the figures ask for.
pub(crate) const FAMILY: &str = "sans-serif";

static REGISTER: Once = Once::new();

/// Registers the embedded font once per process.
pub(crate) fn register_font() -> Result<()> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        if plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            result = Err(anyhow!("the embedded font could not be loaded"));
        }
    });
    result
}

/// A palette colour ([`impedance_core::palette`]) as plotters' colour.
pub const fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line (references: desired values, analytic values).
    Dashed,
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Its legend entry.
    pub label: String,
    /// Its colour.
    pub color: RGBColor,
    /// Solid or dashed.
    pub stroke: Stroke,
    /// Line width in pixels.
    pub width: u32,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid series of width 2.
    pub fn solid(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            color,
            stroke: Stroke::Solid,
            width: 2,
            points,
        }
    }

    /// A dashed series of width 2.
    pub fn dashed(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
        Series {
            stroke: Stroke::Dashed,
            ..Series::solid(label, color, points)
        }
    }
}

/// The y axis scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Symmetric log: `sign(y) log10(1 + |y| / c)`, linear near zero, logarithmic beyond `c`.
    SymLog {
        /// The linear threshold, in data units.
        c: f64,
    },
}

impl Scale {
    fn fwd(self, y: f64) -> f64 {
        match self {
            Scale::Linear => y,
            Scale::SymLog { c } => y.signum() * (1.0 + y.abs() / c).log10(),
        }
    }
    fn inv(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::SymLog { c } => v.signum() * c * (10f64.powf(v.abs()) - 1.0),
        }
    }
}

/// A filled band between two curves over the same x values (an envelope's min and max).
#[derive(Clone, Debug)]
pub struct Band {
    /// Its legend entry.
    pub label: String,
    /// Its colour (drawn translucent).
    pub color: RGBColor,
    /// `(x, lower, upper)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// One chart of a figure.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The panel's caption.
    pub caption: String,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// The x range; `None` = the data's.
    pub x_range: Option<(f64, f64)>,
    /// The y range (data units); `None` = the data's within `x_range`, with a margin.
    pub y_range: Option<(f64, f64)>,
    /// The y scale.
    pub scale: Scale,
    /// The lines.
    pub series: Vec<Series>,
    /// Filled bands, drawn under the lines.
    pub bands: Vec<Band>,
    /// Where the legend goes.
    pub legend: SeriesLabelPosition,
}

impl Panel {
    /// A linear panel over time with the legend at the upper right.
    pub fn over_time(caption: impl Into<String>, y_label: impl Into<String>) -> Panel {
        Panel {
            caption: caption.into(),
            x_label: "time t (s)".into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            scale: Scale::Linear,
            series: Vec::new(),
            bands: Vec::new(),
            legend: SeriesLabelPosition::UpperRight,
        }
    }
}

/// A linear f64 axis whose tick marks are given (plotters' `WithKeyPoints` does not keep the
/// f64 formatter, so the axis is defined here).
#[derive(Clone, Debug)]
pub(crate) struct TickedAxis {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let span = self.hi - self.lo;
        let frac = if span == 0.0 {
            0.5
        } else {
            (value - self.lo) / span
        };
        let px = f64::from(limit.0) + frac * f64::from(limit.1 - limit.0);
        px.clamp(-1e6, 1e6).round() as i32
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// "Nice" tick values covering `[lo, hi]`, about `n` of them.
pub(crate) fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = (hi - lo).abs().max(1e-300);
    let raw = span / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Tick values of a symlog axis: 0 and the signed powers of ten within the range.
fn symlog_ticks(lo: f64, hi: f64, c: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    // Start one decade above the linear threshold: +-c would crowd the 0 tick.
    let mut p = 10.0 * c;
    while p <= 1e9 {
        for v in [p, -p] {
            if v >= lo && v <= hi {
                t.push(v);
            }
        }
        p *= 10.0;
    }
    t.sort_by(f64::total_cmp);
    t
}

/// A tick label with just enough digits for the step between ticks.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let decimals = (0..6usize)
        .find(|d| {
            let scaled = step * 10f64.powi(*d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(6);
    format!("{v:.decimals$}")
}

/// Widens `(lo, hi)` on the side of the legend, so that the legend box does not hide the data.
pub fn legend_room(lo: f64, hi: f64, legend: &SeriesLabelPosition) -> (f64, f64) {
    let room = 0.3 * (hi - lo);
    match legend {
        SeriesLabelPosition::UpperLeft
        | SeriesLabelPosition::UpperMiddle
        | SeriesLabelPosition::UpperRight => (lo, hi + room),
        SeriesLabelPosition::LowerLeft
        | SeriesLabelPosition::LowerMiddle
        | SeriesLabelPosition::LowerRight => (lo - room, hi),
        _ => (lo, hi),
    }
}

fn data_range(panel: &Panel, x0: f64, x1: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let band_points = panel
        .bands
        .iter()
        .flat_map(|b| b.points.iter().flat_map(|&(x, l, u)| [(x, l), (x, u)]));
    let series_points = panel.series.iter().flat_map(|s| s.points.iter().copied());
    for (x, y) in series_points.chain(band_points) {
        if x >= x0 && x <= x1 && y.is_finite() {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let pad = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad, hi + pad)
}

fn x_data_range(panel: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let band_x = panel
        .bands
        .iter()
        .flat_map(|b| b.points.iter().map(|p| p.0));
    let series_x = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    for x in series_x.chain(band_x) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() || hi <= lo {
        (0.0, 1.0)
    } else {
        (lo, hi)
    }
}

/// Draws one panel into an area.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = panel.x_range.unwrap_or_else(|| x_data_range(panel));
    let (ylo, yhi) = panel.y_range.unwrap_or_else(|| {
        let (lo, hi) = data_range(panel, x0, x1);
        match panel.scale {
            Scale::Linear => legend_room(lo, hi, &panel.legend),
            Scale::SymLog { .. } => (lo, hi),
        }
    });
    let scale = panel.scale;
    let (ticks, step) = match scale {
        Scale::Linear => {
            let t = nice_ticks(ylo, yhi, 8);
            let step = if t.len() > 1 {
                t[1] - t[0]
            } else {
                (yhi - ylo).abs()
            };
            (t, step)
        }
        Scale::SymLog { c } => (symlog_ticks(ylo, yhi, c), 1.0),
    };
    let key: Vec<f64> = ticks.iter().map(|&v| scale.fwd(v)).collect();
    let xticks = nice_ticks(x0, x1, 10);
    let xstep = if xticks.len() > 1 {
        xticks[1] - xticks[0]
    } else {
        x1 - x0
    };

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, (FAMILY, 26))
        .margin(12)
        .margin_right(28)
        .x_label_area_size(52)
        .y_label_area_size(92)
        .build_cartesian_2d(
            TickedAxis {
                lo: x0,
                hi: x1,
                ticks: xticks,
            },
            TickedAxis {
                lo: scale.fwd(ylo),
                hi: scale.fwd(yhi),
                ticks: key,
            },
        )
        .map_err(|e| anyhow!("plot `{}`: {e}", panel.caption))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .x_label_formatter(&|v| tick_label(*v, xstep))
        .y_label_formatter(&|v| {
            let d = scale.inv(*v);
            match scale {
                Scale::Linear => tick_label(d, step),
                Scale::SymLog { .. } => format!("{}", d.round()),
            }
        })
        .bold_line_style(rgb(palette::GRID))
        .draw()
        .map_err(|e| anyhow!("plot `{}`: {e}", panel.caption))?;

    for b in &panel.bands {
        let inside: Vec<&(f64, f64, f64)> = b
            .points
            .iter()
            .filter(|(x, _, _)| *x >= x0 && *x <= x1)
            .collect();
        let outline: Vec<(f64, f64)> = inside
            .iter()
            .map(|&&(x, _, u)| (x, scale.fwd(u)))
            .chain(inside.iter().rev().map(|&&(x, l, _)| (x, scale.fwd(l))))
            .collect();
        let fill = b.color.mix(0.3).filled();
        let color = b.color;
        chart
            .draw_series(std::iter::once(Polygon::new(outline, fill)))
            .map_err(|e| anyhow!("plot `{}`: {e}", panel.caption))?
            .label(b.label.as_str())
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 28, y + 6)], color.mix(0.3).filled())
            });
    }
    for s in &panel.series {
        let style = ShapeStyle::from(s.color).stroke_width(s.width);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|(x, _)| *x >= x0 && *x <= x1)
            .map(|&(x, y)| (x, scale.fwd(y)))
            .collect();
        let color = s.color;
        let width = s.width;
        let dashed = s.stroke == Stroke::Dashed;
        let legend = move |(x, y): (i32, i32)| {
            let st = ShapeStyle::from(color).stroke_width(width);
            if dashed {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (10, 0)], st)
                    + PathElement::new(vec![(18, 0), (28, 0)], st)
            } else {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (28, 0)], st)
                    + PathElement::new(vec![(0, 0), (0, 0)], st)
            }
        };
        let drawn = match s.stroke {
            Stroke::Solid => chart.draw_series(LineSeries::new(pts, style)),
            Stroke::Dashed => chart.draw_series(DashedLineSeries::new(pts, 10, 6, style)),
        }
        .map_err(|e| anyhow!("plot `{}`: {e}", panel.caption))?;
        // A series without a label has no legend entry (one of many alike).
        if !s.label.is_empty() {
            drawn.label(s.label.as_str()).legend(legend);
        }
    }
    chart
        .configure_series_labels()
        .position(panel.legend.clone())
        .label_font((FAMILY, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| anyhow!("plot `{}` legend: {e}", panel.caption))?;
    Ok(())
}

/// Writes a PNG of `width` pixels with a title and the panels stacked vertically, each
/// `panel_height` pixels high.
pub fn figure(
    path: &Path,
    title: &str,
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> Result<()> {
    register_font()?;
    let title_h = 50u32;
    let height = title_h + panel_height * panels.len().max(1) as u32;
    {
        let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let (top, body) = root.split_vertically(title_h);
        top.titled(title, (FAMILY, 30))
            .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let areas = body.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel)?;
        }
        root.present()
            .map_err(|e| anyhow!("{}: {e}", path.display()))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_round_trips() {
        let s = Scale::SymLog { c: 1.0 };
        for v in [-1000.0, -3.0, 0.0, 0.5, 10.0, 2400.0] {
            assert!((s.inv(s.fwd(v)) - v).abs() < 1e-9 * v.abs().max(1.0));
        }
    }

    #[test]
    fn nice_ticks_cover_the_range() {
        let t = nice_ticks(-0.3, 29.0, 8);
        assert_eq!(t.first().copied(), Some(0.0));
        assert!(t.len() >= 4 && t.len() <= 12, "{t:?}");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(20.0, 5.0), "20");
    }
}
