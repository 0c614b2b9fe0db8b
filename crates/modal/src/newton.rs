//! Route (c) of analysis II: the damped modes refined from the undamped ones in modal
//! coordinates, for lightly damped systems with separated modes — fast, and an independent
//! check of the Schur route; it declines (returns `None`) whenever it cannot vouch for its
//! answer.

use nalgebra::{Complex, DMatrix, DVector};
use roverdyn_linear::LinearSystem;

use crate::ModalOptions;
use crate::damped::{DampedMode, Regime};
use crate::shapes::normalize;
use crate::undamped::UndampedMode;

/// Most iterations per mode (the iteration converges cubically; three or four are usual).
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
    let phi = DMatrix::from_fn(n, n, |i, j| undamped[j].mass_normalized[i]);
    let c = phi.transpose() * system.damping() * &phi;
    let lambda: Vec<f64> = undamped.iter().map(|m| m.omega * m.omega).collect();
    let scale_c = c.amax();
    let mut roots: Vec<(Complex<f64>, DVector<Complex<f64>>)> = Vec::with_capacity(n);
    let mut work = Workspace::new(&c);
    for j in 0..n {
        let (s, z) = refine(&c, &lambda, j, scale_c, &mut work)?;
        if s.im <= options.critical_tolerance * s.norm() {
            return None;
        }
        roots.push((s, z));
    }
    // Distinct roots, and Vieta on all 2n eigenvalues.
    for a in 0..n {
        for b in a + 1..n {
            let scale = roots[a].0.norm_sqr().max(roots[b].0.norm_sqr());
            if (roots[a].0 - roots[b].0).norm_sqr() <= 1e-16 * scale {
                return None;
            }
        }
    }
    let trace: f64 = roots.iter().map(|(s, _)| 2.0 * s.re).sum();
    let magnitude: f64 = roots.iter().map(|(s, _)| 2.0 * s.norm()).sum();
    if (trace + c.trace()).abs() > 1e-10 * magnitude.max(f64::MIN_POSITIVE) {
        return None;
    }
    let log_det: f64 = roots.iter().map(|(s, _)| s.norm_sqr().ln()).sum();
    let log_expected: f64 = lambda.iter().map(|l| l.ln()).sum();
    if (log_det - log_expected).abs() > 1e-10 * n as f64 {
        return None;
    }
    let phi_c = phi.map(|v| Complex::new(v, 0.0));
    let mut modes: Vec<DampedMode> = roots
        .into_iter()
        .map(|(eigenvalue, z)| {
            let (shape, normalization) = normalize(&(&phi_c * z), options.normalization_tolerance);
            DampedMode {
                eigenvalue,
                regime: Regime::Subcritical,
                shape,
                normalization,
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        a.eigenvalue
            .norm_sqr()
            .total_cmp(&b.eigenvalue.norm_sqr())
            .then(a.eigenvalue.im.total_cmp(&b.eigenvalue.im))
    });
    Some(modes)
}

/// Buffers of the iteration, allocated once per analysis.
struct Workspace {
    n: usize,
    /// C̃, row-major.
    c: Vec<f64>,
    /// P(s) in elimination order, overwritten by its upper factor (row-major).
    p: Vec<Complex<f64>>,
    /// C̃ z.
    cz: Vec<Complex<f64>>,
    /// Right-hand side, then the solution.
    w: Vec<Complex<f64>>,
    /// `w` in the elimination order.
    x: Vec<Complex<f64>>,
}

impl Workspace {
    fn new(c: &DMatrix<f64>) -> Self {
        let n = c.nrows();
        let zero = Complex::new(0.0, 0.0);
        Self {
            n,
            c: (0..n * n).map(|k| c[(k / n, k % n)]).collect(),
            p: vec![zero; n * n],
            cz: vec![zero; n],
            w: vec![zero; n],
            x: vec![zero; n],
        }
    }

    /// cz = C̃ z.
    fn multiply(&mut self, z: &[Complex<f64>]) {
        for (row, out) in self.c.chunks_exact(self.n).zip(self.cz.iter_mut()) {
            *out = z.iter().zip(row).map(|(v, c)| v * *c).sum();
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
    fn solve(&mut self, lambda: &[f64], s: Complex<f64>, j: usize) -> bool {
        let n = self.n;
        let s2 = s * s;
        // Row/column a of the permuted matrix is mode order[a]: all but j, then j.
        let order = |a: usize| {
            if a + 1 == n {
                j
            } else if a < j {
                a
            } else {
                a + 1
            }
        };
        for a in 0..n {
            let (ra, ca) = (order(a), a * n);
            for b in a..n {
                self.p[ca + b] = s * self.c[ra * n + order(b)];
            }
            self.p[ca + a] += s2 + lambda[ra];
            self.x[a] = self.w[ra];
        }
        for k in 0..n {
            let pivot = self.p[k * n + k];
            if pivot.norm_sqr() == 0.0 {
                return false;
            }
            let inverse = pivot.inv();
            for r in k + 1..n {
                let factor = self.p[k * n + r] * inverse;
                let (upper, lower) = self.p.split_at_mut(r * n);
                let (pivot_row, row) = (&upper[k * n + r..k * n + n], &mut lower[r..n]);
                for (target, source) in row.iter_mut().zip(pivot_row) {
                    *target -= factor * *source;
                }
                let sub = factor * self.x[k];
                self.x[r] -= sub;
            }
        }
        for k in (0..n).rev() {
            let mut sum = self.x[k];
            for b in k + 1..n {
                sum -= self.p[k * n + b] * self.x[b];
            }
            self.x[k] = sum / self.p[k * n + k];
        }
        for a in 0..n {
            self.w[order(a)] = self.x[a];
        }
        self.w.iter().all(|v| v.re.is_finite() && v.im.is_finite())
    }
}

/// The root of zᵀP(s)z = (zᵀz) s² + (zᵀC̃z) s + zᵀΛz = 0 nearest `near` (bilinear forms: P is
/// complex symmetric), with `cz` = C̃ z.
fn quotient(
    z: &[Complex<f64>],
    cz: &[Complex<f64>],
    lambda: &[f64],
    near: Complex<f64>,
) -> Complex<f64> {
    let a: Complex<f64> = z.iter().map(|v| v * v).sum();
    let b: Complex<f64> = z.iter().zip(cz).map(|(v, w)| v * w).sum();
    let d: Complex<f64> = z.iter().zip(lambda).map(|(v, l)| v * v * *l).sum();
    let root = principal_sqrt(b * b - a * d * 4.0);
    let (r1, r2) = ((-b + root) / (a * 2.0), (-b - root) / (a * 2.0));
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

/// Rayleigh-quotient iteration for mode j; `None` if it does not converge.
fn refine(
    c: &DMatrix<f64>,
    lambda: &[f64],
    j: usize,
    scale_c: f64,
    work: &mut Workspace,
) -> Option<(Complex<f64>, DVector<Complex<f64>>)> {
    let n = lambda.len();
    let cjj = c[(j, j)];
    let disc = lambda[j] - 0.25 * cjj * cjj;
    if disc <= 0.0 {
        return None;
    }
    let mut s = Complex::new(-0.5 * cjj, disc.sqrt());
    // First-order start: z_k = −s c̃_kj / (s² + s c̃_kk + ω_k²), z_j = 1.
    let mut z: Vec<Complex<f64>> = (0..n)
        .map(|k| {
            if k == j {
                Complex::new(1.0, 0.0)
            } else {
                -(s * c[(k, j)]) / (s * s + s * c[(k, k)] + lambda[k])
            }
        })
        .collect();
    work.multiply(&z);
    s = quotient(&z, &work.cz, lambda, s);
    let largest = lambda.iter().copied().fold(0.0, f64::max);
    if converged(&z, &work.cz, lambda, s, scale_c, largest) {
        return Some((s, DVector::from_vec(z)));
    }
    for _ in 0..MAX_ITERATIONS {
        // w = P'(s) z = 2 s z + C̃ z, then w ← P(s)⁻¹ w.
        for ((w, zk), ck) in work.w.iter_mut().zip(&z).zip(&work.cz) {
            *w = zk * (s * 2.0) + ck;
        }
        if !work.solve(lambda, s, j) {
            break;
        }
        let (imax, _) = work.w.iter().enumerate().fold((0, 0.0), |acc, (i, v)| {
            if v.norm_sqr() > acc.1 {
                (i, v.norm_sqr())
            } else {
                acc
            }
        });
        let pivot = work.w[imax];
        for (zk, wk) in z.iter_mut().zip(&work.w) {
            *zk = wk / pivot;
        }
        work.multiply(&z);
        s = quotient(&z, &work.cz, lambda, s);
        if converged(&z, &work.cz, lambda, s, scale_c, largest) {
            return Some((s, DVector::from_vec(z)));
        }
    }
    None
}

/// Whether ‖P(s) z‖ = ‖s² z + s C̃z + Λz‖ (O(n) with C̃z known) is below 1e-13 of the scale
/// of its terms (|s|² + |s| max|c̃| + max ω²) ‖z‖.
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
