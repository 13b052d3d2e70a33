//! The page's wasm module. `scripts/build-web.sh` builds this crate with wasm-pack (`--out-name
//! impedance_web`); the page, its exports and the workers' entry points are all in
//! `impedance-web`. The module is linked here, not in the page crate, because fat LTO optimises
//! the whole module at the level of the crate that links it: with the page crate a dependency,
//! the `web` profile (Cargo.toml) builds the page and its Leptos code for size ("z") while the
//! link, the simulation core and its math stay at opt-level 3 (docs/performance.md, "Site size").

pub use impedance_web::*;
