//! A road described by its parameters ([`RoadSpec`]), merged from flags and a scenario file,
//! and built into the excitation crate's [`RoadInput`] for a platform.

use std::path::{Path, PathBuf};

use roverdyn::excitation::{
    Flat, Harmonic, HarmonicInput, Iso8608, Manoeuvre, MovingRoad, Obstacle, ObstacleShape,
    Profile, RoadInput, SmoothRoad, check_coverage, read_profile_csv,
};
use roverdyn::prelude::*;

use crate::error::ScenarioError;
use crate::file::{ExcitationTable, PerSuspension, RoadKind, Track};
use crate::plan::Overrides;

/// A road, by its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSpec {
    /// No input: free vibration.
    Smooth,
    /// u_i = A_i sin(ω_i t + α_i), one entry per suspension.
    Harmonic {
        /// Amplitudes A_i \[m\].
        amplitude: Vec<f64>,
        /// Circular frequencies ω_i \[rad/s\].
        omega: Vec<f64>,
        /// Phases α_i \[rad\].
        phase: Vec<f64>,
    },
    /// A half-sine bump or a curb on one or both tracks, passed at a speed.
    Obstacle {
        /// `HalfSine` (bump) or `Ramp` (curb).
        shape: ObstacleShape,
        /// Height \[m\] (negative: pothole or step down).
        height: f64,
        /// Bump or rise length \[m\].
        length: f64,
        /// Ground distance of its start ahead of S \[m\].
        start: f64,
        /// Forward speed \[m/s\].
        speed: f64,
        /// The track.
        track: Track,
    },
    /// An ISO 8608 random road.
    Iso8608 {
        /// Class `A`..`H`.
        class: String,
        /// Seed of the random phases.
        seed: u64,
        /// Correlation of the right track with the left (default: the generator's).
        correlation: Option<f64>,
        /// Forward speed \[m/s\].
        speed: f64,
    },
    /// A measured profile.
    Profile {
        /// The distance,left,right CSV.
        path: PathBuf,
        /// Forward speed \[m/s\].
        speed: f64,
    },
}

impl RoadSpec {
    /// The road's kind.
    #[must_use]
    pub fn kind(&self) -> RoadKind {
        match self {
            Self::Smooth => RoadKind::Smooth,
            Self::Harmonic { .. } => RoadKind::Harmonic,
            Self::Obstacle {
                shape: ObstacleShape::HalfSine,
                ..
            } => RoadKind::Bump,
            Self::Obstacle { .. } => RoadKind::Curb,
            Self::Iso8608 { .. } => RoadKind::Iso8608,
            Self::Profile { .. } => RoadKind::Profile,
        }
    }

    /// The road from `flags` over the scenario's `[excitation]` (`scenario` names the file in
    /// messages, `file_path` anchors its paths) for `n` suspensions.
    ///
    /// # Errors
    /// [`ScenarioError::Misplaced`] for a flag the road does not take, [`ScenarioError::Missing`]
    /// for one it needs, [`ScenarioError::Count`] for a per-suspension list of the wrong length.
    pub fn merge(
        flags: &Overrides,
        exc: &ExcitationTable,
        scenario: &str,
        file_path: Option<&Path>,
        n: usize,
        manoeuvre: Option<&Manoeuvre>,
    ) -> Result<Self, ScenarioError> {
        let kind = flags.road.or(exc.road).unwrap_or(RoadKind::Smooth);
        if manoeuvre.is_some() {
            // The manoeuvre gives the speed: a constant one beside it would contradict it.
            let place = if flags.speed.is_some() {
                Some("--speed".to_string())
            } else {
                exc.speed.map(|_| format!("{scenario}: [excitation] speed"))
            };
            if let Some(place) = place {
                return Err(ScenarioError::Range {
                    place,
                    message: "a constant speed cannot be given with a speed profile \
                              (--speed-profile or [manoeuvre] speed): drop one"
                        .into(),
                });
            }
            if kind == RoadKind::Harmonic {
                return Err(ScenarioError::Range {
                    place: if flags.road.is_some() {
                        "--road harmonic".into()
                    } else {
                        format!("{scenario}: [excitation] road = \"harmonic\"")
                    },
                    message: "the harmonic road shakes the platform standing still; a \
                              manoeuvre drives it: use smooth, bump, curb, iso8608 or profile"
                        .into(),
                });
            }
        }
        let road = kind.name();
        let harmonic = kind == RoadKind::Harmonic;
        let obstacle = matches!(kind, RoadKind::Bump | RoadKind::Curb);
        let iso = kind == RoadKind::Iso8608;
        let moving = !matches!(kind, RoadKind::Smooth | RoadKind::Harmonic);
        // (option, given as a flag, given in the file, applies to this road)
        let options = [
            (
                "amplitude",
                flags.amplitude.is_some(),
                exc.amplitude.is_some(),
                harmonic,
            ),
            (
                "omega",
                flags.omega.is_some(),
                exc.omega.is_some(),
                harmonic,
            ),
            (
                "phase",
                flags.phase.is_some(),
                exc.phase.is_some(),
                harmonic,
            ),
            (
                "height",
                flags.height.is_some(),
                exc.height.is_some(),
                obstacle,
            ),
            (
                "length",
                flags.length.is_some(),
                exc.length.is_some(),
                obstacle,
            ),
            (
                "start",
                flags.start.is_some(),
                exc.start.is_some(),
                obstacle,
            ),
            (
                "track",
                flags.track.is_some(),
                exc.track.is_some(),
                obstacle,
            ),
            ("class", flags.class.is_some(), exc.class.is_some(), iso),
            ("seed", flags.seed.is_some(), exc.seed.is_some(), iso),
            ("correlation", false, exc.correlation.is_some(), iso),
            (
                "profile",
                flags.profile.is_some(),
                exc.profile.is_some(),
                kind == RoadKind::Profile,
            ),
            ("speed", flags.speed.is_some(), exc.speed.is_some(), moving),
        ];
        if let Some((option, ..)) = options
            .iter()
            .find(|(_, flag, _, applies)| *flag && !applies)
        {
            return Err(ScenarioError::Misplaced { option, road });
        }
        if let Some((key, ..)) = options
            .iter()
            .find(|(_, _, file, applies)| *file && !applies)
        {
            return Err(ScenarioError::MisplacedKey {
                place: format!("{scenario}: [excitation] {key}"),
                road,
            });
        }
        let need = |option: &'static str, value: Option<f64>| {
            value.ok_or(ScenarioError::Missing { road, option })
        };
        // Under a manoeuvre the road is read along its path; `speed` is then its start.
        let speed = || match manoeuvre {
            Some(m) => Ok(m.speed(0.0)),
            None => need("speed", flags.speed.or(exc.speed)),
        };
        Ok(match kind {
            RoadKind::Smooth => Self::Smooth,
            RoadKind::Harmonic => {
                let list =
                    |option: &'static str, flag: Option<f64>, file: Option<&PerSuspension>| {
                        match flag {
                            Some(v) => Ok(Some(vec![v; n])),
                            None => per_suspension(scenario, option, file, n),
                        }
                    };
                Self::Harmonic {
                    amplitude: list("amplitude", flags.amplitude, exc.amplitude.as_ref())?.ok_or(
                        ScenarioError::Missing {
                            road,
                            option: "amplitude",
                        },
                    )?,
                    omega: list("omega", flags.omega, exc.omega.as_ref())?.ok_or(
                        ScenarioError::Missing {
                            road,
                            option: "omega",
                        },
                    )?,
                    phase: list("phase", flags.phase, exc.phase.as_ref())?
                        .unwrap_or_else(|| vec![0.0; n]),
                }
            }
            RoadKind::Bump | RoadKind::Curb => Self::Obstacle {
                shape: if kind == RoadKind::Bump {
                    ObstacleShape::HalfSine
                } else {
                    ObstacleShape::Ramp
                },
                height: need("height", flags.height.or(exc.height))?,
                length: need("length", flags.length.or(exc.length))?,
                start: flags.start.or(exc.start).unwrap_or(1.0),
                speed: speed()?,
                track: flags.track.or(exc.track).unwrap_or(Track::Both),
            },
            RoadKind::Iso8608 => Self::Iso8608 {
                class: flags.class.clone().or_else(|| exc.class.clone()).ok_or(
                    ScenarioError::Missing {
                        road,
                        option: "class",
                    },
                )?,
                seed: flags.seed.or(exc.seed).unwrap_or(1),
                correlation: exc.correlation,
                speed: speed()?,
            },
            RoadKind::Profile => Self::Profile {
                path: match (&flags.profile, &exc.profile) {
                    (Some(p), _) => p.clone(),
                    (None, Some(p)) => match file_path.and_then(Path::parent) {
                        Some(dir) if p.is_relative() => dir.join(p),
                        _ => p.clone(),
                    },
                    (None, None) => {
                        return Err(ScenarioError::Missing {
                            road,
                            option: "profile road.csv",
                        });
                    }
                },
                speed: speed()?,
            },
        })
    }

    /// The road input for `platform`'s suspensions over a run of `duration` \[s\] (a measured
    /// profile must cover the ground every suspension passes), read along `manoeuvre`'s path
    /// when given (else at the constant speed).
    ///
    /// # Errors
    /// [`ScenarioError::Road`] for invalid parameters, [`ScenarioError::Profile`] for a profile
    /// that is unreadable, malformed or too short.
    pub fn build(
        &self,
        platform: &Platform,
        duration: f64,
        manoeuvre: Option<&Manoeuvre>,
    ) -> Result<Box<dyn RoadInput>, ScenarioError> {
        let road = self.kind().name();
        let map = |source| ScenarioError::Road { road, source };
        let points: Vec<(f64, f64)> = platform
            .suspensions()
            .iter()
            .map(|s| (s.x(), s.z()))
            .collect();
        let moving = |points, speed: f64, left, right| match manoeuvre {
            Some(path) => Ok(MovingRoad::along(points, path.clone(), left, right)),
            None => MovingRoad::new(points, speed, left, right).map_err(map),
        };
        Ok(match self {
            Self::Smooth => Box::new(SmoothRoad {
                suspensions: points.len(),
            }),
            Self::Harmonic {
                amplitude,
                omega,
                phase,
            } => {
                let inputs = amplitude
                    .iter()
                    .zip(omega)
                    .zip(phase)
                    .map(|((&amplitude, &omega), &phase)| HarmonicInput {
                        amplitude,
                        omega,
                        phase,
                    })
                    .collect();
                Box::new(Harmonic::new(inputs).map_err(map)?)
            }
            Self::Obstacle {
                shape,
                height,
                length,
                start,
                speed,
                track,
            } => {
                let obstacle = Obstacle::new(*shape, *height, *length, *start).map_err(map)?;
                let on = |side: Track| -> Box<dyn Profile> {
                    if *track == Track::Both || *track == side {
                        Box::new(obstacle)
                    } else {
                        Box::new(Flat)
                    }
                };
                Box::new(moving(points, *speed, on(Track::Left), on(Track::Right))?)
            }
            Self::Iso8608 {
                class,
                seed,
                correlation,
                speed,
            } => {
                let mut iso = Iso8608::class(class, *seed).map_err(map)?;
                if let Some(rho) = correlation {
                    iso.correlation = *rho;
                }
                let (left, right) = iso.spectral_tracks().map_err(map)?;
                Box::new(moving(points, *speed, Box::new(left), Box::new(right))?)
            }
            Self::Profile { path, speed } => {
                let profile_error = |message: String| ScenarioError::Profile {
                    path: path.clone(),
                    message,
                };
                let (left, right) =
                    read_profile_csv(path).map_err(|e| profile_error(e.to_string()))?;
                let road = moving(points, *speed, Box::new(left.clone()), Box::new(right))?;
                check_coverage(&left, road.ground_span(duration))
                    .map_err(|e| profile_error(format!("{}: {e}", path.display())))?;
                Box::new(road)
            }
        })
    }
}

/// The road in words, for a figure's title: `harmonic road input, A = 0.02 m, ω = 30 rad/s`.
#[must_use]
pub fn describe_road(spec: &RoadSpec) -> String {
    match spec {
        RoadSpec::Smooth => "free vibration (smooth road)".to_string(),
        RoadSpec::Harmonic {
            amplitude, omega, ..
        } => format!(
            "harmonic road input, A = {} m, ω = {} rad/s",
            one_or_each(amplitude),
            one_or_each(omega)
        ),
        RoadSpec::Obstacle {
            shape,
            height,
            length,
            speed,
            track,
            ..
        } => format!(
            "{} {height} m over {length} m at {speed} m/s, {}",
            match shape {
                ObstacleShape::HalfSine => "half-sine bump",
                ObstacleShape::Ramp => "curb (ramp)",
            },
            match track {
                Track::Left => "left track only",
                Track::Right => "right track only",
                Track::Both => "each track",
            }
        ),
        RoadSpec::Iso8608 {
            class, seed, speed, ..
        } => format!("ISO 8608 class {class} road at {speed} m/s (seed {seed})"),
        RoadSpec::Profile { path, speed } => format!(
            "measured profile {} at {speed} m/s",
            path.file_name().map_or_else(
                || path.display().to_string(),
                |f| f.to_string_lossy().into_owned()
            )
        ),
    }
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

/// A per-suspension value of the scenario's `[excitation]`, expanded to `n` values.
fn per_suspension(
    file: &str,
    key: &str,
    value: Option<&PerSuspension>,
    n: usize,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    match value {
        None => Ok(None),
        Some(PerSuspension::One(v)) => Ok(Some(vec![*v; n])),
        Some(PerSuspension::Many(v)) if v.len() == n => Ok(Some(v.clone())),
        Some(PerSuspension::Many(v)) => Err(ScenarioError::Count {
            place: format!("{file}: [excitation] {key}"),
            expected: n,
            got: v.len(),
        }),
    }
}
