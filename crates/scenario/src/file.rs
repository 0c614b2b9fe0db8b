//! The scenario file (`--scenario run.toml`): `[simulation]`, `[excitation]` and `[slew]`
//! tables, every key optional, unknown keys rejected. Format: docs/cli.md, "Scenario file".

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// The integration method's name in files and flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum MethodName {
    /// Matrix exponential with first-order hold (default).
    Exact,
    /// Classical Runge-Kutta 4, fixed step.
    Rk4,
    /// Adaptive Dormand-Prince 5(4).
    Dopri5,
    /// Newmark average acceleration.
    Newmark,
}

/// How the road elements meet the road, in files and flags (the model's
/// [`roverdyn::model::Contact`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ContactName {
    /// The linear element: it pulls on the road too.
    Bilateral,
    /// The element only pushes: a wheel may leave the road.
    Unilateral,
}

impl ContactName {
    /// The model's contact.
    #[must_use]
    pub fn contact(self) -> roverdyn::model::Contact {
        match self {
            Self::Bilateral => roverdyn::model::Contact::Bilateral,
            Self::Unilateral => roverdyn::model::Contact::Unilateral,
        }
    }
}

impl MethodName {
    /// The response crate's method.
    #[must_use]
    pub fn method(self) -> roverdyn::response::Method {
        use roverdyn::response::Method;
        match self {
            Self::Exact => Method::Exact,
            Self::Rk4 => Method::Rk4,
            Self::Dopri5 => Method::Dopri5,
            Self::Newmark => Method::Newmark,
        }
    }
}

/// The kind of road excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum RoadKind {
    /// No input (default).
    Smooth,
    /// u_i = A sin(omega t + phase), standing still.
    Harmonic,
    /// Half-sine bump at speed V.
    Bump,
    /// Ramp (curb) at speed V.
    Curb,
    /// ISO 8608 random road at speed V.
    Iso8608,
    /// Measured distance,left,right CSV at speed V.
    Profile,
}

impl RoadKind {
    /// The name in files and flags.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Smooth => "smooth",
            Self::Harmonic => "harmonic",
            Self::Bump => "bump",
            Self::Curb => "curb",
            Self::Iso8608 => "iso8608",
            Self::Profile => "profile",
        }
    }
}

/// Which wheel track an obstacle lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Track {
    /// z < 0.
    Left,
    /// z > 0.
    Right,
    /// Both tracks.
    Both,
}

/// A per-suspension value: one number for all, or one per suspension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerSuspension {
    /// The same value at every suspension.
    One(f64),
    /// One value per suspension, in the model's order.
    Many(Vec<f64>),
}

/// An angle's `FROM:TO` in `[slew]` \[deg\]: the flag's text or two numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SlewEnds {
    /// `"0:90"`.
    Text(String),
    /// `[0, 90]`.
    Pair([f64; 2]),
}

impl<'de> Deserialize<'de> for SlewEnds {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Ends;
        impl<'de> serde::de::Visitor<'de> for Ends {
            type Value = SlewEnds;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"FROM:TO\" or [FROM, TO] in degrees")
            }

            fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<SlewEnds, E> {
                Ok(SlewEnds::Text(text.to_string()))
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<SlewEnds, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                match values.as_slice() {
                    [from, to] => Ok(SlewEnds::Pair([*from, *to])),
                    _ => Err(serde::de::Error::custom(format!(
                        "expected [FROM, TO] in degrees (two numbers), got {} number{}",
                        values.len(),
                        if values.len() == 1 { "" } else { "s" }
                    ))),
                }
            }
        }
        deserializer.deserialize_any(Ends)
    }
}

/// A scenario file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[simulation]`.
    #[serde(default)]
    pub simulation: SimulationTable,
    /// `[excitation]`.
    #[serde(default)]
    pub excitation: ExcitationTable,
    /// `[slew]`, when the tower turns.
    pub slew: Option<SlewTable>,
    /// `[manoeuvre]`, when the robot brakes, accelerates or turns.
    pub manoeuvre: Option<ManoeuvreTable>,
}

/// `[manoeuvre]`: the fundamental motion (docs/conventions.md, "Fundamental motion").
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManoeuvreTable {
    /// Speed points `[[t, v], …]` \[s, m/s\]: first t = 0, times increasing, v ≥ 0; linear
    /// between them, constant after the last.
    pub speed: Option<Vec<Vec<f64>>>,
    /// Curvature points `[[s, kappa], …]` \[m, 1/m\] (+ turning right): first s = 0,
    /// distances increasing; linear between them, constant after the last. Default straight.
    pub curvature: Option<Vec<Vec<f64>>>,
}

/// `[simulation]`: the model, the run and its outputs. Paths are relative to the scenario
/// file's folder.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationTable {
    /// The model file.
    pub model: Option<PathBuf>,
    /// Duration \[s\].
    pub duration: Option<f64>,
    /// Output interval and fixed step \[s\].
    pub dt: Option<f64>,
    /// Integration method.
    pub method: Option<MethodName>,
    /// dopri5's relative tolerance.
    pub rtol: Option<f64>,
    /// dopri5's absolute tolerance.
    pub atol: Option<f64>,
    /// Initial displacement by coordinate name, relative to static equilibrium \[m, rad\].
    pub initial: Option<toml::Table>,
    /// Initial velocity by coordinate name \[m/s, rad/s\].
    pub initial_velocity: Option<toml::Table>,
    /// The CSV file.
    pub output: Option<PathBuf>,
    /// The figure (.svg or .png).
    pub plot: Option<PathBuf>,
    /// Add the energy columns.
    pub energy: Option<bool>,
    /// Report q, deflections and forces absolute.
    pub absolute: Option<bool>,
    /// A point \[m, platform axes from S\] whose accelerations get columns.
    pub point: Option<[f64; 3]>,
    /// The body the point rides on.
    pub body: Option<crate::BodyName>,
    /// Add the point's ISO 2631-1 weighted accelerations.
    pub weighted: Option<bool>,
    /// Every road element's contact, overriding the model's `contact` keys.
    pub contact: Option<ContactName>,
}

/// `[excitation]`: the road and its options.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationTable {
    /// The road.
    pub road: Option<RoadKind>,
    /// harmonic: amplitude A \[m\].
    pub amplitude: Option<PerSuspension>,
    /// harmonic: circular frequency \[rad/s\].
    pub omega: Option<PerSuspension>,
    /// harmonic: phase \[rad\].
    pub phase: Option<PerSuspension>,
    /// bump/curb: height \[m\].
    pub height: Option<f64>,
    /// bump/curb: bump or rise length \[m\].
    pub length: Option<f64>,
    /// bump/curb/iso8608/profile: forward speed \[m/s\].
    pub speed: Option<f64>,
    /// bump/curb: ground distance of the obstacle's start ahead of S \[m\].
    pub start: Option<f64>,
    /// bump/curb: the track.
    pub track: Option<Track>,
    /// iso8608: road class A..H.
    pub class: Option<String>,
    /// iso8608: seed of the random phases.
    pub seed: Option<u64>,
    /// iso8608: correlation ρ of the right track with the left.
    pub correlation: Option<f64>,
    /// profile: the distance,left,right CSV.
    pub profile: Option<PathBuf>,
}

/// `[slew]`: the tower's quintic rest-to-rest slew.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlewTable {
    /// Azimuth `FROM:TO` \[deg\].
    pub azimuth_deg: Option<SlewEnds>,
    /// Elevation `FROM:TO` \[deg\].
    pub elevation_deg: Option<SlewEnds>,
    /// Duration \[s\].
    pub duration: Option<f64>,
    /// Start \[s\].
    pub start: Option<f64>,
}

impl ScenarioFile {
    /// Parses a scenario from TOML text; `path` names it in messages.
    ///
    /// # Errors
    /// [`ScenarioError::Syntax`] with line and column for invalid TOML, an unknown key or a
    /// value of the wrong type.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        parse_toml(text, path)
    }

    /// Reads and parses a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Read`] if it cannot be read, else as [`ScenarioFile::from_toml_str`].
    pub fn from_toml_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }
}

/// Parses TOML text into `T`; an error names the line, column and key.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, ScenarioError> {
    let syntax = |e: &toml::de::Error, key: String| {
        let (line, column) = e.span().map_or((1, 1), |s| {
            let before = &text[..s.start.min(text.len())];
            (
                before.matches('\n').count() + 1,
                before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
            )
        });
        let message = e.message().trim();
        ScenarioError::Syntax {
            path: path.to_path_buf(),
            line,
            column,
            message: if key.is_empty() {
                message.to_string()
            } else {
                format!("{key}: {message}")
            },
        }
    };
    let deserializer = toml::Deserializer::parse(text).map_err(|e| syntax(&e, String::new()))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        // An unknown key is named by the message already: name only its table.
        let unknown = e.inner().message().starts_with("unknown field");
        syntax(e.inner(), key_path(e.path(), unknown))
    })
}

/// The key of a value, `excitation.amplitude` or `simulation.initial.y` (`[i]` for a list's
/// entry); with `table_only` its last key is left out.
fn key_path(path: &serde_path_to_error::Path, table_only: bool) -> String {
    use serde_path_to_error::Segment;
    let mut segments: Vec<&Segment> = path.iter().collect();
    if table_only && matches!(segments.last(), Some(Segment::Map { .. })) {
        segments.pop();
    }
    let mut out = String::new();
    for segment in segments {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Unknown => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_and_wrong_types_name_line_and_column() {
        let path = Path::new("run.toml");
        let e = ScenarioFile::from_toml_str("[simulation]\ndt = 0.1\nzz = 1\n", path)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("run.toml: line 3, column 1: simulation: unknown field `zz`"),
            "{e}"
        );
        let e = ScenarioFile::from_toml_str("[excitation]\nroad = \"flying\"\n", path)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("run.toml: line 2, column 8: excitation.road: unknown variant `flying`"),
            "{e}"
        );
        let e = ScenarioFile::from_toml_str("[simulation]\nduration = \"long\"\n", path)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("run.toml: line 2, column 12: simulation.duration: invalid type"),
            "{e}"
        );
    }

    #[test]
    fn a_scenario_round_trips_through_toml() {
        let file = ScenarioFile {
            simulation: SimulationTable {
                duration: Some(2.0),
                method: Some(MethodName::Dopri5),
                ..SimulationTable::default()
            },
            excitation: ExcitationTable {
                road: Some(RoadKind::Harmonic),
                amplitude: Some(PerSuspension::Many(vec![0.01, 0.02])),
                omega: Some(PerSuspension::One(30.0)),
                ..ExcitationTable::default()
            },
            slew: None,
            manoeuvre: Some(ManoeuvreTable {
                speed: Some(vec![vec![0.0, 2.0], vec![1.0, 0.0]]),
                curvature: None,
            }),
        };
        let text = toml::to_string(&file).unwrap();
        assert_eq!(
            ScenarioFile::from_toml_str(&text, Path::new("x")).unwrap(),
            file
        );
    }
}
