//! The `roverdyn` command: parses arguments, calls the library, prints. No physics here.
//!
//! Exit codes: 0 success, 2 bad input or usage (one message on stderr, nothing on stdout).

mod canvas;
mod font;
mod frf;
mod plot;
mod report;
mod simulate;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use roverdyn::prelude::*;

#[derive(Debug, Parser)]
#[command(
    name = "roverdyn",
    version,
    about = "Vibration dynamics of wheeled land-robot platforms"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Static equilibrium, undamped natural modes (analysis I) and damped eigenvalues and
    /// complex modes (analysis II) of a platform model.
    Modal {
        /// The TOML model file.
        model: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Free or forced vibration under a road excitation: CSV of t, q, q', q'' and per
    /// suspension deflection and force (and energies with --energy).
    #[command(allow_negative_numbers = true, args_override_self = true)]
    Simulate(Box<simulate::SimulateArgs>),
    /// Frequency response (transmissibility) from road-input patterns to y, theta, phi.
    #[command(allow_negative_numbers = true, args_override_self = true)]
    Frf(frf::FrfArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Readable tables.
    Text,
    /// One JSON document.
    Json,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout with code 0; usage errors to stderr with code 2.
        Err(e) => e.exit(),
    };
    match run(&cli) {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Runs the command and returns what to print, or the one error message.
fn run(cli: &Cli) -> Result<String, String> {
    match &cli.command {
        Command::Modal { model, format } => {
            let platform = Platform::from_toml_file(model).map_err(|e| e.to_string())?;
            let analysis = platform
                .modal()
                .map_err(|e| format!("{}: {e}", model.display()))?;
            report::check_finite(&analysis)
                .map_err(|what| format!("{}: {what}", model.display()))?;
            Ok(match format {
                Format::Text => report::text(model, &platform, &analysis),
                Format::Json => report::json(&analysis),
            })
        }
        Command::Simulate(args) => simulate::run(args),
        Command::Frf(args) => frf::run(args),
    }
}
