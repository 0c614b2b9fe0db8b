//! Number formatting for the CSV outputs: the shortest decimal text that reads back as the same
//! double, by `zmij` (the formatter serde_json uses) — plain decimals for 1e-5 ≤ |v| < 1e16
//! (`0.0123`, `-4.5`), scientific notation outside (`1.5e-7`, `2e+20`). A 10⁴-sample CSV is
//! 2 × 10⁵ numbers, which `std::fmt` made the largest cost of a run (about 4× slower).
//! The map's angle columns (`azimuth_deg`, `elevation_deg`) are the grid's angles as
//! [`Num`] writes them — `30` as typed, `1e300` rather than 301 digits for an extreme grid.

/// A number in a message or a summary line (`{}` for ordinary magnitudes, shortest
/// scientific digits outside 1e-4..1e15): the rule of every message, re-exported for the CLI.
pub use roverdyn_num::Num;

/// Appends `v`; a non-finite value (the solvers refuse them, so never in practice) as std
/// prints it.
pub fn push(out: &mut String, buffer: &mut zmij::Buffer, v: f64) {
    if v.is_finite() {
        out.push_str(buffer.format_finite(v));
    } else {
        out.push_str(&format!("{v}"));
    }
}

/// An angle \[deg\] for display from the model's radians: the conversion's rounding
/// (30° → 29.999999999999996°) removed by rounding to 1e-9°; beyond ~10²⁹⁹° (where that
/// scaling would overflow) the plain conversion.
#[must_use]
pub fn degrees(radians: f64) -> f64 {
    let degrees = radians.to_degrees();
    let scaled = degrees * 1e9;
    if scaled.is_finite() {
        scaled.round() / 1e9
    } else {
        degrees
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Angles written in degrees come back as written; a huge one stays finite.
    #[test]
    fn degrees_come_back_as_written() {
        for written in [30.0, 10.0, -45.5, 0.1, 359.999, 0.0] {
            assert_eq!(
                degrees(f64::to_radians(written)).to_bits(),
                written.to_bits()
            );
        }
        assert_ne!(30f64.to_radians().to_degrees().to_bits(), 30f64.to_bits());
        assert!(degrees(1e300).is_finite());
    }

    /// Every double reads back bit for bit: special values and 10⁶ random bit patterns
    /// (every exponent, subnormals included).
    #[test]
    fn round_trips() {
        let mut buffer = zmij::Buffer::new();
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.3,
            1e-5,
            1.5e-5,
            1e-7,
            123456.0,
            1e15,
            1e16,
            1.5e16,
            1e300,
            5e-324,
            0.009000000000000001,
            f64::MAX,
            f64::MIN_POSITIVE,
            2.5,
            100.0,
        ];
        let random = (0..1_000_000).map(|_| {
            // SplitMix64.
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            f64::from_bits(z ^ (z >> 31))
        });
        for v in specials.into_iter().chain(random).filter(|v| v.is_finite()) {
            let mut text = String::new();
            push(&mut text, &mut buffer, v);
            assert_eq!(
                text.parse::<f64>().map(f64::to_bits),
                Ok(v.to_bits()),
                "{text}"
            );
        }
        let mut text = String::new();
        for v in [0.0125, -4.5, 1.5e-7, 2e20] {
            push(&mut text, &mut buffer, v);
            text.push(',');
        }
        assert_eq!(text, "0.0125,-4.5,1.5e-7,2e+20,");
    }
}
