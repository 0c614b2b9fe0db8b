//! Property tests over random valid platforms and linear systems: symmetry, definiteness,
//! orthogonality, energy conservation and agreement of independent routes.

use approx::assert_relative_eq;
use nalgebra::{Complex, DMatrix, DVector};
use proptest::prelude::*;
use roverdyn::excitation::SmoothRoad;
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::{DerivationOptions, assemble_equations, derive_equations};
use roverdyn::linear::LinearSystem;
use roverdyn::modal::*;
use roverdyn::response::{Method, SimulationOptions, energy, simulate};
use roverdyn_suite as support;
use support::all_eigenvalues;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    }
}

/// Relative tolerance for a frequency ω computed beside a fastest one ω_max by a backward-stable
/// eigensolver: its backward error is ε·ω_max² in ω², so a slow mode keeps only
/// δω/ω ≈ ε (ω_max/ω)² / 2 (a 0.06 rad/s mode beside a 1260 rad/s one: 1e-8). The bound is that
/// with a margin of 16, on top of 1e-9.
fn eigen_tolerance(omega: f64, fastest: f64) -> f64 {
    1e-9 + 8.0 * f64::EPSILON * (fastest / omega).powi(2)
}

/// Largest relative entry difference, scaled by the larger matrix's largest entry.
fn matrix_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn derived_matrices_are_symmetric_and_equal_the_assembled_ones(p in support::platform()) {
        let d = derive_equations(&p, &DerivationOptions::default());
        let a = assemble_equations(&p);
        for m in [&d.mass, &d.damping, &d.stiffness] {
            prop_assert!((m - m.transpose()).amax() == 0.0);
        }
        prop_assert!(matrix_rel(&d.mass, &a.mass) < 1e-14);
        prop_assert!(matrix_rel(&d.stiffness, &a.stiffness) < 1e-13);
        prop_assert!(d.damping.amax() == 0.0 || matrix_rel(&d.damping, &a.damping) < 1e-13);
        prop_assert!(matrix_rel(&d.road_displacement_input, &a.road_displacement_input) < 1e-13);
        // K positive definite for non-collinear layouts, C semidefinite: the checked system exists.
        prop_assert!(LinearSystem::from_platform(&p).is_ok());
    }

    #[test]
    fn undamped_modes_are_m_orthonormal_k_orthogonal_and_routes_agree(p in support::platform()) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let o = ModalOptions::default();
        let modes = undamped_modes_eigen(&sys, &o).unwrap();
        let phi = DMatrix::from_columns(&modes.iter().map(|m| m.mass_normalized.clone()).collect::<Vec<_>>());
        let identity = DMatrix::<f64>::identity(3, 3);
        prop_assert!((phi.transpose() * sys.mass() * &phi - identity).amax() < 1e-10);
        let omega2 = DMatrix::from_diagonal(&DVector::from_iterator(3, modes.iter().map(|m| m.omega * m.omega)));
        let k_modal = phi.transpose() * sys.stiffness() * &phi;
        prop_assert!((&k_modal - &omega2).amax() < 1e-10 * omega2.amax());
        let poly = undamped_modes_polynomial(&sys, &o).unwrap();
        let omega_max = modes[2].omega;
        for (a, b) in modes.iter().zip(&poly) {
            // Both routes determine ω² to about ε λ_max absolutely, so the relative
            // tolerance grows as (ω_max/ω)² for a nearly collinear layout's soft mode.
            let tolerance = 1e-9 + 1e-12 * (omega_max / a.omega).powi(2);
            prop_assert!((a.omega - b.omega).abs() <= tolerance * a.omega, "{} vs {}", a.omega, b.omega);
        }
    }

    #[test]
    fn rayleigh_quotient_lies_between_the_extreme_eigenvalues(
        p in support::platform(),
        v in proptest::collection::vec(-1.0..1.0f64, 3),
    ) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let modes = undamped_modes_eigen(&sys, &ModalOptions::default()).unwrap();
        let v = DVector::from_vec(v);
        prop_assume!(v.norm() > 1e-3);
        let r = (v.transpose() * sys.stiffness() * &v)[0] / (v.transpose() * sys.mass() * &v)[0];
        let (lo, hi) = (modes[0].omega.powi(2), modes[2].omega.powi(2));
        prop_assert!(r >= lo * (1.0 - 1e-12) && r <= hi * (1.0 + 1e-12), "{lo} <= {r} <= {hi}");
    }

    #[test]
    fn energy_of_a_free_modal_superposition_is_constant(
        p in support::platform(),
        amplitudes in proptest::collection::vec(-0.05..0.05f64, 3),
        phases in proptest::collection::vec(0.0..6.3f64, 3),
    ) {
        let sys = LinearSystem::from_platform(&p).unwrap().conservative();
        let modes = undamped_modes_eigen(&sys, &ModalOptions::default()).unwrap();
        let state = |t: f64| {
            let mut q = DVector::zeros(3);
            let mut q_dot = DVector::zeros(3);
            for ((m, a), b) in modes.iter().zip(&amplitudes).zip(&phases) {
                q += &m.mass_normalized * (a * (m.omega * t + b).cos());
                q_dot -= &m.mass_normalized * (a * m.omega * (m.omega * t + b).sin());
            }
            (q, q_dot)
        };
        let energy = |t: f64| {
            let (q, q_dot) = state(t);
            0.5 * (q_dot.transpose() * sys.mass() * &q_dot)[0] + 0.5 * (q.transpose() * sys.stiffness() * &q)[0]
        };
        let e0 = energy(0.0);
        // Closed form: E = ½ Σ a_j² ω_j² for mass-normalized modes.
        let expected: f64 = modes.iter().zip(&amplitudes).map(|(m, a)| 0.5 * a * a * m.omega * m.omega).sum();
        prop_assert!((e0 - expected).abs() <= 1e-10 * expected.max(f64::MIN_POSITIVE));
        for t in [0.013, 0.4, 1.7, 9.3] {
            prop_assert!((energy(t) - e0).abs() <= 1e-10 * e0.max(f64::MIN_POSITIVE));
        }
    }

    #[test]
    fn damped_eigenvalues_are_stable_classified_and_agree_across_routes(p in support::platform()) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let o = ModalOptions::default();
        let eigen = damped_modes_eigen(&sys, &o).unwrap();
        let poly = damped_modes_polynomial(&sys, &o).unwrap();
        check_damped(&sys, &eigen, &poly, &o)?;
    }

    #[test]
    fn fixed_size_path_agrees_with_the_general_path(p in support::platform()) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let o = ModalOptions::default();
        let general = ModalAnalysis::of(&sys, &o).unwrap();
        let fixed = System3::from_linear(&sys).unwrap().analyze(&o).unwrap();
        let scale = general.static_equilibrium.amax();
        for i in 0..3 {
            prop_assert!((fixed.static_equilibrium[i] - general.static_equilibrium[i]).abs() <= 1e-11 * scale);
        }
        let omega_max = general.undamped[2].omega;
        for (a, b) in fixed.undamped.iter().zip(&general.undamped) {
            let tolerance = 1e-9 + 1e-12 * (omega_max / b.omega).powi(2);
            prop_assert!((a.omega - b.omega).abs() <= tolerance * b.omega, "{} vs {}", a.omega, b.omega);
        }
        let fixed_eigs: Vec<Complex<f64>> = fixed.damped.as_slice().iter().map(|m| m.eigenvalue).collect();
        let general_eigs: Vec<Complex<f64>> = general.damped.iter().map(|m| m.eigenvalue).collect();
        prop_assert_eq!(fixed_eigs.len(), general_eigs.len());
        let scale = all_eigenvalues(&general.damped).iter().map(|s| s.norm()).fold(0.0, f64::max);
        for (a, b) in fixed.damped.as_slice().iter().zip(&general.damped) {
            // Same tolerance logic as check_damped: widen only near a double root.
            let gap = general_eigs.iter().filter(|s| (*s - b.eigenvalue).norm() > 0.0)
                .map(|s| (s - b.eigenvalue).norm()).fold(f64::INFINITY, f64::min);
            let tolerance = (1e-9 * scale + 1e-15 * scale * scale / gap.max(1e-300)).min(1e-6 * scale);
            prop_assert!((a.eigenvalue - b.eigenvalue).norm() <= tolerance, "{} vs {}", a.eigenvalue, b.eigenvalue);
            prop_assert_eq!(a.regime, b.regime);
        }
    }

    /// The fixed-size path's Newton route is the general one at n = 3: from the same undamped
    /// modes, the same bits (eigenvalues, regimes, shapes), and the same fallback to the Schur
    /// route when the Newton route declines (the heavily damped platforms).
    #[test]
    fn fixed_size_newton_is_the_general_newton(p in support::platform()) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let o = ModalOptions::default();
        let undamped = undamped_modes_eigen(&sys, &o).unwrap();
        let copy: [UndampedMode3; 3] = std::array::from_fn(|j| UndampedMode3 {
            omega: undamped[j].omega,
            shape: nalgebra::Vector3::from_column_slice(undamped[j].shape.as_slice()),
            normalization: undamped[j].normalization,
            mass_normalized: nalgebra::Vector3::from_column_slice(
                undamped[j].mass_normalized.as_slice(),
            ),
        });
        let fixed = System3::from_linear(&sys).unwrap();
        let modes = fixed.damped_newton(&copy, &o).unwrap();
        match damped_modes_newton(&sys, &undamped, &o) {
            Some(general) => {
                prop_assert_eq!(modes.as_slice().len(), general.len());
                for (a, b) in modes.as_slice().iter().zip(&general) {
                    let bits = |z: &Complex<f64>| (z.re.to_bits(), z.im.to_bits());
                    prop_assert_eq!(bits(&a.eigenvalue), bits(&b.eigenvalue));
                    prop_assert_eq!(a.regime, b.regime);
                    prop_assert_eq!(a.normalization, b.normalization);
                    for (x, y) in a.shape.iter().zip(b.shape.iter()) {
                        prop_assert_eq!(bits(x), bits(y));
                    }
                }
            }
            None => prop_assert_eq!(modes, fixed.damped_eigen(&o).unwrap()),
        }
    }

    #[test]
    fn any_size_system_routes_agree(sys in support::linear_system()) {
        let o = ModalOptions::default();
        let n = sys.dof();
        let a = undamped_modes_eigen(&sys, &o).unwrap();
        let b = undamped_modes_polynomial(&sys, &o).unwrap();
        prop_assert_eq!(a.len(), n);
        for (x, y) in a.iter().zip(&b) {
            prop_assert!((x.omega - y.omega).abs() <= 1e-9 * x.omega, "{} vs {}", x.omega, y.omega);
        }
        let eigen = damped_modes_eigen(&sys, &o).unwrap();
        let poly = damped_modes_polynomial(&sys, &o).unwrap();
        check_damped(&sys, &eigen, &poly, &o)?;
    }
}

fn check_damped(
    sys: &LinearSystem,
    eigen: &[DampedMode],
    poly: &[DampedMode],
    o: &ModalOptions,
) -> Result<(), TestCaseError> {
    let n = sys.dof();
    let all = all_eigenvalues(eigen);
    prop_assert_eq!(all.len(), 2 * n);
    prop_assert_eq!(all_eigenvalues(poly).len(), 2 * n);
    let scale = all.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let quadratic = MatrixPolynomial::damped(sys.mass(), sys.damping(), sys.stiffness()).unwrap();
    for m in eigen {
        // C positive semidefinite: no eigenvalue in the right half-plane.
        prop_assert!(
            m.eigenvalue.re <= 1e-12 * scale,
            "Re s = {}",
            m.eigenvalue.re
        );
        match m.regime {
            Regime::Subcritical => {
                prop_assert!(m.eigenvalue.im > o.critical_tolerance * m.omega_n())
            }
            Regime::Critical | Regime::Supercritical => prop_assert!(m.eigenvalue.im == 0.0),
        }
        // The mode really is a null vector of M s² + C s + K (eq. 15).
        let p = quadratic.eval(m.eigenvalue);
        let residual = (&p * &m.shape).norm() / (p.norm() * m.shape.norm());
        prop_assert!(residual < 1e-9, "residual {residual:e}");
        // The other route finds the same eigenvalue. Near a double root the eigenvalues are
        // only determined to about √ε |s|, so the tolerance widens there.
        let nearest_other = all
            .iter()
            .filter(|s| (*s - m.eigenvalue).norm() > 0.0)
            .map(|s| (s - m.eigenvalue).norm())
            .fold(f64::INFINITY, f64::min);
        let tolerance = 1e-9 * scale + 1e-15 * scale * scale / nearest_other.max(1e-300);
        let closest = all_eigenvalues(poly)
            .iter()
            .map(|s| (s - m.eigenvalue).norm())
            .fold(f64::INFINITY, f64::min);
        prop_assert!(
            closest <= tolerance.min(1e-6 * scale),
            "{} not matched: {closest:e} > {tolerance:e}",
            m.eigenvalue
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// With c = 0 and no input the exact method conserves T + V to 1e-9 over 10 s.
    #[test]
    fn exact_method_conserves_energy_without_damping(
        p in support::platform(),
        q0 in proptest::collection::vec(-0.02..0.02f64, 3),
        v0 in proptest::collection::vec(-0.2..0.2f64, 3),
    ) {
        let undamped = support::without_damping(&p);
        let sys = LinearSystem::from_platform(&undamped).unwrap();
        let options = SimulationOptions { initial: q0, initial_velocity: v0, ..SimulationOptions::default() };
        let r = simulate(&sys, &SmoothRoad { suspensions: undamped.suspensions().len() }, &options).unwrap();
        let e = energy(&sys, &Layout::of(&undamped), &r).unwrap();
        let e0 = e.kinetic[0] + e.elastic[0];
        prop_assume!(e0 > 1e-12);
        for k in (0..r.len()).step_by(101) {
            prop_assert!((e.kinetic[k] + e.elastic[k] - e0).abs() <= 1e-9 * e0, "t = {}", r.t[k]);
        }
    }

    /// With damping and no input, E(t) + dissipated(t) = E(0) for every method within its
    /// tolerance (the Simpson quadrature of the dissipation bounds the exact ones).
    #[test]
    fn damped_free_vibration_balances_energy(
        p in support::platform(),
        q0 in proptest::collection::vec(-0.02..0.02f64, 3),
    ) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let road = SmoothRoad { suspensions: p.suspensions().len() };
        // Resolve the fastest eigenvalue: 240 steps per 2π/|s|max, so that the Simpson rule's
        // error on the dissipated power (which varies at up to 2|s|) stays below 1e-6.
        let fastest = damped_modes_eigen(&sys, &ModalOptions::default()).unwrap().iter().map(|m| m.omega_n()).fold(0.0, f64::max);
        let dt = (std::f64::consts::TAU / fastest / 240.0).min(1e-3);
        let options = SimulationOptions { duration: 400.0 * dt, dt, initial: q0, ..SimulationOptions::default() };
        for (method, tolerance) in [(Method::Exact, 1e-5), (Method::Dopri5, 1e-5), (Method::Rk4, 1e-4), (Method::Newmark, 2e-2)] {
            let r = simulate(&sys, &road, &SimulationOptions { method, ..options.clone() }).unwrap();
            let e = energy(&sys, &Layout::of(&p), &r).unwrap();
            let e0 = e.kinetic[0] + e.elastic[0];
            prop_assume!(e0 > 1e-12);
            let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
            prop_assert!(worst <= tolerance * e0, "{method:?}: {:e} of E(0)", worst / e0);
        }
    }
}

#[test]
fn critically_damped_coordinate_is_classified_critical() {
    // Decoupled: DOF 0 has c = 2√(k m) exactly, DOF 1 light damping, DOF 2 heavy damping.
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![4.0, 2.0, 1.0]));
    let k = DMatrix::from_diagonal(&DVector::from_vec(vec![400.0, 800.0, 100.0]));
    let c = DMatrix::from_diagonal(&DVector::from_vec(vec![80.0, 1.0, 50.0]));
    let sys = LinearSystem::new(
        m,
        c,
        k,
        DMatrix::zeros(3, 0),
        DMatrix::zeros(3, 0),
        DVector::zeros(3),
    )
    .unwrap();
    for route in [damped_modes_eigen, damped_modes_polynomial] {
        let modes = route(&sys, &ModalOptions::default()).unwrap();
        let critical: Vec<&DampedMode> = modes
            .iter()
            .filter(|m| m.regime == Regime::Critical)
            .collect();
        assert_eq!(critical.len(), 2, "{modes:?}");
        for m in critical {
            assert_relative_eq!(m.eigenvalue.re, -10.0, max_relative = 1e-6);
            assert_relative_eq!(m.shape[0].norm(), 1.0);
        }
        let supercritical = modes
            .iter()
            .filter(|m| m.regime == Regime::Supercritical)
            .count();
        assert_eq!(supercritical, 2);
        assert_eq!(
            modes
                .iter()
                .filter(|m| m.regime == Regime::Subcritical)
                .count(),
            1
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Platform + tower on random layouts: the derived M, C, K equal the hand-assembled ones,
    /// M(ψ, ϑ) is symmetric positive definite over a grid of angles, and the frequencies are
    /// π-periodic in ψ.
    #[test]
    fn tower_mass_matrix_is_spd_over_the_angles_and_matches_the_assembly(p in support::tower_platform()) {
        for i in 0..6 {
            for j in 0..4 {
                let az = -3.0 + 1.1 * f64::from(i);
                let el = -1.4 + 0.9 * f64::from(j);
                let q = p.clone().with_tower_angles(az, el).unwrap();
                let d = derive_equations(&q, &DerivationOptions::default());
                let a = assemble_equations(&q);
                prop_assert!(matrix_rel(&d.mass, &a.mass) < 1e-13, "{}", matrix_rel(&d.mass, &a.mass));
                prop_assert!(matrix_rel(&d.stiffness, &a.stiffness) < 1e-13);
                prop_assert!(d.damping.amax() == 0.0 || matrix_rel(&d.damping, &a.damping) < 1e-13);
                prop_assert!((&d.mass - d.mass.transpose()).amax() == 0.0);
                let eig = nalgebra::SymmetricEigen::new(d.mass.clone()).eigenvalues;
                prop_assert!(eig.min() > 0.0, "M not positive definite at ({az}, {el}): {eig}");
            }
        }
        let freq = |az: f64| {
            let sys = LinearSystem::from_platform(&p.clone().with_tower_angles(az, 0.3).unwrap()).unwrap();
            undamped_modes_eigen(&sys, &ModalOptions::default()).unwrap().iter().map(|m| m.omega).collect::<Vec<_>>()
        };
        let (w0, w1) = (freq(0.4), freq(0.4 + std::f64::consts::PI));
        let fastest = w1.iter().copied().fold(0.0, f64::max);
        for (a, b) in w0.iter().zip(&w1) {
            let bound = eigen_tolerance(*b, fastest);
            prop_assert!((a - b).abs() <= bound * b, "{a} vs {b}: {:e} > {bound:e}", (a - b).abs() / b);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// A slewing tower on random layouts: E + dissipated − drive work = E(0) for rk4 and
    /// dopri5 within their tolerance, with the step resolving the fastest eigenvalue.
    #[test]
    fn slewing_balances_the_drive_work(
        p in support::tower_platform(),
        ends in (-2.0..2.0f64, -2.0..2.0f64, -1.0..1.0f64, -1.0..1.0f64),
    ) {
        use roverdyn::excitation::Slew;
        use roverdyn::lagrange::TurningTower;
        use roverdyn::response::{Slewing, energy_slewing, simulate_slewing_with_energy};
        let sys = LinearSystem::from_platform(&p).unwrap();
        let fastest = damped_modes_eigen(&sys, &ModalOptions::default()).unwrap().iter().map(|m| m.omega_n()).fold(0.0, f64::max);
        let dt = (std::f64::consts::TAU / fastest / 240.0).min(1e-3);
        // The account integrates the rates along the solver's own steps (its stages and
        // weights), so the balance measures the integration; the slew spans 1200 samples (when
        // the account was taken from the samples by Simpson's rule, 300 left 2e-4 of the work
        // for a heavy rotor slewing fast).
        let duration = 2400.0 * dt;
        let slew = Slew::new((ends.0, ends.1), (ends.2, ends.3), 0.1 * duration, 0.5 * duration).unwrap();
        let tower = TurningTower::new(&p).unwrap();
        let slewing = Slewing { tower: &tower, slew: &slew };
        let road = SmoothRoad { suspensions: p.suspensions().len() };
        for (method, tolerance) in [(Method::Dopri5, 1e-5), (Method::Rk4, 1e-4)] {
            let options = SimulationOptions { duration, dt, method, ..SimulationOptions::default() };
            let layout = Layout::of(&p);
            let r = simulate_slewing_with_energy(&sys, &layout, &slewing, &road, &options).unwrap();
            let e = energy_slewing(&sys, &layout, &r, &slewing).unwrap();
            let scale = e.drive_work.iter().chain(&e.kinetic).map(|w| w.abs()).fold(0.0, f64::max);
            prop_assume!(scale > 1e-14);
            let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
            prop_assert!(worst <= tolerance * scale, "{method:?}: {:e} of {scale:e}", worst / scale);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Route (c), the damped modes refined from the undamped ones, agrees with the Schur route
    /// whenever it accepts its answer (it declines, never errs, otherwise).
    #[test]
    fn newton_route_agrees_with_schur_when_it_accepts(p in prop_oneof![support::platform(), support::tower_platform()]) {
        let sys = LinearSystem::from_platform(&p).unwrap();
        let o = ModalOptions::default();
        let undamped = undamped_modes_eigen(&sys, &o).unwrap();
        if let Some(newton) = damped_modes_newton(&sys, &undamped, &o) {
            let schur = damped_modes_eigen(&sys, &o).unwrap();
            prop_assert_eq!(newton.len(), schur.len());
            let fastest = schur.iter().map(|m| m.eigenvalue.norm()).fold(0.0, f64::max);
            for (a, b) in newton.iter().zip(&schur) {
                let rel = (a.eigenvalue - b.eigenvalue).norm() / b.eigenvalue.norm();
                let bound = eigen_tolerance(b.eigenvalue.norm(), fastest);
                prop_assert!(rel < bound, "{} vs {}: {rel:e} > {bound:e}", a.eigenvalue, b.eigenvalue);
            }
            // Undamped, the refined roots are ±iω of analysis I, which keeps the slow modes'
            // digits: the sharper check of the two where it applies.
            if sys.damping().amax() == 0.0 {
                for (a, u) in newton.iter().zip(undamped.iter()) {
                    let rel = (a.eigenvalue - Complex::new(0.0, u.omega)).norm() / u.omega;
                    prop_assert!(rel < 1e-12, "{} vs i{}: {rel:e}", a.eigenvalue, u.omega);
                }
            }
            for a in newton.iter() {
                // Both shapes are null vectors of P(s): compare the residuals, not the vectors
                // (a near-double root leaves the vector free within its plane).
                let q = MatrixPolynomial::damped(sys.mass(), sys.damping(), sys.stiffness()).unwrap();
                let r = (q.eval(a.eigenvalue) * &a.shape).norm() / (q.eval(a.eigenvalue).norm() * a.shape.norm());
                prop_assert!(r < 1e-10, "residual {r:e}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random platforms with unilateral contact (and, half the time, stops on every
    /// suspension), dropped from random heights onto a harmonic road of random amplitude and
    /// frequency: no sample shows a tensile road force, and the energy account — with the
    /// elements' energies, the clipped springs' dissipation and the road's work, along the
    /// steps that end on every event — closes within 1e-6 of the energies involved.
    #[test]
    fn unilateral_contact_never_pulls_and_balances_its_energy(
        p in support::platform(),
        drop in 0.0..3.0f64,
        amplitude in 0.0..2.0f64,
        hz in 0.5..8.0f64,
        stops in proptest::bool::ANY,
    ) {
        use roverdyn::excitation::Harmonic;
        use roverdyn::model::{Contact, Part, TravelLimit};
        use roverdyn::response::{Contacts, element_outputs, simulate_with_energy};
        let sys = LinearSystem::from_platform(&p).unwrap();
        let q_st = sys.static_equilibrium();
        // Heights in units of the static sag, so that every platform flies some of the time.
        let sag = q_st[0].abs().max(1e-6);
        let mut model = p.clone().with_contact(Contact::Unilateral);
        if stops {
            let travel = TravelLimit::new(&Part::Environment, 1.5 * sag, 1.5 * sag, 1e5).unwrap();
            let body = model.body().clone();
            let suspensions = model.suspensions().iter().map(|s| s.clone().with_travel(Some(travel))).collect();
            model = roverdyn::model::Platform::new(body, suspensions, model.gravity()).unwrap().with_contact(Contact::Unilateral);
        }
        let layout = Layout::of(&model);
        let fastest = damped_modes_eigen(&sys, &ModalOptions::default()).unwrap().iter().map(|m| m.omega_n()).fold(0.0, f64::max);
        let dt = (std::f64::consts::TAU / fastest / 40.0).min(1e-3);
        let road = Harmonic::uniform(model.suspensions().len(), amplitude * sag, std::f64::consts::TAU * hz, 0.0).unwrap();
        let options = SimulationOptions {
            duration: 2000.0 * dt,
            dt,
            method: Method::Dopri5,
            initial: vec![drop * sag, 0.0, 0.0],
            contacts: Some(Contacts::of(&layout, q_st.as_slice()).unwrap()),
            ..SimulationOptions::default()
        };
        let r = simulate_with_energy(&sys, &layout, &road, &options).unwrap();
        let out = element_outputs(&layout, &r, Some(q_st.as_slice())).unwrap();
        for k in 0..r.len() {
            for &e in &out.contact_elements {
                let force = out.force[k * out.elements + e];
                prop_assert!(force >= 0.0, "tensile road force {force} N at {}", r.t[k]);
            }
        }
        let e = energy(&sys, &layout, &r).unwrap();
        let scale = e.road_work.iter().chain(&e.kinetic).chain(&e.elastic).chain(&e.dissipated)
            .map(|w| w.abs()).fold(0.0, f64::max);
        prop_assume!(scale > 1e-12);
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        prop_assert!(worst <= 1e-6 * scale, "balance {:e} of {scale:e}", worst / scale);
    }
}
