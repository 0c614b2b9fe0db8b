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

/// A start whose relative residual exceeds this takes [`SWEEPS`] Gauss–Seidel sweeps before
/// its first step: the step roughly cubes the residual, and the test wants 1e-13.
const SWEEP_ABOVE: f64 = 1e-5;

/// Gauss–Seidel sweeps for a start far from its mode.
const SWEEPS: usize = 2;

/// The damped modes by two-sided Rayleigh-quotient iteration on the quadratic eigenproblem in
/// the mass-normalized undamped modal coordinates q = Φ z (ΦᵀMΦ = I, ΦᵀKΦ = Λ = diag ω_j²,
/// C̃ = ΦᵀCΦ):
///
/// `P(s) z = (s² I + s C̃ + Λ) z = 0`.
///
/// For mode j it starts from s = −c̃_jj/2 + i√(ω_j² − c̃_jj²/4) (the mode's own damping) and
/// the first-order vector z_j = 1, z_k = −s c̃_kj/(s² + s c̃_kk + ω_k²), and takes s ← the root
/// of zᵀP(s)z = 0 nearest s. A start whose residual is still above 1e-5 of the scale of its
/// terms (typically a mode in a cluster of near-equal frequencies, such as six wheel-hop modes)
/// is first improved by two Gauss–Seidel sweeps on the rows k ≠ j of P(s)z = 0 and its
/// quotient taken again. Then it repeats z ← P(s)⁻¹ P'(s) z (P' = 2sI + C̃) and the quotient
/// (P is complex symmetric, so this two-sided quotient converges cubically) until the residual
/// ‖P(s)z‖ is below 1e-13 of the scale of its terms. The result is accepted only if every mode
/// converged (at most 12 iterations), the n roots are distinct and clearly complex, and
/// together with their conjugates they reproduce tr A = −tr C̃ and det A = Π ω_j² of the state
/// matrix (Vieta) to 1e-10; otherwise `None` (an overdamped mode, a near-double root, a start
/// that fell on another mode's root) and the caller uses the Schur route.
///
/// The code is compiled once per size from 2 to 12 coordinates (the loops unrolled, the
/// buffers arrays on the stack), where lanes of up to six modes (three or four from 7 on)
/// iterate in lock-step, each step's arithmetic running over the lanes at once (vectorized); a
/// lane whose mode has converged takes the next mode not yet started, so no lane idles while
/// modes remain. It is compiled once more for any size, one mode at a time (buffers on the
/// heap). Each mode sees the same operations in the same order either way, so both give the
/// same bits. Every one of these builds exists twice, for the baseline instruction set and for
/// AVX2, and the widest the CPU has runs (chosen at run time); again the same bits. The 3-DOF
/// fast path ([`crate::System3::damped_newton`]) runs this same code, with its results in
/// arrays: from the same undamped modes, the same bits.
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

/// The Rayleigh-quotient steps (one complex solve each) that [`damped_modes_newton`] takes
/// for all modes of `system` together, `None` when it declines: the measure of its cost that
/// BENCHMARKS.md and the tests quote.
#[must_use]
pub fn newton_steps(system: &LinearSystem, options: &ModalOptions) -> Option<usize> {
    let basis = ModalBasis::of(system).ok()?;
    damped_roots(
        system.damping(),
        basis.phi(),
        basis.lambda(),
        options,
        false,
    )
    .map(|r| r.steps)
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
    /// Rayleigh-quotient steps (solves) taken by all modes together.
    pub(crate) steps: usize,
}

/// The iteration and its acceptance tests of [`damped_modes_newton`] for the damping matrix,
/// the mass-normalized modes Φ by rows and λ = ω²; compiled once per size from 2 to 12
/// coordinates (the loops unrolled, the buffers' lengths known, the modes in lanes that
/// iterate in lock-step) and once for any size (one mode at a time).
pub(crate) fn damped_roots(
    damping: &DMatrix<f64>,
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    vectors: bool,
) -> Option<Roots> {
    roots_on(Isa::Widest, damping, phi, lambda, options, vectors)
}

/// [`damped_roots`] into the caller's buffers, for C column-major (n²): the roots to `values`
/// (n), the shapes q = Φ z, unscaled, to `vectors` (mode j at `j n..(j + 1) n`; n², or empty
/// for none); the steps taken, `None` when the route declines. From 2 to 12 coordinates the
/// iteration's own buffers are on the stack, so with arrays here nothing is allocated: the
/// 3-DOF path ([`crate::System3::damped_newton`]) runs the general route's code this way.
pub(crate) fn damped_roots_into(
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    values: &mut [Complex<f64>],
    vectors: &mut [Complex<f64>],
) -> Option<usize> {
    roots_into(Isa::Widest, damping, phi, lambda, options, values, vectors)
}

/// Which build of the iteration runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    /// The widest vector instructions the CPU has, chosen at run time.
    Widest,
    /// The target's baseline instruction set (the tests compare the two builds' bits).
    #[cfg_attr(not(test), allow(dead_code))]
    Baseline,
}

/// The lanes of the build for `n` coordinates (2 to 12): one per mode up to 6, then 4 (3 at 9).
const fn lanes(n: usize) -> usize {
    match n {
        7 | 8 | 10 | 11 | 12 => 4,
        9 => 3,
        _ => n,
    }
}

/// Lengths of [`Buffers::start`] and [`Buffers::reals`] for n coordinates (as [`Group`] cuts
/// them).
const fn start_len(n: usize) -> usize {
    2 * n * (n + 1)
}

/// See [`start_len`].
const fn reals_len(n: usize) -> usize {
    3 * row(n, n) + 11 * n
}

/// [`damped_roots`] on the build `isa`.
fn roots_on(
    isa: Isa,
    damping: &DMatrix<f64>,
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    keep_vectors: bool,
) -> Option<Roots> {
    let n = lambda.len();
    if damping.nrows() != n || damping.ncols() != n {
        return None;
    }
    let mut values = vec![Complex::new(0.0, 0.0); n];
    let mut vectors = vec![Complex::new(0.0, 0.0); if keep_vectors { n * n } else { 0 }];
    let steps = roots_into(
        isa,
        damping.as_slice(),
        phi,
        lambda,
        options,
        &mut values,
        &mut vectors,
    )?;
    Some(Roots {
        values,
        vectors,
        steps,
    })
}

/// [`damped_roots_into`] on the build `isa`: the build compiled for the size, else the one for
/// any size.
fn roots_into(
    isa: Isa,
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    values: &mut [Complex<f64>],
    vectors: &mut [Complex<f64>],
) -> Option<usize> {
    macro_rules! sized {
        ($($n:literal),*) => {
            match lambda.len() {
                $($n => on_stack::<$n, { lanes($n) }, { $n * $n }, { start_len($n) },
                    { reals_len($n) }>(isa, damping, phi, lambda, options, values, vectors),)*
                _ => on_heap(isa, damping, phi, lambda, options, values, vectors),
            }
        };
    }
    sized!(2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12)
}

/// The build for `N` coordinates with `L` lanes (L ≤ N), its buffers arrays on the stack of
/// lengths `C` = N², `S` = [`start_len`] and `R` = [`reals_len`] (each size in a frame of
/// its own).
#[inline(never)]
fn on_stack<const N: usize, const L: usize, const C: usize, const S: usize, const R: usize>(
    isa: Isa,
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    values: &mut [Complex<f64>],
    vectors: &mut [Complex<f64>],
) -> Option<usize> {
    let (mut c, mut start, mut reals) = ([0.0; C], [0.0; S], [Lane::<L>::ZERO; R]);
    let buffers = Buffers {
        c: &mut c,
        start: &mut start,
        reals: &mut reals,
        roots: values,
        vectors,
    };
    solve_on::<N, L>(isa, damping, phi, lambda, options, buffers)
}

/// The build for any size (one mode at a time), its buffers on the heap.
fn on_heap(
    isa: Isa,
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    values: &mut [Complex<f64>],
    vectors: &mut [Complex<f64>],
) -> Option<usize> {
    let n = lambda.len();
    let (mut c, mut start) = (vec![0.0; n * n], vec![0.0; start_len(n)]);
    let mut reals = vec![Lane::<1>::ZERO; reals_len(n)];
    let buffers = Buffers {
        c: &mut c,
        start: &mut start,
        reals: &mut reals,
        roots: values,
        vectors,
    };
    solve_on::<0, 1>(isa, damping, phi, lambda, options, buffers)
}

/// The iteration for `N` coordinates (0: any number) with `L` lanes (L ≤ n) in the caller's
/// buffers, compiled for the baseline instruction set and for the widest vectors the CPU may
/// have (AVX2 on x86-64), chosen when it runs (`pulp`'s dispatch). Both give the same bits: the
/// same operations in the same order, only more lanes per instruction (no fused multiply-adds:
/// Rust never contracts a product and a sum into one).
fn solve_on<const N: usize, const L: usize>(
    isa: Isa,
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    buffers: Buffers<'_, L>,
) -> Option<usize> {
    let iteration = Iteration::<N, L> {
        damping,
        phi,
        lambda,
        options,
        buffers,
    };
    match isa {
        Isa::Widest => pulp::Arch::new().dispatch(iteration),
        Isa::Baseline => pulp::WithSimd::with_simd(iteration, pulp::Scalar::new()),
    }
}

/// The numbers of the iteration for n coordinates, zeroed, borrowed from its caller: arrays on
/// the stack for the sizes compiled ([`on_stack`]), `Vec`s for any other ([`on_heap`]).
struct Buffers<'a, const L: usize> {
    /// C̃ = ΦᵀCΦ (n²).
    c: &'a mut [f64],
    /// Every mode's start ([`Group::start`], [`start_len`]).
    start: &'a mut [f64],
    /// The lanes' numbers ([`Group::reals`], [`reals_len`]).
    reals: &'a mut [Lane<L>],
    /// The roots, one per mode (n).
    roots: &'a mut [Complex<f64>],
    /// The shapes q = Φ z (n², mode j at `j n..(j + 1) n`), or empty when not wanted.
    vectors: &'a mut [Complex<f64>],
}

/// The arguments of [`iterate`], for `pulp` to compile it once per instruction set.
struct Iteration<'a, const N: usize, const L: usize> {
    /// C, column-major (n²).
    damping: &'a [f64],
    phi: &'a [f64],
    lambda: &'a [f64],
    options: &'a ModalOptions,
    buffers: Buffers<'a, L>,
}

impl<const N: usize, const L: usize> pulp::WithSimd for Iteration<'_, N, L> {
    type Output = Option<usize>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Option<usize> {
        iterate::<N, L>(
            self.damping,
            self.phi,
            self.lambda,
            self.options,
            self.buffers,
        )
    }
}

/// The iteration of [`solve_on`]: each lane holds one mode until it converges and then takes
/// the next mode not yet started, so the lanes stay busy however many steps each mode needs.
/// The roots and shapes go to `buffers`; the steps taken by all modes are returned.
#[inline(always)]
fn iterate<const N: usize, const L: usize>(
    damping: &[f64],
    phi: &[f64],
    lambda: &[f64],
    options: &ModalOptions,
    buffers: Buffers<'_, L>,
) -> Option<usize> {
    let n = crate::size::<N>(lambda.len());
    let Buffers {
        c,
        start,
        reals,
        roots,
        vectors,
    } = buffers;
    let vectors_fit = vectors.is_empty() || vectors.len() == n * n;
    if phi.len() != n * n
        || damping.len() != n * n
        || L > n
        || c.len() != n * n
        || start.len() != start_len(n)
        || reals.len() != reals_len(n)
        || roots.len() != n
        || !vectors_fit
    {
        return None;
    }
    let lambda = &lambda[..n];
    let mut group = Group::<N, L>::new(damping, phi, n, c, start, reals);
    group.starts(lambda)?;
    let scale_c = group.c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let largest = lambda.iter().copied().fold(0.0, f64::max);
    let mut next = 0;
    // The lanes that hold a mode not yet recorded.
    let mut busy = [false; L];
    loop {
        // Free lanes take the next modes (a start may already satisfy the test).
        loop {
            let mut fresh = [false; L];
            for lane in 0..L {
                if !busy[lane] && next < n {
                    group.load(lane, next, lambda);
                    (busy[lane], fresh[lane]) = (true, true);
                    next += 1;
                }
            }
            if !fresh.contains(&true) {
                break;
            }
            group.multiply();
            group.update(lambda, &fresh, scale_c, largest);
            group.record(&mut busy, phi, options, roots, vectors)?;
            // A start still far from its mode first takes Gauss–Seidel sweeps.
            let far = group.far(&fresh);
            if far.contains(&true) {
                group.sweep(&far, lambda);
                group.multiply();
                group.update(lambda, &far, scale_c, largest);
                group.record(&mut busy, phi, options, roots, vectors)?;
            }
        }
        if !busy.contains(&true) {
            break;
        }
        group.step()?;
        group.update(lambda, &busy, scale_c, largest);
        group.record(&mut busy, phi, options, roots, vectors)?;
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
    Some(group.total_steps)
}

/// C̃ = Φᵀ C Φ (row-major, symmetric) into `c` for C column-major and Φ given by rows
/// (`phi[j n + i]` = φ_j,i):
/// t = C φ_k as a sum of C's columns (in `t`, n long), then c̃_jk = φ_j · t for j ≤ k.
#[inline(always)]
fn modal_damping(damping: &[f64], phi: &[f64], n: usize, c: &mut [f64], t: &mut [f64]) {
    let (damping, phi, c, t) = (
        &damping[..n * n],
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

/// Where row `a` of an n × n upper triangle stored by rows starts (its entries b = a..n follow).
#[inline(always)]
const fn row(a: usize, n: usize) -> usize {
    a * (2 * n + 1 - a) / 2
}

/// One number per lane, aligned to 32 bytes so that the lanes' arithmetic may read its operands
/// straight from memory (an aligned vector load folded into the operation).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
struct Lane<const L: usize>([f64; L]);

impl<const L: usize> Lane<L> {
    const ZERO: Self = Self([0.0; L]);
}

impl<const L: usize> std::ops::Index<usize> for Lane<L> {
    type Output = f64;
    #[inline(always)]
    fn index(&self, l: usize) -> &f64 {
        &self.0[l]
    }
}

impl<const L: usize> std::ops::IndexMut<usize> for Lane<L> {
    #[inline(always)]
    fn index_mut(&mut self, l: usize) -> &mut f64 {
        &mut self.0[l]
    }
}

/// The iteration's state for `L` lanes, each holding one mode, iterated in lock-step (the
/// inner loops run over the lanes, the same operations on independent data, which
/// vectorizes). Real and imaginary parts are stored apart; matrices are upper triangles
/// stored by rows ([`row`]).
struct Group<'a, const N: usize, const L: usize> {
    n: usize,
    /// C̃ = ΦᵀCΦ (row-major, n²).
    c: &'a mut [f64],
    /// Each lane's C̃ and Λ in its mode's elimination order (n(n+1)/2 and n entries); Re and Im
    /// of P(s) in that order, overwritten by its upper factor (n(n+1)/2 each); the right-hand
    /// side then solution in that order (x), each pivot's inverse, z, C̃z and w = P'(s)z then
    /// P(s)⁻¹w (n entries each).
    reals: &'a mut [Lane<L>],
    /// Every mode's start: Re and Im of s_j (n each), then of z (n² each, z_k of mode j at
    /// `k n + j`).
    start: &'a mut [f64],
    /// Each lane's mode.
    mode: [usize; L],
    /// Each lane's s.
    s: [Complex<f64>; L],
    /// Whether each lane's mode still iterates.
    active: [bool; L],
    /// The steps each lane's mode has taken.
    steps: [usize; L],
    /// Each lane's last relative residual, squared (‖P(s)z‖ over the scale of its terms).
    distance: [f64; L],
    /// The steps of the modes recorded so far.
    total_steps: usize,
}

/// A group's buffers, borrowed apart: the permuted C̃ (`cp`, a triangle) and Λ (`lp`, n), the
/// triangle u, and `*_re`/`*_im` of x, inverse, z, cz and w (n each).
struct Split<'a, const L: usize> {
    cp: &'a mut [Lane<L>],
    lp: &'a mut [Lane<L>],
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
}

/// Each lane's complex number as its real and imaginary parts apart.
#[inline(always)]
fn apart<const L: usize>(values: &[Complex<f64>; L]) -> (Lane<L>, Lane<L>) {
    let (mut re, mut im) = (Lane::ZERO, Lane::ZERO);
    for l in 0..L {
        (re[l], im[l]) = (values[l].re, values[l].im);
    }
    (re, im)
}

/// The complex product (a_re + i a_im)(b_re + i b_im) lane by lane, as `Complex`'s `Mul`.
#[inline(always)]
fn product<const L: usize>(
    (a_re, a_im): (&Lane<L>, &Lane<L>),
    (b_re, b_im): (&Lane<L>, &Lane<L>),
) -> (Lane<L>, Lane<L>) {
    let (mut re, mut im) = (Lane::ZERO, Lane::ZERO);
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

impl<'a, const N: usize, const L: usize> Group<'a, N, L> {
    #[inline(always)]
    fn n(&self) -> usize {
        crate::size::<N>(self.n)
    }

    /// The state in the zeroed buffers `c` (n²), `start` ([`start_len`]) and `reals`
    /// ([`reals_len`]), with C̃ = ΦᵀCΦ computed (C column-major).
    #[inline(always)]
    fn new(
        damping: &[f64],
        phi: &[f64],
        n: usize,
        c: &'a mut [f64],
        start: &'a mut [f64],
        reals: &'a mut [Lane<L>],
    ) -> Self {
        // `start` is written whole by `starts`: its first n numbers hold C φ_k meanwhile.
        modal_damping(damping, phi, n, c, &mut start[..n]);
        Self {
            n,
            c,
            reals,
            start,
            mode: [0; L],
            s: [Complex::new(0.0, 0.0); L],
            active: [false; L],
            steps: [0; L],
            distance: [0.0; L],
            total_steps: 0,
        }
    }

    /// The buffers of `reals` cut to their lengths (so that with a compile-time n the bounds
    /// are known), C̃ staying borrowable.
    #[inline(always)]
    fn parts(reals: &mut [Lane<L>], n: usize) -> Split<'_, L> {
        let n = crate::size::<N>(n);
        let triangle = row(n, n);
        let (cp, rest) = reals.split_at_mut(triangle);
        let (u_re, rest) = rest.split_at_mut(triangle);
        let (u_im, rest) = rest.split_at_mut(triangle);
        let (lp, rest) = rest.split_at_mut(n);
        let (x_re, rest) = rest.split_at_mut(n);
        let (x_im, rest) = rest.split_at_mut(n);
        let (inv_re, rest) = rest.split_at_mut(n);
        let (inv_im, rest) = rest.split_at_mut(n);
        let (z_re, rest) = rest.split_at_mut(n);
        let (z_im, rest) = rest.split_at_mut(n);
        let (cz_re, rest) = rest.split_at_mut(n);
        let (cz_im, rest) = rest.split_at_mut(n);
        let (w_re, w_im) = rest.split_at_mut(n);
        Split {
            cp,
            lp,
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
            w_im: &mut w_im[..n],
        }
    }

    /// Every buffer of `reals`, borrowed apart.
    #[inline(always)]
    fn split(&mut self) -> Split<'_, L> {
        let n = self.n();
        Self::parts(self.reals, n)
    }

    /// Every mode's start, the modes being the inner (vectorized) loop: s_j = −c̃_jj/2 +
    /// i√(ω_j² − c̃_jj²/4) (the mode's own damping) and the first-order vector z_k =
    /// −s_j c̃_kj / (s_j² + s_j c̃_kk + ω_k²), z_j = 1 (at `k n + j`), in `Complex`'s arithmetic;
    /// `None` if a mode's own damping is critical or more.
    #[inline(always)]
    fn starts(&mut self, lambda: &[f64]) -> Option<()> {
        let n = self.n();
        let (lambda, c) = (&lambda[..n], &self.c[..n * n]);
        let (s_re, rest) = self.start.split_at_mut(n);
        let (s_im, rest) = rest.split_at_mut(n);
        let (z_re, z_im) = rest.split_at_mut(n * n);
        for j in 0..n {
            let cjj = c[j * n + j];
            let disc = lambda[j] - 0.25 * cjj * cjj;
            if disc <= 0.0 {
                return None;
            }
            (s_re[j], s_im[j]) = (-0.5 * cjj, disc.sqrt());
        }
        for (k, (c_row, lk)) in c.chunks_exact(n).zip(lambda).enumerate() {
            let ckk = c_row[k];
            let (z_re, z_im) = (&mut z_re[k * n..(k + 1) * n], &mut z_im[k * n..(k + 1) * n]);
            for j in 0..n {
                let (sr, si, ckj) = (s_re[j], s_im[j], c_row[j]);
                let (square_re, square_im) = (sr * sr - si * si, sr * si + si * sr);
                let (den_re, den_im) = ((square_re + sr * ckk) + lk, square_im + si * ckk);
                let (num_re, num_im) = (-(sr * ckj), -(si * ckj));
                let norm = den_re * den_re + den_im * den_im;
                z_re[j] = (num_re * den_re + num_im * den_im) / norm;
                z_im[j] = (num_im * den_re - num_re * den_im) / norm;
            }
            (z_re[k], z_im[k]) = (1.0, 0.0);
        }
        Some(())
    }

    /// Lane `lane` takes mode j: its C̃ and Λ in j's elimination order and its start
    /// ([`Group::starts`]).
    #[inline(always)]
    fn load(&mut self, lane: usize, j: usize, lambda: &[f64]) {
        let n = self.n();
        let lambda = &lambda[..n];
        let c = &self.c[..n * n];
        let (s_re, rest) = self.start.split_at(n);
        let (s_im, rest) = rest.split_at(n);
        let (start_re, start_im) = rest.split_at(n * n);
        (self.mode[lane], self.s[lane]) = (j, Complex::new(s_re[j], s_im[j]));
        (self.active[lane], self.steps[lane]) = (true, 0);
        let Split {
            cp, lp, z_re, z_im, ..
        } = Self::parts(self.reals, n);
        // Row a of the order is row `order(a, j, n)` of C̃ with column j moved to the end.
        for a in 0..n {
            let ra = order(a, j, n);
            let (c_row, start) = (&c[ra * n..(ra + 1) * n], row(a, n));
            let last = row(a + 1, n) - 1;
            for b in a..n - 1 {
                cp[start + b - a][lane] = c_row[b + usize::from(b >= j)];
            }
            cp[last][lane] = c_row[j];
            lp[a][lane] = lambda[ra];
        }
        for k in 0..n {
            (z_re[k][lane], z_im[k][lane]) = (start_re[k * n + j], start_im[k * n + j]);
        }
    }

    /// For every lane of `busy` whose mode has converged: the root (refused unless clearly
    /// complex, Im s > τ |s|) and, when kept, the shape q = Φ z = Σ_k z_k φ_k, recorded at the
    /// mode's place; the lane is then free.
    #[inline(always)]
    fn record(
        &mut self,
        busy: &mut [bool; L],
        phi: &[f64],
        options: &ModalOptions,
        roots: &mut [Complex<f64>],
        vectors: &mut [Complex<f64>],
    ) -> Option<()> {
        let n = self.n();
        for lane in 0..L {
            if !busy[lane] || self.active[lane] {
                continue;
            }
            busy[lane] = false;
            self.total_steps += self.steps[lane];
            let (s, j) = (self.s[lane], self.mode[lane]);
            // Squared; an overflowing |s|² declines too.
            let tolerance = options.critical_tolerance;
            if s.im <= 0.0 || s.im * s.im <= tolerance * tolerance * s.norm_sqr() {
                return None;
            }
            roots[j] = s;
            if !vectors.is_empty() {
                let Split { z_re, z_im, .. } = Self::parts(self.reals, n);
                let (mut q_re, mut q_im) = ([0.0; N], [0.0; N]);
                let (q_re, q_im) = if N == 0 {
                    (&mut vec![0.0; n][..], &mut vec![0.0; n][..])
                } else {
                    (&mut q_re[..], &mut q_im[..])
                };
                for (k, row) in phi[..n * n].chunks_exact(n).enumerate() {
                    let (zk_re, zk_im) = (z_re[k][lane], z_im[k][lane]);
                    for ((re, im), p) in q_re.iter_mut().zip(q_im.iter_mut()).zip(row) {
                        *re += zk_re * p;
                        *im += zk_im * p;
                    }
                }
                for ((q, re), im) in vectors[j * n..(j + 1) * n]
                    .iter_mut()
                    .zip(&*q_re)
                    .zip(&*q_im)
                {
                    *q = Complex::new(*re, *im);
                }
            }
        }
        Some(())
    }

    /// The lanes of `lanes` whose mode still iterates with a relative residual above
    /// [`SWEEP_ABOVE`]: one Rayleigh-quotient step from there would not reach the test.
    #[inline(always)]
    fn far(&self, lanes: &[bool; L]) -> [bool; L] {
        let mut far = [false; L];
        for l in 0..L {
            far[l] = lanes[l] && self.active[l] && self.distance[l] > SWEEP_ABOVE * SWEEP_ABOVE;
        }
        far
    }

    /// [`SWEEPS`] Gauss–Seidel sweeps on the rows k ≠ j of P(s) z = 0 in each lane of `lanes`
    /// (s fixed at the lane's quotient, z_j = 1 kept): z_k ← −s (Σ_{m≠k} c̃_km z_m) / (s² +
    /// s c̃_kk + ω_k²) for k = 0 … n−1, each row using the rows before it. This corrects the
    /// first-order start within a cluster of near-equal frequencies (the wheel-hop modes),
    /// where the start is poor, so that one step then converges. The other lanes are left as
    /// they are.
    #[inline(always)]
    fn sweep(&mut self, lanes: &[bool; L], lambda: &[f64]) {
        let n = self.n();
        let (lambda, c) = (&lambda[..n], &self.c[..n * n]);
        let (s_lanes, modes) = (&self.s, &self.mode);
        let Split {
            inv_re,
            inv_im,
            z_re,
            z_im,
            ..
        } = Self::parts(self.reals, n);
        let (s_re, s_im) = apart(s_lanes);
        let (s2_re, s2_im) = product((&s_re, &s_im), (&s_re, &s_im));
        // 1 / (s² + s c̃_kk + ω_k²) per row and lane.
        for (k, lk) in lambda.iter().enumerate() {
            let ckk = c[k * n + k];
            for l in 0..L {
                let d_re = s2_re[l] + s_re[l] * ckk + lk;
                let d_im = s2_im[l] + s_im[l] * ckk;
                let norm = d_re * d_re + d_im * d_im;
                (inv_re[k][l], inv_im[k][l]) = (d_re / norm, -d_im / norm);
            }
        }
        for _ in 0..SWEEPS {
            for (k, c_row) in c.chunks_exact(n).enumerate() {
                let (mut t_re, mut t_im) = (Lane::ZERO, Lane::ZERO);
                for (m, ckm) in c_row.iter().enumerate() {
                    if m == k {
                        continue;
                    }
                    for l in 0..L {
                        t_re[l] += ckm * z_re[m][l];
                        t_im[l] += ckm * z_im[m][l];
                    }
                }
                let st = product((&s_re, &s_im), (&t_re, &t_im));
                let (re, im) = product((&st.0, &st.1), (&inv_re[k], &inv_im[k]));
                for l in 0..L {
                    if lanes[l] && modes[l] != k {
                        (z_re[k][l], z_im[k][l]) = (-re[l], -im[l]);
                    }
                }
            }
        }
    }

    /// cz = C̃ z in every lane.
    #[inline(always)]
    fn multiply(&mut self) {
        let n = self.n();
        let c = &self.c[..n * n];
        let Split {
            z_re,
            z_im,
            cz_re,
            cz_im,
            ..
        } = Self::parts(self.reals, n);
        for (i, row) in c.chunks_exact(n).enumerate() {
            let (mut re, mut im) = (Lane::ZERO, Lane::ZERO);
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

    /// One Rayleigh-quotient step for every active lane: z ← P(s)⁻¹ P'(s) z scaled so that its
    /// largest component is 1, and cz = C̃z; `None` if a mode has taken its most steps, or its
    /// solve failed.
    #[inline(always)]
    fn step(&mut self) -> Option<()> {
        let n = self.n();
        let active = self.active;
        for l in (0..L).filter(|&l| active[l]) {
            if self.steps[l] == MAX_ITERATIONS {
                return None;
            }
            self.steps[l] += 1;
        }
        // w = P'(s) z = 2 s z + C̃ z in every lane (an idle lane's w is not used).
        let (mut twice_re, mut twice_im) = apart(&self.s);
        for l in 0..L {
            (twice_re[l], twice_im[l]) = (twice_re[l] * 2.0, twice_im[l] * 2.0);
        }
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
            let (re, im) = product((&z_re[k], &z_im[k]), (&twice_re, &twice_im));
            for l in 0..L {
                w_re[k][l] = re[l] + cz_re[k][l];
                w_im[k][l] = im[l] + cz_im[k][l];
            }
        }
        if !self.solve() {
            return None;
        }
        let Split {
            z_re,
            z_im,
            w_re,
            w_im,
            ..
        } = self.split();
        // z = w / w_m for each lane's first component m of largest modulus (active lanes).
        let (mut largest, mut at) = ([0.0; L], [0; L]);
        for k in 0..n {
            for l in 0..L {
                let size = w_re[k][l] * w_re[k][l] + w_im[k][l] * w_im[k][l];
                if size > largest[l] {
                    (largest[l], at[l]) = (size, k);
                }
            }
        }
        let (mut inv_re, mut inv_im) = (Lane::ZERO, Lane::ZERO);
        for l in 0..L {
            let inverse = Complex::new(w_re[at[l]][l], w_im[at[l]][l]).inv();
            (inv_re[l], inv_im[l]) = (inverse.re, inverse.im);
        }
        for k in 0..n {
            let (re, im) = product((&w_re[k], &w_im[k]), (&inv_re, &inv_im));
            for l in 0..L {
                if active[l] {
                    (z_re[k][l], z_im[k][l]) = (re[l], im[l]);
                }
            }
        }
        self.multiply();
        Some(())
    }

    /// w ← P(s)⁻¹ w in every lane, P(s) = s² I + s C̃ + Λ with the lane's own mode eliminated
    /// last. P is complex symmetric, so Gaussian elimination without pivoting keeps every
    /// trailing block symmetric and only the upper triangle is updated (n³/6 operations, half
    /// of LU). The pivots of the other modes are ≈ ω_k² − ω_j² (separated modes, light
    /// damping); the last one, mode j's own, is the one that vanishes at the eigenvalue, as
    /// inverse iteration wants. Without pivoting a poor pivot can cost digits; the caller's
    /// residual test then fails and the Schur route answers. `false` if a pivot of an active
    /// lane is exactly zero or its solution is not finite (the other lanes are solved too,
    /// and ignored).
    #[inline(always)]
    fn solve(&mut self) -> bool {
        let n = self.n();
        let triangle = row(n, n);
        let (s_lanes, active, modes) = (&self.s, &self.active, &self.mode);
        let Split {
            cp,
            lp,
            u_re,
            u_im,
            x_re,
            x_im,
            inv_re,
            inv_im,
            w_re,
            w_im,
            ..
        } = Self::parts(self.reals, n);
        // Each lane's P in its order: s C̃ everywhere, s² + ω² added on the diagonal.
        let (s_re, s_im) = apart(s_lanes);
        let (s2_re, s2_im) = product((&s_re, &s_im), (&s_re, &s_im));
        for ((re, im), c) in u_re[..triangle]
            .iter_mut()
            .zip(u_im[..triangle].iter_mut())
            .zip(&cp[..triangle])
        {
            for l in 0..L {
                re[l] = s_re[l] * c[l];
                im[l] = s_im[l] * c[l];
            }
        }
        for a in 0..n {
            let (re, im, lambda) = (&mut u_re[row(a, n)], &mut u_im[row(a, n)], &lp[a]);
            for l in 0..L {
                re[l] += s2_re[l] + lambda[l];
                im[l] += s2_im[l];
            }
        }
        // x = w in each lane's order: components before j, after j, then j.
        for l in 0..L {
            let j = modes[l];
            for a in 0..n - 1 {
                let from = a + usize::from(a >= j);
                (x_re[a][l], x_im[a][l]) = (w_re[from][l], w_im[from][l]);
            }
            (x_re[n - 1][l], x_im[n - 1][l]) = (w_re[j][l], w_im[j][l]);
        }
        for k in 0..n {
            let (p_re, p_im) = (u_re[row(k, n)], u_im[row(k, n)]);
            let mut norm = Lane::<L>::ZERO;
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
            // Row k (entries k..n) above, rows k + 1.. below.
            let (re_upper, re_lower) = u_re.split_at_mut(row(k + 1, n));
            let (im_upper, im_lower) = u_im.split_at_mut(row(k + 1, n));
            let (pivot_re, pivot_im) = (&re_upper[row(k, n)..], &im_upper[row(k, n)..]);
            let (x_upper, x_lower) = x_re.split_at_mut(k + 1);
            let (y_upper, y_lower) = x_im.split_at_mut(k + 1);
            let xk = (&x_upper[k], &y_upper[k]);
            for r in k + 1..n {
                // factor = u_kr / u_kk.
                let (f_re, f_im) = product((&pivot_re[r - k], &pivot_im[r - k]), inverse);
                let factor = (&f_re, &f_im);
                let start = row(r, n) - row(k + 1, n);
                let targets = re_lower[start..start + n - r]
                    .iter_mut()
                    .zip(im_lower[start..start + n - r].iter_mut());
                let sources = pivot_re[r - k..n - k].iter().zip(&pivot_im[r - k..n - k]);
                for ((t_re, t_im), (a_re, a_im)) in targets.zip(sources) {
                    subtract_product((t_re, t_im), factor, (a_re, a_im));
                }
                let target = (&mut x_lower[r - k - 1], &mut y_lower[r - k - 1]);
                subtract_product(target, factor, xk);
            }
        }
        for k in (0..n).rev() {
            let (mut sum_re, mut sum_im) = (x_re[k], x_im[k]);
            let start = row(k, n);
            for b in k + 1..n {
                let entry = (&u_re[start + b - k], &u_im[start + b - k]);
                subtract_product((&mut sum_re, &mut sum_im), entry, (&x_re[b], &x_im[b]));
            }
            (x_re[k], x_im[k]) = product((&sum_re, &sum_im), (&inv_re[k], &inv_im[k]));
        }
        let mut finite = true;
        for l in (0..L).filter(|&l| active[l]) {
            let j = modes[l];
            for a in 0..n - 1 {
                let to = a + usize::from(a >= j);
                (w_re[to][l], w_im[to][l]) = (x_re[a][l], x_im[a][l]);
            }
            (w_re[j][l], w_im[j][l]) = (x_re[n - 1][l], x_im[n - 1][l]);
            for (re, im) in w_re.iter().zip(w_im.iter()) {
                finite &= re[l].is_finite() && im[l].is_finite();
            }
        }
        finite
    }

    /// Each lane of `lanes`: s ← the root of zᵀP(s)z = (zᵀz) s² + (zᵀC̃z) s + zᵀΛz = 0
    /// nearest it (bilinear forms: P is complex symmetric); its mode stops iterating when
    /// ‖P(s) z‖ = ‖s² z + s C̃z + Λz‖ is below 1e-13 of the scale of its terms
    /// (|s|² + |s| max|c̃| + max ω²) ‖z‖. The sums run over the lanes at once.
    #[inline(always)]
    fn update(&mut self, lambda: &[f64], lanes: &[bool; L], scale_c: f64, largest: f64) {
        let n = self.n();
        let lambda = &lambda[..n];
        let Self {
            reals,
            s: eigenvalues,
            active,
            distance,
            ..
        } = self;
        let Split {
            z_re,
            z_im,
            cz_re,
            cz_im,
            ..
        } = Self::parts(reals, n);
        let zero = Lane::<L>::ZERO;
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
            // The other lanes keep their s (the sums of the others run along: vectorized).
            let s = if lanes[l] {
                nearest_root(
                    Complex::new(a_re[l], a_im[l]),
                    Complex::new(b_re[l], b_im[l]),
                    Complex::new(d_re[l], d_im[l]),
                    eigenvalues[l],
                )
            } else {
                eigenvalues[l]
            };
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
            if !lanes[l] {
                continue;
            }
            let s = Complex::new(s_re[l], s_im[l]);
            let size = s.norm_sqr() + s.norm_sqr().sqrt() * scale_c + largest;
            eigenvalues[l] = s;
            distance[l] = residual[l] / (size * size * z_norm[l]);
            // A NaN residual keeps the mode iterating (its next solve then fails).
            active[l] = residual[l] > 1e-26 * size * size * z_norm[l] || residual[l].is_nan();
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
#[inline(always)]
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

    /// The lock-step code of every compiled size (2–12, buffers on the stack) and the
    /// mode-by-mode code for any size (buffers on the heap) give the same bits, values and vectors (the same operations per mode in the same order),
    /// and so do the build for the widest vectors this CPU has (AVX2 on a recent x86-64) and
    /// the baseline build.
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
                let zero = Complex::new(0.0, 0.0);
                let (mut values, mut vectors) = (vec![zero; n], vec![zero; n * n]);
                let steps = on_heap(
                    Isa::Widest,
                    damping.as_slice(),
                    phi,
                    lambda,
                    &o,
                    &mut values,
                    &mut vectors,
                );
                let any = steps.map(|steps| Roots {
                    values,
                    vectors,
                    steps,
                });
                assert_eq!(sized, any, "n = {n}, seed {seed}");
                let baseline = roots_on(Isa::Baseline, damping, phi, lambda, &o, true);
                assert_eq!(sized, baseline, "n = {n}, seed {seed}: baseline build");
                accepted += usize::from(sized.is_some());
            }
        }
        assert!(accepted >= 40, "accepted only {accepted} of 44");
    }

    /// Six near-equal frequencies (a wheel-hop cluster, 200–205 rad/s) among six separated
    /// ones, M = I, K = diag ω², C = 0.4 GGᵀ (G uniform in (−1, 1)): from the first-order starts
    /// alone the modes take 29 solves (every one at least two; a NumPy replay of the
    /// iteration), with the Gauss–Seidel sweeps 18 (the separated modes one each). The test
    /// asserts fewer than two per mode and agreement with the Schur route.
    #[test]
    fn sweeps_save_solves_around_a_cluster() {
        let omega = [
            26.0, 28.0, 38.0, 66.0, 79.0, 168.0, 200.1, 200.5, 204.1, 204.4, 204.7, 205.3,
        ];
        let n = omega.len();
        let mut state = 7u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let g = DMatrix::from_fn(n, n, |_, _| next());
        let system = LinearSystem::new(
            DMatrix::identity(n, n),
            &g * g.transpose() * 0.4,
            DMatrix::from_diagonal(&DVector::from_iterator(n, omega.iter().map(|w| w * w))),
            DMatrix::zeros(n, 1),
            DMatrix::zeros(n, 1),
            DVector::zeros(n),
        )
        .expect("a valid system");
        let o = ModalOptions::default();
        let basis = ModalBasis::of(&system).unwrap();
        let roots = damped_roots(system.damping(), basis.phi(), basis.lambda(), &o, false)
            .expect("lightly damped, distinct: accepted");
        assert!(roots.steps < 2 * n, "{} solves for {n} modes", roots.steps);
        let mut values = roots.values;
        values.sort_by(crate::damped::ascending);
        let schur = crate::damped_modes_eigen(&system, &o).unwrap();
        for (a, b) in values.iter().zip(&schur) {
            assert!(
                (a - b.eigenvalue).norm() <= 1e-11 * b.eigenvalue.norm(),
                "{a} vs {}",
                b.eigenvalue
            );
        }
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
