//! `roverdyn comfort`: the random-road ride of a model at one speed, ISO 2631-1 weighted at a
//! point — the request ([`ComfortRequest`]), and the JSON document and text of its answer
//! ([`ComfortReport`], keys exact: docs/cli.md, "comfort").

use std::fmt::Write as _;

use roverdyn::comfort::comfort_label;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use serde_json::{Map, Value, json};

use crate::error::ScenarioError;

/// Which rigid body a comfort or output point rides on, by name: `platform`, `tower` or a
/// payload's name.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct BodyName(pub String);

impl std::str::FromStr for BodyName {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, String> {
        if name.is_empty() {
            Err("a body name is platform, tower or a payload's name".into())
        } else {
            Ok(Self(name.to_string()))
        }
    }
}

impl BodyName {
    /// Its name in files, flags and documents.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.0
    }

    /// The default body: the tower when there is one, else the platform.
    #[must_use]
    pub fn default_for(platform: &Platform) -> Self {
        Self(roverdyn::design::default_body(platform).to_string())
    }
}

/// The frame of `body` (default: the tower when there is one, else the platform) and the
/// body's centre of mass (the default point on it) \[m from S\].
///
/// # Errors
/// [`ScenarioError::NoTower`] for the tower of a model without one,
/// [`ScenarioError::UnknownBody`] for a name that is no rigid body of the model.
pub fn frame_of(
    platform: &Platform,
    layout: &Layout,
    body: Option<&BodyName>,
) -> Result<(roverdyn::kinematics::BodyFrame, [f64; 3]), ScenarioError> {
    let body = body
        .cloned()
        .unwrap_or_else(|| BodyName::default_for(platform));
    roverdyn::design::body_frame(platform, layout, body.name()).map_err(|e| match e {
        roverdyn::design::DesignError::NoSuchBody { name, .. } if name == "tower" => {
            ScenarioError::NoTower {
                what: "--body tower needs".into(),
            }
        }
        roverdyn::design::DesignError::NoSuchBody { name, known } => {
            ScenarioError::UnknownBody { name, known }
        }
        other => ScenarioError::Range {
            place: "--body".into(),
            message: other.to_string(),
        },
    })
}

pub use roverdyn::design::ComfortRequest;

/// The answer: the ride (`roverdyn_design::Comfort`: spectra, point, body) and the request.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortReport {
    /// The request.
    pub request: ComfortRequest,
    /// The ride at the point.
    pub comfort: roverdyn::design::Comfort,
}

impl ComfortReport {
    /// Computes the ride of `platform` for `request` (`roverdyn_design::comfort`).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a bad class, speed or correlation (naming the flag),
    /// [`ScenarioError::NotFinite`] for a point, [`ScenarioError::NoTower`] for `--body tower`
    /// without a tower, [`ScenarioError::UnknownBody`]; the ride's own errors.
    pub fn compute(platform: &Platform, request: &ComfortRequest) -> Result<Self, ScenarioError> {
        use roverdyn::design::DesignError;
        if let Some(v) = request.point.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ScenarioError::NotFinite {
                place: "--point".into(),
                value: *v,
            });
        }
        let range = |place: &str, message: String| ScenarioError::Range {
            place: place.into(),
            message,
        };
        let comfort = roverdyn::design::comfort(platform, request).map_err(|e| match e {
            DesignError::Request { what, reason } => range(&format!("--{what}"), reason),
            DesignError::NoSuchBody { name, .. } if name == "tower" => ScenarioError::NoTower {
                what: "--body tower needs".into(),
            },
            DesignError::NoSuchBody { name, known } => ScenarioError::UnknownBody { name, known },
            DesignError::Equations(message) => range("the model", message),
            other => range("comfort", other.to_string()),
        })?;
        Ok(Self {
            request: request.clone(),
            comfort,
        })
    }

    /// Unweighted r.m.s. of the point's acceleration: vertical, longitudinal, lateral \[m/s²\].
    #[must_use]
    pub fn acceleration_rms(&self) -> [f64; 3] {
        self.comfort.acceleration_rms()
    }

    /// Weighted r.m.s. (Wk vertical, Wd horizontal) and the total √Σ a_w² (k = 1) \[m/s²\].
    #[must_use]
    pub fn weighted_rms(&self) -> [f64; 4] {
        self.comfort.weighted_rms()
    }

    /// The largest ratio of dynamic to static contact load and that suspension's label.
    #[must_use]
    pub fn largest_lift_ratio(&self) -> Option<(f64, &str)> {
        self.comfort.largest_lift_ratio()
    }

    /// Whether the ride is inside the linear range (every lift ratio ≤ 1/3, see
    /// [`roverdyn::design::LINEAR_LIFT_RATIO`]).
    #[must_use]
    pub fn linear_valid(&self) -> bool {
        self.comfort.linear_valid()
    }

    /// The warning a ride outside the linear range gets (naming the suspension and speed).
    #[must_use]
    pub fn linear_warning(&self) -> Option<String> {
        let (ratio, label) = self.largest_lift_ratio()?;
        (!self.linear_valid()).then(|| linear_range_warning(ratio, self.request.speed, label))
    }

    /// The JSON document (keys exact), pretty-printed with a final newline.
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = serde_json::to_string_pretty(&self.document()).unwrap_or_default();
        out.push('\n');
        out
    }

    /// The JSON document as a value (what [`ComfortReport::to_json`] prints).
    #[must_use]
    pub fn document(&self) -> Value {
        let r = &self.comfort.ride;
        let [av, ax, ay] = self.acceleration_rms();
        let [wv, wx, wy, total] = self.weighted_rms();
        let mut coordinates = Map::new();
        for (name, psd) in self.comfort.names.iter().zip(&r.coordinates) {
            coordinates.insert(
                name.clone(),
                json!({
                    "displacement_rms": r.rms(psd),
                    "velocity_rms": r.rms_derivative(psd, 1),
                    "acceleration_rms": r.rms_derivative(psd, 2),
                }),
            );
        }
        let mut suspensions = Map::new();
        for s in &r.suspensions {
            suspensions.insert(
                s.label.clone(),
                json!({
                    "travel_rms": r.rms(&s.travel),
                    "dynamic_load_rms": r.rms(&s.load),
                    "static_load": s.static_load,
                }),
            );
        }
        json!({
            "speed": self.request.speed,
            "class": self.request.class.trim().to_ascii_uppercase(),
            "point": { "body": self.comfort.body, "position": self.comfort.point },
            "acceleration_rms": { "vertical": av, "longitudinal": ax, "lateral": ay },
            "weighted_rms": { "vertical": wv, "longitudinal": wx, "lateral": wy, "total": total },
            "comfort": comfort_label(total),
            "linear_valid": self.linear_valid(),
            "coordinates": Value::Object(coordinates),
            "suspensions": Value::Object(suspensions),
            "spectrum": {
                "frequency_hz": r.frequency_hz,
                "vertical_acceleration_psd": r.point[0],
            },
        })
    }

    /// The readable summary.
    #[must_use]
    pub fn text(&self, model: &std::path::Path) -> String {
        let r = &self.comfort.ride;
        let [av, ax, ay] = self.acceleration_rms();
        let [wv, wx, wy, total] = self.weighted_rms();
        let mut out = String::new();
        let (lo, hi) = (r.frequency_hz[0], r.frequency_hz[r.frequency_hz.len() - 1]);
        let _ = writeln!(
            out,
            "roverdyn comfort: {} on an ISO 8608 class {} road at {} m/s (tracks' correlation {}; {lo:.4}..{hi:.4} Hz)\n",
            model.display(),
            self.request.class.trim().to_ascii_uppercase(),
            roverdyn_num::num(&self.request.speed),
            roverdyn_num::num(&self.request.correlation)
        );
        let [x, y, z] = self.comfort.point;
        let _ = writeln!(
            out,
            "Point on the {} at x = {} m, y = {} m, z = {} m (platform axes from S)",
            self.comfort.body,
            roverdyn_num::num(&x),
            roverdyn_num::num(&y),
            roverdyn_num::num(&z)
        );
        let _ = writeln!(
            out,
            "  {:<14} {:>14} {:>16}",
            "acceleration", "r.m.s. [m/s²]", "weighted [m/s²]"
        );
        for (name, a, w, filter) in [
            ("vertical", av, wv, "Wk"),
            ("longitudinal", ax, wx, "Wd"),
            ("lateral", ay, wy, "Wd"),
        ] {
            let _ = writeln!(out, "  {name:<14} {a:>14.6} {w:>12.6} ({filter})");
        }
        let _ = writeln!(
            out,
            "  total weighted (k = 1): {total:.6} m/s²: {} (ISO 2631-1 Annex C)\n",
            comfort_label(total)
        );
        let _ = writeln!(
            out,
            "Coordinates  {:>16} {:>16} {:>16}",
            "displacement", "velocity", "acceleration"
        );
        for (name, psd) in self.comfort.names.iter().zip(&r.coordinates) {
            let _ = writeln!(
                out,
                "  {name:<10} {:>16.6e} {:>16.6e} {:>16.6e}",
                r.rms(psd),
                r.rms_derivative(psd, 1),
                r.rms_derivative(psd, 2)
            );
        }
        let _ = writeln!(
            out,
            "\nSuspensions  {:>14} {:>18} {:>14} {:>11}",
            "travel [m]", "dynamic load [N]", "static [N]", "lift ratio"
        );
        for s in &r.suspensions {
            let load = r.rms(&s.load);
            // Without a static load (no gravity) there is no ratio to give.
            let ratio = if s.static_load > 0.0 {
                format!("{:.4}", load / s.static_load)
            } else {
                "-".to_string()
            };
            let _ = writeln!(
                out,
                "  {:<10} {:>14.6e} {:>18.4} {:>14.4} {ratio:>11}",
                s.label,
                r.rms(&s.travel),
                load,
                s.static_load,
            );
        }
        out
    }
}

/// The warning for a ride whose largest lift ratio `ratio` (on suspension `label` at `speed`
/// m/s) is above 1/3: its numbers come from a linear model whose road pulls as readily as it
/// pushes, and that wheel leaves the road.
#[must_use]
pub fn linear_range_warning(ratio: f64, speed: f64, label: &str) -> String {
    format!(
        "suspension {label} at {} m/s: lift ratio {ratio:.3} > 1/3 (its contact load's r.m.s. \
         is more than a third of the static load: the wheel leaves the road beyond three \
         standard deviations); the ride's numbers, from the linear model whose road also \
         pulls, are outside their range (linear_valid: false)",
        roverdyn_num::num(&speed)
    )
}
