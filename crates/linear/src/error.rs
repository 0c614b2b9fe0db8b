//! Errors of the linear system's checks.

/// Why a set of matrices is not a valid linear system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinearError {
    /// A matrix has the wrong shape.
    #[error("{matrix} must be {expected_rows} x {expected_cols}, got {rows} x {cols}")]
    Shape {
        /// Which matrix.
        matrix: &'static str,
        /// Rows it must have.
        expected_rows: usize,
        /// Columns it must have.
        expected_cols: usize,
        /// Rows it has.
        rows: usize,
        /// Columns it has.
        cols: usize,
    },
    /// A matrix entry is NaN or infinite.
    #[error("{matrix}[{row}, {col}] must be finite, got {value}", value = roverdyn_num::num(.value))]
    NotFinite {
        /// Which matrix.
        matrix: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// A matrix that must be symmetric is not.
    #[error(
        "{matrix} is not symmetric: entries ({row}, {col}) and ({col}, {row}) differ by {difference:e}, more than {tolerance:e}"
    )]
    NotSymmetric {
        /// Which matrix.
        matrix: &'static str,
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
        /// |A_ij − A_ji|.
        difference: f64,
        /// The allowed difference.
        tolerance: f64,
    },
    /// The mass or stiffness matrix is not positive definite.
    #[error("{matrix} matrix is not positive definite: smallest eigenvalue {min_eigenvalue:e}")]
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// The damping matrix has a negative eigenvalue (it would feed energy in).
    #[error("damping matrix is not positive semidefinite: smallest eigenvalue {min_eigenvalue:e}")]
    DampingNotSemidefinite {
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
}
