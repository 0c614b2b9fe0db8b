//! The 3-DOF fast path on fixed-size matrices (`SMatrix`): the same analyses as the general
//! path, closed-form characteristic polynomials (the paper's eqs. 7 and 11) and null vectors
//! from the adjugate (cross products of two rows: two of the equations of eqs. 10/15).
//! Analysis II's Newton route is the general one ([`crate::damped_modes_newton`]): its
//! iteration compiled for n = 3, not a second algorithm. [`System3::analyze`] allocates
//! nothing unless that route declines.

use nalgebra::{Complex, ComplexField, Matrix3, Matrix6, Schur, SymmetricEigen, Vector3};

use crate::ModalOptions;
use crate::damped::Regime;
use crate::error::ModalError;
use crate::shapes::{Normalization, normalize};

/// A 3-DOF system on fixed-size matrices: M (symmetric positive definite), C, K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct System3 {
    /// Mass matrix M.
    pub mass: Matrix3<f64>,
    /// Damping matrix C.
    pub damping: Matrix3<f64>,
    /// Stiffness matrix K.
    pub stiffness: Matrix3<f64>,
    /// Gravity load f_g.
    pub gravity_load: Vector3<f64>,
}

/// A natural mode of [`System3`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UndampedMode3 {
    /// ω_0 \[rad/s\].
    pub omega: f64,
    /// Shape, scaled as `normalization` says.
    pub shape: Vector3<f64>,
    /// How `shape` is scaled.
    pub normalization: Normalization,
    /// The shape scaled so that φᵀ M φ = 1 (same sign as `shape`).
    pub mass_normalized: Vector3<f64>,
}

/// A damped eigenvalue of [`System3`] (one per conjugate pair or real eigenvalue).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedMode3 {
    /// s = −h + iω*.
    pub eigenvalue: Complex<f64>,
    /// Its regime.
    pub regime: Regime,
    /// Complex mode coefficients.
    pub shape: Vector3<Complex<f64>>,
    /// How `shape` is scaled.
    pub normalization: Normalization,
}

/// Up to six damped entries (three pairs … six real eigenvalues), ascending ω_n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedModes3 {
    entries: [DampedMode3; 6],
    len: usize,
}

impl DampedModes3 {
    /// The entries.
    #[must_use]
    pub fn as_slice(&self) -> &[DampedMode3] {
        &self.entries[..self.len]
    }
}

/// Static equilibrium and analyses I and II of a [`System3`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalAnalysis3 {
    /// q_st from K q_st = f_g.
    pub static_equilibrium: Vector3<f64>,
    /// Analysis I, ascending.
    pub undamped: [UndampedMode3; 3],
    /// Analysis II.
    pub damped: DampedModes3,
}

impl System3 {
    /// The fixed-size copy of a 3-DOF [`roverdyn_linear::LinearSystem`]; `None` for other sizes.
    #[must_use]
    pub fn from_linear(system: &roverdyn_linear::LinearSystem) -> Option<Self> {
        (system.dof() == 3).then(|| Self {
            mass: Matrix3::from_fn(|i, j| system.mass()[(i, j)]),
            damping: Matrix3::from_fn(|i, j| system.damping()[(i, j)]),
            stiffness: Matrix3::from_fn(|i, j| system.stiffness()[(i, j)]),
            gravity_load: Vector3::from_fn(|i, _| system.gravity_load()[i]),
        })
    }

    /// P(s) = M s² + C s + K, entry by entry in scalar arithmetic.
    fn quadratic_at(&self, s: Complex<f64>) -> Matrix3<Complex<f64>> {
        let s2 = s * s;
        Matrix3::from_fn(|i, j| {
            let (m, c, k) = (
                self.mass[(i, j)],
                self.damping[(i, j)],
                self.stiffness[(i, j)],
            );
            Complex::new(m * s2.re + c * s.re + k, m * s2.im + c * s.im)
        })
    }

    /// The Newton ratio det P(s) / (det P)'(s) of P(s) = M s² + C s + K, P' = 2 M s + C, in
    /// scalar complex arithmetic ([`newton_ratio`]).
    fn quadratic_newton_ratio(&self, s: Complex<f64>) -> Complex<f64> {
        let two_s = s * 2.0;
        let derivative = Matrix3::from_fn(|i, j| {
            Complex::new(
                self.mass[(i, j)] * two_s.re + self.damping[(i, j)],
                self.mass[(i, j)] * two_s.im,
            )
        });
        newton_ratio(&self.quadratic_at(s), &derivative)
    }

    /// L⁻¹ for the Cholesky factor M = L Lᵀ.
    fn inverse_mass_factor(&self) -> Result<Matrix3<f64>, ModalError> {
        self.mass
            .cholesky()
            .and_then(|ch| ch.l().try_inverse())
            .ok_or(ModalError::NotPositiveDefinite { matrix: "mass" })
    }

    /// Route (a) of analysis I: Cholesky reduction and the symmetric eigenproblem.
    ///
    /// # Errors
    /// [`ModalError::NotPositiveDefinite`] for M, [`ModalError::NonPositiveEigenvalue`] if K is
    /// not positive definite.
    pub fn undamped_eigen(&self, options: &ModalOptions) -> Result<[UndampedMode3; 3], ModalError> {
        let l_inv = self.inverse_mass_factor()?;
        let reduced = l_inv * self.stiffness * l_inv.transpose();
        let eig = SymmetricEigen::new((reduced + reduced.transpose()) * 0.5);
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let mut out = [UndampedMode3 {
            omega: 0.0,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
            mass_normalized: Vector3::zeros(),
        }; 3];
        for (slot, &j) in out.iter_mut().zip(&order) {
            let lambda = eig.eigenvalues[j];
            if lambda <= 0.0 {
                return Err(crate::error::non_positive_eigenvalue(
                    "fixed-size symmetric eigenproblem",
                    lambda,
                    self.mass.diagonal().iter().copied(),
                    self.stiffness.diagonal().iter().copied(),
                ));
            }
            let phi = l_inv.transpose() * eig.eigenvectors.column(j);
            *slot = self.undamped_mode(lambda, &phi, options);
        }
        Ok(out)
    }

    /// Route (b) of analysis I: the cubic det(K − λM) = c0 + c1 λ + c2 λ² + c3 λ³ in closed
    /// form, its three real roots (`cubic_positive_roots`: the largest by the trigonometric
    /// formula, the smallest by the same formula on the reversed cubic, the middle one by
    /// Vieta's product, so that each is accurate relative to itself however far apart they
    /// are), each polished by one Newton step on det(K − λM) evaluated from the matrices
    /// (det P / tr(adj(P) P'), Jacobi's formula), and the shapes as null vectors of K − λM
    /// (eq. 10: the largest column of the adjugate), a mode decades below the largest then
    /// polished as [`crate::ModalBasis`] polishes its own (one inverse-iteration step). The cubic's coefficients lose digits to
    /// cancellation: its roots are off by up to 5e-14 relative on variants of the paper's
    /// platform, 2e-16 after the step; the Newton route of analysis II works in the basis of
    /// these shapes and needs them that close. (All three roots from one trigonometric formula
    /// lost the two small ones when the third is far above them — a body mass of 6.4e-7 kg on
    /// the paper's platform gave ω₁ = 0.42 rad/s for 30.15.)
    ///
    /// # Errors
    /// [`ModalError::NonPositiveEigenvalue`].
    pub fn undamped_polynomial(
        &self,
        options: &ModalOptions,
    ) -> Result<[UndampedMode3; 3], ModalError> {
        let c = determinant_coefficients(&[self.stiffness, -self.mass]);
        let mut lambdas = cubic_positive_roots([c[0], c[1], c[2], c[3]]).map(|lambda| {
            let step = newton_ratio(&(self.stiffness - self.mass * lambda), &-self.mass);
            if step.is_finite() {
                lambda - step
            } else {
                lambda
            }
        });
        lambdas.sort_by(f64::total_cmp);
        if let Some(bad) = lambdas.iter().find(|l| l.is_nan() || **l <= 0.0) {
            return Err(ModalError::NonPositiveEigenvalue {
                route: "fixed-size cubic",
                value: *bad,
            });
        }
        // The shapes by rows; a mode decades below the largest is polished as the general
        // basis polishes its own (one step of inverse iteration on the pencil).
        let mut phi = [0.0; 9];
        for (row, lambda) in phi.chunks_exact_mut(3).zip(lambdas) {
            row.copy_from_slice(null_vector3(&(self.stiffness - self.mass * lambda)).as_slice());
        }
        crate::undamped::polish_graded(
            self.mass.as_slice(),
            self.stiffness.as_slice(),
            &mut lambdas,
            &mut phi,
        );
        let mut out = [UndampedMode3 {
            omega: 0.0,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
            mass_normalized: Vector3::zeros(),
        }; 3];
        for ((slot, lambda), row) in out.iter_mut().zip(lambdas).zip(phi.chunks_exact(3)) {
            *slot = self.undamped_mode(lambda, &Vector3::from_column_slice(row), options);
        }
        Ok(out)
    }

    /// Route (a) of analysis II: Schur eigenvalues of the balanced 6 × 6 state matrix, a
    /// lightly damped one polished on det(M s² + C s + K) as the general route polishes its
    /// own, then null vectors of M s² + C s + K.
    ///
    /// # Errors
    /// [`ModalError::NoConvergence`], [`ModalError::UnpairedEigenvalues`].
    pub fn damped_eigen(&self, options: &ModalOptions) -> Result<DampedModes3, ModalError> {
        let l_inv = self.inverse_mass_factor()?;
        let k = l_inv * self.stiffness * l_inv.transpose();
        let c = l_inv * self.damping * l_inv.transpose();
        let rho = (k.trace() / 3.0).sqrt();
        let mut a = Matrix6::zeros();
        a.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(Matrix3::identity() * rho));
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-k / rho));
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&-c);
        let schur = Schur::try_new(a, f64::EPSILON, 1200).ok_or(ModalError::NoConvergence {
            solver: "fixed-size real Schur decomposition",
            iterations: 1200,
            last_correction: f64::NAN,
        })?;
        let eig = schur.complex_eigenvalues();
        let mut eigenvalues: [Complex<f64>; 6] = std::array::from_fn(|i| eig[i]);
        // A spectrum decades wide: the small eigenvalues from the reversed pencil, as the
        // general route takes them (rare: the matrices are copied only then).
        let (lo, hi) = eigenvalues
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), s| {
                (lo.min(s.norm()), hi.max(s.norm()))
            });
        if lo < crate::damped::GRADED_SPECTRUM * hi {
            let dynamic =
                |m: &Matrix3<f64>| nalgebra::DMatrix::from_column_slice(3, 3, m.as_slice());
            crate::damped::refine_graded(
                &mut eigenvalues,
                &dynamic(&self.mass),
                &dynamic(&self.damping),
                &dynamic(&self.stiffness),
            );
        }
        // A lightly damped mode's Re s, polished on the determinant as the general route's.
        crate::damped::polish_light_damping(
            |s| {
                Some(self.quadratic_newton_ratio(s))
                    .filter(|r| r.re.is_finite() && r.im.is_finite())
            },
            &mut eigenvalues,
        );
        self.modes_from(eigenvalues, "fixed-size state-space eigenproblem", options)
    }

    /// Route (b) of analysis II: the sextic det(M s² + C s + K) in closed form (eq. 11), its
    /// roots by Aberth–Ehrlich, one polishing sweep with the exact ratio det P / (det P)'
    /// from the adjugate, and null vectors as cross products.
    ///
    /// # Errors
    /// [`ModalError::NoConvergence`], [`ModalError::UnpairedEigenvalues`].
    pub fn damped_polynomial(&self, options: &ModalOptions) -> Result<DampedModes3, ModalError> {
        let c = determinant_coefficients(&[self.stiffness, self.damping, self.mass]);
        let found = crate::polynomial::aberth(&c)?;
        let mut roots: [Complex<f64>; 6] = std::array::from_fn(|i| found[i]);
        crate::polynomial::aberth_sweep(&mut roots, |s| self.quadratic_newton_ratio(s));
        self.modes_from(roots, "fixed-size characteristic polynomial", options)
    }

    fn undamped_mode(
        &self,
        lambda: f64,
        phi: &Vector3<f64>,
        options: &ModalOptions,
    ) -> UndampedMode3 {
        let (shape, normalization) = normalize(*phi, options.normalization_tolerance);
        let modal_mass = (shape.transpose() * self.mass * shape)[0];
        UndampedMode3 {
            omega: lambda.sqrt(),
            shape,
            normalization,
            mass_normalized: shape / modal_mass.sqrt(),
        }
    }

    /// Analysis II by the Newton route from the undamped modes: [`crate::damped_modes_newton`]
    /// itself at n = 3 — the same compiled iteration, tolerances and acceptance tests, on the
    /// same basis (the modes' `mass_normalized` shapes and λ_j = ω_j²), so the same bits from
    /// the same modes — with its results in arrays (nothing allocated); when it declines, the
    /// Schur route ([`System3::damped_eigen`]), as the general route falls back to its own.
    ///
    /// # Errors
    /// As [`System3::damped_eigen`] on fallback.
    pub fn damped_newton(
        &self,
        undamped: &[UndampedMode3; 3],
        options: &ModalOptions,
    ) -> Result<DampedModes3, ModalError> {
        let phi: [f64; 9] = std::array::from_fn(|k| undamped[k / 3].mass_normalized[k % 3]);
        let lambda = undamped.map(|m| m.omega * m.omega);
        let mut values = [Complex::new(0.0, 0.0); 3];
        let mut vectors = [Complex::new(0.0, 0.0); 9];
        if crate::newton::damped_roots_into(
            self.damping.as_slice(),
            &phi,
            &lambda,
            options,
            &mut values,
            &mut vectors,
        )
        .is_none()
        {
            return self.damped_eigen(options);
        }
        let mut entries = [DampedMode3 {
            eigenvalue: Complex::new(0.0, 0.0),
            regime: Regime::Subcritical,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
        }; 6];
        for ((slot, &eigenvalue), q) in entries.iter_mut().zip(&values).zip(vectors.chunks_exact(3))
        {
            let (shape, normalization) = normalize(
                Vector3::from_column_slice(q),
                options.normalization_tolerance,
            );
            *slot = DampedMode3 {
                eigenvalue,
                regime: Regime::Subcritical,
                shape,
                normalization,
            };
        }
        entries[..3].sort_by(|a, b| crate::damped::ascending(&a.eigenvalue, &b.eigenvalue));
        Ok(DampedModes3 { entries, len: 3 })
    }

    fn modes_from(
        &self,
        eigenvalues: [Complex<f64>; 6],
        route: &'static str,
        options: &ModalOptions,
    ) -> Result<DampedModes3, ModalError> {
        let classified =
            crate::damped::classify(eigenvalues.to_vec(), options.critical_tolerance, route)?;
        let blank = DampedMode3 {
            eigenvalue: Complex::new(0.0, 0.0),
            regime: Regime::Subcritical,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
        };
        let mut entries = [blank; 6];
        for (slot, &(s, regime)) in entries.iter_mut().zip(&classified) {
            let raw = null_vector3(&self.quadratic_at(s));
            let (shape, normalization) = normalize(raw, options.normalization_tolerance);
            *slot = DampedMode3 {
                eigenvalue: s,
                regime,
                shape,
                normalization,
            };
        }
        Ok(DampedModes3 {
            entries,
            len: classified.len(),
        })
    }

    /// Static equilibrium, analysis I (closed-form cubic; the eigen route for repeated
    /// frequencies) and analysis II (the Newton route from the undamped modes,
    /// [`System3::damped_newton`]; the Schur route when it declines): the fastest accurate
    /// combination in the `modal` benchmark (BENCHMARKS.md).
    ///
    /// # Errors
    /// As the routes.
    pub fn analyze(&self, options: &ModalOptions) -> Result<ModalAnalysis3, ModalError> {
        let static_equilibrium = self
            .stiffness
            .cholesky()
            .map(|ch| ch.solve(&self.gravity_load))
            .ok_or(ModalError::NotPositiveDefinite {
                matrix: "stiffness",
            })?;
        // The closed-form cubic is the fastest undamped route; a (nearly) repeated frequency,
        // where one null vector does not span the eigenspace, goes to the eigen route.
        let polynomial = self.undamped_polynomial(options)?;
        let separated = polynomial
            .windows(2)
            .all(|w| w[1].omega - w[0].omega > 1e-6 * w[1].omega);
        let undamped = if separated {
            polynomial
        } else {
            self.undamped_eigen(options)?
        };
        let damped = self.damped_newton(&undamped, options)?;
        Ok(ModalAnalysis3 {
            static_equilibrium,
            undamped,
            damped,
        })
    }
}

/// det of Σ_k A_k s^k for 3 × 3 A_k, ascending coefficients, by the cofactor expansion.
fn determinant_coefficients<const D: usize>(a: &[Matrix3<f64>; D]) -> [f64; 7] {
    let p = |i: usize, j: usize| -> [f64; 3] {
        std::array::from_fn(|k| if k < D { a[k][(i, j)] } else { 0.0 })
    };
    let mul = |x: [f64; 3], y: [f64; 3]| -> [f64; 5] {
        let mut o = [0.0; 5];
        for i in 0..3 {
            for j in 0..3 {
                o[i + j] += x[i] * y[j];
            }
        }
        o
    };
    let mul53 = |x: [f64; 5], y: [f64; 3]| -> [f64; 7] {
        let mut o = [0.0; 7];
        for i in 0..5 {
            for j in 0..3 {
                o[i + j] += x[i] * y[j];
            }
        }
        o
    };
    let minor = |r: [usize; 2], c: [usize; 2]| {
        let (x, y) = (
            mul(p(r[0], c[0]), p(r[1], c[1])),
            mul(p(r[0], c[1]), p(r[1], c[0])),
        );
        std::array::from_fn::<f64, 5, _>(|k| x[k] - y[k])
    };
    let t0 = mul53(minor([1, 2], [1, 2]), p(0, 0));
    let t1 = mul53(minor([1, 2], [0, 2]), p(0, 1));
    let t2 = mul53(minor([1, 2], [0, 1]), p(0, 2));
    std::array::from_fn(|k| t0[k] - t1[k] + t2[k])
}

/// The three roots of c0 + c1 x + c2 x² + c3 x³ when they are real and positive (a symmetric
/// definite pencil's det(K − λM) has them; c0 = det K > 0, c3 = −det M < 0), each accurate
/// relative to itself: the largest by the trigonometric formula ([`largest_real_root`]), the
/// smallest as the reciprocal of the largest root of the reversed cubic c3 + c2 y + c1 y² +
/// c0 y³ (y = 1/x), the middle one from Vieta's product x₁x₂x₃ = −c0/c3. The trigonometric
/// formula's other two roots are 2r cos(φ ∓ 2π/3) − a/3: differences of terms of the largest
/// root's size, and with cos(3φ) near ±1 (two roots close beside a far one) φ carries √ε of
/// error — the small roots of a pencil whose frequencies are far apart came out wrong in
/// every digit.
fn cubic_positive_roots(c: [f64; 4]) -> [f64; 3] {
    let largest = largest_real_root(c);
    let smallest = 1.0 / largest_real_root([c[3], c[2], c[1], c[0]]);
    let middle = -c[0] / c[3] / (largest * smallest);
    [smallest, middle, largest]
}

/// The largest of the three real roots of c0 + c1 x + c2 x² + c3 x³ by the trigonometric
/// formula: x = 2r cos φ − a/3 with φ = acos(arg)/3 ∈ [0, π/3], where cos is flat, so the
/// √ε error of φ at arg = ±1 costs only ε.
fn largest_real_root(c: [f64; 4]) -> f64 {
    let (a, b, cc) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + cc;
    let r = (-p / 3.0).max(0.0).sqrt();
    let arg = if r > 0.0 {
        (-q / (2.0 * r * r * r)).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    2.0 * r * (arg.acos() / 3.0).cos() - a / 3.0
}

/// adj(P), the transposed cofactors: P adj(P) = det P · I.
fn adjugate<T: ComplexField<RealField = f64> + Copy>(p: &Matrix3<T>) -> Matrix3<T> {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        p[(r0, c0)] * p[(r1, c1)] - p[(r0, c1)] * p[(r1, c0)]
    };
    Matrix3::from_fn(|i, j| c(j, i))
}

/// The Newton ratio det P / (det P)' of a matrix function P at one point from P and its
/// derivative P' there: det P / tr(adj(P) P') (Jacobi's formula); 0 where the trace
/// vanishes. Real for analysis I's K − λM, complex for analysis II's M s² + C s + K.
fn newton_ratio<T: ComplexField<RealField = f64> + Copy>(
    p: &Matrix3<T>,
    derivative: &Matrix3<T>,
) -> T {
    let adj = adjugate(p);
    let mut trace = T::zero();
    for i in 0..3 {
        for j in 0..3 {
            trace += adj[(i, j)] * derivative[(j, i)];
        }
    }
    let det = p[(0, 0)] * adj[(0, 0)] + p[(0, 1)] * adj[(1, 0)] + p[(0, 2)] * adj[(2, 0)];
    if trace.modulus_squared() > 0.0 {
        det / trace
    } else {
        T::zero()
    }
}

/// Null vector of a rank-2 3 × 3 matrix A: the column of adj(A) of largest norm (A adj(A) =
/// det A · I = 0, and each column is ± the cross product of two rows of A, which are orthogonal
/// to the null vector: two of the equations of eqs. 10 and 15).
fn null_vector3<T: ComplexField<RealField = f64> + Copy>(a: &Matrix3<T>) -> Vector3<T> {
    let adj = adjugate(a);
    let mut best = adj.column(2).into_owned();
    for j in [1, 0] {
        let v = adj.column(j).into_owned();
        if v.norm_squared() > best.norm_squared() {
            best = v;
        }
    }
    best
}
