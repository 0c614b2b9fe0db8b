//! # roverdyn-modal
//!
//! Modal analysis of the platform's linear system (paper §6):
//!
//! - **Analysis I** (conservative, C = 0): natural frequencies ω_0j and mode shapes μ_j from
//!   K μ = ω² M μ, by (a) the symmetric generalized eigenproblem (Cholesky reduction, symmetric
//!   eigen) and (b) the paper's route, the roots of det(K − ω² M) = b0 − b1 ω² + b2 ω⁴ − b3 ω⁶
//!   (eq. 7 with its signs corrected) and the null vectors of K − ω² M (eq. 10).
//! - **Analysis II** (damped): eigenvalues s = −h ± iω* with ω_n = |s|, ζ = h/|s|, their regime
//!   (cases I–III) and complex modes |μ*| e^{i arg μ*} (eqs. 15–17), by (a) the state-space
//!   eigenvalues (Schur) and (b) the roots of det(M s² + C s + K) (eq. 11).
//!
//! Shapes are scaled as the paper does (bounce component 1) unless the bounce component
//! vanishes, then by their largest component ([`Normalization`]). Any number of degrees of
//! freedom; results in SI units (rad/s, 1/s).
//!
//! ```
//! use roverdyn_modal::{ModalAnalysis, ModalOptions};
//! let system = roverdyn_linear::LinearSystem::from_platform(&roverdyn_model::Platform::paper())?;
//! let analysis = ModalAnalysis::of(&system, &ModalOptions::default())?;
//! // The paper's ω03 = 29.809825 rad/s is the lowest mode.
//! assert!((analysis.undamped[0].omega - 29.809825).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod analysis;
mod damped;
mod error;
mod fixed;
mod newton;
mod polynomial;
mod shapes;
mod undamped;

pub use analysis::{
    DEFAULT_CRITICAL_TOLERANCE, DEFAULT_NORMALIZATION_TOLERANCE, ModalAnalysis, ModalOptions,
    Route, Spectrum,
};
pub use damped::{
    DIGITS_TOLERANCE, DampedMode, Regime, VIETA_TOLERANCE, classify, damped_modes_eigen,
    damped_modes_gyroscopic, damped_modes_polynomial,
};
pub use error::ModalError;
pub use fixed::{DampedMode3, DampedModes3, ModalAnalysis3, System3, UndampedMode3};
pub use newton::{damped_modes_newton, newton_steps};
pub use polynomial::{MAX_ROOT_ITERATIONS, MatrixPolynomial, aberth};
pub use shapes::Normalization;
pub use undamped::{ModalBasis, UndampedMode, undamped_modes_eigen, undamped_modes_polynomial};

/// `N` coordinates when `N` > 0 (a compile-time size), else `dynamic`: the size of code
/// compiled once per size (the loops' bounds known) and once for any size.
#[inline(always)]
pub(crate) const fn size<const N: usize>(dynamic: usize) -> usize {
    if N == 0 { dynamic } else { N }
}
