//! Grading the questions that are not multiple choice: a numeric prediction against the value
//! of its check on the answer's run, and a design task by its goals on the student's own run,
//! with feedback that says which goal failed and by how much.

use super::check::{Check, Judged, Outcome};
use super::explain::Format;
use super::{Numeric, StepRuns, Task};

/// A graded numeric prediction.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// Within the tolerance.
    pub right: bool,
    /// The run's value.
    pub value: f64,
    /// The tolerance around it (the wider of the absolute and the relative one).
    pub tolerance: f64,
}

impl Numeric {
    /// The tolerance around `value`: the wider of `tolerance` and `relative |value|`.
    pub fn band(&self, value: f64) -> f64 {
        self.tolerance.max(self.relative * value.abs())
    }

    /// The value of its check on `run` (`Err` when it has none).
    pub fn value(&self, run: &Outcome) -> Result<f64, String> {
        let j = self
            .check
            .judge(run, run)
            .map_err(|e| format!("`{}`: {e}", self.check.what))?;
        j.value
            .ok_or_else(|| format!("`{}`: no value: {}", self.check.what, j.why))
    }

    /// Grades the number `typed` against the answer's run.
    pub fn grade(&self, runs: &StepRuns, typed: f64) -> Result<Prediction, String> {
        let value = self.value(runs.answer())?;
        let tolerance = self.band(value);
        Ok(Prediction {
            right: typed.is_finite() && (typed - value).abs() <= tolerance,
            value,
            tolerance,
        })
    }
}

/// One goal judged on the student's run.
#[derive(Clone, Debug, PartialEq)]
pub struct GoalResult {
    /// The goal is met.
    pub met: bool,
    /// What the student reads: the goal, the value, the bound and by how much it is missed.
    pub feedback: String,
}

/// A goal before it is checked: `text: at most 5`.
pub fn feedback_bounds(text: &str, c: &Check) -> String {
    format!("{text}: {}", bounds(c))
}

fn bounds(c: &Check) -> String {
    let f = Format::default();
    match (c.min, c.max) {
        (Some(lo), Some(hi)) => format!("between {} and {}", f.write(lo), f.write(hi)),
        (Some(lo), None) => format!("at least {}", f.write(lo)),
        (None, Some(hi)) => format!("at most {}", f.write(hi)),
        (None, None) => String::new(),
    }
}

/// The feedback of a check judged on a run: `text: 12.3 (at most 5): 7.3 too high`.
pub fn feedback(text: &str, c: &Check, j: &Judged) -> String {
    let f = Format::default();
    let bound = bounds(c);
    let Some(v) = j.value else {
        return format!("{text}: no value ({}), wanted {bound}: missed", j.why);
    };
    let miss = match (c.min, c.max) {
        (_, Some(hi)) if v > hi => format!(": {} too high", f.write(v - hi)),
        (Some(lo), _) if v < lo => format!(": {} too low", f.write(lo - v)),
        _ => String::new(),
    };
    let verdict = if j.holds { "met" } else { "missed" };
    format!("{text}: {} ({bound}){miss}, {verdict}", f.write(v))
}

impl Task {
    /// Its goals judged on the student's `run`; `Err` when a goal cannot be measured.
    pub fn grade(&self, run: &Outcome) -> Result<Vec<GoalResult>, String> {
        self.goals
            .iter()
            .map(|g| {
                let j = g
                    .check
                    .judge(run, run)
                    .map_err(|e| format!("`{}`: {e}", g.check.what))?;
                Ok(GoalResult {
                    met: j.holds,
                    feedback: feedback(&g.text, &g.check, &j),
                })
            })
            .collect()
    }
}
