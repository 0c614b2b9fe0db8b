//! Kinetic and potential energy, Rayleigh's dissipation function and the road's generalized
//! forces of the platform (paper §3, items 2.2 and 2.3).

use roverdyn_kinematics::{Coordinates, Rotation, Scalar, deflection, deflection_rate};
use roverdyn_model::{Body, Platform};

/// Kinetic energy T \[J\] of the body for rates `q_dot` = (y', θ', φ'):
/// `T = ½ m y'² + ½ ωᵀ J ω` with angular velocity ω = (φ', 0, θ') in body axes and
/// J_xx = I_x, J_zz = I_z, J_xz = J_zx = −p.
#[must_use]
pub fn kinetic_energy<D: Scalar>(body: &Body, q_dot: &Coordinates<D>) -> D {
    let omega = [q_dot.phi, q_dot.theta];
    let j_xz = -body.roll_pitch_product();
    let rotational = omega[0] * omega[0] * body.roll_inertia()
        + omega[1] * omega[1] * body.pitch_inertia()
        + omega[0] * omega[1] * (2.0 * j_xz);
    (q_dot.y * q_dot.y * body.mass() + rotational) * 0.5
}

/// Potential energy V \[J\] for coordinates `q` and road inputs `u` \[m\] (one per suspension):
/// elastic `Σ ½ k_i δ_i²` plus gravity `m g y` (y up). Zero at the unloaded configuration.
///
/// # Panics
/// If `u` does not hold one value per suspension.
#[must_use]
pub fn potential_energy<D: Scalar>(
    platform: &Platform,
    q: &Coordinates<D>,
    u: &[D],
    rotation: Rotation,
) -> D {
    assert_eq!(
        u.len(),
        platform.suspensions().len(),
        "one road input per suspension"
    );
    let elastic = platform
        .suspensions()
        .iter()
        .zip(u)
        .fold(D::from(0.0), |acc, (s, &ui)| {
            let d = deflection(s, q, ui, rotation);
            acc + d * d * (0.5 * s.stiffness())
        });
    elastic + q.y * (platform.body().mass() * platform.gravity())
}

/// Rayleigh dissipation function D \[W/2\] = `Σ ½ c_i δ_i'²` for coordinates `q`, rates
/// `q_dot` and road input rates `u_dot` \[m/s\]; 2D is the power the dampers dissipate.
///
/// # Panics
/// If `u_dot` does not hold one value per suspension.
#[must_use]
pub fn dissipation<D: Scalar>(
    platform: &Platform,
    q: &Coordinates<D>,
    q_dot: &Coordinates<D>,
    u_dot: &[D],
    rotation: Rotation,
) -> D {
    assert_eq!(
        u_dot.len(),
        platform.suspensions().len(),
        "one road input rate per suspension"
    );
    platform
        .suspensions()
        .iter()
        .zip(u_dot)
        .fold(D::from(0.0), |acc, (s, &ud)| {
            let r = deflection_rate(s, q, q_dot, ud, rotation);
            acc + r * r * (0.5 * s.damping())
        })
}

/// Generalized non-potential forces of the road input \[N, N m, N m\]:
/// `Q = B_u u + B_v u' = Σ g_i (k_i u_i + c_i u_i')`, `g_i = (1, x_i, −z_i)`, evaluated with the
/// derived input matrices of [`crate::derive_equations`].
///
/// # Panics
/// If `u` or `u_dot` does not hold one value per suspension.
#[must_use]
pub fn road_generalized_forces(
    equations: &crate::EquationsOfMotion,
    u: &[f64],
    u_dot: &[f64],
) -> [f64; 3] {
    let u = nalgebra::DVector::from_column_slice(u);
    let u_dot = nalgebra::DVector::from_column_slice(u_dot);
    let q = &equations.road_displacement_input * u + &equations.road_velocity_input * u_dot;
    [q[0], q[1], q[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn kinetic_energy_of_pure_motions() {
        let p = Platform::paper();
        let b = p.body();
        assert_relative_eq!(
            kinetic_energy(b, &Coordinates::new(2.0, 0.0, 0.0)),
            0.5 * 144.0 * 4.0
        );
        assert_relative_eq!(kinetic_energy(b, &Coordinates::new(0.0, 1.0, 0.0)), 55.0);
        assert_relative_eq!(kinetic_energy(b, &Coordinates::new(0.0, 0.0, 1.0)), 17.5);
    }

    #[test]
    fn potential_energy_of_a_uniform_sag() {
        let p = Platform::paper();
        let q = Coordinates::new(-0.01, 0.0, 0.0);
        let v = potential_energy(&p, &q, &[0.0; 6], Rotation::SmallAngle);
        assert_relative_eq!(
            v,
            0.5 * 280_000.0 * 1e-4 - 144.0 * 9.81 * 0.01,
            epsilon = 1e-12
        );
        // Lifting every contact point by the same amount as the body leaves the springs free.
        let q = Coordinates::new(0.02, 0.0, 0.0);
        let v = potential_energy(&p, &q, &[0.02; 6], Rotation::Exact);
        assert_relative_eq!(v, 144.0 * 9.81 * 0.02, epsilon = 1e-12);
    }

    #[test]
    fn dissipation_is_half_the_damper_power() {
        let p = Platform::paper();
        let q = Coordinates::new(0.0, 0.0, 0.0);
        let d = dissipation(
            &p,
            &q,
            &Coordinates::new(0.1, 0.0, 0.0),
            &[0.0; 6],
            Rotation::SmallAngle,
        );
        assert_relative_eq!(2.0 * d, 6.0 * 80.0 * 0.01, epsilon = 1e-14);
    }
}
