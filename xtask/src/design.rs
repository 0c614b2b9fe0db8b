//! `cargo xtask validate`, section 10: the designer's commands. Sensitivities against
//! central differences of re-analysed models, and `tune` leaving a model that `check` passes.
//! Every line is a check against a stated bound.

use std::path::Path;

use roverdyn_scenario::{FreeFile, LimitsFile, LoadedModel, check, tune};
use roverdyn_suite::design::sensitivity_deviation;

use crate::validate::line;

pub fn run(root: &Path) -> Result<bool, roverdyn_scenario::ScenarioError> {
    println!("\n10. Design commands: sensitivities, tune and check");
    let mut ok = true;
    for name in ["paper.toml", "tower.toml"] {
        let text = LoadedModel::read(&root.join("examples").join(name))?;
        line(
            &mut ok,
            &format!(
                "sensitivity of {name}: analytic vs central differences (of its mode's largest)"
            ),
            sensitivity_deviation(&text),
            1e-6,
        );
    }
    let text = LoadedModel::read(&root.join("examples/paper.toml"))?;
    let limits = LimitsFile::from_toml_file(&root.join("examples/damping.toml"))?;
    let free = FreeFile::from_toml_file(&root.join("examples/free.toml"))?;
    let tuned = tune(&text, &limits, &free)?;
    let after = check(&tuned.platform, &limits)?;
    let failing = after.failed();
    line(
        &mut ok,
        "tune examples/paper.toml (dampers, examples/damping.toml): checks failing after",
        failing as f64,
        0.0,
    );
    let zeta = after
        .results
        .iter()
        .find(|r| r.name == "damping")
        .map_or(f64::NAN, |r| r.value);
    line(
        &mut ok,
        &format!("  smallest change: the least zeta {zeta:.6} above its limit 0.2 by (relative)"),
        (zeta - 0.2) / 0.2,
        5e-3,
    );
    if let Some(g) = tuned.groups.first() {
        println!(
            "  tuned dampers: {:.2} N s/m each (were {})",
            g.after, g.before[0]
        );
    }
    Ok(ok)
}
