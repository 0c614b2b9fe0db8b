//! Generalized coordinates: their names and kinds, and the scalar type the kinematics is
//! written over.

use num_dual::DualNum;

/// A scalar the kinematics and energies can be evaluated in: `f64`, or a dual number for
/// exact derivatives.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// Names of the platform's own coordinates, always the first three (docs/conventions.md):
/// bounce `y`, pitch `theta`, roll `phi`.
pub const DOF_NAMES: [&str; 3] = ["y", "theta", "phi"];

/// Names of the tower's coordinates, after the platform's when there is a tower.
pub const TOWER_DOF_NAMES: [&str; 3] = ["y_w", "theta_w", "phi_w"];

/// What a generalized coordinate measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A vertical displacement \[m\].
    Length,
    /// A rotation \[rad\].
    Angle,
}

impl Quantity {
    /// The SI unit of the coordinate (`m` or `rad`).
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Length => "m",
            Self::Angle => "rad",
        }
    }

    /// The SI unit of its rate (`m/s` or `rad/s`).
    #[must_use]
    pub fn rate_unit(self) -> &'static str {
        match self {
            Self::Length => "m/s",
            Self::Angle => "rad/s",
        }
    }
}

/// One generalized coordinate: the name that travels with it to JSON, CSV and plots, and its
/// kind.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Coordinate {
    /// `y`, `theta`, `phi`, `y_w`, `theta_w`, `phi_w` or `wheel_<label>`.
    pub name: String,
    /// What it measures.
    pub quantity: Quantity,
}
