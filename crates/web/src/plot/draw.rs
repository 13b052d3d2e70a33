//! Drawing on a canvas: the canvas as a plotters drawing area ([`FastCanvas`]), a chart of
//! [`impedance_plot`] on it, and the placeholder before the first run.

use impedance_core::palette;
use impedance_plot::style::{err, rgb};
use impedance_plot::{Chart, Style};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::backend::FastCanvas;

/// Draws on a whole canvas, cleared to white, with `f`.
pub fn on(
    canvas: web_sys::HtmlCanvasElement,
    f: impl FnOnce(&DrawingArea<FastCanvas, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let root = FastCanvas::new(canvas)
        .ok_or("no 2D context")?
        .into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    f(&root)?;
    root.present().map_err(err)
}

/// Draws one chart on a canvas and marks the canvas with its plotting area
/// (`data-plot-area="WIDTH HEIGHT"`, CSS pixels: the test contract of docs/architecture.md), so
/// a test can see a plot squeezed to a strip by its layout.
pub fn chart(
    canvas: web_sys::HtmlCanvasElement,
    chart: &Chart,
    style: Style,
) -> Result<(), String> {
    let mut frame = None;
    on(canvas.clone(), |area| {
        frame = Some(impedance_plot::chart::draw(area, chart, style)?);
        Ok(())
    })?;
    if let Some(f) = frame {
        let css = f.scaled(1.0 / crate::browser::device_pixel_ratio());
        let text = format!("{:.0} {:.0}", css.width, css.height);
        // An attribute the browser refuses only fails the test that reads it.
        let _ = canvas.set_attribute("data-plot-area", &text);
    }
    Ok(())
}

/// A canvas before any run: the plot's title and a note, so the page's shape stays readable.
/// It has no plotting area: `data-plot-area="none"`.
pub fn placeholder(
    canvas: web_sys::HtmlCanvasElement,
    title: &str,
    style: Style,
) -> Result<(), String> {
    // As in `chart`: an attribute the browser refuses only fails the test that reads it.
    let _ = canvas.set_attribute("data-plot-area", "none");
    on(canvas, |root| {
        let area = root
            .titled(title, style.caption(root, title))
            .map_err(err)?;
        let (w, h) = area.dim_in_pixel();
        let grey = rgb(palette::GREY);
        let note = style
            .font(15.0)
            .color(&grey)
            .pos(Pos::new(HPos::Center, VPos::Center));
        area.draw(&Text::new(
            "No run to show yet",
            (w as i32 / 2, h as i32 / 2),
            note,
        ))
        .map_err(err)
    })
}
