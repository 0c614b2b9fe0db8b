//! The frozen-tower modal map: analysis I and II at every point of a grid of azimuth and
//! elevation (on every core), its CSV, and the closest approach of two natural frequencies —
//! the beating risk the paper reads off Fig. 7, as a number.

use std::fmt::Write as _;

use roverdyn::lagrange::TurningTower;
use roverdyn::prelude::*;

use crate::error::ScenarioError;
use roverdyn_num::Num;

pub use roverdyn::design::MAX_POINTS;

/// The grid values of `FROM:TO:STEP` (or a single value) \[deg\].
///
/// # Errors
/// [`ScenarioError::Range`] naming `flag` for a malformed grid, a step that does not divide
/// the range, or more than [`MAX_POINTS`] points.
pub fn grid(flag: &str, text: &str) -> Result<Vec<f64>, ScenarioError> {
    grid_values(flag, text, "in degrees (e.g. 0:180:1)", "a map computes")
}

/// The values of `FROM:TO:STEP` (both ends inclusive) or of a single value; `example` follows
/// "expected FROM:TO:STEP" in the message for a malformed text, `what` names who refuses more
/// than [`MAX_POINTS`] values.
pub(crate) fn grid_values(
    flag: &str,
    text: &str,
    example: &str,
    what: &str,
) -> Result<Vec<f64>, ScenarioError> {
    let range = |message: String| ScenarioError::Range {
        place: flag.into(),
        message,
    };
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| range(format!("`{}` is not a finite number", s.trim())))
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [one] => Ok(vec![number(one)?]),
        [from, to, step] => {
            let (from, to, step) = (number(from)?, number(to)?, number(step)?);
            let (f, t, s) = (Num(from), Num(to), Num(step));
            if step <= 0.0 || to < from {
                return Err(range(format!(
                    "need FROM <= TO and STEP > 0, got {f}:{t}:{s}"
                )));
            }
            let intervals = (to - from) / step;
            if !intervals.is_finite() {
                return Err(range(format!(
                    "{f}..{t} in steps of {s} has more points than a double counts, more than the {MAX_POINTS} {what}"
                )));
            }
            let whole = intervals.round();
            if (intervals - whole).abs() > 1e-9 * whole.max(1.0) {
                return Err(range(format!(
                    "the step {s} does not divide {f}..{t} into whole intervals ({} of them)",
                    Num(intervals)
                )));
            }
            if whole + 1.0 > MAX_POINTS as f64 {
                return Err(range(format!(
                    "{} points, more than the {MAX_POINTS} {what}",
                    Num(whole + 1.0)
                )));
            }
            let count = whole as usize + 1;
            Ok((0..count)
                .map(|k| {
                    if k + 1 == count {
                        to
                    } else {
                        from + k as f64 * step
                    }
                })
                .collect())
        }
        _ => Err(range(format!(
            "expected FROM:TO:STEP {example}, got `{text}`"
        ))),
    }
}

pub use roverdyn::design::{Point, damping_ratios, frequencies};

/// The frozen-tower analysis at (`azimuth`, `elevation`) \[deg\] (`roverdyn_design::analyse`).
///
/// # Errors
/// [`ScenarioError::GridPoint`] naming the angles.
pub fn analyse(
    turning: &TurningTower,
    system: &LinearSystem,
    azimuth: f64,
    elevation: f64,
) -> Result<Point, ScenarioError> {
    roverdyn::design::analyse(turning, system, azimuth, elevation).map_err(grid_point)
}

/// Computes every grid point on every core (`roverdyn_design::map`; the order is kept).
///
/// # Errors
/// The first grid point's [`ScenarioError::GridPoint`].
pub fn compute(
    turning: &TurningTower,
    system: &LinearSystem,
    angles: &[(f64, f64)],
) -> Result<Vec<Point>, ScenarioError> {
    roverdyn::design::map(turning, system, angles).map_err(grid_point)
}

/// A map's error as the scenario reports it.
fn grid_point(e: roverdyn::design::DesignError) -> ScenarioError {
    match e {
        roverdyn::design::DesignError::GridPoint {
            azimuth,
            elevation,
            message,
        } => ScenarioError::GridPoint {
            azimuth,
            elevation,
            message,
        },
        other => ScenarioError::GridPoint {
            azimuth: f64::NAN,
            elevation: f64::NAN,
            message: other.to_string(),
        },
    }
}

/// A `roverdyn map` run: the grids (the model file's angles where a grid is not given), the
/// analyses at every point and at the file's own angles.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRun {
    /// ψ values \[deg\].
    pub azimuths: Vec<f64>,
    /// ϑ values \[deg\].
    pub elevations: Vec<f64>,
    /// The points, elevation outermost.
    pub points: Vec<Point>,
    /// The model file's angles (ψ, ϑ) \[deg\], as written.
    pub file_angles: (f64, f64),
    /// The analysis at the file's angles.
    pub at_file: Point,
    /// Degrees of freedom (frequencies per point).
    pub dof: usize,
}

impl MapRun {
    /// The map of `platform` (read from `model`, which names it in messages) over the grids
    /// `azimuth` and `elevation` (`FROM:TO:STEP` or one value, as `--azimuth`/`--elevation`).
    ///
    /// # Errors
    /// [`ScenarioError::NoTower`] without a tower, [`ScenarioError::Range`] for a malformed
    /// grid, [`ScenarioError::MapGrid`] for too many points, the analyses' errors named by
    /// the model file.
    pub fn compute(
        model: &std::path::Path,
        platform: &Platform,
        azimuth: Option<&str>,
        elevation: Option<&str>,
    ) -> Result<Self, ScenarioError> {
        let Some(tower) = platform.tower() else {
            return Err(ScenarioError::NoTower {
                what: format!("{}: roverdyn map needs", model.display()),
            });
        };
        // As written in the file (the degrees → radians → degrees round trip's rounding
        // removed).
        let degrees = crate::numbers::degrees;
        let file_angles = (degrees(tower.azimuth()), degrees(tower.elevation()));
        let azimuths = match azimuth {
            Some(text) => grid("--azimuth", text)?,
            None => vec![file_angles.0],
        };
        let elevations = match elevation {
            Some(text) => grid("--elevation", text)?,
            None => vec![file_angles.1],
        };
        if azimuths.len().saturating_mul(elevations.len()) > MAX_POINTS {
            return Err(ScenarioError::MapGrid {
                azimuths: azimuths.len(),
                elevations: elevations.len(),
            });
        }
        let in_model = |message: String| ScenarioError::Range {
            place: model.display().to_string(),
            message,
        };
        let system = platform
            .linear_system()
            .map_err(|e| in_model(e.to_string()))?;
        let turning =
            TurningTower::new(platform).ok_or_else(|| in_model("the model has no tower".into()))?;
        let angles: Vec<(f64, f64)> = elevations
            .iter()
            .flat_map(|&el| azimuths.iter().map(move |&az| (az, el)))
            .collect();
        let points = compute(&turning, &system, &angles).map_err(|e| in_model(e.to_string()))?;
        let at_file = analyse(&turning, &system, file_angles.0, file_angles.1)
            .map_err(|e| in_model(e.to_string()))?;
        Ok(Self {
            azimuths,
            elevations,
            points,
            file_angles,
            at_file,
            dof: system.dof(),
        })
    }

    /// The CSV (`map_csv`).
    #[must_use]
    pub fn csv(&self) -> String {
        map_csv(&self.points, self.dof)
    }
}

/// The closest approach of two adjacent frequencies over the grid, as the summary line.
#[must_use]
pub fn closest_approach(points: &[Point]) -> String {
    let mut best: Option<(usize, f64, &Point)> = None;
    for p in points {
        for j in 1..p.omega.len() {
            let gap = p.omega[j] - p.omega[j - 1];
            if best.is_none_or(|(_, g, _)| gap < g) {
                best = Some((j, gap, p));
            }
        }
    }
    match best {
        Some((j, gap, p)) => format!(
            "closest approach: omega_{j} and omega_{} differ by {gap:.6} rad/s at azimuth {} deg, elevation {} deg ({:.6} and {:.6} rad/s): beat period 2 pi/gap = {} s\n",
            j + 1,
            p.azimuth,
            p.elevation,
            p.omega[j - 1],
            p.omega[j],
            if gap > 0.0 {
                format!("{:.4}", std::f64::consts::TAU / gap)
            } else {
                "unbounded (equal frequencies)".into()
            },
        ),
        None => "one frequency only: no pair can beat\n".into(),
    }
}

/// The map CSV: `azimuth_deg,elevation_deg,omega_1..omega_n,zeta_1..zeta_n`, one row per point.
#[must_use]
pub fn map_csv(points: &[Point], n: usize) -> String {
    let mut csv = String::with_capacity(points.len() * 40 * n);
    csv.push_str("azimuth_deg,elevation_deg");
    for j in 1..=n {
        let _ = write!(csv, ",omega_{j}");
    }
    for j in 1..=n {
        let _ = write!(csv, ",zeta_{j}");
    }
    csv.push('\n');
    let mut buffer = zmij::Buffer::new();
    for p in points {
        let _ = write!(csv, "{},{}", p.azimuth, p.elevation);
        for v in p.omega.iter().chain(&p.zeta) {
            csv.push(',');
            crate::numbers::push(&mut csv, &mut buffer, *v);
        }
        csv.push('\n');
    }
    csv
}
