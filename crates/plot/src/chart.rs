//! The line chart of every figure: lines (solid or dashed), filled bands (an envelope's min to
//! max), bars (a histogram), on a linear, log or symmetric log y axis, with its ticks, its grid
//! and its legend in a strip above the plotting area.

use plotters::coord::Shift;
use plotters::prelude::*;

use impedance_core::palette::{self, Rgb};

use crate::axis::{Scale, Ticked};
use crate::legend::{self, Entry};
use crate::style::{err, rgb, Style, AXIS, TICK};
use crate::Frame;

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Its legend text (empty: no legend entry).
    pub label: String,
    /// Its colour.
    pub color: Rgb,
    /// Its opacity, 0 to 1.
    pub alpha: f64,
    /// Its width, CSS px.
    pub width: f64,
    /// Dashed (references: desired values, analytic values, levels).
    pub dashed: bool,
    /// Its points `(x, y)`, y in the data's units.
    pub points: Vec<(f64, f64)>,
}

impl Line {
    /// A solid line, 2 px wide.
    pub fn solid(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Line {
        Line {
            label: label.into(),
            color,
            alpha: 1.0,
            width: 2.0,
            dashed: false,
            points,
        }
    }

    /// A dashed line, 2 px wide.
    pub fn dashed(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Line {
        Line {
            dashed: true,
            ..Line::solid(label, color, points)
        }
    }

    /// The same line `width` CSS px wide.
    pub fn width(self, width: f64) -> Line {
        Line { width, ..self }
    }

    /// The same line at opacity `alpha`.
    pub fn alpha(self, alpha: f64) -> Line {
        Line { alpha, ..self }
    }
}

/// A filled band between two curves over the same x values (an envelope's min and max).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// Its legend text (empty: none).
    pub label: String,
    /// Its colour, drawn at [`Band::alpha`].
    pub color: Rgb,
    /// Its opacity, 0 to 1.
    pub alpha: f64,
    /// `(x, lower, upper)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// Bars standing on zero (a histogram).
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    /// Its legend text (empty: none).
    pub label: String,
    /// Its colour.
    pub color: Rgb,
    /// `(x from, x to, height)`.
    pub bars: Vec<(f64, f64, f64)>,
}

/// Whether a chart draws its legend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// In rows above the plotting area.
    Top,
    /// None (the page draws one in HTML beside the chart).
    Hidden,
}

/// Everything one chart shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// Its caption (empty: none).
    pub title: String,
    /// The x axis description, with its unit.
    pub x_label: String,
    /// The y axis description, with its unit.
    pub y_label: String,
    /// The x range; `None`: the data's.
    pub x_range: Option<(f64, f64)>,
    /// The y range in the data's units; `None`: the data's within the x range, padded.
    pub y_range: Option<(f64, f64)>,
    /// The y scale.
    pub scale: Scale,
    /// Bands, drawn first.
    pub bands: Vec<Band>,
    /// Bars, drawn over the bands.
    pub bars: Vec<Bars>,
    /// Lines, drawn last, in order.
    pub lines: Vec<Line>,
    /// The legend.
    pub legend: Legend,
}

impl Chart {
    /// A chart over time, linear, its legend above it.
    pub fn over_time(title: impl Into<String>, y_label: impl Into<String>) -> Chart {
        Chart {
            title: title.into(),
            x_label: "t (s)".into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            scale: Scale::Linear,
            bands: Vec::new(),
            bars: Vec::new(),
            lines: Vec::new(),
            legend: Legend::Top,
        }
    }

    /// Every point `(x, y)` of the chart, y in the data's units.
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let lines = self.lines.iter().flat_map(|l| l.points.iter().copied());
        let bands = self
            .bands
            .iter()
            .flat_map(|b| b.points.iter().flat_map(|&(x, l, u)| [(x, l), (x, u)]));
        let bars = self
            .bars
            .iter()
            .flat_map(|b| b.bars.iter().flat_map(|&(a, c, h)| [(a, 0.0), (c, h)]));
        lines.chain(bands).chain(bars)
    }

    /// The x range drawn: the given one, else the data's.
    pub fn x_span(&self) -> (f64, f64) {
        let (lo, hi) = self.x_range.unwrap_or_else(|| {
            self.points()
                .map(|p| p.0)
                .filter(|x| x.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                    (l.min(x), h.max(x))
                })
        });
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo, lo + 1.0)
        } else {
            (0.0, 1.0)
        }
    }

    /// The y range drawn, in drawing coordinates ([`Scale::forward`]): the given one, else every
    /// point within the x range, padded by 6 % (at least a tenth of the value, or 1, either side
    /// of a flat line).
    pub fn y_span(&self) -> (f64, f64) {
        let s = self.scale;
        if let Some((a, b)) = self.y_range {
            let (a, b) = (s.forward(a), s.forward(b));
            if a.is_finite() && b > a {
                return (a, b);
            }
        }
        let (x0, x1) = self.x_span();
        let (lo, hi) = self
            .points()
            .filter(|&(x, y)| x >= x0 && x <= x1 && s.shows(y))
            .map(|(_, y)| s.forward(y))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
                (l.min(y), h.max(y))
            });
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        if hi - lo < 1e-12 * hi.abs().max(1.0) {
            let d = match s {
                Scale::Log => 0.5,
                _ => hi.abs().max(1.0) * 0.1,
            };
            return (lo - d, hi + d);
        }
        let pad = (hi - lo) * 0.06;
        (lo - pad, hi + pad)
    }
}

/// A point on the drawing coordinates: y through the scale, on the floor `floor` where the
/// scale cannot show it (zero or less on a log axis); `None` for a non-finite point.
fn drawn(scale: Scale, floor: f64, (x, y): (f64, f64)) -> Option<(f64, f64)> {
    if !x.is_finite() || !y.is_finite() {
        return None;
    }
    Some((
        x,
        if scale.shows(y) {
            scale.forward(y)
        } else {
            floor
        },
    ))
}

/// The tick text of the tick nearest `v`.
fn tick_text(ticks: &[(f64, String)], v: f64) -> String {
    ticks
        .iter()
        .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
        .map(|t| t.1.clone())
        .unwrap_or_default()
}

/// The axis grid of a chart: light lines at the labelled ticks only, the tick text given, the
/// same fonts everywhere. The chart's ticks are its axes' ([`Ticked`]); `x_tick` and `y_tick`
/// give the text of a drawing coordinate.
pub fn grid<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    (x_desc, y_desc): (&str, &str),
    x_tick: &dyn Fn(&f64) -> String,
    y_tick: &dyn Fn(&f64) -> String,
    style: Style,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(style.font(TICK))
        .axis_desc_style(style.font(AXIS))
        .light_line_style(TRANSPARENT)
        .bold_line_style(rgb(palette::GRID))
        .x_labels(50)
        .y_labels(50)
        .x_label_formatter(x_tick)
        .y_label_formatter(y_tick)
        .draw()
        .map_err(err)
}

/// The width of the y label area for these tick texts, pixels: the widest, the axis
/// description and the gaps.
pub fn y_label_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ticks: &[(f64, String)],
    style: Style,
) -> u32 {
    let font = style.font(TICK);
    let widest = ticks
        .iter()
        .filter_map(|t| area.estimate_text_size(&t.1, &font).ok())
        .map(|(w, _)| w)
        .max()
        .unwrap_or(0);
    widest + style.width(AXIS * 1.2 + 18.0)
}

/// The layout of a chart below its caption: its legend's rows in a strip on top, then the
/// plotting area with its margins and label areas, shared by every chart and the page's arm.
pub struct Layout<DB: DrawingBackend> {
    /// The legend's strip.
    pub strip: DrawingArea<DB, Shift>,
    /// The rest: the chart with its axes.
    pub body: DrawingArea<DB, Shift>,
    /// The legend rows' start and width, pixels.
    pub rows: (i32, i32),
    /// The margin around the chart, pixels (on the right, room for the last tick's text).
    pub margin: (u32, u32),
    /// The x and y label areas, pixels.
    pub labels: (u32, u32),
}

impl<DB: DrawingBackend> Layout<DB> {
    /// The layout of `area` for a legend of `entries` and a y label area `y_area` pixels wide.
    pub fn of(
        area: &DrawingArea<DB, Shift>,
        entries: &[Entry<'_>],
        y_area: u32,
        style: Style,
    ) -> Result<Layout<DB>, String> {
        let (aw, _) = area.dim_in_pixel();
        let margin = style.width(8.0);
        let right = style.width(18.0);
        let rows = legend::row_span(
            area,
            entries,
            ((margin + y_area) as i32, right as i32, aw as i32),
            style,
        )?;
        let strip_h = legend::rows_height(area, entries, rows.1, style)?;
        let (strip, body) = area.split_vertically(strip_h);
        Ok(Layout {
            strip,
            body,
            rows,
            margin: (margin, right),
            labels: (style.width(40.0), y_area),
        })
    }

    /// A chart builder on the body with the layout's margins and label areas.
    pub fn builder(&self) -> ChartBuilder<'_, '_, DB> {
        let mut b = ChartBuilder::on(&self.body);
        b.margin(self.margin.0)
            .margin_right(self.margin.1)
            .x_label_area_size(self.labels.0)
            .y_label_area_size(self.labels.1);
        b
    }

    /// The plotting area the builder will give, pixels of the whole area.
    pub fn frame(&self) -> Frame {
        let (w, h) = self.body.dim_in_pixel();
        let (x, y) = self.body.get_base_pixel();
        let (m, right) = self.margin;
        let (xa, ya) = self.labels;
        Frame {
            left: f64::from(x) + f64::from(m + ya),
            top: f64::from(y) + f64::from(m),
            width: f64::from(w.saturating_sub(m + right + ya).max(1)),
            height: f64::from(h.saturating_sub(2 * m + xa).max(1)),
        }
    }

    /// Draws the legend of `entries` in the strip.
    pub fn legend(&self, entries: &[Entry<'_>], style: Style) -> Result<(), String> {
        legend::draw_rows(&self.strip, entries, self.rows.0, self.rows.1, style)
    }
}

/// Draws `chart` in `area`. Returns its plotting area, pixels.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    style: Style,
) -> Result<Frame, String> {
    let body = if chart.title.is_empty() {
        area.clone()
    } else {
        area.titled(&chart.title, style.caption(area, &chart.title))
            .map_err(err)?
    };
    let scale = chart.scale;
    let (x0, x1) = chart.x_span();
    let (lo, hi) = chart.y_span();
    let (aw, _) = body.dim_in_pixel();
    let x_ticks = Scale::Linear.ticks(
        (x0, x1),
        (aw as usize / style.width(80.0) as usize).clamp(3, 12),
    );
    let y_ticks = scale.ticks((lo, hi), 6);
    let y_area = y_label_area(&body, &y_ticks, style);

    // The legend's entries, in drawing order.
    let band_styles: Vec<ShapeStyle> = chart
        .bands
        .iter()
        .map(|b| rgb(b.color).mix(b.alpha).filled())
        .collect();
    let bar_styles: Vec<ShapeStyle> = chart
        .bars
        .iter()
        .map(|b| rgb(b.color).mix(0.8).filled())
        .collect();
    let line_styles: Vec<ShapeStyle> = chart
        .lines
        .iter()
        .map(|l| rgb(l.color).mix(l.alpha).stroke_width(style.width(l.width)))
        .collect();
    let mut entries: Vec<Entry<'_>> = Vec::new();
    if chart.legend == Legend::Top {
        for (b, s) in chart.bands.iter().zip(&band_styles) {
            if !b.label.is_empty() {
                entries.push(Entry::block(&b.label, *s));
            }
        }
        for (b, s) in chart.bars.iter().zip(&bar_styles) {
            if !b.label.is_empty() {
                entries.push(Entry::block(&b.label, *s));
            }
        }
        for (l, s) in chart.lines.iter().zip(&line_styles) {
            if !l.label.is_empty() {
                entries.push(Entry::line(&l.label, *s, l.dashed));
            }
        }
    }
    let layout = Layout::of(&body, &entries, y_area, style)?;
    let mut cc = layout
        .builder()
        .build_cartesian_2d(
            Ticked::new((x0, x1), x_ticks.iter().map(|t| t.0).collect()),
            Ticked::new(
                (lo, hi),
                y_ticks.iter().map(|t| scale.forward(t.0)).collect(),
            ),
        )
        .map_err(err)?;
    let y_text: Vec<(f64, String)> = y_ticks
        .iter()
        .map(|(v, t)| (scale.forward(*v), t.clone()))
        .collect();
    grid(
        &mut cc,
        (&chart.x_label, &chart.y_label),
        &|v| tick_text(&x_ticks, *v),
        &|v| tick_text(&y_text, *v),
        style,
    )?;

    let inside = |x: f64| x >= x0 && x <= x1;
    for (b, s) in chart.bands.iter().zip(&band_styles) {
        let upper = b
            .points
            .iter()
            .filter(|p| inside(p.0))
            .filter_map(|&(x, _, u)| drawn(scale, lo, (x, u)));
        let lower = b
            .points
            .iter()
            .rev()
            .filter(|p| inside(p.0))
            .filter_map(|&(x, l, _)| drawn(scale, lo, (x, l)));
        let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
        if outline.len() > 2 {
            cc.draw_series(std::iter::once(Polygon::new(outline, *s)))
                .map_err(err)?;
        }
    }
    for (b, s) in chart.bars.iter().zip(&bar_styles) {
        let floor = scale.forward(0.0).max(lo);
        cc.draw_series(
            b.bars
                .iter()
                .map(|&(a, c, h)| Rectangle::new([(a, floor), (c, scale.forward(h))], *s)),
        )
        .map_err(err)?;
        cc.draw_series(b.bars.iter().map(|&(a, c, h)| {
            Rectangle::new([(a, floor), (c, scale.forward(h))], WHITE.stroke_width(1))
        }))
        .map_err(err)?;
    }
    let dash = style.width(8.0);
    for (l, s) in chart.lines.iter().zip(&line_styles) {
        let points: Vec<(f64, f64)> = l
            .points
            .iter()
            .filter(|p| inside(p.0))
            .filter_map(|&p| drawn(scale, lo, p))
            .collect();
        if l.dashed {
            cc.draw_series(DashedLineSeries::new(points, dash, dash / 2, *s))
                .map_err(err)?;
        } else {
            cc.draw_series(LineSeries::new(points, *s)).map_err(err)?;
        }
    }
    layout.legend(&entries, style)?;
    let (xr, yr) = cc.plotting_area().get_pixel_range();
    // Squeezed under its title, legend and axes, plotters still reports a plotting area (its
    // sizes saturate over the title); the layout's own sums say how much room was left.
    let room = layout.frame();
    Ok(Frame {
        left: f64::from(xr.start),
        top: f64::from(yr.start),
        width: f64::from(xr.end - xr.start).min(room.width),
        height: f64::from(yr.end - yr.start).min(room.height),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        let mut c = Chart::over_time("x", "y");
        c.lines.push(Line::solid(
            "a",
            palette::BLUE,
            vec![(0.0, 1.0), (1.0, 3.0), (2.0, 2.0)],
        ));
        c
    }

    #[test]
    fn spans_cover_the_data_with_a_margin() {
        let c = chart();
        assert_eq!(c.x_span(), (0.0, 2.0));
        let (lo, hi) = c.y_span();
        assert!(lo < 1.0 && hi > 3.0 && hi - lo < 2.5, "{lo} {hi}");
        let mut zoom = c.clone();
        zoom.x_range = Some((1.5, 2.0));
        let (lo, hi) = zoom.y_span();
        assert!(lo > 1.5 && hi < 3.5, "only the points in view: {lo} {hi}");
        let mut flat = Chart::over_time("", "");
        flat.lines
            .push(Line::solid("", palette::BLUE, vec![(0.0, 5.0), (1.0, 5.0)]));
        assert_eq!(flat.y_span(), (4.5, 5.5));
        assert_eq!(Chart::over_time("", "").y_span(), (-1.0, 1.0));
    }

    #[test]
    fn a_log_chart_spans_the_positive_values() {
        let mut c = chart();
        c.scale = Scale::Log;
        c.lines[0].points.push((3.0, 0.0));
        c.lines[0].points.push((4.0, 1e-3));
        let (lo, hi) = c.y_span();
        assert!(lo < -3.0 && lo > -3.5 && hi > libm::log10(3.0), "{lo} {hi}");
        assert_eq!(drawn(Scale::Log, lo, (3.0, 0.0)), Some((3.0, lo)));
        assert_eq!(drawn(Scale::Log, lo, (3.0, f64::NAN)), None);
    }
}
