//! Analysis I: natural frequencies and mode shapes of the conservative system
//! `M q'' + K q = 0` (paper §6.1, eqs. 7–10).

use nalgebra::{Complex, DMatrix, DVector, SymmetricEigen};
use roverdyn_linear::LinearSystem;

use crate::ModalOptions;
use crate::error::ModalError;
use crate::polynomial::MatrixPolynomial;
use crate::shapes::{Normalization, normalize, null_vector};

/// One natural mode of the conservative system.
#[derive(Debug, Clone, PartialEq)]
pub struct UndampedMode {
    /// Natural circular frequency ω_0 \[rad/s\].
    pub omega: f64,
    /// Mode shape μ scaled as [`UndampedMode::normalization`] says (paper: μ_1j = 1).
    pub shape: DVector<f64>,
    /// How `shape` is scaled.
    pub normalization: Normalization,
    /// The same shape scaled so that φᵀ M φ = 1 (same sign as `shape`).
    pub mass_normalized: DVector<f64>,
}

impl UndampedMode {
    /// Natural frequency f = ω / 2π \[Hz\].
    #[must_use]
    pub fn frequency_hz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }

    fn from_shape(
        omega: f64,
        raw: DVector<f64>,
        mass: &DMatrix<f64>,
        options: &ModalOptions,
    ) -> Self {
        let (shape, normalization) = normalize(raw, options.normalization_tolerance);
        // shapeᵀ M shape, column by column (M is column-major).
        let v = shape.as_slice();
        let modal_mass: f64 = mass
            .as_slice()
            .chunks_exact(v.len())
            .zip(v)
            .map(|(column, sj)| sj * column.iter().zip(v).map(|(m, si)| m * si).sum::<f64>())
            .sum();
        let mass_normalized = &shape / modal_mass.sqrt();
        Self {
            omega,
            shape,
            normalization,
            mass_normalized,
        }
    }
}

/// Route (a): the symmetric generalized eigenproblem K φ = ω² M φ, reduced with the Cholesky
/// factor M = L Lᵀ to the symmetric standard problem (L⁻¹ K L⁻ᵀ) v = ω² v, φ = L⁻ᵀ v.
/// Modes in ascending frequency.
///
/// # Errors
/// [`ModalError::NonPositiveEigenvalue`] if rounding makes an eigenvalue ≤ 0 (it cannot for a
/// checked [`LinearSystem`] of sane scale).
pub fn undamped_modes_eigen(
    system: &LinearSystem,
    options: &ModalOptions,
) -> Result<Vec<UndampedMode>, ModalError> {
    Ok(modes_from_basis(&ModalBasis::of(system)?, options))
}

/// The undamped modes of `basis`, shapes scaled by `options`. The basis's φ_j is already
/// mass-normalized (φᵀMφ = 1), so it is the mode's `mass_normalized` shape, its sign turned to
/// that of the scaled shape.
pub(crate) fn modes_from_basis(basis: &ModalBasis, options: &ModalOptions) -> Vec<UndampedMode> {
    (0..basis.lambda().len())
        .map(|j| {
            let phi = DVector::from_column_slice(basis.mode(j));
            let (shape, normalization) = normalize(phi.clone(), options.normalization_tolerance);
            // shape = φ / φ_c for the scaling component c, so φ · shape = |φ|² / φ_c.
            let mass_normalized = if phi.dot(&shape) < 0.0 { -phi } else { phi };
            UndampedMode {
                omega: basis.lambda()[j].sqrt(),
                shape,
                normalization,
                mass_normalized,
            }
        })
        .collect()
}

/// The mass-normalized undamped modes as flat arrays: λ_j = ω_j² ascending and Φ by rows
/// (component i of mode j at `j n + i`, ΦᵀMΦ = I), the basis of the Newton route — computed
/// once for design variants that share M and K ([`crate::Spectrum::with_basis`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalBasis {
    lambda: Vec<f64>,
    phi: Vec<f64>,
}

impl ModalBasis {
    /// Route (a) without shapes: (L⁻¹ K L⁻ᵀ) v = λ v, φ = L⁻ᵀ v (orthonormal v, so
    /// φᵀ M φ = vᵀ v = 1).
    ///
    /// # Errors
    /// [`ModalError::NonPositiveEigenvalue`] if rounding makes an eigenvalue ≤ 0.
    pub fn of(system: &LinearSystem) -> Result<Self, ModalError> {
        let l = system.mass_cholesky_factor();
        let n = system.dof();
        let (mut lambda, mut phi) =
            symmetric_pairs(|| reduced_rows(l, system.stiffness(), true), n);
        if let Some(value) = lambda.iter().copied().find(|v| *v <= 0.0) {
            return Err(crate::error::non_positive_eigenvalue(
                "symmetric eigenproblem",
                value,
                system.mass().diagonal().iter().copied(),
                system.stiffness().diagonal().iter().copied(),
            ));
        }
        back_substitute(l, &mut phi, n);
        polish_graded(
            system.mass().as_slice(),
            system.stiffness().as_slice(),
            &mut lambda,
            &mut phi,
        );
        Ok(Self { lambda, phi })
    }

    /// Mode j's components (j < n).
    #[must_use]
    pub fn mode(&self, j: usize) -> &[f64] {
        let n = self.lambda.len();
        &self.phi[j * n..(j + 1) * n]
    }

    /// λ_j = ω_j² \[1/s²\], ascending.
    #[must_use]
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }

    /// ω_j = √λ_j \[rad/s\].
    #[must_use]
    pub fn omega(&self) -> Vec<f64> {
        self.lambda.iter().map(|l| l.sqrt()).collect()
    }

    /// Φ by rows (n × n).
    #[must_use]
    pub fn phi(&self) -> &[f64] {
        &self.phi
    }
}

/// A mode is polished by [`polish_graded`] when its λ is below this fraction of the largest.
const GRADED: f64 = 1e-4;

/// The symmetric eigensolver's error is absolute, about ε λ_max, so a mode far below the
/// largest — a light body or a small inertia beside stiff supports: frequencies decades apart
/// — can lose digits (a roll inertia of 1e-8 kg m² on the paper's platform put ω₁ 1e-7 off):
/// each mode with λ_j < [`GRADED`] λ_max gets one step of inverse iteration on the pencil
/// itself, x = (K − λ_j M)⁻¹ M φ_j, and its Rayleigh quotient λ_j = xᵀKx / xᵀMx with
/// φ_j = x / √(xᵀMx) (sign kept), accurate relative to λ_j. Models whose frequencies lie within
/// two decades of each other are not touched, nor a mode with a neighbour within 1e-3 of it;
/// a step that fails (a singular or non-finite solve) keeps the mode as it was. M and K are
/// n × n by columns, λ ascending, Φ by rows (mode j at `j n`); the fixed-size cubic
/// ([`crate::System3::undamped_polynomial`]) polishes its modes here too.
pub(crate) fn polish_graded(mass: &[f64], stiffness: &[f64], lambda: &mut [f64], phi: &mut [f64]) {
    let n = lambda.len();
    let Some(&largest) = lambda.last() else {
        return;
    };
    if phi.len() != n * n
        || mass.len() != n * n
        || stiffness.len() != n * n
        || lambda[0] >= GRADED * largest
    {
        return;
    }
    let m = DMatrix::from_column_slice(n, n, mass);
    let k = DMatrix::from_column_slice(n, n, stiffness);
    for j in 0..n {
        if lambda[j] >= GRADED * largest {
            break;
        }
        // A mode with a neighbour within 1e-3 of it is left: one step of inverse iteration
        // would turn the two shapes towards one another (the pair's plane is what is known).
        let near = |i: usize| (lambda[i] - lambda[j]).abs() < 1e-3 * lambda[j];
        if (j > 0 && near(j - 1)) || (j + 1 < n && near(j + 1)) {
            continue;
        }
        let old = DVector::from_column_slice(&phi[j * n..(j + 1) * n]);
        let Some(x) = (&k - &m * lambda[j]).lu().solve(&(&m * &old)) else {
            continue;
        };
        let (kx, mx) = ((&k * &x).dot(&x), (&m * &x).dot(&x));
        let value = kx / mx;
        let sign = if x.dot(&(&m * &old)) < 0.0 { -1.0 } else { 1.0 };
        let shape = x * (sign / mx.sqrt());
        if value.is_finite() && value > 0.0 && shape.iter().all(|v| v.is_finite()) {
            lambda[j] = value;
            phi[j * n..(j + 1) * n].copy_from_slice(shape.as_slice());
        }
    }
}

/// φ_j = L⁻ᵀ v_j for every mode at once, Φ and V by rows in `phi` (mode j at `j n`): V
/// turned to components by rows (component i of every mode together), then for
/// i = n−1 … 0: x_i = (v_i − Σ_{k>i} l_ki x_k) / l_ii across the modes (column i of L is row i
/// of Lᵀ; vectorized, no chain of divisions), and turned back. Compiled once per size from 2
/// to 12 and once for any.
fn back_substitute(l: &DMatrix<f64>, phi: &mut [f64], n: usize) {
    macro_rules! sized {
        ($($n:literal)*) => {
            match n {
                $($n => back_substitute_sized::<$n>(l.as_slice(), phi, n),)*
                _ => back_substitute_sized::<0>(l.as_slice(), phi, n),
            }
        };
    }
    sized!(2 3 4 5 6 7 8 9 10 11 12)
}

/// [`back_substitute`] for `N` coordinates (0: any number).
#[inline(always)]
fn back_substitute_sized<const N: usize>(factor: &[f64], phi: &mut [f64], n: usize) {
    let n = crate::size::<N>(n);
    if phi.len() != n * n || factor.len() != n * n {
        return;
    }
    transpose::<N>(phi, n);
    let mut tail = vec![0.0; n];
    for i in (0..n).rev() {
        let column = &factor[i * n..(i + 1) * n];
        tail.fill(0.0);
        let (head, later) = phi.split_at_mut((i + 1) * n);
        for (row_k, lki) in later.chunks_exact(n).zip(&column[i + 1..]) {
            for (t, x) in tail.iter_mut().zip(row_k) {
                *t += lki * x;
            }
        }
        let pivot = column[i];
        for (x, t) in head[i * n..].iter_mut().zip(&tail) {
            *x = (*x - t) / pivot;
        }
    }
    transpose::<N>(phi, n);
}

/// The eigenvalues of the symmetric n×n matrix `a()` (row-major) in ascending order and the
/// unit eigenvectors by rows (vector j at `j n..(j + 1) n`): [`roverdyn_linear::symmetric_eigen`],
/// or nalgebra's solver should that one not converge (`a` is called again for it: the rare
/// case pays for the copy).
fn symmetric_pairs(a: impl Fn() -> Vec<f64>, n: usize) -> (Vec<f64>, Vec<f64>) {
    if let Some(pairs) = roverdyn_linear::symmetric_eigen(a(), n, true) {
        return (pairs.values, pairs.vectors);
    }
    let a = a();
    if a.len() != n * n {
        return (Vec::new(), Vec::new());
    }
    let eig = SymmetricEigen::new(DMatrix::from_row_slice(n, n, &a));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
    let values = order.iter().map(|&j| eig.eigenvalues[j]).collect();
    let vectors = order
        .iter()
        .flat_map(|&j| {
            eig.eigenvectors
                .column(j)
                .iter()
                .copied()
                .collect::<Vec<_>>()
        })
        .collect();
    (values, vectors)
}

/// L⁻¹ A L⁻ᵀ in row-major order (`symmetrize`: averaged with its transpose against rounding):
/// Y = L⁻¹ A, then R = L⁻¹ Yᵀ = (L⁻¹ A L⁻ᵀ)ᵀ, each by forward substitution on all columns at
/// once ([`forward_rows`]). Compiled once per size from 2 to 12 (the loops' bounds known) and
/// once for any.
fn reduced_rows(l: &DMatrix<f64>, a: &DMatrix<f64>, symmetrize: bool) -> Vec<f64> {
    macro_rules! sized {
        ($($n:literal)*) => {
            match l.nrows() {
                $($n => reduced_rows_sized::<$n>(l, a, symmetrize),)*
                _ => reduced_rows_sized::<0>(l, a, symmetrize),
            }
        };
    }
    sized!(2 3 4 5 6 7 8 9 10 11 12)
}

/// X ← L⁻¹ X for the row-major n × n `x` and L's column-major slice: for j = 0 … n−1, row j
/// divided by l_jj, then l_ij times row j subtracted from each row i > j. Each entry sees the
/// operations of a column's forward substitution, in the same order; the rows make them
/// independent and contiguous (vectorized, no chain of divisions).
#[inline(always)]
fn forward_rows<const N: usize>(factor: &[f64], x: &mut [f64], n: usize) {
    let n = crate::size::<N>(n);
    let (factor, x) = (&factor[..n * n], &mut x[..n * n]);
    for j in 0..n {
        let column = &factor[j * n..(j + 1) * n];
        let (head, tail) = x.split_at_mut((j + 1) * n);
        let row_j = &mut head[j * n..];
        let pivot = column[j];
        for v in row_j.iter_mut() {
            *v /= pivot;
        }
        for (row_i, lij) in tail.chunks_exact_mut(n).zip(&column[j + 1..]) {
            for (v, w) in row_i.iter_mut().zip(row_j.iter()) {
                *v -= lij * w;
            }
        }
    }
}

/// The n × n buffer `x` transposed in place.
#[inline(always)]
fn transpose<const N: usize>(x: &mut [f64], n: usize) {
    let n = crate::size::<N>(n);
    let x = &mut x[..n * n];
    for i in 0..n {
        for j in i + 1..n {
            x.swap(i * n + j, j * n + i);
        }
    }
}

/// [`reduced_rows`] for `N` coordinates (0: any number), in one buffer: A (column-major) turned
/// to rows, Y = L⁻¹ A, Yᵀ, R = L⁻¹ Yᵀ, and Rᵀ = L⁻¹ A L⁻ᵀ.
#[inline(always)]
fn reduced_rows_sized<const N: usize>(
    l: &DMatrix<f64>,
    a: &DMatrix<f64>,
    symmetrize: bool,
) -> Vec<f64> {
    let n = crate::size::<N>(l.nrows());
    let factor = &l.as_slice()[..n * n];
    let mut r = a.as_slice()[..n * n].to_vec();
    transpose::<N>(&mut r, n);
    forward_rows::<N>(factor, &mut r, n);
    transpose::<N>(&mut r, n);
    forward_rows::<N>(factor, &mut r, n);
    transpose::<N>(&mut r, n);
    if symmetrize {
        for i in 0..n {
            for j in i + 1..n {
                let mean = 0.5 * (r[i * n + j] + r[j * n + i]);
                r[i * n + j] = mean;
                r[j * n + i] = mean;
            }
        }
    }
    r
}

/// L⁻¹ A L⁻ᵀ for any square A (no symmetry assumed: a skew part is kept).
pub(crate) fn reduce_general(l: &DMatrix<f64>, a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    DMatrix::from_row_slice(n, n, &reduced_rows(l, a, false))
}

/// `L⁻¹ A L⁻ᵀ`, symmetrized against rounding.
pub(crate) fn reduce(l: &DMatrix<f64>, a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    DMatrix::from_row_slice(n, n, &reduced_rows(l, a, true))
}

/// Route (b), the paper's: the roots λ = ω² of the characteristic polynomial
/// det(K − λ M) = b0 − b1 λ + b2 λ² − b3 λ³ (eq. 7 with signs corrected; closed form for 3 DOF,
/// sampled for other sizes), each polished by Newton on the determinant itself, and the mode
/// coefficients as the null vector of K − ω² M (eq. 10). Modes in ascending frequency.
///
/// For a repeated frequency the null space is more than one-dimensional and this route
/// returns one vector of it for each copy; use route (a) for an orthogonal basis.
///
/// # Errors
/// [`ModalError::NoConvergence`] from the root finder, [`ModalError::NonPositiveEigenvalue`].
pub fn undamped_modes_polynomial(
    system: &LinearSystem,
    options: &ModalOptions,
) -> Result<Vec<UndampedMode>, ModalError> {
    let pencil = MatrixPolynomial::undamped(system.mass(), system.stiffness())?;
    let mut lambdas: Vec<f64> = pencil
        .determinant_roots()?
        .into_iter()
        .map(|z| z.re)
        .collect();
    lambdas.sort_by(f64::total_cmp);
    lambdas
        .into_iter()
        .map(|lambda| {
            if lambda <= 0.0 {
                return Err(ModalError::NonPositiveEigenvalue {
                    route: "characteristic polynomial",
                    value: lambda,
                });
            }
            let a = system.stiffness() - system.mass() * lambda;
            let phi = null_vector(a.map(|x| Complex::new(x, 0.0))).map(|z| z.re);
            Ok(UndampedMode::from_shape(
                lambda.sqrt(),
                phi,
                system.mass(),
                options,
            ))
        })
        .collect()
}
