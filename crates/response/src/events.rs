//! Event location for the integrators: the first time along a step at which a switching
//! function of the equations ([`RightHandSide::switching`]) turns negative, on the step's own
//! interpolant (dopri5's dense output, a fixed-step method's cubic Hermite), by bisection.

use crate::error::ResponseError;
use crate::problem::Excitation;
use crate::rhs::RightHandSide;

/// Events crossed at one time without the run advancing before it stops with
/// [`ResponseError::Chattering`].
pub(crate) const MAX_EVENTS_AT_ONCE: usize = 1000;

/// A step whose event lies closer than this to its start (relative to max(t, Δt)) crosses it
/// where it stands, without a step.
const EVENT_AT_START: f64 = 4e-14;

/// The switching functions of a run and what was found along the last step.
pub(crate) struct Events {
    count: usize,
    values: Vec<f64>,
    state: Vec<f64>,
    /// The functions negative at the located event.
    crossed: Vec<usize>,
    /// Events crossed where the run stood, since it last advanced.
    at_once: usize,
    /// The road's inputs where a check reads them (its own: the integrator's stay as they
    /// are).
    u: Vec<f64>,
    u_dot: Vec<f64>,
}

impl Events {
    /// The bookkeeping of `equations`' switching functions for states of length `m` under
    /// `inputs` road inputs.
    pub fn of<E: RightHandSide>(equations: &E, m: usize, inputs: usize) -> Self {
        let count = equations.switching_functions();
        Self {
            count,
            values: vec![0.0; count],
            state: vec![0.0; m],
            crossed: Vec::new(),
            at_once: 0,
            u: vec![0.0; inputs],
            u_dot: vec![0.0; inputs],
        }
    }

    /// Whether the equations have any switching function.
    pub fn active(&self) -> bool {
        self.count > 0
    }

    /// Whether an event at fraction `theta` of a step `h` from t is at the step's start.
    pub fn at_start(theta: f64, h: f64, t: f64, dt: f64) -> bool {
        theta * h <= EVENT_AT_START * t.abs().max(dt)
    }

    /// The first fraction θ ∈ (0, 1] of the step from t over h at which a switching function
    /// is negative along `path` (θ ↦ the state there), looked for at the fractions `checks`
    /// (ascending; each with the road's inputs there when the caller has them: (u, u')
    /// one after the other, `inputs` long each) and bisected between the last clean one and
    /// the first that is not (the road read there); `None` when every check is clean.
    #[allow(clippy::too_many_arguments)]
    pub fn locate<E: RightHandSide>(
        &mut self,
        equations: &E,
        road: &Excitation<'_>,
        (t, h): (f64, f64),
        path: &dyn Fn(f64, &mut [f64]),
        checks: &[(f64, Option<&[f64]>)],
    ) -> Option<f64> {
        let span = (t, t + h);
        let violated = |theta: f64, known: Option<&[f64]>, this: &mut Self| {
            path(theta, &mut this.state);
            let (u, u_dot) = (&mut this.u, &mut this.u_dot);
            let inputs = match known {
                _ if road.silent => None,
                Some(stored) => Some(stored.split_at(stored.len() / 2)),
                None => road.read(t + theta * h, span, u, u_dot),
            };
            equations.switching(&this.state, inputs, &mut this.values);
            this.values.iter().any(|g| *g < 0.0)
        };
        let mut lo = 0.0;
        let mut hi = None;
        for &(theta, known) in checks {
            if violated(theta, known, self) {
                hi = Some(theta);
                break;
            }
            lo = theta;
        }
        let mut hi = hi?;
        // Bisection to the last bit of the step's time.
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi || (hi - lo) * h <= 1e-16 * (t.abs() + h) {
                break;
            }
            if violated(mid, None, self) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        // Which functions cross here: those negative at the event, and those on the surface
        // to rounding (within 1e-9 of their change over the step) that are negative at the
        // step's end — identical elements reach their surfaces at one instant, and crossing
        // them one after another where the run stands would chatter on the rounding.
        violated(1.0, None, self);
        let end = self.values.clone();
        violated(hi, None, self);
        self.crossed.clear();
        let values = &self.values;
        self.crossed.extend((0..self.count).filter(|&j| {
            values[j] < 0.0 || (end[j] < 0.0 && values[j] <= 1e-9 * (values[j] - end[j]))
        }));
        Some(hi)
    }

    /// Crosses the functions found at the last located event (the equations change mode).
    pub fn cross<E: RightHandSide>(&mut self, equations: &mut E) {
        for &j in &self.crossed {
            equations.switch(j);
        }
    }

    /// Crosses the located event where the run stands at t, counting such events.
    ///
    /// # Errors
    /// [`ResponseError::Chattering`] after [`MAX_EVENTS_AT_ONCE`] of them.
    pub fn cross_at_once<E: RightHandSide>(
        &mut self,
        equations: &mut E,
        t: f64,
    ) -> Result<(), ResponseError> {
        self.at_once += 1;
        if self.at_once > MAX_EVENTS_AT_ONCE {
            return Err(ResponseError::Chattering {
                t,
                events: MAX_EVENTS_AT_ONCE,
            });
        }
        self.cross(equations);
        Ok(())
    }

    /// The run advanced.
    pub fn advanced(&mut self) {
        self.at_once = 0;
    }
}

/// The cubic Hermite interpolant of a step of length h from (x0, x0') to (x1, x1') at
/// fraction θ into `out`.
pub(crate) fn hermite(
    theta: f64,
    h: f64,
    (x0, f0): (&[f64], &[f64]),
    (x1, f1): (&[f64], &[f64]),
    out: &mut [f64],
) {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = (t3 - 2.0 * t2 + theta) * h;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = (t3 - t2) * h;
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
    }
}
