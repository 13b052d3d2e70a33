//! The sweep's heatmap on its canvas: one cell per run (the first axis across, the second up),
//! coloured by the measure on the page's viridis scale ([`impedance_core::palette::viridis`],
//! the CLI's `--png` too), with a colour bar, the base setup framed, the cell on screen framed
//! in the focus colour, failed runs crossed (or coloured by why they failed, for the `failed`
//! measure) and the cells still computing left blank.

use impedance_core::palette::{self, ColorScale, Rgb};
use impedance_core::sweep::{Axis, Metric, Plan, Spacing};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use wasm_bindgen::JsCast;

use super::backend::FastCanvas;
use super::draw::{canvas_area, caption_font, err, grid, px, rgb, width, GridText, Ticked};
use super::legend::{self, Entry, Place};
use crate::sweep::cells::{short, FailureKind};
use crate::sweep::current::Current;
use crate::sweep::map::{mark, Frame, Shape};
use crate::sweep::settings::{slider, slider_name, Measure};

/// A cell whose run failed (with a red cross).
const FAILED: Rgb = Rgb(232, 232, 232);
/// A cell whose metric is null (a settle time that never comes).
const NULL: Rgb = Rgb(70, 70, 70);
/// A cell not computed yet.
const PENDING: Rgb = Rgb(246, 247, 250);
/// The frame of the cell on screen (the page's focus colour).
const FOCUS: Rgb = Rgb(255, 176, 0);

/// A sweep canvas by name (`canvas[data-sweep-plot="NAME"]`), sized to its box times `scale`.
pub fn canvas(name: &str, scale: f64) -> Option<web_sys::HtmlCanvasElement> {
    let doc = web_sys::window()?.document()?;
    let el = doc
        .query_selector(&format!("canvas[data-sweep-plot=\"{name}\"]"))
        .ok()??;
    let c = el.dyn_into::<web_sys::HtmlCanvasElement>().ok()?;
    let w = (f64::from(c.client_width()) * scale).round() as u32;
    let h = (f64::from(c.client_height()) * scale).round() as u32;
    if w > 0 && h > 0 && (c.width() != w || c.height() != h) {
        c.set_width(w);
        c.set_height(h);
    }
    Some(c)
}

/// An axis' description: the slider's name ([`slider_name`]) and the spacing.
pub fn axis_label(a: &Axis) -> String {
    let name = slider(&a.path).map_or_else(|| a.path.clone(), slider_name);
    let log = if a.spacing == Spacing::Log {
        ", log spacing"
    } else {
        ""
    };
    format!("{name}{log}")
}

/// The ticks of a grid axis at its cells' indices, about `most` of them, the last included.
fn index_ticks(count: u32, most: u32) -> Vec<f64> {
    let every = count.div_ceil(most.max(1)).max(1);
    (0..count)
        .filter(|i| i % every == 0 || *i + 1 == count)
        .filter(|i| *i + 1 == count || (count - 1 - i) >= every)
        .map(f64::from)
        .collect()
}

/// The text of a tick at cell index `v` of `axis` (empty between cells).
fn index_label(axis: &Axis, v: f64) -> String {
    let i = v.round();
    if (v - i).abs() < 1e-6 && i >= 0.0 && i < f64::from(axis.count) {
        short(axis.value(i as u32))
    } else {
        String::new()
    }
}

/// What the map says of a null value of `measure`.
fn null_text(measure: Measure) -> &'static str {
    match measure {
        Measure::Metric(Metric::SettleTimeS1 | Metric::SettleTimeS2) => "not settled",
        _ => "null",
    }
}

/// The colour of a failed run when the map shows failures.
pub fn failure_color(kind: FailureKind) -> Rgb {
    match kind {
        FailureKind::Diverged => palette::RED,
        FailureKind::Singular => palette::PURPLE,
        FailureKind::Unreachable => palette::ORANGE,
        FailureKind::Invalid | FailureKind::Cancelled => palette::GREY,
    }
}

/// The colour of a run that ran to the end, when the map shows failures.
pub const RAN: Rgb = Rgb(170, 220, 50);

/// Draws the map of the sweep on screen, `measure` per cell; `selected` is the cell loaded into
/// the main view. Returns the map's plotting area, device pixels (for clicks).
pub fn draw_current(
    c: &Current,
    measure: Measure,
    selected: Option<u64>,
    scale: f64,
) -> Result<Frame, String> {
    let Some(shape) = c.shape else {
        return Err("not a grid".into());
    };
    let Plan::Grid(axes) = c.sweep.plan() else {
        return Err("not a grid".into());
    };
    let Some(cv) = canvas("map", scale) else {
        return Err("no map canvas".into());
    };
    let root = canvas_area(cv)?;
    let title = format!(
        "{} over {} ({}, {} runs)",
        measure.axis_label(),
        axes.iter()
            .map(|a| a.path.as_str())
            .collect::<Vec<_>>()
            .join(" × "),
        c.sweep.base().scenario.name(),
        c.sweep.len()
    );
    let area = root
        .titled(&title, caption_font(&root, &title, scale))
        .map_err(err)?;
    let (w, _) = area.dim_in_pixel();
    let side = px(185.0, scale).min(w as i32 / 3);
    let (main, bar) = area.split_horizontally(w as i32 - side);
    let scale_of = ColorScale::of(c.cells.measures(measure));
    let frame = cells(&main, c, axes, shape, measure, scale_of, selected, scale)?;
    key(&bar, c, measure, scale_of, scale)?;
    root.present().map_err(err)?;
    Ok(frame)
}

/// The map itself: axes, cells, marks.
#[allow(clippy::too_many_arguments)]
fn cells(
    area: &DrawingArea<FastCanvas, Shift>,
    c: &Current,
    axes: &[Axis],
    shape: Shape,
    measure: Measure,
    colors: ColorScale,
    selected: Option<u64>,
    scale: f64,
) -> Result<Frame, String> {
    let ax = &axes[0];
    let ay = axes.get(1);
    let (nx, ny) = (f64::from(shape.nx), f64::from(shape.ny));
    let x_ticks = index_ticks(shape.nx, 10);
    let y_ticks = ay.map_or(Vec::new(), |a| index_ticks(a.count, 10));
    let mut chart = ChartBuilder::on(area)
        .margin(width(8.0, scale))
        .x_label_area_size(width(44.0, scale))
        .y_label_area_size(width(70.0, scale))
        .build_cartesian_2d(
            Ticked {
                range: (-0.5..nx - 0.5).into(),
                ticks: x_ticks,
            },
            Ticked {
                range: (-0.5..ny - 0.5).into(),
                ticks: y_ticks,
            },
        )
        .map_err(err)?;
    let x_desc = axis_label(ax);
    let y_desc = ay.map_or_else(|| "one row: the runs of one axis".to_string(), axis_label);
    let x_tick = |v: &f64| index_label(ax, *v);
    let y_tick = |v: &f64| ay.map_or(String::new(), |a| index_label(a, *v));
    grid(
        &mut chart,
        &GridText {
            x: &x_desc,
            y: &y_desc,
            labels: (12, 12),
            x_tick: &x_tick,
            y_tick: &y_tick,
        },
        scale,
    )?;
    let plot = chart.plotting_area();
    let (xr, yr) = plot.get_pixel_range();
    let frame = Frame {
        left: f64::from(xr.start),
        top: f64::from(yr.start),
        width: f64::from(xr.end - xr.start),
        height: f64::from(yr.end - yr.start),
    };
    let cell_w = frame.width / nx / scale;
    let cell_h = frame.height / ny / scale;
    let text_in_cells = cell_w >= 46.0 && cell_h >= 20.0;
    let font = TextStyle::from(("sans-serif", 13.0 * scale).into_font())
        .pos(Pos::new(HPos::Center, VPos::Center));
    for index in 0..shape.len() {
        let (i, j) = shape.position(index);
        let (x, y) = (f64::from(i), f64::from(j));
        let rect = [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)];
        let cell = c.cells.get(index);
        let (fill, text, cross) = match (cell, measure) {
            (None, _) => (PENDING, String::new(), false),
            // The colour says why (the key lists the kinds): no text.
            (Some(cell), Measure::Failed) => match &cell.failure {
                Some((kind, _)) => (failure_color(*kind), String::new(), false),
                None => (RAN, String::new(), false),
            },
            (Some(cell), Measure::Metric(_)) if cell.failure.is_some() => {
                (FAILED, String::new(), true)
            }
            (Some(cell), m) => match cell.measure(m) {
                Some(v) => (colors.color(v), short(v), false),
                None => (NULL, "–".to_string(), false),
            },
        };
        plot.draw(&Rectangle::new(rect, rgb(fill).filled()))
            .map_err(err)?;
        if cross {
            // Square on screen, 60 % of the cell's shorter side.
            let st = ShapeStyle::from(rgb(palette::RED)).stroke_width(width(1.5, scale));
            let side = 0.3 * cell_w.min(cell_h);
            let (dx, dy) = (side / cell_w, side / cell_h);
            plot.draw(&PathElement::new(
                vec![(x - dx, y - dy), (x + dx, y + dy)],
                st,
            ))
            .map_err(err)?;
            plot.draw(&PathElement::new(
                vec![(x - dx, y + dy), (x + dx, y - dy)],
                st,
            ))
            .map_err(err)?;
        }
        if text_in_cells && !text.is_empty() {
            let light = match (cell, measure) {
                (Some(cell), Measure::Metric(m)) => cell
                    .measure(Measure::Metric(m))
                    .is_some_and(|v| colors.light(v)),
                (Some(_), Measure::Failed) => fill == RAN,
                _ => true,
            };
            let ink = if light { BLACK } else { WHITE };
            plot.draw(&Text::new(text, (x, y), font.clone().color(&ink)))
                .map_err(err)?;
        }
    }
    // Thin white lines between the cells, so neighbours of one colour stay countable.
    if cell_w >= 6.0 && cell_h >= 6.0 {
        let st = ShapeStyle::from(WHITE.mix(0.7)).stroke_width(1);
        for i in 1..shape.nx {
            let x = f64::from(i) - 0.5;
            plot.draw(&PathElement::new(vec![(x, -0.5), (x, ny - 0.5)], st))
                .map_err(err)?;
        }
        for j in 1..shape.ny {
            let y = f64::from(j) - 0.5;
            plot.draw(&PathElement::new(vec![(-0.5, y), (nx - 0.5, y)], st))
                .map_err(err)?;
        }
    }
    let frame_at = |x: f64, y: f64, color: RGBColor, w: f64| {
        let h = 0.5;
        PathElement::new(
            vec![
                (x - h, y - h),
                (x + h, y - h),
                (x + h, y + h),
                (x - h, y + h),
                (x - h, y - h),
            ],
            ShapeStyle::from(color).stroke_width(width(w, scale)),
        )
    };
    // The base setup, where it lies within the map (between cells when it is not a grid value).
    let base = c.sweep.base_values();
    let bx = mark(ax, base.first().copied().flatten());
    let by = match ay {
        Some(a) => mark(a, base.get(1).copied().flatten()),
        None => Some(0.0),
    };
    if let (Some(x), Some(y)) = (bx, by) {
        plot.draw(&frame_at(x, y, WHITE, 6.0)).map_err(err)?;
        plot.draw(&frame_at(x, y, BLACK, 3.0)).map_err(err)?;
    }
    if let Some(index) = selected.filter(|&k| k < shape.len()) {
        let (i, j) = shape.position(index);
        plot.draw(&frame_at(f64::from(i), f64::from(j), rgb(FOCUS), 3.0))
            .map_err(err)?;
    }
    Ok(frame)
}

/// The colour bar (or the failure colours) and the legend of the marks, in the right strip.
fn key(
    area: &DrawingArea<FastCanvas, Shift>,
    c: &Current,
    measure: Measure,
    colors: ColorScale,
    scale: f64,
) -> Result<(), String> {
    let (w, h) = area.dim_in_pixel();
    let legend_h = px(20.0, scale) * 4 + px(16.0, scale);
    let (top, bottom) = area.split_vertically((h as i32 - legend_h).max(h as i32 / 2));
    // The bar itself is narrow: its labels and a strip of colour.
    let (bar_area, _) = top.split_horizontally(px(100.0, scale).min(w as i32));
    let black = ShapeStyle::from(BLACK).stroke_width(width(3.0, scale));
    let focus = ShapeStyle::from(rgb(FOCUS)).stroke_width(width(3.0, scale));
    let red = ShapeStyle::from(rgb(palette::RED)).stroke_width(width(3.0, scale));
    let dark = ShapeStyle::from(rgb(NULL)).stroke_width(width(8.0, scale));
    let null = format!("{} ({})", null_text(measure), null_count(c, measure));
    let failed = format!("failed run ({})", c.cells.failed());
    let mut entries = vec![
        Entry {
            label: "base setup",
            style: black,
            dashed: false,
        },
        Entry {
            label: "cell on screen",
            style: focus,
            dashed: false,
        },
    ];
    match measure {
        Measure::Failed => {
            failure_key(&top, c, scale)?;
        }
        Measure::Metric(_) => {
            colour_bar(
                &bar_area,
                measure,
                colors,
                c.cells.measures(measure).count() > 0,
                scale,
            )?;
            entries.push(Entry {
                label: &failed,
                style: red,
                dashed: false,
            });
            entries.push(Entry {
                label: &null,
                style: dark,
                dashed: false,
            });
        }
    }
    legend::draw(
        &bottom,
        &entries,
        Place::At(px(4.0, scale), px(4.0, scale)),
        scale,
    )
}

fn null_count(c: &Current, measure: Measure) -> usize {
    c.cells
        .iter()
        .filter(|(_, cell)| cell.failure.is_none() && cell.measure(measure).is_none())
        .count()
}

/// The colour bar of a metric, labelled in its values (log ticks on a log scale).
fn colour_bar(
    area: &DrawingArea<FastCanvas, Shift>,
    measure: Measure,
    colors: ColorScale,
    any: bool,
    scale: f64,
) -> Result<(), String> {
    let caption = if colors.log {
        format!("{} (log scale)", measure.unit())
    } else {
        measure.unit().to_string()
    };
    let font = TextStyle::from(("sans-serif", 14.0 * scale).into_font());
    let mut chart = ChartBuilder::on(area)
        .margin_top(width(12.0, scale))
        .margin_bottom(width(12.0, scale))
        .margin_right(width(8.0, scale))
        .y_label_area_size(width(62.0, scale))
        .caption(caption.trim(), font)
        .build_cartesian_2d(
            0.0..1.0,
            Ticked {
                range: (colors.lo..colors.hi).into(),
                ticks: if colors.log {
                    colors.log_ticks()
                } else {
                    linear_ticks(colors.lo, colors.hi)
                },
            },
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 13.0 * scale))
        .y_label_formatter(&|v| short(colors.inv(*v)))
        .draw()
        .map_err(err)?;
    if !any {
        return Ok(());
    }
    let n = 120;
    chart
        .draw_series((0..n).map(|k| {
            let a = colors.lo + (colors.hi - colors.lo) * f64::from(k) / f64::from(n);
            let b = colors.lo + (colors.hi - colors.lo) * f64::from(k + 1) / f64::from(n);
            let f = (f64::from(k) + 0.5) / f64::from(n);
            Rectangle::new([(0.0, a), (1.0, b)], rgb(palette::viridis(f)).filled())
        }))
        .map_err(err)?;
    Ok(())
}

/// A round step (1, 2 or 5 times a power of ten) for about `n` ticks over `span`.
pub fn nice_step(span: f64, n: u32) -> f64 {
    let raw = span / f64::from(n.max(1));
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// About six round ticks over `[lo, hi]` ([`nice_step`] apart).
fn linear_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![lo];
    }
    let step = nice_step(span, 6);
    let first = (lo / step).ceil();
    (0..=12)
        .map(|k| (first + f64::from(k)) * step)
        .take_while(|v| *v <= hi + step * 1e-9)
        .collect()
}

/// The failure colours, for a map of the `failed` measure: each kind with its count.
fn failure_key(
    area: &DrawingArea<FastCanvas, Shift>,
    c: &Current,
    scale: f64,
) -> Result<(), String> {
    let ran = c.cells.done() - c.cells.failed();
    let mut rows: Vec<(String, Rgb)> = vec![(format!("ran to the end ({ran})"), RAN)];
    for kind in FailureKind::ALL {
        let n = c
            .cells
            .iter()
            .filter(|(_, cell)| cell.failure.as_ref().is_some_and(|(k, _)| *k == kind))
            .count();
        if n > 0 || matches!(kind, FailureKind::Diverged) {
            rows.push((format!("{} ({n})", kind.label()), failure_color(kind)));
        }
    }
    let styles: Vec<ShapeStyle> = rows
        .iter()
        .map(|(_, c)| ShapeStyle::from(rgb(*c)).stroke_width(width(10.0, scale)))
        .collect();
    let entries: Vec<Entry<'_>> = rows
        .iter()
        .zip(&styles)
        .map(|((label, _), style)| Entry {
            label,
            style: *style,
            dashed: false,
        })
        .collect();
    legend::draw(
        area,
        &entries,
        Place::At(px(4.0, scale), px(16.0, scale)),
        scale,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_ticks_include_both_ends_and_stay_few() {
        assert_eq!(index_ticks(5, 10), vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        let t = index_ticks(20, 10);
        assert_eq!(t.first(), Some(&0.0));
        assert_eq!(t.last(), Some(&19.0));
        assert!(t.len() <= 11, "{t:?}");
        assert!(!t.contains(&18.0), "no tick crowding the last: {t:?}");
        assert_eq!(index_ticks(1, 10), vec![0.0]);
        let a = Axis::parse("controller.alpha=log:25:2500:3").unwrap();
        assert_eq!(index_label(&a, 1.0), "250");
        assert_eq!(index_label(&a, 0.5), "");
        assert_eq!(index_label(&a, 3.0), "");
        assert_eq!(axis_label(&a), "α controller.alpha [1/s], log spacing");
    }

    #[test]
    fn linear_ticks_are_round() {
        assert_eq!(
            linear_ticks(0.0, 1.0),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = linear_ticks(0.013, 2.71);
        assert_eq!(t.first(), Some(&0.5));
        assert!(t.iter().all(|v| *v >= 0.013 && *v <= 2.71));
        assert_eq!(linear_ticks(1.0, 1.0), vec![1.0]);
    }
}
