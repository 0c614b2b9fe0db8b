//! The paper's option 2: harmonic inputs with the platform standing still (v = 0).

use crate::RoadInput;
use crate::error::ExcitationError;

/// One suspension's harmonic input u = A sin(ω t + α).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicInput {
    /// Amplitude A \[m\].
    pub amplitude: f64,
    /// Circular frequency ω \[rad/s\], ≥ 0.
    pub omega: f64,
    /// Phase α \[rad\].
    pub phase: f64,
}

/// Harmonic inputs, one per suspension (paper §4, option 2, errata corrected).
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonic {
    inputs: Vec<HarmonicInput>,
}

impl Harmonic {
    /// Per-suspension harmonic inputs.
    ///
    /// # Errors
    /// [`ExcitationError::NotFinite`], [`ExcitationError::NegativeFrequency`].
    pub fn new(inputs: Vec<HarmonicInput>) -> Result<Self, ExcitationError> {
        for (i, h) in inputs.iter().enumerate() {
            let suspension = i + 1;
            for (key, value) in [
                ("amplitude", h.amplitude),
                ("omega", h.omega),
                ("phase", h.phase),
            ] {
                if !value.is_finite() {
                    return Err(ExcitationError::NotFinite {
                        suspension,
                        key,
                        value,
                    });
                }
            }
            if h.omega < 0.0 {
                return Err(ExcitationError::NegativeFrequency {
                    suspension,
                    value: h.omega,
                });
            }
        }
        Ok(Self { inputs })
    }

    /// The same input A sin(ω t + α) at all `suspensions` (the paper's Figs. 8–10 case).
    ///
    /// # Errors
    /// As [`Harmonic::new`].
    pub fn uniform(
        suspensions: usize,
        amplitude: f64,
        omega: f64,
        phase: f64,
    ) -> Result<Self, ExcitationError> {
        Self::new(vec![
            HarmonicInput {
                amplitude,
                omega,
                phase
            };
            suspensions
        ])
    }

    /// The per-suspension inputs.
    #[must_use]
    pub fn inputs_per_suspension(&self) -> &[HarmonicInput] {
        &self.inputs
    }
}

impl RoadInput for Harmonic {
    fn suspensions(&self) -> usize {
        self.inputs.len()
    }

    fn inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        for ((h, ui), vi) in self.inputs.iter().zip(u.iter_mut()).zip(u_dot.iter_mut()) {
            let (s, c) = (h.omega * t + h.phase).sin_cos();
            *ui = h.amplitude * s;
            *vi = h.amplitude * h.omega * c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rate_is_the_derivative_of_the_input() {
        let road = Harmonic::new(vec![
            HarmonicInput {
                amplitude: 0.02,
                omega: 30.0,
                phase: 0.3,
            },
            HarmonicInput {
                amplitude: -0.01,
                omega: 5.0,
                phase: -1.0,
            },
        ])
        .unwrap();
        let (mut u0, mut v0, mut u1, mut v1) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        let (t, h) = (0.37, 1e-6);
        road.inputs(t - h, &mut u0, &mut v0);
        road.inputs(t + h, &mut u1, &mut v1);
        let (mut u, mut v) = ([0.0; 2], [0.0; 2]);
        road.inputs(t, &mut u, &mut v);
        for i in 0..2 {
            assert_relative_eq!((u1[i] - u0[i]) / (2.0 * h), v[i], max_relative = 1e-8);
        }
        assert_relative_eq!(u[0], 0.02 * (30.0 * t + 0.3_f64).sin());
    }

    #[test]
    fn rejects_bad_parameters() {
        let err = Harmonic::uniform(6, f64::INFINITY, 1.0, 0.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 1: `amplitude` must be finite, got inf"
        );
        let err = Harmonic::uniform(2, 0.01, -3.0, 0.0).unwrap_err();
        assert_eq!(
            err,
            ExcitationError::NegativeFrequency {
                suspension: 1,
                value: -3.0
            }
        );
    }

    #[test]
    fn smooth_road_is_silent() {
        let road = crate::SmoothRoad { suspensions: 3 };
        let (mut u, mut v) = ([1.0; 3], [1.0; 3]);
        road.inputs(2.0, &mut u, &mut v);
        assert!(u.iter().all(|x| x.to_bits() == 0));
        assert!(v.iter().all(|x| x.to_bits() == 0));
    }
}
