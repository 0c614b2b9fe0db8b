//! `roverdyn check`'s files and documents: the limits file (every key optional; the schema of
//! `roverdyn_design::Limits`, whose defaults it takes), the JSON document and the text of the
//! verdict. The checks themselves are `roverdyn_design::check`. Format: docs/cli.md, "check".

use std::fmt::Write as _;
use std::path::Path;

use roverdyn::design::{
    Band, CheckReport, Envelope, Limits, ManoeuvreLimits, RideLimits, StaticLimits,
};
use roverdyn::prelude::*;
use serde::Deserialize;
use serde_json::json;

use crate::error::{ScenarioError, design_error};

/// The limits file's schema: `roverdyn_design::Limits` field for field (serde's remote derive
/// checks the names), a missing key taking the default.
mod schema {
    use super::{Band, Envelope, Limits, ManoeuvreLimits, RideLimits, StaticLimits};
    use serde::{Deserialize, Deserializer};

    #[derive(Deserialize)]
    #[serde(remote = "Limits", deny_unknown_fields, default = "Limits::default")]
    pub(super) struct LimitsFile {
        min_separation: f64,
        min_damping: f64,
        #[serde(deserialize_with = "bands")]
        band: Vec<Band>,
        #[serde(with = "RideTable")]
        ride: RideLimits,
        #[serde(rename = "static", with = "StaticTable")]
        statics: StaticLimits,
        #[serde(with = "EnvelopeTable")]
        tower_envelope: Envelope,
        #[serde(with = "ManoeuvreTable")]
        manoeuvre: ManoeuvreLimits,
    }

    #[derive(Deserialize)]
    #[serde(
        remote = "ManoeuvreLimits",
        deny_unknown_fields,
        default = "ManoeuvreLimits::default"
    )]
    struct ManoeuvreTable {
        radius: Vec<f64>,
        min_braking: Option<f64>,
        min_lateral: Option<f64>,
    }

    #[derive(Deserialize)]
    #[serde(remote = "Band", deny_unknown_fields)]
    struct BandTable {
        name: String,
        from_hz: f64,
        to_hz: f64,
    }

    #[derive(Deserialize)]
    struct OneBand(#[serde(with = "BandTable")] Band);

    fn bands<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Band>, D::Error> {
        Ok(Vec::<OneBand>::deserialize(d)?
            .into_iter()
            .map(|b| b.0)
            .collect())
    }

    #[derive(Deserialize)]
    #[serde(
        remote = "RideLimits",
        deny_unknown_fields,
        default = "RideLimits::default"
    )]
    struct RideTable {
        class: String,
        speed: [f64; 2],
        points: usize,
        correlation: f64,
        max_weighted_rms: f64,
        max_lift_ratio: f64,
        time_domain: bool,
        duration: f64,
        max_airborne: f64,
    }

    #[derive(Deserialize)]
    #[serde(
        remote = "StaticLimits",
        deny_unknown_fields,
        default = "StaticLimits::default"
    )]
    struct StaticTable {
        max_sag: f64,
        max_tilt_deg: f64,
    }

    #[derive(Deserialize)]
    #[serde(
        remote = "Envelope",
        deny_unknown_fields,
        default = "Envelope::default"
    )]
    struct EnvelopeTable {
        azimuth_deg: [f64; 2],
        elevation_deg: [f64; 2],
        step_deg: f64,
    }
}

/// A limits file: `roverdyn_design::Limits` read from TOML.
#[derive(Debug, Clone, Copy)]
pub struct LimitsFile;

impl LimitsFile {
    /// Parses a limits file; `path` names it in messages.
    ///
    /// # Errors
    /// [`ScenarioError::Syntax`] naming line, column and key; [`ScenarioError::Range`] naming
    /// the file and the key for a value out of its range (`Limits::validate`).
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Limits, ScenarioError> {
        #[derive(Deserialize)]
        struct File(#[serde(with = "schema::LimitsFile")] Limits);
        let File(limits) = crate::file::parse_toml(text, path)?;
        limits.validate().map_err(|e| match e {
            roverdyn::design::DesignError::Limit { key, reason } => ScenarioError::Range {
                place: format!("{}: {key}", path.display()),
                message: reason,
            },
            other => ScenarioError::Range {
                place: path.display().to_string(),
                message: other.to_string(),
            },
        })?;
        Ok(limits)
    }

    /// Reads and parses a limits file.
    ///
    /// # Errors
    /// [`ScenarioError::Read`] if it cannot be read, else as [`LimitsFile::from_toml_str`].
    pub fn from_toml_file(path: &Path) -> Result<Limits, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }
}

impl LimitsFile {
    /// Whether the limits file at `path` has the table `name` (`ride`: a [`LimitsFile`]
    /// fills a missing table with its defaults, which `limits` must tell from a given one).
    /// `false` for a file that cannot be read or parsed (its reader reports why).
    #[must_use]
    pub fn has_table(path: &Path, name: &str) -> bool {
        std::fs::read_to_string(path)
            .ok()
            .and_then(|text| text.parse::<toml::Table>().ok())
            .is_some_and(|t| t.contains_key(name))
    }
}

/// Every check of `limits` on `platform` (`roverdyn_design::check`), its errors as the
/// scenario reports them.
///
/// # Errors
/// [`ScenarioError::Range`] for limits out of range or an analysis that fails,
/// [`ScenarioError::GridPoint`] naming the angles of an envelope point whose analysis fails.
pub fn check(platform: &Platform, limits: &Limits) -> Result<CheckReport, ScenarioError> {
    roverdyn::design::check(platform, limits).map_err(design_error)
}

/// The JSON document: `checks` = list of {`name`, `value`, `limit`, `pass`, `detail`}, `pass`.
#[must_use]
pub fn check_json(report: &CheckReport) -> String {
    let mut out = serde_json::to_string_pretty(&check_document(report)).unwrap_or_default();
    out.push('\n');
    out
}

/// The document of [`check_json`] as a value.
#[must_use]
pub fn check_document(report: &CheckReport) -> serde_json::Value {
    let linear = report.ride_lift.as_ref().map(|l| l.linear_valid());
    let checks: Vec<_> = report
        .results
        .iter()
        .map(|r| {
            let mut entry = json!({
                "name": r.name,
                "value": r.value,
                "limit": r.limit,
                "pass": r.pass,
                "detail": r.detail,
            });
            // Beside every frequency-domain ride result: whether it is inside the linear range;
            // the time domain's, with unilateral contact, are not linear answers.
            if r.name.ends_with("(time domain)") {
                entry["time_domain"] = json!(true);
            } else if let (Some(valid), true) = (linear, r.name.starts_with("ride ")) {
                entry["linear_valid"] = json!(valid);
            }
            entry
        })
        .collect();
    json!({ "checks": checks, "pass": report.passed() })
}

/// The warning a check's ride gets when its largest lift ratio is above 1/3 (see
/// [`crate::linear_range_warning`]).
#[must_use]
pub fn check_warning(report: &CheckReport) -> Option<String> {
    let lift = report.ride_lift.as_ref().filter(|l| !l.linear_valid())?;
    Some(format!(
        "[ride]: {}",
        crate::comfort::linear_range_warning(lift.ratio, lift.speed, &lift.suspension)
    ))
}

/// One line per check: name, value, limit, PASS/FAIL, detail; then the verdict.
#[must_use]
pub fn check_text(model: &Path, report: &CheckReport) -> String {
    let results = &report.results;
    let mut out = format!("roverdyn check: {}\n\n", model.display());
    let width = results
        .iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(18);
    for r in results {
        let _ = writeln!(
            out,
            "  {:<width$} {:>12.6} {:>7} {:<10} {}  {}",
            r.name,
            r.value,
            r.relation.symbol(),
            roverdyn_num::num(&r.limit),
            if r.pass { "PASS" } else { "FAIL" },
            r.detail
        );
    }
    let failed = report.failed();
    let _ = writeln!(
        out,
        "\n{}",
        if failed == 0 {
            "all checks pass".to_string()
        } else {
            format!("{failed} of {} checks fail", results.len())
        }
    );
    out
}
