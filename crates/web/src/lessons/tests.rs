//! The lessons' tests: every file is well formed, and every question discriminates. On the run
//! its answer describes, the answer's checks hold and every wrong choice has a check that
//! fails; on the counterfactual run the lesson names, the wrong choice's checks hold and one of
//! the answer's fails; the explanation renders from the runs. The engine's own parts (the
//! expressions, their values on hand-made runs, the templates) are tested on known answers.

use super::check::{Measured, Stat};
use super::explain::{self, Digits, Format, Piece};
use super::validate::{
    duplicate_names, misplaced_prerequisites, numbers_outside_placeholders, problems, Names,
};
use super::*;
use crate::plot::PlotKind;
use impedance_core::record::{Column, Sample};
use impedance_core::{Run, Scenario};

fn plots() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = PlotKind::ALL.iter().map(|k| k.name()).collect();
    out.extend(ARM_CARDS);
    out
}

/// A URDF arm's cards (`data-card` of components/robot.rs): its plots, its 3-D view, its metrics.
const ARM_CARDS: [&str; 11] = [
    "arm-x",
    "arm-y",
    "arm-z",
    "arm-force",
    "arm-orientation",
    "arm-torques",
    "arm-lyapunov",
    "arm-eta",
    "arm-terms",
    "arm-view",
    "arm-metrics",
];

#[test]
fn the_arm_s_cards_are_its_plots_view_and_metrics() {
    let plots: Vec<String> = crate::robot::plots::ArmPlot::ALL
        .iter()
        .map(|k| format!("arm-{}", k.name()))
        .chain(["arm-view".to_string(), "arm-metrics".to_string()])
        .collect();
    assert_eq!(plots, ARM_CARDS);
}

fn view_exists(plot: &str, view: &str) -> bool {
    PlotKind::from_name(plot).is_some_and(|k| k.view_named(view).is_some())
}

fn problems_with(l: &Lesson, controls: &[&str]) -> Vec<String> {
    let plots = plots();
    problems(
        l,
        &Names {
            plots: &plots,
            controls,
            view: &view_exists,
        },
    )
}

#[test]
fn every_file_parses_and_is_listed() {
    let lessons = all().as_ref().expect("every lesson parses");
    assert!(lessons.len() >= 6, "at least six lessons");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../lessons");
    let mut on_disk: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = FILES.iter().map(|(f, _)| f.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "every lessons/*.toml is in FILES");
    assert_eq!(
        duplicate_names(lessons),
        Vec::<String>::new(),
        "names are unique"
    );
    assert_eq!(
        misplaced_prerequisites(lessons),
        Vec::<String>::new(),
        "the order builds up"
    );
    for (f, _) in FILES {
        let l = lessons.iter().find(|l| format!("{}.toml", l.name) == *f);
        assert!(l.is_some(), "{f}: the file is named after its lesson");
    }
}

/// A lesson of one step, for the tests of the engine.
fn lesson(name: &str) -> Lesson {
    let text = format!(
        r#"
name = "{name}"
title = "t"
summary = "s"
objectives = ["o"]
teacher = "n"
[[steps]]
title = "t"
text = "x"
look = ["force"]
[steps.question]
prompt = "?"
answer = 1
explain = "e"
counterfactual = {{ choice = 2, set = {{ "controller.gamma" = 1 }} }}
[[steps.question.choices]]
text = "a"
checks = [{{ what = "eta_final", min = 0 }}]
[[steps.question.choices]]
text = "b"
checks = [{{ what = "eta_final", max = 0 }}]
"#
    );
    parse("t.toml", &text).unwrap()
}

#[test]
fn duplicate_names_are_found_wherever_they_are() {
    let ls = [
        lesson("a"),
        lesson("b"),
        lesson("a"),
        lesson("c"),
        lesson("b"),
    ];
    assert_eq!(duplicate_names(&ls), vec!["a".to_string(), "b".to_string()]);
    assert!(duplicate_names(&[lesson("a"), lesson("b")]).is_empty());
}

#[test]
fn every_lesson_is_well_formed() {
    let controls = crate::controls::control_names();
    let controls: Vec<&str> = controls.iter().map(String::as_str).collect();
    for l in list() {
        let p = problems_with(l, &controls);
        assert!(p.is_empty(), "lesson {}: {p:#?}", l.name);
    }
}

#[test]
fn problems_are_found() {
    let bad = parse(
        "bad.toml",
        r#"
name = "Bad Name"
title = "t"
summary = "s"
[[steps]]
title = "t"
text = "x"
setup = { "controller.nope" = 1, "controller.gamma" = -1 }
look = ["nowhere"]
controls = ["nothing"]
views = { error = "sideways" }
[steps.question]
prompt = "?"
answer = 2
explain = "It is 4.2 N, {nothing}, {e1:x3}"
setup_checks = [{ what = "eta_final", min = 0 }]
counterfactual = { choice = 2 }
[[steps.question.choices]]
text = "only one"
checks = [{ what = "bogus(x1)", min = 1 }, { what = "x1" }, { what = "max(x1, 2, 1)", min = 0 }, { name = "BIG", what = "eta_final", min = 2, max = 1 }]
"#,
    )
    .unwrap();
    let p = problems_with(&bad, &["controller.gamma"]);
    for needle in [
        "name `Bad Name`",
        "setup:",
        "look: no plot",
        "controls: no control",
        "views: plot `error`",
        "1 choices",
        "answer 2",
        "no function `bogus`",
        "needs min/max",
        "window",
        "min above max",
        "name `BIG`",
        "only the answer's checks are quoted",
        "setup_checks need a reveal",
        "setup_checks: `eta_final` has no name",
        "counterfactual: choice 2",
        "explain: format `x3`",
        "0 objectives",
        "no teacher notes",
    ] {
        assert!(p.iter().any(|m| m.contains(needle)), "{needle}: {p:#?}");
    }
    let mut t = lesson("t");
    t.steps[0].question.explain = "It is 4.2 N after {t} s: {nope}, {controller.rho}.".into();
    t.steps[0].question.choices[0].checks[0].name = Some("t".into());
    t.steps[0].question.choices[0].checks.push(Check {
        name: Some("unused".into()),
        what: "eta_final".into(),
        min: Some(0.0),
        ..Check::default()
    });
    let p = problems_with(&t, &[]);
    for needle in [
        "the number `4.2` is written out",
        "`{nope}` names no check",
        "check `unused` is named but the explanation never quotes it",
    ] {
        assert!(p.iter().any(|m| m.contains(needle)), "{needle}: {p:#?}");
    }
    assert!(
        !p.iter().any(|m| m.contains("`{controller.rho}` names")),
        "{p:#?}"
    );
    let mut same = lesson("same");
    same.steps[0].question.counterfactual.set.clear();
    let p = problems_with(&same, &[]);
    assert!(
        p.iter().any(|m| m.contains("the answer's own run")),
        "{p:#?}"
    );
    let (mut first, mut second) = (lesson("first"), lesson("second"));
    first.prerequisites = vec!["second".into()];
    second.prerequisites = vec!["first".into(), "nowhere".into()];
    assert_eq!(
        misplaced_prerequisites(&[first, second]),
        [
            "first: prerequisite `second` is not an earlier lesson",
            "second: prerequisite `nowhere` is not an earlier lesson"
        ]
    );
    assert!(parse("x.toml", "name = 1")
        .unwrap_err()
        .starts_with("lessons/x.toml"));
}

#[test]
fn expressions_parse() {
    assert_eq!(Expr::parse("fails"), Ok(Expr::Fails));
    assert_eq!(Expr::parse("predicted_radius"), Ok(Expr::Radius));
    assert_eq!(
        Expr::parse("max_error_mm[0]"),
        Ok(Expr::Metric("max_error_mm[0]".into()))
    );
    assert_eq!(
        Expr::parse("rms(tm1, 0.2)"),
        Ok(Expr::Stat {
            stat: Stat::Rms,
            column: Column::Tm1,
            from: 0.2,
            to: None
        })
    );
    assert_eq!(
        Expr::parse("std(fe1, 1, 5)"),
        Ok(Expr::Stat {
            stat: Stat::Std,
            column: Column::Fe1,
            from: 1.0,
            to: Some(5.0)
        })
    );
    assert_eq!(Expr::parse("pull_mm(0.05)"), Ok(Expr::Pull(0.05)));
    for bad in [
        "max(nope)",
        "max(x1",
        "max(x1, 1, 1)",
        "max(x1, 2, 1)",
        "max(x1, -1)",
        "max(x1, nan)",
        "max(x1, 0, inf)",
        "max(x1, 0, 1, 2)",
        "pull_mm()",
        "pull_mm(0.05, 1)",
        "median(x1)",
        "a b",
        "",
    ] {
        assert!(Expr::parse(bad).is_err(), "{bad}");
    }
    let v = serde_json::json!({"a": [{"b": 2.5}, null], "c": null});
    use super::check::{json_at, At};
    assert_eq!(json_at(&v, "a[0].b"), At::Found(&serde_json::json!(2.5)));
    assert_eq!(json_at(&v, "a[3].b"), At::Missing);
    assert_eq!(json_at(&v, "a[1].b"), At::Null("a[1]"));
    assert_eq!(json_at(&v, "c"), At::Null("c"));
    assert_eq!(json_at(&v, "d"), At::Missing);
    assert_eq!(json_at(&v, "a[x]"), At::Missing);
}

/// A run of `n` samples 1 ms apart with `e1` and `fe1` from `f(t)`, the rest of a paper-1
/// start.
fn synthetic(n: usize, f: impl Fn(f64) -> f64) -> Run {
    let mut params = Params::preset(Scenario::Paper1);
    params.sim.duration = (n - 1) as f64 * 1e-3;
    let template = impedance_core::simulate(&{
        let mut p = params.clone();
        p.sim.duration = 1e-3;
        p
    })
    .unwrap()
    .samples[0];
    let samples = (0..n)
        .map(|k| {
            let t = k as f64 * 1e-3;
            Sample {
                t,
                e: [f(t), 0.0],
                fe: [f(t), 0.0],
                ..template
            }
        })
        .collect();
    Run { params, samples }
}

fn check(what: &str, min: Option<f64>, max: Option<f64>) -> Check {
    Check {
        what: what.into(),
        min,
        max,
        ..Check::default()
    }
}

#[test]
fn statistics_of_a_known_column() {
    // fe1 = t over 0..1 s: 1001 samples.
    let o = Outcome::from_run(synthetic(1001, |t| t));
    let v = |w: &str| match o.value(&Expr::parse(w).unwrap()).unwrap() {
        Measured::Number(v) => v,
        m => panic!("{w}: {m:?}"),
    };
    assert_eq!(v("max(fe1)"), 1.0);
    assert_eq!(v("min(fe1, 0.5)"), 0.5);
    assert_eq!(v("final(fe1, 0, 0.25)"), 0.25);
    assert!((v("mean(fe1)") - 0.5).abs() < 1e-12);
    // rms of t over [0, 1]: sqrt(mean t^2) = sqrt(sum k^2 / 1001) / 1000.
    let want = (((1000.0 * 1001.0 * 2001.0) / 6.0) / 1001.0f64).sqrt() / 1000.0;
    assert!((v("rms(fe1)") - want).abs() < 1e-12);
    // std of a uniform grid of 1001 points on [0, 1]: sqrt((n^2 - 1) / 12) / 1000.
    let want = ((1001.0f64 * 1001.0 - 1.0) / 12.0).sqrt() / 1000.0;
    assert!((v("std(fe1)") - want).abs() < 1e-12);
    let neg = Outcome::from_run(synthetic(11, |t| -t));
    assert_eq!(
        neg.value(&Expr::parse("max_abs(fe1)").unwrap()),
        Ok(Measured::Number(0.01))
    );
    assert_eq!(Stat::Final.of(&[3.0, 1.0, 2.0]), 2.0);
    // The largest fall from a running maximum: 3 to 1, then 4 to 0.5.
    assert_eq!(Stat::Drop.of(&[3.0, 1.0, 4.0, 0.5, 2.0]), 3.5);
    assert_eq!(v("drop(fe1)"), 0.0);
}

/// A step response read off a known column, and the linear models' values of a setup.
#[test]
fn step_responses_and_model_values() {
    // fe1 rises from 0 to 1 by 0.1 s, jumps to 1.1 and falls back to 1 by 0.2 s: overshoot 10 %.
    let f = |t: f64| {
        if t < 0.1 {
            t / 0.1
        } else if t < 0.2 {
            1.0 + 0.1 * (1.0 - (t - 0.1) / 0.1)
        } else {
            1.0
        }
    };
    let o = Outcome::from_run(synthetic(501, f));
    let v = |w: &str| o.value(&Expr::parse(w).unwrap()).unwrap().number().unwrap();
    assert!((v("overshoot_pct(fe1, 0, 0.5)") - 10.0).abs() < 1e-9);
    // Within 2 % of the final value from 0.18 s on.
    let settle = v("step_settle_s(fe1, 0, 0.5)");
    assert!((0.175..=0.185).contains(&settle), "{settle}");
    assert!(o
        .value(&Expr::parse("overshoot_pct(fe1, 0, 0.9)").unwrap())
        .is_err());
    for bad in [
        "overshoot_pct(fe1, 0)",
        "step_settle_s(nope, 0, 1)",
        "overshoot_pct(fe1, 1, 0)",
    ] {
        assert!(Expr::parse(bad).is_err(), "{bad}");
    }
    // Sim 3: zeta = 60 / (2 sqrt(100)) = 3 free, 60 / (2 sqrt(1100)) in contact; no hold gain
    // for the continuous loop, and mu_max about 2.1 for Table 2's model.
    let sim3 = Outcome::new(Params::preset(Scenario::Paper3));
    let m = |w: &str| sim3.value(&Expr::parse(w).unwrap()).unwrap();
    assert_eq!(m("zeta_free[0]"), Measured::Number(3.0));
    let c = m("zeta_contact").number().unwrap();
    assert!((c - 60.0 / (2.0 * 1100f64.sqrt())).abs() < 1e-12);
    assert!(matches!(m("hold_gain"), Measured::Absent(_)));
    let mu = m("inertia_overestimate").number().unwrap();
    assert!((2.0..2.3).contains(&mu), "{mu}");
}

/// (38) bounds Delta A by eta; the bound |p - p^| <= rho is the paper's third, unnumbered
/// assumption. No lesson text and no panel of the page may tie (38) to rho: a sentence that
/// names (38) with rho also names eta, the bound (38) is about.
#[test]
fn equation_38_is_never_the_rho_bound() {
    let anatomy = include_str!("../components/anatomy.rs");
    let mut texts: Vec<String> = vec![anatomy.to_string()];
    for l in super::list() {
        texts.push(l.summary.clone());
        texts.push(l.teacher.clone());
        texts.extend(l.objectives.iter().cloned());
        for s in &l.steps {
            texts.extend([
                s.text.clone(),
                s.question.prompt.clone(),
                s.question.explain.clone(),
            ]);
            texts.extend(s.question.choices.iter().map(|c| c.text.clone()));
        }
    }
    let wrong: Vec<&str> = texts
        .iter()
        .flat_map(|t| t.split(['.', '\n']))
        .filter(|sentence| {
            sentence.contains("(38)")
                && (sentence.contains('ρ') || sentence.contains("rho"))
                && !sentence.contains('η')
        })
        .collect();
    assert!(wrong.is_empty(), "(38) named as the rho bound: {wrong:?}");
}

/// NaN, empty windows and windows outside the run are errors, never a pass.
#[test]
fn a_check_that_cannot_be_measured_is_an_error() {
    let o = Outcome::from_run(synthetic(1001, |t| t));
    let judge = |c: Check| c.judge(&o, &o);
    // The window 1.5..2 s lies outside the 1 s run; 0.4005..0.4008 s holds no sample.
    for what in [
        "final(x1, 1.5, 2)",
        "max(fe1, 0, 2)",
        "mean(fe1, 0.4005, 0.4008)",
    ] {
        let r = judge(check(what, Some(-1e9), Some(1e9)));
        assert!(r.is_err(), "{what}: {r:?}");
    }
    assert!(judge(check("no_such_metric", Some(0.0), None)).is_err());
    assert!(judge(check("max_error_mm[7]", Some(0.0), None)).is_err());
    assert!(judge(check("eta_final", Some(f64::NAN), None)).is_err());
    let nan = Outcome::from_run(synthetic(11, |t| if t > 0.005 { f64::NAN } else { t }));
    for what in ["max(fe1)", "final(fe1)", "mean(e1, 0.004)"] {
        let r = check(what, Some(-1e9), Some(1e9)).judge(&nan, &nan);
        assert!(
            r.as_ref().is_err_and(|e| e.contains("NaN")),
            "{what}: {r:?}"
        );
    }
    // NaN in a metric (the mean of a NaN column): an error, not a null.
    let r = check("force_steady_n", Some(-1e9), None).judge(&nan, &nan);
    assert!(r.is_err_and(|e| e.contains("NaN")));
}

#[test]
fn bounds_hold_inclusively_and_a_missing_value_fails() {
    let o = Outcome::from_run(synthetic(1001, |t| t));
    let holds = |c: Check| c.judge(&o, &o).unwrap().holds;
    assert!(holds(check("max(fe1)", Some(1.0), Some(1.0))));
    assert!(!holds(check("max(fe1)", Some(1.0 + 1e-12), None)));
    assert!(!holds(check("max(fe1)", None, Some(1.0 - 1e-12))));
    // e1 = t never settles within 1 mm: no settling time, so no claim about it holds.
    let settle = check("settle_time_s[0]", Some(0.0), Some(1e9));
    let j = settle.judge(&o, &o).unwrap();
    assert!(!j.holds && j.value.is_none(), "{j:?}");
    // A ratio to the same run is 1.
    let ratio = Check {
        what: "max(fe1)".into(),
        ratio_min: Some(1.0),
        ratio_max: Some(1.0),
        ..Check::default()
    };
    assert!(ratio.judge(&o, &o).unwrap().holds);
    // A run that succeeds does not fail.
    let fails = Check {
        what: "fails".into(),
        equals: Some("Divergence".into()),
        ..Check::default()
    };
    let j = fails.judge(&o, &o).unwrap();
    assert!(!j.holds && j.value.is_none(), "{j:?}");
}

#[test]
fn a_failed_run_has_no_values_and_its_failure_time() {
    let mut p = Params::preset(Scenario::Paper3);
    p.controller.rate_hz = Some(250.0);
    let o = Outcome::new(p);
    let fails = Check {
        what: "fails".into(),
        equals: Some("Divergence".into()),
        ..Check::default()
    };
    let j = fails.judge(&o, &o).unwrap();
    let t = j.value.expect("a divergence has a time");
    assert!(j.holds && t > 0.0 && t < 0.1, "{j:?}");
    let other = Check {
        equals: Some("Singular".into()),
        ..fails
    };
    assert!(!other.judge(&o, &o).unwrap().holds);
    let j = check("force_steady_n", Some(-1e9), None)
        .judge(&o, &o)
        .unwrap();
    assert!(!j.holds && j.why.starts_with("Divergence"), "{j:?}");
}

#[test]
fn numbers_are_written_as_their_formats_say() {
    let f = |s: &str, v: f64| Format::parse(s).unwrap().write(v);
    assert_eq!(f("", 0.0371), "0.0371");
    assert_eq!(f("", 1341.2), "1340");
    assert_eq!(f(".0", 1341.2), "1341");
    assert_eq!(f("3s", 13912.0), "13,900");
    assert_eq!(f(".0", 25000.0), "25,000");
    assert_eq!(f(".3", 0.9116), "0.912");
    assert_eq!(f("e3.3", 4.31e-5), "0.043");
    assert_eq!(f("e-1.1", 42.3), "4.2");
    assert_eq!(f("2s", 0.0999), "0.10");
    assert_eq!(f(".2", -0.001), "0.00");
    assert_eq!(f(".1", -2.25), "−2.2");
    assert_eq!(f("1s", 9.6), "10");
    assert_eq!(
        Format::parse("e3.1"),
        Ok(Format {
            shift: 3,
            digits: Digits::Decimals(1)
        })
    );
    for bad in ["x", "e", "3", ".", "e3x", "99s", ".99"] {
        assert!(Format::parse(bad).is_err() || bad == "e", "{bad}");
    }
}

#[test]
fn templates_parse_and_numbers_must_be_quoted() {
    let p = explain::parse("At {force:.3} N (Sim 3, (47), x1) {controller.rho}.").unwrap();
    assert_eq!(
        p,
        vec![
            Piece::Text("At "),
            Piece::Value("force", Format::parse(".3").unwrap()),
            Piece::Text(" N (Sim 3, (47), x1) "),
            Piece::Value("controller.rho", Format::default()),
            Piece::Text("."),
        ]
    );
    assert!(numbers_outside_placeholders(&p).is_empty());
    for (text, want) in [
        ("η̂ = φ̂1 + φ̂2 |q̇| in (14)-(15), Table 2, §16", vec![]),
        (
            "about 0.5 s, 10 ms and 1,000 N m",
            vec!["0.5", "10", "1", "000"],
        ),
        ("r² = 0.999.", vec!["0.999"]),
    ] {
        let p = explain::parse(text).unwrap();
        assert_eq!(numbers_outside_placeholders(&p), want, "{text}");
    }
    for bad in ["{", "}", "{a", "{a b}", "{}", "{a:zz}"] {
        assert!(explain::parse(bad).is_err(), "{bad}");
    }
}

/// Every question discriminates. On the answer's run its checks hold, the setup's checks
/// hold on the setup's run, and every wrong choice has a check that fails; on the
/// counterfactual run the wrong choice it names holds and an answer's check fails; the
/// explanation renders from the runs.
#[test]
fn every_question_discriminates() {
    let mut failures = Vec::new();
    for l in list() {
        for (i, s) in l.steps.iter().enumerate() {
            let at = format!("{} step {}", l.name, i + 1);
            step_failures(&at, s, &mut failures);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Every lesson with variants discriminates on the variants of seeds 1 to 3 too, and its seeds
/// draw different numbers.
#[test]
fn every_variant_discriminates() {
    let mut failures = Vec::new();
    let mut varied = 0;
    for l in list().iter().filter(|l| !l.variants.is_empty()) {
        varied += 1;
        let drawn: std::collections::BTreeSet<String> = (1..=8)
            .map(|seed| format!("{:?}", l.drawn(seed).unwrap()))
            .collect();
        assert!(drawn.len() > 1, "{}: the seeds all draw the same", l.name);
        for seed in 1..=3 {
            let v = match l.variant(seed) {
                Ok(v) => v,
                Err(e) => {
                    failures.push(format!("{} seed {seed}: {e}", l.name));
                    continue;
                }
            };
            println!("{} seed {seed}: {:?}", l.name, l.drawn(seed).unwrap());
            for (i, s) in v.steps.iter().enumerate() {
                let at = format!("{} seed {seed} step {}", l.name, i + 1);
                step_failures(&at, s, &mut failures);
            }
        }
    }
    assert!(varied >= 2, "at least two lessons have variants");
    assert!(failures.is_empty(), "{failures:#?}");
}

/// What is wrong with a step's question on its runs (see [`every_question_discriminates`]).
fn step_failures(at: &str, s: &Step, failures: &mut Vec<String>) {
    let q = &s.question;
    let runs = match s.runs() {
        Ok(r) => r,
        Err(e) => {
            failures.push(format!("{at}: {e}"));
            return;
        }
    };
    match q.kind() {
        Kind::Choice => {}
        Kind::Numeric => return numeric_failures(at, s, &runs, failures),
        Kind::Task => return task_failures(at, s, &runs, failures),
    }
    {
        {
            let judge = |c: &Check, run: &Outcome| {
                c.judge(run, &runs.setup)
                    .map_err(|e| format!("`{}`: {e}", c.what))
            };
            let Some(answer) = s.answer() else {
                failures.push(format!("{at}: no answer"));
                return;
            };
            for c in &answer.checks {
                match judge(c, runs.answer()) {
                    Ok(j) if j.holds => println!("{at}: answer `{}`: {}", c.what, j.why),
                    Ok(j) => failures.push(format!("{at}: answer: `{}`: {}", c.what, j.why)),
                    Err(e) => failures.push(format!("{at}: answer: {e}")),
                }
            }
            for c in &q.setup_checks {
                match judge(c, &runs.setup) {
                    Ok(j) if j.holds => println!("{at}: setup `{}`: {}", c.what, j.why),
                    Ok(j) => failures.push(format!("{at}: setup: `{}`: {}", c.what, j.why)),
                    Err(e) => failures.push(format!("{at}: setup: {e}")),
                }
            }
            for (k, choice) in q.choices.iter().enumerate() {
                if k + 1 == q.answer {
                    continue;
                }
                let verdicts: Vec<_> = choice
                    .checks
                    .iter()
                    .map(|c| judge(c, runs.answer()))
                    .collect();
                if let Some(Err(e)) = verdicts.iter().find(|v| v.is_err()) {
                    failures.push(format!("{at}: choice {}: {e}", k + 1));
                } else if verdicts.iter().flatten().all(|j| j.holds) {
                    failures.push(format!(
                        "{at}: choice {} (\"{}\") is true of the answer's run too",
                        k + 1,
                        choice.text
                    ));
                }
            }
            // The counterfactual: its wrong choice holds, one of the answer's checks fails.
            let cf = runs.counterfactual();
            let k = q.counterfactual.choice.unwrap_or(0);
            if let Some(choice) = q.choices.get(k.wrapping_sub(1)) {
                for c in &choice.checks {
                    match judge(c, cf) {
                        Ok(j) if j.holds => {}
                        Ok(j) => failures.push(format!(
                            "{at}: the counterfactual is not the run choice {k} describes: `{}`: {}",
                            c.what, j.why
                        )),
                        Err(e) => failures.push(format!("{at}: counterfactual: {e}")),
                    }
                }
            }
            let verdicts: Vec<_> = answer.checks.iter().map(|c| (c, judge(c, cf))).collect();
            let failing: Vec<String> = verdicts
                .iter()
                .filter_map(|(c, v)| match v {
                    Ok(j) if !j.holds => Some(format!("`{}`: {}", c.what, j.why)),
                    _ => None,
                })
                .collect();
            if let Some((_, Err(e))) = verdicts.iter().find(|(_, v)| v.is_err()) {
                failures.push(format!("{at}: counterfactual: {e}"));
            } else if failing.is_empty() {
                failures.push(format!(
                    "{at}: every check of the answer holds on the counterfactual run too: they do not discriminate"
                ));
            } else {
                println!("{at}: counterfactual fails {}", failing.join("; "));
            }
            match explain::render(s, &runs) {
                Ok(text) => println!("{at}: explain: {text}"),
                Err(e) => failures.push(format!("{at}: explain: {e}")),
            }
        }
    }
}

/// A numeric prediction: its value exists on the answer's run, the setup's checks hold, and the
/// counterfactual run's value lies outside the tolerance (a student who predicted that run is
/// graded wrong); the explanation renders.
fn numeric_failures(at: &str, s: &Step, runs: &StepRuns, failures: &mut Vec<String>) {
    let q = &s.question;
    let Some(n) = &q.numeric else { return };
    for c in &q.setup_checks {
        match c.judge(&runs.setup, &runs.setup) {
            Ok(j) if j.holds => {}
            Ok(j) => failures.push(format!("{at}: setup: `{}`: {}", c.what, j.why)),
            Err(e) => failures.push(format!("{at}: setup: {e}")),
        }
    }
    let (answer, cf) = match (n.value(runs.answer()), n.value(runs.counterfactual())) {
        (Ok(a), Ok(c)) => (a, c),
        (a, c) => {
            failures.push(format!("{at}: numeric: answer {a:?}, counterfactual {c:?}"));
            return;
        }
    };
    let graded = n.grade(runs, answer).unwrap();
    assert!(graded.right, "{at}: the run's own value is right");
    let band = n.band(answer);
    if (cf - answer).abs() <= band {
        failures.push(format!(
            "{at}: numeric: the counterfactual's {cf} is within {band} of the answer's {answer}: it does not discriminate"
        ));
    } else {
        println!("{at}: numeric {answer} ± {band}, counterfactual {cf}");
    }
    match n.grade(runs, cf) {
        Ok(g) if !g.right => {}
        g => failures.push(format!(
            "{at}: numeric: the counterfactual's value graded {g:?}"
        )),
    }
    match explain::render(s, runs) {
        Ok(text) => println!("{at}: explain: {text}"),
        Err(e) => failures.push(format!("{at}: explain: {e}")),
    }
}

/// A design task: every goal holds on the solution's run, and a goal fails on the
/// counterfactual run (by default the setup's: the task is not met before the student tunes);
/// the feedback names the goal missed; the explanation renders.
fn task_failures(at: &str, s: &Step, runs: &StepRuns, failures: &mut Vec<String>) {
    let Some(t) = &s.question.task else { return };
    match t.grade(runs.answer()) {
        Ok(goals) if goals.iter().all(|g| g.met) => {
            for g in &goals {
                println!("{at}: solution: {}", g.feedback);
            }
        }
        Ok(goals) => failures.push(format!("{at}: the solution misses a goal: {goals:#?}")),
        Err(e) => failures.push(format!("{at}: task: {e}")),
    }
    match t.grade(runs.counterfactual()) {
        Ok(goals) if goals.iter().any(|g| !g.met) => {
            for g in goals.iter().filter(|g| !g.met) {
                assert!(g.feedback.contains("missed"), "{}", g.feedback);
                println!("{at}: counterfactual: {}", g.feedback);
            }
        }
        Ok(_) => failures.push(format!(
            "{at}: every goal is met on the counterfactual run too: the task does not discriminate"
        )),
        Err(e) => failures.push(format!("{at}: task: {e}")),
    }
    match explain::render(s, runs) {
        Ok(text) => println!("{at}: explain: {text}"),
        Err(e) => failures.push(format!("{at}: explain: {e}")),
    }
}

/// The page's explanation is the engine's, rendered from the same runs.
#[test]
fn the_page_shows_the_rendered_explanation() {
    let (i, l) = find("contact-force").unwrap();
    let text = explained(i, 0, None).unwrap();
    assert_eq!(Ok(text.clone()), explain::explain(&l.steps[0]));
    assert!(!text.contains('{'), "{text}");
    let runs = l.steps[0].runs().unwrap();
    let force = runs
        .answer()
        .value(&Expr::parse("force_steady_n").unwrap())
        .unwrap()
        .number()
        .unwrap();
    assert!(
        text.contains(&Format::parse(".3").unwrap().write(force)),
        "{text}: {force}"
    );
    assert!(explained(99, 0, None).is_err());
}

#[test]
fn a_seed_draws_the_same_numbers_within_the_range() {
    let r = Range {
        min: 0.25,
        max: 0.4,
        step: 0.05,
        steps: vec![],
    };
    assert_eq!(r.count(), Ok(4));
    assert_eq!(r.at(3), 0.4);
    let drawn: Vec<f64> = (0..64)
        .map(|seed| variant::draw(seed, "check.settle.max", &r).unwrap())
        .collect();
    assert!(
        drawn.iter().all(|v| [0.25, 0.3, 0.35, 0.4].contains(v)),
        "{drawn:?}"
    );
    for v in [0.25, 0.3, 0.35, 0.4] {
        assert!(drawn.contains(&v), "{v} is never drawn: {drawn:?}");
    }
    assert_eq!(
        variant::draw(7, "check.settle.max", &r),
        variant::draw(7, "check.settle.max", &r)
    );
    for bad in [(1.0, 0.0, 0.1), (0.0, 1.0, 0.0), (0.0, f64::NAN, 0.1)] {
        let r = Range {
            min: bad.0,
            max: bad.1,
            step: bad.2,
            steps: vec![],
        };
        assert!(r.count().is_err(), "{bad:?}");
    }
    // A variant sets the drawn bound on its check and the drawn parameter in its steps only.
    let (_, l) = find("damping-ratio").unwrap();
    let v = l.variant(5).unwrap();
    let d = l.drawn(5).unwrap();
    let goal = |l: &Lesson| {
        l.steps[3].question.task.as_ref().unwrap().goals[0]
            .check
            .max
    };
    assert_eq!(goal(&v), Some(d["check.settle.max"]));
    assert_eq!(goal(l), Some(0.3));
    let (_, c) = find("contact-force").unwrap();
    let v = c.variant(5).unwrap();
    let k = serde_json::json!(c.drawn(5).unwrap()["wall.stiffness"]);
    assert_eq!(v.steps[7].setup.get("wall.stiffness"), Some(&k));
    assert_eq!(v.steps[0].setup, c.steps[0].setup);
    let mut bad = lesson("bad");
    bad.variants.insert("check.nothing.max".into(), r);
    assert!(bad.variant(1).unwrap_err().contains("no check named"));
    assert!(problems_with(&bad, &[])
        .iter()
        .any(|p| p.contains("no check named")));
}

#[test]
fn a_prediction_is_graded_within_its_tolerance() {
    let (_, l) = find("contact-force").unwrap();
    let s = &l.steps[7];
    let n = s.question.numeric.as_ref().unwrap();
    let runs = s.runs().unwrap();
    let v = n.value(runs.answer()).unwrap();
    let band = n.band(v);
    assert!(band >= 0.005 && band >= 0.01 * v.abs());
    assert!(n.grade(&runs, v + 0.99 * band).unwrap().right);
    assert!(n.grade(&runs, v - 0.99 * band).unwrap().right);
    assert!(!n.grade(&runs, v + 1.01 * band).unwrap().right);
    assert!(
        !n.grade(&runs, 5.0).unwrap().right,
        "the paper's desired 5 N"
    );
    assert!(!n.grade(&runs, f64::NAN).unwrap().right);
}

#[test]
fn a_task_says_which_goal_failed_and_by_how_much() {
    let c = Check {
        what: "eta_final".into(),
        max: Some(5.0),
        ..Check::default()
    };
    let judged = |v: Option<f64>, holds| Judged {
        holds,
        value: v,
        why: "the run failed".into(),
    };
    assert_eq!(
        grade::feedback("Overshoot, %", &c, &judged(Some(12.5), false)),
        "Overshoot, %: 12.5 (at most 5.00): 7.50 too high, missed"
    );
    assert_eq!(
        grade::feedback("Overshoot, %", &c, &judged(Some(1.0), true)),
        "Overshoot, %: 1.00 (at most 5.00), met"
    );
    assert!(grade::feedback("x", &c, &judged(None, false)).ends_with("missed"));
    let lo = Check {
        min: Some(0.5),
        ..c.clone()
    };
    assert!(grade::feedback("z", &lo, &judged(Some(0.2), false)).contains("0.300 too low"));
    // On the damping-ratio task: the setup's run misses the settling goal, the solution meets it.
    let (_, l) = find("damping-ratio").unwrap();
    let s = &l.steps[3];
    let t = s.question.task.as_ref().unwrap();
    let runs = s.runs().unwrap();
    let before = t.grade(&runs.setup).unwrap();
    assert!(!before[0].met, "{before:?}");
    assert!(t.grade(runs.answer()).unwrap().iter().all(|g| g.met));
}

#[test]
fn scores_keep_the_first_answer_and_a_met_task() {
    let mut s = score::Scores::default();
    assert!(s.record("a", 1, false, false));
    assert!(
        !s.record("a", 1, true, false),
        "a second pick does not count"
    );
    assert_eq!(s.of("a", 1), Some(0));
    assert!(s.record("a", 2, false, true));
    assert!(
        s.record("a", 2, true, true),
        "a task met at a later try counts"
    );
    assert!(!s.record("a", 2, false, true), "and is not lost");
    let sum = s.summary("a", 3);
    assert_eq!(
        (sum.answered, sum.right, sum.state()),
        (2, 1, "in progress")
    );
    assert_eq!(s.summary("b", 3).state(), "not started");
    s.record("a", 3, true, false);
    assert_eq!(s.summary("a", 3).state(), "done");
    assert_eq!(score::Scores::parse(&s.text()), s);
    assert_eq!(score::Scores::parse("{nonsense"), score::Scores::default());
}

/// Corrections of the presenter review (2026-12-22) that a check on a run cannot hold alone.
/// force-tracking step 2: at rest with Fe = 0 the filter sits at y = −F_ref / Kd, so the target
/// is X~d1 = Xd1 − y = Xd1 + F_ref / Kd (the 0.31 m its choice's check brackets on the
/// counterfactual run; the sign once printed gives 0.21 m). admittance-impedance step 3: the
/// classical controller's force is a train of impacts, not a settled force (its checks: the
/// peak, and the force falling to zero between impacts).
#[test]
fn corrected_texts_stay_corrected() {
    let lessons = all().as_ref().expect("every lesson parses");
    let by = |n: &str| {
        lessons
            .iter()
            .find(|l| l.name == n)
            .unwrap_or_else(|| panic!("lesson {n}"))
    };
    let ft = &by("force-tracking").steps[1];
    assert!(ft.text.contains("Xd1 + F_ref / Kd"), "{}", ft.text);
    assert!(!ft.text.contains("Xd1 − F_ref / Kd"), "{}", ft.text);
    let ai = &by("admittance-impedance").steps[2];
    let explain = &ai.question.explain;
    assert!(!explain.contains("settles"), "{explain}");
    assert!(explain.contains("{peak"), "{explain}");
}
