//! What each plot shows (pure: built from a run, tested natively) and how it is drawn
//! (plotters on an HTML canvas).

use crate::fastcanvas::FastCanvas;
use impedance_core::{Metrics, Run, Sample};
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;

use crate::downsample::min_max_by;

/// The names of the plots, as in `data-plot="NAME"` (the arm is drawn by [`draw_arm`]).
pub const PLOTS: [&str; 7] = ["x1", "x2", "error", "force", "torque", "sliding", "eta"];

/// Colours chosen to stay apart on a projector.
pub const BLUE: RGBColor = RGBColor(0, 92, 200);
/// Desired values.
pub const ORANGE: RGBColor = RGBColor(230, 120, 0);
/// Modified / analytic values.
pub const GREEN: RGBColor = RGBColor(0, 150, 70);
/// Limits and the wall.
pub const RED: RGBColor = RGBColor(205, 30, 40);
/// A second measured series.
pub const PURPLE: RGBColor = RGBColor(140, 60, 180);
/// The pinned (ghost) run.
pub const GHOST: RGBColor = RGBColor(120, 120, 120);

/// One series of a plot.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Points `(t, value)`, already downsampled.
    pub points: Vec<(f64, f64)>,
    /// Dashed (reference levels).
    pub dashed: bool,
}

/// Everything one plot shows.
#[derive(Clone, Debug)]
pub struct ChartSpec {
    /// Caption.
    pub title: String,
    /// Y axis description with its unit.
    pub y_desc: String,
    /// The end of the time axis, s.
    pub t_max: f64,
    /// The current run's series.
    pub lines: Vec<Line>,
    /// The pinned run's series (drawn under, in grey).
    pub ghost: Vec<Line>,
    /// Logarithmic y axis.
    pub log_y: bool,
}

type Pick = fn(&Sample) -> f64;

fn series(run: &Run, f: Pick, columns: usize, t_max: f64) -> Vec<(f64, f64)> {
    let s = &run.samples;
    min_max_by(s.len(), |i| s[i].t, |i| f(&s[i]), 0.0, t_max, columns)
}

fn level(label: String, color: RGBColor, v: f64, t_max: f64) -> Line {
    Line {
        label,
        color,
        points: vec![(0.0, v), (t_max, v)],
        dashed: true,
    }
}

/// The series of one plot of a run: `(label, colour, value)`.
fn picks(name: &str) -> Vec<(&'static str, RGBColor, Pick)> {
    match name {
        "x1" => vec![
            ("X1 measured", BLUE, |s| s.x[0]),
            ("Xd1 desired", ORANGE, |s| s.xd[0]),
            ("Xt1 modified (15)", GREEN, |s| s.xt[0]),
        ],
        "x2" => vec![
            ("X2 measured", BLUE, |s| s.x[1]),
            ("Xd2 desired", ORANGE, |s| s.xd[1]),
        ],
        "error" => vec![
            ("e1 = Xt1 − X1", BLUE, |s| s.e[0] * 1e3),
            ("e2 = Xt2 − X2", PURPLE, |s| s.e[1] * 1e3),
        ],
        "force" => vec![("Fe1 simulated", BLUE, |s| s.fe[0])],
        "torque" => vec![
            ("τ1 joint 1", BLUE, |s| s.tau[0]),
            ("τ2 joint 2", PURPLE, |s| s.tau[1]),
        ],
        "sliding" => vec![
            ("|S_q| (rad/s)", BLUE, |s| s.s_norm()),
            ("V = ½ S_qᵀ M̂ S_q (J)", PURPLE, |s| s.v),
        ],
        "eta" => vec![("η", BLUE, |s| s.eta)],
        _ => Vec::new(),
    }
}

/// The desired force shown on the force plot: the force reference when one is set, else the
/// paper's desired force for the contact scenarios (5 N).
pub fn desired_force(run: &Run) -> Option<f64> {
    let p = &run.params;
    if p.impedance.force_reference != 0.0 {
        Some(p.impedance.force_reference)
    } else {
        impedance_core::paper::reported(p.scenario).desired_force_n
    }
}

/// Builds the plot `name` of `run`, with the pinned run `ghost` under it, downsampled to
/// `columns` pixel columns.
pub fn chart(name: &str, run: &Run, ghost: Option<&Run>, columns: usize) -> ChartSpec {
    let p = &run.params;
    let t_max = ghost.map_or(p.sim.duration, |g| {
        g.params.sim.duration.max(p.sim.duration)
    });
    let mut lines: Vec<Line> = picks(name)
        .into_iter()
        .map(|(label, color, f)| Line {
            label: label.to_string(),
            color,
            points: series(run, f, columns, t_max),
            dashed: false,
        })
        .collect();
    if name == "eta" {
        lines[0].label = match p.controller.kind {
            impedance_core::params::ControllerKind::Adaptive => "η̂ = W1ᵀ φ̂ (adaptive)".into(),
            impedance_core::params::ControllerKind::Robust => "η (fixed, robust)".into(),
        };
    }
    let ghost_lines = ghost
        .map(|g| {
            picks(name)
                .into_iter()
                .enumerate()
                .map(|(i, (_, _, f))| Line {
                    label: if i == 0 {
                        "pinned run (ghost)".into()
                    } else {
                        String::new()
                    },
                    color: GHOST,
                    points: series(g, f, columns, t_max),
                    dashed: false,
                })
                .collect()
        })
        .unwrap_or_default();
    let (title, y_desc) = match name {
        "x1" => ("X1: end-effector x, desired and modified", "x (m)"),
        "x2" => ("X2: end-effector y and desired", "y (m)"),
        "error" => ("Tracking errors e = Xt − X", "e (mm)"),
        "force" => ("Contact force Fe1", "Fe1 (N)"),
        "torque" => ("Joint torques τ applied", "τ (N m)"),
        "sliding" => (
            "Sliding variable |S_q| and Lyapunov V (34), log scale",
            "|S_q|, V",
        ),
        "eta" => ("Uncertainty bound η", "η (N m)"),
        _ => ("", ""),
    };
    match name {
        "x1" if p.wall.enabled => {
            lines.push(level(
                format!("wall x_w = {} m", p.wall.position),
                RED,
                p.wall.position,
                t_max,
            ));
        }
        "force" => {
            if let Some(f) = desired_force(run) {
                lines.push(level(format!("desired {f} N"), ORANGE, f, t_max));
            }
            if let Some(f) = Metrics::of(run).force_steady_analytic_n {
                lines.push(level(
                    format!("analytic steady state {f:.3} N"),
                    GREEN,
                    f,
                    t_max,
                ));
            }
        }
        "torque" => {
            if let Some(l) = p.controller.torque_limit {
                lines.push(level(format!("±τ_max = {l} N m"), RED, l, t_max));
                lines.push(level(String::new(), RED, -l, t_max));
            }
        }
        _ => {}
    }
    ChartSpec {
        title: title.into(),
        y_desc: y_desc.into(),
        t_max,
        lines,
        ghost: ghost_lines,
        log_y: name == "sliding",
    }
}

/// The y range of a plot: every point of every line, padded; positive for a log axis.
pub fn y_range(spec: &ChartSpec) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for l in spec.lines.iter().chain(spec.ghost.iter()) {
        for &(_, y) in &l.points {
            if !y.is_finite() || (spec.log_y && y <= 0.0) {
                continue;
            }
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if spec.log_y {
        if !lo.is_finite() {
            return (1e-6, 1.0);
        }
        let lo = lo.max(hi * 1e-12);
        return (lo / 2.0, hi * 2.0);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let d = hi.abs().max(1.0) * 0.1;
        return (lo - d, hi + d);
    }
    let pad = (hi - lo) * 0.06;
    (lo - pad, hi + pad)
}

/// Tick label text: compact, without float noise.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    // Below 1e-12 is float noise of a tick near zero (e.g. -6e-17).
    if a < 1e-12 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    }
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// A legend in the upper right corner of `area` (pixel coordinates). Drawn by hand: plotters'
/// own series labels measure their text through the page's DOM (a forced layout per entry).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(&str, ShapeStyle, bool)],
    scale: f64,
) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let px = |k: f64| (k * scale).round() as i32;
    let font = TextStyle::from(("sans-serif", 14.0 * scale).into_font());
    let mut text_w = 0;
    for (label, _, _) in entries {
        let (w, _) = area.estimate_text_size(label, &font).map_err(err)?;
        text_w = text_w.max(w as i32);
    }
    let (aw, _) = area.dim_in_pixel();
    let (seg, gap, pad, row) = (px(22.0), px(7.0), px(6.0), px(19.0));
    let box_w = pad * 2 + seg + gap + text_w;
    let box_h = pad * 2 + row * entries.len() as i32;
    let x0 = aw as i32 - box_w - px(6.0);
    let y0 = px(6.0);
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        BLACK.mix(0.3),
    ))
    .map_err(err)?;
    let anchor = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    );
    for (k, (label, style, dashed)) in entries.iter().enumerate() {
        let y = y0 + pad + row * k as i32 + row / 2;
        let x = x0 + pad;
        if *dashed {
            let d = seg / 3;
            for j in [0, 2] {
                area.draw(&PathElement::new(
                    vec![(x + d * j, y), (x + d * (j + 1), y)],
                    *style,
                ))
                .map_err(err)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + seg, y)], *style))
                .map_err(err)?;
        }
        area.draw(&Text::new(
            label.to_string(),
            (x + seg + gap, y),
            font.clone().color(&BLACK).pos(anchor),
        ))
        .map_err(err)?;
    }
    Ok(())
}

macro_rules! draw_lines {
    ($chart:ident, $spec:ident, $scale:ident, $lo:expr) => {{
        let lo = $lo;
        let mut entries: Vec<(&str, ShapeStyle, bool)> = Vec::new();
        for l in &$spec.ghost {
            let pts: Vec<(f64, f64)> = l.points.iter().map(|&(t, y)| (t, y.max(lo))).collect();
            let style = l.color.mix(0.55).stroke_width((3.0 * $scale) as u32);
            $chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?;
            if !l.label.is_empty() {
                entries.push((l.label.as_str(), style, false));
            }
        }
        for l in &$spec.lines {
            let pts: Vec<(f64, f64)> = l.points.iter().map(|&(t, y)| (t, y.max(lo))).collect();
            let style = l.color.stroke_width((2.0 * $scale).max(1.0) as u32);
            if l.dashed {
                let dash = (8.0 * $scale) as u32;
                $chart
                    .draw_series(DashedLineSeries::new(pts, dash, dash / 2, style))
                    .map_err(err)?;
            } else {
                $chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?;
            }
            if !l.label.is_empty() {
                entries.push((l.label.as_str(), style, l.dashed));
            }
        }
        draw_legend(&$chart.plotting_area().strip_coord_spec(), &entries, $scale)?;
    }};
}

/// Draws one plot on a canvas. `scale` is the device pixel ratio (fonts and lines grow with it).
pub fn draw(
    canvas: web_sys::HtmlCanvasElement,
    spec: &ChartSpec,
    scale: f64,
) -> Result<(), String> {
    let backend = FastCanvas::new(canvas).ok_or("no 2D context")?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (lo, hi) = y_range(spec);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&spec.title, ("sans-serif", 17.0 * scale))
        .margin((8.0 * scale) as u32)
        .x_label_area_size((40.0 * scale) as u32)
        .y_label_area_size((64.0 * scale) as u32);
    let t_max = if spec.t_max > 0.0 { spec.t_max } else { 1.0 };
    let label_font = ("sans-serif", 13.0 * scale);
    let desc_font = ("sans-serif", 14.0 * scale);
    // The log and the linear chart differ only in their y coordinate type.
    macro_rules! chart {
        ($y:expr, $lo:expr) => {{
            let mut chart = builder.build_cartesian_2d(0f64..t_max, $y).map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(&spec.y_desc)
                .label_style(label_font)
                .axis_desc_style(desc_font)
                .light_line_style(TRANSPARENT)
                .bold_line_style(RGBColor(225, 228, 234))
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()
                .map_err(err)?;
            draw_lines!(chart, spec, scale, $lo);
        }};
    }
    if spec.log_y {
        chart!((lo..hi).log_scale(), lo);
    } else {
        chart!(lo..hi, f64::NEG_INFINITY);
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The arm's view box `(x0, x1, y0, y1)`, m: the base, every elbow and end-effector position of
/// the run(s) and the wall, padded, stretched to the canvas aspect so that metres are square.
pub fn arm_view(runs: &[&Run], aspect: f64) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for run in runs {
        let l1 = run.params.plant.l1;
        for s in &run.samples {
            let ex = l1 * f64::cos(s.q[0]);
            let ey = l1 * f64::sin(s.q[0]);
            for (x, y) in [(ex, ey), (s.x[0], s.x[1]), (s.xd[0], s.xd[1])] {
                if x.is_finite() && y.is_finite() {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if run.params.wall.enabled {
            x1 = x1.max(run.params.wall.position + 0.05);
        }
    }
    let pad = 0.06 * (x1 - x0).max(y1 - y0).max(0.1);
    let (mut x0, mut x1, mut y0, mut y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let aspect = if aspect > 0.0 { aspect } else { 1.0 };
    let (w, h) = (x1 - x0, y1 - y0);
    if w / h < aspect {
        let d = (h * aspect - w) / 2.0;
        x0 -= d;
        x1 += d;
    } else {
        let d = (w / aspect - h) / 2.0;
        y0 -= d;
        y1 += d;
    }
    (x0, x1, y0, y1)
}

/// Draws the arm at sample `index` against the wall, with the end-effector path so far, the
/// desired path, and the pinned run's path.
pub fn draw_arm(
    canvas: web_sys::HtmlCanvasElement,
    run: &Run,
    ghost: Option<&Run>,
    index: usize,
    scale: f64,
) -> Result<(), String> {
    let backend = FastCanvas::new(canvas).ok_or("no 2D context")?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut runs = vec![run];
    if let Some(g) = ghost {
        runs.push(g);
    }
    let n = run.samples.len();
    let i = index.min(n.saturating_sub(1));
    let Some(now) = run.samples.get(i) else {
        return Ok(());
    };
    let p = &run.params;
    let w = |k: f64| ((k * scale).max(1.0)) as u32;
    let px = |k: f64| (k * scale).round() as i32;

    // The legend's entries: (text, colour, line width, dashed).
    let mut legend: Vec<(String, RGBAColor, u32, bool)> = Vec::new();
    if p.wall.enabled {
        legend.push((
            format!(
                "wall x_w = {} m, k_w = {} N/m",
                p.wall.position, p.wall.stiffness
            ),
            RED.to_rgba(),
            w(3.0),
            false,
        ));
    }
    if ghost.is_some() {
        legend.push((
            "pinned run: end-effector path".into(),
            GHOST.mix(0.55),
            w(3.0),
            false,
        ));
    }
    legend.push(("desired path Xd".into(), ORANGE.to_rgba(), w(2.0), true));
    legend.push(("end-effector path X".into(), BLUE.to_rgba(), w(2.0), false));
    legend.push((
        "links at time t".into(),
        RGBColor(50, 55, 65).to_rgba(),
        w(7.0),
        false,
    ));

    // The title on top, the legend in its own strip (right when the canvas is wide, else below),
    // so it never covers the arm or its base.
    let area = root
        .titled(
            &format!("The arm to scale at t = {:.3} s", now.t),
            ("sans-serif", 17.0 * scale),
        )
        .map_err(err)?;
    let (aw, ah) = area.dim_in_pixel();
    let row = px(21.0);
    let font = TextStyle::from(("sans-serif", 14.0 * scale).into_font());
    let mut text_w = 0;
    for (label, ..) in &legend {
        let (tw, _) = area.estimate_text_size(label, &font).map_err(err)?;
        text_w = text_w.max(tw as i32);
    }
    let lw = px(8.0 + 24.0 + 8.0 + 10.0) + text_w;
    let wide = f64::from(aw) > 1.6 * f64::from(ah) && lw <= aw as i32 * 2 / 5;
    let (plot_area, legend_area) = if wide {
        area.split_horizontally(aw as i32 - lw)
    } else {
        let lh = row * legend.len() as i32 + px(10.0);
        area.split_vertically(ah as i32 - lh)
    };
    let margin = (8.0 * scale) as u32;
    let x_area = (46.0 * scale) as u32;
    let y_area = (56.0 * scale) as u32;
    let (pw, ph) = plot_area.dim_in_pixel();
    // Equal metres per pixel on both axes: the view box takes the plotting area's own aspect.
    let inner_w = f64::from(pw.saturating_sub(2 * margin + y_area).max(1));
    let inner_h = f64::from(ph.saturating_sub(2 * margin + x_area).max(1));
    let (x0, x1, y0, y1) = arm_view(&runs, inner_w / inner_h);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13.0 * scale))
        .axis_desc_style(("sans-serif", 14.0 * scale))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(228, 230, 236))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(err)?;
    if p.wall.enabled {
        let xw = p.wall.position;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xw, y0), (x1, y1)],
                RED.mix(0.08).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(xw, y0), (xw, y1)],
                RED.stroke_width(w(3.0)),
            ))
            .map_err(err)?;
    }
    let stride = (n / 1500).max(1);
    let path = |r: &Run, f: fn(&Sample) -> (f64, f64), upto: usize| -> Vec<(f64, f64)> {
        r.samples
            .iter()
            .take(upto.saturating_add(1))
            .step_by(stride)
            .map(f)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    };
    if let Some(g) = ghost {
        chart
            .draw_series(LineSeries::new(
                path(g, |s| (s.x[0], s.x[1]), usize::MAX),
                GHOST.mix(0.55).stroke_width(w(3.0)),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            path(run, |s| (s.xd[0], s.xd[1]), usize::MAX),
            w(6.0),
            w(4.0),
            ORANGE.stroke_width(w(2.0)),
        ))
        .map_err(err)?;
    let mut so_far = path(run, |s| (s.x[0], s.x[1]), i);
    so_far.push((now.x[0], now.x[1]));
    chart
        .draw_series(LineSeries::new(so_far, BLUE.stroke_width(w(2.0))))
        .map_err(err)?;
    // The links, true lengths, at time t.
    let elbow = (
        p.plant.l1 * f64::cos(now.q[0]),
        p.plant.l1 * f64::sin(now.q[0]),
    );
    let tip = (now.x[0], now.x[1]);
    let link = RGBColor(50, 55, 65).stroke_width(w(7.0));
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), elbow, tip],
            link,
        )))
        .map_err(err)?;
    let joints = [(0.0, 0.0), elbow];
    chart
        .draw_series(
            joints
                .iter()
                .map(|&c| Circle::new(c, w(7.0), RGBColor(240, 240, 240).filled())),
        )
        .map_err(err)?;
    chart
        .draw_series(
            joints
                .iter()
                .map(|&c| Circle::new(c, w(7.0), BLACK.stroke_width(w(2.0)))),
        )
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new(tip, w(6.0), BLUE.filled())))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new(
            (now.xd[0], now.xd[1]),
            w(5.0),
            ORANGE.filled(),
        )))
        .map_err(err)?;
    if now.fe[0] > 0.0 {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(tip)
                    + Text::new(
                        format!("Fe1 = {:.2} N", now.fe[0]),
                        (px(-10.0), px(12.0)),
                        // Left of the contact point: the wall's side may be a few pixels wide.
                        TextStyle::from(("sans-serif", 15.0 * scale).into_font())
                            .color(&RED)
                            .pos(plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Right,
                                plotters::style::text_anchor::VPos::Top,
                            )),
                    ),
            ))
            .map_err(err)?;
    }
    // The legend, in its strip.
    let top = if wide { px(14.0) } else { px(4.0) };
    let left = if wide { px(8.0) } else { px(70.0) };
    for (k, (label, color, width, dashed)) in legend.iter().enumerate() {
        let y = top + row * k as i32 + row / 2;
        let style = ShapeStyle {
            color: *color,
            filled: false,
            stroke_width: *width,
        };
        let seg = px(24.0);
        if *dashed {
            let d = seg / 3;
            for j in [0, 2] {
                legend_area
                    .draw(&PathElement::new(
                        vec![(left + d * j, y), (left + d * (j + 1), y)],
                        style,
                    ))
                    .map_err(err)?;
            }
        } else {
            legend_area
                .draw(&PathElement::new(vec![(left, y), (left + seg, y)], style))
                .map_err(err)?;
        }
        legend_area
            .draw(&Text::new(
                label.clone(),
                (left + seg + px(8.0), y),
                font.clone()
                    .color(&BLACK)
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Center,
                    )),
            ))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::{simulate, Params, Scenario};

    fn short(s: Scenario) -> Run {
        let mut p = Params::preset(s);
        p.sim.duration = 0.5;
        simulate(&p).unwrap()
    }

    #[test]
    fn every_plot_has_series_and_a_sane_range() {
        let run = short(Scenario::Paper3);
        for name in PLOTS {
            let c = chart(name, &run, Some(&run), 400);
            assert!(!c.lines.is_empty(), "{name}");
            assert!(!c.ghost.is_empty(), "{name}");
            assert!(c.lines.iter().all(|l| l.points.len() <= 802), "{name}");
            let (lo, hi) = y_range(&c);
            assert!(lo < hi, "{name}");
            if c.log_y {
                assert!(lo > 0.0);
            }
        }
        let force = chart("force", &run, None, 400);
        assert!(force.lines.iter().any(|l| l.label.starts_with("desired 5")));
        assert!(force
            .lines
            .iter()
            .any(|l| l.label.starts_with("analytic steady state 0.909")));
        let x1 = chart("x1", &run, None, 400);
        assert!(x1.lines.iter().any(|l| l.label.starts_with("wall")));
    }

    #[test]
    fn arm_view_is_square_and_holds_the_arm() {
        let run = short(Scenario::Paper1);
        let (x0, x1, y0, y1) = arm_view(&[&run], 1.5);
        assert!(((x1 - x0) / (y1 - y0) - 1.5).abs() < 1e-9);
        assert!(x0 < 0.0 && y0 < 0.0 && x1 > 0.33 && y1 > 0.45);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(1e-7), "1e-7");
        assert_eq!(tick(-0.0000001), "-1e-7");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-6e-17), "0");
    }
}
