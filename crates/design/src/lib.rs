//! # roverdyn-design
//!
//! The designer's algorithms over typed models: they take a validated
//! [`roverdyn_model::Platform`] and its typed parameters ([`roverdyn_model::Param`]) and return
//! typed values — no file formats, no flag names (those are `roverdyn-scenario`'s and the
//! CLI's). Today:
//!
//! - [`sensitivity`]: ∂ω_j/∂p, ∂ζ_j/∂p, ∂s_j/∂p for every parameter of a model, from the
//!   derivative matrices ∂M, ∂C, ∂K ([`derivatives`]: closed forms from the model's structure,
//!   central differences through `Platform::with` elsewhere);
//! - [`map`]: analyses I and II over a grid of the tower's azimuth and elevation;
//! - [`comfort`]: the ride on an ISO 8608 random road at a point of any rigid body, ISO 2631-1
//!   weighted, with the suspensions' lift ratios;
//! - [`check`]: design [`Limits`] (frequency separation, damping, bands, the ride over a speed
//!   grid, static sag and tilt) with a verdict ([`CheckReport::passed`]);
//! - [`tune`]: free parameter groups changed, least, until `check` passes (Nelder–Mead);
//! - [`load_transfer`] and [`ride_speed_limit`]: how hard the platform may brake, accelerate
//!   and turn before a contact unloads (quasi-static), and how fast it may drive before a ride
//!   check fails;
//! - [`state_space`]: A, B, C, D with named states, road inputs and the accelerations of a
//!   point as outputs;
//! - [`sweep`]: a design space over typed parameters (grid, Latin hypercube, Sobol) and the
//!   natural frequencies and damping ratios of its variants as typed rows, by fast routes from
//!   the exact derivative matrices (the undamped basis reused while M and K repeat) beside the
//!   rebuilt reference route. A public module, unlike the others: its names (`Design`, `Vary`,
//!   `Variant`, `MAX_VARIANTS`) read as the sweep's only under its path.
//!
//! Units are SI (angles of a map in degrees, as the model file writes them); frame and signs
//! as docs/conventions.md.
//!
//! ```
//! use roverdyn_model::{Param, Platform};
//! let paper = Platform::paper();
//! let stiffer = paper.with(&"suspension.1.stiffness".parse::<Param>()?, 45_000.0)?;
//! let before = roverdyn_design::sensitivity(&paper)?;
//! let after = roverdyn_design::sensitivity(&stiffer)?;
//! assert_eq!(before.parameters, after.parameters);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod check;
mod comfort;
mod error;
mod limits;
mod map;
mod parallel;
mod sensitivity;
mod state_space;
pub mod sweep;
mod time_ride;
mod tune;

pub use check::{
    Band, CheckReport, CheckResult, Envelope, Limits, ManoeuvreLimits, Relation, RideLift,
    RideLimits, StaticLimits, check,
};
pub use comfort::{Comfort, ComfortRequest, LINEAR_LIFT_RATIO, body_frame, comfort, default_body};
pub use error::DesignError;
pub use limits::{
    ContactLoad, LoadTransfer, RIDE_SCAN_MAX, RideSpeedLimit, Unloading, ZERO_TRANSFER,
    load_transfer, ride_speed_limit,
};
pub use map::{MAX_POINTS, Point, analyse, damping_ratios, frequencies, map, ratios_of};
pub use sensitivity::{
    Sensitivity, closed_form_derivatives, derivatives, matrix_derivatives, sensitivity,
};
pub use state_space::{StateSpace, state_space};
pub use time_ride::{TIME_RIDE_LEAD, TimeRide, time_ride};
pub use tune::{FreeGroup, TuneOptions, Tuned, TunedGroup, tune, tune_with};
