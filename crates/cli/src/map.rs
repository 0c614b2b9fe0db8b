//! `roverdyn map`: the frozen-tower modal analysis over a grid of azimuth and elevation, as a
//! CSV, a figure, and the closest approach of two natural frequencies (the beating risk).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::prelude::*;
use roverdyn_scenario::map::{MapRun, closest_approach};
use roverdyn_scenario::numbers::Num;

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
    let inputs = [(model.as_path(), "model file")];
    if let Some(path) = &args.output {
        crate::output::refuse_inputs(path, "--output", &inputs)?;
    }
    if let Some(path) = &args.plot {
        crate::output::refuse_inputs(path, "--plot", &inputs)?;
    }
    let platform = Platform::from_toml_file(model).map_err(|e| e.to_string())?;
    let run = MapRun::compute(
        model,
        &platform,
        args.azimuth.as_deref(),
        args.elevation.as_deref(),
    )
    .map_err(|e| e.to_string())?;
    let MapRun {
        azimuths,
        elevations,
        points,
        file_angles: (file_azimuth, file_elevation),
        at_file,
        dof: n,
    } = &run;
    let (file_azimuth, file_elevation, n) = (*file_azimuth, *file_elevation, *n);
    let csv = run.csv();
    let mut summary = String::new();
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
            "frozen tower, analysis I at each (ψ, ϑ); the model file's angles ψ = {}°, ϑ = {}°",
            Num(file_azimuth),
            Num(file_elevation)
        );
        let curves = plot::map_curves(points, azimuths, elevations, file_elevation);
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
            out.push_str(&closest_approach(points));
            Ok(out)
        }
    }
}
