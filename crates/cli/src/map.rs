//! `roverdyn map`: the frozen-tower modal analysis over a grid of azimuth and elevation, as a
//! CSV, a figure, and the closest approach of two natural frequencies (the beating risk).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::{SlewState, TurningTower};
use roverdyn::modal::{ModalAnalysis, ModalOptions, Route};
use roverdyn::prelude::*;

use crate::plot;

/// Most grid points a map computes (a guard against a step that is a typo).
const MAX_POINTS: usize = 1_000_000;

#[derive(Debug, Args)]
pub struct MapArgs {
    /// The TOML model file (must have a [tower]).
    model: PathBuf,
    /// Azimuth grid FROM:TO:STEP [deg], both ends inclusive (or one value; default: the file's).
    #[arg(long, allow_hyphen_values = true)]
    azimuth: Option<String>,
    /// Elevation grid FROM:TO:STEP [deg], both ends inclusive (or one value; default: the file's).
    #[arg(long, allow_hyphen_values = true)]
    elevation: Option<String>,
    /// Write the CSV here (and print the summary) instead of printing the CSV.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Write a figure of the frequencies over the grid to this .svg or .png file.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// The grid values of `FROM:TO:STEP` (or a single value) \[deg\].
fn grid(flag: &str, text: &str) -> Result<Vec<f64>, String> {
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{flag}: `{}` is not a finite number", s.trim()))
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [one] => Ok(vec![number(one)?]),
        [from, to, step] => {
            let (from, to, step) = (number(from)?, number(to)?, number(step)?);
            if step <= 0.0 || to < from {
                return Err(format!(
                    "{flag}: need FROM <= TO and STEP > 0, got {from}:{to}:{step}"
                ));
            }
            let intervals = (to - from) / step;
            let whole = intervals.round();
            if (intervals - whole).abs() > 1e-9 * whole.max(1.0) {
                return Err(format!(
                    "{flag}: the step {step} does not divide {from}..{to} into whole intervals ({intervals} of them)"
                ));
            }
            if whole + 1.0 > MAX_POINTS as f64 {
                return Err(format!(
                    "{flag}: {} points, more than the {MAX_POINTS} a map computes",
                    whole + 1.0
                ));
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
        _ => Err(format!(
            "{flag}: expected FROM:TO:STEP in degrees (e.g. 0:180:1), got `{text}`"
        )),
    }
}

/// One grid point's undamped frequencies (ascending) and damping ratios.
struct Point {
    azimuth: f64,
    elevation: f64,
    omega: Vec<f64>,
    zeta: Vec<f64>,
}

/// Damping ratios of the damped analysis, one per mode in ascending ω_n: a complex pair gives
/// ζ = −Re s/|s|; two real roots s₁, s₂ (an overdamped mode, taken in ascending |s|) give the
/// equivalent ζ = (|s₁| + |s₂|)/(2√(s₁s₂)).
fn damping_ratios(a: &ModalAnalysis) -> Vec<f64> {
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    let mut real: Vec<f64> = Vec::new();
    for m in &a.damped {
        if m.eigenvalue.im > 0.0 {
            pairs.push((m.omega_n(), m.zeta()));
        } else {
            real.push(m.eigenvalue.re.abs());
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

fn analyse(
    turning: &TurningTower,
    system: &LinearSystem,
    azimuth: f64,
    elevation: f64,
) -> Result<Point, String> {
    if !(azimuth.is_finite() && elevation.is_finite()) {
        return Err(format!("angles must be finite, got {azimuth}, {elevation}"));
    }
    // M at the angles: the constant part and the tower's rotational part (derived from the
    // parts' energy, as `modal` derives it; checked equal in roverdyn-lagrange's tests).
    let state = SlewState::at_rest(azimuth.to_radians(), elevation.to_radians());
    let system = system
        .with_mass(turning.terms(&state).mass)
        .map_err(|e| format!("at azimuth {azimuth} deg, elevation {elevation} deg: {e}"))?;
    // The damped modes refined from the undamped ones (Schur when that declines): the same
    // numbers to ~1e-15, several times faster on a grid.
    let options = ModalOptions {
        route: Route::Newton,
        ..ModalOptions::default()
    };
    let a = ModalAnalysis::of(&system, &options)
        .map_err(|e| format!("at azimuth {azimuth} deg, elevation {elevation} deg: {e}"))?;
    let omega: Vec<f64> = a.undamped.iter().map(|m| m.omega).collect();
    let zeta = damping_ratios(&a);
    if omega.iter().chain(&zeta).any(|v| !v.is_finite()) || zeta.len() != omega.len() {
        return Err(format!(
            "at azimuth {azimuth} deg, elevation {elevation} deg: the analysis produced a non-finite value"
        ));
    }
    Ok(Point {
        azimuth,
        elevation,
        omega,
        zeta,
    })
}

pub fn run(args: &MapArgs) -> Result<String, String> {
    if let Some(p) = &args.plot {
        plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
    }
    let model = &args.model;
    let platform = Platform::from_toml_file(model).map_err(|e| e.to_string())?;
    let Some(tower) = platform.tower() else {
        return Err(format!(
            "{}: roverdyn map needs a [tower] table in the model",
            model.display()
        ));
    };
    let (file_azimuth, file_elevation) =
        (tower.azimuth().to_degrees(), tower.elevation().to_degrees());
    let azimuths = match &args.azimuth {
        Some(text) => grid("--azimuth", text)?,
        None => vec![file_azimuth],
    };
    let elevations = match &args.elevation {
        Some(text) => grid("--elevation", text)?,
        None => vec![file_elevation],
    };
    if azimuths.len().saturating_mul(elevations.len()) > MAX_POINTS {
        return Err(format!(
            "the grid has {} x {} points, more than the {MAX_POINTS} a map computes",
            azimuths.len(),
            elevations.len()
        ));
    }
    let layout = Layout::of(&platform);
    let system = platform
        .linear_system()
        .map_err(|e| format!("{}: {e}", model.display()))?;
    let turning = TurningTower::new(&platform)
        .ok_or_else(|| format!("{}: the model has no tower", model.display()))?;
    let angles: Vec<(f64, f64)> = elevations
        .iter()
        .flat_map(|&el| azimuths.iter().map(move |&az| (az, el)))
        .collect();
    let points =
        compute(&turning, &system, &angles).map_err(|e| format!("{}: {e}", model.display()))?;
    let n = layout.dof();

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
    for p in &points {
        let _ = write!(csv, "{},{}", p.azimuth, p.elevation);
        for v in p.omega.iter().chain(&p.zeta) {
            csv.push(',');
            crate::numbers::push(&mut csv, &mut buffer, *v);
        }
        csv.push('\n');
    }

    let mut summary = String::new();
    let at_file = analyse(&turning, &system, file_azimuth, file_elevation)
        .map_err(|e| format!("{}: {e}", model.display()))?;
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &args.plot {
        if azimuths.len() < 2 {
            return Err(
                "--plot needs an azimuth range FROM:TO:STEP with at least two points".into(),
            );
        }
        let title = format!(
            "{} — natural frequencies over the tower's azimuth",
            plot::case_name(model)
        );
        let subtitle = format!(
            "frozen tower, analysis I at each (ψ, ϑ); the model file's angles ψ = {file_azimuth}°, ϑ = {file_elevation}°"
        );
        let curves = plot_curves(&points, &azimuths, &elevations, file_elevation);
        let svg = plot::modal_map(
            curves,
            (file_azimuth, at_file.omega.clone()),
            title,
            subtitle,
        );
        let bytes = plot::encode(path, svg)?;
        files.add(path, bytes, "plot");
        let _ = writeln!(summary, "wrote {}", path.display());
    }
    match &args.output {
        None => {
            files.commit()?;
            Ok(csv)
        }
        Some(path) => {
            files.add(path, csv.into_bytes(), "CSV");
            files.commit()?;
            let mut out = format!(
                "wrote {} ({} azimuths x {} elevations, {n} frequencies)\n",
                path.display(),
                azimuths.len(),
                elevations.len()
            );
            out.push_str(&summary);
            out.push_str(&closest_approach(&points));
            Ok(out)
        }
    }
}

/// Computes every grid point, on as many threads as the machine has (the order is kept).
fn compute(
    turning: &TurningTower,
    system: &LinearSystem,
    angles: &[(f64, f64)],
) -> Result<Vec<Point>, String> {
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
            points.extend(h.join().map_err(|_| "a map thread failed".to_string())??);
        }
        Ok(points)
    })
}

/// The closest approach of two adjacent frequencies over the grid, as the summary line.
fn closest_approach(points: &[Point]) -> String {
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

/// Curves of every frequency against azimuth at up to five elevations (the ends, the file's
/// elevation when on the grid, and between): `(elevation, [frequency][azimuth index])`.
fn plot_curves(
    points: &[Point],
    azimuths: &[f64],
    elevations: &[f64],
    file_elevation: f64,
) -> roverdyn_plot::MapCurves {
    let na = azimuths.len();
    let mut chosen: Vec<usize> = if elevations.len() <= 5 {
        (0..elevations.len()).collect()
    } else {
        (0..5).map(|k| k * (elevations.len() - 1) / 4).collect()
    };
    if let Some(i) = elevations
        .iter()
        .position(|&e| (e - file_elevation).abs() < 1e-9)
    {
        if !chosen.contains(&i) {
            chosen[2] = i;
            chosen.sort_unstable();
        }
    }
    let curves = chosen
        .into_iter()
        .map(|i| {
            let row = &points[i * na..(i + 1) * na];
            let n = row[0].omega.len();
            let series = (0..n)
                .map(|j| row.iter().map(|p| p.omega[j]).collect())
                .collect();
            (elevations[i], series)
        })
        .collect();
    roverdyn_plot::MapCurves {
        azimuths: azimuths.to_vec(),
        curves,
    }
}
