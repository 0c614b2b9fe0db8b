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
/// the range (a step longer than the range included), consecutive values that double precision
/// cannot tell apart, or more than [`MAX_POINTS`] points.
pub fn grid(flag: &str, text: &str) -> Result<Vec<f64>, ScenarioError> {
    grid_values(flag, text, "in degrees (e.g. 0:180:1)", "a map computes")
}

/// The values of `FROM:TO:STEP` (both ends inclusive) or of a single value: the one rule of
/// `map`'s grids and `sweep`'s axes. `example` follows "expected FROM:TO:STEP" in the message
/// for a malformed text, `what` names who refuses more than [`MAX_POINTS`] values.
///
/// The step must divide TO − FROM into whole intervals to 1e-9 of their number, and FROM < TO
/// needs at least one (a step longer than the range would leave TO alone: `50:400:1e12` is
/// refused like `100:100.000001:1`); FROM = TO is the one value whatever the step. Every value
/// must differ from the one before in double precision (`1e17:1.00000000000001e17:1` would
/// repeat values).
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
            // TO − FROM overflows for ends of opposite signs near the largest double; the
            // quotients do not.
            let span = to - from;
            let intervals = if span.is_finite() {
                span / step
            } else {
                to / step - from / step
            };
            if !intervals.is_finite() {
                return Err(range(format!(
                    "{f}..{t} in steps of {s} has more points than a double counts, more than the {MAX_POINTS} {what}"
                )));
            }
            let whole = intervals.round();
            if (intervals - whole).abs() > 1e-9 * whole.max(1.0) || (whole == 0.0 && to > from) {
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
            let values: Vec<f64> = (0..count)
                .map(|k| {
                    if k + 1 == count {
                        to
                    } else {
                        from + k as f64 * step
                    }
                })
                .collect();
            if let Some(pair) = values.windows(2).find(|pair| pair[1] <= pair[0]) {
                return Err(range(format!(
                    "the step {s} is finer than double precision resolves near {}: two values round to {}",
                    Num(pair[0]),
                    Num(pair[1])
                )));
            }
            Ok(values)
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

/// Points a map computes between two of [`MapRun::compute_until`]'s questions (about 0.1 s
/// of the 12-DOF tower on wheels on two cores).
pub const MAP_BLOCK: usize = 4096;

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
        Self::compute_until(model, platform, azimuth, elevation, &mut || Ok(()))
    }

    /// As [`MapRun::compute`], asking `go_on` between blocks of [`MAP_BLOCK`] points whether
    /// to go on (a caller that watches for an interruption); its error ends the run.
    ///
    /// # Errors
    /// As [`MapRun::compute`]; `go_on`'s.
    pub fn compute_until(
        model: &std::path::Path,
        platform: &Platform,
        azimuth: Option<&str>,
        elevation: Option<&str>,
        go_on: &mut dyn FnMut() -> Result<(), ScenarioError>,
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
        let mut points = Vec::with_capacity(angles.len());
        for block in angles.chunks(MAP_BLOCK) {
            go_on()?;
            points.extend(compute(&turning, &system, block).map_err(|e| in_model(e.to_string()))?);
        }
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
            Num(p.azimuth),
            Num(p.elevation),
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
        // The angles as `roverdyn_num::Num` writes them (`{}` for ordinary angles, shortest
        // scientific digits for extreme ones: `1e300`, not 301 digits).
        let _ = write!(csv, "{},{}", Num(p.azimuth), Num(p.elevation));
        for v in p.omega.iter().chain(&p.zeta) {
            csv.push(',');
            crate::numbers::push(&mut csv, &mut buffer, *v);
        }
        csv.push('\n');
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(text: &str) -> String {
        match grid("--azimuth", text) {
            Err(e) => e.to_string(),
            Ok(values) => panic!("{text} gave {values:?}"),
        }
    }

    /// A step longer than its range left TO alone (`50:400:1e12` was one value, 400): refused
    /// as a step that does not divide the range, like a step a millionth off.
    #[test]
    fn a_step_longer_than_the_range_is_refused() {
        for text in [
            "50:400:1e12",
            "0:1e-10:1",
            "0:360:1e300",
            "100:100.000001:1",
        ] {
            let message = refusal(text);
            assert!(
                message.starts_with("--azimuth: the step") && message.contains("does not divide"),
                "{text}: {message}"
            );
        }
        assert!(refusal("0:360:1e300").contains("1e300 does not divide 0..360"));
    }

    /// Values that double precision cannot tell apart are refused, not repeated.
    #[test]
    fn a_step_below_the_resolution_is_refused() {
        let message = refusal("1e17:1.0000000000000003e17:1");
        assert!(message.contains("finer than double precision"), "{message}");
    }

    /// FROM = TO is one value whatever the step; ordinary grids keep both ends; ends of
    /// opposite signs near the largest double are counted without overflow.
    #[test]
    fn valid_grids_keep_their_values() {
        assert_eq!(grid("--azimuth", "100:100:1e12").unwrap(), vec![100.0]);
        assert_eq!(grid("--azimuth", "30").unwrap(), vec![30.0]);
        assert_eq!(
            grid("--azimuth", "0:180:45").unwrap(),
            vec![0.0, 45.0, 90.0, 135.0, 180.0]
        );
        assert_eq!(
            grid("--azimuth", "0:1:0.3333333333").unwrap().len(),
            4,
            "a step within 1e-9 of dividing"
        );
        assert_eq!(
            grid("--azimuth", "-1e308:1e308:1e308").unwrap(),
            vec![-1e308, 0.0, 1e308]
        );
    }
}
