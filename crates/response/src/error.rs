//! Errors of the time-response and frequency-response solvers.

/// Why a response cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResponseError {
    /// A setting that must be finite and positive is not.
    #[error("`{key}` must be finite and > 0, got {value}", value = roverdyn_num::num(.value))]
    NotPositive {
        /// The setting.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// The implicit (Newmark) step's matrix M + γ h C + β h² K has no Cholesky factor at the
    /// step h: its entries overflow (a step so long that h² K is infinite) or cancel.
    #[error(
        "`dt` = {h} s: the implicit step's matrix M + gamma dt C + beta dt^2 K is not positive definite in double precision (its entries overflow); use a smaller `dt`", h = roverdyn_num::num(.h)
    )]
    ImplicitMatrix {
        /// The step \[s\].
        h: f64,
    },
    /// The exact method under a manoeuvre whose frame accelerations are not piecewise linear in
    /// time (a changing speed on a curved path): its first-order hold would not be exact.
    #[error(
        "`method` = exact needs loads piecewise linear in time: a straight path, or a constant speed on any curvature; this manoeuvre changes speed on a curved path (a_z = v^2 kappa(s)): use rk4, dopri5 or newmark"
    )]
    ExactManoeuvre,
    /// The exact method on a model with non-linear elements (a unilateral contact or a travel
    /// limit): the matrix exponential needs a linear system.
    #[error(
        "`method` = exact needs a linear system: this model has a unilateral contact or a travel limit; use dopri5, rk4 or newmark"
    )]
    ExactContact,
    /// rk4's stability check on the stiffest configuration (every stop engaged) whose
    /// eigenvalues overflow double precision.
    #[error(
        "`method` = rk4 with `dt` = {dt} s: the stiffest configuration (every stop engaged) has eigenvalues beyond double precision, so no step is stable; use dopri5 or newmark, or a smaller `stop_stiffness`", dt = roverdyn_num::num(.dt)
    )]
    Rk4Overflow {
        /// The step \[s\].
        dt: f64,
    },
    /// The non-linear elements switched so many times at one instant that the run could not
    /// advance (a contact chattering on its switching surface).
    #[error(
        "the contacts and stops switched {events} times at t = {t} s without the run advancing (an element chattering on its switching surface): use a smaller `dt`, or dopri5, or change the contact or travel settings", t = roverdyn_num::num(.t)
    )]
    Chattering {
        /// The time \[s\].
        t: f64,
        /// The switches counted.
        events: usize,
    },
    /// The duration is not a whole number of output intervals.
    #[error(
        "`duration` = {duration} s must be a whole multiple of `dt` = {dt} s (samples run from 0 to the duration)", duration = roverdyn_num::num(.duration), dt = roverdyn_num::num(.dt)
    )]
    NotMultiple {
        /// The duration.
        duration: f64,
        /// The output interval.
        dt: f64,
    },
    /// An initial condition is not finite or has the wrong length.
    #[error("`{key}` must hold {expected} finite values, got {got:?}")]
    BadInitialCondition {
        /// `initial` or `initial_velocity`.
        key: &'static str,
        /// Number of degrees of freedom.
        expected: usize,
        /// What was given.
        got: Vec<f64>,
    },
    /// The excitation drives another number of suspensions than the system has inputs.
    #[error("the excitation drives {got} suspensions, the system has {expected}")]
    InputCount {
        /// Inputs of the system.
        expected: usize,
        /// Suspensions of the excitation.
        got: usize,
    },
    /// A fixed-step explicit method would be unstable.
    #[error(
        "{method}: time step dt = {dt} s exceeds the stability limit {limit:.6e} s of the stiffest mode (|s| = {eigenvalue:.6} 1/s)", dt = roverdyn_num::num(.dt)
    )]
    StabilityLimit {
        /// The method.
        method: &'static str,
        /// The requested step.
        dt: f64,
        /// The largest stable step.
        limit: f64,
        /// Magnitude of the most restrictive eigenvalue.
        eigenvalue: f64,
    },
    /// The adaptive method's step fell below its minimum.
    #[error(
        "dopri5: step size fell to {step:e} s at t = {t} s; the tolerances rtol = {rtol:e}, atol = {atol:e} cannot be met", t = roverdyn_num::num(.t)
    )]
    StepTooSmall {
        /// Time of failure.
        t: f64,
        /// The step size.
        step: f64,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// dopri5 needed more steps than a run of this many samples may take (tolerances too tight
    /// for double precision, or an excitation faster than the output can follow).
    #[error(
        "dopri5 took more than {limit} steps by t = {t} s for {samples} output intervals: the tolerances rtol = {rtol:e}, atol = {atol:e} or the excitation ask for more work than a run may take; loosen them or use --method exact", t = roverdyn_num::num(.t)
    )]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The limit on steps.
        limit: usize,
        /// Output intervals of the run.
        samples: usize,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// A frequency sweep's settings are invalid.
    #[error(
        "frequency range must satisfy 0 < from < to and points >= 2, got from = {from}, to = {to}, points = {points}", from = roverdyn_num::num(.from), to = roverdyn_num::num(.to)
    )]
    BadFrequencyRange {
        /// Lowest frequency.
        from: f64,
        /// Highest frequency.
        to: f64,
        /// Number of points.
        points: usize,
    },
    /// A frequency sweep with more points than [`crate::frf::MAX_FREQUENCIES`].
    #[error("a frequency sweep takes at most {max} points, got {points}")]
    TooManyFrequencies {
        /// Points asked for.
        points: usize,
        /// The limit.
        max: usize,
    },
    /// Z(ω) = K − ω²M + iωC is singular (to rounding) at a frequency of the sweep.
    #[error("the dynamic stiffness K - omega^2 M + i omega C is singular at omega = {omega} rad/s", omega = roverdyn_num::num(.omega))]
    SingularImpedance {
        /// The frequency \[rad/s\].
        omega: f64,
    },
    /// A frequency so high that ‖K‖ + ω²‖M‖ + ω‖C‖ overflows: Z(ω) cannot be formed.
    #[error("omega = {omega} rad/s is beyond floating-point range for this model (omega^2 times the largest mass entry overflows); use a lower --to", omega = roverdyn_num::num(.omega))]
    FrequencyBeyondRange {
        /// The first such frequency of the sweep \[rad/s\].
        omega: f64,
    },
    /// A run whose samples would not fit the memory budget.
    #[error(
        "a run of duration / dt = {samples:.6e} samples would need {bytes:.3e} bytes, more than the {budget:.3e}-byte budget; use a larger dt or a shorter duration"
    )]
    TooManySamples {
        /// Samples asked for (duration / dt + 1).
        samples: f64,
        /// Bytes they would take.
        bytes: f64,
        /// [`crate::MEMORY_BUDGET_BYTES`].
        budget: f64,
    },
    /// The receiver of a streamed run ([`crate::simulate_blocks`]) failed (a full disk, a
    /// closed pipe); its message.
    #[error("{0}")]
    Sink(String),
    /// The layout or system given with a response is not the one it was computed for.
    #[error(
        "{what} has {expected_dof} coordinates and {expected_inputs} road inputs, the response {dof} and {inputs}"
    )]
    Mismatch {
        /// "the layout", "the system" or "the slewing tower".
        what: &'static str,
        /// Its coordinates.
        expected_dof: usize,
        /// Its road inputs.
        expected_inputs: usize,
        /// The response's coordinates.
        dof: usize,
        /// The response's road inputs.
        inputs: usize,
    },
    /// A manoeuvre's loads cannot enter the equations (their length is not the system's, or
    /// they are not finite: a height so large that m a h overflows).
    #[error("the manoeuvre's loads cannot enter the equations: {reason}")]
    ManoeuvreLoads {
        /// What is wrong, with the numbers.
        reason: String,
    },
    /// The excitation does not cover the run (a measured profile that ends too soon).
    #[error(transparent)]
    Road(#[from] roverdyn_excitation::ExcitationError),
    /// The solution became non-finite.
    #[error("the solution became non-finite at t = {t} s", t = roverdyn_num::num(.t))]
    NonFinite {
        /// Time.
        t: f64,
    },
    /// The exact method was asked for while the tower slews.
    #[error(
        "method `exact` cannot integrate a slewing tower (its matrix exponential needs constant coefficients); use rk4, dopri5 or newmark"
    )]
    ExactWhileSlewing,
    /// A fixed step too long to follow the slew's motion.
    #[error(
        "{method} with dt = {dt} s would step over the {slew} s slew: it needs dt <= slew duration / {steps}; use a smaller dt or dopri5", dt = roverdyn_num::num(.dt), slew = roverdyn_num::num(.slew), steps = roverdyn_num::num(.steps)
    )]
    SlewNotResolved {
        /// The method.
        method: &'static str,
        /// The step.
        dt: f64,
        /// The slew's duration.
        slew: f64,
        /// The fewest steps a slew needs.
        steps: f64,
    },
    /// A slew too short to be resolved in double precision ([`crate::shortest_slew`]).
    #[error(
        "`slew-duration` = {duration} s is shorter than {shortest} s, the shortest slew this run resolves in double precision (1e-6 x max(slew start, dt))", duration = roverdyn_num::num(.duration), shortest = roverdyn_num::num(.shortest)
    )]
    SlewTooShort {
        /// The slew's duration \[s\].
        duration: f64,
        /// The shortest \[s\].
        shortest: f64,
    },
    /// [`crate::energy_slewing`] of a response whose run did not take the energy integrals
    /// along its steps.
    #[error(
        "the run took no energy integrals along its steps: run a slew with simulate_slewing_with_energy (or simulate_slewing_blocks with the layout), a run with contacts or stops with simulate_with_energy (or simulate_blocks_with_energy)"
    )]
    NoStepIntegrals,
}
