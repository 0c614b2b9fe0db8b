//! Sensitivities: how the natural frequencies, damping ratios and damped eigenvalues move
//! with every parameter of a model ([`Param`], per unit of the value as its key path writes it,
//! per degree for `*_deg`).
//!
//! The eigenvalue derivatives are analytic, for separated modes: with Φ mass-normalized,
//! ∂(ω_j²)/∂p = φ_jᵀ (∂K − ω_j² ∂M/∂p) φ_j; for the quadratic problem
//! (s² M + s C + K) x = 0 with symmetric matrices the left vector is x itself, and
//! ∂s/∂p = −xᵀ (s² ∂M + s ∂C + ∂K) x / xᵀ (2 s M + C) x (plain transposes); ζ = −Re s/|s|.
//! The matrix derivatives ∂M, ∂C, ∂K are written from the model's structure for the
//! elements' stiffnesses, dampings and positions, the unsprung masses, the platform's mass and
//! inertias and gravity ([`closed_form_derivatives`]); the tower's and payloads' inertial and
//! geometric parameters take central differences of the derived matrices
//! ([`matrix_derivatives`]: exact to rounding for masses and inertias, which M is linear in;
//! O(10⁻¹²) for the angles).

use nalgebra::{Complex, DMatrix};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions};
use roverdyn_model::{Param, Platform};

use crate::DesignError;

/// The derivative matrices (∂M, ∂C, ∂K) in `parameter` written from the model's structure,
/// where they have a closed form: an element's stiffness or damping (∂K or ∂C = g gᵀ, g its
/// deflection's gradient), its position (∂K = k (∂g gᵀ + g ∂gᵀ), the same for C with c; the
/// gradient is linear in the position, so ∂g is a difference of two gradients, exactly), an
/// unsprung mass (∂M = e_w e_wᵀ), the platform's mass and inertias (∂M = e_y e_yᵀ,
/// e_φ e_φᵀ, e_θ e_θᵀ, −(e_θ e_φᵀ + e_φ e_θᵀ) for the product) and gravity (no matrix holds
/// it). `None` for the tower's and the payloads' inertial and geometric parameters, which take
/// [`matrix_derivatives`].
#[must_use]
pub fn closed_form_derivatives(
    platform: &Platform,
    layout: &Layout,
    param: &Param,
) -> Option<[DMatrix<f64>; 3]> {
    use Param as P;
    use roverdyn_kinematics::{Attachment, ElementKind};
    let n = layout.dof();
    let inputs = layout.inputs();
    let zero = || DMatrix::zeros(n, n);
    let outer = |a: &[f64], b: &[f64]| DMatrix::from_fn(n, n, |i, j| a[i] * b[j]);
    let unit = |i: usize| {
        let mut v = vec![0.0; n];
        v[i] = 1.0;
        v
    };
    let frame = layout.platform_frame();
    let (y, theta, phi) = (unit(frame.bounce), unit(frame.pitch), unit(frame.roll));
    let body = |dm: DMatrix<f64>| Some([dm, zero(), zero()]);
    match param {
        P::BodyMass => return body(outer(&y, &y)),
        P::BodyRollInertia => return body(outer(&phi, &phi)),
        P::BodyPitchInertia => return body(outer(&theta, &theta)),
        P::BodyRollPitchProduct => return body(-(outer(&theta, &phi) + outer(&phi, &theta))),
        P::Gravity => return Some([zero(), zero(), zero()]),
        _ => {}
    }
    let label = platform.element_label(param)?;
    let find = |k: ElementKind| {
        layout
            .elements()
            .iter()
            .position(|e| e.kind == k && e.label == label)
    };
    let element = |k: usize| &layout.elements()[k];
    let g = |k: usize| element(k).gradient(n, inputs).0;
    let gg = |k: usize| outer(&g(k), &g(k));
    let own = || match param {
        P::MountX { .. } | P::MountZ { .. } | P::MountStiffness { .. } | P::MountDamping { .. } => {
            find(ElementKind::Mount)
        }
        _ => find(ElementKind::Suspension),
    };
    match param {
        P::SuspensionStiffness(_) | P::MountStiffness { .. } => Some([zero(), zero(), gg(own()?)]),
        P::SuspensionDamping(_) | P::MountDamping { .. } => Some([zero(), gg(own()?), zero()]),
        P::TireStiffness(_) => Some([zero(), zero(), gg(find(ElementKind::Tire)?)]),
        P::TireDamping(_) => Some([zero(), gg(find(ElementKind::Tire)?), zero()]),
        P::UnsprungMass(_) => {
            // The tire's upper end is the wheel: its coordinate carries the mass.
            let Attachment::Wheel { index } = element(find(ElementKind::Tire)?).upper else {
                return None;
            };
            let w = unit(index);
            Some([outer(&w, &w), zero(), zero()])
        }
        P::SuspensionX(_) | P::SuspensionZ(_) | P::MountX { .. } | P::MountZ { .. } => {
            let along_x = matches!(param, P::SuspensionX(_) | P::MountX { .. });
            // The element moved by 1 m along the axis: both ends on bodies move.
            let own = own()?;
            let mut moved = element(own).clone();
            for end in [&mut moved.upper, &mut moved.lower] {
                if let Attachment::Body { x, z, .. } = end {
                    if along_x {
                        *x += 1.0;
                    } else {
                        *z += 1.0;
                    }
                }
            }
            let (base, shifted) = (g(own), moved.gradient(n, inputs).0);
            let dg: Vec<f64> = shifted.iter().zip(&base).map(|(a, b)| a - b).collect();
            let sym = outer(&dg, &base) + outer(&base, &dg);
            let e = element(own);
            Some([zero(), &sym * e.damping, &sym * e.stiffness])
        }
        _ => None,
    }
}

/// The derivative matrices (∂M, ∂C, ∂K) of `platform` in `param`, by central differences of
/// the derived matrices, the model moved through `Platform::with` by h = ±10⁻⁶ max(|p|, 1) —
/// or, for a parameter with a lower bound closer than 2h (an inertia of 10⁻⁷ kg m²), by half
/// its distance to the bound (such parameters enter the matrices linearly, so the difference
/// stays exact); at the bound itself (a zero damping), a forward difference.
///
/// # Errors
/// [`DesignError::Model`] when the model has no such parameter;
/// [`DesignError::Neighbourhood`] when a moved model is invalid.
pub fn matrix_derivatives(
    platform: &Platform,
    param: &Param,
) -> Result<[DMatrix<f64>; 3], DesignError> {
    let value = platform.get(param)?;
    let mut h = 1e-6 * value.abs().max(1.0);
    let room = param.lower_bound().map(|(bound, _)| value - bound);
    if let Some(room) = room.filter(|r| *r > 0.0 && *r <= 2.0 * h) {
        // The bounded parameters (masses, inertias, stiffnesses, dampings) enter the matrices
        // linearly, so a step of half the room is exact and keeps the roundoff small.
        h = 0.5 * room;
    }
    let central = room.is_none_or(|r| r > 0.0);
    let system = |v: f64| -> Result<LinearSystem, DesignError> {
        let moved = |reason: String| DesignError::Neighbourhood {
            key: param.to_string(),
            value: v,
            reason,
        };
        let platform = platform.with(param, v).map_err(|e| moved(e.to_string()))?;
        LinearSystem::from_platform(&platform).map_err(|e| moved(e.to_string()))
    };
    let (up, down, span) = if central {
        (system(value + h)?, system(value - h)?, 2.0 * h)
    } else {
        (system(value + h)?, system(value)?, h)
    };
    let d = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b) / span;
    Ok([
        d(up.mass(), down.mass()),
        d(up.damping(), down.damping()),
        d(up.stiffness(), down.stiffness()),
    ])
}

/// The derivative matrices (∂M, ∂C, ∂K) of `platform` in `param`: the closed form where there
/// is one ([`closed_form_derivatives`]), else central differences ([`matrix_derivatives`]).
///
/// # Errors
/// As [`matrix_derivatives`].
pub fn derivatives(
    platform: &Platform,
    layout: &Layout,
    param: &Param,
) -> Result<[DMatrix<f64>; 3], DesignError> {
    match closed_form_derivatives(platform, layout, param) {
        Some(d) => Ok(d),
        None => matrix_derivatives(platform, param),
    }
}

/// xᵀ A x for complex x and real A (a plain transpose, no conjugate).
fn bilinear(x: &[Complex<f64>], a: &DMatrix<f64>) -> Complex<f64> {
    let mut sum = Complex::new(0.0, 0.0);
    for (i, xi) in x.iter().enumerate() {
        let row: Complex<f64> = x.iter().enumerate().map(|(j, xj)| xj * a[(i, j)]).sum();
        sum += xi * row;
    }
    sum
}

/// The sensitivities of a model: per mode (ascending, as the modal analysis lists them) and
/// parameter (in [`Platform::parameters`]' order).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The parameters.
    pub parameters: Vec<Param>,
    /// ∂ω_j/∂p of the undamped modes \[rad/s per unit\]: `d_omega[j][k]` for parameter k.
    pub d_omega: Vec<Vec<f64>>,
    /// ∂ζ_j/∂p of the damped modes \[1 per unit\].
    pub d_zeta: Vec<Vec<f64>>,
    /// ∂(Re s_j)/∂p \[1/s per unit\].
    pub d_re: Vec<Vec<f64>>,
    /// ∂(Im s_j)/∂p \[rad/s per unit\].
    pub d_im: Vec<Vec<f64>>,
}

impl Sensitivity {
    /// Every number is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        [&self.d_omega, &self.d_zeta, &self.d_re, &self.d_im]
            .iter()
            .all(|m| m.iter().flatten().all(|v| v.is_finite()))
    }
}

/// The sensitivities of `platform` to every one of its parameters (module docs).
///
/// # Errors
/// [`DesignError::Analysis`] when the model's equations or analysis fail,
/// [`DesignError::RepeatedFrequency`] where the derivatives are not defined,
/// [`DesignError::Neighbourhood`] for a parameter whose neighbourhood is not a valid model.
///
/// # Example
/// ```
/// let paper = roverdyn_model::Platform::paper();
/// let s = roverdyn_design::sensitivity(&paper)?;
/// let k = s.parameters.iter().position(|p| p.to_string() == "suspension.1.stiffness").unwrap();
/// assert!(s.d_omega[0][k] > 0.0); // a stiffer spring raises every frequency
/// # Ok::<(), roverdyn_design::DesignError>(())
/// ```
pub fn sensitivity(platform: &Platform) -> Result<Sensitivity, DesignError> {
    let analysis_error = |e: String| DesignError::Analysis(e);
    let system =
        LinearSystem::from_platform(platform).map_err(|e| analysis_error(e.to_string()))?;
    let analysis = ModalAnalysis::of(&system, &ModalOptions::default())
        .map_err(|e| analysis_error(e.to_string()))?;
    let omegas: Vec<f64> = analysis.undamped.iter().map(|m| m.omega).collect();
    if let Some(w) = omegas.windows(2).find(|w| (w[1] - w[0]) <= 1e-8 * w[1]) {
        return Err(DesignError::RepeatedFrequency { omega: w[0] });
    }
    let parameters = platform.parameters();
    let (m, c) = (system.mass(), system.damping());
    let mut d_omega = vec![Vec::with_capacity(parameters.len()); analysis.undamped.len()];
    let n_damped = analysis.damped.len();
    let (mut d_zeta, mut d_re, mut d_im) = (
        vec![Vec::new(); n_damped],
        vec![Vec::new(); n_damped],
        vec![Vec::new(); n_damped],
    );
    let layout = Layout::of(platform);
    for p in &parameters {
        let [dm, dc, dk] = derivatives(platform, &layout, p)?;
        for (j, mode) in analysis.undamped.iter().enumerate() {
            let phi: Vec<Complex<f64>> = mode
                .mass_normalized
                .iter()
                .map(|v| Complex::new(*v, 0.0))
                .collect();
            let lambda = mode.omega * mode.omega;
            let d_lambda = (bilinear(&phi, &dk) - bilinear(&phi, &dm) * lambda).re;
            d_omega[j].push(d_lambda / (2.0 * mode.omega));
        }
        for (j, mode) in analysis.damped.iter().enumerate() {
            let s = mode.eigenvalue;
            let x = mode.shape.as_slice();
            let top = bilinear(x, &dm) * (s * s) + bilinear(x, &dc) * s + bilinear(x, &dk);
            let bottom = bilinear(x, m) * (s * 2.0) + bilinear(x, c);
            let ds = -top / bottom;
            let norm = s.norm();
            let d_norm = (s.re * ds.re + s.im * ds.im) / norm;
            d_re[j].push(ds.re);
            d_im[j].push(ds.im);
            d_zeta[j].push(-(ds.re * norm - s.re * d_norm) / (norm * norm));
        }
    }
    Ok(Sensitivity {
        parameters,
        d_omega,
        d_zeta,
        d_re,
        d_im,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Every closed-form ∂M, ∂C, ∂K agrees with central differences of the derived matrices
    /// (the two routes share nothing but the model), on the example models.
    #[test]
    fn closed_forms_agree_with_differences_of_the_derived_matrices() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let mut closed = 0;
        for name in ["paper.toml", "tower.toml", "payloads.toml"] {
            let platform = Platform::from_toml_file(root.join(name)).unwrap();
            let layout = Layout::of(&platform);
            for p in platform.parameters() {
                let Some(exact) = closed_form_derivatives(&platform, &layout, &p) else {
                    continue;
                };
                closed += 1;
                let differences = matrix_derivatives(&platform, &p).unwrap();
                for (a, b) in exact.iter().zip(&differences) {
                    let scale = a.amax().max(b.amax()).max(f64::MIN_POSITIVE);
                    assert!((a - b).amax() <= 1e-6 * scale, "{name} {p}: {a} vs {b}");
                }
            }
        }
        // paper 29 (body, gravity, suspensions), tower 29 + 16 mount keys, payloads 45 + 28.
        assert!(closed >= 29 + 45 + 73, "closed forms used: {closed}");
    }
}
