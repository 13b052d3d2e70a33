//! A URDF arm's plots (pure: data for [`impedance_plot`], tested natively): the counterparts of
//! the planar arm's plots for n joints and three task axes (docs/model.md §18), read from the
//! run's columns ([`ArmRun::series`]).

use impedance_core::arm::task::vee_skew;
use impedance_core::arm::ArmRun;
use impedance_core::multibody::{Data, Model};
use impedance_core::palette::{self, Rgb};
use impedance_plot::{Chart, Line};

use std::ops::Range;

use crate::plot::downsample::min_max;
use crate::plot::spec::{live_span, partition};

/// One plot of a URDF arm's run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArmPlot {
    /// x1 and its target xd1.
    X,
    /// x2 and xd2.
    Y,
    /// x3 and xd3.
    Z,
    /// |e_o|, the orientation error.
    Orientation,
    /// Fe per axis and its norm.
    Force,
    /// tau_i against the effort limits.
    Torques,
    /// |S_q| and V of (34).
    Lyapunov,
    /// eta (or eta^).
    Eta,
    /// The terms of (47), each as its norm over the joints.
    Terms,
}

/// The terms plot's title under the classical law (docs/model.md §19).
pub const CLASSICAL_TERMS_TITLE: &str = "Terms of the classical law (§19), norm over joints";

/// The joints' colours, cycled.
const JOINTS: [Rgb; 7] = [
    palette::BLUE,
    palette::ORANGE,
    palette::GREEN,
    palette::RED,
    palette::PURPLE,
    palette::BROWN,
    palette::PINK,
];

impl ArmPlot {
    /// Every plot, in the page's order.
    pub const ALL: [ArmPlot; 9] = [
        ArmPlot::X,
        ArmPlot::Y,
        ArmPlot::Z,
        ArmPlot::Force,
        ArmPlot::Orientation,
        ArmPlot::Torques,
        ArmPlot::Lyapunov,
        ArmPlot::Eta,
        ArmPlot::Terms,
    ];

    /// Its name (`data-arm-plot`).
    pub fn name(self) -> &'static str {
        match self {
            ArmPlot::X => "x",
            ArmPlot::Y => "y",
            ArmPlot::Z => "z",
            ArmPlot::Orientation => "orientation",
            ArmPlot::Force => "force",
            ArmPlot::Torques => "torques",
            ArmPlot::Lyapunov => "lyapunov",
            ArmPlot::Eta => "eta",
            ArmPlot::Terms => "terms",
        }
    }

    /// Its title.
    pub fn title(self) -> &'static str {
        match self {
            ArmPlot::X => "Tool x against its targets",
            ArmPlot::Y => "Tool y against its targets",
            ArmPlot::Z => "Tool z against its targets",
            ArmPlot::Orientation => "Orientation error |e_o|",
            ArmPlot::Force => "Contact force Fe",
            ArmPlot::Torques => "Joint torques and effort limits",
            ArmPlot::Lyapunov => "|S_q| and V (34)",
            ArmPlot::Eta => "Robust gain η",
            ArmPlot::Terms => "Terms of (47), norm over joints",
        }
    }

    /// The plots the hands-on mode scrolls over the last seconds of the live loop: the tool
    /// against its targets on each axis, the force and the joint torques.
    pub const LIVE: [ArmPlot; 5] = [
        ArmPlot::X,
        ArmPlot::Y,
        ArmPlot::Z,
        ArmPlot::Force,
        ArmPlot::Torques,
    ];

    /// Its chart of `run`, at most `columns` points wide per line (a grey ghost under it).
    pub fn chart(self, run: &ArmRun, ghost: Option<&ArmRun>, columns: usize) -> Chart {
        self.chart_over(run, None, ghost, None, columns)
    }

    /// [`ArmPlot::chart`] with the run's arm `model`: the orientation plot adds the tool's turn
    /// away from the desired orientation ([`turn_mrad`]).
    pub fn chart_with(
        self,
        run: &ArmRun,
        model: &Model,
        ghost: Option<&ArmRun>,
        columns: usize,
    ) -> Chart {
        self.chart_over(run, Some(model), ghost, None, columns)
    }

    /// The hands-on mode's scrolling chart: the last `window` seconds of the live loop's samples
    /// `run` (up to its newest), over the span every scrolling plot shows
    /// ([`crate::plot::spec::live_span`]).
    pub fn live_chart(self, run: &ArmRun, window: f64, columns: usize) -> Chart {
        let now = match (run.col("t"), run.len()) {
            (Some(c), n) if n > 0 => run.row(n - 1)[c],
            _ => 0.0,
        };
        let span = live_span(now, window);
        let mut c = self.chart_over(run, None, None, Some(span), columns);
        c.x_range = Some(span);
        // Drawn every few frames: the series solid, as the planar arm's scrolling plots (a
        // dashed polyline is drawn dash by dash).
        for l in c.lines.iter_mut().filter(|l| l.points.len() > 2) {
            l.dashed = false;
        }
        c
    }

    /// Its chart of the samples of `run` within `span` (all of them when `None`).
    fn chart_over(
        self,
        run: &ArmRun,
        model: Option<&Model>,
        ghost: Option<&ArmRun>,
        span: Option<(f64, f64)>,
        columns: usize,
    ) -> Chart {
        let rows = rows_within(run, span);
        let col = |name: &str| column(run, name, rows.clone());
        let t = col("t");
        let (x0, x1) = span.unwrap_or((
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(1.0),
        ));
        let line = |label: &str, color: Rgb, ys: &[f64], dashed: bool| {
            let pts = min_max(&t, ys, x0, x1, columns);
            if dashed {
                Line::dashed(label, color, pts)
            } else {
                Line::solid(label, color, pts)
            }
        };
        let scaled = |name: &str, k: f64| -> Vec<f64> { col(name).iter().map(|v| v * k).collect() };
        let norms = |names: &[&str], k: f64| norms_within(run, names, k, rows.clone());
        let mut c = Chart::over_time(self.title(), "");
        match self {
            ArmPlot::X | ArmPlot::Y | ArmPlot::Z => {
                let i = match self {
                    ArmPlot::X => 1,
                    ArmPlot::Y => 2,
                    _ => 3,
                };
                let axis = ["x", "y", "z"][i - 1];
                c.y_label = format!("{axis} (mm)");
                c.lines.push(line(
                    &format!("X̃d ({axis}, (15))"),
                    palette::MODIFIED,
                    &scaled(&format!("xt{i}"), 1e3),
                    true,
                ));
                c.lines.push(line(
                    &format!("Xd ({axis})"),
                    palette::DESIRED,
                    &scaled(&format!("xd{i}"), 1e3),
                    true,
                ));
                c.lines.push(line(
                    &format!("X ({axis})"),
                    palette::MEASURED,
                    &scaled(&format!("x{i}"), 1e3),
                    false,
                ));
                if let Some(g) = ghost {
                    let gt = g.series("t");
                    let gy: Vec<f64> = g.series(&format!("x{i}")).iter().map(|v| v * 1e3).collect();
                    let pts = min_max(
                        &gt,
                        &gy,
                        gt.first().copied().unwrap_or(0.0),
                        gt.last().copied().unwrap_or(1.0),
                        columns,
                    );
                    c.lines
                        .insert(0, Line::solid("pinned", palette::GHOST, pts).alpha(0.6));
                }
            }
            ArmPlot::Orientation => {
                c.y_label = "|e_o| (mrad)".into();
                let n = norms(&["eo1", "eo2", "eo3"], 1e3);
                c.lines
                    .push(line("|e_o| = |sin θ k|", palette::MEASURED, &n, false));
                if let Some(m) = model {
                    let turn = turn_mrad(run, m, rows.clone());
                    c.lines
                        .push(line("turn from R_d", palette::SECOND, &turn, true));
                }
            }
            ArmPlot::Force => {
                c.y_label = "Fe (N)".into();
                for (i, color) in [palette::BLUE, palette::ORANGE, palette::GREEN]
                    .into_iter()
                    .enumerate()
                {
                    let name = format!("fe{}", i + 1);
                    c.lines.push(line(
                        &format!("Fe {}", ["x", "y", "z"][i]),
                        color,
                        &col(&name),
                        false,
                    ));
                }
                c.lines.push(line(
                    "|Fe|",
                    palette::INK,
                    &norms(&["fe1", "fe2", "fe3"], 1.0),
                    true,
                ));
            }
            ArmPlot::Torques => {
                c.y_label = "τ (N m)".into();
                for j in 0..run.n {
                    let color = JOINTS[j % JOINTS.len()];
                    c.lines.push(line(
                        &format!("τ{}", j + 1),
                        color,
                        &col(&format!("tau{}", j + 1)),
                        false,
                    ));
                }
                // The limits far beyond the torques would flatten them: the torques set the range.
                let peak =
                    (1..=run.n)
                        .flat_map(|j| col(&format!("tau{j}")))
                        .fold(
                            0.0f64,
                            |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
                        );
                let lim = run
                    .limits
                    .iter()
                    .flatten()
                    .fold(f64::INFINITY, |m, l| m.min(*l));
                let top = (peak * 1.15).max(1e-3).min(lim.max(peak) * 1.05);
                c.y_range = Some((-top, top));
                // Only the limits inside the range: plotters clamps a line outside it to the
                // plot's edge, where it would read as a limit of about `top` N m.
                let mut label = "effort limits";
                for (j, lim) in run.limits.iter().enumerate() {
                    if let Some(l) = lim.filter(|l| *l <= top) {
                        let color = JOINTS[j % JOINTS.len()];
                        c.lines.push(
                            Line::dashed(label, color, vec![(x0, l), (x1, l)])
                                .width(1.0)
                                .alpha(0.6),
                        );
                        c.lines.push(
                            Line::dashed("", color, vec![(x0, -l), (x1, -l)])
                                .width(1.0)
                                .alpha(0.6),
                        );
                        label = "";
                    }
                }
            }
            ArmPlot::Lyapunov => {
                c.y_label = "|S_q| (rad/s), V".into();
                let s: Vec<String> = (1..=run.n).map(|j| format!("s{j}")).collect();
                let names: Vec<&str> = s.iter().map(String::as_str).collect();
                c.lines
                    .push(line("|S_q|", palette::MEASURED, &norms(&names, 1.0), false));
                c.lines.push(line("V", palette::SECOND, &col("v"), false));
                c.scale = impedance_plot::Scale::SymLog(1e-3);
            }
            ArmPlot::Eta => {
                c.y_label = "η (N m)".into();
                c.lines
                    .push(line("η", palette::MEASURED, &col("eta"), false));
            }
            ArmPlot::Terms => {
                c.y_label = "|term| (N m)".into();
                // The classical law's run records its three terms in place of (47)'s five
                // (docs/model.md §19, `tk` being its alone).
                let classical = run.col("tk1").is_some();
                let terms: &[(&str, &str, Rgb)] = if classical {
                    c.title = CLASSICAL_TERMS_TITLE.into();
                    &[
                        ("tm", "Ĉ q̇ + Ĝ (model)", palette::BLUE),
                        ("tk", "Jᵀ F (spring, damper)", palette::ORANGE),
                        ("tn", "null space", palette::GREEN),
                    ]
                } else {
                    &[
                        ("tm", "W p̂ (model)", palette::BLUE),
                        ("tf", "force map", palette::ORANGE),
                        ("tg", "γ M̂ S_q", palette::GREEN),
                        ("u", "u (robust)", palette::RED),
                        ("ur", "u_r", palette::PURPLE),
                    ]
                };
                for &(p, label, color) in terms {
                    let s: Vec<String> = (1..=run.n).map(|j| format!("{p}{j}")).collect();
                    let names: Vec<&str> = s.iter().map(String::as_str).collect();
                    c.lines.push(line(label, color, &norms(&names, 1.0), false));
                }
            }
        }
        c
    }
}

/// The tool's turn away from the desired orientation at every sample, mrad: `|vee(E - E^T)/2|`
/// with `E = R_d R^T` (the measure of `e_o`, docs/model.md §18.6), `R_d` the tool's rotation at
/// the first sample (the start's, held). `e_o` is the error from the modified target `R̃_d`,
/// which (47) keeps small while the rotational filter lets the target yield to a torque: this is
/// where `impedance.rot_*` shows (at rest `T / K_o`). Over the samples `rows` only (the
/// chart's window: the forward kinematics of row 0 and of those rows, not of the whole run).
/// Empty when a sample's `q` is missing.
pub fn turn_mrad(run: &ArmRun, model: &Model, rows: std::ops::Range<usize>) -> Vec<f64> {
    let cols: Vec<usize> = (1..=run.n)
        .filter_map(|j| run.col(&format!("q{j}")))
        .collect();
    if cols.len() != run.n || run.is_empty() {
        return Vec::new();
    }
    let mut data = Data::new(model);
    let mut q = vec![0.0; run.n];
    let mut rotation = |i: usize| {
        let row = run.row(i);
        for (slot, &c) in q.iter_mut().zip(&cols) {
            *slot = row[c];
        }
        model.forward(&mut data, &q).ok().map(|()| data.tool.e)
    };
    let Some(r_d) = rotation(0) else {
        return Vec::new();
    };
    let rows = rows.start.min(run.len())..rows.end.min(run.len());
    let mut out = Vec::with_capacity(rows.len());
    for i in rows {
        let Some(r) = rotation(i) else {
            return Vec::new();
        };
        out.push(vee_skew(&(r_d * r.transpose())).norm() * 1e3);
    }
    out
}

/// The rows of `run` whose time lies within `span` (every row when `None`).
fn rows_within(run: &ArmRun, span: Option<(f64, f64)>) -> Range<usize> {
    let (Some((t0, t1)), Some(c)) = (span, run.col("t")) else {
        return 0..run.len();
    };
    let t = |i: usize| run.row(i)[c];
    let first = partition(run.len(), |i| t(i) < t0);
    let last = partition(run.len(), |i| t(i) <= t1);
    first..last.max(first)
}

/// One column's values over `rows` (none for a column the run has not).
fn column(run: &ArmRun, name: &str, rows: Range<usize>) -> Vec<f64> {
    match run.col(name) {
        Some(c) => rows.map(|i| run.row(i)[c]).collect(),
        None => Vec::new(),
    }
}

/// The Euclidean norm of columns `names` at every sample, times `k`.
pub fn norms(run: &ArmRun, names: &[&str], k: f64) -> Vec<f64> {
    norms_within(run, names, k, 0..run.len())
}

/// [`norms`] over `rows`.
fn norms_within(run: &ArmRun, names: &[&str], k: f64, rows: Range<usize>) -> Vec<f64> {
    let cols: Vec<usize> = names.iter().filter_map(|n| run.col(n)).collect();
    rows.map(|i| {
        let r = run.row(i);
        cols.iter().map(|&c| r[c] * r[c]).sum::<f64>().sqrt() * k
    })
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::arm::{simulate_arm, ArmParams};

    #[test]
    fn every_plot_has_lines_from_the_run() {
        let mut p = ArmParams::preset("panda-free").unwrap();
        p.sim.duration = 0.05;
        let run = simulate_arm(&p, None).unwrap();
        for k in ArmPlot::ALL {
            let c = k.chart(&run, Some(&run), 200);
            assert!(!c.lines.is_empty(), "{k:?}");
            assert!(
                c.lines
                    .iter()
                    .all(|l| l.points.iter().all(|p| p.0.is_finite())),
                "{k:?}"
            );
        }
        let tau = ArmPlot::Torques.chart(&run, None, 200);
        // Seven torques and the two lines of each effort limit inside the range, none outside
        // (plotters would clamp it to the edge), the legend's entry on the first.
        let (_, top) = tau.y_range.unwrap();
        let inside: Vec<f64> = run
            .limits
            .iter()
            .flatten()
            .copied()
            .filter(|l| *l <= top)
            .collect();
        let limits: Vec<_> = tau.lines.iter().filter(|l| l.dashed).collect();
        assert_eq!(tau.lines.len(), 7 + limits.len());
        let mut levels: Vec<f64> = limits.iter().map(|l| l.points[0].1).collect();
        levels.sort_by(f64::total_cmp);
        let mut want: Vec<f64> = inside.iter().flat_map(|l| [*l, -*l]).collect();
        want.sort_by(f64::total_cmp);
        assert_eq!(levels, want);
        assert_eq!(limits[0].label, "effort limits");
        assert!(limits[1..].iter().all(|l| l.label.is_empty()));
        // The Panda's wrist limits (12 N m) are inside, its 87 N m ones far outside.
        assert!(!inside.is_empty() && inside.len() < run.limits.iter().flatten().count());
        let z = ArmPlot::Z.chart(&run, None, 200);
        let last = z.lines[2].points.last().unwrap().1;
        assert!((last - run.series("x3").last().unwrap() * 1e3).abs() < 1e-9);
    }

    #[test]
    fn the_classical_law_s_terms_are_its_three_norms() {
        let mut p = ArmParams::preset("panda-free").unwrap();
        p.sim.duration = 0.05;
        p.controller.kind = impedance_core::params::ControllerKind::Classical;
        let run = simulate_arm(&p, None).unwrap();
        let c = ArmPlot::Terms.chart(&run, None, 10_000);
        assert_eq!(c.title, CLASSICAL_TERMS_TITLE);
        let labels: Vec<&str> = c.lines.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(
            labels,
            ["Ĉ q̇ + Ĝ (model)", "Jᵀ F (spring, damper)", "null space"]
        );
        // Each line is the norm over the joints of its columns (the last sample, not downsampled
        // away at 10,000 columns for 51 samples).
        for (line, prefix) in c.lines.iter().zip(["tm", "tk", "tn"]) {
            let s: Vec<String> = (1..=7).map(|j| format!("{prefix}{j}")).collect();
            let names: Vec<&str> = s.iter().map(String::as_str).collect();
            let want = *norms(&run, &names, 1.0).last().unwrap();
            let got = line.points.last().unwrap().1;
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1.0),
                "{prefix}: {got} {want}"
            );
        }
        assert!(
            c.lines[1].points.iter().any(|p| p.1 > 0.0),
            "the spring acts"
        );
        p.controller.kind = impedance_core::params::ControllerKind::Robust;
        let robust = ArmPlot::Terms.chart(&simulate_arm(&p, None).unwrap(), None, 200);
        assert_eq!(robust.lines.len(), 5);
        assert_eq!(robust.title, ArmPlot::Terms.title());
    }

    #[test]
    fn the_turn_from_r_d_follows_the_rotational_stiffness() {
        // A torque about z held for 2 s of 3: at rest the filter turns the target by T / K_o,
        // and (47) keeps the tool on it (docs/model.md §18.6).
        let turn_at = |k: f64| {
            let mut p = ArmParams::preset("panda-free").unwrap();
            p.trajectory.amplitude = [0.0; 3];
            p.sim.duration = 2.0;
            p.push.torque = [0.0, 0.0, 0.5];
            p.push.start = 0.0;
            p.push.duration = 2.0;
            p.impedance.rot_stiffness = [k; 3];
            p.impedance.rot_damping = [2.0 * (0.1f64 * k).sqrt() * 3.0; 3];
            let lp = crate::robot::loop_of(&p, None).unwrap();
            let run = simulate_arm(&p, None).unwrap();
            let turn = turn_mrad(&run, lp.model(), 0..run.len());
            assert_eq!(turn.len(), run.len());
            assert_eq!(turn[0], 0.0);
            // A window is the whole run's values there, from the same R_d (row 0's).
            let n = run.len();
            assert_eq!(turn_mrad(&run, lp.model(), n / 2..n), turn[n / 2..]);
            let c = ArmPlot::Orientation.chart_with(&run, lp.model(), None, 100);
            assert_eq!(c.lines.len(), 2);
            *turn.last().unwrap()
        };
        let (soft, stiff) = (turn_at(10.0), turn_at(40.0));
        // sin(0.05 rad) = 49.98 mrad and sin(0.0125) = 12.5 mrad, within the settling left.
        assert!((soft - 50.0).abs() < 3.0, "{soft}");
        assert!((stiff - 12.5).abs() < 1.0, "{stiff}");
    }

    #[test]
    fn norms_are_over_the_named_columns() {
        let mut p = ArmParams::preset("panda-free").unwrap();
        p.sim.duration = 0.01;
        let run = simulate_arm(&p, None).unwrap();
        let n = norms(&run, &["x1", "x2", "x3"], 1.0);
        let r = run.row(0);
        let (a, b, c) = (
            r[run.col("x1").unwrap()],
            r[run.col("x2").unwrap()],
            r[run.col("x3").unwrap()],
        );
        assert!((n[0] - (a * a + b * b + c * c).sqrt()).abs() < 1e-15);
    }
}
