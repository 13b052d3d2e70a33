//! Random valid parameters (gains, impedance, wall, estimates, options; 0.2 s at dt = 1e-3):
//! `simulate` never panics, and gives either a run whose samples are all finite, or a reported
//! error of the run itself (singular pose, divergence), never a parameter error.
//!
//! Natively with proptest; on wasm32 (where proptest's OS randomness is not available) as a seeded
//! deterministic sweep through the same generator.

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
