//! # roverdyn-lagrange
//!
//! The energies of the platform model (paper §3, items 2.2–2.4; docs/conventions.md "Several
//! bodies") and the equations of motion derived from them by Lagrange's equations of the
//! second kind, for any number of bodies and elements (coordinates in the order of
//! `roverdyn_kinematics::Layout`):
//!
//! - kinetic energy: platform `½ m y'² + ½ ωᵀ J ω`, ω = (φ', 0, θ'), J_xx = I_x, J_zz = I_z,
//!   J_xz = −p (p the roll–pitch product of inertia); tower `½ m_w |v_G|² + T_rot` with the
//!   point-velocity rule for v_G and T_rot over its two parts at azimuth ψ and elevation ϑ;
//!   wheels `½ m_u y_u'²`;
//! - potential energy `V = Σ ½ k_e δ_e² + Σ m_b g y_b` (elastic over the elements plus gravity
//!   over the bodies), δ_e each element's deflection (`y + x_i θ − z_i φ − u_i` for a
//!   suspension on the road);
//! - Rayleigh dissipation `D = Σ ½ c_e δ_e'²`.
//!
//! d/dt ∂T/∂q' − ∂T/∂q + ∂V/∂q + ∂D/∂q' = 0 then gives, about the unloaded configuration,
//!
//! `M q'' + C q' + K q = B_u u + B_v u' + f_g`
//!
//! with `M = ∂²T/∂q'²`, `K = ∂²V/∂q²`, `C = ∂²D/∂q'²`, `B_u = −∂²V/∂q∂u`,
//! `B_v = −∂²D/∂q'∂u'` and `f_g = −∂V/∂q` at rest (so `f_g = (−m g, 0, 0)` for the bare
//! platform).
//! [`derive_equations`] takes these derivatives exactly with hyper-dual numbers through the
//! very kinematics of `roverdyn-kinematics`; nothing is typed in. [`assemble_equations`] is
//! the hand-assembled route of docs/conventions.md (`K = Σ k_e g_e g_eᵀ`, `g_i = (1, x_i, −z_i)` for
//! a suspension, the tower's mass matrix entry by entry),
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
mod turning;

pub use assembled::assemble_equations;
pub use derive::{DerivationOptions, EquationsOfMotion, derive_equations, derive_mass_matrix};
pub use energy::{
    ManoeuvreLoads, TowerAngles, dissipation, element_dissipation, element_potential,
    kinetic_energy, kinetic_energy_turning, manoeuvre_loads, potential_energy,
    road_generalized_forces, tower_rotational_energy,
};
pub use turning::{SlewState, TimeVaryingTerms, TurningTower};
