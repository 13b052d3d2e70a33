//! The address bar's one writer: one effect over everything the URL holds (the parameters or the
//! URDF arm's fields ([`crate::robot::url`]), the
//! Sweep panel's settings once they are in the URL, the lesson step and its variant's seed,
//! presenter mode and the
//! mode) writes the whole query ([`query::compose`]). A change of the parameters alone is written
//! once the page has been quiet for [`DELAY_MS`] (a slider sends many); a change of the rest (a
//! lesson step, presenter mode, the mode, a sweep setting) at once. Nothing else in the page
//! writes the URL.

use std::time::Duration;

use leptos::leptos_dom::helpers::TimeoutHandle;
use leptos::prelude::*;

use crate::browser::replace_query;
use crate::lessons;
use crate::query::{self, PageQuery};
use crate::state::{Lab, PageMode};
use crate::sweep::url as sweep_url;
use crate::sweep::Settings;

/// How long the page waits after the last change to write the URL, ms: `history.replaceState`
/// takes several ms of the main thread, too long to pay between an input and its redraw.
pub const DELAY_MS: u64 = 200;

/// The URL writer's handle (`Copy`).
#[derive(Clone, Copy)]
pub struct Address {
    /// The write waiting for quiet.
    pending: StoredValue<Option<TimeoutHandle>, LocalStorage>,
    /// The parameters' text and the rest's, as last composed.
    last: StoredValue<(String, String)>,
}

/// The page's own keys of the state: the lesson step, presenter mode, the mode (tracked).
fn page_keys(lab: Lab) -> PageQuery {
    let at = lab.lesson.get();
    PageQuery {
        lesson: at
            .and_then(|a| lessons::list().get(a.lesson))
            .map(|l| l.name.clone()),
        step: at.map(|a| a.step + 1),
        seed: at.and_then(|a| a.seed),
        present: lab.present.get(),
        hands_on: lab.mode.get() == PageMode::HandsOn,
    }
}

impl Address {
    /// Starts the writer: from now on every change of `lab`'s parameters and page keys, and of
    /// the sweep's `settings` while `in_url`, rewrites the URL after [`DELAY_MS`] of quiet.
    pub fn install(lab: Lab, settings: RwSignal<Settings>, in_url: RwSignal<bool>) -> Address {
        let a = Address {
            pending: StoredValue::new_local(None),
            last: StoredValue::new((String::new(), String::new())),
        };
        Effect::new(move |_| {
            // A URDF arm's fields replace the planar parameters (a file's are none).
            let params = crate::components::robot::url_text(lab)
                .unwrap_or_else(|| lab.params.with(query::write));
            let sweep = if in_url.get() {
                settings.with(sweep_url::write)
            } else {
                String::new()
            };
            let text = query::compose(&params, &sweep, &page_keys(lab));
            let rest = text.get(params.len()..).unwrap_or_default().to_string();
            let at_once = a.last.with_value(|(_, r)| *r != rest);
            a.last.set_value((params, rest));
            if at_once {
                a.cancel();
                replace_query(&text);
            } else {
                a.write_later(text);
            }
        });
        a
    }

    fn cancel(self) {
        if let Some(old) = self.pending.try_update_value(Option::take).flatten() {
            old.clear();
        }
    }

    /// Writes `text` once the page is quiet (a newer text replaces it).
    fn write_later(self, text: String) {
        let handle = set_timeout_with_handle(
            move || {
                self.pending.set_value(None);
                replace_query(&text);
            },
            Duration::from_millis(DELAY_MS),
        )
        .ok();
        if let Some(old) = self
            .pending
            .try_update_value(|p| std::mem::replace(p, handle))
            .flatten()
        {
            old.clear();
        }
    }

    /// Whether the URL is written (no write waits).
    pub fn idle(self) -> bool {
        self.pending.with_value(Option::is_none)
    }
}
