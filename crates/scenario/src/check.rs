//! `roverdyn check`: design limits (a limits file, every key optional) checked on a model, with
//! a verdict a CI pipeline can use. Format: docs/cli.md, "check".
//!
//! Checks, each with its value, limit and verdict:
//! - `separation`: the smallest relative gap (ω_{j+1} − ω_j)/ω_j between adjacent natural
//!   frequencies ≥ `min_separation` (default 0.10) — the beating risk, with the pair and its beat
//!   period 2π/Δω;
//! - `damping`: the smallest ζ of the damped modes ≥ `min_damping` (default 0.05);
//! - `band <name>`: no natural frequency inside \[`from_hz`, `to_hz`\] (none by default);
//! - `ride weighted_rms` and `ride lift_ratio`: over a grid of speeds on an ISO 8608 road (default
//!   class C, 0.5–3 m/s, 26 speeds), the total ISO 2631-1 weighted r.m.s. at the comfort point ≤
//!   `max_weighted_rms` (default 0.8 m/s²) and every suspension's dynamic/static contact load ≤
//!   `max_lift_ratio` (default 0.33);
//! - `static sag` and `static tilt`: |y_st| ≤ `max_sag` (default 0.02 m) and the largest static
//!   pitch or roll of the platform and the tower ≤ `max_tilt_deg` (default 1°).
//!
//! With a tower, the modal checks run at every point of the tower's envelope
//! (`[tower_envelope]`, default azimuth 0–360° and elevation 0–60°, every 15°) and report the worst
//! point; the static equilibrium does not depend on the angles (both parts share G).

use std::fmt::Write as _;
use std::path::Path;

use roverdyn::kinematics::Layout;
use roverdyn::lagrange::TurningTower;
use roverdyn::modal::ModalOptions;
use roverdyn::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::error::ScenarioError;
use crate::map::{Point, compute, damping_ratios};
use crate::{ComfortReport, ComfortRequest};

/// A limits file. Every key is optional; the defaults are in the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Smallest relative gap between adjacent natural frequencies.
    #[serde(default = "default_separation")]
    pub min_separation: f64,
    /// Smallest damping ratio of any damped mode.
    #[serde(default = "default_damping")]
    pub min_damping: f64,
    /// Frequency bands the natural frequencies must stay out of.
    #[serde(default)]
    pub band: Vec<Band>,
    /// Random-road limits.
    #[serde(default)]
    pub ride: RideLimits,
    /// Static limits.
    #[serde(default, rename = "static")]
    pub statics: StaticLimits,
    /// The tower's angles the modal checks cover.
    #[serde(default)]
    pub tower_envelope: Envelope,
}

/// A band to keep free of natural frequencies \[Hz\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Band {
    /// Its name in the report.
    pub name: String,
    /// Lower edge \[Hz\].
    pub from_hz: f64,
    /// Upper edge \[Hz\].
    pub to_hz: f64,
}

/// `[ride]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RideLimits {
    /// ISO 8608 class.
    #[serde(default = "default_class")]
    pub class: String,
    /// Speed range \[m/s\], both ends included.
    #[serde(default = "default_speeds")]
    pub speed: [f64; 2],
    /// Speeds of the grid.
    #[serde(default = "default_speed_points")]
    pub points: usize,
    /// Correlation of the tracks.
    #[serde(default)]
    pub correlation: f64,
    /// Largest total weighted r.m.s. at the comfort point \[m/s²\].
    #[serde(default = "default_weighted")]
    pub max_weighted_rms: f64,
    /// Largest dynamic/static contact load of any suspension.
    #[serde(default = "default_lift")]
    pub max_lift_ratio: f64,
}

/// `[static]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticLimits {
    /// Largest static sag |y_st| \[m\].
    #[serde(default = "default_sag")]
    pub max_sag: f64,
    /// Largest static pitch or roll of the platform and the tower \[deg\].
    #[serde(default = "default_tilt")]
    pub max_tilt_deg: f64,
}

/// `[tower_envelope]`: the grid of the tower's angles \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    /// Azimuth range.
    #[serde(default = "default_azimuths")]
    pub azimuth_deg: [f64; 2],
    /// Elevation range.
    #[serde(default = "default_elevations")]
    pub elevation_deg: [f64; 2],
    /// Grid step of both.
    #[serde(default = "default_step")]
    pub step_deg: f64,
}

fn default_separation() -> f64 {
    0.10
}
fn default_damping() -> f64 {
    0.05
}
fn default_class() -> String {
    "C".into()
}
fn default_speeds() -> [f64; 2] {
    [0.5, 3.0]
}
fn default_speed_points() -> usize {
    26
}
fn default_weighted() -> f64 {
    0.8
}
fn default_lift() -> f64 {
    0.33
}
fn default_sag() -> f64 {
    0.02
}
fn default_tilt() -> f64 {
    1.0
}
fn default_azimuths() -> [f64; 2] {
    [0.0, 360.0]
}
fn default_elevations() -> [f64; 2] {
    [0.0, 60.0]
}
fn default_step() -> f64 {
    15.0
}

impl Default for RideLimits {
    fn default() -> Self {
        Self {
            class: default_class(),
            speed: default_speeds(),
            points: default_speed_points(),
            correlation: 0.0,
            max_weighted_rms: default_weighted(),
            max_lift_ratio: default_lift(),
        }
    }
}

impl Default for StaticLimits {
    fn default() -> Self {
        Self {
            max_sag: default_sag(),
            max_tilt_deg: default_tilt(),
        }
    }
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            azimuth_deg: default_azimuths(),
            elevation_deg: default_elevations(),
            step_deg: default_step(),
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            min_separation: default_separation(),
            min_damping: default_damping(),
            band: Vec::new(),
            ride: RideLimits::default(),
            statics: StaticLimits::default(),
            tower_envelope: Envelope::default(),
        }
    }
}

impl Limits {
    /// Parses a limits file; `path` names it in messages.
    ///
    /// # Errors
    /// [`ScenarioError::Syntax`] naming line, column and key; [`ScenarioError::Range`] for a
    /// value out of its range (a negative limit, an empty band or speed range, a grid of fewer
    /// than one point).
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let limits: Self = crate::file::parse_toml(text, path)?;
        limits.validate(path)?;
        Ok(limits)
    }

    /// Reads and parses a limits file.
    ///
    /// # Errors
    /// [`ScenarioError::Read`] if it cannot be read, else as [`Limits::from_toml_str`].
    pub fn from_toml_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    fn validate(&self, path: &Path) -> Result<(), ScenarioError> {
        let bad = |key: &str, message: String| ScenarioError::Range {
            place: format!("{}: {key}", path.display()),
            message,
        };
        let non_negative = [
            ("min_separation", self.min_separation),
            ("min_damping", self.min_damping),
            ("ride.max_weighted_rms", self.ride.max_weighted_rms),
            ("ride.max_lift_ratio", self.ride.max_lift_ratio),
            ("ride.correlation", self.ride.correlation),
            ("static.max_sag", self.statics.max_sag),
            ("static.max_tilt_deg", self.statics.max_tilt_deg),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(key, format!("must be finite and >= 0, got {v}")));
            }
        }
        if self.ride.correlation > 1.0 {
            return Err(bad(
                "ride.correlation",
                format!("must be in [0, 1], got {}", self.ride.correlation),
            ));
        }
        for (i, b) in self.band.iter().enumerate() {
            if !(b.from_hz.is_finite()
                && b.to_hz.is_finite()
                && 0.0 <= b.from_hz
                && b.from_hz < b.to_hz)
            {
                return Err(bad(
                    &format!("band {}", i + 1),
                    format!(
                        "needs 0 <= from_hz < to_hz, got {} .. {}",
                        b.from_hz, b.to_hz
                    ),
                ));
            }
        }
        let [lo, hi] = self.ride.speed;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(bad(
                "ride.speed",
                format!("needs 0 < FROM <= TO m/s, got [{lo}, {hi}]"),
            ));
        }
        if !(1..=1000).contains(&self.ride.points) {
            return Err(bad(
                "ride.points",
                format!("must be 1..=1000, got {}", self.ride.points),
            ));
        }
        let e = &self.tower_envelope;
        for (key, [a, b]) in [
            ("tower_envelope.azimuth_deg", e.azimuth_deg),
            ("tower_envelope.elevation_deg", e.elevation_deg),
        ] {
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(bad(key, format!("needs finite FROM <= TO, got [{a}, {b}]")));
            }
        }
        if !(e.step_deg.is_finite() && e.step_deg > 0.0) {
            return Err(bad(
                "tower_envelope.step_deg",
                format!("must be > 0, got {}", e.step_deg),
            ));
        }
        let points = ((e.azimuth_deg[1] - e.azimuth_deg[0]) / e.step_deg + 1.0)
            * ((e.elevation_deg[1] - e.elevation_deg[0]) / e.step_deg + 1.0);
        if points > crate::map::MAX_POINTS as f64 {
            return Err(bad(
                "tower_envelope.step_deg",
                format!("{points} grid points, more than {}", crate::map::MAX_POINTS),
            ));
        }
        Ok(())
    }
}

/// One check's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckResult {
    /// `separation`, `damping`, `band <name>`, `ride weighted_rms`, ….
    pub name: String,
    /// The value found (the worst over the envelope or the speed grid).
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// Whether it holds.
    pub pass: bool,
    /// Where the worst case is and what it means.
    pub detail: String,
}

/// Every check of `limits` on `platform`.
///
/// # Errors
/// [`ScenarioError`] from an analysis that fails (an invalid model or a grid point whose
/// analysis fails).
pub fn check(platform: &Platform, limits: &Limits) -> Result<Vec<CheckResult>, ScenarioError> {
    let system = platform.linear_system().map_err(|e| ScenarioError::Range {
        place: "the model".into(),
        message: e.to_string(),
    })?;
    let points = modal_points(platform, &system, &limits.tower_envelope)?;
    let at = |p: &Point| {
        if platform.tower().is_some() {
            format!(
                " at azimuth {} deg, elevation {} deg",
                p.azimuth, p.elevation
            )
        } else {
            String::new()
        }
    };
    let mut out = Vec::new();
    // Separation: the smallest relative gap of adjacent frequencies over the envelope.
    let mut worst: Option<(f64, usize, &Point)> = None;
    for p in &points {
        for j in 1..p.omega.len() {
            let gap = (p.omega[j] - p.omega[j - 1]) / p.omega[j - 1];
            if worst.is_none_or(|(g, _, _)| gap < g) {
                worst = Some((gap, j, p));
            }
        }
    }
    if let Some((gap, j, p)) = worst {
        let delta = p.omega[j] - p.omega[j - 1];
        out.push(CheckResult {
            name: "separation".into(),
            value: gap,
            limit: limits.min_separation,
            pass: gap >= limits.min_separation,
            detail: format!(
                "omega_{j} = {:.4} and omega_{} = {:.4} rad/s{}: beat period 2 pi/gap = {}",
                p.omega[j - 1],
                j + 1,
                p.omega[j],
                at(p),
                // Equal frequencies (a repeated mode) have no finite beat period.
                if delta > 0.0 {
                    format!("{:.3} s", std::f64::consts::TAU / delta)
                } else {
                    "unbounded (equal frequencies)".to_string()
                }
            ),
        });
    }
    // Damping: the smallest ζ over the envelope.
    if let Some((zeta, j, p)) = points
        .iter()
        .flat_map(|p| p.zeta.iter().enumerate().map(move |(j, z)| (*z, j, p)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
    {
        out.push(CheckResult {
            name: "damping".into(),
            value: zeta,
            limit: limits.min_damping,
            pass: zeta >= limits.min_damping,
            detail: format!("mode {} (ascending omega_n){}", j + 1, at(p)),
        });
    }
    // Bands: the natural frequency nearest to each band.
    for band in &limits.band {
        let centre = 0.5 * (band.from_hz + band.to_hz);
        let nearest = points
            .iter()
            .flat_map(|p| {
                p.omega
                    .iter()
                    .enumerate()
                    .map(move |(j, w)| (w / std::f64::consts::TAU, j, p))
            })
            .min_by(|a, b| (a.0 - centre).abs().total_cmp(&(b.0 - centre).abs()));
        if let Some((f, j, p)) = nearest {
            let inside = (band.from_hz..=band.to_hz).contains(&f);
            out.push(CheckResult {
                name: format!("band {}", band.name),
                value: f,
                limit: if f < centre { band.from_hz } else { band.to_hz },
                pass: !inside,
                detail: format!(
                    "f_{} = {f:.4} Hz{} is the nearest to {} .. {} Hz{}",
                    j + 1,
                    at(p),
                    band.from_hz,
                    band.to_hz,
                    if inside { ": inside the band" } else { "" }
                ),
            });
        }
    }
    out.extend(ride_checks(platform, &limits.ride)?);
    out.extend(static_checks(platform, &system, &limits.statics));
    Ok(out)
}

/// The undamped frequencies and damping ratios at every point of the tower's envelope, or of
/// the model as it is without a tower.
fn modal_points(
    platform: &Platform,
    system: &LinearSystem,
    envelope: &Envelope,
) -> Result<Vec<Point>, ScenarioError> {
    let Some(turning) = TurningTower::new(platform) else {
        let a =
            roverdyn::modal::ModalAnalysis::of(system, &ModalOptions::default()).map_err(|e| {
                ScenarioError::Range {
                    place: "the model".into(),
                    message: e.to_string(),
                }
            })?;
        return Ok(vec![Point {
            azimuth: 0.0,
            elevation: 0.0,
            omega: a.undamped.iter().map(|m| m.omega).collect(),
            zeta: damping_ratios(&a),
        }]);
    };
    let grid = |[from, to]: [f64; 2]| -> Vec<f64> {
        let n = ((to - from) / envelope.step_deg).floor() as usize;
        let mut values: Vec<f64> = (0..=n)
            .map(|k| from + k as f64 * envelope.step_deg)
            .collect();
        if values.last().is_some_and(|v| *v < to) {
            values.push(to);
        }
        values
    };
    let angles: Vec<(f64, f64)> = grid(envelope.elevation_deg)
        .into_iter()
        .flat_map(|el| {
            grid(envelope.azimuth_deg)
                .into_iter()
                .map(move |az| (az, el))
        })
        .collect();
    compute(&turning, system, &angles)
}

/// The ride at one speed of the grid: the total weighted r.m.s., the comfort point's body, and
/// the largest lift ratio with its suspension.
struct SpeedRide {
    total: f64,
    body: String,
    lift: Option<(f64, String)>,
}

fn ride_checks(platform: &Platform, ride: &RideLimits) -> Result<Vec<CheckResult>, ScenarioError> {
    let [lo, hi] = ride.speed;
    let speeds: Vec<f64> = (0..ride.points)
        .map(|k| {
            if ride.points == 1 {
                lo
            } else {
                lo + (hi - lo) * k as f64 / (ride.points - 1) as f64
            }
        })
        .collect();
    // Each speed's (total weighted r.m.s., comfort body, the largest lift ratio and its
    // suspension), the speeds shared among the cores.
    let per_speed = |speed: f64| -> Result<SpeedRide, ScenarioError> {
        let report = ComfortReport::compute(
            platform,
            &ComfortRequest {
                class: ride.class.clone(),
                speed,
                correlation: ride.correlation,
                point: None,
                body: None,
                frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
            },
        )?;
        let lift = report
            .largest_lift_ratio()
            .map(|(ratio, label)| (ratio, label.to_string()));
        Ok(SpeedRide {
            total: report.weighted_rms()[3],
            body: report.comfort.body.clone(),
            lift,
        })
    };
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let chunk = speeds.len().div_ceil(threads).max(1);
    let results: Vec<SpeedRide> = std::thread::scope(|scope| {
        let handles: Vec<_> = speeds
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|&v| per_speed(v))
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .collect();
        let mut all = Vec::with_capacity(speeds.len());
        for h in handles {
            let part = h.join().map_err(|_| ScenarioError::Range {
                place: "check".into(),
                message: "a ride thread failed".into(),
            })?;
            all.extend(part?);
        }
        Ok::<_, ScenarioError>(all)
    })?;
    let mut weighted: Option<(f64, f64, String)> = None;
    let mut lift: Option<(f64, f64, String)> = None;
    for (
        &speed,
        SpeedRide {
            total,
            body,
            lift: worst,
        },
    ) in speeds.iter().zip(results)
    {
        if weighted.as_ref().is_none_or(|(v, _, _)| total > *v) {
            weighted = Some((total, speed, body));
        }
        if let Some((ratio, label)) = worst {
            if lift.as_ref().is_none_or(|(v, _, _)| ratio > *v) {
                lift = Some((ratio, speed, label));
            }
        }
    }
    let mut out = Vec::new();
    if let Some((value, speed, body)) = weighted {
        out.push(CheckResult {
            name: "ride weighted_rms".into(),
            value,
            limit: ride.max_weighted_rms,
            pass: value <= ride.max_weighted_rms,
            detail: format!(
                "worst at {speed} m/s on class {} ({} speeds {lo}..{hi} m/s), at the {body}'s comfort point: {}",
                ride.class.trim().to_ascii_uppercase(),
                speeds.len(),
                roverdyn::comfort::comfort_label(value)
            ),
        });
    }
    if let Some((value, speed, label)) = lift {
        out.push(CheckResult {
            name: "ride lift_ratio".into(),
            value,
            limit: ride.max_lift_ratio,
            pass: value <= ride.max_lift_ratio,
            detail: format!(
                "suspension {label} at {speed} m/s (dynamic r.m.s. / static contact load)"
            ),
        });
    }
    Ok(out)
}

fn static_checks(
    platform: &Platform,
    system: &LinearSystem,
    limits: &StaticLimits,
) -> Vec<CheckResult> {
    let q = system.static_equilibrium();
    let layout = Layout::of(platform);
    let mut tilts = vec![("platform pitch", q[1]), ("platform roll", q[2])];
    if let Some(f) = layout.tower_frame() {
        tilts.extend([("tower pitch", q[f.pitch]), ("tower roll", q[f.roll])]);
    }
    let (which, tilt) = tilts
        .into_iter()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or(("platform pitch", 0.0));
    let tilt_deg = tilt.abs().to_degrees();
    vec![
        CheckResult {
            name: "static sag".into(),
            value: q[0].abs(),
            limit: limits.max_sag,
            pass: q[0].abs() <= limits.max_sag,
            detail: format!("y_st = {:.6} m", q[0]),
        },
        CheckResult {
            name: "static tilt".into(),
            value: tilt_deg,
            limit: limits.max_tilt_deg,
            pass: tilt_deg <= limits.max_tilt_deg,
            detail: format!(
                "{which} {:.4} deg (the largest of the platform's and the tower's)",
                tilt.to_degrees()
            ),
        },
    ]
}

/// The JSON document: `checks` = list of {`name`, `value`, `limit`, `pass`, `detail`}, `pass`.
#[must_use]
pub fn check_json(results: &[CheckResult]) -> String {
    let doc = json!({
        "checks": results,
        "pass": results.iter().all(|r| r.pass),
    });
    let mut out = serde_json::to_string_pretty(&doc).unwrap_or_default();
    out.push('\n');
    out
}

/// One line per check: name, value, limit, PASS/FAIL, detail; then the verdict.
#[must_use]
pub fn check_text(model: &Path, results: &[CheckResult]) -> String {
    let mut out = format!("roverdyn check: {}\n\n", model.display());
    let width = results
        .iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(18);
    for r in results {
        let relation = if r.name.starts_with("band ") {
            "outside"
        } else if matches!(r.name.as_str(), "separation" | "damping") {
            ">="
        } else {
            "<="
        };
        let _ = writeln!(
            out,
            "  {:<width$} {:>12.6} {relation:>7} {:<10} {}  {}",
            r.name,
            r.value,
            r.limit,
            if r.pass { "PASS" } else { "FAIL" },
            r.detail
        );
    }
    let failed = results.iter().filter(|r| !r.pass).count();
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
