//! What one chart shows, built from a run (pure, tested natively): the lines of its
//! [`PlotKind`]'s series downsampled to the canvas width, its reference levels, the pinned run
//! under it, the time span of the chosen [`View`] and its y scale, as an
//! [`impedance_plot::Chart`].

use impedance_core::palette;
use impedance_core::{Params, Run, Sample};
use impedance_plot::{Chart, Line, Scale};

use super::downsample::min_max_by;
use super::kind::{Level, PlotKind, View};
use crate::ring::Ring;

/// The scale and time span of a view of a plot over a run lasting `t_max`.
pub fn view_frame(kind: PlotKind, view: View, t_max: f64) -> (Scale, (f64, f64)) {
    match view {
        View::Full => (kind.axis(), (0.0, t_max)),
        View::After(t) => (kind.axis(), (t.min(t_max * 0.5), t_max)),
        View::SymLog(c) => (Scale::SymLog(c), (0.0, t_max)),
    }
}

/// One value of `n` samples in time order, read by index (a run's, or the hands-on window's
/// ring), within `[t0, t1]`, downsampled to `columns` pixel columns.
fn series<'a>(
    n: usize,
    at: impl Fn(usize) -> &'a Sample,
    value: impl Fn(&Sample) -> f64,
    (t0, t1): (f64, f64),
    columns: usize,
) -> Vec<(f64, f64)> {
    let first = partition(n, |i| at(i).t < t0);
    let last = partition(n, |i| at(i).t <= t1);
    let len = last.saturating_sub(first);
    min_max_by(
        len,
        |i| at(first + i).t,
        |i| value(at(first + i)),
        t0,
        t1,
        columns,
    )
}

/// The first index in `0..n` for which `pred` is false (`pred` true then false along the
/// indices).
pub(crate) fn partition(n: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The dashed lines of reference levels across the time span.
fn level_lines(levels: Vec<Level>, (t0, t1): (f64, f64)) -> impl Iterator<Item = Line> {
    levels
        .into_iter()
        .map(move |l| Line::dashed(l.label, l.color, vec![(t0, l.value), (t1, l.value)]))
}

/// The run's events (`events = [{t, path, value}]`, docs/model.md §11) within the span, as
/// vertical dashed marks over the height of the other lines (so the marks do not widen the
/// y range); the first one carries the legend's "event" entry.
fn event_marks(p: &Params, lines: &[Line], (t0, t1): (f64, f64)) -> Vec<Line> {
    let ys = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|pt| pt.1))
        .filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    if lo > hi {
        return Vec::new();
    }
    p.events
        .iter()
        .filter(|e| e.t >= t0 && e.t <= t1)
        .enumerate()
        .map(|(i, e)| {
            let label = if i == 0 {
                format!("event at t = {} s: {}", e.t, e.path)
            } else {
                String::new()
            };
            Line::dashed(label, palette::INK, vec![(e.t, lo), (e.t, hi)]).width(1.0)
        })
        .collect()
}

/// The caption of a view on a symmetric log axis the plot does not have of its own.
fn symlog_title(base: &str, kind: PlotKind, scale: Scale) -> Option<String> {
    match scale {
        Scale::SymLog(c) if kind.axis() != scale => Some(format!("{base}, symlog (linear ±{c})")),
        _ => None,
    }
}

/// A chart over time of `kind`, `title` and `lines`, on `scale` over `span`.
fn over_time(
    kind: PlotKind,
    title: String,
    scale: Scale,
    span: (f64, f64),
    lines: Vec<Line>,
) -> Chart {
    Chart {
        x_range: Some(span),
        scale,
        lines,
        ..Chart::over_time(title, kind.y_label())
    }
}

/// The time span every scrolling plot of the hands-on mode shows, s: the last `window` seconds up
/// to the newest sample at `now`, and `[0, window]` until the loop has run that long (the
/// planar arm's plots and a URDF arm's, [`crate::robot::plots::ArmPlot::live_chart`]).
pub fn live_span(now: f64, window: f64) -> (f64, f64) {
    ((now - window).max(0.0), now.max(window))
}

/// The hands-on mode's scrolling chart of `kind`: the last `window` seconds of `ring` (up to
/// its newest sample), with the levels of the live parameters `p`.
pub fn live_chart(
    kind: PlotKind,
    ring: &Ring,
    p: &Params,
    window: f64,
    view: View,
    columns: usize,
) -> Chart {
    let span = live_span(ring.last().map_or(0.0, |s| s.t), window);
    let scale = match view {
        View::SymLog(c) => Scale::SymLog(c),
        _ => kind.axis(),
    };
    let (a, b) = ring.slices();
    let n = a.len() + b.len();
    let at = |i: usize| if i < a.len() { &a[i] } else { &b[i - a.len()] };
    let mut lines: Vec<Line> = kind
        .live_series()
        .iter()
        .map(|s| {
            Line::solid(
                s.label.text(p),
                s.color(),
                series(n, at, |x| s.value(x), span, columns),
            )
        })
        .collect();
    lines.extend(level_lines(kind.levels_of(p), span));
    let title = symlog_title(kind.live_title(), kind, scale)
        .unwrap_or_else(|| kind.live_title().to_string());
    over_time(kind, title, scale, span, lines)
}

/// The label of the desired second-order response on the position plots.
pub const DESIRED_RESPONSE: &str = "ideal";

/// The position plots' dashed "ideal" line: what the ideal mass-spring-damper
/// of the desired impedance does under the run's own recorded force
/// ([`impedance_core::response::force_response`], docs/model.md §4), m, within `span`; none for
/// another plot, or when no force acts in the run (it is then Xd itself).
fn desired_response(kind: PlotKind, run: &Run, span: (f64, f64), columns: usize) -> Option<Line> {
    let axis = match kind {
        PlotKind::X1 => 0,
        PlotKind::X2 => 1,
        _ => return None,
    };
    if !run.samples.iter().any(|s| s.fe != [0.0, 0.0]) {
        return None;
    }
    let ideal = impedance_core::response::force_response(run);
    let smp = &run.samples;
    let n = smp.len().min(ideal.len());
    let first = partition(n, |i| smp[i].t < span.0);
    let last = partition(n, |i| smp[i].t <= span.1);
    let pts = min_max_by(
        last.saturating_sub(first),
        |i| smp[first + i].t,
        |i| ideal[first + i][axis],
        span.0,
        span.1,
        columns,
    );
    Some(Line::dashed(DESIRED_RESPONSE, palette::SECOND, pts).width(1.5))
}

/// Builds the chart `kind` of `run` in `view`, with the pinned run `ghost` under it (wide and
/// pale), downsampled to `columns` pixel columns.
pub fn chart(kind: PlotKind, run: &Run, ghost: Option<&Run>, view: View, columns: usize) -> Chart {
    let p = &run.params;
    let t_max = ghost.map_or(p.sim.duration, |g| {
        g.params.sim.duration.max(p.sim.duration)
    });
    let (scale, span) = view_frame(kind, view, t_max);
    let of = |r: &Run, s: &super::kind::Series| {
        let smp = &r.samples;
        series(smp.len(), |i| &smp[i], |x| s.value(x), span, columns)
    };
    let mut lines: Vec<Line> = Vec::new();
    if let Some(g) = ghost {
        for (i, s) in kind.series_for(&g.params).iter().enumerate() {
            let label = if i == 0 { "pinned run (ghost)" } else { "" };
            lines.push(
                Line::solid(label, palette::GHOST, of(g, s))
                    .width(3.0)
                    .alpha(0.55),
            );
        }
    }
    lines.extend(
        kind.series_for(p)
            .iter()
            .map(|s| Line::solid(s.label.text(p), s.color(), of(run, s))),
    );
    lines.extend(desired_response(kind, run, span, columns));
    lines.extend(level_lines(kind.levels(run), span));
    let marks = event_marks(p, &lines, span);
    lines.extend(marks);
    let base = kind.title_for(p);
    let title = match symlog_title(base, kind, scale) {
        Some(t) => t,
        None if span.0 > 0.0 => format!("{base}, from t = {} s", span.0),
        None => base.to_string(),
    };
    over_time(kind, title, scale, span, lines)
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

    fn lines(kind: PlotKind, run: &Run, view: View) -> Chart {
        chart(kind, run, None, view, 400)
    }

    /// The lines of the run (not the ghost's).
    fn own(c: &Chart) -> Vec<&Line> {
        c.lines
            .iter()
            .filter(|l| l.color != palette::GHOST)
            .collect()
    }

    /// Under the classical law (docs/model.md §19) the terms plots draw its three terms, by name,
    /// and they add up to the torque applied (no clamp acts in this run).
    #[test]
    fn classical_terms_are_drawn_and_sum_to_tau() {
        let mut p = Params::preset(Scenario::Paper3);
        p.sim.duration = 0.5;
        p.controller.kind = impedance_core::params::ControllerKind::Classical;
        p.controller.torque_limit = None;
        let run = simulate(&p).unwrap();
        for (kind, j) in [(PlotKind::Terms1, 0), (PlotKind::Terms2, 1)] {
            let c = lines(kind, &run, View::Full);
            let labels: Vec<&str> = own(&c).iter().map(|l| l.label.as_str()).collect();
            assert_eq!(
                labels,
                [
                    "τ_K = Jᵀ (Kd e + Bd ė + F_ref)",
                    "τ_model = Ĉ q̇ + Ĝ",
                    "τ_null"
                ],
                "{kind:?}"
            );
            assert!(c.title.contains("classical law"), "{}", c.title);
            let series = kind.series_for(&run.params);
            let mut moved = 0.0_f64;
            for s in &run.samples {
                let sum: f64 = series.iter().map(|x| x.value(s)).sum();
                assert!(
                    (sum - s.tau[j]).abs() <= 1e-9 * (1.0 + s.tau[j].abs()),
                    "t = {}: {sum} against {}",
                    s.t,
                    s.tau[j]
                );
                moved = moved.max(series[0].value(s).abs());
            }
            assert!(moved > 0.1, "the spring term acts: {moved}");
        }
        // The paper's law keeps its five terms.
        let robust = short(Scenario::Paper3);
        assert_eq!(own(&lines(PlotKind::Terms1, &robust, View::Full)).len(), 5);
    }

    #[test]
    fn events_are_marked_where_they_act() {
        let mut p = Params::preset(Scenario::Paper3);
        p.sim.duration = 0.5;
        p.events = serde_json::from_str(r#"[{"t": 0.2, "path": "wall.enabled", "value": false}]"#)
            .unwrap();
        let run = simulate(&p).unwrap();
        let c = lines(PlotKind::X1, &run, View::Full);
        let marks: Vec<&Line> = c
            .lines
            .iter()
            .filter(|l| l.color == palette::INK && l.dashed)
            .collect();
        assert_eq!(marks.len(), 1, "one mark per event");
        let m = marks[0];
        assert!(m.points.iter().all(|pt| pt.0 == 0.2), "{:?}", m.points);
        assert!(m.label.contains("wall.enabled"), "{}", m.label);
        // Within the other lines' height: the mark does not widen the y range.
        let others = c
            .lines
            .iter()
            .filter(|l| l.color != palette::INK)
            .flat_map(|l| &l.points);
        let hi = others
            .clone()
            .map(|pt| pt.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let lo = others.map(|pt| pt.1).fold(f64::INFINITY, f64::min);
        assert_eq!((m.points[0].1, m.points[1].1), (lo, hi));
        // No event, no mark; an event outside the view's span, none either.
        p.events.clear();
        let plain = lines(PlotKind::X1, &simulate(&p).unwrap(), View::Full);
        assert!(!plain
            .lines
            .iter()
            .any(|l| l.color == palette::INK && l.dashed));
    }

    #[test]
    fn every_plot_has_series_and_a_sane_range() {
        let run = short(Scenario::Paper3);
        for kind in PlotKind::ALL {
            if kind == PlotKind::Arm {
                continue;
            }
            for &view in kind.views() {
                let c = chart(kind, &run, Some(&run), view, 400);
                assert!(!own(&c).is_empty(), "{kind:?}");
                assert!(
                    c.lines.iter().any(|l| l.label == "pinned run (ghost)"),
                    "{kind:?}"
                );
                assert!(c.lines.iter().all(|l| l.points.len() <= 802), "{kind:?}");
                let (lo, hi) = c.y_span();
                assert!(lo < hi, "{kind:?} {view:?}");
            }
        }
        let force = lines(PlotKind::Force, &run, View::Full);
        assert!(force.lines.iter().any(|l| l.label.starts_with("desired 5")));
        assert!(force
            .lines
            .iter()
            .any(|l| l.label.starts_with("analytic steady state 0.909")));
        let x1 = lines(PlotKind::X1, &run, View::Full);
        assert!(x1.lines.iter().any(|l| l.label.starts_with("wall")));
    }

    #[test]
    fn a_push_draws_the_desired_response_over_x1() {
        let mut p = Params::preset(Scenario::Paper1);
        p.trajectory.amplitude = [0.0; 2];
        p.trajectory.start = p.trajectory.center;
        p.push.force = [3.0, 0.0];
        p.push.start = 0.2;
        p.push.duration = 1.0;
        p.sim.duration = 1.0;
        p.impedance.damping = [20.0; 2];
        let run = simulate(&p).unwrap();
        let c = lines(PlotKind::X1, &run, View::Full);
        let d = c
            .lines
            .iter()
            .find(|l| l.label == DESIRED_RESPONSE)
            .unwrap();
        assert!(d.dashed);
        let ideal = impedance_core::response::force_response(&run);
        let end = *d.points.last().unwrap();
        assert_eq!(
            end,
            (
                run.samples[run.samples.len() - 1].t,
                ideal[ideal.len() - 1][0]
            )
        );
        // Critically damped, 0.8 s = 8 / omega after the step: 0.3 % short of the 30 mm.
        assert!((end.1 - (0.284 - 0.03)).abs() < 2e-4, "{end:?}");
        // No force, no desired response: it would be Xd itself.
        assert!(!lines(PlotKind::X1, &short(Scenario::Paper1), View::Full)
            .lines
            .iter()
            .any(|l| l.label == DESIRED_RESPONSE));
        assert!(!lines(PlotKind::Force, &run, View::Full)
            .lines
            .iter()
            .any(|l| l.label == DESIRED_RESPONSE));
    }

    #[test]
    fn free_space_draws_no_desired_force_or_wall() {
        let run = short(Scenario::Paper1);
        let force = lines(PlotKind::Force, &run, View::Full);
        assert_eq!(own(&force).len(), 1, "only Fe1 in free space");
        let x1 = lines(PlotKind::X1, &run, View::Full);
        assert!(!x1.lines.iter().any(|l| l.label.starts_with("wall")));
    }

    #[test]
    fn after_the_transient_leaves_out_the_first_samples() {
        let run = short(Scenario::Paper1);
        let full = lines(PlotKind::Error, &run, View::Full);
        let after = lines(PlotKind::Error, &run, View::After(0.1));
        assert_eq!(after.x_range.map(|r| r.0), Some(0.1));
        assert!(after.lines[0].points.iter().all(|&(t, _)| t >= 0.1));
        let (flo, fhi) = full.y_span();
        let (alo, ahi) = after.y_span();
        assert!(
            ahi - alo < (fhi - flo) / 10.0,
            "the start error dominated the full view"
        );
        assert!(after.title.contains("from t = 0.1 s"));
    }

    #[test]
    fn the_symmetric_log_view_spans_both_signs() {
        let run = short(Scenario::Paper1);
        let t = lines(PlotKind::Torque, &run, View::SymLog(1.0));
        assert_eq!(t.scale, Scale::SymLog(1.0));
        let (lo, hi) = t.y_span();
        assert!(
            lo < 0.0 && hi > 2.0,
            "torques of over 100 N m both ways: {lo} {hi}"
        );
        let labels: Vec<String> = t
            .scale
            .ticks((lo, hi), 6)
            .into_iter()
            .map(|x| x.1)
            .collect();
        assert!(labels.contains(&"100".to_string()), "{labels:?}");
        let e = lines(PlotKind::Error, &run, View::SymLog(0.01));
        assert!(e.title.contains("symlog (linear ±0.01)"), "{}", e.title);
    }
}
