//! Errors raised while building or loading a platform model.

use std::fmt;
use std::path::PathBuf;

/// Which part of the model a value belongs to (used in messages).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Part {
    /// The `[body]` table.
    Body,
    /// The `[environment]` table.
    Environment,
    /// The `index`-th `[[suspension]]` table (1-based), with its optional name.
    Suspension {
        /// 1-based position in the file or list.
        index: usize,
        /// The suspension's `name`, when it has one.
        name: Option<String>,
    },
    /// The `[tower]` table itself (its base, centre of mass and angles).
    Tower,
    /// A part of the actuator tower: `"body"` (the part "co", azimuth only) or `"rotor"` (the
    /// part "pr", azimuth and elevation), the `[tower.body]` / `[tower.rotor]` tables.
    TowerPart(&'static str),
    /// The `index`-th `[[tower.mount]]` table (1-based), with its optional name.
    Mount {
        /// 1-based position in the file or list.
        index: usize,
        /// The mount's `name`, when it has one.
        name: Option<String>,
    },
    /// The `index`-th `[[payload]]` table (1-based) and its name.
    Payload {
        /// 1-based position in the file or list.
        index: usize,
        /// The payload's name.
        name: String,
    },
    /// The `index`-th `[[payload.mount]]` table (1-based) of the payload `payload`.
    PayloadMount {
        /// The payload's name.
        payload: String,
        /// 1-based position among the payload's mounts.
        index: usize,
        /// The mount's `name`, when it has one.
        name: Option<String>,
    },
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Part::Body => write!(f, "body"),
            Part::Environment => write!(f, "environment"),
            Part::Suspension { index, name: None } => write!(f, "suspension {index}"),
            Part::Suspension {
                index,
                name: Some(name),
            } => write!(f, "suspension {index} (\"{name}\")"),
            Part::Tower => write!(f, "tower"),
            Part::TowerPart(which) => write!(f, "tower.{which}"),
            Part::Mount { index, name: None } => write!(f, "tower.mount {index}"),
            Part::Mount {
                index,
                name: Some(name),
            } => write!(f, "tower.mount {index} (\"{name}\")"),
            Part::Payload { index, name } => write!(f, "payload {index} (\"{name}\")"),
            Part::PayloadMount {
                payload,
                index,
                name,
            } => {
                write!(f, "payload \"{payload}\" mount {index}")?;
                match name {
                    Some(name) => write!(f, " (\"{name}\")"),
                    None => Ok(()),
                }
            }
        }
    }
}

/// Everything that can be wrong with a platform model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A value is NaN or infinite.
    #[error("{part}: `{key}` must be finite, got {value}", value = roverdyn_num::num(.value))]
    NotFinite {
        /// Where the value sits.
        part: Part,
        /// The key of the value.
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value that must be strictly positive is not.
    #[error("{part}: `{key}` must be > 0, got {value} {unit}", value = roverdyn_num::num(.value))]
    NotPositive {
        /// Where the value sits.
        part: Part,
        /// The key of the value.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// Its SI unit.
        unit: &'static str,
    },
    /// A value that must be non-negative is negative.
    #[error("{part}: `{key}` must be >= 0, got {value} {unit}", value = roverdyn_num::num(.value))]
    Negative {
        /// Where the value sits.
        part: Part,
        /// The key of the value.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// Its SI unit.
        unit: &'static str,
    },
    /// The rotational inertia block `[[I_z, -p], [-p, I_x]]` is not positive definite.
    #[error(
        "body: mass matrix is not positive definite: roll_inertia * pitch_inertia = {product_of_inertias} kg^2 m^4 must exceed roll_pitch_product^2 = {product_squared} kg^2 m^4", product_of_inertias = roverdyn_num::num(.product_of_inertias), product_squared = roverdyn_num::num(.product_squared)
    )]
    MassMatrixNotPositiveDefinite {
        /// I_x I_z.
        product_of_inertias: f64,
        /// p².
        product_squared: f64,
    },
    /// Fewer than three suspensions.
    #[error("at least 3 suspensions are needed, got {count}")]
    TooFewSuspensions {
        /// How many were given.
        count: usize,
    },
    /// All suspension points lie on one line, so a rigid-body rotation is free.
    #[error("suspension points are collinear: {freedom}")]
    Collinear {
        /// The free motion, e.g. `"roll is unrestrained"`.
        freedom: &'static str,
    },
    /// Fewer than three tower mounts.
    #[error("tower: at least 3 mounts are needed, got {count}")]
    TooFewMounts {
        /// How many were given.
        count: usize,
    },
    /// All tower mount points lie on one line, so the tower could rotate freely about it.
    #[error("tower: mount points are collinear: {freedom} of the tower")]
    MountsCollinear {
        /// The free motion, e.g. `"roll is unrestrained"`.
        freedom: &'static str,
    },
    /// A pitch or roll centre at or above the centre of mass S.
    #[error("body: `{key}` = {value} m must be below `ground_height` = {ground} m (a centre is between the road and S)", value = roverdyn_num::num(.value), ground = roverdyn_num::num(.ground))]
    CentreAboveGround {
        /// `pitch_centre_height` or `roll_centre_height`.
        key: &'static str,
        /// Its value \[m\].
        value: f64,
        /// `ground_height` \[m\].
        ground: f64,
    },
    /// A suspension has tire data but no unsprung mass, or an unsprung mass but no tire.
    #[error("{part}: `{key}` is required with `{with}`")]
    Requires {
        /// Where the value sits.
        part: Part,
        /// The missing key.
        key: &'static str,
        /// The key that needs it.
        with: &'static str,
    },
    /// Two elements would write output columns of the same name.
    #[error("{part}: name \"{name}\" is already used by {other}")]
    DuplicateName {
        /// The element with the repeated name.
        part: Part,
        /// The name.
        name: String,
        /// The element that has it first (boxed: it keeps the error small).
        other: Box<Part>,
    },
    /// A payload's name is not allowed.
    #[error("{part}: name \"{name}\" is not allowed: {reason}")]
    BadName {
        /// The payload.
        part: Part,
        /// The name.
        name: String,
        /// Why not.
        reason: &'static str,
    },
    /// A payload's inertia tensor is not symmetric.
    #[error(
        "{part}: `inertia` must be symmetric: row {row}, column {column} holds {upper} kg m^2 but row {column}, column {row} holds {lower} kg m^2", upper = roverdyn_num::num(.upper), lower = roverdyn_num::num(.lower)
    )]
    InertiaNotSymmetric {
        /// The payload.
        part: Part,
        /// 1-based row of the upper entry.
        row: usize,
        /// 1-based column of the upper entry.
        column: usize,
        /// The entry above the diagonal.
        upper: f64,
        /// The entry below it.
        lower: f64,
    },
    /// A payload's inertia tensor is not positive definite.
    #[error(
        "{part}: `inertia` must be positive definite, its smallest eigenvalue is {smallest} kg m^2", smallest = roverdyn_num::num(.smallest)
    )]
    InertiaNotPositiveDefinite {
        /// The payload.
        part: Part,
        /// The tensor's smallest eigenvalue.
        smallest: f64,
    },
    /// Fewer than three mounts under a payload.
    #[error("{part}: at least 3 mounts are needed, got {count}")]
    PayloadTooFewMounts {
        /// The payload.
        part: Part,
        /// How many were given.
        count: usize,
    },
    /// A payload's mount points lie on one line.
    #[error("{part}: mount points are collinear: {freedom} of the payload")]
    PayloadMountsCollinear {
        /// The payload.
        part: Part,
        /// The free motion.
        freedom: &'static str,
    },
    /// A payload's `on` names no body of the model.
    #[error("{part}: `on` = \"{on}\" names no body of the model ({known})")]
    UnknownCarrier {
        /// The payload.
        part: Part,
        /// The carrier's name as given.
        on: String,
        /// What it could be.
        known: String,
    },
    /// The payloads' carriers form a cycle.
    #[error("payload: the carriers form a cycle: {cycle}")]
    CarrierCycle {
        /// The names around the cycle, `a -> b -> a`.
        cycle: String,
    },
    /// A chain of carriers is deeper than the kinematics follows.
    #[error("{part}: carried {depth} bodies above the platform, at most {max} are supported")]
    CarrierChainTooDeep {
        /// The payload.
        part: Part,
        /// Its depth (the platform's bodies count 1).
        depth: usize,
        /// [`crate::MAX_CARRIER_DEPTH`].
        max: usize,
    },
    /// A key path is not a parameter of a model.
    #[error("`{key}` is not a model parameter: {reason}")]
    UnknownParameter {
        /// The key path as given.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A key path names a parameter this model does not have.
    #[error("`{key}`: {reason}")]
    NoSuchParameter {
        /// The key path.
        key: String,
        /// What the model lacks.
        reason: String,
    },
    /// Setting a parameter gave an invalid model.
    #[error("{key} = {value}: {source}", value = roverdyn_num::num(.value))]
    Parameter {
        /// The parameter's key path.
        key: String,
        /// The value it was set to.
        value: f64,
        /// What is wrong with the model.
        source: Box<ModelError>,
    },
    /// The model file could not be read.
    #[error("{}: cannot read the model file: {reason}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        reason: String,
    },
    /// The model file is not valid TOML or does not have the expected keys and types.
    #[error("{}: line {line}, column {column}: {reason}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What the parser said (names the key).
        reason: String,
    },
    /// A value in a model file failed validation.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with the value.
        source: Box<ModelError>,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(part: &Part, key: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::NotFinite {
            part: part.clone(),
            key,
            value,
        })
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(
    part: &Part,
    key: &'static str,
    value: f64,
    unit: &'static str,
) -> Result<f64, ModelError> {
    finite(part, key, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::NotPositive {
            part: part.clone(),
            key,
            value,
            unit,
        })
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(
    part: &Part,
    key: &'static str,
    value: f64,
    unit: &'static str,
) -> Result<f64, ModelError> {
    finite(part, key, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ModelError::Negative {
            part: part.clone(),
            key,
            value,
            unit,
        })
    }
}
