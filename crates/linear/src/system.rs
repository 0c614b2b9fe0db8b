//! [`LinearSystem`]: M, C, K and the input matrices, checked; static equilibrium; state space.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use roverdyn_lagrange::{DerivationOptions, EquationsOfMotion, derive_equations};
use roverdyn_model::Platform;

use crate::error::LinearError;

/// Relative tolerance of the symmetry check: |A_ij − A_ji| ≤ `SYMMETRY_TOLERANCE` · max |A|.
/// The same relative tolerance bounds the negative eigenvalues C may have from rounding.
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// A checked linear system `M q'' + C q' + K q = B_u u + B_v u' + f_g` with n degrees of
/// freedom and N road inputs.
///
/// Invariants: M, C, K are n × n, symmetric (to [`SYMMETRY_TOLERANCE`]) and finite; M and K
/// are positive definite; C is positive semidefinite; B_u, B_v are n × N; f_g has n entries.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    road_displacement_input: DMatrix<f64>,
    road_velocity_input: DMatrix<f64>,
    gravity_load: DVector<f64>,
    mass_factor: DMatrix<f64>,
    /// K = L_K L_Kᵀ, from the definiteness check (for the static equilibrium).
    stiffness_factor: DMatrix<f64>,
}

/// The first-order form `x' = A x + B_u u + B_v u'` with x = (q, q').
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (2n × 2n).
    pub a: DMatrix<f64>,
    /// `[0; M⁻¹ B_u]` (2n × N).
    pub road_displacement_input: DMatrix<f64>,
    /// `[0; M⁻¹ B_v]` (2n × N).
    pub road_velocity_input: DMatrix<f64>,
}

impl LinearSystem {
    /// The platform's linear system, with M, C, K and the input matrices derived from its
    /// energies (`roverdyn-lagrange`, small-angle kinematics).
    ///
    /// # Errors
    /// None for a valid [`Platform`] in practice; the checks of [`LinearSystem::new`] still run.
    pub fn from_platform(platform: &Platform) -> Result<Self, LinearError> {
        Self::from_equations(derive_equations(platform, &DerivationOptions::default()))
    }

    /// The linear system of derived or assembled equations of motion.
    ///
    /// # Errors
    /// As [`LinearSystem::new`].
    pub fn from_equations(e: EquationsOfMotion) -> Result<Self, LinearError> {
        Self::new(
            e.mass,
            e.damping,
            e.stiffness,
            e.road_displacement_input,
            e.road_velocity_input,
            e.gravity_load,
        )
    }

    /// A linear system from its matrices (any n ≥ 1, any N ≥ 0).
    ///
    /// # Errors
    /// [`LinearError::Shape`], [`LinearError::NotFinite`], [`LinearError::NotSymmetric`],
    /// [`LinearError::NotPositiveDefinite`] (M or K), [`LinearError::DampingNotSemidefinite`].
    pub fn new(
        mass: DMatrix<f64>,
        damping: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        road_displacement_input: DMatrix<f64>,
        road_velocity_input: DMatrix<f64>,
        gravity_load: DVector<f64>,
    ) -> Result<Self, LinearError> {
        let n = mass.nrows();
        let n_u = road_displacement_input.ncols();
        shape("mass", &mass, n, n)?;
        shape("damping", &damping, n, n)?;
        shape("stiffness", &stiffness, n, n)?;
        shape("road_displacement_input", &road_displacement_input, n, n_u)?;
        shape("road_velocity_input", &road_velocity_input, n, n_u)?;
        shape(
            "gravity_load",
            &DMatrix::from_column_slice(gravity_load.len(), 1, gravity_load.as_slice()),
            n,
            1,
        )?;
        for (name, m) in [
            ("mass", &mass),
            ("damping", &damping),
            ("stiffness", &stiffness),
            ("road_displacement_input", &road_displacement_input),
            ("road_velocity_input", &road_velocity_input),
        ] {
            finite(name, m)?;
        }
        finite(
            "gravity_load",
            &DMatrix::from_column_slice(n, 1, gravity_load.as_slice()),
        )?;
        for (name, m) in [
            ("mass", &mass),
            ("damping", &damping),
            ("stiffness", &stiffness),
        ] {
            symmetric(name, m)?;
        }
        let mass_factor = positive_definite("mass", &mass)?;
        let stiffness_factor = positive_definite("stiffness", &stiffness)?;
        semidefinite(&damping)?;
        Ok(Self {
            mass,
            damping,
            stiffness,
            road_displacement_input,
            road_velocity_input,
            gravity_load,
            mass_factor,
            stiffness_factor,
        })
    }

    /// The same system with the mass matrix replaced (e.g. the tower's inertia at other
    /// angles: K, C and the inputs do not depend on them); only the new M is checked, and
    /// positive definiteness by its Cholesky factorization alone (the eigenvalues are
    /// computed only for the message when that fails).
    ///
    /// # Errors
    /// [`LinearError::Shape`], [`LinearError::NotFinite`], [`LinearError::NotSymmetric`],
    /// [`LinearError::NotPositiveDefinite`] for the new M.
    pub fn with_mass(&self, mass: DMatrix<f64>) -> Result<Self, LinearError> {
        let n = self.dof();
        shape("mass", &mass, n, n)?;
        finite("mass", &mass)?;
        symmetric("mass", &mass)?;
        let mass_factor = match mass.clone().cholesky() {
            Some(ch) if ch.l_dirty().diagonal().iter().all(|d| *d > 0.0) => ch.l(),
            _ => positive_definite("mass", &mass)?,
        };
        Ok(Self {
            mass,
            mass_factor,
            ..self.clone()
        })
    }

    /// Whether `damping` may replace this system's C: n × n, finite, symmetric, positive
    /// semidefinite (the checks of [`LinearSystem::with_damping`], without building a system).
    ///
    /// # Errors
    /// As [`LinearSystem::with_damping`].
    pub fn check_damping(&self, damping: &DMatrix<f64>) -> Result<(), LinearError> {
        let n = self.dof();
        shape("damping", damping, n, n)?;
        finite("damping", damping)?;
        symmetric("damping", damping)?;
        semidefinite(damping)
    }

    /// The same system with the damping matrix replaced (a design variant: the inputs B_v
    /// follow the dampers and are kept as they are, which a modal analysis does not use); only
    /// the new C is checked (symmetric, positive semidefinite).
    ///
    /// # Errors
    /// [`LinearError::Shape`], [`LinearError::NotFinite`], [`LinearError::NotSymmetric`],
    /// [`LinearError::DampingNotSemidefinite`] for the new C.
    pub fn with_damping(&self, damping: DMatrix<f64>) -> Result<Self, LinearError> {
        self.check_damping(&damping)?;
        Ok(Self {
            damping,
            ..self.clone()
        })
    }

    /// The same system with the stiffness matrix replaced (a design variant: B_u and the
    /// static load are kept, which a modal analysis does not use); only the new K is checked
    /// (symmetric, positive definite).
    ///
    /// # Errors
    /// [`LinearError::Shape`], [`LinearError::NotFinite`], [`LinearError::NotSymmetric`],
    /// [`LinearError::NotPositiveDefinite`] for the new K.
    pub fn with_stiffness(&self, stiffness: DMatrix<f64>) -> Result<Self, LinearError> {
        let n = self.dof();
        shape("stiffness", &stiffness, n, n)?;
        finite("stiffness", &stiffness)?;
        symmetric("stiffness", &stiffness)?;
        let stiffness_factor = positive_definite("stiffness", &stiffness)?;
        Ok(Self {
            stiffness,
            stiffness_factor,
            ..self.clone()
        })
    }

    /// Number of degrees of freedom n.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.mass.nrows()
    }

    /// Mass matrix M (symmetric positive definite).
    #[must_use]
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// Damping matrix C (symmetric positive semidefinite).
    #[must_use]
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// Stiffness matrix K (symmetric positive definite).
    #[must_use]
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// Road-displacement input matrix B_u (n × N).
    #[must_use]
    pub fn road_displacement_input(&self) -> &DMatrix<f64> {
        &self.road_displacement_input
    }

    /// Road-velocity input matrix B_v (n × N).
    #[must_use]
    pub fn road_velocity_input(&self) -> &DMatrix<f64> {
        &self.road_velocity_input
    }

    /// Gravity load f_g (n).
    #[must_use]
    pub fn gravity_load(&self) -> &DVector<f64> {
        &self.gravity_load
    }

    /// The lower-triangular Cholesky factor L of M = L Lᵀ.
    #[must_use]
    pub fn mass_cholesky_factor(&self) -> &DMatrix<f64> {
        &self.mass_factor
    }

    /// The same system with C = 0: the conservative model of analysis I.
    #[must_use]
    pub fn conservative(&self) -> Self {
        let mut copy = self.clone();
        copy.damping.fill(0.0);
        copy.road_velocity_input.fill(0.0);
        copy
    }

    /// Static equilibrium q_st from `K q_st = f_g` (paper eq. 6): the displacement under
    /// gravity from the unloaded configuration \[m, rad, rad\]; y_st < 0 (the platform sinks).
    #[must_use]
    pub fn static_equilibrium(&self) -> DVector<f64> {
        // By K's Cholesky factor from the definiteness check: L y = f_g, then Lᵀ q = y.
        let mut q = self.gravity_load.clone();
        self.stiffness_factor
            .solve_lower_triangular_unchecked_mut(&mut q);
        self.stiffness_factor
            .ad_solve_lower_triangular_unchecked_mut(&mut q);
        q
    }

    /// The first-order form with x = (q, q').
    #[must_use]
    pub fn state_space(&self) -> StateSpace {
        let n = self.dof();
        let n_u = self.road_displacement_input.ncols();
        let l = &self.mass_factor;
        let m_inv = |b: &DMatrix<f64>| {
            let y = l
                .solve_lower_triangular(b)
                .expect("L has a positive diagonal");
            l.transpose()
                .solve_upper_triangular(&y)
                .expect("L has a positive diagonal")
        };
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n))
            .copy_from(&-m_inv(&self.stiffness));
        a.view_mut((n, n), (n, n)).copy_from(&-m_inv(&self.damping));
        let lift = |b: &DMatrix<f64>| {
            let mut out = DMatrix::zeros(2 * n, n_u);
            out.view_mut((n, 0), (n, n_u)).copy_from(&m_inv(b));
            out
        };
        StateSpace {
            a,
            road_displacement_input: lift(&self.road_displacement_input),
            road_velocity_input: lift(&self.road_velocity_input),
        }
    }
}

fn shape(
    matrix: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LinearError> {
    if m.nrows() == rows && m.ncols() == cols && rows > 0 {
        Ok(())
    } else {
        Err(LinearError::Shape {
            matrix,
            expected_rows: rows.max(1),
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

fn finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), LinearError> {
    for col in 0..m.ncols() {
        for row in 0..m.nrows() {
            let value = m[(row, col)];
            if !value.is_finite() {
                return Err(LinearError::NotFinite {
                    matrix,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn symmetric(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), LinearError> {
    let tolerance = SYMMETRY_TOLERANCE * m.amax();
    let n = m.nrows();
    for row in 0..n {
        for col in row + 1..n {
            let difference = (m[(row, col)] - m[(col, row)]).abs();
            if difference > tolerance {
                return Err(LinearError::NotSymmetric {
                    matrix,
                    row,
                    col,
                    difference,
                    tolerance,
                });
            }
        }
    }
    Ok(())
}

/// C ⪰ 0 to rounding: its smallest eigenvalue is not below −[`SYMMETRY_TOLERANCE`] times the
/// largest magnitude. First a Cholesky factorization of C + τ d I (d = max |c_ii| ≤ ‖C‖₂,
/// τ = [`SYMMETRY_TOLERANCE`]): if it succeeds, λ_min(C) > −τ d ≥ −τ ‖C‖₂ and C passes
/// (n³/6 operations, the common case of a sweep); otherwise the eigenvalues decide.
fn semidefinite(damping: &DMatrix<f64>) -> Result<(), LinearError> {
    let n = damping.nrows();
    let d = damping
        .diagonal()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if d > 0.0 {
        let shifted = DMatrix::from_fn(n, n, |i, j| {
            damping[(i, j)] + if i == j { SYMMETRY_TOLERANCE * d } else { 0.0 }
        });
        if let Some(ch) = shifted.cholesky()
            && ch.l_dirty().diagonal().iter().all(|p| *p > 0.0)
        {
            return Ok(());
        }
    }
    let eig = eigenvalues(damping);
    let scale = eig.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
    if min < -SYMMETRY_TOLERANCE * scale {
        return Err(LinearError::DampingNotSemidefinite {
            min_eigenvalue: min,
        });
    }
    Ok(())
}

/// The eigenvalues of the symmetric `m` (checked before): [`crate::symmetric_eigen`] without
/// vectors, nalgebra's `SymmetricEigen` should that not converge. Symmetric, so the
/// column-major storage is also the row-major one.
fn eigenvalues(m: &DMatrix<f64>) -> Vec<f64> {
    match crate::symmetric::symmetric_eigen(m.as_slice().to_vec(), m.nrows(), false) {
        Some(pairs) => pairs.values,
        None => SymmetricEigen::new(m.clone())
            .eigenvalues
            .iter()
            .copied()
            .collect(),
    }
}

/// Cholesky factor L of a symmetric positive definite matrix, or the error with its
/// smallest eigenvalue.
fn positive_definite(matrix: &'static str, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LinearError> {
    let min_eigenvalue = eigenvalues(m).into_iter().fold(f64::INFINITY, f64::min);
    match m.clone().cholesky() {
        Some(ch) if min_eigenvalue > 0.0 => Ok(ch.l()),
        _ => Err(LinearError::NotPositiveDefinite {
            matrix,
            min_eigenvalue,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn paper() -> LinearSystem {
        LinearSystem::from_platform(&Platform::paper()).unwrap()
    }

    #[test]
    fn static_equilibrium_of_the_paper_platform() {
        // Reference: tests/reference/reference.py (mpmath, 30 digits).
        let q = paper().static_equilibrium();
        assert_relative_eq!(q[0], -0.005_473_058_975_438_06, max_relative = 1e-13);
        assert_relative_eq!(q[1], -0.001_261_060_524_906_267, max_relative = 1e-13);
        assert_relative_eq!(q[2], -0.003_153_214_285_714_286, max_relative = 1e-13);
    }

    #[test]
    fn equilibrium_balances_weight_through_the_springs() {
        let sys = paper();
        let q = sys.static_equilibrium();
        let residual = sys.stiffness() * &q - sys.gravity_load();
        assert!(residual.norm() < 1e-10 * sys.gravity_load().norm());
    }

    #[test]
    fn state_matrix_blocks() {
        let sys = paper();
        let ss = sys.state_space();
        assert_relative_eq!(ss.a[(0, 3)], 1.0);
        assert_relative_eq!(ss.a[(3, 0)], -280_000.0 / 144.0, max_relative = 1e-14);
        assert_relative_eq!(
            ss.a[(5, 5)],
            -sys.damping()[(2, 2)] / 35.0,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            ss.road_displacement_input[(3, 0)],
            40_000.0 / 144.0,
            max_relative = 1e-14
        );
    }

    /// The paper's system with M, C, K changed by `edit` (matrix index 0, 1, 2).
    fn with_changed(edit: impl Fn(usize, &mut DMatrix<f64>)) -> Result<LinearSystem, LinearError> {
        let sys = paper();
        let mut m = [
            sys.mass().clone(),
            sys.damping().clone(),
            sys.stiffness().clone(),
        ];
        for (i, a) in m.iter_mut().enumerate() {
            edit(i, a);
        }
        let [mass, damping, stiffness] = m;
        LinearSystem::new(
            mass,
            damping,
            stiffness,
            sys.road_displacement_input().clone(),
            sys.road_velocity_input().clone(),
            sys.gravity_load().clone(),
        )
    }

    #[test]
    fn rejects_asymmetric_indefinite_and_nan() {
        let err = with_changed(|i, a| {
            if i == 2 {
                a[(0, 1)] += 1.0
            }
        })
        .unwrap_err();
        assert!(
            matches!(
                err,
                LinearError::NotSymmetric {
                    matrix: "stiffness",
                    row: 0,
                    col: 1,
                    ..
                }
            ),
            "{err}"
        );
        let err = with_changed(|i, a| {
            if i == 1 {
                a[(1, 1)] = -1.0
            }
        })
        .unwrap_err();
        assert!(
            matches!(err, LinearError::DampingNotSemidefinite { .. }),
            "{err}"
        );
        let err = with_changed(|i, a| {
            if i == 0 {
                a[(2, 2)] = f64::NAN
            }
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "mass[2, 2] must be finite, got NaN");
        let err = with_changed(|i, a| {
            if i == 2 {
                *a = -a.clone()
            }
        })
        .unwrap_err();
        assert!(matches!(
            err,
            LinearError::NotPositiveDefinite {
                matrix: "stiffness",
                ..
            }
        ));
    }

    /// The damping check's boundary: C = 0, a rank-one g gᵀ and an eigenvalue of −1e-13 × the
    /// largest pass (rounding); −1e-11 × the largest and −1e-3 fail, naming the eigenvalue. Both
    /// the Cholesky shortcut and the eigenvalue route are exercised (C = 0 skips the first).
    #[test]
    fn damping_semidefinite_to_the_tolerance() {
        let g = nalgebra::DVector::from_vec(vec![0.3, -1.2, 0.7]);
        let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let q = DMatrix::from_fn(3, 3, |i, j| rotation[(i, j)]);
        let with_eigenvalues = |l: [f64; 3]| {
            &q * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&l)) * q.transpose()
        };
        let symmetric = |a: DMatrix<f64>| (&a + a.transpose()) * 0.5;
        for (c, pass) in [
            (DMatrix::zeros(3, 3), true),
            (&g * g.transpose(), true),
            (symmetric(with_eigenvalues([500.0, 20.0, -5e-11])), true),
            (symmetric(with_eigenvalues([500.0, 20.0, -5e-9])), false),
            (
                symmetric(with_eigenvalues([500.0, 20.0, -1e-3 * 500.0])),
                false,
            ),
        ] {
            let result = paper().with_damping(c.clone());
            assert_eq!(result.is_ok(), pass, "{c}: {:?}", result.err());
            if let Err(LinearError::DampingNotSemidefinite { min_eigenvalue }) = result {
                let expected = nalgebra::SymmetricEigen::new(c).eigenvalues.min();
                assert_relative_eq!(min_eigenvalue, expected, epsilon = 1e-11);
            } else if !pass {
                panic!("expected DampingNotSemidefinite");
            }
        }
    }
}
