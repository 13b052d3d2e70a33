//! Dotted paths: the one way to name a parameter, in the JSON file, the CLI's `--set`, the page's
//! sliders and its URL. `group.field` names a field, `group.field[i]` one element of a pair.
//!
//! ```
//! use impedance_core::params::path;
//! use impedance_core::{Params, Scenario};
//! let p = Params::preset(Scenario::Paper3);
//! assert_eq!(path::split_index("impedance.stiffness[1]"), ("impedance.stiffness", Some(1)));
//! assert_eq!(path::get(&p, "wall.stiffness"), Some(serde_json::json!(1000.0)));
//! let q = path::set(&p, "impedance.stiffness[1]", serde_json::json!(300.0)).unwrap();
//! assert_eq!(q.impedance.stiffness, [100.0, 300.0]);
//! assert_eq!(q.number("impedance.stiffness[1]"), Some(300.0));
//! assert!(path::set(&p, "controller.gamma", serde_json::json!(-1.0)).is_err());
//! ```

use serde_json::Value;

use super::specs::spec;
use super::types::Params;
use crate::error::ParamError;

/// Splits `a.b[1]` into `("a.b", Some(1))`; a path without a valid index is returned whole.
pub fn split_index(path: &str) -> (&str, Option<usize>) {
    if let Some(inner) = path.strip_suffix(']') {
        if let Some(open) = inner.rfind('[') {
            if let Ok(i) = inner[open + 1..].parse::<usize>() {
                return (&inner[..open], Some(i));
            }
        }
    }
    (path, None)
}

/// The keys of a path, an index as its own key `"[i]"`; `None` when a part is empty.
pub(crate) fn keys(path: &str) -> Option<Vec<String>> {
    let (base, index) = split_index(path);
    let mut keys: Vec<String> = base.split('.').map(str::to_string).collect();
    if keys.iter().any(String::is_empty) {
        return None;
    }
    if let Some(i) = index {
        keys.push(format!("[{i}]"));
    }
    Some(keys)
}

/// The keys written back as a dotted path.
pub(crate) fn display(keys: &[String]) -> String {
    let mut s = String::new();
    for k in keys {
        if !k.starts_with('[') && !s.is_empty() {
            s.push('.');
        }
        s.push_str(k);
    }
    s
}

/// The node of a JSON tree at `keys`, for reading.
pub(crate) fn slot<'a>(tree: &'a Value, keys: &[String]) -> Option<&'a Value> {
    keys.iter().try_fold(tree, |node, k| {
        match k.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            Some(i) => node.as_array()?.get(i.parse::<usize>().ok()?),
            None => node.as_object()?.get(k),
        }
    })
}

/// The node of a JSON tree at `keys`, for writing.
pub(crate) fn slot_mut<'a>(tree: &'a mut Value, keys: &[String]) -> Option<&'a mut Value> {
    let mut node = tree;
    for k in keys {
        node = match k.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            Some(i) => node.as_array_mut()?.get_mut(i.parse::<usize>().ok()?)?,
            None => node.as_object_mut()?.get_mut(k)?,
        };
    }
    Some(node)
}

fn tree(p: &Params) -> Value {
    // Serialising plain structs of numbers, bools and enums cannot fail.
    serde_json::to_value(p).unwrap_or(Value::Null)
}

/// The value at a dotted path (a number, a pair, a name, a bool or null), `None` for a name the
/// structure does not have or for a group.
pub fn get(p: &Params, path: &str) -> Option<Value> {
    let t = tree(p);
    let v = slot(&t, &keys(path)?)?;
    (!v.is_object()).then(|| v.clone())
}

/// The parameters with the field at `path` set to `value`, validated. The input is never
/// trusted: an unknown name, a group, a wrong type or a value out of range is an error that
/// names the field.
pub fn set(p: &Params, path: &str, value: Value) -> Result<Params, ParamError> {
    set_many(p, [(path, value)])
}

/// The parameters with every `(path, value)` applied in order, then validated once (a sweep's
/// cell sets several fields at a time). The same checks as [`set`].
pub fn set_many<'a>(
    p: &Params,
    changes: impl IntoIterator<Item = (&'a str, Value)>,
) -> Result<Params, ParamError> {
    let mut t = tree(p);
    for (path, value) in changes {
        let unknown = || ParamError::UnknownField { path: path.into() };
        let keys = keys(path).ok_or_else(unknown)?;
        let node = slot_mut(&mut t, &keys).ok_or_else(unknown)?;
        if node.is_object() {
            return Err(ParamError::WrongType {
                path: path.into(),
                message: "a group of parameters, not one value".into(),
            });
        }
        *node = value;
    }
    super::builder::from_tree(t)
}

/// Reads one numeric field (or one element, `"impedance.stiffness[1]"`) by its dotted name.
/// `None` for an unknown or non-numeric name, and for an optional field that is off
/// (`controller.torque_limit = null`).
pub fn number(p: &Params, path: &str) -> Option<f64> {
    let (base, index) = split_index(path);
    let (values, n) = (spec(base)?.get)(p);
    match (index, n) {
        (None, 1) => values[0],
        (Some(i), 2) if i < 2 => values[i],
        _ => None,
    }
}

/// Every leaf of the structure, `(dotted path, value)`, in the structure's order (a pair is one
/// leaf).
pub fn leaves(p: &Params) -> Vec<(String, Value)> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
        match v {
            Value::Object(map) => {
                for (k, child) in map {
                    let path = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&path, child, out);
                }
            }
            leaf => out.push((prefix.to_string(), leaf.clone())),
        }
    }
    let mut out = Vec::new();
    walk("", &tree(p), &mut out);
    out
}

/// A leaf value as text, the way the URL query and the listings write it: strings without their
/// quotes, everything else as JSON.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Params {
    /// Reads one numeric field by its dotted name; see [`number`].
    pub fn number(&self, path: &str) -> Option<f64> {
        number(self, path)
    }
}
