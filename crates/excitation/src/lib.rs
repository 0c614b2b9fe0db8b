//! # roverdyn-excitation
//!
//! Kinematic road excitation (paper §4): for time t \[s\], the vertical displacement u_i(t) \[m\]
//! of every suspension's contact point (up positive) and its exact rate u_i'(t) \[m/s\]. The
//! forcing on the platform is then `Q = Σ g_i (k_i u_i + c_i u_i')` (docs/conventions.md), applied
//! by the linear system's input matrices.
//!
//! This crate stands beside the model → kinematics → lagrange → linear → modal chain and
//! depends on none of it (suspension positions come in as plain (x, z) pairs). Models:
//!
//! - [`SmoothRoad`] (option 1): u_i = u_i' = 0, the platform in basic motion s = v t;
//! - [`Harmonic`] (option 2, standing still): u_i = A_i sin(ω_i t + α_i),
//!   u_i' = A_i ω_i cos(ω_i t + α_i) — the paper prints sin(ω_i + α_i) and drops ω_6 from the
//!   last rate; these are its errata (docs/conventions.md);
//! - [`MovingRoad`] at speed v over two [`Profile`]s: suspension i reads its track at
//!   s = x_i + v t, u_i = h(s), u_i' = v h'(s). Profiles: [`Obstacle`] (half-sine bump or ramp
//!   curb), the ISO 8608 random road [`Iso8608`] (harmonic superposition with seeded phases) and
//!   [`MeasuredProfile`] (a `distance,left,right` CSV, linearly interpolated);
//! - [`Superposition`] of any of them;
//! - and the tower's prescribed motion [`Slew`], a quintic rest-to-rest profile of azimuth and
//!   elevation.
//!
//! ```
//! use roverdyn_excitation::{Harmonic, RoadInput};
//! let road = Harmonic::uniform(6, 0.02, 46.624917, 0.0)?;
//! let (mut u, mut u_dot) = (vec![0.0; 6], vec![0.0; 6]);
//! road.inputs(0.0, &mut u, &mut u_dot);
//! assert_eq!(u[0], 0.0);
//! assert!((u_dot[5] - 0.02 * 46.624917).abs() < 1e-12);
//! # Ok::<(), roverdyn_excitation::ExcitationError>(())
//! ```
#![deny(missing_docs)]

mod error;
mod harmonic;
mod manoeuvre;
mod profile;
mod slew;

pub use error::ExcitationError;
pub use harmonic::{Harmonic, HarmonicInput};
pub use manoeuvre::Manoeuvre;
pub use profile::{
    Flat, HarmonicProfile, ISO8608_N0, Iso8608, MeasuredProfile, MovingRoad, Obstacle,
    ObstacleShape, Profile, SPECTRAL_NODES_PER_WAVE, STEPS_PER_BUMP, SpectralProfile,
    check_coverage, read_profile_csv,
};
pub use slew::Slew;

/// A road excitation: the input at every suspension's contact point as a function of time.
pub trait RoadInput: std::fmt::Debug + Send + Sync {
    /// Number of suspensions the excitation drives.
    fn suspensions(&self) -> usize;

    /// Writes u_i(t) \[m\] into `u` and u_i'(t) \[m/s\] into `u_dot` (both of length
    /// [`RoadInput::suspensions`]).
    fn inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]);

    /// Whether the inputs are zero at all times (lets solvers skip them). Default `false`.
    fn is_silent(&self) -> bool {
        false
    }

    /// The times in `[from, to]` \[s\] where some u_i or u_i' is not smooth (an obstacle's
    /// ends, a ramp's ends, a measured profile's vertices — each suspension at its own time),
    /// ascending and without repeats. Solvers never step across one: adaptive steps land on
    /// it, fixed steps are split there. Default: none (a smooth excitation).
    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        let _ = (from, to);
        Vec::new()
    }

    /// Whether the excitation is defined over `[from, to]` \[s\]: a measured profile ends,
    /// and a run must not read beyond it (solvers check this first).
    ///
    /// # Errors
    /// [`ExcitationError::ProfileTooShort`] naming the ground the run needs. Default: Ok.
    fn covers(&self, from: f64, to: f64) -> Result<(), ExcitationError> {
        let _ = (from, to);
        Ok(())
    }

    /// The longest step \[s\] a fixed-step solver may take inside `[from, to]` and still
    /// resolve the inputs there (a half-sine bump: a sixteenth of its duration). Default:
    /// unlimited (the solver's own step is the user's choice).
    fn max_step(&self, from: f64, to: f64) -> f64 {
        let _ = (from, to);
        f64::INFINITY
    }

    /// The inputs at t as the smooth continuation of their values inside `span` = (a, b), an
    /// interval with no breakpoint in its interior and t ∈ \[a, b\] (up to rounding): at a
    /// breakpoint this is the one-sided limit from within the span, which a solver needs at
    /// the ends of a step (u' jumps at a half-sine bump's ends). Default: [`RoadInput::inputs`].
    fn inputs_within(&self, t: f64, span: (f64, f64), u: &mut [f64], u_dot: &mut [f64]) {
        let _ = span;
        self.inputs(t, u, u_dot);
    }
}

/// Sorts `times`, drops exact repeats and non-finite values. Near repeats stay: two
/// breakpoints 1e-300 s apart may bracket a whole (absurdly fast) event, and a solver that
/// merged them would step over it.
#[must_use]
pub fn sorted_breakpoints(mut times: Vec<f64>) -> Vec<f64> {
    times.retain(|t| t.is_finite());
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// The paper's option 1: a perfectly smooth road, no input at any suspension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SmoothRoad {
    /// Number of suspensions.
    pub suspensions: usize,
}

impl RoadInput for SmoothRoad {
    fn suspensions(&self) -> usize {
        self.suspensions
    }

    fn inputs(&self, _t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        u.fill(0.0);
        u_dot.fill(0.0);
    }

    fn is_silent(&self) -> bool {
        true
    }
}

/// The sum of several excitations driving the same suspensions.
#[derive(Debug)]
pub struct Superposition {
    parts: Vec<Box<dyn RoadInput>>,
}

impl Superposition {
    /// The sum of `parts`.
    ///
    /// # Errors
    /// [`ExcitationError::SuspensionCount`] when the parts drive different numbers of suspensions.
    pub fn new(parts: Vec<Box<dyn RoadInput>>) -> Result<Self, ExcitationError> {
        if let Some(first) = parts.first() {
            let expected = first.suspensions();
            if let Some(bad) = parts.iter().find(|p| p.suspensions() != expected) {
                return Err(ExcitationError::SuspensionCount {
                    expected,
                    got: bad.suspensions(),
                });
            }
        }
        Ok(Self { parts })
    }
}

impl RoadInput for Superposition {
    fn suspensions(&self) -> usize {
        self.parts.first().map_or(0, |p| p.suspensions())
    }

    fn is_silent(&self) -> bool {
        self.parts.iter().all(|p| p.is_silent())
    }

    fn inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        self.sum(u, u_dot, |part, a, b| part.inputs(t, a, b));
    }

    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        sorted_breakpoints(
            self.parts
                .iter()
                .flat_map(|p| p.breakpoints(from, to))
                .collect(),
        )
    }

    fn inputs_within(&self, t: f64, span: (f64, f64), u: &mut [f64], u_dot: &mut [f64]) {
        self.sum(u, u_dot, |part, a, b| part.inputs_within(t, span, a, b));
    }

    fn max_step(&self, from: f64, to: f64) -> f64 {
        self.parts
            .iter()
            .map(|p| p.max_step(from, to))
            .fold(f64::INFINITY, f64::min)
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), ExcitationError> {
        self.parts.iter().try_for_each(|p| p.covers(from, to))
    }
}

impl Superposition {
    /// u, u' as the sum of every part's, each evaluated by `each`.
    fn sum(
        &self,
        u: &mut [f64],
        u_dot: &mut [f64],
        each: impl Fn(&dyn RoadInput, &mut [f64], &mut [f64]),
    ) {
        u.fill(0.0);
        u_dot.fill(0.0);
        let (mut a, mut b) = (vec![0.0; u.len()], vec![0.0; u.len()]);
        for part in &self.parts {
            each(part.as_ref(), &mut a, &mut b);
            for i in 0..u.len() {
                u[i] += a[i];
                u_dot[i] += b[i];
            }
        }
    }
}
