//! `impedance-lab sweep` over a URDF arm's parameters (docs/model.md §§17, 18): the command line
//! into a plan, the core's [`ArmSweep`] on rayon threads, one CSV row per run; for a Monte Carlo
//! sweep, `--envelope` writes the min, mean and max over the runs of the tool's x, y, z and the
//! contact force per sample time (the core's [`impedance_core::sweep::Envelope`]) with its PNG.

use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use impedance_core::arm::{arm_trace, ArmSweep, ArmTracePoint};
use impedance_core::sweep::{Axis, Draw, Plan, Shard};
use rayon::prelude::*;

use super::charts::{envelope_figure, figure_png, EnvelopePanel, MetricFigure};
use super::{check_png_path, envelope_png_path, Cell, SweepArgs, TRACES_DRAWN};
use crate::arm_cmd;
use crate::output::write_out;

/// The sweep of a URDF arm.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode> {
    let axes = args
        .grid
        .iter()
        .map(|g| Axis::parse_unchecked(g).context("--grid"))
        .collect::<Result<Vec<_>>>()?;
    let draws = args
        .samples
        .iter()
        .map(|s| Draw::parse_unchecked(s).context("--sample"))
        .collect::<Result<Vec<_>>>()?;
    let plan = match (axes.is_empty(), draws.is_empty(), args.runs) {
        (false, true, None) => Plan::Grid(axes),
        (true, false, Some(runs)) => Plan::MonteCarlo {
            runs,
            seed: args.seed,
            draws,
        },
        _ => bail!("give a grid (--grid PATH=START:STOP:COUNT) or a Monte Carlo run (--runs N with --sample PATH=DIST)"),
    };
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).context("--shard")?,
        None => Shard::ALL,
    };
    if args.envelope.is_some() {
        if shard != Shard::ALL {
            bail!("--envelope draws the whole sweep: run it without --shard (or on one machine)");
        }
        if !matches!(plan, Plan::MonteCarlo { .. }) {
            bail!("--envelope is for Monte Carlo sweeps (--runs with --sample)");
        }
        if let Some(p) = plan.paths().iter().find(|p| p.starts_with("sim.")) {
            bail!("--envelope needs runs with the same sample times: `{p}` varies them");
        }
        if args.out == "-" && args.envelope.as_deref() == Some("-") {
            bail!("only one of --out and --envelope can be `-` (stdout)");
        }
        if let Some(p) = envelope_png_path(args) {
            check_png_path(&p, "--envelope-png")?;
        }
    }
    if let Some(png) = &args.png {
        check_png_path(png, "--png")?;
        if shard != Shard::ALL {
            bail!("--png draws the whole sweep: run it without --shard (or on one machine)");
        }
        if let Plan::Grid(axes) = &plan {
            if axes.len() > 2 {
                bail!(
                    "--png draws a grid of one or two axes (a line or a heatmap); this grid has {}",
                    axes.len()
                );
            }
        }
    }
    let (base, urdf) = arm_cmd::build(&args.source)?;
    let estimate = arm_cmd::estimate_text(&base)?;
    let sw = ArmSweep::new(
        &base,
        arm_cmd::source(&urdf),
        arm_cmd::source(&estimate),
        plan,
    )
    .context("the sweep")?;
    let indices: Vec<u64> = shard.indices(sw.len()).collect();
    let want_envelope = args.envelope.is_some();
    let done: Vec<(String, Option<Vec<ArmTracePoint>>)> = indices
        .par_iter()
        .map(|&k| {
            let mut kept = None;
            let row = sw.row_with(k, |r| {
                if want_envelope {
                    kept = Some(arm_trace(r));
                }
            });
            (row, kept)
        })
        .collect();
    // The envelope adds the runs in run order, so that its means have the same bits however
    // the threads ran.
    let mut envelope = sw.envelope();
    let mut traces = Vec::new();
    let mut rows = Vec::with_capacity(done.len());
    for (row, kept) in done {
        if let Some(t) = kept {
            envelope.add_rows(&t);
            if traces.len() < TRACES_DRAWN {
                traces.push(t);
            }
        }
        rows.push(row);
    }
    let header = sw.header();
    if let Some(png) = &args.png {
        let cells = metric_cells(&header, &rows, &args.metric)?;
        let fig = MetricFigure {
            plan: sw.plan(),
            paths: sw.paths().to_vec(),
            scenario: base.scenario.clone(),
            unit: unit_of(&args.metric).to_string(),
            name: args.metric.clone(),
            base_values: sw.base_values(),
            nominal: None,
            settle: args.metric.starts_with("settle_time"),
        };
        figure_png(png, &fig, &cells).with_context(|| format!("--png {}", png.display()))?;
    }
    let mut text = header;
    for r in rows {
        text.push_str(&r);
    }
    write_out(&args.out, &text)?;
    if let Some(dest) = &args.envelope {
        write_out(dest, &envelope.to_csv())?;
        if let Some(png) = envelope_png_path(args) {
            let nominal = sw.nominal().ok().map(|r| arm_trace(&r));
            envelope_figure(
                &png,
                &format!(
                    "Envelope of {} Monte Carlo runs ({}; sampled: {})",
                    envelope.runs(),
                    base.scenario,
                    sw.paths().join(", ")
                ),
                &envelope,
                &arm_panels(envelope.names().last().map(String::as_str) == Some("fn")),
                &traces,
                nominal.as_deref(),
            )
            .with_context(|| format!("--envelope-png {}", png.display()))?;
            eprintln!("wrote {}", png.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The envelope figure's panels of an arm: the tool's x, y and z, and the force along the
/// wall's normal (`wall`) or the force's size.
fn arm_panels(wall: bool) -> [EnvelopePanel; 4] {
    let panel = |column, name, unit, what| EnvelopePanel {
        column,
        name,
        unit,
        what,
        zoom: None,
    };
    [
        panel(0, "x1", "x (m)", "tool x"),
        panel(1, "x2", "y (m)", "tool y"),
        panel(2, "x3", "z (m)", "tool z"),
        if wall {
            panel(3, "fn", "Fn (N)", "force along the wall's normal")
        } else {
            panel(3, "fe_abs", "|Fe| (N)", "the force's size")
        },
    ]
}

/// The unit of an arm's metric column, from its name.
fn unit_of(metric: &str) -> &'static str {
    let m = metric.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_');
    match m {
        _ if m.ends_with("_mm") => "mm",
        _ if m.ends_with("_mrad") => "mrad",
        _ if m.ends_with("_nm") => "N m",
        _ if m.ends_with("_n") => "N",
        _ if m.ends_with("_s") || m.contains("_s_") => "s",
        _ if m.ends_with("_rad") => "rad",
        _ => "",
    }
}

/// The metric `name`'s cell of each row (rows in run order): its value, null (an empty cell)
/// or a failed run (an error in the last column).
fn metric_cells(header: &str, rows: &[String], name: &str) -> Result<Vec<Cell>> {
    let cols: Vec<&str> = header.trim_end().split(',').collect();
    let metrics = || {
        cols.iter()
            .skip_while(|c| !c.starts_with("max_error_mm"))
            .filter(|c| **c != "error")
            .copied()
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(at) = cols.iter().position(|c| *c == name && *c != "error") else {
        bail!(
            "--metric `{name}` is not a metric column of this arm's sweep; expected one of: {}",
            metrics()
        );
    };
    let first = cols
        .iter()
        .position(|c| c.starts_with("max_error_mm"))
        .unwrap_or(0);
    if at < first || name == "error" {
        bail!(
            "--metric `{name}` is not a metric; expected one of: {}",
            metrics()
        );
    }
    Ok(rows
        .iter()
        .map(|r| {
            // The error is the last column and may hold commas: split off the others first.
            let f: Vec<&str> = r.trim_end().splitn(cols.len(), ',').collect();
            match (f.get(at), f.last()) {
                (_, Some(e)) if f.len() == cols.len() && !e.is_empty() => Cell::Failed,
                (Some(&""), _) => Cell::Null,
                (Some(v), _) => v.parse().map_or(Cell::Failed, Cell::Value),
                _ => Cell::Failed,
            }
        })
        .collect())
}
