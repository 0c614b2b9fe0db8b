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
//! rk4, dopri5 and newmark are written once over one right-hand side, [`RightHandSide`]
//! (M(t) q'' = f(t, q, q', u, u')): the constant system above ([`simulate`]) and the slewing
//! tower's time-varying system ([`simulate_slewing`]) implement it. The equations' own
//! breakpoints (a slew's start and end) are honoured too: dopri5 lands on them, the fixed-step
//! methods split their step there. A slew shorter than [`shortest_slew`] is refused.
//!
//! A driving manoeuvre ([`SimulationOptions::drive`], a [`Drive`]) loads the equations with
//! `Q(t) = a_x(t) Q_x + a_z(t) Q_z`, its frame accelerations taken as two more inputs after the
//! road's in every method (the exact method only where they are piecewise linear in time); the
//! road is then read along the same path ([`roverdyn_excitation::MovingRoad::along`]).
//!
//! [`energy`] gives the energy account (kinetic + elastic, dissipated, work of the road) from a
//! response's samples; a slewing run takes its integrals — with the drives' work — along the
//! integrator's own steps instead ([`simulate_slewing_with_energy`], read by
//! [`energy_slewing`]), so that a slew between two samples is counted; and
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

// The modules depend on each other one way only (A ← B: B uses A), error below them all:
//   rhs (the right-hand-side trait) ← constant, slewing (its implementations)
//   ← samples (Response; q'' from the equations) ← recorder ← problem (with grid, the
//   fixed-step pieces) ← integrators (generic over the trait), exact (the constant system);
//   samples, slewing ← accounting. frf stands apart.
mod accounting;
mod audit;
mod constant;
mod contact;
mod error;
mod events;
mod exact;
pub mod frf;
mod grid;
mod integrators;
mod problem;
mod recorder;
mod rhs;
mod samples;
mod slewing;

pub use accounting::{ElementOutputs, Energies, element_outputs, energy, energy_slewing};
pub use contact::{ContactElement, Contacts};
pub use error::ResponseError;
pub use rhs::{ImplicitStep, RightHandSide, RoadInputs};
pub use samples::{Knot, Response};
pub use slewing::Slewing;

use std::cell::RefCell;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use roverdyn_excitation::{Manoeuvre, RoadInput};
use roverdyn_kinematics::Layout;
use roverdyn_lagrange::ManoeuvreLoads;
use roverdyn_linear::LinearSystem;

use accounting::ElementAudit;
use audit::{Audit, NoAudit};
use constant::ConstantSystem;
use contact::{ContactSystem, ContactTerms};
use problem::Problem;
use recorder::Sink;
use slewing::SlewingSystem;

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
    /// A driving manoeuvre's loads (`None`: the frame does not accelerate). The road must be
    /// read along the same path ([`roverdyn_excitation::MovingRoad::along`]).
    pub drive: Option<Drive>,
    /// The model's non-linear elements ([`Contacts::of`]: unilateral road contacts, travel
    /// limits; `None` or empty: the linear system). With any, the run is piecewise linear:
    /// rk4, dopri5 and newmark locate every event (a contact lost or made, a stop engaged or
    /// freed) and step onto it; the exact method is refused ([`ResponseError::ExactContact`]).
    pub contacts: Option<Contacts>,
}

/// A driving manoeuvre as the equations take it (docs/conventions.md, "Fundamental
/// motion"): the frame accelerations a_x(t), a_z(t) of `manoeuvre` load the model with
/// `Q(t) = a_x Q_x + a_z Q_z` (`loads`, from [`roverdyn_lagrange::manoeuvre_loads`]), M, C and
/// K unchanged. The solvers take a_x and a_z as two more inputs after the road's (first-order
/// hold in the exact method, which is therefore offered only where they are piecewise linear
/// in time: [`Manoeuvre::loads_piecewise_linear`]), with the manoeuvre's knots as breakpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// The speed and curvature profiles.
    pub manoeuvre: Manoeuvre,
    /// The generalized forces per unit a_x and a_z.
    pub loads: ManoeuvreLoads,
}

impl Drive {
    /// The loads per unit a_x and a_z as rows (n × 2, row-major).
    fn frame_loads(&self) -> Vec<f64> {
        let (x, z) = (&self.loads.per_a_x, &self.loads.per_a_z);
        x.iter().zip(z.iter()).flat_map(|(a, b)| [*a, *b]).collect()
    }

    /// `system` with the loads as two more input columns: B_u = \[B_u Q_x Q_z\], B_v gains
    /// two zero columns.
    fn augment(&self, system: &LinearSystem) -> Result<LinearSystem, ResponseError> {
        let n = system.dof();
        let (x, z) = (&self.loads.per_a_x, &self.loads.per_a_z);
        if (x.len(), z.len()) != (n, n) {
            return Err(ResponseError::ManoeuvreLoads {
                reason: format!(
                    "{} and {} loads per unit acceleration for {n} coordinates",
                    x.len(),
                    z.len()
                ),
            });
        }
        let widen = |m: &DMatrix<f64>, extra: [&DVector<f64>; 2]| {
            let mut out = m.clone().resize_horizontally(m.ncols() + 2, 0.0);
            for (c, column) in extra.iter().enumerate() {
                out.set_column(m.ncols() + c, column);
            }
            out
        };
        let zero = DVector::zeros(n);
        LinearSystem::new(
            system.mass().clone(),
            system.damping().clone(),
            system.stiffness().clone(),
            widen(system.road_displacement_input(), [x, z]),
            widen(system.road_velocity_input(), [&zero, &zero]),
            system.gravity_load().clone(),
        )
        .map_err(|e| ResponseError::ManoeuvreLoads {
            reason: e.to_string(),
        })
    }
}

/// A drive's loads as rows (empty without one).
fn frame_loads(options: &SimulationOptions) -> Vec<f64> {
    options
        .drive
        .as_ref()
        .map_or_else(Vec::new, Drive::frame_loads)
}

/// The system and manoeuvre a run integrates: `system` itself without a drive, else the
/// system with the drive's loads as two more inputs.
fn driven<'s, 'o>(
    system: &'s LinearSystem,
    options: &'o SimulationOptions,
    widened: &'s mut Option<LinearSystem>,
) -> Result<(&'s LinearSystem, Option<&'o Manoeuvre>, Vec<f64>), ResponseError> {
    let Some(drive) = &options.drive else {
        return Ok((system, None, Vec::new()));
    };
    if options.method == Method::Exact && !drive.manoeuvre.loads_piecewise_linear() {
        return Err(ResponseError::ExactManoeuvre);
    }
    let augmented = widened.insert(drive.augment(system)?);
    Ok((augmented, Some(&drive.manoeuvre), drive.frame_loads()))
}

impl SimulationOptions {
    /// Whether an energy account of a run with these options must be taken along the
    /// integrator's steps ([`simulate_with_energy`]): under a manoeuvre (its knots may fall
    /// between the samples) and with non-linear elements (their events do).
    #[must_use]
    pub fn needs_step_integrals(&self) -> bool {
        self.drive.is_some() || self.contacts.as_ref().is_some_and(|c| !c.is_empty())
    }

    /// The samples of a run, at k Δt for k = 0..=round(duration/Δt) (the last at the duration
    /// itself): round(duration/Δt) + 1, as a float (a typo's 1e15 stays countable); NaN for
    /// a duration or step that is not finite.
    #[must_use]
    pub fn samples(&self) -> f64 {
        (self.duration / self.dt).round() + 1.0
    }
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
            drive: None,
            contacts: None,
        }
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
/// [`ResponseError::StepTooSmall`] (dopri5), [`ResponseError::NonFinite`];
/// [`ResponseError::ExactManoeuvre`] for the exact method under a manoeuvre whose loads are
/// not piecewise linear in time.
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
    let mut widened = None;
    let (system, manoeuvre, frame_loads) = driven(system, options, &mut widened)?;
    let (x0, steps) = check(system, road, manoeuvre, options)?;
    let run = ConstantRun {
        system,
        road,
        manoeuvre,
        options,
        frame_loads: &frame_loads,
    };
    run.run(&x0, steps, NoAudit, None, response)
}

/// A run of the constant system (the platform at rest, frozen tower angles), after its
/// checks: the system with a manoeuvre's loads, the road, the manoeuvre and the options.
struct ConstantRun<'a, 'o> {
    system: &'o LinearSystem,
    road: &'a dyn RoadInput,
    manoeuvre: Option<&'a Manoeuvre>,
    options: &'o SimulationOptions,
    frame_loads: &'o [f64],
}

impl<'a> ConstantRun<'a, '_> {
    /// The options' method from `x0` over `steps` intervals with `audit` along the steps
    /// (none for the exact method), into `out` or block by block into `sink`; with
    /// non-linear elements, on the constant system with their forces.
    fn run<Q: Audit>(
        &self,
        x0: &[f64],
        steps: usize,
        audit: Q,
        sink: Option<Sink<'a>>,
        out: &mut Response,
    ) -> Result<(), ResponseError> {
        let (system, options) = (self.system, self.options);
        let t_end = steps as f64 * options.dt;
        let mut constant = ConstantSystem::new(system);
        out.set_equations(&constant, None, self.frame_loads);
        let contacts = options.contacts.as_ref().filter(|c| !c.is_empty());
        if let Some(contacts) = contacts {
            if options.method == Method::Exact {
                return Err(ResponseError::ExactContact);
            }
            let (dof, inputs) = contacts.sizes();
            if (dof, inputs) != (system.dof(), self.road.suspensions()) {
                return Err(ResponseError::Mismatch {
                    what: "the contacts",
                    expected_dof: dof,
                    expected_inputs: inputs,
                    dof: system.dof(),
                    inputs: self.road.suspensions(),
                });
            }
            let terms = Arc::new(ContactTerms::new(&mut constant, contacts));
            out.contacts = Some(Arc::clone(&terms));
            let equations = ContactSystem::new(constant, terms);
            let mut problem = Problem::audited(equations, self.road, self.manoeuvre, t_end, audit);
            problem.sink = sink.map(RefCell::new);
            // rk4's step must be stable with every stop engaged.
            if options.method == Method::Rk4 {
                let stiffest = contacts
                    .stiffest(system)
                    .map_err(|_| ResponseError::Rk4Overflow { dt: options.dt })?;
                return run_method(&mut problem, &stiffest, options, x0, steps, out);
            }
            return run_method(&mut problem, system, options, x0, steps, out);
        }
        if options.method == Method::Exact {
            let mut problem = Problem::new(constant, self.road, self.manoeuvre, t_end);
            problem.sink = sink.map(RefCell::new);
            return exact::run(&mut problem, out, x0, options.dt, steps);
        }
        let mut problem = Problem::audited(constant, self.road, self.manoeuvre, t_end, audit);
        problem.sink = sink.map(RefCell::new);
        run_method(&mut problem, system, options, x0, steps, out)
    }
}

/// rk4 (after its stability check on `system`), dopri5 or newmark on `problem`.
fn run_method<E: RightHandSide, Q: Audit>(
    problem: &mut Problem<'_, E, Q>,
    system: &LinearSystem,
    options: &SimulationOptions,
    x0: &[f64],
    steps: usize,
    out: &mut Response,
) -> Result<(), ResponseError> {
    let dt = options.dt;
    match options.method {
        Method::Rk4 => {
            integrators::check_rk4_step(system, dt)?;
            integrators::rk4(problem, out, x0, dt, steps)
        }
        Method::Dopri5 => {
            integrators::dopri5(problem, out, x0, dt, steps, (options.rtol, options.atol))
        }
        // (The exact method is the constant system's own: never here.)
        Method::Newmark | Method::Exact => integrators::newmark(problem, out, x0, dt, steps),
    }
}

/// As [`simulate`], with the energy account of `layout`'s elements (and a manoeuvre's work)
/// taken along the integrator's own steps, as [`simulate_slewing_with_energy`] does, so that
/// [`energy`] integrates what happens between two samples (a speed profile with knots every
/// few samples) instead of the samples: rk4, dopri5 and newmark; the exact method keeps its
/// samples' account (its steps are the output intervals, split at the knots).
///
/// # Errors
/// As [`simulate`], and [`ResponseError::Mismatch`] if `layout` is not the system's.
pub fn simulate_with_energy(
    system: &LinearSystem,
    layout: &Layout,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<Response, ResponseError> {
    layout_fits(system, layout)?;
    let mut out = Response::default();
    let audit = ElementAudit::new(layout, frame_loads(options));
    run_audited(system, road, options, audit, None, &mut out)?;
    Ok(out)
}

/// As [`simulate_blocks`], with the energy integrals of [`simulate_with_energy`] in every
/// block (from t = 0).
///
/// # Errors
/// As [`simulate_with_energy`], and whatever `each` returns.
pub fn simulate_blocks_with_energy(
    system: &LinearSystem,
    layout: &Layout,
    road: &dyn RoadInput,
    options: &SimulationOptions,
    block: usize,
    each: &mut dyn FnMut(&Response) -> Result<(), ResponseError>,
) -> Result<BlockRun, ResponseError> {
    layout_fits(system, layout)?;
    let mut delivered = 0;
    let mut counting = |r: &Response| {
        delivered += r.len() - usize::from(delivered > 0);
        each(r)
    };
    let sink = Sink {
        block: block.max(1),
        each: &mut counting,
    };
    let mut out = Response::default();
    let audit = ElementAudit::new(layout, frame_loads(options));
    run_audited(system, road, options, audit, Some(sink), &mut out)?;
    Ok(BlockRun {
        samples: delivered,
        evaluations: out.evaluations,
    })
}

/// The constant system's run with `audit` along the steps (none for the exact method), into
/// `out` or block by block into `sink`.
fn run_audited<'a, Q: Audit>(
    system: &LinearSystem,
    road: &'a dyn RoadInput,
    options: &'a SimulationOptions,
    audit: Q,
    sink: Option<Sink<'a>>,
    out: &mut Response,
) -> Result<(), ResponseError> {
    let mut widened = None;
    let (system, manoeuvre, frame_loads) = driven(system, options, &mut widened)?;
    let (x0, steps) = check_steps(system, road, manoeuvre, options, sink.is_none())?;
    let run = ConstantRun {
        system,
        road,
        manoeuvre,
        options,
        frame_loads: &frame_loads,
    };
    run.run(&x0, steps, audit, sink, out)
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
    let mut widened = None;
    let (system, manoeuvre, frame_loads) = driven(system, options, &mut widened)?;
    let (x0, steps) = check_steps(system, road, manoeuvre, options, false)?;
    let mut delivered = 0;
    let mut counting = |r: &Response| {
        delivered += r.len() - usize::from(delivered > 0);
        each(r)
    };
    let sink = Sink {
        block: block.max(1),
        each: &mut counting,
    };
    let mut out = Response::default();
    let run = ConstantRun {
        system,
        road,
        manoeuvre,
        options,
        frame_loads: &frame_loads,
    };
    run.run(&x0, steps, NoAudit, Some(sink), &mut out)?;
    Ok(BlockRun {
        samples: delivered,
        evaluations: out.evaluations,
    })
}

/// Fixed-step methods (rk4, newmark) must take at least this many steps during a slew, or they
/// would step over its motion.
pub const MIN_STEPS_PER_SLEW: f64 = 20.0;

/// Simulates `system` while its tower slews (see the `slewing` equations in the crate docs):
/// rk4, dopri5 (which steps onto the slew's start and end, where the motion's jerk jumps) and
/// newmark (which, like rk4, splits its step there) integrate the time-varying system; initial
/// conditions are relative to the static equilibrium, which the slew does not move. q'' of
/// every sample comes from the time-varying equations. The response carries no energy
/// account: see [`simulate_slewing_with_energy`].
///
/// # Errors
/// As [`simulate`], [`ResponseError::ExactWhileSlewing`] for [`Method::Exact`] (the
/// matrix exponential needs constant coefficients), [`ResponseError::SlewNotResolved`]
/// when a fixed step (rk4, newmark) is longer than the slew's duration over
/// [`MIN_STEPS_PER_SLEW`], and [`ResponseError::SlewTooShort`] for a slew shorter than
/// [`shortest_slew`]. The rk4 stability check uses the frozen systems at the slew's start and
/// end angles.
pub fn simulate_slewing(
    system: &LinearSystem,
    slewing: &Slewing<'_>,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<Response, ResponseError> {
    let mut out = Response::default();
    run_slewing(system, slewing, road, options, NoAudit, None, &mut out)?;
    Ok(out)
}

/// As [`simulate_slewing`], with the energy account of `layout`'s elements taken along the
/// integrator's own steps (for [`energy_slewing`]): the rates of the dissipation, of the
/// road's work and of the drives' work are evaluated at every stage of every accepted step
/// and integrated with the method's weights (dopri5's 5th-order ones and its dense output at
/// the samples, RK4's, Newmark's trapezoid), so that a slew over between two samples is
/// counted in full.
///
/// # Errors
/// As [`simulate_slewing`], and [`ResponseError::Mismatch`] if `layout` is not the system's.
pub fn simulate_slewing_with_energy(
    system: &LinearSystem,
    layout: &Layout,
    slewing: &Slewing<'_>,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<Response, ResponseError> {
    layout_fits(system, layout)?;
    let mut out = Response::default();
    let audit = ElementAudit::new(layout, frame_loads(options));
    run_slewing(system, slewing, road, options, audit, None, &mut out)?;
    Ok(out)
}

/// As [`simulate_slewing`] (or [`simulate_slewing_with_energy`] when `layout` is given),
/// handing the samples on block by block as [`simulate_blocks`] does: memory stays that of
/// one block. With a layout each block carries the energy integrals from t = 0
/// ([`energy_slewing`] of the block).
///
/// # Errors
/// As [`simulate_slewing_with_energy`], [`ResponseError::TooManySamples`] beyond
/// [`MAX_STREAMED_SAMPLES`], and whatever `each` returns.
pub fn simulate_slewing_blocks(
    system: &LinearSystem,
    slewing: &Slewing<'_>,
    road: &dyn RoadInput,
    options: &SimulationOptions,
    layout: Option<&Layout>,
    block: usize,
    each: &mut dyn FnMut(&Response) -> Result<(), ResponseError>,
) -> Result<BlockRun, ResponseError> {
    let mut delivered = 0;
    let mut counting = |r: &Response| {
        delivered += r.len() - usize::from(delivered > 0);
        each(r)
    };
    let sink = Sink {
        block: block.max(1),
        each: &mut counting,
    };
    let mut out = Response::default();
    match layout {
        Some(layout) => {
            layout_fits(system, layout)?;
            let audit = ElementAudit::new(layout, frame_loads(options));
            run_slewing(system, slewing, road, options, audit, Some(sink), &mut out)?;
        }
        None => run_slewing(
            system,
            slewing,
            road,
            options,
            NoAudit,
            Some(sink),
            &mut out,
        )?,
    }
    Ok(BlockRun {
        samples: delivered,
        evaluations: out.evaluations,
    })
}

/// [`ResponseError::Mismatch`] unless `layout` has the system's coordinates and inputs.
fn layout_fits(system: &LinearSystem, layout: &Layout) -> Result<(), ResponseError> {
    let inputs = system.road_displacement_input().ncols();
    if (layout.dof(), layout.inputs()) == (system.dof(), inputs) {
        return Ok(());
    }
    Err(ResponseError::Mismatch {
        what: "the layout",
        expected_dof: layout.dof(),
        expected_inputs: layout.inputs(),
        dof: system.dof(),
        inputs,
    })
}

/// The slewing run behind [`simulate_slewing`] and its variants: the checks, then the method
/// on the time-varying system with `audit` along its steps, into `out` or block by block into
/// `sink`.
fn run_slewing<'a, Q: Audit>(
    system: &LinearSystem,
    slewing: &Slewing<'_>,
    road: &'a dyn RoadInput,
    options: &'a SimulationOptions,
    audit: Q,
    sink: Option<Sink<'a>>,
    out: &mut Response,
) -> Result<(), ResponseError> {
    if options.method == Method::Exact {
        return Err(ResponseError::ExactWhileSlewing);
    }
    let contacts = options.contacts.as_ref().filter(|c| !c.is_empty());
    let mut widened = None;
    let (system, manoeuvre, frame_loads) = driven(system, options, &mut widened)?;
    let (x0, steps) = check_steps(system, road, manoeuvre, options, sink.is_none())?;
    let [start, end] = slewing.slew.breakpoints();
    let shortest = shortest_slew(start, options.dt);
    if slewing.slew.duration() < shortest {
        return Err(ResponseError::SlewTooShort {
            duration: slewing.slew.duration(),
            shortest,
        });
    }
    if options.method != Method::Dopri5 && options.dt > (end - start) / MIN_STEPS_PER_SLEW {
        return Err(ResponseError::SlewNotResolved {
            method: options.method.as_str(),
            dt: options.dt,
            slew: end - start,
            steps: MIN_STEPS_PER_SLEW,
        });
    }
    if options.method == Method::Rk4 {
        // Stable at the slew's start and end angles, with every stop engaged.
        for t in slewing.slew.breakpoints() {
            let state = slewing.state(t);
            let mass = slewing
                .tower
                .mass_at_rest(state.azimuth[0], state.elevation[0]);
            let frozen = system
                .with_mass(mass)
                .map_err(|_| ResponseError::NonFinite { t })?;
            let frozen = match contacts {
                Some(c) => c
                    .stiffest(&frozen)
                    .map_err(|_| ResponseError::Rk4Overflow { dt: options.dt })?,
                None => frozen,
            };
            integrators::check_rk4_step(&frozen, options.dt)?;
        }
    }
    let equations = SlewingSystem::new(system, *slewing);
    // q'' of the samples from the time-varying equations (the frozen system's matrices kept
    // beside them, as in every response).
    out.set_equations(
        &ConstantSystem::new(system),
        Some(equations.equations()),
        &frame_loads,
    );
    let t_end = steps as f64 * options.dt;
    if let Some(contacts) = contacts {
        let terms = Arc::new(ContactTerms::varying(contacts));
        out.contacts = Some(Arc::clone(&terms));
        let equations = ContactSystem::new(equations, terms);
        let mut problem = Problem::audited(equations, road, manoeuvre, t_end, audit);
        problem.sink = sink.map(RefCell::new);
        return run_slewing_method(&mut problem, options, &x0, steps, out);
    }
    let mut problem = Problem::audited(equations, road, manoeuvre, t_end, audit);
    problem.sink = sink.map(RefCell::new);
    run_slewing_method(&mut problem, options, &x0, steps, out)
}

/// The slewing run's method on `problem` (its checks made).
fn run_slewing_method<E: RightHandSide, Q: Audit>(
    problem: &mut Problem<'_, E, Q>,
    options: &SimulationOptions,
    x0: &[f64],
    steps: usize,
    out: &mut Response,
) -> Result<(), ResponseError> {
    let dt = options.dt;
    match options.method {
        Method::Exact => Err(ResponseError::ExactWhileSlewing),
        Method::Rk4 => integrators::rk4(problem, out, x0, dt, steps),
        Method::Dopri5 => {
            let tolerances = (options.rtol, options.atol);
            integrators::dopri5(problem, out, x0, dt, steps, tolerances)
        }
        Method::Newmark => integrators::newmark(problem, out, x0, dt, steps),
    }
}

/// The shortest slew \[s\] a run that starts it at `start` with output interval `dt`
/// resolves in double precision: [`SHORTEST_SLEW_RELATIVE`] × max(start, dt), 1 ns for a slew
/// from t = 0 at Δt = 1 ms.
///
/// Two resolutions end there. Near its start the run's times carry the rounding of t
/// (ulp(start) ≈ 2.2e-16 start), and the slew is τ = (t − start)/T: the stage times' rounding
/// perturbs the response by about 20 ulp(start)/T (measured on `examples/tower.toml`, a 90°
/// azimuth slew started at 0.5 s against the same slew from 0: 3.6e-10 at T = 1e-5 s,
/// 1.1e-9 at 1e-6 s, 1.9e-8 at 1e-7 s, and dopri5 gives up below 1e-9 s), so at the bound
/// some 4e-9, beside the default rtol of 1e-9. And dopri5's smallest step is 1e-14
/// max(Δt, t): the bound leaves room for 10⁸ of them in the slew. (The response of the
/// linear model to a slew much faster than its modes grows as 1/T — the centrifugal loads
/// J ψ'² act for a time T — so what the bound admits can be a large motion; the energy
/// account closes on it all the same, within 2e-9 of the drive work down to 1 ns.)
#[must_use]
pub fn shortest_slew(start: f64, dt: f64) -> f64 {
    SHORTEST_SLEW_RELATIVE * start.max(dt)
}

/// A slew must last at least this fraction of max(its start, Δt) ([`shortest_slew`],
/// [`ResponseError::SlewTooShort`]).
pub const SHORTEST_SLEW_RELATIVE: f64 = 1e-6;

/// The checks a run of `options` makes before its first step (positive duration and step,
/// tolerances for dopri5, the road's input count, the initial conditions, a whole number of
/// steps), without running it: for a caller that allocates for the run first.
///
/// # Errors
/// The run's own [`ResponseError`] for its settings (the memory budget aside).
pub fn check_run(
    system: &LinearSystem,
    road: &dyn RoadInput,
    options: &SimulationOptions,
) -> Result<(), ResponseError> {
    let mut widened = None;
    let (system, manoeuvre, _) = driven(system, options, &mut widened)?;
    check_steps(system, road, manoeuvre, options, false).map(|_| ())
}

/// The checks every run makes: positive duration and step (and tolerances for dopri5), the
/// road's input count, the initial conditions and a duration that is a whole number of steps.
/// Returns the initial state and the number of steps.
fn check(
    system: &LinearSystem,
    road: &dyn RoadInput,
    manoeuvre: Option<&Manoeuvre>,
    options: &SimulationOptions,
) -> Result<(Vec<f64>, usize), ResponseError> {
    check_steps(system, road, manoeuvre, options, true)
}

/// [`check`], with the memory budget applied or not (a streamed run keeps one block).
fn check_steps(
    system: &LinearSystem,
    road: &dyn RoadInput,
    manoeuvre: Option<&Manoeuvre>,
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
    // With a manoeuvre, the system's last two inputs are its frame accelerations.
    let frame = if manoeuvre.is_some() { 2 } else { 0 };
    if road.suspensions() + frame != inputs {
        return Err(ResponseError::InputCount {
            expected: inputs - frame,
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
    let steps = options.samples() - 1.0;
    // t, q, q', q'' and, for a road that moves, u and u' of every sample.
    let per_sample = 8.0 * (1 + 3 * n + 2 * inputs) as f64;
    let bytes = options.samples() * per_sample;
    // Streamed, a run keeps one block, but what it hands on must still end somewhere sane:
    // at most MAX_STREAMED_SAMPLES (a typo such as --duration 1e9 would fill a disk).
    let limit = if budget {
        MEMORY_BUDGET_BYTES
    } else {
        per_sample * MAX_STREAMED_SAMPLES
    };
    if bytes.is_nan() || bytes > limit {
        return Err(ResponseError::TooManySamples {
            samples: options.samples(),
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
        2 * response.dof(),
        response.q(k).iter().chain(response.q_dot(k)).copied(),
    )
}
