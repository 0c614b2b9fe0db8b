//! Errors of the design algorithms.

use roverdyn_model::{ModelError, Param};

/// Everything that can go wrong in a design algorithm; messages name the parameter, the value
/// or the grid point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// The model (or a changed copy of it) is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The model's equations failed their checks (an ill-conditioned model).
    #[error("{0}")]
    Equations(String),
    /// The model's analysis failed.
    #[error("{0}")]
    Analysis(String),
    /// Two natural frequencies coincide, where a derivative is not defined.
    #[error("repeated natural frequency {omega} rad/s: its sensitivities are not defined", omega = roverdyn_num::num(.omega))]
    RepeatedFrequency {
        /// The repeated frequency \[rad/s\].
        omega: f64,
    },
    /// A parameter's neighbourhood (for a central difference) is not a valid model.
    #[error("{key}: moved to {value}: {reason}", value = roverdyn_num::num(.value))]
    Neighbourhood {
        /// The parameter's key path.
        key: String,
        /// The value it was moved to.
        value: f64,
        /// Why the moved model fails.
        reason: String,
    },
    /// A request's value is out of its range; `what` names it (`class`, `speed`,
    /// `correlation`, `point`), as the request's field does.
    #[error("{what}: {reason}")]
    Request {
        /// Which value.
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A body name that names no rigid body of the model.
    #[error("the model has no body `{name}` (its bodies are {known})")]
    NoSuchBody {
        /// The name given.
        name: String,
        /// The model's rigid bodies.
        known: String,
    },
    /// The analysis failed at a point of a modal map.
    #[error("at azimuth {azimuth} deg, elevation {elevation} deg: {message}", azimuth = roverdyn_num::num(.azimuth), elevation = roverdyn_num::num(.elevation))]
    GridPoint {
        /// ψ \[deg\].
        azimuth: f64,
        /// ϑ \[deg\].
        elevation: f64,
        /// Why.
        message: String,
    },
    /// A design limit out of its range; `key` names it as a limits file does
    /// (`ride.speed`, `band 2`, `tower_envelope.step_deg`).
    #[error("{key}: {reason}")]
    Limit {
        /// The limit's key path.
        key: String,
        /// What is wrong with it, with the numbers.
        reason: String,
    },
    /// A check whose value is not finite: the model is too ill-conditioned to judge.
    #[error("check `{check}` gave a non-finite value ({value}); the model is too ill-conditioned")]
    NotFiniteCheck {
        /// The check's name.
        check: String,
        /// Its value.
        value: f64,
    },
    /// The search of a tune failed.
    #[error("tune: {0}")]
    Search(String),
    /// A free group of a tune is not usable; `group` counts from 1.
    #[error("free {group}: {reason}")]
    Free {
        /// Which group (1-based).
        group: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A sweep without axes.
    #[error("a sweep needs at least one axis")]
    NoAxes,
    /// A Sobol design over more axes than the sequence has dimensions.
    #[error("a sobol design has at most {max} axes, got {axes}")]
    SobolAxes {
        /// The axes given.
        axes: usize,
        /// The most the sequence has ([`crate::sweep::SOBOL_AXES`]).
        max: usize,
    },
    /// A sweep's axis that sets no parameter.
    #[error("axis {} sets no parameter", .axis + 1)]
    NoParameters {
        /// The axis (0-based).
        axis: usize,
    },
    /// A sweep's axis without values, or with a value that is not finite.
    #[error("axis {}: {}", .axis + 1, match .value { Some(v) => format!("value {} is not finite", roverdyn_num::num(v)), None => "no values".to_string() })]
    AxisValues {
        /// The axis (0-based).
        axis: usize,
        /// The value that is not finite; `None` for no values at all.
        value: Option<f64>,
    },
    /// A parameter set by two axes of a sweep (or twice by one).
    #[error("axis {}: `{param}` is also set by axis {}", .axis + 1, .other + 1)]
    RepeatedParameter {
        /// The parameter.
        param: Param,
        /// The axis that sets it again (0-based).
        axis: usize,
        /// The axis that sets it first (0-based; `axis` itself when it lists it twice).
        other: usize,
    },
    /// A design of more variants than a sweep takes.
    #[error("the design has more than {max} variants")]
    TooManyVariants {
        /// The most ([`crate::sweep::MAX_VARIANTS`]).
        max: u64,
    },
    /// A drawn design (Latin hypercube, Sobol) of 0 points.
    #[error("a drawn design needs at least 1 sample")]
    NoSamples,
    /// A variant index beyond the design.
    #[error("variant {index} is not in the design of {variants} variants")]
    NoSuchVariant {
        /// The index asked for.
        index: u64,
        /// The design's number of variants.
        variants: u64,
    },
    /// A variant's values that do not match the sweep's axes.
    #[error("{values} values for {axes} axes")]
    ValueCount {
        /// The sweep's axes.
        axes: usize,
        /// The values given.
        values: usize,
    },
}
