//! How hard the platform may brake, accelerate and turn before a wheel unloads, and how fast it
//! may drive on a road before a ride check fails: quasi-static load transfer and a speed scan
//! (docs/conventions.md, "Fundamental motion").
//!
//! A constant frame acceleration (a_x, a_z) loads the model with `Q = a_x Q_x + a_z Q_z`
//! (`roverdyn_lagrange::manoeuvre_loads`); its quasi-static response is `q = K⁻¹ Q`, and each
//! road contact's load (the suspension's spring straight on the road, or its tire under a
//! wheel; compression positive) `N = −k (δ_st + δ)` is linear in the accelerations:
//! `N = N_st + a_x ∂N/∂a_x + a_z ∂N/∂a_z`. The first contact whose N reaches zero sets the
//! limit. With a pitch or roll centre above the road the linkages carry the share m_s a h_p
//! (m_s a h_r) of the transfer directly, outside the springs: those contact loads are the
//! springs' alone.

use nalgebra::DVector;
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;

use crate::DesignError;
use crate::check::{RideLimits, ride_checks};

/// One road contact's load and its transfer per unit frame acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactLoad {
    /// The suspension's label.
    pub suspension: String,
    /// The static contact load N_st \[N\] (compression positive).
    pub static_load: f64,
    /// ∂N/∂a_x \[N per m/s²\] (a_x forward: braking is a_x < 0).
    pub per_a_x: f64,
    /// ∂N/∂a_z \[N per m/s²\] (a_z towards +z: a right turn).
    pub per_a_z: f64,
}

/// The acceleration magnitude at which the first contact unloads, and which one.
#[derive(Debug, Clone, PartialEq)]
pub struct Unloading {
    /// |a| \[m/s²\] at which its load reaches zero.
    pub limit: f64,
    /// The suspension whose contact unloads first.
    pub suspension: String,
}

/// The quasi-static load transfer of a platform: per contact, and the four limits (`None`
/// where no contact ever unloads in that direction).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadTransfer {
    /// Every road contact, in the suspensions' order.
    pub loads: Vec<ContactLoad>,
    /// Deceleration (a_x < 0).
    pub braking: Option<Unloading>,
    /// Forward acceleration (a_x > 0).
    pub accelerating: Option<Unloading>,
    /// A right turn (a_z > 0).
    pub turning_right: Option<Unloading>,
    /// A left turn (a_z < 0).
    pub turning_left: Option<Unloading>,
}

impl LoadTransfer {
    /// The speed √(a R) \[m/s\] of a steady turn of radius `radius` \[m\] at the smaller of the
    /// left and right lateral limits; `None` when neither turn ever unloads a contact.
    #[must_use]
    pub fn turn_speed(&self, radius: f64) -> Option<f64> {
        let limits = [&self.turning_right, &self.turning_left];
        let limit = limits
            .into_iter()
            .flatten()
            .map(|u| u.limit)
            .min_by(f64::total_cmp)?;
        // √a √R, not √(a R): a radius of 1e308 m has a finite speed.
        Some(limit.sqrt() * radius.sqrt())
    }
}

/// The load transfer of `platform` (module docs). A slope within [`ZERO_TRANSFER`] of the
/// sprung mass is zero (no contact unloads that way: `None`).
///
/// # Errors
/// [`DesignError::Request`] naming `ground_height` when the model has none; the model's
/// equations' errors ([`DesignError::Equations`]), a stiffness matrix without a Cholesky
/// factor, a suspension without a road element, a contact that pulls at rest, or a transfer
/// that overflows ([`DesignError::Analysis`]).
pub fn load_transfer(platform: &Platform) -> Result<LoadTransfer, DesignError> {
    let layout = Layout::of(platform);
    let loads = roverdyn_lagrange::manoeuvre_loads(platform, &layout).ok_or_else(|| {
        DesignError::Request {
            what: "ground_height",
            reason: "the model has no [body] ground_height (the height of S above the road), \
                     at which a manoeuvre's loads act"
                .into(),
        }
    })?;
    let system =
        LinearSystem::from_platform(platform).map_err(|e| DesignError::Equations(e.to_string()))?;
    let factor = system.stiffness().clone().cholesky().ok_or_else(|| {
        DesignError::Analysis("the stiffness matrix has no Cholesky factor".into())
    })?;
    let deflections = |q: &DVector<f64>| layout.deflections(q.as_slice());
    let at_rest = deflections(&system.static_equilibrium());
    let along_x = deflections(&factor.solve(&loads.per_a_x));
    let along_z = deflections(&factor.solve(&loads.per_a_z));
    let elements = layout.elements();
    let mut contacts = Vec::with_capacity(platform.suspensions().len());
    for i in 0..platform.suspensions().len() {
        let label = platform.suspension_label(i);
        let e = elements
            .iter()
            .position(|e| e.road_input() == Some(i))
            .ok_or_else(|| {
                DesignError::Analysis(format!("suspension {label} has no element on the road"))
            })?;
        let k = elements[e].stiffness;
        let contact = ContactLoad {
            suspension: label,
            static_load: -k * at_rest[e],
            per_a_x: -k * along_x[e],
            per_a_z: -k * along_z[e],
        };
        // A NaN slope would read as "never unloads": an answer, and a wrong one.
        if ![contact.static_load, contact.per_a_x, contact.per_a_z]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(DesignError::Analysis(format!(
                "the load transfer overflows double precision (ground_height = {} m): suspension {}'s contact load is static {}, per a_x {}, per a_z {}",
                roverdyn_num::num(&loads_height(platform)),
                contact.suspension,
                contact.static_load,
                contact.per_a_x,
                contact.per_a_z
            )));
        }
        // A contact that pulls at rest (S outside the contacts' support) has no unloading
        // limit to report: the model stands only because the linear element pulls.
        if contact.static_load < 0.0 {
            return Err(DesignError::Analysis(format!(
                "suspension {}'s contact pulls at rest (static load {} N): the centre of mass is outside the contacts' support, so no manoeuvre limit means anything",
                contact.suspension,
                roverdyn_num::num(&contact.static_load)
            )));
        }
        contacts.push(contact);
    }
    // A transfer within rounding of zero (the sprung mass's centre at the pitch or roll
    // centre's height: full anti-dive) is zero: its quotient would be a limit of 1e17 m/s².
    let scale = ZERO_TRANSFER * loads.sprung_mass;
    for c in &mut contacts {
        for slope in [&mut c.per_a_x, &mut c.per_a_z] {
            if slope.abs() <= scale {
                *slope = 0.0;
            }
        }
    }
    // The first contact whose load N_st + a ∂N/∂a reaches zero as |a| grows in the direction
    // `sign`: a contact unloads in that direction where sign·∂N/∂a < 0.
    let first = |slope: fn(&ContactLoad) -> f64, sign: f64| {
        contacts
            .iter()
            .filter(|c| sign * slope(c) < 0.0)
            .map(|c| Unloading {
                limit: (c.static_load / (-sign * slope(c))).max(0.0),
                suspension: c.suspension.clone(),
            })
            .min_by(|a, b| a.limit.total_cmp(&b.limit))
    };
    let transfer = LoadTransfer {
        braking: first(|c| c.per_a_x, -1.0),
        accelerating: first(|c| c.per_a_x, 1.0),
        turning_right: first(|c| c.per_a_z, 1.0),
        turning_left: first(|c| c.per_a_z, -1.0),
        loads: contacts,
    };
    Ok(transfer)
}

/// A slope ∂N/∂a within this fraction of the sprung mass \[N per m/s² per kg\] is rounding:
/// the transfer is m_s times a height ratio, computed to about 1e-15 of it.
pub const ZERO_TRANSFER: f64 = 1e-9;

/// The model's `ground_height` \[m\] (NaN without one), for messages.
fn loads_height(platform: &Platform) -> f64 {
    platform.body().heights().map_or(f64::NAN, |h| h.ground())
}

/// The speeds [`ride_speed_limit`] scans: 0.1 m/s steps up to this, then a bisection.
pub const RIDE_SCAN_MAX: f64 = 20.0;

/// The speed below which every ride check passes, and the check that fails above it.
#[derive(Debug, Clone, PartialEq)]
pub struct RideSpeedLimit {
    /// The last passing speed \[m/s\] (to 1 mm/s; 0 when the ride fails at 0.1 m/s already,
    /// [`RIDE_SCAN_MAX`] when it never fails).
    pub speed: f64,
    /// The name of the check that fails above it (`check`'s name), `None` when none does.
    pub check: Option<String>,
}

/// The ride speed limit on `ride`'s road class (its limits; its speed grid is not used): the
/// ride checks at 0.1, 0.2, … m/s up to [`RIDE_SCAN_MAX`], then a bisection between the last
/// passing and the first failing speed to 1 mm/s.
///
/// # Errors
/// The ride's errors ([`crate::comfort`]).
pub fn ride_speed_limit(
    platform: &Platform,
    ride: &RideLimits,
) -> Result<RideSpeedLimit, DesignError> {
    // The name of the first failing ride check at `speed`, if any.
    let failing = |speed: f64| -> Result<Option<String>, DesignError> {
        // (In the frequency domain: the time-domain ride is the check's, not the scan's.)
        let at = RideLimits {
            speed: [speed, speed],
            points: 1,
            time_domain: false,
            ..ride.clone()
        };
        let (results, _) = ride_checks(platform, &at)?;
        if let Some(r) = results.iter().find(|r| !r.value.is_finite()) {
            return Err(DesignError::NotFiniteCheck {
                check: r.name.clone(),
                value: r.value,
            });
        }
        Ok(results.into_iter().find(|r| !r.pass).map(|r| r.name))
    };
    let steps = (RIDE_SCAN_MAX / 0.1).round() as u32;
    let mut passing = 0.0;
    for k in 1..=steps {
        let speed = f64::from(k) * 0.1;
        let Some(mut check) = failing(speed)? else {
            passing = speed;
            continue;
        };
        if k == 1 {
            // The ride fails at the first speed: no speed passes.
            return Ok(RideSpeedLimit {
                speed: 0.0,
                check: Some(check),
            });
        }
        // Bisect (passing, speed] to 1 mm/s; the check named is the one failing at the
        // lowest failing speed found.
        let (mut lo, mut hi) = (passing, speed);
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            match failing(mid)? {
                Some(name) => {
                    hi = mid;
                    check = name;
                }
                None => lo = mid,
            }
        }
        return Ok(RideSpeedLimit {
            speed: lo,
            check: Some(check),
        });
    }
    Ok(RideSpeedLimit {
        speed: RIDE_SCAN_MAX,
        check: None,
    })
}
