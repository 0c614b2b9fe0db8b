//! Analyses I and II of the paper's platform against its printed figures (§7.2) and
//! against each other.

use approx::assert_relative_eq;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::*;
use roverdyn_model::Platform;

fn paper() -> LinearSystem {
    LinearSystem::from_platform(&Platform::paper()).unwrap()
}

#[test]
fn undamped_frequencies_and_shapes_match_the_paper() {
    let sys = paper();
    let modes = undamped_modes_eigen(&sys, &ModalOptions::default()).unwrap();
    // Paper numbering is descending: ω01 = 46.624917, ω02 = 34.226910, ω03 = 29.809825.
    // Each printed figure must be the computed value rounded to the printed decimals:
    // half a unit in the last printed place (6 decimals for ω, 7 for μ).
    assert_relative_eq!(modes[2].omega, 46.624917, epsilon = 5e-7);
    assert_relative_eq!(modes[1].omega, 34.226910, epsilon = 5e-7);
    assert_relative_eq!(modes[0].omega, 29.809825, epsilon = 5e-7);
    assert_relative_eq!(modes[2].shape[1], -0.2009206, epsilon = 5e-8);
    assert_relative_eq!(modes[1].shape[1], -0.5221652, epsilon = 5e-8);
    assert_relative_eq!(modes[1].shape[2], 4.4414576, epsilon = 5e-8);
    assert!(
        modes
            .iter()
            .all(|m| m.normalization == Normalization::Bounce)
    );
}

#[test]
fn undamped_routes_agree() {
    let sys = paper();
    let o = ModalOptions::default();
    let a = undamped_modes_eigen(&sys, &o).unwrap();
    let b = undamped_modes_polynomial(&sys, &o).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_relative_eq!(x.omega, y.omega, max_relative = 1e-13);
        assert_relative_eq!(x.shape, y.shape, max_relative = 1e-11);
    }
}

#[test]
fn damped_routes_agree_and_are_subcritical() {
    let sys = paper();
    let o = ModalOptions::default();
    let a = damped_modes_eigen(&sys, &o).unwrap();
    let b = damped_modes_polynomial(&sys, &o).unwrap();
    assert_eq!(a.len(), 3);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.regime, Regime::Subcritical);
        assert!((x.eigenvalue - y.eigenvalue).norm() < 1e-12 * x.eigenvalue.norm());
        assert!((&x.shape - &y.shape).norm() < 1e-10 * x.shape.norm());
        // The state-space eigenvector really is one.
        let ss = sys.state_space();
        let v = x.state_vector();
        let av = ss.a.map(|r| nalgebra::Complex::new(r, 0.0)) * &v;
        assert!((av - &v * x.eigenvalue).norm() < 1e-10 * v.norm() * x.eigenvalue.norm());
    }
    // Light damping: ζ of about 0.03 and ω_n close to ω_0 (issue 2 example: ω_n = 29.810).
    assert_relative_eq!(a[0].omega_n(), 29.810, epsilon = 1e-3);
    assert!(a.iter().all(|m| m.zeta() > 0.0 && m.zeta() < 0.05));
}

#[test]
fn fixed_size_path_equals_the_general_path() {
    let sys = paper();
    let fixed = System3::from_linear(&sys).unwrap();
    let o = ModalOptions::default();
    let general = ModalAnalysis::of(&sys, &o).unwrap();
    let full = fixed.analyze(&o).unwrap();
    for i in 0..3 {
        assert_relative_eq!(
            full.static_equilibrium[i],
            general.static_equilibrium[i],
            max_relative = 1e-13
        );
    }
    for route in [
        fixed.undamped_eigen(&o).unwrap(),
        fixed.undamped_polynomial(&o).unwrap(),
        full.undamped,
    ] {
        for (a, b) in route.iter().zip(&general.undamped) {
            assert_relative_eq!(a.omega, b.omega, max_relative = 1e-13);
            for i in 0..3 {
                assert_relative_eq!(a.shape[i], b.shape[i], max_relative = 1e-11);
            }
        }
    }
    let undamped = fixed.undamped_eigen(&o).unwrap();
    for route in [
        fixed.damped_eigen(&o).unwrap(),
        fixed.damped_polynomial(&o).unwrap(),
        fixed.damped_newton(&undamped, &o).unwrap(),
        full.damped,
    ] {
        assert_eq!(route.as_slice().len(), general.damped.len());
        for (a, b) in route.as_slice().iter().zip(&general.damped) {
            assert!((a.eigenvalue - b.eigenvalue).norm() < 1e-12 * b.eigenvalue.norm());
            assert_eq!(a.regime, b.regime);
            for i in 0..3 {
                assert!((a.shape[i] - b.shape[i]).norm() < 1e-10);
            }
        }
    }
}

/// A heavily damped variant of the paper's platform (ζ = 0.81 in its second mode), found by
/// `roverdyn sweep examples/paper.toml --design lhs --samples 200000 --vary
/// suspension.1.damping=0:5000:1 --vary suspension.2.stiffness=1000:100000:1 --vary
/// body.mass=10:200:1` (variant 189685): the fixed-size path agrees with the general eigen
/// routes to 1e-14 in ω and the eigenvalues and to 1e-13 in ζ. A 50-digit reference (mpmath)
/// puts the fixed-size path within 3e-16 of it in the eigenvalues and the Schur route within
/// 2.2e-15 (6e-15 in ζ); an Aberth iteration on det P stopped at a 1e-5 correction is 9e-14
/// off here, 2e-12 in ζ_1.
#[test]
fn fixed_size_path_is_accurate_on_a_heavily_damped_variant() {
    let platform = Platform::paper()
        .with_values(&[
            ("suspension.1.damping".parse().unwrap(), 3376.1620642911244),
            ("suspension.2.stiffness".parse().unwrap(), 88278.11976386377),
            ("body.mass".parse().unwrap(), 123.4895881324405),
        ])
        .unwrap();
    let sys = LinearSystem::from_platform(&platform).unwrap();
    let o = ModalOptions::default();
    let general = ModalAnalysis::of(&sys, &o).unwrap();
    let fixed = System3::from_linear(&sys).unwrap().analyze(&o).unwrap();
    for (a, b) in fixed.undamped.iter().zip(&general.undamped) {
        assert_relative_eq!(a.omega, b.omega, max_relative = 1e-14);
    }
    assert_eq!(fixed.damped.as_slice().len(), 3);
    for (a, b) in fixed.damped.as_slice().iter().zip(&general.damped) {
        let (s, reference) = (a.eigenvalue, b.eigenvalue);
        assert!(
            (s - reference).norm() <= 1e-14 * reference.norm(),
            "{s} vs {reference}"
        );
        let zeta = -s.re / s.norm();
        assert_relative_eq!(zeta, b.zeta(), max_relative = 1e-13);
    }
    assert!(general.damped[1].zeta() > 0.8);
}

#[test]
fn fixed_size_path_rejects_an_indefinite_mass_matrix() {
    let mut fixed = System3::from_linear(&paper()).unwrap();
    fixed.mass[(2, 2)] = -1.0;
    let o = ModalOptions::default();
    assert_eq!(
        fixed.undamped_eigen(&o).unwrap_err(),
        ModalError::NotPositiveDefinite { matrix: "mass" }
    );
    assert_eq!(
        fixed.damped_eigen(&o).unwrap_err().to_string(),
        "fixed-size system: mass matrix is not positive definite"
    );
}
