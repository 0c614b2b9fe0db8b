//! `roverdyn frf`: transmissibility from road-input patterns to y, θ, φ.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::frf::{InputPattern, frequency_response, log_frequencies};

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
    let layout = Layout::of(&platform);
    let n_susp = platform.suspensions().len();
    if args.suspension == 0 || args.suspension > n_susp {
        return Err(format!(
            "--suspension must be in 1..={n_susp}, got {}",
            args.suspension
        ));
    }
    let system = platform
        .linear_system()
        .map_err(|e| format!("{}: {e}", args.model.display()))?;
    let omegas = log_frequencies(args.from, args.to, args.points).map_err(|e| e.to_string())?;
    let patterns = [
        InputPattern::Bounce,
        InputPattern::Roll,
        InputPattern::Pitch,
        InputPattern::Single(args.suspension - 1),
    ];
    let weights: Vec<Vec<f64>> = patterns.iter().map(|p| p.weights(&platform)).collect();
    let h = frequency_response(&system, &weights, &omegas)
        .map_err(|e| format!("{}: {e}", args.model.display()))?;
    let n = system.dof();
    let csv = roverdyn_scenario::frf_csv(&args.model, &layout, &patterns, &omegas, &h)
        .map_err(|e| e.to_string())?;
    let mut summary = String::new();
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &args.plot {
        let natural: Vec<f64> = platform
            .modal()
            .map_err(|e| e.to_string())?
            .undamped
            .iter()
            .map(|m| m.omega)
            .collect();
        let curves = plot::pattern_magnitudes(&patterns, &h, omegas.len(), n);
        let title = format!(
            "{} — transmissibility from road input",
            plot::case_name(&args.model)
        );
        let subtitle = format!(
            "|H(iω)| from a unit road input in each pattern, {} frequencies",
            omegas.len()
        );
        let svg = plot::frequency_response(&layout, &omegas, &curves, &natural, title, subtitle);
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
