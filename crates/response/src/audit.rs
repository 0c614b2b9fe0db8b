//! The energy account's integrals taken along the integrator's own steps ([`Audit`]): the
//! rates the account integrates — the dissipation Σ c_e δ_e'², the road's power −Σ f_e u_e'
//! the drives' power ([`crate::RightHandSide::drive_power`]) and a manoeuvre's power
//! q'ᵀ(a_x Q_x + a_z Q_z) — are evaluated with every
//! stage of every accepted step and integrated by the method's own weights, so that a motion
//! between two output samples (a slew shorter than Δt) is counted, not sampled past.

use crate::rhs::{RightHandSide, RoadInputs};

/// The number of integrals: dissipated, road work, drive work, manoeuvre work.
pub(crate) const INTEGRALS: usize = 4;

/// What the integrators evaluate beside the right-hand side when the energy account is taken
/// along the steps.
pub(crate) trait Audit {
    /// Whether the integrals are taken at all (without, the integrators compile to the plain
    /// method: the checks on it are constants).
    const ACTIVE: bool;

    /// [Σ c_e δ_e'², −Σ f_e u_e', drive power, manoeuvre power] at state `x` (2n long) with
    /// the inputs `road` (a manoeuvre's frame accelerations after the road's), `equations`
    /// being prepared at the same time.
    fn rates<E: RightHandSide>(
        &self,
        equations: &E,
        x: &[f64],
        road: RoadInputs<'_>,
    ) -> [f64; INTEGRALS];
}

/// No integrals: a run whose energy account, if any, is taken from its samples.
pub(crate) struct NoAudit;

impl Audit for NoAudit {
    const ACTIVE: bool = false;

    fn rates<E: RightHandSide>(&self, _: &E, _: &[f64], _: RoadInputs<'_>) -> [f64; INTEGRALS] {
        [0.0; INTEGRALS]
    }
}

/// w ← w + h Σ_j b_j p_j over the stages' rates `p` (one [f64; 3] per stage) and weights `b`.
pub(crate) fn add_weighted(w: &mut [f64; INTEGRALS], h: f64, p: &[[f64; INTEGRALS]], b: &[f64]) {
    for (c, wc) in w.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (pj, bj) in p.iter().zip(b) {
            sum += bj * pj[c];
        }
        *wc += h * sum;
    }
}
