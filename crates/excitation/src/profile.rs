//! Road profiles along the ground coordinate s \[m\] and the moving platform that reads them:
//! discrete obstacles, ISO 8608 random roads and measured profiles.

use std::f64::consts::PI;
use std::path::Path;

use rustfft::num_complex::Complex64;

use crate::error::ExcitationError;
use crate::{Manoeuvre, RoadInput};

/// A road height h(s) \[m\] along one wheel track, with its slope dh/ds.
pub trait Profile: std::fmt::Debug + Send + Sync {
    /// Height h(s) \[m\] (up positive) and slope dh/ds \[m/m\] at ground distance `s` \[m\].
    fn height(&self, s: f64) -> (f64, f64);

    /// The distances in `[from, to]` \[m\] where h or dh/ds is not smooth (ascending).
    /// Default: none.
    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        let _ = (from, to);
        Vec::new()
    }

    /// The ground the profile is defined on \[m\], if it ends (a measured profile); a run must
    /// not read beyond it. Default: everywhere.
    fn extent(&self) -> Option<(f64, f64)> {
        None
    }

    /// The longest ground distance \[m\] over which one solver step resolves the profile on
    /// `[from, to]`. Default: unlimited.
    fn max_step(&self, from: f64, to: f64) -> f64 {
        let _ = (from, to);
        f64::INFINITY
    }

    /// h and dh/ds at s as the smooth continuation of the piece of the profile that holds
    /// `span` = (a, b) (no breakpoint inside, s ∈ \[a, b\] up to rounding): one-sided values
    /// at a breakpoint. The piece is the one holding the span's midpoint, so an s that rounding
    /// puts a hair outside the span still takes that piece's formula. Default: [`Profile::height`].
    fn height_within(&self, s: f64, span: (f64, f64)) -> (f64, f64) {
        let _ = span;
        self.height(s)
    }
}

/// The points of `candidates` inside `[from, to]`.
fn within(candidates: &[f64], from: f64, to: f64) -> Vec<f64> {
    candidates
        .iter()
        .copied()
        .filter(|s| (from..=to).contains(s))
        .collect()
}

/// A flat track, h = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flat;

impl Profile for Flat {
    fn height(&self, _s: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// Shape of a discrete obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleShape {
    /// Half-sine bump: h = H sin(π (s − s0)/L) on \[s0, s0 + L\], 0 elsewhere.
    HalfSine,
    /// Ramp (curb): h = H (s − s0)/L on \[s0, s0 + L\], H beyond.
    Ramp,
}

/// A discrete obstacle on a track: height H \[m\] (negative: a pothole or a step down), length
/// L \[m\] (the bump length or the ramp's rise length), start s0 \[m\] ahead of the centre of
/// mass's initial position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    shape: ObstacleShape,
    height: f64,
    length: f64,
    start: f64,
}

impl Obstacle {
    /// A checked obstacle.
    ///
    /// # Errors
    /// [`ExcitationError::OutOfRange`] for a non-finite height or start or a length ≤ 0.
    pub fn new(
        shape: ObstacleShape,
        height: f64,
        length: f64,
        start: f64,
    ) -> Result<Self, ExcitationError> {
        finite("height", height)?;
        finite("start", start)?;
        if !(length.is_finite() && length > 0.0) {
            return Err(ExcitationError::OutOfRange {
                key: "length",
                requirement: "finite and > 0 m",
                value: length,
            });
        }
        Ok(Self {
            shape,
            height,
            length,
            start,
        })
    }
}

/// The three pieces of an obstacle's profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Piece {
    Before,
    On,
    After,
}

impl Obstacle {
    /// Which piece ξ = (s − s0)/L falls in; the obstacle's own piece is closed, [0, 1].
    fn piece(xi: f64) -> Piece {
        if xi < 0.0 {
            Piece::Before
        } else if xi <= 1.0 {
            Piece::On
        } else {
            Piece::After
        }
    }

    /// h and dh/ds at s by the formula of `piece`.
    fn evaluate(&self, s: f64, piece: Piece) -> (f64, f64) {
        let xi = (s - self.start) / self.length;
        match (self.shape, piece) {
            (ObstacleShape::HalfSine, Piece::On) => {
                let (sin, cos) = (PI * xi).sin_cos();
                (self.height * sin, self.height * PI / self.length * cos)
            }
            (ObstacleShape::Ramp, Piece::On) => (self.height * xi, self.height / self.length),
            (ObstacleShape::Ramp, Piece::After) => (self.height, 0.0),
            _ => (0.0, 0.0),
        }
    }
}

impl Profile for Obstacle {
    fn height(&self, s: f64) -> (f64, f64) {
        self.evaluate(s, Self::piece((s - self.start) / self.length))
    }

    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        within(&[self.start, self.start + self.length], from, to)
    }

    fn height_within(&self, s: f64, span: (f64, f64)) -> (f64, f64) {
        let middle = 0.5 * (span.0 + span.1);
        self.evaluate(s, Self::piece((middle - self.start) / self.length))
    }

    /// A half-sine bump is crossed in at least [`STEPS_PER_BUMP`] steps; a ramp is linear and
    /// needs none.
    fn max_step(&self, from: f64, to: f64) -> f64 {
        let overlaps = from <= self.start + self.length && to >= self.start;
        if self.shape == ObstacleShape::HalfSine && overlaps {
            self.length / STEPS_PER_BUMP
        } else {
            f64::INFINITY
        }
    }
}

/// The fewest fixed steps over a half-sine bump (see [`Profile::max_step`]): with 16, the
/// first-order hold's error on the bump's own frequency is (π/16)²/12 ≈ 0.3 %.
pub const STEPS_PER_BUMP: f64 = 16.0;

/// A sum of spatial harmonics h(s) = Σ a_j sin(2π n_j s + φ_j) (the ISO 8608 generator's output).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicProfile {
    /// (amplitude a_j \[m\], spatial frequency n_j \[cycles/m\], phase φ_j \[rad\]).
    pub components: Vec<(f64, f64, f64)>,
}

impl Profile for HarmonicProfile {
    fn height(&self, s: f64) -> (f64, f64) {
        self.components
            .iter()
            .fold((0.0, 0.0), |(h, dh), &(a, n, phase)| {
                let k = 2.0 * PI * n;
                let (sin, cos) = (k * s + phase).sin_cos();
                (h + a * sin, dh + a * k * cos)
            })
    }
}

/// A sum of harmonics at equally spaced spatial frequencies n_j = ν + j Δn,
/// h(s) = Σ a_j sin(2π n_j s + φ_j), tabulated once by inverse FFT and interpolated: the fast
/// form of the ISO 8608 generator's output ([`Iso8608::spectral_tracks`]).
///
/// With c_j = a_j e^{iφ_j}, h(s) = Im[e^{i2πνs} Σ_j c_j e^{i2πjΔn s}]. On the grid
/// s_m = m δ, δ = 1/(N Δn), the sum is the length-N inverse DFT G_m of c_j, periodic in m with
/// period N, so one table of N values serves any distance: h(s_m) = Im[e^{i2πνs_m} G_{m mod N}];
/// likewise h'(s_m) = Re[e^{i2πνs_m} G'_m] and h''(s_m) = Im[e^{i2πνs_m} G''_m] from the DFTs
/// of 2π n_j c_j and −(2π n_j)² c_j. Between two nodes h is the quintic Hermite interpolant of
/// the nodes' h, h', h'' and h' its derivative: C², so the profile adds no breakpoints. N is
/// the smallest power of two with δ ≤ 1/([`SPECTRAL_NODES_PER_WAVE`] n_max) (8,192 for
/// ISO 8608's band and 1000 harmonics): the interpolation error is then 3e-7 of the r.m.s. of
/// h and 2e-5 of the r.m.s. of h' (measured against the direct sum in the tests; 16 nodes per
/// wave would give 4e-9 and 7e-7 at twice the table's cost).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralProfile {
    /// ν \[cycles/m\].
    base: f64,
    /// δ \[m\].
    spacing: f64,
    /// G_m, G'_m, G''_m as (re, im) pairs.
    table: Vec<[f64; 6]>,
}

/// Grid nodes per shortest wavelength of a [`SpectralProfile`].
pub const SPECTRAL_NODES_PER_WAVE: f64 = 8.0;

impl SpectralProfile {
    /// The table for harmonics (a_j, φ_j) at n_j = `base` + j `step`, j = 0.., up to
    /// `n_max` = the last n_j.
    fn new(
        base: f64,
        step: f64,
        harmonics: &[(f64, f64)],
        planner: &mut rustfft::FftPlanner<f64>,
    ) -> Self {
        use rustfft::num_complex::Complex;
        let n_max = base + step * harmonics.len().saturating_sub(1) as f64;
        let mut size = (2 * harmonics.len()).next_power_of_two().max(16);
        while 1.0 / (size as f64 * step) > 1.0 / (SPECTRAL_NODES_PER_WAVE * n_max) {
            size *= 2;
        }
        let zero = Complex::new(0.0, 0.0);
        let mut tables = [vec![zero; size], vec![zero; size], vec![zero; size]];
        for (j, &(a, phase)) in harmonics.iter().enumerate() {
            let c = Complex::from_polar(a, phase);
            let k = 2.0 * PI * (base + step * j as f64);
            tables[0][j] = c;
            tables[1][j] = c * k;
            tables[2][j] = -c * (k * k);
        }
        // rustfft's inverse transform is Σ_j x_j e^{+i2πjm/N}, unnormalized: G_m itself.
        let fft = planner.plan_fft_inverse(size);
        for t in &mut tables {
            fft.process(t);
        }
        let [g, d, dd] = tables;
        let spacing = 1.0 / (size as f64 * step);
        // Stored rotated by e^{i2πν s_m} over the first period, m = 0..N: there h, h', h'' are
        // the table's Im, Re, Im parts themselves; a later period q adds the rotation
        // e^{i2πν q N δ} = e^{i2π q ν/Δn}, one per evaluation.
        let table = (0..size)
            .map(|m| {
                let turns = base * spacing * m as f64;
                let r = Complex::cis(2.0 * PI * (turns - turns.round()));
                let (g, d, dd) = (r * g[m], r * d[m], r * dd[m]);
                [g.re, g.im, d.re, d.im, dd.re, dd.im]
            })
            .collect();
        Self {
            base,
            spacing,
            table,
        }
    }

    /// h, h' and h'' at node m ≥ 0 of period 0, and at node m + q N with `rotation` =
    /// e^{i2π q ν/Δn} as (cos, sin).
    fn node(&self, m: usize, rotation: Option<(f64, f64)>) -> [f64; 3] {
        let [gr, gi, dr, di, ar, ai] = self.table[m];
        match rotation {
            None => [gi, dr, ai],
            Some((cos, sin)) => [
                cos * gi + sin * gr,
                cos * dr - sin * di,
                cos * ai + sin * ar,
            ],
        }
    }

    /// Node index m and period q of the grid point `index` (a whole number as a float, any
    /// size: floats keep a far-away s from overflowing an integer), with the rotation of
    /// period q (none for q = 0).
    fn locate(&self, index: f64) -> (usize, Option<(f64, f64)>) {
        let size = self.table.len() as f64;
        let (q, m) = ((index / size).floor(), index.rem_euclid(size));
        // rem_euclid can round up to `size` itself for a tiny negative index.
        let m = (m as usize).min(self.table.len() - 1);
        if q == 0.0 {
            return (m, None);
        }
        let turns = (self.base * self.spacing * size * q).rem_euclid(1.0);
        let (sin, cos) = (2.0 * PI * turns).sin_cos();
        (m, Some((cos, sin)))
    }
}

impl Profile for SpectralProfile {
    fn height(&self, s: f64) -> (f64, f64) {
        let x = s / self.spacing;
        let m = x.floor();
        let t = x - m;
        let (first, second) = (self.locate(m), self.locate(m + 1.0));
        let ([p0, d0, a0], [p1, d1, a1]) =
            (self.node(first.0, first.1), self.node(second.0, second.1));
        let (d0, d1) = (d0 * self.spacing, d1 * self.spacing);
        let delta2 = self.spacing * self.spacing;
        let (a0, a1) = (a0 * delta2, a1 * delta2);
        // Quintic Hermite on [0, 1] in t (derivatives scaled by δ, δ²).
        let (t2, t3, t4, t5) = (t * t, t * t * t, t * t * t * t, t * t * t * t * t);
        let h = (1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5) * p0
            + (t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5) * d0
            + 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5) * a0
            + 0.5 * (t3 - 2.0 * t4 + t5) * a1
            + (-4.0 * t3 + 7.0 * t4 - 3.0 * t5) * d1
            + (10.0 * t3 - 15.0 * t4 + 6.0 * t5) * p1;
        let dh = (-30.0 * t2 + 60.0 * t3 - 30.0 * t4) * p0
            + (1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4) * d0
            + 0.5 * (2.0 * t - 9.0 * t2 + 12.0 * t3 - 5.0 * t4) * a0
            + 0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4) * a1
            + (-12.0 * t2 + 28.0 * t3 - 15.0 * t4) * d1
            + (30.0 * t2 - 60.0 * t3 + 30.0 * t4) * p1;
        (h, dh / self.spacing)
    }
}

/// ISO 8608 road classes A–H: displacement PSD G_d(n) = G_d(n0) (n/n0)^−2, n0 = 0.1 cycles/m,
/// G_d(n0) = 16 · 4^k · 10⁻⁶ m³ for class k = 0 (A) … 7 (H) (geometric class means).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iso8608 {
    /// Class index k (0 = A … 7 = H).
    pub class: u8,
    /// Lowest spatial frequency of the band \[cycles/m\]. Default 0.011 (ISO 8608's band).
    pub n_min: f64,
    /// Highest spatial frequency \[cycles/m\]. Default 2.83 (ISO 8608's band).
    pub n_max: f64,
    /// Number of harmonics (equal Δn). Default 1000.
    pub components: usize,
    /// Correlation ρ ∈ \[0, 1\] of the right track with the left: h_R = ρ h_L + √(1 − ρ²) h'.
    /// Default 0 (independent tracks).
    pub correlation: f64,
    /// Seed of the phases.
    pub seed: u64,
}

/// The reference spatial frequency n0 of ISO 8608 \[cycles/m\].
pub const ISO8608_N0: f64 = 0.1;

impl Iso8608 {
    /// Class from its letter with the default band, 1000 harmonics, independent tracks.
    ///
    /// # Errors
    /// [`ExcitationError::UnknownClass`].
    pub fn class(letter: &str, seed: u64) -> Result<Self, ExcitationError> {
        let class = match letter.trim().to_ascii_uppercase().as_str() {
            "A" => 0,
            "B" => 1,
            "C" => 2,
            "D" => 3,
            "E" => 4,
            "F" => 5,
            "G" => 6,
            "H" => 7,
            _ => return Err(ExcitationError::UnknownClass(letter.to_string())),
        };
        Ok(Self {
            class,
            n_min: 0.011,
            n_max: 2.83,
            components: 1000,
            correlation: 0.0,
            seed,
        })
    }

    /// G_d(n0) of the class \[m³\].
    #[must_use]
    pub fn reference_psd(&self) -> f64 {
        16e-6 * 4f64.powi(i32::from(self.class))
    }

    /// The one-sided displacement PSD G_d(n) \[m³\] at spatial frequency `n` \[cycles/m\].
    #[must_use]
    pub fn psd(&self, n: f64) -> f64 {
        self.reference_psd() * (n / ISO8608_N0).powi(-2)
    }

    /// The left and right track profiles: harmonics at the centres n_j of `components` equal
    /// bins of \[n_min, n_max\], amplitude a_j = √(2 G_d(n_j) Δn), seeded uniform phases.
    ///
    /// # Errors
    /// [`ExcitationError::OutOfRange`] for a bad band, count or correlation.
    pub fn tracks(&self) -> Result<(HarmonicProfile, HarmonicProfile), ExcitationError> {
        if !(self.n_min > 0.0 && self.n_max > self.n_min && self.n_max.is_finite()) {
            return Err(ExcitationError::OutOfRange {
                key: "n_max",
                requirement: "finite and > n_min > 0 cycles/m",
                value: self.n_max,
            });
        }
        if self.components == 0 {
            return Err(ExcitationError::OutOfRange {
                key: "components",
                requirement: ">= 1",
                value: 0.0,
            });
        }
        if !(0.0..=1.0).contains(&self.correlation) {
            return Err(ExcitationError::OutOfRange {
                key: "correlation",
                requirement: "in [0, 1]",
                value: self.correlation,
            });
        }
        let (rho, rest) = self.weights();
        let mut left = Vec::with_capacity(self.components);
        let mut right = Vec::with_capacity(2 * self.components);
        for (n, a, phase_l, phase_r) in self.bins() {
            left.push((a, n, phase_l));
            if rho > 0.0 {
                right.push((rho * a, n, phase_l));
            }
            if rest > 0.0 {
                right.push((rest * a, n, phase_r));
            }
        }
        Ok((
            HarmonicProfile { components: left },
            HarmonicProfile { components: right },
        ))
    }

    /// The same two tracks as [`Iso8608::tracks`] (the same harmonics and phases), tabulated
    /// once by inverse FFT and interpolated ([`SpectralProfile`]): one evaluation costs two
    /// table reads instead of a sum over every harmonic.
    ///
    /// # Errors
    /// As [`Iso8608::tracks`].
    pub fn spectral_tracks(&self) -> Result<(SpectralProfile, SpectralProfile), ExcitationError> {
        self.tracks()?;
        let (rho, rest) = self.weights();
        let bins = self.bins();
        let dn = (self.n_max - self.n_min) / self.components as f64;
        let base = self.n_min + 0.5 * dn;
        let left: Vec<(f64, f64)> = bins.iter().map(|&(_, a, phase, _)| (a, phase)).collect();
        let right: Vec<(f64, f64)> = bins
            .iter()
            .map(|&(_, a, phase_l, phase_r)| {
                let (l, r) = (
                    (rho * a) * Complex64::cis(phase_l),
                    (rest * a) * Complex64::cis(phase_r),
                );
                let c = l + r;
                (c.norm(), c.arg())
            })
            .collect();
        let mut planner = rustfft::FftPlanner::new();
        Ok((
            SpectralProfile::new(base, dn, &left, &mut planner),
            SpectralProfile::new(base, dn, &right, &mut planner),
        ))
    }

    /// ρ and √(1 − ρ²).
    fn weights(&self) -> (f64, f64) {
        (
            self.correlation,
            (1.0 - self.correlation * self.correlation).sqrt(),
        )
    }

    /// Per bin j: n_j, a_j and the left and right phases, drawn in that order from the seed.
    fn bins(&self) -> Vec<(f64, f64, f64, f64)> {
        let mut rng = SplitMix64(self.seed);
        let dn = (self.n_max - self.n_min) / self.components as f64;
        (0..self.components)
            .map(|j| {
                let n = self.n_min + (j as f64 + 0.5) * dn;
                let a = (2.0 * self.psd(n) * dn).sqrt();
                let (phase_l, phase_r) = (rng.phase(), rng.phase());
                (n, a, phase_l, phase_r)
            })
            .collect()
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a small, well-mixed seeded generator for phases.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 2π).
    fn phase(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * PI
    }
}

/// A measured track, linearly interpolated between strictly increasing distances.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    distance: Vec<f64>,
    height: Vec<f64>,
}

impl MeasuredProfile {
    /// A track from its `distance` \[m\] (strictly increasing) and `height` \[m\] columns.
    ///
    /// # Errors
    /// [`ExcitationError::Profile`] for fewer than two points, columns of different lengths,
    /// a value that is not finite or distances that do not increase strictly (the message
    /// gives the 1-based point).
    pub fn new(distance: Vec<f64>, height: Vec<f64>) -> Result<Self, ExcitationError> {
        let bad = |reason: String| ExcitationError::Profile { reason };
        if distance.len() != height.len() {
            return Err(bad(format!(
                "`distance` has {} values, `height` {}",
                distance.len(),
                height.len()
            )));
        }
        if distance.len() < 2 {
            return Err(bad(format!(
                "at least 2 points are needed, got {}",
                distance.len()
            )));
        }
        for (i, (d, h)) in distance.iter().zip(&height).enumerate() {
            if !(d.is_finite() && h.is_finite()) {
                return Err(bad(format!(
                    "point {}: distance {d} m, height {h} m must be finite",
                    i + 1
                )));
            }
            if i > 0 && *d <= distance[i - 1] {
                return Err(bad(format!(
                    "point {}: `distance` must increase strictly, {d} m after {} m",
                    i + 1,
                    distance[i - 1]
                )));
            }
        }
        Ok(Self { distance, height })
    }

    /// The left and right tracks of a `distance,left,right` CSV from any reader (a header
    /// line, then numbers); `name` labels the errors (a path, "stdin").
    ///
    /// # Errors
    /// As [`read_profile_csv`].
    pub fn tracks_from_reader(
        mut reader: impl std::io::Read,
        name: &Path,
    ) -> Result<(Self, Self), ExcitationError> {
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .map_err(|e| ExcitationError::Csv {
                path: name.to_path_buf(),
                line: 0,
                reason: format!("cannot read the file: {e}"),
            })?;
        parse_profile_csv(&text, name)
    }

    /// First and last distance \[m\].
    #[must_use]
    pub fn range(&self) -> (f64, f64) {
        (self.distance[0], self.distance[self.distance.len() - 1])
    }
}

impl MeasuredProfile {
    /// h and dh/ds at s on the segment \[d_i, d_{i+1}\] that holds `at` (the end segments
    /// extend beyond the range; callers check coverage first).
    fn on_segment(&self, s: f64, at: f64) -> (f64, f64) {
        let d = &self.distance;
        let i = d.partition_point(|&x| x <= at).clamp(1, d.len() - 1) - 1;
        let slope = (self.height[i + 1] - self.height[i]) / (d[i + 1] - d[i]);
        (self.height[i] + slope * (s - d[i]), slope)
    }
}

impl Profile for MeasuredProfile {
    fn height(&self, s: f64) -> (f64, f64) {
        self.on_segment(s, s)
    }

    fn extent(&self) -> Option<(f64, f64)> {
        Some(self.range())
    }

    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        let d = &self.distance;
        let (lo, hi) = (
            d.partition_point(|&x| x < from),
            d.partition_point(|&x| x <= to),
        );
        d[lo..hi].to_vec()
    }

    fn height_within(&self, s: f64, span: (f64, f64)) -> (f64, f64) {
        self.on_segment(s, 0.5 * (span.0 + span.1))
    }
}

/// Reads a `distance,left,right` CSV \[m\] (a header line, then numbers) into left and right
/// measured tracks.
///
/// # Errors
/// [`ExcitationError::Csv`] for an unreadable file, missing columns, non-numbers, NaN or
/// infinity, fewer than two rows, or distances that do not strictly increase.
pub fn read_profile_csv(
    path: &Path,
) -> Result<(MeasuredProfile, MeasuredProfile), ExcitationError> {
    let err = |line: usize, reason: String| ExcitationError::Csv {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let text =
        std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot read the file: {e}")))?;
    parse_profile_csv(&text, path)
}

/// [`read_profile_csv`] on the file's text.
fn parse_profile_csv(
    text: &str,
    path: &Path,
) -> Result<(MeasuredProfile, MeasuredProfile), ExcitationError> {
    let err = |line: usize, reason: String| ExcitationError::Csv {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| err(1, "the file is empty".into()))?;
    let names: Vec<String> = header
        .split(',')
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    if names != ["distance", "left", "right"] {
        return Err(err(
            1,
            format!(
                "the header must be `distance,left,right`, got `{}`",
                header.trim()
            ),
        ));
    }
    let (mut distance, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
    for (index, line) in lines {
        let number = index + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 3 {
            return Err(err(
                number,
                format!(
                    "expected 3 columns (distance,left,right), got {}",
                    fields.len()
                ),
            ));
        }
        let mut values = [0.0; 3];
        for (k, (field, name)) in fields.iter().zip(["distance", "left", "right"]).enumerate() {
            let v: f64 = field
                .parse()
                .map_err(|_| err(number, format!("`{name}` is not a number: `{field}`")))?;
            if !v.is_finite() {
                return Err(err(number, format!("`{name}` must be finite, got {v}")));
            }
            values[k] = v;
        }
        if let Some(&last) = distance.last() {
            if values[0] <= last {
                return Err(err(
                    number,
                    format!(
                        "`distance` must increase strictly: {} after {last}",
                        values[0]
                    ),
                ));
            }
        }
        distance.push(values[0]);
        left.push(values[1]);
        right.push(values[2]);
    }
    if distance.len() < 2 {
        return Err(err(
            1,
            format!("at least 2 rows are needed, got {}", distance.len()),
        ));
    }
    Ok((
        MeasuredProfile {
            distance: distance.clone(),
            height: left,
        },
        MeasuredProfile {
            distance,
            height: right,
        },
    ))
}

/// The platform moving along its path over two tracks: suspension i at (x_i, z_i) reads
/// ground point s(t) + x_i of the left track (z_i < 0), the right track (z_i > 0), or their
/// mean (z_i = 0), so rear suspensions follow the front ones:
/// u_i = h(s(t) + x_i), u_i' = v(t) h'(s(t) + x_i). At a constant speed s = v t, and the rear
/// follow with delay (x_front − x_i)/v; under a [`Manoeuvre`] s(t) is its distance, and a
/// profile's kinks are breakpoints at the roots of s(t) + x_i = s_k.
#[derive(Debug)]
pub struct MovingRoad {
    points: Vec<(f64, f64)>,
    path: Manoeuvre,
    left: Box<dyn Profile>,
    right: Box<dyn Profile>,
}

impl MovingRoad {
    /// `points` are the suspensions' (x, z) \[m\]; `speed` v \[m/s\] (≥ 0), constant.
    ///
    /// # Errors
    /// [`ExcitationError::OutOfRange`] for a negative or non-finite speed.
    pub fn new(
        points: Vec<(f64, f64)>,
        speed: f64,
        left: Box<dyn Profile>,
        right: Box<dyn Profile>,
    ) -> Result<Self, ExcitationError> {
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(ExcitationError::OutOfRange {
                key: "speed",
                requirement: "finite and >= 0 m/s",
                value: speed,
            });
        }
        Ok(Self::along(
            points,
            Manoeuvre::constant(speed)?,
            left,
            right,
        ))
    }

    /// As [`MovingRoad::new`], the platform travelling along `path` (its distance s(t)).
    #[must_use]
    pub fn along(
        points: Vec<(f64, f64)>,
        path: Manoeuvre,
        left: Box<dyn Profile>,
        right: Box<dyn Profile>,
    ) -> Self {
        Self {
            points,
            path,
            left,
            right,
        }
    }

    /// The ground interval \[m\] the suspensions read during `duration` \[s\].
    #[must_use]
    pub fn ground_span(&self, duration: f64) -> (f64, f64) {
        let lo = self
            .points
            .iter()
            .map(|p| p.0)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .points
            .iter()
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi + self.path.distance(duration))
    }

    /// The ground suspension at x reads over the times `[from, to]`.
    fn ground(&self, x: f64, (from, to): (f64, f64)) -> (f64, f64) {
        (x + self.path.distance(from), x + self.path.distance(to))
    }
}

impl RoadInput for MovingRoad {
    fn suspensions(&self) -> usize {
        self.points.len()
    }

    fn inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        self.read(t, (t, t), u, u_dot, |profile, s, _| profile.height(s));
    }

    fn breakpoints(&self, from: f64, to: f64) -> Vec<f64> {
        if self.path.top_speed(from, to) == 0.0 {
            return Vec::new();
        }
        let mut times = Vec::new();
        for &(x, z) in &self.points {
            let (a, b) = self.ground(x, (from, to));
            for profile in self.tracks(z) {
                times.extend(
                    profile
                        .breakpoints(a, b)
                        .into_iter()
                        .filter_map(|s| self.path.time_at(s - x))
                        .map(|t| t.clamp(from, to)),
                );
            }
        }
        crate::sorted_breakpoints(times)
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), ExcitationError> {
        for &(x, z) in &self.points {
            let needed = self.ground(x, (from, to));
            for profile in self.tracks(z) {
                if let Some((start, end)) = profile.extent() {
                    if needed.0 < start || needed.1 > end {
                        return Err(ExcitationError::ProfileTooShort {
                            start,
                            end,
                            needed_start: needed.0,
                            needed_end: needed.1,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn max_step(&self, from: f64, to: f64) -> f64 {
        let speed = self.path.top_speed(from, to);
        if speed == 0.0 {
            return f64::INFINITY;
        }
        let mut limit = f64::INFINITY;
        for &(x, z) in &self.points {
            let (a, b) = self.ground(x, (from, to));
            for profile in self.tracks(z) {
                limit = limit.min(profile.max_step(a, b) / speed);
            }
        }
        limit
    }

    fn inputs_within(&self, t: f64, span: (f64, f64), u: &mut [f64], u_dot: &mut [f64]) {
        self.read(t, span, u, u_dot, |profile, s, x| {
            profile.height_within(s, self.ground(x, span))
        });
    }
}

impl MovingRoad {
    /// The tracks suspension at lateral position z reads: left (z < 0), right (z > 0), both.
    fn tracks(&self, z: f64) -> impl Iterator<Item = &dyn Profile> {
        let (left, right) = (z <= 0.0, z >= 0.0);
        [(left, self.left.as_ref()), (right, self.right.as_ref())]
            .into_iter()
            .filter_map(|(on, p)| on.then_some(p))
    }

    /// u_i = h(s_i), u_i' = v h'(s_i) at s_i = x_i + s(t), h read by `height(profile, s, x_i)`
    /// (the mean of both tracks for z_i = 0), v(t) taken within `span`.
    fn read(
        &self,
        t: f64,
        span: (f64, f64),
        u: &mut [f64],
        u_dot: &mut [f64],
        height: impl Fn(&dyn Profile, f64, f64) -> (f64, f64),
    ) {
        let (travelled, speed) = (self.path.distance(t), self.path.speed_within(t, span));
        for ((&(x, z), ui), vi) in self.points.iter().zip(u.iter_mut()).zip(u_dot.iter_mut()) {
            let s = x + travelled;
            let (h, slope) = if z < 0.0 {
                height(self.left.as_ref(), s, x)
            } else if z > 0.0 {
                height(self.right.as_ref(), s, x)
            } else {
                let (a, b) = (
                    height(self.left.as_ref(), s, x),
                    height(self.right.as_ref(), s, x),
                );
                (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))
            };
            *ui = h;
            *vi = speed * slope;
        }
    }
}

/// Checks that a measured profile covers the ground a run reads.
///
/// # Errors
/// [`ExcitationError::ProfileTooShort`].
pub fn check_coverage(
    profile: &MeasuredProfile,
    needed: (f64, f64),
) -> Result<(), ExcitationError> {
    let (start, end) = profile.range();
    if needed.0 < start || needed.1 > end {
        return Err(ExcitationError::ProfileTooShort {
            start,
            end,
            needed_start: needed.0,
            needed_end: needed.1,
        });
    }
    Ok(())
}

fn finite(key: &'static str, value: f64) -> Result<f64, ExcitationError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ExcitationError::OutOfRange {
            key,
            requirement: "finite",
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn slope_by_difference(p: &dyn Profile, s: f64) -> f64 {
        let h = 1e-6;
        (p.height(s + h).0 - p.height(s - h).0) / (2.0 * h)
    }

    #[test]
    fn obstacle_heights_and_slopes() {
        let bump = Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.4, 1.0).unwrap();
        assert_relative_eq!(bump.height(1.2).0, 0.05, epsilon = 1e-15);
        assert_relative_eq!(
            bump.height(1.1).1,
            slope_by_difference(&bump, 1.1),
            max_relative = 1e-7
        );
        assert_eq!(bump.height(0.9).0.to_bits(), 0.0_f64.to_bits());
        let curb = Obstacle::new(ObstacleShape::Ramp, -0.1, 0.2, 0.0).unwrap();
        assert_relative_eq!(curb.height(0.1).0, -0.05);
        assert_relative_eq!(curb.height(0.1).1, -0.5);
        assert_relative_eq!(curb.height(3.0).0, -0.1);
        assert!(Obstacle::new(ObstacleShape::Ramp, 0.1, 0.0, 0.0).is_err());
    }

    #[test]
    fn obstacles_declare_their_ends_and_give_one_sided_slopes() {
        let bump = Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.2, 1.0).unwrap();
        assert_eq!(bump.breakpoints(0.0, 10.0), vec![1.0, 1.2]);
        assert_eq!(bump.breakpoints(1.1, 10.0), vec![1.2]);
        let slope = PI * 0.05 / 0.2;
        // At the bump's start: flat from before, Hπ/L from after; at its end the reverse.
        assert!(bump.height_within(1.0, (0.5, 1.0)).1.abs() < 1e-300);
        assert_relative_eq!(bump.height_within(1.0, (1.0, 1.1)).1, slope);
        assert_relative_eq!(bump.height_within(1.2, (1.1, 1.2)).1, -slope);
        assert!(bump.height_within(1.2, (1.2, 1.3)).1.abs() < 1e-300);
        // A hair outside the span still takes the span's piece.
        assert_relative_eq!(
            bump.height_within(1.0 - 1e-15, (1.0, 1.1)).1,
            slope,
            max_relative = 1e-12
        );
        assert_relative_eq!(bump.max_step(0.0, 10.0), 0.2 / STEPS_PER_BUMP);
        assert!(bump.max_step(1.3, 10.0).is_infinite());
        let curb = Obstacle::new(ObstacleShape::Ramp, 0.05, 1e-4, 1.0).unwrap();
        assert!(curb.height_within(1.0001, (1.0001, 2.0)) == (0.05, 0.0));
        assert_relative_eq!(
            curb.height_within(1.0001, (1.0, 1.0001)).1,
            500.0,
            max_relative = 1e-9
        );
        assert!(curb.max_step(0.0, 10.0).is_infinite());
        // Each suspension meets the ends at its own time (x_i + v t = s).
        let road = MovingRoad::new(
            vec![(0.5, -0.3), (-0.5, 0.3)],
            2.0,
            Box::new(bump),
            Box::new(bump),
        )
        .unwrap();
        let times = road.breakpoints(0.0, 10.0);
        let expected = [0.25, 0.35, 0.75, 0.85];
        assert_eq!(times.len(), 4);
        for (t, e) in times.iter().zip(expected) {
            assert_relative_eq!(*t, e, max_relative = 1e-12);
        }
        assert_relative_eq!(road.max_step(0.0, 10.0), 0.2 / STEPS_PER_BUMP / 2.0);
    }

    /// The FFT-tabulated tracks against the direct sum of the same harmonics, beyond one
    /// period of the table (354.7 m) and with correlated tracks: h within 1e-6 of its r.m.s.,
    /// h' within 6e-5 of its r.m.s.
    #[test]
    fn spectral_tracks_match_the_direct_sum() {
        for (class, rho) in [("C", 0.0), ("E", 0.6)] {
            let mut road = Iso8608::class(class, 7).unwrap();
            road.correlation = rho;
            let (left, right) = road.tracks().unwrap();
            let (fast_left, fast_right) = road.spectral_tracks().unwrap();
            // The r.m.s. of h and of h' over the band.
            let rms = |weight: &dyn Fn(f64) -> f64| {
                let sum: f64 = left
                    .components
                    .iter()
                    .map(|&(a, n, _)| (a * weight(n)).powi(2))
                    .sum();
                (0.5 * sum).sqrt()
            };
            let (a_top, slope_top) = (rms(&|_| 1.0), rms(&|n| 2.0 * PI * n));
            let mut worst: (f64, f64) = (0.0, 0.0);
            for k in 0..4000 {
                let s = -20.0 + 0.1371 * f64::from(k);
                for (exact, fast) in [(&left, &fast_left), (&right, &fast_right)] {
                    let ((h, dh), (g, dg)) = (exact.height(s), fast.height(s));
                    worst.0 = worst.0.max((h - g).abs() / a_top);
                    worst.1 = worst.1.max((dh - dg).abs() / slope_top);
                }
            }
            // Observed 2.7e-7 and 2.1e-5.
            assert!(worst.0 < 1e-6 && worst.1 < 6e-5, "class {class}: {worst:?}");
        }
    }

    #[test]
    fn measured_profile_vertices_are_breakpoints() {
        let p = MeasuredProfile {
            distance: vec![0.0, 1.0, 2.0, 3.0],
            height: vec![0.0, 0.1, 0.0, 0.0],
        };
        assert_eq!(p.breakpoints(0.5, 2.0), vec![1.0, 2.0]);
        assert_relative_eq!(p.height_within(1.0, (0.5, 1.0)).1, 0.1);
        assert_relative_eq!(p.height_within(1.0, (1.0, 1.5)).1, -0.1);
    }

    #[test]
    fn rear_suspensions_follow_the_front_with_the_travel_delay() {
        let bump = Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.4, 2.0).unwrap();
        let road = MovingRoad::new(
            vec![(0.75, 0.5), (-0.75, 0.5), (0.75, -0.3)],
            2.0,
            Box::new(Flat),
            Box::new(bump),
        )
        .unwrap();
        let (mut u, mut v) = ([0.0; 3], [0.0; 3]);
        // Front right reaches the bump's crest (s = 2.2) at t = (2.2 − 0.75)/2.
        road.inputs((2.2 - 0.75) / 2.0, &mut u, &mut v);
        assert_relative_eq!(u[0], 0.05, epsilon = 1e-12);
        assert_eq!(u[2].to_bits(), 0.0_f64.to_bits(), "left track is flat");
        // The rear right gets there 1.5 m / 2 m/s later.
        road.inputs((2.2 - 0.75) / 2.0 + 0.75, &mut u, &mut v);
        assert_relative_eq!(u[1], 0.05, epsilon = 1e-12);
        // u' = v dh/ds.
        road.inputs(0.7, &mut u, &mut v);
        let (_, slope) = road.right.height(0.75 + 1.4);
        assert_relative_eq!(v[0], 2.0 * slope);
    }

    /// Averaged periodogram (Hann window, 50 % overlap) of a generated track against the class
    /// PSD in octave bands: within ±25 % in every band inside the generated range.
    #[test]
    fn iso8608_profile_has_the_class_psd() {
        let road = Iso8608 {
            components: 400,
            ..Iso8608::class("C", 7).unwrap()
        };
        let (left, _) = road.tracks().unwrap();
        let (ds, seg) = (0.1, 1024usize); // 0.1 m sampling, 102.4 m segments
        let segments = 31;
        let samples: Vec<f64> = (0..seg / 2 * (segments + 1))
            .map(|i| left.height(i as f64 * ds).0)
            .collect();
        let window: Vec<f64> = (0..seg)
            .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos())
            .collect();
        let w2: f64 = window.iter().map(|w| w * w).sum();
        let bins = seg / 2;
        let mut psd = vec![0.0; bins];
        for k in 0..segments {
            let x = &samples[k * seg / 2..k * seg / 2 + seg];
            for (b, p) in psd.iter_mut().enumerate().skip(1) {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, (xi, wi)) in x.iter().zip(&window).enumerate() {
                    let angle = -2.0 * PI * (b * i) as f64 / seg as f64;
                    re += xi * wi * angle.cos();
                    im += xi * wi * angle.sin();
                }
                // One-sided PSD [m³]: 2 |X|² ds / Σ w².
                *p += 2.0 * (re * re + im * im) * ds / w2 / segments as f64;
            }
        }
        let dn = 1.0 / (seg as f64 * ds);
        let mut lo = 0.04;
        while lo * 2.0 <= 2.5 {
            let hi = lo * 2.0;
            let in_band: Vec<usize> = (1..bins)
                .filter(|&b| (lo..hi).contains(&(b as f64 * dn)))
                .collect();
            let measured: f64 = in_band.iter().map(|&b| psd[b]).sum::<f64>() / in_band.len() as f64;
            let expected: f64 = in_band
                .iter()
                .map(|&b| road.psd(b as f64 * dn))
                .sum::<f64>()
                / in_band.len() as f64;
            assert!(
                (measured / expected - 1.0).abs() < 0.25,
                "band {lo}-{hi}: {measured:e} vs {expected:e}"
            );
            lo = hi;
        }
    }

    #[test]
    fn correlated_tracks_and_bad_classes() {
        let same = Iso8608 {
            correlation: 1.0,
            components: 50,
            ..Iso8608::class("b", 1).unwrap()
        };
        let (l, r) = same.tracks().unwrap();
        assert_relative_eq!(l.height(3.3).0, r.height(3.3).0, epsilon = 1e-15);
        assert!(matches!(
            Iso8608::class("J", 0),
            Err(ExcitationError::UnknownClass(_))
        ));
        let a = Iso8608::class("A", 0).unwrap();
        assert_relative_eq!(a.reference_psd(), 16e-6);
        assert_relative_eq!(
            Iso8608::class("H", 0).unwrap().reference_psd(),
            16e-6 * 16384.0
        );
    }

    #[test]
    fn measured_profile_csv() {
        let dir = std::env::temp_dir().join(format!("roverdyn-excitation-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("road.csv");
        std::fs::write(
            &good,
            "distance,left,right\n0,0,0\n1,0.01,-0.02\n3,0.03,0\n",
        )
        .unwrap();
        let (l, r) = read_profile_csv(&good).unwrap();
        assert_relative_eq!(l.height(2.0).0, 0.02);
        assert_relative_eq!(r.height(0.5).1, -0.02);
        assert!(check_coverage(&l, (0.0, 3.0)).is_ok());
        assert!(matches!(
            check_coverage(&l, (-0.75, 3.0)),
            Err(ExcitationError::ProfileTooShort { .. })
        ));
        for (name, text, needle) in [
            (
                "back.csv",
                "distance,left,right\n0,0,0\n2,0,0\n1,0,0\n",
                "line 4: `distance` must increase strictly",
            ),
            (
                "nan.csv",
                "distance,left,right\n0,0,0\n1,nan,0\n",
                "line 3: `left` must be finite",
            ),
            (
                "cols.csv",
                "distance,left\n0,0\n",
                "line 1: the header must be",
            ),
            (
                "short.csv",
                "distance,left,right\n0,0\n",
                "expected 3 columns",
            ),
        ] {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            let msg = read_profile_csv(&p).unwrap_err().to_string();
            assert!(msg.contains(needle), "{name}: {msg}");
            assert!(msg.contains(name));
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
