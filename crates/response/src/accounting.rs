//! Per-element outputs and the energy account of a response (a slewing run's with the work of
//! the drives).

use nalgebra::DVector;
use roverdyn_kinematics::{Element, Layout, Rotation};
use roverdyn_lagrange::{SlewState, TimeVaryingTerms};
use roverdyn_linear::LinearSystem;

use crate::audit::{Audit, INTEGRALS};
use crate::error::ResponseError;
use crate::rhs::{RightHandSide, RoadInputs};
use crate::samples::Response;
use crate::slewing::Slewing;

/// Checks that `what` (with `dof` coordinates and `inputs` road inputs) fits `response`.
pub(crate) fn fits(
    what: &'static str,
    (dof, inputs): (usize, usize),
    response: &Response,
) -> Result<(), ResponseError> {
    if (dof, inputs) == (response.dof(), response.inputs()) {
        Ok(())
    } else {
        Err(ResponseError::Mismatch {
            what,
            expected_dof: dof,
            expected_inputs: inputs,
            dof: response.dof(),
            inputs: response.inputs(),
        })
    }
}

/// Deflection and force of every element (suspensions, tires, mounts, in the order of
/// [`Layout::elements`]) at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementOutputs {
    /// Deflection δ_e \[m\] (negative: compressed), sample-major; e.g. y + x_i θ − z_i φ − u_i
    /// for a suspension on the road.
    pub deflection: Vec<f64>,
    /// Force on the element's upper body F_e = −(k_e δ_e + c_e δ_e') \[N\] (up positive),
    /// sample-major: on the platform for a suspension, on the wheel for a tire, on the tower
    /// for a mount.
    pub force: Vec<f64>,
    /// Number of elements per sample.
    pub elements: usize,
    /// The unilateral road elements' indices among the layout's elements (empty for a run
    /// without unilateral contact).
    pub contact_elements: Vec<usize>,
    /// Per sample and unilateral road element (in `contact_elements`' order): whether it is
    /// compressed against the road (p > 0), even while its force is clipped to zero.
    pub contact: Vec<bool>,
}

/// Deflections and forces of `layout`'s elements along `response`. With
/// `static_equilibrium`, the static deflection (and so the preload carrying the weight) is
/// added: absolute values; without it, values relative to static equilibrium.
///
/// # Errors
/// [`ResponseError::Mismatch`] if the layout (or `static_equilibrium`'s length) is not the
/// response's.
pub fn element_outputs(
    layout: &Layout,
    response: &Response,
    static_equilibrium: Option<&[f64]>,
) -> Result<ElementOutputs, ResponseError> {
    fits("the layout", (layout.dof(), layout.inputs()), response)?;
    if let Some(q) = static_equilibrium {
        fits(
            "the static equilibrium",
            (q.len(), layout.inputs()),
            response,
        )?;
    }
    let elements = layout.elements();
    let mut deflection = Vec::with_capacity(response.len() * elements.len());
    let mut force = Vec::with_capacity(response.len() * elements.len());
    let zeros = vec![0.0; layout.dof().max(layout.inputs())];
    let q_st = static_equilibrium.unwrap_or(&zeros);
    let r = Rotation::SmallAngle;
    // The ends' static displacements, the same at every sample.
    let statics: Vec<(f64, f64)> = elements
        .iter()
        .map(|e| e.end_displacements(q_st, &zeros, r))
        .collect();
    // A run with non-linear elements: their whole forces (clipped contacts, stops).
    let contacts = response.contacts.as_ref().map(|t| t.contacts.elements());
    let mut nonlinear = vec![None; elements.len()];
    for c in contacts.unwrap_or_default() {
        nonlinear[c.index] = Some(c);
    }
    let contact_elements: Vec<usize> = contacts
        .unwrap_or_default()
        .iter()
        .filter(|c| c.unilateral)
        .map(|c| c.index)
        .collect();
    let mut contact = Vec::with_capacity(response.len() * contact_elements.len());
    for k in 0..response.len() {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        for ((e, &(upper_st, lower_st)), c) in elements.iter().zip(&statics).zip(&nonlinear) {
            let (upper, lower) = e.end_displacements(q, u, r);
            let d = (upper + upper_st) - (lower + lower_st);
            let rate = e.deflection_rate(q, qd, ud, r);
            deflection.push(d);
            let linear = -(e.stiffness * d + e.damping * rate);
            force.push(match c {
                // The whole force: the linear element's while it pushes (to the bit), plus its
                // stop's; nothing while it does not (relative to static: less the preload).
                Some(c) => {
                    let dynamic = c.deflection(q, u);
                    if c.pushes(dynamic, c.deflection_rate(qd, ud)) {
                        linear + c.stop_force(dynamic)
                    } else if static_equilibrium.is_some() {
                        0.0
                    } else {
                        c.stiffness * c.static_deflection
                    }
                }
                None => linear,
            });
            if let Some(c) = c.filter(|c| c.unilateral) {
                contact.push(c.in_contact(c.deflection(q, u)));
            }
        }
    }
    Ok(ElementOutputs {
        deflection,
        force,
        elements: elements.len(),
        contact_elements,
        contact,
    })
}

/// The energy account of a response, relative to static equilibrium, per sample \[J\].
///
/// With f_e = k_e δ_e + c_e δ_e' each element's tension and δ_e its deflection relative to
/// static equilibrium, the equations of motion give d/dt (T + V) = −Σ c_e δ_e'² − Σ f_e u_e'
/// (the last sum over the elements standing on the road):
/// `kinetic + elastic + dissipated = E(0) + road_work` at every t.
#[derive(Debug, Clone, PartialEq)]
pub struct Energies {
    /// T = ½ q'ᵀ M q' with the system's own mass matrix.
    pub kinetic: Vec<f64>,
    /// V = ½ Σ k_e δ_e².
    pub elastic: Vec<f64>,
    /// ∫ Σ c_e δ_e'² dt = ∫ 2D dt (composite Simpson on the samples, trapezoid for a last odd
    /// interval).
    pub dissipated: Vec<f64>,
    /// ∫ −Σ f_e u_e' dt, the work the road does on the model.
    pub road_work: Vec<f64>,
    /// The work of the slewing drives (zero unless the tower turns; see
    /// [`crate::energy_slewing`]).
    pub drive_work: Vec<f64>,
    /// ∫ q'ᵀ (a_x Q_x + a_z Q_z) dt, the work of a manoeuvre's d'Alembert loads (zero without
    /// one; see [`crate::Drive`]).
    pub manoeuvre_work: Vec<f64>,
}

impl Energies {
    /// kinetic + elastic + dissipated − road_work − drive_work − manoeuvre_work − E(0) at
    /// sample k: zero for
    /// an exact solution, up to the quadrature error.
    #[must_use]
    pub fn balance(&self, k: usize) -> f64 {
        self.kinetic[k] + self.elastic[k] + self.dissipated[k]
            - self.road_work[k]
            - self.drive_work[k]
            - self.manoeuvre_work[k]
            - self.kinetic[0]
            - self.elastic[0]
    }
}

/// ½ vᵀ M v for a symmetric M: half the diagonal terms plus the upper triangle once.
fn kinetic(mass: &nalgebra::DMatrix<f64>, v: &[f64]) -> f64 {
    let n = v.len();
    let mut diagonal = 0.0;
    let mut off = 0.0;
    for i in 0..n {
        diagonal += mass[(i, i)] * v[i] * v[i];
        for j in i + 1..n {
            off += mass[(i, j)] * v[i] * v[j];
        }
    }
    0.5 * diagonal + off
}

/// The energy account of `response` of `system`, whose elements `layout` lists (see
/// [`Energies`]): the integrals by Simpson's rule on the samples, piece by piece across the
/// knots, or those the run took along its steps ([`crate::simulate_with_energy`]: from t = 0).
///
/// # Errors
/// [`ResponseError::Mismatch`] if the system or the layout is not the response's.
pub fn energy(
    system: &LinearSystem,
    layout: &Layout,
    response: &Response,
) -> Result<Energies, ResponseError> {
    fits(
        "the system",
        (system.dof(), system.road_displacement_input().ncols()),
        response,
    )?;
    fits("the layout", (layout.dof(), layout.inputs()), response)?;
    let samples = response.len();
    let (mut kinetic_energy, mut elastic) =
        (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let (mut dissipation_rate, mut road_power) =
        (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let on_road = road_inputs(layout);
    let rates = |q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]| {
        element_rates(layout.elements(), &on_road, (q, qd), (u, ud))
    };
    // A run with non-linear elements: their energies (and its integrals along the steps).
    let contacts = response.contacts.as_ref().map(|t| t.contacts.elements());
    if contacts.is_some() && !response.has_step_integrals() {
        return Err(ResponseError::NoStepIntegrals);
    }
    for k in 0..samples {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        kinetic_energy.push(kinetic(system.mass(), qd));
        let (v, rate, power) = rates(q, qd, u, ud);
        elastic.push(v + nonlinear_elastic(response, q, u));
        dissipation_rate.push(rate);
        road_power.push(power);
    }
    // At a breakpoint the rates jump: their limits from both sides.
    let (mut dissipation_knots, mut power_knots) = (Vec::new(), Vec::new());
    let mut manoeuvre_knots = Vec::new();
    for knot in response.knots() {
        let side = |s: usize| rates(&knot.q, &knot.q_dot, &knot.u[s], &knot.u_dot[s]);
        let (before, after) = (side(0), side(1));
        dissipation_knots.push((knot.t, before.1, after.1));
        power_knots.push((knot.t, before.2, after.2));
        let load = |s: usize| manoeuvre_power(&response.frame_loads, &knot.q_dot, &knot.u[s]);
        manoeuvre_knots.push((knot.t, load(0), load(1)));
    }
    let manoeuvre_rate: Vec<f64> = (0..samples)
        .map(|k| {
            let u = response.stored(&response.u, k);
            manoeuvre_power(&response.frame_loads, response.q_dot(k), u)
        })
        .collect();
    if response.has_step_integrals() {
        // Taken along the steps (a manoeuvre with knots between the samples): from t = 0.
        let integral = |c: usize| step_integral(response, c);
        return Ok(Energies {
            kinetic: kinetic_energy,
            elastic,
            dissipated: integral(0),
            road_work: integral(1),
            drive_work: integral(2),
            manoeuvre_work: integral(3),
        });
    }
    Ok(Energies {
        kinetic: kinetic_energy,
        elastic,
        dissipated: cumulative_across(&response.t, &dissipation_rate, &dissipation_knots),
        road_work: cumulative_across(&response.t, &road_power, &power_knots),
        drive_work: vec![0.0; samples],
        manoeuvre_work: cumulative_across(&response.t, &manoeuvre_rate, &manoeuvre_knots),
    })
}

/// What the non-linear elements' energies (their Φ) add to the linear elements' ½ k δ² at q,
/// u of a run with contacts or stops (zero without).
fn nonlinear_elastic(response: &Response, q: &[f64], u: &[f64]) -> f64 {
    let elements = response
        .contacts
        .as_ref()
        .map_or(&[][..], |t| t.contacts.elements());
    elements
        .iter()
        .map(|c| {
            let d = c.deflection(q, u);
            c.elastic_energy(d) - 0.5 * c.stiffness * d * d
        })
        .sum()
}

/// The power q'ᵀ(a_x Q_x + a_z Q_z) \[W\] of a manoeuvre's loads `frame_loads` (row-major
/// n × 2; empty: none) at velocity `q_dot`, a_x and a_z the last two of `inputs`.
pub(crate) fn manoeuvre_power(frame_loads: &[f64], q_dot: &[f64], inputs: &[f64]) -> f64 {
    let [.., a_x, a_z] = inputs else {
        return 0.0;
    };
    if frame_loads.is_empty() {
        return 0.0;
    }
    let a = [*a_x, *a_z];
    frame_loads
        .chunks_exact(2)
        .zip(q_dot)
        .map(|(q, v)| v * (q[0] * a[0] + q[1] * a[1]))
        .sum()
}

/// The road input each element stands on, if any.
fn road_inputs(layout: &Layout) -> Vec<Option<usize>> {
    layout.elements().iter().map(|e| e.road_input()).collect()
}

/// (V, Σ c δ'², −Σ f u') of `elements` (standing on the road inputs `on_road`) at one state
/// (q, q') and input (u, u').
fn element_rates(
    elements: &[Element],
    on_road: &[Option<usize>],
    (q, qd): (&[f64], &[f64]),
    (u, ud): (&[f64], &[f64]),
) -> (f64, f64, f64) {
    let r = Rotation::SmallAngle;
    let (mut v, mut rate, mut power) = (0.0, 0.0, 0.0);
    for (e, &road) in elements.iter().zip(on_road) {
        let d = e.deflection(q, u, r);
        let dd = e.deflection_rate(q, qd, ud, r);
        v += 0.5 * e.stiffness * d * d;
        rate += e.damping * dd * dd;
        if let Some(i) = road {
            power -= (e.stiffness * d + e.damping * dd) * ud[i];
        }
    }
    (v, rate, power)
}

/// The rates of the energy account from a layout's elements and the equations' drive power,
/// for the integrators to take along their steps ([`crate::simulate_slewing_with_energy`]).
pub(crate) struct ElementAudit<'l> {
    elements: &'l [Element],
    on_road: Vec<Option<usize>>,
    zeros: Vec<f64>,
    /// A manoeuvre's loads per unit a_x and a_z, row-major n × 2 (empty: none).
    frame_loads: Vec<f64>,
}

impl<'l> ElementAudit<'l> {
    /// The audit of `layout`'s elements (which must fit the run: [`fits`]) and of a
    /// manoeuvre's `frame_loads` (see [`manoeuvre_power`]; empty: none).
    pub fn new(layout: &'l Layout, frame_loads: Vec<f64>) -> Self {
        let frame = if frame_loads.is_empty() { 0 } else { 2 };
        Self {
            elements: layout.elements(),
            on_road: road_inputs(layout),
            zeros: vec![0.0; layout.inputs() + frame],
            frame_loads,
        }
    }
}

impl Audit for ElementAudit<'_> {
    const ACTIVE: bool = true;

    fn rates<E: RightHandSide>(
        &self,
        equations: &E,
        x: &[f64],
        road: RoadInputs<'_>,
    ) -> [f64; INTEGRALS] {
        let (q, qd) = x.split_at(x.len() / 2);
        let inputs = road.unwrap_or((&self.zeros, &self.zeros));
        let (_, rate, power) = element_rates(self.elements, &self.on_road, (q, qd), inputs);
        let manoeuvre = manoeuvre_power(&self.frame_loads, qd, inputs.0);
        let [extra_rate, extra_power] = equations.nonlinear_rates(x);
        [
            rate + extra_rate,
            power + extra_power,
            equations.drive_power(x),
            manoeuvre,
        ]
    }
}

/// A knot of a piecewise-smooth integrand: (t, limit from before, limit from after).
/// Integral `c` (dissipated, road work, drive work, manoeuvre work) at every sample of a run
/// that took them along its steps.
fn step_integral(response: &Response, c: usize) -> Vec<f64> {
    response
        .integrals
        .chunks_exact(INTEGRALS)
        .map(|w| w[c])
        .collect()
}

type KnotValue = (f64, f64, f64);

/// Running integral of samples `f` at times `t` that jump at `knots` (ascending): the
/// intervals that hold a knot (inside, or at an end) are integrated piece by piece between
/// the knots with their one-sided values (trapezoid on each piece), the others as
/// [`cumulative`] does (Simpson over pairs of smooth intervals, the 3-point formula beside a
/// knot interval where a smooth neighbour exists, trapezoid otherwise). Without knots this is
/// [`cumulative`] itself.
pub(crate) fn cumulative_across(t: &[f64], f: &[f64], knots: &[KnotValue]) -> Vec<f64> {
    if knots.is_empty() || f.len() < 2 {
        return cumulative(t, f);
    }
    let intervals = f.len() - 1;
    let dt = (t[intervals] - t[0]) / intervals as f64;
    let snap = 1e-9 * dt;
    // The knots of each interval, as a range into `knots` (a knot at a sample belongs to both
    // intervals beside it).
    let mut ranges: Vec<std::ops::Range<usize>> = Vec::with_capacity(intervals);
    let mut first = 0;
    for k in 0..intervals {
        while first < knots.len() && knots[first].0 < t[k] - snap {
            first += 1;
        }
        let mut last = first;
        while last < knots.len() && knots[last].0 <= t[k + 1] + snap {
            last += 1;
        }
        ranges.push(first..last);
    }
    let special = |k: usize| !ranges[k].is_empty();
    let piecewise = |k: usize| {
        let (mut at, mut value) = (t[k], f[k]);
        let mut sum = 0.0;
        for &(tk, before, after) in &knots[ranges[k].clone()] {
            if (tk - t[k]).abs() <= snap {
                value = after;
                continue;
            }
            if (tk - t[k + 1]).abs() <= snap {
                sum += 0.5 * (t[k + 1] - at) * (value + before);
                return sum;
            }
            sum += 0.5 * (tk - at) * (value + before);
            (at, value) = (tk, after);
        }
        sum + 0.5 * (t[k + 1] - at) * (value + f[k + 1])
    };
    let mut out = vec![0.0; f.len()];
    let mut k = 0;
    while k < intervals {
        let h = t[k + 1] - t[k];
        if special(k) {
            out[k + 1] = out[k] + piecewise(k);
            k += 1;
        } else if k + 1 < intervals && !special(k + 1) {
            out[k + 1] = out[k] + h * (5.0 * f[k] + 8.0 * f[k + 1] - f[k + 2]) / 12.0;
            out[k + 2] = out[k] + h * (f[k] + 4.0 * f[k + 1] + f[k + 2]) / 3.0;
            k += 2;
        } else if k > 0 && !special(k - 1) {
            out[k + 1] = out[k] + h * (-f[k - 1] + 8.0 * f[k] + 5.0 * f[k + 1]) / 12.0;
            k += 1;
        } else {
            out[k + 1] = out[k] + 0.5 * h * (f[k] + f[k + 1]);
            k += 1;
        }
    }
    out
}

/// Running integral of samples `f` at times `t`: composite Simpson over pairs of intervals
/// (exact for cubics), the odd sample in between by the 3-point formula for the first half
/// interval, trapezoid for a last unpaired interval.
pub(crate) fn cumulative(t: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; f.len()];
    let mut k = 0;
    while k + 2 < f.len() {
        let h = t[k + 1] - t[k];
        // ∫ over [t_k, t_k+1] with the quadratic through three points: h (5 f0 + 8 f1 − f2) / 12.
        out[k + 1] = out[k] + h * (5.0 * f[k] + 8.0 * f[k + 1] - f[k + 2]) / 12.0;
        out[k + 2] = out[k] + h * (f[k] + 4.0 * f[k + 1] + f[k + 2]) / 3.0;
        k += 2;
    }
    if k + 1 < f.len() {
        let h = t[k + 1] - t[k];
        out[k + 1] = out[k] + 0.5 * h * (f[k] + f[k + 1]);
    }
    out
}

/// The energy account of a slewing run (see [`Energies`]): T = ½ x'ᵀ M(t) x' with the mass
/// matrix at each sample's angles, and the work of the slewing drives
///
/// `drive_work = ∫ [x'ᵀ r(t) − ½ x'ᵀ Ṁ x' − x'ᵀ (Ṅ − P) x] dt`, r = (b − ȧ) − (Ṅ − P) q_st,
///
/// so that kinetic + elastic + dissipated − road_work − drive_work − manoeuvre_work = E(0)
/// (the gyroscopic term does no work).
///
/// The integrals (dissipated, road work, drive work, manoeuvre work) are the ones the run took along its own
/// steps ([`crate::simulate_slewing_with_energy`], [`crate::simulate_slewing_blocks`] with a
/// layout): a slew can be over between two samples, and the samples alone would miss its work.
/// They run from t = 0, for a block of a streamed run too (unlike [`energy`]'s, which start
/// at the block's first sample).
///
/// # Errors
/// [`ResponseError::Mismatch`] if the system, the layout or the tower is not the response's;
/// [`ResponseError::NoStepIntegrals`] if the run did not take them.
pub fn energy_slewing(
    system: &LinearSystem,
    layout: &Layout,
    response: &Response,
    slewing: &Slewing<'_>,
) -> Result<Energies, ResponseError> {
    fits(
        "the system",
        (system.dof(), system.road_displacement_input().ncols()),
        response,
    )?;
    fits("the layout", (layout.dof(), layout.inputs()), response)?;
    let tower_dof = slewing.tower.terms(&slewing.state(0.0)).mass.nrows();
    fits(
        "the slewing tower",
        (tower_dof, system.road_displacement_input().ncols()),
        response,
    )?;
    if response.integrals.len() != response.len() * INTEGRALS {
        return Err(ResponseError::NoStepIntegrals);
    }
    let samples = response.len();
    let on_road = road_inputs(layout);
    let mut kinetic = Vec::with_capacity(samples);
    let mut elastic = Vec::with_capacity(samples);
    let mut last: Option<(SlewState, TimeVaryingTerms)> = None;
    for k in 0..samples {
        // The terms of the last sample again while the tower's motion is the same.
        let state = slewing.state(response.t[k]);
        if last.as_ref().is_none_or(|(s, _)| *s != state) {
            last = Some((state, slewing.tower.terms(&state)));
        }
        let Some((_, terms)) = &last else {
            continue;
        };
        let v = DVector::from_column_slice(response.q_dot(k));
        kinetic.push(0.5 * v.dot(&(&terms.mass * &v)));
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        let v = element_rates(layout.elements(), &on_road, (q, qd), (u, ud)).0;
        elastic.push(v + nonlinear_elastic(response, q, u));
    }
    let integral = |c: usize| step_integral(response, c);
    Ok(Energies {
        kinetic,
        elastic,
        dissipated: integral(0),
        road_work: integral(1),
        drive_work: integral(2),
        manoeuvre_work: integral(3),
    })
}
