//! A lesson's variants: `?lesson=NAME&seed=N` gives each student a version of the lesson whose
//! numbers (a mass, a wall, a design task's target) are drawn from the ranges the lesson
//! declares (`[variants]`), deterministically from the seed. The variant is a [`Lesson`] of its
//! own: every step's setup carries the drawn parameters, every check named in a bound key
//! carries the drawn bound, so the runs, the checks and the explanations all follow it.
//!
//! A key is either a dotted parameter (`"plant.m2"`: set over every step's setup, or the
//! setups of the `steps` it lists, before the reveal, so a reveal of the same parameter still
//! wins) or `check.NAME.min` /
//! `check.NAME.max` (that bound of every check named `NAME` in the lesson, or in the `steps`
//! listed: check names are the step's own, so a name may recur in other steps). The value is
//! `min + k step` for `k` drawn from `0..=(max - min) / step` by a SplitMix64 of the seed and
//! the key (no platform-dependent arithmetic: integers and one multiply-add).

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_json::Value;

use super::{Check, Lesson, Step};

/// The range of one drawn number: `min`, `min + step`, ... up to `max`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
    /// The spacing of the values (a round number, so that the text shows round numbers).
    pub step: f64,
    /// For a parameter: the steps (counted from 1) whose setups it is set in; empty, every
    /// step.
    #[serde(default)]
    pub steps: Vec<usize>,
}

impl Range {
    /// How many values the range holds; `Err` for a range that holds none or is not finite.
    pub fn count(&self) -> Result<u64, String> {
        let ok = [self.min, self.max, self.step]
            .iter()
            .all(|x| x.is_finite())
            && self.step > 0.0
            && self.max >= self.min;
        if !ok {
            return Err(format!(
                "range {}..{} by {}: finite, min <= max, step > 0",
                self.min, self.max, self.step
            ));
        }
        let n = ((self.max - self.min) / self.step + 1e-9).floor();
        if n > 1e6 {
            return Err(format!(
                "range {}..{} by {}: too many values",
                self.min, self.max, self.step
            ));
        }
        Ok(n as u64 + 1)
    }

    /// Its `k`-th value, rounded to nine decimals (so that `0.1 * 3` reads `0.3`).
    pub fn at(&self, k: u64) -> f64 {
        let v = self.min + k as f64 * self.step;
        (v * 1e9).round() / 1e9
    }
}

/// SplitMix64: a well-mixed 64-bit number of `x`.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a of a key, so that each key draws its own number from one seed.
fn hash(key: &str) -> u64 {
    key.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01B3)
    })
}

/// The value drawn for `key` from `range` by `seed`.
pub fn draw(seed: u64, key: &str, range: &Range) -> Result<f64, String> {
    let n = range.count().map_err(|e| format!("variants.{key}: {e}"))?;
    Ok(range.at(mix(mix(seed) ^ hash(key)) % n))
}

/// What a variant key names.
#[derive(Clone, Debug, PartialEq)]
pub enum Key<'a> {
    /// A dotted parameter.
    Param(&'a str),
    /// A bound of the checks of a name: `(name, is the upper bound)`.
    Bound(&'a str, bool),
}

impl<'a> Key<'a> {
    /// Parses a key; `Err` for a `check.` key that is not `check.NAME.min` or `.max`.
    pub fn parse(key: &'a str) -> Result<Key<'a>, String> {
        match key.strip_prefix("check.") {
            Some(rest) => match rest.rsplit_once('.') {
                Some((name, "max")) => Ok(Key::Bound(name, true)),
                Some((name, "min")) => Ok(Key::Bound(name, false)),
                _ => Err(format!(
                    "variants.{key}: `check.NAME.min` or `check.NAME.max`"
                )),
            },
            None => Ok(Key::Param(key)),
        }
    }
}

/// Every check of a step, mutably (choices, setup checks, numeric predictions, goals).
fn checks_mut(s: &mut Step) -> impl Iterator<Item = &mut Check> {
    let q = &mut s.question;
    q.choices
        .iter_mut()
        .flat_map(|c| c.checks.iter_mut())
        .chain(q.setup_checks.iter_mut())
        .chain(q.numeric.iter_mut().map(|n| &mut n.check))
        .chain(
            q.task
                .iter_mut()
                .flat_map(|t| t.goals.iter_mut().map(|g| &mut g.check)),
        )
}

impl Lesson {
    /// The numbers seed `seed` draws, key to value, in key order.
    pub fn drawn(&self, seed: u64) -> Result<BTreeMap<String, f64>, String> {
        self.variants
            .iter()
            .map(|(k, r)| Ok((k.clone(), draw(seed, k, r)?)))
            .collect()
    }

    /// The variant of `seed`: the drawn parameters over every step's setup, the drawn bounds on
    /// their checks. `Err` names a key that is not valid (a bound of no check, a bad range).
    pub fn variant(&self, seed: u64) -> Result<Lesson, String> {
        let mut v = self.clone();
        for (key, value) in self.drawn(seed)? {
            match Key::parse(&key)? {
                Key::Param(path) => {
                    let x = serde_json::Number::from_f64(value)
                        .map(Value::Number)
                        .ok_or_else(|| format!("variants.{key}: {value}"))?;
                    let only = &self.variants[&key].steps;
                    for (i, s) in v.steps.iter_mut().enumerate() {
                        if only.is_empty() || only.contains(&(i + 1)) {
                            s.setup.insert(path.to_string(), x.clone());
                        }
                    }
                }
                Key::Bound(name, upper) => {
                    let mut found = false;
                    let only = &self.variants[&key].steps;
                    let checks = v
                        .steps
                        .iter_mut()
                        .enumerate()
                        .filter(|(i, _)| only.is_empty() || only.contains(&(i + 1)))
                        .flat_map(|(_, s)| checks_mut(s));
                    for c in checks.filter(|c| c.name.as_deref() == Some(name)) {
                        found = true;
                        if upper {
                            c.max = Some(value);
                        } else {
                            c.min = Some(value);
                        }
                    }
                    if !found {
                        return Err(format!("variants.{key}: no check named `{name}`"));
                    }
                }
            }
        }
        Ok(v)
    }
}
