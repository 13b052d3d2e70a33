//! [`ParamsBuilder`]: a preset and layers of overrides (a JSON file, `--set`, a URL query),
//! checked against the structure as they come and validated once, at the end.

use serde_json::{Map, Value};

use super::path::split_index;
use super::tree::{display, keys, slot, slot_mut};
use super::types::{Params, Scenario};
use super::validate::from_tree;
use crate::error::ParamError;

impl Params {
    /// Parses a JSON parameter file: its `scenario` (if any) selects the preset, every other field
    /// overrides it. Errors give the line and column, or the field's dotted path.
    pub fn from_json(text: &str) -> Result<Params, ParamError> {
        let mut b = ParamsBuilder::new();
        b.merge_json_str(text)?;
        b.build()
    }

    /// Pretty JSON of every field, which [`Params::from_json`] reads back unchanged.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers, bools and enums cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// Builds [`Params`] from a preset and layers of overrides (a JSON file, `--set`, a URL query).
///
/// Every override is checked against the structure when it is added: an unknown name is an
/// error that names it. Types and ranges are checked by [`ParamsBuilder::build`].
#[derive(Clone, Debug, Default)]
pub struct ParamsBuilder {
    patches: Vec<(Vec<String>, Value)>,
}

impl ParamsBuilder {
    /// A builder with no override: it builds the paper-1 preset.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds every field of a JSON document (an object, nested as [`Params`]).
    pub fn merge_json_str(&mut self, text: &str) -> Result<(), ParamError> {
        let value: Value = serde_json::from_str(text).map_err(|e| {
            // serde_json's message ends with its own " at line L column C": keep only the words.
            let full = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            ParamError::Json {
                line: e.line(),
                column: e.column(),
                message: full.strip_suffix(&suffix).unwrap_or(&full).to_string(),
            }
        })?;
        if !value.is_object() {
            return Err(ParamError::WrongType {
                path: "(top level)".into(),
                message: "a parameter file is a JSON object".into(),
            });
        }
        self.merge_value(Vec::new(), value)
    }

    /// Sets one field by its dotted path. `raw` is parsed as JSON; text that is not JSON is taken
    /// as a string (`controller.force_map=inverse`).
    pub fn set(&mut self, path: &str, raw: &str) -> Result<(), ParamError> {
        let value =
            serde_json::from_str::<Value>(raw).unwrap_or_else(|_| Value::String(raw.into()));
        self.set_value(path, value)
    }

    /// Sets one field by its dotted path to a JSON value. `"a.b[1]"` sets one element of a pair.
    pub fn set_value(&mut self, path: &str, value: Value) -> Result<(), ParamError> {
        let keys = keys(path).ok_or_else(|| ParamError::UnknownField { path: path.into() })?;
        if split_index(path).1.is_some() {
            check_path(&keys, path)?;
            self.patches.push((keys, value));
            Ok(())
        } else {
            self.merge_value(keys, value)
        }
    }

    fn merge_value(&mut self, prefix: Vec<String>, value: Value) -> Result<(), ParamError> {
        match value {
            Value::Object(map) if !is_leaf(&prefix) => {
                for (k, v) in map {
                    let mut p = prefix.clone();
                    p.push(k);
                    self.merge_value(p, v)?;
                }
                Ok(())
            }
            v => {
                let shown = prefix.join(".");
                check_path(&prefix, &shown)?;
                if prefix.len() == 1 && prefix[0] == "scenario" {
                    let name = v.as_str().unwrap_or_default();
                    Scenario::from_name(name).map_err(|_| ParamError::UnknownScenario {
                        name: if v.is_string() {
                            name.to_string()
                        } else {
                            v.to_string()
                        },
                    })?;
                }
                self.patches.push((prefix, v));
                Ok(())
            }
        }
    }

    /// The preset of the last `scenario` given (paper-1 if none), with every override applied,
    /// type-checked and validated.
    pub fn build(&self) -> Result<Params, ParamError> {
        let mut scenario = Scenario::Paper1;
        for (path, v) in &self.patches {
            if path.len() == 1 && path[0] == "scenario" {
                if let Some(s) = v.as_str() {
                    scenario = Scenario::from_name(s)?;
                }
            }
        }
        let mut tree =
            serde_json::to_value(Params::preset(scenario)).map_err(|e| ParamError::WrongType {
                path: "(preset)".into(),
                message: e.to_string(),
            })?;
        for (keys, v) in &self.patches {
            let slot = slot_mut(&mut tree, keys).ok_or_else(|| ParamError::UnknownField {
                path: display(keys),
            })?;
            *slot = v.clone();
        }
        from_tree(tree)
    }
}

/// The structure's shape: the preset serialised, used to reject unknown names early.
fn shape() -> Value {
    serde_json::to_value(Params::preset(Scenario::Paper1)).unwrap_or(Value::Object(Map::new()))
}

fn is_leaf(prefix: &[String]) -> bool {
    slot(&shape(), prefix).is_none_or(|v| !v.is_object())
}

/// An override must name a value (or one element of a pair), never a group.
fn check_path(keys: &[String], shown: &str) -> Result<(), ParamError> {
    match slot(&shape(), keys) {
        Some(v) if !v.is_object() || keys.is_empty() => Ok(()),
        _ => Err(ParamError::UnknownField {
            path: shown.to_string(),
        }),
    }
}
