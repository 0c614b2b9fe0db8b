//! Generalized coordinates q = (y, θ, φ) and the scalar type the kinematics is written over.

use num_dual::DualNum;

/// A scalar the kinematics and energies can be evaluated in: `f64`, or a dual number for
/// exact derivatives.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// Names of the generalized coordinates, in their order.
pub const DOF_NAMES: [&str; 3] = ["y", "theta", "phi"];

/// Generalized coordinates (or their rates) of the platform, CONVENTIONS.md order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates<D> {
    /// Bounce: vertical displacement of S \[m\] (or its rate, m/s), + up.
    pub y: D,
    /// Pitch about z \[rad\] (or rad/s), + raises the front.
    pub theta: D,
    /// Roll about x \[rad\] (or rad/s), + lowers the right side.
    pub phi: D,
}

impl<D> Coordinates<D> {
    /// Coordinates from bounce, pitch and roll.
    pub const fn new(y: D, theta: D, phi: D) -> Self {
        Self { y, theta, phi }
    }
}

impl<D: Copy> Coordinates<D> {
    /// As an array `[y, θ, φ]`.
    #[must_use]
    pub fn to_array(&self) -> [D; 3] {
        [self.y, self.theta, self.phi]
    }

    /// From an array `[y, θ, φ]`.
    #[must_use]
    pub fn from_array([y, theta, phi]: [D; 3]) -> Self {
        Self { y, theta, phi }
    }
}
