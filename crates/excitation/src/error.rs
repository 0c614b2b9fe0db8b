//! Errors of the excitation models.

/// Why an excitation model cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExcitationError {
    /// A parameter is NaN or infinite.
    #[error("suspension {suspension}: `{key}` must be finite, got {value}")]
    NotFinite {
        /// 1-based suspension index.
        suspension: usize,
        /// The parameter's key.
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A harmonic input's circular frequency is negative.
    #[error("suspension {suspension}: `omega` must be >= 0, got {value} rad/s")]
    NegativeFrequency {
        /// 1-based suspension index.
        suspension: usize,
        /// The offending value.
        value: f64,
    },
}
