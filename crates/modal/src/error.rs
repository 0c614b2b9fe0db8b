//! Errors of the modal analysis.

/// Why a modal analysis could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModalError {
    /// A matrix polynomial or a scalar polynomial that cannot be set up.
    #[error("{reason}")]
    BadPolynomial {
        /// What is wrong, with the sizes or values.
        reason: String,
    },
    /// An iterative solver did not reach its tolerance.
    #[error(
        "{solver} did not converge in {iterations} iterations (last relative correction {last_correction:e})"
    )]
    NoConvergence {
        /// Which solver.
        solver: &'static str,
        /// Iterations spent.
        iterations: usize,
        /// The last relative change of the iterate.
        last_correction: f64,
    },
    /// The eigenvalues did not come as complex-conjugate pairs and real values.
    #[error(
        "{route}: eigenvalues are not closed under conjugation ({upper} above the real axis, {lower} below)"
    )]
    UnpairedEigenvalues {
        /// Which route.
        route: &'static str,
        /// How many eigenvalues have Im s > 0.
        upper: usize,
        /// How many have Im s < 0.
        lower: usize,
    },
    /// A matrix of an unchecked fixed-size system ([`crate::System3`]) is not positive definite.
    #[error("fixed-size system: {matrix} matrix is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
    },
    /// An undamped eigenvalue ω² came out non-positive or complex (K or M not definite).
    #[error("{route}: eigenvalue omega^2 = {value:e} rad^2/s^2 is not positive")]
    NonPositiveEigenvalue {
        /// Which route.
        route: &'static str,
        /// The offending ω².
        value: f64,
    },
    /// An undamped eigenvalue ω² came out non-positive because M or K is too badly scaled for
    /// double precision: its diagonal entries span more than 1e15 (e.g. a 1e-300 kg body beside
    /// inertias of tens of kg m²), so rounding swamps the smallest.
    #[error(
        "{route}: eigenvalue omega^2 = {value:e} rad^2/s^2 is not positive: the {matrix} matrix \
         is too badly scaled for double precision (its diagonal spans {smallest:e} to {largest:e})"
    )]
    IllConditioned {
        /// Which route.
        route: &'static str,
        /// The offending ω².
        value: f64,
        /// `"mass"` or `"stiffness"`.
        matrix: &'static str,
        /// The smallest and largest magnitudes on its diagonal (SI units of each coordinate).
        smallest: f64,
        /// See `smallest`.
        largest: f64,
    },
    /// An added matrix does not have the system's size.
    #[error("the {matrix} matrix must be {expected} x {expected}, got {rows} x {cols}")]
    Shape {
        /// Which matrix.
        matrix: &'static str,
        /// The system's DOF count n.
        expected: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// The eigenvalues do not reproduce the trace and determinant of their matrix: rounding
    /// has taken the digits of some of them.
    #[error(
        "{route}: the eigenvalues fail the Vieta check (sum off by {trace_error:e} of their magnitudes, log of the product off by {det_error:e}); the eigenvalues span more than double precision resolves (a mass or stiffness far out of scale, or added terms far larger than K)"
    )]
    Inaccurate {
        /// Which route.
        route: &'static str,
        /// |Σ s + tr C̃| / Σ |s|.
        trace_error: f64,
        /// |Σ ln|s| − ln|det K̃||.
        det_error: f64,
    },
}

/// The error for a non-positive undamped eigenvalue `value` of `route`: [`ModalError::IllConditioned`]
/// naming M or K when one of their diagonals spans more than 1e15 (the likely cause), else
/// [`ModalError::NonPositiveEigenvalue`]. The diagonals are given as iterators of entries.
pub(crate) fn non_positive_eigenvalue(
    route: &'static str,
    value: f64,
    mass: impl Iterator<Item = f64>,
    stiffness: impl Iterator<Item = f64>,
) -> ModalError {
    let span = |d: &mut dyn Iterator<Item = f64>| {
        d.map(f64::abs)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let mut mass = mass;
    let mut stiffness = stiffness;
    for (matrix, (smallest, largest)) in [
        ("mass", span(&mut mass)),
        ("stiffness", span(&mut stiffness)),
    ] {
        if largest > 1e15 * smallest {
            return ModalError::IllConditioned {
                route,
                value,
                matrix,
                smallest,
                largest,
            };
        }
    }
    ModalError::NonPositiveEigenvalue { route, value }
}
