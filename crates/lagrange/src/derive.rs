//! The equations of motion as exact second derivatives of the energies (hyper-dual numbers).

use nalgebra::{DMatrix, DVector};
use num_dual::HyperDual64;
use roverdyn_kinematics::{Layout, Rotation};
use roverdyn_model::Platform;

use crate::energy::{dissipation, kinetic_energy, potential_energy};

/// The linear equations of motion `M q'' + C q' + K q = B_u u + B_v u' + f_g` for the n
/// coordinates of [`Layout`] (q = (y, θ, φ, …)) and u the road inputs at the N contact points.
#[derive(Debug, Clone, PartialEq)]
pub struct EquationsOfMotion {
    /// Mass matrix M = ∂²T/∂q'² (n × n) \[kg, kg m, kg m²\].
    pub mass: DMatrix<f64>,
    /// Damping matrix C = ∂²D/∂q'² (n × n) \[N s/m, N s, N m s\].
    pub damping: DMatrix<f64>,
    /// Stiffness matrix K = ∂²V/∂q² (n × n) \[N/m, N, N m\].
    pub stiffness: DMatrix<f64>,
    /// Road-displacement input matrix B_u = −∂²V/∂q∂u (n × N); column i is k_i g_i for a
    /// suspension (or tire) on the road.
    pub road_displacement_input: DMatrix<f64>,
    /// Road-velocity input matrix B_v = −∂²D/∂q'∂u' (n × N); column i is c_i g_i.
    pub road_velocity_input: DMatrix<f64>,
    /// Gravity load f_g = −∂V/∂q at rest \[N, N m, …\].
    pub gravity_load: DVector<f64>,
}

/// Options of the derivation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DerivationOptions {
    /// The kinematics the energies are written with. Both give the same linear equations
    /// about the unloaded configuration (the exact rotation's extra terms are of higher order);
    /// the default is the paper's small-angle model.
    pub rotation: Rotation,
}

/// Derives M, C, K, B_u, B_v and f_g from T, V and D (see the crate docs) by exact
/// second derivatives at q = q' = u = u' = 0, for every body and element of `platform` (the
/// tower frozen at its own azimuth and elevation).
///
/// Each second partial ∂²f/∂a∂b is the ε₁ε₂ part of f evaluated with a = ε₁, b = ε₂
/// (hyper-dual numbers), so the result is exact to rounding, with no step size.
#[must_use]
pub fn derive_equations(platform: &Platform, options: &DerivationOptions) -> EquationsOfMotion {
    let layout = Layout::of(platform);
    let n_q = layout.dof();
    let n_u = layout.inputs();
    let rotation = options.rotation;
    let zeros = vec![HyperDual64::from(0.0); n_q];

    let potential = |v: &[HyperDual64]| {
        let (q, u) = v.split_at(n_q);
        potential_energy(platform, &layout, q, u, rotation)
    };
    let dissipative = |v: &[HyperDual64]| {
        let (q_dot, u_dot) = v.split_at(n_q);
        dissipation(&layout, &zeros, q_dot, u_dot, rotation)
    };

    let mass = derive_mass_matrix(platform, &layout);
    let v_hessian = hessian(potential, n_q + n_u);
    let d_hessian = hessian(dissipative, n_q + n_u);
    let gravity_load = -gradient(potential, n_q + n_u).rows(0, n_q).into_owned();
    EquationsOfMotion {
        mass,
        stiffness: v_hessian.view((0, 0), (n_q, n_q)).into_owned(),
        damping: d_hessian.view((0, 0), (n_q, n_q)).into_owned(),
        road_displacement_input: -v_hessian.view((0, n_q), (n_q, n_u)).into_owned(),
        road_velocity_input: -d_hessian.view((0, n_q), (n_q, n_u)).into_owned(),
        gravity_load,
    }
}

/// The mass matrix M = ∂²T/∂q'² alone (n × n), with the tower at its frozen angles: what
/// changes when only the tower turns (K, C, B_u, B_v and f_g do not depend on ψ, ϑ).
#[must_use]
pub fn derive_mass_matrix(platform: &Platform, layout: &Layout) -> DMatrix<f64> {
    let zeros = vec![HyperDual64::from(0.0); layout.dof()];
    hessian(
        |v: &[HyperDual64]| kinetic_energy(platform, layout, &zeros, v),
        layout.dof(),
    )
}

/// Hessian of `f` at the origin of R^n, entry by entry with hyper-dual numbers.
pub(crate) fn hessian(f: impl Fn(&[HyperDual64]) -> HyperDual64, n: usize) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(n, n);
    let mut vars = vec![HyperDual64::from(0.0); n];
    for a in 0..n {
        for b in a..n {
            vars.fill(HyperDual64::from(0.0));
            vars[a].eps1 = 1.0;
            vars[b].eps2 = 1.0;
            let value = f(&vars).eps1eps2;
            h[(a, b)] = value;
            h[(b, a)] = value;
        }
    }
    h
}

/// Gradient of `f` at the origin of R^n.
pub(crate) fn gradient(f: impl Fn(&[HyperDual64]) -> HyperDual64, n: usize) -> DVector<f64> {
    let mut vars = vec![HyperDual64::from(0.0); n];
    DVector::from_fn(n, |a, _| {
        vars.fill(HyperDual64::from(0.0));
        vars[a].eps1 = 1.0;
        f(&vars).eps1
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assemble_equations;
    use approx::assert_relative_eq;

    #[test]
    fn paper_matrices_from_the_energies() {
        let p = Platform::paper();
        let e = derive_equations(&p, &DerivationOptions::default());
        assert_relative_eq!(
            e.mass,
            DMatrix::from_diagonal(&DVector::from_vec(vec![144.0, 110.0, 35.0]))
        );
        // k_yy, k_yθ, k_yφ, k_θθ, k_φφ of the paper (§5) with the k_θθ erratum corrected.
        assert_relative_eq!(e.stiffness[(0, 0)], 280_000.0, max_relative = 1e-15);
        assert_relative_eq!(e.stiffness[(0, 1)], -25_000.0, max_relative = 1e-14);
        assert_relative_eq!(e.stiffness[(0, 2)], -28_000.0, max_relative = 1e-14);
        assert_relative_eq!(e.stiffness[(1, 1)], 102_250.0, max_relative = 1e-14);
        assert_relative_eq!(e.stiffness[(2, 2)], 47_600.0, max_relative = 1e-14);
        assert_relative_eq!(e.damping[(0, 0)], 480.0, max_relative = 1e-15);
        assert_relative_eq!(e.gravity_load[0], -144.0 * 9.81, max_relative = 1e-15);
        assert_relative_eq!(e.gravity_load[1], 0.0);
    }

    #[test]
    fn exact_and_small_angle_kinematics_linearize_alike() {
        let p = Platform::paper();
        let small = derive_equations(
            &p,
            &DerivationOptions {
                rotation: Rotation::SmallAngle,
            },
        );
        let exact = derive_equations(
            &p,
            &DerivationOptions {
                rotation: Rotation::Exact,
            },
        );
        assert_relative_eq!(small.stiffness, exact.stiffness, max_relative = 1e-14);
        assert_relative_eq!(small.damping, exact.damping, max_relative = 1e-14);
        assert_relative_eq!(
            small.road_displacement_input,
            exact.road_displacement_input,
            max_relative = 1e-14
        );
    }

    #[test]
    fn derived_equals_assembled_on_the_paper_platform() {
        let p = Platform::paper();
        let d = derive_equations(&p, &DerivationOptions::default());
        let a = assemble_equations(&p);
        assert_relative_eq!(d.stiffness, a.stiffness, max_relative = 1e-14);
        assert_relative_eq!(d.damping, a.damping, max_relative = 1e-14);
        assert_relative_eq!(
            d.road_displacement_input,
            a.road_displacement_input,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            d.road_velocity_input,
            a.road_velocity_input,
            max_relative = 1e-14
        );
        assert_relative_eq!(d.gravity_load, a.gravity_load, max_relative = 1e-14);
    }
}
