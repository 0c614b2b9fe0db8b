//! What can go wrong computing a ride.

/// An invalid ride request, or a system the frequency domain cannot solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ComfortError {
    /// The road's speed or correlation is out of range (the message has the value).
    #[error("{0}")]
    Road(String),
    /// The frequency grid needs 2 to 10⁶ points.
    #[error("the frequency grid needs 2 to 1000000 points, got {0}")]
    Grid(usize),
    /// Z(ω) is singular (an undamped model at a natural frequency of the grid) or the response
    /// overflows, at this frequency \[Hz\].
    #[error(
        "the response is singular or not finite at f = {0:e} Hz (an undamped model at resonance, or values beyond floating-point range)"
    )]
    Singular(f64),
}
