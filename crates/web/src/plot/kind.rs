//! Every plot of the page, named once: its canvas name, title, y label, hint, the [`Column`]s it
//! draws, its reference lines and the views it offers. The drawing code, the components and the
//! end-to-end tests (through [`crate::telemetry`]) all read this table; nothing else names a plot.

use impedance_core::metrics::analytic_steady_force;
use impedance_core::palette::{self, Rgb};
use impedance_core::params::ControllerKind;
use impedance_core::record::Column;
use impedance_core::{paper, Params, Run};
use impedance_plot::Scale;

/// One plot of the page (the arm included: it is a canvas like the others).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlotKind {
    /// X1 with Xd1, X~d1 and the wall.
    X1,
    /// The contact force with the desired force and the analytic steady state.
    Force,
    /// The arm to scale, animated over the run.
    Arm,
    /// X2 with Xd2.
    X2,
    /// The tracking errors, mm.
    Error,
    /// The joint torques.
    Torque,
    /// |S_q| per joint and V (34), log scale.
    Sliding,
    /// eta, fixed or estimated.
    Eta,
    /// The five terms of (47) of joint 1 (docs/model.md §15).
    Terms1,
    /// The five terms of (47) of joint 2.
    Terms2,
}

/// What part of a run a plot shows, and on which y axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// The whole run on the plot's own axis.
    Full,
    /// From `t` seconds on: the transient of the first milliseconds left out, so the rest is
    /// readable.
    After(f64),
    /// The whole run on a symmetric log axis with this linear threshold.
    SymLog(f64),
}

impl View {
    /// The short name (`full`, `after`, `symlog`), as in `data-plot-view` options.
    pub fn name(self) -> &'static str {
        match self {
            View::Full => "full",
            View::After(_) => "after",
            View::SymLog(_) => "symlog",
        }
    }

    /// The menu text (short: it sits beside the PNG button).
    pub fn label(self) -> String {
        match self {
            View::Full => "whole run".into(),
            View::After(t) => format!("from {t} s"),
            View::SymLog(_) => "symmetric log".into(),
        }
    }

    /// What the view shows, for a tooltip.
    pub fn description(self) -> String {
        match self {
            View::Full => "the whole run, linear scale".into(),
            View::After(t) => {
                format!("from t = {t} s: the transient of the first milliseconds left out")
            }
            View::SymLog(c) => {
                format!("the whole run on a symmetric log scale (linear within ±{c})")
            }
        }
    }
}

/// A series' legend text, fixed or depending on the controller.
#[derive(Clone, Copy, Debug)]
pub enum Label {
    /// The same text for every run.
    Fixed(&'static str),
    /// One text for the robust controller (47), one for the adaptive one (57).
    ByController {
        /// With the robust controller.
        robust: &'static str,
        /// With the adaptive controller.
        adaptive: &'static str,
    },
}

impl Label {
    /// The text for a run with these parameters.
    pub fn text(self, p: &Params) -> &'static str {
        match self {
            Label::Fixed(t) => t,
            Label::ByController { robust, adaptive } => match p.controller.kind {
                ControllerKind::Robust | ControllerKind::Classical => robust,
                ControllerKind::Adaptive => adaptive,
            },
        }
    }
}

/// One drawn series: a recorded column, scaled (`factor`) and optionally as its magnitude.
#[derive(Clone, Copy, Debug)]
pub struct Series {
    /// The column.
    pub column: Column,
    /// Legend text.
    pub label: Label,
    /// Multiplies the value (1e3: metres to millimetres).
    pub factor: f64,
    /// Draws `|value|` (for a log axis).
    pub abs: bool,
}

impl Series {
    /// The value drawn for one sample.
    pub fn value(&self, s: &impedance_core::Sample) -> f64 {
        let v = s.get(self.column) * self.factor;
        if self.abs {
            v.abs()
        } else {
            v
        }
    }

    /// Its colour ([`palette::column`]).
    pub fn color(&self) -> Rgb {
        palette::column(self.column)
    }
}

const fn col(column: Column, label: &'static str) -> Series {
    Series {
        column,
        label: Label::Fixed(label),
        factor: 1.0,
        abs: false,
    }
}

/// A column in metres drawn in millimetres.
const fn mm(column: Column, label: &'static str) -> Series {
    Series {
        factor: 1e3,
        ..col(column, label)
    }
}

/// A column's magnitude (for a log axis).
const fn magnitude(column: Column, label: &'static str) -> Series {
    Series {
        abs: true,
        ..col(column, label)
    }
}

/// A horizontal reference line of a plot (the wall, a desired or analytic value, a limit).
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// The value, in the plot's units.
    pub value: f64,
}

/// The fixed facts of one plot.
struct Info {
    name: &'static str,
    title: &'static str,
    y_label: &'static str,
    hint: &'static str,
    series: &'static [Series],
    axis: Scale,
    views: &'static [View],
}

/// The five terms of (47) of one joint, in the order of the sum.
macro_rules! terms {
    ($m:ident, $f:ident, $g:ident, $u:ident, $r:ident) => {
        &[
            col($m, "τ_model = W p̂"),
            col($f, "τ_force = Jᵀ Fe"),
            col($g, "τ_γ = γ M̂ S_q"),
            col($u, "u (39)"),
            col($r, "u_r"),
        ]
    };
}

/// The three terms of the classical law at one joint (docs/model.md §19): the task-space spring
/// and damper through Jᵀ, the model's Ĉ q̇ + Ĝ and the null-space term (zero for the planar arm,
/// whose J is square), the CLI's columns `tk`, `tm`, `tn` under `controller.kind = "classical"`.
macro_rules! classical_terms {
    ($k:ident, $m:ident, $n:ident) => {
        &[
            col($k, "τ_K = Jᵀ (Kd e + Bd ė + F_ref)"),
            col($m, "τ_model = Ĉ q̇ + Ĝ"),
            col($n, "τ_null"),
        ]
    };
}

/// The views of the terms of (47): the first milliseconds exceed 1000 N m.
const TERM_VIEWS: &[View] = &[View::SymLog(1.0), View::Full, View::After(0.2)];

/// The table, in the order of [`PlotKind`]'s variants.
const INFOS: [Info; 10] = {
    use Column::*;
    [
        // PlotKind::X1
        Info {
            name: "x1",
            title: "X1: end-effector x, desired and modified",
            y_label: "x (m)",
            hint: "X1 follows X~d1 = Xd1 − y: in contact the impedance filter moves the target back so the force stays bounded.",
            series: &[
                col(X1, "X1 measured"),
                col(Xd1, "Xd1 desired"),
                col(Xt1, "X~d1 modified (15)"),
            ],
            axis: Scale::Linear,
            // From 0.5 s: the contact alone, where a tenth of a millimetre shows.
            views: &[View::Full, View::After(0.5)],
        },
        // PlotKind::Force
        Info {
            name: "force",
            title: "Contact force Fe1",
            y_label: "Fe1 (N)",
            hint: "Against the wall the force settles at Kd·k_w·(cx − x_w)/(Kd + k_w) (docs/model.md §4), not at the paper's 5 N; F_ref adds force tracking.",
            series: &[col(Fe1, "Fe1 simulated")],
            axis: Scale::Linear,
            views: &[View::Full, View::After(0.5)],
        },
        // PlotKind::Arm
        Info {
            name: "arm",
            title: "The arm to scale",
            y_label: "y (m)",
            hint: "The links at time t, the end-effector path so far and the desired path; play or scrub through the run.",
            series: &[],
            axis: Scale::Linear,
            views: &[View::Full],
        },
        // PlotKind::X2
        Info {
            name: "x2",
            title: "X2: end-effector y and desired",
            y_label: "y (m)",
            hint: "Free axis: X2 should lock onto Xd2 within about half a second.",
            series: &[col(X2, "X2 measured"), col(Xd2, "Xd2 desired")],
            axis: Scale::Linear,
            views: &[View::Full],
        },
        // PlotKind::Error
        Info {
            name: "error",
            title: "Tracking errors e = X~d − X",
            y_label: "e (mm)",
            hint: "e = X~d − X in millimetres: the start error, then convergence. Raise α or γ to shrink it; push them too far and it breaks.",
            series: &[mm(E1, "e1 = X~d1 − X1"), mm(E2, "e2 = X~d2 − X2")],
            axis: Scale::Linear,
            views: &[View::Full, View::After(0.5), View::SymLog(0.01)],
        },
        // PlotKind::Torque
        Info {
            name: "torque",
            title: "Joint torques τ applied",
            y_label: "τ (N m)",
            hint: "Torques at the joints after any saturation: the paper's gains ask for over 1000 N m in the first milliseconds.",
            series: &[col(Tau1, "τ1 joint 1"), col(Tau2, "τ2 joint 2")],
            axis: Scale::Linear,
            views: &[View::SymLog(1.0), View::Full, View::After(0.1)],
        },
        // PlotKind::Sliding
        Info {
            name: "sliding",
            title: "Sliding variable |S_q| and Lyapunov V (34), log scale",
            y_label: "|S_q| (rad/s), V (J)",
            hint: "The sliding variable S_q and the Lyapunov function V (34) should fall by orders of magnitude.",
            series: &[
                magnitude(S1, "|S_q1| (rad/s)"),
                magnitude(S2, "|S_q2| (rad/s)"),
                col(V, "V = ½ S_qᵀ M̂ S_q (J)"),
            ],
            axis: Scale::Log,
            views: &[View::Full],
        },
        // PlotKind::Eta
        Info {
            name: "eta",
            title: "Uncertainty bound η",
            y_label: "η (N m)",
            hint: "η bounds the unstructured uncertainty: fixed for the robust controller, estimated online by the adaptive one.",
            series: &[Series {
                label: Label::ByController {
                    robust: "η (fixed, robust)",
                    adaptive: "η̂ = W1ᵀ φ̂ (adaptive)",
                },
                ..col(Eta, "η")
            }],
            axis: Scale::Linear,
            views: &[View::Full],
        },
        // PlotKind::Terms1
        Info {
            name: "terms1",
            title: "terms of (47), joint 1: τ1 = W p̂ + Jᵀ Fe + γ M̂ S_q + u + u_r",
            y_label: "N m",
            hint: "The anatomy of (47): each term's torque at joint 1. Switch terms off under \"The terms of (47)\" and watch the others take over.",
            series: terms!(Tm1, Tf1, Tg1, U1, Ur1),
            axis: Scale::Linear,
            views: TERM_VIEWS,
        },
        // PlotKind::Terms2
        Info {
            name: "terms2",
            title: "terms of (47), joint 2: τ2 = W p̂ + Jᵀ Fe + γ M̂ S_q + u + u_r",
            y_label: "N m",
            hint: "The same five terms at joint 2 (the elbow).",
            series: terms!(Tm2, Tf2, Tg2, U2, Ur2),
            axis: Scale::Linear,
            views: TERM_VIEWS,
        },
    ]
};

fn info(kind: PlotKind) -> &'static Info {
    &INFOS[kind as usize]
}

impl PlotKind {
    /// Every plot, in the page's order (X1 and the force first: they are what a slider moves).
    pub const ALL: [PlotKind; 10] = [
        PlotKind::X1,
        PlotKind::Force,
        PlotKind::Arm,
        PlotKind::X2,
        PlotKind::Error,
        PlotKind::Torque,
        PlotKind::Terms1,
        PlotKind::Terms2,
        PlotKind::Sliding,
        PlotKind::Eta,
    ];

    /// The plots of the hands-on mode, scrolling over the last seconds (the arm has a canvas
    /// of its own there).
    pub const LIVE: [PlotKind; 4] = [
        PlotKind::X1,
        PlotKind::Force,
        PlotKind::Terms1,
        PlotKind::Terms2,
    ];

    /// The canvas name, as in `canvas[data-plot="NAME"]`.
    pub fn name(self) -> &'static str {
        info(self).name
    }

    /// The plot of a canvas name.
    pub fn from_name(name: &str) -> Option<PlotKind> {
        PlotKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The caption drawn above the plot.
    pub fn title(self) -> &'static str {
        info(self).title
    }

    /// The y axis label, with its unit.
    pub fn y_label(self) -> &'static str {
        info(self).y_label
    }

    /// The series drawn from the run (empty for the arm, which draws the run's geometry).
    pub fn series(self) -> &'static [Series] {
        info(self).series
    }

    /// The series of the hands-on mode's scrolling plot: the force has both axes there (the
    /// hand pulls any way).
    pub fn live_series(self) -> &'static [Series] {
        const FORCE: &[Series] = &[col(Column::Fe1, "Fe1 (x)"), col(Column::Fe2, "Fe2 (y)")];
        // X1 last: it lies on X~d1 when tracking is good, and is what the hand moves.
        const X1: &[Series] = &[
            col(Column::Xd1, "Xd1 held"),
            col(Column::Xt1, "X~d1 modified (15)"),
            col(Column::X1, "X1 measured"),
        ];
        match self {
            PlotKind::Force => FORCE,
            PlotKind::X1 => X1,
            _ => self.series(),
        }
    }

    /// The series of this plot for a run of `p`: the terms plots show the classical law's three
    /// terms (their sum is τ, docs/model.md §19) under `controller.kind = "classical"`, the five
    /// of (47) otherwise; every other plot its own.
    pub fn series_for(self, p: &Params) -> &'static [Series] {
        use Column::*;
        const CLASSICAL1: &[Series] = classical_terms!(Tk1, Tm1, Tn1);
        const CLASSICAL2: &[Series] = classical_terms!(Tk2, Tm2, Tn2);
        match (self, p.controller.kind) {
            (PlotKind::Terms1, ControllerKind::Classical) => CLASSICAL1,
            (PlotKind::Terms2, ControllerKind::Classical) => CLASSICAL2,
            _ => self.series(),
        }
    }

    /// The caption of this plot for a run of `p` (the terms plots name the law whose terms they
    /// draw, [`PlotKind::series_for`]).
    pub fn title_for(self, p: &Params) -> &'static str {
        match (self, p.controller.kind) {
            (PlotKind::Terms1, ControllerKind::Classical) => {
                "terms of the classical law (§19), joint 1: τ1 = τ_K + τ_model + τ_null"
            }
            (PlotKind::Terms2, ControllerKind::Classical) => {
                "terms of the classical law (§19), joint 2: τ2 = τ_K + τ_model + τ_null"
            }
            _ => self.title(),
        }
    }

    /// The text under the hands-on mode's scrolling plot.
    pub fn live_hint(self) -> &'static str {
        match self {
            PlotKind::Force => "Fe is the force the arm exerts (docs/model.md §14): pull it to the right and Fe1 goes negative.",
            PlotKind::X1 => "The last 5 s: X1 follows X~d1 = Xd1 − y, and the filter (14) moves X~d1 as you pull.",
            _ => "The last 5 s of the live loop: watch which term answers your pull.",
        }
    }

    /// The caption of the hands-on mode's scrolling plot.
    pub fn live_title(self) -> &'static str {
        match self {
            PlotKind::Force => "Force Fe on the end effector: the wall and your hand",
            PlotKind::X1 => "X1: end-effector x, held Xd1 and modified X~d1",
            _ => self.title(),
        }
    }

    /// The plot's own y scale.
    pub fn axis(self) -> Scale {
        info(self).axis
    }

    /// The views offered (the first is the default); one view means no choice.
    pub fn views(self) -> &'static [View] {
        info(self).views
    }

    /// The default view.
    pub fn default_view(self) -> View {
        self.views().first().copied().unwrap_or(View::Full)
    }

    /// The view of a short name ([`View::name`]), if this plot offers it.
    pub fn view_named(self, name: &str) -> Option<View> {
        self.views().iter().copied().find(|v| v.name() == name)
    }

    /// The text under the plot, for a run with these parameters.
    pub fn hint(self, p: &Params) -> &'static str {
        match self {
            PlotKind::Force if !p.wall.enabled => {
                "Free space: no wall, so no contact force (Fe1 = 0). Switch the wall on under Environment, or pick paper-3 or paper-4."
            }
            _ => info(self).hint,
        }
    }

    /// The horizontal reference lines of this plot for a run.
    pub fn levels(self, run: &Run) -> Vec<Level> {
        self.levels_of(&run.params)
    }

    /// The horizontal reference lines of this plot for a run of these parameters.
    pub fn levels_of(self, p: &Params) -> Vec<Level> {
        let mut out = Vec::new();
        match self {
            PlotKind::X1 if p.wall.enabled => out.push(Level {
                label: format!("wall x_w = {} m", p.wall.position),
                color: palette::LIMIT,
                value: p.wall.position,
            }),
            PlotKind::Force => {
                if let Some(f) = desired_force(p) {
                    out.push(Level {
                        label: format!("desired {f} N"),
                        color: palette::DESIRED,
                        value: f,
                    });
                }
                if let Some(f) = analytic_steady_force(p) {
                    out.push(Level {
                        label: format!("analytic steady state {f:.3} N"),
                        color: palette::ANALYTIC,
                        value: f,
                    });
                }
            }
            PlotKind::Torque => {
                if let Some(l) = p.controller.torque_limit {
                    out.push(Level {
                        label: format!("±τ_max = {l} N m"),
                        color: palette::LIMIT,
                        value: l,
                    });
                    out.push(Level {
                        label: String::new(),
                        color: palette::LIMIT,
                        value: -l,
                    });
                }
            }
            _ => {}
        }
        out
    }
}

/// The desired force shown on the force plot: the force reference when one is set, else the
/// paper's desired force for the contact scenarios (5 N) when the wall is there.
pub fn desired_force(p: &Params) -> Option<f64> {
    if p.impedance.force_reference != 0.0 {
        Some(p.impedance.force_reference)
    } else if p.wall.enabled {
        paper::reported(p.scenario).desired_force_n
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::Scenario;

    #[test]
    fn names_are_unique_and_round_trip() {
        for k in PlotKind::ALL {
            assert_eq!(PlotKind::from_name(k.name()), Some(k));
            assert!(!k.title().is_empty() && !k.y_label().is_empty());
            assert!(!k.views().is_empty());
            for v in k.views() {
                assert_eq!(k.view_named(v.name()), Some(*v));
            }
        }
        let mut names: Vec<_> = PlotKind::ALL.iter().map(|k| k.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), PlotKind::ALL.len());
        assert_eq!(PlotKind::from_name("nope"), None);
    }

    #[test]
    fn the_table_is_in_the_order_of_the_variants() {
        use PlotKind::*;
        let names = [
            (X1, "x1"),
            (Force, "force"),
            (Arm, "arm"),
            (X2, "x2"),
            (Error, "error"),
            (Torque, "torque"),
            (Terms1, "terms1"),
            (Terms2, "terms2"),
            (Sliding, "sliding"),
            (Eta, "eta"),
        ];
        for (k, n) in names {
            assert_eq!(k.name(), n);
        }
        assert_eq!(Torque.axis(), Scale::Linear);
        assert_eq!(Sliding.axis(), Scale::Log);
        assert_eq!(Error.series()[0].column, Column::E1);
    }

    #[test]
    fn the_first_two_plots_are_x1_and_the_force() {
        assert_eq!(&PlotKind::ALL[..2], &[PlotKind::X1, PlotKind::Force]);
    }

    #[test]
    fn force_note_and_desired_force_follow_the_wall() {
        let free = Params::preset(Scenario::Paper1);
        let wall = Params::preset(Scenario::Paper3);
        assert!(PlotKind::Force.hint(&free).starts_with("Free space"));
        assert!(PlotKind::Force.hint(&wall).contains("5 N"));
        assert_eq!(desired_force(&free), None);
        assert_eq!(desired_force(&wall), Some(5.0));
        let mut off = wall.clone();
        off.wall.enabled = false;
        assert_eq!(desired_force(&off), None);
    }

    #[test]
    fn eta_label_follows_the_controller() {
        let s = PlotKind::Eta.series()[0];
        assert!(s
            .label
            .text(&Params::preset(Scenario::Paper1))
            .contains("robust"));
        assert!(s
            .label
            .text(&Params::preset(Scenario::Paper2))
            .contains("adaptive"));
    }
}
