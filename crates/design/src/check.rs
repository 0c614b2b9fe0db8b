//! Design limits checked on a model, each check with its value, limit and verdict:
//!
//! - `separation`: the smallest relative gap (ω_{j+1} − ω_j)/ω_j between adjacent natural
//!   frequencies ≥ [`Limits::min_separation`] — the beating risk, with the pair and its beat
//!   period 2π/Δω;
//! - `damping`: the smallest ζ of the damped modes ≥ [`Limits::min_damping`];
//! - `band <name>`: no natural frequency inside a [`Band`];
//! - `ride weighted_rms` and `ride lift_ratio`: over a grid of speeds on an ISO 8608 road, the
//!   total ISO 2631-1 weighted r.m.s. at the comfort point and every suspension's dynamic/static
//!   contact load ([`RideLimits`]);
//! - `static sag` and `static tilt`: |y_st| and the largest static pitch or roll of the
//!   platform and the tower ([`StaticLimits`]).
//!
//! With a tower the modal checks run at every point of the tower's [`Envelope`] and report the
//! worst point; the static equilibrium does not depend on the angles (both parts share G).
//! The defaults ([`Limits::default`]) are the documented ones (docs/cli.md, "check").

use std::f64::consts::TAU;

use roverdyn_comfort::comfort_label;
use roverdyn_excitation::Iso8608;
use roverdyn_kinematics::Layout;
use roverdyn_lagrange::TurningTower;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions};
use roverdyn_model::Platform;
use roverdyn_num::num;

use crate::map::{MAX_POINTS, Point, damping_ratios, map};
use crate::{ComfortRequest, DesignError, comfort};

/// The limits of a design. Every field has a documented default ([`Limits::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Smallest relative gap between adjacent natural frequencies (default 0.10).
    pub min_separation: f64,
    /// Smallest damping ratio of any damped mode (default 0.05).
    pub min_damping: f64,
    /// Frequency bands the natural frequencies must stay out of (none by default).
    pub band: Vec<Band>,
    /// Random-road limits.
    pub ride: RideLimits,
    /// Static limits.
    pub statics: StaticLimits,
    /// The tower's angles the modal checks cover.
    pub tower_envelope: Envelope,
    /// The manoeuvres `limits` reports.
    pub manoeuvre: ManoeuvreLimits,
}

/// Manoeuvres: the turns `roverdyn limits` reports, and the load-transfer limits `check`
/// holds the model to (none by default; they need `[body] ground_height`).
#[derive(Debug, Clone, PartialEq)]
pub struct ManoeuvreLimits {
    /// The radii \[m\] of the steady turns whose speed limit is reported (default 5, 10, 20,
    /// 50).
    pub radius: Vec<f64>,
    /// The least deceleration \[m/s²\] the robot must brake at before a contact unloads
    /// ([`crate::load_transfer`]'s braking limit).
    pub min_braking: Option<f64>,
    /// The least lateral acceleration \[m/s²\] of a turn either way before a contact unloads.
    pub min_lateral: Option<f64>,
}

impl Default for ManoeuvreLimits {
    fn default() -> Self {
        Self {
            radius: vec![5.0, 10.0, 20.0, 50.0],
            min_braking: None,
            min_lateral: None,
        }
    }
}

/// A band to keep free of natural frequencies \[Hz\].
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Its name in the report.
    pub name: String,
    /// Lower edge \[Hz\].
    pub from_hz: f64,
    /// Upper edge \[Hz\].
    pub to_hz: f64,
}

/// The ride on a random road over a grid of speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct RideLimits {
    /// ISO 8608 class letter (default `C`).
    pub class: String,
    /// Speed range \[m/s\], both ends included (default 0.5 to 3).
    pub speed: [f64; 2],
    /// Speeds of the grid (default 26).
    pub points: usize,
    /// Correlation of the tracks (default 0).
    pub correlation: f64,
    /// Largest total weighted r.m.s. at the comfort point \[m/s²\] (default 0.8).
    pub max_weighted_rms: f64,
    /// Largest dynamic/static contact load of any suspension (default 0.33).
    pub max_lift_ratio: f64,
    /// Also ride in the time domain with unilateral contact ([`crate::time_ride`]) at the
    /// worst speeds of the grid (default false).
    pub time_domain: bool,
    /// The time-domain ride's duration after its lead \[s\] (default 60).
    pub duration: f64,
    /// Largest fraction of the time-domain ride's time any wheel is in the air (default 0).
    pub max_airborne: f64,
}

/// The static equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticLimits {
    /// Largest static sag |y_st| \[m\] (default 0.02).
    pub max_sag: f64,
    /// Largest static pitch or roll of the platform and the tower \[deg\] (default 1).
    pub max_tilt_deg: f64,
}

/// The grid of the tower's angles \[deg\] the modal checks cover.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Azimuth range (default 0 to 360).
    pub azimuth_deg: [f64; 2],
    /// Elevation range (default 0 to 60).
    pub elevation_deg: [f64; 2],
    /// Grid step of both (default 15).
    pub step_deg: f64,
}

impl Default for RideLimits {
    fn default() -> Self {
        Self {
            class: "C".into(),
            speed: [0.5, 3.0],
            points: 26,
            correlation: 0.0,
            max_weighted_rms: 0.8,
            max_lift_ratio: 0.33,
            time_domain: false,
            duration: 60.0,
            max_airborne: 0.0,
        }
    }
}

impl Default for StaticLimits {
    fn default() -> Self {
        Self {
            max_sag: 0.02,
            max_tilt_deg: 1.0,
        }
    }
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            azimuth_deg: [0.0, 360.0],
            elevation_deg: [0.0, 60.0],
            step_deg: 15.0,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            min_separation: 0.10,
            min_damping: 0.05,
            band: Vec::new(),
            ride: RideLimits::default(),
            statics: StaticLimits::default(),
            tower_envelope: Envelope::default(),
            manoeuvre: ManoeuvreLimits::default(),
        }
    }
}

impl Envelope {
    /// The grid's (azimuth, elevation) points, elevation outermost; each range from its lower
    /// end in steps, its upper end included.
    #[must_use]
    pub fn angles(&self) -> Vec<(f64, f64)> {
        let grid = |[from, to]: [f64; 2]| -> Vec<f64> {
            let n = ((to - from) / self.step_deg).floor() as usize;
            let mut values: Vec<f64> = (0..=n).map(|k| from + k as f64 * self.step_deg).collect();
            if values.last().is_some_and(|v| *v < to) {
                values.push(to);
            }
            values
        };
        grid(self.elevation_deg)
            .into_iter()
            .flat_map(|el| grid(self.azimuth_deg).into_iter().map(move |az| (az, el)))
            .collect()
    }
}

impl Limits {
    /// Checks every value's range.
    ///
    /// # Errors
    /// [`DesignError::Limit`] naming the value by its key path in a limits file
    /// (`ride.speed`, `band 2`, `tower_envelope.step_deg`, …): a negative or non-finite limit,
    /// an empty band or speed range, a grid of no points or of more than the map's
    /// [`MAX_POINTS`], a road class ISO 8608 does not know.
    pub fn validate(&self) -> Result<(), DesignError> {
        let bad = |key: &str, reason: String| DesignError::Limit {
            key: key.to_string(),
            reason,
        };
        let non_negative = [
            ("min_separation", self.min_separation),
            ("min_damping", self.min_damping),
            ("ride.max_weighted_rms", self.ride.max_weighted_rms),
            ("ride.max_lift_ratio", self.ride.max_lift_ratio),
            ("ride.correlation", self.ride.correlation),
            ("ride.max_airborne", self.ride.max_airborne),
            ("static.max_sag", self.statics.max_sag),
            ("static.max_tilt_deg", self.statics.max_tilt_deg),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(
                    key,
                    format!("must be finite and >= 0, got {}", num(&v)),
                ));
            }
        }
        if self.ride.max_airborne > 1.0 {
            return Err(bad(
                "ride.max_airborne",
                format!(
                    "must be in [0, 1] (a fraction of the time), got {}",
                    num(&self.ride.max_airborne)
                ),
            ));
        }
        let duration = self.ride.duration;
        if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
            return Err(bad(
                "ride.duration",
                format!("must be in (0, 3600] s, got {}", num(&duration)),
            ));
        }
        if self.ride.correlation > 1.0 {
            return Err(bad(
                "ride.correlation",
                format!("must be in [0, 1], got {}", num(&self.ride.correlation)),
            ));
        }
        for (i, b) in self.band.iter().enumerate() {
            // A band's check is named after it: two of one name would be one column twice.
            if let Some(j) = self.band[..i].iter().position(|o| o.name == b.name) {
                return Err(bad(
                    &format!("band {}", i + 1),
                    format!("name \"{}\" is already used by band {}", b.name, j + 1),
                ));
            }
            if !(b.from_hz.is_finite()
                && b.to_hz.is_finite()
                && 0.0 <= b.from_hz
                && b.from_hz < b.to_hz)
            {
                return Err(bad(
                    &format!("band {}", i + 1),
                    format!(
                        "needs 0 <= from_hz < to_hz, got {} .. {}",
                        num(&b.from_hz),
                        num(&b.to_hz)
                    ),
                ));
            }
        }
        Iso8608::class(&self.ride.class, 1).map_err(|e| bad("ride.class", e.to_string()))?;
        let [lo, hi] = self.ride.speed;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(bad(
                "ride.speed",
                format!("needs 0 < FROM <= TO m/s, got [{}, {}]", num(&lo), num(&hi)),
            ));
        }
        if !(1..=1000).contains(&self.ride.points) {
            return Err(bad(
                "ride.points",
                format!("must be 1..=1000, got {}", self.ride.points),
            ));
        }
        for (key, v) in [
            ("manoeuvre.min_braking", self.manoeuvre.min_braking),
            ("manoeuvre.min_lateral", self.manoeuvre.min_lateral),
        ] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(bad(
                    key,
                    format!("must be finite and >= 0 m/s^2, got {}", num(&v)),
                ));
            }
        }
        if self.manoeuvre.radius.is_empty() {
            return Err(bad("manoeuvre.radius", "needs at least one radius".into()));
        }
        for (i, r) in self.manoeuvre.radius.iter().enumerate() {
            if !(r.is_finite() && *r > 0.0) {
                return Err(bad(
                    &format!("manoeuvre.radius {}", i + 1),
                    format!("must be finite and > 0 m, got {}", num(r)),
                ));
            }
        }
        let e = &self.tower_envelope;
        for (key, [a, b]) in [
            ("tower_envelope.azimuth_deg", e.azimuth_deg),
            ("tower_envelope.elevation_deg", e.elevation_deg),
        ] {
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(bad(
                    key,
                    format!("needs finite FROM <= TO, got [{}, {}]", num(&a), num(&b)),
                ));
            }
        }
        if !(e.step_deg.is_finite() && e.step_deg > 0.0) {
            return Err(bad(
                "tower_envelope.step_deg",
                format!("must be > 0, got {}", num(&e.step_deg)),
            ));
        }
        let points = ((e.azimuth_deg[1] - e.azimuth_deg[0]) / e.step_deg + 1.0)
            * ((e.elevation_deg[1] - e.elevation_deg[0]) / e.step_deg + 1.0);
        if points > MAX_POINTS as f64 {
            return Err(bad(
                "tower_envelope.step_deg",
                format!(
                    "{} grid points, more than {MAX_POINTS}",
                    num(&points.floor())
                ),
            ));
        }
        Ok(())
    }
}

/// How a check's value must stand to its limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    /// value ≥ limit.
    AtLeast,
    /// value ≤ limit.
    AtMost,
    /// The value (a frequency) outside a band; the limit is the band's nearer edge.
    Outside,
}

impl Relation {
    /// `>=`, `<=` or `outside`.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Self::AtLeast => ">=",
            Self::AtMost => "<=",
            Self::Outside => "outside",
        }
    }
}

/// One check's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckResult {
    /// `separation`, `damping`, `band <name>`, `ride weighted_rms`, `ride lift_ratio`,
    /// `static sag`, `static tilt`.
    pub name: String,
    /// The value found (the worst over the envelope or the speed grid).
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// How the value must stand to the limit.
    pub relation: Relation,
    /// Whether it holds.
    pub pass: bool,
    /// Where the worst case is and what it means.
    pub detail: String,
}

/// Every check of a [`Limits`] on a model, in the order of the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The checks.
    pub results: Vec<CheckResult>,
    /// The largest lift ratio over the `[ride]` speeds (none without a contact that carries
    /// load): whether the ride checks are inside the linear range.
    pub ride_lift: Option<RideLift>,
}

/// The largest ratio of dynamic (r.m.s.) to static contact load over a ride's speeds, at which
/// speed and on which suspension.
#[derive(Debug, Clone, PartialEq)]
pub struct RideLift {
    /// The ratio.
    pub ratio: f64,
    /// The speed \[m/s\].
    pub speed: f64,
    /// The suspension's label.
    pub suspension: String,
}

impl RideLift {
    /// Whether the ride is inside the linear range (ratio ≤
    /// [`crate::LINEAR_LIFT_RATIO`]: contact kept within three standard deviations).
    #[must_use]
    pub fn linear_valid(&self) -> bool {
        self.ratio <= crate::LINEAR_LIFT_RATIO
    }
}

impl CheckReport {
    /// Whether every check passes.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| r.pass)
    }

    /// How many checks fail.
    #[must_use]
    pub fn failed(&self) -> usize {
        self.results.iter().filter(|r| !r.pass).count()
    }
}

/// Every check of `limits` on `platform`.
///
/// # Errors
/// [`DesignError::Limit`] for limits out of their ranges ([`Limits::validate`]);
/// [`DesignError::Equations`] for a model whose equations fail; [`DesignError::GridPoint`] or
/// [`DesignError::Analysis`] for an analysis that fails; [`DesignError::NotFiniteCheck`] for a
/// check whose value is not finite (an ill-conditioned model).
///
/// # Example
/// ```
/// use roverdyn_design::{Limits, check};
/// let report = check(&roverdyn_model::Platform::paper(), &Limits::default())?;
/// assert_eq!(report.results[0].name, "separation");
/// assert!(!report.passed()); // the paper's platform is too lightly damped for ζ ≥ 0.05
/// # Ok::<(), roverdyn_design::DesignError>(())
/// ```
pub fn check(platform: &Platform, limits: &Limits) -> Result<CheckReport, DesignError> {
    limits.validate()?;
    let system =
        LinearSystem::from_platform(platform).map_err(|e| DesignError::Equations(e.to_string()))?;
    let points = modal_points(platform, &system, &limits.tower_envelope)?;
    let at = |p: &Point| {
        if platform.tower().is_some() {
            format!(
                " at azimuth {} deg, elevation {} deg",
                p.azimuth, p.elevation
            )
        } else {
            String::new()
        }
    };
    let mut results = Vec::new();
    // Separation: the smallest relative gap of adjacent frequencies over the envelope.
    let mut worst: Option<(f64, usize, &Point)> = None;
    for p in &points {
        for j in 1..p.omega.len() {
            let gap = (p.omega[j] - p.omega[j - 1]) / p.omega[j - 1];
            if worst.is_none_or(|(g, _, _)| gap < g) {
                worst = Some((gap, j, p));
            }
        }
    }
    if let Some((gap, j, p)) = worst {
        let delta = p.omega[j] - p.omega[j - 1];
        results.push(CheckResult {
            name: "separation".into(),
            value: gap,
            limit: limits.min_separation,
            relation: Relation::AtLeast,
            pass: gap >= limits.min_separation,
            detail: format!(
                "omega_{j} = {:.4} and omega_{} = {:.4} rad/s{}: beat period 2 pi/gap = {}",
                p.omega[j - 1],
                j + 1,
                p.omega[j],
                at(p),
                // Equal frequencies (a repeated mode) have no finite beat period.
                if delta > 0.0 {
                    format!("{:.3} s", TAU / delta)
                } else {
                    "unbounded (equal frequencies)".to_string()
                }
            ),
        });
    }
    // Damping: the smallest ζ over the envelope.
    if let Some((zeta, j, p)) = points
        .iter()
        .flat_map(|p| p.zeta.iter().enumerate().map(move |(j, z)| (*z, j, p)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
    {
        results.push(CheckResult {
            name: "damping".into(),
            value: zeta,
            limit: limits.min_damping,
            relation: Relation::AtLeast,
            pass: zeta >= limits.min_damping,
            detail: format!("mode {} (ascending omega_n){}", j + 1, at(p)),
        });
    }
    // Bands: the natural frequency nearest to each band.
    for band in &limits.band {
        let centre = 0.5 * (band.from_hz + band.to_hz);
        let nearest = points
            .iter()
            .flat_map(|p| {
                p.omega
                    .iter()
                    .enumerate()
                    .map(move |(j, w)| (w / TAU, j, p))
            })
            .min_by(|a, b| (a.0 - centre).abs().total_cmp(&(b.0 - centre).abs()));
        if let Some((f, j, p)) = nearest {
            let inside = (band.from_hz..=band.to_hz).contains(&f);
            results.push(CheckResult {
                name: format!("band {}", band.name),
                value: f,
                limit: if f < centre { band.from_hz } else { band.to_hz },
                relation: Relation::Outside,
                pass: !inside,
                detail: format!(
                    "f_{} = {f:.4} Hz{} is the nearest to {} .. {} Hz{}",
                    j + 1,
                    at(p),
                    band.from_hz,
                    band.to_hz,
                    if inside { ": inside the band" } else { "" }
                ),
            });
        }
    }
    let (ride, ride_lift) = ride_checks(platform, &limits.ride)?;
    results.extend(ride);
    results.extend(static_checks(platform, &system, &limits.statics));
    results.extend(manoeuvre_checks(platform, &limits.manoeuvre)?);
    if let Some(r) = results
        .iter()
        .find(|r| !(r.value.is_finite() && r.limit.is_finite()))
    {
        return Err(DesignError::NotFiniteCheck {
            check: r.name.clone(),
            value: r.value,
        });
    }
    Ok(CheckReport { results, ride_lift })
}

/// `manoeuvre braking` and `manoeuvre lateral` when their limits are set: the acceleration at
/// which the first contact unloads ([`crate::load_transfer`]) against the least allowed.
fn manoeuvre_checks(
    platform: &Platform,
    limits: &ManoeuvreLimits,
) -> Result<Vec<CheckResult>, DesignError> {
    if limits.min_braking.is_none() && limits.min_lateral.is_none() {
        return Ok(Vec::new());
    }
    let transfer = crate::load_transfer(platform)?;
    let unloading = |u: Option<&crate::Unloading>, what: &str| {
        // Σ ∂N/∂a = 0, so a contact unloads either way unless the springs carry no transfer
        // at all (the sprung mass's centre at the pitch or roll centre: full anti-dive).
        u.cloned().ok_or_else(|| {
            DesignError::Analysis(format!(
                "no contact unloads {what} (the springs carry no load transfer), so the check has no value"
            ))
        })
    };
    let mut out = Vec::new();
    if let Some(min) = limits.min_braking {
        let u = unloading(transfer.braking.as_ref(), "braking")?;
        out.push(CheckResult {
            name: "manoeuvre braking".into(),
            value: u.limit,
            limit: min,
            relation: Relation::AtLeast,
            pass: u.limit >= min,
            detail: format!("suspension {} unloads first", u.suspension),
        });
    }
    if let Some(min) = limits.min_lateral {
        let right = unloading(transfer.turning_right.as_ref(), "turning right")?;
        let left = unloading(transfer.turning_left.as_ref(), "turning left")?;
        let (u, side) = if right.limit <= left.limit {
            (right, "right")
        } else {
            (left, "left")
        };
        out.push(CheckResult {
            name: "manoeuvre lateral".into(),
            value: u.limit,
            limit: min,
            relation: Relation::AtLeast,
            pass: u.limit >= min,
            detail: format!("turning {side}: suspension {} unloads first", u.suspension),
        });
    }
    Ok(out)
}

/// The undamped frequencies and damping ratios at every point of the tower's envelope, or of
/// the model as it is without a tower.
fn modal_points(
    platform: &Platform,
    system: &LinearSystem,
    envelope: &Envelope,
) -> Result<Vec<Point>, DesignError> {
    let Some(turning) = TurningTower::new(platform) else {
        let a = ModalAnalysis::of(system, &ModalOptions::default())
            .map_err(|e| DesignError::Analysis(e.to_string()))?;
        return Ok(vec![Point {
            azimuth: 0.0,
            elevation: 0.0,
            omega: a.undamped.iter().map(|m| m.omega).collect(),
            zeta: damping_ratios(&a),
        }]);
    };
    map(&turning, system, &envelope.angles())
}

/// The ride at one speed of the grid: the total weighted r.m.s., the comfort point's body, and
/// the largest lift ratio with its suspension.
struct SpeedRide {
    total: f64,
    body: String,
    lift: Option<(f64, String)>,
}

pub(crate) fn ride_checks(
    platform: &Platform,
    ride: &RideLimits,
) -> Result<(Vec<CheckResult>, Option<RideLift>), DesignError> {
    let [lo, hi] = ride.speed;
    let speeds: Vec<f64> = (0..ride.points)
        .map(|k| {
            if ride.points == 1 {
                lo
            } else {
                lo + (hi - lo) * k as f64 / (ride.points - 1) as f64
            }
        })
        .collect();
    // Each speed's ride, the speeds shared among the cores.
    let per_speed = |&speed: &f64| -> Result<SpeedRide, DesignError> {
        let ride = comfort(
            platform,
            &ComfortRequest {
                class: ride.class.clone(),
                speed,
                correlation: ride.correlation,
                point: None,
                body: None,
                frequencies: roverdyn_comfort::DEFAULT_FREQUENCIES,
            },
        )?;
        Ok(SpeedRide {
            total: ride.weighted_rms()[3],
            lift: ride
                .largest_lift_ratio()
                .map(|(ratio, label)| (ratio, label.to_string())),
            body: ride.body,
        })
    };
    let results = crate::parallel::map_in_order(&speeds, per_speed, || {
        DesignError::Analysis("a ride thread failed".into())
    })?;
    let mut weighted: Option<(f64, f64, String)> = None;
    let mut lift: Option<(f64, f64, String)> = None;
    for (&speed, r) in speeds.iter().zip(results) {
        if weighted.as_ref().is_none_or(|(v, _, _)| r.total > *v) {
            weighted = Some((r.total, speed, r.body));
        }
        if let Some((ratio, label)) = r.lift {
            if lift.as_ref().is_none_or(|(v, _, _)| ratio > *v) {
                lift = Some((ratio, speed, label));
            }
        }
    }
    let worst_weighted = weighted.as_ref().map(|(_, speed, _)| *speed);
    let worst_lift = lift.as_ref().map(|(_, speed, _)| *speed);
    let mut out = Vec::new();
    if let Some((value, speed, body)) = weighted {
        out.push(CheckResult {
            name: "ride weighted_rms".into(),
            value,
            limit: ride.max_weighted_rms,
            relation: Relation::AtMost,
            pass: value <= ride.max_weighted_rms,
            detail: format!(
                "worst at {speed} m/s on class {} ({} speeds {lo}..{hi} m/s), at the {body}'s comfort point: {}",
                ride.class.trim().to_ascii_uppercase(),
                speeds.len(),
                comfort_label(value)
            ),
        });
    }
    let ride_lift = lift.as_ref().map(|(ratio, speed, label)| RideLift {
        ratio: *ratio,
        speed: *speed,
        suspension: label.clone(),
    });
    if let Some((value, speed, label)) = lift {
        out.push(CheckResult {
            name: "ride lift_ratio".into(),
            value,
            limit: ride.max_lift_ratio,
            relation: Relation::AtMost,
            pass: value <= ride.max_lift_ratio,
            detail: format!(
                "suspension {label} at {speed} m/s (dynamic r.m.s. / static contact load)"
            ),
        });
    }
    if ride.time_domain {
        out.extend(time_domain_checks(
            platform,
            ride,
            worst_weighted,
            worst_lift,
        )?);
    }
    Ok((out, ride_lift))
}

/// The time-domain ride's checks ([`crate::time_ride`]): at the speed of the largest lift
/// ratio (or, without one, of the worst weighted r.m.s.) the fraction of time any wheel is in
/// the air against `max_airborne`, and at the speed of the worst weighted r.m.s. the weighted
/// r.m.s. of the run against `max_weighted_rms` (one run when the speeds are the same).
fn time_domain_checks(
    platform: &Platform,
    ride: &RideLimits,
    worst_weighted: Option<f64>,
    worst_lift: Option<f64>,
) -> Result<Vec<CheckResult>, DesignError> {
    let Some(weighted_speed) = worst_weighted.or(worst_lift) else {
        return Ok(Vec::new());
    };
    let lift_speed = worst_lift.unwrap_or(weighted_speed);
    let run = |speed: f64| {
        crate::time_ride(
            platform,
            &ride.class,
            ride.correlation,
            speed,
            ride.duration,
        )
    };
    let at_lift = run(lift_speed)?;
    let at_weighted = if lift_speed.to_bits() == weighted_speed.to_bits() {
        at_lift.clone()
    } else {
        run(weighted_speed)?
    };
    let class = ride.class.trim().to_ascii_uppercase();
    let mut flying: Vec<&(String, f64)> =
        at_lift.per_wheel.iter().filter(|(_, f)| *f > 0.0).collect();
    flying.sort_by(|a, b| b.1.total_cmp(&a.1));
    let wheels = if flying.is_empty() {
        "every wheel kept the road".to_string()
    } else {
        flying
            .iter()
            .map(|(label, f)| format!("{label} {:.1} %", f * 100.0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let total = at_weighted.weighted_rms[3];
    Ok(vec![
        CheckResult {
            name: "ride airborne (time domain)".into(),
            value: at_lift.airborne,
            limit: ride.max_airborne,
            relation: Relation::AtMost,
            pass: at_lift.airborne <= ride.max_airborne,
            detail: format!(
                "at {lift_speed} m/s on class {class} with unilateral contact, {} s after a {} s lead: in the air {wheels}",
                at_lift.duration,
                crate::TIME_RIDE_LEAD
            ),
        },
        CheckResult {
            name: "ride weighted_rms (time domain)".into(),
            value: total,
            limit: ride.max_weighted_rms,
            relation: Relation::AtMost,
            pass: total <= ride.max_weighted_rms,
            detail: format!(
                "at {weighted_speed} m/s on class {class} with unilateral contact, at the {}'s comfort point: {}",
                at_weighted.body,
                comfort_label(total)
            ),
        },
    ])
}

fn static_checks(
    platform: &Platform,
    system: &LinearSystem,
    limits: &StaticLimits,
) -> Vec<CheckResult> {
    let q = system.static_equilibrium();
    let layout = Layout::of(platform);
    let mut tilts = vec![("platform pitch", q[1]), ("platform roll", q[2])];
    if let Some(f) = layout.tower_frame() {
        tilts.extend([("tower pitch", q[f.pitch]), ("tower roll", q[f.roll])]);
    }
    let (which, tilt) = tilts
        .into_iter()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or(("platform pitch", 0.0));
    let tilt_deg = tilt.abs().to_degrees();
    vec![
        CheckResult {
            name: "static sag".into(),
            value: q[0].abs(),
            limit: limits.max_sag,
            relation: Relation::AtMost,
            pass: q[0].abs() <= limits.max_sag,
            detail: format!("y_st = {:.6} m", q[0]),
        },
        CheckResult {
            name: "static tilt".into(),
            value: tilt_deg,
            limit: limits.max_tilt_deg,
            relation: Relation::AtMost,
            pass: tilt_deg <= limits.max_tilt_deg,
            detail: format!(
                "{which} {:.4} deg (the largest of the platform's and the tower's)",
                tilt.to_degrees()
            ),
        },
    ]
}
