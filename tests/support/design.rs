//! The design commands checked by independent routes (used by `crates/scenario/tests` style
//! checks in `cargo xtask validate`): sensitivities against central differences of whole
//! re-analyses.

use roverdyn::prelude::*;
use roverdyn_scenario::{LoadedModel, sensitivity};

/// The largest deviation of the analytic ∂ω_j/∂p and ∂ζ_j/∂p of `text` from central
/// differences of re-analysed models (step 1e-4 of each value), relative to the largest entry
/// of the mode's row.
///
/// # Panics
/// If the model or a moved copy is invalid (callers pass committed models).
#[must_use]
pub fn sensitivity_deviation(text: &LoadedModel) -> f64 {
    let s = sensitivity(text).expect("sensitivities");
    let modes = |t: &LoadedModel| {
        let a = t.platform().expect("a model").modal().expect("an analysis");
        (
            a.undamped.iter().map(|m| m.omega).collect::<Vec<f64>>(),
            a.damped.iter().map(|m| m.zeta()).collect::<Vec<f64>>(),
        )
    };
    let mut worst: f64 = 0.0;
    for (k, p) in text.parameters().iter().enumerate() {
        let h = 1e-4 * p.value.abs().max(1.0);
        let (up, down) = (
            modes(&text.with(p, p.value + h).expect("a moved model")),
            modes(&text.with(p, p.value - h).expect("a moved model")),
        );
        for (analytic, (u, d)) in [
            (&s.d_omega, (&up.0, &down.0)),
            (&s.d_zeta, (&up.1, &down.1)),
        ] {
            for j in 0..u.len() {
                let fd = (u[j] - d[j]) / (2.0 * h);
                let scale = analytic[j].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                worst = worst.max((analytic[j][k] - fd).abs() / scale);
            }
        }
    }
    worst
}
