//! A design space and the modal analysis of its variants.
//!
//! An axis ([`Vary`]) sets one or more parameters of a model ([`Param`]s) to the same value; a
//! [`Design`] fills the box of the axes' values with variants: [`Design::Grid`], the Cartesian
//! product of the axes' values (the last axis runs fastest); [`Design::Lhs`], N points of a
//! Latin hypercube in the box from every axis' first to its last value (along every axis each
//! of the N equal strata holds exactly one point: the strata are permuted by a keyed bijection
//! of 0..N and each point is jittered inside its stratum by a hash of (seed, axis, variant));
//! and [`Design::Sobol`], the first N points of a seeded Owen-scrambled Sobol sequence (the
//! `sobol_burley` crate: random access, 2¹⁶ points per scramble, so longer designs continue
//! in independently scrambled replicates of 2¹⁶; its balance is best at N a power of two). In
//! every design a variant is computed from its index alone ([`Sweep::values`]): shards need no
//! shared state and memory does not grow with N.
//!
//! Evaluation ([`Sweep::evaluate`], [`Sweep::modes`]): ω_j (ascending) and ζ_j (as
//! [`crate::damping_ratios`]) of each variant. Stiffness, damping, tire and unsprung-mass
//! values and the platform's mass and inertias enter M, C and K linearly, so a variant of
//! those is M₀ + Σ Δp ∂M/∂p (and C, K) with the exact derivative matrices written from the
//! model's structure ([`crate::closed_form_derivatives`], the ones [`crate::sensitivity`]
//! uses), assembled once: no derivation per variant; the tower's angles give M from the
//! turning tower's energy at the angles, as [`crate::map`] computes it. Above 3 coordinates
//! the undamped basis of (M, K) is kept while consecutive variants share M and K (along a
//! grid row of damping values, one basis per row). Any other parameter (a position, a tower
//! part, a payload's mass or inertia) rebuilds the model with `Platform::with_values`, the
//! reference route ([`Sweep::modes_rebuilt`]); so does a value outside its parameter's range
//! (`Param::lower_bound`), so that an invalid variant's error is the model's own.

mod routes;
mod space;

use roverdyn_kinematics::Layout;
use roverdyn_lagrange::TurningTower;
use roverdyn_linear::LinearSystem;
use roverdyn_model::{Param, Platform};

use crate::DesignError;
use routes::{Reuse, Route};

/// Most variants in one design (10¹²: a guard against a typo in a step, not a memory bound —
/// a sweep streams).
pub const MAX_VARIANTS: u64 = 1_000_000_000_000;

/// The points of one Sobol replicate (`sobol_burley`'s longest sequence, 2¹⁶).
pub const SOBOL_BLOCK: u64 = 1 << 16;

/// Most axes of a Sobol design (`sobol_burley`'s dimensions).
pub const SOBOL_AXES: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// One axis of a design space: parameters set to the same value, and the values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The parameters the axis sets, all to the axis' value (e.g. every suspension's damping).
    pub params: Vec<Param>,
    /// The grid's values (in a [`Design::Grid`]); a drawn design fills the range from the
    /// first to the last.
    pub values: Vec<f64>,
}

impl Vary {
    /// The axis setting `params` to each of `values`.
    #[must_use]
    pub fn new(params: Vec<Param>, values: Vec<f64>) -> Self {
        Self { params, values }
    }

    /// The range (first, last value) a drawn design fills; (NaN, NaN) without values.
    #[must_use]
    pub fn range(&self) -> (f64, f64) {
        match (self.values.first(), self.values.last()) {
            (Some(from), Some(to)) => (*from, *to),
            _ => (f64::NAN, f64::NAN),
        }
    }
}

/// How the variants fill the box of the axes' ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Design {
    /// The Cartesian product of the axes' values.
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

/// The natural frequencies and damping ratios of one variant (no shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Undamped ω_j \[rad/s\], ascending.
    pub omega: Vec<f64>,
    /// ζ_j of the damped modes in ascending ω_n ([`crate::damping_ratios`]).
    pub zeta: Vec<f64>,
}

/// One variant of a sweep: its index in the design, its values and its modes, or why it is not
/// a valid model.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// The index in the whole design (0-based).
    pub index: u64,
    /// The value of each axis, in the axes' order.
    pub values: Vec<f64>,
    /// Its modes; [`DesignError::Model`] for a variant the model refuses (a stiffness ≤ 0),
    /// [`DesignError::Equations`] or [`DesignError::Analysis`] where its analysis fails.
    pub modes: Result<Modes, DesignError>,
}

/// An axis prepared: the parameters with their values in the model, how its value reaches the
/// matrices.
#[derive(Debug, Clone)]
struct Axis {
    vary: Vary,
    route: Route,
}

/// A prepared sweep: the model, the axes and their routes, the design.
///
/// # Example
/// ```
/// use roverdyn_design::sweep::{Design, Sweep, Vary};
/// let paper = roverdyn_model::Platform::paper();
/// let dampers = paper.params("suspension.*.damping")?;
/// let sweep = Sweep::new(&paper, vec![Vary::new(dampers, vec![200.0, 400.0, 800.0])], Design::Grid)?;
/// let variants: Vec<_> = sweep.evaluate(0..sweep.variants()).collect();
/// assert_eq!(variants[2].values, [800.0]);
/// let modes = variants[2].modes.as_ref().unwrap();
/// assert!(modes.zeta.iter().all(|z| *z > 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Sweep {
    platform: Platform,
    axes: Vec<Axis>,
    design: Design,
    base: LinearSystem,
    variants: u64,
    /// The turning tower and the model's (ψ, ϑ) \[deg\], when an axis is an angle.
    tower: Option<(TurningTower, f64, f64)>,
}

impl Sweep {
    /// Prepares the sweep of `platform` over `axes` in `design`: the derivative matrices of
    /// the axes whose parameters are linear in M, C and K, the turning tower for an angle.
    ///
    /// # Errors
    /// In this order: [`DesignError::NoAxes`]; [`DesignError::Equations`] when the model's own
    /// equations fail their checks; [`DesignError::SobolAxes`]; per axis in order,
    /// [`DesignError::NoParameters`], [`DesignError::AxisValues`] (none, or one not finite),
    /// [`DesignError::RepeatedParameter`] (a parameter on two axes, or twice on one);
    /// [`DesignError::TooManyVariants`] beyond [`MAX_VARIANTS`]; [`DesignError::NoSamples`]
    /// for a drawn design of 0 points; [`DesignError::Model`] for a parameter the model does
    /// not have.
    pub fn new(platform: &Platform, axes: Vec<Vary>, design: Design) -> Result<Self, DesignError> {
        if axes.is_empty() {
            return Err(DesignError::NoAxes);
        }
        let base = LinearSystem::from_platform(platform)
            .map_err(|e| DesignError::Equations(e.to_string()))?;
        let layout = Layout::of(platform);
        if matches!(design, Design::Sobol { .. }) && axes.len() > SOBOL_AXES {
            return Err(DesignError::SobolAxes {
                axes: axes.len(),
                max: SOBOL_AXES,
            });
        }
        let mut prepared: Vec<Axis> = Vec::with_capacity(axes.len());
        for (axis, vary) in axes.into_iter().enumerate() {
            if vary.params.is_empty() {
                return Err(DesignError::NoParameters { axis });
            }
            if vary.values.is_empty() {
                return Err(DesignError::AxisValues { axis, value: None });
            }
            if let Some(v) = vary.values.iter().find(|v| !v.is_finite()) {
                return Err(DesignError::AxisValues {
                    axis,
                    value: Some(*v),
                });
            }
            for (other, earlier) in prepared.iter().enumerate() {
                if let Some(p) = vary.params.iter().find(|p| earlier.vary.params.contains(p)) {
                    return Err(DesignError::RepeatedParameter {
                        param: p.clone(),
                        axis,
                        other,
                    });
                }
            }
            // Twice on one axis would move its matrices twice.
            let twice =
                (1..vary.params.len()).find(|&k| vary.params[..k].contains(&vary.params[k]));
            if let Some(k) = twice {
                return Err(DesignError::RepeatedParameter {
                    param: vary.params[k].clone(),
                    axis,
                    other: axis,
                });
            }
            let route = Route::of(platform, &layout, &vary.params)?;
            prepared.push(Axis { vary, route });
        }
        let variants = match design {
            Design::Grid => prepared.iter().try_fold(1u64, |total, a| {
                total
                    .checked_mul(a.vary.values.len() as u64)
                    .filter(|t| *t <= MAX_VARIANTS)
            }),
            Design::Lhs { samples, .. } | Design::Sobol { samples, .. } => {
                Some(samples).filter(|s| *s <= MAX_VARIANTS)
            }
        }
        .ok_or(DesignError::TooManyVariants { max: MAX_VARIANTS })?;
        if variants == 0 {
            return Err(DesignError::NoSamples);
        }
        let tower = prepared
            .iter()
            .any(|a| matches!(a.route, Route::Angle(_)))
            .then(|| {
                let t = platform.tower()?;
                let turning = TurningTower::new(platform)?;
                Some((
                    turning,
                    t.azimuth().to_degrees(),
                    t.elevation().to_degrees(),
                ))
            })
            .flatten();
        Ok(Self {
            platform: platform.clone(),
            axes: prepared,
            design,
            base,
            variants,
            tower,
        })
    }

    /// The number of variants in the whole design.
    #[must_use]
    pub fn variants(&self) -> u64 {
        self.variants
    }

    /// The model's number of coordinates (of ω and of ζ per variant).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.base.dof()
    }

    /// The model the variants change.
    #[must_use]
    pub fn platform(&self) -> &Platform {
        &self.platform
    }

    /// The design.
    #[must_use]
    pub fn design(&self) -> Design {
        self.design
    }

    /// The axes, in their order.
    pub fn axes(&self) -> impl ExactSizeIterator<Item = &Vary> {
        self.axes.iter().map(|a| &a.vary)
    }

    /// Whether every axis takes the fast route (M, C, K assembled from the derivative
    /// matrices, or M from the turning tower) for values inside its parameters' range.
    #[must_use]
    pub fn is_fast(&self) -> bool {
        self.axes.iter().all(|a| !matches!(a.route, Route::Rebuild))
    }

    /// The values of variant `index`, one per axis.
    ///
    /// # Errors
    /// [`DesignError::NoSuchVariant`] for an index ≥ [`Sweep::variants`].
    pub fn values(&self, index: u64) -> Result<Vec<f64>, DesignError> {
        if index >= self.variants {
            return Err(DesignError::NoSuchVariant {
                index,
                variants: self.variants,
            });
        }
        Ok(self.values_of(index))
    }

    /// The modes of the variant with `values` (one per axis) by the fast route where it
    /// applies, else by [`Sweep::modes_rebuilt`].
    ///
    /// # Errors
    /// [`DesignError::ValueCount`] for a slice of another length; as [`Variant::modes`].
    pub fn modes(&self, values: &[f64]) -> Result<Modes, DesignError> {
        self.check_count(values)?;
        self.modes_with(values, &mut Reuse::default())
    }

    /// The reference route: the model with the values set by `Platform::with_values`
    /// (validated as loading the edited file would be), its equations derived and analysed.
    ///
    /// # Errors
    /// [`DesignError::ValueCount`]; [`DesignError::Model`] for a variant the model refuses,
    /// [`DesignError::Equations`] for equations that fail their checks,
    /// [`DesignError::Analysis`] for an analysis that fails.
    pub fn modes_rebuilt(&self, values: &[f64]) -> Result<Modes, DesignError> {
        self.check_count(values)?;
        self.rebuilt(values)
    }

    /// The variant's model: `Platform::with_values` with every axis' parameters set (for
    /// what the modes alone do not answer: a ride, design checks).
    ///
    /// # Errors
    /// [`DesignError::ValueCount`]; [`DesignError::Model`] for a variant the model refuses.
    pub fn platform_of(&self, values: &[f64]) -> Result<Platform, DesignError> {
        self.check_count(values)?;
        self.variant_platform(values)
    }

    /// The variants `indices` in their order, evaluated as [`Sweep::modes`] does, consecutive
    /// ones sharing the undamped basis while M and K are the same (give the indices of a
    /// shard in ascending order for the most reuse). An index ≥ [`Sweep::variants`] gives a
    /// variant without values and the error [`DesignError::NoSuchVariant`].
    pub fn evaluate<I: IntoIterator<Item = u64>>(&self, indices: I) -> Variants<'_, I::IntoIter> {
        Variants {
            sweep: self,
            indices: indices.into_iter(),
            reuse: Reuse::default(),
        }
    }

    fn check_count(&self, values: &[f64]) -> Result<(), DesignError> {
        if values.len() == self.axes.len() {
            Ok(())
        } else {
            Err(DesignError::ValueCount {
                axes: self.axes.len(),
                values: values.len(),
            })
        }
    }

    /// Every axis' parameters with the axis' value.
    fn assignments(&self, values: &[f64]) -> Vec<(Param, f64)> {
        self.axes
            .iter()
            .zip(values)
            .flat_map(|(a, value)| a.vary.params.iter().map(move |p| (p.clone(), *value)))
            .collect()
    }

    fn variant_platform(&self, values: &[f64]) -> Result<Platform, DesignError> {
        Ok(self.platform.with_values(&self.assignments(values))?)
    }
}

/// The iterator of [`Sweep::evaluate`].
#[derive(Debug)]
pub struct Variants<'a, I> {
    sweep: &'a Sweep,
    indices: I,
    reuse: Reuse,
}

impl<I: Iterator<Item = u64>> Iterator for Variants<'_, I> {
    type Item = Variant;

    fn next(&mut self) -> Option<Variant> {
        let index = self.indices.next()?;
        Some(match self.sweep.values(index) {
            Ok(values) => {
                let modes = self.sweep.modes_with(&values, &mut self.reuse);
                Variant {
                    index,
                    values,
                    modes,
                }
            }
            Err(e) => Variant {
                index,
                values: Vec::new(),
                modes: Err(e),
            },
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.indices.size_hint()
    }
}
