//! The arm drawn to scale at one sample of a run: the wall, the pinned run's path, the desired
//! path, the end-effector path so far, the links and the contact force.

use impedance_core::palette;
use impedance_core::{Run, Sample};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::{canvas_area, caption_font, err, grid, px, rgb, width, GridText};
use super::legend::{self, Entry, Place};
use super::spec::tick;

/// The arm's view box `(x0, x1, y0, y1)`, m: the base, every elbow and end-effector position of
/// the run(s) and the wall, padded, stretched to the canvas aspect so that metres are square.
pub fn view_box(runs: &[&Run], aspect: f64) -> (f64, f64, f64, f64) {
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

/// Draws the arm of `run` at sample `index` (the last one when past the end), with the pinned
/// run's path under it. `scale` is the device pixel ratio.
pub fn draw(
    canvas: web_sys::HtmlCanvasElement,
    run: &Run,
    ghost: Option<&Run>,
    index: usize,
    scale: f64,
) -> Result<(), String> {
    let root = canvas_area(canvas)?;
    let n = run.samples.len();
    let Some(now) = run.samples.get(index.min(n.saturating_sub(1))) else {
        return root.present().map_err(err);
    };
    let i = index.min(n - 1);
    let p = &run.params;
    let w = |k: f64| width(k, scale);

    // The legend's entries.
    let wall_text = format!(
        "wall x_w = {} m, k_w = {} N/m",
        p.wall.position, p.wall.stiffness
    );
    let mut entries: Vec<Entry<'_>> = Vec::new();
    if p.wall.enabled {
        entries.push(Entry {
            label: &wall_text,
            style: rgb(palette::LIMIT).stroke_width(w(3.0)),
            dashed: false,
        });
    }
    let ghost_style = rgb(palette::GHOST).mix(0.55).stroke_width(w(3.0));
    if ghost.is_some() {
        entries.push(Entry {
            label: "pinned run: end-effector path",
            style: ghost_style,
            dashed: false,
        });
    }
    let desired = rgb(palette::DESIRED).stroke_width(w(2.0));
    let measured = rgb(palette::MEASURED).stroke_width(w(2.0));
    let link = rgb(palette::INK).stroke_width(w(7.0));
    entries.push(Entry {
        label: "desired path Xd",
        style: desired,
        dashed: true,
    });
    entries.push(Entry {
        label: "end-effector path X",
        style: measured,
        dashed: false,
    });
    entries.push(Entry {
        label: "links at time t",
        style: link,
        dashed: false,
    });

    // The title on top, the legend in its own strip (right when the canvas is wide, else below),
    // so it never covers the arm or its base.
    let title = format!("The arm to scale at t = {:.3} s", now.t);
    let area = root
        .titled(&title, caption_font(&root, &title, scale))
        .map_err(err)?;
    let (aw, ah) = area.dim_in_pixel();
    let (lw, lh) = legend::size(&area, &entries, scale)?;
    let wide = f64::from(aw) > 1.6 * f64::from(ah) && lw <= aw as i32 * 2 / 5;
    let (plot_area, legend_area, place) = if wide {
        let (a, b) = area.split_horizontally(aw as i32 - lw - px(8.0, scale));
        (a, b, Place::At(0, px(8.0, scale)))
    } else {
        // Below the arm, in line with its plotting area when there is room.
        let (a, b) = area.split_vertically(ah as i32 - lh);
        let left = px(64.0, scale).min(aw as i32 - lw).max(0);
        (a, b, Place::At(left, 0))
    };
    let margin = w(8.0);
    let x_area = w(46.0);
    let y_area = w(56.0);
    let (pw, ph) = plot_area.dim_in_pixel();
    // Equal metres per pixel on both axes: the view box takes the plotting area's own aspect.
    let inner_w = f64::from(pw.saturating_sub(2 * margin + y_area).max(1));
    let inner_h = f64::from(ph.saturating_sub(2 * margin + x_area).max(1));
    let (x0, x1, y0, y1) = view_box(
        &[run].into_iter().chain(ghost).collect::<Vec<_>>(),
        inner_w / inner_h,
    );
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let text = GridText {
        x: "x (m)",
        y: "y (m)",
        labels: (8, 8),
        x_tick: &|v| tick(*v),
        y_tick: &|v| tick(*v),
    };
    grid(&mut chart, &text, scale)?;
    if p.wall.enabled {
        let xw = p.wall.position;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xw, y0), (x1, y1)],
                rgb(palette::LIMIT).mix(0.08).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(xw, y0), (xw, y1)],
                rgb(palette::LIMIT).stroke_width(w(3.0)),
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
                ghost_style,
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            path(run, |s| (s.xd[0], s.xd[1]), usize::MAX),
            w(6.0),
            w(4.0),
            desired,
        ))
        .map_err(err)?;
    let mut so_far = path(run, |s| (s.x[0], s.x[1]), i);
    so_far.push((now.x[0], now.x[1]));
    chart
        .draw_series(LineSeries::new(so_far, measured))
        .map_err(err)?;
    // The links, true lengths, at time t.
    let elbow = (
        p.plant.l1 * f64::cos(now.q[0]),
        p.plant.l1 * f64::sin(now.q[0]),
    );
    let tip = (now.x[0], now.x[1]);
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
        .draw_series(std::iter::once(Circle::new(
            tip,
            w(6.0),
            rgb(palette::MEASURED).filled(),
        )))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new(
            (now.xd[0], now.xd[1]),
            w(5.0),
            rgb(palette::DESIRED).filled(),
        )))
        .map_err(err)?;
    if now.fe[0] > 0.0 {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(tip)
                    + Text::new(
                        format!("Fe1 = {:.2} N", now.fe[0]),
                        (px(-10.0, scale), px(12.0, scale)),
                        // Left of the contact point: the wall's side may be a few pixels wide.
                        TextStyle::from(("sans-serif", 15.0 * scale).into_font())
                            .color(&rgb(palette::LIMIT))
                            .pos(Pos::new(HPos::Right, VPos::Top)),
                    ),
            ))
            .map_err(err)?;
    }
    legend::draw(&legend_area, &entries, place, scale)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::{simulate, Params, Scenario};

    #[test]
    fn the_view_box_is_square_and_holds_the_arm() {
        let mut p = Params::preset(Scenario::Paper1);
        p.sim.duration = 0.5;
        let run = simulate(&p).unwrap();
        let (x0, x1, y0, y1) = view_box(&[&run], 1.5);
        assert!(((x1 - x0) / (y1 - y0) - 1.5).abs() < 1e-9);
        assert!(x0 < 0.0 && y0 < 0.0 && x1 > 0.33 && y1 > 0.45);
    }
}
