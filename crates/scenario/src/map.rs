//! The frozen-tower modal map: analysis I and II at every point of a grid of azimuth and
//! elevation (on every core), its CSV, and the closest approach of two natural frequencies —
//! the beating risk the paper reads off Fig. 7, as a number.

use std::fmt::Write as _;

use roverdyn::lagrange::TurningTower;
use roverdyn::modal::{ModalAnalysis, ModalOptions, Route};
use roverdyn::prelude::*;

use crate::error::ScenarioError;
use roverdyn_num::Num;

/// Most grid points a map computes (a guard against a step that is a typo).
pub const MAX_POINTS: usize = 1_000_000;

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

/// One grid point's undamped frequencies (ascending) and damping ratios.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// ψ \[deg\].
    pub azimuth: f64,
    /// ϑ \[deg\].
    pub elevation: f64,
    /// ω_j \[rad/s\], ascending.
    pub omega: Vec<f64>,
    /// ζ_j of the damped modes in ascending ω_n.
    pub zeta: Vec<f64>,
}

/// Damping ratios of the damped analysis, one per mode in ascending ω_n: a complex pair gives
/// ζ = −Re s/|s|; two real roots s₁, s₂ (an overdamped mode, taken in ascending |s|) give the
/// equivalent ζ = (|s₁| + |s₂|)/(2√(s₁s₂)).
#[must_use]
pub fn damping_ratios(a: &ModalAnalysis) -> Vec<f64> {
    ratios_of(a.damped.iter().map(|m| m.eigenvalue))
}

/// [`damping_ratios`] from the damped entries' eigenvalues (one per pair, `im` > 0, or per
/// real root).
pub(crate) fn ratios_of(eigenvalues: impl Iterator<Item = nalgebra::Complex<f64>>) -> Vec<f64> {
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    let mut real: Vec<f64> = Vec::new();
    for s in eigenvalues {
        if s.im > 0.0 {
            let omega = s.norm();
            pairs.push((omega, -s.re / omega));
        } else {
            real.push(s.re.abs());
        }
    }
    real.sort_by(f64::total_cmp);
    for two in real.chunks(2) {
        if let [a, b] = two {
            let omega = (a * b).sqrt();
            pairs.push((omega, (a + b) / (2.0 * omega)));
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    pairs.into_iter().map(|(_, zeta)| zeta).collect()
}

/// The frozen-tower analysis at (`azimuth`, `elevation`) \[deg\]: M at the angles, analyses I
/// and II.
///
/// # Errors
/// [`ScenarioError::GridPoint`] naming the angles.
pub fn analyse(
    turning: &TurningTower,
    system: &LinearSystem,
    azimuth: f64,
    elevation: f64,
) -> Result<Point, ScenarioError> {
    let at = |message: String| ScenarioError::GridPoint {
        azimuth,
        elevation,
        message,
    };
    if !(azimuth.is_finite() && elevation.is_finite()) {
        return Err(at("angles must be finite".into()));
    }
    // M at the angles: the constant part and the tower's rotational part (derived from the
    // parts' energy, as `modal` derives it; checked equal in roverdyn-lagrange's tests).
    let system = system
        .with_mass(turning.mass_at_rest(azimuth.to_radians(), elevation.to_radians()))
        .map_err(|e| at(e.to_string()))?;
    // The damped modes refined from the undamped ones (Schur when that declines): the same
    // numbers to ~1e-15, several times faster on a grid.
    let (omega, zeta) = frequencies(&system).map_err(at)?;
    Ok(Point {
        azimuth,
        elevation,
        omega,
        zeta,
    })
}

/// The undamped frequencies (ascending) and the damping ratios ([`damping_ratios`]) of
/// `system`, by the Newton route (the Schur route where it declines).
///
/// # Errors
/// The analysis' message, or that a value is not finite.
pub fn frequencies(system: &LinearSystem) -> Result<(Vec<f64>, Vec<f64>), String> {
    let options = ModalOptions {
        route: Route::Newton,
        ..ModalOptions::default()
    };
    let spectrum = roverdyn::modal::Spectrum::of(system, &options).map_err(|e| e.to_string())?;
    let zeta = ratios_of(spectrum.eigenvalues.iter().copied());
    let omega = spectrum.omega;
    if omega.iter().chain(&zeta).any(|v| !v.is_finite()) || zeta.len() != omega.len() {
        return Err("the analysis produced a non-finite value".into());
    }
    Ok((omega, zeta))
}

/// Computes every grid point, on as many threads as the machine has (the order is kept).
///
/// # Errors
/// The first grid point's [`ScenarioError::GridPoint`].
pub fn compute(
    turning: &TurningTower,
    system: &LinearSystem,
    angles: &[(f64, f64)],
) -> Result<Vec<Point>, ScenarioError> {
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let chunk = angles.len().div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = angles
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|&(az, el)| analyse(turning, system, az, el))
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .collect();
        let mut points = Vec::with_capacity(angles.len());
        for h in handles {
            let part = h.join().map_err(|_| ScenarioError::GridPoint {
                azimuth: f64::NAN,
                elevation: f64::NAN,
                message: "a map thread failed".into(),
            })?;
            points.extend(part?);
        }
        Ok(points)
    })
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
