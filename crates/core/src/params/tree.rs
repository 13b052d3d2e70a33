//! The parameters as a JSON tree, addressed by the keys of a dotted path (`["impedance",
//! "stiffness", "[1]"]`): shared by the builder, the validation and the public [`super::path`].

use serde_json::Value;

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
