//! Runs the four paper scenarios once and prints their metrics and wall time:
//! `cargo run --release -p impedance-core --example smoke [paper-N]`.
use impedance_core::*;
fn main() {
    let only = std::env::args().nth(1);
    for s in Scenario::ALL {
        if only.as_deref().is_some_and(|o| o != s.name()) {
            continue;
        }
        let p = Params::preset(s);
        let t0 = std::time::Instant::now();
        match simulate(&p) {
            Ok(run) => {
                let el = t0.elapsed();
                let m = Metrics::of(&run);
                println!(
                    "{} {:?} samples={} {}",
                    s.name(),
                    el,
                    run.samples.len(),
                    m.to_json().replace('\n', " ")
                );
            }
            Err(e) => println!("{} error {e}", s.name()),
        }
    }
}
