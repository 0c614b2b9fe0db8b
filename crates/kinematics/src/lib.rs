//! # roverdyn-kinematics
//!
//! Kinematic relationships of the platform (paper §3, items 2.1.1–2.1.5): where body points
//! are for given generalized coordinates q = (y, θ, φ), how far each suspension is deflected
//! and how fast, the static deflections, and the velocities of inertial elements.
//!
//! Frame and signs (CONVENTIONS.md): x forward, y up, z to the right; θ pitch about z
//! (positive raises the front), φ roll about x (positive lowers the right side).
//!
//! - small-angle vertical displacement of body point (x, z): `y + x θ − z φ`;
//! - exact rotation R = R_z(θ) R_x(φ): vertical displacement `y + x sin θ − z cos θ sin φ`;
//! - suspension deflection `δ_i = y + x_i θ − z_i φ − u_i` (compression negative), rate
//!   `δ_i' = y' + x_i θ' − z_i φ' − u_i'`.
//!
//! Every function is generic over the scalar `D` (`f64` or a `num-dual` number), so that the
//! Lagrange crate can differentiate the energies through these very expressions.
//!
//! ```
//! use roverdyn_kinematics::{Coordinates, Rotation, vertical_displacement};
//! let q = Coordinates::new(0.01_f64, 0.02, -0.01);
//! let dy: f64 = vertical_displacement(&q, 0.75, 0.5, Rotation::SmallAngle);
//! assert!((dy - (0.01 + 0.75 * 0.02 + 0.5 * 0.01)).abs() < 1e-15);
//! ```
#![deny(missing_docs)]

mod coordinates;
mod points;
mod suspension;

pub use coordinates::{Coordinates, DOF_NAMES, Scalar};
pub use points::{
    Rotation, point_position, point_velocity, vertical_displacement, vertical_velocity,
};
pub use suspension::{deflection, deflection_rate, static_deflections};
