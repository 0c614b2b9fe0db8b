//! How roverdyn writes a number in an error message or a report line.
//!
//! Rust's `{}` for `f64` writes the shortest digits that read back to the same value, but
//! always in positional notation: `1e-300` becomes a zero, a point and 299 more zeros, and
//! `1e300` a 1 with 300 zeros. [`Num`] keeps `{}` for magnitudes from 1e-4 up to (not
//! including) 1e15, and zero, and writes every other finite value as `{:e}` (the same shortest
//! digits, scientific: `1e-300`, `-3.5e20`). NaN and the infinities are written as `NaN`, `inf`
//! and `-inf`. Either way the text reads back to the same `f64`. A width and alignment
//! (`{:>12}`) pad the text; a precision does not apply.
//!
//! ```
//! use roverdyn_num::Num;
//! assert_eq!(Num(144.0).to_string(), "144");
//! assert_eq!(Num(0.001).to_string(), "0.001");
//! assert_eq!(Num(-1e-300).to_string(), "-1e-300");
//! assert_eq!(Num(2.5e20).to_string(), "2.5e20");
//! ```

use std::fmt;

/// Smallest magnitude written positionally.
const SMALLEST_PLAIN: f64 = 1e-4;

/// Magnitudes from here on are written in scientific notation.
const LARGEST_PLAIN: f64 = 1e15;

/// An `f64` displayed as the module documentation says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let magnitude = v.abs();
        let text =
            if !v.is_finite() || v == 0.0 || (SMALLEST_PLAIN..LARGEST_PLAIN).contains(&magnitude) {
                format!("{v}")
            } else {
                format!("{v:e}")
            };
        // A width and alignment (`{:<10}`) apply to the text.
        f.pad(&text)
    }
}

/// [`Num`] of a field by reference, for `thiserror` format arguments
/// (`#[error("got {value}", value = num(.value))]`).
#[must_use]
pub fn num(v: &f64) -> Num {
    Num(*v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_inside_the_range_scientific_outside() {
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (-5.0, "-5"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e-4, "0.0001"),
            (9.99e-5, "9.99e-5"),
            (999_999_999_999_999.0, "999999999999999"),
            (1e15, "1e15"),
            (1e-300, "1e-300"),
            (-3e-200, "-3e-200"),
            (f64::MAX, "1.7976931348623157e308"),
            (f64::MIN_POSITIVE / 4.0, "5.562684646268003e-309"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (value, text) in cases {
            assert_eq!(Num(value).to_string(), text, "{value:e}");
        }
    }

    #[test]
    fn every_form_reads_back_to_the_same_value() {
        let mut x = 1.234_567_890_123_456_f64 * 1e-310;
        while x.is_finite() {
            for v in [x, -x] {
                let back: f64 = Num(v).to_string().parse().expect("a number");
                assert_eq!(back.to_bits(), v.to_bits(), "{v:e}");
                assert!(Num(v).to_string().len() <= 24, "{v:e}: {}", Num(v));
            }
            x *= 7.3;
        }
    }
}
