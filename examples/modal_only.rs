//! A user of two crates only, `roverdyn-model` and `roverdyn-modal` (plus `roverdyn-linear`,
//! which turns the model into M, C, K): the natural frequencies and damping ratios of a model
//! file. Run: `cargo run --example modal_only -- examples/paper.toml`.

use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions};
use roverdyn_model::Platform;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/paper.toml".into());
    let platform = Platform::from_toml_file(&path)?;
    let system = LinearSystem::from_platform(&platform)?;
    let analysis = ModalAnalysis::of(&system, &ModalOptions::default())?;
    println!("{path}: {} DOF", system.dof());
    for (undamped, damped) in analysis.undamped.iter().zip(&analysis.damped) {
        println!(
            "omega_0 = {:10.6} rad/s ({:8.5} Hz)   zeta = {:.6}",
            undamped.omega,
            undamped.frequency_hz(),
            damped.zeta()
        );
    }
    Ok(())
}
