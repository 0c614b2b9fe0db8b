//! The tower's prescribed slewing motion: a quintic rest-to-rest profile of azimuth and
//! elevation.

use crate::ExcitationError;

/// A rest-to-rest slew of the tower: each angle moves from `from` to `to` \[rad\] along
///
/// `angle(t) = from + (to − from)(10τ³ − 15τ⁴ + 6τ⁵)`, τ = clamp((t − start)/duration, 0, 1),
///
/// whose rate and acceleration vanish at both ends (the jerk jumps there: t = start and
/// t = start + duration are breakpoints an integrator must step onto, not across).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slew {
    azimuth: (f64, f64),
    elevation: (f64, f64),
    start: f64,
    duration: f64,
}

impl Slew {
    /// A slew of the azimuth ψ and elevation ϑ, each `(from, to)` \[rad\] (equal ends keep an
    /// angle still), beginning at `start` ≥ 0 \[s\] and lasting `duration` > 0 \[s\].
    ///
    /// # Errors
    /// [`ExcitationError::OutOfRange`] for a non-finite angle, a negative or non-finite start,
    /// a non-positive duration, or one so short for the angles that the peak rate squared or
    /// the peak acceleration overflows.
    ///
    /// # Example
    /// ```
    /// let slew = roverdyn_excitation::Slew::new((0.0, 1.0), (0.2, 0.2), 0.5, 2.0)?;
    /// let (azimuth, elevation) = slew.state(1.5);
    /// assert!((azimuth[0] - 0.5).abs() < 1e-15); // halfway at mid-time
    /// assert!(elevation[1].abs() + elevation[2].abs() <= 0.0);
    /// # Ok::<(), roverdyn_excitation::ExcitationError>(())
    /// ```
    pub fn new(
        azimuth: (f64, f64),
        elevation: (f64, f64),
        start: f64,
        duration: f64,
    ) -> Result<Self, ExcitationError> {
        for (key, v) in [
            ("azimuth_deg", azimuth.0),
            ("azimuth_deg", azimuth.1),
            ("elevation_deg", elevation.0),
            ("elevation_deg", elevation.1),
        ] {
            if !v.is_finite() {
                return Err(ExcitationError::OutOfRange {
                    key,
                    requirement: "finite",
                    value: v,
                });
            }
        }
        if !(start.is_finite() && start >= 0.0) {
            return Err(ExcitationError::OutOfRange {
                key: "slew-start",
                requirement: ">= 0 s",
                value: start,
            });
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ExcitationError::OutOfRange {
                key: "slew-duration",
                requirement: "> 0 s",
                value: duration,
            });
        }
        // The quintic's peak rate is 15/8 Δ/T and its peak acceleration 10/√3 Δ/T²; the
        // equations square the rate, so both must stay finite (a 1e-300 s slew, or 1e300° in
        // a second, would make the run non-finite at its first step).
        for delta in [azimuth.1 - azimuth.0, elevation.1 - elevation.0] {
            let rate = 15.0 / 8.0 * delta.abs() / duration;
            let acceleration = 10.0 / 3f64.sqrt() * delta.abs() / (duration * duration);
            if !((rate * rate).is_finite() && acceleration.is_finite()) {
                return Err(ExcitationError::OutOfRange {
                    key: "slew-duration",
                    requirement: "long enough for the slew's angles that its peak rate squared \
                                  and peak acceleration stay finite",
                    value: duration,
                });
            }
        }
        Ok(Self {
            azimuth,
            elevation,
            start,
            duration,
        })
    }

    /// (ψ, ψ', ψ'') and (ϑ, ϑ', ϑ'') at time t \[rad, rad/s, rad/s²\].
    #[must_use]
    pub fn state(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let tau = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let inside = (0.0..1.0).contains(&tau) && tau > 0.0;
        let (ds, dds) = if inside {
            (
                30.0 * t2 * (1.0 - tau) * (1.0 - tau) / self.duration,
                60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (self.duration * self.duration),
            )
        } else {
            (0.0, 0.0)
        };
        let one = |(from, to): (f64, f64)| {
            let span = to - from;
            [from + span * s, span * ds, span * dds]
        };
        (one(self.azimuth), one(self.elevation))
    }

    /// The azimuth's and elevation's (from, to) \[rad\].
    #[must_use]
    pub fn ends(&self) -> ((f64, f64), (f64, f64)) {
        (self.azimuth, self.elevation)
    }

    /// The slew's start \[s\].
    #[must_use]
    pub fn start(&self) -> f64 {
        self.start
    }

    /// The slew's duration \[s\].
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The times where the motion's jerk jumps: the start and the end of the slew \[s\].
    #[must_use]
    pub fn breakpoints(&self) -> [f64; 2] {
        [self.start, self.start + self.duration]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slew_whose_rates_overflow_is_refused() {
        let quarter = std::f64::consts::FRAC_PI_2;
        for (azimuth, duration) in [((0.0, quarter), 1e-300), ((0.0, 1e300), 1.0)] {
            let e = Slew::new(azimuth, (0.0, 0.0), 0.0, duration).unwrap_err();
            assert!(e.to_string().contains("slew-duration"), "{e}");
        }
        // Fast but finite is accepted.
        assert!(Slew::new((0.0, quarter), (0.0, 0.0), 0.0, 1e-6).is_ok());
    }
    use approx::assert_relative_eq;

    /// A central difference, the independent check of the analytic rates.
    fn central(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn rates_are_the_derivatives_of_the_angle() {
        let slew = Slew::new((0.3, -1.2), (0.0, 0.8), 0.25, 1.5).unwrap();
        for k in 1..30 {
            let t = 0.25 + 1.5 * f64::from(k) / 30.0;
            let (a, e) = slew.state(t);
            let angle = |t: f64| slew.state(t).0[0];
            let rate = |t: f64| slew.state(t).0[1];
            assert_relative_eq!(a[1], central(angle, t, 1e-6), epsilon = 1e-8);
            assert_relative_eq!(a[2], central(rate, t, 1e-6), epsilon = 1e-6);
            let e_rate = |t: f64| slew.state(t).1[1];
            assert_relative_eq!(e[2], central(e_rate, t, 1e-6), epsilon = 1e-6);
        }
    }

    #[test]
    fn rest_to_rest_between_the_breakpoints() {
        let slew = Slew::new((0.0, 2.0), (0.1, 0.1), 1.0, 2.0).unwrap();
        assert_relative_eq!(slew.state(0.5).0.as_slice(), [0.0, 0.0, 0.0].as_slice());
        assert_relative_eq!(slew.state(1.0).0.as_slice(), [0.0, 0.0, 0.0].as_slice());
        assert_relative_eq!(slew.state(3.0).0.as_slice(), [2.0, 0.0, 0.0].as_slice());
        assert_relative_eq!(slew.state(7.0).0.as_slice(), [2.0, 0.0, 0.0].as_slice());
        // Peak rate 15/8 (to − from)/T at mid-time; zero acceleration there.
        let mid = slew.state(2.0).0;
        assert_relative_eq!(mid[1], 15.0 / 8.0, epsilon = 1e-15);
        assert!(mid[2].abs() < 1e-15);
        assert_relative_eq!(slew.breakpoints().as_slice(), [1.0, 3.0].as_slice());
    }

    #[test]
    fn bad_values_are_named() {
        let err = Slew::new((0.0, 1.0), (0.0, 0.0), 0.0, 0.0).unwrap_err();
        assert_eq!(err.to_string(), "`slew-duration` must be > 0 s, got 0");
        let err = Slew::new((0.0, f64::NAN), (0.0, 0.0), 0.0, 1.0).unwrap_err();
        assert_eq!(err.to_string(), "`azimuth_deg` must be finite, got NaN");
        let err = Slew::new((0.0, 1.0), (0.0, 0.0), -1.0, 1.0).unwrap_err();
        assert!(err.to_string().contains("slew-start"));
    }
}
