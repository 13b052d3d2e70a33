#!/usr/bin/env bash
# Builds the dashboard into pkg/ at the repository root, and the model document's page model.html
# beside index.html (both generated, git-ignored).
# Installs what it needs when missing (scripts/lib-setup.sh): the wasm32 target, wasm-bindgen-cli
# at the version pinned in Cargo.lock, wasm-pack 0.15.1, the npm packages of package-lock.json.
# wasm-opt is off (--no-opt): Debian's binaryen breaks the module.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -f "$HOME/.cargo/env" ]; then
    # shellcheck disable=SC1091
    . "$HOME/.cargo/env"
fi
# shellcheck source=scripts/lib-setup.sh
. scripts/lib-setup.sh
setup_rust
setup_wasm_bindgen
setup_wasm_pack
setup_node

# The module is linked in crates/web-module (the page crate is its dependency) with the `web`
# profile of Cargo.toml: the page's code built for size, the simulation at opt-level 3
# (docs/performance.md, "Site size"). Its files keep the page crate's name.
# Leptos's `erase_components` types each component's view as `AnyView`: one instantiation of
# the view code instead of one per component's view type (68 kB raw, 50 kB gzipped of the
# module; docs/performance.md, "Site size"). The core does not read the flag: its code is the same.
RUSTFLAGS="${RUSTFLAGS:+$RUSTFLAGS }--cfg erase_components" \
    wasm-pack --log-level warn build crates/web-module --profile web --no-opt --target web \
    --out-dir ../../pkg --out-name impedance_web --no-typescript --no-pack
ls -l pkg/impedance_web_bg.wasm
node scripts/render-model.mjs docs/model.md model.html
