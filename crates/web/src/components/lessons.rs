//! The lessons: the list (opened by the "Lessons" control), the card of the step on screen
//! (its text, its question and the answer once picked, the way to the next step), and the
//! actions that open a step and reveal its answer. The lessons' data is [`crate::lessons`].

use leptos::prelude::*;

use crate::browser::now_ms;
use crate::components::cited;
use crate::lessons;
use crate::lessons::score::{self, Scores};
use crate::live::{use_live, Live};
use crate::plot::PlotKind;
use crate::robot::runner::ArmRunner;
use crate::runner::{use_runner, Runner};
use crate::state::{use_lab, Lab, LessonAt, PageMode};
use crate::telemetry;

/// Publishes the lesson step in the test contract.
fn publish(lab: Lab) {
    let at = lab.lesson.get_untracked();
    let Some((a, l, s)) = at.and_then(|a| {
        let l = a.lesson()?;
        Some((a, l, l.steps.get(a.step)?))
    }) else {
        telemetry::lesson(None);
        return;
    };
    telemetry::lesson(Some(telemetry::LessonStep {
        name: &l.name,
        step: a.step + 1,
        picked: a.picked.map(|p| p + 1),
        answer: s.question.answer,
        seed: a.seed,
        kind: match s.question.kind() {
            lessons::Kind::Choice => "choice",
            lessons::Kind::Numeric => "numeric",
            lessons::Kind::Task => "task",
        },
        typed: a.typed,
        mode: if s.mode == PageMode::HandsOn {
            "hands-on"
        } else {
            "runs"
        },
        veils: s.veils(),
        reveal: s
            .question
            .reveal
            .iter()
            .map(|(k, v)| (k.as_str(), impedance_core::params::path::value_text(v)))
            .collect(),
    }));
}

thread_local! {
    /// The URDF arm's runner, for the steps that run one (set once by the app).
    static ARM_RUNNER: std::cell::Cell<Option<ArmRunner>> = const { std::cell::Cell::new(None) };
}

/// Gives the lessons the URDF arm's runner (the app calls it once).
pub fn set_arm_runner(r: ArmRunner) {
    ARM_RUNNER.with(|a| a.set(Some(r)));
}

/// Puts a step's setup on the page: the planar arm's parameters (the URDF arm, if one is on,
/// goes: the page shows the planar arm), or a URDF arm's setup (the page switches to it, its
/// 3-D view and plots).
fn apply(lab: Lab, runner: Runner, setup: lessons::Setup) {
    let arm = ARM_RUNNER.with(std::cell::Cell::get);
    match setup {
        lessons::Setup::Planar(p) => {
            if lab.arm.setup.with_untracked(Option::is_some) {
                if let Some(a) = arm {
                    a.set(None);
                }
            }
            runner.edit(p, now_ms(), true);
        }
        lessons::Setup::Arm(s) => match arm {
            Some(a) => {
                if lab.arm.setup.with_untracked(Option::is_none) {
                    lab.arm.camera.set(Default::default());
                }
                lab.arm.error.set(None);
                a.set(Some(s));
            }
            None => lab.say("Lesson setup: the page has no URDF arm".into()),
        },
    }
}

/// Switches the mode (the hands-on loop starts with its mode).
pub fn set_mode(lab: Lab, live: Live, mode: PageMode) {
    if lab.mode.get_untracked() != mode {
        lab.mode.set(mode);
    }
    if mode == PageMode::HandsOn {
        live.start();
    }
}

/// Opens step `step` of lesson `lesson` (indices; its variant of `seed`): its setup, its mode,
/// the question unanswered.
pub fn open(lab: Lab, runner: Runner, live: Live, lesson: usize, step: usize, seed: Option<u64>) {
    let Some(s) = lessons::get(lesson, seed).and_then(|l| l.steps.get(step)) else {
        lab.say(format!(
            "Lessons: no step {} in lesson {}",
            step + 1,
            lesson + 1
        ));
        return;
    };
    lab.lessons_open.set(false);
    lab.lesson.set(Some(LessonAt {
        lesson,
        step,
        picked: None,
        seed,
        typed: None,
    }));
    TASK.with(|t| t.set(None));
    PREDICTION.with(|t| t.set(None));
    if seed.is_some() {
        SEED.with(|s| s.set(seed));
    }
    for (plot, view) in &s.views {
        if let Some((k, v)) = PlotKind::from_name(plot).and_then(|k| Some((k, k.view_named(view)?)))
        {
            lab.views.update(|vs| vs.set(k, v));
        }
    }
    match s.params() {
        Ok(setup) => apply(lab, runner, setup),
        Err(e) => lab.say(format!("Lesson setup: {e}")),
    }
    if s.mode == PageMode::HandsOn {
        set_mode(lab, live, PageMode::HandsOn);
        live.reset();
    } else {
        set_mode(lab, live, PageMode::Runs);
    }
    publish(lab);
    show_highlight();
}

/// Scrolls the first highlighted plot of the step on screen into view in its pane (side by side
/// with the controls only: on a phone the student reads the step first). Cards hidden by the
/// mode or the arm (a `display: none` wrapper) have no box and are skipped.
fn show_highlight() {
    use wasm_bindgen::JsCast;
    let wide = web_sys::window()
        .and_then(|w| w.inner_width().ok())
        .and_then(|v| v.as_f64())
        .is_some_and(|w| w >= 1000.0);
    if wide {
        set_timeout(
            || {
                let Some(list) = web_sys::window()
                    .and_then(|w| w.document())
                    .and_then(|d| d.query_selector_all(".plots .card.highlight").ok())
                else {
                    return;
                };
                let card = (0..list.length())
                    .filter_map(|i| list.item(i))
                    .filter_map(|n| n.dyn_into::<web_sys::Element>().ok())
                    .find(|e| e.client_height() > 0);
                if let Some(c) = card {
                    c.scroll_into_view_with_bool(true);
                }
            },
            std::time::Duration::ZERO,
        );
    }
}

/// Opens a lesson step by the URL's `lesson` name and `step` (counted from 1); a bad name or
/// step is a message.
pub fn open_named(
    lab: Lab,
    runner: Runner,
    live: Live,
    name: &str,
    step: Option<usize>,
    seed: Option<u64>,
) {
    match lessons::find(name) {
        Some((i, l)) => {
            let n = step.unwrap_or(1);
            if n == 0 || n > l.steps.len() {
                lab.say(format!(
                    "URL: step = {n} ignored: lesson {name} has steps 1 to {}",
                    l.steps.len()
                ));
                open(lab, runner, live, i, 0, seed);
            } else {
                open(lab, runner, live, i, n - 1, seed);
            }
        }
        None => lab.say(format!(
            "URL: lesson = `{}` ignored: no such lesson (the lessons: {})",
            name.chars().take(40).collect::<String>(),
            lessons::list()
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// The student picks choice `choice` (from 0): the answer is revealed, by new parameters or
/// by unveiling the plot, and in hands-on mode by a demonstration pull.
pub fn pick(lab: Lab, runner: Runner, live: Live, choice: usize) {
    let Some(at) = lab.lesson.get_untracked() else {
        return;
    };
    if at.picked.is_some() {
        return;
    }
    let Some(s) = at.step() else { return };
    lab.lesson.set(Some(LessonAt {
        picked: Some(choice),
        ..at
    }));
    if let Some(l) = lessons::list()
        .get(at.lesson)
        .filter(|_| s.question.kind() == lessons::Kind::Choice)
    {
        record(&l.name, at.step + 1, choice + 1 == s.question.answer, false);
    }
    if !s.question.reveal.is_empty() {
        match s.revealed() {
            Ok(setup) => apply(lab, runner, setup),
            Err(e) => lab.say(format!("Lesson reveal: {e}")),
        }
    }
    if let Some(dx) = s.question.pull {
        if s.mode == PageMode::HandsOn {
            live.demo_pull(dx);
        }
    }
    publish(lab);
}

/// The student types `typed` for a numeric prediction: it is graded against the answer's run
/// (simulated once, with the explanation), and the reveal is applied as for a pick.
pub fn predict(lab: Lab, runner: Runner, live: Live, typed: f64) {
    let Some(at) = lab.lesson.get_untracked() else {
        return;
    };
    let Some(s) = at.step() else { return };
    let Some(n) = &s.question.numeric else { return };
    if at.picked.is_some() || !typed.is_finite() {
        return;
    }
    let right = match s
        .runs()
        .map_err(|e| e.to_string())
        .and_then(|r| n.grade(&r, typed))
    {
        Ok(g) => {
            let right = g.right;
            PREDICTION.with(|p| p.set(Some(g)));
            right
        }
        Err(e) => {
            lab.say(format!("Lesson: the prediction could not be graded: {e}"));
            return;
        }
    };
    lab.lesson.set(Some(LessonAt {
        typed: Some(typed),
        ..at
    }));
    if let Some(l) = lessons::list().get(at.lesson) {
        record(&l.name, at.step + 1, right, false);
    }
    pick(lab, runner, live, 0);
}

/// The result of the design task on screen, once checked: whether every goal is met, and the
/// feedback of each goal.
type TaskResult = Option<(bool, Vec<lessons::grade::GoalResult>)>;

thread_local! {
    /// The result of the design task on screen (reset when a step opens).
    static TASK: ArcRwSignal<TaskResult> = ArcRwSignal::new(None);
    /// The graded numeric prediction on screen (reset when a step opens).
    static PREDICTION: ArcRwSignal<Option<lessons::grade::Prediction>> = ArcRwSignal::new(None);
    /// The seed of the last lesson opened with one (`?seed=N`): the course page opens every
    /// lesson with it.
    static SEED: std::cell::Cell<Option<u64>> = const { std::cell::Cell::new(None) };
    /// The student's scores, as stored.
    static SCORES: ArcRwSignal<Scores> = ArcRwSignal::new(load_scores());
}

/// The scores signal (tracked where read).
fn scores() -> ArcRwSignal<Scores> {
    SCORES.with(Clone::clone)
}

/// The scores in `localStorage` (none outside a browser or without storage).
fn load_scores() -> Scores {
    storage()
        .and_then(|st| st.get_item(score::STORAGE_KEY).ok().flatten())
        .map_or_else(Scores::default, |t| Scores::parse(&t))
}

fn storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok().flatten()
}

/// Records an answer (see [`Scores::record`]) and stores the scores.
fn record(lesson: &str, step: usize, right: bool, retry: bool) {
    let all = scores();
    let mut changed = false;
    all.update(|s| changed = s.record(lesson, step, right, retry));
    if changed {
        if let Some(st) = storage() {
            let _ = st.set_item(score::STORAGE_KEY, &all.with_untracked(Scores::text));
        }
    }
}

/// Checks the design task on the student's own run (the parameters on screen, simulated here:
/// the same run as on screen, the simulation being deterministic).
pub fn check_task(lab: Lab) {
    let Some(at) = lab.lesson.get_untracked() else {
        return;
    };
    let Some(t) = at.step().and_then(|s| s.question.task.as_ref()) else {
        return;
    };
    let run = lessons::Outcome::new(lab.params.get_untracked());
    match t.grade(&run) {
        Ok(goals) => {
            let met = goals.iter().all(|g| g.met);
            if let Some(l) = lessons::list().get(at.lesson) {
                record(&l.name, at.step + 1, met, true);
            }
            TASK.with(|s| s.set(Some((met, goals))));
            if met && at.picked.is_none() {
                lab.lesson.set(Some(LessonAt {
                    picked: Some(0),
                    ..at
                }));
            }
            publish(lab);
        }
        Err(e) => lab.say(format!("Lesson: the task could not be checked: {e}")),
    }
}

/// Forgets every score.
fn reset_scores() {
    scores().set(Scores::default());
    if let Some(st) = storage() {
        let _ = st.remove_item(score::STORAGE_KEY);
    }
}

/// Closes the lesson.
pub fn close(lab: Lab) {
    lab.lesson.set(None);
    publish(lab);
}

/// The list of lessons.
#[component]
pub fn LessonList() -> impl IntoView {
    let lab = use_lab();
    let runner = use_runner();
    let live = use_live();
    let broken = lessons::all().as_ref().err().cloned();
    let course_total = move || {
        let (mut right, mut steps, mut done) = (0, 0, 0);
        scores().with(|sc| {
            for l in lessons::list() {
                let s = sc.summary(&l.name, l.steps.len());
                right += s.right;
                steps += s.steps;
                done += usize::from(s.state() == "done");
            }
        });
        format!(
            "Your score, kept in this browser: {right} of {steps} steps right; {done} of {} lessons done.",
            lessons::list().len()
        )
    };
    view! {
        <div class="lesson-list" id="lesson-list" role="dialog" aria-label="Lessons" hidden=move || !lab.lessons_open.get()>
            <div class="lesson-list-head">
                <h2>"The course: follow the paper, predict, then see"</h2>
                <span class="buttons">
                    <button id="scores-reset" title="Forget the scores kept in this browser" on:click=move |_| reset_scores()>"Reset scores"</button>
                    <button id="lessons-close" on:click=move |_| lab.lessons_open.set(false)>"Close"</button>
                </span>
            </div>
            {broken.map(|e| view! { <p class="error">{e}</p> })}
            <p class="hint">{course_total}</p>
            <ol>
                {lessons::list().iter().enumerate().map(|(i, l)| {
                    let (name, steps): (&'static str, usize) = (l.name.as_str(), l.steps.len());
                    let summary = move || scores().with(|s| s.summary(name, steps));
                    let state = move || summary().state();
                    let score = move || {
                        let s = summary();
                        format!("{} of {} right", s.right, s.steps)
                    };
                    // The student's seed stays with them from lesson to lesson.
                    let seed = move || SEED.with(std::cell::Cell::get);
                    view! {
                        <li class="course-lesson" data-lesson=l.name.clone() data-state=state>
                            <button class="lesson-open" data-lesson=l.name.clone() on:click=move |_| open(lab, runner, live, i, 0, seed())>
                                {l.title.clone()}
                            </button>
                            <span class="course-state">{state}</span>" · "<span class="course-score">{score}</span>
                            <span class="hint">" · "{format!("{steps} steps")}" · "{l.summary.clone()}</span>
                            <Objectives lesson=l/>
                        </li>
                    }
                }).collect_view()}
            </ol>
        </div>
    }
}

/// A lesson's objectives, and the lessons to take first.
#[component]
fn Objectives(lesson: &'static lessons::Lesson) -> impl IntoView {
    let after = (!lesson.prerequisites.is_empty()).then(|| {
        let titles = lesson
            .prerequisites
            .iter()
            .map(|p| lessons::find(p).map_or(p.as_str(), |(_, l)| l.title.as_str()))
            .collect::<Vec<_>>()
            .join("; ");
        view! { <p class="hint prerequisites">"Take first: "{titles}</p> }
    });
    view! {
        <ul class="objectives">
            {lesson.objectives.iter().map(|o| view! { <li>{cited(o)}</li> }).collect_view()}
        </ul>
        {after}
    }
}

/// The printable page of a lesson: every step's text, question and choices; with the teacher's
/// switch on, the answers and the teacher's notes.
#[component]
fn Printable(
    lesson: &'static lessons::Lesson,
    teacher: bool,
    close: impl Fn() + Send + Sync + 'static,
) -> impl IntoView {
    let steps = lesson
        .steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let q = &s.question;
            let key_text = match q.kind() {
                lessons::Kind::Choice => format!("Answer: {}.", q.answer),
                lessons::Kind::Numeric => "Answer: the run's value.".to_string(),
                lessons::Kind::Task => format!(
                    "A solution: {}.",
                    q.task.as_ref().map_or(String::new(), |t| t
                        .solution
                        .iter()
                        .map(|(k, v)| format!("{k} = {}", impedance_core::params::path::value_text(v)))
                        .collect::<Vec<_>>()
                        .join(", "))
                ),
            };
            let key = teacher.then(|| view! { <p class="answer-key">{key_text}</p> });
            let goals = q.task.as_ref().map(|t| {
                view! { <ul>{t.goals.iter().map(|g| view! { <li>{lessons::grade::feedback_bounds(&g.text, &g.check)}</li> }).collect_view()}</ul> }
            });
            let numeric = q.numeric.as_ref().map(|n| {
                view! { <p>{format!("Your prediction: ________ {}", n.unit)}</p> }
            });
            view! {
                <section class="print-step">
                    <h3>{format!("Step {}: {}", i + 1, s.title)}</h3>
                    <p>{cited(&s.text)}</p>
                    <p class="question">{s.question.prompt.clone()}</p>
                    <ol>{s.question.choices.iter().map(|c| view! { <li>{c.text.clone()}</li> }).collect_view()}</ol>
                    {goals}
                    {numeric}
                    {key}
                </section>
            }
        })
        .collect_view();
    let notes =
        teacher.then(|| view! { <h3>"Teacher's notes"</h3> <p>{cited(&lesson.teacher)}</p> });
    view! {
        <div class="lesson-printable" id="lesson-printable" role="dialog" aria-label="Printable lesson">
            <div class="buttons no-print">
                <button id="lesson-print-now" class="primary" on:click=|_| {
                    if let Some(w) = web_sys::window() {
                        let _ = w.print();
                    }
                }>"Print"</button>
                <button id="lesson-print-close" on:click=move |_| close()>"Close"</button>
            </div>
            <h2>{lesson.title.clone()}</h2>
            <p>{lesson.summary.clone()}</p>
            <Objectives lesson=lesson/>
            {steps}
            {notes}
        </div>
    }
}

/// The card of the lesson step on screen.
#[component]
pub fn LessonCard() -> impl IntoView {
    let lab = use_lab();
    let runner = use_runner();
    let live = use_live();
    // The teacher's switch (answers and notes shown) and the printable page: this card's own.
    let teacher = RwSignal::new(false);
    let printing = RwSignal::new(false);
    let body = move || {
        let at = lab.lesson.get()?;
        let lesson = at.lesson()?;
        let s = lesson.steps.get(at.step)?;
        let n = lesson.steps.len();
        let q = &s.question;
        let kind = q.kind();
        let answer = q.answer.saturating_sub(1);
        let choices = q
            .choices
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let class = match at.picked {
                    None if teacher.get() && i == answer => "choice key",
                    None => "choice",
                    Some(_) if i == answer => "choice right",
                    Some(p) if p == i => "choice wrong",
                    Some(_) => "choice",
                };
                view! {
                    <li><button class=class data-choice-index=(i + 1).to_string() disabled=at.picked.is_some()
                        on:click=move |_| pick(lab, runner, live, i)>{c.text.clone()}</button></li>
                }
            })
            .collect_view();
        let input = (kind == lessons::Kind::Numeric).then(|| {
            let unit = q.numeric.as_ref().map_or(String::new(), |n| n.unit.clone());
            let typed = RwSignal::new(String::new());
            let go = move || {
                match typed.get_untracked().trim().replace(',', ".").parse::<f64>() {
                    Ok(v) if v.is_finite() => predict(lab, runner, live, v),
                    _ => lab.say("Lesson: type a number".to_string()),
                }
            };
            view! {
                <form class="predict" on:submit=move |ev| { ev.prevent_default(); go(); }>
                    <label>"Your prediction: "
                        <input id="lesson-number" type="text" inputmode="decimal" size="8" disabled=at.picked.is_some()
                            prop:value=move || at.typed.map_or_else(|| typed.get(), |t| t.to_string())
                            on:input=move |ev| typed.set(event_target_value(&ev))/>
                        " "{unit}
                    </label>
                    " "<button id="lesson-predict" type="submit" class="primary" disabled=at.picked.is_some()>"Check"</button>
                </form>
            }
        });
        let task = (kind == lessons::Kind::Task).then(|| {
            let result = TASK.with(|t| t.get());
            let goals = q.task.as_ref().map(|t| t.goals.clone()).unwrap_or_default();
            let items = goals
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let got = result.as_ref().and_then(|(_, r)| r.get(i).cloned());
                    let met = got.as_ref().map(|r| if r.met { "true" } else { "false" });
                    let text = got.map_or_else(
                        || lessons::grade::feedback_bounds(&g.text, &g.check),
                        |r| r.feedback,
                    );
                    view! { <li class="goal" data-met=met>{text}</li> }
                })
                .collect_view();
            let verdict = result.as_ref().map(|(met, _)| {
                let text = if *met {
                    "Every goal is met on your run."
                } else {
                    "Not yet: tune the controls and check again."
                };
                view! { <p class="task-verdict" id="lesson-task-verdict" data-met=met.to_string()><b>{text}</b></p> }
            });
            view! {
                <ul class="goals" id="lesson-goals">{items}</ul>
                <button id="lesson-check-task" class="primary" on:click=move |_| check_task(lab)>"Check my run"</button>
                {verdict}
            }
        });
        let hint = match kind {
            lessons::Kind::Numeric => {
                "Predict the number, type it and check: the run then shows it."
            }
            lessons::Kind::Task => "Tune the controls, then check your run against the goals.",
            lessons::Kind::Choice if s.veils() => {
                "Predict first: the highlighted plot is veiled until you pick."
            }
            lessons::Kind::Choice if s.mode == PageMode::HandsOn => {
                "Predict, then pick: the page pulls the arm for you (or pull it yourself)."
            }
            lessons::Kind::Choice => "Predict, then pick: the run changes to show the answer.",
        };
        let reveal = match at.picked {
            Some(p) => {
                let verdict = match kind {
                    lessons::Kind::Choice if p == answer => "Right.".to_string(),
                    lessons::Kind::Choice => "Not quite.".to_string(),
                    lessons::Kind::Numeric => {
                        let unit = q.numeric.as_ref().map_or("", |n| n.unit.as_str());
                        let f = lessons::explain::Format::default();
                        PREDICTION.with(|g| g.get()).map_or_else(String::new, |g| {
                            format!(
                                "{} The run gives {} {unit} (graded within ± {}).",
                                if g.right { "Right." } else { "Not quite." },
                                f.write(g.value),
                                f.write(g.tolerance)
                            )
                        })
                    }
                    lessons::Kind::Task => "A solution:".to_string(),
                };
                let applied = (!q.reveal.is_empty()).then(|| {
                    let list = q
                        .reveal
                        .iter()
                        .map(|(k, v)| {
                            format!("{k} = {}", impedance_core::params::path::value_text(v))
                        })
                        .collect::<Vec<_>>()
                        .join(", ");
                    view! { <p class="hint applied">"Now running with "{list}"."</p> }
                });
                // The explanation's numbers are the step's runs' (simulated once, on the pick).
                let explain = lessons::explained(at.lesson, at.step, at.seed)
                    .unwrap_or_else(|e| format!("(The explanation could not be computed: {e}.)"));
                view! { <p class="explain" id="lesson-explain"><b>{verdict}</b>" "{cited(&explain)}</p> {applied} }.into_any()
            }
            // Once a task is checked, its goals say what to do.
            None if kind == lessons::Kind::Task && TASK.with(|t| t.get()).is_some() => {
                ().into_any()
            }
            None => view! { <p class="explain hint">{hint}</p> }.into_any(),
        };
        let variant = at
            .seed
            .filter(|_| !lesson.variants.is_empty())
            .and_then(|seed| {
                let drawn = lessons::list().get(at.lesson)?.drawn(seed).ok()?;
                // The parameters drawn for this step; a drawn target shows in the goals.
                let own = |k: &str| {
                    lesson
                        .variants
                        .get(k)
                        .is_some_and(|r| r.steps.is_empty() || r.steps.contains(&(at.step + 1)))
                };
                let params = drawn
                    .iter()
                    .filter(|(k, _)| !k.starts_with("check.") && own(k))
                    .map(|(k, v)| {
                        format!("{k} = {}", lessons::explain::Format::default().write(*v))
                    })
                    .collect::<Vec<_>>();
                let targets = drawn.keys().any(|k| k.starts_with("check.") && own(k));
                let text = match (params.is_empty(), targets) {
                    (true, false) => return None,
                    (false, false) => format!("Your variant (seed {seed}): {}.", params.join(", ")),
                    (true, true) => {
                        format!("Your variant (seed {seed}): targets of your own, in the goals.")
                    }
                    (false, true) => format!(
                        "Your variant (seed {seed}): {}, and targets of your own.",
                        params.join(", ")
                    ),
                };
                Some(view! { <p class="hint lesson-variant" id="lesson-variant">{text}</p> })
            });
        let stored = {
            let name = lesson.name.clone();
            let step = at.step + 1;
            move || match scores().with(|sc| sc.of(&name, step)) {
                Some(1) => "scored: right",
                Some(_) => "scored: not right",
                None => "",
            }
        };
        let prev = (at.step > 0).then(|| {
            view! { <button id="lesson-prev" on:click=move |_| open(lab, runner, live, at.lesson, at.step - 1, at.seed)>"← Back"</button> }
        });
        let next = (at.step + 1 < n).then(|| {
            view! { <button id="lesson-next" class="primary" on:click=move |_| open(lab, runner, live, at.lesson, at.step + 1, at.seed)>"Next step →"</button> }
        });
        let notes = teacher.get().then(|| {
            let key = match kind {
                lessons::Kind::Choice => format!(
                    "Answer: {}. {}",
                    answer + 1,
                    q.choices.get(answer).map_or("", |c| c.text.as_str())
                ),
                lessons::Kind::Numeric => {
                    "Answer: the value the run gives (shown after the check).".into()
                }
                lessons::Kind::Task => format!(
                    "A solution: {}.",
                    q.task.as_ref().map_or(String::new(), |t| t
                        .solution
                        .iter()
                        .map(|(k, v)| format!(
                            "{k} = {}",
                            impedance_core::params::path::value_text(v)
                        ))
                        .collect::<Vec<_>>()
                        .join(", "))
                ),
            };
            view! {
                <aside class="lesson-teacher" id="lesson-teacher">
                    <p><b>{key}</b></p>
                    <p>{cited(&lesson.teacher)}</p>
                </aside>
            }
        });
        let print = printing
            .get()
            .then(|| view! { <Printable lesson=lesson teacher=teacher.get() close=move || printing.set(false)/> });
        Some(view! {
            <section class="lesson-card" id="lesson-card" data-lesson=lesson.name.clone() data-step=(at.step + 1).to_string()
                data-kind=match kind { lessons::Kind::Choice => "choice", lessons::Kind::Numeric => "numeric", lessons::Kind::Task => "task" }>
                <p class="lesson-where">{format!("{} · step {} of {n}", lesson.title, at.step + 1)}</p>
                <details class="lesson-objectives" id="lesson-objectives"><summary>"Objectives"</summary><Objectives lesson=lesson/></details>
                <h2 id="lesson-title">{s.title.clone()}</h2>
                <p class="lesson-text" id="lesson-text">{cited(&s.text)}</p>
                {variant}
                <p class="question" id="lesson-question">{q.prompt.clone()}</p>
                <ol class="choices">{choices}</ol>
                {input}
                {task}
                {reveal}
                <p class="hint lesson-scored" id="lesson-scored">{stored}</p>
                {notes}
                <div class="buttons">{prev}{next}<button id="lesson-close" on:click=move |_| close(lab)>"Close lesson"</button>
                    <button id="lesson-teacher-switch" aria-pressed=move || teacher.get().to_string()
                        title="The answers and the teacher's notes" on:click=move |_| teacher.update(|t| *t = !*t)>"Teacher"</button>
                    <button id="lesson-print" title="Every step of the lesson on one page, to print"
                        on:click=move |_| printing.set(true)>"Printable"</button>
                </div>
                {print}
            </section>
        })
    };
    view! { {body} }
}
