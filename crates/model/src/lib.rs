//! # roverdyn-model
//!
//! The physical model of a wheeled land-robot platform (Dziopa, Zuska, Więckowski, §3 and
//! §7.1): a rigid [`Body`] of mass m with roll inertia I_x and pitch inertia I_z, carried by
//! N ≥ 3 vertical Kelvin–Voigt [`Suspension`]s at points (x_i, z_i), each optionally on an
//! unsprung [`Wheel`] with its tire, in gravity g; and optionally the actuator [`Tower`] on
//! ≥ 3 Kelvin–Voigt [`Mount`]s, whose two parts ([`ActuatorTower`]) give an inertia tensor that
//! varies with azimuth ψ and elevation ϑ.
//!
//! Frame (docs/conventions.md): body axes at the centre of mass S, x forward, y up, z to the right;
//! SI units. Every type that exists has passed validation: masses and inertias are positive,
//! the mass matrix is positive definite, stiffnesses are positive, dampings non-negative and
//! the suspension points are not collinear. This crate knows nothing of motion or analysis.
//!
//! ```
//! use roverdyn_model::Platform;
//! let paper = Platform::paper();
//! assert_eq!(paper.body().mass(), 144.0);
//! let total_stiffness: f64 = paper.suspensions().iter().map(|s| s.stiffness()).sum();
//! assert_eq!(total_stiffness, 280_000.0);
//! ```
#![deny(missing_docs)]

mod body;
mod contact;
mod error;
mod file;
mod param;
mod payload;
mod platform;
mod suspension;
mod tower;

pub use body::{Body, Heights};
pub use contact::{Contact, TravelLimit, UnknownContact};
pub use error::{ModelError, Part};
pub use param::{Axis, Mounted, Param, PrincipalAxis, TowerPartName};
pub use payload::{Carrier, Payload, RESERVED_NAMES};
pub use platform::{COLLINEAR_TOLERANCE, DEFAULT_GRAVITY, MAX_CARRIER_DEPTH, Platform};
pub use suspension::{Suspension, Wheel};
pub use tower::{ActuatorTower, Mount, Point, RigidPart, Tower, TowerInertias};
