//! What can be wrong with a scenario: each message names the file or flag, the key and the
//! value.

use std::path::PathBuf;

/// Where a value came from, as a message names it: a flag (`--amplitude`) or a scenario file's
/// table and key (`run.toml: [excitation] amplitude`).
pub type Place = String;

/// An invalid scenario, flag or model reference.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A scenario, limits, free-parameter or model file cannot be read.
    #[error("{}: cannot read the file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The scenario file is not valid TOML or does not fit the schema.
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The parser's message (unknown key, wrong type, …).
        message: String,
    },
    /// Neither the command line nor the scenario names the model file.
    #[error("simulate needs a MODEL.toml argument or a scenario whose [simulation] has `model`")]
    NoModel,
    /// The model file is invalid (its message names the file).
    #[error(transparent)]
    Model(#[from] roverdyn::model::ModelError),
    /// The model's system or analysis failed.
    #[error("{}: {source}", path.display())]
    System {
        /// The model file.
        path: PathBuf,
        /// Why (boxed: the pipeline's error is large).
        source: Box<roverdyn::Error>,
    },
    /// A tower setting on a model without a tower.
    #[error("{what} a [tower] table in the model")]
    NoTower {
        /// The setting and its verb, e.g. `--slew needs`.
        what: String,
    },
    /// A body name that is no rigid body of the model.
    #[error("--body {name}: the model has no body of that name (its bodies are {known})")]
    UnknownBody {
        /// The name given.
        name: String,
        /// The model's rigid bodies.
        known: String,
    },
    /// A number that must be finite is not.
    #[error("{place} must be finite, got {value}", value = roverdyn_num::num(.value))]
    NotFinite {
        /// Where.
        place: Place,
        /// The value.
        value: f64,
    },
    /// Text where a number belongs.
    #[error("{place}: `{text}` is not a number")]
    NotANumber {
        /// Where.
        place: Place,
        /// The text.
        text: String,
    },
    /// A file's value that is not a number (a string, a table, …).
    #[error("{place} must be a number")]
    NotNumeric {
        /// Where.
        place: Place,
    },
    /// An option that needs another.
    #[error("{what} needs {needs}")]
    Needs {
        /// The option given.
        what: &'static str,
        /// What it needs.
        needs: &'static str,
    },
    /// A value in the wrong form.
    #[error("{place}: expected {expected}, got `{text}`")]
    Form {
        /// Where.
        place: Place,
        /// What the form should be.
        expected: &'static str,
        /// What was given.
        text: String,
    },
    /// A coordinate name the model does not have.
    #[error("{place}: unknown coordinate `{name}`, expected one of {expected}")]
    UnknownCoordinate {
        /// Where.
        place: Place,
        /// The name given.
        name: String,
        /// The model's coordinates, comma separated.
        expected: String,
    },
    /// A per-suspension list of the wrong length.
    #[error("{place} must hold {expected} values (one per suspension), got {got}")]
    Count {
        /// Where.
        place: Place,
        /// The number of suspensions.
        expected: usize,
        /// The list's length.
        got: usize,
    },
    /// dopri5's tolerance with a fixed-step method.
    #[error(
        "{place}{name} sets dopri5's tolerance, but the method is {method} (a fixed step); drop it or use --method dopri5"
    )]
    Tolerance {
        /// The file and table (`run.toml: [simulation] `), empty for a flag.
        place: String,
        /// `--rtol`, `` `atol` ``, ….
        name: String,
        /// The method.
        method: &'static str,
    },
    /// A road needs an option it was not given.
    #[error("--road {road} needs --{option}")]
    Missing {
        /// The road.
        road: &'static str,
        /// The option, e.g. `speed` or `profile road.csv`.
        option: &'static str,
    },
    /// An option given to a road it does not apply to.
    #[error("--{option} does not apply to --road {road}")]
    Misplaced {
        /// The option.
        option: &'static str,
        /// The road.
        road: &'static str,
    },
    /// A scenario file's key given to a road it does not apply to.
    #[error("{place} does not apply to road {road}")]
    MisplacedKey {
        /// The file, table and key.
        place: Place,
        /// The road.
        road: &'static str,
    },
    /// The road's parameters are invalid.
    #[error("--road {road}: {source}")]
    Road {
        /// The road.
        road: &'static str,
        /// Why.
        source: roverdyn::excitation::ExcitationError,
    },
    /// A measured profile is unreadable, malformed or too short (the message names the file).
    #[error("{message}")]
    Profile {
        /// The profile file.
        path: PathBuf,
        /// What is wrong, with the file's name.
        message: String,
    },
    /// A map grid of more points than a map computes.
    #[error("the grid has {azimuths} x {elevations} points, more than the {max} a map computes", max = crate::map::MAX_POINTS)]
    MapGrid {
        /// Azimuths of the grid.
        azimuths: usize,
        /// Elevations of the grid.
        elevations: usize,
    },
    /// A slew option without `--slew`.
    #[error("{option} needs --slew")]
    SlewOption {
        /// `--slew-duration` or `--slew-start`.
        option: &'static str,
    },
    /// A slew without its duration.
    #[error("--slew needs --slew-duration (or `duration` in the scenario's [slew])")]
    SlewDuration,
    /// A `--slew` angle other than azimuth_deg and elevation_deg.
    #[error("--slew: unknown angle `{name}`, expected azimuth_deg or elevation_deg")]
    SlewAngle {
        /// The name given.
        name: String,
    },
    /// The slew's parameters are invalid.
    #[error("--slew: {0}")]
    Slew(roverdyn::excitation::ExcitationError),
    /// A design algorithm failed (its message names the parameter, the limit or the point).
    #[error(transparent)]
    Design(#[from] roverdyn::design::DesignError),
    /// An analysis or response of the scenario failed.
    #[error(transparent)]
    Response(#[from] roverdyn::response::ResponseError),
    /// A derived output (force, energy, angle) overflows double precision.
    #[error(
        "at t = {t} s a derived output (force, energy or angle) is {value}: the response's magnitude overflows double precision; scale the excitation or the model", t = roverdyn_num::num(.t), value = roverdyn_num::num(.value)
    )]
    Overflow {
        /// Time of the sample \[s\].
        t: f64,
        /// The value.
        value: f64,
    },
    /// A result that is not finite (JSON cannot carry it; text must not show it).
    #[error("{}: {what}", path.display())]
    NotFiniteResult {
        /// The model file.
        path: PathBuf,
        /// What is not finite.
        what: String,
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
    /// A grid, frequency range or index out of its bounds.
    #[error("{place}: {message}")]
    Range {
        /// Where.
        place: Place,
        /// What is wrong, with the numbers.
        message: String,
    },
}

/// A design algorithm's error as the scenario reports it: the model's own, a failing
/// analysis as "the model: …", the rest as the design crate words it.
pub(crate) fn design_error(e: roverdyn::design::DesignError) -> ScenarioError {
    use roverdyn::design::DesignError;
    match e {
        DesignError::Model(e) => ScenarioError::Model(e),
        DesignError::Equations(message) | DesignError::Analysis(message) => ScenarioError::Range {
            place: "the model".into(),
            message,
        },
        other => ScenarioError::Design(other),
    }
}
