//! A URDF arm's canvases: the 3-D view ([`view()`], drawn with the 2-D context from the
//! projection of [`super::view3d`]) and the plots (charts of [`super::plots`] through
//! [`impedance_plot`]). Both are drawn in a frame of [`crate::frames`] ([`Cause::Arm`]).

use impedance_core::multibody::Data;
use impedance_core::palette::{self, Rgb};
use impedance_plot::Style;
use leptos::prelude::*;
use wasm_bindgen::{JsCast, JsValue};

use crate::browser::device_pixel_ratio;
use crate::canvas::{fit, CanvasId, Canvases};
use crate::frames::{Cause, Frames};
use crate::plot::draw;
use crate::state::{ArmShown, Lab};

use super::plots::ArmPlot;
use super::runner::ArmRunner;
use super::view3d::{Camera, Projection, Scene, P3};

/// What the next frame redraws.
#[derive(Clone, Copy, Default)]
struct Dirty {
    plots: bool,
    view: bool,
}

/// The drawer of a URDF arm's canvases (`Copy`).
#[derive(Clone, Copy)]
pub struct ArmDraw {
    dirty: StoredValue<Dirty>,
    frames: Frames,
}

impl ArmDraw {
    /// Installs the drawer: a change of the run or the ghost redraws everything, of the camera or
    /// the sample the 3-D view only, in the next frame.
    pub fn install(lab: Lab, frames: Frames, canvases: Canvases, runner: ArmRunner) -> ArmDraw {
        let d = ArmDraw {
            dirty: StoredValue::new(Dirty::default()),
            frames,
        };
        frames.on(Cause::Arm, move |_| {
            d.frame(lab, canvases);
            runner.drawn();
        });
        Effect::new(move |_| {
            lab.arm.shown.track();
            lab.arm.ghost.track();
            d.dirty.update_value(|x| {
                *x = Dirty {
                    plots: true,
                    view: true,
                }
            });
            frames.request(Cause::Arm);
        });
        Effect::new(move |_| {
            lab.arm.camera.track();
            lab.arm.index.track();
            d.dirty.update_value(|x| x.view = true);
            frames.request(Cause::Arm);
        });
        // A new window size gives the canvases new boxes: redraw them at the new size (the
        // listener lives as long as the page, as the Sweep panel's).
        let _resize = window_event_listener(leptos::ev::resize, move |_| d.all());
        d
    }

    /// Redraws everything in the next frame (the canvases' boxes changed).
    pub fn all(self) {
        self.dirty.set_value(Dirty {
            plots: true,
            view: true,
        });
        self.frames.request(Cause::Arm);
    }

    fn frame(self, lab: Lab, canvases: Canvases) {
        let dirty = self.dirty.get_value();
        self.dirty.set_value(Dirty::default());
        if !lab.arm.on() {
            return;
        }
        let Some(shown) = lab.arm.shown.get_untracked() else {
            return;
        };
        if dirty.view {
            if let Some(c) = canvases.get(CanvasId::Arm3d) {
                view(
                    &c,
                    &shown,
                    lab.arm.camera.get_untracked(),
                    lab.arm.index.get_untracked(),
                );
            }
        }
        if dirty.plots {
            let ghost = lab.arm.ghost.get_untracked();
            let dpr = device_pixel_ratio();
            for k in ArmPlot::ALL {
                let Some(c) = canvases.get(CanvasId::ArmPlot(k)) else {
                    continue;
                };
                let (w, _) = fit(&c, None, dpr);
                if w <= 0.0 {
                    continue;
                }
                let chart = k.chart_with(
                    &shown.run,
                    &shown.model,
                    ghost.as_ref().map(|g| &g.run),
                    w as usize,
                );
                if let Err(e) = draw::chart(c, &chart, Style::screen(dpr)) {
                    web_sys::console::warn_1(&format!("arm plot {}: {e}", k.name()).into());
                }
            }
        }
    }
}

fn css(c: Rgb, alpha: f64) -> String {
    format!("rgba({},{},{},{alpha})", c.0, c.1, c.2)
}

/// The 2-D context of a canvas.
fn context(c: &web_sys::HtmlCanvasElement) -> Option<web_sys::CanvasRenderingContext2d> {
    c.get_context("2d").ok()??.dyn_into().ok()
}

/// The projection the 3-D view of `shown` uses on `canvas` (for the pointer, too).
pub fn projection(c: &web_sys::HtmlCanvasElement, scene: &Scene, camera: Camera) -> Projection {
    let (w, h) = (f64::from(c.client_width()), f64::from(c.client_height()));
    Projection::new(camera, scene.centre, scene.radius, w, h)
}

/// The scene of sample `index` of the run on screen.
pub fn scene(shown: &ArmShown, index: usize) -> Option<Scene> {
    let mut data = Data::new(&shown.model);
    Scene::of_run(&shown.run, &shown.model, &mut data, index)
}

/// Draws the 3-D view of `shown` at sample `index`.
pub fn view(c: &web_sys::HtmlCanvasElement, shown: &ArmShown, camera: Camera, index: usize) {
    let dpr = device_pixel_ratio();
    fit(c, None, dpr);
    let Some(s) = scene(shown, index) else {
        return;
    };
    let p = projection(c, &s, camera);
    let t = shown.run.row(index.min(shown.run.len().saturating_sub(1)))[0];
    paint(c, &s, &p, &format!("t = {t:.2} s"), None);
}

/// The hand on the tool as the 3-D view draws it: the tool, where the spring is held, and the
/// force the spring pulls with, N.
#[derive(Clone, Copy, Debug)]
pub struct HandMark {
    /// The tool, m.
    pub tool: P3,
    /// Where the pointer holds the spring, m.
    pub anchor: P3,
    /// The spring's pull, N.
    pub pull: f64,
}

/// Paints `s` through `p` on the canvas (fitted to its box beforehand): the floor, the table,
/// the paths, the bodies far side first, the targets, the tool frame, the force, the hand's
/// spring (when one pulls), the legend and `caption` at the bottom left. The one drawing of the
/// 3-D view, for the run on screen and for the live loop.
pub fn paint(
    c: &web_sys::HtmlCanvasElement,
    s: &Scene,
    p: &Projection,
    caption: &str,
    hand: Option<HandMark>,
) {
    let dpr = device_pixel_ratio();
    let Some(g) = context(c) else {
        return;
    };
    let _ = g.set_transform(dpr, 0.0, 0.0, dpr, 0.0, 0.0);
    let (w, h) = (f64::from(c.client_width()), f64::from(c.client_height()));
    g.set_fill_style_str("#fbfcfe");
    g.fill_rect(0.0, 0.0, w, h);
    let at = |q: P3| {
        let (x, y, _) = p.project(q);
        (x, y)
    };
    let poly = |pts: &[P3], close: bool| {
        g.begin_path();
        for (i, q) in pts.iter().enumerate() {
            let (x, y) = at(*q);
            if i == 0 {
                g.move_to(x, y);
            } else {
                g.line_to(x, y);
            }
        }
        if close {
            g.close_path();
        }
    };
    // The floor: a 1 m grid at z = 0 (the far side is under everything).
    g.set_line_width(1.0);
    g.set_stroke_style_str(&css(palette::GRID, 1.0));
    for k in -5..=5 {
        let v = f64::from(k) * 0.1;
        poly(&[[v, -0.5, 0.0], [v, 0.5, 0.0]], false);
        g.stroke();
        poly(&[[-0.5, v, 0.0], [0.5, v, 0.0]], false);
        g.stroke();
    }
    // The world's axes at the base.
    for (k, color) in [palette::RED, palette::GREEN, palette::BLUE]
        .into_iter()
        .enumerate()
    {
        let mut e = [0.0; 3];
        e[k] = 0.1;
        g.set_stroke_style_str(&css(color, 0.5));
        poly(&[[0.0; 3], e], false);
        g.stroke();
    }
    if let Some(plane) = &s.plane {
        g.set_fill_style_str(&css(palette::BROWN, 0.18));
        g.set_stroke_style_str(&css(palette::BROWN, 0.6));
        poly(plane, true);
        g.fill();
        g.stroke();
    }
    // The paths: desired dashed, the tool's solid.
    g.set_line_width(1.5);
    let _ = g.set_line_dash(&js_sys::Array::of2(
        &JsValue::from(5.0),
        &JsValue::from(4.0),
    ));
    g.set_stroke_style_str(&css(palette::DESIRED, 0.9));
    poly(&s.desired_path, false);
    g.stroke();
    let _ = g.set_line_dash(&js_sys::Array::new());
    g.set_stroke_style_str(&css(palette::MEASURED, 0.7));
    poly(&s.path, false);
    g.stroke();
    // The bodies, far side first: an outline, a body shaded by depth, a highlight.
    g.set_line_cap("round");
    g.set_line_join("round");
    let depth_span = s.radius.max(1e-3);
    for b in s.far_first(p) {
        let (ax, ay, ad) = p.project(b.a);
        let (bx, by, bd) = p.project(b.b);
        let near = (((ad + bd) / 2.0) / depth_span).clamp(-1.0, 1.0);
        let light = 0.55 + 0.3 * near;
        let width = 2.0 * b.radius * p.scale;
        let body = Rgb(
            (170.0 * light + 40.0) as u8,
            (180.0 * light + 40.0) as u8,
            (200.0 * light + 45.0) as u8,
        );
        g.begin_path();
        g.move_to(ax, ay);
        g.line_to(bx, by);
        g.set_line_width(width + 3.0);
        g.set_stroke_style_str(&css(palette::INK, 0.9));
        g.stroke();
        g.set_line_width(width);
        g.set_stroke_style_str(&css(body, 1.0));
        g.stroke();
        g.set_line_width((width * 0.25).max(1.0));
        g.set_stroke_style_str("rgba(255,255,255,0.45)");
        g.stroke();
    }
    // The joints.
    for j in &s.joints[..s.joints.len().saturating_sub(1)] {
        let (x, y) = at(*j);
        g.begin_path();
        let _ = g.arc(
            x,
            y,
            (s.body_radius * p.scale * 0.75).max(2.0),
            0.0,
            core::f64::consts::TAU,
        );
        g.set_fill_style_str(&css(palette::INK, 0.85));
        g.fill();
    }
    // The targets: X~d (green ring), Xd (orange ring).
    for (q, color) in [(s.target, palette::MODIFIED), (s.desired, palette::DESIRED)] {
        let (x, y) = at(q);
        g.begin_path();
        let _ = g.arc(x, y, 7.0, 0.0, core::f64::consts::TAU);
        g.set_line_width(2.5);
        g.set_stroke_style_str(&css(color, 1.0));
        g.stroke();
    }
    // The tool frame's axes (x red, y green, z blue), 8 cm.
    let (o, axes) = s.tool;
    g.set_line_width(3.0);
    for (e, color) in axes
        .iter()
        .zip([palette::RED, palette::GREEN, palette::BLUE])
    {
        g.set_stroke_style_str(&css(color, 1.0));
        poly(
            &[
                o,
                [o[0] + 0.08 * e[0], o[1] + 0.08 * e[1], o[2] + 0.08 * e[2]],
            ],
            false,
        );
        g.stroke();
    }
    // The force: 1 cm per newton, from the tool.
    let f = s.force;
    let fl = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    if fl > 0.05 {
        let tip = [o[0] + 0.01 * f[0], o[1] + 0.01 * f[1], o[2] + 0.01 * f[2]];
        let (ox, oy) = at(o);
        let (tx, ty) = at(tip);
        g.set_stroke_style_str(&css(palette::LIMIT, 1.0));
        g.set_fill_style_str(&css(palette::LIMIT, 1.0));
        g.set_line_width(3.0);
        g.begin_path();
        g.move_to(ox, oy);
        g.line_to(tx, ty);
        g.stroke();
        let (dx, dy) = (tx - ox, ty - oy);
        let l = (dx * dx + dy * dy).sqrt().max(1e-6);
        let (ux, uy) = (dx / l, dy / l);
        g.begin_path();
        g.move_to(tx + 4.0 * ux, ty + 4.0 * uy);
        g.line_to(tx - 8.0 * ux + 5.0 * uy, ty - 8.0 * uy - 5.0 * ux);
        g.line_to(tx - 8.0 * ux - 5.0 * uy, ty - 8.0 * uy + 5.0 * ux);
        g.close_path();
        g.fill();
        g.set_font("12px sans-serif");
        let _ = g.fill_text(&format!("Fe {fl:.1} N"), tx + 8.0, ty);
    }
    // The hand: a zigzag spring from the tool to the pointer, and the pointer's dot.
    if let Some(hm) = hand {
        let (ax, ay) = at(hm.tool);
        let (bx, by) = at(hm.anchor);
        let (dx, dy) = (bx - ax, by - ay);
        let l = (dx * dx + dy * dy).sqrt().max(1e-6);
        let (nx, ny) = (-dy / l * 6.0, dx / l * 6.0);
        g.set_stroke_style_str(&css(palette::LIMIT, 1.0));
        g.set_line_width(2.0);
        g.begin_path();
        g.move_to(ax, ay);
        for k in 1..12 {
            let f = f64::from(k) / 12.0;
            let side = if k % 2 == 0 { -1.0 } else { 1.0 };
            g.line_to(ax + dx * f + side * nx, ay + dy * f + side * ny);
        }
        g.line_to(bx, by);
        g.stroke();
        g.begin_path();
        let _ = g.arc(bx, by, 8.0, 0.0, core::f64::consts::TAU);
        g.set_fill_style_str(&css(palette::LIMIT, 1.0));
        g.fill();
    }
    // The legend.
    g.set_font("12px sans-serif");
    let mut rows = vec![
        ("tool path".to_string(), palette::MEASURED),
        ("Xd".to_string(), palette::DESIRED),
        ("X̃d (15)".to_string(), palette::MODIFIED),
        ("force".to_string(), palette::LIMIT),
    ];
    if let Some(hm) = hand {
        rows.push((format!("your hand pulls {:.1} N", hm.pull), palette::LIMIT));
    }
    for (k, (label, color)) in rows.iter().enumerate() {
        let y = 16.0 + 16.0 * k as f64;
        g.set_fill_style_str(&css(*color, 1.0));
        g.fill_rect(8.0, y - 8.0, 10.0, 10.0);
        g.set_fill_style_str(&css(palette::INK, 1.0));
        let _ = g.fill_text(label, 24.0, y + 1.0);
    }
    let _ = g.fill_text(caption, 8.0, h - 8.0);
}
