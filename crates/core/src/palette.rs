//! The one palette of Impedance Lab, shared by the page and the CLI's figures: named RGB colours
//! chosen to stay apart on a classroom projector, the role each plays (measured, desired,
//! modified, limit, ...) and the colour each recorded [`Column`] is drawn in.
//!
//! Data only: no drawing library here. The page and the CLI turn an [`Rgb`] into their own
//! colour type (`plotters::style::RGBColor(c.0, c.1, c.2)`).

use crate::record::Column;

/// A colour, 8 bits per channel: red, green, blue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// CSS text, `rgb(r,g,b)`.
    pub fn css(self) -> String {
        format!("rgb({},{},{})", self.0, self.1, self.2)
    }
}

/// Blue: the first measured series (axis x, joint 1).
pub const BLUE: Rgb = Rgb(0, 92, 200);
/// Orange: desired values.
pub const ORANGE: Rgb = Rgb(230, 120, 0);
/// Green: modified desired values and analytic references.
pub const GREEN: Rgb = Rgb(0, 150, 70);
/// Red: limits (the wall, the torque limit).
pub const RED: Rgb = Rgb(205, 30, 40);
/// Purple: the second measured series (axis y, joint 2).
pub const PURPLE: Rgb = Rgb(140, 60, 180);
/// Brown: a further series (the CLI's real-robot figures).
pub const BROWN: Rgb = Rgb(140, 86, 75);
/// Pink: a further series (the CLI's real-robot figures).
pub const PINK: Rgb = Rgb(227, 119, 194);
/// Grey: the pinned (ghost) run and secondary references.
pub const GREY: Rgb = Rgb(120, 120, 120);
/// Black: text and frames.
pub const BLACK: Rgb = Rgb(0, 0, 0);
/// White: backgrounds.
pub const WHITE: Rgb = Rgb(255, 255, 255);
/// Dark slate: the arm's links.
pub const INK: Rgb = Rgb(50, 55, 65);
/// Light grey-blue: grid lines.
pub const GRID: Rgb = Rgb(225, 228, 234);

/// Measured values (X; e, Fe, tau, S_q of axis x or joint 1).
pub const MEASURED: Rgb = BLUE;
/// The second measured series of a plot (axis y, joint 2).
pub const SECOND: Rgb = PURPLE;
/// Desired values (Xd, the desired force).
pub const DESIRED: Rgb = ORANGE;
/// The modified desired trajectory X~d (15).
pub const MODIFIED: Rgb = GREEN;
/// Analytic references (the steady-state force of MODEL.md Section 4).
pub const ANALYTIC: Rgb = GREEN;
/// Limits: the wall, the torque limit.
pub const LIMIT: Rgb = RED;
/// The pinned run drawn under the current one.
pub const GHOST: Rgb = GREY;

/// The colour a column is drawn in when it is a plot's series.
pub const fn column(c: Column) -> Rgb {
    use Column::*;
    match c {
        T => BLACK,
        // X1 and X2 have plots of their own: measured is blue in both.
        Q1 | Qd1 | X1 | X2 | E1 | Fe1 | Tau1 | S1 => MEASURED,
        Q2 | Qd2 | E2 | Fe2 | Tau2 | S2 => SECOND,
        Xd1 | Xd2 => DESIRED,
        Xt1 | Xt2 => MODIFIED,
        V => GREEN,
        Eta => MEASURED,
        Tm1 | Tm2 => BLUE,
        Tf1 | Tf2 => RED,
        Tg1 | Tg2 => GREEN,
        U1 | U2 => ORANGE,
        Ur1 | Ur2 => PURPLE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_terms_of_47_are_told_apart() {
        let joint1 = [
            Column::Tm1,
            Column::Tf1,
            Column::Tg1,
            Column::U1,
            Column::Ur1,
        ];
        for (i, a) in joint1.iter().enumerate() {
            for b in &joint1[i + 1..] {
                assert_ne!(column(*a), column(*b), "{a:?} and {b:?}");
            }
        }
        assert_ne!(column(Column::X1), column(Column::Xd1));
        assert_ne!(column(Column::E1), column(Column::E2));
        assert_eq!(BLUE.css(), "rgb(0,92,200)");
    }
}
