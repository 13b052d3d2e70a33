//! The one legend drawer of the page's canvases: a boxed legend in a chart's upper right corner,
//! or a plain list in a strip of its own (the arm). Drawn by hand: plotters' own series labels
//! measure their text through the page's DOM (a forced layout per entry).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::backend::{err, px};

/// One legend entry.
pub struct Entry<'a> {
    /// Its text.
    pub label: &'a str,
    /// The line's colour and width.
    pub style: ShapeStyle,
    /// A dashed sample line (reference levels).
    pub dashed: bool,
}

/// Where the legend goes in its area.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// A white box in the upper right corner (over a chart's plotting area).
    UpperRight,
    /// Plain rows from this offset (pixels) of an area of its own.
    At(i32, i32),
}

/// The font of every legend.
pub fn font(scale: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", 14.0 * scale).into_font())
}

/// The size of the legend of `entries`, pixels (without the [`Place::UpperRight`] margin).
pub fn size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry<'_>],
    scale: f64,
) -> Result<(i32, i32), String> {
    let f = font(scale);
    let mut text_w = 0;
    for e in entries {
        let (w, _) = area.estimate_text_size(e.label, &f).map_err(err)?;
        text_w = text_w.max(w as i32);
    }
    let (seg, gap, pad, row) = metrics(scale);
    Ok((
        pad * 2 + seg + gap + text_w,
        pad * 2 + row * entries.len() as i32,
    ))
}

/// Segment length, gap, padding and row height, pixels.
fn metrics(scale: f64) -> (i32, i32, i32, i32) {
    (
        px(24.0, scale),
        px(8.0, scale),
        px(6.0, scale),
        px(20.0, scale),
    )
}

/// Draws the legend of `entries` in `area`.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry<'_>],
    place: Place,
    scale: f64,
) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let (box_w, box_h) = size(area, entries, scale)?;
    let (seg, gap, pad, row) = metrics(scale);
    let (x0, y0) = match place {
        Place::UpperRight => {
            let (aw, _) = area.dim_in_pixel();
            let (x0, y0) = (aw as i32 - box_w - px(6.0, scale), px(6.0, scale));
            let corners = [(x0, y0), (x0 + box_w, y0 + box_h)];
            area.draw(&Rectangle::new(corners, WHITE.mix(0.85).filled()))
                .map_err(err)?;
            area.draw(&Rectangle::new(corners, BLACK.mix(0.3)))
                .map_err(err)?;
            (x0, y0)
        }
        Place::At(x, y) => (x, y),
    };
    let text = font(scale)
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (k, e) in entries.iter().enumerate() {
        let y = y0 + pad + row * k as i32 + row / 2;
        let x = x0 + pad;
        if e.dashed {
            let d = seg / 3;
            for j in [0, 2] {
                area.draw(&PathElement::new(
                    vec![(x + d * j, y), (x + d * (j + 1), y)],
                    e.style,
                ))
                .map_err(err)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + seg, y)], e.style))
                .map_err(err)?;
        }
        area.draw(&Text::new(
            e.label.to_string(),
            (x + seg + gap, y),
            text.clone(),
        ))
        .map_err(err)?;
    }
    Ok(())
}
