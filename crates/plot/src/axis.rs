//! Axes: data ranges, "nice" ticks and their labels, and the envelope of long series.
//!
//! One tick format for every figure: a linear axis writes all its ticks with the same number of
//! decimals (those of its step); when its values are very large or very small it writes
//! mantissas and puts the common power of ten into the axis label (`×1e-3`): from 10⁵ up and
//! below 10⁻² (so a label never has more than three significant decimals after leading zeros). A logarithmic
//! axis writes its decades as plain numbers from 0.001 to 10 000 and as `1eK` beyond.

/// A linear axis's ticks and how they are written.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Tick values, ascending.
    pub values: Vec<f64>,
    /// Their labels, one per value.
    pub labels: Vec<String>,
    /// The power of ten factored out of the labels (0: none), for the axis label.
    pub exponent: i32,
}

impl Ticks {
    /// "Nice" ticks (steps 1, 2, 2.5 or 5 × 10^k, about five of them) covering \[lo, hi\].
    #[must_use]
    pub fn linear(lo: f64, hi: f64) -> Self {
        let span = (hi - lo).max(f64::MIN_POSITIVE * 1e10);
        let raw = span / 5.0;
        let magnitude = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * magnitude)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * magnitude);
        let first = (lo / step).ceil();
        let last = (hi / step).floor();
        let count = if first.is_finite() && last.is_finite() && last >= first {
            ((last - first) as usize + 1).min(64)
        } else {
            0
        };
        let values: Vec<f64> = (0..count).map(|k| (first + k as f64) * step).collect();
        let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let exponent = if largest >= 1e5 || (largest > 0.0 && largest < 1e-2) {
            largest.log10().floor() as i32
        } else {
            0
        };
        let scale = 10f64.powi(exponent);
        // Decimals of the step (2.5 × 10^k needs one more than 2 × 10^k).
        let scaled_step = step / scale;
        let mut decimals = (-scaled_step.log10().floor()).max(0.0) as usize;
        if ((scaled_step / 10f64.powi(-(decimals as i32))) - 2.5).abs() < 1e-9 {
            decimals += 1;
        }
        let labels = values
            .iter()
            .map(|v| {
                let s = format!("{:.*}", decimals, v / scale);
                // "-0.00" is zero.
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    s.trim_start_matches('-').to_string()
                } else {
                    s
                }
            })
            .collect();
        Self {
            values,
            labels,
            exponent,
        }
    }

    /// The axis label with the factored power of ten, e.g. `θ [rad]  ×1e-3`.
    #[must_use]
    pub fn axis_label(&self, label: &str) -> String {
        with_exponent(label, self.exponent)
    }
}

/// `label` followed by the power of ten `exponent` factored out of its ticks (none for 0).
#[must_use]
pub fn with_exponent(label: &str, exponent: i32) -> String {
    if exponent == 0 {
        label.to_string()
    } else {
        format!("{label}  ×1e{exponent}")
    }
}

/// The label of decade 10^k on a logarithmic axis.
#[must_use]
pub fn decade_label(k: i32) -> String {
    if (-3..=4).contains(&k) {
        let v = 10f64.powi(k);
        format!("{:.*}", (-k).max(0) as usize, v)
    } else {
        format!("1e{k}")
    }
}

/// The range of the finite `values` with 5 % headroom each side; a single value gets ±10 %
/// (±1 around zero), no finite value the range \[−1, 1\].
#[must_use]
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = extremes(values);
    if lo > hi {
        return (-1.0, 1.0);
    }
    if is_single(lo, hi) {
        let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The one value of the finite `values` when they are all one number to within 1e-12 of it
/// (the case [`range`] pads by ±10 %, whose ticks then need not show the value itself: a
/// figure says it in words instead), else `None` (also when none is finite).
#[must_use]
pub fn single(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (lo, hi) = extremes(values);
    (lo <= hi && is_single(lo, hi)).then_some(0.5 * (lo + hi))
}

/// The smallest and largest finite value (∞ and −∞ when there is none).
fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// Whether \[lo, hi\] (lo ≤ hi) is one value to the axes' resolution.
fn is_single(lo: f64, hi: f64) -> bool {
    hi - lo <= f64::MIN_POSITIVE * 1e10 + 1e-12 * hi.abs().max(lo.abs())
}

/// The envelope of a long series for drawing: the minimum and maximum of each of `buckets`
/// runs of samples, in time order (a series of at most 2 × `buckets` points is kept whole).
/// Non-finite values are never chosen as an extreme while a run has a finite one.
#[must_use]
pub fn decimate(t: &[f64], v: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(v.len());
    if n <= 2 * buckets {
        return t.iter().copied().zip(v.iter().copied()).take(n).collect();
    }
    let per = n.div_ceil(buckets.max(1));
    let mut out = Vec::with_capacity(2 * buckets);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let mut low: Option<usize> = None;
        let mut high: Option<usize> = None;
        for i in (start..end).filter(|&i| v[i].is_finite()) {
            if low.is_none_or(|k| v[i] < v[k]) {
                low = Some(i);
            }
            if high.is_none_or(|k| v[i] > v[k]) {
                high = Some(i);
            }
        }
        match (low, high) {
            (Some(a), Some(b)) => {
                let (a, b) = (a.min(b), a.max(b));
                out.push((t[a], v[a]));
                if b != a {
                    out.push((t[b], v[b]));
                }
            }
            // A run without a finite value: a gap.
            _ => out.push((t[start], f64::NAN)),
        }
    }
    out
}

/// [`decimate`] built one sample at a time, for a series too long to keep (a streamed run's
/// figure): made for the series' length and bucket count, fed every sample in time order,
/// its [`Envelope::points`] are then exactly `decimate(t, v, buckets)` of the whole series.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Samples per run (0: the series is kept whole).
    per: usize,
    /// Samples pushed so far.
    pushed: usize,
    /// The points of the runs closed so far.
    points: Vec<(f64, f64)>,
    /// The open run's first time, and its lowest and highest finite samples (index, t, v).
    start: f64,
    low: Option<(usize, f64, f64)>,
    high: Option<(usize, f64, f64)>,
}

impl Envelope {
    /// The envelope of a series of `len` samples in `buckets` runs, as [`decimate`] takes it.
    #[must_use]
    pub fn new(len: usize, buckets: usize) -> Self {
        let per = if len <= 2 * buckets {
            0
        } else {
            len.div_ceil(buckets.max(1))
        };
        Self {
            per,
            pushed: 0,
            points: Vec::new(),
            start: 0.0,
            low: None,
            high: None,
        }
    }

    /// The next sample (t, v).
    pub fn push(&mut self, t: f64, v: f64) {
        let i = self.pushed;
        self.pushed += 1;
        if self.per == 0 {
            self.points.push((t, v));
            return;
        }
        if i % self.per == 0 {
            if i > 0 {
                let run = self.run();
                self.points.extend(run);
            }
            (self.start, self.low, self.high) = (t, None, None);
        }
        if v.is_finite() {
            if self.low.is_none_or(|(_, _, low)| v < low) {
                self.low = Some((i, t, v));
            }
            if self.high.is_none_or(|(_, _, high)| v > high) {
                self.high = Some((i, t, v));
            }
        }
    }

    /// The open run's points: its extremes in time order, or a gap.
    fn run(&self) -> Vec<(f64, f64)> {
        match (self.low, self.high) {
            (Some(a), Some(b)) => {
                let (a, b) = if a.0 <= b.0 { (a, b) } else { (b, a) };
                let mut out = vec![(a.1, a.2)];
                if b.0 != a.0 {
                    out.push((b.1, b.2));
                }
                out
            }
            _ => vec![(self.start, f64::NAN)],
        }
    }

    /// The points so far: every sample of a short series, the extremes of each run of a long
    /// one (the open run's too).
    #[must_use]
    pub fn points(&self) -> Vec<(f64, f64)> {
        let mut out = self.points.clone();
        if self.per > 0 && self.pushed > 0 {
            out.extend(self.run());
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope built sample by sample is `decimate` of the whole series, for short and
    /// long series, runs that do not divide the length, ties, and runs without a finite value.
    #[test]
    fn envelope_is_decimate_one_sample_at_a_time() {
        for len in [0, 1, 7, 200, 201, 1000, 1003, 5000] {
            let t: Vec<f64> = (0..len).map(|k| k as f64 * 1e-3).collect();
            let v: Vec<f64> = (0..len)
                .map(|k| match k {
                    k if (400..460).contains(&k) => f64::NAN,
                    k if k % 97 == 5 => 1.0,
                    k => ((k as f64) * 0.37).sin().round(),
                })
                .collect();
            for buckets in [1, 3, 100, 1500] {
                let mut envelope = Envelope::new(len, buckets);
                for (a, b) in t.iter().zip(&v) {
                    envelope.push(*a, *b);
                }
                let (got, want) = (envelope.points(), decimate(&t, &v, buckets));
                assert_eq!(got.len(), want.len(), "len {len}, buckets {buckets}");
                for (g, w) in got.iter().zip(&want) {
                    assert!(
                        g.0.to_bits() == w.0.to_bits() && g.1.to_bits() == w.1.to_bits(),
                        "len {len}, buckets {buckets}: {g:?} vs {w:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn ticks_share_one_format() {
        let t = Ticks::linear(0.0, 10.0);
        assert_eq!(t.values, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(t.labels, ["0", "2", "4", "6", "8", "10"]);
        let t = Ticks::linear(-0.6, 0.6);
        assert_eq!(t.labels, ["-0.50", "-0.25", "0.00", "0.25", "0.50"]);
        let t = Ticks::linear(-0.0021, 0.0031);
        assert_eq!(t.exponent, -3);
        assert_eq!(t.labels, ["-2", "0", "2"]);
        assert_eq!(t.axis_label("θ [rad]"), "θ [rad]  ×1e-3");
        let t = Ticks::linear(0.0, 3.0e6);
        assert_eq!(t.exponent, 6);
        assert_eq!(t.labels.last().map(String::as_str), Some("3"));
    }

    #[test]
    fn ticks_of_degenerate_ranges_are_bounded() {
        assert!(Ticks::linear(1.0, 1.0).values.len() <= 1);
        assert!(Ticks::linear(f64::NAN, 1.0).values.is_empty());
        assert!(Ticks::linear(-1e308, 1e308).values.len() <= 64);
    }

    #[test]
    fn decades() {
        assert_eq!(decade_label(-2), "0.01");
        assert_eq!(decade_label(0), "1");
        assert_eq!(decade_label(3), "1000");
        assert_eq!(decade_label(-5), "1e-5");
    }

    #[test]
    fn ranges_ignore_non_finite_values() {
        assert_eq!(range([1.0, f64::NAN, 3.0].into_iter()), (0.9, 3.1));
        assert_eq!(range([f64::INFINITY].into_iter()), (-1.0, 1.0));
        assert_eq!(range([0.0].into_iter()), (-1.0, 1.0));
        assert_eq!(single([204.5, f64::NAN, 204.5].into_iter()), Some(204.5));
        assert_eq!(single([204.5, 204.6].into_iter()), None);
        assert_eq!(single([f64::NAN].into_iter()), None);
    }

    #[test]
    fn decimation_keeps_the_envelope() {
        let t: Vec<f64> = (0..10_000).map(f64::from).collect();
        let v: Vec<f64> = t.iter().map(|x| (x * 0.37).sin()).collect();
        let d = decimate(&t, &v, 100);
        assert!(d.len() <= 200);
        let max = d.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p.1));
        let true_max = v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x));
        assert!((max - true_max).abs() < 1e-15);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
