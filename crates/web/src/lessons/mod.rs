//! The built-in lessons and their engine (pure, tested natively): plain TOML files in the
//! repository's `lessons/` folder (its README is the authoring guide), compiled into the page
//! with `include_str!`, so the page fetches nothing.
//!
//! A lesson is a few [`Step`]s. A step has a short text, a setup (dotted parameters, as in the
//! URL, over the scenario's preset), the plots or panels to look at (highlighted), the controls
//! that presenter mode shows, the mode (the 5-second runs or hands-on), and a predict-then-
//! reveal [`Question`]: the student picks a [`Choice`], then the page shows the answer (applies
//! the question's `reveal` parameters, pulls the arm, or unveils the plot).
//!
//! Every choice is a claim about the run: its [`Check`]s. The answer's checks hold on the run
//! that the answer describes (the setup with the reveal), every wrong choice has a check that
//! fails on it, and the question names a [`Counterfactual`] run, the one a wrong choice
//! describes, on which an answer's check fails. The explanation is a template whose numbers are
//! the values of named checks ([`explain`]), so the text cannot drift from the simulation.
//!
//! | module | its one job |
//! |---|---|
//! | this one | the lessons' data: files, steps, questions, choices, the runs of a step |
//! | [`check`] | what a check measures ([`Expr`]), its value on a run ([`Outcome`]), whether it holds |
//! | [`explain`] | the explanation's template, filled in from the runs |
//! | `validate` (tests only) | everything wrong with a lesson: names, plots, controls, checks, templates |

pub mod arm;
pub mod check;
pub mod explain;
pub mod grade;
pub mod score;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod validate;
pub mod variant;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use impedance_core::{Params, ParamsBuilder};
use serde::Deserialize;
use serde_json::Value;

use crate::robot::setup::{ArmSetup, Robot};

pub use check::{Check, Expr, Judged, Outcome};
pub use variant::Range;

/// Every lesson file, in the order of the list: `(file name, text)`.
pub const FILES: &[(&str, &str)] = &[
    (
        "feel-impedance.toml",
        include_str!("../../../../lessons/feel-impedance.toml"),
    ),
    (
        "damping-ratio.toml",
        include_str!("../../../../lessons/damping-ratio.toml"),
    ),
    (
        "free-space.toml",
        include_str!("../../../../lessons/free-space.toml"),
    ),
    (
        "robust-terms.toml",
        include_str!("../../../../lessons/robust-terms.toml"),
    ),
    (
        "adaptive-eta.toml",
        include_str!("../../../../lessons/adaptive-eta.toml"),
    ),
    (
        "payload.toml",
        include_str!("../../../../lessons/payload.toml"),
    ),
    (
        "contact-force.toml",
        include_str!("../../../../lessons/contact-force.toml"),
    ),
    (
        "force-tracking.toml",
        include_str!("../../../../lessons/force-tracking.toml"),
    ),
    (
        "real-robot.toml",
        include_str!("../../../../lessons/real-robot.toml"),
    ),
    (
        "contact-stability.toml",
        include_str!("../../../../lessons/contact-stability.toml"),
    ),
    (
        "admittance-impedance.toml",
        include_str!("../../../../lessons/admittance-impedance.toml"),
    ),
    ("panda.toml", include_str!("../../../../lessons/panda.toml")),
];

/// The panels a step may highlight besides the plots (their `data-card` names).
pub const PANELS: &[&str] = &["assumptions", "impedance", "metrics", "live-arm"];

/// The longest step text, characters: it must fit a projector's screen in presenter mode.
pub const MAX_TEXT: usize = 420;

/// Which mode a step runs in.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The 5-second runs.
    #[default]
    Runs,
    /// The real-time loop with the hand.
    HandsOn,
}

/// One lesson.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// Its name in the URL (`?lesson=NAME`): lower case, digits and dashes.
    pub name: String,
    /// Its title.
    pub title: String,
    /// One sentence on what it teaches.
    pub summary: String,
    /// What the student can do after it: one to four short sentences.
    #[serde(default)]
    pub objectives: Vec<String>,
    /// The lessons to take first, by name: each comes earlier in [`FILES`].
    #[serde(default)]
    pub prerequisites: Vec<String>,
    /// Notes for the teacher (discussion, common mistakes), shown with the answers behind the
    /// page's "Teacher" switch and on the printable page.
    #[serde(default)]
    pub teacher: String,
    /// What a seed (`?lesson=NAME&seed=N`) draws, each within its range: a dotted parameter
    /// (set over every step's setup) or `check.NAME.min` / `check.NAME.max` (a bound of every
    /// check named `NAME`: a design task's target). See [`variant`].
    #[serde(default)]
    pub variants: BTreeMap<String, Range>,
    /// Its steps, in order.
    pub steps: Vec<Step>,
}

/// One step of a lesson.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// Its title.
    pub title: String,
    /// What the student reads (short: at most [`MAX_TEXT`] characters).
    pub text: String,
    /// The mode it runs in.
    #[serde(default)]
    pub mode: Mode,
    /// Dotted parameters over the preset of their `scenario` (paper-1 when none), as in the
    /// URL.
    #[serde(default)]
    pub setup: BTreeMap<String, Value>,
    /// The plots (`PlotKind` names) and panels ([`PANELS`]) to look at.
    #[serde(default)]
    pub look: Vec<String>,
    /// The controls presenter mode shows: slider paths, switch ids, choice paths.
    #[serde(default)]
    pub controls: Vec<String>,
    /// Views to pick on plots, plot name to view name (`error = "after"`: from 0.5 s).
    #[serde(default)]
    pub views: BTreeMap<String, String>,
    /// The predict-then-reveal question.
    pub question: Question,
}

/// A predict-then-reveal question: multiple choice (`choices` and `answer`), a numeric
/// prediction (`numeric`) or a design task (`task`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Question {
    /// The question.
    pub prompt: String,
    /// The answers to pick from (two to five), each a claim about the answer's run; none for a
    /// numeric prediction or a design task.
    #[serde(default)]
    pub choices: Vec<Choice>,
    /// The right one, counted from 1: the one choice whose checks all hold on the answer's run.
    #[serde(default)]
    pub answer: usize,
    /// A numeric prediction: the student types a number, graded against a check's value on
    /// the answer's run.
    #[serde(default)]
    pub numeric: Option<Numeric>,
    /// A design task: the student tunes the controls, graded by checks on the student's own run.
    #[serde(default)]
    pub task: Option<Task>,
    /// What the run shows, said after the pick: a template whose `{name}` placeholders are the
    /// values of the named checks ([`explain`]).
    pub explain: String,
    /// Dotted parameters applied over the setup once the student has picked (empty, and no
    /// `pull`: the highlighted plots are veiled until then, and unveiled by the pick).
    #[serde(default)]
    pub reveal: BTreeMap<String, Value>,
    /// Hands-on: after the pick the page pulls the end effector for 2 s with the hand's
    /// anchor this far (m) to the right of where it rests.
    #[serde(default)]
    pub pull: Option<f64>,
    /// Claims about the setup's own run (before the reveal) that the explanation quotes: they
    /// hold on it. Only with a reveal.
    #[serde(default)]
    pub setup_checks: Vec<Check>,
    /// The run a wrong choice describes, on which an answer's check fails (for a numeric
    /// prediction: a run whose value lies outside the tolerance; for a task: a run that misses
    /// a goal, by default the setup's).
    #[serde(default)]
    pub counterfactual: Counterfactual,
}

/// The kinds of question.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Pick one of the choices.
    Choice,
    /// Type a number.
    Numeric,
    /// Tune the run until its goals hold.
    Task,
}

impl Question {
    /// Its kind.
    pub fn kind(&self) -> Kind {
        if self.task.is_some() {
            Kind::Task
        } else if self.numeric.is_some() {
            Kind::Numeric
        } else {
            Kind::Choice
        }
    }
}

/// A numeric prediction: the value of `check` (its `what`, with a `name` to quote and no
/// bounds) on the answer's run, to within `tolerance` (in the check's unit) or
/// `relative` (a fraction of the value), whichever is wider.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Numeric {
    /// What the number is.
    pub check: Check,
    /// The absolute tolerance, in the check's unit.
    #[serde(default)]
    pub tolerance: f64,
    /// The relative tolerance, a fraction of the value.
    #[serde(default)]
    pub relative: f64,
    /// The unit the student types the number in (`N`, `mm`, `s`).
    #[serde(default)]
    pub unit: String,
}

/// A design task: goals the student's own run must meet, and a solution (dotted parameters over
/// the setup) on whose run they hold.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// The goals, each a check on the student's run.
    pub goals: Vec<Goal>,
    /// A solution: its run (the answer's run) meets every goal.
    pub solution: BTreeMap<String, Value>,
}

/// One goal of a design task.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// What it measures, for the student ("the overshoot of x1, %").
    pub text: String,
    /// The claim about the student's run.
    pub check: Check,
}

/// One answer to pick: its text, and the checks that make it true of a run.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Choice {
    /// What the student reads.
    pub text: String,
    /// Its claims about the run: all hold on the answer's run for the answer; at least one
    /// fails on it for a wrong choice.
    pub checks: Vec<Check>,
}

/// A run on which the answer is wrong: the setup with `set` applied (without the reveal), the
/// run a wrong choice describes; with `set` empty, the setup's own run (for a question whose
/// reveal changes the run).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Counterfactual {
    /// The wrong choice it makes true, counted from 1: its checks hold on this run. Needed
    /// with `set`; optional for the setup's run.
    pub choice: Option<usize>,
    /// Dotted parameters over the setup.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}

/// The lessons, parsed once; a file that does not parse is reported (the tests make sure
/// none does).
pub fn all() -> &'static Result<Vec<Lesson>, String> {
    static ALL: OnceLock<Result<Vec<Lesson>, String>> = OnceLock::new();
    ALL.get_or_init(load)
}

/// Natively: [`FILES`], parsed as TOML (an error names the file and the line).
#[cfg(not(target_arch = "wasm32"))]
fn load() -> Result<Vec<Lesson>, String> {
    FILES.iter().map(|(f, text)| parse(f, text)).collect()
}

/// In the page: the same files as JSON, converted by the build script (`build.rs`), so that the
/// module carries no TOML parser.
#[cfg(target_arch = "wasm32")]
fn load() -> Result<Vec<Lesson>, String> {
    serde_json::from_str(include_str!(concat!(env!("OUT_DIR"), "/lessons.json")))
        .map_err(|e| format!("lessons (as converted at build time): {e}"))
}

/// The lessons, or none when a file is broken.
pub fn list() -> &'static [Lesson] {
    all().as_deref().unwrap_or(&[])
}

/// The lesson of a name.
pub fn find(name: &str) -> Option<(usize, &'static Lesson)> {
    list().iter().enumerate().find(|(_, l)| l.name == name)
}

/// Parses one lesson file.
pub fn parse(file: &str, text: &str) -> Result<Lesson, String> {
    toml::from_str::<Lesson>(text).map_err(|e| format!("lessons/{file}: {e}"))
}

/// What a step simulates: the paper's planar arm, or a URDF arm (docs/model.md §18) as the
/// arm page sets it up (a preset of [`impedance_core::arm::ARM_SCENARIOS`] and overrides).
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per run of a step, not an array of them
pub enum Setup {
    /// The planar arm's parameters.
    Planar(Params),
    /// A URDF arm's setup.
    Arm(ArmSetup),
}

impl Setup {
    /// The planar arm's parameters, `None` for a URDF arm.
    pub fn planar(&self) -> Option<&Params> {
        match self {
            Setup::Planar(p) => Some(p),
            Setup::Arm(_) => None,
        }
    }
}

/// Whether dotted `pairs` set up a URDF arm: a `robot.model` other than `planar`, or an arm's
/// scenario.
fn is_arm(pairs: &BTreeMap<String, Value>) -> bool {
    let model = pairs.get("robot.model").and_then(Value::as_str);
    let scenario = pairs.get("scenario").and_then(Value::as_str);
    model.is_some_and(|m| m != "planar")
        || scenario.is_some_and(impedance_core::arm::ArmParams::is_arm_scenario)
}

/// The parameters of dotted `pairs` over the preset of their scenario, then `more` over them:
/// the planar arm's, or a URDF arm's when `pairs` set one up ([`is_arm`]; the arm is
/// `robot.model`, `panda` by default, the scenario `panda-free` by default). The error names the
/// field, the value and the range.
fn build(pairs: &BTreeMap<String, Value>, more: &BTreeMap<String, Value>) -> Result<Setup, String> {
    if is_arm(pairs) {
        let name = pairs
            .get("robot.model")
            .and_then(Value::as_str)
            .unwrap_or("panda");
        let robot = Robot::from_name(name)
            .filter(|r| *r != Robot::Planar)
            .ok_or_else(|| format!("robot.model = `{name}`: a lesson runs `panda` or `ur5`"))?;
        let scenario = pairs
            .get("scenario")
            .and_then(Value::as_str)
            .unwrap_or("panda-free");
        let mut all = pairs.clone();
        all.extend(more.iter().map(|(k, v)| (k.clone(), v.clone())));
        let sets = all
            .into_iter()
            .filter(|(k, _)| k != "scenario" && k != "robot.model")
            .collect();
        return ArmSetup::new(robot, scenario, sets).map(Setup::Arm);
    }
    let mut b = ParamsBuilder::new();
    for (k, v) in pairs.iter().filter(|(k, _)| *k == "scenario") {
        b.set_value(k, v.clone()).map_err(|e| e.to_string())?;
    }
    for (k, v) in pairs.iter().chain(more).filter(|(k, _)| *k != "scenario") {
        b.set_value(k, v.clone()).map_err(|e| e.to_string())?;
    }
    b.build().map(Setup::Planar).map_err(|e| e.to_string())
}

/// The runs a step's checks are measured on: the setup's, the answer's (the setup with the
/// reveal; the same run without one) and the counterfactual's. Each is simulated when a check
/// first asks for it.
pub struct StepRuns {
    /// The setup's run: what is on screen while the student predicts.
    pub setup: Outcome,
    /// The run the answer describes, `None` when it is the setup's (no reveal).
    answer: Option<Outcome>,
    /// The run the counterfactual's wrong choice describes, `None` when it is the setup's.
    counterfactual: Option<Outcome>,
}

impl StepRuns {
    /// The run the answer describes.
    pub fn answer(&self) -> &Outcome {
        self.answer.as_ref().unwrap_or(&self.setup)
    }

    /// The counterfactual run.
    pub fn counterfactual(&self) -> &Outcome {
        self.counterfactual.as_ref().unwrap_or(&self.setup)
    }
}

impl Step {
    /// The parameters of the step's setup.
    pub fn params(&self) -> Result<Setup, String> {
        build(&self.setup, &BTreeMap::new())
    }

    /// The parameters once the question is answered (the setup and the reveal; for a design
    /// task, the setup and the solution).
    pub fn revealed(&self) -> Result<Setup, String> {
        match &self.question.task {
            Some(t) => build(&self.setup, &t.solution),
            None => build(&self.setup, &self.question.reveal),
        }
    }

    /// The parameters of the counterfactual run (the setup and its `set`).
    pub fn counterfactual(&self) -> Result<Setup, String> {
        build(&self.setup, &self.question.counterfactual.set)
    }

    /// The step's runs (none simulated yet).
    pub fn runs(&self) -> Result<StepRuns, String> {
        let setup = self.params()?;
        let answer = self.revealed()?;
        let counterfactual = self.counterfactual()?;
        Ok(StepRuns {
            answer: (answer != setup).then(|| Outcome::of(answer)),
            counterfactual: (counterfactual != setup).then(|| Outcome::of(counterfactual)),
            setup: Outcome::of(setup),
        })
    }

    /// Whether the step runs a URDF arm (its setup names one).
    pub fn arm(&self) -> bool {
        is_arm(&self.setup)
    }

    /// Whether the highlighted plots are veiled until the pick: the question reveals nothing by
    /// new parameters or by a hands-on pull, so the run on screen already shows the answer.
    pub fn veils(&self) -> bool {
        self.question.reveal.is_empty()
            && self.question.pull.is_none()
            && self.question.kind() != Kind::Task
    }

    /// Whether presenter mode shows the control of `name` (a slider path, a switch id or a
    /// choice path).
    pub fn shows_control(&self, name: &str) -> bool {
        self.controls.iter().any(|c| c == name)
    }

    /// The answer's choice.
    pub fn answer(&self) -> Option<&Choice> {
        self.question
            .choices
            .get(self.question.answer.checked_sub(1)?)
    }

    /// Every named check of the question, with the run it is measured on: the answer's checks
    /// on the answer's run, the setup's checks on the setup's.
    pub fn named_checks(&self) -> impl Iterator<Item = (&str, &Check, Which)> {
        let q = &self.question;
        let answer = self
            .answer()
            .into_iter()
            .flat_map(|c| &c.checks)
            .chain(q.numeric.iter().map(|n| &n.check))
            .chain(q.task.iter().flat_map(|t| t.goals.iter().map(|g| &g.check)))
            .map(|c| (c, Which::Answer));
        let setup = self.question.setup_checks.iter().map(|c| (c, Which::Setup));
        answer
            .chain(setup)
            .filter_map(|(c, w)| Some((c.name.as_deref()?, c, w)))
    }
}

/// Which run of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// The setup's.
    Setup,
    /// The answer's.
    Answer,
}

impl StepRuns {
    /// One of the runs.
    pub fn get(&self, which: Which) -> &Outcome {
        match which {
            Which::Setup => &self.setup,
            Which::Answer => self.answer(),
        }
    }
}

/// Lesson `lesson` (an index) as the student gets it: its variant of `seed` (see [`variant`]),
/// or the lesson as written without a seed or variants. Each variant is drawn once and kept.
pub fn get(lesson: usize, seed: Option<u64>) -> Option<&'static Lesson> {
    thread_local! {
        static DRAWN: std::cell::RefCell<BTreeMap<(usize, u64), &'static Lesson>> =
            const { std::cell::RefCell::new(BTreeMap::new()) };
    }
    let l = list().get(lesson)?;
    let Some(seed) = seed.filter(|_| !l.variants.is_empty()) else {
        return Some(l);
    };
    if let Some(v) = DRAWN.with(|d| d.borrow().get(&(lesson, seed)).copied()) {
        return Some(v);
    }
    // The tests draw every lesson's variants; one that fails here falls back to the lesson.
    let v: &'static Lesson = match l.variant(seed) {
        Ok(v) => Box::leak(Box::new(v)),
        Err(_) => l,
    };
    DRAWN.with(|d| d.borrow_mut().insert((lesson, seed), v));
    Some(v)
}

/// The explanation of step `step` of lesson `lesson` (indices; its variant of `seed`) as the
/// page shows it: the template filled in from the step's runs, simulated on the first call and
/// kept.
pub fn explained(lesson: usize, step: usize, seed: Option<u64>) -> Result<String, String> {
    /// The explanations rendered: (lesson, step, seed) to the text.
    type Done = BTreeMap<(usize, usize, Option<u64>), Result<String, String>>;
    thread_local! {
        static DONE: std::cell::RefCell<Done> =
            const { std::cell::RefCell::new(BTreeMap::new()) };
    }
    if let Some(done) = DONE.with(|d| d.borrow().get(&(lesson, step, seed)).cloned()) {
        return done;
    }
    let text = get(lesson, seed)
        .and_then(|l| l.steps.get(step))
        .ok_or_else(|| format!("no step {} in lesson {}", step + 1, lesson + 1))
        .and_then(explain::explain);
    DONE.with(|d| d.borrow_mut().insert((lesson, step, seed), text.clone()));
    text
}
