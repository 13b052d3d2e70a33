//! The plots: what each shows ([`kind`], one table), the chart built from a run ([`spec`], pure),
//! and the drawing on a canvas ([`draw`] with its one axis grid, [`legend`], [`arm`]) through a
//! fast plotters backend ([`backend`]) after min/max [`downsample`]-ing; the Sweep panel's
//! [`heatmap`] and Monte Carlo [`family`] charts.

pub mod arm;
pub mod backend;
pub mod downsample;
pub mod draw;
pub mod family;
pub mod heatmap;
pub mod kind;
pub mod legend;
pub mod spec;

pub use kind::{PlotKind, View};
