//! # roverdyn-kinematics
//!
//! Kinematic relationships of the platform model (paper §3, items 2.1.1–2.1.5, and
//! docs/conventions.md "Several bodies"): the generalized coordinates of every body in their fixed
//! order ([`Layout`]), where body points are and how fast they move ([`BodyFrame`]), and the
//! deflection of every element ([`Element`]): the one place each of these formulas is written.
//!
//! Frame and signs (docs/conventions.md): x forward, y up, z to the right; θ pitch about z
//! (positive raises the front), φ roll about x (positive lowers the right side). Each body
//! moves in bounce, pitch and roll about its reference point (the platform about S, the
//! tower about its base point B), or only vertically (an unsprung wheel).
//!
//! - small-angle vertical displacement of the point (x, z) of a body with reference point
//!   (x₀, z₀): `y + (x − x₀) θ − (z − z₀) φ`; exact rotation R = R_z(θ) R_x(φ):
//!   `y + (x − x₀) sin θ − (z − z₀) cos θ sin φ`;
//! - suspension on the road `δ_i = y + x_i θ − z_i φ − u_i`; on a wheel `δ_s = (y + x_i θ − z_i φ) − y_u`
//!   and tire `δ_t = y_u − u_i`; tower mount
//!   `δ_j = [y_w + (x_j − x_b) θ_w − (z_j − z_b) φ_w] − [y + x_j θ − z_j φ]`.
//!
//! Every function is generic over the scalar `D` (`f64` or a `num-dual` number), so that the
//! Lagrange crate can differentiate the energies through these very expressions.
//!
//! ```
//! use roverdyn_kinematics::{Layout, Rotation};
//! let layout = Layout::of(&roverdyn_model::Platform::paper());
//! let q = [0.01_f64, 0.02, -0.01];
//! let delta: f64 = layout.elements()[0].deflection(&q, &[0.0; 6], Rotation::SmallAngle);
//! assert!((delta - (0.01 + 0.75 * 0.02 + 0.5 * 0.01)).abs() < 1e-15);
//! ```
#![deny(missing_docs)]

mod coordinates;
mod elements;
mod frame;
mod layout;

pub use coordinates::{Coordinate, DOF_NAMES, Quantity, Scalar, TOWER_DOF_NAMES};
pub use elements::{Attachment, Element, ElementKind};
pub use frame::{BodyFrame, Lever, MAX_LEVERS, Rotation};
pub use layout::{BodyKind, Layout, LayoutBody, Motion};

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use roverdyn_model::Platform;

    #[test]
    fn deflection_signs_follow_conventions() {
        let layout = Layout::of(&Platform::paper());
        let s1 = &layout.elements()[0]; // front right: x = 0.75, z = 0.5
        let none = [0.0; 6];
        // Positive roll lowers the right side: the front-right suspension compresses.
        let r = Rotation::SmallAngle;
        assert_relative_eq!(s1.deflection(&[0.0, 0.0, 0.01], &none, r), -0.005);
        // Positive pitch raises the front.
        assert_relative_eq!(s1.deflection(&[0.0, 0.01, 0.0], &none, r), 0.0075);
        // A road bump under the wheel compresses it.
        let mut bump = none;
        bump[0] = 0.01;
        assert_relative_eq!(s1.deflection(&[0.0; 3], &bump, r), -0.01);
        let mut rate = none;
        rate[0] = 0.3;
        assert_relative_eq!(
            s1.deflection_rate(&[0.0; 3], &[0.1, 0.0, 0.0], &rate, r),
            -0.2
        );
        let (g, road) = s1.gradient(3, 6);
        assert_eq!(road, Some(0));
        assert_relative_eq!(g.as_slice(), [1.0, 0.75, -0.5].as_slice());
        assert_eq!(s1.columns().0, "deflection_1");
    }

    #[test]
    fn static_deflections_of_a_uniform_sag() {
        let layout = Layout::of(&Platform::paper());
        let d = layout.deflections(&[-0.01, 0.0, 0.0]);
        assert_eq!(d.len(), 6);
        assert!(d.iter().all(|&v| (v + 0.01).abs() < 1e-15));
    }
}
