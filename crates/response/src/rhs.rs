//! The one right-hand side the time integrators step: the trait [`RightHandSide`], which the
//! constant system and the slewing tower's time-varying system implement (rk4, dopri5 and
//! Newmark are written once over it and never ask which).

use nalgebra::DVector;

use crate::error::ResponseError;

/// The road's inputs at one time as the equations read them: u (one displacement per
/// suspension \[m\]) and u' \[m/s\], or `None` for a road that never moves (u = u' = 0 at all
/// times: an implementation may skip its input terms, or take zeros where its arithmetic needs
/// them).
pub type RoadInputs<'a> = Option<(&'a [f64], &'a [f64])>;

/// The equations of motion of a model relative to its static equilibrium, as the time
/// integrators use them:
///
/// `M(t) q'' = f(t, q, q', u, u')`, with the state x = (q, q') and `x' = (q', M(t)⁻¹ f)`,
///
/// u, u' the road's inputs ([`roverdyn_excitation::RoadInput`]). For the platform at rest
/// (frozen tower angles) f = −K q − C q' + B_u u + B_v u' with constant matrices; for a
/// slewing tower M, the damping and the stiffness depend on t and f gains the drives' load
/// (docs/conventions.md, "Turning tower"). A driving manoeuvre or a unilateral contact is a
/// further implementation: the integrators, their breakpoint handling, the dense output and
/// the recording of samples stay as they are.
///
/// What the integrators need:
/// - **Explicit stages** (rk4, dopri5): [`prepare`](Self::prepare) at a time t with the road's
///   inputs there, then [`derivative`](Self::derivative) for one or more states at that t. An
///   implementation may keep what depends on t alone (its matrices, its load) between the two
///   and reuse it while t's dependence does not change.
/// - **Dense output** (dopri5's samples between its steps): nothing more. Hairer's continuous
///   extension interpolates the state from the stage derivatives of the step, so those must be
///   the exact right-hand side at each stage's time, smooth in t between breakpoints.
/// - **Breakpoints**: the road's (where u or u' is not smooth) come from the road — every
///   integrator steps onto them, restarts with the inputs' right-hand limit there and records a
///   [`crate::Knot`]. Times where the equations' own coefficients are not smooth come from
///   [`breakpoints`](Self::breakpoints): dopri5 lands on them (no step's error estimate spans
///   one); the fixed-step methods split their step there (without restarting: the
///   coefficients are continuous, only a higher derivative jumps), and whoever runs those must
///   make their step resolve the change between them (see [`crate::MIN_STEPS_PER_SLEW`]).
/// - **Implicit steps** (Newmark): [`acceleration`](Self::acceleration) at the start and after
///   each road breakpoint, and [`implicit_acceleration`](Self::implicit_acceleration) for each
///   step's implicit equation.
/// - **Recorded samples**: q'' of a sample ([`crate::Response::q_ddot`]) is the lower half of
///   the derivative at the sample's time, state and inputs, computed on first use.
pub trait RightHandSide {
    /// Degrees of freedom n: x is 2n long.
    fn dof(&self) -> usize;

    /// The times \[s\] where the equations' coefficients are not smooth (a slew's start and
    /// end, where its jerk jumps), ascending. Default: none.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The rate of work \[W\] of whatever drives the equations' time dependence (a slewing
    /// tower's drives), at the state `x` and the time of the last [`prepare`](Self::prepare):
    /// for the turning tower `x'ᵀ r − ½ x'ᵀ Ṁ x' − x'ᵀ (Ṅ − P) x` with
    /// r = (b − ȧ) − (Ṅ − P) q_st (see [`crate::energy_slewing`]), so that the energy E =
    /// ½ x'ᵀ M(t) x' + V changes by it besides the dissipation and the road's work. Default:
    /// zero (constant coefficients do no work).
    fn drive_power(&self, _x: &[f64]) -> f64 {
        0.0
    }

    /// Number of switching functions: the surfaces where a non-linear element changes what
    /// it does (a contact lost or made, a stop engaged or freed; docs/conventions.md,
    /// "Contact and travel limits"). Default: none (smooth equations, no events). Between
    /// events the equations are those of the current *mode* and smooth: the integrators
    /// locate every event their checks along a step see and step onto it, never across (an
    /// excursion past a surface between two checks of one step, a grazing touch, is not
    /// seen).
    fn switching_functions(&self) -> usize {
        0
    }

    /// The switching functions at the state `x` and the road's inputs `road` (`None`: zero)
    /// into `out`, oriented so that each is ≥ 0 while the current mode holds: the first time
    /// one turns negative along a step is an event.
    fn switching(&self, _x: &[f64], _road: RoadInputs<'_>, _out: &mut [f64]) {}

    /// Whether a switching function now reads inputs the dynamics does not (a wheel in the
    /// air still meets the road again): the error control cannot see them, so dopri5 then
    /// takes no step longer than the output interval or than the road resolves. Default:
    /// false.
    fn blind_to_switching(&self) -> bool {
        false
    }

    /// Crosses switching function `j`: the mode changes to the one on its other side.
    fn switch(&mut self, _j: usize) {}

    /// Sets the mode from the state `x` (at the last prepared time and inputs): where each
    /// element is at the run's start.
    fn start_modes(&mut self, _x: &[f64]) {}

    /// What the non-linear elements add to the energy account's rates at the state `x` and
    /// the last prepared time and inputs, beyond the linear elements' formulas (Σ c δ'² and
    /// −Σ (k δ + c δ') u'): \[dissipation, road power\] \[W\]. Default: nothing.
    fn nonlinear_rates(&self, _x: &[f64]) -> [f64; 2] {
        [0.0, 0.0]
    }

    /// Evaluates what depends on t alone — the coefficients at t and the load of the road's
    /// inputs `road` (`None`: zero inputs, whatever was prepared before) — for the
    /// [`derivative`](Self::derivative)s that follow.
    fn prepare(&mut self, t: f64, road: RoadInputs<'_>);

    /// x' = (q', q'') for the state `x` (2n long) into `out` (2n long), at the time of the last
    /// [`prepare`](Self::prepare). Where the equations cannot be evaluated (a mass matrix
    /// that does not factor) the values are NaN: the integrators then stop with
    /// [`ResponseError::NonFinite`].
    fn derivative(&self, x: &[f64], out: &mut [f64]);

    /// q'' at time t for q, q' and the road's inputs there: the acceleration an implicit
    /// method starts from, and restarts from after a road breakpoint (the inputs jump).
    /// Default: [`prepare`](Self::prepare) and the lower half of
    /// [`derivative`](Self::derivative).
    ///
    /// # Errors
    /// Whatever keeps the equations from being solved for q'' (a mass matrix that does not
    /// factor).
    fn acceleration(
        &mut self,
        t: f64,
        road: RoadInputs<'_>,
        q: &DVector<f64>,
        q_dot: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        let n = self.dof();
        let x: Vec<f64> = q.iter().chain(q_dot.iter()).copied().collect();
        let mut rate = vec![0.0; 2 * n];
        self.prepare(t, road);
        self.derivative(&x, &mut rate);
        Ok(DVector::from_column_slice(&rate[n..]))
    }

    /// The acceleration a at the end t of an implicit step that satisfies the equations of
    /// motion there, the step's q and q' being affine in it ([`ImplicitStep`]): for equations
    /// linear in q, q' the solution of
    /// `(M + γh D + βh² S) a = r(t) − D ṽ − S q̃` (D, S the damping and stiffness at t);
    /// a nonlinear implementation iterates.
    ///
    /// # Errors
    /// [`ResponseError::NonFinite`] or [`ResponseError::NotPositive`] when the step's matrix
    /// does not factor.
    fn implicit_acceleration(
        &mut self,
        t: f64,
        road: RoadInputs<'_>,
        step: ImplicitStep<'_>,
    ) -> Result<DVector<f64>, ResponseError>;
}

/// One implicit step of a Newmark-type method of length h: the step's end values are affine in
/// the unknown acceleration a there, `q = q̃ + β h² a`, `q' = ṽ + γ h a`, with the predictors
/// q̃, ṽ from the step's start.
#[derive(Debug, Clone, Copy)]
pub struct ImplicitStep<'a> {
    /// The step's length h \[s\].
    pub h: f64,
    /// β (¼ for the average-acceleration method).
    pub beta: f64,
    /// γ (½ for the average-acceleration method).
    pub gamma: f64,
    /// q̃, the displacement predictor.
    pub q: &'a DVector<f64>,
    /// ṽ, the velocity predictor.
    pub q_dot: &'a DVector<f64>,
}
