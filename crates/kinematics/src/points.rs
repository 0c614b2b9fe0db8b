//! Positions and velocities of body points and inertial elements.

use crate::coordinates::{Coordinates, Scalar};

/// How rotations enter the kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rotation {
    /// Linearized rotation: displacement of (x, z) is y + x θ − z φ (the paper's model).
    #[default]
    SmallAngle,
    /// The exact rotation R = R_z(θ) R_x(φ).
    Exact,
}

/// Vertical displacement \[m\] of the body point at (x, z) \[m\] (in the plane of S) for
/// coordinates `q`.
///
/// Small angle: `y + x θ − z φ`; exact: `y + x sin θ − z cos θ sin φ`, the y component of
/// `R_z(θ) R_x(φ) (x, 0, z)ᵀ` plus y.
#[must_use]
pub fn vertical_displacement<D: Scalar>(
    q: &Coordinates<D>,
    x: f64,
    z: f64,
    rotation: Rotation,
) -> D {
    match rotation {
        Rotation::SmallAngle => q.y + q.theta * x - q.phi * z,
        Rotation::Exact => q.y + q.theta.sin() * x - q.theta.cos() * q.phi.sin() * z,
    }
}

/// Vertical velocity \[m/s\] of the body point at (x, z) for coordinates `q` and rates `q_dot`:
/// the time derivative of [`vertical_displacement`].
///
/// Small angle: `y' + x θ' − z φ'` (independent of `q`); exact:
/// `y' + x cos θ θ' + z sin θ sin φ θ' − z cos θ cos φ φ'`.
#[must_use]
pub fn vertical_velocity<D: Scalar>(
    q: &Coordinates<D>,
    q_dot: &Coordinates<D>,
    x: f64,
    z: f64,
    rotation: Rotation,
) -> D {
    match rotation {
        Rotation::SmallAngle => q_dot.y + q_dot.theta * x - q_dot.phi * z,
        Rotation::Exact => {
            let (s_t, c_t) = q.theta.sin_cos();
            let (s_p, c_p) = q.phi.sin_cos();
            q_dot.y + c_t * q_dot.theta * x + s_t * s_p * q_dot.theta * z
                - c_t * c_p * q_dot.phi * z
        }
    }
}

/// Position \[m\] of the body point r = (x, y, z) (body axes, from S) in the frame that
/// follows the basic motion: `(0, y, 0) + R_z(θ) R_x(φ) r` (exact rotation).
#[must_use]
pub fn point_position<D: Scalar>(q: &Coordinates<D>, r: [f64; 3]) -> [D; 3] {
    let (s_t, c_t) = q.theta.sin_cos();
    let (s_p, c_p) = q.phi.sin_cos();
    // R_x(φ) r
    let (rx, ry, rz) = (r[0], s_p * (-r[2]) + c_p * r[1], s_p * r[1] + c_p * r[2]);
    [c_t * rx - s_t * ry, q.y + s_t * rx + c_t * ry, rz]
}

/// Small-angle velocity \[m/s\] of the body point r = (x, y, z) from S for rates q':
/// `(−θ' y, y' + θ' x − φ' z, φ' y)` (CONVENTIONS.md, actuator tower).
#[must_use]
pub fn point_velocity<D: Scalar>(q_dot: &Coordinates<D>, r: [f64; 3]) -> [D; 3] {
    [
        q_dot.theta * (-r[1]),
        q_dot.y + q_dot.theta * r[0] - q_dot.phi * r[2],
        q_dot.phi * r[1],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use num_dual::Dual64;

    #[test]
    fn exact_reduces_to_small_angle_to_second_order() {
        let q = Coordinates::new(0.01, 1e-4, -2e-4);
        let a = vertical_displacement(&q, 0.75, 0.5, Rotation::SmallAngle);
        let b = vertical_displacement(&q, 0.75, 0.5, Rotation::Exact);
        assert_relative_eq!(a, b, epsilon = 1e-7);
    }

    #[test]
    fn exact_displacement_is_the_y_row_of_the_rotation() {
        let q = Coordinates::new(0.02, 0.3, -0.2);
        let p = point_position(&q, [0.75, 0.0, 0.5]);
        assert_relative_eq!(
            p[1],
            vertical_displacement(&q, 0.75, 0.5, Rotation::Exact),
            epsilon = 1e-15
        );
        // A rotation keeps lengths.
        let p = point_position(&Coordinates::new(0.0, 0.3, -0.2), [0.7, 0.2, 0.5]);
        let len2 = p.iter().map(|v| v * v).sum::<f64>();
        assert_relative_eq!(len2, 0.49 + 0.04 + 0.25, epsilon = 1e-14);
    }

    #[test]
    fn exact_velocity_is_the_time_derivative_of_the_displacement() {
        // q(t) = q0 + t q', differentiated along t with a dual number.
        let (q0, rate) = ([0.01, 0.4, -0.3], [0.2, -0.7, 1.1]);
        let t = Dual64::new(0.0, 1.0);
        let q = Coordinates::from_array([0, 1, 2].map(|i| t * rate[i] + q0[i]));
        let d = vertical_displacement(&q, 0.6, -0.4, Rotation::Exact);
        let v = vertical_velocity(
            &Coordinates::from_array(q0),
            &Coordinates::from_array(rate),
            0.6,
            -0.4,
            Rotation::Exact,
        );
        assert_relative_eq!(d.eps, v, epsilon = 1e-15);
    }

    #[test]
    fn small_angle_point_velocity_matches_vertical_velocity() {
        let qd = Coordinates::new(0.3, -0.2, 0.5);
        let v = point_velocity(&qd, [0.75, 0.0, 0.5]);
        let q0 = Coordinates::new(0.0, 0.0, 0.0);
        assert_relative_eq!(
            v[1],
            vertical_velocity(&q0, &qd, 0.75, 0.5, Rotation::SmallAngle)
        );
        assert_relative_eq!(v[0], 0.0);
    }
}
