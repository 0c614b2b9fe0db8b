//! Analysis II: eigenvalues and complex modes of the damped system
//! `M q'' + C q' + K q = 0` (paper §6.2, eqs. 11–17).

use nalgebra::{Complex, DMatrix, DVector, Schur};
use roverdyn_linear::LinearSystem;

use crate::ModalOptions;
use crate::error::ModalError;
use crate::polynomial::MatrixPolynomial;
use crate::shapes::{Normalization, normalize, null_vector};
use crate::undamped::{reduce, reduce_general};

/// The damping regime of an eigenvalue (paper §6.2, cases I–III).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Case I: a complex-conjugate pair s = −h ± iω*, ω_0 > h.
    Subcritical,
    /// Case II: a double real root.
    Critical,
    /// Case III: a simple real root.
    Supercritical,
}

impl Regime {
    /// `"subcritical"`, `"critical"` or `"supercritical"`, as written in JSON output.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Subcritical => "subcritical",
            Self::Critical => "critical",
            Self::Supercritical => "supercritical",
        }
    }
}

/// One eigenvalue of the damped system with its complex mode: an entry per conjugate pair
/// (the member with Im s > 0) or per real eigenvalue.
#[derive(Debug, Clone, PartialEq)]
pub struct DampedMode {
    /// The eigenvalue s = −h + iω* \[1/s\].
    pub eigenvalue: Complex<f64>,
    /// Its regime.
    pub regime: Regime,
    /// Complex mode coefficients μ* (eqs. 15–17), scaled as `normalization` says; for the pair's
    /// other member s̄ the shape is the conjugate.
    pub shape: DVector<Complex<f64>>,
    /// How `shape` is scaled.
    pub normalization: Normalization,
}

impl DampedMode {
    /// Undamped natural frequency of the pair, ω_n = |s| \[rad/s\].
    #[must_use]
    pub fn omega_n(&self) -> f64 {
        self.eigenvalue.norm()
    }

    /// Damping ratio ζ = −Re s / |s| (1 for a real eigenvalue).
    #[must_use]
    pub fn zeta(&self) -> f64 {
        -self.eigenvalue.re / self.eigenvalue.norm()
    }

    /// Decay rate h = −Re s \[1/s\].
    #[must_use]
    pub fn decay_rate(&self) -> f64 {
        -self.eigenvalue.re
    }

    /// Damped circular frequency ω* = Im s \[rad/s\] (0 for a real eigenvalue).
    #[must_use]
    pub fn damped_frequency(&self) -> f64 {
        self.eigenvalue.im
    }

    /// The state-space eigenvector (μ*, s μ*) of `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`.
    #[must_use]
    pub fn state_vector(&self) -> DVector<Complex<f64>> {
        let n = self.shape.len();
        DVector::from_fn(2 * n, |i, _| {
            if i < n {
                self.shape[i]
            } else {
                self.shape[i - n] * self.eigenvalue
            }
        })
    }
}

/// Route (a): the eigenvalues of the state matrix by the real Schur decomposition, then each
/// mode as the null vector of M s² + C s + K at that eigenvalue (the paper's eqs. 15–17;
/// nalgebra gives no eigenvectors of non-symmetric matrices).
///
/// The state matrix is balanced first: with M = L Lᵀ, K̃ = L⁻¹KL⁻ᵀ, C̃ = L⁻¹CL⁻ᵀ and
/// ρ = √(tr K̃ / n), `[[0, ρ I], [−K̃/ρ, −C̃]]` has the same eigenvalues as A and entries of
/// one scale.
///
/// # Errors
/// [`ModalError::NoConvergence`] if the Schur iteration fails, [`ModalError::UnpairedEigenvalues`],
/// [`ModalError::Inaccurate`] if the eigenvalues fail the Vieta check (Σ s = −tr C̃,
/// Π |s| = |det K̃| to [`DIGITS_TOLERANCE`]): a model whose eigenvalues span more than double
/// precision resolves (a 1e300 kg body beside 35 kg m² inertias) is an error, not a NaN ζ.
pub fn damped_modes_eigen(
    system: &LinearSystem,
    options: &ModalOptions,
) -> Result<Vec<DampedMode>, ModalError> {
    let l = system.mass_cholesky_factor();
    let reduced = (reduce(l, system.stiffness()), reduce(l, system.damping()));
    let (trace, log_det) = (-reduced.1.trace(), reduced.0.determinant().abs().ln());
    let modes = eigen_route(
        reduced,
        system.mass(),
        system.damping(),
        system.stiffness(),
        true,
        options,
    )?;
    vieta(
        &modes,
        (trace, log_det),
        "state-space eigenproblem",
        DIGITS_TOLERANCE,
    )?;
    Ok(modes)
}

/// Analysis II of `M q'' + (C + V) q' + (K + S) q = 0`: the system's own matrices with a
/// velocity term V and a displacement term S that need not be symmetric — the gyroscopic
/// N − Nᵀ (skew) and Ṁ, and Ṅ − P, of a tower slewing at a constant rate (frozen at its
/// angles; exact when those terms do not vary, as for an axisymmetric tower). Same route as
/// [`damped_modes_eigen`] (Schur of the balanced state matrix, then null vectors).
///
/// # Errors
/// [`ModalError::Shape`] if V or S is not n × n, [`ModalError::Inaccurate`] when the
/// eigenvalues fail the Vieta check (their sum against −tr of the reduced velocity term, the
/// product of their magnitudes against |det| of the reduced displacement term, to
/// [`VIETA_TOLERANCE`]), otherwise as [`damped_modes_eigen`].
pub fn damped_modes_gyroscopic(
    system: &LinearSystem,
    velocity: &DMatrix<f64>,
    displacement: &DMatrix<f64>,
    options: &ModalOptions,
) -> Result<Vec<DampedMode>, ModalError> {
    let n = system.dof();
    for (matrix, m) in [("velocity", velocity), ("displacement", displacement)] {
        if m.shape() != (n, n) {
            return Err(ModalError::Shape {
                matrix,
                expected: n,
                rows: m.nrows(),
                cols: m.ncols(),
            });
        }
    }
    let (damping, stiffness) = (
        system.damping() + velocity,
        system.stiffness() + displacement,
    );
    let l = system.mass_cholesky_factor();
    let (k, c) = (reduce_general(l, &stiffness), reduce_general(l, &damping));
    let (trace, log_det) = (-c.trace(), k.determinant().abs().ln());
    let modes = eigen_route((k, c), system.mass(), &damping, &stiffness, false, options)?;
    // Terms far larger than K (a huge slew rate) leave the small roots without digits; say so.
    vieta(
        &modes,
        (trace, log_det),
        "gyroscopic state-space eigenproblem",
        VIETA_TOLERANCE,
    )?;
    Ok(modes)
}

/// Vieta on all 2n eigenvalues of the state matrix: Σ s = −tr C̃ (`trace`) and
/// ln Π |s| = ln |det K̃| (`log_det`), to `tolerance` (relative, per root for the product);
/// otherwise the small roots have lost their digits to the large ones (an eigenvalue spread
/// beyond double precision).
fn vieta(
    modes: &[DampedMode],
    (trace, log_det): (f64, f64),
    route: &'static str,
    tolerance: f64,
) -> Result<(), ModalError> {
    let all: Vec<Complex<f64>> = modes
        .iter()
        .flat_map(|m| {
            if m.eigenvalue.im > 0.0 {
                vec![m.eigenvalue, m.eigenvalue.conj()]
            } else {
                vec![m.eigenvalue]
            }
        })
        .collect();
    let sum: f64 = all.iter().map(|s| s.re).sum();
    let scale: f64 = all.iter().map(|s| s.norm()).sum();
    let log_product: f64 = all.iter().map(|s| s.norm().ln()).sum();
    let trace_error = (sum - trace).abs() / scale.max(f64::MIN_POSITIVE);
    let det_error = (log_product - log_det).abs();
    if !(trace_error <= tolerance && det_error <= tolerance * all.len() as f64) {
        return Err(ModalError::Inaccurate {
            route,
            trace_error,
            det_error,
        });
    }
    Ok(())
}

/// Relative tolerance of the Vieta check of [`damped_modes_eigen`]: it fails only when the
/// roots keep fewer than about six digits (a slow mode beside a fast one keeps
/// ε (ω_max/ω)² / 2 of relative accuracy, 1e-8 on an ill-conditioned but sane layout; a
/// 1e300 kg body loses all of them).
pub const DIGITS_TOLERANCE: f64 = 1e-6;

/// Relative tolerance of the Vieta check of [`damped_modes_gyroscopic`].
pub const VIETA_TOLERANCE: f64 = 1e-8;

/// The Schur route with the reduced K̃ = L⁻¹KL⁻ᵀ, C̃ = L⁻¹CL⁻ᵀ (M = L Lᵀ), and the
/// unreduced M, C, K for the null vectors; `symmetric` when K and C are (not for the
/// gyroscopic terms), so that a graded spectrum's small eigenvalues can be taken from the
/// reversed pencil ([`refine_graded`]).
fn eigen_route(
    (k, c): (DMatrix<f64>, DMatrix<f64>),
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
    symmetric: bool,
    options: &ModalOptions,
) -> Result<Vec<DampedMode>, ModalError> {
    let mut eigenvalues = state_eigenvalues(&k, &c)?;
    if symmetric {
        refine_graded(&mut eigenvalues, mass, damping, stiffness);
    }
    let quadratic = MatrixPolynomial::damped(mass, damping, stiffness)?;
    polish_light_damping(|s| quadratic.newton_ratio(s), &mut eigenvalues);
    modes_from_eigenvalues(&quadratic, eigenvalues, "state-space eigenproblem", options)
}

/// The 2n eigenvalues of M̃ s² + C̃ s + K̃ with M̃ = I (reduced matrices): the real Schur
/// decomposition of the balanced state matrix `[[0, ρ I], [−K̃/ρ, −C̃]]`, ρ = √(tr K̃ / n), whose
/// entries are of one scale.
fn state_eigenvalues(k: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ModalError> {
    let n = k.nrows();
    let rho = (k.trace() / n as f64).sqrt();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((0, n), (n, n)).scale_mut(rho);
    a.view_mut((n, 0), (n, n)).copy_from(&(-k / rho));
    a.view_mut((n, n), (n, n)).copy_from(&-c);
    let iterations = 200 * n;
    // A state matrix whose entries span many decades (dampings of 5e7 N s/m beside the
    // tower's springs, three real roots equal to nine digits) can keep the QR iteration from
    // converging, bit-sensitively: then its transpose, then its balanced form (the same
    // eigenvalues; tried only then, their last bits differ from the plain matrix's).
    let schur = Schur::try_new(a.clone(), f64::EPSILON, iterations)
        .or_else(|| Schur::try_new(a.transpose(), f64::EPSILON, iterations))
        .or_else(|| Schur::try_new(balanced(a), f64::EPSILON, iterations))
        .ok_or(ModalError::NoConvergence {
            solver: "real Schur decomposition",
            iterations,
            last_correction: f64::NAN,
        })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// D⁻¹ A D for a diagonal D of powers of two (exact: the eigenvalues are A's) that brings each
/// row's and column's off-diagonal 1-norms within a factor of two of each other, sweeping
/// until no scaling shrinks their sum by 5 % (Parlett and Reinsch's balancing, radix 2).
fn balanced(mut a: DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut column, mut row) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                column += a[(j, i)].abs();
                row += a[(i, j)].abs();
            }
            if column == 0.0 || row == 0.0 || !(column + row).is_finite() {
                continue;
            }
            let total = column + row;
            let mut f = 1.0;
            while column < row / 2.0 {
                f *= 2.0;
                column *= 4.0;
            }
            while column > row * 2.0 {
                f /= 2.0;
                column /= 4.0;
            }
            if (column + row) / f < 0.95 * total {
                changed = true;
                a.row_mut(i).scale_mut(1.0 / f);
                a.column_mut(i).scale_mut(f);
            }
        }
        if !changed {
            break;
        }
    }
    a
}

/// A spectrum is graded, and [`refine_graded`] takes its small eigenvalues from the reversed
/// pencil, when its smallest |s| is below this fraction of its largest.
pub(crate) const GRADED_SPECTRUM: f64 = 1e-4;

/// The Schur decomposition's eigenvalues carry an absolute error of about ε max|s|: on a
/// spectrum decades wide (dampings of 1e9 N s/m on the paper's platform put six real roots
/// between 4e-5 and 5e7 1/s) that is the small ones' leading digits (ζ₁ 5e-8 off). Their
/// reciprocals μ = 1/s are the large eigenvalues of the reversed pencil K μ² + C μ + M, which
/// the same route gives to ε relative: with K = L_K L_Kᵀ, the state matrix of
/// (L_K⁻¹ M L_K⁻ᵀ, L_K⁻¹ C L_K⁻ᵀ). Every eigenvalue below the geometric mean of the extremes
/// is taken from there, the others are kept; each keeps about ε √(max|s| / min|s|) relative
/// at worst (at the mean). Nothing changes when the spectrum spans less than
/// [`GRADED_SPECTRUM`], K has no Cholesky factor, or the two routes do not make up 2n
/// eigenvalues (a root at the mean counted twice or not at all).
pub(crate) fn refine_graded(
    eigenvalues: &mut [Complex<f64>],
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) {
    let magnitudes = eigenvalues.iter().map(|s| s.norm());
    let (lo, hi) = magnitudes.fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
        (lo.min(m), hi.max(m))
    });
    if !(lo > 0.0 && hi.is_finite() && lo < GRADED_SPECTRUM * hi) {
        return;
    }
    let Some(factor) = stiffness.clone().cholesky() else {
        return;
    };
    let l = factor.l();
    let Ok(reversed) = state_eigenvalues(&reduce(&l, mass), &reduce(&l, damping)) else {
        return;
    };
    let split = (lo * hi).sqrt();
    let mut merged: Vec<Complex<f64>> = eigenvalues
        .iter()
        .copied()
        .filter(|s| s.norm() >= split)
        .collect();
    merged.extend(
        reversed
            .iter()
            .filter(|mu| mu.norm() * split > 1.0)
            .map(|mu| mu.inv()),
    );
    let finite = merged.iter().all(|s| s.re.is_finite() && s.im.is_finite());
    if finite && merged.len() == eigenvalues.len() {
        eigenvalues.copy_from_slice(&merged);
    }
}

/// An eigenvalue is polished by [`polish_light_damping`] when its |Re s| is below this
/// fraction of the largest |s|.
const LIGHTLY_DAMPED: f64 = 1e-6;

/// The Schur decomposition's eigenvalues carry an absolute error of about ε max|s|, which
/// is all of a lightly damped mode's Re s but its first digits (dampings of 1e-6 N s/m on the
/// paper's platform: ζ off by 5e-7 relative): each eigenvalue with |Re s| < [`LIGHTLY_DAMPED`]
/// max|s| gets Newton steps on det(M s² + C s + K) itself (the ratio by Jacobi's formula,
/// [`MatrixPolynomial::newton_ratio`]), at most four, while they shrink and stay below 1e-6 |s|
/// (a step that does not is not taken); a conjugate's partner is its conjugate again. Models
/// with damping ratios above 1e-6 are not touched.
/// `newton_ratio` is det P / (det P)' at s (`None` where it cannot be formed): the general
/// route's [`MatrixPolynomial::newton_ratio`], the fixed-size route's adjugate formula.
pub(crate) fn polish_light_damping(
    newton_ratio: impl Fn(Complex<f64>) -> Option<Complex<f64>>,
    eigenvalues: &mut [Complex<f64>],
) {
    let largest = eigenvalues.iter().map(|s| s.norm()).fold(0.0, f64::max);
    for s in eigenvalues.iter_mut() {
        if s.re.abs() >= LIGHTLY_DAMPED * largest || s.im < 0.0 {
            continue;
        }
        let mut last = f64::INFINITY;
        for _ in 0..4 {
            let Some(step) = newton_ratio(*s) else {
                break;
            };
            let size = step.norm();
            if !(size.is_finite() && size < 1e-6 * s.norm() && size < last) {
                break;
            }
            *s -= step;
            last = size;
            if size <= f64::EPSILON * s.norm() {
                break;
            }
        }
        if s.im.abs() <= f64::EPSILON * s.norm() {
            s.im = 0.0;
        }
    }
    // The lower half of each pair: the conjugate of its polished partner (the nearest one).
    let upper: Vec<Complex<f64>> = eigenvalues.iter().copied().filter(|s| s.im > 0.0).collect();
    for s in eigenvalues.iter_mut().filter(|s| s.im < 0.0) {
        if s.re.abs() >= LIGHTLY_DAMPED * largest {
            continue;
        }
        if let Some(partner) = upper
            .iter()
            .min_by(|a, b| (a.conj() - *s).norm().total_cmp(&(b.conj() - *s).norm()))
        {
            *s = partner.conj();
        }
    }
}

/// Route (b), the paper's: the 2n roots of det(M s² + C s + K) (eq. 11; closed form for
/// 3 DOF, sampled otherwise), polished on the determinant itself, and the mode coefficients
/// as null vectors (eqs. 15–17).
///
/// # Errors
/// [`ModalError::NoConvergence`] from the root finder, [`ModalError::UnpairedEigenvalues`].
pub fn damped_modes_polynomial(
    system: &LinearSystem,
    options: &ModalOptions,
) -> Result<Vec<DampedMode>, ModalError> {
    let quadratic = MatrixPolynomial::damped(system.mass(), system.damping(), system.stiffness())?;
    let roots = quadratic.determinant_roots()?;
    modes_from_eigenvalues(&quadratic, roots, "characteristic polynomial", options)
}

/// Classifies 2n eigenvalues (see [`classify`]) and attaches the null-vector modes.
fn modes_from_eigenvalues(
    quadratic: &MatrixPolynomial,
    eigenvalues: Vec<Complex<f64>>,
    route: &'static str,
    options: &ModalOptions,
) -> Result<Vec<DampedMode>, ModalError> {
    let classified = classify(eigenvalues, options.critical_tolerance, route)?;
    Ok(classified
        .into_iter()
        .map(|(eigenvalue, regime)| {
            let raw = null_vector(quadratic.eval(eigenvalue));
            let (shape, normalization) = normalize(raw, options.normalization_tolerance);
            DampedMode {
                eigenvalue,
                regime,
                shape,
                normalization,
            }
        })
        .collect())
}

/// Sorts 2n eigenvalues into one entry per conjugate pair (Im s > 0) and one per real
/// eigenvalue, with its regime, in ascending ω_n = |s|.
///
/// With τ = `tolerance`: |Im s| ≤ τ |s| counts as real (Im set to 0; a critically damped
/// double root splits into a pair or two reals ~√ε |s| apart under rounding), and a real
/// eigenvalue within τ |s| of another real one is a double root (critical), otherwise
/// supercritical.
///
/// # Errors
/// [`ModalError::UnpairedEigenvalues`] when the complex ones do not pair up.
pub fn classify(
    eigenvalues: Vec<Complex<f64>>,
    tolerance: f64,
    route: &'static str,
) -> Result<Vec<(Complex<f64>, Regime)>, ModalError> {
    let mut upper = Vec::new();
    let mut lower = 0;
    let mut real = Vec::new();
    for s in eigenvalues {
        // Squared magnitudes: no square roots (hypot) in this hot path.
        if s.im * s.im <= tolerance * tolerance * s.norm_sqr() {
            real.push(s.re);
        } else if s.im > 0.0 {
            upper.push(s);
        } else {
            lower += 1;
        }
    }
    if upper.len() != lower {
        return Err(ModalError::UnpairedEigenvalues {
            route,
            upper: upper.len(),
            lower,
        });
    }
    real.sort_by(|a, b| b.total_cmp(a));
    let mut out: Vec<(Complex<f64>, Regime)> = upper
        .into_iter()
        .map(|s| (s, Regime::Subcritical))
        .collect();
    for (i, &r) in real.iter().enumerate() {
        let near = |j: usize| {
            real.get(j)
                .is_some_and(|&o: &f64| (o - r).abs() <= tolerance * r.abs().max(o.abs()))
        };
        let double = (i > 0 && near(i - 1)) || near(i + 1);
        out.push((
            Complex::new(r, 0.0),
            if double {
                Regime::Critical
            } else {
                Regime::Supercritical
            },
        ));
    }
    out.sort_by(|a, b| ascending(&a.0, &b.0));
    Ok(out)
}

/// The order of the damped entries: ascending |s| (ω_n), then Im s.
pub(crate) fn ascending(a: &Complex<f64>, b: &Complex<f64>) -> std::cmp::Ordering {
    a.norm_sqr()
        .total_cmp(&b.norm_sqr())
        .then(a.im.total_cmp(&b.im))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classification_of_pairs_doubles_and_simple_roots() {
        let eig = vec![
            Complex::new(-1.0, 30.0),
            Complex::new(-1.0, -30.0),
            Complex::new(-5.0, 1e-9),
            Complex::new(-5.0, -1e-9),
            Complex::new(-2.0, 0.0),
            Complex::new(-80.0, 0.0),
        ];
        let c = classify(eig, 1e-6, "test").unwrap();
        let regimes: Vec<Regime> = c.iter().map(|x| x.1).collect();
        assert_eq!(
            regimes,
            [
                Regime::Supercritical,
                Regime::Critical,
                Regime::Critical,
                Regime::Subcritical,
                Regime::Supercritical
            ]
        );
        assert!(c.iter().all(|x| x.0.im >= 0.0));
        assert_eq!(c[1].0.im.to_bits(), 0.0_f64.to_bits());
    }

    #[test]
    fn unpaired_complex_eigenvalue_is_an_error() {
        let err = classify(
            vec![Complex::new(-1.0, 3.0), Complex::new(-1.0, 2.0)],
            1e-6,
            "test",
        )
        .unwrap_err();
        assert_eq!(
            err,
            ModalError::UnpairedEigenvalues {
                route: "test",
                upper: 2,
                lower: 0
            }
        );
    }
}

#[cfg(test)]
mod balancing {
    use super::*;

    /// A = S B S⁻¹ with S = diag(10^{3i}): B's eigenvalues, entries over twelve decades. The
    /// balanced A gives them to rounding (D of powers of two is exact) and has rows and
    /// columns within a factor of four of each other.
    #[test]
    fn balancing_keeps_the_eigenvalues_and_evens_the_norms() {
        let n = 5;
        let b = DMatrix::from_fn(n, n, |i, j| 1.0 + ((i * 7 + j * 3) % 5) as f64 - i as f64);
        let s = |i: usize| 10f64.powi(3 * i as i32);
        let a = DMatrix::from_fn(n, n, |i, j| s(i) * b[(i, j)] / s(j));
        let balanced_a = balanced(a);
        let eig = |m: &DMatrix<f64>| {
            let v: Vec<Complex<f64>> = Schur::try_new(m.clone(), f64::EPSILON, 1000)
                .expect("converges")
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect();
            v
        };
        let (expected, found) = (eig(&b), eig(&balanced_a));
        let largest = expected.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for x in &expected {
            let nearest = found
                .iter()
                .map(|y| (x - y).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1e-12 * largest,
                "{x}: nearest {nearest:e} away in {found:?}"
            );
        }
        for i in 0..n {
            let row: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| balanced_a[(i, j)].abs())
                .sum();
            let column: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| balanced_a[(j, i)].abs())
                .sum();
            assert!(
                row / column < 4.0 && column / row < 4.0,
                "row {i}: {row} against {column}"
            );
        }
    }
}
