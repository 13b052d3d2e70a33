//! `impedance-lab reproduce`: the paper's four simulations, REPORT.md, CSVs, metrics, PNG plots,
//! and the README's generated reproduction table.

use std::fs;
use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use impedance_core::palette;
use impedance_core::record::Column;
use impedance_core::{paper, simulate, Metrics, Params, Run, Scenario};
use plotters::prelude::{RGBColor, SeriesLabelPosition, BLACK};

use crate::plot::{figure, rgb, Panel, Scale, Series};
use crate::progress;
use crate::report::{self, FigureEntry, Reproduced};
use crate::run_cmd::metrics_json;

/// The marker that opens the README's generated block.
pub const BEGIN: &str = "<!-- reproduce:begin -->";
/// The marker that closes it.
pub const END: &str = "<!-- reproduce:end -->";

// The page's palette (impedance_core::palette).
const BLUE: RGBColor = rgb(palette::BLUE);
const ORANGE: RGBColor = rgb(palette::ORANGE);
const GREEN: RGBColor = rgb(palette::GREEN);
const RED: RGBColor = rgb(palette::RED);
const PURPLE: RGBColor = rgb(palette::PURPLE);
const GREY: RGBColor = rgb(palette::GREY);

const WIDTH: u32 = 1400;
const PANEL_H: u32 = 520;

/// Runs one scenario (and its force-tracking variant for the contact ones).
fn reproduce_one(s: Scenario) -> Result<Reproduced> {
    let params = Params::preset(s);
    let run = simulate(&params).with_context(|| format!("{}: the simulation failed", s.name()))?;
    let metrics = Metrics::of(&run);
    let force_tracking = match paper::reported(s).desired_force_n {
        Some(f) if params.wall.enabled => {
            let mut p = params.clone();
            p.impedance.force_reference = f;
            let r = simulate(&p).with_context(|| {
                format!("{} with F_ref = {f} N: the simulation failed", s.name())
            })?;
            let m = Metrics::of(&r);
            Some((r, m))
        }
        _ => None,
    };
    Ok(Reproduced {
        scenario: s,
        run,
        metrics,
        force_tracking,
    })
}

/// `(t, column)` points of a run, the column scaled.
fn pts(run: &Run, col: Column, scale: f64) -> Vec<(f64, f64)> {
    let t = run.column(Column::T);
    let v = run.column(col);
    t.into_iter().zip(v).map(|(t, v)| (t, v * scale)).collect()
}

/// A horizontal line over the run's time span.
fn hline(run: &Run, y: f64) -> Vec<(f64, f64)> {
    // Dense, so that a panel showing only part of the time span still shows it.
    run.samples.iter().step_by(10).map(|s| (s.t, y)).collect()
}

/// The y range of `points` with `t >= t0`, with a margin, at least `min_half` either side of
/// its middle.
fn range_after(series: &[&[(f64, f64)]], t0: f64, min_half: f64) -> (f64, f64) {
    let (lo, hi) = span_after(series, t0, min_half);
    crate::plot::legend_room(lo, hi, &SeriesLabelPosition::UpperRight)
}

/// The y span of `points` with `t >= t0`, with a margin, at least `min_half` either side.
fn span_after(series: &[&[(f64, f64)]], t0: f64, min_half: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &(t, y) in s.iter() {
            if t >= t0 {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if !lo.is_finite() {
        return (-min_half, min_half);
    }
    let mid = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo) * 1.15).max(min_half);
    (mid - half, mid + half)
}

/// Draws the figures of one simulation; returns what they stand for.
fn plots(dir: &Path, r: &Reproduced, pb: &indicatif::ProgressBar) -> Result<Vec<FigureEntry>> {
    let run = &r.run;
    let p = &run.params;
    let n = report::sim_number(r.scenario);
    let stem = r.stem();
    let mut out = Vec::new();

    // Tracking errors.
    pb.set_message(format!("{stem}: tracking errors"));
    let e1 = pts(run, Column::E1, 1e3);
    let e2 = pts(run, Column::E2, 1e3);
    let zoom_from = 0.5;
    let mut full = Panel::over_time("Tracking errors e = X~d - X", "error (mm)");
    full.series = vec![
        Series::solid("e1 (x)", BLUE, e1.clone()),
        Series::solid("e2 (y)", ORANGE, e2.clone()),
    ];
    let mut zoom = Panel::over_time(
        format!("Zoom from t = {zoom_from} s (the errors after convergence)"),
        "error (mm)",
    );
    zoom.x_range = Some((zoom_from, p.sim.duration));
    zoom.y_range = Some(range_after(&[&e1, &e2], zoom_from, 0.01));
    zoom.series = full.series.clone();
    let mut start = Panel::over_time(
        "The first 0.2 s: the initial error set by the start pose",
        "error (mm)",
    );
    start.x_range = Some((0.0, 0.2));
    start.series = full.series.clone();
    let file = format!("{stem}-tracking-error.png");
    figure(
        &dir.join(&file),
        &format!("Sim {n}: tracking errors ({})", r.scenario.name()),
        &[full, start, zoom],
        WIDTH,
        PANEL_H,
    )?;
    out.push(FigureEntry {
        file,
        shows: "tracking errors e1, e2 (mm): full run, the first 0.2 s, and a zoom after 0.5 s"
            .into(),
        paper: format!("the tracking-error figure of Sim {n}"),
    });
    pb.inc(1);

    // Tracking of Xd1 and Xd2.
    pb.set_message(format!("{stem}: tracking"));
    let mut panels = Vec::new();
    for (axis, name, [x, xt, xd]) in [
        (1, "x", [Column::X1, Column::Xt1, Column::Xd1]),
        (2, "y", [Column::X2, Column::Xt2, Column::Xd2]),
    ] {
        let mut panel = Panel::over_time(
            format!("Axis {axis} ({name}): desired Xd{axis}, modified X~d{axis} (15) and measured X{axis}"),
            format!("X{axis} (m)"),
        );
        panel.series = vec![
            Series::solid(format!("X{axis} measured"), BLUE, pts(run, x, 1.0)),
            Series::solid(
                format!("X~d{axis} modified (15)"),
                ORANGE,
                pts(run, xt, 1.0),
            ),
            Series::dashed(format!("Xd{axis} desired"), BLACK, pts(run, xd, 1.0)),
        ];
        if axis == 1 && p.wall.enabled {
            panel.series.push(Series::dashed(
                format!("wall x_w = {} m", p.wall.position),
                RED,
                hline(run, p.wall.position),
            ));
            panel.legend = SeriesLabelPosition::LowerRight;
        }
        panels.push(panel);
    }
    let file = format!("{stem}-tracking.png");
    figure(
        &dir.join(&file),
        &format!("Sim {n}: tracking of Xd1 and Xd2 ({})", r.scenario.name()),
        &panels,
        WIDTH,
        PANEL_H,
    )?;
    out.push(FigureEntry {
        file,
        shows: if p.wall.enabled {
            "X1 with Xd1, X~d1 and the wall; X2 with Xd2, X~d2 (m)".into()
        } else {
            "X1 with Xd1, X~d1; X2 with Xd2, X~d2 (m); in free space X~d = Xd".into()
        },
        paper: format!("the tracking figures (X1, X2) of Sim {n}"),
    });
    pb.inc(1);

    // Contact force.
    if p.wall.enabled {
        pb.set_message(format!("{stem}: force"));
        let fe = pts(run, Column::Fe1, 1.0);
        let mut series = vec![Series::solid("Fe1 simulated (F_ref = 0)", BLUE, fe.clone())];
        if let Some(fd) = paper::reported(r.scenario).desired_force_n {
            series.push(Series::dashed(
                format!("desired force {fd} N (paper)"),
                RED,
                hline(run, fd),
            ));
        }
        if let Some(a) = r.metrics.force_steady_analytic_n {
            series.push(Series::dashed(
                format!("analytic steady state {a:.3} N"),
                BLACK,
                hline(run, a),
            ));
        }
        if let Some((ft, fm)) = &r.force_tracking {
            series.push(Series::solid(
                format!(
                    "Fe1 with F_ref = {} N (option)",
                    ft.params.impedance.force_reference
                ),
                GREEN,
                pts(ft, Column::Fe1, 1.0),
            ));
            if let Some(a) = fm.force_steady_analytic_n {
                series.push(Series::dashed(
                    format!("its analytic steady state {a:.3} N"),
                    GREY,
                    hline(run, a),
                ));
            }
        }
        let mut full = Panel::over_time("Contact force along x", "force Fe1 (N)");
        full.series = series.clone();
        let mut zoom = Panel::over_time(
            "Zoom on the paper's pure impedance (F_ref = 0) after t = 1 s",
            "force Fe1 (N)",
        );
        let analytic = r.metrics.force_steady_analytic_n.unwrap_or(0.0);
        zoom.x_range = Some((1.0, p.sim.duration));
        let ana_line = hline(run, analytic);
        zoom.y_range = Some(range_after(&[&fe, &ana_line], 1.0, 0.01));
        zoom.series = series
            .into_iter()
            .filter(|s| !s.label.contains("F_ref =") || s.label.contains("F_ref = 0"))
            .filter(|s| !s.label.starts_with("its") && !s.label.starts_with("desired"))
            .collect();
        let file = format!("{stem}-force.png");
        figure(
            &dir.join(&file),
            &format!("Sim {n}: contact force ({})", r.scenario.name()),
            &[full, zoom],
            WIDTH,
            PANEL_H,
        )?;
        out.push(FigureEntry {
            file,
            shows: "contact force Fe1 (N) with the paper's desired 5 N, the analytic steady state, and the force-tracking option".into(),
            paper: format!("the contact-force figure of Sim {n}"),
        });
        pb.inc(1);
    }

    // Estimated eta.
    if p.controller.kind == impedance_core::params::ControllerKind::Adaptive {
        pb.set_message(format!("{stem}: eta"));
        let mut panel = Panel::over_time("Estimated bound eta^ = W1^T phi^ (57)", "eta^ (N m)");
        panel.series = vec![Series::solid(
            "eta^ estimated",
            PURPLE,
            pts(run, Column::Eta, 1.0),
        )];
        if let Some(pe) = paper::reported(r.scenario).eta_final {
            panel.series.push(Series::dashed(
                format!("paper's final estimate, about {pe}"),
                RED,
                hline(run, pe),
            ));
        }
        panel.legend = SeriesLabelPosition::LowerRight;
        let mut zoom = Panel::over_time("Zoom on the first 0.2 s", "eta^ (N m)");
        zoom.x_range = Some((0.0, 0.2));
        zoom.series = vec![Series::solid(
            "eta^ estimated",
            PURPLE,
            pts(run, Column::Eta, 1.0),
        )];
        zoom.legend = SeriesLabelPosition::LowerRight;
        let file = format!("{stem}-eta.png");
        figure(
            &dir.join(&file),
            &format!("Sim {n}: estimated eta ({})", r.scenario.name()),
            &[panel, zoom],
            WIDTH,
            PANEL_H,
        )?;
        out.push(FigureEntry {
            file,
            shows: "the estimated uncertainty bound eta^ (N m), full run and the first 0.2 s"
                .into(),
            paper: format!("the estimated-eta figure of Sim {n}"),
        });
        pb.inc(1);
    }

    // Joint torques (not in the paper).
    pb.set_message(format!("{stem}: torques"));
    let t1 = pts(run, Column::Tau1, 1.0);
    let t2 = pts(run, Column::Tau2, 1.0);
    let mut full = Panel::over_time(
        "Joint torques, symmetric log scale (linear within +-1 N m)",
        "torque (N m)",
    );
    full.scale = Scale::SymLog { c: 1.0 };
    full.series = vec![
        Series::solid("tau1", BLUE, t1.clone()),
        Series::solid("tau2", ORANGE, t2.clone()),
    ];
    let mut first = Panel::over_time("The first 50 ms, symmetric log scale", "torque (N m)");
    first.scale = Scale::SymLog { c: 1.0 };
    first.x_range = Some((0.0, 0.05));
    first.series = full.series.clone();
    let mut rest = Panel::over_time("From t = 0.1 s, linear scale", "torque (N m)");
    rest.x_range = Some((0.1, p.sim.duration));
    rest.series = full.series.clone();
    let file = format!("{stem}-torque.png");
    figure(
        &dir.join(&file),
        &format!(
            "Sim {n}: joint torques ({}), not shown in the paper",
            r.scenario.name()
        ),
        &[full, first, rest],
        WIDTH,
        PANEL_H,
    )?;
    out.push(FigureEntry {
        file,
        shows: "joint torques tau1, tau2 (N m): symlog over the run, the first 50 ms, linear after 0.1 s".into(),
        paper: "none: the paper never shows the torques".into(),
    });
    pb.inc(1);
    Ok(out)
}

/// The README block's content between the markers.
fn readme_block(table: &str) -> String {
    format!(
        "\n<!-- generated by `impedance-lab reproduce --readme README.md`: do not edit by hand -->\n\n{table}\n"
    )
}

/// Splits `text` at the markers: (before and BEGIN, the block, END and after).
fn split_block<'a>(text: &'a str, file: &Path) -> Result<(&'a str, &'a str, &'a str)> {
    let Some(b) = text.find(BEGIN) else {
        bail!("{}: no `{BEGIN}` marker", file.display());
    };
    let inner_start = b + BEGIN.len();
    let Some(e) = text[inner_start..].find(END) else {
        bail!("{}: no `{END}` marker after `{BEGIN}`", file.display());
    };
    let inner_end = inner_start + e;
    Ok((
        &text[..inner_start],
        &text[inner_start..inner_end],
        &text[inner_end..],
    ))
}

/// The number of tasks the progress bar counts.
fn task_count(all_contact: usize, all_adaptive: usize) -> u64 {
    // 4 runs, 3 figures each (error, tracking, torque), a force figure per contact run and an
    // eta figure per adaptive run.
    (4 + 4 * 3 + all_contact + all_adaptive) as u64
}

/// `impedance-lab reproduce`.
pub fn reproduce(
    out: Option<&Path>,
    readme: Option<&Path>,
    check: Option<&Path>,
) -> Result<ExitCode> {
    if out.is_none() && readme.is_none() && check.is_none() {
        bail!("nothing to do: give --out DIR, --readme FILE or --check-readme FILE");
    }
    let presets: Vec<Params> = Scenario::ALL.iter().map(|s| Params::preset(*s)).collect();
    let contact = presets.iter().filter(|p| p.wall.enabled).count();
    let adaptive = presets
        .iter()
        .filter(|p| p.controller.kind == impedance_core::params::ControllerKind::Adaptive)
        .count();
    let total = if out.is_some() {
        task_count(contact, adaptive)
    } else {
        4
    };
    let pb = progress::bar(total, "simulating");
    let mut all = Vec::new();
    for s in Scenario::ALL {
        pb.set_message(format!("simulating {}", s.name()));
        all.push(reproduce_one(s)?);
        pb.inc(1);
    }
    let table = report::table(&all);
    if let Some(dir) = out {
        fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let mut figures = Vec::new();
        for r in &all {
            let stem = r.stem();
            let w = |name: String, text: &str| -> Result<()> {
                let path = dir.join(name);
                fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
            };
            w(format!("{stem}.csv"), &r.run.to_csv())?;
            w(format!("{stem}-metrics.json"), &metrics_json(&r.metrics))?;
            w(
                format!("{stem}-params.json"),
                &format!("{}\n", r.run.params.to_json()),
            )?;
            figures.extend(plots(dir, r, &pb)?);
        }
        let path = dir.join("REPORT.md");
        fs::write(&path, report::report_md(&all, &figures))
            .with_context(|| format!("cannot write {}", path.display()))?;
        let path = dir.join("reproduction-table.md");
        fs::write(&path, &table).with_context(|| format!("cannot write {}", path.display()))?;
    }
    pb.finish_and_clear();
    let block = readme_block(&table);
    if let Some(file) = readme {
        let text =
            fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
        let (before, _, after) = split_block(&text, file)?;
        let new = format!("{before}{block}{after}");
        if new != text {
            fs::write(file, new).with_context(|| format!("cannot write {}", file.display()))?;
            eprintln!("{}: reproduction table updated", file.display());
        } else {
            eprintln!("{}: reproduction table already up to date", file.display());
        }
    }
    if let Some(file) = check {
        let text =
            fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
        let (_, current, _) = split_block(&text, file)?;
        if current != block {
            eprintln!(
                "{}: the reproduction table between `{BEGIN}` and `{END}` is out of date; run `impedance-lab reproduce --readme {}`",
                file.display(),
                file.display()
            );
            return Ok(ExitCode::from(1));
        }
        eprintln!("{}: reproduction table is up to date", file.display());
    }
    if let Some(dir) = out {
        eprintln!("wrote {}", dir.join("REPORT.md").display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_block_finds_the_markers() {
        let text = format!("a\n{BEGIN}\nold\n{END}\nb\n");
        let (b, inner, a) = split_block(&text, Path::new("R.md")).unwrap();
        assert!(b.ends_with(BEGIN));
        assert_eq!(inner, "\nold\n");
        assert!(a.starts_with(END));
        assert!(split_block("no markers", Path::new("R.md")).is_err());
    }
}
