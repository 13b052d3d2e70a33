//! The student's scores, kept in the browser (`localStorage`, no server): per lesson, per step,
//! 1 for a question answered right (the first pick of a choice, the first number typed, a
//! design task met at any try) and 0 for one answered wrong. This module is the pure part: the
//! record, its text and the summary the course page shows; the page stores the text.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The `localStorage` key the page keeps the scores under.
pub const STORAGE_KEY: &str = "impedance-lab.scores";

/// Every lesson's scores: lesson name, then step (counted from 1) to 0 or 1.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Scores(pub BTreeMap<String, BTreeMap<usize, u8>>);

/// Where a lesson stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Summary {
    /// Steps answered.
    pub answered: usize,
    /// Steps answered right.
    pub right: usize,
    /// Steps of the lesson.
    pub steps: usize,
}

impl Summary {
    /// `not started`, `in progress` or `done`.
    pub fn state(&self) -> &'static str {
        if self.answered == 0 {
            "not started"
        } else if self.answered < self.steps {
            "in progress"
        } else {
            "done"
        }
    }
}

impl Scores {
    /// The scores of a stored text; a text that does not parse (another version, edited by
    /// hand) is no scores.
    pub fn parse(text: &str) -> Scores {
        serde_json::from_str(text).unwrap_or_default()
    }

    /// Its text, to store.
    pub fn text(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Records an answer to step `step` (from 1) of `lesson`: a first answer is kept (a second
    /// pick cannot improve a wrong one), except that a right answer replaces a wrong one when
    /// `retry` (a design task may be tuned until it is met). Returns whether anything changed.
    pub fn record(&mut self, lesson: &str, step: usize, right: bool, retry: bool) -> bool {
        let steps = self.0.entry(lesson.to_string()).or_default();
        let new = u8::from(right);
        match steps.get(&step) {
            Some(&old) if !(retry && new > old) => false,
            _ => {
                steps.insert(step, new);
                true
            }
        }
    }

    /// The score of a step, if answered.
    pub fn of(&self, lesson: &str, step: usize) -> Option<u8> {
        self.0.get(lesson)?.get(&step).copied()
    }

    /// Where a lesson of `steps` steps stands (steps beyond its last are not counted).
    pub fn summary(&self, lesson: &str, steps: usize) -> Summary {
        let done = self.0.get(lesson);
        let answered: Vec<u8> = done
            .into_iter()
            .flatten()
            .filter(|(s, _)| (1..=steps).contains(*s))
            .map(|(_, v)| *v)
            .collect();
        Summary {
            answered: answered.len(),
            right: answered.iter().filter(|v| **v > 0).count(),
            steps,
        }
    }
}
