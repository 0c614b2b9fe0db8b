//! The design space: the values of a variant from its index alone (grid, Latin hypercube,
//! Sobol), and the keyed hashes and bijections the drawn designs use.

use super::{Design, SOBOL_BLOCK, Sweep};

impl Sweep {
    /// The values of variant `v` (< [`Sweep::variants`]: the caller's check), one per axis.
    pub(super) fn values_of(&self, v: u64) -> Vec<f64> {
        match self.design {
            Design::Grid => {
                let mut rest = v;
                let mut out = vec![0.0; self.axes.len()];
                for (slot, axis) in out.iter_mut().zip(&self.axes).rev() {
                    let values = &axis.vary.values;
                    let len = values.len() as u64;
                    *slot = values[(rest % len) as usize];
                    rest /= len;
                }
                out
            }
            Design::Lhs { samples, seed } => self
                .axes
                .iter()
                .enumerate()
                .map(|(axis, a)| {
                    let (from, to) = a.vary.range();
                    let key = mix(seed ^ mix(axis as u64 + 1));
                    let stratum = permute(v, samples, key);
                    let jitter = unit(mix(key ^ mix(v.wrapping_add(0x5bd1_e995))));
                    let fraction = (stratum as f64 + jitter) / samples as f64;
                    within(from, to, fraction)
                })
                .collect(),
            Design::Sobol { seed, .. } => {
                // Replicate r = v / 2¹⁶ has its own scramble; u ∈ [0, 1) has 24 bits.
                let (index, replicate) = (v % SOBOL_BLOCK, v / SOBOL_BLOCK);
                let scramble = mix(seed ^ mix(replicate.wrapping_add(0x243f_6a88))) as u32;
                self.axes
                    .iter()
                    .enumerate()
                    .map(|(axis, a)| {
                        let (from, to) = a.vary.range();
                        let u = sobol_burley::sample(index as u32, axis as u32, scramble);
                        within(from, to, f64::from(u))
                    })
                    .collect()
            }
        }
    }
}

/// The point at `fraction` ∈ [0, 1) of the way from `from` to `to`: from + (to − from)·fraction,
/// or, where the width overflows (a range from −1e308 to 1e308), the weighted mean
/// from·(1 − fraction) + to·fraction, which stays finite. The first form is kept wherever it is
/// finite, so that a design's values do not change between versions (`--resume` checks them).
fn within(from: f64, to: f64, fraction: f64) -> f64 {
    let width = to - from;
    if width.is_finite() {
        from + width * fraction
    } else {
        from * (1.0 - fraction) + to * fraction
    }
}

/// The SplitMix64 finalizer: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from 53 bits of `bits`.
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A keyed bijection of 0..n (`v` < n): a three-round Feistel network (any round function
/// gives a bijection; a multiply–shift of the key-mixed half is enough to decorrelate the
/// axes) on the smallest even number of bits that covers n, walked until the image falls
/// below n (a bijection of the 2^bits domain, so the walk ends, and restricted this way it
/// permutes 0..n).
fn permute(v: u64, n: u64, key: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let bits = (64 - (n - 1).leading_zeros()).max(2).div_ceil(2) * 2;
    let half = bits / 2;
    let mask = (1u64 << half) - 1;
    let mut x = v;
    loop {
        let (mut left, mut right) = (x >> half, x & mask);
        for round in 0..3u32 {
            let keyed = (right ^ key.rotate_left(21 * round)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            (left, right) = (right, left ^ ((keyed >> 32) & mask));
        }
        x = (left << half) | right;
        if x < n {
            return x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_feistel_walk_permutes_every_size() {
        for n in [1u64, 2, 3, 4, 5, 17, 64, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for v in 0..n {
                let p = permute(v, n, 0xdead_beef);
                assert!(p < n && !seen[p as usize], "n {n}: {v} -> {p}");
                seen[p as usize] = true;
            }
        }
    }

    /// A range whose width overflows (−1e308..1e308) gave values of ±inf, printed in a sweep's
    /// CSV with exit 0 (a fuzz campaign, seed 9002): the points stay inside the range.
    #[test]
    fn a_range_wider_than_double_precision_gives_points_inside_it() {
        let (from, to) = (-1e308, f64::MAX);
        for fraction in [0.0, 1e-300, 0.25, 0.5, 0.75, 1.0 - f64::EPSILON] {
            let x = within(from, to, fraction);
            assert!(x.is_finite() && (from..=to).contains(&x), "{fraction}: {x}");
        }
        assert_eq!(within(from, to, 0.0).to_bits(), from.to_bits());
        // An ordinary range keeps the first form, bit for bit.
        let (a, b, f) = (50.0, 800.0, 0.123_456_789);
        assert_eq!(within(a, b, f).to_bits(), (a + (b - a) * f).to_bits());
    }

    #[test]
    fn unit_numbers_stay_below_one() {
        assert!(unit(u64::MAX) < 1.0);
        assert!(unit(0).abs() < f64::MIN_POSITIVE);
    }
}
