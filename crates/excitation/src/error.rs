//! Errors of the excitation models.

use std::path::PathBuf;

/// Why an excitation model cannot be built or used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExcitationError {
    /// A per-suspension parameter is NaN or infinite.
    #[error("suspension {suspension}: `{key}` must be finite, got {value}", value = roverdyn_num::num(.value))]
    NotFinite {
        /// 1-based suspension index.
        suspension: usize,
        /// The parameter's key.
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A harmonic input's circular frequency is negative.
    #[error("suspension {suspension}: `omega` must be >= 0, got {value} rad/s", value = roverdyn_num::num(.value))]
    NegativeFrequency {
        /// 1-based suspension index.
        suspension: usize,
        /// The offending value.
        value: f64,
    },
    /// A road parameter is out of its range.
    #[error("`{key}` must be {requirement}, got {value}", value = roverdyn_num::num(.value))]
    OutOfRange {
        /// The parameter's key.
        key: &'static str,
        /// What it must be, e.g. "> 0 m".
        requirement: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An ISO 8608 class letter outside A–H.
    #[error("`class` must be one of A, B, C, D, E, F, G, H, got {0:?}")]
    UnknownClass(String),
    /// A measured-profile CSV file is malformed.
    #[error("{}: line {line}: {reason}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A measured profile does not cover the ground the suspensions travel over.
    #[error(
        "the road profile covers {start} m to {end} m, but the run reads it from {needed_start} m to {needed_end} m", start = roverdyn_num::num(.start), end = roverdyn_num::num(.end), needed_start = roverdyn_num::num(.needed_start), needed_end = roverdyn_num::num(.needed_end)
    )]
    ProfileTooShort {
        /// First distance of the profile.
        start: f64,
        /// Last distance of the profile.
        end: f64,
        /// First distance the run needs.
        needed_start: f64,
        /// Last distance the run needs.
        needed_end: f64,
    },
    /// A measured profile given as data is not usable.
    #[error("road profile: {reason}")]
    Profile {
        /// What is wrong, with the point and values.
        reason: String,
    },
    /// A point of a driving manoeuvre's speed or curvature profile is not usable.
    #[error("`{key}` point {point}: {requirement}, got {value}", value = roverdyn_num::num(.value))]
    ManoeuvrePoint {
        /// The list: `speed` (t, v) or `curvature` (s, κ).
        key: &'static str,
        /// 1-based point.
        point: usize,
        /// What it must be.
        requirement: &'static str,
        /// The offending number.
        value: f64,
    },
    /// A driving manoeuvre without a speed point.
    #[error("`speed` needs at least one (t, v) point")]
    NoSpeedPoints,
    /// The inputs of a superposition drive different numbers of suspensions.
    #[error("superposed excitations must drive the same suspensions: {expected} and {got}")]
    SuspensionCount {
        /// The first part's count.
        expected: usize,
        /// The offending part's count.
        got: usize,
    },
}
