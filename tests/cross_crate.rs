//! Cross-crate tests: the whole pipeline on the committed model files against the
//! independent mpmath reference (tests/reference/reference.py → modal_reference.json).

use std::path::Path;

use approx::assert_relative_eq;
use nalgebra::Complex;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn reference() -> Value {
    let text =
        std::fs::read_to_string(root().join("tests/reference/modal_reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_str().unwrap().parse().unwrap()
}

/// Both routes of both analyses agree with the 40-digit reference to 1e-9 relative.
#[test]
fn every_model_matches_the_independent_reference() {
    let reference = reference();
    let models = reference.as_object().unwrap();
    assert_eq!(models.len(), 4);
    for (file, expected) in models {
        let platform = Platform::from_toml_file(root().join(file)).unwrap();
        let system = platform.linear_system().unwrap();
        for route in [Route::Eigen, Route::Polynomial] {
            let options = ModalOptions {
                route,
                ..ModalOptions::default()
            };
            let a = ModalAnalysis::of(&system, &options).unwrap();
            for (i, v) in expected["static_equilibrium"]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
            {
                assert_relative_eq!(a.static_equilibrium[i], num(v), max_relative = 1e-12);
            }
            for (mode, e) in a
                .undamped
                .iter()
                .zip(expected["undamped"].as_array().unwrap())
            {
                assert_relative_eq!(mode.omega, num(&e["omega"]), max_relative = 1e-12);
                assert_eq!(mode.normalization.as_str(), e["normalization"]);
                for (i, v) in e["shape"].as_array().unwrap().iter().enumerate() {
                    assert!(
                        (mode.shape[i] - num(v)).abs() <= 1e-9 * mode.shape.amax(),
                        "{file} {route:?} shape"
                    );
                }
            }
            let eigenvalues = roverdyn_suite::all_eigenvalues(&a.damped);
            let expected_eigs = expected["eigenvalues"].as_array().unwrap();
            assert_eq!(eigenvalues.len(), expected_eigs.len());
            for e in expected_eigs {
                let s = Complex::new(num(&e["re"]), num(&e["im"]));
                let closest = eigenvalues
                    .iter()
                    .map(|z| (z - s).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    closest <= 1e-9 * s.norm(),
                    "{file} {route:?}: {s} off by {closest:e}"
                );
            }
        }
    }
}

#[test]
fn example_file_is_the_papers_platform() {
    let from_file = Platform::from_toml_file(root().join("examples/paper.toml")).unwrap();
    // The file adds a ride height the paper does not give (for `limits` and manoeuvres).
    let paper = Platform::paper();
    let riding = roverdyn::model::Heights::new(0.45, 0.0, 0.0).unwrap();
    let expected = Platform::new(
        paper.body().clone().with_heights(riding),
        paper.suspensions().to_vec(),
        paper.gravity(),
    )
    .unwrap();
    assert_eq!(from_file, expected);
}

#[test]
fn static_deflections_carry_the_weight() {
    let platform = Platform::paper();
    let q = platform.linear_system().unwrap().static_equilibrium();
    let deflections = Layout::of(&platform).deflections(q.as_slice());
    let force: f64 = platform
        .suspensions()
        .iter()
        .zip(&deflections)
        .map(|(s, d)| s.stiffness() * d)
        .sum();
    assert_relative_eq!(force, -144.0 * 9.81, max_relative = 1e-12);
    // Moments about S vanish too.
    let pitch: f64 = platform
        .suspensions()
        .iter()
        .zip(&deflections)
        .map(|(s, d)| s.stiffness() * d * s.x())
        .sum();
    assert!(pitch.abs() < 1e-9 * 144.0 * 9.81);
    assert!(
        deflections.iter().all(|d| *d < 0.0),
        "every suspension is compressed"
    );
}

#[test]
fn symmetric_platform_roll_mode_has_zero_bounce_and_finite_shape() {
    let platform = Platform::from_toml_file(root().join("tests/data/symmetric.toml")).unwrap();
    let a = platform.modal().unwrap();
    let roll = &a.undamped[1];
    assert_eq!(roll.normalization, Normalization::Max);
    assert!(roll.shape.iter().all(|v| v.is_finite()));
    assert_relative_eq!(roll.shape[2], 1.0);
    assert!(roll.shape[0].abs() < 1e-12 && roll.shape[1].abs() < 1e-12);
    let damped_roll = a
        .damped
        .iter()
        .find(|m| m.normalization == Normalization::Max)
        .unwrap();
    assert!(
        damped_roll
            .shape
            .iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
    );
    assert_relative_eq!(damped_roll.shape[2].re, 1.0);
}

/// The equations derived from the energies for a chain of payloads (one listed before its
/// carrier) equal the SymPy derivation of tests/reference/payload_tree.py, written from
/// docs/conventions.md's displacement rule alone, to 1e-13 of each matrix's largest entry.
#[test]
fn payload_chain_matches_the_sympy_derivation() {
    let text =
        std::fs::read_to_string(root().join("tests/reference/payload_reference.json")).unwrap();
    let reference: Value = serde_json::from_str(&text).unwrap();
    let platform =
        Platform::from_toml_file(root().join(reference["model"].as_str().unwrap())).unwrap();
    let eq = roverdyn::lagrange::derive_equations(&platform, &Default::default());
    // SymPy orders the bodies as the file lists them; roverdyn too (platform first).
    let names: Vec<String> = Layout::of(&platform)
        .names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let expected_names: Vec<String> = reference["dof"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().replace("_platform", ""))
        .collect();
    assert_eq!(names, expected_names);
    let matrix = |key: &str| {
        let rows = reference[key].as_array().unwrap();
        nalgebra::DMatrix::from_fn(rows.len(), rows.len(), |i, j| num(&rows[i][j]))
    };
    for (key, derived) in [
        ("mass", &eq.mass),
        ("stiffness", &eq.stiffness),
        ("damping", &eq.damping),
    ] {
        let expected = matrix(key);
        let scale = expected.amax();
        assert!(
            (derived - &expected).amax() <= 1e-13 * scale,
            "{key}: {derived} vs {expected}"
        );
    }
    let f: Vec<f64> = reference["gravity_load"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    for (a, b) in eq.gravity_load.iter().zip(&f) {
        assert!((a - b).abs() <= 1e-13 * 1500.0, "{a} vs {b}");
    }
}
