//! The modal report of `roverdyn modal`: the JSON document ([`ModalReport`], serde) and the
//! readable tables (format: docs/cli.md, "modal").

use std::fmt::Write;
use std::path::Path;

use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use serde::Serialize;

use crate::error::ScenarioError;

/// `roverdyn modal`'s analysis of `platform` (`path` names it in messages): analyses I and II
/// ([`Platform::modal`]), analysis II with the tower slewing in azimuth at `azimuth_rate`
/// \[rad/s\] at its frozen angles when given (the gyroscopic and rate terms of
/// `TurningTower::terms`), every value checked finite ([`check_finite`]).
///
/// # Errors
/// [`ScenarioError::Range`] naming `path` for an analysis that fails, a rate without a tower;
/// [`ScenarioError::NotFinite`] for a non-finite rate; [`ScenarioError::NotFiniteResult`].
pub fn analyse(
    platform: &Platform,
    path: &Path,
    azimuth_rate: Option<f64>,
) -> Result<ModalAnalysis, ScenarioError> {
    let failed = |message: String| ScenarioError::Range {
        place: path.display().to_string(),
        message,
    };
    let mut analysis = platform.modal().map_err(|e| failed(e.to_string()))?;
    if let Some(rate) = azimuth_rate {
        if !rate.is_finite() {
            return Err(ScenarioError::NotFinite {
                place: "--azimuth-rate".into(),
                value: rate,
            });
        }
        analysis.damped = slewing_modes(platform, rate).map_err(failed)?;
    }
    check_finite(path, &analysis)?;
    Ok(analysis)
}

/// Analysis II with the tower slewing in azimuth at `rate` \[rad/s\] at its frozen angles.
fn slewing_modes(
    platform: &Platform,
    rate: f64,
) -> Result<Vec<roverdyn::modal::DampedMode>, String> {
    use roverdyn::lagrange::{SlewState, TurningTower};
    let (Some(tower), Some(turning)) = (platform.tower(), TurningTower::new(platform)) else {
        return Err("--azimuth-rate needs a [tower] table in the model".into());
    };
    let terms = turning.terms(&SlewState {
        azimuth: [tower.azimuth(), rate, 0.0],
        elevation: [tower.elevation(), 0.0, 0.0],
    });
    let system = platform
        .linear_system()
        .and_then(|s| Ok(s.with_mass(terms.mass)?))
        .map_err(|e| e.to_string())?;
    roverdyn::modal::damped_modes_gyroscopic(
        &system,
        &(terms.mass_rate + terms.gyroscopic),
        &terms.stiffness_correction,
        &roverdyn::modal::ModalOptions::default(),
    )
    .map_err(|e| e.to_string())
}

/// Every number about to be printed is finite (JSON cannot carry NaN; text must not show it).
///
/// # Errors
/// [`ScenarioError::NotFiniteResult`] naming `path` and the first non-finite value.
pub fn check_finite(path: &Path, a: &ModalAnalysis) -> Result<(), ScenarioError> {
    let mut values: Vec<f64> = a.static_equilibrium.iter().copied().collect();
    for m in &a.undamped {
        values.push(m.omega);
        values.extend(m.shape.iter());
    }
    for m in &a.damped {
        values.extend([m.eigenvalue.re, m.eigenvalue.im]);
        values.extend(m.shape.iter().flat_map(|z| [z.re, z.im]));
    }
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(ScenarioError::NotFiniteResult {
            path: path.to_path_buf(),
            what: format!(
                "the analysis produced a non-finite value ({v}); the model is too ill-conditioned"
            ),
        }),
        None => Ok(()),
    }
}

/// The JSON document of a modal analysis: keys in this order, exactly.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalReport {
    /// Coordinate names in order (`y, theta, phi`, then the tower's and wheels').
    pub dof: Vec<String>,
    /// q_st \[m, rad\].
    pub static_equilibrium: Vec<f64>,
    /// Analysis I, ascending ω.
    pub undamped: Vec<UndampedEntry>,
    /// Analysis II, ascending ω_n, one per conjugate pair or real root.
    pub damped: Vec<DampedEntry>,
    /// The tower's angles and slew rate, with a tower.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tower: Option<TowerEntry>,
}

/// One undamped mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UndampedEntry {
    /// ω_0 \[rad/s\].
    pub omega: f64,
    /// ω_0/2π \[Hz\].
    pub frequency_hz: f64,
    /// The shape as scaled by `normalization`.
    pub shape: Vec<f64>,
    /// How `shape` is scaled (`bounce`, `max`, …).
    pub normalization: &'static str,
    /// The shape with φᵀMφ = 1.
    pub mass_normalized_shape: Vec<f64>,
}

/// One damped eigenvalue s = −h + iω*.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DampedEntry {
    /// Re s \[1/s\].
    pub re: f64,
    /// Im s \[rad/s\].
    pub im: f64,
    /// |s| \[rad/s\].
    pub omega_n: f64,
    /// ζ = −Re s/|s|.
    pub zeta: f64,
    /// The decay rate h = −Re s \[1/s\].
    pub h: f64,
    /// `underdamped`, `overdamped`, ….
    pub regime: &'static str,
    /// |μ*| per coordinate.
    pub shape_abs: Vec<f64>,
    /// arg μ* per coordinate \[rad\].
    pub shape_arg: Vec<f64>,
    /// How the shape is scaled.
    pub normalization: &'static str,
}

/// The tower's state in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TowerEntry {
    /// ψ \[deg\].
    pub azimuth_deg: f64,
    /// ϑ \[deg\].
    pub elevation_deg: f64,
    /// Slew rate of ψ used for analysis II \[rad/s\].
    pub azimuth_rate: f64,
}

impl ModalReport {
    /// The report of analysis `a` of `platform`.
    #[must_use]
    pub fn new(platform: &Platform, layout: &Layout, a: &ModalAnalysis, azimuth_rate: f64) -> Self {
        Self {
            dof: layout.names().into_iter().map(String::from).collect(),
            static_equilibrium: a.static_equilibrium.iter().copied().collect(),
            undamped: a
                .undamped
                .iter()
                .map(|m| UndampedEntry {
                    omega: m.omega,
                    frequency_hz: m.frequency_hz(),
                    shape: m.shape.iter().copied().collect(),
                    normalization: m.normalization.as_str(),
                    mass_normalized_shape: m.mass_normalized.iter().copied().collect(),
                })
                .collect(),
            damped: a
                .damped
                .iter()
                .map(|m| DampedEntry {
                    re: m.eigenvalue.re,
                    im: m.eigenvalue.im,
                    omega_n: m.omega_n(),
                    zeta: m.zeta(),
                    h: m.decay_rate(),
                    regime: m.regime.as_str(),
                    shape_abs: m.shape.iter().map(|z| z.norm()).collect(),
                    shape_arg: m.shape.iter().map(|z| z.arg()).collect(),
                    normalization: m.normalization.as_str(),
                })
                .collect(),
            tower: platform.tower().map(|t| TowerEntry {
                azimuth_deg: crate::numbers::degrees(t.azimuth()),
                elevation_deg: crate::numbers::degrees(t.elevation()),
                azimuth_rate,
            }),
        }
    }

    /// The pretty-printed JSON document with a final newline.
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = serde_json::to_string_pretty(self).unwrap_or_default();
        out.push('\n');
        out
    }
}

/// The readable tables.
#[must_use]
pub fn text(
    path: &Path,
    platform: &Platform,
    layout: &Layout,
    a: &ModalAnalysis,
    azimuth_rate: f64,
) -> String {
    let mut out = String::new();
    let n = a.static_equilibrium.len();
    let names = layout.names();
    let width = names.iter().map(|s| s.len()).max().unwrap_or(0).max(6);
    let _ = writeln!(
        out,
        "roverdyn modal: {} ({n} DOF, {} suspensions, m = {} kg)\n",
        path.display(),
        platform.suspensions().len(),
        platform.body().mass()
    );
    if let Some(t) = platform.tower() {
        let _ = writeln!(
            out,
            "Tower: m_w = {} kg on {} mounts, azimuth {:.6} deg, elevation {:.6} deg\n",
            t.mass(),
            t.mounts().len(),
            t.azimuth().to_degrees(),
            t.elevation().to_degrees()
        );
    }
    let _ = writeln!(out, "Static equilibrium (paper eq. 6, K q_st = f_g)");
    for (c, v) in layout.coordinates().iter().zip(&a.static_equilibrium) {
        let _ = writeln!(
            out,
            "  {:<width$} {:>+15.9e} {}",
            c.name,
            v,
            c.quantity.unit()
        );
    }
    let _ = writeln!(
        out,
        "\nAnalysis I: undamped natural modes, ascending (the paper numbers them from the highest)"
    );
    let _ = write!(
        out,
        "  {:<4} {:>14} {:>11}  ",
        "mode", "omega [rad/s]", "f [Hz]"
    );
    for name in &names {
        let _ = write!(out, " {:>12}", format!("mu_{name}"));
    }
    let _ = writeln!(out, "   scaling");
    for (j, m) in a.undamped.iter().enumerate() {
        let _ = write!(
            out,
            "  {:<4} {:>14.6} {:>11.6}  ",
            j + 1,
            m.omega,
            m.frequency_hz()
        );
        for v in &m.shape {
            let _ = write!(out, " {v:>12.7}");
        }
        let _ = writeln!(out, "   {}", m.normalization.as_str());
    }
    let _ = writeln!(
        out,
        "\nAnalysis II: damped eigenvalues s = -h + i omega*, one per conjugate pair, ascending omega_n"
    );
    if azimuth_rate != 0.0 {
        let _ = writeln!(
            out,
            "  with the tower slewing at {azimuth_rate} rad/s: gyroscopic N - N^T, Mdot and Ndot - P at the\n  frozen angles (exact for an axisymmetric tower at zero elevation)"
        );
    }
    let _ = writeln!(
        out,
        "  {:<4} {:>12} {:>13} {:>13} {:>10}  {:<13}",
        "mode", "Re s [1/s]", "Im s [rad/s]", "omega_n", "zeta", "regime"
    );
    for (j, m) in a.damped.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:<4} {:>12.6} {:>13.6} {:>13.6} {:>10.6}  {:<13}",
            j + 1,
            m.eigenvalue.re,
            m.eigenvalue.im,
            m.omega_n(),
            m.zeta(),
            m.regime.as_str()
        );
    }
    let _ = writeln!(
        out,
        "\n  complex mode coefficients mu* = |mu*| exp(i arg mu*) (eqs. 15-17)"
    );
    let _ = write!(out, "  {:<4}", "mode");
    for name in &names {
        let _ = write!(out, " {:>12}", format!("|mu_{name}|"));
    }
    let _ = write!(out, "  ");
    for name in &names {
        let _ = write!(out, " {:>12}", format!("arg mu_{name}"));
    }
    let _ = writeln!(out, "   scaling");
    for (j, m) in a.damped.iter().enumerate() {
        let _ = write!(out, "  {:<4}", j + 1);
        for z in &m.shape {
            let _ = write!(out, " {:>12.7}", z.norm());
        }
        let _ = write!(out, "  ");
        for z in &m.shape {
            let _ = write!(out, " {:>12.7}", z.arg());
        }
        let _ = writeln!(out, "   {}", m.normalization.as_str());
    }
    out
}
