//! URDF arms on the page (docs/model.md §18): the Panda, the UR5 or a file opened in the
//! browser, beside the paper's planar arm (the rest of the page, unchanged).
//!
//! | file | what |
//! |---|---|
//! | `setup.rs` | [`setup::Robot`], the picker's arms; [`setup::ArmSetup`]: scenario and overrides as the CLI builds them (pure) |
//! | `url.rs` | the arm's URL fields, for the one URL writer ([`crate::address`]) (pure) |
//! | `plots.rs` | the run's charts for [`impedance_plot`] (pure) |
//! | `view3d.rs` | the 3-D view: camera, scene at a sample, projection, far side first (pure) |
//! | `handson.rs` | the hands-on loop of a URDF arm: the stepper in real time with the hand's spring (pure) |
//! | `sweep.rs` | a grid over one of the arm's parameters on the pool of workers, its rows the CLI's `sweep` |
//! | `runner.rs` | every run in the worker (`arm` requests), answers into [`crate::state::ArmLab`] |
//! | `draw.rs` | the 3-D view and the plots on their canvases, in one frame ([`crate::frames`]) |

pub mod draw;
pub mod handson;
pub mod plots;
pub mod runner;
pub mod setup;
pub mod sweep;
pub mod url;
pub mod view3d;

use impedance_core::arm::{run_to_end, ArmError, ArmLoop, ArmParams, ArmStepper, UrdfSource};

use setup::UrdfFile;

/// The loop of a URDF arm's parameters (`file`: a file opened in the browser); its error in the
/// CLI's words.
pub fn loop_of(params: &ArmParams, file: Option<&UrdfFile>) -> Result<ArmLoop, ArmError> {
    let src = file.map(|f| UrdfSource {
        name: &f.name,
        text: &f.text,
    });
    ArmLoop::new(params, src)
}

/// The rows of a URDF arm's run from its parameter JSON (`urdf_name` empty: a shipped arm): the
/// worker's `arm` request. The error reads as the CLI's `impedance-lab run` error.
pub fn run_rows(params_json: &str, urdf_name: &str, urdf_text: &str) -> Result<Vec<f64>, String> {
    let p: ArmParams =
        serde_json::from_str(params_json).map_err(|e| format!("invalid parameters: {e}"))?;
    let file = (!urdf_name.is_empty()).then(|| UrdfFile {
        name: urdf_name.into(),
        text: urdf_text.into(),
        q0: Vec::new(),
    });
    let failed = |e: ArmError| format!("{}: the simulation failed: {e}", p.scenario);
    let lp = loop_of(&p, file.as_ref()).map_err(failed)?;
    let st = ArmStepper::from_loop(lp).map_err(failed)?;
    run_to_end(st).map(|r| r.data).map_err(failed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use impedance_core::arm::{simulate_arm, ArmRun};

    #[test]
    fn the_worker_s_rows_rebuild_the_cli_s_run() {
        let mut p = ArmParams::preset("panda-table").unwrap();
        p.sim.duration = 0.05;
        let rows = run_rows(&p.to_json(), "", "").unwrap();
        let lp = loop_of(&p, None).unwrap();
        let run = ArmRun::new(&lp, rows);
        let cli = simulate_arm(&p, None).unwrap();
        assert_eq!(run.csv(false), cli.csv(false));
        assert_eq!(run.metrics(), cli.metrics());
    }

    #[test]
    fn a_broken_file_fails_with_the_parser_s_words() {
        let p = ArmParams::preset("panda-free").unwrap();
        let e = run_rows(
            &p.to_json(),
            "broken.urdf",
            "<robot name='x'><link name='a'>",
        )
        .unwrap_err();
        assert!(e.starts_with("panda-free: the simulation failed: "), "{e}");
        assert!(e.contains("broken.urdf"), "{e}");
    }
}
