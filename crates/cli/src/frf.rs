//! `roverdyn frf`: the flags, `roverdyn_scenario::FrfRun`, the CSV and the figure.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use roverdyn_scenario::figures as plot;

#[derive(Debug, Args)]
pub struct FrfArgs {
    /// The TOML model file.
    model: PathBuf,
    /// Lowest circular frequency [rad/s].
    #[arg(long, default_value_t = 0.1)]
    from: f64,
    /// Highest circular frequency [rad/s].
    #[arg(long, default_value_t = 100.0)]
    to: f64,
    /// Number of log-spaced frequencies.
    #[arg(long, default_value_t = 2000)]
    points: usize,
    /// The suspension (1-based) of the single-suspension pattern.
    #[arg(long, default_value_t = 1)]
    suspension: usize,
    /// Write the CSV here instead of stdout.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Write the magnitude plot to this .svg or .png file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Tower azimuth [deg] (overrides the model's tower.azimuth_deg).
    #[arg(long)]
    azimuth: Option<f64>,
    /// Tower elevation [deg] (overrides the model's tower.elevation_deg).
    #[arg(long)]
    elevation: Option<f64>,
}

pub fn run(args: &FrfArgs) -> Result<String, String> {
    if let Some(p) = &args.plot {
        plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
    }
    let platform = roverdyn_scenario::load_platform(&args.model, args.azimuth, args.elevation)
        .map_err(|e| e.to_string())?;
    let request = roverdyn_scenario::FrfRequest {
        from: args.from,
        to: args.to,
        points: args.points,
        suspension: args.suspension,
    };
    let run = roverdyn_scenario::FrfRun::compute(platform, &args.model, &request)
        .map_err(|e| e.to_string())?;
    let (layout, patterns, omegas, h) = (&run.layout, &run.patterns, &run.omegas, &run.h);
    let n = layout.dof();
    let csv = roverdyn_scenario::frf_csv(&args.model, layout, patterns, omegas, h)
        .map_err(|e| e.to_string())?;
    let mut summary = String::new();
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &args.plot {
        let natural = run
            .natural_frequencies(&args.model)
            .map_err(|e| e.to_string())?;
        let curves = plot::pattern_magnitudes(patterns, h, omegas.len(), n);
        let title = format!(
            "{} — transmissibility from road input",
            plot::case_name(&args.model)
        );
        let subtitle = format!(
            "|H(iω)| from a unit road input in each pattern, {} frequencies",
            omegas.len()
        );
        let svg = plot::frequency_response(layout, omegas, &curves, &natural, title, subtitle);
        let bytes = plot::encode(path, &svg)?;
        files.add(path, bytes, "plot");
        let _ = writeln!(summary, "wrote {}", path.display());
    }
    match &args.output {
        Some(path) => {
            files.add(path, csv.into_bytes(), "CSV");
            files.commit()?;
            Ok(format!(
                "wrote {} ({} frequencies, {} patterns)\n{summary}",
                path.display(),
                omegas.len(),
                patterns.len()
            ))
        }
        None => {
            files.commit()?;
            Ok(csv)
        }
    }
}
