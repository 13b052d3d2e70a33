//! `impedance-lab params`: every parameter with its unit, default, allowed range and meaning.

use std::process::ExitCode;

use anyhow::{Context, Result};
use impedance_core::params::{path, CHOICES, FIXED_DURING_A_RUN, MAX_EVENTS, SPECS};
use impedance_core::{Params, Scenario};
use serde_json::{json, Value};

/// A default as shown in the table: numbers and pairs in JSON, strings without quotes.
fn shown(v: Option<Value>) -> String {
    v.map_or_else(|| "?".into(), |v| path::value_text(&v))
}

/// What the listing says of `events` (docs/model.md §8), the one parameter that is a list.
fn events_meaning() -> String {
    format!(
        "changes during the run, in time order, at most {MAX_EVENTS}: each {{t, path, value}} sets the parameter at `path` to `value` at the first step boundary at or after t (s), the state carrying on; any parameter but {}",
        FIXED_DURING_A_RUN.join(", ")
    )
}

/// One row of the listing.
struct Row {
    path: String,
    unit: String,
    default: String,
    allowed: String,
    meaning: String,
}

/// `impedance-lab params`.
pub fn params(scenario: &str, as_json: bool) -> Result<ExitCode> {
    if impedance_core::arm::ArmParams::is_arm_scenario(scenario) {
        return arm_params(scenario, as_json);
    }
    let sc = Scenario::from_name(scenario).with_context(|| format!("--scenario {scenario}"))?;
    let p = Params::preset(sc);
    if as_json {
        let numeric: Vec<Value> = SPECS
            .iter()
            .map(|s| {
                json!({
                    "path": s.path,
                    "symbol": s.symbol,
                    "unit": s.unit,
                    "default": path::get(&p, s.path).unwrap_or(Value::Null),
                    "min": s.range.min,
                    "min_exclusive": s.range.min_exclusive,
                    "max": s.range.max,
                    "description": s.description,
                })
            })
            .collect();
        let choices: Vec<Value> = CHOICES
            .iter()
            .map(|c| {
                json!({
                    "path": c.path,
                    "values": c.values,
                    "default": path::get(&p, c.path).unwrap_or(Value::Null),
                    "description": c.description,
                })
            })
            .collect();
        let lists = vec![json!({
            "path": "events",
            "default": path::get(&p, "events").unwrap_or(Value::Null),
            "item": {"t": "s", "path": "a dotted name", "value": "JSON"},
            "max": MAX_EVENTS,
            "fixed_during_a_run": FIXED_DURING_A_RUN,
            "description": events_meaning(),
        })];
        let doc = json!({ "scenario": sc.name(), "numeric": numeric, "choices": choices, "lists": lists });
        let text = serde_json::to_string_pretty(&doc).context("serialising the listing")?;
        println!("{text}");
        return Ok(ExitCode::SUCCESS);
    }
    let mut rows = vec![Row {
        path: "PARAMETER".into(),
        unit: "UNIT".into(),
        default: format!("DEFAULT ({})", sc.name()),
        allowed: "ALLOWED".into(),
        meaning: "MEANING".into(),
    }];
    for c in CHOICES {
        rows.push(Row {
            path: c.path.into(),
            unit: "-".into(),
            default: shown(path::get(&p, c.path)),
            allowed: c.values.join(" | "),
            meaning: c.description.into(),
        });
    }
    rows.push(Row {
        path: "events".into(),
        unit: "-".into(),
        default: shown(path::get(&p, "events")),
        allowed: "[{t, path, value}, ...]".into(),
        meaning: events_meaning(),
    });
    for s in SPECS {
        let pair = s.is_pair();
        let nullable = s.path == "controller.torque_limit";
        let mut allowed = s.range.to_string();
        if pair {
            allowed.push_str(" each");
        }
        if nullable {
            allowed.push_str(" or null");
        }
        rows.push(Row {
            path: s.path.into(),
            unit: if s.unit.is_empty() {
                "-".into()
            } else {
                s.unit.into()
            },
            default: shown(path::get(&p, s.path)),
            allowed,
            meaning: format!("{} ({})", s.description, s.symbol),
        });
    }
    let w = |f: fn(&Row) -> &str| rows.iter().map(|r| f(r).chars().count()).max().unwrap_or(0);
    let (wp, wu, wd, wa) = (
        w(|r| &r.path),
        w(|r| &r.unit),
        w(|r| &r.default),
        w(|r| &r.allowed),
    );
    let mut out = String::new();
    for (i, r) in rows.iter().enumerate() {
        out.push_str(&format!(
            "{:<wp$}  {:<wu$}  {:<wd$}  {:<wa$}  {}\n",
            r.path, r.unit, r.default, r.allowed, r.meaning
        ));
        if i == 0 {
            out.push_str(&format!(
                "{}  {}  {}  {}  {}\n",
                "-".repeat(wp),
                "-".repeat(wu),
                "-".repeat(wd),
                "-".repeat(wa),
                "-".repeat(7)
            ));
        }
    }
    out.push_str(
        "\nSet any of them with `run --set PATH=VALUE` (VALUE is JSON, else a string; `PATH[i]` sets one element of a pair),\nor in a JSON file given with `run --params FILE`, nested as the dotted names.\nEvents: `--set 'events=[{\"t\": 2.5, \"path\": \"plant.m2\", \"value\": 1.8}]'` (a payload picked up at 2.5 s).\n",
    );
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}

/// The choices of a URDF arm's run (the numeric fields are in `ARM_SPECS`).
const ARM_CHOICES: [(&str, &str, &str); 7] = [
    (
        "robot.model",
        "panda | ur5 | paper-arm (or a file by --urdf)",
        "the arm",
    ),
    (
        "robot.tool",
        "a link name, or null",
        "the tool frame (null: the arm's default)",
    ),
    (
        "robot.lock",
        "{joint: value}, or null",
        "joints held at a value (null: the arm's default)",
    ),
    (
        "robot.task",
        "pose | position | planar, or null",
        "the task (null: pose with 6 joints or more, else position)",
    ),
    (
        "controller.kind",
        "robust | adaptive | classical",
        "(47), (57) or the classical law of docs/model.md §19",
    ),
    (
        "controller.force_map",
        "transpose | none",
        "the force feed-forward J^T Fe",
    ),
    (
        "controller.model_feedforward",
        "true | false",
        "whether W p^ is in the torque",
    ),
];

/// `impedance-lab params -s panda-*`: a URDF arm's names with units and ranges.
fn arm_params(scenario: &str, as_json: bool) -> Result<ExitCode> {
    use impedance_core::arm::{get_path, ArmParams, ARM_SPECS};
    let p = ArmParams::preset(scenario).context("no such preset")?;
    let tree = serde_json::to_value(&p)?;
    let default = |path: &str| get_path(&tree, path).cloned().unwrap_or(Value::Null);
    if as_json {
        let numeric: Vec<Value> = ARM_SPECS
            .iter()
            .map(|s| {
                json!({
                    "path": s.path,
                    "unit": s.unit,
                    "default": default(s.path),
                    "min": s.range.min,
                    "min_exclusive": s.range.min_exclusive,
                    "max": s.range.max,
                    "description": s.description,
                })
            })
            .collect();
        let choices: Vec<Value> = ARM_CHOICES
            .iter()
            .map(|(path, values, d)| {
                json!({ "path": path, "values": values, "default": default(path), "description": d })
            })
            .collect();
        let doc = json!({ "scenario": scenario, "numeric": numeric, "choices": choices });
        crate::output::write_out("-", &format!("{}\n", serde_json::to_string_pretty(&doc)?))?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut rows = vec![Row {
        path: "name".into(),
        unit: "unit".into(),
        default: "default".into(),
        allowed: "allowed".into(),
        meaning: "meaning".into(),
    }];
    for s in ARM_SPECS {
        rows.push(Row {
            path: s.path.into(),
            unit: s.unit.into(),
            default: path::value_text(&default(s.path)),
            allowed: s.range.to_string(),
            meaning: s.description.into(),
        });
    }
    for (path, values, d) in ARM_CHOICES {
        rows.push(Row {
            path: path.into(),
            unit: String::new(),
            default: path::value_text(&default(path)),
            allowed: values.into(),
            meaning: d.into(),
        });
    }
    let w = |f: fn(&Row) -> &String| rows.iter().map(|r| f(r).len()).max().unwrap_or(0);
    let (a, b, c, d) = (
        w(|r| &r.path),
        w(|r| &r.unit),
        w(|r| &r.default),
        w(|r| &r.allowed),
    );
    let mut text = String::new();
    for r in &rows {
        text.push_str(&format!(
            "{:a$}  {:b$}  {:c$}  {:d$}  {}\n",
            r.path, r.unit, r.default, r.allowed, r.meaning
        ));
    }
    crate::output::write_out("-", &text)?;
    Ok(ExitCode::SUCCESS)
}
