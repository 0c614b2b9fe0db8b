//! The real symmetric eigenproblem A v = λ v on flat buffers (analysis I's A = L⁻¹ K L⁻ᵀ, the
//! damping matrix's semidefiniteness check): Householder reduction to tridiagonal form, then
//! the implicit QL iteration with a Wilkinson-type shift, the rotations accumulated into the
//! eigenvectors when they are wanted.
//!
//! This is the textbook method (Golub & Van Loan §8.3; the same one nalgebra's
//! `SymmetricEigen` implements generically) written for the sizes of a platform model (a few to
//! a few tens of coordinates): one allocation, contiguous rows for every update, and a hypot
//! that takes the square root directly when no overflow is possible, and a values-only mode
//! (no eigenvector accumulation) for the definiteness checks. On the 12-DOF model's reduced
//! stiffness it is as fast as nalgebra's solver (`cargo bench --bench multibody --
//! symmetric_eigen`: 6.8 and 6.9 µs); the tests compare the two on random matrices.

/// Most QL iterations for one eigenvalue (two or three are usual).
const MAX_ITERATIONS: usize = 60;

/// Eigenvalues (ascending) and orthonormal eigenvectors of a real symmetric matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpairs {
    /// Order n.
    pub n: usize,
    /// λ_0 ≤ λ_1 ≤ … ≤ λ_{n−1}.
    pub values: Vec<f64>,
    /// Row j (`vectors[j n .. (j + 1) n]`) is the unit eigenvector of `values[j]`.
    pub vectors: Vec<f64>,
}

impl Eigenpairs {
    /// Eigenvector j (empty when only the values were asked for).
    #[must_use]
    pub fn vector(&self, j: usize) -> &[f64] {
        if self.vectors.is_empty() {
            return &[];
        }
        &self.vectors[j * self.n..(j + 1) * self.n]
    }
}

/// The eigen-decomposition of the symmetric n×n matrix `a` (row-major; only symmetric input is
/// meaningful), with the eigenvectors when `vectors`. `None` if the QL iteration does not
/// converge or a value is not finite: the caller then uses nalgebra's `SymmetricEigen`.
#[must_use]
pub fn symmetric_eigen(mut a: Vec<f64>, n: usize, vectors: bool) -> Option<Eigenpairs> {
    if a.len() != n * n || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some(Eigenpairs {
            n,
            values: Vec::new(),
            vectors: Vec::new(),
        });
    }
    let mut d = vec![0.0; n];
    let mut e = vec![0.0; n];
    let mut w = if vectors {
        vec![0.0; n * n]
    } else {
        Vec::new()
    };
    // Compiled once per size from 2 to 12 (the loops' bounds known) and once for any size.
    macro_rules! sized {
        ($($size:literal)*) => {
            match n {
                $($size => {
                    tridiagonalize::<$size>(&mut a, n, &mut d, &mut e, &mut w);
                    ql::<$size>(&mut d, &mut e, &mut w, n)
                })*
                _ => {
                    tridiagonalize::<0>(&mut a, n, &mut d, &mut e, &mut w);
                    ql::<0>(&mut d, &mut e, &mut w, n)
                }
            }
        };
    }
    if !sized!(2 3 4 5 6 7 8 9 10 11 12) {
        return None;
    }
    // Ascending by a stable insertion sort in place, each eigenvector row moving with its value.
    for i in 1..n {
        let mut j = i;
        while j > 0 && d[j - 1].total_cmp(&d[j]).is_gt() {
            d.swap(j - 1, j);
            if vectors {
                let (head, tail) = w.split_at_mut(j * n);
                head[(j - 1) * n..].swap_with_slice(&mut tail[..n]);
            }
            j -= 1;
        }
    }
    Some(Eigenpairs {
        n,
        values: d,
        vectors: w,
    })
}

/// Reduces `a` to the tridiagonal T = Qᵀ A Q by Householder reflections H_k = I − u uᵀ/h, one
/// per row k = n−1 … 2, each zeroing row k left of the subdiagonal and acting on the leading
/// k×k block. Leaves the diagonal of T in `d`, the off-diagonal in `e` (`e[i]` couples i and
/// i + 1, `e[n − 1]` = 0) and Qᵀ in `w` (row-major, so that row i of `w` is column i of Q;
/// nothing when `w` is empty).
fn tridiagonalize<const N: usize>(
    a: &mut [f64],
    n: usize,
    d: &mut [f64],
    e: &mut [f64],
    w: &mut [f64],
) {
    let n = if N == 0 { n } else { N };
    let (a, d, e) = (&mut a[..n * n], &mut d[..n], &mut e[..n]);
    // h[k] of each reflection (0: none); its u is stored in row k, columns 0..k, of `a`.
    let mut h = vec![0.0; n];
    let mut p = vec![0.0; n];
    for k in (1..n).rev() {
        d[k] = a[k * n + k];
        let (head, tail) = a.split_at_mut(k * n);
        let u = &mut tail[..k];
        let scale: f64 = u.iter().map(|v| v.abs()).sum();
        if k == 1 || scale == 0.0 {
            e[k - 1] = u[k - 1];
            continue;
        }
        // u = x / scale (h and u uᵀ/h are invariant to the scaling), then the reflection that
        // maps x to g e_{k−1}.
        for v in u.iter_mut() {
            *v /= scale;
        }
        let sigma: f64 = u.iter().map(|v| v * v).sum();
        let f = u[k - 1];
        let g = -sigma.sqrt().copysign(f);
        let hk = sigma - f * g;
        u[k - 1] = f - g;
        e[k - 1] = scale * g;
        h[k] = hk;
        // B ← H B H on the leading block: p = B u / h, q = p − (uᵀp / 2h) u,
        // B ← B − q uᵀ − u qᵀ. B is symmetric and kept in full, so B u is a sum of B's rows,
        // each entry summed in the order of a row's dot product (contiguous, independent
        // entries: it vectorizes).
        let p = &mut p[..k];
        p.fill(0.0);
        for (row, x) in head.chunks_exact(n).zip(u.iter()) {
            for (pi, b) in p.iter_mut().zip(&row[..k]) {
                *pi += b * x;
            }
        }
        let mut up = 0.0;
        for (pi, ui) in p.iter_mut().zip(u.iter()) {
            *pi /= hk;
            up += *pi * ui;
        }
        let half = up / (2.0 * hk);
        for (pi, ui) in p.iter_mut().zip(u.iter()) {
            *pi -= half * ui;
        }
        for i in 0..k {
            let (qi, ui) = (p[i], u[i]);
            let row = &mut head[i * n..i * n + k];
            for ((b, qj), uj) in row.iter_mut().zip(p.iter()).zip(u.iter()) {
                *b -= qi * uj + ui * qj;
            }
        }
    }
    d[0] = a[0];
    e[n - 1] = 0.0;
    if w.is_empty() {
        return;
    }
    // Q = H_{n−1} ⋯ H_2, accumulated from the inside: Q ← H_k Q = Q − u (uᵀQ)/h for
    // k = 2 … n−1, Q by rows in `w` (then transposed to Qᵀ). Before H_k, Q is the identity
    // outside its leading k×k block, so only that block changes. uᵀQ is a sum of Q's rows and
    // the update subtracts a multiple of it from each row: contiguous, vectorized, each entry
    // summed in the order of a dot product of a row of Qᵀ with u.
    let w = &mut w[..n * n];
    w.fill(0.0);
    for i in 0..n {
        w[i * n + i] = 1.0;
    }
    for k in 2..n {
        if h[k] == 0.0 {
            continue;
        }
        let u = &a[k * n..k * n + k];
        let s = &mut p[..k];
        s.fill(0.0);
        for (row, uc) in w.chunks_exact(n).zip(u) {
            for (sr, x) in s.iter_mut().zip(&row[..k]) {
                *sr += x * uc;
            }
        }
        for sr in s.iter_mut() {
            *sr /= h[k];
        }
        for (row, uc) in w.chunks_exact_mut(n).zip(u) {
            for (x, sr) in row[..k].iter_mut().zip(s.iter()) {
                *x -= sr * uc;
            }
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            w.swap(i * n + j, j * n + i);
        }
    }
}

/// The implicit QL iteration on the tridiagonal (d, e): for each l, deflate at the first
/// negligible e[m] (|e_m| ≤ ε (|d_m| + |d_{m+1}|)), else chase one shifted QL step through
/// rows l … m by plane rotations, applied also to rows i, i + 1 of `w` (the eigenvector rows;
/// none when `w` is empty).
/// `false` if an eigenvalue needs more than [`MAX_ITERATIONS`] steps.
fn ql<const N: usize>(d: &mut [f64], e: &mut [f64], w: &mut [f64], n: usize) -> bool {
    let n = if N == 0 { n } else { N };
    let (d, e) = (&mut d[..n], &mut e[..n]);
    for l in 0..n {
        let mut iterations = 0;
        loop {
            let mut m = l;
            while m + 1 < n && e[m].abs() > f64::EPSILON * (d[m].abs() + d[m + 1].abs()) {
                m += 1;
            }
            if m == l {
                break;
            }
            iterations += 1;
            if iterations > MAX_ITERATIONS {
                return false;
            }
            // Shift: the eigenvalue of the leading 2×2 block nearer d[l].
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = hypot(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut split = false;
            for i in (l..m).rev() {
                let f = s * e[i];
                let b = c * e[i];
                r = hypot(f, g);
                e[i + 1] = r;
                if r == 0.0 {
                    // The rotation underflowed: the matrix splits at i + 1.
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    split = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                if w.is_empty() {
                    continue;
                }
                let (upper, lower) = w.split_at_mut((i + 1) * n);
                let (row_i, row_next) = (&mut upper[i * n..], &mut lower[..n]);
                for (x, y) in row_i.iter_mut().zip(row_next.iter_mut()) {
                    let f = *y;
                    *y = s * *x + c * f;
                    *x = c * *x - s * f;
                }
            }
            if split {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    d.iter().all(|v| v.is_finite())
}

/// √(x² + y²), directly when neither square can overflow or underflow, else by `f64::hypot`.
fn hypot(x: f64, y: f64) -> f64 {
    let big = x.abs().max(y.abs());
    if big < 1e150 && big > 1e-150 {
        (x * x + y * y).sqrt()
    } else {
        x.hypot(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, SymmetricEigen};

    /// A reproducible symmetric matrix with a spread of eigenvalues.
    fn matrix(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let v = next() * if i == j { 10.0 * (1 + i) as f64 } else { 1.0 };
                a[i * n + j] = v;
                a[j * n + i] = v;
            }
        }
        a
    }

    #[test]
    fn agrees_with_nalgebra_and_is_orthonormal() {
        for n in 1..=16 {
            for seed in 0..20 {
                let a = matrix(n, seed);
                let ours = symmetric_eigen(a.clone(), n, true).expect("converges");
                let values_only = symmetric_eigen(a.clone(), n, false).expect("converges");
                assert_eq!(values_only.values, ours.values);
                let reference = SymmetricEigen::new(DMatrix::from_row_slice(n, n, &a));
                let mut expected: Vec<f64> = reference.eigenvalues.iter().copied().collect();
                expected.sort_by(f64::total_cmp);
                let norm = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (x, y) in ours.values.iter().zip(&expected) {
                    assert!(
                        (x - y).abs() <= 1e-13 * norm,
                        "n {n} seed {seed}: {x} vs {y}"
                    );
                }
                let m = DMatrix::from_row_slice(n, n, &a);
                for j in 0..n {
                    let v = nalgebra::DVector::from_column_slice(ours.vector(j));
                    let residual = (&m * &v - &v * ours.values[j]).norm();
                    assert!(
                        residual <= 1e-13 * norm,
                        "n {n} seed {seed} mode {j}: {residual}"
                    );
                    for k in 0..n {
                        let dot: f64 = ours
                            .vector(j)
                            .iter()
                            .zip(ours.vector(k))
                            .map(|(x, y)| x * y)
                            .sum();
                        let expected = if j == k { 1.0 } else { 0.0 };
                        assert!((dot - expected).abs() <= 1e-14, "n {n}: v{j}·v{k} = {dot}");
                    }
                }
            }
        }
    }

    #[test]
    fn diagonal_repeated_and_zero_matrices() {
        let diagonal = vec![3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0];
        let pairs = symmetric_eigen(diagonal, 3, true).expect("converges");
        assert_eq!(pairs.values, [1.0, 2.0, 3.0]);
        assert_eq!(pairs.vector(0), [0.0, 1.0, 0.0]);
        let pairs = symmetric_eigen(vec![0.0; 16], 4, true).expect("converges");
        assert_eq!(pairs.values, [0.0; 4]);
        let identity_like = vec![2.0, 0.0, 0.0, 2.0];
        assert_eq!(
            symmetric_eigen(identity_like, 2, true)
                .expect("converges")
                .values,
            [2.0, 2.0]
        );
        assert!(symmetric_eigen(vec![f64::NAN], 1, true).is_none());
        assert!(symmetric_eigen(vec![1.0; 3], 2, true).is_none());
    }
}
