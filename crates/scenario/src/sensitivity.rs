//! `roverdyn sensitivity` and the model the design commands read: [`LoadedModel`] (a validated
//! platform and its file's path), its [`Parameter`]s by key path, and the document
//! ([`sensitivity_json`]: JSON keys exact, docs/cli.md "sensitivity") and table
//! ([`sensitivity_text`]) of `roverdyn_design::sensitivity`'s numbers (the mathematics is
//! documented there).
//!
//! Parameters are named by their key paths (`body.mass`, `suspension.3.stiffness`,
//! `tower.mount.w1.damping`, `tower.azimuth_deg`, `payload.camera.mass`; suspensions and mounts
//! by name or 1-based index), and derivatives are per unit of the value as written (per degree
//! for `*_deg`). Every parameter of the model is listed (`Platform::parameters`), whether or
//! not the file writes it.

use std::path::{Path, PathBuf};

use roverdyn::design::Sensitivity;
use roverdyn::model::Param;
use roverdyn::prelude::*;

use crate::error::ScenarioError;

/// A parameter of a model: its typed name, its canonical key path and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The key path, e.g. `suspension.3.stiffness` (`param`'s canonical one).
    pub key: String,
    /// The value in the model, in the unit of its key path.
    pub value: f64,
    /// The parameter.
    pub param: Param,
}

/// A model read from a file: the validated platform and the file's path (for messages and
/// for writing a changed model back).
#[derive(Debug, Clone)]
pub struct LoadedModel {
    platform: Platform,
    path: PathBuf,
}

impl LoadedModel {
    /// Reads a model file.
    ///
    /// # Errors
    /// The model's own [`ScenarioError::Model`].
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        Ok(Self {
            platform: Platform::from_toml_file(path)?,
            path: path.to_path_buf(),
        })
    }

    /// A model from a model file's text; `path` names it in messages (the file's path, or a
    /// description such as `the model dict`).
    ///
    /// # Errors
    /// The model's own [`ScenarioError::Model`].
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        Ok(Self {
            platform: Platform::from_toml_str(text, path)?,
            path: path.to_path_buf(),
        })
    }

    /// The validated platform.
    #[must_use]
    pub fn as_platform(&self) -> &Platform {
        &self.platform
    }

    /// The model file's path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The model as a model file's text (comments are not kept).
    ///
    /// # Errors
    /// Never: kept fallible for the callers that write it.
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        Ok(self.platform.to_toml_string())
    }

    /// The platform.
    ///
    /// # Errors
    /// Never: the platform was validated when it was read or changed.
    pub fn platform(&self) -> Result<Platform, ScenarioError> {
        Ok(self.platform.clone())
    }

    /// Every parameter of the model in its order (`Platform::parameters`).
    #[must_use]
    pub fn parameters(&self) -> Vec<Parameter> {
        self.platform
            .parameters()
            .into_iter()
            .filter_map(|param| {
                let value = self.platform.get(&param).ok()?;
                Some(Parameter {
                    key: param.to_string(),
                    value,
                    param,
                })
            })
            .collect()
    }

    /// The parameters `pattern` names (`*` for any one segment), with their values.
    ///
    /// # Errors
    /// The model's message when the pattern names no parameter of the model.
    pub fn matching(&self, pattern: &str) -> Result<Vec<Parameter>, String> {
        let params = self.platform.params(pattern).map_err(|e| e.to_string())?;
        Ok(params
            .into_iter()
            .filter_map(|param| {
                let value = self.platform.get(&param).ok()?;
                Some(Parameter {
                    key: param.to_string(),
                    value,
                    param,
                })
            })
            .collect())
    }

    /// A copy with every `(parameter, value)` set, validated as loading the edited file is.
    ///
    /// # Errors
    /// [`ScenarioError::Model`]: the file and what is wrong, as the edited file would report it.
    pub fn with_values<'p>(
        &self,
        values: impl IntoIterator<Item = (&'p Parameter, f64)>,
    ) -> Result<Self, ScenarioError> {
        let values: Vec<(Param, f64)> = values
            .into_iter()
            .map(|(p, v)| (p.param.clone(), v))
            .collect();
        let platform = self
            .platform
            .with_values(&values)
            .map_err(|e| self.in_file(e))?;
        Ok(Self {
            platform,
            path: self.path.clone(),
        })
    }

    /// A changed model's error as the edited file would give it: its path, then what is wrong.
    #[must_use]
    pub fn in_file(&self, e: roverdyn::model::ModelError) -> ScenarioError {
        let source = match e {
            roverdyn::model::ModelError::Parameter { source, .. } => source,
            other => Box::new(other),
        };
        ScenarioError::Model(roverdyn::model::ModelError::InFile {
            path: self.path.clone(),
            source,
        })
    }

    /// The model `platform` (a validated value, such as a tuned model), named as this one.
    #[must_use]
    pub fn with_platform(&self, platform: Platform) -> Self {
        Self {
            platform,
            path: self.path.clone(),
        }
    }

    /// A copy with `parameter` set to `value`.
    ///
    /// # Errors
    /// As [`LoadedModel::with_values`].
    pub fn with(&self, parameter: &Parameter, value: f64) -> Result<Self, ScenarioError> {
        self.with_values([(parameter, value)])
    }
}

/// The sensitivities of the model in `text` (`roverdyn_design::sensitivity`).
///
/// # Errors
/// [`ScenarioError::Range`] naming the file for a model whose analysis fails or whose
/// frequencies repeat, and naming the parameter when its neighbourhood is not a valid model;
/// the model's own errors.
pub fn sensitivity(text: &LoadedModel) -> Result<Sensitivity, ScenarioError> {
    use roverdyn::design::DesignError;
    let s = roverdyn::design::sensitivity(&text.platform).map_err(|e| match e {
        DesignError::Model(e) => ScenarioError::Model(e),
        DesignError::Neighbourhood { key, value, reason } => ScenarioError::Range {
            place: key,
            message: format!("moved to {}: {reason}", roverdyn_num::num(&value)),
        },
        other => ScenarioError::Range {
            place: text.path.display().to_string(),
            message: other.to_string(),
        },
    })?;
    if !s.is_finite() {
        return Err(ScenarioError::Range {
            place: text.path.display().to_string(),
            message: "a sensitivity is not finite; the model is too ill-conditioned".into(),
        });
    }
    Ok(s)
}

/// The document of `sensitivity --format json` (keys exact: `parameters` by key path,
/// `d_omega`, `d_zeta`, `d_re`, `d_im` by mode then parameter), pretty-printed with a final
/// newline.
#[must_use]
pub fn sensitivity_json(s: &Sensitivity) -> String {
    let mut out = serde_json::to_string_pretty(&sensitivity_document(s)).unwrap_or_default();
    out.push('\n');
    out
}

/// The document of [`sensitivity_json`] as a value.
#[must_use]
pub fn sensitivity_document(s: &Sensitivity) -> serde_json::Value {
    serde_json::json!({
        "parameters": s.parameters.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "d_omega": s.d_omega,
        "d_zeta": s.d_zeta,
        "d_re": s.d_re,
        "d_im": s.d_im,
    })
}

/// The readable table: per parameter, ∂ω_j/∂p of every mode, and ∂ζ_j/∂p.
#[must_use]
pub fn sensitivity_text(model: &Path, s: &Sensitivity) -> String {
    use std::fmt::Write as _;
    let mut out = format!(
        "roverdyn sensitivity: {} ({} parameters, {} modes; per unit of the value as written, per degree for *_deg)\n\n",
        model.display(),
        s.parameters.len(),
        s.d_omega.len()
    );
    let names: Vec<String> = s.parameters.iter().map(ToString::to_string).collect();
    let width = names.iter().map(String::len).max().unwrap_or(9).max(9);
    for (title, table) in [
        (
            "d omega_j / dp [rad/s per unit], modes ascending",
            &s.d_omega,
        ),
        (
            "d zeta_j / dp [1 per unit], damped modes ascending",
            &s.d_zeta,
        ),
    ] {
        let _ = writeln!(out, "{title}");
        let _ = write!(out, "  {:<width$}", "parameter");
        for j in 0..table.len() {
            let _ = write!(out, " {:>13}", format!("mode {}", j + 1));
        }
        out.push('\n');
        for (k, name) in names.iter().enumerate() {
            let _ = write!(out, "  {name:<width$}");
            for row in table {
                let _ = write!(out, " {:>13.5e}", row[k]);
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out
}
