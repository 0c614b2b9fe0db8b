//! Loading a [`Platform`] from a TOML model file (format in docs/model-file.md), and the plain
//! description ([`ModelSpec`]) that loading, [`Platform::with`] and writing a model share: a
//! platform is always built from it by the same validating constructors.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::body::{Body, Heights};
use crate::contact::{Contact, TravelLimit};
use crate::error::{ModelError, Part};
use crate::payload::{Carrier, Payload};
use crate::platform::{DEFAULT_GRAVITY, Platform};
use crate::suspension::{Suspension, Wheel};
use crate::tower::{ActuatorTower, Mount, RigidPart, Tower};

/// Every value of a model file, as plain numbers (the file's tables).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelSpec {
    pub(crate) body: BodyTable,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) environment: Option<EnvironmentTable>,
    #[serde(default)]
    pub(crate) suspension: Vec<SuspensionTable>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) tower: Option<TowerTable>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) payload: Vec<PayloadTable>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TowerTable {
    #[serde(default)]
    pub(crate) azimuth_deg: f64,
    #[serde(default)]
    pub(crate) elevation_deg: f64,
    pub(crate) base: PointTable,
    pub(crate) centre_of_mass: PointTable,
    pub(crate) body: PartTable,
    pub(crate) rotor: PartTable,
    #[serde(default)]
    pub(crate) mount: Vec<MountTable>,
    /// A tower whose angles were set in radians keeps them through a description whose degrees
    /// are left as written: (ψ_deg, ϑ_deg as written, ψ, ϑ). Not part of the file.
    #[serde(skip)]
    pub(crate) radians: Option<[f64; 4]>,
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PointTable {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PartTable {
    pub(crate) mass: f64,
    pub(crate) inertia_xi: f64,
    pub(crate) inertia_eta: f64,
    pub(crate) inertia_zeta: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MountTable {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) name: Option<String>,
    pub(crate) x: f64,
    pub(crate) z: f64,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) travel_extension: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) travel_compression: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) stop_stiffness: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BodyTable {
    pub(crate) mass: f64,
    pub(crate) roll_inertia: f64,
    pub(crate) pitch_inertia: f64,
    #[serde(default)]
    pub(crate) roll_pitch_product: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) ground_height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) pitch_centre_height: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) roll_centre_height: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EnvironmentTable {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) gravity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) contact: Option<Contact>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SuspensionTable {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) name: Option<String>,
    pub(crate) x: f64,
    pub(crate) z: f64,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) unsprung_mass: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) tire_stiffness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) tire_damping: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) contact: Option<Contact>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) travel_extension: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) travel_compression: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) stop_stiffness: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PayloadTable {
    pub(crate) name: String,
    #[serde(default = "on_platform")]
    pub(crate) on: String,
    pub(crate) mass: f64,
    pub(crate) inertia: [[f64; 3]; 3],
    pub(crate) base: PointTable,
    pub(crate) centre_of_mass: PointTable,
    #[serde(default)]
    pub(crate) mount: Vec<MountTable>,
}

fn on_platform() -> String {
    "platform".to_string()
}

impl Platform {
    /// Parses a platform from TOML text. `path` only labels error messages.
    ///
    /// # Errors
    /// [`ModelError::Syntax`] (TOML syntax, unknown or missing keys, wrong types; with line,
    /// column and the key path, e.g. `body.mass`) or [`ModelError::InFile`] wrapping the
    /// validation error of a value.
    ///
    /// # Example
    /// ```
    /// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper.toml"))?;
    /// let platform = roverdyn_model::Platform::from_toml_str(&text, "paper.toml".as_ref())?;
    /// // The paper's platform, riding at a height the paper does not give:
    /// assert_eq!(platform.suspensions(), roverdyn_model::Platform::paper().suspensions());
    /// assert_eq!(platform.body().heights().map(|h| h.ground()), Some(0.45));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ModelError> {
        let syntax = |e: &toml::de::Error, key: String| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| line_and_column(text, span.start));
            let message = e.message().trim();
            ModelError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                reason: if key.is_empty() {
                    message.to_string()
                } else {
                    format!("{key}: {message}")
                },
            }
        };
        let deserializer =
            toml::Deserializer::parse(text).map_err(|e| syntax(&e, String::new()))?;
        let file: ModelSpec = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            // An unknown key is already named by the message: name only its table.
            let unknown = e.inner().message().starts_with("unknown field");
            syntax(e.inner(), key_path(e.path(), unknown))
        })?;
        file.build().map_err(|source| ModelError::InFile {
            path: path.to_path_buf(),
            source: Box::new(source),
        })
    }

    /// Reads and parses a TOML model file.
    ///
    /// # Errors
    /// [`ModelError::Io`] when the file cannot be read, otherwise as
    /// [`Platform::from_toml_str`].
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text, path)
    }
}

impl Platform {
    /// The model as a model file's text (TOML; comments are not kept). Loading it gives this
    /// platform back, value for value.
    ///
    /// # Example
    /// ```
    /// use roverdyn_model::Platform;
    /// let text = Platform::paper().to_toml_string();
    /// assert_eq!(Platform::from_toml_str(&text, "paper.toml".as_ref())?, Platform::paper());
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    #[must_use]
    pub fn to_toml_string(&self) -> String {
        // Plain tables of numbers and strings always serialize.
        toml::to_string(&self.spec()).unwrap_or_default()
    }

    /// The model's values as a model file holds them.
    pub(crate) fn spec(&self) -> ModelSpec {
        let b = self.body();
        let body = BodyTable {
            mass: b.mass(),
            roll_inertia: b.roll_inertia(),
            pitch_inertia: b.pitch_inertia(),
            roll_pitch_product: b.roll_pitch_product(),
            ground_height: b.heights().map(|h| h.ground()),
            pitch_centre_height: b.heights().map(|h| h.pitch_centre()),
            roll_centre_height: b.heights().map(|h| h.roll_centre()),
        };
        let suspension = self
            .suspensions()
            .iter()
            .map(|s| SuspensionTable {
                name: s.name().map(str::to_string),
                x: s.x(),
                z: s.z(),
                stiffness: s.stiffness(),
                damping: s.damping(),
                unsprung_mass: s.wheel().map(Wheel::mass),
                tire_stiffness: s.wheel().map(Wheel::tire_stiffness),
                tire_damping: s.wheel().map(Wheel::tire_damping),
                contact: s.contact(),
                travel_extension: s.travel().map(TravelLimit::extension),
                travel_compression: s.travel().map(TravelLimit::compression),
                stop_stiffness: s.travel().map(TravelLimit::stop_stiffness),
            })
            .collect();
        let point = |p: [f64; 3]| PointTable {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        let mounts = |mounts: &[Mount]| {
            mounts
                .iter()
                .map(|m| MountTable {
                    name: m.name().map(str::to_string),
                    x: m.x(),
                    z: m.z(),
                    stiffness: m.stiffness(),
                    damping: m.damping(),
                    travel_extension: m.travel().map(TravelLimit::extension),
                    travel_compression: m.travel().map(TravelLimit::compression),
                    stop_stiffness: m.travel().map(TravelLimit::stop_stiffness),
                })
                .collect()
        };
        let part = |p: &RigidPart| {
            let [xi, eta, zeta] = p.principal_inertias();
            PartTable {
                mass: p.mass(),
                inertia_xi: xi,
                inertia_eta: eta,
                inertia_zeta: zeta,
            }
        };
        let tower = self.tower().map(|t| TowerTable {
            azimuth_deg: t.azimuth_deg(),
            elevation_deg: t.elevation_deg(),
            base: point(t.base()),
            centre_of_mass: point(t.centre_of_mass()),
            body: part(t.parts().body()),
            rotor: part(t.parts().rotor()),
            mount: mounts(t.mounts()),
            radians: (!t.angles_in_degrees()).then(|| {
                [
                    t.azimuth_deg(),
                    t.elevation_deg(),
                    t.azimuth(),
                    t.elevation(),
                ]
            }),
        });
        let payload = self
            .payloads()
            .iter()
            .map(|p| {
                let j = p.inertia();
                PayloadTable {
                    name: p.name().to_string(),
                    on: p.carrier().name().to_string(),
                    mass: p.mass(),
                    inertia: std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
                    base: point(p.base()),
                    centre_of_mass: point(p.centre_of_mass()),
                    mount: mounts(p.mounts()),
                }
            })
            .collect();
        ModelSpec {
            body,
            environment: Some(EnvironmentTable {
                gravity: Some(self.gravity()),
                contact: (self.contact() != Contact::Bilateral).then_some(self.contact()),
            }),
            suspension,
            tower,
            payload,
        }
    }
}

impl ModelSpec {
    /// The platform these values describe, validated part by part.
    pub(crate) fn build(self) -> Result<Platform, ModelError> {
        let b = self.body;
        let mut body = Body::new(
            b.mass,
            b.roll_inertia,
            b.pitch_inertia,
            b.roll_pitch_product,
        )?;
        match b.ground_height {
            Some(ground) => {
                body = body.with_heights(Heights::new(
                    ground,
                    b.pitch_centre_height.unwrap_or(0.0),
                    b.roll_centre_height.unwrap_or(0.0),
                )?);
            }
            None => {
                // A centre's height is measured from the road: without S's own it means nothing.
                for (key, given) in [
                    ("pitch_centre_height", b.pitch_centre_height),
                    ("roll_centre_height", b.roll_centre_height),
                ] {
                    if given.is_some() {
                        return Err(ModelError::Requires {
                            part: Part::Body,
                            key: "ground_height",
                            with: key,
                        });
                    }
                }
            }
        }
        let suspensions = self
            .suspension
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.into_suspension(i + 1))
            .collect::<Result<Vec<_>, _>>()?;
        let gravity = self
            .environment
            .as_ref()
            .and_then(|e| e.gravity)
            .unwrap_or(DEFAULT_GRAVITY);
        let contact = self.environment.and_then(|e| e.contact).unwrap_or_default();
        let mut platform = Platform::new(body, suspensions, gravity)?.with_contact(contact);
        if let Some(t) = self.tower {
            platform = platform.with_tower(t.into_tower()?)?;
        }
        if self.payload.is_empty() {
            return Ok(platform);
        }
        let payloads = self
            .payload
            .into_iter()
            .enumerate()
            .map(|(i, p)| p.into_payload(i + 1))
            .collect::<Result<Vec<_>, _>>()?;
        platform.with_payloads(payloads)
    }
}

impl PayloadTable {
    fn into_payload(self, index: usize) -> Result<Payload, ModelError> {
        let mounts = self
            .mount
            .into_iter()
            .enumerate()
            .map(|(j, m)| {
                let part = Part::PayloadMount {
                    payload: self.name.clone(),
                    index: j + 1,
                    name: m.name.clone(),
                };
                let travel = m.travel(&part)?;
                Mount::on_payload(&self.name, j + 1, m.name, m.x, m.z, m.stiffness, m.damping)
                    .map(|mount| mount.with_travel(travel))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let inertia = nalgebra::Matrix3::from_fn(|r, c| self.inertia[r][c]);
        let point = |p: PointTable| [p.x, p.y, p.z];
        Payload::new(
            index,
            &self.name,
            Carrier::from_name(&self.on),
            self.mass,
            inertia,
            point(self.base),
            point(self.centre_of_mass),
            mounts,
        )
    }
}

impl SuspensionTable {
    fn into_suspension(self, index: usize) -> Result<Suspension, ModelError> {
        let part = Part::Suspension {
            index,
            name: self.name.clone(),
        };
        let travel = TravelLimit::from_keys(
            &part,
            self.travel_extension,
            self.travel_compression,
            self.stop_stiffness,
        )?;
        let mut suspension = Suspension::new(
            index,
            self.name,
            self.x,
            self.z,
            self.stiffness,
            self.damping,
        )?
        .with_travel(travel);
        if let Some(contact) = self.contact {
            suspension = suspension.with_contact(contact);
        }
        let requires = |key, with| ModelError::Requires {
            part: part.clone(),
            key,
            with,
        };
        match (self.unsprung_mass, self.tire_stiffness) {
            (None, None) if self.tire_damping.is_some() => {
                Err(requires("unsprung_mass", "tire_damping"))
            }
            (None, None) => Ok(suspension),
            (Some(_), None) => Err(requires("tire_stiffness", "unsprung_mass")),
            (None, Some(_)) => Err(requires("unsprung_mass", "tire_stiffness")),
            (Some(mass), Some(k)) => {
                let wheel = Wheel::new(&part, mass, k, self.tire_damping.unwrap_or(0.0))?;
                Ok(suspension.with_wheel(wheel))
            }
        }
    }
}

impl MountTable {
    /// The mount's stops, its errors naming `part`.
    fn travel(&self, part: &Part) -> Result<Option<TravelLimit>, ModelError> {
        TravelLimit::from_keys(
            part,
            self.travel_extension,
            self.travel_compression,
            self.stop_stiffness,
        )
    }
}

impl TowerTable {
    fn into_tower(self) -> Result<Tower, ModelError> {
        let part = |which, t: PartTable| {
            RigidPart::new(which, t.mass, t.inertia_xi, t.inertia_eta, t.inertia_zeta)
        };
        let parts = ActuatorTower::new(part("body", self.body)?, part("rotor", self.rotor)?);
        let mounts = self
            .mount
            .into_iter()
            .enumerate()
            .map(|(j, m)| {
                let part = Part::Mount {
                    index: j + 1,
                    name: m.name.clone(),
                };
                let travel = m.travel(&part)?;
                Mount::new(j + 1, m.name, m.x, m.z, m.stiffness, m.damping)
                    .map(|mount| mount.with_travel(travel))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let point = |p: PointTable| [p.x, p.y, p.z];
        let tower = Tower::new(
            parts,
            point(self.base),
            point(self.centre_of_mass),
            mounts,
            0.0,
            0.0,
        )?;
        match self.radians {
            Some([az_deg, el_deg, az, el])
                if az_deg.to_bits() == self.azimuth_deg.to_bits()
                    && el_deg.to_bits() == self.elevation_deg.to_bits() =>
            {
                tower.at_angles(az, el)
            }
            _ => tower.at_angles_deg(self.azimuth_deg, self.elevation_deg),
        }
    }
}

/// The key path of a deserialization error, dotted as TOML writes it, with array tables by
/// their 1-based position and a colon after it: `body.mass`, `tower.rotor.mass`,
/// `tower.mount 2: stiffness`, `suspension 3` (the form of the validation messages' parts).
/// With `table_only`, a last key is left out.
fn key_path(path: &serde_path_to_error::Path, table_only: bool) -> String {
    use serde_path_to_error::Segment;
    let mut segments: Vec<&Segment> = path.iter().collect();
    if table_only && matches!(segments.last(), Some(Segment::Map { .. })) {
        segments.pop();
    }
    let mut out = String::new();
    let mut after_index = false;
    for segment in segments {
        match segment {
            Segment::Seq { index } => {
                out.push_str(&format!(" {}", index + 1));
                after_index = true;
            }
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if after_index {
                    out.push_str(": ");
                } else if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
                after_index = false;
            }
            Segment::Unknown => {}
        }
    }
    out
}

/// 1-based line and column (in characters) of byte offset `offset` in `text`.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[body]
mass = 144.0
roll_inertia = 35.0
pitch_inertia = 110.0

[[suspension]]
x = 0.75
z = 0.5
stiffness = 40000.0
damping = 80.0

[[suspension]]
x = 0.75
z = -0.3
stiffness = 40000.0
damping = 80.0

[[suspension]]
x = -0.75
z = 0.5
stiffness = 50000.0
damping = 80.0
"#;

    fn parse(text: &str) -> Result<Platform, ModelError> {
        Platform::from_toml_str(text, Path::new("m.toml"))
    }

    #[test]
    fn default_gravity_and_product() {
        let p = parse(GOOD).unwrap();
        assert_eq!(p.gravity().to_bits(), DEFAULT_GRAVITY.to_bits());
        assert_eq!(p.body().roll_pitch_product().to_bits(), 0.0_f64.to_bits());
        assert_eq!(p.suspensions()[1].name(), None);
    }

    #[test]
    fn unknown_key_is_named_with_position() {
        let text = GOOD.replace("mass = 144.0", "mass = 144.0\nmas = 1.0");
        let err = parse(&text).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.starts_with("m.toml: line 4, column 1: body: unknown field `mas`"),
            "{msg}"
        );
    }

    #[test]
    fn wrong_type_names_the_key() {
        let text = GOOD.replace("mass = 144.0", "mass = \"heavy\"");
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: line 3, column 8: body.mass: invalid type: string \"heavy\", expected f64"
        );
        let text = GOOD.replace("z = -0.3", "z = true");
        let msg = parse(&text).unwrap_err().to_string();
        assert!(
            msg.contains("suspension 2: z: invalid type: boolean"),
            "{msg}"
        );
        let text = format!("{GOOD}{TOWER}").replace(
            "stiffness = 1.5e5\ndamping = 150.0\n\n[[tower.mount]]\nname = \"w2\"",
            "stiffness = 1.5e5\ndamping = 150.0\n\n[[tower.mount]]\nname = 2",
        );
        let msg = parse(&text).unwrap_err().to_string();
        assert!(
            msg.contains("tower.mount 2: name: invalid type: integer"),
            "{msg}"
        );
    }

    const TOWER: &str = r#"
[tower]
azimuth_deg = 30.0
base = { x = 0.05, y = 0.12, z = 0.0 }
centre_of_mass = { x = 0.06, y = 0.45, z = 0.0 }
[tower.body]
mass = 18.0
inertia_xi = 0.9
inertia_eta = 1.2
inertia_zeta = 0.8
[tower.rotor]
mass = 7.0
inertia_xi = 0.15
inertia_eta = 0.6
inertia_zeta = 0.55
[[tower.mount]]
name = "w1"
x = 0.25
z = 0.15
stiffness = 1.5e5
damping = 150.0

[[tower.mount]]
name = "w2"
x = 0.25
z = -0.15
stiffness = 1.5e5
damping = 150.0

[[tower.mount]]
x = -0.15
z = 0.0
stiffness = 1.5e5
damping = 150.0
"#;

    #[test]
    fn tower_and_wheels_load() {
        let text = format!("{GOOD}{TOWER}").replace(
            "stiffness = 40000.0\ndamping = 80.0\n",
            "stiffness = 40000.0\ndamping = 80.0\nunsprung_mass = 8.0\ntire_stiffness = 2e5\n",
        );
        let p = parse(&text).unwrap();
        let t = p.tower().unwrap();
        assert_eq!(t.mounts().len(), 3);
        assert!((t.azimuth() - 30f64.to_radians()).abs() < 1e-15);
        assert_eq!(t.elevation().to_bits(), 0.0_f64.to_bits());
        assert_eq!(p.mount_label(2), "mount3");
        let wheel = p.suspensions()[0].wheel().unwrap();
        assert_eq!(wheel.tire_damping().to_bits(), 0.0_f64.to_bits());
        assert!(p.suspensions()[2].wheel().is_none());
    }

    #[test]
    fn tower_and_wheel_errors_name_the_table() {
        let text = format!("{GOOD}{TOWER}").replace(
            "x = -0.15\nz = 0.0\nstiffness = 1.5e5",
            "x = -0.15\nz = 0.0\nstiffness = -1.5e5",
        );
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: tower.mount 3: `stiffness` must be > 0, got -150000 N/m"
        );
        let text = format!("{GOOD}{TOWER}").replace("inertia_xi = 0.15", "inertia_xi = 0.0");
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: tower.rotor: `inertia_xi` must be > 0, got 0 kg m^2"
        );
        let text = format!("{GOOD}{TOWER}").replace("name = \"w2\"", "name = \"w1\"");
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: tower.mount 2 (\"w1\"): name \"w1\" is already used by tower.mount 1 (\"w1\")"
        );
        let text = GOOD.replacen(
            "damping = 80.0\n",
            "damping = 80.0\nunsprung_mass = 8.0\n",
            1,
        );
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: suspension 1: `tire_stiffness` is required with `unsprung_mass`"
        );
        let text = GOOD.replacen(
            "damping = 80.0\n",
            "damping = 80.0\nunsprung_mass = 8.0\ntire_stiffness = 0.0\n",
            1,
        );
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: suspension 1: `tire_stiffness` must be > 0, got 0 N/m"
        );
        let text =
            format!("{GOOD}{TOWER}").replace("azimuth_deg = 30.0", "azimuth_deg = 30.0\nslew = 1");
        let msg = parse(&text).unwrap_err().to_string();
        assert!(msg.contains("tower: unknown field `slew`"), "{msg}");
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let text = GOOD.replace("z = -0.3", "z = = -0.3");
        let err = parse(&text).unwrap_err();
        assert!(matches!(err, ModelError::Syntax { line: 15, .. }), "{err}");
    }

    #[test]
    fn bad_value_names_file_part_and_key() {
        let text = GOOD.replace("stiffness = 50000.0", "stiffness = -5000.0");
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: suspension 3: `stiffness` must be > 0, got -5000 N/m"
        );
        let text = GOOD.replace(
            "damping = 80.0\n\n[[suspension]]\nx = 0.75",
            "damping = nan\n\n[[suspension]]\nx = 0.75",
        );
        let msg = parse(&text).unwrap_err().to_string();
        assert_eq!(
            msg,
            "m.toml: suspension 1: `damping` must be finite, got NaN"
        );
    }

    #[test]
    fn missing_file_is_named() {
        let err = Platform::from_toml_file("/nonexistent/model.toml").unwrap_err();
        assert!(
            err.to_string()
                .starts_with("/nonexistent/model.toml: cannot read the model file")
        );
    }

    #[test]
    fn line_and_column_counts_characters() {
        assert_eq!(line_and_column("ab\ncdé f", 8), (2, 5));
        assert_eq!(line_and_column("x", 0), (1, 1));
    }
}
