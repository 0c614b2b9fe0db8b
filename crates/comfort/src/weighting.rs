//! ISO 2631-1 frequency weightings as the standard defines them: a product of a band limit
//! (second-order Butterworth high pass at f1 and low pass at f2), an acceleration–velocity
//! transition and an upward step,
//!
//! ```text
//! H(s) = K · s²/(s² + ω1 s/Q1 + ω1²) · ω2²/(s² + ω2 s/Q2 + ω2²)
//!          · (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)
//!          · (s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²),   ωi = 2π fi,  Q1 = Q2 = 1/√2,
//! ```
//!
//! with an infinite frequency meaning that factor is 1. [`Weighting::digital`] realises the same
//! filter for sampled signals (bilinear transform of each second-order section, prewarped at
//! its own frequency).

use nalgebra::Complex;

/// A frequency weighting's parameters (ISO 2631-1 Table 2, ISO 8041) \[Hz\]; `None` is ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighting {
    /// Its name (`Wk`, `Wd`).
    pub name: &'static str,
    /// High-pass corner f1.
    pub f1: f64,
    /// Low-pass corner f2.
    pub f2: f64,
    /// a–v transition f3 (`None`: no zero).
    pub f3: Option<f64>,
    /// a–v transition f4 and Q4 (`None`: no transition).
    pub f4: Option<(f64, f64)>,
    /// Upward step f5, Q5.
    pub f5: Option<(f64, f64)>,
    /// Upward step f6, Q6.
    pub f6: Option<(f64, f64)>,
    /// Gain K.
    pub gain: f64,
}

/// Wk: vertical whole-body vibration (seated, z axis), health, comfort and perception.
pub const WK: Weighting = Weighting {
    name: "Wk",
    f1: 0.4,
    f2: 100.0,
    f3: Some(12.5),
    f4: Some((12.5, 0.63)),
    f5: Some((2.37, 0.91)),
    f6: Some((3.35, 0.91)),
    gain: 1.0,
};

/// Wd: horizontal whole-body vibration (x and y axes).
pub const WD: Weighting = Weighting {
    name: "Wd",
    f1: 0.4,
    f2: 100.0,
    f3: Some(2.0),
    f4: Some((2.0, 0.63)),
    f5: None,
    f6: None,
    gain: 1.0,
};

/// Q of the Butterworth band limits.
const BUTTERWORTH_Q: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A rational factor (b0 + b1 s + b2 s²)/(a0 + a1 s + a2 s²) of a weighting, with the
/// frequency it is prewarped at when realised digitally \[rad/s\].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 3],
    warp: f64,
}

impl Section {
    fn at(&self, s: Complex<f64>) -> Complex<f64> {
        let num = s * s * self.b[2] + s * self.b[1] + self.b[0];
        let den = s * s * self.a[2] + s * self.a[1] + self.a[0];
        num / den
    }
}

impl Weighting {
    /// The weighting's second-order sections (ω = 2π f): the band limits always, the a–v
    /// transition and the upward step when the weighting has them.
    fn sections(&self) -> impl Iterator<Item = Section> {
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let (w1, w2) = (w(self.f1), w(self.f2));
        // High pass s²/(s² + ω1 s/Q + ω1²), low pass ω2²/(s² + ω2 s/Q + ω2²).
        let high = Section {
            b: [0.0, 0.0, 1.0],
            a: [w1 * w1, w1 / BUTTERWORTH_Q, 1.0],
            warp: w1,
        };
        let low = Section {
            b: [w2 * w2, 0.0, 0.0],
            a: [w2 * w2, w2 / BUTTERWORTH_Q, 1.0],
            warp: w2,
        };
        let transition = self.f4.map(|(f4, q4)| {
            let w4 = w(f4);
            let b1 = self.f3.map_or(0.0, |f3| 1.0 / w(f3));
            Section {
                b: [1.0, b1, 0.0],
                a: [1.0, 1.0 / (q4 * w4), 1.0 / (w4 * w4)],
                warp: w4,
            }
        });
        let step = match (self.f5, self.f6) {
            (Some((f5, q5)), Some((f6, q6))) => {
                let (w5, w6) = (w(f5), w(f6));
                Some(Section {
                    b: [w5 * w5, w5 / q5, 1.0],
                    a: [w6 * w6, w6 / q6, 1.0],
                    warp: (w5 * w6).sqrt(),
                })
            }
            _ => None,
        };
        [Some(high), Some(low), transition, step]
            .into_iter()
            .flatten()
    }

    /// H(i 2π f): the complex weighting at frequency `f` \[Hz\].
    #[must_use]
    pub fn response(&self, f: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        self.sections()
            .fold(Complex::new(self.gain, 0.0), |h, section| h * section.at(s))
    }

    /// |H(i 2π f)| at `f` \[Hz\].
    #[must_use]
    pub fn magnitude(&self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// The weighting as a digital filter for samples at rate `fs` \[Hz\]: each section by the
    /// bilinear transform prewarped at its own frequency, so that each corner sits where the
    /// analog one does. Meaningful for fs well above the signal's content (a section whose
    /// frequency is at or beyond fs/2 — the 100 Hz band limit sampled below 200 Hz — is
    /// transformed without prewarping).
    #[must_use]
    pub fn digital(&self, fs: f64) -> DigitalWeighting {
        let sections = self.sections().map(|s| Biquad::bilinear(&s, fs)).collect();
        DigitalWeighting {
            gain: self.gain,
            sections,
        }
    }
}

/// A second-order digital section y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x in direct
/// form II transposed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    /// s = c (1 − z⁻¹)/(1 + z⁻¹), c = ω_w / tan(ω_w/(2 fs)) (2 fs without prewarping).
    fn bilinear(section: &Section, fs: f64) -> Self {
        let half = section.warp / (2.0 * fs);
        let c = if half < 0.45 * std::f64::consts::PI {
            section.warp / half.tan()
        } else {
            2.0 * fs
        };
        let [b0, b1, b2] = section.b;
        let [a0, a1, a2] = section.a;
        // Substituting s: numerator and denominator in powers of z⁻¹.
        let n = [
            b0 + b1 * c + b2 * c * c,
            2.0 * b0 - 2.0 * b2 * c * c,
            b0 - b1 * c + b2 * c * c,
        ];
        let d = [
            a0 + a1 * c + a2 * c * c,
            2.0 * a0 - 2.0 * a2 * c * c,
            a0 - a1 * c + a2 * c * c,
        ];
        Self {
            b: [n[0] / d[0], n[1] / d[0], n[2] / d[0]],
            a: [d[1] / d[0], d[2] / d[0]],
            state: [0.0; 2],
        }
    }

    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// A weighting realised for sampled signals ([`Weighting::digital`]), with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalWeighting {
    gain: f64,
    sections: Vec<Biquad>,
}

impl DigitalWeighting {
    /// The weighted value of the next sample `x`.
    pub fn step(&mut self, x: f64) -> f64 {
        self.gain * self.sections.iter_mut().fold(x, |v, s| s.step(v))
    }

    /// The weighted series of `x`, from rest.
    #[must_use]
    pub fn filter(mut self, x: &[f64]) -> Vec<f64> {
        x.iter().map(|v| self.step(*v)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The digital filter's steady gain on a sampled sine equals |H| at that frequency (to the
    /// bilinear transform's warping, small well below fs/2).
    #[test]
    fn digital_gain_matches_the_analog_weighting() {
        let fs = 1000.0;
        for weighting in [WK, WD] {
            for f in [0.5f64, 2.0, 5.0, 16.0] {
                let n = (40.0 * fs / f.min(1.0)) as usize;
                let x: Vec<f64> = (0..n)
                    .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin())
                    .collect();
                let y = weighting.digital(fs).filter(&x);
                // r.m.s. over the second half (transients gone), whole periods.
                let tail = &y[n / 2..];
                let rms = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
                let expected = weighting.magnitude(f) / std::f64::consts::SQRT_2;
                assert!(
                    (rms / expected - 1.0).abs() < 5e-3,
                    "{} at {f} Hz: {rms} vs {expected}",
                    weighting.name
                );
            }
        }
    }
}
