//! `roverdyn tune`'s files and text: the free-parameter file (docs/cli.md, "tune") and the
//! before/after report. The search is `roverdyn_design::tune` (its cost is documented there).
//!
//! Each `[[free]]` group is one variable: every key it matches (key paths as in
//! `sensitivity`, `*` matching one segment: a name or an index) takes the group's value,
//! within \[`min`, `max`\].

use std::path::{Path, PathBuf};

use roverdyn::design::{Limits, Tuned};
use serde::Deserialize;

use crate::error::{ScenarioError, design_error};
use crate::sensitivity::{LoadedModel, Parameter};

/// One `[[free]]` group.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeGroup {
    /// Key paths, `*` matching one segment.
    pub keys: Vec<String>,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// The free-parameter file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeFile {
    /// The groups.
    pub free: Vec<FreeGroup>,
    /// The file it was read from (names it in messages).
    #[serde(skip)]
    pub path: PathBuf,
}

impl FreeFile {
    /// Reads and checks a free-parameter file.
    ///
    /// # Errors
    /// [`ScenarioError::Read`], [`ScenarioError::Syntax`], or [`ScenarioError::Range`] for an
    /// empty file or group or bounds that are not finite with min < max.
    pub fn from_toml_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// A free-parameter file's text, checked as [`FreeFile::from_toml_file`] checks the file;
    /// `path` names it in messages.
    ///
    /// # Errors
    /// As [`FreeFile::from_toml_file`], without the read.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut file: Self = crate::file::parse_toml(text, path)?;
        file.path = path.to_path_buf();
        let bad = |place: String, message: String| ScenarioError::Range { place, message };
        if file.free.is_empty() {
            return Err(bad(
                path.display().to_string(),
                "needs at least one [[free]] group".into(),
            ));
        }
        for (i, g) in file.free.iter().enumerate() {
            let place = format!("{}: free {}", path.display(), i + 1);
            if g.keys.is_empty() {
                return Err(bad(place, "needs at least one key".into()));
            }
            if !(g.min.is_finite() && g.max.is_finite() && g.min < g.max) {
                return Err(bad(
                    place,
                    format!("needs finite min < max, got {} .. {}", g.min, g.max),
                ));
            }
        }
        Ok(file)
    }
    /// The groups with the parameters their keys match, each once and in the model's order.
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a key that matches no parameter of the model.
    pub fn groups(
        &self,
        model: &LoadedModel,
    ) -> Result<Vec<roverdyn::design::FreeGroup>, ScenarioError> {
        let parameters = model.parameters();
        let mut groups = Vec::with_capacity(self.free.len());
        for (i, g) in self.free.iter().enumerate() {
            let mut named: Vec<Parameter> = Vec::new();
            for k in &g.keys {
                // A key that names nothing is a typo, not a wish: refuse it.
                named.extend(model.matching(k).map_err(|message| ScenarioError::Range {
                    place: format!("{}: free {}", self.path.display(), i + 1),
                    message,
                })?);
            }
            let params: Vec<_> = parameters
                .iter()
                .filter(|p| named.iter().any(|n| n.param == p.param))
                .map(|p| p.param.clone())
                .collect();
            if params.is_empty() {
                return Err(ScenarioError::Range {
                    place: format!("{}: free {}", self.path.display(), i + 1),
                    message: format!("the keys {:?} match no parameter of the model", g.keys),
                });
            }
            groups.push(roverdyn::design::FreeGroup {
                params,
                min: g.min,
                max: g.max,
            });
        }
        Ok(groups)
    }
}

/// Tunes `model`'s free parameters (`free`) against `limits` (`roverdyn_design::tune`).
///
/// # Errors
/// [`ScenarioError::Range`] naming the free-parameter file and the group for a key that
/// matches nothing or a parameter in two groups; the model's errors naming the model file (a
/// tuned model the model file rejects as the edited file would be named); the search's and
/// the checks' errors prefixed with the model file.
pub fn tune(model: &LoadedModel, limits: &Limits, free: &FreeFile) -> Result<Tuned, ScenarioError> {
    let groups = free.groups(model)?;
    let platform = model.platform()?;
    roverdyn::design::tune(&platform, limits, &groups).map_err(|e| match e {
        roverdyn::design::DesignError::Model(e) => model.in_file(e),
        roverdyn::design::DesignError::Free { group, reason } => ScenarioError::Range {
            place: format!("{}: free {group}", free.path.display()),
            message: reason,
        },
        other => ScenarioError::Range {
            place: model.path().display().to_string(),
            message: design_error(other).to_string(),
        },
    })
}

/// `tune --format json`'s document: `pass` (every check passes after), `evaluations`,
/// `parameters` (per free parameter its `key`, its `group` (1-based), `before` and `after`),
/// the check documents `before` and `after` ([`crate::check_document`]), `output`: the
/// tuned model file written (null when none was: the tune failed, or nothing was asked), and
/// `unreachable`: the failing check the free parameters do not move, for which the search was
/// not run (null when it ran).
#[must_use]
pub fn tune_document(tuned: &Tuned, output: Option<&Path>) -> serde_json::Value {
    let parameters: Vec<_> = tuned
        .groups
        .iter()
        .enumerate()
        .flat_map(|(i, g)| {
            g.params.iter().zip(&g.before).map(move |(param, before)| {
                serde_json::json!({
                    "key": param.to_string(),
                    "group": i + 1,
                    "before": before,
                    "after": g.after,
                })
            })
        })
        .collect();
    serde_json::json!({
        "pass": tuned.passes(),
        "evaluations": tuned.evaluations,
        "parameters": parameters,
        "before": crate::check_document(&tuned.before),
        "after": crate::check_document(&tuned.after),
        "output": output.map(|p| p.display().to_string()),
        "unreachable": tuned.unreachable,
    })
}

/// [`tune_document`] as pretty-printed JSON with a final newline.
#[must_use]
pub fn tune_json(tuned: &Tuned, output: Option<&Path>) -> String {
    let mut out = serde_json::to_string_pretty(&tune_document(tuned, output)).unwrap_or_default();
    out.push('\n');
    out
}

/// Before and after of every free parameter and every check, and the verdict.
#[must_use]
pub fn tune_text(model: &Path, tuned: &Tuned) -> String {
    use std::fmt::Write as _;
    let mut out = format!(
        "roverdyn tune: {} ({} evaluations)\n\nFree parameters\n",
        model.display(),
        tuned.evaluations
    );
    for g in &tuned.groups {
        for (param, before) in g.params.iter().zip(&g.before) {
            let key = param.to_string();
            let _ = writeln!(out, "  {key:<32} {before:>14.6} -> {:>14.6}", g.after);
        }
    }
    let _ = writeln!(out, "\nChecks (before -> after)");
    for (b, a) in tuned.before.results.iter().zip(&tuned.after.results) {
        let _ = writeln!(
            out,
            "  {:<22} {:>12.6} {} -> {:>12.6} {}   limit {}",
            a.name,
            b.value,
            if b.pass { "PASS" } else { "FAIL" },
            a.value,
            if a.pass { "PASS" } else { "FAIL" },
            roverdyn_num::num(&a.limit)
        );
    }
    let failing: Vec<String> = tuned
        .after
        .results
        .iter()
        .filter(|r| !r.pass)
        .map(|r| {
            format!(
                "{} (best {:.6}, limit {})",
                r.name,
                r.value,
                roverdyn_num::num(&r.limit)
            )
        })
        .collect();
    let _ = writeln!(
        out,
        "\n{}",
        if failing.is_empty() {
            "the tuned model passes every check".to_string()
        } else if let Some(fixed) = &tuned.unreachable {
            format!(
                "no design within the bounds passes: `{fixed}` does not depend on the free parameters (its value is the same at every vertex of the starting simplex), so the search was not run; failing at the start: {}",
                failing.join("; ")
            )
        } else {
            format!("no design within the bounds passes: {}", failing.join("; "))
        }
    );
    out
}
