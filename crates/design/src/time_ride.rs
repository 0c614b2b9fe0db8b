//! The ride on an ISO 8608 road in the time domain with unilateral contact ([`time_ride`]):
//! what the frequency domain cannot say once a wheel leaves the road — the fraction of time
//! any wheel is in the air, and the ISO 2631-1 weighted r.m.s. at the comfort point from the
//! run itself (the digital Wk and Wd filters of `simulate --weighted`).
//!
//! The run starts on the road: at the static equilibrium under the road's heights at t = 0
//! (K q₀ = B_u u(0), at rest), and its first [`TIME_RIDE_LEAD`] seconds are left out of the
//! statistics (the start's transient dies out, the filters settle); every wheel is unilateral;
//! dopri5 at its default tolerances with 1 ms output, every event located.

use roverdyn_excitation::{Iso8608, MovingRoad, RoadInput};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_model::{Contact, Platform};
use roverdyn_response::{Contacts, Method, SimulationOptions, simulate_blocks};

use crate::comfort::{body_frame, default_body};
use crate::error::DesignError;

/// The seconds at the start of a time-domain ride left out of its statistics.
pub const TIME_RIDE_LEAD: f64 = 5.0;

/// Output interval of a time-domain ride \[s\].
const TIME_RIDE_DT: f64 = 1e-3;

/// A time-domain ride (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeRide {
    /// Speed \[m/s\].
    pub speed: f64,
    /// The time the statistics cover \[s\] (after the lead).
    pub duration: f64,
    /// The fraction of that time any wheel is in the air.
    pub airborne: f64,
    /// Per road element (its suspension's label), the fraction of that time it is in the air.
    pub per_wheel: Vec<(String, f64)>,
    /// Weighted r.m.s. at the comfort point (Wk vertical, Wd longitudinal, Wd lateral) and
    /// the total √Σ a_w² \[m/s²\].
    pub weighted_rms: [f64; 4],
    /// The comfort point's body.
    pub body: String,
}

/// The time-domain ride of `platform` (every road element made unilateral) on an ISO 8608
/// road of `class` (its tracks correlated by `correlation`, seed 1) at `speed` for
/// `duration` seconds after the lead, at the default comfort point (the centre of mass of the
/// tower, or of the platform without one).
///
/// # Errors
/// [`DesignError::Request`] naming `class`, `speed` or `duration`; the model's or the run's
/// error as [`DesignError::Analysis`].
pub fn time_ride(
    platform: &Platform,
    class: &str,
    correlation: f64,
    speed: f64,
    duration: f64,
) -> Result<TimeRide, DesignError> {
    let bad = |what: &'static str, reason: String| DesignError::Request { what, reason };
    if !(speed.is_finite() && speed > 0.0) {
        return Err(bad(
            "speed",
            format!("must be finite and > 0 m/s, got {speed}"),
        ));
    }
    if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
        return Err(bad(
            "duration",
            format!("must be in (0, 3600] s, got {duration}"),
        ));
    }
    let analysis = |e: String| DesignError::Analysis(e);
    let platform = platform
        .clone()
        .with_contact_everywhere(Contact::Unilateral);
    let layout = Layout::of(&platform);
    let system = LinearSystem::from_platform(&platform).map_err(|e| analysis(e.to_string()))?;
    let contacts = Contacts::of(&layout, system.static_equilibrium().as_slice())
        .map_err(|e| analysis(e.to_string()))?;
    let mut iso = Iso8608::class(class, 1).map_err(|e| bad("class", e.to_string()))?;
    iso.correlation = correlation;
    let (left, right) = iso
        .spectral_tracks()
        .map_err(|e| bad("class", e.to_string()))?;
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let road = MovingRoad::new(points, speed, Box::new(left), Box::new(right))
        .map_err(|e| bad("speed", e.to_string()))?;
    // On the road at t = 0: K q₀ = B_u u(0).
    let n = road.suspensions();
    let (mut u, mut u_dot) = (vec![0.0; n], vec![0.0; n]);
    road.inputs(0.0, &mut u, &mut u_dot);
    let load = system.road_displacement_input() * nalgebra::DVector::from_column_slice(&u);
    let initial = system
        .stiffness()
        .clone()
        .cholesky()
        .map(|k| k.solve(&load))
        .ok_or_else(|| analysis("the stiffness matrix does not factor".into()))?;
    let lead = TIME_RIDE_LEAD;
    let total = lead + duration;
    let steps = (total / TIME_RIDE_DT).round();
    let options = SimulationOptions {
        duration: steps * TIME_RIDE_DT,
        dt: TIME_RIDE_DT,
        method: Method::Dopri5,
        initial: initial.iter().copied().collect(),
        contacts: Some(contacts.clone()),
        ..SimulationOptions::default()
    };
    let name = default_body(&platform);
    let (frame, position) = body_frame(&platform, &layout, name)?;
    let rate = 1.0 / TIME_RIDE_DT;
    let mut filters = [
        roverdyn_comfort::WK.digital(rate),
        roverdyn_comfort::WD.digital(rate),
        roverdyn_comfort::WD.digital(rate),
    ];
    let wheels: Vec<_> = contacts
        .elements()
        .iter()
        .filter(|e| e.unilateral)
        .collect();
    let mut squares = [0.0; 3];
    let (mut counted, mut any_airborne) = (0usize, 0usize);
    let mut airborne = vec![0usize; wheels.len()];
    let mut first_block = true;
    let mut each = |r: &roverdyn_response::Response| {
        // Every block after the first repeats the last sample of the one before.
        let from = usize::from(!first_block);
        first_block = false;
        for k in from..r.len() {
            let a = frame.point_velocity(r.q_ddot(k), position);
            let weighted = [a[1], a[0], a[2]]
                .iter()
                .zip(filters.iter_mut())
                .map(|(v, f)| f.step(*v))
                .collect::<Vec<f64>>();
            if r.t[k] < lead - 0.5 * TIME_RIDE_DT {
                continue;
            }
            counted += 1;
            for (s, w) in squares.iter_mut().zip(&weighted) {
                *s += w * w;
            }
            let mut any = false;
            for (count, e) in airborne.iter_mut().zip(&wheels) {
                if !e.in_contact(e.deflection(r.q(k), r.u(k))) {
                    *count += 1;
                    any = true;
                }
            }
            any_airborne += usize::from(any);
        }
        Ok(())
    };
    simulate_blocks(&system, &road, &options, 4096, &mut each)
        .map_err(|e| analysis(format!("the time-domain ride at {speed} m/s: {e}")))?;
    let samples = counted.max(1) as f64;
    let [v, x, y] = squares.map(|s| (s / samples).sqrt());
    Ok(TimeRide {
        speed,
        duration,
        airborne: any_airborne as f64 / samples,
        per_wheel: wheels
            .iter()
            .zip(&airborne)
            .map(|(e, c)| (e.label.clone(), *c as f64 / samples))
            .collect(),
        weighted_rms: [v, x, y, (v * v + x * x + y * y).sqrt()],
        body: name.to_string(),
    })
}
