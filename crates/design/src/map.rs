//! The frozen-tower modal map: analyses I and II at every point of a grid of azimuth and
//! elevation, on every core — the paper's Fig. 7 over the tower's whole envelope.

use roverdyn_lagrange::TurningTower;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions, Route, Spectrum};

use crate::DesignError;

/// Most grid points a map computes (a guard against a step that is a typo).
pub const MAX_POINTS: usize = 1_000_000;

/// The modes at one point of a map.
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
pub fn ratios_of(eigenvalues: impl Iterator<Item = nalgebra::Complex<f64>>) -> Vec<f64> {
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
/// [`DesignError::GridPoint`] naming the angles.
pub fn analyse(
    turning: &TurningTower,
    system: &LinearSystem,
    azimuth: f64,
    elevation: f64,
) -> Result<Point, DesignError> {
    let at = |message: String| DesignError::GridPoint {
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
    let spectrum = Spectrum::of(system, &options).map_err(|e| e.to_string())?;
    let zeta = ratios_of(spectrum.eigenvalues.iter().copied());
    let omega = spectrum.omega;
    if omega.iter().chain(&zeta).any(|v| !v.is_finite()) || zeta.len() != omega.len() {
        return Err("the analysis produced a non-finite value".into());
    }
    Ok((omega, zeta))
}

/// Computes every grid point `angles` = (ψ, ϑ) \[deg\], on as many threads as the machine has
/// (the order is kept).
///
/// # Errors
/// The first grid point's [`DesignError::GridPoint`].
///
/// # Example
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tower.toml");
/// let platform = roverdyn_model::Platform::from_toml_file(path)?;
/// let system = roverdyn_linear::LinearSystem::from_platform(&platform)?;
/// let turning = roverdyn_lagrange::TurningTower::new(&platform).expect("a tower");
/// let points = roverdyn_design::map(&turning, &system, &[(0.0, 0.0), (90.0, 30.0)])?;
/// assert_eq!(points[1].omega.len(), 6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn map(
    turning: &TurningTower,
    system: &LinearSystem,
    angles: &[(f64, f64)],
) -> Result<Vec<Point>, DesignError> {
    crate::parallel::map_in_order(
        angles,
        |&(az, el)| analyse(turning, system, az, el),
        || DesignError::GridPoint {
            azimuth: f64::NAN,
            elevation: f64::NAN,
            message: "a map thread failed".into(),
        },
    )
}
