//! The equations of motion as exact second derivatives of the energies (hyper-dual numbers).

use nalgebra::{DMatrix, DVector};
use num_dual::HyperDual64;
use roverdyn_kinematics::{Layout, Rotation};
use roverdyn_model::Platform;

use crate::energy::{element_dissipation, element_potential, kinetic_energy, potential_energy};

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
/// (hyper-dual numbers), so the result is exact to rounding, with no step size. V and D are
/// sums over the elements, so they are differentiated element by element: each element's
/// ½kδ² and ½cδ'² over q and the one road input it reads (the u–u block is never needed).
/// The cost is O(elements · n²), not that of a dense Hessian over q and all N inputs
/// (O(N³): 10 s for 1000 suspensions).
#[must_use]
pub fn derive_equations(platform: &Platform, options: &DerivationOptions) -> EquationsOfMotion {
    let layout = Layout::of(platform);
    let n_q = layout.dof();
    let n_u = layout.inputs();
    let rotation = options.rotation;
    let zero = HyperDual64::from(0.0);
    let zeros_q = vec![zero; n_q];
    let mut u = vec![zero; n_u];

    let mut stiffness = DMatrix::zeros(n_q, n_q);
    let mut damping = DMatrix::zeros(n_q, n_q);
    let mut road_displacement_input = DMatrix::zeros(n_q, n_u);
    let mut road_velocity_input = DMatrix::zeros(n_q, n_u);
    for e in layout.elements() {
        let road = e.road_input();
        let (k, b_u) = element_blocks(
            |q, u| element_potential(e, q, u, rotation),
            n_q,
            road,
            &mut u,
        );
        let (c, b_v) = element_blocks(
            |q_dot, u_dot| element_dissipation(e, &zeros_q, q_dot, u_dot, rotation),
            n_q,
            road,
            &mut u,
        );
        stiffness += k;
        damping += c;
        if let (Some(r), Some(b_u), Some(b_v)) = (road, b_u, b_v) {
            let mut column = road_displacement_input.column_mut(r);
            column -= b_u;
            let mut column = road_velocity_input.column_mut(r);
            column -= b_v;
        }
    }
    let gravity_load = -gradient(
        |q: &[HyperDual64]| potential_energy(platform, &layout, q, &u, rotation),
        n_q,
    );
    EquationsOfMotion {
        mass: derive_mass_matrix(platform, &layout),
        stiffness,
        damping,
        road_displacement_input,
        road_velocity_input,
        gravity_load,
    }
}

/// Second derivatives at the origin of an element's energy `f(q, u)`: the q–q block (n × n)
/// and, when the element reads road input `road`, the column ∂²f/∂q∂u_road. `u` is a zero
/// buffer of every input, left zero.
fn element_blocks(
    f: impl Fn(&[HyperDual64], &[HyperDual64]) -> HyperDual64,
    n: usize,
    road: Option<usize>,
    u: &mut [HyperDual64],
) -> (DMatrix<f64>, Option<DVector<f64>>) {
    let zero = HyperDual64::from(0.0);
    let mut q = vec![zero; n];
    let mut block = DMatrix::zeros(n, n);
    for a in 0..n {
        for b in a..n {
            q.fill(zero);
            q[a].eps1 = 1.0;
            q[b].eps2 = 1.0;
            let value = f(&q, u).eps1eps2;
            block[(a, b)] = value;
            block[(b, a)] = value;
        }
    }
    let column = road.map(|r| {
        DVector::from_fn(n, |a, _| {
            q.fill(zero);
            q[a].eps1 = 1.0;
            u[r].eps2 = 1.0;
            let value = f(&q, u).eps1eps2;
            u[r] = zero;
            value
        })
    });
    (block, column)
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

    /// 500 suspensions: the element-by-element derivation agrees with the assembled matrices
    /// (and is cheap enough to run here; the dense Hessian took seconds).
    #[test]
    fn derived_equals_assembled_for_many_suspensions() {
        use roverdyn_model::{Body, Suspension};
        let suspensions = (0..500)
            .map(|i| {
                let x = -0.75 + 1.5 * f64::from(i) / 499.0;
                let z = if i % 2 == 0 { 0.5 } else { -0.3 };
                let k = 40.0 + f64::from(i % 7);
                Suspension::new(i as usize + 1, None, x, z, k, 0.1 * f64::from(i % 3)).unwrap()
            })
            .collect();
        let body = Body::new(144.0, 35.0, 110.0, 0.0).unwrap();
        let p = Platform::new(body, suspensions, 9.81).unwrap();
        let d = derive_equations(&p, &DerivationOptions::default());
        let a = assemble_equations(&p);
        assert_relative_eq!(d.stiffness, a.stiffness, max_relative = 1e-13);
        assert_relative_eq!(d.damping, a.damping, max_relative = 1e-13);
        assert_relative_eq!(
            d.road_displacement_input,
            a.road_displacement_input,
            max_relative = 1e-13
        );
        assert_relative_eq!(
            d.road_velocity_input,
            a.road_velocity_input,
            max_relative = 1e-13
        );
        assert_relative_eq!(d.gravity_load, a.gravity_load, max_relative = 1e-13);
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
