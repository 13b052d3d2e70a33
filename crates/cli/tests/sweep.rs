//! Tests of `impedance-lab sweep` and `sweep merge` through the built binary: every cell equals
//! `impedance-lab run` with that cell's `--set`s, merged shards equal the unsharded output byte
//! for byte, Monte Carlo run k recomputed alone, failing runs as rows, the figures, the errors.

mod common;

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use impedance_core::noise::SplitMix64;
use impedance_core::sweep::Metric;

const BIN: &str = env!("CARGO_BIN_EXE_impedance-lab");

/// A short base setup: 0.3 s at dt = 1e-3.
const SHORT: [&str; 4] = ["--set", "sim.duration=0.3", "--set", "sim.dt=1e-3"];

fn cli(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// A failed command: exit 2, no panic, stderr holding every needle.
fn assert_error(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

fn sweep(args: &[&str]) -> String {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    all.extend_from_slice(&SHORT);
    ok(&cli(&all))
}

/// Rows as maps from the header's names to the fields.
fn table(csv: &str) -> Vec<Vec<(String, String)>> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let fields: Vec<String> = l.splitn(header.len(), ',').map(str::to_string).collect();
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

fn field<'a>(row: &'a [(String, String)], name: &str) -> &'a str {
    &row.iter().find(|(k, _)| k == name).unwrap().1
}

/// The metrics of `impedance-lab run` with these extra `--set`s, as JSON.
fn run_metrics(scenario: &str, sets: &[String]) -> serde_json::Value {
    let mut args = vec!["run", "-s", scenario, "--metrics", "-"];
    args.extend_from_slice(&SHORT);
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    serde_json::from_str(&ok(&cli(&args))).unwrap()
}

/// Every metric column of a row equals the run's metrics JSON (the same bits; null = empty).
fn assert_row_is_run(row: &[(String, String)], m: &serde_json::Value) {
    for metric in Metric::ALL {
        let name = metric.name();
        let (key, index) = match name.rsplit_once('_') {
            Some((k, "1")) => (k, Some(0)),
            Some((k, "2")) => (k, Some(1)),
            _ => (name, None),
        };
        let json = match index {
            Some(i) => &m[key][i],
            None => &m[key],
        };
        let text = field(row, name);
        match json.as_f64() {
            Some(v) => assert_eq!(text.parse::<f64>().unwrap(), v, "{name}"),
            None => assert!(
                json.is_null() && text.is_empty(),
                "{name}: {text} vs {json}"
            ),
        }
    }
    assert_eq!(field(row, "error"), "");
}

#[test]
fn every_cell_equals_run_with_that_cells_sets() {
    let csv = sweep(&[
        "-s",
        "paper-3",
        "--grid",
        "controller.gamma=log:40:160:2",
        "--grid",
        "impedance.stiffness[0]=100:300:3",
    ]);
    let rows = table(&csv);
    assert_eq!(rows.len(), 6);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(field(row, "index"), i.to_string());
        let sets = [
            format!("controller.gamma={}", field(row, "controller.gamma")),
            format!(
                "impedance.stiffness[0]={}",
                field(row, "impedance.stiffness[0]")
            ),
        ];
        assert_row_is_run(row, &run_metrics("paper-3", &sets));
    }
    // The last axis varies fastest; both ends are there.
    let gamma: Vec<&str> = rows.iter().map(|r| field(r, "controller.gamma")).collect();
    let k: Vec<&str> = rows
        .iter()
        .map(|r| field(r, "impedance.stiffness[0]"))
        .collect();
    assert_eq!(gamma, ["40", "40", "40", "160", "160", "160"]);
    assert_eq!(k, ["100", "200", "300", "100", "200", "300"]);
}

#[test]
fn a_pair_path_sets_both_elements() {
    let csv = sweep(&["--grid", "impedance.stiffness=150:150:1"]);
    let rows = table(&csv);
    let m = run_metrics("paper-1", &["impedance.stiffness=[150,150]".to_string()]);
    assert_row_is_run(&rows[0], &m);
}

#[test]
fn merged_shards_are_the_unsharded_output_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let spec = [
        "--grid",
        "controller.alpha=100:400:4",
        "--grid",
        "trajectory.start[0]=0.255:0.9:2",
    ];
    let whole = sweep(&spec);
    // The same bytes on one thread and on two.
    let mut one = spec.to_vec();
    one.extend_from_slice(&["--threads", "1"]);
    assert_eq!(sweep(&one), whole);
    let mut files = Vec::new();
    for i in 0..3 {
        let out = path(&format!("shard-{i}.csv"));
        let shard = format!("{i}/3");
        let mut args = spec.to_vec();
        args.extend_from_slice(&["--shard", &shard, "--out", &out]);
        sweep(&args);
        files.push(out);
    }
    files.reverse();
    let mut args = vec!["sweep", "merge"];
    args.extend(files.iter().map(String::as_str));
    assert_eq!(ok(&cli(&args)), whole);
    let merged = path("merged.csv");
    args.extend_from_slice(&["--out", &merged]);
    ok(&cli(&args));
    assert_eq!(fs::read(&merged).unwrap(), whole.as_bytes());
    // A missing shard is an error that names a file.
    let o = cli(&["sweep", "merge", &files[0], &files[2]]);
    assert_error(&o, &["merge", "shard-", "missing"]);
    let o = cli(&["sweep", "merge", &path("nope.csv")]);
    assert_error(&o, &["nope.csv"]);
}

#[test]
fn monte_carlo_run_k_recomputed_alone_equals_row_k() {
    let csv = sweep(&[
        "-s",
        "paper-3",
        "--runs",
        "6",
        "--seed",
        "9",
        "--sample",
        "plant.m1=uniform:1.12:1.68",
        "--sample",
        "plant.l2=normal:0.29:0.02",
    ]);
    let rows = table(&csv);
    assert_eq!(rows.len(), 6);
    let k = 4;
    let row = &rows[k];
    // Its values are run k's draws from SplitMix64 seeded with seed + k, in the order given.
    let mut g = SplitMix64::new(9 + k as u64);
    let m1 = 1.12 + (1.68 - 1.12) * g.uniform();
    let l2 = 0.29 + 0.02 * g.normal();
    assert_eq!(field(row, "plant.m1").parse::<f64>().unwrap(), m1);
    assert_eq!(field(row, "plant.l2").parse::<f64>().unwrap(), l2);
    // And its metrics are `run` of those values alone.
    let sets = [
        format!("plant.m1={}", field(row, "plant.m1")),
        format!("plant.l2={}", field(row, "plant.l2")),
    ];
    assert_row_is_run(row, &run_metrics("paper-3", &sets));
}

#[test]
fn a_failing_run_is_a_row_with_its_error_and_the_sweep_goes_on() {
    let csv = sweep(&[
        "--grid",
        "trajectory.start[0]=0.255:0.9:2",
        "--grid",
        "plant.m1=-1:1.4:2",
    ]);
    let rows = table(&csv);
    assert_eq!(rows.len(), 4);
    assert!(field(&rows[0], "error").contains("plant.m1"));
    assert!(field(&rows[0], "error").contains("out of range"));
    assert_eq!(field(&rows[1], "error"), "");
    assert!(field(&rows[3], "error").contains("unreachable"));
    assert_eq!(field(&rows[3], "max_error_mm_1"), "");
}

/// A figure with a curve or bars across most of its width (or, `bars`, a share of its pixels).
fn assert_drawn(path: &Path, bars: bool) {
    let f = common::assert_png(path);
    let (span, share) = common::saturated_span(&f);
    if bars {
        assert!(
            share > 0.02,
            "{}: {share:.3} of the pixels are bars",
            path.display()
        );
    } else {
        assert!(
            span > 0.6,
            "{}: the curves span {span:.2} of the width",
            path.display()
        );
    }
}

#[test]
fn figures_heatmap_line_histogram_and_envelope() {
    let dir = tempfile::tempdir().unwrap();
    let heat = dir.path().join("heat.png");
    let line = dir.path().join("line.png");
    let hist = dir.path().join("hist.png");
    let env = dir.path().join("env.csv");
    sweep(&[
        "--grid",
        "controller.alpha=log:100:400:3",
        "--grid",
        "controller.gamma=50:150:3",
        "--png",
        heat.to_str().unwrap(),
        "--metric",
        "torque_peak_nm_1",
        "--out",
        dir.path().join("g.csv").to_str().unwrap(),
    ]);
    // The heat map's cells: the smallest peak torque (alpha 100, gamma 50) in viridis' first
    // colour, the largest (alpha 400, gamma 150) in its last, each a cell of the 3 x 3 map.
    let f = common::assert_png(&heat);
    for end in [0.0, 1.0] {
        let c = impedance_core::palette::viridis(end);
        let n = f.rgb.iter().filter(|p| **p == [c.0, c.1, c.2]).count();
        assert!(
            n > f.rgb.len() / 40,
            "{}: viridis({end}) on {n} pixels",
            heat.display()
        );
    }
    sweep(&[
        "--grid",
        "controller.alpha=100:400:4",
        "--png",
        line.to_str().unwrap(),
    ]);
    assert_drawn(&line, false);
    let out = sweep(&[
        "-s",
        "paper-3",
        "--runs",
        "5",
        "--sample",
        "plant.m2=uniform:0.64:0.96",
        "--png",
        hist.to_str().unwrap(),
        "--metric",
        "force_peak_n",
        "--envelope",
        env.to_str().unwrap(),
    ]);
    assert_eq!(out.lines().count(), 6);
    assert_drawn(&hist, true);
    assert_drawn(&env.with_extension("png"), false);
    let text = fs::read_to_string(&env).unwrap();
    assert!(text.starts_with(impedance_core::sweep::ENVELOPE_HEADER));
    // 0.3 s recorded every 10 steps of 1 ms: 31 samples.
    assert_eq!(text.lines().count(), 1 + 31);
}

#[test]
fn bad_specs_are_errors_that_name_them() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--grid", "controller.gamma=1:2"],
            &["--grid", "`controller.gamma=1:2`", "START:STOP:COUNT"],
        ),
        (
            &["--grid", "controller.gama=1:2:3"],
            &["`controller.gama`", "not a numeric parameter"],
        ),
        (&["--grid", "controller.gamma=log:-1:2:3"], &["log axis"]),
        (
            &["--runs", "3", "--sample", "plant.m1=uniform:2:1"],
            &["--sample", "HI 1 is below LO 2"],
        ),
        (
            &["--runs", "3", "--sample", "plant.m1=beta:1:2"],
            &["`plant.m1=beta:1:2`"],
        ),
        (&["--sample", "plant.m1=uniform:1:2"], &["--runs"]),
        (
            &["--grid", "controller.gamma=1:2:2", "--runs", "3"],
            &["--runs is for Monte Carlo"],
        ),
        (
            &[
                "--grid",
                "controller.gamma=1:2:2",
                "--sample",
                "plant.m1=uniform:1:2",
            ],
            &["not both"],
        ),
        (&[], &["nothing to sweep"]),
        (
            &["--grid", "controller.gamma=1:2:2", "--shard", "2/2"],
            &["--shard", "`2/2`"],
        ),
        (
            &["--grid", "controller.gamma=1:2:2", "--metric", "speed"],
            &["--metric `speed`", "settle_time_s_1"],
        ),
        (
            &["--grid", "controller.gamma=1:2:2", "--envelope", "e.csv"],
            &["--envelope is for Monte Carlo"],
        ),
        (&["--grid", "a.b=1:2:2"], &["`a.b`"]),
        (
            &[
                "--grid",
                "controller.gamma=1:2:2",
                "--grid",
                "controller.alpha=1:2:2",
                "--grid",
                "controller.rho=1:2:2",
                "--png",
                "x.png",
            ],
            &["--png", "one or two axes"],
        ),
        (
            &["--grid", "controller.gamma=1:2:2", "--png", "x.jpg"],
            &["--png", ".png"],
        ),
        (
            &[
                "--grid",
                "controller.gamma=1:2:2",
                "--grid",
                "controller.gamma=3:4:2",
            ],
            &["`controller.gamma` is varied twice"],
        ),
        (
            &[
                "--grid",
                "controller.gamma=1:2:2",
                "--set",
                "controller.nope=1",
            ],
            &["controller.nope"],
        ),
        (
            &["--grid", "controller.gamma=1:2:2", "--threads", "0"],
            &["--threads 0"],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["sweep"];
        all.extend_from_slice(args);
        assert_error(&cli(&all), needles);
    }
}

/// A CSV's header's names and its rows' numbers.
type RunCsv = (Vec<String>, Vec<Vec<f64>>);

/// A CSV's columns by name: the header's names and the rows' numbers.
fn numbers(csv: &str) -> RunCsv {
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn an_arms_envelope_is_min_mean_max_of_its_runs_alone() {
    // `panda-table` (a table under the tool, normal (0, 0, -1)) as a Monte Carlo of 3 runs:
    // each run recomputed alone by `run` with its drawn values, the envelope's x1, x2, x3 and
    // fn (the force along the table's unit normal, n . Fe) at every sample time are their min,
    // their mean (the sum in run order over 3) and their max, to the bit.
    let dir = tempfile::tempdir().unwrap();
    let env = dir.path().join("env.csv");
    let base = [
        "-s",
        "panda-table",
        "--set",
        "sim.duration=0.4",
        "--set",
        "sim.record_every=10",
    ];
    let mut args = vec![
        "sweep",
        "--runs",
        "3",
        "--seed",
        "5",
        "--sample",
        "wall.stiffness=uniform:2000:8000",
        "--sample",
        "plant.payload_mass=uniform:0:2",
        "--envelope",
        env.to_str().unwrap(),
    ];
    args.extend_from_slice(&base);
    let rows = table(&ok(&cli(&args)));
    assert_eq!(rows.len(), 3);
    let runs: Vec<RunCsv> = rows
        .iter()
        .map(|row| {
            assert_eq!(field(row, "error"), "", "{row:?}");
            let mut a = vec!["run"];
            a.extend_from_slice(&base);
            let sets = [
                format!("wall.stiffness={}", field(row, "wall.stiffness")),
                format!("plant.payload_mass={}", field(row, "plant.payload_mass")),
            ];
            for s in &sets {
                a.extend(["--set", s.as_str()]);
            }
            a.extend(["--csv", "-"]);
            numbers(&ok(&cli(&a)))
        })
        .collect();
    let (header, env_rows) = numbers(&fs::read_to_string(&env).unwrap());
    assert_eq!(
        header.join(","),
        "t,x1_min,x1_mean,x1_max,x2_min,x2_mean,x2_max,x3_min,x3_mean,x3_max,fn_min,fn_mean,fn_max"
    );
    // 0.4 s recorded every 10 steps of 1 ms: 41 samples.
    assert_eq!(env_rows.len(), 41);
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    let mut pressed = false;
    for (k, er) in env_rows.iter().enumerate() {
        let at = |r: &RunCsv, name: &str| r.1[k][col(&r.0, name)];
        for r in &runs {
            assert_eq!(at(r, "t"), er[0], "sample {k}: the times");
        }
        let quantities = |r: &RunCsv| {
            [
                at(r, "x1"),
                at(r, "x2"),
                at(r, "x3"),
                // n = (0, 0, -1) as the core normalises it, dotted with Fe.
                0.0 * at(r, "fe1") + 0.0 * at(r, "fe2") - at(r, "fe3"),
            ]
        };
        for c in 0..4 {
            let v: Vec<f64> = runs.iter().map(|r| quantities(r)[c]).collect();
            let want = [
                v[0].min(v[1]).min(v[2]),
                (v[0] + v[1] + v[2]) / 3.0,
                v[0].max(v[1]).max(v[2]),
            ];
            assert_eq!(
                &er[1 + 3 * c..4 + 3 * c],
                &want,
                "sample {k}, {}: the envelope against the three runs {v:?}",
                header[1 + 3 * c]
            );
        }
        pressed |= er[11] > 5.0;
    }
    assert!(
        pressed,
        "the tool never pressed on the table: the force proves nothing"
    );
    // Its PNG: one panel per quantity (50 px of title, 420 px a panel), each with its band and
    // mean (blue, the only blue of the figure but the legend's swatches) across most of the
    // time axis.
    let png = env.with_extension("png");
    let f = common::assert_png(&png);
    assert_eq!((f.width, f.height), (1400, 50 + 4 * 420));
    for p in 0..4 {
        let rows = 50 + 420 * p..50 + 420 * (p + 1);
        let blue = |x: usize| {
            rows.clone().any(|y| {
                let c = f.rgb[y * f.width + x];
                i32::from(c[2]) > i32::from(c[0]) + 40
            })
        };
        let span = (0..f.width).filter(|&x| blue(x)).count() as f64 / f.width as f64;
        assert!(
            span > 0.6,
            "panel {p}: the band and mean span {span:.2} of the width"
        );
    }
    // Without a wall the fourth column is the force's size, and a grid has no envelope.
    let rows_csv = dir.path().join("rows.csv");
    let free = [
        "sweep",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.1",
        "--out",
        rows_csv.to_str().unwrap(),
    ];
    let mut args = free.to_vec();
    args.extend([
        "--runs",
        "2",
        "--sample",
        "controller.gamma=uniform:20:40",
        "--envelope",
        "-",
    ]);
    let text = ok(&cli(&args));
    assert!(text.starts_with("t,x1_min,"), "{text}");
    assert!(text
        .lines()
        .next()
        .unwrap()
        .ends_with(",x3_max,fe_abs_min,fe_abs_mean,fe_abs_max"));
    let mut args = free.to_vec();
    args.extend(["--grid", "controller.gamma=20:40:2", "--envelope", "e.csv"]);
    assert_error(&cli(&args), &["--envelope is for Monte Carlo"]);
}
