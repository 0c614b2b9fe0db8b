//! `roverdyn map`: the frozen-tower modal analysis over a grid of azimuth and elevation, as a
//! CSV, a figure, and the closest approach of two natural frequencies (the beating risk).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::TurningTower;
use roverdyn::prelude::*;
use roverdyn_scenario::map::{MAX_POINTS, analyse, closest_approach, compute, grid, map_csv};

use roverdyn_scenario::figures as plot;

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
    // As written in the file (the degrees → radians → degrees round trip's rounding removed).
    let degrees = roverdyn_scenario::numbers::degrees;
    let (file_azimuth, file_elevation) = (degrees(tower.azimuth()), degrees(tower.elevation()));
    let azimuths = match &args.azimuth {
        Some(text) => grid("--azimuth", text).map_err(|e| e.to_string())?,
        None => vec![file_azimuth],
    };
    let elevations = match &args.elevation {
        Some(text) => grid("--elevation", text).map_err(|e| e.to_string())?,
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

    let csv = map_csv(&points, n);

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
        let curves = plot::map_curves(&points, &azimuths, &elevations, file_elevation);
        let svg = plot::modal_map(
            curves,
            (file_azimuth, at_file.omega.clone()),
            title,
            subtitle,
        );
        let bytes = plot::encode(path, &svg)?;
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
