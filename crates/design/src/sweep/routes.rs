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
    /// matrices; `None` if an axis is not linear or a value is outside its parameters' range.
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
        // |terms| of every entry beside it, for the cancellation check.
        let mut size = [system.mass, system.damping, system.stiffness].map(|m| m.abs());
        for (delta, [dm, dc, dk]) in self.linear_moves(values)? {
            for ((target, size), d) in
                [&mut system.mass, &mut system.damping, &mut system.stiffness]
                    .into_iter()
                    .zip(&mut size)
                    .zip([dm, dc, dk])
            {
                if let Some(d) = d {
                    add_move(target.as_mut_slice(), size.as_mut_slice(), delta, d);
                }
            }
        }
        let (m, c, k) = (&system.mass, &system.damping, &system.stiffness);
        if !keeps_digits(m.as_slice(), size[0].as_slice(), 3)
            || !keeps_digits(c.as_slice(), size[1].as_slice(), 3)
            || !keeps_digits(k.as_slice(), size[2].as_slice(), 3)
        {
            return None;
        }
        let options = ModalOptions {
            route: ModalRoute::Newton,
            ..ModalOptions::default()
        };
        let a = system.analyze(&options).ok()?;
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
        let mut c_size: Option<DMatrix<f64>> = None;
        for (delta, [_, dc, _]) in &moves {
            if let Some(d) = dc {
                let target = c.get_or_insert_with(|| self.base.damping().clone());
                let size = c_size.get_or_insert_with(|| target.abs());
                add_move(target.as_mut_slice(), size.as_mut_slice(), *delta, d);
            }
        }
        if let (Some(c), Some(size)) = (&c, &c_size) {
            if !keeps_digits(c.as_slice(), size.as_slice(), system.dof()) {
                return None;
            }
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
        // |terms| of every moved entry beside it, for the cancellation check.
        let (mut m_size, mut k_size) = (None, None);
        for (delta, [dm, _, dk]) in moves {
            for (target, size, d, base) in [
                (&mut m, &mut m_size, dm, self.base.mass()),
                (&mut k, &mut k_size, dk, self.base.stiffness()),
            ] {
                if let Some(d) = d {
                    let target = target.get_or_insert_with(|| base.clone());
                    let size = size.get_or_insert_with(|| target.abs());
                    add_move(target.as_mut_slice(), size.as_mut_slice(), *delta, d);
                }
            }
        }
        let n = self.base.dof();
        for (matrix, size) in [(&m, &m_size), (&k, &k_size)] {
            if let (Some(matrix), Some(size)) = (matrix, size) {
                if !keeps_digits(matrix.as_slice(), size.as_slice(), n) {
                    return None;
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

/// A fast-route entry may lose at most this factor to cancellation (about 4 of its 16
/// digits, 2e-12 relative, to stay within 1e-9 of the rebuilt model).
const CANCELLATION: f64 = 1e4;

/// `target` += `delta` `d` entry by entry, `size` += |`delta` `d`| (the entries' |terms|).
fn add_move(target: &mut [f64], size: &mut [f64], delta: f64, d: &DMatrix<f64>) {
    for ((t, s), x) in target.iter_mut().zip(size.iter_mut()).zip(d.iter()) {
        let term = delta * x;
        *t += term;
        *s += term.abs();
    }
}

/// Whether the n × n `matrix` (column-major), each entry a sum of terms of total magnitude
/// `size`, keeps its digits at the scale of its own diagonal (M, C and K are semidefinite,
/// |a_ij| ≤ √(a_ii a_jj)): |terms|_ij ≤ [`CANCELLATION`] √|a_ii a_jj|. A move that takes a
/// parameter from its model value to a far smaller one (a body mass of 144 kg to 6.4e-7 kg:
/// M₀ + Δp ∂M/∂p = 144 − 143.99999936) cancels all but the last digits of the sum, as does a
/// damping taken to zero (C's diagonal then is rounding), and the rebuilt route answers
/// instead.
fn keeps_digits(matrix: &[f64], size: &[f64], n: usize) -> bool {
    matrix.len() == n * n
        && size.len() == n * n
        && size.iter().enumerate().all(|(index, s)| {
            let (i, j) = (index % n, index / n);
            *s <= CANCELLATION * (matrix[i * n + i] * matrix[j * n + j]).abs().sqrt()
        })
}
