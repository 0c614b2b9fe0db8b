//! Scaling of mode shapes and null vectors of (nearly) singular matrices.

use nalgebra::allocator::Allocator;
use nalgebra::{ComplexField, DMatrix, DVector, DefaultAllocator, Dim, FullPivLU, OVector};

/// How a mode shape is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    /// The bounce (first) component is 1, as the paper scales its shapes (μ_1j = 1).
    Bounce,
    /// The bounce component vanishes (e.g. the roll mode of a mirror-symmetric platform), so
    /// the component of largest magnitude is 1 instead.
    Max,
}

impl Normalization {
    /// `"bounce"` or `"max"`, as written in JSON output.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Bounce => "bounce",
            Self::Max => "max",
        }
    }
}

/// Scales `v` so its first component is 1 when that component is larger than `tolerance`
/// times the largest component (in magnitude, mixed units m and rad); otherwise the largest
/// component becomes 1. Never divides by zero: a zero vector is returned unchanged. In place:
/// every component divided by the chosen one. For any length, the fixed-size path's too.
pub(crate) fn normalize<T: ComplexField<RealField = f64>, D: Dim>(
    mut v: OVector<T, D>,
    tolerance: f64,
) -> (OVector<T, D>, Normalization)
where
    DefaultAllocator: Allocator<D>,
{
    // Squared moduli: the same order without a hypot per component (this runs once per mode).
    let (imax, largest) = v
        .iter()
        .enumerate()
        .map(|(i, x)| (i, x.clone().modulus_squared()))
        .fold((0, 0.0), |acc, (i, m)| if m > acc.1 { (i, m) } else { acc });
    if largest == 0.0 {
        return (v, Normalization::Max);
    }
    let (by, normalization) = if v[0].clone().modulus_squared() > tolerance * tolerance * largest {
        (v[0].clone(), Normalization::Bounce)
    } else {
        (v[imax].clone(), Normalization::Max)
    };
    v /= by;
    (v, normalization)
}

/// A null vector of the (numerically) singular square matrix `a`, by LU with full pivoting:
/// P A Q = L U, the last pivot is the one that vanishes, so U w = 0 is solved with the last
/// component of w set to 1 and v = Q w. This is the paper's way of finding the mode
/// coefficients (eqs. 10 and 15): n − 1 of the n equations fix the ratios.
pub(crate) fn null_vector<T: ComplexField<RealField = f64>>(a: DMatrix<T>) -> DVector<T> {
    let n = a.nrows();
    let lu = FullPivLU::new(a);
    let u = lu.u();
    let mut w = DVector::from_element(n, T::zero());
    w[n - 1] = T::one();
    for i in (0..n - 1).rev() {
        let mut sum = T::zero();
        for j in i + 1..n {
            sum += u[(i, j)].clone() * w[j].clone();
        }
        // Full pivoting puts the largest remaining entry on the diagonal, so u[(i, i)] is
        // non-zero for i < n − 1 unless the null space has dimension ≥ 2.
        let pivot = u[(i, i)].clone();
        w[i] = if pivot.clone().modulus() > 0.0 {
            -sum / pivot
        } else {
            T::zero()
        };
    }
    lu.q().inv_permute_rows(&mut w);
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Complex;

    #[test]
    fn null_vector_of_a_rank_deficient_matrix() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let v = null_vector(a.clone());
        assert!((&a * &v).norm() < 1e-12 * v.norm());
        let (s, norm) = normalize(v.clone(), 1e-9);
        assert_eq!(norm, Normalization::Bounce);
        assert_relative_eq!(s[1], -2.0, epsilon = 1e-12);
    }

    #[test]
    fn complex_null_vector() {
        let x = DVector::from_vec(vec![
            Complex::new(1.0, 0.5),
            Complex::new(-0.3, 2.0),
            Complex::new(0.0, 1.0),
        ]);
        let y = DVector::from_vec(vec![
            Complex::new(0.2, 0.0),
            Complex::new(1.0, -1.0),
            Complex::new(3.0, 0.1),
        ]);
        // A = y yᴴ-like rank-1 plus something orthogonal to x: A x = 0 by construction.
        let r1 = DVector::from_vec(vec![
            Complex::new(1.0, 1.0),
            Complex::new(0.0, 2.0),
            Complex::new(-1.0, 0.0),
        ]);
        let mut a = DMatrix::zeros(3, 3);
        for (k, row) in [r1.clone(), y.clone(), &r1 * Complex::new(2.0, -1.0) + &y]
            .iter()
            .enumerate()
        {
            // Project each row so that row · x = 0.
            let dot = row.transpose() * &x;
            let fixed = row - x.conjugate() * (dot[0] / x.dotc(&x));
            a.set_row(k, &fixed.transpose());
        }
        let v = null_vector(a.clone());
        assert!((&a * &v).norm() < 1e-12 * v.norm());
    }

    #[test]
    fn vanishing_bounce_uses_the_largest_component() {
        let v = DVector::from_vec(vec![1e-17, 0.2, -0.8]);
        let (s, norm) = normalize(v.clone(), 1e-9);
        assert_eq!(norm, Normalization::Max);
        assert_relative_eq!(s[2], 1.0);
        assert_relative_eq!(s[1], -0.25);
        let (z, norm) = normalize(DVector::<f64>::zeros(3), 1e-9);
        assert_eq!(norm, Normalization::Max);
        assert!(z.iter().all(|x| x.is_finite()));
    }
}
