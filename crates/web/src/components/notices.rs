//! The error line of the last run and the messages about rejected input.

use leptos::prelude::*;

use crate::state::use_lab;

/// The last run's error (hidden when it succeeded).
#[component]
pub fn ErrorLine() -> impl IntoView {
    let lab = use_lab();
    view! {
        <div id="error" role="alert" class="error" hidden=move || lab.error.with(Option::is_none)>
            {move || lab.error.get().unwrap_or_default()}
        </div>
    }
}

/// Messages about input the page could not use (URL values, typed numbers).
#[component]
pub fn Messages() -> impl IntoView {
    let lab = use_lab();
    view! {
        <div id="messages" class="messages" aria-live="polite">
            {move || lab.messages.get().into_iter().map(|m| view! { <div class="message">{m}</div> }).collect_view()}
        </div>
    }
}
