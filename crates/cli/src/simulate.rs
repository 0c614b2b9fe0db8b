//! `roverdyn simulate`: flags → [`Overrides`] over the scenario file → the run → CSV, plot,
//! summary. The schema, the merge and the road live in roverdyn-scenario.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::lagrange::TurningTower;
use roverdyn::response::{ResponseError, Slewing, simulate, simulate_slewing};
use roverdyn_scenario::{
    MethodName, Overrides, RoadKind, Scenario, ScenarioFile, SimulateCsv, Track,
};

use roverdyn_scenario::figures as plot;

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
    method: Option<MethodName>,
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
    road: Option<RoadKind>,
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
    track: Option<Track>,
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
    /// Add the columns point_acc_vertical, point_acc_longitudinal, point_acc_lateral of the
    /// point x,y,z [m, platform axes from S].
    #[arg(long)]
    point: Option<String>,
    /// The body the point rides on: platform, tower or a payload's name (default: the tower
    /// when there is one).
    #[arg(long)]
    body: Option<roverdyn_scenario::BodyName>,
    /// Add the point's ISO 2631-1 weighted accelerations (Wk vertical, Wd horizontal).
    #[arg(long)]
    weighted: bool,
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

impl SimulateArgs {
    /// The flags as overrides of the scenario file.
    fn overrides(&self) -> Result<Overrides, String> {
        Ok(Overrides {
            model: self.model.clone(),
            duration: self.duration,
            dt: self.dt,
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
            initial: self.initial.clone(),
            initial_velocity: self.initial_velocity.clone(),
            road: self.road,
            amplitude: self.amplitude,
            omega: self.omega,
            phase: self.phase,
            height: self.height,
            length: self.length,
            speed: self.speed,
            start: self.start,
            track: self.track,
            class: self.class.clone(),
            seed: self.seed,
            profile: self.profile.clone(),
            output: self.output.clone(),
            plot: self.plot.clone(),
            energy: self.energy,
            absolute: self.absolute,
            slew: self.slew.clone(),
            slew_duration: self.slew_duration,
            slew_start: self.slew_start,
            azimuth: self.azimuth,
            elevation: self.elevation,
            point: self.point.as_deref().map(crate::parse_point).transpose()?,
            body: self.body.clone(),
            weighted: self.weighted,
        })
    }
}

pub fn run(args: &SimulateArgs, warnings: &mut Vec<String>) -> Result<String, String> {
    let file = match &args.scenario {
        Some(path) => ScenarioFile::from_toml_file(path).map_err(|e| e.to_string())?,
        None => ScenarioFile::default(),
    };
    let scenario = Scenario::resolve(
        &file,
        args.scenario.as_deref(),
        &args.overrides()?,
        warnings,
    )
    .map_err(|e| e.to_string())?;
    if let Some(p) = &scenario.plot {
        plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
    }
    warnings.extend(scenario.newmark_warning());
    let csv = SimulateCsv {
        platform: &scenario.platform,
        layout: &scenario.layout,
        system: &scenario.system,
        absolute: scenario.absolute,
        energy: scenario.energy,
        point: scenario.point,
    };
    let method = scenario.options.method.as_str();
    // A CSV to a file without a figure streams: memory stays that of one block.
    if let (Some(path), None, None) = (&scenario.output, &scenario.plot, &scenario.slew) {
        let mut file = crate::output::Stream::create(path)?;
        let run = csv
            .stream(scenario.road.as_ref(), &scenario.options, &mut |text| {
                file.write(text)
            })
            .map_err(|e| e.to_string())?;
        file.commit()?;
        return Ok(format!(
            "wrote {} ({} samples, t = 0..{} s, method {method}, {} evaluations)\n",
            path.display(),
            run.samples,
            run.last_t,
            run.evaluations
        ));
    }
    let turning = scenario
        .slew
        .as_ref()
        .and_then(|_| TurningTower::new(&scenario.platform));
    let slewing = match (&turning, &scenario.slew) {
        (Some(tower), Some(slew)) => Some(Slewing { tower, slew }),
        _ => None,
    };
    let (system, road, options) = (&scenario.system, scenario.road.as_ref(), &scenario.options);
    let response = match &slewing {
        Some(s) => simulate_slewing(system, s, road, options),
        None => simulate(system, road, options),
    }
    .map_err(|e| match e {
        // Kept whole (CSV on stdout, a figure): say how to run it with bounded memory.
        ResponseError::TooManySamples { .. } if slewing.is_none() => {
            format!("{e}; or write the CSV with --output FILE and no --plot, which streams it")
        }
        _ => e.to_string(),
    })?;
    let text = csv
        .whole(&response, slewing.as_ref())
        .map_err(|e| e.to_string())?;
    let mut summary = String::new();
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &scenario.plot {
        let q_st: Vec<f64> = system.static_equilibrium().iter().copied().collect();
        let subtitle = format!(
            "{}; {}; method {method}",
            scenario.start(),
            if scenario.absolute {
                "absolute (static equilibrium included)"
            } else {
                "relative to static equilibrium"
            },
        );
        let title = format!(
            "{} — {}",
            plot::case_name(&scenario.model),
            scenario.title()
        );
        let svg = plot::time_history(
            &response,
            &scenario.layout,
            &scenario.platform,
            scenario.absolute.then_some(q_st.as_slice()),
            title,
            subtitle,
        );
        let bytes =
            plot::encode(path, &svg).map_err(|e| format!("--plot {}: {e}", path.display()))?;
        files.add(path, bytes, "plot");
    }
    match &scenario.output {
        Some(path) => {
            files.add(path, text.into_bytes(), "CSV");
            files.commit()?;
            let _ = writeln!(
                summary,
                "wrote {} ({} samples, t = 0..{} s, method {method}, {} evaluations)",
                path.display(),
                response.len(),
                response.t[response.len() - 1],
                response.evaluations
            );
            if let Some(p) = &scenario.plot {
                let _ = writeln!(summary, "wrote {}", p.display());
            }
            Ok(summary)
        }
        None => {
            files.commit()?;
            Ok(text)
        }
    }
}
