//! Route (c) of analysis II: the damped modes refined from the undamped ones in modal
//! coordinates, for lightly damped systems with separated modes — fast, and an independent
//! check of the Schur route; it declines (returns `None`) whenever it cannot vouch for its
//! answer.

use nalgebra::{Complex, DMatrix, DVector};
use roverdyn_linear::LinearSystem;

use crate::ModalOptions;
use crate::damped::{DampedMode, Regime};
use crate::shapes::normalize;
use crate::undamped::{ModalBasis, UndampedMode};

/// Most iterations per mode (the iteration converges cubically; one or two are usual).
const MAX_ITERATIONS: usize = 12;

/// The damped modes by two-sided Rayleigh-quotient iteration on the quadratic eigenproblem in
/// the mass-normalized undamped modal coordinates q = Φ z (ΦᵀMΦ = I, ΦᵀKΦ = Λ = diag ω_j²,
/// C̃ = ΦᵀCΦ):
///
/// `P(s) z = (s² I + s C̃ + Λ) z = 0`.
///
/// For mode j it starts from s = −c̃_jj/2 + i√(ω_j² − c̃_jj²/4) (the mode's own damping) and
/// the first-order vector z_j = 1, z_k = −s c̃_kj/(s² + s c̃_kk + ω_k²), then repeats
/// z ← P(s)⁻¹ P'(s) z (P' = 2sI + C̃) and s ← the root of zᵀP(s)z = 0 nearest s (P is complex
/// symmetric, so this two-sided quotient converges cubically) until the residual ‖P(s)z‖ is
/// below 1e-13 of the scale of its terms. The result is accepted only if every mode converged
/// (at most 12 iterations), the n roots are distinct and clearly complex, and together with their
/// conjugates they reproduce tr A = −tr C̃ and det A = Π ω_j² of the state matrix (Vieta) to
/// 1e-10; otherwise `None` (an overdamped mode, a near-double root, a start that fell on
/// another mode's root) and the caller uses the Schur route.
///
/// The code is compiled once per size from 2 to 12 coordinates (the loops unrolled, the
/// buffers' lengths known) and once for any size.
#[must_use]
pub fn damped_modes_newton(
    system: &LinearSystem,
    undamped: &[UndampedMode],
    options: &ModalOptions,
) -> Option<Vec<DampedMode>> {
    let n = system.dof();
    if undamped.len() != n {
        return None;
    }
    // Φ by rows: `phi[j n + i]` is component i of the mass-normalized mode j.
    let mut phi = Vec::with_capacity(n * n);
    for mode in undamped {
        phi.extend(mode.mass_normalized.iter());
    }
    let lambda: Vec<f64> = undamped.iter().map(|m| m.omega * m.omega).collect();
    modes_from(system.damping(), &phi, &lambda, options)
}

/// [`damped_modes_newton`] from the undamped modes' basis (the full analysis computes it once
/// for both analyses).
pub(crate) fn damped_modes_from_basis(
    system: &LinearSystem,
    basis: &ModalBasis,
    options: &ModalOptions,
) -> Option<Vec<DampedMode>> {
    modes_from(system.damping(), basis.phi(), basis.lambda(), options)
}

/// The damped modes of the Newton route for the damping matrix, the mass-normalized modes Φ
/// by rows and λ = ω² (shapes q = Φ z, scaled as the other routes scale them).
fn modes_from(
    damping: &DMatrix<f64>,
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
) -> Option<Vec<DampedMode>> {
    let n = lambda.len();
    let roots = damped_roots(damping, phi, lambda, options, true)?;
    let mut modes: Vec<DampedMode> = roots
        .values
        .into_iter()
        .zip(roots.vectors.chunks_exact(n))
        .map(|(eigenvalue, q)| {
            let q = DVector::from_column_slice(q);
            let (shape, normalization) = normalize(q, options.normalization_tolerance);
            DampedMode {
                eigenvalue,
                regime: Regime::Subcritical,
                shape,
                normalization,
            }
        })
        .collect();
    modes.sort_by(|a, b| crate::damped::ascending(&a.eigenvalue, &b.eigenvalue));
    Some(modes)
}

/// The damped eigenvalues of the Newton route, one per mode (upper half-plane, in the order of
/// the undamped modes), and, when asked for, each one's shape q = Φ z in the original
/// coordinates (`vectors[j n..(j + 1) n]`, unscaled; empty otherwise).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Roots {
    pub(crate) values: Vec<Complex<f64>>,
    pub(crate) vectors: Vec<Complex<f64>>,
}

/// The iteration and its acceptance tests of [`damped_modes_newton`] for the damping matrix,
/// the mass-normalized modes Φ by rows and λ = ω²; compiled once per size from 2 to 12
/// coordinates (the loops unrolled, the buffers' lengths known) and once for any size.
pub(crate) fn damped_roots(
    damping: &DMatrix<f64>,
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    vectors: bool,
) -> Option<Roots> {
    macro_rules! sized {
        ($($n:literal)*) => {
            match lambda.len() {
                $($n => roots::<$n>(damping, phi, lambda, options, vectors),)*
                _ => roots::<0>(damping, phi, lambda, options, vectors),
            }
        };
    }
    sized!(2 3 4 5 6 7 8 9 10 11 12)
}

/// [`damped_roots`] for `N` coordinates (0: any number).
fn roots<const N: usize>(
    damping: &DMatrix<f64>,
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    keep_vectors: bool,
) -> Option<Roots> {
    let n = crate::size::<N>(lambda.len());
    if phi.len() != n * n || damping.nrows() != n || damping.ncols() != n {
        return None;
    }
    let lambda = &lambda[..n];
    let mut work = Workspace::<N>::new(damping, phi, n);
    let scale_c = work.c().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut roots: Vec<Complex<f64>> = Vec::with_capacity(n);
    let mut vectors: Vec<Complex<f64>> = Vec::with_capacity(if keep_vectors { n * n } else { 0 });
    for j in 0..n {
        let s = refine(lambda, j, scale_c, &mut work)?;
        // Clearly complex: Im s > τ |s| (squared; an overflowing |s|² declines too).
        let tolerance = options.critical_tolerance;
        if s.im <= 0.0 || s.im * s.im <= tolerance * tolerance * s.norm_sqr() {
            return None;
        }
        roots.push(s);
        if keep_vectors {
            // The shape in the original coordinates, q = Φ z.
            let z = &*work.split().z;
            for i in 0..n {
                vectors.push(sum(z.iter().enumerate().map(|(k, zk)| zk * phi[k * n + i])));
            }
        }
    }
    // Distinct roots, and Vieta on all 2n eigenvalues.
    for a in 0..n {
        for b in a + 1..n {
            let scale = roots[a].norm_sqr().max(roots[b].norm_sqr());
            if (roots[a] - roots[b]).norm_sqr() <= 1e-16 * scale {
                return None;
            }
        }
    }
    let trace: f64 = roots.iter().map(|s| 2.0 * s.re).sum();
    let magnitude: f64 = roots.iter().map(|s| 2.0 * s.norm_sqr().sqrt()).sum();
    let c_trace: f64 = (0..n).map(|k| work.c()[k * n + k]).sum();
    if (trace + c_trace).abs() > 1e-10 * magnitude.max(f64::MIN_POSITIVE) {
        return None;
    }
    // ln Π|s_j|² − ln Π λ_j as the logarithm of one product of ratios (each near 1 for light
    // damping), or as a sum of logarithms should that product leave the floating-point range.
    let ratio: f64 = roots
        .iter()
        .zip(lambda)
        .map(|(s, l)| s.norm_sqr() / l)
        .product();
    let log_ratio = if ratio.is_finite() && ratio > 0.0 {
        ratio.ln()
    } else {
        roots.iter().map(|s| s.norm_sqr().ln()).sum::<f64>()
            - lambda.iter().map(|l| l.ln()).sum::<f64>()
    };
    if log_ratio.is_nan() || log_ratio.abs() > 1e-10 * n as f64 {
        return None;
    }
    Some(Roots {
        values: roots,
        vectors,
    })
}

/// C̃ = Φᵀ C Φ (row-major, symmetric) into `c` for Φ given by rows (`phi[j n + i]` = φ_j,i):
/// t = C φ_k as a sum of C's columns (in `t`, n long), then c̃_jk = φ_j · t for j ≤ k.
#[inline(always)]
fn modal_damping(damping: &DMatrix<f64>, phi: &[f64], n: usize, c: &mut [f64], t: &mut [f64]) {
    let (damping, phi, c, t) = (
        &damping.as_slice()[..n * n],
        &phi[..n * n],
        &mut c[..n * n],
        &mut t[..n],
    );
    for k in 0..n {
        t.fill(0.0);
        for (l, column) in damping.chunks_exact(n).enumerate() {
            let weight = phi[k * n + l];
            for (ti, ci) in t.iter_mut().zip(column) {
                *ti += weight * ci;
            }
        }
        for j in 0..=k {
            let value: f64 = phi[j * n..(j + 1) * n]
                .iter()
                .zip(t.iter())
                .map(|(a, b)| a * b)
                .sum();
            c[j * n + k] = value;
            c[k * n + j] = value;
        }
    }
}

/// Buffers of the iteration for `N` coordinates (0: `n`), in three allocations per analysis.
struct Workspace<const N: usize> {
    n: usize,
    /// C̃, then Re and Im of P(s) in elimination order, overwritten by its upper factor
    /// (row-major, n² each).
    reals: Vec<f64>,
    /// z (the current mode vector), C̃ z, w (right-hand side, then the solution), x (w in the
    /// elimination order) and the inverse of each pivot (n each).
    complex: Vec<Complex<f64>>,
    /// The elimination order: every mode but j, then j.
    order: Vec<usize>,
}

/// The workspace's buffers, borrowed apart.
struct Split<'a> {
    c: &'a [f64],
    re: &'a mut [f64],
    im: &'a mut [f64],
    z: &'a mut [Complex<f64>],
    cz: &'a mut [Complex<f64>],
    w: &'a mut [Complex<f64>],
    x: &'a mut [Complex<f64>],
    inverse: &'a mut [Complex<f64>],
    order: &'a mut [usize],
}

impl<const N: usize> Workspace<N> {
    #[inline(always)]
    fn n(&self) -> usize {
        crate::size::<N>(self.n)
    }

    /// The buffers with C̃ = ΦᵀCΦ computed.
    fn new(damping: &DMatrix<f64>, phi: &[f64], n: usize) -> Self {
        let zero = Complex::new(0.0, 0.0);
        let mut reals = vec![0.0; 3 * n * n];
        let (c, scratch) = reals.split_at_mut(n * n);
        modal_damping(damping, phi, n, c, scratch);
        Self {
            n,
            reals,
            complex: vec![zero; 5 * n],
            order: vec![0; n],
        }
    }

    /// C̃.
    #[inline(always)]
    fn c(&self) -> &[f64] {
        let n = self.n();
        &self.reals[..n * n]
    }

    /// Every buffer cut to its length (so that with a compile-time n the bounds are known).
    #[inline(always)]
    fn split(&mut self) -> Split<'_> {
        let n = self.n();
        let (c, rest) = self.reals[..3 * n * n].split_at_mut(n * n);
        let (re, im) = rest.split_at_mut(n * n);
        let (z, rest) = self.complex[..5 * n].split_at_mut(n);
        let (cz, rest) = rest.split_at_mut(n);
        let (w, rest) = rest.split_at_mut(n);
        let (x, inverse) = rest.split_at_mut(n);
        Split {
            c,
            re,
            im,
            z,
            cz,
            w,
            x,
            inverse,
            order: &mut self.order[..n],
        }
    }

    /// cz = C̃ z.
    fn multiply(&mut self) {
        let n = self.n();
        let Split { c, z, cz, .. } = self.split();
        for (row, out) in c.chunks_exact(n).zip(cz.iter_mut()) {
            *out = sum(z.iter().zip(row).map(|(v, c)| v * *c));
        }
    }

    /// w ← P(s)⁻¹ w, P(s) = s² I + s C̃ + Λ, with mode `j` eliminated last. P is complex
    /// symmetric, so Gaussian elimination without pivoting keeps every trailing block
    /// symmetric and only the upper triangle is updated (n³/6 operations, half of LU). The
    /// pivots of the other modes are ≈ ω_k² − ω_j² (separated modes, light damping); the last
    /// one, mode j's own, is the one that vanishes at the eigenvalue, as inverse iteration
    /// wants. Without pivoting a poor pivot can cost digits; the caller's residual test then
    /// fails and the Schur route answers. `false` if a pivot is exactly zero or the solution
    /// is not finite.
    // Kept out of line: the iteration around it compiles leaner (fewer instructions measured).
    #[inline(never)]
    fn solve(&mut self, lambda: &[f64], s: Complex<f64>, j: usize) -> bool {
        let n = self.n();
        let lambda = &lambda[..n];
        let Split {
            c,
            re,
            im,
            w,
            x,
            inverse: inverses,
            order,
            ..
        } = self.split();
        let s2 = s * s;
        // Row/column a of the permuted matrix is mode order[a]: all but j, then j.
        for (a, o) in order.iter_mut().enumerate() {
            *o = if a + 1 == n {
                j
            } else if a < j {
                a
            } else {
                a + 1
            };
        }
        // The upper triangle of P in the permuted order, real and imaginary parts apart so
        // that the elimination's inner loop is plain (vectorizable) real arithmetic.
        for a in 0..n {
            let ra = order[a];
            let c_row = &c[ra * n..(ra + 1) * n];
            let (re_row, im_row) = (&mut re[a * n..(a + 1) * n], &mut im[a * n..(a + 1) * n]);
            for b in a..n {
                let value = c_row[order[b]];
                re_row[b] = s.re * value;
                im_row[b] = s.im * value;
            }
            let diagonal = s2 + lambda[ra];
            re_row[a] += diagonal.re;
            im_row[a] += diagonal.im;
            x[a] = w[ra];
        }
        for k in 0..n {
            let pivot = Complex::new(re[k * n + k], im[k * n + k]);
            if pivot.norm_sqr() == 0.0 {
                return false;
            }
            let inverse = pivot.inv();
            inverses[k] = inverse;
            let (re_upper, re_lower) = re.split_at_mut((k + 1) * n);
            let (im_upper, im_lower) = im.split_at_mut((k + 1) * n);
            let (pivot_re, pivot_im) = (&re_upper[k * n..], &im_upper[k * n..]);
            let xk = x[k];
            for r in k + 1..n {
                let factor = Complex::new(pivot_re[r], pivot_im[r]) * inverse;
                let (fr, fi) = (factor.re, factor.im);
                let offset = (r - k - 1) * n;
                let len = n - r;
                let row_re = &mut re_lower[offset + r..offset + r + len];
                let row_im = &mut im_lower[offset + r..offset + r + len];
                let (src_re, src_im) = (&pivot_re[r..r + len], &pivot_im[r..r + len]);
                for b in 0..len {
                    let (sr, si) = (src_re[b], src_im[b]);
                    row_re[b] -= fr * sr - fi * si;
                    row_im[b] -= fr * si + fi * sr;
                }
                x[r] -= factor * xk;
            }
        }
        for k in (0..n).rev() {
            let mut sum = x[k];
            for b in k + 1..n {
                sum -= Complex::new(re[k * n + b], im[k * n + b]) * x[b];
            }
            x[k] = sum * inverses[k];
        }
        for a in 0..n {
            w[order[a]] = x[a];
        }
        w.iter().all(|v| v.re.is_finite() && v.im.is_finite())
    }
}

/// The root of zᵀP(s)z = (zᵀz) s² + (zᵀC̃z) s + zᵀΛz = 0 nearest `near` (bilinear forms: P is
/// complex symmetric), with `cz` = C̃ z.
#[inline(always)]
fn quotient(
    z: &[Complex<f64>],
    cz: &[Complex<f64>],
    lambda: &[f64],
    near: Complex<f64>,
) -> Complex<f64> {
    let a = sum(z.iter().map(|v| v * v));
    let b = sum(z.iter().zip(cz).map(|(v, w)| v * w));
    let d = sum(z.iter().zip(lambda).map(|(v, l)| v * v * *l));
    let root = principal_sqrt(b * b - a * d * 4.0);
    let half = (a * 2.0).inv();
    let (r1, r2) = ((-b + root) * half, (-b - root) * half);
    if (r1 - near).norm_sqr() <= (r2 - near).norm_sqr() {
        r1
    } else {
        r2
    }
}

/// Σ of complex terms in order from zero (as `Sum` does), inlined into the sized loops.
#[inline(always)]
fn sum(terms: impl Iterator<Item = Complex<f64>>) -> Complex<f64> {
    terms.fold(Complex::new(0.0, 0.0), |acc, x| acc + x)
}

/// The principal square root by the real half-angle formulas (one real square root of |z|
/// instead of the polar form's hypot and atan2: this is the iteration's hot path).
fn principal_sqrt(z: Complex<f64>) -> Complex<f64> {
    let modulus = (z.re * z.re + z.im * z.im).sqrt();
    let x = (0.5 * (modulus + z.re.abs())).sqrt();
    if x == 0.0 {
        Complex::new(0.0, 0.0)
    } else if z.re >= 0.0 {
        Complex::new(x, z.im / (2.0 * x))
    } else {
        Complex::new(z.im.abs() / (2.0 * x), x.copysign(z.im))
    }
}

/// Rayleigh-quotient iteration for mode j, leaving the vector in `work.z`; `None` if it does
/// not converge.
fn refine<const N: usize>(
    lambda: &[f64],
    j: usize,
    scale_c: f64,
    work: &mut Workspace<N>,
) -> Option<Complex<f64>> {
    let n = work.n();
    let lambda = &lambda[..n];
    let mut s = {
        let Split { c, z, .. } = work.split();
        let cjj = c[j * n + j];
        let disc = lambda[j] - 0.25 * cjj * cjj;
        if disc <= 0.0 {
            return None;
        }
        let s = Complex::new(-0.5 * cjj, disc.sqrt());
        // First-order start: z_k = −s c̃_kj / (s² + s c̃_kk + ω_k²), z_j = 1.
        for (k, lk) in lambda.iter().enumerate() {
            z[k] = if k == j {
                Complex::new(1.0, 0.0)
            } else {
                -(s * c[k * n + j]) / (s * s + s * c[k * n + k] + lk)
            };
        }
        s
    };
    work.multiply();
    let largest = lambda.iter().copied().fold(0.0, f64::max);
    {
        let Split { z, cz, .. } = work.split();
        s = quotient(z, cz, lambda, s);
        if converged(z, cz, lambda, s, scale_c, largest) {
            return Some(s);
        }
    }
    for _ in 0..MAX_ITERATIONS {
        {
            // w = P'(s) z = 2 s z + C̃ z, then w ← P(s)⁻¹ w.
            let Split { z, cz, w, .. } = work.split();
            for ((w, zk), ck) in w.iter_mut().zip(z.iter()).zip(cz.iter()) {
                *w = zk * (s * 2.0) + ck;
            }
        }
        if !work.solve(lambda, s, j) {
            break;
        }
        {
            let Split { z, w, .. } = work.split();
            let (imax, _) = w.iter().enumerate().fold((0, 0.0), |acc, (i, v)| {
                if v.norm_sqr() > acc.1 {
                    (i, v.norm_sqr())
                } else {
                    acc
                }
            });
            let inverse = w[imax].inv();
            for (zk, wk) in z.iter_mut().zip(w.iter()) {
                *zk = wk * inverse;
            }
        }
        work.multiply();
        let Split { z, cz, .. } = work.split();
        s = quotient(z, cz, lambda, s);
        if converged(z, cz, lambda, s, scale_c, largest) {
            return Some(s);
        }
    }
    None
}

/// Whether ‖P(s) z‖ = ‖s² z + s C̃z + Λz‖ (O(n) with C̃z known) is below 1e-13 of the scale
/// of its terms (|s|² + |s| max|c̃| + max ω²) ‖z‖.
#[inline(always)]
fn converged(
    z: &[Complex<f64>],
    cz: &[Complex<f64>],
    lambda: &[f64],
    s: Complex<f64>,
    scale_c: f64,
    largest: f64,
) -> bool {
    let s2 = s * s;
    let residual: f64 = z
        .iter()
        .zip(cz)
        .zip(lambda)
        .map(|((zk, ck), l)| (zk * (s2 + l) + ck * s).norm_sqr())
        .sum();
    let z_norm: f64 = z.iter().map(Complex::norm_sqr).sum();
    let size = s.norm_sqr() + s.norm_sqr().sqrt() * scale_c + largest;
    residual <= 1e-26 * size * size * z_norm
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lightly damped random system of `n` coordinates: M = AAᵀ + nI, K = 10⁴ (BBᵀ + nI),
    /// C = 2 (GGᵀ) with entries of A, B, G uniform in (−1, 1) from a fixed LCG.
    fn random_system(n: usize, seed: u64) -> LinearSystem {
        let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut gram = |scale: f64, shift: f64| {
            let a = DMatrix::from_fn(n, n, |_, _| next());
            (&a * a.transpose() + DMatrix::identity(n, n) * shift) * scale
        };
        let (m, k, c) = (gram(1.0, n as f64), gram(1e4, n as f64), gram(2.0, 0.0));
        LinearSystem::new(
            m,
            c,
            k,
            DMatrix::zeros(n, 1),
            DMatrix::zeros(n, 1),
            DVector::zeros(n),
        )
        .expect("a valid random system")
    }

    /// Every compiled size (2–12) and the any-size code (1, 13–16) agree with the Schur route
    /// on random lightly damped systems: eigenvalues to 1e-11 relative, whenever the route
    /// accepts, and it accepts nearly all of them (all 96 today; it may decline a near-double
    /// root).
    #[test]
    fn every_size_agrees_with_the_schur_route() {
        let o = ModalOptions::default();
        let mut accepted = 0;
        for n in 1..=16 {
            for seed in 0..6 {
                let system = random_system(n, seed);
                let undamped = crate::undamped_modes_eigen(&system, &o).unwrap();
                let Some(newton) = damped_modes_newton(&system, &undamped, &o) else {
                    continue;
                };
                accepted += 1;
                let schur = crate::damped_modes_eigen(&system, &o).unwrap();
                assert_eq!(newton.len(), schur.len(), "n = {n}, seed {seed}");
                for (a, b) in newton.iter().zip(&schur) {
                    assert!(
                        (a.eigenvalue - b.eigenvalue).norm() <= 1e-11 * b.eigenvalue.norm(),
                        "n = {n}, seed {seed}: {} vs {}",
                        a.eigenvalue,
                        b.eigenvalue
                    );
                }
            }
        }
        assert!(accepted >= 90, "accepted only {accepted} of 96");
    }

    #[test]
    fn principal_square_root_matches_the_polar_form() {
        for (re, im) in [
            (4.0, 0.0),
            (-4.0, 0.0),
            (-4.0, -0.0),
            (3.0, 4.0),
            (-3.0, 4.0),
            (-3.0, -4.0),
            (1e-300, -2.0),
            (0.0, 0.0),
        ] {
            let z = Complex::new(re, im);
            let (a, b) = (principal_sqrt(z), z.sqrt());
            assert!(
                (a - b).norm() <= 1e-15 * b.norm().max(1e-300),
                "{z}: {a} vs {b}"
            );
        }
    }
}
