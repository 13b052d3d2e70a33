//! `impedance-lab sweep` over a URDF arm's parameters (docs/model.md §§17, 18): the command line
//! into a plan, the core's [`ArmSweep`] on rayon threads, one CSV row per run.

use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use impedance_core::arm::ArmSweep;
use impedance_core::sweep::{Axis, Draw, Plan, Shard};
use rayon::prelude::*;

use super::charts::{figure_png, MetricFigure};
use super::{Cell, SweepArgs};
use crate::arm_cmd;
use crate::output::write_out;

/// The sweep of a URDF arm.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode> {
    if args.envelope.is_some() {
        bail!("--envelope is the planar arm's; a URDF arm's sweep writes its CSV and --png");
    }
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
    if let Some(png) = &args.png {
        if png.extension().and_then(|e| e.to_str()) != Some("png") {
            bail!("--png {}: the file name must end in .png", png.display());
        }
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
    let rows: Vec<String> = indices.par_iter().map(|&k| sw.row(k)).collect();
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
    Ok(ExitCode::SUCCESS)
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
