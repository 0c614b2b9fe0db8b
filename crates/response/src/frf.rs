//! Frequency response (transmissibility) from road-input patterns to q.
//!
//! For u_i = p_i e^{iωt} the steady response is q = H(ω) e^{iωt} with
//! `H(ω) = (K − ω² M + iω C)⁻¹ (B_u + iω B_v) p` \[m/m, rad/m\].

use nalgebra::{Complex, DMatrix, DVector};
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;

use crate::error::ResponseError;

/// A pattern of road inputs p_i.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputPattern {
    /// All suspensions in phase, p_i = 1.
    Bounce,
    /// Right track up, left track down: p_i = sign(z_i) (0 on the centre line).
    Roll,
    /// Front up, rear down: p_i = sign(x_i) (0 at x = 0).
    Pitch,
    /// One suspension (0-based index) alone.
    Single(usize),
}

impl InputPattern {
    /// The pattern's name in output files (`bounce`, `roll`, `pitch`, `single<i+1>`).
    #[must_use]
    pub fn name(self) -> String {
        match self {
            Self::Bounce => "bounce".into(),
            Self::Roll => "roll".into(),
            Self::Pitch => "pitch".into(),
            Self::Single(i) => format!("single{}", i + 1),
        }
    }

    /// The input vector p for `platform`.
    #[must_use]
    pub fn weights(self, platform: &Platform) -> Vec<f64> {
        let sign = |v: f64| {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        platform
            .suspensions()
            .iter()
            .enumerate()
            .map(|(i, s)| match self {
                Self::Bounce => 1.0,
                Self::Roll => sign(s.z()),
                Self::Pitch => sign(s.x()),
                Self::Single(j) => f64::from(u8::from(i == j)),
            })
            .collect()
    }
}

/// Most points of a frequency sweep (its H takes 16 B per point, pattern and coordinate).
pub const MAX_FREQUENCIES: usize = 1_000_000;

/// `points` circular frequencies \[rad/s\] log-spaced from `from` to `to` inclusive.
///
/// # Errors
/// [`ResponseError::BadFrequencyRange`], [`ResponseError::TooManyFrequencies`] beyond
/// [`MAX_FREQUENCIES`].
pub fn log_frequencies(from: f64, to: f64, points: usize) -> Result<Vec<f64>, ResponseError> {
    if !(from > 0.0 && to > from && to.is_finite() && points >= 2) {
        return Err(ResponseError::BadFrequencyRange { from, to, points });
    }
    if points > MAX_FREQUENCIES {
        return Err(ResponseError::TooManyFrequencies {
            points,
            max: MAX_FREQUENCIES,
        });
    }
    let span = to / from;
    let last = (points - 1) as f64;
    if span.is_finite() {
        let ratio = span.ln() / last;
        Ok((0..points)
            .map(|k| from * (ratio * k as f64).exp())
            .collect())
    } else {
        // The ratio itself overflows (1e-300 to 1e300): the logarithms apart.
        let (low, ratio) = (from.ln(), (to.ln() - from.ln()) / last);
        Ok((0..points)
            .map(|k| (low + ratio * k as f64).exp())
            .collect())
    }
}

/// H(ω) for each pattern (outer) and frequency (inner): one n-vector of complex amplitudes
/// per frequency, flattened as `[pattern][frequency][dof]`.
///
/// For 3 DOF the 3 × 3 complex system is solved once per frequency by the adjugate and
/// applied to every pattern; other sizes use LU.
///
/// # Errors
/// [`ResponseError::InputCount`] for a pattern of the wrong length,
/// [`ResponseError::FrequencyBeyondRange`] for an ω at which ω²‖M‖ overflows,
/// [`ResponseError::SingularImpedance`] naming the first ω where Z(ω) cannot be solved or H
/// is not finite (an undamped system exactly at a natural frequency).
pub fn frequency_response(
    system: &LinearSystem,
    patterns: &[Vec<f64>],
    omegas: &[f64],
) -> Result<Vec<Vec<Complex<f64>>>, ResponseError> {
    let n = system.dof();
    let inputs = system.road_displacement_input().ncols();
    if let Some(bad) = patterns.iter().find(|p| p.len() != inputs) {
        return Err(ResponseError::InputCount {
            expected: inputs,
            got: bad.len(),
        });
    }
    let (m, c, k) = (system.mass(), system.damping(), system.stiffness());
    // ‖K‖ + ω²‖M‖ + ω‖C‖ must be a number: beyond that, Z(ω) is not singular but unrepresentable.
    let largest = |a: &DMatrix<f64>| a.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
    let (k_max, m_max, c_max) = (largest(k), largest(m), largest(c));
    if let Some(&w) = omegas
        .iter()
        .find(|w| !(k_max + **w * **w * m_max + **w * c_max).is_finite())
    {
        return Err(ResponseError::FrequencyBeyondRange { omega: w });
    }
    // Per pattern: f_u = B_u p and f_v = B_v p (the load is f_u + iω f_v).
    let loads: Vec<(DVector<f64>, DVector<f64>)> = patterns
        .iter()
        .map(|p| {
            let p = DVector::from_column_slice(p);
            (
                system.road_displacement_input() * &p,
                system.road_velocity_input() * &p,
            )
        })
        .collect();
    let mut out = vec![Vec::with_capacity(omegas.len() * n); patterns.len()];
    if n == 3 {
        let e = |a: &DMatrix<f64>| {
            [
                [a[(0, 0)], a[(0, 1)], a[(0, 2)]],
                [a[(1, 0)], a[(1, 1)], a[(1, 2)]],
                [a[(2, 0)], a[(2, 1)], a[(2, 2)]],
            ]
        };
        let (m, c, k) = (e(m), e(c), e(k));
        for &w in omegas {
            // Z and the load are scaled alike by 1 / (‖K‖ + ω²‖M‖ + ω‖C‖), so that the cofactors
            // cannot overflow for any units (H is unchanged).
            let scale = (k_max + w * w * m_max + w * c_max)
                .max(f64::MIN_POSITIVE)
                .recip();
            let z: [[Complex<f64>; 3]; 3] = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    Complex::new((k[i][j] - w * w * m[i][j]) * scale, w * c[i][j] * scale)
                })
            });
            let cof = |i: usize, j: usize| {
                let (r0, r1, c0, c1) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
                z[r0][c0] * z[r1][c1] - z[r0][c1] * z[r1][c0]
            };
            // inverse = adjugate / det, adjugate = cofactor transpose.
            let adj: [[Complex<f64>; 3]; 3] =
                std::array::from_fn(|i| std::array::from_fn(|j| cof(j, i)));
            let det = z[0][0] * adj[0][0] + z[0][1] * adj[1][0] + z[0][2] * adj[2][0];
            let inv_det = det.inv();
            if !(inv_det.re.is_finite() && inv_det.im.is_finite()) {
                return Err(ResponseError::SingularImpedance { omega: w });
            }
            for (slot, (fu, fv)) in out.iter_mut().zip(&loads) {
                let f: [Complex<f64>; 3] =
                    std::array::from_fn(|i| Complex::new(fu[i], w * fv[i]) * scale);
                for row in &adj {
                    slot.push((row[0] * f[0] + row[1] * f[1] + row[2] * f[2]) * inv_det);
                }
            }
        }
    } else {
        let to_c = |a: &DMatrix<f64>| a.map(|x| Complex::new(x, 0.0));
        let (mc, cc, kc) = (to_c(m), to_c(c), to_c(k));
        for &w in omegas {
            let z = &kc - &mc * Complex::new(w * w, 0.0) + &cc * Complex::new(0.0, w);
            let lu = z.lu();
            for (slot, (fu, fv)) in out.iter_mut().zip(&loads) {
                let f = DVector::from_fn(n, |i, _| Complex::new(fu[i], w * fv[i]));
                let h = lu
                    .solve(&f)
                    .ok_or(ResponseError::SingularImpedance { omega: w })?;
                slot.extend(h.iter());
            }
        }
    }
    // A pivot that underflowed instead of vanishing leaves an infinite or NaN amplitude.
    for (slot, _) in out.iter().zip(patterns) {
        if let Some(k) = slot
            .iter()
            .position(|h| !(h.re.is_finite() && h.im.is_finite()))
        {
            return Err(ResponseError::SingularImpedance {
                omega: omegas[k / n],
            });
        }
    }
    Ok(out)
}
