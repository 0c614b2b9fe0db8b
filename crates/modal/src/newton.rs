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
/// buffers' lengths known), where all modes iterate in lock-step, each step's arithmetic
/// running over the modes at once (vectorized; a converged mode rides along and is left
/// alone), and once for any size, mode by mode. Both do the same operations per mode in the
/// same order, so they give the same bits.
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
/// coordinates (the loops unrolled, the buffers' lengths known, the modes in lock-step) and
/// once for any size (mode by mode).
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
                $($n => roots::<$n, $n>(damping, phi, lambda, options, vectors),)*
                _ => roots::<0, 1>(damping, phi, lambda, options, vectors),
            }
        };
    }
    sized!(2 3 4 5 6 7 8 9 10 11 12)
}

/// [`damped_roots`] for `N` coordinates (0: any number), `L` modes at a time (N, or 1 for any
/// number).
fn roots<const N: usize, const L: usize>(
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
    if n % L != 0 {
        return None;
    }
    let lambda = &lambda[..n];
    let mut group = Group::<N, L>::new(damping, phi, n);
    let scale_c = group.c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut roots: Vec<Complex<f64>> = Vec::with_capacity(n);
    let mut vectors: Vec<Complex<f64>> = Vec::with_capacity(if keep_vectors { n * n } else { 0 });
    for first in (0..n).step_by(L) {
        group.refine(lambda, first, scale_c)?;
        for lane in 0..L {
            let s = group.s[lane];
            // Clearly complex: Im s > τ |s| (squared; an overflowing |s|² declines too).
            let tolerance = options.critical_tolerance;
            if s.im <= 0.0 || s.im * s.im <= tolerance * tolerance * s.norm_sqr() {
                return None;
            }
            roots.push(s);
            if keep_vectors {
                // The shape in the original coordinates, q = Φ z = Σ_k z_k φ_k.
                let start = vectors.len();
                vectors.resize(start + n, Complex::new(0.0, 0.0));
                let q = &mut vectors[start..start + n];
                for (k, row) in phi.chunks_exact(n).enumerate() {
                    let zk = group.z(lane, k);
                    for (qi, p) in q.iter_mut().zip(row) {
                        *qi += zk * *p;
                    }
                }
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
    let c_trace: f64 = (0..n).map(|k| group.c[k * n + k]).sum();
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

/// Row/column `a` of mode `j`'s elimination order (every mode but j, then j).
#[inline(always)]
fn order(a: usize, j: usize, n: usize) -> usize {
    if a + 1 == n {
        j
    } else if a < j {
        a
    } else {
        a + 1
    }
}

/// One number per lane.
type Lane<const L: usize> = [f64; L];

/// The iteration's state for a group of `L` modes (lanes) iterated in lock-step: all `N` for
/// a compiled size (the inner loops run over the lanes, the same operations on independent
/// data, which vectorizes), one at a time for any size (the buffers then hold n² entries, not
/// n³). Real and imaginary parts are stored apart.
struct Group<const N: usize, const L: usize> {
    n: usize,
    /// C̃ = ΦᵀCΦ (row-major, n²).
    c: Vec<f64>,
    /// Re and Im of each lane's P(s) in its elimination order, overwritten by its upper
    /// factor (n² entries); the right-hand side then solution in that order (x), each
    /// pivot's inverse, z, C̃z and w = P'(s)z then P(s)⁻¹w (n entries); the current row's
    /// factors (one).
    reals: Vec<Lane<L>>,
    /// Each lane's s.
    s: [Complex<f64>; L],
    /// Whether each lane still iterates.
    active: [bool; L],
}

/// A group's buffers, borrowed apart: `*_re`/`*_im` of u (n²), x, inverse, z, cz, w (n) and
/// f (one).
struct Split<'a, const L: usize> {
    u_re: &'a mut [Lane<L>],
    u_im: &'a mut [Lane<L>],
    x_re: &'a mut [Lane<L>],
    x_im: &'a mut [Lane<L>],
    inv_re: &'a mut [Lane<L>],
    inv_im: &'a mut [Lane<L>],
    z_re: &'a mut [Lane<L>],
    z_im: &'a mut [Lane<L>],
    cz_re: &'a mut [Lane<L>],
    cz_im: &'a mut [Lane<L>],
    w_re: &'a mut [Lane<L>],
    w_im: &'a mut [Lane<L>],
    f_re: &'a mut Lane<L>,
    f_im: &'a mut Lane<L>,
}

/// The complex product (a_re + i a_im)(b_re + i b_im) lane by lane, as `Complex`'s `Mul`.
#[inline(always)]
fn product<const L: usize>(
    (a_re, a_im): (&Lane<L>, &Lane<L>),
    (b_re, b_im): (&Lane<L>, &Lane<L>),
) -> (Lane<L>, Lane<L>) {
    let (mut re, mut im) = ([0.0; L], [0.0; L]);
    for l in 0..L {
        re[l] = a_re[l] * b_re[l] - a_im[l] * b_im[l];
    }
    for l in 0..L {
        im[l] = a_re[l] * b_im[l] + a_im[l] * b_re[l];
    }
    (re, im)
}

/// (t_re, t_im) −= (a_re + i a_im)(b_re + i b_im) lane by lane.
#[inline(always)]
fn subtract_product<const L: usize>(
    (t_re, t_im): (&mut Lane<L>, &mut Lane<L>),
    a: (&Lane<L>, &Lane<L>),
    b: (&Lane<L>, &Lane<L>),
) {
    let (re, im) = product(a, b);
    for l in 0..L {
        t_re[l] -= re[l];
    }
    for l in 0..L {
        t_im[l] -= im[l];
    }
}

impl<const N: usize, const L: usize> Group<N, L> {
    #[inline(always)]
    fn n(&self) -> usize {
        crate::size::<N>(self.n)
    }

    /// The buffers with C̃ = ΦᵀCΦ computed.
    fn new(damping: &DMatrix<f64>, phi: &[f64], n: usize) -> Self {
        let mut c = vec![0.0; n * n];
        let mut scratch = vec![0.0; n];
        modal_damping(damping, phi, n, &mut c, &mut scratch);
        Self {
            n,
            c,
            reals: vec![[0.0; L]; 2 * n * n + 10 * n + 2],
            s: [Complex::new(0.0, 0.0); L],
            active: [false; L],
        }
    }

    /// The buffers of `reals` cut to their lengths (so that with a compile-time n the bounds
    /// are known), C̃ staying borrowable.
    #[inline(always)]
    fn parts(reals: &mut [Lane<L>], n: usize) -> Split<'_, L> {
        let n = crate::size::<N>(n);
        let (u_re, rest) = reals.split_at_mut(n * n);
        let (u_im, rest) = rest.split_at_mut(n * n);
        let (x_re, rest) = rest.split_at_mut(n);
        let (x_im, rest) = rest.split_at_mut(n);
        let (inv_re, rest) = rest.split_at_mut(n);
        let (inv_im, rest) = rest.split_at_mut(n);
        let (z_re, rest) = rest.split_at_mut(n);
        let (z_im, rest) = rest.split_at_mut(n);
        let (cz_re, rest) = rest.split_at_mut(n);
        let (cz_im, rest) = rest.split_at_mut(n);
        let (w_re, rest) = rest.split_at_mut(n);
        let (w_im, rest) = rest.split_at_mut(n);
        let [f_re, f_im, ..] = rest else {
            unreachable!("the buffer holds two more entries")
        };
        Split {
            u_re,
            u_im,
            x_re,
            x_im,
            inv_re,
            inv_im,
            z_re,
            z_im,
            cz_re,
            cz_im,
            w_re,
            w_im,
            f_re,
            f_im,
        }
    }

    /// Every buffer of `reals`, borrowed apart.
    #[inline(always)]
    fn split(&mut self) -> Split<'_, L> {
        let n = self.n();
        Self::parts(&mut self.reals, n)
    }

    /// Lane `lane`'s component k of z.
    fn z(&mut self, lane: usize, k: usize) -> Complex<f64> {
        let Split { z_re, z_im, .. } = self.split();
        Complex::new(z_re[k][lane], z_im[k][lane])
    }

    /// cz = C̃ z in every lane.
    fn multiply(&mut self) {
        let n = self.n();
        let c = &self.c[..n * n];
        let Split {
            z_re,
            z_im,
            cz_re,
            cz_im,
            ..
        } = Self::parts(&mut self.reals, n);
        for (i, row) in c.chunks_exact(n).enumerate() {
            let (mut re, mut im) = ([0.0; L], [0.0; L]);
            for ((v_re, v_im), cik) in z_re.iter().zip(z_im.iter()).zip(row) {
                for l in 0..L {
                    re[l] += v_re[l] * cik;
                }
                for l in 0..L {
                    im[l] += v_im[l] * cik;
                }
            }
            (cz_re[i], cz_im[i]) = (re, im);
        }
    }

    /// w ← P(s)⁻¹ w in every lane, P(s) = s² I + s C̃ + Λ with the lane's own mode
    /// (`first` + lane) eliminated last. P is complex symmetric, so Gaussian elimination
    /// without pivoting keeps every trailing block symmetric and only the upper triangle is
    /// updated (n³/6 operations, half of LU). The pivots of the other modes are ≈ ω_k² − ω_j²
    /// (separated modes, light damping); the last one, mode j's own, is the one that vanishes
    /// at the eigenvalue, as inverse iteration wants. Without pivoting a poor pivot can cost
    /// digits; the caller's residual test then fails and the Schur route answers. `false` if
    /// a pivot of an active lane is exactly zero or its solution is not finite (inactive
    /// lanes are solved too, and ignored).
    fn solve(&mut self, lambda: &[f64], first: usize) -> bool {
        let n = self.n();
        let lambda = &lambda[..n];
        let c = &self.c[..n * n];
        let (s_lanes, active) = (&self.s, &self.active);
        let Split {
            u_re,
            u_im,
            x_re,
            x_im,
            inv_re,
            inv_im,
            w_re,
            w_im,
            f_re,
            f_im,
            ..
        } = Self::parts(&mut self.reals, n);
        // The upper triangle of each lane's P in its order, and its right-hand side.
        for (l, s) in s_lanes.iter().enumerate() {
            let j = first + l;
            let s2 = s * s;
            for a in 0..n {
                let ra = order(a, j, n);
                let c_row = &c[ra * n..(ra + 1) * n];
                for b in a..n {
                    let value = c_row[order(b, j, n)];
                    u_re[a * n + b][l] = s.re * value;
                    u_im[a * n + b][l] = s.im * value;
                }
                let diagonal = s2 + lambda[ra];
                u_re[a * n + a][l] += diagonal.re;
                u_im[a * n + a][l] += diagonal.im;
                x_re[a][l] = w_re[ra][l];
                x_im[a][l] = w_im[ra][l];
            }
        }
        for k in 0..n {
            let (p_re, p_im) = (u_re[k * n + k], u_im[k * n + k]);
            let mut norm = [0.0; L];
            for l in 0..L {
                norm[l] = p_re[l] * p_re[l] + p_im[l] * p_im[l];
            }
            if (0..L).any(|l| active[l] && norm[l] == 0.0) {
                return false;
            }
            for l in 0..L {
                inv_re[k][l] = p_re[l] / norm[l];
                inv_im[k][l] = -p_im[l] / norm[l];
            }
            let inverse = (&inv_re[k], &inv_im[k]);
            let (re_upper, re_lower) = u_re.split_at_mut((k + 1) * n);
            let (im_upper, im_lower) = u_im.split_at_mut((k + 1) * n);
            let (pivot_re, pivot_im) = (&re_upper[k * n..], &im_upper[k * n..]);
            let (x_upper, x_lower) = x_re.split_at_mut(k + 1);
            let (y_upper, y_lower) = x_im.split_at_mut(k + 1);
            let xk = (&x_upper[k], &y_upper[k]);
            for r in k + 1..n {
                // factor = u_kr / u_kk.
                (*f_re, *f_im) = product((&pivot_re[r], &pivot_im[r]), inverse);
                let factor = (&*f_re, &*f_im);
                let row = (r - k - 1) * n;
                for b in r..n {
                    let source = (&pivot_re[b], &pivot_im[b]);
                    let target = (&mut re_lower[row + b], &mut im_lower[row + b]);
                    subtract_product(target, factor, source);
                }
                let target = (&mut x_lower[r - k - 1], &mut y_lower[r - k - 1]);
                subtract_product(target, factor, xk);
            }
        }
        for k in (0..n).rev() {
            let (mut sum_re, mut sum_im) = (x_re[k], x_im[k]);
            for b in k + 1..n {
                let entry = (&u_re[k * n + b], &u_im[k * n + b]);
                subtract_product((&mut sum_re, &mut sum_im), entry, (&x_re[b], &x_im[b]));
            }
            (x_re[k], x_im[k]) = product((&sum_re, &sum_im), (&inv_re[k], &inv_im[k]));
        }
        for l in (0..L).filter(|&l| active[l]) {
            let j = first + l;
            for a in 0..n {
                let to = order(a, j, n);
                (w_re[to][l], w_im[to][l]) = (x_re[a][l], x_im[a][l]);
                if !(w_re[to][l].is_finite() && w_im[to][l].is_finite()) {
                    return false;
                }
            }
        }
        true
    }

    /// Rayleigh-quotient iteration in lock-step for modes `first..first + L`, leaving each
    /// lane's eigenvalue in `s[lane]` and its vector in the lane's z; `None` if one does
    /// not converge.
    fn refine(&mut self, lambda: &[f64], first: usize, scale_c: f64) -> Option<()> {
        let n = self.n();
        let lambda = &lambda[..n];
        for l in 0..L {
            let j = first + l;
            let c = &self.c[..n * n];
            let cjj = c[j * n + j];
            let disc = lambda[j] - 0.25 * cjj * cjj;
            if disc <= 0.0 {
                return None;
            }
            let s = Complex::new(-0.5 * cjj, disc.sqrt());
            self.s[l] = s;
            self.active[l] = true;
            let Split { z_re, z_im, .. } = Self::parts(&mut self.reals, n);
            // First-order start: z_k = −s c̃_kj / (s² + s c̃_kk + ω_k²), z_j = 1.
            for (k, lk) in lambda.iter().enumerate() {
                let zk = if k == j {
                    Complex::new(1.0, 0.0)
                } else {
                    -(s * c[k * n + j]) / (s * s + s * c[k * n + k] + lk)
                };
                (z_re[k][l], z_im[k][l]) = (zk.re, zk.im);
            }
        }
        self.multiply();
        let largest = lambda.iter().copied().fold(0.0, f64::max);
        self.update(lambda, scale_c, largest);
        for _ in 0..MAX_ITERATIONS {
            if !self.active.iter().any(|&a| a) {
                return Some(());
            }
            let active = self.active;
            for l in (0..L).filter(|&l| active[l]) {
                // w = P'(s) z = 2 s z + C̃ z.
                let twice = self.s[l] * 2.0;
                let Split {
                    z_re,
                    z_im,
                    cz_re,
                    cz_im,
                    w_re,
                    w_im,
                    ..
                } = self.split();
                for k in 0..n {
                    let z = Complex::new(z_re[k][l], z_im[k][l]);
                    let w = z * twice + Complex::new(cz_re[k][l], cz_im[k][l]);
                    (w_re[k][l], w_im[k][l]) = (w.re, w.im);
                }
            }
            if !self.solve(lambda, first) {
                return None;
            }
            for l in (0..L).filter(|&l| active[l]) {
                let Split {
                    z_re,
                    z_im,
                    w_re,
                    w_im,
                    ..
                } = self.split();
                let w = |k: usize| Complex::new(w_re[k][l], w_im[k][l]);
                let (imax, _) = (0..n).fold((0, 0.0), |acc, k| {
                    let size = w(k).norm_sqr();
                    if size > acc.1 { (k, size) } else { acc }
                });
                let inverse = w(imax).inv();
                for k in 0..n {
                    let zk = w(k) * inverse;
                    (z_re[k][l], z_im[k][l]) = (zk.re, zk.im);
                }
            }
            self.multiply();
            self.update(lambda, scale_c, largest);
        }
        (!self.active.iter().any(|&a| a)).then_some(())
    }

    /// Each active lane's s ← the root of zᵀP(s)z = (zᵀz) s² + (zᵀC̃z) s + zᵀΛz = 0 nearest
    /// it (bilinear forms: P is complex symmetric); a lane stops when ‖P(s) z‖ =
    /// ‖s² z + s C̃z + Λz‖ is below 1e-13 of the scale of its terms
    /// (|s|² + |s| max|c̃| + max ω²) ‖z‖. The sums run over the lanes at once.
    fn update(&mut self, lambda: &[f64], scale_c: f64, largest: f64) {
        let n = self.n();
        let lambda = &lambda[..n];
        let Self {
            reals,
            s: eigenvalues,
            active,
            ..
        } = self;
        let Split {
            z_re,
            z_im,
            cz_re,
            cz_im,
            ..
        } = Self::parts(reals, n);
        let zero = [0.0; L];
        let (mut a_re, mut a_im, mut b_re, mut b_im) = (zero, zero, zero, zero);
        let (mut d_re, mut d_im) = (zero, zero);
        for k in 0..n {
            let (zr, zi, cr, ci, lk) = (&z_re[k], &z_im[k], &cz_re[k], &cz_im[k], lambda[k]);
            for l in 0..L {
                let (square_re, square_im) =
                    (zr[l] * zr[l] - zi[l] * zi[l], zr[l] * zi[l] + zi[l] * zr[l]);
                a_re[l] += square_re;
                a_im[l] += square_im;
                b_re[l] += zr[l] * cr[l] - zi[l] * ci[l];
                b_im[l] += zr[l] * ci[l] + zi[l] * cr[l];
                d_re[l] += square_re * lk;
                d_im[l] += square_im * lk;
            }
        }
        let (mut s_re, mut s_im, mut s2_re, mut s2_im) = (zero, zero, zero, zero);
        for l in 0..L {
            let s = nearest_root(
                Complex::new(a_re[l], a_im[l]),
                Complex::new(b_re[l], b_im[l]),
                Complex::new(d_re[l], d_im[l]),
                eigenvalues[l],
            );
            let s2 = s * s;
            (s_re[l], s_im[l], s2_re[l], s2_im[l]) = (s.re, s.im, s2.re, s2.im);
        }
        let (mut residual, mut z_norm) = (zero, zero);
        for k in 0..n {
            let (zr, zi, cr, ci, lk) = (&z_re[k], &z_im[k], &cz_re[k], &cz_im[k], lambda[k]);
            for l in 0..L {
                // z_k (s² + ω_k²) + (C̃z)_k s.
                let t_re = s2_re[l] + lk;
                let re = (zr[l] * t_re - zi[l] * s2_im[l]) + (cr[l] * s_re[l] - ci[l] * s_im[l]);
                let im = (zr[l] * s2_im[l] + zi[l] * t_re) + (cr[l] * s_im[l] + ci[l] * s_re[l]);
                residual[l] += re * re + im * im;
                z_norm[l] += zr[l] * zr[l] + zi[l] * zi[l];
            }
        }
        for l in 0..L {
            if !active[l] {
                continue;
            }
            let s = Complex::new(s_re[l], s_im[l]);
            let size = s.norm_sqr() + s.norm_sqr().sqrt() * scale_c + largest;
            eigenvalues[l] = s;
            active[l] = residual[l] > 1e-26 * size * size * z_norm[l];
        }
    }
}

/// The root of a s² + b s + d = 0 nearest `near`.
#[inline(always)]
fn nearest_root(
    a: Complex<f64>,
    b: Complex<f64>,
    d: Complex<f64>,
    near: Complex<f64>,
) -> Complex<f64> {
    let root = principal_sqrt(b * b - a * d * 4.0);
    let half = (a * 2.0).inv();
    let (r1, r2) = ((-b + root) * half, (-b - root) * half);
    if (r1 - near).norm_sqr() <= (r2 - near).norm_sqr() {
        r1
    } else {
        r2
    }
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

    /// The lock-step code of every compiled size (2–12) and the mode-by-mode code for any size
    /// give the same bits, values and vectors (the same operations per mode in the same order).
    #[test]
    fn lock_step_and_mode_by_mode_give_the_same_bits() {
        let o = ModalOptions::default();
        let mut accepted = 0;
        for n in 2..=12 {
            for seed in 0..4 {
                let system = random_system(n, seed);
                let basis = ModalBasis::of(&system).unwrap();
                let (phi, lambda, damping) = (basis.phi(), basis.lambda(), system.damping());
                let sized = damped_roots(damping, phi, lambda, &o, true);
                let any = roots::<0, 1>(damping, phi, lambda, &o, true);
                assert_eq!(sized, any, "n = {n}, seed {seed}");
                accepted += usize::from(sized.is_some());
            }
        }
        assert!(accepted >= 40, "accepted only {accepted} of 44");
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
