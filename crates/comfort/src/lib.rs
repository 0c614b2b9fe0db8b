//! # roverdyn-comfort
//!
//! Ride and comfort of a platform on a random road, ISO 2631-1 weighted.

mod weighting;

pub use weighting::{DigitalWeighting, WD, WK, Weighting};
