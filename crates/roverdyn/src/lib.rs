//! # roverdyn
//!
//! The facade of the roverdyn workspace: vibration dynamics of a wheeled land-robot platform
//! (a rigid body on N Kelvin–Voigt suspensions, q = (y, θ, φ), optionally carrying an actuator
//! tower on elastic mounts, (y_w, θ_w, φ_w), and unsprung wheels, `wheel_<label>`;
//! docs/conventions.md). It only re-exports the crates and shows how they fit:
//!
//! model ([`model`]) → kinematics ([`kinematics`]) → Lagrange derivation ([`lagrange`]) →
//! linear system ([`linear`]) → modal analysis I and II ([`modal`]) and time and frequency
//! response ([`response`]); road inputs ([`excitation`]) beside them; ride and ISO 2631
//! comfort on random roads ([`comfort`]); the designer's algorithms over typed models —
//! sensitivities, modal maps, the ride at a point ([`design`]).
//!
//! ```
//! use roverdyn::prelude::*;
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper.toml");
//! let analysis = Platform::from_toml_file(path)?.modal()?;
//! let highest = analysis.undamped.last().unwrap();
//! assert!((highest.omega - 46.624917).abs() < 5e-7); // the paper's ω01
//! # Ok::<(), roverdyn::Error>(())
//! ```
#![deny(missing_docs)]

pub use roverdyn_comfort as comfort;
pub use roverdyn_design as design;
pub use roverdyn_excitation as excitation;
pub use roverdyn_kinematics as kinematics;
pub use roverdyn_lagrange as lagrange;
pub use roverdyn_linear as linear;
pub use roverdyn_modal as modal;
pub use roverdyn_model as model;
pub use roverdyn_response as response;

/// Any error of the pipeline from model file to modal analysis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The model is invalid or its file unreadable.
    #[error(transparent)]
    Model(#[from] model::ModelError),
    /// The linear system failed its checks.
    #[error(transparent)]
    Linear(#[from] linear::LinearError),
    /// A modal solver failed.
    #[error(transparent)]
    Modal(#[from] modal::ModalError),
    /// An excitation model is invalid.
    #[error(transparent)]
    Excitation(#[from] excitation::ExcitationError),
    /// A time or frequency response failed.
    #[error(transparent)]
    Response(#[from] response::ResponseError),
}

/// The one-line entry points on a [`model::Platform`].
pub trait PlatformExt {
    /// The platform's linear system, derived from its energies.
    ///
    /// # Errors
    /// [`Error::Linear`] if the derived matrices fail the checks.
    fn linear_system(&self) -> Result<linear::LinearSystem, Error>;

    /// Static equilibrium and analyses I and II with default options.
    ///
    /// # Errors
    /// [`Error::Linear`] or [`Error::Modal`].
    fn modal(&self) -> Result<modal::ModalAnalysis, Error>;
}

impl PlatformExt for model::Platform {
    fn linear_system(&self) -> Result<linear::LinearSystem, Error> {
        Ok(linear::LinearSystem::from_platform(self)?)
    }

    fn modal(&self) -> Result<modal::ModalAnalysis, Error> {
        let system = self.linear_system()?;
        Ok(modal::ModalAnalysis::of(
            &system,
            &modal::ModalOptions::default(),
        )?)
    }
}

/// The README's examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

/// The types most programs need.
pub mod prelude {
    pub use crate::{Error, PlatformExt};
    pub use roverdyn_linear::LinearSystem;
    pub use roverdyn_modal::{
        DampedMode, ModalAnalysis, ModalOptions, Normalization, Regime, Route, UndampedMode,
    };
    pub use roverdyn_model::Platform;
}
