//! The ride of a model on an ISO 8608 random road at one speed, at a point of one of its rigid
//! bodies: response spectra (`roverdyn_comfort::ride`), the point's unweighted and ISO 2631-1
//! weighted r.m.s. accelerations and the suspensions' lift ratios.

use roverdyn_comfort::{Point, RandomRoad, Ride, WD, WK};
use roverdyn_excitation::Iso8608;
use roverdyn_kinematics::{BodyFrame, Layout};
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;

use crate::DesignError;

/// What to compute: the road class and speed, the tracks' correlation, the point.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortRequest {
    /// ISO 8608 class letter (A to H).
    pub class: String,
    /// Speed \[m/s\], > 0.
    pub speed: f64,
    /// Correlation ρ of the two tracks, in \[0, 1\].
    pub correlation: f64,
    /// The point \[m, platform axes from S\]; `None`: the body's centre of mass.
    pub point: Option<[f64; 3]>,
    /// Its body (`platform`, `tower` or a payload's name); `None`: the tower with a tower,
    /// else the platform.
    pub body: Option<String>,
    /// Frequencies of the log grid, at least: refined around every damped mode it does not
    /// resolve (`roverdyn_comfort::resolving_grid`), so every result is within 1 % of the
    /// converged one.
    pub frequencies: usize,
}

/// The default body of a point: the tower when there is one, else the platform.
#[must_use]
pub fn default_body(platform: &Platform) -> &'static str {
    if platform.tower().is_some() {
        "tower"
    } else {
        "platform"
    }
}

/// The frame of the rigid body `name` and its centre of mass \[m from S\] (the default point on
/// it).
///
/// # Errors
/// [`DesignError::NoSuchBody`] for a name that is no rigid body of the model.
pub fn body_frame(
    platform: &Platform,
    layout: &Layout,
    name: &str,
) -> Result<(BodyFrame, [f64; 3]), DesignError> {
    match (layout.frame_of(name), platform.centre_of_mass_of(name)) {
        (Some(frame), Some(centre)) => Ok((frame, centre)),
        _ => {
            let known: Vec<&str> = layout
                .bodies()
                .iter()
                .filter(|b| b.frame().is_some())
                .map(|b| b.name.as_str())
                .collect();
            Err(DesignError::NoSuchBody {
                name: name.to_string(),
                known: known.join(", "),
            })
        }
    }
}

/// The ride at a point: the request's body and point as used, the coordinates' names and the
/// spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct Comfort {
    /// The body the point rides on.
    pub body: String,
    /// The point \[m\].
    pub point: [f64; 3],
    /// Coordinate names.
    pub names: Vec<String>,
    /// The spectra.
    pub ride: Ride,
}

/// The largest lift ratio (r.m.s. of the dynamic contact load over the static one) at which a
/// ride stays inside the linear model's range: above 1/3 a Gaussian contact load reaches zero
/// beyond three standard deviations, so the wheel leaves the road, and the bilateral model —
/// a road that pulls the robot down as readily as it pushes — no longer describes it.
pub const LINEAR_LIFT_RATIO: f64 = 1.0 / 3.0;

impl Comfort {
    /// Whether every contact's lift ratio is at most [`LINEAR_LIFT_RATIO`] (the ride's numbers
    /// then describe a robot that keeps its wheels on the road).
    #[must_use]
    pub fn linear_valid(&self) -> bool {
        self.largest_lift_ratio()
            .is_none_or(|(ratio, _)| ratio <= LINEAR_LIFT_RATIO)
    }

    /// Unweighted r.m.s. of the point's acceleration: vertical, longitudinal, lateral \[m/s²\].
    #[must_use]
    pub fn acceleration_rms(&self) -> [f64; 3] {
        let r = &self.ride;
        [0, 1, 2].map(|a| r.rms(&r.point[a]))
    }

    /// Weighted r.m.s. (Wk vertical, Wd horizontal) and the total √Σ a_w² (k = 1) \[m/s²\].
    #[must_use]
    pub fn weighted_rms(&self) -> [f64; 4] {
        let r = &self.ride;
        let v = r.weighted_rms(&r.point[0], &WK);
        let x = r.weighted_rms(&r.point[1], &WD);
        let y = r.weighted_rms(&r.point[2], &WD);
        [v, x, y, (v * v + x * x + y * y).sqrt()]
    }

    /// The largest ratio of dynamic (r.m.s.) to static contact load over the suspensions with
    /// a static load, and that suspension's label: the wheel-lift risk.
    #[must_use]
    pub fn largest_lift_ratio(&self) -> Option<(f64, &str)> {
        let r = &self.ride;
        r.suspensions
            .iter()
            .filter(|s| s.static_load > 0.0)
            .map(|s| (r.rms(&s.load) / s.static_load, s.label.as_str()))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Every number a report of it prints.
    pub fn numbers(&self) -> impl Iterator<Item = f64> + '_ {
        let r = &self.ride;
        self.acceleration_rms()
            .into_iter()
            .chain(self.weighted_rms())
            .chain(r.coordinates.iter().map(|c| r.rms(c)))
            .chain(r.coordinates.iter().map(|c| r.rms_derivative(c, 2)))
            .chain(
                r.suspensions
                    .iter()
                    .flat_map(|s| [r.rms(&s.travel), r.rms(&s.load), s.static_load]),
            )
            .chain(r.point[0].iter().copied())
    }
}

/// The ride of `platform` for `request`.
///
/// # Errors
/// [`DesignError::Request`] for a bad class, speed, correlation or point,
/// [`DesignError::NoSuchBody`], [`DesignError::Analysis`] when the equations or the spectra
/// fail or a result is not finite.
///
/// # Example
/// ```
/// use roverdyn_design::{ComfortRequest, comfort};
/// let request = ComfortRequest {
///     class: "C".into(), speed: 2.0, correlation: 0.0, point: None, body: None,
///     frequencies: roverdyn_comfort::DEFAULT_FREQUENCIES,
/// };
/// let ride = comfort(&roverdyn_model::Platform::paper(), &request)?;
/// assert!(ride.weighted_rms()[3] > 0.0);
/// # Ok::<(), roverdyn_design::DesignError>(())
/// ```
pub fn comfort(platform: &Platform, request: &ComfortRequest) -> Result<Comfort, DesignError> {
    let bad = |what, reason: String| DesignError::Request { what, reason };
    let mut iso = Iso8608::class(&request.class, 1).map_err(|e| bad("class", e.to_string()))?;
    if !(request.speed.is_finite() && request.speed > 0.0) {
        return Err(bad(
            "speed",
            format!("must be > 0 m/s, got {}", request.speed),
        ));
    }
    if !(0.0..=1.0).contains(&request.correlation) {
        return Err(bad(
            "correlation",
            format!("must be in [0, 1], got {}", request.correlation),
        ));
    }
    if let Some(v) = request.point.iter().flatten().find(|v| !v.is_finite()) {
        return Err(bad(
            "point",
            format!("must be finite, got {}", roverdyn_num::num(v)),
        ));
    }
    iso.correlation = request.correlation;
    let layout = Layout::of(platform);
    let body = request
        .body
        .clone()
        .unwrap_or_else(|| default_body(platform).to_string());
    let (frame, centre) = body_frame(platform, &layout, &body)?;
    let point = request.point.unwrap_or(centre);
    let system =
        LinearSystem::from_platform(platform).map_err(|e| DesignError::Equations(e.to_string()))?;
    let road = RandomRoad {
        iso,
        speed: request.speed,
    };
    // The grid must resolve every lightly damped mode: the requested log grid, refined around
    // each peak it does not resolve (its damped frequency, ζ = −Re s/|s|).
    let options = roverdyn_modal::ModalOptions {
        route: roverdyn_modal::Route::Newton,
        ..roverdyn_modal::ModalOptions::default()
    };
    let spectrum = roverdyn_modal::Spectrum::of(&system, &options)
        .map_err(|e| DesignError::Analysis(e.to_string()))?;
    let peaks: Vec<(f64, f64)> = spectrum
        .eigenvalues
        .iter()
        .filter(|s| s.im > 0.0)
        .map(|s| (s.im / (2.0 * std::f64::consts::PI), -s.re / s.norm()))
        .collect();
    let grid = roverdyn_comfort::resolving_grid(road.band_hz(), request.frequencies, &peaks)
        .map_err(|e| bad("frequencies", e.to_string()))?;
    let ride = roverdyn_comfort::ride_on(
        &system,
        &layout,
        platform,
        &road,
        &Point {
            frame,
            position: point,
        },
        grid,
    )
    .map_err(|e| DesignError::Analysis(e.to_string()))?;
    let comfort = Comfort {
        body,
        point,
        names: layout.names().into_iter().map(String::from).collect(),
        ride,
    };
    if let Some(v) = comfort.numbers().find(|v| !v.is_finite()) {
        return Err(DesignError::Analysis(format!(
            "a result is not finite ({v}); the model is too ill-conditioned"
        )));
    }
    Ok(comfort)
}
