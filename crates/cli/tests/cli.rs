//! Tests of the built `impedance-lab` binary: outputs, `--set`, errors, `params`, `reproduce`.

use std::fs;
use std::process::{Command, Output};

mod common;

use common::{assert_png, span_of};
use impedance_core::{
    params::SPECS, simulate, Metrics, Params, ParamsBuilder, Scenario, CSV_HEADER,
};

const BIN: &str = env!("CARGO_BIN_EXE_impedance-lab");

fn cli(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The metrics JSON the CLI writes, computed by the core: `scenario` with `--set` pairs.
fn core_metrics(scenario: &str, sets: &[&str]) -> String {
    let mut b = ParamsBuilder::new();
    b.set_value("scenario", serde_json::json!(scenario))
        .unwrap();
    for s in sets {
        let (k, v) = s.split_once('=').unwrap();
        b.set(k, v).unwrap();
    }
    metrics_of(&b.build().unwrap())
}

/// The metrics JSON of the core's run of `p`, with the CLI's final newline.
fn metrics_of(p: &Params) -> String {
    format!("{}\n", Metrics::of(&simulate(p).unwrap()).to_json())
}

/// A failed run: non-zero exit, a message on stderr containing every `needle`, no panic.
fn assert_error(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr: {err}"
    );
    assert_ne!(o.status.code(), Some(101), "a panic exits with 101: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

#[test]
fn run_writes_the_csv_with_the_header_and_5001_rows() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("out.csv");
    let o = cli(&["run", "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(CSV_HEADER));
    assert_eq!(
        CSV_HEADER,
        "t,q1,q2,qd1,qd2,x1,x2,xd1,xd2,xt1,xt2,e1,e2,fe1,fe2,tau1,tau2,s1,s2,v,eta"
    );
    assert_eq!(lines.clone().count(), 5001);
    assert!(lines.all(|l| l.split(',').count() == 21));
    assert!(text.ends_with('\n'));
}

#[test]
fn csv_on_stdout_is_byte_for_byte_the_core_csv() {
    let o = cli(&["run", "--scenario", "paper-3", "--csv", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run = simulate(&Params::preset(Scenario::Paper3)).unwrap();
    assert_eq!(o.stdout, run.to_csv().into_bytes());
}

#[test]
fn without_outputs_run_prints_the_metrics_json() {
    let o = cli(&["run", "--set", "sim.duration=0.2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for k in [
        "max_error_mm",
        "settle_time_s",
        "force_peak_n",
        "force_steady_n",
        "force_steady_analytic_n",
        "torque_peak_nm",
        "torque_rms_nm",
        "eta_final",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!((v["max_error_mm"][0].as_f64().unwrap() - 29.0).abs() < 1e-6);
    assert_eq!(stdout(&o), core_metrics("paper-1", &["sim.duration=0.2"]));
}

#[test]
fn set_overrides_fields_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.json");
    let o = cli(&[
        "run",
        "--scenario",
        "paper-3",
        "--set",
        "sim.duration=0.1",
        "--set",
        "controller.gamma=40",
        "--set",
        "impedance.stiffness=[300,300]",
        "--set",
        "controller.torque_limit=50",
        "--set",
        "controller.torque_limit=null",
        "--set",
        "controller.force_map=inverse",
        "--metrics",
        m.to_str().unwrap(),
        "--dump-params",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = Params::from_json(&stdout(&o)).unwrap();
    assert_eq!(p.scenario, Scenario::Paper3);
    assert!(p.wall.enabled);
    assert_eq!(p.controller.gamma, 40.0);
    assert_eq!(p.impedance.stiffness, [300.0, 300.0]);
    assert_eq!(p.controller.torque_limit, None);
    assert_eq!(
        p.controller.force_map,
        impedance_core::params::ForceMap::Inverse
    );
    // The metrics are the core's of the parameters dumped.
    assert_eq!(fs::read_to_string(&m).unwrap(), metrics_of(&p));
}

#[test]
fn params_file_then_set_and_a_scenario_in_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("p.json");
    fs::write(
        &f,
        r#"{ "scenario": "paper-4", "controller": { "gamma": 70 }, "sim": { "duration": 0.1 } }"#,
    )
    .unwrap();
    let o = cli(&[
        "run",
        "--scenario",
        "paper-1",
        "--params",
        f.to_str().unwrap(),
        "--set",
        "controller.gamma=80",
        "--metrics",
        dir.path().join("m.json").to_str().unwrap(),
        "--dump-params",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = Params::from_json(&stdout(&o)).unwrap();
    assert_eq!(p.scenario, Scenario::Paper4);
    assert_eq!(p.controller.gamma, 80.0);
    assert_eq!(p.sim.duration, 0.1);
}

#[test]
fn torque_limit_clamps_the_torques() {
    let o = cli(&[
        "run",
        "--set",
        "sim.duration=0.2",
        "--set",
        "controller.torque_limit=50",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    // (47) asks for more than 50 N m at both joints at the start: the clamp binds on both.
    assert_eq!(v["torque_peak_nm"], serde_json::json!([50.0, 50.0]));
    assert_eq!(
        stdout(&o),
        core_metrics(
            "paper-1",
            &["sim.duration=0.2", "controller.torque_limit=50"]
        )
    );
    let free = core_metrics("paper-1", &["sim.duration=0.2"]);
    let free: serde_json::Value = serde_json::from_str(&free).unwrap();
    assert!(
        free["torque_peak_nm"][1].as_f64().unwrap() > 100.0,
        "{free}"
    );
}

#[test]
fn unknown_field_is_named() {
    let o = cli(&["run", "--set", "controller.gama=40"]);
    assert_error(&o, &["controller.gama", "unknown"]);
}

#[test]
fn unknown_field_in_a_file_names_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("typo.json");
    fs::write(&f, "{\n  \"wall\": {\n    \"stifness\": 10\n  }\n}\n").unwrap();
    let o = cli(&["run", "--params", f.to_str().unwrap()]);
    assert_error(&o, &["typo.json", "wall.stifness", "line 3, column 5"]);
}

#[test]
fn out_of_range_in_a_file_names_the_file_and_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("range.json");
    fs::write(&f, "{\n  \"controller\": { \"gamma\": -5 }\n}\n").unwrap();
    let o = cli(&["run", "--params", f.to_str().unwrap()]);
    assert_error(
        &o,
        &[
            "range.json",
            "line 2, column 19",
            "controller.gamma",
            "-5",
            "[0, 100000]",
        ],
    );
    // Fixed on the command line: no error.
    let o = cli(&[
        "run",
        "--params",
        f.to_str().unwrap(),
        "--set",
        "controller.gamma=5",
        "--set",
        "sim.duration=0.05",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn out_of_range_names_field_value_and_range() {
    let o = cli(&["run", "--set", "controller.gamma=-1"]);
    assert_error(&o, &["controller.gamma", "-1", "[0, 100000]"]);
    let o = cli(&["run", "--set", "sim.dt=0"]);
    assert_error(&o, &["sim.dt", "0", "[0.000001, 0.1]"]);
}

#[test]
fn wrong_type_and_unknown_scenario_are_errors() {
    let o = cli(&["run", "--set", "controller.gamma=fast"]);
    assert_error(&o, &["controller.gamma"]);
    let o = cli(&["run", "--scenario", "paper-9"]);
    assert_error(&o, &["paper-9"]);
    let o = cli(&["run", "--set", "controller.gamma"]);
    assert_error(&o, &["PATH=VALUE"]);
}

#[test]
fn bad_json_file_gives_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("broken.json");
    fs::write(&f, "{\n  \"controller\": {\n    \"gamma\": 40,,\n  }\n}\n").unwrap();
    let o = cli(&["run", "--params", f.to_str().unwrap()]);
    assert_error(&o, &["broken.json", "line 3", "column"]);
}

#[test]
fn missing_params_file_is_an_error() {
    let o = cli(&["run", "--params", "/nonexistent/p.json"]);
    assert_error(&o, &["/nonexistent/p.json"]);
}

#[test]
fn printed_table_4_is_unreachable() {
    let o = cli(&[
        "run",
        "--set",
        "trajectory.center=[0.0284,0.0403]",
        "--set",
        "trajectory.amplitude=[0.005,0.005]",
        "--set",
        "trajectory.start=[0.0255,0.048]",
    ]);
    assert_error(&o, &["unreachable", "0.0255"]);
}

#[test]
fn params_lists_every_parameter() {
    let o = cli(&["params", "--scenario", "paper-3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for s in SPECS {
        assert!(text.contains(s.path), "missing {}", s.path);
    }
    for c in ["controller.kind", "controller.force_map", "wall.enabled"] {
        assert!(text.contains(c), "missing {c}");
    }
    // paper-3's default: the wall is on, and the unit of the stiffness is shown.
    let wall = text
        .lines()
        .find(|l| l.starts_with("wall.enabled"))
        .unwrap();
    assert!(wall.contains("true"), "{wall}");
    let kd = text
        .lines()
        .find(|l| l.starts_with("impedance.stiffness"))
        .unwrap();
    assert!(kd.contains("N/m") && kd.contains("[100.0,100.0]"), "{kd}");

    let o = cli(&["params", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["numeric"].as_array().unwrap().len(), SPECS.len());
    assert_eq!(v["scenario"], "paper-1");
}

#[test]
fn reproduce_writes_report_data_and_pngs_and_keeps_the_readme() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let readme = dir.path().join("README.md");
    fs::write(
        &readme,
        "# Title\n\nintro\n\n<!-- reproduce:begin -->\nstale\n<!-- reproduce:end -->\n\nafter\n",
    )
    .unwrap();
    let rd = readme.to_str().unwrap();

    let o = cli(&["reproduce", "--check-readme", rd]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "stale block must fail: {}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("out of date"));

    let o = cli(&["reproduce", "--out", out.to_str().unwrap(), "--readme", rd]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = fs::read_to_string(out.join("REPORT.md")).unwrap();
    for needle in [
        "| simulation |",
        "0.909",
        "sim1-tracking-error.png",
        "sim3-force.png",
        "never shows",
    ] {
        assert!(report.contains(needle), "REPORT.md lacks {needle}");
    }
    for n in 1..=4 {
        // Each figure draws the run across the time axis: its curves (measured, and the desired
        // and modified ones drawn over them) span most of the figure's width.
        use impedance_core::palette::{DESIRED, MEASURED, MODIFIED, SECOND};
        for f in ["tracking-error", "tracking", "torque"] {
            let path = out.join(format!("sim{n}-{f}.png"));
            let fig = assert_png(&path);
            let span = span_of(&fig, &[MEASURED, SECOND, DESIRED, MODIFIED]);
            assert!(
                span > 0.6,
                "{}: the curves span {span:.2} of the width",
                path.display()
            );
            // The measured run itself is drawn (not only what covers it).
            assert!(
                span_of(&fig, &[MEASURED]) > 0.01,
                "{}: no measured curve",
                path.display()
            );
        }
        // The data are the core's runs of the paper's presets.
        let p = Params::preset(Scenario::ALL[n - 1]);
        let run = simulate(&p).unwrap();
        let csv = fs::read_to_string(out.join(format!("sim{n}.csv"))).unwrap();
        assert!(
            csv == run.to_csv(),
            "sim{n}.csv is not the core's CSV of paper-{n}"
        );
        let m = fs::read_to_string(out.join(format!("sim{n}-metrics.json"))).unwrap();
        assert_eq!(m, format!("{}\n", Metrics::of(&run).to_json()), "sim{n}");
    }
    for f in [
        "sim3-force",
        "sim4-force",
        "sim2-eta",
        "sim4-eta",
        "real-robot-rates",
        "real-robot-delay",
        "real-robot-noise",
        "sim1-terms",
        "sim3-terms",
        "impedance-push",
        "robustness-sim1-settle",
        "robustness-sim1-torque",
        "robustness-sim1-settle-dt1e-3",
        "robustness-sim3-envelope",
    ] {
        assert_png(&out.join(format!("{f}.png")));
        assert!(
            report.contains(&format!("{f}.png")),
            "REPORT.md lacks {f}.png"
        );
    }
    for needle in [
        "## Would it work on a real robot?",
        "| 250 Hz | **the simulation diverged at t = ",
        "## The anatomy of (47)",
        "param_error_norm",
        "## The impedance the controller achieves",
        "## Robustness: gains and arms",
    ] {
        assert!(report.contains(needle), "REPORT.md lacks {needle}");
    }

    let text = fs::read_to_string(&readme).unwrap();
    assert!(text.starts_with("# Title\n\nintro\n\n<!-- reproduce:begin -->"));
    assert!(text.ends_with("<!-- reproduce:end -->\n\nafter\n"));
    assert!(!text.contains("stale"));
    let table = fs::read_to_string(out.join("reproduction-table.md")).unwrap();
    assert!(text.contains(&table));

    let o = cli(&["reproduce", "--check-readme", rd]);
    assert!(o.status.success(), "fresh block must pass: {}", stderr(&o));

    let o = cli(&[
        "reproduce",
        "--check-readme",
        out.join("REPORT.md").to_str().unwrap(),
    ]);
    assert_error(&o, &["reproduce:begin"]);
}

#[test]
fn terms_append_ten_columns_and_the_default_csv_stays_as_it_was() {
    let o = cli(&["run", "-s", "paper-3", "--csv", "-", "--terms"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(
        header,
        format!("{CSV_HEADER},tm1,tm2,tf1,tf2,tg1,tg2,u1,u2,ur1,ur2")
    );
    let plain = stdout(&cli(&["run", "-s", "paper-3", "--csv", "-"]));
    assert_eq!(
        plain,
        simulate(&Params::preset(Scenario::Paper3))
            .unwrap()
            .to_csv()
    );
    for (with, without) in lines.zip(plain.lines().skip(1)) {
        let cells: Vec<f64> = with.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells.len(), 31);
        // The first 21 columns are the default CSV's, the ten terms add up to tau.
        assert!(with.starts_with(without));
        for j in 0..2 {
            let sum = cells[21 + j] + cells[23 + j] + cells[25 + j] + cells[27 + j] + cells[29 + j];
            assert_eq!(sum, cells[15 + j], "{with}");
        }
    }
    // --terms needs --csv.
    assert_error(&cli(&["run", "--terms"]), &["--csv"]);
}

#[test]
fn run_honours_the_real_robots_parameters_and_says_when_it_diverges() {
    // Each run's metrics are the core's of the same parameters.
    let metrics = |sets: &[&str]| -> serde_json::Value {
        let mut args = vec!["run", "-s", "paper-3", "--set", "sim.duration=0.5"];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = cli(&args);
        assert!(o.status.success(), "{sets:?}: {}", stderr(&o));
        let mut all = vec!["sim.duration=0.5"];
        all.extend_from_slice(sets);
        assert_eq!(stdout(&o), core_metrics("paper-3", &all), "{sets:?}");
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let base = metrics(&[]);
    let sampled = metrics(&["controller.rate_hz=1000"]);
    let noisy = metrics(&[
        "controller.rate_hz=1000",
        "sensor.force_noise=0.5",
        "sensor.seed=4",
    ]);
    assert_ne!(base["torque_rms_nm"], sampled["torque_rms_nm"]);
    assert_ne!(sampled["force_steady_n"], noisy["force_steady_n"]);
    assert!(base["param_error_norm"].as_f64().unwrap() > 2.0);
    assert!(base["apparent_impedance"].is_array());
    let pushed = metrics(&[
        "wall.enabled=false",
        "push.force=[5,0]",
        "push.start=0.2",
        "push.duration=0.2",
    ]);
    assert_eq!(pushed["force_peak_n"].as_f64(), Some(5.0));
    let o = cli(&["run", "-s", "paper-3", "--set", "controller.rate_hz=250"]);
    assert_error(&o, &["diverged at t = 0.0", "rad/s"]);
    let o = cli(&["run", "--set", "controller.rate_hz=3000"]);
    assert_error(&o, &["controller.rate_hz", "whole number of steps"]);
    let o = cli(&["run", "--set", "sensor.velocity_noise=0.1"]);
    assert_error(&o, &["sensor.velocity_noise", "controller.rate_hz"]);
    let o = cli(&[
        "run",
        "--set",
        "controller.rate_hz=1000",
        "--set",
        "controller.delay_ticks=1.5",
    ]);
    assert_error(&o, &["controller.delay_ticks", "1.5", "whole number"]);
    let o = cli(&["run", "--set", "controller.force_map=sideways"]);
    assert_error(&o, &["controller.force_map", "none"]);
}

#[test]
fn classical_runs_with_its_own_terms_and_its_metrics() {
    let o = cli(&[
        "run",
        "-s",
        "paper-3",
        "--set",
        "controller.kind=classical",
        "--set",
        "sim.duration=1",
        "--csv",
        "-",
        "--terms",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(format!("{CSV_HEADER},tm1,tm2,tk1,tk2,tn1,tn2").as_str())
    );
    for line in lines {
        let c: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(c.len(), 27);
        // tau = tm + tk + tn; X~d = Xd (no filter).
        for j in 0..2 {
            assert_eq!(c[21 + j] + c[23 + j] + c[25 + j], c[15 + j], "{line}");
        }
        assert_eq!((c[9], c[10]), (c[7], c[8]), "{line}");
    }
    let o = cli(&["run", "-s", "paper-3", "--set", "controller.kind=classical"]);
    let m: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(m["eta_final"].as_f64(), Some(0.0));
    assert!(m["task_inertia_kg"][0].as_f64().unwrap() > 0.5);
    let o = cli(&["params"]);
    assert!(stdout(&o).contains("robust | adaptive | classical"));
    assert_error(
        &cli(&["run", "--set", "controller.kind=hogan"]),
        &["controller.kind", "classical"],
    );
}

#[test]
fn the_panda_runs_the_classical_law_with_its_own_terms() {
    // docs/model.md §19 on a URDF arm: tm, tk, tn per joint after eta, tau their sum (before a
    // clamp: none here), X~d = Xd; the new names listed with their units.
    let o = cli(&[
        "run",
        "--scenario",
        "panda-free",
        "--set",
        "controller.kind=classical",
        "--set",
        "controller.torque_limit=null",
        "--set",
        "sim.duration=0.05",
        "--csv",
        "-",
        "--terms",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(header[col("eta") + 1], "tm1");
    assert_eq!(header.last(), Some(&"tn7"));
    assert!(!header.contains(&"tf1"));
    for line in lines {
        let c: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        for j in 1..=7 {
            let sum =
                c[col(&format!("tm{j}"))] + c[col(&format!("tk{j}"))] + c[col(&format!("tn{j}"))];
            let tau = c[col(&format!("tau{j}"))];
            assert!((sum - tau).abs() <= 1e-12 * (1.0 + tau.abs()), "{line}");
        }
        assert_eq!(c[col("xt3")], c[col("xd3")], "{line}");
    }
    let o = cli(&["params", "-s", "panda-free"]);
    let listed = stdout(&o);
    for (name, unit) in [
        ("impedance.rot_stiffness", "N m/rad"),
        ("impedance.rot_damping", "N m s/rad"),
        ("impedance.rot_mass", "kg m^2"),
        ("controller.null_damping", "N m s/rad"),
        ("push.torque", "N m"),
    ] {
        let line = listed
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_default();
        assert!(line.contains(unit), "{name}: {line}");
    }
    assert_error(
        &cli(&[
            "run",
            "-s",
            "panda-free",
            "--set",
            "impedance.rot_stiffness=[1,-1,1]",
        ]),
        &["impedance.rot_stiffness[1]", "-1"],
    );
}

#[test]
fn events_from_set_and_from_a_file_are_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("events.json");
    let events = r#"[{"t": 0.25, "path": "plant.m2", "value": 1.8}, {"t": 0.4, "path": "wall.position", "value": 0.255}]"#;
    fs::write(
        &file,
        format!(r#"{{"scenario": "paper-3", "sim": {{"duration": 0.5}}, "events": {events}}}"#),
    )
    .unwrap();
    let a = cli(&["run", "-p", file.to_str().unwrap(), "--csv", "-"]);
    let b = cli(&[
        "run",
        "-s",
        "paper-3",
        "--set",
        "sim.duration=0.5",
        "--set",
        &format!("events={events}"),
        "--csv",
        "-",
    ]);
    assert!(a.status.success() && b.status.success(), "{}", stderr(&a));
    assert_eq!(stdout(&a), stdout(&b));
    let plain = cli(&[
        "run",
        "-s",
        "paper-3",
        "--set",
        "sim.duration=0.5",
        "--csv",
        "-",
    ]);
    assert_ne!(stdout(&a), stdout(&plain));
    // The parameters written back hold the events; the metrics list them with their times.
    let o = cli(&[
        "run",
        "-p",
        file.to_str().unwrap(),
        "--dump-params",
        "-",
        "--metrics",
        "/dev/null",
    ]);
    let dumped: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(dumped["events"][1]["path"], "wall.position");
    let o = cli(&["run", "-p", file.to_str().unwrap()]);
    let m: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(m["events"][0]["t_applied"].as_f64(), Some(0.25));
    // A bad event names itself, in the file too.
    fs::write(
        &file,
        r#"{"events": [{"t": 1, "path": "plant.m2", "value": 0}]}"#,
    )
    .unwrap();
    assert_error(
        &cli(&["run", "-p", file.to_str().unwrap()]),
        &["events[0] (t = 1 s)", "plant.m2", "out of range"],
    );
    assert_error(
        &cli(&[
            "run",
            "--set",
            r#"events=[{"t": 1, "path": "sim.dt", "value": 0.001}]"#,
        ]),
        &["events[0]", "cannot change during a run"],
    );
    let o = cli(&["params", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["lists"][0]["path"], "events");
}

#[test]
fn estimate_urdf_reads_a_second_file_for_the_controllers_model() {
    use impedance_core::arm::{run_to_end, ArmLoop, ArmParams, ArmStepper, UrdfSource};
    use impedance_core::multibody::SHIPPED;
    let panda = SHIPPED.iter().find(|s| s.name == "panda").unwrap().text;
    let text = panda.replace("<mass value=\"0.735522\"/>", "<mass value=\"1.5\"/>");
    let dir = std::env::temp_dir().join(format!("il-estimate-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("heavier.urdf");
    fs::write(&file, &text).unwrap();
    let name = file.display().to_string();
    let set = format!("estimate.urdf={name}");
    let o = cli(&[
        "run",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.2",
        "--set",
        &set,
        "--csv",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut p = ArmParams::preset("panda-free").unwrap();
    p.sim.duration = 0.2;
    let own = stdout(&cli(&[
        "run",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.2",
        "--csv",
        "-",
    ]));
    p.estimate.urdf = Some(name.clone());
    let src = UrdfSource {
        name: &name,
        text: &text,
    };
    let lp = ArmLoop::with_estimate(&p, None, Some(src)).unwrap();
    let want = run_to_end(ArmStepper::from_loop(lp).unwrap())
        .unwrap()
        .csv(false);
    assert_eq!(stdout(&o), want);
    assert_ne!(stdout(&o), own, "the second model changed nothing");
    // A sweep reads it too; a missing file is named.
    let o = cli(&[
        "sweep",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.1",
        "--set",
        &set,
        "--grid",
        "controller.gamma=20:30:2",
    ]);
    assert!(
        o.status.success() && stdout(&o).lines().count() == 3,
        "{}",
        stderr(&o)
    );
    let o = cli(&[
        "run",
        "-s",
        "panda-free",
        "--set",
        "estimate.urdf=/nonexistent/arm.urdf",
    ]);
    assert_error(&o, &["estimate.urdf", "/nonexistent/arm.urdf"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_arms_sweep_draws_its_metric_and_names_a_wrong_one() {
    let dir = std::env::temp_dir().join(format!("il-arm-png-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    let line = dir.join("line.png");
    let o = cli(&[
        "sweep",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.1",
        "--grid",
        "controller.gamma=10:50:3",
        "--metric",
        "max_error_after_50ms_mm",
        "--png",
        line.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_png(&line);
    // The CSV is the one without --png.
    let plain = cli(&[
        "sweep",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.1",
        "--grid",
        "controller.gamma=10:50:3",
    ]);
    assert_eq!(stdout(&o), stdout(&plain));
    let heat = dir.join("heat.png");
    let o = cli(&[
        "sweep",
        "-s",
        "panda-free",
        "--set",
        "sim.duration=0.1",
        "--grid",
        "controller.gamma=10:50:2",
        "--grid",
        "impedance.stiffness[2]=50:150:2",
        "--metric",
        "torque_peak_nm_4",
        "--png",
        heat.to_str().unwrap(),
        "--out",
        dir.join("heat.csv").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_png(&heat);
    for (metric, want) in [
        ("settle_time_s_9", "is not a metric column"),
        ("controller.gamma", "is not a metric"),
    ] {
        let o = cli(&[
            "sweep",
            "-s",
            "panda-free",
            "--set",
            "sim.duration=0.1",
            "--grid",
            "controller.gamma=10:50:2",
            "--metric",
            metric,
            "--png",
            dir.join("bad.png").to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(want), "{metric}: {}", stderr(&o));
    }
    let _ = fs::remove_dir_all(&dir);
}
