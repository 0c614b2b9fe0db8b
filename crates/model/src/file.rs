//! Loading a [`Platform`] from a TOML model file (format in README, "Model file").

use std::path::Path;

use serde::Deserialize;

use crate::body::Body;
use crate::error::ModelError;
use crate::platform::{DEFAULT_GRAVITY, Platform};
use crate::suspension::Suspension;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    body: BodyTable,
    environment: Option<EnvironmentTable>,
    #[serde(default)]
    suspension: Vec<SuspensionTable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyTable {
    mass: f64,
    roll_inertia: f64,
    pitch_inertia: f64,
    #[serde(default)]
    roll_pitch_product: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentTable {
    gravity: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuspensionTable {
    name: Option<String>,
    x: f64,
    z: f64,
    stiffness: f64,
    damping: f64,
}

impl Platform {
    /// Parses a platform from TOML text. `path` only labels error messages.
    ///
    /// # Errors
    /// [`ModelError::Syntax`] (TOML syntax, unknown or missing keys, wrong types; with line
    /// and column) or [`ModelError::InFile`] wrapping the validation error of a value.
    ///
    /// # Example
    /// ```
    /// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper.toml"))?;
    /// let platform = roverdyn_model::Platform::from_toml_str(&text, "paper.toml".as_ref())?;
    /// assert_eq!(platform, roverdyn_model::Platform::paper());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ModelError> {
        let file: ModelFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| line_and_column(text, span.start));
            ModelError::Syntax {
                path: path.to_path_buf(),
                line,
                column,
                reason: e.message().trim().to_string(),
            }
        })?;
        file.into_platform().map_err(|source| ModelError::InFile {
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

impl ModelFile {
    fn into_platform(self) -> Result<Platform, ModelError> {
        let b = self.body;
        let body = Body::new(
            b.mass,
            b.roll_inertia,
            b.pitch_inertia,
            b.roll_pitch_product,
        )?;
        let suspensions = self
            .suspension
            .into_iter()
            .enumerate()
            .map(|(i, s)| Suspension::new(i + 1, s.name, s.x, s.z, s.stiffness, s.damping))
            .collect::<Result<Vec<_>, _>>()?;
        let gravity = self
            .environment
            .and_then(|e| e.gravity)
            .unwrap_or(DEFAULT_GRAVITY);
        Platform::new(body, suspensions, gravity)
    }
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
            msg.starts_with("m.toml: line 4, column 1: unknown field `mas`"),
            "{msg}"
        );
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
