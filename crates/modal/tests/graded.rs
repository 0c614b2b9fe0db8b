//! Analysis I of models whose frequencies lie decades apart — the paper's platform with a
//! light body or a small inertia on its stiff suspensions — against a 50-digit reference
//! (`scripts/graded_modes.py`). Both routes must keep every mode's digits: the fixed-size
//! cubic once lost the two small roots in every digit (ω₁ = 0.42 for 30.15 rad/s at a body
//! mass of 6.4e-7 kg), the eigen route up to 2e-7 of them (its error is about ε λ_max).

use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalOptions, System3, undamped_modes_eigen, undamped_modes_polynomial};
use roverdyn_model::{Param, Platform};

/// (key, value, ω₁..₃ \[rad/s\]) printed by `python3 scripts/graded_modes.py`.
const REFERENCE: [(&str, f64, [f64; 3]); 5] = [
    (
        "body.mass",
        6.4e-7,
        [30.15382640248288, 35.77708763672559, 661437.8278419614],
    ),
    (
        "body.roll_inertia",
        1e-8,
        [29.851753733093783, 43.212150533782506, 2181742.4229536294],
    ),
    (
        "body.roll_inertia",
        3.5e-8,
        [29.851753733085676, 43.21215053248275, 1166190.3790186115],
    ),
    (
        "body.pitch_inertia",
        1e-9,
        [34.031732791395214, 45.848571225188344, 10111874.208080526],
    ),
    (
        "body.mass",
        1e9,
        [0.016065738065148102, 30.427070601444985, 36.928834953897436],
    ),
];

fn system(key: &str, value: f64) -> LinearSystem {
    let param: Param = key.parse().expect("a parameter key");
    let platform = Platform::paper()
        .with(&param, value)
        .expect("a valid model");
    LinearSystem::from_platform(&platform).expect("valid equations")
}

fn assert_close(route: &str, key: &str, omega: &[f64], reference: &[f64; 3]) {
    for (j, (a, b)) in omega.iter().zip(reference).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * b,
            "{route}, {key}: omega_{} = {a}, the reference {b} ({:.1e} relative)",
            j + 1,
            (a - b).abs() / b
        );
    }
}

#[test]
fn every_route_keeps_the_digits_of_modes_decades_apart() {
    let options = ModalOptions::default();
    for (key, value, reference) in &REFERENCE {
        let system = system(key, *value);
        let fixed = System3::from_linear(&system).expect("3 DOF");
        let cubic = fixed.undamped_polynomial(&options).unwrap();
        assert_close("fixed-size cubic", key, &cubic.map(|m| m.omega), reference);
        let analysed = fixed.analyze(&options).unwrap();
        let omega = analysed.undamped.map(|m| m.omega);
        assert_close("fixed-size analysis", key, &omega, reference);
        for (route, modes) in [
            ("eigen", undamped_modes_eigen(&system, &options).unwrap()),
            (
                "polynomial",
                undamped_modes_polynomial(&system, &options).unwrap(),
            ),
        ] {
            let omega: Vec<f64> = modes.iter().map(|m| m.omega).collect();
            assert_close(route, key, &omega, reference);
            // The shapes stay M-orthonormal: ΦᵀMΦ = I to rounding.
            for (i, a) in modes.iter().enumerate() {
                for (j, b) in modes.iter().enumerate() {
                    let product =
                        (a.mass_normalized.transpose() * system.mass() * &b.mass_normalized)[0];
                    let expected = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (product - expected).abs() < 1e-9,
                        "{route}, {key}: phi_{i}^T M phi_{j} = {product}"
                    );
                }
            }
        }
    }
}
