use impedance_core::*;
fn main() {
    for s in Scenario::ALL {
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
