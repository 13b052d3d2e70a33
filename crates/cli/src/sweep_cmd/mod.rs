//! `impedance-lab sweep`: many runs of one base setup (docs/model.md §17), in parallel on a
//! rayon pool, streamed as CSV in run order; `sweep merge` puts shards back together.
//!
//! The sweep's logic (specs, run index to parameters, rows, merge, envelope) is the core's
//! [`impedance_core::sweep`]; this module adds the threads, the files, the progress bar and the
//! figures. Runs are computed in ordered chunks (a few dozen per thread): each chunk is run in
//! parallel, then written in index order, so memory stays flat however many runs there are and
//! the output does not depend on the number of threads.

mod arm;
pub(crate) mod charts;
mod merge_cmd;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use impedance_core::sweep::{
    trace, Axis, Draw, Envelope, Metric, Plan, Row, Shard, Sweep, TracePoint,
};
use impedance_core::{Metrics, Run};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::run_cmd::build_params;
use crate::ParamSource;

pub use merge_cmd::merge;

/// Runs per thread in one ordered chunk: large enough that the wait for a chunk's slowest run is
/// a small share of the chunk, small enough that a chunk's rows (and traces) stay few.
const RUNS_PER_THREAD_PER_CHUNK: usize = 32;
/// How many runs' traces the envelope figure draws as thin lines.
pub(super) const TRACES_DRAWN: usize = 30;

/// The options of `impedance-lab sweep` (without its `merge` subcommand).
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub source: ParamSource,
    /// A grid axis: PATH=START:STOP:COUNT (linear) or PATH=log:START:STOP:COUNT, both ends
    /// included; repeatable: every combination is run, the last axis varying fastest. A pair
    /// path without an index (`impedance.stiffness`) sets both elements.
    #[arg(long = "grid", value_name = "PATH=START:STOP:COUNT")]
    pub grid: Vec<String>,
    /// Monte Carlo: the number of runs (with --sample).
    #[arg(long, value_name = "N")]
    pub runs: Option<u64>,
    /// Monte Carlo: run k draws from SplitMix64 seeded with SEED + k.
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    pub seed: u64,
    /// Monte Carlo: a sampled parameter, PATH=uniform:LO:HI or PATH=normal:MEAN:STD; repeatable,
    /// drawn in the order given.
    #[arg(long = "sample", value_name = "PATH=DIST")]
    pub samples: Vec<String>,
    /// Run only shard I of N: the runs whose index mod N is I (merge the outputs with
    /// `sweep merge`).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, short = 'j', value_name = "N")]
    pub threads: Option<usize>,
    /// The CSV of one row per run (`-` = stdout), streamed in run order.
    #[arg(long, value_name = "FILE", default_value = "-")]
    pub out: String,
    /// A PNG of --metric: a heatmap over a two-axis grid (the base setup marked), a line over
    /// a one-axis grid, a histogram for Monte Carlo.
    #[arg(long, value_name = "FILE")]
    pub png: Option<PathBuf>,
    /// The metric the PNG shows (a column name: max_error_mm_1, settle_time_s_1,
    /// torque_peak_nm_1, force_peak_n, ...).
    #[arg(long, value_name = "NAME", default_value = "settle_time_s_1")]
    pub metric: String,
    /// Monte Carlo: the min, mean and max over the runs of x1, x2 and fe1 at every sample
    /// time, as CSV (`-` = stdout), with a PNG beside it (FILE with .png, or --envelope-png).
    #[arg(long, value_name = "FILE")]
    pub envelope: Option<String>,
    /// Where the envelope's PNG goes (default: the --envelope file with the extension .png).
    #[arg(long, value_name = "FILE", requires = "envelope")]
    pub envelope_png: Option<PathBuf>,
}

/// The sweep of the command line: the plan parsed, on the base parameters.
pub fn sweep_of(args: &SweepArgs) -> Result<Sweep> {
    let axes = args
        .grid
        .iter()
        .map(|g| Axis::parse(g).with_context(|| "--grid".to_string()))
        .collect::<Result<Vec<_>>>()?;
    let draws = args
        .samples
        .iter()
        .map(|s| Draw::parse(s).with_context(|| "--sample".to_string()))
        .collect::<Result<Vec<_>>>()?;
    let plan = match (axes.is_empty(), draws.is_empty(), args.runs) {
        (false, false, _) => {
            bail!(
                "a sweep is a grid (--grid) or a Monte Carlo run (--runs with --sample), not both"
            )
        }
        (false, true, Some(_)) => bail!("--runs is for Monte Carlo: give --sample PATH=DIST too"),
        (false, true, None) => Plan::Grid(axes),
        (true, false, None) => {
            bail!("a Monte Carlo sweep needs --runs N (the number of runs) with its --sample")
        }
        (true, false, Some(runs)) => Plan::MonteCarlo {
            runs,
            seed: args.seed,
            draws,
        },
        (true, true, _) => {
            bail!("nothing to sweep: give --grid PATH=START:STOP:COUNT, or --runs N with --sample PATH=uniform:LO:HI")
        }
    };
    let base = build_params(&args.source)?;
    Ok(Sweep::new(base, plan)?)
}

/// What the sweep keeps of each row for its figure: one number (or why there is none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// The metric's value.
    Value(f64),
    /// The metric is null for this run (a settle time that never comes).
    Null,
    /// The run failed.
    Failed,
}

impl Cell {
    /// The cell of one row.
    pub fn of(row: &Row, metric: Metric) -> Cell {
        match &row.outcome {
            Err(_) => Cell::Failed,
            Ok(m) => metric.value(m).map_or(Cell::Null, Cell::Value),
        }
    }
}

/// Where the rows go: a file or stdout, buffered; a closed pipe ends the sweep quietly.
struct Output {
    w: Box<dyn Write>,
    closed: bool,
}

impl Output {
    fn open(dest: &str) -> Result<Output> {
        let w: Box<dyn Write> = if dest == "-" {
            Box::new(BufWriter::new(std::io::stdout().lock()))
        } else {
            let f =
                File::create(dest).with_context(|| format!("cannot create the output {dest}"))?;
            Box::new(BufWriter::new(f))
        };
        Ok(Output { w, closed: false })
    }

    fn write(&mut self, text: &str) -> Result<()> {
        if self.closed {
            return Ok(());
        }
        match self
            .w
            .write_all(text.as_bytes())
            .and_then(|()| self.w.flush())
        {
            // A closed pipe (`| head`) is the reader's choice, not an error.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(())
            }
            r => r.context("writing the sweep's rows"),
        }
    }
}

/// A progress bar of runs with the rate and an ETA, on stderr (hidden when it is not a
/// terminal).
fn runs_bar(len: u64) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{spinner} sweep [{bar:40}] {pos}/{len} runs, {per_sec}, {elapsed} elapsed, ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    pb.set_style(style);
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

/// The figure options checked before any run, so that a bad option costs nothing.
fn check_figures(args: &SweepArgs, sweep: &Sweep, shard: Shard) -> Result<Option<Metric>> {
    let metric = Metric::from_name(&args.metric).with_context(|| {
        format!(
            "--metric `{}` is not a metric column; expected one of: {}",
            args.metric,
            Metric::ALL.map(Metric::name).join(", ")
        )
    })?;
    let figures = args.png.is_some() || args.envelope.is_some();
    if figures && shard != Shard::ALL {
        bail!("--png and --envelope draw the whole sweep: run them without --shard (or on one machine)");
    }
    if let Some(png) = &args.png {
        check_png_path(png, "--png")?;
        if let Plan::Grid(axes) = sweep.plan() {
            if axes.len() > 2 {
                bail!(
                    "--png draws a grid of one or two axes (a line or a heatmap); this grid has {}",
                    axes.len()
                );
            }
        }
    }
    if args.envelope.is_some() {
        if !matches!(sweep.plan(), Plan::MonteCarlo { .. }) {
            bail!("--envelope is for Monte Carlo sweeps (--runs with --sample)");
        }
        if let Some(p) = sweep.paths().iter().find(|p| p.starts_with("sim.")) {
            bail!("--envelope needs runs with the same sample times: `{p}` varies them");
        }
        if let Some(p) = envelope_png_path(args) {
            check_png_path(&p, "--envelope-png")?;
        }
    }
    Ok(args.png.is_some().then_some(metric))
}

pub(super) fn check_png_path(p: &Path, flag: &str) -> Result<()> {
    if p.extension().and_then(|e| e.to_str()) != Some("png") {
        bail!("{flag} {}: the file name must end in .png", p.display());
    }
    Ok(())
}

pub(super) fn envelope_png_path(args: &SweepArgs) -> Option<PathBuf> {
    match (&args.envelope_png, &args.envelope) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(e)) if e != "-" => Some(Path::new(e).with_extension("png")),
        _ => None,
    }
}

/// `impedance-lab sweep`.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode> {
    if crate::arm_cmd::is_arm(&args.source) {
        return arm::sweep(args);
    }
    let sweep = sweep_of(args)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).context("--shard")?,
        None => Shard::ALL,
    };
    let metric = check_figures(args, &sweep, shard)?;
    if args.out == "-" && args.envelope.as_deref() == Some("-") {
        bail!("only one of --out and --envelope can be `-` (stdout)");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        if n == 0 {
            bail!("--threads 0: give 1 or more threads");
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();

    let mut out = Output::open(&args.out)?;
    out.write(&format!("{}\n", sweep.header()))?;
    let count = shard.len(sweep.len());
    let pb = runs_bar(count);
    let want_envelope = args.envelope.is_some();
    let mut envelope = Envelope::new();
    let mut traces: Vec<Vec<TracePoint>> = Vec::new();
    let mut cells: Vec<Cell> = Vec::new();
    let mut failed = 0u64;
    let mut text = String::new();
    let mut buf = ryu::Buffer::new();
    let chunk = threads * RUNS_PER_THREAD_PER_CHUNK;
    let mut indices = shard.indices(sweep.len()).peekable();
    let started = Instant::now();
    let mut done = 0u64;
    while indices.peek().is_some() {
        let batch: Vec<u64> = indices.by_ref().take(chunk).collect();
        let rows: Vec<(Row, Option<Vec<TracePoint>>)> = pool.install(|| {
            batch
                .par_iter()
                .map(|&i| {
                    let mut kept = None;
                    let row = sweep.run_with(i, |r| {
                        if want_envelope {
                            kept = Some(trace(r));
                        }
                    });
                    pb.inc(1);
                    (row, kept)
                })
                .collect()
        });
        text.clear();
        for (row, kept) in rows {
            row.write_csv(&mut text, &mut buf);
            failed += u64::from(row.outcome.is_err());
            if let Some(m) = metric {
                cells.push(Cell::of(&row, m));
            }
            if let Some(t) = kept {
                envelope.add_trace(&t);
                if traces.len() < TRACES_DRAWN {
                    traces.push(t);
                }
            }
        }
        done += batch.len() as u64;
        out.write(&text)?;
        if out.closed {
            break;
        }
    }
    pb.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{done} runs ({failed} failed) in {secs:.2} s on {threads} thread(s): {:.1} runs/s",
        done as f64 / secs.max(1e-9)
    );
    if let (Some(png), Some(m)) = (&args.png, metric) {
        charts::metric_png(png, &sweep, m, &cells)?;
        eprintln!("wrote {}", png.display());
    }
    if let Some(dest) = &args.envelope {
        let mut env_out = Output::open(dest)?;
        env_out.write(&envelope.to_csv())?;
        if let Some(png) = envelope_png_path(args) {
            let nominal = nominal_run(&sweep).ok();
            charts::envelope_png(&png, &sweep, &envelope, &traces, nominal.as_ref())?;
            eprintln!("wrote {}", png.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The base setup's own run (the nominal arm of a Monte Carlo sweep).
pub fn nominal_run(sweep: &Sweep) -> Result<Run> {
    Ok(impedance_core::simulate(sweep.base())?)
}

/// The base setup's metrics.
pub fn nominal_metrics(sweep: &Sweep) -> Option<Metrics> {
    nominal_run(sweep).ok().map(|r| Metrics::of(&r))
}
