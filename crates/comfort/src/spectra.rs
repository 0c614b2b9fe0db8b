//! The response of a platform to a random road in the frequency domain.
//!
//! Road: the ISO 8608 displacement PSD G_d(n) of a class over its band n ∈ \[n_min, n_max\]
//! (the generator's), two tracks (left z < 0, right z > 0, a suspension on the centre line
//! reads their mean) with coherence ρ, driven over at speed v. A track's height at temporal
//! frequency f = n v has the one-sided PSD S(f) = G_d(f/v)/v \[m²/Hz\]; suspension i reads its
//! track at ground point x_i + v t, so its input is the track's spectrum times e^{iω x_i/v}
//! (the wheelbase filter).
//!
//! With W(ω) the N × 2 map from the two tracks to the inputs and C = \[\[1, ρ\], \[ρ, 1\]\] their
//! coherence, the coordinates respond as X(ω) = Z(ω)⁻¹ (B_u + iω B_v) W(ω) (n × 2),
//! Z = K − ω² M + iω C_d; any output y = aᵀ q + bᵀ u has Y = aᵀ X + bᵀ W and the PSD
//! S_y(f) = S(f) · Y C Yᴴ. Mean squares are ∫ S_y df over the band (trapezoids on a log grid).

use nalgebra::Complex;
use roverdyn_excitation::Iso8608;
use roverdyn_kinematics::{BodyFrame, ElementKind, Layout};
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;

use crate::ComfortError;
use crate::weighting::Weighting;

/// Frequencies of the grid unless asked otherwise.
pub const DEFAULT_FREQUENCIES: usize = 2000;

/// The largest log step ln(f_{k+1}/f_k) of a grid that resolves a mode of damping ratio ζ:
/// ζ/2 (four points across its half-power band 2ζ f), and never more than 0.05 (the road's
/// spectrum and the weightings' corners). On the bundled models and a heavily damped one, at
/// 0.5, 2 and 5 m/s, every r.m.s. of the comfort document is then within 0.5 % of a grid of
/// 200,000 frequencies (the mean squares are trapezoid sums; their error falls as the step
/// squared); a step of ζ gives about 1 %, of 2ζ about 5 %.
#[must_use]
pub fn largest_log_step(zeta_min: f64) -> f64 {
    (0.5 * zeta_min).min(0.05)
}

/// The fewest frequencies of a log grid over `band` \[Hz\] whose step resolves a least damping
/// ratio `zeta_min` ([`largest_log_step`]); `None` when that is more than a grid can hold
/// (10⁶) or the ratio is not positive.
#[must_use]
pub fn minimum_frequencies((lo, hi): (f64, f64), zeta_min: f64) -> Option<usize> {
    if zeta_min.is_nan() || zeta_min <= 0.0 {
        return None;
    }
    let intervals = ((hi / lo).ln() / largest_log_step(zeta_min)).ceil();
    (intervals.is_finite() && intervals < 1e6).then(|| (intervals as usize + 1).max(2))
}

/// The largest log step of [`resolving_grid`]'s uniform part: the spectra between and
/// beyond the modes (the road's slope, the weightings' corners, a resonance's tail at the
/// band's edge) within 1 % at a least count of 2 (0.05 left 1.1 % on the paper's platform at
/// 0.5 m/s).
pub const BASE_LOG_STEP: f64 = 0.01;

/// The frequencies \[Hz\] of a log grid over `band` that resolves every `peaks` entry (its
/// frequency \[Hz\] and damping ratio ζ): the uniform log grid of `frequencies` points (more
/// if its step would exceed [`BASE_LOG_STEP`]), and around each peak the
/// grid does not resolve (its step above ζ/2) points of log step ζ/2 within ±8ζ of it, then
/// steps growing by a tenth each (at most a tenth of the distance to the peak) up to the
/// uniform step — about 150 points a peak however light its damping, where a uniform grid of
/// step ζ/2 over the band needed 400,000 for ζ = 3e-5 (a payload on undamped mounts), and a
/// `check` of 26 speeds took 74 s. Where the uniform grid resolves every peak, it is the grid.
///
/// # Errors
/// [`ComfortError::Grid`] for fewer than two frequencies or a grid of more than 10⁶;
/// [`ComfortError::Road`] for a peak whose damping ratio is not positive (an undamped mode:
/// its response is unbounded).
pub fn resolving_grid(
    (lo, hi): (f64, f64),
    frequencies: usize,
    peaks: &[(f64, f64)],
) -> Result<Vec<f64>, ComfortError> {
    if !(2..=1_000_000).contains(&frequencies) {
        return Err(ComfortError::Grid(frequencies));
    }
    let span = (hi / lo).ln();
    let uniform = frequencies.max((span / BASE_LOG_STEP).ceil() as usize + 1);
    let step = span / (uniform - 1) as f64;
    // Positions as fractions of the log span: the uniform ones exactly as `ride` makes its.
    let mut x: Vec<f64> = (0..uniform)
        .map(|k| k as f64 / (uniform - 1) as f64)
        .collect();
    for &(f, zeta) in peaks {
        if zeta.is_nan() || zeta <= 0.0 {
            return Err(ComfortError::Road(format!(
                "a mode at {f} Hz has damping ratio {zeta}: its response to the road is unbounded"
            )));
        }
        let fine = 0.5 * zeta;
        let centre = (f / lo).ln();
        if fine >= step || !(centre > -span * 0.01 && centre < span * 1.01) {
            continue;
        }
        let mut offsets = Vec::new();
        let mut d = 0.0;
        while d < 8.0 * zeta {
            offsets.push(d);
            d += fine;
        }
        let mut h = fine;
        while h < step {
            h = (1.1 * h).min(0.1 * d).max(fine).min(step);
            d += h;
            offsets.push(d);
            if h >= step {
                break;
            }
        }
        for o in offsets {
            for v in [centre - o, centre + o] {
                if v > 0.0 && v < span {
                    x.push(v / span);
                }
            }
        }
        if x.len() > 1_000_000 {
            return Err(ComfortError::Grid(x.len()));
        }
    }
    x.sort_by(f64::total_cmp);
    x.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
    Ok(x.into_iter().map(|t| lo * (hi / lo).powf(t)).collect())
}

/// A random road driven over at a speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomRoad {
    /// The class, its band and the tracks' correlation ρ (`Iso8608::correlation`).
    pub iso: Iso8608,
    /// Forward speed v \[m/s\].
    pub speed: f64,
}

impl RandomRoad {
    /// The band of temporal frequencies \[Hz\]: n_min v .. n_max v.
    #[must_use]
    pub fn band_hz(&self) -> (f64, f64) {
        (self.iso.n_min * self.speed, self.iso.n_max * self.speed)
    }

    /// One-sided PSD of a track's height at temporal frequency `f` \[m²/Hz\]: G_d(f/v)/v in the
    /// band, 0 outside.
    #[must_use]
    pub fn track_psd(&self, f: f64) -> f64 {
        let (lo, hi) = self.band_hz();
        if (lo..=hi).contains(&f) {
            self.iso.psd(f / self.speed) / self.speed
        } else {
            0.0
        }
    }
}

/// A point of a body whose acceleration is wanted: the body's frame and the point at rest
/// \[m, platform axes from S\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// The body it rides on.
    pub frame: BodyFrame,
    /// Its position at rest.
    pub position: [f64; 3],
}

/// The spectra of one suspension.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionSpectra {
    /// Its label (`1`, `front_left`).
    pub label: String,
    /// PSD of the suspension's deflection (travel) \[m²/Hz\].
    pub travel: Vec<f64>,
    /// PSD of the dynamic load at its road contact (the suspension itself, or its tire when it
    /// has a wheel) \[N²/Hz\].
    pub load: Vec<f64>,
    /// Static load at the road contact \[N\] (positive in compression).
    pub static_load: f64,
}

/// Response spectra of a platform on a random road (module docs), one-sided, per Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct Ride {
    /// The frequency grid \[Hz\], log-spaced over the road's band.
    pub frequency_hz: Vec<f64>,
    /// PSD of each coordinate's displacement, `coordinates[i][k]` \[(m or rad)²/Hz\].
    pub coordinates: Vec<Vec<f64>>,
    /// PSD of the point's acceleration: vertical, longitudinal, lateral \[(m/s²)²/Hz\].
    pub point: [Vec<f64>; 3],
    /// Per suspension, in the model's order.
    pub suspensions: Vec<SuspensionSpectra>,
}

impl Ride {
    /// √∫ S df of a PSD on the grid (trapezoids).
    #[must_use]
    pub fn rms(&self, psd: &[f64]) -> f64 {
        self.integral(psd, |_| 1.0).sqrt()
    }

    /// √∫ S (2πf)^(2·order) df: the r.m.s. of the `order`-th time derivative of a signal whose
    /// PSD is `psd` (1: velocity from displacement, 2: acceleration).
    #[must_use]
    pub fn rms_derivative(&self, psd: &[f64], order: i32) -> f64 {
        self.integral(psd, |f| (2.0 * std::f64::consts::PI * f).powi(2 * order))
            .sqrt()
    }

    /// √∫ |W(f)|² S df: the weighted r.m.s. of an acceleration whose PSD is `psd`.
    #[must_use]
    pub fn weighted_rms(&self, psd: &[f64], weighting: &Weighting) -> f64 {
        self.integral(psd, |f| weighting.magnitude(f).powi(2))
            .sqrt()
    }

    fn integral(&self, psd: &[f64], factor: impl Fn(f64) -> f64) -> f64 {
        let f = &self.frequency_hz;
        (1..f.len().min(psd.len()))
            .map(|k| {
                0.5 * (psd[k] * factor(f[k]) + psd[k - 1] * factor(f[k - 1])) * (f[k] - f[k - 1])
            })
            .sum()
    }
}

/// The spectra of `system` (of `platform`, with `layout`) on `road`, with the acceleration of
/// `point`, on `frequencies` log-spaced frequencies over the road's band.
///
/// # Errors
/// [`ComfortError::Road`] for a speed or correlation out of range, [`ComfortError::Grid`] for
/// fewer than two frequencies, [`ComfortError::Singular`] naming f where Z(ω) cannot be solved
/// or the response is not finite.
pub fn ride(
    system: &LinearSystem,
    layout: &Layout,
    platform: &Platform,
    road: &RandomRoad,
    point: &Point,
    frequencies: usize,
) -> Result<Ride, ComfortError> {
    if !(2..=1_000_000).contains(&frequencies) {
        return Err(ComfortError::Grid(frequencies));
    }
    let (lo, hi) = road.band_hz();
    let frequency_hz: Vec<f64> = (0..frequencies)
        .map(|k| lo * (hi / lo).powf(k as f64 / (frequencies - 1) as f64))
        .collect();
    ride_on(system, layout, platform, road, point, frequency_hz)
}

/// [`ride`] on the given frequencies \[Hz\] (ascending, within the road's band: a
/// [`resolving_grid`]); the mean squares are trapezoid sums on them.
///
/// # Errors
/// As [`ride`].
pub fn ride_on(
    system: &LinearSystem,
    layout: &Layout,
    platform: &Platform,
    road: &RandomRoad,
    point: &Point,
    frequency_hz: Vec<f64>,
) -> Result<Ride, ComfortError> {
    let frequencies = frequency_hz.len();
    let v = road.speed;
    let rho = road.iso.correlation;
    if !(v.is_finite() && v > 0.0) {
        return Err(ComfortError::Road(format!(
            "the speed must be > 0, got {v} m/s"
        )));
    }
    if !(0.0..=1.0).contains(&rho) {
        return Err(ComfortError::Road(format!(
            "the correlation of the tracks must be in [0, 1], got {rho}"
        )));
    }
    if !(2..=1_000_000).contains(&frequencies) {
        return Err(ComfortError::Grid(frequencies));
    }
    let n = system.dof();
    let inputs = platform.suspensions().len();
    // Track weights of each input: left (z < 0), right (z > 0), the mean on the centre line.
    let tracks: Vec<[f64; 2]> = platform
        .suspensions()
        .iter()
        .map(|s| match s.z().partial_cmp(&0.0) {
            Some(std::cmp::Ordering::Less) => [1.0, 0.0],
            Some(std::cmp::Ordering::Greater) => [0.0, 1.0],
            _ => [0.5, 0.5],
        })
        .collect();
    let xs: Vec<f64> = platform.suspensions().iter().map(|s| s.x()).collect();
    // The point's displacement as a linear map of q (3 × n): the small-angle point motion.
    let jacobian: Vec<[f64; 3]> = (0..n)
        .map(|j| {
            let mut q = vec![0.0; n];
            q[j] = 1.0;
            point.frame.point_velocity(&q, point.position)
        })
        .collect();
    // Each suspension: its deflection's map, and its road contact (element, map, k, c).
    let q_st: Vec<f64> = system.static_equilibrium().iter().copied().collect();
    let static_deflections = layout.deflections(&q_st);
    let elements = layout.elements();
    let mut wanted = Vec::with_capacity(inputs);
    for i in 0..inputs {
        let label = platform.suspension_label(i);
        let suspension = elements
            .iter()
            .position(|e| e.kind == ElementKind::Suspension && e.label == label);
        let contact = elements.iter().position(|e| e.road_input() == Some(i));
        let (Some(suspension), Some(contact)) = (suspension, contact) else {
            return Err(ComfortError::Road(format!(
                "suspension {label} has no element on the road"
            )));
        };
        wanted.push((label, suspension, contact));
    }
    let maps: Vec<(Vec<f64>, Option<usize>)> =
        elements.iter().map(|e| e.gradient(n, inputs)).collect();

    let (m, c, k) = (system.mass(), system.damping(), system.stiffness());
    let (b_u, b_v) = (
        system.road_displacement_input(),
        system.road_velocity_input(),
    );
    let coherence = [[1.0, rho], [rho, 1.0]];
    // S(f) · Y C Yᴴ for a 1 × 2 response Y to the two tracks.
    let power = |s: f64, y: [Complex<f64>; 2]| -> f64 {
        let mut sum = 0.0;
        for a in 0..2 {
            for b in 0..2 {
                sum += coherence[a][b] * (y[a] * y[b].conj()).re;
            }
        }
        s * sum
    };
    let mut coordinates = vec![Vec::with_capacity(frequencies); n];
    let mut point_psd: [Vec<f64>; 3] = Default::default();
    let mut travel = vec![Vec::with_capacity(frequencies); inputs];
    let mut load = vec![Vec::with_capacity(frequencies); inputs];
    // Buffers reused at every frequency: Z (row-major), then its factors; R, then X.
    let mut z = vec![Complex::new(0.0, 0.0); n * n];
    let mut x = vec![[Complex::new(0.0, 0.0); 2]; n];
    let mut wmap = vec![[Complex::new(0.0, 0.0); 2]; inputs];
    for &f in &frequency_hz {
        let w = 2.0 * std::f64::consts::PI * f;
        for r in 0..n {
            for s in 0..n {
                z[r * n + s] = Complex::new(k[(r, s)] - w * w * m[(r, s)], w * c[(r, s)]);
            }
        }
        // The inputs' response to each track: W (N × 2), then R = (B_u + iω B_v) W (n × 2).
        for (i, entry) in wmap.iter_mut().enumerate() {
            let phase = Complex::from_polar(1.0, w * xs[i] / v);
            *entry = [phase * tracks[i][0], phase * tracks[i][1]];
        }
        for (r, row) in x.iter_mut().enumerate() {
            *row = [0, 1].map(|t| {
                (0..inputs)
                    .map(|i| Complex::new(b_u[(r, i)], w * b_v[(r, i)]) * wmap[i][t])
                    .sum::<Complex<f64>>()
            });
        }
        if !solve_in_place(&mut z, &mut x) {
            return Err(ComfortError::Singular(f));
        }
        let x = |j: usize, t: usize| x[j][t];
        let s = road.track_psd(f);
        for (i, psd) in coordinates.iter_mut().enumerate() {
            psd.push(power(s, [x(i, 0), x(i, 1)]));
        }
        for (axis, psd) in [1usize, 0, 2].into_iter().zip(point_psd.iter_mut()) {
            let y = [0, 1].map(|t| {
                -(0..n)
                    .map(|j| x(j, t) * jacobian[j][axis])
                    .sum::<Complex<f64>>()
                    * (w * w)
            });
            psd.push(power(s, y));
        }
        let deflection = |e: usize| -> [Complex<f64>; 2] {
            let (g, road) = &maps[e];
            [0, 1].map(|t| {
                let from_q: Complex<f64> = (0..n).map(|j| x(j, t) * g[j]).sum();
                from_q - road.map_or(Complex::new(0.0, 0.0), |r| wmap[r][t])
            })
        };
        for (i, (_, suspension, contact)) in wanted.iter().enumerate() {
            travel[i].push(power(s, deflection(*suspension)));
            let e = &elements[*contact];
            let impedance = Complex::new(e.stiffness, w * e.damping);
            load[i].push(power(s, deflection(*contact).map(|d| d * impedance)));
        }
    }
    let suspensions = wanted
        .into_iter()
        .zip(travel.into_iter().zip(load))
        .map(|((label, _, contact), (travel, load))| SuspensionSpectra {
            label,
            travel,
            load,
            static_load: -elements[contact].stiffness * static_deflections[contact],
        })
        .collect();
    Ok(Ride {
        frequency_hz,
        coordinates,
        point: point_psd,
        suspensions,
    })
}

/// Solves Z X = R in place (Gaussian elimination with partial pivoting): `z` is n × n
/// row-major and is overwritten; `x` holds R on entry (two right-hand sides) and X on return.
/// `false` if Z is singular or the solution is not finite.
fn solve_in_place(z: &mut [Complex<f64>], x: &mut [[Complex<f64>; 2]]) -> bool {
    let n = x.len();
    for col in 0..n {
        let pivot_row = (col..n)
            .max_by(|&a, &b| {
                z[a * n + col]
                    .norm_sqr()
                    .total_cmp(&z[b * n + col].norm_sqr())
            })
            .unwrap_or(col);
        if z[pivot_row * n + col].norm_sqr() == 0.0 {
            return false;
        }
        if pivot_row != col {
            for j in 0..n {
                z.swap(col * n + j, pivot_row * n + j);
            }
            x.swap(col, pivot_row);
        }
        let inverse = z[col * n + col].inv();
        for r in col + 1..n {
            let factor = z[r * n + col] * inverse;
            if factor.norm_sqr() == 0.0 {
                continue;
            }
            for j in col + 1..n {
                let above = z[col * n + j];
                z[r * n + j] -= factor * above;
            }
            let above = x[col];
            for t in 0..2 {
                x[r][t] -= factor * above[t];
            }
        }
    }
    for col in (0..n).rev() {
        let mut sum = x[col];
        for j in col + 1..n {
            for t in 0..2 {
                sum[t] -= z[col * n + j] * x[j][t];
            }
        }
        let inverse = z[col * n + col].inv();
        x[col] = sum.map(|v| v * inverse);
    }
    x.iter()
        .flatten()
        .all(|v| v.re.is_finite() && v.im.is_finite())
}
