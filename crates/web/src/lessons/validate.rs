//! Everything wrong with a lesson that can be seen without running it (tests only: the page
//! trusts the lessons the tests passed). Whether its checks hold and discriminate needs the runs:
//! see `tests.rs`.

use std::collections::BTreeSet;

use super::explain::{self, is_param, Piece};
use super::variant::Key;
use super::{Check, Expr, Kind, Lesson, Question, Step, MAX_TEXT, PANELS};

/// The names the lessons may use: plots, controls and each plot's views.
pub struct Names<'a> {
    /// Plot names (`PlotKind::name`).
    pub plots: &'a [&'a str],
    /// Control names (slider paths, switch ids, choice paths).
    pub controls: &'a [&'a str],
    /// Whether a plot has a view of a name.
    pub view: &'a dyn Fn(&str, &str) -> bool,
}

/// Lesson names that occur more than once.
pub fn duplicate_names(lessons: &[Lesson]) -> Vec<String> {
    let mut names: Vec<&str> = lessons.iter().map(|l| l.name.as_str()).collect();
    names.sort_unstable();
    let mut dups: Vec<String> = names
        .windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0].to_string())
        .collect();
    dups.dedup();
    dups
}

/// Prerequisites that name no lesson before the one that needs them, in the order of the list.
pub fn misplaced_prerequisites(lessons: &[Lesson]) -> Vec<String> {
    let mut out = Vec::new();
    for (i, l) in lessons.iter().enumerate() {
        for p in &l.prerequisites {
            if !lessons[..i].iter().any(|e| e.name == *p) {
                out.push(format!(
                    "{}: prerequisite `{p}` is not an earlier lesson",
                    l.name
                ));
            }
        }
    }
    out
}

/// Everything wrong with a lesson.
pub fn problems(l: &Lesson, names: &Names) -> Vec<String> {
    let mut out = Vec::new();
    let ok_name = !l.name.is_empty()
        && l.name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if !ok_name {
        out.push(format!(
            "name `{}`: lower case, digits and dashes only",
            l.name
        ));
    }
    if l.title.trim().is_empty() || l.summary.trim().is_empty() {
        out.push("a title and a summary".into());
    }
    if l.objectives.is_empty()
        || l.objectives.len() > 4
        || l.objectives.iter().any(|o| o.trim().is_empty())
    {
        out.push(format!(
            "{} objectives: one to four, none empty",
            l.objectives.len()
        ));
    }
    if l.teacher.trim().is_empty() {
        out.push("no teacher notes".into());
    }
    if l.steps.is_empty() || l.steps.len() > 8 {
        out.push(format!("{} steps: one to eight", l.steps.len()));
    }
    for (key, range) in &l.variants {
        if range.steps.iter().any(|k| *k == 0 || *k > l.steps.len()) {
            out.push(format!(
                "variants.{key}: steps {:?} are not all steps of the lesson",
                range.steps
            ));
        }
        if let Err(e) = range.count() {
            out.push(format!("variants.{key}: {e}"));
        }
        match Key::parse(key) {
            Err(e) => out.push(e),
            Ok(Key::Param(path)) => {
                // Both ends of the range must be valid parameters of every step.
                for x in [range.min, range.max] {
                    for st in &l.steps {
                        let mut st = st.clone();
                        st.setup.insert(path.to_string(), serde_json::json!(x));
                        if let Err(e) = st.params() {
                            out.push(format!("variants.{key} = {x}: {e}"));
                        }
                    }
                }
            }
            Ok(Key::Bound(name, _)) => {
                let named = l
                    .steps
                    .iter()
                    .any(|s| s.named_checks().any(|(n, _, _)| n == name));
                if !named {
                    out.push(format!("variants.{key}: no check named `{name}`"));
                }
            }
        }
    }
    for (i, s) in l.steps.iter().enumerate() {
        let at = format!("step {}", i + 1);
        step_problems(s, names, &mut |m| out.push(format!("{at}: {m}")));
    }
    out
}

fn step_problems(s: &Step, names: &Names, out: &mut dyn FnMut(String)) {
    if s.text.chars().count() > MAX_TEXT {
        out(format!(
            "text of {} characters (at most {MAX_TEXT})",
            s.text.chars().count()
        ));
    }
    if s.title.trim().is_empty() || s.text.trim().is_empty() {
        out("a title and a text".into());
    }
    if let Err(e) = s.params() {
        out(format!("setup: {e}"));
    }
    if let Err(e) = s.revealed() {
        out(format!("reveal: {e}"));
    }
    if s.look.is_empty() {
        out("nothing to look at".into());
    }
    for name in &s.look {
        if !names.plots.contains(&name.as_str()) && !PANELS.contains(&name.as_str()) {
            out(format!("look: no plot or panel `{name}`"));
        }
        // A URDF arm's step looks at the arm's cards, a planar step at the planar ones.
        if s.arm() != name.starts_with("arm-") {
            out(format!(
                "look: `{name}` is not on the page of this step's arm ({})",
                if s.arm() {
                    "a URDF arm"
                } else {
                    "the planar arm"
                }
            ));
        }
    }
    if s.arm() && !s.controls.is_empty() {
        out("controls: a URDF arm's step shows no planar controls".into());
    }
    if s.arm() && (s.mode != super::Mode::Runs || s.question.pull.is_some()) {
        out("a URDF arm's step runs the 5-second runs (no hands-on pull)".into());
    }
    for (plot, view) in &s.views {
        if !(names.view)(plot, view) {
            out(format!("views: plot `{plot}` has no view `{view}`"));
        }
    }
    for c in &s.controls {
        if !names.controls.contains(&c.as_str()) {
            out(format!("controls: no control `{c}`"));
        }
    }
    let q = &s.question;
    let has_reveal = !q.reveal.is_empty();
    if q.prompt.trim().is_empty() || q.explain.trim().is_empty() {
        out("a prompt and an explanation".into());
    }
    if q.numeric.is_some() && q.task.is_some() {
        out("a question is numeric or a task, not both".into());
    }
    if q.kind() != Kind::Choice && (!q.choices.is_empty() || q.answer != 0) {
        out("a numeric prediction or a task has no choices and no answer".into());
    }
    match q.kind() {
        Kind::Choice => choice_problems(q, has_reveal, out),
        Kind::Numeric => {
            let Some(n) = &q.numeric else { return };
            check_problems_unbounded(&n.check, &mut |m| out(format!("numeric: {m}")));
            if n.check.name.is_none() {
                out("numeric: its check needs a name, for the explanation to quote".into());
            }
            let tol = [n.tolerance, n.relative];
            if tol.iter().any(|t| !t.is_finite() || *t < 0.0) || tol.iter().all(|t| *t == 0.0) {
                out("numeric: a tolerance or a relative tolerance, finite and positive".into());
            }
            if q.counterfactual.choice.is_some() {
                out("numeric: the counterfactual names no choice".into());
            }
        }
        Kind::Task => {
            let Some(t) = &q.task else { return };
            if has_reveal || q.pull.is_some() {
                out("task: no reveal and no pull (its solution is the answer's run)".into());
            }
            if t.goals.is_empty() || t.solution.is_empty() {
                out("task: goals and a solution".into());
            }
            for g in &t.goals {
                if g.text.trim().is_empty() {
                    out("task: a goal without text".into());
                }
                check_problems(&g.check, false, &mut |m| out(format!("task: {m}")));
                if g.check.ratio_min.is_some()
                    || g.check.ratio_max.is_some()
                    || g.check.equals.is_some()
                {
                    out(format!(
                        "task: `{}`: bounds only (no ratio, no `fails`)",
                        g.check.what
                    ));
                }
            }
            if q.counterfactual.choice.is_some() {
                out("task: the counterfactual names no choice".into());
            }
        }
    }
    if !q.setup_checks.is_empty() && !has_reveal {
        out("setup_checks need a reveal (without one the setup's run is the answer's)".into());
    }
    for check in &q.setup_checks {
        check_problems(check, false, &mut |m| out(format!("setup_checks: {m}")));
        if check.name.is_none() {
            out(format!(
                "setup_checks: `{}` has no name: it is there to be quoted",
                check.what
            ));
        }
    }
    let cf = &q.counterfactual;
    match cf.choice {
        _ if q.kind() != Kind::Choice => {}
        Some(k) if k == 0 || k > q.choices.len() || k == q.answer => {
            out(format!("counterfactual: choice {k} is not a wrong choice"))
        }
        None if !cf.set.is_empty() => out(
            "counterfactual: `set` describes the run of a wrong choice: name it (`choice`)".into(),
        ),
        _ => {}
    }
    match (s.counterfactual(), s.revealed()) {
        (Err(e), _) => out(format!("counterfactual: {e}")),
        (Ok(c), Ok(a)) if c == a => {
            out("counterfactual: the answer's own run (without a reveal it needs `set`)".into())
        }
        _ => {}
    }
    template_problems(s, out);
}

fn choice_problems(q: &Question, has_reveal: bool, out: &mut dyn FnMut(String)) {
    if q.choices.len() < 2 || q.choices.len() > 5 {
        out(format!("{} choices (two to five)", q.choices.len()));
    }
    if q.answer == 0 || q.answer > q.choices.len() {
        out(format!(
            "answer {} is not one of the choices (counted from 1)",
            q.answer
        ));
    }
    for (k, c) in q.choices.iter().enumerate() {
        let at = format!("choice {}", k + 1);
        if c.text.trim().is_empty() {
            out(format!("{at}: no text"));
        }
        if c.checks.is_empty() {
            out(format!("{at}: no check says when it is true"));
        }
        for check in &c.checks {
            check_problems(check, has_reveal, &mut |m| out(format!("{at}: {m}")));
            if k + 1 != q.answer && check.name.is_some() {
                out(format!(
                    "{at}: check `{}` is named, but only the answer's checks are quoted",
                    check.what
                ));
            }
        }
    }
}

/// A numeric prediction's check: it parses, has a good name and no bounds (the run's value is
/// the answer).
fn check_problems_unbounded(c: &Check, out: &mut dyn FnMut(String)) {
    if let Err(e) = c.expr() {
        out(format!("check `{}`: {e}", c.what));
    }
    if [c.min, c.max, c.ratio_min, c.ratio_max]
        .iter()
        .any(Option::is_some)
        || c.equals.is_some()
    {
        out(format!(
            "check `{}`: no bounds: the run's value is the answer",
            c.what
        ));
    }
    if c.expr() == Ok(Expr::Fails) {
        out(format!("check `{}`: not `fails`", c.what));
    }
}

fn check_problems(c: &Check, has_reveal: bool, out: &mut dyn FnMut(String)) {
    let e = match c.expr() {
        Ok(e) => e,
        Err(e) => return out(format!("check `{}`: {e}", c.what)),
    };
    let bounds = c.min.is_some() || c.max.is_some();
    let ratio = c.ratio_min.is_some() || c.ratio_max.is_some();
    let fails = e == Expr::Fails;
    if fails != c.equals.is_some() || (!fails && !bounds && !ratio) || (fails && ratio) {
        out(format!(
            "check `{}`: needs min/max, a ratio, or `fails` with `equals` (and no ratio)",
            c.what
        ));
    }
    if ratio && !has_reveal {
        out(format!(
            "check `{}`: a ratio to the setup's run needs a reveal",
            c.what
        ));
    }
    let all = [c.min, c.max, c.ratio_min, c.ratio_max];
    if all.iter().flatten().any(|b| !b.is_finite()) {
        out(format!("check `{}`: a bound that is not finite", c.what));
    }
    let inverted = |lo: Option<f64>, hi: Option<f64>| lo.zip(hi).is_some_and(|(a, b)| a > b);
    if inverted(c.min, c.max) || inverted(c.ratio_min, c.ratio_max) {
        out(format!("check `{}`: min above max", c.what));
    }
    if let Some(n) = &c.name {
        let ok = !n.is_empty()
            && n.chars()
                .all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_');
        if !ok {
            out(format!(
                "check `{}`: name `{n}`: lower case, digits, `_`",
                c.what
            ));
        }
    }
}

/// The template: it parses, its names are checks of the question (or parameters), every
/// named check is quoted, and no number is written out (see [`numbers_outside_placeholders`]).
fn template_problems(s: &Step, out: &mut dyn FnMut(String)) {
    let pieces = match explain::parse(&s.question.explain) {
        Ok(p) => p,
        Err(e) => return out(format!("explain: {e}")),
    };
    let mut named = BTreeSet::new();
    for (name, _, _) in s.named_checks() {
        if !named.insert(name) {
            out(format!("check name `{name}` used twice"));
        }
    }
    let mut used = BTreeSet::new();
    for p in &pieces {
        if let Piece::Value(name, _) = p {
            if !is_param(name) && !named.contains(name) {
                out(format!(
                    "explain: `{{{name}}}` names no check of the answer or the setup"
                ));
            }
            used.insert(*name);
        }
    }
    for n in named.difference(&used) {
        out(format!(
            "check `{n}` is named but the explanation never quotes it"
        ));
    }
    for n in numbers_outside_placeholders(&pieces) {
        out(format!(
            "explain: the number `{n}` is written out: quote a check's value (`{{name}}`) or a parameter (`{{controller.rho}}`)"
        ));
    }
}

/// The digits of a template's text that are not a placeholder, an equation, table, section,
/// simulation, joint or step number (`(47)`, `Table 2`, `§16`, `Sim 2`, `joint 1`) or part of a
/// name (`x1`, `φ̂2`).
pub fn numbers_outside_placeholders(pieces: &[Piece]) -> Vec<String> {
    let mut found = Vec::new();
    for p in pieces {
        let Piece::Text(t) = p else { continue };
        let chars: Vec<char> = t.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            if !chars[i].is_ascii_digit() {
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            let run: String = chars[start..i].iter().collect();
            let run = run.trim_end_matches('.');
            let before: String = chars[..start].iter().collect();
            let prev = chars[..start].last().copied();
            let in_name = prev.is_some_and(|c| c.is_alphabetic() || is_combining(c));
            let equation = prev == Some('(') && chars.get(start + run.len()) == Some(&')');
            let reference = ["§", "Sim ", "Table ", "Section ", "joint ", "step "]
                .iter()
                .any(|w| before.ends_with(w));
            if !(in_name || equation || reference) {
                found.push(run.to_string());
            }
        }
    }
    found
}

fn is_combining(c: char) -> bool {
    ('\u{300}'..='\u{36f}').contains(&c)
}
