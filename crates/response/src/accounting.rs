//! Per-element outputs and the energy account of a response.

use roverdyn_kinematics::{Layout, Rotation};
use roverdyn_linear::LinearSystem;

use crate::Response;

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
}

/// Deflections and forces of `layout`'s elements along `response`. With
/// `static_equilibrium`, the static deflection (and so the preload carrying the weight) is
/// added: absolute values; without it, values relative to static equilibrium.
#[must_use]
pub fn element_outputs(
    layout: &Layout,
    response: &Response,
    static_equilibrium: Option<&[f64]>,
) -> ElementOutputs {
    let elements = layout.elements();
    let mut deflection = Vec::with_capacity(response.len() * elements.len());
    let mut force = Vec::with_capacity(response.len() * elements.len());
    let zeros = vec![0.0; layout.dof().max(layout.inputs())];
    let q_st = static_equilibrium.unwrap_or(&zeros);
    let r = Rotation::SmallAngle;
    for k in 0..response.len() {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        for e in elements {
            let (upper, lower) = e.end_displacements(q, u, r);
            let (upper_st, lower_st) = e.end_displacements(q_st, &zeros, r);
            let d = (upper + upper_st) - (lower + lower_st);
            let rate = e.deflection_rate(q, qd, ud, r);
            deflection.push(d);
            force.push(-(e.stiffness * d + e.damping * rate));
        }
    }
    ElementOutputs {
        deflection,
        force,
        elements: elements.len(),
    }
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
}

impl Energies {
    /// kinetic + elastic + dissipated − road_work − drive_work − E(0) at sample k: zero for
    /// an exact solution, up to the quadrature error.
    #[must_use]
    pub fn balance(&self, k: usize) -> f64 {
        self.kinetic[k] + self.elastic[k] + self.dissipated[k]
            - self.road_work[k]
            - self.drive_work[k]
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
/// [`Energies`]).
#[must_use]
pub fn energy(system: &LinearSystem, layout: &Layout, response: &Response) -> Energies {
    let samples = response.len();
    let (mut kinetic_energy, mut elastic) =
        (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let (mut dissipation_rate, mut road_power) =
        (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let on_road: Vec<Option<usize>> = layout.elements().iter().map(|e| e.road_input()).collect();
    let r = Rotation::SmallAngle;
    for k in 0..samples {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        kinetic_energy.push(kinetic(system.mass(), qd));
        let (mut v, mut rate, mut power) = (0.0, 0.0, 0.0);
        for (e, &road) in layout.elements().iter().zip(&on_road) {
            let d = e.deflection(q, u, r);
            let dd = e.deflection_rate(q, qd, ud, r);
            v += 0.5 * e.stiffness * d * d;
            rate += e.damping * dd * dd;
            if let Some(i) = road {
                power -= (e.stiffness * d + e.damping * dd) * ud[i];
            }
        }
        elastic.push(v);
        dissipation_rate.push(rate);
        road_power.push(power);
    }
    Energies {
        kinetic: kinetic_energy,
        elastic,
        dissipated: cumulative(&response.t, &dissipation_rate),
        road_work: cumulative(&response.t, &road_power),
        drive_work: vec![0.0; samples],
    }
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
