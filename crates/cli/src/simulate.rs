//! `roverdyn simulate`: flags and scenario files → excitation and options → CSV, plot, summary.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use roverdyn::excitation::Slew;
use roverdyn::excitation::{
    Flat, Harmonic, HarmonicInput, Iso8608, MovingRoad, Obstacle, ObstacleShape, Profile,
    RoadInput, SmoothRoad, check_coverage, read_profile_csv,
};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::TurningTower;
use roverdyn::prelude::*;
use roverdyn::response::{
    Energies, Method, Response, ResponseError, SimulationOptions, Slewing, element_outputs, energy,
    energy_slewing, simulate, simulate_blocks, simulate_slewing,
};
use serde::Deserialize;

use crate::plot;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodArg {
    /// Matrix exponential with first-order hold (default).
    Exact,
    /// Classical Runge-Kutta 4, fixed step.
    Rk4,
    /// Adaptive Dormand-Prince 5(4).
    Dopri5,
    /// Newmark average acceleration.
    Newmark,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RoadArg {
    /// No input (default).
    Smooth,
    /// u_i = A sin(omega t + phase), standing still.
    Harmonic,
    /// Half-sine bump at speed V.
    Bump,
    /// Ramp (curb) at speed V.
    Curb,
    /// ISO 8608 random road at speed V.
    Iso8608,
    /// Measured distance,left,right CSV at speed V.
    Profile,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackArg {
    /// z < 0.
    Left,
    /// z > 0.
    Right,
    /// Both tracks.
    Both,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The TOML model file (or `model` in the scenario's [simulation] table).
    model: Option<PathBuf>,
    /// A scenario TOML file with [simulation] and [excitation] tables; flags override it.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Duration [s] (default 10).
    #[arg(long)]
    duration: Option<f64>,
    /// Output interval and fixed step [s] (default 0.001).
    #[arg(long)]
    dt: Option<f64>,
    /// Integration method.
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// dopri5 relative tolerance (default 1e-9).
    #[arg(long)]
    rtol: Option<f64>,
    /// dopri5 absolute tolerance (default 1e-12).
    #[arg(long)]
    atol: Option<f64>,
    /// Initial displacement relative to static equilibrium, e.g. y=0.02,theta=0,phi=0 [m, rad].
    #[arg(long)]
    initial: Option<String>,
    /// Initial velocity, e.g. y=0.1 [m/s, rad/s].
    #[arg(long = "initial-velocity")]
    initial_velocity: Option<String>,
    /// Road excitation.
    #[arg(long, value_enum)]
    road: Option<RoadArg>,
    /// harmonic: amplitude A [m] at every suspension.
    #[arg(long)]
    amplitude: Option<f64>,
    /// harmonic: circular frequency [rad/s].
    #[arg(long)]
    omega: Option<f64>,
    /// harmonic: phase [rad] (default 0).
    #[arg(long)]
    phase: Option<f64>,
    /// bump/curb: height [m] (negative: pothole or step down).
    #[arg(long)]
    height: Option<f64>,
    /// bump/curb: bump length or rise length [m].
    #[arg(long)]
    length: Option<f64>,
    /// bump/curb/iso8608/profile: forward speed [m/s].
    #[arg(long)]
    speed: Option<f64>,
    /// bump/curb: ground distance of the obstacle's start ahead of the centre of mass [m] (default 1).
    #[arg(long)]
    start: Option<f64>,
    /// bump/curb: which wheel track (default both).
    #[arg(long, value_enum)]
    track: Option<TrackArg>,
    /// iso8608: road class A..H.
    #[arg(long)]
    class: Option<String>,
    /// iso8608: seed of the random phases (default 1).
    #[arg(long)]
    seed: Option<u64>,
    /// profile: the distance,left,right CSV [m].
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Write the CSV here instead of stdout.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Write a six-panel figure (y, theta, phi and their rates) to this .svg or .png file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Add the energy columns (kinetic, elastic, dissipated, road_work, energy_balance).
    #[arg(long)]
    energy: bool,
    /// Report q, deflections and forces absolute (static equilibrium added).
    #[arg(long)]
    absolute: bool,
    /// Slew the tower: azimuth_deg=FROM:TO[,elevation_deg=FROM:TO] [deg], quintic rest-to-rest.
    #[arg(long)]
    slew: Option<String>,
    /// Duration of the slew [s].
    #[arg(long = "slew-duration")]
    slew_duration: Option<f64>,
    /// Start of the slew [s] (default 0).
    #[arg(long = "slew-start")]
    slew_start: Option<f64>,
    /// Tower azimuth [deg] (overrides the model's tower.azimuth_deg).
    #[arg(long)]
    azimuth: Option<f64>,
    /// Tower elevation [deg] (overrides the model's tower.elevation_deg).
    #[arg(long)]
    elevation: Option<f64>,
}

/// A per-suspension value in a scenario file: one number for all, or one per suspension.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum PerSuspension {
    One(f64),
    Many(Vec<f64>),
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    #[serde(default)]
    simulation: ScenarioSimulation,
    #[serde(default)]
    excitation: ScenarioExcitation,
    slew: Option<ScenarioSlew>,
}

/// An angle's `FROM:TO` in a scenario's `[slew]`: the flag's text or two numbers.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum SlewEnds {
    Text(String),
    Pair([f64; 2]),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioSlew {
    azimuth_deg: Option<SlewEnds>,
    elevation_deg: Option<SlewEnds>,
    duration: Option<f64>,
    start: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioSimulation {
    model: Option<PathBuf>,
    duration: Option<f64>,
    dt: Option<f64>,
    method: Option<MethodArg>,
    rtol: Option<f64>,
    atol: Option<f64>,
    initial: Option<toml::Table>,
    initial_velocity: Option<toml::Table>,
    output: Option<PathBuf>,
    plot: Option<PathBuf>,
    energy: Option<bool>,
    absolute: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioExcitation {
    road: Option<RoadArg>,
    amplitude: Option<PerSuspension>,
    omega: Option<PerSuspension>,
    phase: Option<PerSuspension>,
    height: Option<f64>,
    length: Option<f64>,
    speed: Option<f64>,
    start: Option<f64>,
    track: Option<TrackArg>,
    class: Option<String>,
    seed: Option<u64>,
    correlation: Option<f64>,
    profile: Option<PathBuf>,
}

fn read_scenario(path: &Path) -> Result<ScenarioFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the scenario file: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| {
            let before = &text[..s.start.min(text.len())];
            (
                before.matches('\n').count() + 1,
                before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
            )
        });
        format!(
            "{}: line {line}, column {column}: {}",
            path.display(),
            e.message().trim()
        )
    })
}

/// The coordinate names as a message lists them.
fn expected_names(layout: &Layout) -> String {
    layout.names().join(", ")
}

/// Parses `y=0.02,theta=0` (CLI) into a full q vector.
fn parse_coordinates(layout: &Layout, flag: &str, text: &str) -> Result<Vec<f64>, String> {
    let mut q = vec![0.0; layout.dof()];
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let (name, value) = item.split_once('=').ok_or_else(|| {
            format!("{flag}: expected name=value pairs like y=0.02, got `{item}`")
        })?;
        let index = layout.index(name.trim()).ok_or_else(|| {
            format!(
                "{flag}: unknown coordinate `{}`, expected one of {}",
                name.trim(),
                expected_names(layout)
            )
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("{flag}: `{}` is not a number", value.trim()))?;
        if !v.is_finite() {
            return Err(format!("{flag}: {} must be finite, got {v}", name.trim()));
        }
        q[index] = v;
    }
    Ok(q)
}

/// Scenario `initial = { y = 0.02 }` tables into a q vector.
fn table_coordinates(
    layout: &Layout,
    file: &Path,
    key: &str,
    table: &toml::Table,
) -> Result<Vec<f64>, String> {
    let mut q = vec![0.0; layout.dof()];
    for (name, value) in table {
        let index = layout.index(name).ok_or_else(|| {
            format!(
                "{}: [simulation] {key}: unknown coordinate `{name}`, expected one of {}",
                file.display(),
                expected_names(layout)
            )
        })?;
        let v = value
            .as_float()
            .or_else(|| value.as_integer().map(|i| i as f64))
            .ok_or_else(|| {
                format!(
                    "{}: [simulation] {key}.{name} must be a number",
                    file.display()
                )
            })?;
        q[index] = v;
    }
    Ok(q)
}

/// Resolves a path in a scenario file relative to the scenario's folder.
fn relative_to(scenario: Option<&Path>, path: &Path) -> PathBuf {
    match scenario.and_then(Path::parent) {
        Some(dir) if path.is_relative() => dir.join(path),
        _ => path.to_path_buf(),
    }
}

fn per_suspension(
    file: &str,
    key: &str,
    value: Option<&PerSuspension>,
    n: usize,
) -> Result<Option<Vec<f64>>, String> {
    match value {
        None => Ok(None),
        Some(PerSuspension::One(v)) => Ok(Some(vec![*v; n])),
        Some(PerSuspension::Many(v)) if v.len() == n => Ok(Some(v.clone())),
        Some(PerSuspension::Many(v)) => Err(format!(
            "{file}: [excitation] {key} must hold {n} values (one per suspension), got {}",
            v.len()
        )),
    }
}

pub fn run(args: &SimulateArgs, warnings: &mut Vec<String>) -> Result<String, String> {
    let scenario = match &args.scenario {
        Some(path) => read_scenario(path)?,
        None => ScenarioFile::default(),
    };
    let scenario_path = args.scenario.as_deref();
    let scenario_name =
        scenario_path.map_or_else(|| "--scenario".to_string(), |p| p.display().to_string());
    let (sim, exc) = (&scenario.simulation, &scenario.excitation);
    let model =
        match (&args.model, &sim.model) {
            (Some(m), _) => m.clone(),
            (None, Some(m)) => relative_to(scenario_path, m),
            (None, None) => return Err(
                "simulate needs a MODEL.toml argument or a scenario whose [simulation] has `model`"
                    .into(),
            ),
        };
    let platform = crate::load_model(&model, args.azimuth, args.elevation)?;
    let layout = Layout::of(&platform);
    let system = platform
        .linear_system()
        .map_err(|e| format!("{}: {e}", model.display()))?;
    let n_susp = platform.suspensions().len();

    let slewing_asked = args.slew.is_some() || scenario.slew.is_some();
    let default_method = if slewing_asked {
        MethodArg::Dopri5
    } else {
        MethodArg::Exact
    };
    let method = match args.method.or(sim.method).unwrap_or(default_method) {
        MethodArg::Exact => Method::Exact,
        MethodArg::Rk4 => Method::Rk4,
        MethodArg::Dopri5 => Method::Dopri5,
        MethodArg::Newmark => Method::Newmark,
    };
    if method != Method::Dopri5 {
        let given = [
            ("--rtol", args.rtol.is_some()),
            ("--atol", args.atol.is_some()),
            ("`rtol`", sim.rtol.is_some()),
            ("`atol`", sim.atol.is_some()),
        ];
        if let Some((name, _)) = given.iter().find(|(_, set)| *set) {
            let from_file = !name.starts_with("--");
            let place = if from_file {
                format!("{scenario_name}: [simulation] ")
            } else {
                String::new()
            };
            let message = format!(
                "{place}{name} sets dopri5's tolerance, but the method is {} (a fixed step)",
                method.as_str()
            );
            // A file's tolerance under a method the command line chose: the flag wins, say so.
            if from_file && args.method.is_some() {
                warnings.push(format!("{message}; it is ignored"));
            } else {
                return Err(format!("{message}; drop it or use --method dopri5"));
            }
        }
    }
    let initial = match (&args.initial, &sim.initial) {
        (Some(text), _) => parse_coordinates(&layout, "--initial", text)?,
        (None, Some(t)) => table_coordinates(&layout, Path::new(&scenario_name), "initial", t)?,
        (None, None) => Vec::new(),
    };
    let initial_velocity = match (&args.initial_velocity, &sim.initial_velocity) {
        (Some(text), _) => parse_coordinates(&layout, "--initial-velocity", text)?,
        (None, Some(t)) => {
            table_coordinates(&layout, Path::new(&scenario_name), "initial_velocity", t)?
        }
        (None, None) => Vec::new(),
    };
    let options = SimulationOptions {
        duration: args.duration.or(sim.duration).unwrap_or(10.0),
        dt: args.dt.or(sim.dt).unwrap_or(1e-3),
        method,
        rtol: args
            .rtol
            .or(sim.rtol)
            .unwrap_or(roverdyn::response::DEFAULT_RTOL),
        atol: args
            .atol
            .or(sim.atol)
            .unwrap_or(roverdyn::response::DEFAULT_ATOL),
        initial,
        initial_velocity,
    };
    let plot_given = args
        .plot
        .clone()
        .or_else(|| sim.plot.as_ref().map(|p| relative_to(scenario_path, p)));
    if let Some(p) = &plot_given {
        plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
    }
    let (road, road_title) = build_road(
        args,
        exc,
        &scenario_name,
        scenario_path,
        &platform,
        n_susp,
        options.duration,
    )?;
    let slew = build_slew(args, scenario.slew.as_ref(), &scenario_name, &platform)?;
    let turning = match &slew {
        Some(_) => TurningTower::new(&platform),
        None => None,
    };
    let slewing = match (&turning, &slew) {
        (Some(tower), Some(slew)) => Some(Slewing { tower, slew }),
        _ => None,
    };
    let output = args
        .output
        .clone()
        .or_else(|| sim.output.as_ref().map(|p| relative_to(scenario_path, p)));
    let plot_path = args
        .plot
        .clone()
        .or_else(|| sim.plot.as_ref().map(|p| relative_to(scenario_path, p)));
    let absolute = args.absolute || sim.absolute.unwrap_or(false);
    let with_energy = args.energy || sim.energy.unwrap_or(false);
    if method == Method::Newmark {
        newmark_warning(&system, options.dt, warnings);
    }
    // A CSV to a file without a figure streams: memory stays that of one block.
    if let (Some(path), None, None) = (&output, &plot_path, &slewing) {
        let stream = Streamed {
            platform: &platform,
            system: &system,
            layout: &layout,
            absolute,
            with_energy,
        };
        return stream.run(road.as_ref(), &options, path);
    }
    let response = match &slewing {
        Some(s) => simulate_slewing(&system, s, road.as_ref(), &options),
        None => simulate(&system, road.as_ref(), &options),
    }
    .map_err(|e| e.to_string())?;
    let q_st: Vec<f64> = system.static_equilibrium().iter().copied().collect();
    let energies = with_energy.then(|| match &slewing {
        Some(s) => energy_slewing(&system, &layout, &response, s),
        None => energy(&system, &layout, &response),
    });
    let energies = energies.transpose().map_err(|e| e.to_string())?;
    let whole = energies.as_ref().map(|account| BlockEnergies {
        account,
        before: [0.0; 3],
        initial: [account.kinetic[0], account.elastic[0]],
    });
    let mut csv = csv_header(&platform, &layout, with_energy);
    csv.reserve(response.len() * 300);
    csv_rows(
        &mut csv,
        &platform,
        &layout,
        slewing.as_ref(),
        &response,
        0,
        absolute.then_some(q_st.as_slice()),
        whole.as_ref(),
    )?;
    let mut summary = String::new();
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &plot_path {
        let subtitle = format!(
            "{}; {}; method {}",
            case_start(&options, &layout),
            if absolute {
                "absolute (static equilibrium included)"
            } else {
                "relative to static equilibrium"
            },
            method.as_str()
        );
        let slewing_note = if slewing.is_some() {
            "; tower slewing"
        } else {
            ""
        };
        let title = format!("{} — {road_title}{slewing_note}", plot::case_name(&model));
        let svg = plot::time_history(
            &response,
            &layout,
            &platform,
            absolute.then_some(q_st.as_slice()),
            title,
            subtitle,
        );
        let bytes =
            plot::encode(path, svg).map_err(|e| format!("--plot {}: {e}", path.display()))?;
        files.add(path, bytes, "plot");
    }
    match &output {
        Some(path) => {
            files.add(path, csv.into_bytes(), "CSV");
            files.commit()?;
            let _ = writeln!(
                summary,
                "wrote {} ({} samples, t = 0..{} s, method {}, {} evaluations)",
                path.display(),
                response.len(),
                response.t[response.len() - 1],
                method.as_str(),
                response.evaluations
            );
            if let Some(p) = &plot_path {
                let _ = writeln!(summary, "wrote {}", p.display());
            }
            Ok(summary)
        }
        None => {
            files.commit()?;
            Ok(csv)
        }
    }
}

fn build_road(
    args: &SimulateArgs,
    exc: &ScenarioExcitation,
    scenario_name: &str,
    scenario_path: Option<&Path>,
    platform: &Platform,
    n: usize,
    duration: f64,
) -> Result<(Box<dyn RoadInput>, String), String> {
    let kind = args.road.or(exc.road).unwrap_or(RoadArg::Smooth);
    let need = |flag: &str, value: Option<f64>| {
        value.ok_or_else(|| format!("--road {} needs --{flag}", road_name(kind)))
    };
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let speed = || need("speed", args.speed.or(exc.speed));
    let map = |e: roverdyn::excitation::ExcitationError| format!("--road {}: {e}", road_name(kind));
    let misplaced: Vec<&str> = [
        (
            "amplitude",
            args.amplitude.is_some(),
            matches!(kind, RoadArg::Harmonic),
        ),
        (
            "omega",
            args.omega.is_some(),
            matches!(kind, RoadArg::Harmonic),
        ),
        (
            "height",
            args.height.is_some(),
            matches!(kind, RoadArg::Bump | RoadArg::Curb),
        ),
        (
            "length",
            args.length.is_some(),
            matches!(kind, RoadArg::Bump | RoadArg::Curb),
        ),
        (
            "class",
            args.class.is_some(),
            matches!(kind, RoadArg::Iso8608),
        ),
        (
            "profile",
            args.profile.is_some(),
            matches!(kind, RoadArg::Profile),
        ),
        (
            "speed",
            args.speed.is_some(),
            !matches!(kind, RoadArg::Smooth | RoadArg::Harmonic),
        ),
    ]
    .iter()
    .filter(|(_, given, applies)| *given && !applies)
    .map(|(name, _, _)| *name)
    .collect();
    if let Some(flag) = misplaced.first() {
        return Err(format!(
            "--{flag} does not apply to --road {}",
            road_name(kind)
        ));
    }
    Ok(match kind {
        RoadArg::Smooth => (
            Box::new(SmoothRoad { suspensions: n }),
            "free vibration (smooth road)".to_string(),
        ),
        RoadArg::Harmonic => {
            let from_file =
                |key: &str, v: Option<&PerSuspension>| per_suspension(scenario_name, key, v, n);
            let amplitude = match args.amplitude {
                Some(a) => vec![a; n],
                None => from_file("amplitude", exc.amplitude.as_ref())?
                    .ok_or("--road harmonic needs --amplitude")?,
            };
            let omega = match args.omega {
                Some(w) => vec![w; n],
                None => from_file("omega", exc.omega.as_ref())?
                    .ok_or("--road harmonic needs --omega")?,
            };
            let phase = match args.phase {
                Some(p) => vec![p; n],
                None => from_file("phase", exc.phase.as_ref())?.unwrap_or_else(|| vec![0.0; n]),
            };
            let inputs = (0..n)
                .map(|i| HarmonicInput {
                    amplitude: amplitude[i],
                    omega: omega[i],
                    phase: phase[i],
                })
                .collect();
            let title = format!(
                "harmonic road input, A = {} m, ω = {} rad/s",
                one_or_each(&amplitude),
                one_or_each(&omega)
            );
            (Box::new(Harmonic::new(inputs).map_err(map)?), title)
        }
        RoadArg::Bump | RoadArg::Curb => {
            let shape = if kind == RoadArg::Bump {
                ObstacleShape::HalfSine
            } else {
                ObstacleShape::Ramp
            };
            let height = need("height", args.height.or(exc.height))?;
            let length = need("length", args.length.or(exc.length))?;
            let obstacle = Obstacle::new(
                shape,
                height,
                length,
                args.start.or(exc.start).unwrap_or(1.0),
            )
            .map_err(map)?;
            let track = args.track.or(exc.track).unwrap_or(TrackArg::Both);
            let on = |side: TrackArg| -> Box<dyn Profile> {
                if track == TrackArg::Both || track == side {
                    Box::new(obstacle)
                } else {
                    Box::new(Flat)
                }
            };
            let v = speed()?;
            let title = format!(
                "{} {} m over {} m at {v} m/s, {} track{}",
                if kind == RoadArg::Bump {
                    "half-sine bump"
                } else {
                    "curb (ramp)"
                },
                height,
                length,
                match track {
                    TrackArg::Left => "left",
                    TrackArg::Right => "right",
                    TrackArg::Both => "each",
                },
                if track == TrackArg::Both { "" } else { " only" }
            );
            let road =
                MovingRoad::new(points, v, on(TrackArg::Left), on(TrackArg::Right)).map_err(map)?;
            (Box::new(road), title)
        }
        RoadArg::Iso8608 => {
            let class = args
                .class
                .clone()
                .or_else(|| exc.class.clone())
                .ok_or("--road iso8608 needs --class")?;
            let seed = args.seed.or(exc.seed).unwrap_or(1);
            let mut iso = Iso8608::class(&class, seed).map_err(map)?;
            if let Some(rho) = exc.correlation {
                iso.correlation = rho;
            }
            let (left, right) = iso.spectral_tracks().map_err(map)?;
            let v = speed()?;
            let road = MovingRoad::new(points, v, Box::new(left), Box::new(right)).map_err(map)?;
            let title = format!("ISO 8608 class {class} road at {v} m/s (seed {seed})");
            (Box::new(road), title)
        }
        RoadArg::Profile => {
            let path = match (&args.profile, &exc.profile) {
                (Some(p), _) => p.clone(),
                (None, Some(p)) => relative_to(scenario_path, p),
                (None, None) => return Err("--road profile needs --profile road.csv".into()),
            };
            let (left, right) = read_profile_csv(&path).map_err(|e| e.to_string())?;
            let v = speed()?;
            let road =
                MovingRoad::new(points, v, Box::new(left.clone()), Box::new(right)).map_err(map)?;
            check_coverage(&left, road.ground_span(duration))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            let title = format!(
                "measured profile {} at {v} m/s",
                crate::plot::case_name(&path)
            );
            (Box::new(road), title)
        }
    })
}

/// `0.01` when every suspension has the same value, else `each 0.01, 0.02, …`.
fn one_or_each(values: &[f64]) -> String {
    match values.first() {
        Some(first) if values.iter().all(|v| v.to_bits() == first.to_bits()) => format!("{first}"),
        _ => {
            let each: Vec<String> = values.iter().map(f64::to_string).collect();
            format!("each {}", each.join(", "))
        }
    }
}

/// How a run starts, for a figure's subtitle: from rest at static equilibrium, or the given
/// non-zero initial displacements and velocities.
fn case_start(options: &SimulationOptions, layout: &Layout) -> String {
    let given = |values: &[f64], prime: &str| -> Vec<String> {
        layout
            .names()
            .iter()
            .zip(values)
            .filter(|(_, v)| **v != 0.0)
            .map(|(name, v)| format!("{name}{prime} = {v}"))
            .collect()
    };
    let mut start = given(&options.initial, "");
    start.extend(given(&options.initial_velocity, "'"));
    if start.is_empty() {
        "from rest at static equilibrium".to_string()
    } else {
        format!("initial {}", start.join(", "))
    }
}

fn road_name(kind: RoadArg) -> &'static str {
    match kind {
        RoadArg::Smooth => "smooth",
        RoadArg::Harmonic => "harmonic",
        RoadArg::Bump => "bump",
        RoadArg::Curb => "curb",
        RoadArg::Iso8608 => "iso8608",
        RoadArg::Profile => "profile",
    }
}

/// Says when Newmark's step is coarse for the stiffest mode.
fn newmark_warning(system: &LinearSystem, dt: f64, warnings: &mut Vec<String>) {
    let (steps, omega) = roverdyn::response::steps_per_period(system, dt);
    if steps < roverdyn::response::NEWMARK_MIN_STEPS_PER_PERIOD {
        warnings.push(format!(
            "newmark with dt = {dt} s takes {steps:.2} steps per period of the stiffest \
             mode ({omega:.4} rad/s); below {} its period and amplitude errors grow \
             (≈ (omega dt)²/12): use a smaller --dt or another method",
            roverdyn::response::NEWMARK_MIN_STEPS_PER_PERIOD
        ));
    }
}

/// Samples per block of a streamed run.
const STREAM_BLOCK: usize = 4096;

/// A run whose CSV goes to a file block by block ([`simulate_blocks`]): written to a
/// temporary, renamed when complete, removed on an error.
struct Streamed<'a> {
    platform: &'a Platform,
    system: &'a LinearSystem,
    layout: &'a Layout,
    absolute: bool,
    with_energy: bool,
}

impl Streamed<'_> {
    fn run(
        &self,
        road: &dyn roverdyn::excitation::RoadInput,
        options: &SimulationOptions,
        path: &Path,
    ) -> Result<String, String> {
        let mut file = crate::output::Stream::create(path)?;
        file.write(&csv_header(self.platform, self.layout, self.with_energy))?;
        let q_st: Vec<f64> = self.system.static_equilibrium().iter().copied().collect();
        let static_equilibrium = self.absolute.then_some(q_st.as_slice());
        // What came before the block: the integrals at its first sample and the run's E(0).
        let mut before = [0.0; 3];
        let mut initial: Option<[f64; 2]> = None;
        let (mut last_t, mut text, mut first) = (0.0, String::new(), true);
        let run = simulate_blocks(self.system, road, options, STREAM_BLOCK, &mut |block| {
            let account = self
                .with_energy
                .then(|| energy(self.system, self.layout, block))
                .transpose()?;
            let energies = account.as_ref().map(|account| BlockEnergies {
                account,
                before,
                initial: *initial.get_or_insert([account.kinetic[0], account.elastic[0]]),
            });
            text.clear();
            // Later blocks begin with the previous block's last sample, written already.
            let from = usize::from(!std::mem::replace(&mut first, false));
            csv_rows(
                &mut text,
                self.platform,
                self.layout,
                None,
                block,
                from,
                static_equilibrium,
                energies.as_ref(),
            )
            .and_then(|()| file.write(&text))
            .map_err(ResponseError::Sink)?;
            if let Some(e) = &energies {
                let [d, r, w, _] = e.at(block.len() - 1);
                before = [d, r, w];
            }
            last_t = block.t[block.len() - 1];
            Ok(())
        })
        .map_err(|e| e.to_string())?;
        file.commit()?;
        Ok(format!(
            "wrote {} ({} samples, t = 0..{last_t} s, method {}, {} evaluations)\n",
            path.display(),
            run.samples,
            options.method.as_str(),
            run.evaluations
        ))
    }
}

/// The CSV header row.
fn csv_header(platform: &Platform, layout: &Layout, with_energy: bool) -> String {
    let names = layout.names();
    let (own, further) = names.split_at(3);
    let mut out = String::from("t");
    for name in own {
        let _ = write!(out, ",{name}");
    }
    for name in own {
        let _ = write!(out, ",{name}_dot");
    }
    for name in further {
        let _ = write!(out, ",{name},{name}_dot");
    }
    for name in &names {
        let _ = write!(out, ",{name}_ddot");
    }
    for e in layout.elements() {
        let (deflection, force) = e.columns();
        let _ = write!(out, ",{deflection},{force}");
    }
    let tower = platform.tower();
    if tower.is_some() {
        out.push_str(",azimuth_deg,elevation_deg");
    }
    if with_energy {
        out.push_str(",kinetic,elastic,dissipated,road_work");
        if tower.is_some() {
            out.push_str(",drive_work");
        }
        out.push_str(",energy_balance");
    }
    out.push('\n');
    out
}

/// The energy columns of a block of a streamed run: its account, and what came before it —
/// the integrals up to the block's first sample (dissipated, road work, drive work) and the
/// run's E(0).
struct BlockEnergies<'e> {
    account: &'e Energies,
    before: [f64; 3],
    /// The run's kinetic and elastic energy at t = 0.
    initial: [f64; 2],
}

impl BlockEnergies<'_> {
    /// (dissipated, road_work, drive_work, energy_balance) at sample k of the block.
    fn at(&self, k: usize) -> [f64; 4] {
        let e = self.account;
        let [d, r, w] = self.before;
        let (d, r, w) = (e.dissipated[k] + d, e.road_work[k] + r, e.drive_work[k] + w);
        let [k0, v0] = self.initial;
        [d, r, w, e.kinetic[k] + e.elastic[k] + d - r - w - k0 - v0]
    }
}

/// The CSV rows of samples `from..` of `r` into `out`; `energies` for the energy columns (of a
/// whole run: its own account; of a block: see [`BlockEnergies`]).
#[allow(clippy::too_many_arguments)]
fn csv_rows(
    out: &mut String,
    platform: &Platform,
    layout: &Layout,
    slewing: Option<&Slewing<'_>>,
    r: &Response,
    from: usize,
    static_equilibrium: Option<&[f64]>,
    energies: Option<&BlockEnergies<'_>>,
) -> Result<(), String> {
    let tower = platform.tower();
    let elements = element_outputs(layout, r, static_equilibrium).map_err(|e| e.to_string())?;
    let zeros = vec![0.0; layout.dof()];
    let offset = static_equilibrium.unwrap_or(&zeros);
    let mut buffer = zmij::Buffer::new();
    // The solvers refuse a non-finite state, but a finite one can still overflow what is
    // derived from it (an energy of k u² with u = 1e300): the first such value is an error.
    let overflow: std::cell::Cell<Option<f64>> = std::cell::Cell::new(None);
    let mut field = |out: &mut String, v: f64| {
        out.push(',');
        if !v.is_finite() && overflow.get().is_none() {
            overflow.set(Some(v));
        }
        crate::numbers::push(out, &mut buffer, v);
    };
    let mut time = zmij::Buffer::new();
    for k in from..r.len() {
        crate::numbers::push(out, &mut time, r.t[k]);
        let (q, q_dot) = (r.q(k), r.q_dot(k));
        for i in 0..3 {
            field(out, q[i] + offset[i]);
        }
        for v in &q_dot[..3] {
            field(out, *v);
        }
        for i in 3..q.len() {
            field(out, q[i] + offset[i]);
            field(out, q_dot[i]);
        }
        for v in r.q_ddot(k) {
            field(out, *v);
        }
        for i in 0..elements.elements {
            let j = k * elements.elements + i;
            field(out, elements.deflection[j]);
            field(out, elements.force[j]);
        }
        if let Some(t) = tower {
            let (azimuth, elevation) = match slewing {
                Some(s) => {
                    let (a, e) = s.slew.state(r.t[k]);
                    (a[0], e[0])
                }
                None => (t.azimuth(), t.elevation()),
            };
            field(out, azimuth.to_degrees());
            field(out, elevation.to_degrees());
        }
        if let Some(block) = energies {
            let e = block.account;
            let [dissipated, road_work, drive_work, balance] = block.at(k);
            for v in [e.kinetic[k], e.elastic[k], dissipated, road_work] {
                field(out, v);
            }
            if tower.is_some() {
                field(out, drive_work);
            }
            field(out, balance);
        }
        out.push('\n');
        if let Some(v) = overflow.get() {
            return Err(format!(
                "at t = {} s a derived output (force, energy or angle) is {v}: the response's \
                 magnitude overflows double precision; scale the excitation or the model",
                r.t[k]
            ));
        }
    }
    Ok(())
}

/// `FROM:TO` in degrees, as radians.
fn slew_ends(what: &str, text: &str) -> Result<(f64, f64), String> {
    let parse = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{what}: `{}` is not a finite number", s.trim()))
    };
    match text.split_once(':') {
        Some((from, to)) => Ok((parse(from)?.to_radians(), parse(to)?.to_radians())),
        None => Err(format!("{what}: expected FROM:TO in degrees, got `{text}`")),
    }
}

/// The slew from `--slew`, `--slew-duration`, `--slew-start` over a scenario's `[slew]`; angles
/// not given stay at the model's (or `--azimuth`/`--elevation`'s) value.
fn build_slew(
    args: &SimulateArgs,
    file: Option<&ScenarioSlew>,
    scenario: &str,
    platform: &Platform,
) -> Result<Option<Slew>, String> {
    if args.slew.is_none() && file.is_none() {
        for (flag, given) in [
            ("--slew-duration", args.slew_duration.is_some()),
            ("--slew-start", args.slew_start.is_some()),
        ] {
            if given {
                return Err(format!("{flag} needs --slew"));
            }
        }
        return Ok(None);
    }
    let Some(tower) = platform.tower() else {
        return Err("--slew needs a [tower] table in the model".into());
    };
    let (mut azimuth, mut elevation) = (
        (tower.azimuth(), tower.azimuth()),
        (tower.elevation(), tower.elevation()),
    );
    let file = file.cloned().unwrap_or_default();
    if args.slew.is_none() {
        let from_file = |key: &str,
                         ends: &Option<SlewEnds>|
         -> Result<Option<(f64, f64)>, String> {
            let what = format!("{scenario}: [slew] {key}");
            match ends {
                None => Ok(None),
                Some(SlewEnds::Text(t)) => slew_ends(&what, t).map(Some),
                Some(SlewEnds::Pair([a, b])) if a.is_finite() && b.is_finite() => {
                    Ok(Some((a.to_radians(), b.to_radians())))
                }
                Some(SlewEnds::Pair(pair)) => Err(format!("{what}: must be finite, got {pair:?}")),
            }
        };
        if let Some(a) = from_file("azimuth_deg", &file.azimuth_deg)? {
            azimuth = a;
        }
        if let Some(e) = from_file("elevation_deg", &file.elevation_deg)? {
            elevation = e;
        }
    }
    if let Some(text) = &args.slew {
        for item in text.split(',').filter(|s| !s.trim().is_empty()) {
            let Some((key, ends)) = item.split_once('=') else {
                return Err(format!(
                    "--slew: expected azimuth_deg=FROM:TO or elevation_deg=FROM:TO, got `{item}`"
                ));
            };
            let ends = slew_ends(&format!("--slew {}", key.trim()), ends)?;
            match key.trim() {
                "azimuth_deg" => azimuth = ends,
                "elevation_deg" => elevation = ends,
                other => {
                    return Err(format!(
                        "--slew: unknown angle `{other}`, expected azimuth_deg or elevation_deg"
                    ));
                }
            }
        }
    }
    let duration = args
        .slew_duration
        .or(file.duration)
        .ok_or("--slew needs --slew-duration (or `duration` in the scenario's [slew])")?;
    let start = args.slew_start.or(file.start).unwrap_or(0.0);
    Slew::new(azimuth, elevation, start, duration)
        .map(Some)
        .map_err(|e| format!("--slew: {e}"))
}
