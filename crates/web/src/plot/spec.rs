//! What one chart shows, built from a run (pure, tested natively): the lines of its
//! [`PlotKind`]'s series downsampled to the canvas width, its reference levels, the pinned run
//! under it, the time span of the chosen [`View`] and its y axis.

use impedance_core::palette::{self, Rgb};
use impedance_core::Run;

use super::downsample::min_max_by;
use super::kind::{Axis, PlotKind, View};

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Points `(t, y)`, already downsampled and mapped to the axis (see [`Axis::forward`]).
    pub points: Vec<(f64, f64)>,
    /// Dashed (reference levels).
    pub dashed: bool,
}

/// Everything one chart shows.
#[derive(Clone, Debug)]
pub struct ChartSpec {
    /// Caption.
    pub title: String,
    /// Y axis description with its unit.
    pub y_label: &'static str,
    /// The time span, s.
    pub t_range: (f64, f64),
    /// The y axis.
    pub axis: Axis,
    /// The current run's series and levels.
    pub lines: Vec<Line>,
    /// The pinned run's series (drawn under, in grey).
    pub ghost: Vec<Line>,
}

impl Axis {
    /// Maps a value onto the axis' drawing coordinate (the symmetric log's transform; the
    /// others draw values as they are).
    pub fn forward(self, y: f64) -> f64 {
        match self {
            Axis::SymLog(c) => y.signum() * (1.0 + y.abs() / c).log10(),
            _ => y,
        }
    }

    /// The inverse of [`Axis::forward`], for tick labels.
    pub fn inverse(self, v: f64) -> f64 {
        match self {
            Axis::SymLog(c) => v.signum() * c * (10f64.powf(v.abs()) - 1.0),
            _ => v,
        }
    }
}

/// The axis and time span of a view of a plot over a run lasting `t_max`.
pub fn view_frame(kind: PlotKind, view: View, t_max: f64) -> (Axis, (f64, f64)) {
    match view {
        View::Full => (kind.axis(), (0.0, t_max)),
        View::After(t) => (kind.axis(), (t.min(t_max * 0.5), t_max)),
        View::SymLog(c) => (Axis::SymLog(c), (0.0, t_max)),
    }
}

/// The samples of `run` in `[t0, t1]` of one value, downsampled to `columns` pixel columns and
/// mapped onto `axis` (see [`Axis::forward`]).
fn series(
    run: &Run,
    value: impl Fn(&impedance_core::Sample) -> f64,
    span: (f64, f64),
    axis: Axis,
    columns: usize,
) -> Vec<(f64, f64)> {
    let s = &run.samples;
    series_by(s.len(), |i| &s[i], value, span, axis, columns)
}

/// The same over any `n` samples in time order, read by index (a run's, or the hands-on
/// window's ring).
fn series_by<'a>(
    n: usize,
    at: impl Fn(usize) -> &'a impedance_core::Sample,
    value: impl Fn(&impedance_core::Sample) -> f64,
    (t0, t1): (f64, f64),
    axis: Axis,
    columns: usize,
) -> Vec<(f64, f64)> {
    let first = partition(n, |i| at(i).t < t0);
    let last = partition(n, |i| at(i).t <= t1);
    let len = last.saturating_sub(first);
    let mut out = min_max_by(
        len,
        |i| at(first + i).t,
        |i| value(at(first + i)),
        t0,
        t1,
        columns,
    );
    // The axis' map is increasing: the extremes of each column stay the extremes, so only the
    // kept points need mapping.
    if axis != Axis::Linear {
        for p in &mut out {
            p.1 = axis.forward(p.1);
        }
    }
    out
}

/// The first index in `0..n` for which `pred` is false (`pred` true then false along the
/// indices).
fn partition(n: usize, pred: impl Fn(usize) -> bool) -> usize {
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

/// The hands-on mode's scrolling chart of `kind`: the last `window` seconds of `ring` (up to
/// its newest sample), with the levels of the live parameters `p`.
pub fn live_chart(
    kind: PlotKind,
    ring: &crate::ring::Ring,
    p: &impedance_core::Params,
    window: f64,
    view: View,
    columns: usize,
) -> ChartSpec {
    let now = ring.last().map_or(0.0, |s| s.t);
    let span = ((now - window).max(0.0), now.max(window));
    let (axis, _) = view_frame(kind, view, window);
    let axis = match view {
        View::After(_) => kind.axis(),
        _ => axis,
    };
    let (a, b) = ring.slices();
    let n = a.len() + b.len();
    let at = |i: usize| if i < a.len() { &a[i] } else { &b[i - a.len()] };
    let mut lines: Vec<Line> = kind
        .live_series()
        .iter()
        .map(|s| Line {
            label: s.label.text(p).to_string(),
            color: s.color(),
            points: series_by(n, at, |x| s.value(x), span, axis, columns),
            dashed: false,
        })
        .collect();
    lines.extend(level_lines(kind.levels_of(p), span, axis));
    ChartSpec {
        title: symlog_title(kind.live_title(), kind, axis)
            .unwrap_or_else(|| kind.live_title().to_string()),
        y_label: kind.y_label(),
        t_range: span,
        axis,
        lines,
        ghost: Vec::new(),
    }
}

/// The dashed lines of reference levels across the time span.
fn level_lines(
    levels: Vec<super::kind::Level>,
    span: (f64, f64),
    axis: Axis,
) -> impl Iterator<Item = Line> {
    levels.into_iter().map(move |l| Line {
        label: l.label,
        color: l.color,
        points: vec![
            (span.0, axis.forward(l.value)),
            (span.1, axis.forward(l.value)),
        ],
        dashed: true,
    })
}

/// The caption of a view on a symmetric log axis the plot does not have of its own.
fn symlog_title(base: &str, kind: PlotKind, axis: Axis) -> Option<String> {
    match axis {
        Axis::SymLog(c) if kind.axis() != axis => {
            Some(format!("{base}, symmetric log (linear within ±{c})"))
        }
        _ => None,
    }
}

/// Builds the chart `kind` of `run` in `view`, with the pinned run `ghost` under it,
/// downsampled to `columns` pixel columns.
pub fn chart(
    kind: PlotKind,
    run: &Run,
    ghost: Option<&Run>,
    view: View,
    columns: usize,
) -> ChartSpec {
    let p = &run.params;
    let t_max = ghost.map_or(p.sim.duration, |g| {
        g.params.sim.duration.max(p.sim.duration)
    });
    let (axis, span) = view_frame(kind, view, t_max);
    let mut lines: Vec<Line> = kind
        .series()
        .iter()
        .map(|s| Line {
            label: s.label.text(p).to_string(),
            color: s.color(),
            points: series(run, |x| s.value(x), span, axis, columns),
            dashed: false,
        })
        .collect();
    lines.extend(level_lines(kind.levels(run), span, axis));
    let ghost = ghost
        .map(|g| {
            kind.series()
                .iter()
                .enumerate()
                .map(|(i, s)| Line {
                    label: if i == 0 {
                        "pinned run (ghost)".into()
                    } else {
                        String::new()
                    },
                    color: palette::GHOST,
                    points: series(g, |x| s.value(x), span, axis, columns),
                    dashed: false,
                })
                .collect()
        })
        .unwrap_or_default();
    let title = match symlog_title(kind.title(), kind, axis) {
        Some(t) => t,
        None if span.0 > 0.0 => format!("{}, from t = {} s", kind.title(), span.0),
        None => kind.title().to_string(),
    };
    ChartSpec {
        title,
        y_label: kind.y_label(),
        t_range: span,
        axis,
        lines,
        ghost,
    }
}

/// The y range of a chart, in drawing coordinates: every point of every line, padded;
/// positive for a log axis.
pub fn y_range(spec: &ChartSpec) -> (f64, f64) {
    let log = spec.axis == Axis::Log;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for l in spec.lines.iter().chain(spec.ghost.iter()) {
        for &(_, y) in &l.points {
            if !y.is_finite() || (log && y <= 0.0) {
                continue;
            }
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if log {
        if !lo.is_finite() {
            return (1e-6, 1.0);
        }
        let lo = lo.max(hi * 1e-12);
        return (lo / 2.0, hi * 2.0);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let d = hi.abs().max(1.0) * 0.1;
        return (lo - d, hi + d);
    }
    let pad = (hi - lo) * 0.06;
    (lo - pad, hi + pad)
}

/// The tick positions of a symmetric log axis over `[lo, hi]` (drawing coordinates): zero and
/// the threshold `c` times 10, 100, 1000, ... on each side that fall inside (`±c` itself would
/// crowd zero's label).
pub fn symlog_ticks(c: f64, (lo, hi): (f64, f64)) -> Vec<f64> {
    let axis = Axis::SymLog(c);
    let mut out = Vec::new();
    let mut m = 10.0 * c;
    for _ in 0..12 {
        for v in [-m, m] {
            let f = axis.forward(v);
            if f >= lo && f <= hi {
                out.push(f);
            }
        }
        m *= 10.0;
    }
    if lo <= 0.0 && hi >= 0.0 {
        out.push(0.0);
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Tick label text: compact, without float noise.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    // Below 1e-12 is float noise of a tick near zero (e.g. -6e-17).
    if a < 1e-12 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    }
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

    fn lines(kind: PlotKind, run: &Run, view: View) -> ChartSpec {
        chart(kind, run, None, view, 400)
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
                assert!(!c.lines.is_empty(), "{kind:?}");
                assert!(!c.ghost.is_empty(), "{kind:?}");
                assert!(c.lines.iter().all(|l| l.points.len() <= 802), "{kind:?}");
                let (lo, hi) = y_range(&c);
                assert!(lo < hi, "{kind:?} {view:?}");
                if c.axis == Axis::Log {
                    assert!(lo > 0.0);
                }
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
    fn free_space_draws_no_desired_force_or_wall() {
        let run = short(Scenario::Paper1);
        let force = lines(PlotKind::Force, &run, View::Full);
        assert_eq!(force.lines.len(), 1, "only Fe1 in free space");
        let x1 = lines(PlotKind::X1, &run, View::Full);
        assert!(!x1.lines.iter().any(|l| l.label.starts_with("wall")));
    }

    #[test]
    fn after_the_transient_leaves_out_the_first_samples() {
        let run = short(Scenario::Paper1);
        let full = lines(PlotKind::Error, &run, View::Full);
        let after = lines(PlotKind::Error, &run, View::After(0.1));
        assert_eq!(after.t_range.0, 0.1);
        assert!(after.lines[0].points.iter().all(|&(t, _)| t >= 0.1));
        let (flo, fhi) = y_range(&full);
        let (alo, ahi) = y_range(&after);
        assert!(
            ahi - alo < (fhi - flo) / 10.0,
            "the start error dominated the full view"
        );
        assert!(after.title.contains("from t = 0.1 s"));
    }

    #[test]
    fn symmetric_log_maps_and_labels_both_signs() {
        let a = Axis::SymLog(1.0);
        for y in [-1234.5, -1.0, 0.0, 0.3, 99.0] {
            assert!((a.inverse(a.forward(y)) - y).abs() < 1e-9 * y.abs().max(1.0));
        }
        assert_eq!(a.forward(9.0), 1.0);
        let run = short(Scenario::Paper1);
        let t = lines(PlotKind::Torque, &run, View::SymLog(1.0));
        let (lo, hi) = y_range(&t);
        assert!(
            lo < 0.0 && hi > 2.0,
            "torques of over 100 N m both ways: {lo} {hi}"
        );
        let ticks = symlog_ticks(1.0, (lo, hi));
        assert!(ticks.contains(&0.0));
        let labels: Vec<String> = ticks.iter().map(|&v| tick(a.inverse(v))).collect();
        assert!(labels.contains(&"100".to_string()), "{labels:?}");
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(1e-7), "1e-7");
        assert_eq!(tick(-0.0000001), "-1e-7");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-6e-17), "0");
    }
}
