//! The `roverdyn` command as a library: [`invoke`] parses arguments, calls the roverdyn crates
//! and returns what to print and the exit code, so that the binary (`src/main.rs`) only prints
//! and the fuzzing campaign (`tests/fuzz.rs`) runs commands in-process. No physics here.
//!
//! Exit codes: 0 success, 2 bad input or usage (one message on stderr, nothing on stdout).

mod frf;
mod map;
mod output;
mod progress;
mod simulate;
mod sweep;

pub use output::remove_temporaries;
pub use progress::enable as enable_progress_bar;

use std::ffi::OsString;
use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn_scenario::figures as plot;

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
    #[command(allow_negative_numbers = true)]
    Modal {
        /// The TOML model file.
        model: PathBuf,
        /// Tower azimuth [deg] (overrides the file's tower.azimuth_deg).
        #[arg(long)]
        azimuth: Option<f64>,
        /// Tower elevation [deg] (overrides the file's tower.elevation_deg).
        #[arg(long)]
        elevation: Option<f64>,
        /// Constant slew rate of the tower's azimuth [rad/s]: analysis II with the gyroscopic
        /// terms at the frozen angles (exact for an axisymmetric tower at zero elevation).
        #[arg(long = "azimuth-rate")]
        azimuth_rate: Option<f64>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Draw every undamped mode from the side and from behind (platform, suspensions,
        /// wheels, tower) to this .svg or .png file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Free or forced vibration under a road excitation: CSV of t, q, q', q'' and per
    /// suspension deflection and force (and energies with --energy).
    #[command(allow_negative_numbers = true, args_override_self = true)]
    Simulate(Box<simulate::SimulateArgs>),
    /// Frozen-tower modal analysis over a grid of azimuth and elevation: CSV of the natural
    /// frequencies and damping ratios, a figure, and the closest approach of two frequencies.
    #[command(allow_negative_numbers = true)]
    Map(map::MapArgs),
    /// Every variant of a design space (model keys varied over ranges: grid, Latin hypercube
    /// or Sobol), on every core, optionally one shard: CSV of the frequencies and damping
    /// ratios (or the ride, or the design checks: --what), one row per variant.
    #[command(allow_negative_numbers = true)]
    Sweep(sweep::SweepArgs),
    /// The linear model as a state-space system (A, B, C, D with state, input and output
    /// names) for MATLAB and python-control.
    #[command(allow_negative_numbers = true)]
    Export {
        /// The TOML model file.
        model: PathBuf,
        /// Tower azimuth [deg] (overrides the file's).
        #[arg(long)]
        azimuth: Option<f64>,
        /// Tower elevation [deg] (overrides the file's).
        #[arg(long)]
        elevation: Option<f64>,
        /// The comfort point x,y,z [m, platform axes from S] whose accelerations are outputs
        /// (default: the tower's centre of mass, or S).
        #[arg(long, allow_hyphen_values = true, value_parser = roverdyn_scenario::parse_point)]
        point: Option<[f64; 3]>,
        /// The body the point rides on: platform, tower or a payload's name (default: the tower
        /// when there is one).
        #[arg(long)]
        body: Option<roverdyn_scenario::BodyName>,
        /// Output format (JSON only).
        #[arg(long, value_enum, default_value_t = ExportFormat::Json)]
        format: ExportFormat,
        /// Write the document here instead of printing it.
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Merges the shard CSVs of one sweep into one, checking that no variant is missing or
    /// repeated.
    #[command(name = "sweep-merge")]
    SweepMerge(sweep::MergeArgs),
    /// Ride on an ISO 8608 random road at one speed: r.m.s. spectra of every coordinate, the
    /// ISO 2631-1 weighted acceleration at a point (the payload), suspension travel and
    /// dynamic load.
    #[command(allow_negative_numbers = true)]
    Comfort {
        /// The TOML model file.
        model: PathBuf,
        /// ISO 8608 road class A..H.
        #[arg(long)]
        class: String,
        /// Forward speed [m/s].
        #[arg(long)]
        speed: f64,
        /// Coherence of the left and right tracks, 0..1.
        #[arg(long, default_value_t = 0.0)]
        correlation: f64,
        /// The point x,y,z [m, platform axes from S] (default: the tower's centre of mass, or S).
        #[arg(long, allow_hyphen_values = true, value_parser = roverdyn_scenario::parse_point)]
        point: Option<[f64; 3]>,
        /// The body the point rides on: platform, tower or a payload's name (default: the tower
        /// when there is one).
        #[arg(long)]
        body: Option<roverdyn_scenario::BodyName>,
        /// Log-spaced frequencies over the road's band.
        #[arg(long, default_value_t = roverdyn::comfort::DEFAULT_FREQUENCIES)]
        frequencies: usize,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Tower azimuth [deg] (overrides the file's tower.azimuth_deg).
        #[arg(long)]
        azimuth: Option<f64>,
        /// Tower elevation [deg] (overrides the file's tower.elevation_deg).
        #[arg(long)]
        elevation: Option<f64>,
        /// Draw the point's acceleration PSDs, unweighted and weighted, to this .svg or .png.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Design limits: frequency separation (beating), damping, bands, random-road ride and
    /// wheel lift, static sag and tilt. Exit 0 when every check passes, 1 when any fails.
    #[command(allow_negative_numbers = true)]
    Check {
        /// The TOML model file.
        model: PathBuf,
        /// The limits file (every key optional; defaults: docs/cli.md, "check").
        #[arg(long)]
        limits: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Change the free parameters until `check` passes (Nelder-Mead, the smallest change among
    /// passing designs) and write the tuned model; exit 1 when no design within the bounds
    /// passes.
    Tune {
        /// The TOML model file.
        model: PathBuf,
        /// The limits file (as for `check`; defaults when omitted).
        #[arg(long)]
        limits: Option<PathBuf>,
        /// The free parameters: [[free]] groups with keys, min, max.
        #[arg(long)]
        free: PathBuf,
        /// Where the tuned model file goes.
        #[arg(long)]
        output: PathBuf,
        /// Output format (json: the before/after document, with `output`).
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// One self-contained HTML page: the model, its layout, static equilibrium, analyses I and
    /// II, mode shapes, frequency response, modal map, comfort against speed, the check table.
    Report {
        /// The TOML model file.
        model: PathBuf,
        /// The limits file (as for `check`; defaults when omitted).
        #[arg(long)]
        limits: Option<PathBuf>,
        /// The HTML file.
        #[arg(long)]
        output: PathBuf,
    },
    /// How hard the robot may brake, accelerate and turn before a wheel unloads (quasi-static
    /// load transfer; needs [body] ground_height), the speed of each steady turn, and how fast
    /// it may drive before a [ride] check of the limits fails.
    Limits {
        /// The TOML model file.
        model: PathBuf,
        /// The limits file (its [manoeuvre] radius and [ride]; defaults when omitted, and no
        /// ride speed limit without [ride]).
        #[arg(long)]
        limits: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Sensitivities of the natural frequencies, damping ratios and damped eigenvalues to every
    /// parameter of the model file (key paths as in the file, per unit as written).
    Sensitivity {
        /// The TOML model file.
        model: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Frequency response (transmissibility) from road-input patterns to every coordinate.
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ExportFormat {
    /// One JSON document: A, B, C, D (by rows), states, inputs, outputs, point.
    Json,
}

/// What a command printed and its exit code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    /// 0 success, 1 a `check` that fails (its report on stdout), 2 bad input or usage.
    pub code: u8,
    /// The text for stdout (empty on an error).
    pub stdout: String,
    /// Warnings and the error message, one per line.
    pub stderr: String,
}

/// Runs `roverdyn` with `args` (the first is the program name) in-process. Help and version
/// go to stdout with code 0 as clap renders them; a usage error is one line (clap's message,
/// which names the argument) with code 2; a command's error is `error: …` with code 2 and
/// nothing on stdout.
pub fn invoke<I, T>(args: I) -> Outcome
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    invoke_with(args, None)
}

/// As [`invoke`], but a command whose output streams (`sweep` without `--output`) writes it to
/// `stdout` block by block as it is computed, in constant memory, instead of into
/// [`Outcome::stdout`] (which then holds nothing of it). Its arguments are checked before the
/// first byte, so an error still leaves `stdout` empty; a reader that goes away (a broken
/// pipe: `roverdyn sweep … | head`) ends the run at the next block, quietly, with code 0.
pub fn invoke_streaming<I, T>(args: I, stdout: &mut (dyn std::io::Write + Send)) -> Outcome
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    invoke_with(args, Some(stdout))
}

fn invoke_with<I, T>(args: I, stdout: Option<&mut (dyn std::io::Write + Send)>) -> Outcome
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    use clap::error::ErrorKind;
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let rendered = e.render().to_string();
            return match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => Outcome {
                    code: 0,
                    stdout: rendered,
                    stderr: String::new(),
                },
                // No command: one line naming them (the help is --help's).
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    use clap::CommandFactory as _;
                    let commands: Vec<String> = Cli::command()
                        .get_subcommands()
                        .map(|c| c.get_name().to_string())
                        .collect();
                    Outcome {
                        code: 2,
                        stdout: String::new(),
                        stderr: format!(
                            "error: roverdyn needs a command: {} (see --help)\n",
                            commands.join(", ")
                        ),
                    }
                }
                _ => {
                    // clap's message up to its first blank line (tips and usage follow it).
                    let message: Vec<&str> = rendered
                        .lines()
                        .map(str::trim)
                        .take_while(|l| !l.is_empty())
                        .collect();
                    Outcome {
                        code: 2,
                        stdout: String::new(),
                        stderr: format!("{} (see --help)\n", printable(&message.join(" "))),
                    }
                }
            };
        }
    };
    let mut warnings = Vec::new();
    let result = match &cli.command {
        Command::Check {
            model,
            limits,
            format,
        } => check(model, limits.as_deref(), *format, &mut warnings),
        Command::Tune {
            model,
            limits,
            free,
            output,
            format,
        } => tune(model, limits.as_deref(), free, output, *format),
        _ => run(&cli, &mut warnings, stdout).map(|stdout| (stdout, 0)),
    };
    let mut stderr: String = warnings
        .iter()
        .map(|w| format!("warning: {}\n", printable(w)))
        .collect();
    match result {
        Ok((stdout, code)) => Outcome {
            code,
            stdout,
            stderr,
        },
        Err(message) => {
            stderr.push_str(&format!("error: {}\n", printable(&message)));
            Outcome {
                code: 2,
                stdout: String::new(),
                stderr,
            }
        }
    }
}

/// `text` with every control character written as its escape (`\u{1b}`, `\t`): messages quote
/// what the user typed or what a file holds, and printing it raw could move the terminal's
/// cursor, recolour it or ring its bell, and would split the one-line message.
fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Runs the command and returns what to print, or the one error message; warnings are
/// collected in `warnings`.
fn run(
    cli: &Cli,
    warnings: &mut Vec<String>,
    stdout: Option<&mut (dyn std::io::Write + Send)>,
) -> Result<String, String> {
    match &cli.command {
        Command::Modal {
            model,
            azimuth,
            elevation,
            azimuth_rate,
            format,
            plot: plot_path,
        } => {
            if let Some(p) = plot_path {
                plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
            }
            let platform = roverdyn_scenario::load_platform(model, *azimuth, *elevation)
                .map_err(|e| e.to_string())?;
            let layout = Layout::of(&platform);
            let analysis = roverdyn_scenario::modal_analysis(&platform, model, *azimuth_rate)
                .map_err(|e| e.to_string())?;
            let rate = azimuth_rate.unwrap_or(0.0);
            let mut out = match format {
                Format::Text => roverdyn_scenario::text(model, &platform, &layout, &analysis, rate),
                Format::Json => {
                    roverdyn_scenario::ModalReport::new(&platform, &layout, &analysis, rate)
                        .to_json()
                }
            };
            if let Some(path) = plot_path {
                // Degrees back from radians carry the conversion's rounding (29.999999999999996):
                // the title shows them to 1e-9°.
                let degrees = roverdyn_scenario::numbers::degrees;
                let angles = platform.tower().map_or(String::new(), |t| {
                    format!(
                        "; tower at ψ = {}°, ϑ = {}°",
                        degrees(t.azimuth()),
                        degrees(t.elevation())
                    )
                });
                let svg = plot::mode_shapes(
                    &platform,
                    &layout,
                    &analysis.undamped,
                    format!("{} — undamped mode shapes", plot::case_name(model)),
                    format!(
                        "analysis I, modes in ascending frequency{angles}; at rest dashed, in the mode solid (displacements enlarged)"
                    ),
                );
                write_plot(path, &svg, *format, &mut out)?;
            }
            Ok(out)
        }
        Command::Comfort {
            model,
            class,
            speed,
            correlation,
            point,
            body,
            frequencies,
            format,
            azimuth,
            elevation,
            plot: plot_path,
        } => {
            if let Some(p) = plot_path {
                plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
            }
            let platform = roverdyn_scenario::load_platform(model, *azimuth, *elevation)
                .map_err(|e| e.to_string())?;
            let point = *point;
            let request = roverdyn_scenario::ComfortRequest {
                class: class.clone(),
                speed: *speed,
                correlation: *correlation,
                point,
                body: body.as_ref().map(|b| b.name().to_string()),
                frequencies: *frequencies,
            };
            let report = roverdyn_scenario::ComfortReport::compute(&platform, &request)
                .map_err(|e| format!("{}: {e}", model.display()))?;
            warnings.extend(report.linear_warning());
            let mut out = match format {
                Format::Text => report.text(model),
                Format::Json => report.to_json(),
            };
            if let Some(path) = plot_path {
                let natural: Vec<f64> = platform
                    .modal()
                    .map_err(|e| format!("{}: {e}", model.display()))?
                    .undamped
                    .iter()
                    .map(|m| m.frequency_hz())
                    .collect();
                let [x, y, z] = report.comfort.point;
                let [_, _, _, total] = report.weighted_rms();
                let svg = plot::comfort(
                    &report,
                    &natural,
                    format!(
                        "{} — ISO 8608 class {} at {} m/s: the {}'s point ({x}, {y}, {z}) m",
                        plot::case_name(model),
                        class.trim().to_ascii_uppercase(),
                        speed,
                        report.comfort.body
                    ),
                    format!(
                        "acceleration PSDs, unweighted and ISO 2631-1 weighted; total weighted r.m.s. {total:.4} m/s² ({})",
                        roverdyn::comfort::comfort_label(total)
                    ),
                );
                write_plot(path, &svg, *format, &mut out)?;
            }
            Ok(out)
        }
        Command::Check { .. } | Command::Tune { .. } => {
            unreachable!("check and tune are run by invoke")
        }
        Command::Report {
            model,
            limits,
            output,
        } => {
            let limits = load_limits(limits.as_deref())?;
            let platform =
                roverdyn_scenario::load_platform(model, None, None).map_err(|e| e.to_string())?;
            let html = roverdyn_scenario::html_report(model, &platform, &limits)
                .map_err(|e| format!("{}: {e}", model.display()))?;
            let mut files = output::Outputs::default();
            files.add(output, html.into_bytes(), "report");
            files.commit()?;
            Ok(format!("wrote {}\n", output.display()))
        }
        Command::Limits {
            model,
            limits,
            format,
        } => {
            let ride = limits
                .as_deref()
                .is_some_and(|path| roverdyn_scenario::LimitsFile::has_table(path, "ride"));
            let limits = load_limits(limits.as_deref())?;
            let platform =
                roverdyn_scenario::load_platform(model, None, None).map_err(|e| e.to_string())?;
            let report = roverdyn_scenario::LimitsReport::compute(&platform, &limits, ride)
                .map_err(|e| format!("{}: {e}", model.display()))?;
            Ok(match format {
                Format::Text => report.text(model, platform.gravity(), platform.body().heights()),
                Format::Json => report.json(),
            })
        }
        Command::Sensitivity { model, format } => {
            let text = roverdyn_scenario::LoadedModel::read(model).map_err(|e| e.to_string())?;
            let s = roverdyn_scenario::sensitivity(&text).map_err(|e| e.to_string())?;
            Ok(match format {
                Format::Text => roverdyn_scenario::sensitivity_text(model, &s),
                Format::Json => roverdyn_scenario::sensitivity_json(&s),
            })
        }
        Command::Simulate(args) => simulate::run(args, warnings),
        Command::Frf(args) => frf::run(args),
        Command::Map(args) => map::run(args),
        Command::Sweep(args) => sweep::run(args, stdout),
        Command::SweepMerge(args) => sweep::merge(args),
        Command::Export {
            model,
            azimuth,
            elevation,
            point,
            body,
            format: ExportFormat::Json,
            output,
        } => {
            let platform = roverdyn_scenario::load_platform(model, *azimuth, *elevation)
                .map_err(|e| e.to_string())?;
            let point = *point;
            let document = roverdyn_scenario::StateSpaceExport::of(&platform, point, body.clone())
                .map_err(|e| format!("{}: {e}", model.display()))?
                .to_json();
            match output {
                Some(path) => {
                    let mut files = output::Outputs::default();
                    files.add(path, document.into_bytes(), "state space");
                    files.commit()?;
                    Ok(format!("wrote {}\n", path.display()))
                }
                None => Ok(document),
            }
        }
    }
}

/// The limits file, or the defaults without one.
pub(crate) fn load_limits(
    path: Option<&std::path::Path>,
) -> Result<roverdyn::design::Limits, String> {
    match path {
        Some(path) => {
            roverdyn_scenario::LimitsFile::from_toml_file(path).map_err(|e| e.to_string())
        }
        None => Ok(roverdyn::design::Limits::default()),
    }
}

/// Writes a command's figure to `path` (all or nothing); a text report gets a `wrote` line.
fn write_plot(
    path: &std::path::Path,
    svg: &plot::Svg,
    format: Format,
    out: &mut String,
) -> Result<(), String> {
    let bytes = plot::encode(path, svg).map_err(|e| format!("--plot {}: {e}", path.display()))?;
    let mut files = output::Outputs::default();
    files.add(path, bytes, "plot");
    files.commit()?;
    if format == Format::Text {
        out.push_str(&format!("\nwrote {}\n", path.display()));
    }
    Ok(())
}

/// `check`: the report and exit code 0 (every check passes) or 1.
fn check(
    model: &std::path::Path,
    limits: Option<&std::path::Path>,
    format: Format,
    warnings: &mut Vec<String>,
) -> Result<(String, u8), String> {
    let limits = load_limits(limits)?;
    let platform =
        roverdyn_scenario::load_platform(model, None, None).map_err(|e| e.to_string())?;
    let report = roverdyn_scenario::check(&platform, &limits)
        .map_err(|e| format!("{}: {e}", model.display()))?;
    warnings.extend(roverdyn_scenario::check_warning(&report));
    let code = u8::from(!report.passed());
    let out = match format {
        Format::Text => roverdyn_scenario::check_text(model, &report),
        Format::Json => roverdyn_scenario::check_json(&report),
    };
    Ok((out, code))
}

/// `tune`: the before/after report and exit code 0 (the tuned model, written to `output`,
/// passes) or 1 (no design within the bounds passes; nothing written).
fn tune(
    model: &std::path::Path,
    limits: Option<&std::path::Path>,
    free: &std::path::Path,
    output: &std::path::Path,
    format: Format,
) -> Result<(String, u8), String> {
    let limits = load_limits(limits)?;
    let free = roverdyn_scenario::FreeFile::from_toml_file(free).map_err(|e| e.to_string())?;
    let text = roverdyn_scenario::LoadedModel::read(model).map_err(|e| e.to_string())?;
    // The errors name their file: the model, or the free-parameter file and its group.
    let tuned = roverdyn_scenario::tune(&text, &limits, &free).map_err(|e| e.to_string())?;
    let passes = tuned.passes();
    if passes {
        let mut files = output::Outputs::default();
        let body = format!(
            "# Tuned by `roverdyn tune` from {} (comments of the original are not kept).\n{}",
            model.display(),
            tuned.platform.to_toml_string()
        );
        files.add(output, body.into_bytes(), "tuned model");
        files.commit()?;
    }
    let report = match format {
        Format::Text => {
            let mut report = roverdyn_scenario::tune_text(model, &tuned);
            if passes {
                report.push_str(&format!("wrote {}\n", output.display()));
            }
            report
        }
        Format::Json => roverdyn_scenario::tune_json(&tuned, passes.then_some(output)),
    };
    Ok((report, if passes { 0 } else { 1 }))
}
