//! `roverdyn sensitivity`: how the natural frequencies, damping ratios and damped eigenvalues
//! move with every parameter of the model file.
//!
//! Parameters are named by their key paths in the file (`body.mass`, `suspension.3.stiffness`,
//! `tower.mount.w1.damping`, `tower.azimuth_deg`; suspensions and mounts by name or 1-based
//! index), and derivatives are per unit of the value as written (per degree for `*_deg`).
//!
//! The eigenvalue derivatives are analytic, for separated modes: with Φ mass-normalized,
//! ∂(ω_j²)/∂p = φ_jᵀ (∂K/∂p − ω_j² ∂M/∂p) φ_j; for the quadratic problem
//! (s² M + s C + K) x = 0 with symmetric matrices the left vector is x itself, and
//! ∂s/∂p = −xᵀ (s² ∂M + s ∂C + ∂K) x / xᵀ (2 s M + C) x (plain transposes); ζ = −Re s/|s|.
//! The matrix derivatives ∂M, ∂C, ∂K are written from the model's structure for the
//! elements' stiffnesses, dampings and positions, the unsprung masses, the platform's mass and
//! inertias and gravity (`closed_form_derivatives`, matched on the typed [`Param`]); the
//! tower's and payloads' inertial and geometric parameters take central differences of the
//! derived matrices with the parameter moved by ±10⁻⁶ of its size through `Platform::with`
//! (exact to rounding for masses and inertias, which M is linear in; O(10⁻¹²) for the angles).
//!
//! Every parameter of the model is listed (`Platform::parameters`), whether or not the file
//! writes it (a product of inertia of 0, the default gravity, a tire damping of 0).

use std::path::{Path, PathBuf};

use nalgebra::{Complex, DMatrix};
use roverdyn::model::Param;
use roverdyn::prelude::*;
use serde::Serialize;

use crate::error::ScenarioError;

/// A parameter of a model: its typed name, its canonical key path and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The key path, e.g. `suspension.3.stiffness` (`param`'s canonical one).
    pub key: String,
    /// The value in the model, in the unit of its key path.
    pub value: f64,
    /// The parameter.
    pub param: Param,
}

/// A model read from a file: the validated platform and the file's path (for messages and
/// for writing a changed model back).
#[derive(Debug, Clone)]
pub struct LoadedModel {
    platform: Platform,
    path: PathBuf,
}

impl LoadedModel {
    /// Reads a model file.
    ///
    /// # Errors
    /// The model's own [`ScenarioError::Model`].
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        Ok(Self {
            platform: Platform::from_toml_file(path)?,
            path: path.to_path_buf(),
        })
    }

    /// The model file's path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The model as a model file's text (comments are not kept).
    ///
    /// # Errors
    /// Never: kept fallible for the callers that write it.
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        Ok(self.platform.to_toml_string())
    }

    /// The platform.
    ///
    /// # Errors
    /// Never: the platform was validated when it was read or changed.
    pub fn platform(&self) -> Result<Platform, ScenarioError> {
        Ok(self.platform.clone())
    }

    /// Every parameter of the model in its order (`Platform::parameters`).
    #[must_use]
    pub fn parameters(&self) -> Vec<Parameter> {
        self.platform
            .parameters()
            .into_iter()
            .filter_map(|param| {
                let value = self.platform.get(&param).ok()?;
                Some(Parameter {
                    key: param.to_string(),
                    value,
                    param,
                })
            })
            .collect()
    }

    /// The parameters `pattern` names (`*` for any one segment), with their values.
    ///
    /// # Errors
    /// The model's message when the pattern names no parameter of the model.
    pub fn matching(&self, pattern: &str) -> Result<Vec<Parameter>, String> {
        let params = self.platform.params(pattern).map_err(|e| e.to_string())?;
        Ok(params
            .into_iter()
            .filter_map(|param| {
                let value = self.platform.get(&param).ok()?;
                Some(Parameter {
                    key: param.to_string(),
                    value,
                    param,
                })
            })
            .collect())
    }

    /// A copy with every `(parameter, value)` set, validated as loading the edited file is.
    ///
    /// # Errors
    /// [`ScenarioError::Model`]: the file and what is wrong, as the edited file would report it.
    pub fn with_values<'p>(
        &self,
        values: impl IntoIterator<Item = (&'p Parameter, f64)>,
    ) -> Result<Self, ScenarioError> {
        let values: Vec<(Param, f64)> = values
            .into_iter()
            .map(|(p, v)| (p.param.clone(), v))
            .collect();
        let platform = self.platform.with_values(&values).map_err(|e| {
            // The message the edited file gives: its path, then what is wrong.
            let source = match e {
                roverdyn::model::ModelError::Parameter { source, .. } => source,
                other => Box::new(other),
            };
            ScenarioError::Model(roverdyn::model::ModelError::InFile {
                path: self.path.clone(),
                source,
            })
        })?;
        Ok(Self {
            platform,
            path: self.path.clone(),
        })
    }

    /// A copy with `parameter` set to `value`.
    ///
    /// # Errors
    /// As [`LoadedModel::with_values`].
    pub fn with(&self, parameter: &Parameter, value: f64) -> Result<Self, ScenarioError> {
        self.with_values([(parameter, value)])
    }
}

/// The sensitivities of a model: per mode (ascending, as `modal`) and parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// Key paths of the parameters, in the file's order.
    pub parameters: Vec<String>,
    /// ∂ω_j/∂p of the undamped modes \[rad/s per unit\].
    pub d_omega: Vec<Vec<f64>>,
    /// ∂ζ_j/∂p of the damped modes \[1 per unit\].
    pub d_zeta: Vec<Vec<f64>>,
    /// ∂(Re s_j)/∂p \[1/s per unit\].
    pub d_re: Vec<Vec<f64>>,
    /// ∂(Im s_j)/∂p \[rad/s per unit\].
    pub d_im: Vec<Vec<f64>>,
}

/// The derivative matrices (∂M, ∂C, ∂K) in `parameter` written from the model's structure,
/// where they have a closed form: an element's stiffness or damping (∂K or ∂C = g gᵀ, g its
/// deflection's gradient), its position (∂K = k (∂g gᵀ + g ∂gᵀ), the same for C with c; the
/// gradient is linear in the position, so ∂g is a difference of two gradients, exactly), an
/// unsprung mass (∂M = e_w e_wᵀ), the platform's mass and inertias (∂M = e_y e_yᵀ,
/// e_φ e_φᵀ, e_θ e_θᵀ, −(e_θ e_φᵀ + e_φ e_θᵀ) for the product) and gravity (no matrix holds
/// it). `None` for the tower's and the payloads' inertial and geometric parameters, which take
/// [`matrix_derivatives`].
pub(crate) fn closed_form_derivatives(
    platform: &Platform,
    layout: &roverdyn::kinematics::Layout,
    parameter: &Parameter,
) -> Option<[DMatrix<f64>; 3]> {
    use roverdyn::kinematics::{Attachment, ElementKind};
    use roverdyn::model::Param as P;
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
    match &parameter.param {
        P::BodyMass => return body(outer(&y, &y)),
        P::BodyRollInertia => return body(outer(&phi, &phi)),
        P::BodyPitchInertia => return body(outer(&theta, &theta)),
        P::BodyRollPitchProduct => return body(-(outer(&theta, &phi) + outer(&phi, &theta))),
        P::Gravity => return Some([zero(), zero(), zero()]),
        _ => {}
    }
    let label = platform.element_label(&parameter.param)?;
    let find = |k: ElementKind| {
        layout
            .elements()
            .iter()
            .position(|e| e.kind == k && e.label == label)
    };
    let element = |k: usize| &layout.elements()[k];
    let g = |k: usize| element(k).gradient(n, inputs).0;
    let gg = |k: usize| outer(&g(k), &g(k));
    let own = || match &parameter.param {
        P::MountX { .. } | P::MountZ { .. } | P::MountStiffness { .. } | P::MountDamping { .. } => {
            find(ElementKind::Mount)
        }
        _ => find(ElementKind::Suspension),
    };
    match &parameter.param {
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
            let along_x = matches!(parameter.param, P::SuspensionX(_) | P::MountX { .. });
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

/// The derivative matrices (∂M, ∂C, ∂K) of `text` in `parameter`, by central differences.
fn matrix_derivatives(
    text: &LoadedModel,
    parameter: &Parameter,
) -> Result<[DMatrix<f64>; 3], ScenarioError> {
    let h = 1e-6 * parameter.value.abs().max(1.0);
    let system = |v: f64| -> Result<LinearSystem, ScenarioError> {
        text.with(parameter, v)?
            .platform()?
            .linear_system()
            .map_err(|e| ScenarioError::Range {
                place: parameter.key.clone(),
                message: format!("moved to {v}: {e}"),
            })
    };
    let (up, down) = (system(parameter.value + h)?, system(parameter.value - h)?);
    let d = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b) / (2.0 * h);
    Ok([
        d(up.mass(), down.mass()),
        d(up.damping(), down.damping()),
        d(up.stiffness(), down.stiffness()),
    ])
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

/// The sensitivities of the model in `text` (module docs).
///
/// # Errors
/// The model's errors; [`ScenarioError::Range`] for a parameter whose neighbourhood is not a
/// valid model (a stiffness of 0 moved below it) or for repeated frequencies, where the
/// derivatives are not defined.
pub fn sensitivity(text: &LoadedModel) -> Result<Sensitivity, ScenarioError> {
    let platform = text.platform()?;
    let system = platform.linear_system().map_err(|e| ScenarioError::Range {
        place: text.path.display().to_string(),
        message: e.to_string(),
    })?;
    let analysis = platform.modal().map_err(|e| ScenarioError::Range {
        place: text.path.display().to_string(),
        message: e.to_string(),
    })?;
    let omegas: Vec<f64> = analysis.undamped.iter().map(|m| m.omega).collect();
    if let Some(w) = omegas.windows(2).find(|w| (w[1] - w[0]) <= 1e-8 * w[1]) {
        return Err(ScenarioError::Range {
            place: text.path.display().to_string(),
            message: format!(
                "repeated natural frequency {} rad/s: its sensitivities are not defined",
                w[0]
            ),
        });
    }
    let parameters = text.parameters();
    let (m, c) = (system.mass(), system.damping());
    let mut d_omega = vec![Vec::with_capacity(parameters.len()); analysis.undamped.len()];
    let n_damped = analysis.damped.len();
    let (mut d_zeta, mut d_re, mut d_im) = (
        vec![Vec::new(); n_damped],
        vec![Vec::new(); n_damped],
        vec![Vec::new(); n_damped],
    );
    let layout = roverdyn::kinematics::Layout::of(&platform);
    for p in &parameters {
        let [dm, dc, dk] = match closed_form_derivatives(&platform, &layout, p) {
            Some(d) => d,
            None => matrix_derivatives(text, p)?,
        };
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
        parameters: parameters.into_iter().map(|p| p.key).collect(),
        d_omega,
        d_zeta,
        d_re,
        d_im,
    })
}

impl Sensitivity {
    /// Every number is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        [&self.d_omega, &self.d_zeta, &self.d_re, &self.d_im]
            .iter()
            .all(|m| m.iter().flatten().all(|v| v.is_finite()))
    }

    /// The JSON document (keys exact), pretty-printed with a final newline.
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = serde_json::to_string_pretty(self).unwrap_or_default();
        out.push('\n');
        out
    }

    /// The readable table: per parameter, ∂ω_j/∂p of every mode, and ∂ζ_j/∂p.
    #[must_use]
    pub fn text(&self, model: &Path) -> String {
        use std::fmt::Write as _;
        let mut out = format!(
            "roverdyn sensitivity: {} ({} parameters, {} modes; per unit of the value as written, per degree for *_deg)\n\n",
            model.display(),
            self.parameters.len(),
            self.d_omega.len()
        );
        let width = self
            .parameters
            .iter()
            .map(String::len)
            .max()
            .unwrap_or(9)
            .max(9);
        for (title, table) in [
            (
                "d omega_j / dp [rad/s per unit], modes ascending",
                &self.d_omega,
            ),
            (
                "d zeta_j / dp [1 per unit], damped modes ascending",
                &self.d_zeta,
            ),
        ] {
            let _ = writeln!(out, "{title}");
            let _ = write!(out, "  {:<width$}", "parameter");
            for j in 0..table.len() {
                let _ = write!(out, " {:>13}", format!("mode {}", j + 1));
            }
            out.push('\n');
            for (k, name) in self.parameters.iter().enumerate() {
                let _ = write!(out, "  {name:<width$}");
                for row in table {
                    let _ = write!(out, " {:>13.5e}", row[k]);
                }
                out.push('\n');
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every closed-form ∂M, ∂C, ∂K agrees with central differences of the derived matrices
    /// (the two routes share nothing but the model), on both example models.
    #[test]
    fn closed_forms_agree_with_differences_of_the_derived_matrices() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let mut closed = 0;
        for name in ["paper.toml", "tower.toml", "payloads.toml"] {
            let text = LoadedModel::read(&root.join(name)).unwrap();
            let platform = text.platform().unwrap();
            let layout = roverdyn::kinematics::Layout::of(&platform);
            for p in text.parameters() {
                let Some(exact) = closed_form_derivatives(&platform, &layout, &p) else {
                    continue;
                };
                closed += 1;
                let differences = matrix_derivatives(&text, &p).unwrap();
                for (a, b) in exact.iter().zip(&differences) {
                    let scale = a.amax().max(b.amax()).max(f64::MIN_POSITIVE);
                    assert!(
                        (a - b).amax() <= 1e-6 * scale,
                        "{name} {}: {a} vs {b}",
                        p.key
                    );
                }
            }
        }
        // paper 29 (body, gravity, suspensions), tower 29 + 16 mount keys, payloads 45 + 28.
        assert!(closed >= 29 + 45 + 73, "closed forms used: {closed}");
    }
}
