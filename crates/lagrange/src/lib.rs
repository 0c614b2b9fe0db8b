//! # roverdyn-lagrange
//!
//! The platform's energies (paper §3, items 2.2–2.4) and the equations of motion derived from
//! them by Lagrange's equations of the second kind:
//!
//! - kinetic energy `T = ½ m y'² + ½ ωᵀ J ω`, ω = (φ', 0, θ'), J_xx = I_x, J_zz = I_z,
//!   J_xz = −p (p the roll–pitch product of inertia);
//! - potential energy `V = Σ ½ k_i δ_i² + m g y` (elastic plus gravity), δ_i the deflection
//!   `y + x_i θ − z_i φ − u_i`;
//! - Rayleigh dissipation `D = Σ ½ c_i δ_i'²`.
//!
//! d/dt ∂T/∂q' − ∂T/∂q + ∂V/∂q + ∂D/∂q' = 0 then gives, about the unloaded configuration,
//!
//! `M q'' + C q' + K q = B_u u + B_v u' + f_g`
//!
//! with `M = ∂²T/∂q'²`, `K = ∂²V/∂q²`, `C = ∂²D/∂q'²`, `B_u = −∂²V/∂q∂u`,
//! `B_v = −∂²D/∂q'∂u'` and `f_g = −∂V/∂q` at rest (so `f_g = (−m g, 0, 0)`).
//! [`derive_equations`] takes these derivatives exactly with hyper-dual numbers through the
//! very kinematics of `roverdyn-kinematics`; nothing is typed in. [`assemble_equations`] is
//! the hand-assembled route of CONVENTIONS.md (`K = Σ k_i g_i g_iᵀ`, `g_i = (1, x_i, −z_i)`),
//! kept only as the independent check the derivation is compared against.
//!
//! ```
//! use roverdyn_lagrange::{DerivationOptions, assemble_equations, derive_equations};
//! let platform = roverdyn_model::Platform::paper();
//! let derived = derive_equations(&platform, &DerivationOptions::default());
//! let assembled = assemble_equations(&platform);
//! assert!((derived.stiffness.clone() - assembled.stiffness).norm() < 1e-9);
//! assert_eq!(derived.stiffness[(0, 0)], 280_000.0);
//! ```
#![deny(missing_docs)]

mod assembled;
mod derive;
mod energy;

pub use assembled::assemble_equations;
pub use derive::{DerivationOptions, EquationsOfMotion, derive_equations};
pub use energy::{dissipation, kinetic_energy, potential_energy, road_generalized_forces};
