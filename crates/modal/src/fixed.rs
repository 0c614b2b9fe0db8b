//! The 3-DOF fast path on fixed-size matrices (`SMatrix`): the same analyses as the general
//! path, with no heap allocation, closed-form characteristic polynomials (the paper's eqs. 7
//! and 11) and null vectors as cross products of two rows (the two equations of eqs. 10/15).

use std::f64::consts::PI;

use nalgebra::{Complex, ComplexField, Matrix3, Matrix6, Schur, SymmetricEigen, Vector3};

use crate::ModalOptions;
use crate::damped::Regime;
use crate::error::ModalError;
use crate::shapes::Normalization;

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

    /// The Newton ratio det P(s) / (det P)'(s) = det P / tr(adj(P) P'), P' = 2 M s + C
    /// (Jacobi's formula), in scalar complex arithmetic; 0 where the trace vanishes.
    fn newton_ratio(&self, s: Complex<f64>) -> Complex<f64> {
        let p = self.quadratic_at(s);
        let adj = adjugate(&p);
        let two_s = s * 2.0;
        let mut trace = Complex::new(0.0, 0.0);
        for i in 0..3 {
            for j in 0..3 {
                let dp = Complex::new(
                    self.mass[(j, i)] * two_s.re + self.damping[(j, i)],
                    self.mass[(j, i)] * two_s.im,
                );
                trace += adj[(i, j)] * dp;
            }
        }
        let det = p[(0, 0)] * adj[(0, 0)] + p[(0, 1)] * adj[(1, 0)] + p[(0, 2)] * adj[(2, 0)];
        if trace.norm_sqr() > 0.0 {
            det / trace
        } else {
            Complex::new(0.0, 0.0)
        }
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
    /// form, its three real roots by the trigonometric formula, one Newton step on the cubic,
    /// and the shapes as cross products of two rows of K − ω²M (eq. 10).
    ///
    /// # Errors
    /// [`ModalError::NonPositiveEigenvalue`].
    pub fn undamped_polynomial(
        &self,
        options: &ModalOptions,
    ) -> Result<[UndampedMode3; 3], ModalError> {
        let c = determinant_coefficients(&[self.stiffness, -self.mass]);
        let mut lambdas = cubic_real_roots([c[0], c[1], c[2], c[3]]);
        lambdas.sort_by(f64::total_cmp);
        let mut out = [UndampedMode3 {
            omega: 0.0,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
            mass_normalized: Vector3::zeros(),
        }; 3];
        for (slot, lambda) in out.iter_mut().zip(lambdas) {
            if lambda.is_nan() || lambda <= 0.0 {
                return Err(ModalError::NonPositiveEigenvalue {
                    route: "fixed-size cubic",
                    value: lambda,
                });
            }
            let phi = null_vector3(&(self.stiffness - self.mass * lambda));
            *slot = self.undamped_mode(lambda, &phi, options);
        }
        Ok(out)
    }

    /// Route (a) of analysis II: Schur eigenvalues of the balanced 6 × 6 state matrix, then
    /// null vectors of M s² + C s + K.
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
        self.modes_from(
            std::array::from_fn(|i| eig[i]),
            "fixed-size state-space eigenproblem",
            options,
        )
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
        crate::polynomial::aberth_sweep(&mut roots, |s| self.newton_ratio(s));
        self.modes_from(roots, "fixed-size characteristic polynomial", options)
    }

    fn undamped_mode(
        &self,
        lambda: f64,
        phi: &Vector3<f64>,
        options: &ModalOptions,
    ) -> UndampedMode3 {
        let (shape, normalization) = normalize3(phi, options.normalization_tolerance);
        let modal_mass = (shape.transpose() * self.mass * shape)[0];
        UndampedMode3 {
            omega: lambda.sqrt(),
            shape,
            normalization,
            mass_normalized: shape / modal_mass.sqrt(),
        }
    }

    /// Analysis II by Newton's method from the undamped modes (light damping): each pair
    /// starts at the first-order estimate s ≈ −h + i √(ω² − h²), h = ½ φᵀCφ for the
    /// mass-normalized mode φ, and is refined by Aberth–Newton sweeps on det(M s² + C s + K)
    /// with the exact ratio det P / (det P)' from the adjugate; the conjugates take part in
    /// the deflation. The roots are accepted only if they converged, are clearly complex and
    /// reproduce the trace and determinant of the state matrix (Σ s = −tr M⁻¹C,
    /// Π s = det K / det M) to 1e-9, so that no root was found twice; otherwise this falls
    /// back to [`System3::damped_eigen`].
    ///
    /// # Errors
    /// As [`System3::damped_eigen`] on fallback.
    pub fn damped_newton(
        &self,
        undamped: &[UndampedMode3; 3],
        options: &ModalOptions,
    ) -> Result<DampedModes3, ModalError> {
        let mut upper: [Complex<f64>; 3] = std::array::from_fn(|j| {
            let phi = undamped[j].mass_normalized;
            let h = 0.5 * (phi.transpose() * self.damping * phi)[0];
            let omega2 = undamped[j].omega * undamped[j].omega;
            Complex::new(-h, (omega2 - h * h).max(0.0).sqrt())
        });
        let ratio = |s: Complex<f64>| self.newton_ratio(s);
        let mut converged = false;
        for _ in 0..12 {
            let mut largest: f64 = 0.0;
            for j in 0..3 {
                let z = upper[j];
                let n = ratio(z);
                let mut repulsion = (z - z.conj()).inv();
                for (i, &zi) in upper.iter().enumerate() {
                    if i != j {
                        repulsion += (z - zi).inv() + (z - zi.conj()).inv();
                    }
                }
                let w = n / (Complex::new(1.0, 0.0) - n * repulsion);
                if w.re.is_finite() && w.im.is_finite() {
                    upper[j] = z - w;
                    largest = largest.max((w.norm_sqr() / upper[j].norm_sqr()).sqrt());
                }
            }
            // Aberth's iteration converges cubically near simple roots: a sweep that corrects
            // by δ leaves an error of order δ³, so δ ≤ 1e-5 (relative) means the updated roots
            // are at rounding level (on the paper's platform: δ = 1.5e-5, then 2e-14).
            if largest <= 1e-5 {
                converged = true;
                break;
            }
        }
        // A start may converge to the conjugate of its pair; the set of six is what counts.
        for z in &mut upper {
            if z.im < 0.0 {
                *z = z.conj();
            }
        }
        let all: [Complex<f64>; 6] =
            std::array::from_fn(|i| if i < 3 { upper[i] } else { upper[i - 3].conj() });
        let sum: f64 = all.iter().map(|s| s.re).sum();
        let product = all.iter().fold(Complex::new(1.0, 0.0), |p, s| p * s);
        let trace_m_inv_c = self
            .mass
            .try_inverse()
            .map_or(f64::NAN, |mi| (mi * self.damping).trace());
        let det_ratio = self.stiffness.determinant() / self.mass.determinant();
        let magnitude: f64 = all.iter().map(|s| s.norm()).sum();
        let vieta = (sum + trace_m_inv_c).abs() <= 1e-9 * magnitude
            && (product.re - det_ratio).abs() <= 1e-9 * det_ratio;
        let complex = upper
            .iter()
            .all(|s| s.im > 0.0 && s.im * s.im > options.critical_tolerance.powi(2) * s.norm_sqr());
        if converged && vieta && complex {
            // Three clearly complex pairs: all subcritical, no classification needed.
            upper.sort_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()));
            Ok(self.modes_from_subcritical(&upper, options))
        } else {
            self.damped_eigen(options)
        }
    }

    /// Entries for three subcritical pairs (upper members, already sorted), with their shapes.
    fn modes_from_subcritical(
        &self,
        upper: &[Complex<f64>; 3],
        options: &ModalOptions,
    ) -> DampedModes3 {
        let mut entries = [DampedMode3 {
            eigenvalue: Complex::new(0.0, 0.0),
            regime: Regime::Subcritical,
            shape: Vector3::zeros(),
            normalization: Normalization::Bounce,
        }; 6];
        for (slot, &s) in entries.iter_mut().zip(upper) {
            let raw = null_vector3(&self.quadratic_at(s));
            let (shape, normalization) = normalize3(&raw, options.normalization_tolerance);
            *slot = DampedMode3 {
                eigenvalue: s,
                regime: Regime::Subcritical,
                shape,
                normalization,
            };
        }
        DampedModes3 { entries, len: 3 }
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
            let (shape, normalization) = normalize3(&raw, options.normalization_tolerance);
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
    /// frequencies) and analysis II (Newton from the undamped modes; the Schur route as
    /// fallback): the fastest accurate combination in the `modal` benchmark (BENCHMARKS.md).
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

/// The three real roots of c0 + c1 x + c2 x² + c3 x³ (a symmetric definite pencil has them)
/// by the trigonometric formula, each refined by one Newton step.
fn cubic_real_roots(c: [f64; 4]) -> [f64; 3] {
    let (a, b, cc) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + cc;
    let r = (-p / 3.0).max(0.0).sqrt();
    let arg = if r > 0.0 {
        (-q / (2.0 * r * r * r)).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let phi = arg.acos() / 3.0;
    std::array::from_fn(|k| {
        let x = 2.0 * r * (phi - 2.0 * PI * k as f64 / 3.0).cos() - a / 3.0;
        let f = ((c[3] * x + c[2]) * x + c[1]) * x + c[0];
        let df = (3.0 * c[3] * x + 2.0 * c[2]) * x + c[1];
        if df != 0.0 { x - f / df } else { x }
    })
}

fn adjugate(p: &Matrix3<Complex<f64>>) -> Matrix3<Complex<f64>> {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        p[(r0, c0)] * p[(r1, c1)] - p[(r0, c1)] * p[(r1, c0)]
    };
    Matrix3::from_fn(|i, j| c(j, i))
}

/// Null vector of a rank-2 3 × 3 matrix: the cross product of the two rows whose cross
/// product is largest (the rows are orthogonal to the null vector: Σ_j a_ij v_j = 0).
fn null_vector3<T: ComplexField<RealField = f64> + Copy>(a: &Matrix3<T>) -> Vector3<T> {
    let row = |i: usize| Vector3::new(a[(i, 0)], a[(i, 1)], a[(i, 2)]);
    let cross = |x: Vector3<T>, y: Vector3<T>| {
        Vector3::new(
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        )
    };
    let candidates = [
        cross(row(0), row(1)),
        cross(row(0), row(2)),
        cross(row(1), row(2)),
    ];
    let mut best = candidates[0];
    for v in candidates {
        if v.norm_squared() > best.norm_squared() {
            best = v;
        }
    }
    best
}

fn normalize3<T: ComplexField<RealField = f64> + Copy>(
    v: &Vector3<T>,
    tolerance: f64,
) -> (Vector3<T>, Normalization) {
    let mut imax = 0;
    for i in 1..3 {
        if v[i].modulus_squared() > v[imax].modulus_squared() {
            imax = i;
        }
    }
    let largest = v[imax].modulus_squared();
    if largest == 0.0 {
        (*v, Normalization::Max)
    } else if v[0].modulus_squared() > tolerance * tolerance * largest {
        (v.map(|x| x / v[0]), Normalization::Bounce)
    } else {
        (v.map(|x| x / v[imax]), Normalization::Max)
    }
}
