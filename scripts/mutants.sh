#!/usr/bin/env bash
# Mutation testing (cargo-mutants) of the core's equation modules and the page's scheduler:
# each mutant (an operator flipped, a function body replaced by a default, ...) must make a
# test fail. Prints per module the mutants caught, missed, timed out and unviable, and the
# score caught / (caught + missed); docs/testing.md keeps the last scores and explains every
# mutant that survives.
#
# Too slow for CI (hours on two cores): run it before you stop when these files change.
#
#   bash scripts/mutants.sh                       # every module, one after the other
#   MODULES="metrics apparent" bash scripts/mutants.sh
#   SHARD=0/4 bash scripts/mutants.sh              # a quarter of each module's mutants
#   ITERATE=1 bash scripts/mutants.sh              # only what the last run did not catch
#
# Environment: MODULES (names below), SHARD (k/n), TIMEOUT (s per mutant's tests, default
# 60: the unmutated suite takes 2 to 8 s here, and a mutant that loops forever waits for
# it), JOBS (default 1: the machine is shared), OUT (default target/mutants), ITERATE,
# TESTS="metrics golden" to run only the library's unit tests and these integration tests of
# the package per mutant (faster; the score is then a lower bound of the full suite's), and
# IN_PLACE=1 to mutate this tree itself instead of a copy (faster: no fresh build per module;
# only in a throwaway copy of the repository, as an interrupted run can leave a mutant behind).
# The machine is shared: everything runs under `nice -n 19`.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -f "$HOME/.cargo/env" ]; then
    # shellcheck disable=SC1091
    . "$HOME/.cargo/env"
fi

if ! cargo mutants --version >/dev/null 2>&1; then
    echo "cargo-mutants is missing: cargo install cargo-mutants --locked" >&2
    exit 1
fi

ALL="control impedance kinematics dynamics regressor metrics apparent environment sim stepper scheduler"
MODULES="${MODULES:-$ALL}"
TIMEOUT="${TIMEOUT:-60}"
JOBS="${JOBS:-1}"
OUT="${OUT:-target/mutants}"
mkdir -p "$OUT"

# The file and the package of a module; the scheduler's own unit tests are the web crate's
# library tests (its other targets need a browser).
where() {
    case "$1" in
        scheduler) echo "crates/web/src/scheduler.rs impedance-web --lib" ;;
        control) echo "crates/core/src/control/*.rs impedance-core" ;;
        *) echo "crates/core/src/$1.rs impedance-core" ;;
    esac
}

count() { # file -> lines
    if [ -f "$1" ]; then grep -c . "$1" || true; else echo 0; fi
}

summary=()
for m in $MODULES; do
    read -r file pkg test_args <<<"$(where "$m")"
    # shellcheck disable=SC2086
    if ! ls $file >/dev/null 2>&1; then
        echo "error: no module $m ($file)" >&2
        exit 1
    fi
    dir="$OUT/$m"
    args=(mutants --package "$pkg" --file "$file" --timeout "$TIMEOUT" --build-timeout 1800
        --output "$dir" --no-shuffle --colors never)
    if [ -n "${IN_PLACE:-}" ]; then args+=(--in-place); else args+=(--jobs "$JOBS"); fi
    [ -n "${SHARD:-}" ] && args+=(--shard "$SHARD")
    [ -n "${ITERATE:-}" ] && args+=(--iterate)
    # Target selection goes to cargo (`cargo test --lib`), not to the test binaries.
    [ -n "${test_args:-}" ] && args+=(--cargo-test-arg="$test_args")
    if [ -n "${TESTS:-}" ] && [ "$pkg" = impedance-core ]; then
        args+=(--cargo-test-arg=--lib)
        for t in $TESTS; do args+=(--cargo-test-arg="--test=$t"); done
    fi
    echo "== $m: cargo ${args[*]}"
    t0=$SECONDS
    # cargo-mutants exits non-zero when a mutant survives: the counts below say how many.
    nice -n 19 cargo "${args[@]}" || true
    d="$dir/mutants.out"
    caught=$(count "$d/caught.txt")
    missed=$(count "$d/missed.txt")
    timeout=$(count "$d/timeout.txt")
    unviable=$(count "$d/unviable.txt")
    score=$(awk -v c="$caught" -v m="$missed" 'BEGIN { if (c + m > 0) printf "%.1f %%", 100 * c / (c + m); else printf "n/a" }')
    line=$(printf '%-11s caught %4d  missed %3d  timeout %3d  unviable %4d  score %s  (%d s)' \
        "$m" "$caught" "$missed" "$timeout" "$unviable" "$score" $((SECONDS - t0)))
    summary+=("$line")
    if [ "$missed" -gt 0 ]; then
        sed 's/^/    missed: /' "$d/missed.txt"
    fi
done

echo
echo "== mutation score (caught / (caught + missed); timeouts are failures the tests saw)"
for l in "${summary[@]}"; do echo "   $l"; done
