//! The computed samples of a run ([`Response`], [`Knot`]) and their q'' from the equations of
//! motion behind them.

use std::sync::{Arc, OnceLock};

use crate::constant::ConstantSystem;
use crate::contact::ContactTerms;
use crate::rhs::RightHandSide;
use crate::slewing::{Equations, SlewingSystem};

/// A computed response: samples at t_k = k Δt from 0 to the duration inclusive.
#[derive(Debug, Clone, Default)]
pub struct Response {
    pub(crate) dof: usize,
    /// The inputs stored per sample: the road's, then a manoeuvre's (a_x, a_z).
    pub(crate) inputs: usize,
    /// A manoeuvre's loads per unit a_x and a_z, row-major n × 2 (empty without one): the
    /// last two stored inputs are then its frame accelerations.
    pub(crate) frame_loads: Vec<f64>,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) q_dot: Vec<f64>,
    /// q'' = A_lower x + M⁻¹(B_u u + B_v u'), computed from the samples on first use.
    pub(crate) q_ddot: OnceLock<Vec<f64>>,
    /// A slewing run's time-varying equations, for q'' (instead of `lower`, `bu`, `bv`).
    time_varying: Option<Arc<Equations>>,
    /// The non-linear elements of a run with contacts or stops, for q'' and the outputs.
    pub(crate) contacts: Option<Arc<ContactTerms>>,
    /// The lower n rows of A (row-major), and M⁻¹B_u, M⁻¹B_v (row-major), for q''.
    lower: Vec<f64>,
    bu: Vec<f64>,
    bv: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) u_dot: Vec<f64>,
    /// Inputs of a silent road (all zero), returned by [`Response::u`] when none are stored.
    pub(crate) zeros: Vec<f64>,
    /// Right-hand-side evaluations (rk4, dopri5) or steps (exact, newmark).
    pub evaluations: usize,
    /// The state at every road breakpoint the solver stepped onto, ascending in t.
    pub(crate) knots: Vec<Knot>,
    /// A run whose energy account was taken along its steps: per sample the integrals
    /// dissipated, road work, drive work and manoeuvre work from t = 0 (empty otherwise).
    pub(crate) integrals: Vec<f64>,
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
    /// u: the limit from before \[0\] and after \[1\] the breakpoint (under a manoeuvre the
    /// frame accelerations a_x, a_z follow the road's inputs).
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
            && self.frame_loads == other.frame_loads
            && self.time_varying == other.time_varying
            && self.contacts == other.contacts
            && self.knots == other.knots
            && self.integrals == other.integrals
    }
}

impl Response {
    /// Sets the equations behind q'' of the samples a run is about to record: the constant
    /// system's (for a time-varying run, the frozen system's, kept for equality), and a
    /// time-varying run's own equations.
    pub(crate) fn set_equations(
        &mut self,
        constant: &ConstantSystem<'_>,
        time_varying: Option<Arc<Equations>>,
        frame_loads: &[f64],
    ) {
        self.q_ddot = OnceLock::new();
        self.time_varying = time_varying;
        self.contacts = None;
        for (to, from) in [
            (&mut self.frame_loads, frame_loads),
            (&mut self.lower, constant.lower()),
            (&mut self.bu, &constant.bu),
            (&mut self.bv, &constant.bv),
        ] {
            to.clear();
            to.extend_from_slice(from);
        }
    }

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
        // (Saturating: a run refused before its first sample leaves no inputs stored.)
        self.inputs.saturating_sub(self.frame())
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
            if let Some(equations) = &self.time_varying {
                let slewing = SlewingSystem::from(Arc::clone(equations));
                return match &self.contacts {
                    // With the contacts' forces in the modes each sample's state puts them in.
                    Some(terms) => sampled_accelerations(
                        &mut crate::contact::ContactSystem::new(slewing, Arc::clone(terms)),
                        self,
                    ),
                    None => sampled_accelerations(&mut { slewing }, self),
                };
            }
            let (n, m) = (self.dof, self.inputs);
            let mut out = Vec::with_capacity(self.t.len() * n);
            for k in 0..self.t.len() {
                let (q, qd) = (self.q(k), self.q_dot(k));
                let (u, ud) = (self.stored(&self.u, k), self.stored(&self.u_dot, k));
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
                if let Some(terms) = &self.contacts {
                    let start = out.len() - n;
                    terms.add_accelerations(q, qd, u, ud, &mut out[start..]);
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

    /// Road inputs u at sample k (one per suspension).
    #[must_use]
    pub fn u(&self, k: usize) -> &[f64] {
        &self.stored(&self.u, k)[..self.inputs()]
    }

    /// Road input rates u' at sample k.
    #[must_use]
    pub fn u_dot(&self, k: usize) -> &[f64] {
        &self.stored(&self.u_dot, k)[..self.inputs()]
    }

    /// A manoeuvre's frame accelerations (a_x, a_z) \[m/s²\] at sample k (`None` without one).
    #[must_use]
    pub fn frame_accelerations(&self, k: usize) -> Option<(f64, f64)> {
        let row = self.stored(&self.u, k);
        match row {
            [.., a_x, a_z] if self.frame() > 0 => Some((*a_x, *a_z)),
            _ => None,
        }
    }

    /// Whether the run took its energy integrals along its steps
    /// ([`crate::simulate_with_energy`], [`crate::simulate_slewing_with_energy`]): they then
    /// run from t = 0 in every block of a streamed run.
    #[must_use]
    pub fn has_step_integrals(&self) -> bool {
        !self.integrals.is_empty() && self.integrals.len() == self.len() * crate::audit::INTEGRALS
    }

    /// Number of frame-acceleration inputs after the road's (2 under a manoeuvre, else 0).
    pub(crate) fn frame(&self) -> usize {
        if self.frame_loads.is_empty() { 0 } else { 2 }
    }

    /// The stored inputs of sample k in `buffer` (the road's and a manoeuvre's), zeros when
    /// none are stored.
    pub(crate) fn stored<'s>(&'s self, buffer: &'s [f64], k: usize) -> &'s [f64] {
        buffer
            .get(k * self.inputs..(k + 1) * self.inputs)
            .unwrap_or(&self.zeros)
    }
}

/// q'' at every sample of `response` from `equations` (the samples' recorded road inputs;
/// zeros for a road that never moves).
fn sampled_accelerations<E: RightHandSide>(equations: &mut E, response: &Response) -> Vec<f64> {
    let n = response.dof();
    let mut x = vec![0.0; 2 * n];
    let mut out = vec![0.0; 2 * n];
    let mut all = Vec::with_capacity(response.len() * n);
    for k in 0..response.len() {
        let inputs = (
            response.stored(&response.u, k),
            response.stored(&response.u_dot, k),
        );
        equations.prepare(response.t[k], Some(inputs));
        x[..n].copy_from_slice(response.q(k));
        x[n..].copy_from_slice(response.q_dot(k));
        // (Equations with modes take the ones the sample's state puts them in.)
        equations.start_modes(&x);
        equations.derivative(&x, &mut out);
        all.extend_from_slice(&out[n..]);
    }
    all
}
