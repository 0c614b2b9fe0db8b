//! The full modal analysis of a linear system: static equilibrium, analysis I and II.

use nalgebra::{Complex, DMatrix, DVector};
use roverdyn_linear::LinearSystem;

use crate::damped::{DampedMode, damped_modes_eigen, damped_modes_polynomial};
use crate::error::ModalError;
use crate::undamped::{ModalBasis, UndampedMode, undamped_modes_eigen, undamped_modes_polynomial};

/// Default of [`ModalOptions::critical_tolerance`].
pub const DEFAULT_CRITICAL_TOLERANCE: f64 = 1e-6;
/// Default of [`ModalOptions::normalization_tolerance`].
pub const DEFAULT_NORMALIZATION_TOLERANCE: f64 = 1e-9;

/// Which solver each analysis uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Route {
    /// Symmetric generalized eigenproblem (I) and state-space Schur eigenvalues (II).
    #[default]
    Eigen,
    /// Roots of the characteristic polynomials (the paper's route).
    Polynomial,
    /// Symmetric eigen for analysis I, then analysis II refined from the undamped modes
    /// ([`crate::damped_modes_newton`]); the Schur route when that declines. Fast for lightly
    /// damped systems of several DOF.
    Newton,
}

/// Tolerances and the route of a modal analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalOptions {
    /// Relative tolerance τ under which an eigenvalue counts as real (|Im s| ≤ τ|s|) and two
    /// real eigenvalues as one double root (critical damping). Default 1e-6.
    pub critical_tolerance: f64,
    /// A shape is scaled by its bounce component when that exceeds this fraction of the
    /// largest component, else by the largest component ("max"). Default 1e-9.
    pub normalization_tolerance: f64,
    /// The solvers. Default [`Route::Eigen`].
    pub route: Route,
}

impl Default for ModalOptions {
    fn default() -> Self {
        Self {
            critical_tolerance: DEFAULT_CRITICAL_TOLERANCE,
            normalization_tolerance: DEFAULT_NORMALIZATION_TOLERANCE,
            route: Route::Eigen,
        }
    }
}

/// Results of the whole analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAnalysis {
    /// Static equilibrium q_st (paper eq. 6) \[m, rad, rad\].
    pub static_equilibrium: DVector<f64>,
    /// Analysis I, modes in ascending frequency.
    pub undamped: Vec<UndampedMode>,
    /// Analysis II, one entry per conjugate pair or real eigenvalue, ascending ω_n.
    pub damped: Vec<DampedMode>,
}

impl ModalAnalysis {
    /// Static equilibrium, analysis I and analysis II of `system`.
    ///
    /// # Errors
    /// Any [`ModalError`] of the chosen route.
    pub fn of(system: &LinearSystem, options: &ModalOptions) -> Result<Self, ModalError> {
        let (undamped, damped) = match options.route {
            Route::Eigen => (
                undamped_modes_eigen(system, options)?,
                damped_modes_eigen(system, options)?,
            ),
            Route::Polynomial => (
                undamped_modes_polynomial(system, options)?,
                damped_modes_polynomial(system, options)?,
            ),
            Route::Newton => {
                // One undamped basis for both analyses.
                let basis = ModalBasis::of(system)?;
                let undamped = crate::undamped::modes_from_basis(&basis, options);
                let damped = match crate::newton::damped_modes_from_basis(system, &basis, options) {
                    Some(modes) => modes,
                    None => damped_modes_eigen(system, options)?,
                };
                (undamped, damped)
            }
        };
        Ok(Self {
            static_equilibrium: system.static_equilibrium(),
            undamped,
            damped,
        })
    }
}

/// The frequencies alone: ω of analysis I and the eigenvalues of analysis II, without shapes or
/// the static equilibrium — what a sweep or a map over many variants needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Undamped ω_j \[rad/s\], ascending.
    pub omega: Vec<f64>,
    /// One eigenvalue s \[1/s\] per conjugate pair (Im s > 0) or real eigenvalue, in the order
    /// of [`ModalAnalysis::damped`] (ascending |s|).
    pub eigenvalues: Vec<Complex<f64>>,
}

impl Spectrum {
    /// The spectrum of `system` by `options.route` (for [`Route::Newton`] without computing
    /// any shape; the other routes through [`ModalAnalysis::of`]).
    ///
    /// # Errors
    /// As [`ModalAnalysis::of`].
    pub fn of(system: &LinearSystem, options: &ModalOptions) -> Result<Self, ModalError> {
        if options.route != Route::Newton {
            let a = ModalAnalysis::of(system, options)?;
            return Ok(Self {
                omega: a.undamped.iter().map(|m| m.omega).collect(),
                eigenvalues: a.damped.iter().map(|m| m.eigenvalue).collect(),
            });
        }
        let basis = ModalBasis::of(system)?;
        match Self::with_basis(&basis, system.damping(), options) {
            Some(spectrum) => Ok(spectrum),
            None => Ok(Self {
                omega: basis.omega(),
                eigenvalues: damped_modes_eigen(system, options)?
                    .iter()
                    .map(|m| m.eigenvalue)
                    .collect(),
            }),
        }
    }

    /// The Newton route's spectrum from the undamped `basis` of (M, K) and a damping matrix
    /// (n × n, symmetric positive semidefinite: the caller's check): for variants that share
    /// M and K. `None` when the route declines (then build the system and use
    /// [`Spectrum::of`]).
    #[must_use]
    pub fn with_basis(
        basis: &ModalBasis,
        damping: &DMatrix<f64>,
        options: &ModalOptions,
    ) -> Option<Self> {
        let roots =
            crate::newton::damped_roots(damping, basis.phi(), basis.lambda(), options, false)?;
        let mut eigenvalues = roots.values;
        eigenvalues.sort_by(crate::damped::ascending);
        Some(Self {
            omega: basis.omega(),
            eigenvalues,
        })
    }
}
