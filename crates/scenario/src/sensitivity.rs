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
//! elements' stiffnesses, dampings and positions, the unsprung masses and the platform's mass
//! and inertias (`closed_form_derivatives`); the tower's parameters take central differences
//! of the derived matrices with the parameter moved by ±10⁻⁶ of its size (exact to rounding
//! for its masses and inertias, which M is linear in; O(10⁻¹²) for the angles).

use std::path::Path;

use nalgebra::{Complex, DMatrix};
use roverdyn::prelude::*;
use serde::Serialize;

use crate::error::ScenarioError;

/// A parameter of the model file: its key path, its value, and where it sits in the TOML.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The key path, e.g. `suspension.3.stiffness`.
    pub key: String,
    /// The value as written.
    pub value: f64,
    /// The TOML path to it: table keys and array indices.
    path: Vec<Segment>,
}

#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// The model file as a TOML table, with its parameters (and the platform it describes, once
/// built).
#[derive(Debug, Clone)]
pub struct ModelText {
    table: toml::Table,
    path: std::path::PathBuf,
    platform: Option<Platform>,
}

/// Keys whose values are parameters, per table (the model file's schema).
const BODY: [&str; 4] = [
    "mass",
    "roll_inertia",
    "pitch_inertia",
    "roll_pitch_product",
];
const SUSPENSION: [&str; 7] = [
    "x",
    "z",
    "stiffness",
    "damping",
    "unsprung_mass",
    "tire_stiffness",
    "tire_damping",
];
const PART: [&str; 4] = ["mass", "inertia_xi", "inertia_eta", "inertia_zeta"];
const MOUNT: [&str; 4] = ["x", "z", "stiffness", "damping"];

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

impl ModelText {
    /// Reads a model file: as TOML, and as the platform it describes.
    ///
    /// # Errors
    /// [`ScenarioError::Read`], [`ScenarioError::Syntax`], or the model's own
    /// [`ScenarioError::Model`].
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let table = crate::file::parse_toml(&text, path)?;
        let platform = Platform::from_toml_str(&text, path)?;
        Ok(Self {
            table,
            path: path.to_path_buf(),
            platform: Some(platform),
        })
    }

    /// The model file's path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The model file's text (comments are not kept).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] if the table cannot be written (it always can).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(&self.table).map_err(|e| ScenarioError::Range {
            place: self.path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// The platform this text describes.
    ///
    /// # Errors
    /// The model's own [`ScenarioError::Model`].
    pub fn platform(&self) -> Result<Platform, ScenarioError> {
        match &self.platform {
            Some(p) => Ok(p.clone()),
            None => Ok(Platform::from_toml_str(&self.to_toml()?, &self.path)?),
        }
    }

    /// Every parameter of the file in its order: body, suspensions, tower angles, parts,
    /// mounts.
    #[must_use]
    pub fn parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::new();
        let key = |k: &str| Segment::Key(k.to_string());
        let mut leaves = |table: &toml::Table, names: &[&str], prefix: &str, path: Vec<Segment>| {
            for name in names {
                if let Some(v) = table.get(*name).and_then(number) {
                    let mut p = path.clone();
                    p.push(key(name));
                    out.push(Parameter {
                        key: format!("{prefix}.{name}"),
                        value: v,
                        path: p,
                    });
                }
            }
        };
        if let Some(body) = self.table.get("body").and_then(toml::Value::as_table) {
            leaves(body, &BODY, "body", vec![key("body")]);
        }
        let label = |t: &toml::Table, i: usize| {
            t.get("name")
                .and_then(toml::Value::as_str)
                .map_or_else(|| (i + 1).to_string(), str::to_string)
        };
        if let Some(list) = self.table.get("suspension").and_then(toml::Value::as_array) {
            for (i, s) in list.iter().enumerate() {
                if let Some(t) = s.as_table() {
                    let prefix = format!("suspension.{}", label(t, i));
                    leaves(
                        t,
                        &SUSPENSION,
                        &prefix,
                        vec![key("suspension"), Segment::Index(i)],
                    );
                }
            }
        }
        if let Some(tower) = self.table.get("tower").and_then(toml::Value::as_table) {
            leaves(
                tower,
                &["azimuth_deg", "elevation_deg"],
                "tower",
                vec![key("tower")],
            );
            for part in ["body", "rotor"] {
                if let Some(t) = tower.get(part).and_then(toml::Value::as_table) {
                    leaves(
                        t,
                        &PART,
                        &format!("tower.{part}"),
                        vec![key("tower"), key(part)],
                    );
                }
            }
            if let Some(list) = tower.get("mount").and_then(toml::Value::as_array) {
                for (i, m) in list.iter().enumerate() {
                    if let Some(t) = m.as_table() {
                        let prefix = format!("tower.mount.{}", label(t, i));
                        leaves(
                            t,
                            &MOUNT,
                            &prefix,
                            vec![key("tower"), key("mount"), Segment::Index(i)],
                        );
                    }
                }
            }
        }
        out
    }

    /// A copy with `parameter` set to `value`.
    #[must_use]
    pub fn with(&self, parameter: &Parameter, value: f64) -> Self {
        let mut copy = self.clone();
        copy.platform = None;
        let mut node: Option<&mut toml::Value> = None;
        for (k, segment) in parameter.path.iter().enumerate() {
            let next = match (k, segment, node) {
                (0, Segment::Key(name), _) => copy.table.get_mut(name),
                (_, Segment::Key(name), Some(v)) => v.as_table_mut().and_then(|t| t.get_mut(name)),
                (_, Segment::Index(i), Some(v)) => v.as_array_mut().and_then(|a| a.get_mut(*i)),
                _ => None,
            };
            node = next;
        }
        if let Some(v) = node {
            *v = toml::Value::Float(value);
        }
        copy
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
/// unsprung mass (∂M = e_w e_wᵀ) and the platform's mass and inertias (∂M = e_y e_yᵀ,
/// e_φ e_φᵀ, e_θ e_θᵀ, −(e_θ e_φᵀ + e_φ e_θᵀ) for the product). `None` for the tower's
/// parameters, which take [`matrix_derivatives`].
pub(crate) fn closed_form_derivatives(
    layout: &roverdyn::kinematics::Layout,
    parameter: &Parameter,
) -> Option<[DMatrix<f64>; 3]> {
    use roverdyn::kinematics::{Attachment, ElementKind};
    let n = layout.dof();
    let inputs = layout.inputs();
    let zero = || DMatrix::zeros(n, n);
    let outer = |a: &[f64], b: &[f64]| DMatrix::from_fn(n, n, |i, j| a[i] * b[j]);
    let unit = |i: usize| {
        let mut v = vec![0.0; n];
        v[i] = 1.0;
        v
    };
    let parts: Vec<&str> = parameter.key.split('.').collect();
    let frame = layout.platform_frame();
    match parts.as_slice() {
        ["body", what] => {
            let (y, theta, phi) = (unit(frame.bounce), unit(frame.pitch), unit(frame.roll));
            let dm = match *what {
                "mass" => outer(&y, &y),
                "roll_inertia" => outer(&phi, &phi),
                "pitch_inertia" => outer(&theta, &theta),
                "roll_pitch_product" => -(outer(&theta, &phi) + outer(&phi, &theta)),
                _ => return None,
            };
            Some([dm, zero(), zero()])
        }
        ["suspension", label, what] | ["tower", "mount", label, what] => {
            let mount = parts[0] == "tower";
            let kind = |k: ElementKind| {
                layout
                    .elements()
                    .iter()
                    .position(|e| e.kind == k && e.label == *label)
            };
            let own = kind(if mount {
                ElementKind::Mount
            } else {
                ElementKind::Suspension
            })?;
            let element = |k: usize| &layout.elements()[k];
            let g = |k: usize| element(k).gradient(n, inputs).0;
            let gg = |k: usize| outer(&g(k), &g(k));
            match *what {
                "stiffness" => Some([zero(), zero(), gg(own)]),
                "damping" => Some([zero(), gg(own), zero()]),
                "tire_stiffness" => Some([zero(), zero(), gg(kind(ElementKind::Tire)?)]),
                "tire_damping" => Some([zero(), gg(kind(ElementKind::Tire)?), zero()]),
                "unsprung_mass" => {
                    let index = (0..inputs).find(|&i| {
                        layout.elements().iter().any(|e| {
                            e.kind == ElementKind::Tire
                                && e.label == *label
                                && e.road_input() == Some(i)
                        })
                    })?;
                    let w = unit(layout.wheel_coordinate(index)?);
                    Some([outer(&w, &w), zero(), zero()])
                }
                "x" | "z" => {
                    // The element moved by 1 m along the axis: both ends on bodies move.
                    let mut moved = element(own).clone();
                    for end in [&mut moved.upper, &mut moved.lower] {
                        if let Attachment::Body { x, z, .. } = end {
                            if *what == "x" {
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
        _ => None,
    }
}

/// The derivative matrices (∂M, ∂C, ∂K) of `text` in `parameter`, by central differences.
fn matrix_derivatives(
    text: &ModelText,
    parameter: &Parameter,
) -> Result<[DMatrix<f64>; 3], ScenarioError> {
    let h = 1e-6 * parameter.value.abs().max(1.0);
    let system = |v: f64| -> Result<LinearSystem, ScenarioError> {
        text.with(parameter, v)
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
pub fn sensitivity(text: &ModelText) -> Result<Sensitivity, ScenarioError> {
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
        let [dm, dc, dk] = match closed_form_derivatives(&layout, p) {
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
        for name in ["paper.toml", "tower.toml"] {
            let text = ModelText::read(&root.join(name)).unwrap();
            let layout = roverdyn::kinematics::Layout::of(&text.platform().unwrap());
            for p in text.parameters() {
                let Some(exact) = closed_form_derivatives(&layout, &p) else {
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
        assert!(closed >= 27 + 24 + 16, "closed forms used: {closed}");
    }
}
