//! # roverdyn-linear
//!
//! The linear system of the platform,
//!
//! `M q'' + C q' + K q = B_u u + B_v u' + f_g`,
//!
//! as a checked value: [`LinearSystem`] holds M, C, K (symmetric; M and K positive definite,
//! C positive semidefinite), the road input matrices B_u, B_v and the gravity load f_g, all
//! in SI units with q = (y, θ, φ) (docs/conventions.md). It gives the static equilibrium
//! (paper eq. 6, `K q_st = f_g`) and the first-order (state-space) form
//! `x' = A x + B_u' u + B_v' u'`, x = (q, q').
//!
//! A `LinearSystem` is built from a platform through the Lagrange derivation, or directly
//! from matrices (any number of degrees of freedom).
//!
//! ```
//! let system = roverdyn_linear::LinearSystem::from_platform(&roverdyn_model::Platform::paper())?;
//! let q_st = system.static_equilibrium();
//! assert!((q_st[0] + 0.005473059).abs() < 1e-9); // the platform sinks 5.47 mm
//! # Ok::<(), roverdyn_linear::LinearError>(())
//! ```
#![deny(missing_docs)]

mod error;
mod symmetric;
mod system;

pub use error::LinearError;
pub use symmetric::{Eigenpairs, symmetric_eigen};
pub use system::{LinearSystem, SYMMETRY_TOLERANCE, StateSpace};
