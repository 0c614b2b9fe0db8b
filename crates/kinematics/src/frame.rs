//! Body frames: where the points of a body moving in bounce, pitch and roll are, and how fast.

use crate::coordinates::Scalar;

/// How rotations enter the displacement of body points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rotation {
    /// Linearized rotation: point (x, z) moves by y + (x − x₀) θ − (z − z₀) φ (the paper's model).
    #[default]
    SmallAngle,
    /// The exact rotation R = R_z(θ) R_x(φ) of the body about its reference point.
    Exact,
}

/// How far a body's reference point moves horizontally with one of the bodies below it: by
/// −θ_k h forward and φ_k h to the right (h the height of the point above that body's own
/// reference point), θ_k, φ_k that body's pitch and roll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lever {
    /// Index of the carrying body's pitch coordinate.
    pub pitch: usize,
    /// Index of the carrying body's roll coordinate.
    pub roll: usize,
    /// The height h \[m\] of the carried point above the carrying body's reference point.
    pub height: f64,
}

/// The longest chain of carriers a body frame follows (`roverdyn_model::MAX_CARRIER_DEPTH`).
pub const MAX_LEVERS: usize = roverdyn_model::MAX_CARRIER_DEPTH;

/// A rigid body that moves in bounce, pitch and roll (docs/conventions.md, "Several bodies" and
/// "Payload bodies"): the indices of its three coordinates in q, the reference point they refer
/// to (at rest, platform axes from S), and the bodies it rides on horizontally.
///
/// The coordinates are the vertical displacement of the reference point and the absolute pitch
/// and roll of the body (signs as the platform's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrame {
    /// Index of the bounce coordinate (vertical displacement of the reference point).
    pub bounce: usize,
    /// Index of the pitch coordinate (rotation about z).
    pub pitch: usize,
    /// Index of the roll coordinate (rotation about x).
    pub roll: usize,
    /// The reference point (x₀, y₀, z₀) \[m from S\].
    pub origin: [f64; 3],
    /// The horizontal motion of the reference point, one [`Lever`] per body below it (mounts
    /// are rigid in shear, so a base point moves horizontally as a point of its carrier, and
    /// that carrier's base as a point of its own): Δx(B) = −Σ θ_k h_k, Δz(B) = Σ φ_k h_k.
    /// All `None` for the platform, whose reference point S does not move horizontally.
    pub carriers: [Option<Lever>; MAX_LEVERS],
}

impl BodyFrame {
    /// The platform's frame: q = (y, θ, φ) at indices 0, 1, 2, reference point S.
    pub const PLATFORM: Self = Self {
        bounce: 0,
        pitch: 1,
        roll: 2,
        origin: [0.0; 3],
        carriers: [None; MAX_LEVERS],
    };

    /// Vertical displacement \[m\] of the body point at (x, z) \[m from S\] in the plane of the
    /// reference point:
    ///
    /// small angle `y + (x − x₀) θ − (z − z₀) φ`; exact `y + (x − x₀) sin θ − (z − z₀) cos θ sin φ`
    /// (the y component of `R_z(θ) R_x(φ) (x − x₀, 0, z − z₀)ᵀ` plus y).
    #[must_use]
    pub fn vertical_displacement<D: Scalar>(
        &self,
        q: &[D],
        x: f64,
        z: f64,
        rotation: Rotation,
    ) -> D {
        let (y, theta, phi) = (q[self.bounce], q[self.pitch], q[self.roll]);
        let (dx, dz) = (x - self.origin[0], z - self.origin[2]);
        match rotation {
            Rotation::SmallAngle => y + theta * dx - phi * dz,
            Rotation::Exact => y + theta.sin() * dx - theta.cos() * phi.sin() * dz,
        }
    }

    /// Vertical velocity \[m/s\] of the body point at (x, z): the time derivative of
    /// [`BodyFrame::vertical_displacement`].
    ///
    /// Small angle: `y' + (x − x₀) θ' − (z − z₀) φ'` (independent of q); exact:
    /// `y' + (x − x₀) cos θ θ' + (z − z₀) sin θ sin φ θ' − (z − z₀) cos θ cos φ φ'`.
    #[must_use]
    pub fn vertical_velocity<D: Scalar>(
        &self,
        q: &[D],
        q_dot: &[D],
        x: f64,
        z: f64,
        rotation: Rotation,
    ) -> D {
        let (y, theta, phi) = (q_dot[self.bounce], q_dot[self.pitch], q_dot[self.roll]);
        let (dx, dz) = (x - self.origin[0], z - self.origin[2]);
        match rotation {
            Rotation::SmallAngle => y + theta * dx - phi * dz,
            Rotation::Exact => {
                let (s_t, c_t) = q[self.pitch].sin_cos();
                let (s_p, c_p) = q[self.roll].sin_cos();
                y + c_t * theta * dx + s_t * s_p * theta * dz - c_t * c_p * phi * dz
            }
        }
    }

    /// Small-angle velocity \[m/s\] of the body point r = (x, y, z) \[m from S\] for rates q':
    ///
    /// `(−θ' d_y − Σ θ_k' h_k,  y' + θ' d_x − φ' d_z,  φ' d_y + Σ φ_k' h_k)`, d = r − origin,
    ///
    /// where θ_k, φ_k are the rotations of the bodies below (the reference point moves
    /// horizontally with each at its lever h_k, [`BodyFrame::carriers`]). For the platform (origin S, no carrier) this is
    /// `(−θ' y, y' + θ' x − φ' z, φ' y)`; for the tower's centre of mass it is docs/conventions.md's
    /// `v_G = (−y_b θ' − d_y θ_w', y_w' + d_x θ_w' − d_z φ_w', y_b φ' + d_y φ_w')`.
    #[must_use]
    pub fn point_velocity<D: Scalar>(&self, q_dot: &[D], r: [f64; 3]) -> [D; 3] {
        let d = [
            r[0] - self.origin[0],
            r[1] - self.origin[1],
            r[2] - self.origin[2],
        ];
        let (y, theta, phi) = (q_dot[self.bounce], q_dot[self.pitch], q_dot[self.roll]);
        let mut v = [theta * (-d[1]), y + theta * d[0] - phi * d[2], phi * d[1]];
        for lever in self.carriers.iter().flatten() {
            v[0] -= q_dot[lever.pitch] * lever.height;
            v[2] += q_dot[lever.roll] * lever.height;
        }
        v
    }

    /// Whether [`BodyFrame::angular_velocity`] depends on the pitch θ itself (it does not: the
    /// body-axis angular velocity of R_z(θ) R_x(φ) depends on φ only). Derivations may skip
    /// derivatives in θ when this is `false`; a unit test checks it against the function.
    pub const ANGULAR_VELOCITY_READS_PITCH: bool = false;

    /// Angular velocity \[rad/s\] in the body's own axes for the exact orientation
    /// R = R_z(θ) R_x(φ): `(φ', θ' sin φ, θ' cos φ)`; to first order `(φ', 0, θ')`.
    #[must_use]
    pub fn angular_velocity<D: Scalar>(&self, q: &[D], q_dot: &[D]) -> [D; 3] {
        let (s_p, c_p) = q[self.roll].sin_cos();
        let theta = q_dot[self.pitch];
        [q_dot[self.roll], theta * s_p, theta * c_p]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use num_dual::Dual64;

    const TOWER: BodyFrame = BodyFrame {
        bounce: 3,
        pitch: 4,
        roll: 5,
        origin: [0.05, 0.12, -0.02],
        carriers: {
            let mut c = [None; MAX_LEVERS];
            c[0] = Some(Lever {
                pitch: 1,
                roll: 2,
                height: 0.12,
            });
            c
        },
    };

    #[test]
    fn exact_reduces_to_small_angle_to_second_order() {
        let q = [0.01, 1e-4, -2e-4];
        let f = BodyFrame::PLATFORM;
        let a = f.vertical_displacement(&q, 0.75, 0.5, Rotation::SmallAngle);
        let b = f.vertical_displacement(&q, 0.75, 0.5, Rotation::Exact);
        assert_relative_eq!(a, b, epsilon = 1e-7);
    }

    #[test]
    fn exact_velocity_is_the_time_derivative_of_the_displacement() {
        // q(t) = q0 + t q', differentiated along t with a dual number.
        let q0 = [0.0, 0.0, 0.0, 0.01, 0.4, -0.3];
        let rate = [0.0, 0.0, 0.0, 0.2, -0.7, 1.1];
        let t = Dual64::new(0.0, 1.0);
        let q: Vec<Dual64> = (0..6).map(|i| t * rate[i] + q0[i]).collect();
        let d = TOWER.vertical_displacement(&q, 0.6, -0.4, Rotation::Exact);
        let v = TOWER.vertical_velocity(&q0, &rate, 0.6, -0.4, Rotation::Exact);
        assert_relative_eq!(d.eps, v, epsilon = 1e-15);
    }

    #[test]
    fn platform_point_velocity_is_the_rigid_body_rule() {
        let qd = [0.3, -0.2, 0.5];
        let v = BodyFrame::PLATFORM.point_velocity(&qd, [0.75, 0.1, 0.5]);
        assert_relative_eq!(v[0], 0.02);
        assert_relative_eq!(v[1], 0.3 - 0.2 * 0.75 - 0.5 * 0.5);
        assert_relative_eq!(v[2], 0.05);
        let vy =
            BodyFrame::PLATFORM.vertical_velocity(&[0.0; 3], &qd, 0.75, 0.5, Rotation::SmallAngle);
        assert_relative_eq!(v[1], vy);
    }

    #[test]
    fn tower_centre_of_mass_velocity_follows_conventions() {
        // v_G = (−y_b θ' − d_y θ_w', y_w' + d_x θ_w' − d_z φ_w', y_b φ' + d_y φ_w').
        let qd = [0.1, 0.2, -0.3, 0.4, -0.5, 0.6];
        let g = [0.06, 0.45, 0.01];
        let (yb, d) = (0.12, [0.01, 0.33, 0.03]);
        let v = TOWER.point_velocity(&qd, g);
        assert_relative_eq!(v[0], -yb * 0.2 - d[1] * -0.5, epsilon = 1e-15);
        assert_relative_eq!(v[1], 0.4 + d[0] * -0.5 - d[2] * 0.6, epsilon = 1e-15);
        assert_relative_eq!(v[2], yb * -0.3 + d[1] * 0.6, epsilon = 1e-15);
    }

    #[test]
    fn angular_velocity_reads_the_pitch_only_if_it_says_so() {
        let t = Dual64::new(0.3, 1.0);
        let q = [Dual64::from(0.0), t, Dual64::from(-0.2)];
        let rates = [Dual64::from(0.1), Dual64::from(0.7), Dual64::from(1.1)];
        let w = BodyFrame::PLATFORM.angular_velocity(&q, &rates);
        let reads = w.iter().any(|c| c.eps.abs() > 0.0);
        assert_eq!(reads, BodyFrame::ANGULAR_VELOCITY_READS_PITCH);
    }

    #[test]
    fn angular_velocity_is_the_derivative_of_the_rotation() {
        // R = R_z(θ) R_x(φ): Ω (body axes) = Rᵀ Ṙ; check the first-order form and a rotation's norm.
        let q = [0.0, 0.3, -0.2];
        let qd = [0.0, 0.7, 1.1];
        let w = BodyFrame::PLATFORM.angular_velocity(&q, &qd);
        let norm2 = w.iter().map(|v| v * v).sum::<f64>();
        assert_relative_eq!(norm2, 0.49 + 1.21, epsilon = 1e-14);
        let w0 = BodyFrame::PLATFORM.angular_velocity(&[0.0; 3], &qd);
        assert_relative_eq!(w0[1], 0.0);
        assert_relative_eq!(w0[2], 0.7);
    }
}
