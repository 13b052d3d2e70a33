//! The heatmap's geometry (pure, tested natively): run index to grid position, where each cell
//! lies on the canvas, and which cell a click hits.
//!
//! The first axis runs across (i, left to right) and the second up (j, bottom to top), as in
//! the CLI's `--png`; the run index is `i × ny + j` (the last axis varies fastest). A sweep of
//! one axis is one row of cells (`ny = 1`).

use impedance_core::sweep::{Axis, Plan, Sweep};

/// A grid's shape: `nx` columns across, `ny` rows up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Cells across (the first axis' count).
    pub nx: u32,
    /// Cells up (the second axis' count, 1 for a one-axis sweep).
    pub ny: u32,
}

impl Shape {
    /// The shape of a grid sweep; `None` for Monte Carlo or more than two axes.
    pub fn of(sweep: &Sweep) -> Option<Shape> {
        match sweep.plan() {
            Plan::Grid(axes) => match axes.as_slice() {
                [x] => Some(Shape { nx: x.count, ny: 1 }),
                [x, y] => Some(Shape {
                    nx: x.count,
                    ny: y.count,
                }),
                _ => None,
            },
            Plan::MonteCarlo { .. } => None,
        }
    }

    /// The grid position `(i, j)` of run `index`.
    pub fn position(self, index: u64) -> (u32, u32) {
        let ny = u64::from(self.ny.max(1));
        ((index / ny) as u32, (index % ny) as u32)
    }

    /// The run index at grid position `(i, j)`.
    pub fn index(self, i: u32, j: u32) -> u64 {
        u64::from(i) * u64::from(self.ny) + u64::from(j)
    }

    /// The number of cells.
    pub fn len(self) -> u64 {
        u64::from(self.nx) * u64::from(self.ny)
    }

    /// Whether the grid has no cell.
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// The plotting area of the map on its canvas, pixels (left, top, width, height).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Left edge.
    pub left: f64,
    /// Top edge.
    pub top: f64,
    /// Width.
    pub width: f64,
    /// Height.
    pub height: f64,
}

impl Frame {
    /// The cell at a point of the canvas (same pixels as the frame), if any.
    pub fn hit(self, shape: Shape, x: f64, y: f64) -> Option<(u32, u32)> {
        let fx = (x - self.left) / self.width;
        let fy = (self.top + self.height - y) / self.height;
        if !(0.0..1.0).contains(&fx) || !(0.0..1.0).contains(&fy) {
            return None;
        }
        let i = (fx * f64::from(shape.nx)).floor() as u32;
        let j = (fy * f64::from(shape.ny)).floor() as u32;
        (i < shape.nx && j < shape.ny).then_some((i, j))
    }

    /// A cell's centre on the canvas.
    pub fn centre(self, shape: Shape, i: u32, j: u32) -> (f64, f64) {
        let w = self.width / f64::from(shape.nx);
        let h = self.height / f64::from(shape.ny);
        (
            self.left + (f64::from(i) + 0.5) * w,
            self.top + self.height - (f64::from(j) + 0.5) * h,
        )
    }

    /// The same frame in other pixels (`k` canvas pixels per unit: device to CSS pixels is
    /// `1 / dpr`).
    pub fn scaled(self, k: f64) -> Frame {
        Frame {
            left: self.left * k,
            top: self.top * k,
            width: self.width * k,
            height: self.height * k,
        }
    }
}

/// Where a value lies on an axis in cell units (the middle of cell `i` at `i`), when it lies
/// within the map (half a cell beyond the end values at most): marks the base setup.
pub fn mark(axis: &Axis, v: Option<f64>) -> Option<f64> {
    let p = axis.position(v?)?;
    (p >= -0.5 && p <= f64::from(axis.count) - 0.5).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::{Params, Scenario};

    #[test]
    fn index_and_position_agree_with_the_cores_order() {
        let axes = vec![
            Axis::parse("controller.alpha=10:30:3").unwrap(),
            Axis::parse("controller.gamma=1:4:4").unwrap(),
        ];
        let sweep = Sweep::new(Params::preset(Scenario::Paper1), Plan::Grid(axes.clone())).unwrap();
        let shape = Shape::of(&sweep).unwrap();
        assert_eq!(shape, Shape { nx: 3, ny: 4 });
        for k in 0..sweep.len() {
            let (i, j) = shape.position(k);
            assert_eq!(shape.index(i, j), k);
            assert_eq!(sweep.values(k), vec![axes[0].value(i), axes[1].value(j)]);
        }
        let one = Sweep::new(
            Params::preset(Scenario::Paper1),
            Plan::Grid(axes[..1].to_vec()),
        )
        .unwrap();
        assert_eq!(Shape::of(&one), Some(Shape { nx: 3, ny: 1 }));
        assert_eq!(Shape { nx: 3, ny: 1 }.position(2), (2, 0));
    }

    #[test]
    fn a_click_hits_the_cell_under_it_the_second_axis_upwards() {
        let f = Frame {
            left: 100.0,
            top: 20.0,
            width: 400.0,
            height: 200.0,
        };
        let s = Shape { nx: 4, ny: 2 };
        assert_eq!(f.hit(s, 101.0, 219.0), Some((0, 0)), "bottom left");
        assert_eq!(f.hit(s, 499.0, 21.0), Some((3, 1)), "top right");
        assert_eq!(f.hit(s, 99.0, 100.0), None);
        assert_eq!(f.hit(s, 300.0, 221.0), None);
        assert_eq!(f.hit(s, 500.0, 100.0), None, "the right edge is outside");
        for i in 0..4 {
            for j in 0..2 {
                let (x, y) = f.centre(s, i, j);
                assert_eq!(f.hit(s, x, y), Some((i, j)));
            }
        }
        let half = f.scaled(0.5);
        assert_eq!(half.left, 50.0);
        assert_eq!(half.hit(s, 50.5, 109.5), Some((0, 0)));
    }

    #[test]
    fn the_base_setup_is_marked_within_the_map_only() {
        let a = Axis::parse("controller.alpha=log:25:2500:9").unwrap();
        assert!((mark(&a, Some(250.0)).unwrap() - 4.0).abs() < 1e-9);
        assert_eq!(mark(&a, Some(10_000.0)), None);
        assert_eq!(mark(&a, None), None);
        assert_eq!(mark(&a, Some(-1.0)), None);
    }
}
