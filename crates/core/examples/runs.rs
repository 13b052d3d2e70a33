//! Runs one scenario N times (for whole-process timing of the loop):
//! `cargo run --release -p impedance-core --example runs -- paper-3 20`.
use impedance_core::{simulate, Params, Scenario};

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "paper-3".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let Ok(s) = Scenario::from_name(&name) else {
        eprintln!("unknown scenario {name}");
        std::process::exit(2);
    };
    let p = Params::preset(s);
    let mut check = 0.0;
    for _ in 0..n {
        match simulate(&p) {
            Ok(run) => check += run.samples.last().map_or(0.0, |s| s.x[0]),
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    println!("{n} runs of {name}, checksum {check}");
}
