//! The page's URL query (pure, tested natively): every parameter under its dotted name
//! (docs/model.md §11), values parsed like the CLI's `--set` (JSON, else a string). Reading never
//! fails: a bad field gives a message and keeps that field's default.
//!
//! Other parts of the page keep their own fields in the same URL under a prefix of
//! [`SECTIONS`] (the sweep: [`crate::sweep::url`]), and the page's own keys ([`PAGE_KEYS`]): the
//! lesson step, presenter mode, the mode. [`read`] leaves them to their readers; [`compose`]
//! puts the three parts together for the one writer of the URL ([`crate::address`]).

use impedance_core::params::path;
use impedance_core::{Params, ParamsBuilder};

/// The prefix of the Sweep panel's URL fields ([`crate::sweep::url`] reads and writes them).
pub const SWEEP_SECTION: &str = "sweep.";

/// The prefix of a URDF arm's URL fields ([`crate::robot::url`] reads and writes them).
pub const ROBOT_SECTION: &str = "robot.";

/// The prefixes of the URL fields that are not parameters, read by their own modules.
pub const SECTIONS: &[&str] = &[SWEEP_SECTION, ROBOT_SECTION];

/// Whether a query field belongs to a section rather than to the parameters.
pub fn in_section(key: &str) -> bool {
    SECTIONS.iter().any(|p| key.starts_with(p))
}

/// Decodes `application/x-www-form-urlencoded` text (`+` is a space, `%XX` a byte). Invalid
/// escapes are kept as written; invalid UTF-8 is replaced.
pub fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < b.len() => {
                let hex = std::str::from_utf8(&b[i + 1..i + 3]).ok();
                match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                    Some(v) => {
                        out.push(v);
                        i += 2;
                    }
                    None => out.push(b'%'),
                }
            }
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Encodes a query component, keeping `[`, `]`, `,` and `:` readable.
pub fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for &c in s.as_bytes() {
        if c.is_ascii_alphanumeric() || b"-._~[],:".contains(&c) {
            out.push(c as char);
        } else {
            out.push_str(&format!("%{c:02X}"));
        }
    }
    out
}

/// Splits a query (with or without its leading `?`) into decoded `(name, value)` pairs.
pub fn pairs(query: &str) -> Vec<(String, String)> {
    query
        .trim_start_matches('?')
        .split('&')
        .filter(|p| !p.is_empty())
        .map(|p| match p.split_once('=') {
            Some((k, v)) => (percent_decode(k), percent_decode(v)),
            None => (percent_decode(p), String::new()),
        })
        .collect()
}

/// The message of a URL field that could not be used: its name, its value (both cut at 60
/// characters), why, and what is used instead.
pub fn ignored(key: &str, value: &str, why: impl std::fmt::Display, instead: &str) -> String {
    format!(
        "URL: {} = `{}` ignored ({why}); using {instead}",
        short(key),
        short(value)
    )
}

fn short(s: &str) -> String {
    let mut t: String = s.chars().take(60).collect();
    if s.chars().count() > 60 {
        t.push('…');
    }
    t
}

/// The query's keys that are the page's own, not parameters: the lesson step and its variant,
/// presenter mode and the mode (`?lesson=NAME&step=N&seed=N`, `?present=1`, `?mode=hands-on`).
pub const PAGE_KEYS: [&str; 5] = ["lesson", "step", "seed", "present", "mode"];

/// The page's own keys of a query.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PageQuery {
    /// `lesson=NAME`.
    pub lesson: Option<String>,
    /// `step=N`, counted from 1.
    pub step: Option<usize>,
    /// `seed=N`: the lesson's variant (`crate::lessons::variant`).
    pub seed: Option<u64>,
    /// `present=1`.
    pub present: bool,
    /// `mode=hands-on`.
    pub hands_on: bool,
}

/// Reads the page's own keys from decoded query pairs.
pub fn page(pairs: &[(String, String)]) -> PageQuery {
    let get = |k: &str| {
        pairs
            .iter()
            .rev()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.as_str())
    };
    PageQuery {
        lesson: get("lesson").map(str::to_string),
        step: get("step").and_then(|v| v.trim().parse().ok()),
        seed: get("seed").and_then(|v| v.trim().parse().ok()),
        present: matches!(get("present"), Some("1" | "true" | "")),
        hands_on: get("mode") == Some("hands-on"),
    }
}

/// The whole query: the parameters' text (from [`write()`]), the sections' text (empty: none)
/// and the page's own keys of `keys`, in [`PAGE_KEYS`] order.
pub fn compose(params: &str, sections: &str, keys: &PageQuery) -> String {
    let mut out = params.to_string();
    if !sections.is_empty() {
        out.push('&');
        out.push_str(sections);
    }
    let values = [
        keys.lesson.clone(),
        keys.step.map(|n| n.to_string()),
        keys.seed.map(|n| n.to_string()),
        keys.present.then(|| "1".to_string()),
        keys.hands_on.then(|| "hands-on".to_string()),
    ];
    for (k, v) in PAGE_KEYS.iter().zip(values) {
        if let Some(v) = v {
            out.push('&');
            out.push_str(k);
            out.push('=');
            out.push_str(&percent_encode(&v));
        }
    }
    out
}

/// Reads the parameters from decoded query pairs. Returns the parameters (always valid) and one
/// message per field that could not be used (that field keeps its preset value).
pub fn read(pairs: &[(String, String)]) -> (Params, Vec<String>) {
    let mut messages = Vec::new();
    let mut builder = ParamsBuilder::new();
    // The scenario first: it selects the preset the other fields override.
    for (k, v) in pairs.iter().filter(|(k, _)| k == "scenario") {
        let mut b = builder.clone();
        match b.set(k, v).and_then(|_| b.build()) {
            Ok(_) => builder = b,
            Err(e) => messages.push(ignored(k, v, e, "paper-1")),
        }
    }
    let param = |k: &String| k != "scenario" && !in_section(k) && !PAGE_KEYS.contains(&k.as_str());
    for (k, v) in pairs.iter().filter(|(k, _)| param(k)) {
        let mut b = builder.clone();
        let default = builder
            .build()
            .ok()
            .and_then(|p| default_text(&p, k))
            .unwrap_or_else(|| "the preset's".into());
        match b.set(k, v).and_then(|_| b.build()) {
            Ok(_) => builder = b,
            Err(e) => messages.push(ignored(k, v, e, &default)),
        }
    }
    let params = builder.build().unwrap_or_default();
    (params, messages)
}

fn default_text(p: &Params, path: &str) -> Option<String> {
    let v = path::get(p, path)?;
    Some(format!("the default {}", short(&path::value_text(&v))))
}

/// The query that reproduces `p`: the scenario, then every field that differs from its preset.
pub fn write(p: &Params) -> String {
    let now = path::leaves(p);
    let base = path::leaves(&Params::preset(p.scenario));
    let mut out = format!("scenario={}", p.scenario.name());
    for ((path, v), (_, d)) in now.iter().zip(base.iter()) {
        if path == "scenario" || v == d {
            continue;
        }
        out.push('&');
        out.push_str(&percent_encode(path));
        out.push('=');
        out.push_str(&percent_encode(&path::value_text(v)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::Scenario;

    fn read_str(q: &str) -> (Params, Vec<String>) {
        read(&pairs(q))
    }

    #[test]
    fn reads_the_issue_example() {
        let (p, m) = read_str(
            "?scenario=paper-3&controller.gamma=40&impedance.stiffness=[300,300]&controller.torque_limit=null",
        );
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(p.scenario, Scenario::Paper3);
        assert_eq!(p.controller.gamma, 40.0);
        assert_eq!(p.impedance.stiffness, [300.0, 300.0]);
        assert_eq!(p.controller.torque_limit, None);
        assert!(p.wall.enabled);
    }

    #[test]
    fn encoded_values_and_single_elements() {
        let (p, m) = read_str(
            "impedance.stiffness%5B1%5D=50&controller.kind=adaptive&impedance.damping=%5B1%2C2%5D",
        );
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(p.impedance.stiffness, [100.0, 50.0]);
        assert_eq!(p.impedance.damping, [1.0, 2.0]);
        assert_eq!(
            p.controller.kind,
            impedance_core::params::ControllerKind::Adaptive
        );
    }

    #[test]
    fn bad_values_give_messages_and_defaults() {
        let (p, m) = read_str(
            "scenario=paper-9&controller.gamma=%3Cscript%3Ealert(1)%3C/script%3E&controller.alpha=-5&nope.x=1&controller.rho=0.2&sim.dt=1e-9&%ZZ=1",
        );
        assert_eq!(p.scenario, Scenario::Paper1);
        assert_eq!(p.controller.gamma, 100.0);
        assert_eq!(p.controller.alpha, 250.0);
        assert_eq!(p.controller.rho, 0.2);
        assert_eq!(p.sim.dt, 1e-4);
        assert_eq!(m.len(), 6, "{m:?}");
        assert!(m[1].contains("controller.gamma"));
        assert!(m[1].contains("the default 100"));
    }

    #[test]
    fn write_then_read_round_trips() {
        let mut p = Params::preset(Scenario::Paper4);
        p.controller.gamma = 40.0;
        p.impedance.stiffness = [300.0, 20.0];
        p.controller.torque_limit = Some(55.5);
        p.controller.force_map = impedance_core::params::ForceMap::Inverse;
        let q = write(&p);
        assert!(q.starts_with("scenario=paper-4&"));
        assert!(q.contains("controller.gamma=40.0"));
        assert!(q.contains("impedance.stiffness=[300.0,20.0]"));
        let (r, m) = read_str(&q);
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(r, p);
        assert_eq!(write(&Params::preset(Scenario::Paper2)), "scenario=paper-2");
    }

    #[test]
    fn sections_are_left_to_their_readers_and_composed_after_the_parameters() {
        let (p, m) = read_str("scenario=paper-3&sweep.x=anything&controller.gamma=40");
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(p.controller.gamma, 40.0);
        let keys = PageQuery::default();
        assert_eq!(
            compose(&write(&p), "sweep.mode=grid", &keys),
            "scenario=paper-3&controller.gamma=40.0&sweep.mode=grid"
        );
        assert_eq!(
            compose(&write(&p), "", &keys),
            "scenario=paper-3&controller.gamma=40.0"
        );
    }

    #[test]
    fn the_page_keys_are_not_parameters_and_are_kept() {
        let (p, m) =
            read_str("scenario=paper-3&lesson=contact-force&step=2&seed=7&present=1&mode=hands-on");
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(p.scenario, Scenario::Paper3);
        let q = page(&pairs(
            "?lesson=contact-force&step=2&seed=7&present=1&mode=hands-on",
        ));
        assert_eq!(
            q,
            PageQuery {
                lesson: Some("contact-force".into()),
                step: Some(2),
                seed: Some(7),
                present: true,
                hands_on: true
            }
        );
        assert_eq!(page(&pairs("?step=x")), PageQuery::default());
        // Composed and read back: the same keys, after the parameters and the sections.
        let url = compose("scenario=paper-1", "sweep.mode=montecarlo", &q);
        assert_eq!(
            url,
            "scenario=paper-1&sweep.mode=montecarlo&lesson=contact-force&step=2&seed=7&present=1&mode=hands-on"
        );
        assert_eq!(page(&pairs(&url)), q);
        let closed = PageQuery {
            lesson: None,
            step: None,
            seed: None,
            ..q
        };
        assert_eq!(
            compose("scenario=paper-1", "", &closed),
            "scenario=paper-1&present=1&mode=hands-on"
        );
    }

    #[test]
    fn decoding_is_total() {
        assert_eq!(percent_decode("a+b%20c%"), "a b c%");
        assert_eq!(percent_decode("%E2%9C%93"), "✓");
        assert_eq!(percent_decode("%zz%4"), "%zz%4");
        assert_eq!(percent_encode("a b<"), "a%20b%3C");
    }
}
