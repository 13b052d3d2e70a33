//! The composition root: reads the URL, creates the state, the frame scheduler, the canvases,
//! the renderer, the runner, the hands-on loop, the player and the sweep, gives them to the
//! components through context, starts the URL's one writer, installs the test contract and
//! mounts the page.

use std::time::Duration;

use leptos::prelude::*;

use crate::address::Address;
use crate::canvas::Canvases;
use crate::components::lessons::{open_named, set_mode};
use crate::components::App;
use crate::frames::Frames;
use crate::live::Live;
use crate::playback::Player;
use crate::query;
use crate::render::{Reason, Render};
use crate::robot::draw::ArmDraw;
use crate::robot::runner::ArmRunner;
use crate::robot::sweep::ArmSweeper;
use crate::runner::Runner;
use crate::state::{Lab, PageMode};
use crate::sweep::{self, Sweeper};
use crate::telemetry;

/// Mounts the page into `<body>` and starts the first run.
pub fn start() {
    let pairs = query::pairs(&crate::browser::search());
    // A URDF arm in the URL owns the parameters' fields; the planar arm keeps its defaults.
    let (arm, mut messages) = crate::robot::url::read(&pairs);
    let (params, planar_messages) = if arm.is_some() {
        (impedance_core::Params::default(), Vec::new())
    } else {
        query::read(&pairs)
    };
    messages.extend(planar_messages);
    let (sweep_settings, sweep_messages) = sweep::url::read(&pairs);
    messages.extend(sweep_messages);
    let page = query::page(&pairs);
    if let Err(e) = crate::lessons::all() {
        messages.push(e.clone());
    }
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("loading"))
    {
        el.remove();
    }
    leptos::mount::mount_to_body(move || {
        let lab = Lab::new(params, arm, messages);
        let frames = Frames::new();
        let canvases = Canvases::new();
        let render = Render::new(lab, canvases, frames);
        let runner = Runner::new(lab, render);
        let live = Live::new(lab, frames, canvases);
        let player = Player::new(lab, render, frames);
        let sweeper = Sweeper::new(lab, runner, frames, canvases, sweep_settings);
        let arm_runner = ArmRunner::new(lab, frames);
        let arm_draw = ArmDraw::install(lab, frames, canvases, arm_runner);
        let arm_sweeper = ArmSweeper::new();
        lab.provide();
        frames.provide();
        canvases.provide();
        render.provide();
        runner.provide();
        live.provide();
        player.provide();
        sweeper.provide();
        arm_runner.provide();
        crate::components::lessons::set_arm_runner(arm_runner);
        provide_context(arm_draw);
        arm_sweeper.provide();
        lab.present.set(page.present);
        let address = Address::install(lab, sweeper.settings, sweeper.in_url);
        telemetry::install(
            lab,
            move || runner.idle() && address.idle() && arm_runner.idle(),
            &Reason::ALL.map(Reason::name),
        );
        sweeper.install_telemetry();
        arm_sweeper.install_telemetry();
        // Once the page is built: watch the canvases, then run.
        set_timeout(
            move || {
                render.observe();
                runner.begin();
                // A lesson step from the URL sets its own parameters and mode.
                match &page.lesson {
                    Some(name) => open_named(lab, runner, live, name, page.step, page.seed),
                    None if page.hands_on => set_mode(lab, live, PageMode::HandsOn),
                    None => {}
                }
            },
            Duration::ZERO,
        );
        view! { <App/> }
    });
}
