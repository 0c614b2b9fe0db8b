//! The platform's fundamental motion along its path (paper §4, docs/conventions.md "Fundamental
//! motion"): the speed v(t) piecewise linear in time, the path's curvature κ(s) piecewise linear
//! in the distance s, and from them s(t), the frame accelerations a_x = v' and a_z = v² κ(s(t)),
//! and the times at which the path reaches a distance.

use crate::ExcitationError;

/// The fastest speed a manoeuvre takes \[m/s\] (v² and the roots of s(t) = s stay finite).
pub const MAX_SPEED: f64 = 1e150;

/// A driving manoeuvre: speed through the points (t_k, v_k) (t_0 = 0, times increasing,
/// v ≥ 0), linear between them and constant after the last; curvature through (s_j, κ_j)
/// \[m, 1/m\] (s_0 = 0, distances increasing; + turning right), linear between them and
/// constant after the last (none: a straight path).
///
/// The distance is s(t) = s_k + v_k τ + ½ a_k τ² on piece k (τ = t − t_k, a_k its
/// acceleration), so a constant speed v gives s = v t to the last bit.
///
/// ```
/// use roverdyn_excitation::Manoeuvre;
/// // From 2 m/s to rest at 2 m/s² from t = 1 s, on a straight path.
/// let braking = Manoeuvre::new(&[(0.0, 2.0), (1.0, 2.0), (2.0, 0.0)], &[])?;
/// assert_eq!(braking.distance(1.0), 2.0);
/// assert_eq!(braking.distance(5.0), 3.0);
/// assert_eq!(braking.accelerations(1.5), (-2.0, 0.0));
/// assert_eq!(braking.time_at(2.75), Some(1.5));
/// # Ok::<(), roverdyn_excitation::ExcitationError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Manoeuvre {
    /// Knot times t_k \[s\], t_0 = 0.
    times: Vec<f64>,
    /// Speeds v_k at the knots \[m/s\].
    speeds: Vec<f64>,
    /// Distances s_k = s(t_k) \[m\].
    distances: Vec<f64>,
    /// Each piece's acceleration a_k \[m/s²\] (one fewer than the knots; 0 after the last).
    slopes: Vec<f64>,
    /// Curvature knots' distances s_j \[m\] (empty for a straight path).
    bends: Vec<f64>,
    /// Curvature κ_j \[1/m\] at the knots.
    curvature: Vec<f64>,
}

/// Which piece of a piecewise-linear function of `x` through `knots` (ascending) holds `x`
/// within `span`: the last knot at or below the span's start (so at a knot the span decides
/// the side); 0 before the first.
fn piece(knots: &[f64], x: f64, span: (f64, f64)) -> usize {
    let probe = if span.0 < span.1 {
        0.5 * (span.0 + span.1)
    } else {
        x
    };
    knots.partition_point(|&k| k <= probe).saturating_sub(1)
}

impl Manoeuvre {
    /// The manoeuvre through `speed` = \[(t, v), …\] and `curvature` = \[(s, κ), …\] (empty:
    /// straight).
    ///
    /// # Errors
    /// [`ExcitationError::NoSpeedPoints`]; [`ExcitationError::ManoeuvrePoint`] naming the list
    /// (`speed`, `curvature`), the point and the value: a first time or distance other than 0, times or
    /// distances not increasing, a negative speed, a non-finite number, or a profile whose
    /// distance or frame acceleration overflows.
    pub fn new(speed: &[(f64, f64)], curvature: &[(f64, f64)]) -> Result<Self, ExcitationError> {
        let bad = |key, point: usize, requirement, value| ExcitationError::ManoeuvrePoint {
            key,
            point: point + 1,
            requirement,
            value,
        };
        if speed.is_empty() {
            return Err(ExcitationError::NoSpeedPoints);
        }
        for (key, points) in [("speed", speed), ("curvature", curvature)] {
            for (i, &(x, y)) in points.iter().enumerate() {
                for value in [x, y] {
                    if !value.is_finite() {
                        return Err(bad(key, i, "every number must be finite", value));
                    }
                }
                if i == 0 && x != 0.0 {
                    return Err(bad(key, i, "the first point must be at 0", x));
                }
                if i > 0 && x <= points[i - 1].0 {
                    let requirement = if key == "speed" {
                        "the times must increase"
                    } else {
                        "the distances must increase"
                    };
                    return Err(bad(key, i, requirement, x));
                }
            }
        }
        if let Some(i) = speed.iter().position(|p| p.1 < 0.0) {
            return Err(bad("speed", i, "the speed must be >= 0 m/s", speed[i].1));
        }
        // v² enters a_z and the times a distance is reached (v_k² + 2 a d ≤ the piece's largest
        // v², twice): at most 1e150 m/s keeps both far from overflow.
        if let Some(i) = speed.iter().position(|p| p.1 > MAX_SPEED) {
            return Err(bad(
                "speed",
                i,
                "the speed must be at most 1e150 m/s (its square must stay finite)",
                speed[i].1,
            ));
        }
        // (+ 0.0: a −0 prints as 0.)
        let times: Vec<f64> = speed.iter().map(|p| p.0 + 0.0).collect();
        let speeds: Vec<f64> = speed.iter().map(|p| p.1 + 0.0).collect();
        let slopes: Vec<f64> = speed
            .windows(2)
            .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
            .collect();
        let mut distances = vec![0.0];
        for k in 0..slopes.len() {
            let tau = times[k + 1] - times[k];
            let s = distances[k] + speeds[k] * tau + 0.5 * slopes[k] * tau * tau;
            distances.push(s);
        }
        if let Some(k) = slopes.iter().position(|a| !a.is_finite()) {
            return Err(bad(
                "speed",
                k + 1,
                "the speed's change over its interval overflows",
                speeds[k + 1],
            ));
        }
        if let Some(k) = distances.iter().position(|s| !s.is_finite()) {
            return Err(bad(
                "speed",
                k,
                "the distance travelled overflows",
                times[k],
            ));
        }
        let peak = speeds.iter().fold(0.0f64, |m, v| m.max(*v));
        if let Some(j) = curvature
            .iter()
            .position(|p| !(peak * (peak * p.1)).is_finite())
        {
            return Err(bad(
                "curvature",
                j,
                "v² κ must stay finite at the profile's top speed",
                curvature[j].1,
            ));
        }
        Ok(Self {
            times,
            speeds,
            distances,
            slopes,
            bends: curvature.iter().map(|p| p.0 + 0.0).collect(),
            curvature: curvature.iter().map(|p| p.1 + 0.0).collect(),
        })
    }

    /// Straight ahead at the constant speed `v` \[m/s\] (≥ 0, finite).
    ///
    /// # Errors
    /// As [`Manoeuvre::new`].
    pub fn constant(v: f64) -> Result<Self, ExcitationError> {
        Self::new(&[(0.0, v)], &[])
    }

    /// The piece of the speed profile holding t within `span` and its start (t_k, s_k, v_k,
    /// a_k) (after the last knot: a = 0).
    fn speed_piece(&self, t: f64, span: (f64, f64)) -> (f64, f64, f64, f64) {
        let k = piece(&self.times, t, span);
        let a = self.slopes.get(k).copied().unwrap_or(0.0);
        (self.times[k], self.distances[k], self.speeds[k], a)
    }

    /// s(t) \[m\].
    #[must_use]
    pub fn distance(&self, t: f64) -> f64 {
        let (tk, sk, vk, a) = self.speed_piece(t, (t, t));
        let tau = t - tk;
        sk + vk * tau + 0.5 * a * tau * tau
    }

    /// v(t) \[m/s\] (continuous).
    #[must_use]
    pub fn speed(&self, t: f64) -> f64 {
        let (tk, _, vk, a) = self.speed_piece(t, (t, t));
        (vk + a * (t - tk)).max(0.0)
    }

    /// The speed at t as the continuation within `span` (no knot inside): identical to
    /// [`Manoeuvre::speed`] except for rounding at a knot.
    #[must_use]
    pub fn speed_within(&self, t: f64, span: (f64, f64)) -> f64 {
        let (tk, _, vk, a) = self.speed_piece(t, span);
        (vk + a * (t - tk)).max(0.0)
    }

    /// κ(s) \[1/m\] within the distance span `span` (0 on a straight path).
    fn curvature_within(&self, s: f64, span: (f64, f64)) -> f64 {
        if self.curvature.is_empty() {
            return 0.0;
        }
        let j = piece(&self.bends, s, span);
        match self.bends.get(j + 1) {
            Some(&s1) => {
                let (s0, k0, k1) = (self.bends[j], self.curvature[j], self.curvature[j + 1]);
                k0 + (k1 - k0) * ((s - s0) / (s1 - s0))
            }
            None => self.curvature[j],
        }
    }

    /// The frame accelerations (a_x, a_z) = (v', v² κ(s)) \[m/s²\] at t (at a knot of the speed
    /// the later piece's a_x).
    #[must_use]
    pub fn accelerations(&self, t: f64) -> (f64, f64) {
        self.accelerations_within(t, (t, t))
    }

    /// The frame accelerations at t as the continuation within `span` (an interval with no
    /// breakpoint of the manoeuvre inside): at a knot of the speed, a_x is that side's.
    #[must_use]
    pub fn accelerations_within(&self, t: f64, span: (f64, f64)) -> (f64, f64) {
        let (tk, _, vk, a_x) = self.speed_piece(t, span);
        if self.curvature.is_empty() {
            return (a_x, 0.0);
        }
        let v = (vk + a_x * (t - tk)).max(0.0);
        let ground = (self.distance(span.0), self.distance(span.1));
        // (+ 0.0: at v = 0 on a left-hand curve the product is −0, which prints as −0.)
        let a_z = v * (v * self.curvature_within(self.distance(t), ground)) + 0.0;
        (a_x, a_z)
    }

    /// The first time \[s\] at which the path reaches distance `s` (≥ 0), or `None` if it never
    /// does (the robot stops short of it).
    #[must_use]
    pub fn time_at(&self, s: f64) -> Option<f64> {
        if s <= 0.0 {
            return Some(0.0);
        }
        let k = self.distances.partition_point(|&d| d < s).saturating_sub(1);
        let (tk, sk, vk) = (self.times[k], self.distances[k], self.speeds[k]);
        let a = self.slopes.get(k).copied().unwrap_or(0.0);
        let d = s - sk;
        if a == 0.0 {
            return (vk > 0.0).then(|| tk + d / vk);
        }
        // s_k + v_k τ + ½ a τ² = s, the root where the speed is still ≥ 0 (stable form). The
        // piece reaches s (s ≤ s_{k+1}: a = 0 after the last knot), so a discriminant below
        // zero is rounding at a stop that ends exactly at s.
        let disc = (vk * vk + 2.0 * a * d).max(0.0);
        let length = self.times[k + 1] - tk;
        let tau = (2.0 * d / (vk + disc.sqrt())).min(length);
        tau.is_finite().then_some(tk + tau)
    }

    /// The times in `[from, to]` \[s\] where the frame accelerations are not smooth: the speed's
    /// knots (a_x jumps) and, on a curved path, where it reaches a curvature knot (a_z kinks).
    #[must_use]
    pub fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        let mut times: Vec<f64> = self.times[1..].to_vec();
        let bends = self.bends.iter().skip(1);
        times.extend(bends.filter_map(|&s| self.time_at(s)));
        times.retain(|t| (from..=to).contains(t));
        crate::sorted_breakpoints(times)
    }

    /// The highest speed \[m/s\] in `[from, to]`.
    #[must_use]
    pub fn top_speed(&self, from: f64, to: f64) -> f64 {
        let inner = self
            .times
            .iter()
            .zip(&self.speeds)
            .filter(|(t, _)| (from..=to).contains(*t));
        inner
            .map(|(_, v)| *v)
            .fold(self.speed(from).max(self.speed(to)), f64::max)
    }

    /// Whether the path is straight (no curvature anywhere).
    #[must_use]
    pub fn is_straight(&self) -> bool {
        self.curvature.iter().all(|k| *k == 0.0)
    }

    /// Whether the speed never changes.
    #[must_use]
    pub fn is_constant_speed(&self) -> bool {
        self.slopes.iter().all(|a| *a == 0.0)
    }

    /// Whether the frame accelerations are piecewise linear in time (what the exact method's
    /// first-order hold integrates exactly): a straight path (a_x piecewise constant, a_z = 0)
    /// or a constant speed (a_x = 0, a_z = v² κ(v t)).
    #[must_use]
    pub fn loads_piecewise_linear(&self) -> bool {
        self.is_straight() || self.is_constant_speed()
    }

    /// Whether the frame never accelerates (a constant speed on a straight path).
    #[must_use]
    pub fn is_steady(&self) -> bool {
        self.is_straight() && self.is_constant_speed()
    }

    /// The speed points (t, v).
    #[must_use]
    pub fn speed_points(&self) -> Vec<(f64, f64)> {
        self.times
            .iter()
            .copied()
            .zip(self.speeds.iter().copied())
            .collect()
    }

    /// The curvature points (s, κ) (empty for a straight path).
    #[must_use]
    pub fn curvature_points(&self) -> Vec<(f64, f64)> {
        self.bends
            .iter()
            .copied()
            .zip(self.curvature.iter().copied())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_constant_speed_is_v_t_to_the_bit() {
        let m = Manoeuvre::constant(2.3).unwrap();
        for t in [0.0, 0.1, 1.0 / 3.0, 7.77, 1e5] {
            assert_eq!(m.distance(t).to_bits(), (2.3 * t).to_bits());
            assert_eq!(m.speed(t).to_bits(), 2.3f64.to_bits());
            assert_eq!(m.accelerations(t), (0.0, 0.0));
        }
        assert_eq!(m.time_at(0.7), Some(0.7 / 2.3));
        assert!(m.breakpoints(0.0, 10.0).is_empty());
        assert!(m.is_steady());
    }

    #[test]
    fn distance_speed_and_acceleration_agree_by_differences() {
        let m = Manoeuvre::new(
            &[(0.0, 1.0), (1.0, 3.0), (2.5, 3.0), (4.0, 0.0)],
            &[(0.0, 0.0), (2.0, 0.1), (6.0, -0.05)],
        )
        .unwrap();
        let h = 1e-6;
        for t in [0.3, 1.7, 3.1, 5.0, 0.9, 2.2] {
            let v = (m.distance(t + h) - m.distance(t - h)) / (2.0 * h);
            assert_relative_eq!(v, m.speed(t), epsilon = 1e-8);
            let a = (m.speed(t + h) - m.speed(t - h)) / (2.0 * h);
            let (a_x, a_z) = m.accelerations(t);
            assert_relative_eq!(a, a_x, epsilon = 1e-7);
            let s = m.distance(t);
            let kappa = m.curvature_within(s, (s, s));
            assert_relative_eq!(a_z, m.speed(t).powi(2) * kappa, epsilon = 1e-12);
            assert_relative_eq!(a_z, m.speed(t) * (m.speed(t) * kappa), epsilon = 1e-15);
        }
        // Stopped after t = 4: s is the area under v(t), 2 + 4.5 + 2.25 m.
        assert_relative_eq!(m.distance(9.0), 2.0 + 4.5 + 2.25, epsilon = 1e-12);
        assert_eq!(m.accelerations(6.0), (0.0, 0.0));
        // The times at distances invert s(t), and never exist past the stop.
        for t in [0.2, 1.4, 2.0, 3.9] {
            assert_relative_eq!(m.time_at(m.distance(t)).unwrap(), t, epsilon = 1e-12);
        }
        assert_eq!(m.time_at(8.76), None);
        // A kink exactly where the robot stops is reached, at the stop.
        assert_relative_eq!(m.time_at(8.75).unwrap(), 4.0, epsilon = 1e-12);
        // Breakpoints: the speed knots, and the curvature knots in time (s = 2 m is reached
        // at the speed knot t = 1 s; s = 6 m at 1 + 4/3 s).
        let b = m.breakpoints(0.0, 10.0);
        assert_eq!(b.len(), 4, "{b:?}");
        assert_eq!(b[0].to_bits(), 1f64.to_bits());
        assert_relative_eq!(b[1], 1.0 + 4.0 / 3.0, epsilon = 1e-12);
        assert_relative_eq!(m.distance(b[1]), 6.0, epsilon = 1e-12);
    }

    #[test]
    fn one_sided_accelerations_at_a_knot() {
        let m = Manoeuvre::new(&[(0.0, 2.0), (1.0, 2.0), (2.0, 0.0)], &[]).unwrap();
        assert_eq!(m.accelerations_within(1.0, (0.5, 1.0)), (0.0, 0.0));
        assert_eq!(m.accelerations_within(1.0, (1.0, 1.5)), (-2.0, 0.0));
        assert_eq!(m.accelerations_within(2.0, (1.5, 2.0)), (-2.0, 0.0));
        assert_eq!(m.accelerations_within(2.0, (2.0, 3.0)), (0.0, 0.0));
    }

    #[test]
    fn bad_points_are_named() {
        let err =
            |s: &[(f64, f64)], c: &[(f64, f64)]| Manoeuvre::new(s, c).unwrap_err().to_string();
        assert!(err(&[(0.5, 1.0)], &[]).contains("`speed` point 1"));
        assert!(err(&[(0.0, 1.0), (0.0, 2.0)], &[]).contains("point 2: the times must increase"));
        assert!(err(&[(0.0, -1.0)], &[]).contains(">= 0 m/s, got -1"));
        assert!(err(&[(0.0, 1.0)], &[(0.0, 0.1), (-1.0, 0.0)]).contains("`curvature` point 2"));
        assert!(err(&[(0.0, f64::NAN)], &[]).contains("finite"));
        assert!(err(&[], &[]).contains("at least one"));
        assert!(err(&[(0.0, 1e150)], &[(0.0, 1e200)]).contains("v² κ"));
        assert!(err(&[(0.0, 2e150)], &[]).contains("at most 1e150 m/s"));
        // v² κ = 1e300 is finite though v² is not.
        let fast = Manoeuvre::new(&[(0.0, 1e150)], &[(0.0, 1e-2)]).unwrap();
        assert_relative_eq!(fast.accelerations(1.0).1, 1e298, max_relative = 1e-15);
        // −0 is 0.
        let zero = Manoeuvre::new(&[(0.0, -0.0)], &[(0.0, -0.0)]).unwrap();
        assert!(zero.accelerations(1.0).1.is_sign_positive() && zero.speed(0.0).is_sign_positive());
        let stopped_left = Manoeuvre::new(&[(0.0, 2.0), (1.0, 0.0)], &[(0.0, -0.1)]).unwrap();
        assert!(stopped_left.accelerations(2.0).1.is_sign_positive());
        // The fastest speed allowed still finds its roots: v² + 2 a d stays finite.
        let fastest = Manoeuvre::new(&[(0.0, 0.0), (1.0, 1e150)], &[]).unwrap();
        let t = fastest.time_at(0.25e150).unwrap();
        assert_relative_eq!(t, 0.5f64.sqrt(), max_relative = 1e-12);
        assert!(err(&[(0.0, 0.0), (1e-300, 1e100)], &[]).contains("overflows"));
    }
}
