//! The explanation of a question: a template whose numbers are filled in from the runs, so the
//! text cannot drift from the simulation.
//!
//! A placeholder is `{NAME}` or `{NAME:FORMAT}`. `NAME` is the `name` of one of the answer's
//! checks (its value on the answer's run) or of a `setup_checks` entry (on the setup's run), or
//! a dotted parameter path of the answer's run (`{controller.rho}`,
//! `{impedance.stiffness[0]}`). `FORMAT` is `.N` (N decimals) or `Ns` (N significant digits,
//! the default being `3s`), optionally after `eK` (the value times 10^K first: `{e1:e3.3}` is
//! metres shown in mm). Numbers of five or more integer digits are grouped by thousands
//! (`13,900`).

use super::check::{json_at, At};
use super::{Step, StepRuns, Which};

/// How a number is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Format {
    /// The power of ten the value is multiplied by first.
    pub shift: i32,
    /// The digits shown.
    pub digits: Digits,
}

/// The digits of a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Digits {
    /// This many decimals.
    Decimals(usize),
    /// This many significant digits.
    Significant(usize),
}

impl Default for Format {
    fn default() -> Format {
        Format {
            shift: 0,
            digits: Digits::Significant(3),
        }
    }
}

impl Format {
    /// Parses a placeholder's `FORMAT`.
    pub fn parse(s: &str) -> Result<Format, String> {
        let bad = || format!("format `{s}`: `.N`, `Ns`, `eK.N` or `eKNs`");
        let mut f = Format::default();
        let mut rest = s;
        if let Some(r) = rest.strip_prefix('e') {
            let end = r
                .char_indices()
                .find(|&(i, c)| !(c.is_ascii_digit() || (i == 0 && c == '-')))
                .map_or(r.len(), |(i, _)| i);
            f.shift = r[..end].parse().map_err(|_| bad())?;
            rest = &r[end..];
        }
        if rest.is_empty() {
            return Ok(f);
        }
        let n = |t: &str| t.parse::<usize>().ok().filter(|n| *n <= 12).ok_or_else(bad);
        f.digits = if let Some(d) = rest.strip_prefix('.') {
            Digits::Decimals(n(d)?)
        } else if let Some(d) = rest.strip_suffix('s') {
            Digits::Significant(n(d)?.max(1))
        } else {
            return Err(bad());
        };
        Ok(f)
    }

    /// `v` written in this format.
    pub fn write(&self, v: f64) -> String {
        let mut x = v;
        for _ in 0..self.shift.unsigned_abs() {
            x = if self.shift > 0 { x * 10.0 } else { x / 10.0 };
        }
        let decimals = match self.digits {
            Digits::Decimals(d) => d,
            Digits::Significant(n) => {
                // Round to n significant digits through the shortest scientific text, then
                // show the decimals those digits reach.
                let sci = format!("{:.*e}", n - 1, x);
                x = sci.parse().unwrap_or(x);
                let exp: i64 = sci
                    .split_once('e')
                    .and_then(|(_, e)| e.parse().ok())
                    .unwrap_or(0);
                usize::try_from(n as i64 - 1 - exp).unwrap_or(0)
            }
        };
        let text = format!("{:.*}", decimals, x.abs());
        let (int, frac) = text.split_once('.').unwrap_or((&text, ""));
        let int = if int.len() >= 5 {
            group(int)
        } else {
            int.to_string()
        };
        let sign = if x < 0.0 && text.bytes().any(|b| (b'1'..=b'9').contains(&b)) {
            "−"
        } else {
            ""
        };
        if frac.is_empty() {
            format!("{sign}{int}")
        } else {
            format!("{sign}{int}.{frac}")
        }
    }
}

/// Digits grouped by thousands with commas.
fn group(digits: &str) -> String {
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// One piece of a template.
#[derive(Clone, Debug, PartialEq)]
pub enum Piece<'a> {
    /// Text as written.
    Text(&'a str),
    /// A value: the name of a check or a parameter path, and its format.
    Value(&'a str, Format),
}

/// Whether a placeholder's name is a parameter path (it has a dot).
pub fn is_param(name: &str) -> bool {
    name.contains('.')
}

/// The pieces of a template.
pub fn parse(template: &str) -> Result<Vec<Piece<'_>>, String> {
    let mut out = Vec::new();
    let mut rest = template;
    while let Some(open) = rest.find(['{', '}']) {
        if rest[open..].starts_with('}') {
            return Err(format!(
                "a `}}` without its `{{` in `{}`",
                excerpt(rest, open)
            ));
        }
        out.push(Piece::Text(&rest[..open]));
        let inner = &rest[open + 1..];
        let close = inner
            .find('}')
            .ok_or_else(|| format!("an unclosed `{{` in `{}`", excerpt(rest, open)))?;
        let body = &inner[..close];
        let (name, format) = match body.split_once(':') {
            Some((n, f)) => (n.trim(), Format::parse(f.trim())?),
            None => (body.trim(), Format::default()),
        };
        let ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_.[]".contains(c));
        if !ok {
            return Err(format!("placeholder `{{{body}}}`: not a name"));
        }
        out.push(Piece::Value(name, format));
        rest = &inner[close + 1..];
    }
    out.push(Piece::Text(rest));
    out.retain(|p| *p != Piece::Text(""));
    Ok(out)
}

fn excerpt(s: &str, at: usize) -> String {
    s[at..].chars().take(30).collect()
}

/// The value of a placeholder on the step's runs.
pub fn value(step: &Step, runs: &StepRuns, name: &str) -> Result<f64, String> {
    if is_param(name) {
        return param(&runs.answer().params_tree(), name);
    }
    let (_, check, which) = step
        .named_checks()
        .find(|(n, _, _)| *n == name)
        .ok_or_else(|| format!("`{{{name}}}`: no check of that name"))?;
    let judged = check
        .judge(runs.get(which), &runs.setup)
        .map_err(|e| format!("`{{{name}}}` ({}): {e}", check.what))?;
    judged.value.ok_or_else(|| {
        format!(
            "`{{{name}}}` ({}): no value on the {} run: {}",
            check.what,
            if which == Which::Setup {
                "setup's"
            } else {
                "answer's"
            },
            judged.why
        )
    })
}

/// A number of the parameters at a dotted path.
fn param(tree: &serde_json::Value, path: &str) -> Result<f64, String> {
    match json_at(tree, path) {
        At::Found(v) => v
            .as_f64()
            .or_else(|| v.as_bool().map(f64::from))
            .ok_or_else(|| format!("`{{{path}}}` is not a number: {v}")),
        At::Null(_) | At::Missing => Err(format!("`{{{path}}}`: no such parameter")),
    }
}

/// The explanation of `step` filled in from `runs`.
pub fn render(step: &Step, runs: &StepRuns) -> Result<String, String> {
    let mut out = String::new();
    for piece in parse(&step.question.explain)? {
        match piece {
            Piece::Text(t) => out.push_str(t),
            Piece::Value(name, f) => out.push_str(&f.write(value(step, runs, name)?)),
        }
    }
    Ok(out)
}

/// The explanation of `step`, its runs simulated for it.
pub fn explain(step: &Step) -> Result<String, String> {
    let runs = step.runs().map_err(|e| e.to_string())?;
    render(step, &runs)
}
