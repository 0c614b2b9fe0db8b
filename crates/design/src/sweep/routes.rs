//! How a variant's values become its modes: the fast routes (M, C, K assembled from the exact
//! derivative matrices, M from the turning tower at the variant's angles; the 3-DOF fixed-size
//! analysis, or the undamped basis reused while M and K stay the same) and the reference route
//! (the model rebuilt by `Platform::with_values`), which answers whatever the fast routes
//! cannot.

use nalgebra::DMatrix;
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalBasis, ModalOptions, Route as ModalRoute, Spectrum, System3};
use roverdyn_model::{Param, Platform};

use super::{Modes, Sweep};
use crate::{DesignError, closed_form_derivatives, frequencies, ratios_of};

/// The widest spectrum the fast routes answer: max |s| / min |s| of the damped eigenvalues.
/// Beyond it the Newton iterations from the undamped modes leave the small eigenvalues a
/// relative error of about eps times the ratio (every damping 1e7 N s/m under a 4e9 N/m
/// suspension, roots 4.5e-3 to 4.6e5 1/s: ζ₁ 1.8e-9 off), and the variant is rebuilt: the
/// reference route refines such eigenvalues on the reversed pencil.
const WIDEST_SPECTRUM: f64 = 1e5;

/// Whether eigenvalues span more than [`WIDEST_SPECTRUM`] (a zero one spans without bound).
fn decades_wide(eigenvalues: impl Iterator<Item = nalgebra::Complex<f64>>) -> bool {
    let (mut low, mut high) = (f64::INFINITY, 0.0_f64);
    for s in eigenvalues {
        let size = s.norm();
        low = low.min(size);
        high = high.max(size);
    }
    // A zero eigenvalue makes the bound 0 (wide); NaN ones are skipped by min and max and left
    // to the callers' finiteness checks.
    high.partial_cmp(&(WIDEST_SPECTRUM * low))
        .is_none_or(|order| order == std::cmp::Ordering::Greater)
}

/// ∂M, ∂C, ∂K of one parameter; `None` for a zero matrix (∂M of a stiffness).
type Derivatives = [Option<DMatrix<f64>>; 3];

/// How an axis' value becomes the variant's matrices.
#[derive(Debug, Clone)]
pub(super) enum Route {
    /// M, C, K linear in the value: per parameter its value in the model and ∂M, ∂C, ∂K, and
    /// the smallest value the model accepts (`strict`: the value must exceed `lowest`).
    Linear {
        parts: Vec<(f64, Derivatives)>,
        lowest: f64,
        strict: bool,
    },
    /// The tower's azimuth (`false`) or elevation (`true`) \[deg\]: M at the angles from the
    /// turning tower's energy, as `map` computes it.
    Angle(bool),
    /// Rebuild the model.
    Rebuild,
}

/// The range a parameter linear in M, C and K must stay in, as the model checks it: (lowest,
/// strict). `None` for parameters that are not linear in M, C and K (positions, angles, the
/// tower's and payloads' inertial parameters), which take the rebuilt route.
fn linear_range(param: &Param) -> Option<(f64, bool)> {
    use Param as P;
    match param {
        P::BodyRollPitchProduct => Some((f64::NEG_INFINITY, false)),
        P::BodyMass
        | P::BodyRollInertia
        | P::BodyPitchInertia
        | P::SuspensionStiffness(_)
        | P::SuspensionDamping(_)
        | P::UnsprungMass(_)
        | P::TireStiffness(_)
        | P::TireDamping(_)
        | P::MountStiffness { .. }
        | P::MountDamping { .. } => param.lower_bound(),
        _ => None,
    }
}

impl Route {
    /// The route of an axis setting `params` (the model's parameters, at least one).
    ///
    /// # Errors
    /// [`DesignError::Model`] for a parameter the model does not have.
    pub(super) fn of(
        platform: &Platform,
        layout: &Layout,
        params: &[Param],
    ) -> Result<Self, DesignError> {
        let mut linear = Some(Vec::with_capacity(params.len()));
        for p in params {
            let value = platform.get(p)?;
            linear = linear.and_then(|mut parts: Vec<_>| {
                let range = linear_range(p)?;
                parts.push((
                    range,
                    (value, closed_form_derivatives(platform, layout, p)?),
                ));
                Some(parts)
            });
        }
        Ok(match (params, linear) {
            ([Param::TowerAzimuth], _) => Route::Angle(false),
            ([Param::TowerElevation], _) => Route::Angle(true),
            // One axis, one rule: in practice its parameters share their last segment, and
            // the first one's range is the axis' range.
            (_, Some(parts)) => Route::Linear {
                lowest: parts[0].0.0,
                strict: parts[0].0.1,
                // A zero matrix (∂M of a stiffness) is left out of every variant.
                parts: parts
                    .into_iter()
                    .map(|(_, (start, d))| (start, d.map(|m| (m.amax() > 0.0).then_some(m))))
                    .collect(),
            },
            (_, None) => Route::Rebuild,
        })
    }
}

/// What consecutive variants with the same M and K share: the bit patterns of the axes that
/// move M or K, the system with those matrices (C the model's) and its undamped basis.
#[derive(Debug, Default)]
pub(super) struct Reuse {
    key: Option<Vec<u64>>,
    undamped: Option<(LinearSystem, ModalBasis)>,
}

impl Sweep {
    /// The modes of the variant with `values` (one per axis: the caller's check), reusing
    /// the previous variant's undamped modes when M and K are the same.
    pub(super) fn modes_with(
        &self,
        values: &[f64],
        reuse: &mut Reuse,
    ) -> Result<Modes, DesignError> {
        let fast = if self.dof() == 3 && self.tower.is_none() {
            self.fast_three(values)
        } else {
            self.fast_spectrum(values, reuse)
        };
        // Whatever the fast route cannot answer, the reference route answers (with the
        // model's own error for an invalid variant).
        match fast {
            Some((omega, zeta)) => Ok(Modes { omega, zeta }),
            None => self.rebuilt(values),
        }
    }

    /// The reference route ([`Sweep::modes_rebuilt`]).
    pub(super) fn rebuilt(&self, values: &[f64]) -> Result<Modes, DesignError> {
        let platform = self.variant_platform(values)?;
        let system = LinearSystem::from_platform(&platform)
            .map_err(|e| DesignError::Equations(e.to_string()))?;
        let (omega, zeta) = frequencies(&system).map_err(DesignError::Analysis)?;
        Ok(Modes { omega, zeta })
    }

    /// The values of the linear axes' parameters, each with its model value and derivative
    /// matrices; `None` if an axis is not linear, a value is outside its parameters' range or
    /// below [`FAR_BELOW`] of a parameter's value in the model.
    fn linear_moves<'a>(&'a self, values: &'a [f64]) -> Option<Vec<(f64, &'a Derivatives)>> {
        let mut moves = Vec::new();
        for (axis, value) in self.axes.iter().zip(values) {
            let (parts, lowest, strict) = match &axis.route {
                Route::Linear {
                    parts,
                    lowest,
                    strict,
                } => (parts, lowest, strict),
                Route::Angle(_) => continue,
                Route::Rebuild => return None,
            };
            let inside = if *strict {
                *value > *lowest
            } else {
                *value >= *lowest
            };
            if !value.is_finite() || !inside {
                return None;
            }
            // Far below a parameter's model value, M₀ + Δp ∂M/∂p cancels: rebuilt instead.
            if parts
                .iter()
                .any(|(start, _)| value.abs() < FAR_BELOW * start.abs())
            {
                return None;
            }
            // Each parameter moves from its own value in the model to `value`.
            moves.extend(parts.iter().map(|(start, d)| (value - start, d)));
        }
        Some(moves)
    }

    /// The 3-DOF fast route on fixed-size matrices (`System3`: no allocation, the closed-form
    /// cubic and Newton from the undamped modes). M, C, K stay symmetric by construction, C
    /// semidefinite and K definite (every damping ≥ 0, stiffness > 0: sums of g gᵀ terms with
    /// the model's span); M's definiteness is checked by the analysis' Cholesky factor.
    fn fast_three(&self, values: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let mut system = System3::from_linear(&self.base)?;
        for (delta, [dm, dc, dk]) in self.linear_moves(values)? {
            for (target, d) in [
                (&mut system.mass, dm),
                (&mut system.damping, dc),
                (&mut system.stiffness, dk),
            ] {
                if let Some(d) = d {
                    for (t, x) in target.iter_mut().zip(d.iter()) {
                        *t += delta * x;
                    }
                }
            }
        }
        let options = ModalOptions {
            route: ModalRoute::Newton,
            ..ModalOptions::default()
        };
        let a = system.analyze(&options).ok()?;
        if decades_wide(a.damped.as_slice().iter().map(|m| m.eigenvalue)) {
            return None;
        }
        let omega: Vec<f64> = a.undamped.iter().map(|m| m.omega).collect();
        let zeta = ratios_of(a.damped.as_slice().iter().map(|m| m.eigenvalue));
        let finite = omega.iter().chain(&zeta).all(|v| v.is_finite());
        (finite && zeta.len() == 3).then_some((omega, zeta))
    }

    /// The fast route above 3 DOF: M (the tower's angles, the linear moves) and K from the
    /// prepared derivatives, checked, and their undamped basis — kept in `reuse` for the next
    /// variants with the same values of the axes that move M or K (in a grid the last axis
    /// runs fastest: a damping axis there reuses one basis per row) — then C and the damped
    /// eigenvalues by the Newton route from that basis (the Schur route on the whole system
    /// when it declines). `None` if an axis needs the rebuild or a matrix is invalid.
    fn fast_spectrum(&self, values: &[f64], reuse: &mut Reuse) -> Option<(Vec<f64>, Vec<f64>)> {
        let moves = self.linear_moves(values)?;
        let key: Vec<u64> = self
            .axes
            .iter()
            .zip(values)
            .filter(|(axis, _)| match &axis.route {
                Route::Linear { parts, .. } => parts
                    .iter()
                    .any(|(_, [dm, _, dk])| dm.is_some() || dk.is_some()),
                Route::Angle(_) | Route::Rebuild => true,
            })
            .map(|(_, v)| v.to_bits())
            .collect();
        if reuse.key.as_ref() != Some(&key) {
            reuse.key = None;
            let system = self.undamped_variant(values, &moves)?;
            let basis = ModalBasis::of(&system).ok()?;
            *reuse = Reuse {
                key: Some(key),
                undamped: Some((system, basis)),
            };
        }
        let (system, basis) = reuse.undamped.as_ref()?;
        let mut c: Option<DMatrix<f64>> = None;
        for (delta, [_, dc, _]) in &moves {
            if let Some(d) = dc {
                let target = c.get_or_insert_with(|| self.base.damping().clone());
                for (t, x) in target.iter_mut().zip(d.iter()) {
                    *t += delta * x;
                }
            }
        }
        if let Some(c) = &c {
            system.check_damping(c).ok()?;
        }
        let options = ModalOptions {
            route: ModalRoute::Newton,
            ..ModalOptions::default()
        };
        let damping = c.as_ref().unwrap_or(system.damping());
        let spectrum = match Spectrum::with_basis(basis, damping, &options) {
            Some(spectrum) => spectrum,
            None => {
                let whole = match c {
                    Some(c) => system.with_damping(c).ok()?,
                    None => system.clone(),
                };
                Spectrum::of(&whole, &options).ok()?
            }
        };
        if decades_wide(spectrum.eigenvalues.iter().copied()) {
            return None;
        }
        let zeta = ratios_of(spectrum.eigenvalues.iter().copied());
        let finite = spectrum.omega.iter().chain(&zeta).all(|v| v.is_finite());
        (finite && zeta.len() == spectrum.omega.len()).then_some((spectrum.omega, zeta))
    }

    /// The variant's system with M (the tower at the variant's angles, plus the linear moves)
    /// and K replaced and checked, C still the model's; `None` if either is invalid.
    fn undamped_variant(
        &self,
        values: &[f64],
        moves: &[(f64, &Derivatives)],
    ) -> Option<LinearSystem> {
        let mut m = match &self.tower {
            Some((turning, azimuth, elevation)) => {
                let (mut az, mut el) = (*azimuth, *elevation);
                for (axis, value) in self.axes.iter().zip(values) {
                    match axis.route {
                        Route::Angle(false) => az = *value,
                        Route::Angle(true) => el = *value,
                        _ => {}
                    }
                }
                if !(az.is_finite() && el.is_finite()) {
                    return None;
                }
                Some(turning.mass_at_rest(az.to_radians(), el.to_radians()))
            }
            None => None,
        };
        let mut k = None;
        for (delta, [dm, _, dk]) in moves {
            for (target, d, base) in [
                (&mut m, dm, self.base.mass()),
                (&mut k, dk, self.base.stiffness()),
            ] {
                if let Some(d) = d {
                    let target = target.get_or_insert_with(|| base.clone());
                    for (t, x) in target.iter_mut().zip(d.iter()) {
                        *t += delta * x;
                    }
                }
            }
        }
        // Only the replaced matrices are checked again.
        let mut system = self.base.clone();
        if let Some(m) = m {
            system = system.with_mass(m).ok()?;
        }
        if let Some(k) = k {
            system = system.with_stiffness(k).ok()?;
        }
        Some(system)
    }
}

/// A linear move to a value below this fraction of the parameter's value in the model (in
/// magnitude) takes the rebuilt route. M₀ + Δp ∂M/∂p then cancels: a body mass of 144 kg
/// taken to 6.4e-7 kg is 144 − 143.99999936, all but the last digits of the sum lost (the
/// sweep printed ω₁ 2e-8 off). Above it an entry loses at most a factor 1e4 (4 of its 16
/// digits, 2e-12 relative): the diagonal terms of M, C and K are sums of the parameters'
/// non-negative contributions, each at least this fraction of its value in the model, and the
/// off-diagonal ones are bounded by the diagonal (each contribution is semidefinite, a
/// product of inertia bounded by the inertias).
const FAR_BELOW: f64 = 1e-4;
