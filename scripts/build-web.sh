#!/usr/bin/env bash
# Builds the dashboard into pkg/ at the repository root (generated, git-ignored).
# Installs what it needs when missing: the wasm32 target, wasm-bindgen-cli at the version pinned in
# Cargo.lock, wasm-pack 0.15.1. wasm-opt is off (crates/web/Cargo.toml): Debian's binaryen breaks the module.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
fi

WB_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$WB_VERSION" ]; then
    echo "cannot read wasm-bindgen's version from Cargo.lock" >&2
    exit 1
fi
if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$WB_VERSION" ]; then
    cargo install wasm-bindgen-cli --version "$WB_VERSION"
fi
if ! command -v wasm-pack >/dev/null || ! wasm-pack --version | grep -q "0.15.1"; then
    cargo install wasm-pack --version 0.15.1 --locked
fi

wasm-pack --log-level warn build crates/web --release --target web --out-dir ../../pkg --no-typescript --no-pack
ls -l pkg/impedance_web_bg.wasm
