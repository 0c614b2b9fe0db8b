//! Suspension deflections and their rates (paper §3, items 2.1.2, 2.1.3 and 2.1.5).

use roverdyn_model::{Platform, Suspension};

use crate::coordinates::{Coordinates, Scalar};
use crate::points::{Rotation, vertical_displacement, vertical_velocity};

/// Deflection δ \[m\] of `suspension` for coordinates `q` and road input `u` \[m\] at its
/// contact point: `δ = (vertical displacement of (x, z)) − u`; negative is compression.
#[must_use]
pub fn deflection<D: Scalar>(
    suspension: &Suspension,
    q: &Coordinates<D>,
    u: D,
    rotation: Rotation,
) -> D {
    vertical_displacement(q, suspension.x(), suspension.z(), rotation) - u
}

/// Deflection rate δ' \[m/s\] of `suspension`: `(vertical velocity of (x, z)) − u'`.
#[must_use]
pub fn deflection_rate<D: Scalar>(
    suspension: &Suspension,
    q: &Coordinates<D>,
    q_dot: &Coordinates<D>,
    u_dot: D,
    rotation: Rotation,
) -> D {
    vertical_velocity(q, q_dot, suspension.x(), suspension.z(), rotation) - u_dot
}

/// Static deflection \[m\] of every suspension at the static equilibrium `q_static` (paper
/// eq. 6, computed by the linear crate), with no road input: δ_st,i = y_st + x_i θ_st − z_i φ_st.
#[must_use]
pub fn static_deflections(platform: &Platform, q_static: &Coordinates<f64>) -> Vec<f64> {
    platform
        .suspensions()
        .iter()
        .map(|s| deflection(s, q_static, 0.0, Rotation::SmallAngle))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn deflection_signs_follow_conventions() {
        let p = Platform::paper();
        let s1 = &p.suspensions()[0]; // front right: x = 0.75, z = 0.5
        // Positive roll lowers the right side: the front-right suspension compresses.
        let q = Coordinates::new(0.0, 0.0, 0.01);
        assert_relative_eq!(deflection(s1, &q, 0.0, Rotation::SmallAngle), -0.005);
        // Positive pitch raises the front.
        let q = Coordinates::new(0.0, 0.01, 0.0);
        assert_relative_eq!(deflection(s1, &q, 0.0, Rotation::SmallAngle), 0.0075);
        // A road bump under the wheel compresses it.
        let q = Coordinates::new(0.0, 0.0, 0.0);
        assert_relative_eq!(deflection(s1, &q, 0.01, Rotation::SmallAngle), -0.01);
        let rate = deflection_rate(
            s1,
            &q,
            &Coordinates::new(0.1, 0.0, 0.0),
            0.3,
            Rotation::SmallAngle,
        );
        assert_relative_eq!(rate, -0.2);
    }

    #[test]
    fn static_deflections_support_the_weight() {
        // Any q gives deflections; at the true equilibrium Σ k δ = −m g (checked in linear).
        let p = Platform::paper();
        let d = static_deflections(&p, &Coordinates::new(-0.01, 0.0, 0.0));
        assert_eq!(d.len(), 6);
        assert!(d.iter().all(|&v| (v + 0.01).abs() < 1e-15));
    }
}
