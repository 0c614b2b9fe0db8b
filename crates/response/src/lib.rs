//! # roverdyn-response
//!
//! Free and forced vibration of the platform's linear system (paper §8) in the state
//! x = (q, q') relative to static equilibrium:
//!
//! `x' = A x + b(t)`, `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`, `b = [0; M⁻¹ (B_u u(t) + B_v u'(t))]`,
//!
//! with u(t), u'(t) from any [`roverdyn_excitation::RoadInput`]. Four solvers ([`Method`]):
//!
//! - **exact**: x_{k+1} = Φ x_k + Γ_a b_k + Γ_b (b_{k+1} − b_k), with Φ = e^{A Δt} and Γ_a, Γ_b
//!   from one matrix exponential of the augmented matrix [\[AΔt, IΔt, 0\], \[0, 0, I\], \[0, 0, 0\]]
//!   (Van Loan). Exact for free vibration; with input it holds b(t) linear between samples
//!   (first-order hold), an error of order Δt² ‖b''‖ — for a harmonic input of frequency ω the
//!   relative error of the forced amplitude is about (ω Δt)²/12 (measured in the tests);
//! - **rk4**: the classical Runge–Kutta method with fixed step Δt; refused with
//!   [`ResponseError::StabilityLimit`] when Δt leaves the stability region for an eigenvalue;
//! - **dopri5**: adaptive Dormand–Prince 5(4) with error control (rtol, atol) and Hairer's
//!   4th-order dense output at the requested times;
//! - **newmark**: Newmark-β average acceleration (β = ¼, γ = ½), unconditionally stable.
//!
//! Non-smooth roads: every method honours the road's breakpoints
//! ([`roverdyn_excitation::RoadInput::breakpoints`], where u or u' is not smooth) — dopri5
//! lands on each and restarts with the inputs' right-hand limit, the fixed-step methods split
//! their step there and cross a half-sine bump in at least
//! [`roverdyn_excitation::STEPS_PER_BUMP`] steps — and records the state there
//! ([`Response::knots`]) for the energy account to integrate across.
//!
//! [`energy`] gives the energy account (kinetic + elastic, dissipated, work of the road) and
//! [`element_outputs`] the deflection and force of every element (suspensions, tires, mounts); [`frf`] the frequency
//! response (transmissibility) from road-input patterns.
//!
//! ```
//! use roverdyn_excitation::SmoothRoad;
//! use roverdyn_response::{Method, SimulationOptions, simulate};
//! let platform = roverdyn_model::Platform::paper();
//! let system = roverdyn_linear::LinearSystem::from_platform(&platform)?;
//! let options = SimulationOptions { duration: 1.0, dt: 1e-3, initial: vec![0.02, 0.0, 0.0], ..SimulationOptions::default() };
//! let response = simulate(&system, &SmoothRoad { suspensions: 6 }, &options)?;
//! assert_eq!(response.len(), 1001);
//! assert!((response.q(0)[0] - 0.02).abs() < 1e-15);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod accounting;
mod dense;
mod error;
mod exact;
pub mod frf;
mod integrators;
mod slewing;

pub use accounting::{ElementOutputs, Energies, element_outputs, energy};
pub use error::ResponseError;
pub use slewing::{Slewing, energy_slewing};

use nalgebra::DVector;
use roverdyn_excitation::RoadInput;
use roverdyn_linear::LinearSystem;

/// The time-integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Matrix-exponential discretization with first-order hold on the inputs.
    #[default]
    Exact,
    /// Classical fixed-step Runge–Kutta of order 4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with dense output.
    Dopri5,
    /// Newmark-β average acceleration.
    Newmark,
}

impl Method {
    /// The method's name as the CLI spells it.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Rk4 => "rk4",
            Self::Dopri5 => "dopri5",
            Self::Newmark => "newmark",
        }
    }
}

/// Default relative tolerance of dopri5.
pub const DEFAULT_RTOL: f64 = 1e-9;
/// Default absolute tolerance of dopri5.
pub const DEFAULT_ATOL: f64 = 1e-12;

/// Settings of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Duration \[s\], > 0. Default 10.
    pub duration: f64,
    /// Output interval (and fixed step of exact, rk4, newmark) \[s\], > 0. Default 1e-3.
    pub dt: f64,
    /// The solver. Default [`Method::Exact`].
    pub method: Method,
    /// dopri5 relative tolerance. Default [`DEFAULT_RTOL`].
    pub rtol: f64,
    /// dopri5 absolute tolerance. Default [`DEFAULT_ATOL`].
    pub atol: f64,
    /// Initial q relative to static equilibrium \[m, rad, …\]; empty means zero.
    pub initial: Vec<f64>,
    /// Initial q' \[m/s, rad/s, …\]; empty means zero.
    pub initial_velocity: Vec<f64>,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            duration: 10.0,
            dt: 1e-3,
            method: Method::Exact,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            initial: Vec::new(),
            initial_velocity: Vec::new(),
        }
    }
}

/// A computed response: samples at t_k = k Δt from 0 to the duration inclusive.
#[derive(Debug, Clone, Default)]
pub struct Response {
    dof: usize,
    inputs: usize,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    q: Vec<f64>,
    q_dot: Vec<f64>,
    /// q'' = A_lower x + M⁻¹(B_u u + B_v u'), computed from the samples on first use.
    q_ddot: std::sync::OnceLock<Vec<f64>>,
    /// A slewing run's time-varying equations, for q'' (instead of `lower`, `bu`, `bv`).
    slewing: Option<std::sync::Arc<slewing::Equations>>,
    /// The lower n rows of A (row-major), and M⁻¹B_u, M⁻¹B_v (row-major), for q''.
    lower: Vec<f64>,
    bu: Vec<f64>,
    bv: Vec<f64>,
    u: Vec<f64>,
    u_dot: Vec<f64>,
    /// Inputs of a silent road (all zero), returned by [`Response::u`] when none are stored.
    zeros: Vec<f64>,
    /// Right-hand-side evaluations (rk4, dopri5) or steps (exact, newmark).
    pub evaluations: usize,
    /// The state at every road breakpoint the solver stepped onto, ascending in t.
    knots: Vec<Knot>,
}

/// The state at a road breakpoint t, where u or u' is not smooth (an obstacle's end): the
/// solvers step onto every breakpoint, and the energy account integrates across it piece by
/// piece with these one-sided values instead of across the kink.
#[derive(Debug, Clone, PartialEq)]
pub struct Knot {
    /// Time \[s\].
    pub t: f64,
    /// q (relative to static equilibrium).
    pub q: Vec<f64>,
    /// q'.
    pub q_dot: Vec<f64>,
    /// u: the limit from before \[0\] and after \[1\] the breakpoint.
    pub u: [Vec<f64>; 2],
    /// u': the limit from before \[0\] and after \[1\].
    pub u_dot: [Vec<f64>; 2],
}

/// Equal when the samples and the model behind q'' are equal; whether q'' has been computed yet
/// (a cache) does not matter.
impl PartialEq for Response {
    fn eq(&self, other: &Self) -> bool {
        (self.dof, self.inputs, self.evaluations) == (other.dof, other.inputs, other.evaluations)
            && self.t == other.t
            && self.q == other.q
            && self.q_dot == other.q_dot
            && self.u == other.u
            && self.u_dot == other.u_dot
            && self.lower == other.lower
            && self.bu == other.bu
            && self.bv == other.bv
            && self.slewing == other.slewing
            && self.knots == other.knots
    }
}

impl Response {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Degrees of freedom n.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of road inputs (suspensions the excitation drives).
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// q at sample k (relative to static equilibrium).
    #[must_use]
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q[k * self.dof..(k + 1) * self.dof]
    }

    /// q' at sample k.
    #[must_use]
    pub fn q_dot(&self, k: usize) -> &[f64] {
        &self.q_dot[k * self.dof..(k + 1) * self.dof]
    }

    /// q'' at sample k.
    #[must_use]
    pub fn q_ddot(&self, k: usize) -> &[f64] {
        &self.accelerations()[k * self.dof..(k + 1) * self.dof]
    }

    /// Every sample's q'' from the equation of motion, q'' = A_lower x + M⁻¹(B_u u + B_v u')
    /// (a slewing run: from the time-varying equations at each sample's time), which each
    /// method satisfies at its samples; computed once, on first use.
    fn accelerations(&self) -> &[f64] {
        self.q_ddot.get_or_init(|| {
            if let Some(equations) = &self.slewing {
                return equations.accelerations(self);
            }
            let (n, m) = (self.dof, self.inputs);
            let mut out = Vec::with_capacity(self.t.len() * n);
            for k in 0..self.t.len() {
                let (q, qd, u, ud) = (self.q(k), self.q_dot(k), self.u(k), self.u_dot(k));
                for i in 0..n {
                    let row = &self.lower[i * 2 * n..(i + 1) * 2 * n];
                    let mut a: f64 = row[..n].iter().zip(q).map(|(r, x)| r * x).sum::<f64>()
                        + row[n..].iter().zip(qd).map(|(r, x)| r * x).sum::<f64>();
                    if !self.u.is_empty() {
                        a += self.bu[i * m..(i + 1) * m]
                            .iter()
                            .zip(u)
                            .map(|(b, x)| b * x)
                            .sum::<f64>()
                            + self.bv[i * m..(i + 1) * m]
                                .iter()
                                .zip(ud)
                                .map(|(b, x)| b * x)
                                .sum::<f64>();
                    }
                    out.push(a);
                }
            }
            out
        })
    }

    /// The states at the road's breakpoints inside the run (see [`Knot`]), ascending.
    #[must_use]
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// Road inputs u at sample k.
    #[must_use]
    pub fn u(&self, k: usize) -> &[f64] {
        self.u
            .get(k * self.inputs..(k + 1) * self.inputs)
            .unwrap_or(&self.zeros)
    }

    /// Road input rates u' at sample k.
    #[must_use]
    pub fn u_dot(&self, k: usize) -> &[f64] {
        self.u_dot
            .get(k * self.inputs..(k + 1) * self.inputs)
            .unwrap_or(&self.zeros)
    }
}

/// Simulates `system` under `road` (see the crate docs for the methods).
///
/// # Errors
/// [`ResponseError::NotPositive`] (duration, dt, tolerances), [`ResponseError::NotMultiple`],
/// [`ResponseError::TooManySamples`] beyond [`MEMORY_BUDGET_BYTES`], [`ResponseError::Road`]
/// when a measured profile does not cover the ground the run reads,
/// [`ResponseError::BadInitialCondition`],
/// [`ResponseError::InputCount`], [`ResponseError::StabilityLimit`] (rk4),
/// [`ResponseError::StepTooSmall`] (dopri5), [`ResponseError::NonFinite`].
pub fn simulate(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<Response, ResponseError> {
    let mut response = Response::default();
    simulate_into(system, road, options, &mut response)?;
    Ok(response)
}

/// As [`simulate`], writing into `response` and reusing its buffers (for parameter sweeps and
/// repeated runs: no allocation once the buffers are large enough).
///
/// # Errors
/// As [`simulate`]; `response` then holds no meaningful samples.
pub fn simulate_into(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
    response: &mut Response,
) -> Result<(), ResponseError> {
    let (x0, steps) = check(system, road, options)?;
    let problem = dense::Problem::new(system, road).with_breakpoints(steps as f64 * options.dt);
    run_method(&problem, system, options, &x0, steps, response)
}

/// Runs the chosen method on a prepared problem.
fn run_method(
    problem: &dense::Problem<'_>,
    system: &LinearSystem,
    options: &SimulationOptions,
    x0: &[f64],
    steps: usize,
    out: &mut Response,
) -> Result<(), ResponseError> {
    let dt = options.dt;
    match options.method {
        Method::Exact => exact::run(problem, out, x0, dt, steps),
        Method::Rk4 => integrators::rk4(problem, out, system, x0, dt, steps),
        Method::Dopri5 => integrators::dopri5(
            problem,
            out,
            x0,
            dt,
            steps,
            (options.rtol, options.atol),
            &[],
        ),
        Method::Newmark => integrators::newmark(problem, out, system, x0, dt, steps),
    }
}

/// What [`simulate_blocks`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockRun {
    /// Samples handed on, the shared first sample of each later block counted once.
    pub samples: usize,
    /// Right-hand-side evaluations (rk4, dopri5) or steps (exact, newmark).
    pub evaluations: usize,
}

/// As [`simulate`], but handing the samples to `each` in blocks of `block` intervals
/// (`block` + 1 samples, the last block shorter) instead of keeping them: memory stays that of
/// one block whatever the duration, so no [`MEMORY_BUDGET_BYTES`] applies (but
/// [`MAX_STREAMED_SAMPLES`] does). Every block after
/// the first begins with the previous block's last sample (the state a block's integrals
/// start from); each block is checked finite before it is handed on, its knots are those up
/// to its end, and q'' is available on it as on a whole response. An error from `each` stops
/// the run and is returned.
///
/// # Errors
/// As [`simulate`], [`ResponseError::TooManySamples`] beyond [`MAX_STREAMED_SAMPLES`], and
/// whatever `each` returns.
pub fn simulate_blocks(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
    block: usize,
    each: &mut dyn FnMut(&Response) -> Result<(), ResponseError>,
) -> Result<BlockRun, ResponseError> {
    let (x0, steps) = check_steps(system, road, options, false)?;
    let mut problem = dense::Problem::new(system, road).with_breakpoints(steps as f64 * options.dt);
    let mut delivered = 0;
    let mut counting = |r: &Response| {
        delivered += r.len() - usize::from(delivered > 0);
        each(r)
    };
    problem.sink = Some(std::cell::RefCell::new(dense::Sink {
        block: block.max(1),
        each: &mut counting,
    }));
    let mut out = Response::default();
    run_method(&problem, system, options, &x0, steps, &mut out)?;
    let evaluations = out.evaluations;
    drop(problem);
    Ok(BlockRun {
        samples: delivered,
        evaluations,
    })
}

/// Fixed-step methods (rk4, newmark) must take at least this many steps during a slew, or they
/// would step over its motion.
pub const MIN_STEPS_PER_SLEW: f64 = 20.0;

/// Simulates `system` while its tower slews (see the `slewing` equations in the crate docs):
/// rk4, dopri5 (which steps onto the slew's start and end, where the motion's jerk jumps) and
/// newmark integrate the time-varying system; initial conditions are relative to the static
/// equilibrium, which the slew does not move. q'' of every sample comes from the time-varying
/// equations.
///
/// # Errors
/// As [`simulate`], [`ResponseError::ExactWhileSlewing`] for [`Method::Exact`] (the
/// matrix exponential needs constant coefficients), and [`ResponseError::SlewNotResolved`]
/// when a fixed step (rk4, newmark) is longer than the slew's duration over
/// [`MIN_STEPS_PER_SLEW`]. The rk4 stability check uses the frozen
/// systems at the slew's start and end angles.
pub fn simulate_slewing(
    system: &LinearSystem,
    slewing: &Slewing<'_>,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<Response, ResponseError> {
    if options.method == Method::Exact {
        return Err(ResponseError::ExactWhileSlewing);
    }
    let (x0, steps) = check(system, road, options)?;
    let [start, end] = slewing.slew.breakpoints();
    if options.method != Method::Dopri5 && options.dt > (end - start) / MIN_STEPS_PER_SLEW {
        return Err(ResponseError::SlewNotResolved {
            method: options.method.as_str(),
            dt: options.dt,
            slew: end - start,
            steps: MIN_STEPS_PER_SLEW,
        });
    }
    let mut problem = dense::Problem::new(system, road).with_breakpoints(steps as f64 * options.dt);
    problem.turning = Some(slewing::Ltv::new(system, *slewing));
    let mut out = Response::default();
    let dt = options.dt;
    match options.method {
        Method::Rk4 => {
            for t in slewing.slew.breakpoints() {
                let state = slewing.state(t);
                let mass = slewing
                    .tower
                    .mass_at_rest(state.azimuth[0], state.elevation[0]);
                let frozen = system
                    .with_mass(mass)
                    .map_err(|_| ResponseError::NonFinite { t })?;
                integrators::check_rk4_step(&frozen, dt)?;
            }
            integrators::rk4_unchecked(&problem, &mut out, &x0, dt, steps)?;
        }
        Method::Dopri5 => {
            let breakpoints = slewing.slew.breakpoints();
            integrators::dopri5(
                &problem,
                &mut out,
                &x0,
                dt,
                steps,
                (options.rtol, options.atol),
                &breakpoints,
            )?;
        }
        Method::Newmark | Method::Exact => {
            let ltv = problem
                .turning
                .as_ref()
                .ok_or(ResponseError::ExactWhileSlewing)?;
            slewing::newmark(&problem, ltv, &mut out, &x0, dt, steps)?;
        }
    }
    out.slewing = problem.turning.as_ref().map(slewing::Ltv::equations);
    Ok(out)
}

/// The checks every run makes: positive duration and step (and tolerances for dopri5), the
/// road's input count, the initial conditions and a duration that is a whole number of steps.
/// Returns the initial state and the number of steps.
fn check(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<(Vec<f64>, usize), ResponseError> {
    check_steps(system, road, options, true)
}

/// [`check`], with the memory budget applied or not (a streamed run keeps one block).
fn check_steps(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
    budget: bool,
) -> Result<(Vec<f64>, usize), ResponseError> {
    for (key, value) in [("duration", options.duration), ("dt", options.dt)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(ResponseError::NotPositive { key, value });
        }
    }
    if options.method == Method::Dopri5 {
        for (key, value) in [("rtol", options.rtol), ("atol", options.atol)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ResponseError::NotPositive { key, value });
            }
        }
    }
    let n = system.dof();
    let inputs = system.road_displacement_input().ncols();
    if road.suspensions() != inputs {
        return Err(ResponseError::InputCount {
            expected: inputs,
            got: road.suspensions(),
        });
    }
    let initial = |key: &'static str, v: &[f64]| {
        if v.is_empty() {
            Ok(vec![0.0; n])
        } else if v.len() == n && v.iter().all(|x| x.is_finite()) {
            Ok(v.to_vec())
        } else {
            Err(ResponseError::BadInitialCondition {
                key,
                expected: n,
                got: v.to_vec(),
            })
        }
    };
    let q0 = initial("initial", &options.initial)?;
    let v0 = initial("initial_velocity", &options.initial_velocity)?;
    let x0: Vec<f64> = q0.into_iter().chain(v0).collect();
    // Samples at k Δt, k = 0..=steps, the last one at the duration itself.
    let ratio = options.duration / options.dt;
    let steps = ratio.round();
    // t, q, q', q'' and, for a road that moves, u and u' of every sample.
    let per_sample = 8.0 * (1 + 3 * n + 2 * inputs) as f64;
    let bytes = (steps + 1.0) * per_sample;
    // Streamed, a run keeps one block, but what it hands on must still end somewhere sane:
    // at most MAX_STREAMED_SAMPLES (a typo such as --duration 1e9 would fill a disk).
    let limit = if budget {
        MEMORY_BUDGET_BYTES
    } else {
        per_sample * MAX_STREAMED_SAMPLES
    };
    if bytes.is_nan() || bytes > limit {
        return Err(ResponseError::TooManySamples {
            samples: steps + 1.0,
            bytes,
            budget: limit,
        });
    }
    if steps < 1.0 || (steps - ratio).abs() > 1e-9 * ratio.max(1.0) {
        return Err(ResponseError::NotMultiple {
            duration: options.duration,
            dt: options.dt,
        });
    }
    // A measured profile must cover the ground the run reads: no silent extrapolation.
    road.covers(0.0, steps * options.dt)?;
    Ok((x0, steps as usize))
}

/// The most samples a streamed run ([`simulate_blocks`]) hands on, 10⁸ (10 s at 0.1 µs; as
/// CSV some 50 GB): beyond, [`ResponseError::TooManySamples`] before the run starts.
pub const MAX_STREAMED_SAMPLES: f64 = 1e8;

/// The memory a run's samples may take \[bytes\], 4 GiB: a run that would need more is
/// refused before anything is allocated ([`ResponseError::TooManySamples`]). 10 s at 1 µs
/// output (10⁷ samples) of the 12-DOF tower model takes 3.9 GB and fits.
pub const MEMORY_BUDGET_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Below this many steps per period of the stiffest undamped mode, Newmark's period error
/// (≈ (ω Δt)²/12, 3 % here) and its damping of that mode change the answer noticeably: the CLI
/// warns. (A 20 Hz mode at Δt = 10 ms, 5 steps per period, comes out 13 % slow.)
pub const NEWMARK_MIN_STEPS_PER_PERIOD: f64 = 10.0;

/// The stiffest undamped mode's ω_max \[rad/s\] (√ of the largest eigenvalue of
/// L⁻¹ K L⁻ᵀ) and how many steps of `dt` fit in its period 2π/ω_max.
#[must_use]
pub fn steps_per_period(system: &LinearSystem, dt: f64) -> (f64, f64) {
    let l = system.mass_cholesky_factor();
    let reduced = l
        .solve_lower_triangular(system.stiffness())
        .and_then(|y| l.solve_lower_triangular(&y.transpose()))
        .map(|r| (&r + r.transpose()) * 0.5);
    let omega = reduced.map_or(f64::NAN, |r| {
        nalgebra::SymmetricEigen::new(r)
            .eigenvalues
            .max()
            .max(0.0)
            .sqrt()
    });
    (std::f64::consts::TAU / (omega * dt), omega)
}

/// The 2n state x = (q, q') at sample k of a response, as a vector.
#[must_use]
pub fn state(response: &Response, k: usize) -> DVector<f64> {
    DVector::from_iterator(
        2 * response.dof,
        response.q(k).iter().chain(response.q_dot(k)).copied(),
    )
}
