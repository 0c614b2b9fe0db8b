//! Sensitivities against central finite differences of whole re-analyses, and the scaling
//! identities the frequencies obey exactly.

use std::path::Path;

use roverdyn::prelude::*;
use roverdyn_scenario::{LoadedModel, sensitivity};

fn model(name: &str) -> LoadedModel {
    LoadedModel::read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name),
    )
    .expect("a committed model")
}

/// ω_j and ζ_j of the model with parameter k at `value`.
fn modes(text: &LoadedModel, k: usize, value: f64) -> (Vec<f64>, Vec<f64>) {
    let p = &text.parameters()[k];
    let a = text
        .with(p, value)
        .unwrap()
        .platform()
        .unwrap()
        .modal()
        .unwrap();
    (
        a.undamped.iter().map(|m| m.omega).collect(),
        a.damped.iter().map(|m| m.zeta()).collect(),
    )
}

/// Every ∂ω_j/∂p and ∂ζ_j/∂p agrees with a central difference of re-analysed models (step
/// 1e-4 of the value: truncation ~1e-8) to 1e-6 of the largest entry of its mode's row.
fn agrees_with_finite_differences(name: &str) {
    let text = model(name);
    let s = sensitivity(&text).unwrap();
    let params = text.parameters();
    assert_eq!(s.parameters.len(), params.len());
    for (k, p) in params.iter().enumerate() {
        let h = 1e-4 * p.value.abs().max(1.0);
        let (up, down) = (modes(&text, k, p.value + h), modes(&text, k, p.value - h));
        for (analytic, (u, d)) in [
            (&s.d_omega, (&up.0, &down.0)),
            (&s.d_zeta, (&up.1, &down.1)),
        ] {
            for j in 0..u.len() {
                let fd = (u[j] - d[j]) / (2.0 * h);
                let scale = analytic[j].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    (analytic[j][k] - fd).abs() <= 1e-6 * scale,
                    "{name} {}: mode {}: analytic {} vs difference {fd}",
                    p.key,
                    j + 1,
                    analytic[j][k]
                );
            }
        }
    }
}

#[test]
fn paper_sensitivities_agree_with_finite_differences() {
    agrees_with_finite_differences("paper.toml");
}

#[test]
fn tower_sensitivities_agree_with_finite_differences() {
    agrees_with_finite_differences("tower.toml");
}

/// ω² is homogeneous of degree 1 in the stiffnesses and −1 in the masses and inertias, so
/// Σ k ∂ω/∂k = ω/2 and Σ m ∂ω/∂m = −ω/2 (Euler), mode by mode.
#[test]
fn frequencies_scale_as_euler_says() {
    for name in ["paper.toml", "tower.toml"] {
        let text = model(name);
        let s = sensitivity(&text).unwrap();
        let omega: Vec<f64> = text
            .platform()
            .unwrap()
            .modal()
            .unwrap()
            .undamped
            .iter()
            .map(|m| m.omega)
            .collect();
        let params = text.parameters();
        let sum = |pick: &dyn Fn(&str) -> bool, j: usize| -> f64 {
            params
                .iter()
                .enumerate()
                .filter(|(_, p)| pick(&p.key))
                .map(|(k, p)| p.value * s.d_omega[j][k])
                .sum()
        };
        let stiff = |key: &str| key.ends_with(".stiffness");
        let inertial = |key: &str| {
            key.ends_with("mass") || key.contains("inertia") || key.ends_with("roll_pitch_product")
        };
        for (j, w) in omega.iter().enumerate() {
            assert!(
                (sum(&stiff, j) - w / 2.0).abs() < 1e-7 * w,
                "{name} mode {}",
                j + 1
            );
            assert!(
                (sum(&inertial, j) + w / 2.0).abs() < 1e-7 * w,
                "{name} mode {}",
                j + 1
            );
        }
    }
}

#[test]
fn parameters_are_named_by_their_key_paths() {
    let keys: Vec<String> = model("tower.toml")
        .parameters()
        .into_iter()
        .map(|p| p.key)
        .collect();
    for key in [
        "body.mass",
        "suspension.3.stiffness",
        "tower.azimuth_deg",
        "tower.rotor.inertia_eta",
        "tower.mount.w1.damping",
    ] {
        assert!(keys.iter().any(|k| k == key), "{key} in {keys:?}");
    }
}
