//! Random valid parameters (gains, impedance, wall, estimates, options; 0.2 s at dt = 1e-3):
//! `simulate` never panics, and gives either a run whose samples are all finite, or a reported
//! error of the run itself (singular pose, divergence), never a parameter error.
//!
//! Three ways through the same generator: proptest's macro with random seeds (natively), proptest's
//! runner with a fixed seed (on every target: on wasm32 proptest is built without `std`, so without
//! getrandom), and a hand-written seeded sweep (every target).

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{random_params, Rng};
use impedance_core::{simulate, Params, SimError};
use wasm_bindgen_test::wasm_bindgen_test;

/// Runs one case: `Err(text)` describes a violation.
fn run_case(p: &Params) -> Result<(), String> {
    p.validate()
        .map_err(|e| format!("generator made invalid params: {e}"))?;
    match simulate(p) {
        Ok(run) => {
            if run.samples.len() as u64 != p.samples() {
                return Err(format!(
                    "{} samples, expected {}",
                    run.samples.len(),
                    p.samples()
                ));
            }
            for s in &run.samples {
                if let Some(v) = s.row().iter().find(|v| !v.is_finite()) {
                    return Err(format!("non-finite value {v} at t = {}", s.t));
                }
            }
            Ok(())
        }
        Err(SimError::Singular { det, .. }) if det.abs() < 1e-6 || !det.is_finite() => Ok(()),
        Err(SimError::Diverged { t, what }) if t > 0.0 && !what.is_empty() => Ok(()),
        Err(e) => Err(format!("unexpected error: {e:?}")),
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn seeded_sweep_of_random_valid_parameters() {
    let mut ok = 0;
    for seed in 0..150u64 {
        let mut rng = Rng::new(0xC0FFEE + seed);
        let p = random_params(|| rng.unit());
        if let Err(msg) = run_case(&p) {
            panic!("seed {seed}: {msg}\n{}", p.to_json());
        }
        ok += usize::from(simulate(&p).is_ok());
    }
    // The sweep must exercise the finite-run branch, not only errors.
    assert!(ok > 50, "only {ok} of 150 runs finished");
}

/// proptest's runner with a fixed seed: the same cases on every target, wasm32 included.
#[wasm_bindgen_test(unsupported = test)]
fn proptest_seeded_runner_on_every_target() {
    use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::with_cases(128),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let strategy = proptest::collection::vec(0.0f64..1.0, 48);
    let result = runner.run(&strategy, |u| {
        let mut it = u.into_iter();
        let p = random_params(|| it.next().unwrap_or(0.5));
        run_case(&p).map_err(|m| TestCaseError::fail(format!("{m}\n{}", p.to_json())))
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        #[test]
        fn proptest_random_valid_parameters(u in proptest::collection::vec(0.0f64..1.0, 48)) {
            let mut it = u.into_iter();
            let p = random_params(|| it.next().unwrap_or(0.5));
            if let Err(msg) = run_case(&p) {
                prop_assert!(false, "{}\n{}", msg, p.to_json());
            }
        }
    }
}
