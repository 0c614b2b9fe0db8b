//! # roverdyn-comfort
//!
//! Ride and comfort of a platform on a random road:
//!
//! - [`ride`]: response spectra on an ISO 8608 road driven at a speed — every coordinate, the
//!   acceleration of a point of a body (vertical, longitudinal, lateral: the horizontal ones
//!   from pitch and roll at the point's height), each suspension's travel and dynamic contact
//!   load — in the frequency domain, S_y = H S_road Hᴴ with the wheelbase filter;
//! - [`WK`], [`WD`]: the ISO 2631-1 frequency weightings (transfer functions of the standard,
//!   its Table 3 reproduced within 1 %) and their digital realisation for time series, so
//!   that a simulation can be weighted the same way ([`Weighting::digital`]);
//! - [`comfort_label`]: ISO 2631-1 Annex C's reaction to a total weighted r.m.s.

mod error;
mod spectra;
mod weighting;

pub use error::ComfortError;
pub use spectra::{
    BASE_LOG_STEP, DEFAULT_FREQUENCIES, Point, RandomRoad, Ride, SuspensionSpectra,
    largest_log_step, minimum_frequencies, resolving_grid, ride, ride_on,
};
pub use weighting::{DigitalWeighting, WD, WK, Weighting};

/// ISO 2631-1 Annex C's likely reaction to a total weighted acceleration `a_w` \[m/s²\] (public
/// transport comfort). The standard's ranges overlap; this takes the last range whose lower
/// bound `a_w` reaches: 0.315 a little, 0.5 fairly, 0.8 uncomfortable, 1.25 very, 2 extremely
/// uncomfortable.
#[must_use]
pub fn comfort_label(a_w: f64) -> &'static str {
    const SCALE: [(f64, &str); 5] = [
        (2.0, "extremely uncomfortable"),
        (1.25, "very uncomfortable"),
        (0.8, "uncomfortable"),
        (0.5, "fairly uncomfortable"),
        (0.315, "a little uncomfortable"),
    ];
    SCALE
        .iter()
        .find(|(lower, _)| a_w >= *lower)
        .map_or("not uncomfortable", |(_, label)| label)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annex_c_labels() {
        assert_eq!(comfort_label(0.1), "not uncomfortable");
        assert_eq!(comfort_label(0.315), "a little uncomfortable");
        assert_eq!(comfort_label(0.7), "fairly uncomfortable");
        assert_eq!(comfort_label(1.0), "uncomfortable");
        assert_eq!(comfort_label(1.5), "very uncomfortable");
        assert_eq!(comfort_label(3.0), "extremely uncomfortable");
    }
}
