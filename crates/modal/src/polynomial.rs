//! Characteristic polynomials det P(s) of matrix polynomials P(s) = Σ A_k s^k and their roots
//! (the paper's route of analyses I and II, eqs. 7 and 11).

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix};

use crate::error::ModalError;

/// Iteration limit of the Aberth–Ehrlich root finder.
pub const MAX_ROOT_ITERATIONS: usize = 500;

/// A square matrix polynomial `P(s) = Σ_k A_k s^k` with real coefficient matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixPolynomial {
    coefficients: Vec<DMatrix<f64>>,
}

impl MatrixPolynomial {
    /// `P(s) = Σ_k coefficients[k] s^k`; all matrices n × n (n ≥ 1), at least two of them.
    ///
    /// # Errors
    /// [`ModalError::BadPolynomial`] for fewer than two coefficients, an empty or non-square
    /// matrix, or matrices of different shapes.
    pub fn new(coefficients: Vec<DMatrix<f64>>) -> Result<Self, ModalError> {
        if coefficients.len() < 2 {
            return Err(ModalError::BadPolynomial {
                reason: format!(
                    "a matrix polynomial needs at least 2 coefficients, got {}",
                    coefficients.len()
                ),
            });
        }
        let (r, c) = coefficients[0].shape();
        if let Some(bad) = coefficients.iter().find(|a| a.shape() != (r, r)) {
            return Err(ModalError::BadPolynomial {
                reason: format!(
                    "the coefficients must be square and of one size, got {r} x {c} and {} x {}",
                    bad.nrows(),
                    bad.ncols()
                ),
            });
        }
        if r == 0 {
            return Err(ModalError::BadPolynomial {
                reason: "the coefficients are empty (0 x 0)".into(),
            });
        }
        Ok(Self { coefficients })
    }

    /// The undamped pencil of analysis I in λ = ω²: `K − λ M`.
    ///
    /// # Errors
    /// As [`MatrixPolynomial::new`].
    pub fn undamped(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Result<Self, ModalError> {
        Self::new(vec![stiffness.clone(), -mass.clone()])
    }

    /// The damped quadratic of analysis II: `M s² + C s + K`.
    ///
    /// # Errors
    /// As [`MatrixPolynomial::new`].
    pub fn damped(
        mass: &DMatrix<f64>,
        damping: &DMatrix<f64>,
        stiffness: &DMatrix<f64>,
    ) -> Result<Self, ModalError> {
        Self::new(vec![stiffness.clone(), damping.clone(), mass.clone()])
    }

    /// Matrix size n.
    #[must_use]
    pub fn size(&self) -> usize {
        self.coefficients[0].nrows()
    }

    /// Degree of det P(s): n times the matrix degree.
    #[must_use]
    pub fn determinant_degree(&self) -> usize {
        self.size() * (self.coefficients.len() - 1)
    }

    /// P(s).
    #[must_use]
    pub fn eval(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        horner(&self.coefficients, s)
    }

    /// P'(s) = Σ k A_k s^(k−1).
    #[must_use]
    pub fn eval_derivative(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let derivative: Vec<DMatrix<f64>> = self
            .coefficients
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, a)| a * k as f64)
            .collect();
        horner(&derivative, s)
    }

    /// Newton ratio det P(s) / (d/ds det P(s)) = 1 / tr(P(s)⁻¹ P'(s)) (Jacobi's formula),
    /// computed without forming the polynomial. `None` when P(s) is exactly singular.
    #[must_use]
    pub fn newton_ratio(&self, s: Complex<f64>) -> Option<Complex<f64>> {
        let lu = self.eval(s).lu();
        let x = lu.solve(&self.eval_derivative(s))?;
        let trace = x.trace();
        (trace.norm() > 0.0).then(|| trace.inv())
    }

    /// Coefficients c_0 … c_d (ascending) of det P(s), d = [`Self::determinant_degree`].
    ///
    /// For 3 × 3 matrices this is the closed-form cofactor expansion the paper prints (eqs. 7
    /// and 11, with its errata corrected); for other sizes det P is sampled at d + 1 points
    /// on the circle |s| = ρ, ρ the geometric mean of the roots' magnitudes, and the
    /// coefficients recovered by the discrete Fourier transform (exact for a polynomial of
    /// degree d, well conditioned on that circle).
    #[must_use]
    pub fn determinant_coefficients(&self) -> Vec<f64> {
        if self.size() == 3 {
            determinant_3x3(&self.coefficients)
        } else {
            self.determinant_by_interpolation()
        }
    }

    /// The coefficients of det P by sampling and DFT, for any size (see
    /// [`Self::determinant_coefficients`]).
    #[must_use]
    pub fn determinant_by_interpolation(&self) -> Vec<f64> {
        let d = self.determinant_degree();
        let low = self.coefficients[0].determinant().abs();
        let high = self
            .coefficients
            .last()
            .map_or(1.0, |a| a.determinant().abs());
        let rho = if low > 0.0 && high > 0.0 {
            (low / high).powf(1.0 / d as f64)
        } else {
            1.0
        };
        let points = d + 1;
        let samples: Vec<Complex<f64>> = (0..points)
            .map(|j| {
                let s = Complex::from_polar(rho, 2.0 * PI * j as f64 / points as f64);
                self.eval(s).lu().determinant()
            })
            .collect();
        (0..=d)
            .map(|k| {
                let sum: Complex<f64> = samples
                    .iter()
                    .enumerate()
                    .map(|(j, p)| {
                        p * Complex::from_polar(1.0, -2.0 * PI * (j * k) as f64 / points as f64)
                    })
                    .sum();
                sum.re / points as f64 / rho.powi(k as i32)
            })
            .collect()
    }

    /// All d roots of det P(s): Aberth–Ehrlich iteration on the coefficients, then two
    /// Aberth sweeps that use the exact Newton ratio of [`Self::newton_ratio`] to remove the
    /// rounding of the coefficients.
    ///
    /// # Errors
    /// [`ModalError::NoConvergence`] if the iteration does not settle.
    pub fn determinant_roots(&self) -> Result<Vec<Complex<f64>>, ModalError> {
        let coefficients = self.determinant_coefficients();
        let mut roots = aberth(&coefficients)?;
        for _ in 0..2 {
            aberth_sweep(&mut roots, |z| {
                self.newton_ratio(z).unwrap_or(Complex::new(0.0, 0.0))
            });
        }
        Ok(roots)
    }
}

fn horner(coefficients: &[DMatrix<f64>], s: Complex<f64>) -> DMatrix<Complex<f64>> {
    let n = coefficients[0].nrows();
    let mut acc = DMatrix::<Complex<f64>>::zeros(n, n);
    for a in coefficients.iter().rev() {
        acc *= s;
        acc += a.map(|x| Complex::new(x, 0.0));
    }
    acc
}

/// Product of two polynomials (ascending coefficients).
fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn add(a: &[f64], b: &[f64], sign: f64) -> Vec<f64> {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        out[i] += x;
    }
    for (i, y) in b.iter().enumerate() {
        out[i] += sign * y;
    }
    out
}

/// det of a 3 × 3 matrix polynomial by cofactor expansion along the first row:
/// det = p_00 (p_11 p_22 − p_12 p_21) − p_01 (p_10 p_22 − p_12 p_20) + p_02 (p_10 p_21 − p_11 p_20).
/// For `K − λM` with M = diag(m, I_z, I_x) this is b0 − b1 λ + b2 λ² − b3 λ³ of eq. (7).
fn determinant_3x3(coefficients: &[DMatrix<f64>]) -> Vec<f64> {
    let p = |i: usize, j: usize| coefficients.iter().map(|a| a[(i, j)]).collect::<Vec<f64>>();
    let minor = |r: [usize; 2], c: [usize; 2]| {
        add(
            &multiply(&p(r[0], c[0]), &p(r[1], c[1])),
            &multiply(&p(r[0], c[1]), &p(r[1], c[0])),
            -1.0,
        )
    };
    let t0 = multiply(&p(0, 0), &minor([1, 2], [1, 2]));
    let t1 = multiply(&p(0, 1), &minor([1, 2], [0, 2]));
    let t2 = multiply(&p(0, 2), &minor([1, 2], [0, 1]));
    add(&add(&t0, &t1, -1.0), &t2, 1.0)
}

/// Value and derivative of the polynomial (ascending coefficients) at z, by Horner.
fn eval_with_derivative(coefficients: &[f64], z: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let mut p = Complex::new(0.0, 0.0);
    let mut dp = Complex::new(0.0, 0.0);
    for &c in coefficients.iter().rev() {
        dp = dp * z + p;
        p = p * z + c;
    }
    (p, dp)
}

/// One Gauss–Seidel Aberth sweep: z_k ← z_k − w_k, w_k = N_k / (1 − N_k Σ_{j≠k} 1/(z_k − z_j)),
/// N_k the Newton ratio at z_k. Returns the largest relative correction.
pub(crate) fn aberth_sweep(
    roots: &mut [Complex<f64>],
    newton: impl Fn(Complex<f64>) -> Complex<f64>,
) -> f64 {
    let mut largest: f64 = 0.0;
    for k in 0..roots.len() {
        let z = roots[k];
        let ratio = newton(z);
        let repulsion: Complex<f64> = roots
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, &zj)| (z - zj).inv())
            .sum();
        let denominator = Complex::new(1.0, 0.0) - ratio * repulsion;
        let w = if denominator.norm() > 0.0 {
            ratio / denominator
        } else {
            ratio
        };
        if w.re.is_finite() && w.im.is_finite() {
            roots[k] = z - w;
            largest = largest.max(w.norm() / roots[k].norm().max(f64::MIN_POSITIVE));
        }
    }
    largest
}

/// All roots of the real polynomial with ascending `coefficients` (leading one non-zero) by
/// the Aberth–Ehrlich method, started on the circle of the roots' geometric-mean radius.
///
/// # Errors
/// [`ModalError::BadPolynomial`] for fewer than two coefficients or a leading coefficient
/// that is zero or not finite, [`ModalError::NoConvergence`] after [`MAX_ROOT_ITERATIONS`]
/// sweeps.
pub fn aberth(coefficients: &[f64]) -> Result<Vec<Complex<f64>>, ModalError> {
    let Some(d) = coefficients.len().checked_sub(1).filter(|&d| d >= 1) else {
        return Err(ModalError::BadPolynomial {
            reason: format!(
                "a polynomial with roots needs at least 2 coefficients, got {}",
                coefficients.len()
            ),
        });
    };
    let lead = coefficients[d];
    if !(lead.is_finite() && lead != 0.0) || coefficients.iter().any(|c| !c.is_finite()) {
        return Err(ModalError::BadPolynomial {
            reason: format!(
                "the coefficients must be finite with a non-zero leading one, got leading {lead}"
            ),
        });
    }
    let monic: Vec<f64> = coefficients.iter().map(|c| c / lead).collect();
    let radius = monic[0].abs().powf(1.0 / d as f64).max(f64::MIN_POSITIVE);
    // Start off the real axis and off symmetric positions, so conjugate pairs separate.
    let mut roots: Vec<Complex<f64>> = (0..d)
        .map(|k| Complex::from_polar(radius, 2.0 * PI * k as f64 / d as f64 + 0.4))
        .collect();
    let mut last = f64::INFINITY;
    for _ in 0..MAX_ROOT_ITERATIONS {
        let previous = last;
        last = aberth_sweep(&mut roots, |z| {
            let (p, dp) = eval_with_derivative(&monic, z);
            if dp.norm() > 0.0 {
                p / dp
            } else {
                Complex::new(0.0, 0.0)
            }
        });
        // Converged, or at the rounding floor where corrections stop shrinking.
        if last <= 4.0 * f64::EPSILON || (last <= 1e-11 && last >= 0.5 * previous) {
            return Ok(roots);
        }
    }
    // Clusters (double roots) converge only linearly; accept what rounding allows.
    if last <= 1e-7 {
        return Ok(roots);
    }
    Err(ModalError::NoConvergence {
        solver: "Aberth-Ehrlich root finder",
        iterations: MAX_ROOT_ITERATIONS,
        last_correction: last,
    })
}

#[cfg(test)]
mod tests {

    #[test]
    fn bad_polynomials_are_errors_not_panics() {
        let m = DMatrix::<f64>::identity(2, 2);
        let bad = |r: Result<MatrixPolynomial, ModalError>| {
            matches!(r, Err(ModalError::BadPolynomial { .. }))
        };
        assert!(bad(MatrixPolynomial::new(vec![m.clone()])));
        assert!(bad(MatrixPolynomial::new(vec![
            m.clone(),
            DMatrix::zeros(3, 3)
        ])));
        assert!(bad(MatrixPolynomial::new(vec![
            DMatrix::zeros(2, 3),
            DMatrix::zeros(2, 3)
        ])));
        assert!(bad(MatrixPolynomial::new(vec![
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 0)
        ])));
        let err = aberth(&[]).unwrap_err();
        assert!(
            err.to_string().contains("at least 2 coefficients, got 0"),
            "{err}"
        );
        assert!(aberth(&[1.0]).is_err());
        assert!(
            aberth(&[1.0, 0.0])
                .unwrap_err()
                .to_string()
                .contains("non-zero leading")
        );
        assert!(aberth(&[f64::NAN, 1.0]).is_err());
        assert_eq!(aberth(&[-2.0, 1.0]).unwrap().len(), 1);
    }
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn roots_of_a_known_polynomial() {
        // (s + 1)(s + 2)(s² + 2 s + 5) = s⁴ + 5 s³ + 13 s² + 19 s + 10 … expanded:
        let c = multiply(&multiply(&[1.0, 1.0], &[2.0, 1.0]), &[5.0, 2.0, 1.0]);
        let r = aberth(&c).unwrap();
        assert_eq!(r.len(), 4);
        for expected in [
            Complex::new(-2.0, 0.0),
            Complex::new(-1.0, 0.0),
            Complex::new(-1.0, 2.0),
            Complex::new(-1.0, -2.0),
        ] {
            let closest = r
                .iter()
                .map(|z| (z - expected).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(closest < 1e-13, "{expected} missing from {r:?}");
        }
    }

    #[test]
    fn closed_form_and_interpolated_determinants_agree() {
        let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 1.5]);
        let c = DMatrix::from_row_slice(3, 3, &[4.0, -1.0, 0.5, -1.0, 2.0, 0.0, 0.5, 0.0, 3.0]);
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[900.0, -100.0, 30.0, -100.0, 500.0, 10.0, 30.0, 10.0, 400.0],
        );
        let p = MatrixPolynomial::damped(&m, &c, &k).unwrap();
        let a = p.determinant_coefficients();
        let b = p.determinant_by_interpolation();
        let scale = a.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12 * scale, "{x} vs {y}");
        }
        assert_relative_eq!(a[0], k.determinant(), max_relative = 1e-13);
        assert_relative_eq!(a[6], m.determinant(), max_relative = 1e-13);
    }

    #[test]
    fn newton_ratio_is_det_over_its_derivative() {
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 1.0]));
        let k = DMatrix::from_row_slice(2, 2, &[5.0, -1.0, -1.0, 3.0]);
        let p = MatrixPolynomial::undamped(&m, &k).unwrap();
        let c = p.determinant_coefficients(); // 2x2: interpolation
        let z = Complex::new(0.7, 0.3);
        let (f, df) = eval_with_derivative(&c, z);
        let r = p.newton_ratio(z).unwrap();
        assert_relative_eq!(r.re, (f / df).re, epsilon = 1e-13);
        assert_relative_eq!(r.im, (f / df).im, epsilon = 1e-13);
    }
}
