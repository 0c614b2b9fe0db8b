//! Per-suspension outputs and the energy account of a response.

use roverdyn_model::Platform;

use crate::Response;

/// Deflection and force of every suspension at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionOutputs {
    /// Deflection δ_i = y + x_i θ − z_i φ − u_i \[m\] (negative: compressed), sample-major.
    pub deflection: Vec<f64>,
    /// Force on the body F_i = −(k_i δ_i + c_i δ_i') \[N\] (up positive), sample-major.
    pub force: Vec<f64>,
    /// Number of suspensions per sample.
    pub suspensions: usize,
}

/// Deflections and forces of `platform`'s suspensions along `response`. With
/// `static_equilibrium`, the static deflection (and so the preload carrying the weight) is
/// added: absolute values; without it, values relative to static equilibrium.
#[must_use]
pub fn suspension_outputs(
    platform: &Platform,
    response: &Response,
    static_equilibrium: Option<&[f64]>,
) -> SuspensionOutputs {
    let s = platform.suspensions();
    let mut deflection = Vec::with_capacity(response.len() * s.len());
    let mut force = Vec::with_capacity(response.len() * s.len());
    let q_st = static_equilibrium.unwrap_or(&[0.0, 0.0, 0.0]);
    for k in 0..response.len() {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        for (i, sus) in s.iter().enumerate() {
            let along = |v: &[f64]| v[0] + sus.x() * v[1] - sus.z() * v[2];
            let d = along(q) + along(q_st) - u[i];
            let rate = along(qd) - ud[i];
            deflection.push(d);
            force.push(-(sus.stiffness() * d + sus.damping() * rate));
        }
    }
    SuspensionOutputs {
        deflection,
        force,
        suspensions: s.len(),
    }
}

/// The energy account of a response, relative to static equilibrium, per sample \[J\].
///
/// With f_i = k_i δ_i + c_i δ_i' the suspension's tension and δ_i the deflection relative to
/// static equilibrium, M q'' = −Σ g_i f_i gives d/dt (T + V) = −Σ c_i δ_i'² − Σ f_i u_i':
/// `kinetic + elastic + dissipated = E(0) + road_work` at every t.
#[derive(Debug, Clone, PartialEq)]
pub struct Energies {
    /// T = ½ q'ᵀ M q'.
    pub kinetic: Vec<f64>,
    /// V = ½ Σ k_i δ_i².
    pub elastic: Vec<f64>,
    /// ∫ Σ c_i δ_i'² dt = ∫ 2D dt (composite Simpson on the samples, trapezoid for a last odd
    /// interval).
    pub dissipated: Vec<f64>,
    /// ∫ −Σ f_i u_i' dt, the work the road does on the platform.
    pub road_work: Vec<f64>,
}

impl Energies {
    /// kinetic + elastic + dissipated − road_work − E(0) at sample k: zero for an exact
    /// solution, up to the quadrature error.
    #[must_use]
    pub fn balance(&self, k: usize) -> f64 {
        self.kinetic[k] + self.elastic[k] + self.dissipated[k]
            - self.road_work[k]
            - self.kinetic[0]
            - self.elastic[0]
    }
}

/// The energy account of `response` (see [`Energies`]).
#[must_use]
pub fn energy(platform: &Platform, response: &Response) -> Energies {
    let b = platform.body();
    let (m, iz, ix, p) = (
        b.mass(),
        b.pitch_inertia(),
        b.roll_inertia(),
        b.roll_pitch_product(),
    );
    let samples = response.len();
    let (mut kinetic, mut elastic) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let (mut dissipation_rate, mut road_power) =
        (Vec::with_capacity(samples), Vec::with_capacity(samples));
    for k in 0..samples {
        let (q, qd, u, ud) = (
            response.q(k),
            response.q_dot(k),
            response.u(k),
            response.u_dot(k),
        );
        kinetic.push(
            0.5 * (m * qd[0] * qd[0] + iz * qd[1] * qd[1] + ix * qd[2] * qd[2]) - p * qd[1] * qd[2],
        );
        let (mut v, mut rate, mut power) = (0.0, 0.0, 0.0);
        for (i, s) in platform.suspensions().iter().enumerate() {
            let along = |w: &[f64]| w[0] + s.x() * w[1] - s.z() * w[2];
            let d = along(q) - u[i];
            let dd = along(qd) - ud[i];
            v += 0.5 * s.stiffness() * d * d;
            rate += s.damping() * dd * dd;
            power -= (s.stiffness() * d + s.damping() * dd) * ud[i];
        }
        elastic.push(v);
        dissipation_rate.push(rate);
        road_power.push(power);
    }
    Energies {
        kinetic,
        elastic,
        dissipated: cumulative(&response.t, &dissipation_rate),
        road_work: cumulative(&response.t, &road_power),
    }
}

/// Running integral of samples `f` at times `t`: composite Simpson over pairs of intervals
/// (exact for cubics), the odd sample in between by the 3-point formula for the first half
/// interval, trapezoid for a last unpaired interval.
fn cumulative(t: &[f64], f: &[f64]) -> Vec<f64> {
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
