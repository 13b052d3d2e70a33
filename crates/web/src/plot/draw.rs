//! Drawing a [`ChartSpec`] on a canvas with plotters, and the one axis-grid setup that the
//! charts and the arm share.

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::{
    AsRangedCoord, DefaultFormatting, KeyPointHint, Ranged, ValueFormatter,
};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use impedance_core::palette::{self, Rgb};

use super::backend::FastCanvas;
pub use super::backend::{err, px};
use super::kind::Axis;
use super::legend::{self, Entry, Place};
use super::spec::{symlog_ticks, tick, y_range, ChartSpec};

/// A line width of `k` CSS pixels in device pixels, at least 1.
pub fn width(k: f64, scale: f64) -> u32 {
    (k * scale).max(1.0) as u32
}

/// A palette colour as plotters' colour.
pub fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// The caption font for `text` over an area `width` pixels wide: 17 px, smaller (down to 11
/// px) when the text would not fit.
pub fn caption_font<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    scale: f64,
) -> TextStyle<'static> {
    let size = 17.0 * scale;
    let font = TextStyle::from(("sans-serif", size).into_font());
    let room = f64::from(area.dim_in_pixel().0) - 16.0 * scale;
    match area.estimate_text_size(text, &font) {
        Ok((w, _)) if f64::from(w) > room && w > 0 => {
            let fitted = (size * room / f64::from(w)).max(11.0 * scale);
            TextStyle::from(("sans-serif", fitted).into_font())
        }
        _ => font,
    }
}

/// A white drawing area over a whole canvas.
pub fn canvas_area(
    canvas: web_sys::HtmlCanvasElement,
) -> Result<DrawingArea<FastCanvas, Shift>, String> {
    let root = FastCanvas::new(canvas)
        .ok_or("no 2D context")?
        .into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    Ok(root)
}

/// A canvas before any run: the plot's title and a note, so the page's shape stays readable.
pub fn placeholder(
    canvas: web_sys::HtmlCanvasElement,
    title: &str,
    scale: f64,
) -> Result<(), String> {
    let root = canvas_area(canvas)?;
    let area = root
        .titled(title, caption_font(&root, title, scale))
        .map_err(err)?;
    let (w, h) = area.dim_in_pixel();
    let grey = rgb(palette::GREY);
    let note = TextStyle::from(("sans-serif", 15.0 * scale).into_font())
        .color(&grey)
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(
        "No run to show yet",
        (w as i32 / 2, h as i32 / 2),
        note,
    ))
    .map_err(err)?;
    root.present().map_err(err)
}

/// The axis descriptions and tick counts of a grid.
pub struct GridText<'a> {
    /// The x axis description.
    pub x: &'a str,
    /// The y axis description.
    pub y: &'a str,
    /// How many labels on each axis, at most.
    pub labels: (usize, usize),
    /// The x tick label text of a drawing coordinate.
    pub x_tick: &'a dyn Fn(&f64) -> String,
    /// The y tick label text of a drawing coordinate.
    pub y_tick: &'a dyn Fn(&f64) -> String,
}

/// The axis grid of every chart and of the arm: light lines at the labelled ticks only, tick
/// text without float noise, the same fonts everywhere.
pub fn grid<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    text: &GridText<'_>,
    scale: f64,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(text.x)
        .y_desc(text.y)
        .label_style(("sans-serif", 13.0 * scale))
        .axis_desc_style(("sans-serif", 14.0 * scale))
        .light_line_style(TRANSPARENT)
        .bold_line_style(rgb(palette::GRID))
        .x_labels(text.labels.0)
        .y_labels(text.labels.1)
        .x_label_formatter(text.x_tick)
        .y_label_formatter(text.y_tick)
        .draw()
        .map_err(err)
}

/// Draws one chart on a canvas. `scale` is the device pixel ratio (fonts and lines grow with it).
pub fn chart(
    canvas: web_sys::HtmlCanvasElement,
    spec: &ChartSpec,
    scale: f64,
) -> Result<(), String> {
    let root = canvas_area(canvas)?;
    let (lo, hi) = y_range(spec);
    let (t0, t1) = spec.t_range;
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&spec.title, caption_font(&root, &spec.title, scale))
        .margin(width(8.0, scale))
        .x_label_area_size(width(40.0, scale))
        .y_label_area_size(width(64.0, scale));
    match spec.axis {
        Axis::Linear => lines(&mut builder, spec, t0..t1, lo..hi, &|v| tick(*v), scale),
        Axis::Log => lines(
            &mut builder,
            spec,
            t0..t1,
            (lo..hi).log_scale(),
            &|v| tick(*v),
            scale,
        ),
        Axis::SymLog(c) => {
            let ticks = symlog_ticks(c, (lo, hi));
            let a = spec.axis;
            lines(
                &mut builder,
                spec,
                t0..t1,
                Ticked {
                    range: (lo..hi).into(),
                    ticks,
                },
                &|v| tick(a.inverse(*v)),
                scale,
            )
        }
    }?;
    root.present().map_err(err)
}

/// A linear axis with its ticks given (the symmetric log's decades, a heatmap's cells).
pub struct Ticked {
    /// The axis' range.
    pub range: RangedCoordf64,
    /// The labelled ticks, in the range's units.
    pub ticks: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.range.map(value, limit)
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.range()
    }
}

/// The grid, the ghost lines, the run's lines (levels dashed) and the legend, on a y axis of
/// any coordinate type.
fn lines<DB: DrawingBackend, YR>(
    builder: &mut ChartBuilder<'_, '_, DB>,
    spec: &ChartSpec,
    x: std::ops::Range<f64>,
    y: YR,
    y_tick: &dyn Fn(&f64) -> String,
    scale: f64,
) -> Result<(), String>
where
    YR: AsRangedCoord<Value = f64>,
    YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut chart = builder.build_cartesian_2d(x, y).map_err(err)?;
    let text = GridText {
        x: "t (s)",
        y: spec.y_label,
        labels: (6, 6),
        x_tick: &|v| tick(*v),
        y_tick,
    };
    grid(&mut chart, &text, scale)?;
    // A log axis cannot show zero or less: such points sit on its floor.
    let floor = if spec.axis == Axis::Log {
        chart.y_range().start
    } else {
        f64::NEG_INFINITY
    };
    let clamp = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().map(|&(t, y)| (t, y.max(floor))).collect()
    };
    // The pinned run first (wide, pale), then the run's lines (levels dashed).
    let ghost = spec
        .ghost
        .iter()
        .map(|l| (l, rgb(l.color).mix(0.55).stroke_width(width(3.0, scale))));
    let current = spec
        .lines
        .iter()
        .map(|l| (l, rgb(l.color).stroke_width(width(2.0, scale))));
    let mut entries: Vec<Entry<'_>> = Vec::new();
    for (l, style) in ghost.chain(current) {
        let points = clamp(&l.points);
        if l.dashed {
            let dash = width(8.0, scale);
            chart
                .draw_series(DashedLineSeries::new(points, dash, dash / 2, style))
                .map_err(err)?;
        } else {
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(err)?;
        }
        if !l.label.is_empty() {
            entries.push(Entry {
                label: &l.label,
                style,
                dashed: l.dashed,
            });
        }
    }
    let area = chart.plotting_area().strip_coord_spec();
    legend::draw(&area, &entries, Place::UpperRight, scale)
}
