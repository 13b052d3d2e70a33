//! Parameters: one typed structure with the names of docs/model.md §11, the four paper presets,
//! overrides by dotted path, and validation into a [`Result`] whose error names the field, the value
//! and the allowed range.
//!
//! The same names serve the JSON parameter file, the CLI's `--set` and the page's URL query.
//! A scenario name selects a preset; every other field overrides it:
//!
//! ```
//! use impedance_core::ParamsBuilder;
//! let mut b = ParamsBuilder::new();
//! b.set("scenario", "paper-3").unwrap();
//! b.set("controller.gamma", "40").unwrap();
//! b.set("controller.force_map", "inverse").unwrap(); // not JSON: taken as a string
//! let p = b.build().unwrap();
//! assert_eq!(p.controller.gamma, 40.0);
//! assert!(p.wall.enabled);
//! ```
//!
//! | file | what |
//! |---|---|
//! | `types.rs` | the structures and enums |
//! | `events.rs` | events in a run: their checks, the step each acts at, the parameters in force |
//! | `presets.rs` | the paper's four simulations |
//! | `specs.rs` | the one table of numeric fields (range, unit, meaning) and of choices |
//! | `validate.rs` | ranges, caps, the sampled loop's cross-field checks; typed params from a JSON tree |
//! | `builder.rs` | [`ParamsBuilder`]: preset + JSON file + `--set`, and [`Params::from_json`] |
//! | `path.rs` | dotted paths: [`path::split_index`], [`path::get`], [`path::set`], [`path::leaves`] |
//! | `tree.rs` | the parameters as a JSON tree addressed by a path's keys (shared plumbing) |
//! | `typed.rs` | typed parameters from a JSON tree, a mismatch named by its path |

mod builder;
pub mod events;
pub mod path;
mod presets;
mod specs;
mod tree;
pub(crate) mod typed;
mod types;
mod validate;

pub use builder::ParamsBuilder;
pub use events::{Applied, InForce, Scheduled, FIXED_DURING_A_RUN, MAX_EVENTS};
pub use specs::{spec, ChoiceSpec, ParamSpec, SpecValue, CHOICES, SPECS};
pub use types::*;
pub(crate) use validate::validate_sampling;
pub use validate::{MAX_SAMPLES, MAX_STEPS};
