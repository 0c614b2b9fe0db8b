//! `roverdyn sweep`: the modal analysis (or the ride, or the design checks: [`Task`]) of every
//! variant of a design space — parameters of the model file varied over ranges, on every core,
//! in shards that independent jobs compute and `sweep-merge` joins, streamed out in variant
//! order.
//!
//! A variant is a value for each `--vary` key; a key is a key path as in `sensitivity`, where
//! `*` stands for any one segment (`suspension.*.damping` sets every suspension's damping to
//! the same value). Designs: `grid`, the Cartesian product of the ranges (both ends
//! inclusive; the last `--vary` runs fastest); `lhs`, N points of a Latin hypercube in
//! the box: along every axis each of the N equal strata holds exactly one point. The strata
//! are permuted by a keyed bijection of 0..N and each point is jittered inside its stratum by
//! a hash of (seed, axis, variant); and `sobol`, the first N points of a seeded
//! Owen-scrambled Sobol sequence (the `sobol_burley` crate: random access, 2¹⁶ points per
//! scramble, so longer designs continue in independently scrambled replicates of 2¹⁶; its
//! balance is best at N a power of two). In every design a variant is computed from its
//! index alone: shards need no shared state and memory does not grow with N.
//!
//! Evaluation. Stiffness, damping, tire and unsprung-mass values and the platform's mass and
//! inertias enter M, C and K linearly, so a variant of those is M₀ + Σ Δp ∂M/∂p (and C, K)
//! with the exact derivative matrices written from the model's structure (the ones
//! `sensitivity` uses), assembled once: no derivation per variant; the tower's angles give M
//! from the turning tower's energy at the angles, as `map` computes it. Any other key (a
//! position, a tower part, a payload's mass or inertia) rebuilds the platform with
//! `Platform::with_values`, the reference route; so does a value outside its key's range
//! (`Param::lower_bound`), so that the error row carries the model's own message. Tests
//! compare both routes on random variants.

use std::fmt::Write as _;

use nalgebra::DMatrix;
use roverdyn::prelude::*;

use crate::error::ScenarioError;
use crate::sensitivity::{LoadedModel, Parameter};
use roverdyn::design::closed_form_derivatives;

/// Most variants in one design (10¹²: a guard against a typo in a step, not a memory bound —
/// a sweep streams).
pub const MAX_VARIANTS: u64 = 1_000_000_000_000;

/// One `--vary KEY=FROM:TO:STEP`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The key as written (the CSV column).
    pub key: String,
    /// FROM.
    pub from: f64,
    /// TO.
    pub to: f64,
    /// The grid values FROM, FROM + STEP, …, TO.
    pub values: Vec<f64>,
}

impl Vary {
    /// Parses `KEY=FROM:TO:STEP` (or `KEY=VALUE`).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] naming `--vary` for a missing `=`, a malformed range or a step
    /// that does not divide it.
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        let Some((key, range)) = text.split_once('=') else {
            return Err(ScenarioError::Range {
                place: "--vary".into(),
                message: format!(
                    "expected KEY=FROM:TO:STEP (e.g. suspension.*.damping=200:800:100), got `{text}`"
                ),
            });
        };
        let key = key.trim().to_string();
        let place = format!("--vary {key}");
        let values = crate::map::grid_values(
            &place,
            range,
            "(e.g. 200:800:100)",
            "values a sweep axis takes",
        )?;
        let (from, to) = (values[0], values[values.len() - 1]);
        Ok(Self {
            key,
            from,
            to,
            values,
        })
    }
}

/// How the variants fill the box of the `--vary` ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Design {
    /// The Cartesian product of the grids.
    Grid,
    /// A Latin hypercube of `samples` points drawn with `seed`.
    Lhs {
        /// N.
        samples: u64,
        /// The seed.
        seed: u64,
    },
    /// The first `samples` points of an Owen-scrambled, shuffled Sobol sequence (Burley 2020,
    /// the `sobol_burley` crate) scrambled by `seed`: at most [`SOBOL_AXES`] axes; beyond
    /// [`SOBOL_BLOCK`] points the design continues with independently scrambled replicates of
    /// [`SOBOL_BLOCK`] points each.
    Sobol {
        /// N.
        samples: u64,
        /// The seed.
        seed: u64,
    },
}

/// Most threads of one sweep (`--jobs`): more would only exhaust the machine's memory for
/// thread stacks and blocks, not add speed.
pub const MAX_JOBS: usize = 1024;

/// The points of one Sobol replicate (`sobol_burley`'s longest sequence, 2¹⁶).
pub const SOBOL_BLOCK: u64 = 1 << 16;
/// Most axes of a Sobol design (`sobol_burley`'s dimensions).
pub const SOBOL_AXES: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// ∂M, ∂C, ∂K of one parameter; `None` for a zero matrix (∂M of a stiffness).
type Derivatives = [Option<DMatrix<f64>>; 3];

/// How a varied key's value becomes the variant's matrices.
#[derive(Debug, Clone)]
enum Route {
    /// M, C, K linear in the value: per matched parameter its value in the file and ∂M, ∂C,
    /// ∂K, and the smallest value the model accepts (`strict`: the value must exceed
    /// `lowest`).
    Linear {
        parts: Vec<(f64, Derivatives)>,
        lowest: f64,
        strict: bool,
    },
    /// The tower's azimuth (`false`) or elevation (`true`) \[deg\]: M at the angles from the
    /// turning tower's energy, as `map` computes it.
    Angle(bool),
    /// Rebuild the platform from the model file.
    Rebuild,
}

/// What consecutive variants with the same M and K share: the bit patterns of the axes that
/// move M or K, the system with those matrices (C the file's) and its undamped basis.
#[derive(Debug, Default)]
struct Reuse {
    key: Option<Vec<u64>>,
    undamped: Option<(LinearSystem, roverdyn::modal::ModalBasis)>,
}

/// A prepared sweep: the model, the axes with the parameters each key matched, the design.
#[derive(Debug, Clone)]
pub struct Sweep {
    text: LoadedModel,
    axes: Vec<(Vary, Vec<Parameter>, Route)>,
    design: Design,
    base: LinearSystem,
    variants: u64,
    /// The turning tower and the file's (ψ, ϑ) \[deg\], when an axis is an angle.
    tower: Option<(roverdyn::lagrange::TurningTower, f64, f64)>,
    /// What each variant computes, and the names of its result columns.
    task: Task,
    columns: Vec<String>,
}

/// The result of one variant: ω (ascending) and ζ, or the reason it is not a valid model.
pub type Outcome = Result<(Vec<f64>, Vec<f64>), String>;

/// What each variant computes (`--what`).
#[derive(Debug, Clone)]
pub enum Task {
    /// ω and ζ (`omega_1…omega_n, zeta_1…zeta_n`).
    Modal,
    /// The random-road ride: `weighted_rms_{vertical,longitudinal,lateral,total}` and
    /// `acceleration_rms_{vertical,longitudinal,lateral}` \[m/s²\] as `comfort` computes them.
    Comfort(crate::comfort::ComfortRequest),
    /// The design checks: `pass` (`true`/`false`), then each check's value under its name.
    Check(roverdyn::design::Limits),
}

/// The range a parameter linear in M, C and K must stay in, as the model checks it: (lowest,
/// strict). `None` for parameters that are not linear in M, C and K (positions, angles, the
/// tower's and payloads' inertial parameters), which take the rebuilt route.
fn linear_range(param: &roverdyn::model::Param) -> Option<(f64, bool)> {
    use roverdyn::model::Param as P;
    match param {
        P::BodyRollPitchProduct => Some((f64::NEG_INFINITY, false)),
        P::BodyMass
        | P::BodyRollInertia
        | P::BodyPitchInertia
        | P::SuspensionStiffness(_)
        | P::SuspensionDamping(_)
        | P::UnsprungMass(_)
        | P::TireStiffness(_)
        | P::TireDamping(_)
        | P::MountStiffness { .. }
        | P::MountDamping { .. } => param.lower_bound(),
        _ => None,
    }
}

impl Sweep {
    /// Prepares the sweep of `text` over `axes`.
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a key that matches no parameter of the model, a key given
    /// twice, no axis, an LHS of 0 samples or bounds where FROM = TO is not the only value, or a
    /// design of more than [`MAX_VARIANTS`]; the model's own errors.
    pub fn new(text: LoadedModel, axes: Vec<Vary>, design: Design) -> Result<Self, ScenarioError> {
        let range = |place: &str, message: String| ScenarioError::Range {
            place: place.into(),
            message,
        };
        if axes.is_empty() {
            return Err(range("--vary", "give at least one KEY=FROM:TO:STEP".into()));
        }
        let platform = text.platform()?;
        let base = platform
            .linear_system()
            .map_err(|e| range("the model", e.to_string()))?;
        let layout = roverdyn::kinematics::Layout::of(&platform);
        if matches!(design, Design::Sobol { .. }) && axes.len() > SOBOL_AXES {
            return Err(range(
                "--design sobol",
                format!(
                    "has at most {SOBOL_AXES} axes, got {} --vary keys (use --design lhs)",
                    axes.len()
                ),
            ));
        }
        let mut prepared: Vec<(Vary, Vec<Parameter>, Route)> = Vec::with_capacity(axes.len());
        for vary in axes {
            let matched = text.matching(&vary.key).map_err(|reason| {
                range(
                    &format!("--vary {}", vary.key),
                    format!("matches no parameter of the model (keys as `roverdyn sensitivity` lists them, `*` for any one segment): {reason}"),
                )
            })?;
            for (other, theirs, _) in &prepared {
                if let Some(p) = matched.iter().find(|p| theirs.contains(p)) {
                    return Err(range(
                        &format!("--vary {}", vary.key),
                        format!("`{}` is also varied by `{}`", p.key, other.key),
                    ));
                }
            }
            let linear = matched
                .iter()
                .map(|p| {
                    let range = linear_range(&p.param)?;
                    Some((
                        range,
                        (
                            p.value,
                            closed_form_derivatives(&platform, &layout, &p.param)?,
                        ),
                    ))
                })
                .collect::<Option<Vec<_>>>();
            let angle = match matched.as_slice() {
                [p] if p.param == roverdyn::model::Param::TowerAzimuth => Some(false),
                [p] if p.param == roverdyn::model::Param::TowerElevation => Some(true),
                _ => None,
            };
            let route = match (angle, linear) {
                (Some(elevation), _) => Route::Angle(elevation),
                // One key, one rule: the matched parameters share their last segment.
                (None, Some(parts)) => Route::Linear {
                    lowest: parts[0].0.0,
                    strict: parts[0].0.1,
                    // A zero matrix (∂M of a stiffness) is left out of every variant.
                    parts: parts
                        .into_iter()
                        .map(|(_, (start, d))| (start, d.map(|m| (m.amax() > 0.0).then_some(m))))
                        .collect(),
                },
                (None, None) => Route::Rebuild,
            };
            prepared.push((vary, matched, route));
        }
        let variants = match design {
            Design::Grid => prepared.iter().try_fold(1u64, |total, (v, _, _)| {
                total
                    .checked_mul(v.values.len() as u64)
                    .filter(|t| *t <= MAX_VARIANTS)
            }),
            Design::Lhs { samples, .. } | Design::Sobol { samples, .. } => {
                Some(samples).filter(|s| *s <= MAX_VARIANTS)
            }
        }
        .ok_or_else(|| {
            // A grid's size comes from the ranges, a drawn design's from --samples.
            let place = if design == Design::Grid {
                "--vary"
            } else {
                "--samples"
            };
            range(
                place,
                format!("the design has more than {MAX_VARIANTS} variants"),
            )
        })?;
        if variants == 0 {
            return Err(range("--samples", "must be at least 1".into()));
        }
        let tower = prepared
            .iter()
            .any(|(_, _, r)| matches!(r, Route::Angle(_)))
            .then(|| {
                let t = platform.tower()?;
                let turning = roverdyn::lagrange::TurningTower::new(&platform)?;
                Some((
                    turning,
                    t.azimuth().to_degrees(),
                    t.elevation().to_degrees(),
                ))
            })
            .flatten();
        let n = base.dof();
        let columns = (1..=n)
            .map(|j| format!("omega_{j}"))
            .chain((1..=n).map(|j| format!("zeta_{j}")))
            .collect();
        Ok(Self {
            text,
            axes: prepared,
            design,
            base,
            variants,
            tower,
            task: Task::Modal,
            columns,
        })
    }

    /// The same sweep computing `task` for every variant. The columns of `check` are the
    /// checks the limits make on the model as written.
    ///
    /// # Errors
    /// The task's errors on the model as written (a class that does not exist, limits that
    /// do not fit the model).
    pub fn with_task(mut self, task: Task) -> Result<Self, ScenarioError> {
        self.columns = match &task {
            Task::Modal => return Ok(self),
            Task::Comfort(request) => {
                crate::comfort::ComfortReport::compute(&self.text.platform()?, request)?;
                [
                    "weighted_rms_vertical",
                    "weighted_rms_longitudinal",
                    "weighted_rms_lateral",
                    "weighted_rms_total",
                    "acceleration_rms_vertical",
                    "acceleration_rms_longitudinal",
                    "acceleration_rms_lateral",
                ]
                .map(String::from)
                .to_vec()
            }
            Task::Check(limits) => {
                let results = crate::check::check(&self.text.platform()?, limits)?.results;
                std::iter::once("pass".to_string())
                    .chain(results.into_iter().map(|r| r.name))
                    .collect()
            }
        };
        self.task = task;
        Ok(self)
    }

    /// The task's numbers for the variant with `values` (`pass` as 1 or 0), or why it has
    /// none.
    fn outcome(&self, values: &[f64], reuse: &mut Reuse) -> Result<Vec<f64>, String> {
        let platform = || -> Result<Platform, String> {
            let assignments =
                self.axes
                    .iter()
                    .zip(values)
                    .flat_map(|((_, parameters, _), value)| {
                        parameters.iter().map(move |p| (p, *value))
                    });
            let text = self
                .text
                .with_values(assignments)
                .map_err(|e| e.to_string())?;
            text.platform().map_err(|e| e.to_string())
        };
        match &self.task {
            Task::Modal => self.evaluate_with(values, reuse).map(|(mut w, z)| {
                w.extend(z);
                w
            }),
            Task::Comfort(request) => {
                let report = crate::comfort::ComfortReport::compute(&platform()?, request)
                    .map_err(|e| e.to_string())?;
                let mut out = report.weighted_rms().to_vec();
                out.extend(report.acceleration_rms());
                if out.iter().all(|v| v.is_finite()) {
                    Ok(out)
                } else {
                    Err("the ride produced a non-finite value".into())
                }
            }
            Task::Check(limits) => {
                let results = crate::check::check(&platform()?, limits)
                    .map_err(|e| e.to_string())?
                    .results;
                let names_match = results.len() + 1 == self.columns.len()
                    && results
                        .iter()
                        .zip(&self.columns[1..])
                        .all(|(r, c)| r.name == *c);
                if !names_match {
                    return Err("the variant's checks differ from the model's".into());
                }
                let pass = results.iter().all(|r| r.pass);
                Ok(std::iter::once(f64::from(u8::from(pass)))
                    .chain(results.iter().map(|r| r.value))
                    .collect())
            }
        }
    }

    /// Whether every axis takes the fast route (M, C, K assembled from the derivative
    /// matrices) for values inside its key's range.
    #[must_use]
    pub fn is_fast(&self) -> bool {
        self.axes
            .iter()
            .all(|(_, _, route)| !matches!(route, Route::Rebuild))
    }

    /// The number of variants in the whole design.
    #[must_use]
    pub fn variants(&self) -> u64 {
        self.variants
    }

    /// The model's number of coordinates (ω and ζ columns).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.base.dof()
    }

    /// The keys as written, in `--vary` order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.axes.iter().map(|(v, _, _)| v.key.as_str())
    }

    /// The values of variant `v` (< [`Sweep::variants`]), one per axis.
    #[must_use]
    pub fn values(&self, v: u64) -> Vec<f64> {
        match self.design {
            Design::Grid => {
                let mut rest = v;
                let mut out = vec![0.0; self.axes.len()];
                for (slot, (vary, _, _)) in out.iter_mut().zip(&self.axes).rev() {
                    let len = vary.values.len() as u64;
                    *slot = vary.values[(rest % len) as usize];
                    rest /= len;
                }
                out
            }
            Design::Lhs { samples, seed } => self
                .axes
                .iter()
                .enumerate()
                .map(|(axis, (vary, _, _))| {
                    let key = mix(seed ^ mix(axis as u64 + 1));
                    let stratum = permute(v, samples, key);
                    let jitter = unit(mix(key ^ mix(v.wrapping_add(0x5bd1_e995))));
                    let fraction = (stratum as f64 + jitter) / samples as f64;
                    vary.from + (vary.to - vary.from) * fraction
                })
                .collect(),
            Design::Sobol { seed, .. } => {
                // Replicate r = v / 2¹⁶ has its own scramble; u ∈ [0, 1) has 24 bits.
                let (index, replicate) = (v % SOBOL_BLOCK, v / SOBOL_BLOCK);
                let scramble = mix(seed ^ mix(replicate.wrapping_add(0x243f_6a88))) as u32;
                self.axes
                    .iter()
                    .enumerate()
                    .map(|(axis, (vary, _, _))| {
                        let u = sobol_burley::sample(index as u32, axis as u32, scramble);
                        vary.from + (vary.to - vary.from) * f64::from(u)
                    })
                    .collect()
            }
        }
    }

    /// The modal analysis of the variant with `values` (one per axis).
    pub fn evaluate(&self, values: &[f64]) -> Outcome {
        self.evaluate_with(values, &mut Reuse::default())
    }

    /// [`Sweep::evaluate`], reusing the previous variant's undamped modes when M and K are
    /// the same.
    fn evaluate_with(&self, values: &[f64], reuse: &mut Reuse) -> Outcome {
        let fast = if self.dof() == 3 && self.tower.is_none() {
            self.fast_three(values)
        } else {
            self.fast_spectrum(values, reuse)
        };
        // Whatever the fast route cannot answer, the reference route answers (with the model
        // file's own message for an invalid variant).
        match fast {
            Some(result) => Ok(result),
            None => self.evaluate_rebuilt(values),
        }
    }

    /// The values of the linear axes' parameters, each with its file value and derivative
    /// matrices; `None` if an axis is not linear or a value is outside its key's range.
    fn linear_moves<'a>(&'a self, values: &'a [f64]) -> Option<Vec<(f64, &'a Derivatives)>> {
        let mut moves = Vec::new();
        for ((_, _, route), value) in self.axes.iter().zip(values) {
            let (parts, lowest, strict) = match route {
                Route::Linear {
                    parts,
                    lowest,
                    strict,
                } => (parts, lowest, strict),
                Route::Angle(_) => continue,
                Route::Rebuild => return None,
            };
            let inside = if *strict {
                *value > *lowest
            } else {
                *value >= *lowest
            };
            if !value.is_finite() || !inside {
                return None;
            }
            // Each matched parameter moves from its own value in the file to `value`.
            moves.extend(parts.iter().map(|(start, d)| (value - start, d)));
        }
        Some(moves)
    }

    /// The 3-DOF fast route on fixed-size matrices (`System3`: no allocation, the closed-form
    /// cubic and Newton from the undamped modes). M, C, K stay symmetric by construction, C
    /// semidefinite and K definite (every damping ≥ 0, stiffness > 0: sums of g gᵀ terms with
    /// the file's span); M's definiteness is checked by the analysis' Cholesky factor.
    fn fast_three(&self, values: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        use roverdyn::modal::{ModalOptions, Route as ModalRoute, System3};
        let mut system = System3::from_linear(&self.base)?;
        for (delta, [dm, dc, dk]) in self.linear_moves(values)? {
            for (target, d) in [
                (&mut system.mass, dm),
                (&mut system.damping, dc),
                (&mut system.stiffness, dk),
            ] {
                if let Some(d) = d {
                    for (t, x) in target.iter_mut().zip(d.iter()) {
                        *t += delta * x;
                    }
                }
            }
        }
        let options = ModalOptions {
            route: ModalRoute::Newton,
            ..ModalOptions::default()
        };
        let a = system.analyze(&options).ok()?;
        let omega: Vec<f64> = a.undamped.iter().map(|m| m.omega).collect();
        let zeta = crate::map::ratios_of(a.damped.as_slice().iter().map(|m| m.eigenvalue));
        let finite = omega.iter().chain(&zeta).all(|v| v.is_finite());
        (finite && zeta.len() == 3).then_some((omega, zeta))
    }

    /// The reference route: the model with the values set by `Platform::with_values` (validated
    /// as the edited file would be) and derived.
    pub fn evaluate_rebuilt(&self, values: &[f64]) -> Outcome {
        let assignments = self
            .axes
            .iter()
            .zip(values)
            .flat_map(|((_, parameters, _), value)| parameters.iter().map(move |p| (p, *value)));
        let text = self
            .text
            .with_values(assignments)
            .map_err(|e| e.to_string())?;
        let platform = text.platform().map_err(|e| e.to_string())?;
        let place = self.text.path().display();
        let system = platform
            .linear_system()
            .map_err(|e| format!("{place}: the variant's equations: {e}"))?;
        crate::map::frequencies(&system).map_err(|e| format!("{place}: {e}"))
    }

    /// The fast route above 3 DOF: M (the tower's angles, the linear moves) and K from the
    /// prepared derivatives, checked, and their undamped basis — kept in `reuse` for the next
    /// variants with the same values of the axes that move M or K (in a grid the last axis
    /// runs fastest: a damping axis there reuses one basis per row) — then C and the damped
    /// eigenvalues by the Newton route from that basis (the Schur route on the whole system
    /// when it declines). `None` if an axis needs the rebuild or a matrix is invalid.
    fn fast_spectrum(&self, values: &[f64], reuse: &mut Reuse) -> Option<(Vec<f64>, Vec<f64>)> {
        use roverdyn::modal::{ModalOptions, Route as ModalRoute, Spectrum};
        let moves = self.linear_moves(values)?;
        let key: Vec<u64> = self
            .axes
            .iter()
            .zip(values)
            .filter(|((_, _, route), _)| match route {
                Route::Linear { parts, .. } => parts
                    .iter()
                    .any(|(_, [dm, _, dk])| dm.is_some() || dk.is_some()),
                Route::Angle(_) | Route::Rebuild => true,
            })
            .map(|(_, v)| v.to_bits())
            .collect();
        if reuse.key.as_ref() != Some(&key) {
            reuse.key = None;
            let system = self.undamped_variant(values, &moves)?;
            let basis = roverdyn::modal::ModalBasis::of(&system).ok()?;
            *reuse = Reuse {
                key: Some(key),
                undamped: Some((system, basis)),
            };
        }
        let (system, basis) = reuse.undamped.as_ref()?;
        let mut c: Option<DMatrix<f64>> = None;
        for (delta, [_, dc, _]) in &moves {
            if let Some(d) = dc {
                let target = c.get_or_insert_with(|| self.base.damping().clone());
                for (t, x) in target.iter_mut().zip(d.iter()) {
                    *t += delta * x;
                }
            }
        }
        if let Some(c) = &c {
            system.check_damping(c).ok()?;
        }
        let options = ModalOptions {
            route: ModalRoute::Newton,
            ..ModalOptions::default()
        };
        let damping = c.as_ref().unwrap_or(system.damping());
        let spectrum = match Spectrum::with_basis(basis, damping, &options) {
            Some(spectrum) => spectrum,
            None => {
                let whole = match c {
                    Some(c) => system.with_damping(c).ok()?,
                    None => system.clone(),
                };
                Spectrum::of(&whole, &options).ok()?
            }
        };
        let zeta = crate::map::ratios_of(spectrum.eigenvalues.iter().copied());
        let finite = spectrum.omega.iter().chain(&zeta).all(|v| v.is_finite());
        (finite && zeta.len() == spectrum.omega.len()).then_some((spectrum.omega, zeta))
    }

    /// The variant's system with M (the tower at the variant's angles, plus the linear moves)
    /// and K replaced and checked, C still the file's; `None` if either is invalid.
    fn undamped_variant(
        &self,
        values: &[f64],
        moves: &[(f64, &Derivatives)],
    ) -> Option<LinearSystem> {
        let mut m = match &self.tower {
            Some((turning, azimuth, elevation)) => {
                let (mut az, mut el) = (*azimuth, *elevation);
                for ((_, _, route), value) in self.axes.iter().zip(values) {
                    match route {
                        Route::Angle(false) => az = *value,
                        Route::Angle(true) => el = *value,
                        _ => {}
                    }
                }
                if !(az.is_finite() && el.is_finite()) {
                    return None;
                }
                Some(turning.mass_at_rest(az.to_radians(), el.to_radians()))
            }
            None => None,
        };
        let mut k = None;
        for (delta, [dm, _, dk]) in moves {
            for (target, d, base) in [
                (&mut m, dm, self.base.mass()),
                (&mut k, dk, self.base.stiffness()),
            ] {
                if let Some(d) = d {
                    let target = target.get_or_insert_with(|| base.clone());
                    for (t, x) in target.iter_mut().zip(d.iter()) {
                        *t += delta * x;
                    }
                }
            }
        }
        // Only the replaced matrices are checked again.
        let mut system = self.base.clone();
        if let Some(m) = m {
            system = system.with_mass(m).ok()?;
        }
        if let Some(k) = k {
            system = system.with_stiffness(k).ok()?;
        }
        Some(system)
    }

    /// The CSV header: `variant`, the keys, the task's columns (`omega_1…omega_n`,
    /// `zeta_1…zeta_n` for `modal`), `error`.
    #[must_use]
    pub fn header(&self) -> String {
        let mut out = String::from("variant");
        for key in self.keys() {
            out.push(',');
            out.push_str(&quote(key));
        }
        for column in &self.columns {
            out.push(',');
            out.push_str(&quote(column));
        }
        out.push_str(",error\n");
        out
    }

    /// One CSV row: the variant, its values, the task's numbers (empty for an invalid
    /// variant) and the error (empty for a valid one).
    pub fn row(
        &self,
        out: &mut String,
        buffer: &mut zmij::Buffer,
        v: u64,
        values: &[f64],
        outcome: &Result<Vec<f64>, String>,
    ) {
        let _ = write!(out, "{v}");
        for value in values {
            out.push(',');
            crate::numbers::push(out, buffer, *value);
        }
        match outcome {
            Ok(numbers) => {
                for (k, value) in numbers.iter().enumerate() {
                    out.push(',');
                    if k == 0 && matches!(self.task, Task::Check(_)) {
                        out.push_str(if *value > 0.5 { "true" } else { "false" });
                    } else {
                        crate::numbers::push(out, buffer, *value);
                    }
                }
                out.push_str(",\n");
            }
            Err(message) => {
                for _ in 0..self.columns.len() {
                    out.push(',');
                }
                out.push(',');
                out.push_str(&quote(message));
                out.push('\n');
            }
        }
    }

    /// The CSV rows of the variants `ids` and how many of them are invalid.
    fn rows(&self, ids: &[u64]) -> (String, u64) {
        let mut text =
            String::with_capacity(ids.len() * 24 * (1 + self.axes.len() + 2 * self.dof()));
        let mut buffer = zmij::Buffer::new();
        let mut bad = 0;
        let mut reuse = Reuse::default();
        for &v in ids {
            let values = self.values(v);
            let outcome = self.outcome(&values, &mut reuse);
            bad += u64::from(outcome.is_err());
            self.row(&mut text, &mut buffer, v, &values, &outcome);
        }
        (text, bad)
    }

    /// How many variants shard (K, N) computes from `start` on (for a progress bar; 0 for a
    /// shard outside 1..=N).
    #[must_use]
    pub fn shard_rows(&self, (index, count): (u64, u64), start: u64) -> u64 {
        if count == 0 || index == 0 || index > count {
            return 0;
        }
        let first = first_of_shard((index, count), start);
        if first >= self.variants {
            0
        } else {
            (self.variants - 1 - first) / count + 1
        }
    }

    /// Computes the variants v < [`Sweep::variants`] with v mod `count` = `index` − 1 (shard
    /// `index` of `count`, 1-based), from `start` on, on a pool of `jobs` rayon threads, and
    /// hands the CSV text to `sink` block by block in variant order, with the block's number
    /// of rows (the previous block is written while the pool computes the next). Returns
    /// (rows, invalid rows).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a shard outside 1..=count, more than [`MAX_JOBS`] threads
    /// or a thread pool that cannot start; `sink`'s error.
    pub fn run(
        &self,
        shard: (u64, u64),
        start: u64,
        jobs: usize,
        sink: &mut (dyn FnMut(&str, u64) -> Result<(), ScenarioError> + Send),
    ) -> Result<(u64, u64), ScenarioError> {
        use rayon::prelude::*;
        let (index, count) = shard;
        if count == 0 || index == 0 || index > count {
            return Err(ScenarioError::Range {
                place: "--shard".into(),
                message: format!("expected K/N with 1 <= K <= N, got {index}/{count}"),
            });
        }
        if jobs > MAX_JOBS {
            return Err(ScenarioError::Range {
                place: "--jobs".into(),
                message: format!("at most {MAX_JOBS} threads, got {jobs}"),
            });
        }
        let jobs = jobs.max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| ScenarioError::Range {
                place: "--jobs".into(),
                message: format!("cannot start {jobs} threads: {e}"),
            })?;
        let first = first_of_shard(shard, start);
        // The whole loop runs on the pool (a thread outside it would compete for the cores
        // with the workers waiting between blocks): blocks of 1024 rows per thread, one piece
        // per thread, the previous block written by one thread while the others compute.
        pool.install(|| {
            let (mut rows, mut invalid) = (0u64, 0u64);
            let block = 1024 * jobs as u64;
            let mut next = first;
            // (text, invalid rows, rows) of the previous block's pieces.
            let mut pending: Vec<(String, u64, u64)> = Vec::new();
            while next < self.variants || !pending.is_empty() {
                let ids: Vec<u64> = (0..block)
                    .map(|k| next + k * count)
                    .take_while(|v| *v < self.variants)
                    .collect();
                next = ids.last().map_or(self.variants, |v| v + count);
                let previous = std::mem::take(&mut pending);
                let (written, computed) = rayon::join(
                    || -> Result<(u64, u64), ScenarioError> {
                        let (mut lines_done, mut bad_done) = (0, 0);
                        for (text, bad, lines) in previous {
                            sink(&text, lines)?;
                            lines_done += lines;
                            bad_done += bad;
                        }
                        Ok((lines_done, bad_done))
                    },
                    || {
                        ids.par_chunks(ids.len().div_ceil(jobs).max(1))
                            .map(|part| {
                                let (text, bad) = self.rows(part);
                                (text, bad, part.len() as u64)
                            })
                            .collect::<Vec<_>>()
                    },
                );
                let (lines, bad) = written?;
                rows += lines;
                invalid += bad;
                pending = computed;
            }
            Ok((rows, invalid))
        })
    }
}

/// The first variant of shard (K, N) from `start` on: the least v >= start with
/// v mod N = K − 1 (1 <= K <= N).
fn first_of_shard((index, count): (u64, u64), start: u64) -> u64 {
    let offset = (index - 1) % count;
    if start <= offset {
        offset
    } else {
        offset + (start - offset).div_ceil(count) * count
    }
}

/// Merges shard CSVs of one design (each sorted by `variant`, as `sweep` writes them) into one,
/// streaming: the headers must be equal, and the variants together must be 0, 1, …, N − 1
/// with none repeated (N = `variants` when given, else one past the largest). Hands the text
/// to `sink`; returns N.
///
/// # Errors
/// [`ScenarioError::Range`] naming the file and line of a different header, a row without a
/// variant number, a file out of order, a repeated or a missing variant; a read error.
pub fn merge(
    inputs: Vec<(String, Box<dyn std::io::BufRead>)>,
    variants: Option<u64>,
    sink: &mut dyn FnMut(&str) -> Result<(), ScenarioError>,
) -> Result<u64, ScenarioError> {
    struct Input {
        name: String,
        lines: std::io::Lines<Box<dyn std::io::BufRead>>,
        line: usize,
        head: Option<(u64, String)>,
    }
    let error = |place: String, message: String| ScenarioError::Range { place, message };
    let advance = |input: &mut Input| -> Result<(), ScenarioError> {
        let previous = input.head.as_ref().map(|(v, _)| *v);
        input.head = match input.lines.next() {
            None => None,
            Some(line) => {
                let line = line.map_err(|e| error(input.name.clone(), e.to_string()))?;
                input.line += 1;
                let variant = line
                    .split(',')
                    .next()
                    .and_then(|v| v.parse::<u64>().ok())
                    .ok_or_else(|| {
                        error(
                            format!("{} line {}", input.name, input.line),
                            "the row does not start with a variant number".into(),
                        )
                    })?;
                if previous.is_some_and(|p| variant <= p) {
                    return Err(error(
                        format!("{} line {}", input.name, input.line),
                        format!(
                            "variant {variant} after {}: the file is not sorted (or repeats a variant)",
                            previous.unwrap_or(0)
                        ),
                    ));
                }
                Some((variant, line))
            }
        };
        Ok(())
    };
    if inputs.is_empty() {
        return Err(error("sweep-merge".into(), "give at least one CSV".into()));
    }
    let mut open = Vec::with_capacity(inputs.len());
    let mut header: Option<(String, String)> = None;
    for (name, reader) in inputs {
        let mut lines = std::io::BufRead::lines(reader);
        let first = lines
            .next()
            .transpose()
            .map_err(|e| error(name.clone(), e.to_string()))?
            .ok_or_else(|| error(name.clone(), "the file is empty (no header)".into()))?;
        match &header {
            None => header = Some((name.clone(), first)),
            Some((first_name, h)) if *h != first => {
                return Err(error(
                    format!("{name} line 1"),
                    format!(
                        "the header differs from {first_name}'s: not a shard of the same sweep"
                    ),
                ));
            }
            Some(_) => {}
        }
        let mut input = Input {
            name,
            lines,
            line: 1,
            head: None,
        };
        advance(&mut input)?;
        open.push(input);
    }
    let (_, header) = header.unwrap_or_default();
    sink(&format!("{header}\n"))?;
    let mut expected = 0u64;
    let mut block = String::new();
    // The input whose next variant is smallest (a handful of shards: a scan is enough).
    while let Some(k) = (0..open.len())
        .filter(|&k| open[k].head.is_some())
        .min_by_key(|&k| open[k].head.as_ref().map(|(v, _)| *v))
    {
        let (variant, line) = open[k].head.take().unwrap_or_default();
        if variant != expected {
            let message = if variant < expected {
                format!("variant {variant} appears in more than one file")
            } else {
                format!("variant {expected} is missing (the next one is {variant})")
            };
            return Err(error(
                format!("{} line {}", open[k].name, open[k].line),
                message,
            ));
        }
        block.push_str(&line);
        block.push('\n');
        if block.len() > 1 << 20 {
            sink(&block)?;
            block.clear();
        }
        expected += 1;
        advance(&mut open[k])?;
    }
    sink(&block)?;
    if let Some(n) = variants {
        if expected != n {
            return Err(error(
                "sweep-merge".into(),
                format!(
                    "{expected} variants merged, the design has {n}: variants {expected}.. are missing"
                ),
            ));
        }
    }
    Ok(expected)
}

/// A CSV field: as is, or in double quotes (inner quotes doubled) when it holds a comma, a
/// quote or a line break.
fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// The SplitMix64 finalizer: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from 53 bits of `bits`.
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A keyed bijection of 0..n: a three-round Feistel network (any round function gives a
/// bijection; a multiply–shift of the key-mixed half is enough to decorrelate the axes) on the
/// smallest even number of bits that covers n, walked until the image falls below n (a
/// bijection of the 2^bits domain, so the walk ends, and restricted this way it permutes 0..n).
fn permute(v: u64, n: u64, key: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let bits = (64 - (n - 1).leading_zeros()).max(2).div_ceil(2) * 2;
    let half = bits / 2;
    let mask = (1u64 << half) - 1;
    let mut x = v;
    loop {
        let (mut left, mut right) = (x >> half, x & mask);
        for round in 0..3u32 {
            let keyed = (right ^ key.rotate_left(21 * round)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            (left, right) = (right, left ^ ((keyed >> 32) & mask));
        }
        x = (left << half) | right;
        if x < n {
            return x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_feistel_walk_permutes_every_size() {
        for n in [1u64, 2, 3, 4, 5, 17, 64, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for v in 0..n {
                let p = permute(v, n, 0xdead_beef);
                assert!(p < n && !seen[p as usize], "n {n}: {v} -> {p}");
                seen[p as usize] = true;
            }
        }
    }

    #[test]
    fn quoting_keeps_commas_and_quotes() {
        assert_eq!(quote("plain"), "plain");
        assert_eq!(quote("a, b"), "\"a, b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
