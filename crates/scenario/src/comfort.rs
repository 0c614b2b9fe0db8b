//! `roverdyn comfort`: the random-road ride of a model at one speed, ISO 2631-1 weighted at a
//! point — the request ([`ComfortRequest`]), and the JSON document and text of its answer
//! ([`ComfortReport`], keys exact: docs/cli.md, "comfort").

use std::fmt::Write as _;

use roverdyn::comfort::{Point, RandomRoad, Ride, WD, WK, comfort_label, ride};
use roverdyn::excitation::Iso8608;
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
        Self(
            if platform.tower().is_some() {
                "tower"
            } else {
                "platform"
            }
            .to_string(),
        )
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
    let name = body.name();
    let centre = platform.centre_of_mass_of(name);
    match (layout.frame_of(name), centre) {
        (Some(frame), Some(centre)) => Ok((frame, centre)),
        _ if name == "tower" => Err(ScenarioError::NoTower {
            what: "--body tower needs".into(),
        }),
        _ => {
            let known: Vec<&str> = layout
                .bodies()
                .iter()
                .filter(|b| b.frame().is_some())
                .map(|b| b.name.as_str())
                .collect();
            Err(ScenarioError::UnknownBody {
                name: name.to_string(),
                known: known.join(", "),
            })
        }
    }
}

/// What to compute: the road class and speed, the tracks' correlation, the point.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortRequest {
    /// ISO 8608 class letter.
    pub class: String,
    /// Speed \[m/s\].
    pub speed: f64,
    /// Correlation ρ of the two tracks, in \[0, 1\].
    pub correlation: f64,
    /// The point \[m, platform axes from S\]; `None`: the tower's centre of mass with a
    /// tower, else S.
    pub point: Option<[f64; 3]>,
    /// Its body; `None`: the tower with a tower, else the platform.
    pub body: Option<BodyName>,
    /// Frequencies of the grid.
    pub frequencies: usize,
}

/// The answer: the ride spectra and the point they were taken at.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortReport {
    /// The request.
    pub request: ComfortRequest,
    /// The body and point used.
    pub body: BodyName,
    /// The point used \[m\].
    pub point: [f64; 3],
    /// Coordinate names.
    pub names: Vec<String>,
    /// The spectra.
    pub ride: Ride,
}

impl ComfortReport {
    /// Computes the ride of `platform` for `request`.
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a bad class, speed, correlation, point or body;
    /// [`ScenarioError::NoTower`] for `--body tower` without a tower; the ride's own errors.
    pub fn compute(platform: &Platform, request: &ComfortRequest) -> Result<Self, ScenarioError> {
        let range = |place: &str, message: String| ScenarioError::Range {
            place: place.into(),
            message,
        };
        let mut iso =
            Iso8608::class(&request.class, 1).map_err(|e| range("--class", e.to_string()))?;
        if !(request.speed.is_finite() && request.speed > 0.0) {
            return Err(range(
                "--speed",
                format!("must be > 0 m/s, got {}", request.speed),
            ));
        }
        if !(0.0..=1.0).contains(&request.correlation) {
            return Err(range(
                "--correlation",
                format!("must be in [0, 1], got {}", request.correlation),
            ));
        }
        if let Some(v) = request.point.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ScenarioError::NotFinite {
                place: "--point".into(),
                value: *v,
            });
        }
        iso.correlation = request.correlation;
        let layout = Layout::of(platform);
        let body = request
            .body
            .clone()
            .unwrap_or_else(|| BodyName::default_for(platform));
        let (frame, centre) = frame_of(platform, &layout, Some(&body))?;
        let point = request.point.unwrap_or(centre);
        let system = platform
            .linear_system()
            .map_err(|e| range("the model", e.to_string()))?;
        let road = RandomRoad {
            iso,
            speed: request.speed,
        };
        let ride = ride(
            &system,
            &layout,
            platform,
            &road,
            &Point {
                frame,
                position: point,
            },
            request.frequencies,
        )
        .map_err(|e| range("comfort", e.to_string()))?;
        let report = Self {
            request: request.clone(),
            body,
            point,
            names: layout.names().into_iter().map(String::from).collect(),
            ride,
        };
        if let Some(v) = report.numbers().find(|v| !v.is_finite()) {
            return Err(range(
                "comfort",
                format!("a result is not finite ({v}); the model is too ill-conditioned"),
            ));
        }
        Ok(report)
    }

    /// Unweighted r.m.s. of the point's acceleration: vertical, longitudinal, lateral \[m/s²\].
    #[must_use]
    pub fn acceleration_rms(&self) -> [f64; 3] {
        let r = &self.ride;
        [0, 1, 2].map(|a| r.rms(&r.point[a]))
    }

    /// Weighted r.m.s. (Wk vertical, Wd horizontal) and the total √Σ a_w² (k = 1) \[m/s²\].
    #[must_use]
    pub fn weighted_rms(&self) -> [f64; 4] {
        let r = &self.ride;
        let v = r.weighted_rms(&r.point[0], &WK);
        let x = r.weighted_rms(&r.point[1], &WD);
        let y = r.weighted_rms(&r.point[2], &WD);
        [v, x, y, (v * v + x * x + y * y).sqrt()]
    }

    /// The largest ratio of dynamic (r.m.s.) to static contact load over the suspensions with
    /// a static load, and that suspension's label: the wheel-lift risk.
    #[must_use]
    pub fn largest_lift_ratio(&self) -> Option<(f64, &str)> {
        let r = &self.ride;
        r.suspensions
            .iter()
            .filter(|s| s.static_load > 0.0)
            .map(|s| (r.rms(&s.load) / s.static_load, s.label.as_str()))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Every number the documents print.
    fn numbers(&self) -> impl Iterator<Item = f64> + '_ {
        let r = &self.ride;
        self.acceleration_rms()
            .into_iter()
            .chain(self.weighted_rms())
            .chain(r.coordinates.iter().map(|c| r.rms(c)))
            .chain(r.coordinates.iter().map(|c| r.rms_derivative(c, 2)))
            .chain(
                r.suspensions
                    .iter()
                    .flat_map(|s| [r.rms(&s.travel), r.rms(&s.load), s.static_load]),
            )
            .chain(r.point[0].iter().copied())
    }

    /// The JSON document (keys exact), pretty-printed with a final newline.
    #[must_use]
    pub fn to_json(&self) -> String {
        let r = &self.ride;
        let [av, ax, ay] = self.acceleration_rms();
        let [wv, wx, wy, total] = self.weighted_rms();
        let mut coordinates = Map::new();
        for (name, psd) in self.names.iter().zip(&r.coordinates) {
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
        let doc = json!({
            "speed": self.request.speed,
            "class": self.request.class.trim().to_ascii_uppercase(),
            "point": { "body": self.body.name(), "position": self.point },
            "acceleration_rms": { "vertical": av, "longitudinal": ax, "lateral": ay },
            "weighted_rms": { "vertical": wv, "longitudinal": wx, "lateral": wy, "total": total },
            "comfort": comfort_label(total),
            "coordinates": Value::Object(coordinates),
            "suspensions": Value::Object(suspensions),
            "spectrum": {
                "frequency_hz": r.frequency_hz,
                "vertical_acceleration_psd": r.point[0],
            },
        });
        let mut out = serde_json::to_string_pretty(&doc).unwrap_or_default();
        out.push('\n');
        out
    }

    /// The readable summary.
    #[must_use]
    pub fn text(&self, model: &std::path::Path) -> String {
        let r = &self.ride;
        let [av, ax, ay] = self.acceleration_rms();
        let [wv, wx, wy, total] = self.weighted_rms();
        let mut out = String::new();
        let (lo, hi) = (r.frequency_hz[0], r.frequency_hz[r.frequency_hz.len() - 1]);
        let _ = writeln!(
            out,
            "roverdyn comfort: {} on an ISO 8608 class {} road at {} m/s (tracks' correlation {}; {lo:.4}..{hi:.4} Hz)\n",
            model.display(),
            self.request.class.trim().to_ascii_uppercase(),
            self.request.speed,
            self.request.correlation
        );
        let [x, y, z] = self.point;
        let _ = writeln!(
            out,
            "Point on the {} at x = {x} m, y = {y} m, z = {z} m (platform axes from S)",
            self.body.name()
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
        for (name, psd) in self.names.iter().zip(&r.coordinates) {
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
