//! Typed parameters from a JSON tree, with the dotted path of the first field that does not fit.
//!
//! The tree is deserialised as it is (serde's message is the error's); only when that fails is
//! the path looked for, by a walk that is not generic: starting from a reference tree that fits
//! (a preset's), the input's fields are grafted onto it one at a time in serde's order (the
//! tree's key order, the elements by index), and the first one after which the tree no longer
//! fits is narrowed down the same way. This gives the path `serde_path_to_error` gave, without a
//! tracking wrapper instantiated for every field's type (docs/performance.md, "Site size").

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::tree::display;

/// A type mismatch: the dotted path of the field (`"."` for the whole tree) and serde's message.
#[derive(Debug)]
pub(crate) struct Mismatch {
    pub path: String,
    pub message: String,
}

/// `T` from `tree`; on a mismatch, its path (found against `reference()`, a tree that fits `T`,
/// made only then) and serde's message.
pub(crate) fn typed<T: DeserializeOwned>(
    tree: &Value,
    reference: &dyn Fn() -> Value,
) -> Result<T, Mismatch> {
    T::deserialize(tree).map_err(|e| {
        let message = e.to_string();
        let mut at = locate(&|t: &Value| T::deserialize(t).is_ok(), tree, &reference());
        if message.starts_with("data did not match any variant of untagged enum") {
            // serde buffers an untagged enum's content and tries each variant on it, so the
            // mismatch is the enum's own; the walk, which sees only the tree, would go on into
            // a list it holds (`TorqueLimit::PerJoint`, the only untagged enum here).
            while matches!(at.last(), Some(Key::Index(_))) {
                at.pop();
            }
        }
        Mismatch {
            path: written(at),
            message,
        }
    })
}

/// One step of a path: a field's name or an element's index.
#[derive(Clone, Debug)]
enum Key {
    Field(String),
    Index(usize),
}

/// The path of the first part of `input` (which does not fit) that does not fit on `reference`
/// (which does).
fn locate(fits: &dyn Fn(&Value) -> bool, input: &Value, reference: &Value) -> Vec<Key> {
    let mut t = reference.clone();
    let mut at = Vec::new();
    if fits(&t) {
        narrow(fits, &mut t, &mut at, input);
    }
    at
}

/// A path written as the parameters' dotted names are (`a.b[1].c`; `.` for the root).
fn written(at: Vec<Key>) -> String {
    if at.is_empty() {
        return ".".into();
    }
    let keys: Vec<String> = at
        .into_iter()
        .map(|k| match k {
            Key::Field(f) => f,
            Key::Index(i) => format!("[{i}]"),
        })
        .collect();
    display(&keys)
}

fn node_mut<'a>(t: &'a mut Value, at: &[Key]) -> Option<&'a mut Value> {
    let mut n = t;
    for k in at {
        n = match k {
            Key::Field(f) => n.get_mut(f.as_str())?,
            Key::Index(i) => n.get_mut(*i)?,
        };
    }
    Some(n)
}

/// `t` fits, and would not with its node at `at` replaced by `input`: extends `at` to the first
/// child of `input` that does not fit (recursively), or leaves it at this node (a leaf, a
/// missing field, a wrong length, a kind other than the reference's).
fn narrow(fits: &dyn Fn(&Value) -> bool, t: &mut Value, at: &mut Vec<Key>, input: &Value) {
    let Some(base) = node_mut(t, at).map(|n| n.clone()) else {
        return;
    };
    match (input, &base) {
        (Value::Object(fields), Value::Object(_)) => {
            for (name, v) in fields {
                let Some(Value::Object(node)) = node_mut(t, at) else {
                    return;
                };
                let old = node.insert(name.clone(), v.clone());
                if fits(t) {
                    continue;
                }
                at.push(Key::Field(name.clone()));
                let Some(Value::Object(node)) = node_mut(t, &at[..at.len() - 1]) else {
                    return;
                };
                match old {
                    // A field the reference has: the mismatch is inside it.
                    Some(old) => {
                        node.insert(name.clone(), old);
                        narrow(fits, t, at, v);
                    }
                    // One it has not: an unknown field.
                    None => {
                        node.remove(name);
                    }
                }
                return;
            }
        }
        (Value::Array(items), Value::Array(like)) if !like.is_empty() => {
            // As many of the reference's elements as the input has: when that does not fit,
            // the length is what is wrong.
            let shaped: Vec<Value> = (0..items.len())
                .map(|i| like[i.min(like.len() - 1)].clone())
                .collect();
            if let Some(n) = node_mut(t, at) {
                *n = Value::Array(shaped);
            }
            if !fits(t) {
                if let Some(n) = node_mut(t, at) {
                    *n = base;
                }
                return;
            }
            for (i, v) in items.iter().enumerate() {
                at.push(Key::Index(i));
                let Some(n) = node_mut(t, at) else { return };
                let old = std::mem::replace(n, v.clone());
                if !fits(t) {
                    if let Some(n) = node_mut(t, at) {
                        *n = old;
                    }
                    narrow(fits, t, at, v);
                    return;
                }
                at.pop();
            }
        }
        // A container where the reference has another kind (an optional map or list that is
        // off, an empty list): from an empty one, the input's parts one at a time.
        (Value::Object(fields), _) => {
            if !replace_fits(fits, t, at, Value::Object(Default::default()), &base) {
                return;
            }
            for (name, v) in fields {
                let Some(Value::Object(node)) = node_mut(t, at) else {
                    return;
                };
                node.insert(name.clone(), v.clone());
                if !fits(t) {
                    at.push(Key::Field(name.clone()));
                    return;
                }
            }
        }
        // A list where the reference has none (an optional one that is off, an empty one): as
        // many elements as the input has, each the first of a few plain values that fits (a
        // fixed-length list of numbers, of names, ...), then the input's one at a time.
        (Value::Array(items), _) if !items.is_empty() => {
            let plain = [
                Value::from(0.0),
                Value::from(""),
                Value::from(false),
                Value::Null,
            ];
            let shaped = plain
                .into_iter()
                .any(|c| replace_fits(fits, t, at, Value::Array(vec![c; items.len()]), &base));
            if shaped {
                // Now a list like the input's: the branch above goes on.
                narrow(fits, t, at, input);
            }
        }
        _ => {}
    }
}

/// Replaces the node at `at` by `with`; when the tree no longer fits, puts `base` back and says so.
fn replace_fits(
    fits: &dyn Fn(&Value) -> bool,
    t: &mut Value,
    at: &[Key],
    with: Value,
    base: &Value,
) -> bool {
    if let Some(n) = node_mut(t, at) {
        *n = with;
    }
    if fits(t) {
        return true;
    }
    if let Some(n) = node_mut(t, at) {
        *n = base.clone();
    }
    false
}
