//! Typed model parameters ([`Param`]) named by their key paths in a model file, and the
//! platform's [`Platform::get`], [`Platform::with`] and [`Platform::params`]: the one place
//! where key paths are parsed.
//!
//! A key path is the file's table path with array tables by their element's name or, when it
//! has none, its 1-based position: `body.mass`, `environment.gravity`,
//! `suspension.3.damping`, `suspension.s1.tire_stiffness`, `tower.azimuth_deg`,
//! `tower.base.y`, `tower.rotor.inertia_xi`, `tower.mount.w1.stiffness`,
//! `payload.camera.mass`, `payload.camera.inertia.xz`, `payload.camera.centre_of_mass.y`,
//! `payload.camera.mount.c1.damping`. Values are in the unit the file writes them in (degrees
//! for `*_deg`).

use std::fmt;
use std::str::FromStr;

use crate::error::ModelError;
use crate::file::{ModelSpec, MountTable, PointTable};
use crate::platform::Platform;

/// A coordinate axis of the platform frame (x forward, y up, z to the right).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x, forward.
    X,
    /// y, up.
    Y,
    /// z, to the right.
    Z,
}

/// A principal axis of a tower part (ξ along the barrel, η up, ζ to the right).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PrincipalAxis {
    /// ξ (`inertia_xi`).
    Xi,
    /// η (`inertia_eta`).
    Eta,
    /// ζ (`inertia_zeta`).
    Zeta,
}

/// One of the tower's two parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TowerPartName {
    /// The body "co" (`[tower.body]`).
    Body,
    /// The rotor "pr" (`[tower.rotor]`).
    Rotor,
}

/// The body whose mounts a mount parameter belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Mounted {
    /// The tower (`tower.mount.<label>`).
    Tower,
    /// The payload of this name (`payload.<name>.mount.<label>`).
    Payload(String),
}

/// A parameter of a model: every number a model file can hold. Suspensions and mounts are
/// named by their key-path label (the element's name, or its 1-based position when it has
/// none), payloads by their name; [`Platform::get`] and [`Platform::with`] resolve them.
///
/// `FromStr` reads a key path, `Display` writes the canonical one.
///
/// # Example
/// ```
/// use roverdyn_model::{Param, Platform};
/// let p: Param = "suspension.3.damping".parse()?;
/// assert_eq!(p, Param::SuspensionDamping("3".into()));
/// assert_eq!(p.to_string(), "suspension.3.damping");
/// let softer = Platform::paper().with(&p, 60.0)?;
/// assert_eq!(softer.get(&p)?, 60.0);
/// assert!(Platform::paper().with(&p, -1.0).is_err());
/// # Ok::<(), roverdyn_model::ModelError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Param {
    /// `body.mass` \[kg\].
    BodyMass,
    /// `body.roll_inertia` I_x \[kg m²\].
    BodyRollInertia,
    /// `body.pitch_inertia` I_z \[kg m²\].
    BodyPitchInertia,
    /// `body.roll_pitch_product` p \[kg m²\].
    BodyRollPitchProduct,
    /// `environment.gravity` \[m/s²\].
    Gravity,
    /// `suspension.<label>.x` \[m\].
    SuspensionX(String),
    /// `suspension.<label>.z` \[m\].
    SuspensionZ(String),
    /// `suspension.<label>.stiffness` \[N/m\].
    SuspensionStiffness(String),
    /// `suspension.<label>.damping` \[N s/m\].
    SuspensionDamping(String),
    /// `suspension.<label>.unsprung_mass` \[kg\].
    UnsprungMass(String),
    /// `suspension.<label>.tire_stiffness` \[N/m\].
    TireStiffness(String),
    /// `suspension.<label>.tire_damping` \[N s/m\].
    TireDamping(String),
    /// `tower.azimuth_deg` \[deg\].
    TowerAzimuth,
    /// `tower.elevation_deg` \[deg\].
    TowerElevation,
    /// `tower.base.<axis>` \[m\].
    TowerBase(Axis),
    /// `tower.centre_of_mass.<axis>` \[m\].
    TowerCentreOfMass(Axis),
    /// `tower.<part>.mass` \[kg\].
    TowerPartMass(TowerPartName),
    /// `tower.<part>.inertia_<axis>` \[kg m²\].
    TowerPartInertia(TowerPartName, PrincipalAxis),
    /// `tower.mount.<label>.x` or `payload.<name>.mount.<label>.x` \[m\].
    MountX {
        /// Whose mount.
        body: Mounted,
        /// The mount's label.
        mount: String,
    },
    /// `….mount.<label>.z` \[m\].
    MountZ {
        /// Whose mount.
        body: Mounted,
        /// The mount's label.
        mount: String,
    },
    /// `….mount.<label>.stiffness` \[N/m\].
    MountStiffness {
        /// Whose mount.
        body: Mounted,
        /// The mount's label.
        mount: String,
    },
    /// `….mount.<label>.damping` \[N s/m\].
    MountDamping {
        /// Whose mount.
        body: Mounted,
        /// The mount's label.
        mount: String,
    },
    /// `payload.<name>.mass` \[kg\].
    PayloadMass(String),
    /// `payload.<name>.inertia.<ab>` \[kg m²\]: the tensor entry J_ab = J_ba (a ≤ b in x, y, z
    /// order; setting it sets both).
    PayloadInertia(String, Axis, Axis),
    /// `payload.<name>.base.<axis>` \[m\].
    PayloadBase(String, Axis),
    /// `payload.<name>.centre_of_mass.<axis>` \[m\].
    PayloadCentreOfMass(String, Axis),
}

const SUSPENSION_KEYS: &str =
    "x, z, stiffness, damping, unsprung_mass, tire_stiffness, tire_damping";
const MOUNT_KEYS: &str = "x, z, stiffness, damping";

fn axis(name: &str) -> Option<Axis> {
    match name {
        "x" => Some(Axis::X),
        "y" => Some(Axis::Y),
        "z" => Some(Axis::Z),
        _ => None,
    }
}

fn axis_name(a: Axis) -> &'static str {
    match a {
        Axis::X => "x",
        Axis::Y => "y",
        Axis::Z => "z",
    }
}

fn part_name(p: TowerPartName) -> &'static str {
    match p {
        TowerPartName::Body => "body",
        TowerPartName::Rotor => "rotor",
    }
}

fn principal_name(a: PrincipalAxis) -> &'static str {
    match a {
        PrincipalAxis::Xi => "inertia_xi",
        PrincipalAxis::Eta => "inertia_eta",
        PrincipalAxis::Zeta => "inertia_zeta",
    }
}

fn mount_param(body: Mounted, mount: String, key: &str) -> Option<Param> {
    Some(match key {
        "x" => Param::MountX { body, mount },
        "z" => Param::MountZ { body, mount },
        "stiffness" => Param::MountStiffness { body, mount },
        "damping" => Param::MountDamping { body, mount },
        _ => return None,
    })
}

impl FromStr for Param {
    type Err = ModelError;

    fn from_str(key: &str) -> Result<Self, ModelError> {
        let unknown = |reason: String| ModelError::UnknownParameter {
            key: key.to_string(),
            reason,
        };
        let segments: Vec<&str> = key.split('.').collect();
        // A label may itself hold dots: it is everything between its table and its key.
        let label = |from: usize, to: usize| segments[from..to].join(".");
        let n = segments.len();
        let last = segments[n - 1];
        match segments[0] {
            "body" if n == 2 => match last {
                "mass" => Ok(Self::BodyMass),
                "roll_inertia" => Ok(Self::BodyRollInertia),
                "pitch_inertia" => Ok(Self::BodyPitchInertia),
                "roll_pitch_product" => Ok(Self::BodyRollPitchProduct),
                _ => Err(unknown(
                    "the body has mass, roll_inertia, pitch_inertia, roll_pitch_product".into(),
                )),
            },
            "environment" if n == 2 && last == "gravity" => Ok(Self::Gravity),
            "environment" => Err(unknown("the environment has gravity".into())),
            "suspension" if n >= 3 && !label(1, n - 1).is_empty() => {
                let l = label(1, n - 1);
                match last {
                    "x" => Ok(Self::SuspensionX(l)),
                    "z" => Ok(Self::SuspensionZ(l)),
                    "stiffness" => Ok(Self::SuspensionStiffness(l)),
                    "damping" => Ok(Self::SuspensionDamping(l)),
                    "unsprung_mass" => Ok(Self::UnsprungMass(l)),
                    "tire_stiffness" => Ok(Self::TireStiffness(l)),
                    "tire_damping" => Ok(Self::TireDamping(l)),
                    _ => Err(unknown(format!("a suspension has {SUSPENSION_KEYS}"))),
                }
            }
            "suspension" => Err(unknown(format!(
                "write suspension.<name or number>.<key>, key one of {SUSPENSION_KEYS}"
            ))),
            "tower" => {
                let parsed = match segments.as_slice() {
                    ["tower", "azimuth_deg"] => Some(Self::TowerAzimuth),
                    ["tower", "elevation_deg"] => Some(Self::TowerElevation),
                    ["tower", "base", a] => axis(a).map(Self::TowerBase),
                    ["tower", "centre_of_mass", a] => axis(a).map(Self::TowerCentreOfMass),
                    ["tower", part @ ("body" | "rotor"), what] => {
                        let part = if *part == "body" {
                            TowerPartName::Body
                        } else {
                            TowerPartName::Rotor
                        };
                        match *what {
                            "mass" => Some(Self::TowerPartMass(part)),
                            "inertia_xi" => Some(Self::TowerPartInertia(part, PrincipalAxis::Xi)),
                            "inertia_eta" => Some(Self::TowerPartInertia(part, PrincipalAxis::Eta)),
                            "inertia_zeta" => {
                                Some(Self::TowerPartInertia(part, PrincipalAxis::Zeta))
                            }
                            _ => None,
                        }
                    }
                    ["tower", "mount", ..] if n >= 4 && !label(2, n - 1).is_empty() => {
                        mount_param(Mounted::Tower, label(2, n - 1), last)
                    }
                    _ => None,
                };
                parsed.ok_or_else(|| {
                    unknown(format!(
                        "the tower has azimuth_deg, elevation_deg, base.<x|y|z>, centre_of_mass.<x|y|z>, body.<key>, rotor.<key> (mass, inertia_xi, inertia_eta, inertia_zeta) and mount.<name or number>.<key> ({MOUNT_KEYS})"
                    ))
                })
            }
            "payload" if n >= 3 => {
                let name = segments[1].to_string();
                let parsed = match &segments[2..] {
                    ["mass"] => Some(Self::PayloadMass(name)),
                    ["inertia", ab] => {
                        let mut chars = ab.chars().map(|c| axis(&c.to_string()));
                        match (chars.next().flatten(), chars.next().flatten(), chars.next()) {
                            (Some(a), Some(b), None) => {
                                let (a, b) = if (a as u8) <= (b as u8) {
                                    (a, b)
                                } else {
                                    (b, a)
                                };
                                Some(Self::PayloadInertia(name, a, b))
                            }
                            _ => None,
                        }
                    }
                    ["base", a] => axis(a).map(|a| Self::PayloadBase(name, a)),
                    ["centre_of_mass", a] => axis(a).map(|a| Self::PayloadCentreOfMass(name, a)),
                    ["mount", ..] if n >= 5 && !label(3, n - 1).is_empty() => {
                        mount_param(Mounted::Payload(name), label(3, n - 1), last)
                    }
                    _ => None,
                };
                parsed.ok_or_else(|| {
                    unknown(format!(
                        "a payload has mass, inertia.<xx|yy|zz|xy|xz|yz>, base.<x|y|z>, centre_of_mass.<x|y|z> and mount.<name or number>.<key> ({MOUNT_KEYS})"
                    ))
                })
            }
            _ => Err(unknown(
                "a key path starts with body, environment, suspension, tower or payload".into(),
            )),
        }
    }
}

impl Param {
    /// The one-sided bound the model's validation puts on this parameter by itself, as
    /// `(bound, strict)`: a value must exceed `bound` (`strict`) or reach it. Stiffnesses,
    /// masses and inertias are `(0, true)`, dampings and gravity `(0, false)`; `None` for
    /// parameters without such a bound (positions, angles, the product of inertia, tensor
    /// entries). Other rules (definiteness, collinearity) still apply through
    /// [`Platform::with`].
    #[must_use]
    pub fn lower_bound(&self) -> Option<(f64, bool)> {
        use Param as P;
        match self {
            P::BodyMass
            | P::BodyRollInertia
            | P::BodyPitchInertia
            | P::SuspensionStiffness(_)
            | P::UnsprungMass(_)
            | P::TireStiffness(_)
            | P::TowerPartMass(_)
            | P::TowerPartInertia(..)
            | P::MountStiffness { .. }
            | P::PayloadMass(_) => Some((0.0, true)),
            P::Gravity | P::SuspensionDamping(_) | P::TireDamping(_) | P::MountDamping { .. } => {
                Some((0.0, false))
            }
            _ => None,
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mounted = |body: &Mounted| match body {
            Mounted::Tower => "tower".to_string(),
            Mounted::Payload(name) => format!("payload.{name}"),
        };
        match self {
            Self::BodyMass => write!(f, "body.mass"),
            Self::BodyRollInertia => write!(f, "body.roll_inertia"),
            Self::BodyPitchInertia => write!(f, "body.pitch_inertia"),
            Self::BodyRollPitchProduct => write!(f, "body.roll_pitch_product"),
            Self::Gravity => write!(f, "environment.gravity"),
            Self::SuspensionX(l) => write!(f, "suspension.{l}.x"),
            Self::SuspensionZ(l) => write!(f, "suspension.{l}.z"),
            Self::SuspensionStiffness(l) => write!(f, "suspension.{l}.stiffness"),
            Self::SuspensionDamping(l) => write!(f, "suspension.{l}.damping"),
            Self::UnsprungMass(l) => write!(f, "suspension.{l}.unsprung_mass"),
            Self::TireStiffness(l) => write!(f, "suspension.{l}.tire_stiffness"),
            Self::TireDamping(l) => write!(f, "suspension.{l}.tire_damping"),
            Self::TowerAzimuth => write!(f, "tower.azimuth_deg"),
            Self::TowerElevation => write!(f, "tower.elevation_deg"),
            Self::TowerBase(a) => write!(f, "tower.base.{}", axis_name(*a)),
            Self::TowerCentreOfMass(a) => write!(f, "tower.centre_of_mass.{}", axis_name(*a)),
            Self::TowerPartMass(p) => write!(f, "tower.{}.mass", part_name(*p)),
            Self::TowerPartInertia(p, a) => {
                write!(f, "tower.{}.{}", part_name(*p), principal_name(*a))
            }
            Self::MountX { body, mount } => write!(f, "{}.mount.{mount}.x", mounted(body)),
            Self::MountZ { body, mount } => write!(f, "{}.mount.{mount}.z", mounted(body)),
            Self::MountStiffness { body, mount } => {
                write!(f, "{}.mount.{mount}.stiffness", mounted(body))
            }
            Self::MountDamping { body, mount } => {
                write!(f, "{}.mount.{mount}.damping", mounted(body))
            }
            Self::PayloadMass(n) => write!(f, "payload.{n}.mass"),
            Self::PayloadInertia(n, a, b) => {
                write!(f, "payload.{n}.inertia.{}{}", axis_name(*a), axis_name(*b))
            }
            Self::PayloadBase(n, a) => write!(f, "payload.{n}.base.{}", axis_name(*a)),
            Self::PayloadCentreOfMass(n, a) => {
                write!(f, "payload.{n}.centre_of_mass.{}", axis_name(*a))
            }
        }
    }
}

/// The element of a group named by a key-path label: the one whose name it is, else the
/// unnamed element at that 1-based position.
fn find(names: &[Option<&str>], label: &str) -> Option<usize> {
    names.iter().position(|n| *n == Some(label)).or_else(|| {
        let j: usize = label.parse().ok()?;
        (j >= 1 && j <= names.len() && names[j - 1].is_none()).then(|| j - 1)
    })
}

fn point_slot(p: &mut PointTable, a: Axis) -> &mut f64 {
    match a {
        Axis::X => &mut p.x,
        Axis::Y => &mut p.y,
        Axis::Z => &mut p.z,
    }
}

fn mount_slot<'a>(
    mounts: &'a mut [MountTable],
    label: &str,
    param: &Param,
) -> Result<&'a mut MountTable, String> {
    let names: Vec<Option<&str>> = mounts.iter().map(|m| m.name.as_deref()).collect();
    let known = labels(&names);
    match find(&names, label) {
        Some(j) => Ok(&mut mounts[j]),
        None => Err(format!(
            "no mount `{label}` (the mounts are {known}) for {param}"
        )),
    }
}

fn labels(names: &[Option<&str>]) -> String {
    names
        .iter()
        .enumerate()
        .map(|(j, n)| Platform::segment(*n, j))
        .collect::<Vec<_>>()
        .join(", ")
}

impl ModelSpec {
    /// The slot of `param` in these values, or why the model has none.
    fn slot(&mut self, param: &Param) -> Result<&mut f64, String> {
        use Param as P;
        match param {
            P::BodyMass => Ok(&mut self.body.mass),
            P::BodyRollInertia => Ok(&mut self.body.roll_inertia),
            P::BodyPitchInertia => Ok(&mut self.body.pitch_inertia),
            P::BodyRollPitchProduct => Ok(&mut self.body.roll_pitch_product),
            P::Gravity => {
                let env = self
                    .environment
                    .get_or_insert(crate::file::EnvironmentTable {
                        gravity: None,
                        contact: None,
                    });
                Ok(env.gravity.get_or_insert(crate::DEFAULT_GRAVITY))
            }
            P::SuspensionX(l)
            | P::SuspensionZ(l)
            | P::SuspensionStiffness(l)
            | P::SuspensionDamping(l)
            | P::UnsprungMass(l)
            | P::TireStiffness(l)
            | P::TireDamping(l) => {
                let names: Vec<Option<&str>> =
                    self.suspension.iter().map(|s| s.name.as_deref()).collect();
                let Some(i) = find(&names, l) else {
                    return Err(format!(
                        "no suspension `{l}` (the suspensions are {})",
                        labels(&names)
                    ));
                };
                let s = &mut self.suspension[i];
                let wheel = s.unsprung_mass.is_some();
                let no_wheel = || format!("suspension {l} has no unsprung wheel");
                match param {
                    P::SuspensionX(_) => Ok(&mut s.x),
                    P::SuspensionZ(_) => Ok(&mut s.z),
                    P::SuspensionStiffness(_) => Ok(&mut s.stiffness),
                    P::SuspensionDamping(_) => Ok(&mut s.damping),
                    _ if !wheel => Err(no_wheel()),
                    P::UnsprungMass(_) => s.unsprung_mass.as_mut().ok_or_else(no_wheel),
                    P::TireStiffness(_) => s.tire_stiffness.as_mut().ok_or_else(no_wheel),
                    _ => Ok(s.tire_damping.get_or_insert(0.0)),
                }
            }
            P::TowerAzimuth
            | P::TowerElevation
            | P::TowerBase(_)
            | P::TowerCentreOfMass(_)
            | P::TowerPartMass(_)
            | P::TowerPartInertia(..)
            | P::MountX {
                body: crate::Mounted::Tower,
                ..
            }
            | P::MountZ {
                body: crate::Mounted::Tower,
                ..
            }
            | P::MountStiffness {
                body: crate::Mounted::Tower,
                ..
            }
            | P::MountDamping {
                body: crate::Mounted::Tower,
                ..
            } => {
                let Some(t) = self.tower.as_mut() else {
                    return Err("the model has no tower".to_string());
                };
                match param {
                    P::TowerAzimuth => Ok(&mut t.azimuth_deg),
                    P::TowerElevation => Ok(&mut t.elevation_deg),
                    P::TowerBase(a) => Ok(point_slot(&mut t.base, *a)),
                    P::TowerCentreOfMass(a) => Ok(point_slot(&mut t.centre_of_mass, *a)),
                    P::TowerPartMass(p) | P::TowerPartInertia(p, _) => {
                        let part = match p {
                            TowerPartName::Body => &mut t.body,
                            TowerPartName::Rotor => &mut t.rotor,
                        };
                        Ok(match param {
                            P::TowerPartInertia(_, PrincipalAxis::Xi) => &mut part.inertia_xi,
                            P::TowerPartInertia(_, PrincipalAxis::Eta) => &mut part.inertia_eta,
                            P::TowerPartInertia(_, PrincipalAxis::Zeta) => &mut part.inertia_zeta,
                            _ => &mut part.mass,
                        })
                    }
                    _ => mount_field(&mut t.mount, param),
                }
            }
            P::MountX {
                body: crate::Mounted::Payload(name),
                ..
            }
            | P::MountZ {
                body: crate::Mounted::Payload(name),
                ..
            }
            | P::MountStiffness {
                body: crate::Mounted::Payload(name),
                ..
            }
            | P::MountDamping {
                body: crate::Mounted::Payload(name),
                ..
            }
            | P::PayloadMass(name)
            | P::PayloadInertia(name, ..)
            | P::PayloadBase(name, _)
            | P::PayloadCentreOfMass(name, _) => {
                let known: Vec<String> = self.payload.iter().map(|p| p.name.clone()).collect();
                let Some(p) = self.payload.iter_mut().find(|p| p.name == *name) else {
                    return Err(if known.is_empty() {
                        format!("no payload `{name}` (the model has none)")
                    } else {
                        format!(
                            "no payload `{name}` (the payloads are {})",
                            known.join(", ")
                        )
                    });
                };
                match param {
                    P::PayloadMass(_) => Ok(&mut p.mass),
                    P::PayloadInertia(_, a, b) => Ok(&mut p.inertia[*a as usize][*b as usize]),
                    P::PayloadBase(_, a) => Ok(point_slot(&mut p.base, *a)),
                    P::PayloadCentreOfMass(_, a) => Ok(point_slot(&mut p.centre_of_mass, *a)),
                    _ => mount_field(&mut p.mount, param),
                }
            }
        }
    }
}

fn mount_field<'a>(mounts: &'a mut [MountTable], param: &Param) -> Result<&'a mut f64, String> {
    match param {
        Param::MountX { mount, .. } => Ok(&mut mount_slot(mounts, mount, param)?.x),
        Param::MountZ { mount, .. } => Ok(&mut mount_slot(mounts, mount, param)?.z),
        Param::MountStiffness { mount, .. } => Ok(&mut mount_slot(mounts, mount, param)?.stiffness),
        Param::MountDamping { mount, .. } => Ok(&mut mount_slot(mounts, mount, param)?.damping),
        _ => Err(format!("{param} is not a mount parameter")),
    }
}

impl Platform {
    /// The value of `param` in this model, in the unit its key path is written in (degrees for
    /// `tower.azimuth_deg`).
    ///
    /// # Errors
    /// [`ModelError::NoSuchParameter`] when the model has no such part (no suspension of that
    /// label, no tower, no wheel under the suspension, no payload of that name).
    pub fn get(&self, param: &Param) -> Result<f64, ModelError> {
        let mut spec = self.spec();
        spec.slot(param)
            .map(|v| *v)
            .map_err(|reason| ModelError::NoSuchParameter {
                key: param.to_string(),
                reason,
            })
    }

    /// A copy of this model with `param` set to `value`, validated exactly as loading a model
    /// file with that value is (the same constructors build it), so its matrices are those of
    /// the edited file, bit for bit.
    ///
    /// # Errors
    /// [`ModelError::NoSuchParameter`] as [`Platform::get`]; [`ModelError::Parameter`] naming
    /// the key path and the value when the changed model is invalid (a negative damping, a
    /// stiffness of 0, mounts moved onto one line, an inertia no longer positive definite).
    pub fn with(&self, param: &Param, value: f64) -> Result<Platform, ModelError> {
        self.with_values(&[(param.clone(), value)])
    }

    /// A copy of this model with every `(param, value)` set, validated once at the end (so
    /// two values that are only valid together, such as a payload's inertia entries, can be
    /// changed at once).
    ///
    /// # Errors
    /// As [`Platform::with`]; the error names the first parameter.
    pub fn with_values(&self, values: &[(Param, f64)]) -> Result<Platform, ModelError> {
        let mut spec = self.spec();
        for (param, value) in values {
            *spec
                .slot(param)
                .map_err(|reason| ModelError::NoSuchParameter {
                    key: param.to_string(),
                    reason,
                })? = *value;
            if let Param::PayloadInertia(name, a, b) = param {
                if a != b {
                    // The tensor is symmetric: its mirror entry moves with it.
                    let mirror = Param::PayloadInertia(name.clone(), *b, *a);
                    if let Ok(slot) = spec.slot(&mirror) {
                        *slot = *value;
                    }
                }
            }
        }
        spec.build().map_err(|source| match values.first() {
            Some((param, value)) => ModelError::Parameter {
                key: param.to_string(),
                value: *value,
                source: Box::new(source),
            },
            None => source,
        })
    }

    /// Every parameter of this model, in the file's order: body, environment, suspensions
    /// (with their wheels), the tower (angles, points, parts, mounts), the payloads (mass,
    /// inertia, points, mounts). Labels are canonical: a suspension's or mount's name, or its
    /// 1-based position when it has none.
    #[must_use]
    pub fn parameters(&self) -> Vec<Param> {
        use Param as P;
        let mut out = vec![
            P::BodyMass,
            P::BodyRollInertia,
            P::BodyPitchInertia,
            P::BodyRollPitchProduct,
            P::Gravity,
        ];
        for (i, s) in self.suspensions().iter().enumerate() {
            let l = Self::segment(s.name(), i);
            out.extend([
                P::SuspensionX(l.clone()),
                P::SuspensionZ(l.clone()),
                P::SuspensionStiffness(l.clone()),
                P::SuspensionDamping(l.clone()),
            ]);
            if s.wheel().is_some() {
                out.extend([
                    P::UnsprungMass(l.clone()),
                    P::TireStiffness(l.clone()),
                    P::TireDamping(l),
                ]);
            }
        }
        let axes = [Axis::X, Axis::Y, Axis::Z];
        let mount_params = |out: &mut Vec<Param>, body: Mounted, mounts: &[crate::Mount]| {
            for (j, m) in mounts.iter().enumerate() {
                let mount = Self::segment(m.name(), j);
                out.extend([
                    P::MountX {
                        body: body.clone(),
                        mount: mount.clone(),
                    },
                    P::MountZ {
                        body: body.clone(),
                        mount: mount.clone(),
                    },
                    P::MountStiffness {
                        body: body.clone(),
                        mount: mount.clone(),
                    },
                    P::MountDamping {
                        body: body.clone(),
                        mount,
                    },
                ]);
            }
        };
        if let Some(t) = self.tower() {
            out.extend([P::TowerAzimuth, P::TowerElevation]);
            out.extend(axes.map(P::TowerBase));
            out.extend(axes.map(P::TowerCentreOfMass));
            for part in [TowerPartName::Body, TowerPartName::Rotor] {
                out.push(P::TowerPartMass(part));
                for a in [PrincipalAxis::Xi, PrincipalAxis::Eta, PrincipalAxis::Zeta] {
                    out.push(P::TowerPartInertia(part, a));
                }
            }
            mount_params(&mut out, Mounted::Tower, t.mounts());
        }
        for p in self.payloads() {
            let name = p.name().to_string();
            out.push(P::PayloadMass(name.clone()));
            for (a, b) in [
                (Axis::X, Axis::X),
                (Axis::Y, Axis::Y),
                (Axis::Z, Axis::Z),
                (Axis::X, Axis::Y),
                (Axis::X, Axis::Z),
                (Axis::Y, Axis::Z),
            ] {
                out.push(P::PayloadInertia(name.clone(), a, b));
            }
            out.extend(axes.map(|a| P::PayloadBase(name.clone(), a)));
            out.extend(axes.map(|a| P::PayloadCentreOfMass(name.clone(), a)));
            mount_params(&mut out, Mounted::Payload(name), p.mounts());
        }
        out
    }

    /// The parameters a key path or a pattern names: `*` stands for any one segment
    /// (`suspension.*.damping`, `tower.mount.*.*`, `payload.*.mass`). A path without `*`
    /// names one parameter, by its canonical label or by position (`suspension.3.damping`
    /// for a suspension named `rear` at position 3 is `suspension.rear.damping`).
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] for a path that names no parameter of any model,
    /// [`ModelError::NoSuchParameter`] when this model has none that matches.
    ///
    /// # Example
    /// ```
    /// let paper = roverdyn_model::Platform::paper();
    /// let dampers = paper.params("suspension.*.damping")?;
    /// assert_eq!(dampers.len(), 6);
    /// assert_eq!(dampers[2].to_string(), "suspension.3.damping");
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn params(&self, pattern: &str) -> Result<Vec<Param>, ModelError> {
        if !pattern.split('.').any(|s| s == "*") {
            let param: Param = pattern.parse()?;
            self.get(&param)?;
            return Ok(vec![self.canonical(&param)]);
        }
        let wanted: Vec<&str> = pattern.split('.').collect();
        let matches: Vec<Param> = self
            .parameters()
            .into_iter()
            .filter(|p| {
                let path = p.to_string();
                let have: Vec<&str> = path.split('.').collect();
                have.len() == wanted.len()
                    && have.iter().zip(&wanted).all(|(h, w)| *w == "*" || h == w)
            })
            .collect();
        if matches.is_empty() {
            return Err(ModelError::NoSuchParameter {
                key: pattern.to_string(),
                reason: "no parameter of the model matches the pattern".to_string(),
            });
        }
        Ok(matches)
    }

    /// The output label of the element `param` belongs to (a suspension's, tire's or mount's:
    /// `Platform::suspension_label`, `Platform::mount_label`, `Payload::mount_label`); `None`
    /// for a parameter of no element or an element the model does not have.
    #[must_use]
    pub fn element_label(&self, param: &Param) -> Option<String> {
        use Param as P;
        match param {
            P::SuspensionX(l)
            | P::SuspensionZ(l)
            | P::SuspensionStiffness(l)
            | P::SuspensionDamping(l)
            | P::UnsprungMass(l)
            | P::TireStiffness(l)
            | P::TireDamping(l) => {
                let names: Vec<Option<&str>> =
                    self.suspensions().iter().map(|s| s.name()).collect();
                find(&names, l).map(|i| self.suspension_label(i))
            }
            P::MountX { body, mount }
            | P::MountZ { body, mount }
            | P::MountStiffness { body, mount }
            | P::MountDamping { body, mount } => match body {
                Mounted::Tower => {
                    let names: Vec<Option<&str>> =
                        self.tower()?.mounts().iter().map(|m| m.name()).collect();
                    find(&names, mount).map(|j| self.mount_label(j))
                }
                Mounted::Payload(name) => {
                    let p = self.payload(name)?;
                    let names: Vec<Option<&str>> = p.mounts().iter().map(|m| m.name()).collect();
                    find(&names, mount).map(|j| p.mount_label(j))
                }
            },
            _ => None,
        }
    }

    /// `param` with its labels as [`Platform::parameters`] writes them (a suspension or mount
    /// named by position becomes the one named by its name); itself when it names nothing.
    #[must_use]
    pub fn canonical(&self, param: &Param) -> Param {
        // The listed parameter whose slot is param's: mark one slot (a validated model holds
        // no NaN) and see whether param reads the mark.
        self.parameters()
            .into_iter()
            .find(|p| {
                let mut spec = self.spec();
                if let Ok(slot) = spec.slot(p) {
                    *slot = f64::NAN;
                }
                spec.slot(param).is_ok_and(|v| v.is_nan())
            })
            .unwrap_or_else(|| param.clone())
    }
}
