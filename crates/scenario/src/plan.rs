//! A simulation scenario resolved: the flags ([`Overrides`]) merged over a scenario file
//! ([`ScenarioFile`]), the model loaded, the options, road and slew built and checked.
//!
//! Merging rules: a flag wins over the file's key; a path in the file is relative to the file's
//! folder; a per-suspension key (`amplitude = [..]`) is one number for all or one per
//! suspension, while its flag is one number for all; the default method is `exact`, `dopri5`
//! when the tower slews.

use std::path::{Path, PathBuf};

use roverdyn::excitation::{Manoeuvre, RoadInput, Slew};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::TurningTower;
use roverdyn::prelude::*;
use roverdyn::response::{
    Contacts, Drive, Method, Response, ResponseError, SimulationOptions, Slewing,
};

use crate::error::ScenarioError;
use crate::file::{
    ContactName, ManoeuvreTable, MethodName, RoadKind, ScenarioFile, SlewEnds, SlewTable, Track,
};
use crate::road::{RoadSpec, describe_road};

/// The run's settings as the command line gives them, each optional: given, they win over
/// the scenario file, whose keys win over the defaults (the defaults are stated here). With
/// feature `clap` this is the `simulate` command's flags (its help is these docs; units in
/// brackets). The switches (`energy`, `absolute`, `weighted`) only turn on: unset, the file's
/// value stands.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct Overrides {
    /// The TOML model file (or `model` in the scenario's [simulation] table).
    pub model: Option<PathBuf>,
    /// Duration [s] (default 10).
    #[cfg_attr(feature = "clap", arg(long))]
    pub duration: Option<f64>,
    /// Output interval and fixed step [s] (default 0.001).
    #[cfg_attr(feature = "clap", arg(long))]
    pub dt: Option<f64>,
    /// Integration method.
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub method: Option<MethodName>,
    /// dopri5 relative tolerance (default 1e-9).
    #[cfg_attr(feature = "clap", arg(long))]
    pub rtol: Option<f64>,
    /// dopri5 absolute tolerance (default 1e-12).
    #[cfg_attr(feature = "clap", arg(long))]
    pub atol: Option<f64>,
    /// Initial displacement relative to static equilibrium, e.g. y=0.02,theta=0,phi=0 [m, rad].
    #[cfg_attr(feature = "clap", arg(long))]
    pub initial: Option<String>,
    /// Initial velocity, e.g. y=0.1 [m/s, rad/s].
    #[cfg_attr(feature = "clap", arg(long = "initial-velocity"))]
    pub initial_velocity: Option<String>,
    /// Road excitation.
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub road: Option<RoadKind>,
    /// harmonic: amplitude A [m] at every suspension.
    #[cfg_attr(feature = "clap", arg(long))]
    pub amplitude: Option<f64>,
    /// harmonic: circular frequency [rad/s].
    #[cfg_attr(feature = "clap", arg(long))]
    pub omega: Option<f64>,
    /// harmonic: phase [rad] (default 0).
    #[cfg_attr(feature = "clap", arg(long))]
    pub phase: Option<f64>,
    /// bump/curb: height [m] (negative: pothole or step down).
    #[cfg_attr(feature = "clap", arg(long))]
    pub height: Option<f64>,
    /// bump/curb: bump length or rise length [m].
    #[cfg_attr(feature = "clap", arg(long))]
    pub length: Option<f64>,
    /// bump/curb/iso8608/profile: forward speed [m/s].
    #[cfg_attr(feature = "clap", arg(long))]
    pub speed: Option<f64>,
    /// bump/curb: ground distance of the obstacle's start ahead of the centre of mass [m] (default 1).
    #[cfg_attr(feature = "clap", arg(long))]
    pub start: Option<f64>,
    /// bump/curb: which wheel track (default both).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub track: Option<Track>,
    /// iso8608: road class A..H.
    #[cfg_attr(feature = "clap", arg(long))]
    pub class: Option<String>,
    /// iso8608: seed of the random phases (default 1).
    #[cfg_attr(feature = "clap", arg(long))]
    pub seed: Option<u64>,
    /// profile: the distance,left,right CSV [m].
    #[cfg_attr(feature = "clap", arg(long))]
    pub profile: Option<PathBuf>,
    /// Write the CSV here instead of stdout.
    #[cfg_attr(feature = "clap", arg(long))]
    pub output: Option<PathBuf>,
    /// Write a six-panel figure (y, theta, phi and their rates) to this .svg or .png file.
    #[cfg_attr(feature = "clap", arg(long))]
    pub plot: Option<PathBuf>,
    /// Add the energy columns (kinetic, elastic, dissipated, road_work, energy_balance).
    #[cfg_attr(feature = "clap", arg(long))]
    pub energy: bool,
    /// Report q, deflections and forces absolute (static equilibrium added).
    #[cfg_attr(feature = "clap", arg(long))]
    pub absolute: bool,
    /// Add the columns point_acc_vertical, point_acc_longitudinal, point_acc_lateral of the
    /// point x,y,z [m, platform axes from S].
    #[cfg_attr(
        feature = "clap",
        arg(long, allow_hyphen_values = true, value_parser = parse_point)
    )]
    pub point: Option<[f64; 3]>,
    /// The body the point rides on: platform, tower or a payload's name (default: the tower
    /// when there is one).
    #[cfg_attr(feature = "clap", arg(long))]
    pub body: Option<crate::BodyName>,
    /// Add the point's ISO 2631-1 weighted accelerations (Wk vertical, Wd horizontal).
    #[cfg_attr(feature = "clap", arg(long))]
    pub weighted: bool,
    /// Slew the tower: azimuth_deg=FROM:TO[,elevation_deg=FROM:TO] [deg], quintic rest-to-rest.
    #[cfg_attr(feature = "clap", arg(long))]
    pub slew: Option<String>,
    /// Duration of the slew [s].
    #[cfg_attr(feature = "clap", arg(long = "slew-duration"))]
    pub slew_duration: Option<f64>,
    /// Start of the slew [s] (default 0).
    #[cfg_attr(feature = "clap", arg(long = "slew-start"))]
    pub slew_start: Option<f64>,
    /// Drive a speed profile instead of a constant --speed: T:V,T:V,... [s:m/s], first T = 0,
    /// times increasing, V >= 0; linear between the points, constant after the last.
    #[cfg_attr(feature = "clap", arg(long = "speed-profile"))]
    pub speed_profile: Option<String>,
    /// With --speed-profile, the path's curvature: S:K,S:K,... [m:1/m, + turning right], first
    /// S = 0, distances increasing; linear between the points, constant after (default straight).
    #[cfg_attr(feature = "clap", arg(long, allow_hyphen_values = true))]
    pub curvature: Option<String>,
    /// Every road element's contact (overrides the model's [environment] and per-suspension
    /// `contact`): unilateral lets a wheel leave the road (default: the model's, bilateral).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub contact: Option<ContactName>,
    /// Tower azimuth [deg] (overrides the model's tower.azimuth_deg).
    #[cfg_attr(feature = "clap", arg(long))]
    pub azimuth: Option<f64>,
    /// Tower elevation [deg] (overrides the model's tower.elevation_deg).
    #[cfg_attr(feature = "clap", arg(long))]
    pub elevation: Option<f64>,
}

/// What a run with non-linear elements (a unilateral contact, a travel limit) refuses: the
/// exact method (it needs a linear system).
fn refuse_with_contact(
    flags: &Overrides,
    scenario_name: &str,
    method: Method,
) -> Result<(), ScenarioError> {
    const WHY: &str = "the model has a unilateral contact or a travel limit";
    if method == Method::Exact {
        let place = if flags.method.is_some() {
            "--method exact".to_string()
        } else {
            format!("{scenario_name}: [simulation] method = \"exact\"")
        };
        return Err(ScenarioError::Range {
            place,
            message: format!(
                "the exact method needs a linear system and {WHY}: use dopri5 (the default \
                 then), rk4 or newmark"
            ),
        });
    }
    Ok(())
}

/// `x,y,z` \[m\] of a point: three finite numbers.
///
/// # Errors
/// What is wrong, with the text.
pub fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y, z] = values.as_slice() else {
        return Err(format!("expected x,y,z in metres, got `{text}`"));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{s}` is not a finite number"))
    };
    Ok([number(x)?, number(y)?, number(z)?])
}

/// A resolved simulation: everything a run needs, checked.
#[derive(Debug)]
pub struct Scenario {
    /// The model file.
    pub model: PathBuf,
    /// The model.
    pub platform: Platform,
    /// Its coordinates and elements.
    pub layout: Layout,
    /// Its linear system.
    pub system: LinearSystem,
    /// The run's options.
    pub options: SimulationOptions,
    /// What the road is (its parameters, merged).
    pub road_spec: RoadSpec,
    /// The road, built.
    pub road: Box<dyn RoadInput>,
    /// The slew, when the tower turns.
    pub slew: Option<Slew>,
    /// The turning tower's time-varying terms, when the tower turns.
    pub turning: Option<TurningTower>,
    /// The driving manoeuvre, when the speed follows a profile (its loads, unless it is
    /// steady, are in `options.drive`).
    pub manoeuvre: Option<Manoeuvre>,
    /// The CSV file (else stdout).
    pub output: Option<PathBuf>,
    /// The figure.
    pub plot: Option<PathBuf>,
    /// Energy columns.
    pub energy: bool,
    /// Absolute outputs.
    pub absolute: bool,
    /// The point whose accelerations get columns, and whether weighted ones too.
    pub point: Option<(roverdyn::comfort::Point, bool)>,
}

/// Loads a model file and sets its tower's angles to `azimuth` / `elevation` \[deg\] when given.
///
/// # Errors
/// The model's [`ScenarioError::Model`]; [`ScenarioError::NoTower`] for angles without a tower;
/// [`ScenarioError::NotFinite`] for a non-finite angle.
pub fn load_platform(
    path: &Path,
    azimuth: Option<f64>,
    elevation: Option<f64>,
) -> Result<Platform, ScenarioError> {
    at_angles(Platform::from_toml_file(path)?, path, azimuth, elevation)
}

/// `platform` with its tower at `azimuth`/`elevation` \[deg\] where given (`--azimuth`,
/// `--elevation`); `path` names the model in messages.
///
/// # Errors
/// [`ScenarioError::NoTower`] for angles without a tower, [`ScenarioError::NotFinite`] for a
/// non-finite angle, [`ScenarioError::System`] for a tower the angles make invalid.
pub fn at_angles(
    platform: Platform,
    path: &Path,
    azimuth: Option<f64>,
    elevation: Option<f64>,
) -> Result<Platform, ScenarioError> {
    if azimuth.is_none() && elevation.is_none() {
        return Ok(platform);
    }
    let Some(tower) = platform.tower() else {
        return Err(ScenarioError::NoTower {
            what: format!("{}: --azimuth and --elevation need", path.display()),
        });
    };
    for (flag, value) in [("--azimuth", azimuth), ("--elevation", elevation)] {
        if let Some(v) = value.filter(|v| !v.is_finite()) {
            return Err(ScenarioError::NotFinite {
                place: flag.into(),
                value: v,
            });
        }
    }
    let azimuth = azimuth.map_or(tower.azimuth(), f64::to_radians);
    let elevation = elevation.map_or(tower.elevation(), f64::to_radians);
    platform
        .with_tower_angles(azimuth, elevation)
        .map_err(|e| ScenarioError::System {
            path: path.to_path_buf(),
            source: Box::new(e.into()),
        })
}

/// Resolves a path in a scenario file relative to the scenario's folder.
fn relative_to(scenario: Option<&Path>, path: &Path) -> PathBuf {
    match scenario.and_then(Path::parent) {
        Some(dir) if path.is_relative() => dir.join(path),
        _ => path.to_path_buf(),
    }
}

impl Scenario {
    /// Merges `flags` over `file` (read from `file_path`, whose folder anchors the file's
    /// paths), loads the model and builds the run. Warnings (a file's tolerance ignored under
    /// a `--method` flag) are pushed to `warnings`.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the flag or the file's key and the value.
    pub fn resolve(
        file: &ScenarioFile,
        file_path: Option<&Path>,
        flags: &Overrides,
        warnings: &mut Vec<String>,
    ) -> Result<Self, ScenarioError> {
        Self::resolve_with(file, file_path, flags, None, warnings)
    }

    /// [`Scenario::resolve`] for a model already in memory when `given` (the name messages
    /// use for it, and the platform; `flags.model` and the file's `model` are then not read).
    ///
    /// # Errors
    /// As [`Scenario::resolve`].
    pub fn resolve_with(
        file: &ScenarioFile,
        file_path: Option<&Path>,
        flags: &Overrides,
        given: Option<(&Path, &Platform)>,
        warnings: &mut Vec<String>,
    ) -> Result<Self, ScenarioError> {
        let scenario_name =
            file_path.map_or_else(|| "--scenario".to_string(), |p| p.display().to_string());
        let (sim, exc) = (&file.simulation, &file.excitation);
        let (model, platform) = match given {
            Some((name, platform)) => (
                name.to_path_buf(),
                at_angles(platform.clone(), name, flags.azimuth, flags.elevation)?,
            ),
            None => {
                let model = match (&flags.model, &sim.model) {
                    (Some(m), _) => m.clone(),
                    (None, Some(m)) => relative_to(file_path, m),
                    (None, None) => return Err(ScenarioError::NoModel),
                };
                let platform = load_platform(&model, flags.azimuth, flags.elevation)?;
                (model, platform)
            }
        };
        // `--contact` (or the file's) replaces the model's contact everywhere.
        let platform = match flags.contact.or(sim.contact) {
            Some(c) => platform.with_contact_everywhere(c.contact()),
            None => platform,
        };
        let nonlinear = platform.is_nonlinear();
        let layout = Layout::of(&platform);
        let system = platform
            .linear_system()
            .map_err(|source| ScenarioError::System {
                path: model.clone(),
                source: Box::new(source),
            })?;
        let slewing = flags.slew.is_some() || file.slew.is_some();
        let manoeuvre = build_manoeuvre(flags, file.manoeuvre.as_ref(), &scenario_name)?;
        // The exact method's hold is exact only for loads piecewise linear in time.
        let curved_change = manoeuvre
            .as_ref()
            .is_some_and(|m| !m.loads_piecewise_linear());
        let default_method = if slewing || curved_change || nonlinear {
            MethodName::Dopri5
        } else {
            MethodName::Exact
        };
        let method = flags
            .method
            .or(sim.method)
            .unwrap_or(default_method)
            .method();
        if nonlinear {
            refuse_with_contact(flags, &scenario_name, method)?;
        }
        if method != Method::Dopri5 {
            let given = [
                ("--rtol", flags.rtol.is_some()),
                ("--atol", flags.atol.is_some()),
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
                let error = ScenarioError::Tolerance {
                    place,
                    name: (*name).to_string(),
                    method: method.as_str(),
                };
                // A file's tolerance under a method the command line chose: the flag wins.
                if from_file && flags.method.is_some() {
                    let message = error.to_string();
                    let message = message
                        .strip_suffix("; drop it or use --method dopri5")
                        .unwrap_or(&message);
                    warnings.push(format!("{message}; it is ignored"));
                } else {
                    return Err(error);
                }
            }
        }
        let coordinates =
            |flag: &Option<String>, key: &str, table: &Option<toml::Table>| match (flag, table) {
                (Some(text), _) => {
                    parse_coordinates(&layout, &format!("--{}", key.replace('_', "-")), text)
                }
                (None, Some(t)) => table_coordinates(&layout, &scenario_name, key, t),
                (None, None) => Ok(Vec::new()),
            };
        let initial = coordinates(&flags.initial, "initial", &sim.initial)?;
        let initial_velocity = coordinates(
            &flags.initial_velocity,
            "initial_velocity",
            &sim.initial_velocity,
        )?;
        let options = SimulationOptions {
            duration: flags.duration.or(sim.duration).unwrap_or(10.0),
            dt: flags.dt.or(sim.dt).unwrap_or(1e-3),
            method,
            rtol: flags
                .rtol
                .or(sim.rtol)
                .unwrap_or(roverdyn::response::DEFAULT_RTOL),
            atol: flags
                .atol
                .or(sim.atol)
                .unwrap_or(roverdyn::response::DEFAULT_ATOL),
            initial,
            initial_velocity,
            drive: None,
            contacts: nonlinear
                .then(|| Contacts::of(&layout, system.static_equilibrium().as_slice()))
                .transpose()
                .map_err(|e| ScenarioError::System {
                    path: model.clone(),
                    source: Box::new(e.into()),
                })?,
        };
        let road_spec = RoadSpec::merge(
            flags,
            exc,
            &scenario_name,
            file_path,
            platform.suspensions().len(),
            manoeuvre.as_ref(),
        )?;
        if let Some(m) = &manoeuvre {
            let travelled = m.distance(options.duration);
            if options.duration.is_finite() && !travelled.is_finite() {
                return Err(ScenarioError::Range {
                    place: manoeuvre_source(flags).into(),
                    message: format!(
                        "the distance travelled by t = {} s overflows double precision (the \
                         last speed {} m/s)",
                        roverdyn_num::num(&options.duration),
                        roverdyn_num::num(&m.speed(options.duration))
                    ),
                });
            }
        }
        let road = road_spec.build(&platform, options.duration, manoeuvre.as_ref())?;
        let mut options = options;
        if let Some(m) = &manoeuvre {
            let Some(loads) = roverdyn::lagrange::manoeuvre_loads(&platform, &layout) else {
                return Err(ScenarioError::Range {
                    place: format!("{}: [body]", model.display()),
                    message: format!(
                        "a manoeuvre ({}) needs `ground_height`, the height of S above the road \
                         at rest [m]",
                        manoeuvre_source(flags)
                    ),
                });
            };
            // A steady manoeuvre (a constant speed on a straight path) loads nothing: the run
            // is the constant-speed run, to the bit.
            if !m.is_steady() {
                options.drive = Some(Drive {
                    manoeuvre: m.clone(),
                    loads,
                });
            }
        }
        let slew = build_slew(flags, file.slew.as_ref(), &scenario_name, &platform)?;
        if let Some(slew) = &slew {
            // Refused here with the flag's or the key's name; the response refuses it too.
            let shortest = roverdyn::response::shortest_slew(slew.start(), options.dt);
            if slew.duration() < shortest {
                let place = if flags.slew_duration.is_some() {
                    "--slew-duration".to_string()
                } else {
                    format!("{scenario_name}: [slew] duration")
                };
                return Err(ScenarioError::Range {
                    place,
                    message: format!(
                        "{} s is shorter than {} s, the shortest slew the run resolves in \
                         double precision (1e-6 x max(slew start, dt))",
                        roverdyn_num::num(&slew.duration()),
                        roverdyn_num::num(&shortest)
                    ),
                });
            }
        }
        let turning = slew.as_ref().and_then(|_| TurningTower::new(&platform));
        let output = flags
            .output
            .clone()
            .or_else(|| sim.output.as_ref().map(|p| relative_to(file_path, p)));
        let plot = flags
            .plot
            .clone()
            .or_else(|| sim.plot.as_ref().map(|p| relative_to(file_path, p)));
        let weighted = flags.weighted || sim.weighted.unwrap_or(false);
        let position = flags.point.or(sim.point);
        let body = flags.body.clone().or_else(|| sim.body.clone());
        if position.is_none() && (weighted || body.is_some()) {
            return Err(ScenarioError::Needs {
                what: if weighted { "--weighted" } else { "--body" },
                needs: "--point x,y,z (or `point` in [simulation])",
            });
        }
        let point = match position {
            None => None,
            Some(p) => {
                if let Some(v) = p.iter().find(|v| !v.is_finite()) {
                    return Err(ScenarioError::NotFinite {
                        place: "--point".into(),
                        value: *v,
                    });
                }
                let (frame, _) = crate::comfort::frame_of(&platform, &layout, body.as_ref())?;
                Some((roverdyn::comfort::Point { frame, position: p }, weighted))
            }
        };
        Ok(Self {
            model,
            platform,
            layout,
            system,
            options,
            road_spec,
            road,
            slew,
            turning,
            manoeuvre,
            output,
            plot,
            energy: flags.energy || sim.energy.unwrap_or(false),
            absolute: flags.absolute || sim.absolute.unwrap_or(false),
            point,
        })
    }

    /// The slew with the tower's time-varying terms, when the tower turns.
    #[must_use]
    pub fn slewing(&self) -> Option<Slewing<'_>> {
        match (&self.turning, &self.slew) {
            (Some(tower), Some(slew)) => Some(Slewing { tower, slew }),
            _ => None,
        }
    }

    /// The run: the response to the road, the tower slewing when it turns.
    ///
    /// # Errors
    /// The response's [`ResponseError`].
    pub fn simulate(&self) -> Result<Response, ResponseError> {
        let (system, road, options) = (&self.system, self.road.as_ref(), &self.options);
        match self.slewing() {
            // The energy account of a slewing run is taken along the integrator's steps.
            Some(s) if self.energy => roverdyn::response::simulate_slewing_with_energy(
                system,
                &self.layout,
                &s,
                road,
                options,
            ),
            Some(s) => roverdyn::response::simulate_slewing(system, &s, road, options),
            // So is a manoeuvre's (its knots can fall between the samples).
            None if self.energy && options.needs_step_integrals() => {
                roverdyn::response::simulate_with_energy(system, &self.layout, road, options)
            }
            None => roverdyn::response::simulate(system, road, options),
        }
    }

    /// The case in words for a figure's title: the road (and the slew).
    #[must_use]
    pub fn title(&self) -> String {
        let mut slewing = if self.slew.is_some() {
            "; tower slewing".to_string()
        } else {
            String::new()
        };
        if let Some(c) = self.options.contacts.as_ref().filter(|c| !c.is_empty()) {
            let stops = c.elements().iter().any(|e| e.travel.is_some());
            slewing.push_str(match (c.has_unilateral(), stops) {
                (true, true) => "; unilateral contact, travel limits",
                (true, false) => "; unilateral contact",
                _ => "; travel limits",
            });
        }
        let road = describe_road(&self.road_spec);
        match &self.manoeuvre {
            None => format!("{road}{slewing}"),
            Some(m) => {
                // The road's "at v m/s" is the profile's start: say what the speed does.
                let road = match self.road_spec {
                    crate::road::RoadSpec::Smooth => "smooth road".to_string(),
                    _ => road.replacen(&format!(" at {} m/s", m.speed(0.0)), "", 1),
                };
                let points = |p: Vec<(f64, f64)>| {
                    p.iter()
                        .map(|(a, b)| format!("{}:{}", roverdyn_num::num(a), roverdyn_num::num(b)))
                        .collect::<Vec<_>>()
                        .join(",")
                };
                let curve = if m.is_straight() {
                    String::new()
                } else {
                    format!(", curvature {} 1/m", points(m.curvature_points()))
                };
                format!(
                    "{road}; speed {} m/s{curve}{slewing}",
                    points(m.speed_points())
                )
            }
        }
    }

    /// How the run starts, for a figure's subtitle: from rest at static equilibrium, or the
    /// given non-zero initial displacements and velocities.
    #[must_use]
    pub fn start(&self) -> String {
        let names = self.layout.names();
        let given = |values: &[f64], prime: &str| -> Vec<String> {
            names
                .iter()
                .zip(values)
                .filter(|(_, v)| **v != 0.0)
                .map(|(name, v)| format!("{name}{prime} = {v}"))
                .collect()
        };
        let mut start = given(&self.options.initial, "");
        start.extend(given(&self.options.initial_velocity, "'"));
        if start.is_empty() {
            "from rest at static equilibrium".to_string()
        } else {
            format!("initial {}", start.join(", "))
        }
    }

    /// The run's `simulate` CSV (its columns and how values are referred).
    #[must_use]
    pub fn csv(&self) -> crate::SimulateCsv<'_> {
        crate::SimulateCsv {
            platform: &self.platform,
            layout: &self.layout,
            system: &self.system,
            absolute: self.absolute,
            energy: self.energy,
            point: self.point,
            manoeuvre: self.manoeuvre.as_ref(),
        }
    }

    /// The run's warnings: Newmark's coarse step ([`Scenario::newmark_warning`]), and an energy
    /// account that cannot resolve a speed profile's knots.
    #[must_use]
    pub fn warnings(&self) -> Vec<String> {
        let mut out: Vec<String> = self.newmark_warning().into_iter().collect();
        out.extend(self.manoeuvre_warning());
        out
    }

    /// With `--energy`, a manoeuvre whose knots (of the speed, or where the path reaches a
    /// curvature knot) come closer than 10 output intervals: the exact method's account comes
    /// from its samples, Newmark's from its trapezoid steps, and neither resolves the motion a
    /// jump of a_x starts between them (dopri5 and rk4 take it along their stages).
    fn manoeuvre_warning(&self) -> Option<String> {
        let m = self.manoeuvre.as_ref()?;
        let method = self.options.method;
        // (A steady manoeuvre loads nothing: its account is the constant-speed run's.)
        let loaded = self.options.drive.is_some();
        if !(self.energy && loaded && matches!(method, Method::Exact | Method::Newmark)) {
            return None;
        }
        let (dt, duration) = (self.options.dt, self.options.duration);
        let knots = m.breakpoints(0.0, duration);
        let closest = knots
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        if closest >= 10.0 * dt {
            return None;
        }
        let from = if method == Method::Exact {
            "comes from its samples"
        } else {
            "comes from its trapezoid steps"
        };
        Some(format!(
            "the manoeuvre's knots come as close as {} s, under 10 output intervals of {} s: \
             the {} method's energy account {from} and does not resolve the motion between \
             them (use --method dopri5 for the energy columns)",
            roverdyn_num::num(&closest),
            roverdyn_num::num(&dt),
            method.as_str()
        ))
    }

    /// A warning when Newmark's step is coarse for the stiffest mode (fewer than
    /// [`roverdyn::response::NEWMARK_MIN_STEPS_PER_PERIOD`] steps per period).
    #[must_use]
    pub fn newmark_warning(&self) -> Option<String> {
        if self.options.method != Method::Newmark {
            return None;
        }
        let dt = self.options.dt;
        // A step the run refuses gets its error, not a warning about its accuracy too.
        if !(dt.is_finite() && dt > 0.0) {
            return None;
        }
        // With stops, the stiffest the run can be: every stop engaged.
        let stiffest = self
            .options
            .contacts
            .as_ref()
            .filter(|c| !c.is_empty())
            .and_then(|c| c.stiffest(&self.system).ok());
        let system = stiffest.as_ref().unwrap_or(&self.system);
        let (steps, omega) = roverdyn::response::steps_per_period(system, dt);
        if !(steps.is_finite() && omega.is_finite()) {
            return Some(format!(
                "newmark with dt = {} s: the stiffest mode (every stop engaged) overflows double \
                 precision; the run's answer is not to be trusted: use dopri5",
                roverdyn_num::Num(dt)
            ));
        }
        (steps < roverdyn::response::NEWMARK_MIN_STEPS_PER_PERIOD).then(|| {
            format!(
                "newmark with dt = {} s takes {steps:.2} steps per period of the stiffest \
                 mode ({omega:.4} rad/s); below {} its period and amplitude errors grow \
                 (≈ (omega dt)²/12): use a smaller --dt or another method",
                roverdyn_num::Num(dt),
                roverdyn::response::NEWMARK_MIN_STEPS_PER_PERIOD
            )
        })
    }
}

/// The coordinate names as a message lists them.
fn expected_names(layout: &Layout) -> String {
    layout.names().join(", ")
}

/// Parses `y=0.02,theta=0` (a flag) into a full q vector.
///
/// # Errors
/// [`ScenarioError`] naming `flag` for a malformed pair, an unknown coordinate or a value that
/// is not a finite number.
pub fn parse_coordinates(
    layout: &Layout,
    flag: &str,
    text: &str,
) -> Result<Vec<f64>, ScenarioError> {
    let mut q = vec![0.0; layout.dof()];
    let mut given = vec![false; layout.dof()];
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let (name, value) = item.split_once('=').ok_or_else(|| ScenarioError::Form {
            place: flag.into(),
            expected: "name=value pairs like y=0.02",
            text: item.into(),
        })?;
        let index = layout
            .index(name.trim())
            .ok_or_else(|| ScenarioError::UnknownCoordinate {
                place: flag.into(),
                name: name.trim().into(),
                expected: expected_names(layout),
            })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| ScenarioError::NotANumber {
                place: flag.into(),
                text: value.trim().into(),
            })?;
        if !v.is_finite() {
            return Err(ScenarioError::NotFinite {
                place: format!("{flag}: {}", name.trim()),
                value: v,
            });
        }
        if std::mem::replace(&mut given[index], true) {
            return Err(ScenarioError::Range {
                place: flag.into(),
                message: format!("`{}` is given twice", name.trim()),
            });
        }
        q[index] = v;
    }
    Ok(q)
}

/// A scenario's `initial = { y = 0.02 }` table into a q vector.
fn table_coordinates(
    layout: &Layout,
    file: &str,
    key: &str,
    table: &toml::Table,
) -> Result<Vec<f64>, ScenarioError> {
    let mut q = vec![0.0; layout.dof()];
    for (name, value) in table {
        let index = layout
            .index(name)
            .ok_or_else(|| ScenarioError::UnknownCoordinate {
                place: format!("{file}: [simulation] {key}"),
                name: name.clone(),
                expected: expected_names(layout),
            })?;
        let v = value
            .as_float()
            .or_else(|| value.as_integer().map(|i| i as f64))
            .ok_or_else(|| ScenarioError::NotNumeric {
                place: format!("{file}: [simulation] {key}.{name}"),
            })?;
        q[index] = v;
    }
    Ok(q)
}

/// `FROM:TO` in degrees, as radians.
fn slew_ends(place: &str, text: &str) -> Result<(f64, f64), ScenarioError> {
    let parse = |s: &str| {
        let s = s.trim();
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| ScenarioError::Range {
                place: place.into(),
                message: format!("`{s}` is not a finite number"),
            })
    };
    match text.split_once(':') {
        Some((from, to)) => Ok((parse(from)?.to_radians(), parse(to)?.to_radians())),
        None => Err(ScenarioError::Form {
            place: place.into(),
            expected: "FROM:TO in degrees",
            text: text.into(),
        }),
    }
}

/// Where the manoeuvre comes from, for messages: the flag or the file's table.
fn manoeuvre_source(flags: &Overrides) -> &'static str {
    if flags.speed_profile.is_some() {
        "--speed-profile"
    } else {
        "[manoeuvre]"
    }
}

/// A manoeuvre's points and where they were given (the flag, or the file and key).
type Points = (Vec<(f64, f64)>, String);

/// The manoeuvre from `--speed-profile` and `--curvature` over a scenario's `[manoeuvre]`
/// (each flag wins over its key); `None` without a speed profile.
///
/// # Errors
/// [`ScenarioError::Needs`] for a curvature without a speed profile, [`ScenarioError::Form`]
/// for a flag's text that is not `A:B,A:B,...`, [`ScenarioError::Range`] naming the flag or
/// key and the point for the manoeuvre's own refusals.
fn build_manoeuvre(
    flags: &Overrides,
    file: Option<&ManoeuvreTable>,
    scenario: &str,
) -> Result<Option<Manoeuvre>, ScenarioError> {
    let file = file.cloned().unwrap_or_default();
    let points = |flag: &Option<String>,
                  name: &'static str,
                  key: &str,
                  table: &Option<Vec<Vec<f64>>>|
     -> Result<Option<Points>, ScenarioError> {
        match (flag, table) {
            (Some(text), _) => Ok(Some((parse_pairs(name, text)?, name.to_string()))),
            (None, Some(list)) => {
                let place = format!("{scenario}: [manoeuvre] {key}");
                let pairs = list
                    .iter()
                    .enumerate()
                    .map(|(i, p)| match p.as_slice() {
                        [a, b] => Ok((*a, *b)),
                        _ => Err(ScenarioError::Range {
                            place: place.clone(),
                            message: format!(
                                "point {}: expected two numbers [{}], got {}",
                                i + 1,
                                if key == "speed" { "t, v" } else { "s, kappa" },
                                p.len()
                            ),
                        }),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(Some((pairs, place)))
            }
            (None, None) => Ok(None),
        }
    };
    let speed = points(
        &flags.speed_profile,
        "--speed-profile",
        "speed",
        &file.speed,
    )?;
    let curvature = points(
        &flags.curvature,
        "--curvature",
        "curvature",
        &file.curvature,
    )?;
    let Some((speed, speed_place)) = speed else {
        if let Some((_, place)) = curvature {
            return Err(ScenarioError::Range {
                place,
                message: "a curvature needs a speed profile (--speed-profile, or `speed` in \
                          [manoeuvre])"
                    .into(),
            });
        }
        return Ok(None);
    };
    let (curvature, curvature_place) = curvature.unwrap_or((Vec::new(), String::new()));
    Manoeuvre::new(&speed, &curvature).map(Some).map_err(|e| {
        let place = match &e {
            roverdyn::excitation::ExcitationError::ManoeuvrePoint {
                key: "curvature", ..
            } => curvature_place,
            _ => speed_place,
        };
        ScenarioError::Range {
            place,
            message: e.to_string(),
        }
    })
}

/// `A:B,A:B,...` pairs of finite numbers (`flag` names the text in messages).
fn parse_pairs(flag: &'static str, text: &str) -> Result<Vec<(f64, f64)>, ScenarioError> {
    let form = || ScenarioError::Form {
        place: flag.into(),
        expected: "A:B,A:B,... pairs of numbers",
        text: text.into(),
    };
    let mut out = Vec::new();
    for pair in text.split(',') {
        let (a, b) = pair.split_once(':').ok_or_else(form)?;
        let number = |s: &str| -> Result<f64, ScenarioError> {
            let v: f64 = s.trim().parse().map_err(|_| ScenarioError::NotANumber {
                place: flag.into(),
                text: s.trim().into(),
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(ScenarioError::NotFinite {
                    place: flag.into(),
                    value: v,
                })
            }
        };
        out.push((number(a)?, number(b)?));
    }
    Ok(out)
}

/// The slew from `--slew`, `--slew-duration`, `--slew-start` over a scenario's `[slew]`; angles
/// not given stay at the model's (or `--azimuth`/`--elevation`'s) value.
fn build_slew(
    flags: &Overrides,
    file: Option<&SlewTable>,
    scenario: &str,
    platform: &Platform,
) -> Result<Option<Slew>, ScenarioError> {
    if flags.slew.is_none() && file.is_none() {
        for (option, given) in [
            ("--slew-duration", flags.slew_duration.is_some()),
            ("--slew-start", flags.slew_start.is_some()),
        ] {
            if given {
                return Err(ScenarioError::SlewOption { option });
            }
        }
        return Ok(None);
    }
    let Some(tower) = platform.tower() else {
        return Err(ScenarioError::NoTower {
            what: "--slew needs".into(),
        });
    };
    let (mut azimuth, mut elevation) = (
        (tower.azimuth(), tower.azimuth()),
        (tower.elevation(), tower.elevation()),
    );
    let file = file.cloned().unwrap_or_default();
    if flags.slew.is_none() {
        let from_file = |key: &str,
                         ends: &Option<SlewEnds>|
         -> Result<Option<(f64, f64)>, ScenarioError> {
            let place = format!("{scenario}: [slew] {key}");
            match ends {
                None => Ok(None),
                Some(SlewEnds::Text(t)) => slew_ends(&place, t).map(Some),
                Some(SlewEnds::Pair([a, b])) => match [a, b].into_iter().find(|v| !v.is_finite()) {
                    None => Ok(Some((a.to_radians(), b.to_radians()))),
                    Some(v) => Err(ScenarioError::NotFinite { place, value: *v }),
                },
            }
        };
        if let Some(a) = from_file("azimuth_deg", &file.azimuth_deg)? {
            azimuth = a;
        }
        if let Some(e) = from_file("elevation_deg", &file.elevation_deg)? {
            elevation = e;
        }
    }
    if let Some(text) = &flags.slew {
        let mut given: Vec<&str> = Vec::new();
        if text.split(',').all(|s| s.trim().is_empty()) {
            return Err(ScenarioError::Form {
                place: "--slew".into(),
                expected: "azimuth_deg=FROM:TO or elevation_deg=FROM:TO",
                text: text.clone(),
            });
        }
        for item in text.split(',').filter(|s| !s.trim().is_empty()) {
            let Some((key, ends)) = item.split_once('=') else {
                return Err(ScenarioError::Form {
                    place: "--slew".into(),
                    expected: "azimuth_deg=FROM:TO or elevation_deg=FROM:TO",
                    text: item.into(),
                });
            };
            if given.contains(&key.trim()) {
                return Err(ScenarioError::Range {
                    place: "--slew".into(),
                    message: format!("`{}` is given twice", key.trim()),
                });
            }
            given.push(key.trim());
            let ends = slew_ends(&format!("--slew {}", key.trim()), ends)?;
            match key.trim() {
                "azimuth_deg" => azimuth = ends,
                "elevation_deg" => elevation = ends,
                other => {
                    return Err(ScenarioError::SlewAngle { name: other.into() });
                }
            }
        }
    }
    let duration = flags
        .slew_duration
        .or(file.duration)
        .ok_or(ScenarioError::SlewDuration)?;
    let start = flags.slew_start.or(file.start).unwrap_or(0.0);
    Slew::new(azimuth, elevation, start, duration)
        .map(Some)
        .map_err(ScenarioError::Slew)
}
