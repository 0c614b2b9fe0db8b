//! Analysis I of models whose frequencies lie decades apart — the paper's platform with a
//! light body or a small inertia on its stiff suspensions — against a 50-digit reference
//! (`scripts/graded_modes.py`). Both routes must keep every mode's digits: the fixed-size
//! cubic once lost the two small roots in every digit (ω₁ = 0.42 for 30.15 rad/s at a body
//! mass of 6.4e-7 kg), the eigen route up to 2e-7 of them (its error is about ε λ_max).

use nalgebra::Complex;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{
    ModalBasis, ModalOptions, Route, Spectrum, System3, damped_modes_eigen, undamped_modes_eigen,
    undamped_modes_polynomial,
};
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

/// `PAIRED` and `HEAVY` of `scripts/graded_modes.py`: (parameters, ω₁..₃, ζ₁..₃). A 0.02 kg
/// body under a 1e8 kg m² roll inertia (frequencies five decades apart, ζ₁ = 1.8e-5), and
/// every damping at 1e9 N s/m (six real roots from 4e-5 to 5e7 1/s; suspension 2 at 4 N/m
/// besides: from 2e-9).
type DampedCase = (&'static [(&'static str, f64)], [f64; 3], [f64; 3]);
const DAMPED_CASES: [DampedCase; 3] = [
    (
        &[("body.mass", 2e-2), ("body.roll_inertia", 1e8)],
        [0.02116601048849556, 30.153804548654023, 3741.6600986131525],
        [
            1.8142294704424764e-05,
            0.0275206575758819,
            3.207168963511775,
        ],
    ),
    (
        &[("suspension.*.damping", 1e9)],
        [29.809824512624242, 34.22690998691157, 46.62491709659438],
        [1.0019075362195606, 320145.12973811, 1.0473550326792533],
    ),
    (
        &[
            ("suspension.*.damping", 1e9),
            ("suspension.2.stiffness", 4.0),
        ],
        [20.418667577360072, 33.21260244011989, 46.139669432786896],
        [1.1043529357690993, 320145.1297382129, 1.0473550326792034],
    ),
];

/// ζ₁..₃ from one eigenvalue per pair or real root, ascending |s|: a complex one's −Re s/|s|,
/// two real roots a ≤ b (the overdamped third mode) as (a + b)/(2√(ab)).
fn ratios(eigenvalues: &[Complex<f64>]) -> Vec<f64> {
    let mut zeta: Vec<f64> = eigenvalues
        .iter()
        .filter(|s| s.im > 0.0)
        .map(|s| -s.re / s.norm())
        .collect();
    let mut real: Vec<f64> = eigenvalues
        .iter()
        .filter(|s| s.im == 0.0)
        .map(|s| s.re.abs())
        .collect();
    real.sort_by(f64::total_cmp);
    zeta.extend(
        real.chunks_exact(2)
            .map(|p| (p[0] + p[1]) / (2.0 * (p[0] * p[1]).sqrt())),
    );
    zeta
}

/// Issue 18 (found by the fuzz generator's `sweep_routes` class and its campaign): the
/// fixed-size analysis (the sweep's 3-DOF fast route) gave ζ₁ 3.9e-9 off for the light body
/// while the general route kept every digit (its Schur fallback did not polish the lightly
/// damped root as the general one does), and on the overdamped platform both Schur routes lost
/// the small real roots' digits to the large ones (ζ₁ 5e-8 and 2e-7 off; with a 4 N/m spring
/// the general route refused the model). Now every route holds ω to 1e-12 and ζ to 1e-11 of
/// the 50-digit reference.
#[test]
fn every_route_keeps_the_damping_ratios_of_a_spectrum_decades_wide() {
    let newton = ModalOptions {
        route: Route::Newton,
        ..ModalOptions::default()
    };
    for (values, omega_ref, zeta_ref) in &DAMPED_CASES {
        let mut platform = Platform::paper();
        for (key, value) in *values {
            let pattern = platform.params(key).expect("a key of the paper's platform");
            let settings: Vec<(Param, f64)> = pattern.into_iter().map(|p| (p, *value)).collect();
            platform = platform.with_values(&settings).expect("a valid model");
        }
        let name = format!("{values:?}");
        let system = LinearSystem::from_platform(&platform).expect("valid equations");
        let fixed = System3::from_linear(&system).expect("3 DOF");
        let analysed = fixed.analyze(&newton).unwrap();
        assert_close(
            "fixed-size analysis",
            &name,
            &analysed.undamped.map(|m| m.omega),
            omega_ref,
        );
        let basis = ModalBasis::of(&system).unwrap();
        assert_close("modal basis", &name, &basis.omega(), omega_ref);
        for (route, values) in [
            (
                "fixed-size analysis",
                analysed
                    .damped
                    .as_slice()
                    .iter()
                    .map(|m| m.eigenvalue)
                    .collect(),
            ),
            (
                "fixed-size Schur",
                fixed
                    .damped_eigen(&newton)
                    .unwrap()
                    .as_slice()
                    .iter()
                    .map(|m| m.eigenvalue)
                    .collect(),
            ),
            (
                "Schur",
                damped_modes_eigen(&system, &newton)
                    .unwrap()
                    .iter()
                    .map(|m| m.eigenvalue)
                    .collect(),
            ),
            (
                "Newton spectrum",
                Spectrum::of(&system, &newton).unwrap().eigenvalues,
            ),
        ] {
            let zeta = ratios(&values);
            assert_eq!(zeta.len(), 3, "{route}, {name}: {values:?}");
            for (j, (a, b)) in zeta.iter().zip(zeta_ref).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-11 * b,
                    "{route}, {name}: zeta_{} = {a}, the reference {b} ({:.1e} relative)",
                    j + 1,
                    (a - b).abs() / b
                );
            }
        }
    }
}

/// Issue 18 (a fuzz campaign): the tower model with its mounts damped at 5e7 N s/m and a
/// 3 kg m² roll inertia — three real roots equal to nine digits at 0.003 1/s, three near
/// 1e7 1/s — kept the plain QR iteration of the state matrix from converging (the Schur route
/// failed with `NoConvergence` while the Newton route answered). The route retries on the
/// transpose and on the balanced matrix; its damping ratios must equal the Newton route's.
#[test]
fn the_schur_route_converges_on_a_tower_damped_beyond_reason() {
    let path = format!("{}/../../examples/tower.toml", env!("CARGO_MANIFEST_DIR"));
    let mut platform = Platform::from_toml_file(path).expect("the tower example");
    for (key, value) in [("tower.mount.*.damping", 5e7), ("body.roll_inertia", 3.0)] {
        let settings: Vec<(Param, f64)> = platform
            .params(key)
            .unwrap()
            .into_iter()
            .map(|p| (p, value))
            .collect();
        platform = platform.with_values(&settings).unwrap();
    }
    let system = LinearSystem::from_platform(&platform).unwrap();
    let options = ModalOptions::default();
    let schur: Vec<Complex<f64>> = damped_modes_eigen(&system, &options)
        .expect("the Schur route converges")
        .iter()
        .map(|m| m.eigenvalue)
        .collect();
    let newton = Spectrum::of(
        &system,
        &ModalOptions {
            route: Route::Newton,
            ..ModalOptions::default()
        },
    )
    .unwrap()
    .eigenvalues;
    let (a, b) = (ratios(&schur), ratios(&newton));
    assert_eq!(a.len(), 6);
    for (j, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!((x - y).abs() <= 1e-9 * y, "zeta_{}: {x} against {y}", j + 1);
    }
}
