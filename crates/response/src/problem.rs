//! A run as the integrators see it ([`Problem`]): the equations of motion, the road with its
//! breakpoints inside the run ([`Excitation`]), and where the samples go.

use std::cell::RefCell;

use roverdyn_excitation::{Manoeuvre, RoadInput};

use crate::audit::{Audit, NoAudit};
use crate::grid::{Pieces, next_breakpoint};
use crate::recorder::{Recorder, Sink};
use crate::rhs::{RightHandSide, RoadInputs};
use crate::samples::Response;

/// The equations `E`, the excitation, the sink of a streamed run, and the energy account `A`
/// the integrators take along their steps (none by default).
pub(crate) struct Problem<'a, E, A = NoAudit> {
    /// The right-hand side.
    pub equations: E,
    /// The road and its breakpoints.
    pub road: Excitation<'a>,
    /// Where samples go block by block instead of into one response (see
    /// [`crate::simulate_blocks`]).
    pub sink: Option<RefCell<Sink<'a>>>,
    /// The rates integrated along the steps.
    pub audit: A,
}

impl<'a, E: RightHandSide> Problem<'a, E> {
    /// `equations` under `road` (and the frame accelerations of `manoeuvre`, if any, as the
    /// equations' last two inputs) over a run ending at `t_end`.
    pub fn new(
        equations: E,
        road: &'a dyn RoadInput,
        manoeuvre: Option<&'a Manoeuvre>,
        t_end: f64,
    ) -> Self {
        Self::audited(equations, road, manoeuvre, t_end, NoAudit)
    }
}

impl<'a, E: RightHandSide, A: Audit> Problem<'a, E, A> {
    /// As [`Problem::new`], with the energy account `audit` integrated along the steps.
    pub fn audited(
        equations: E,
        road: &'a dyn RoadInput,
        manoeuvre: Option<&'a Manoeuvre>,
        t_end: f64,
        audit: A,
    ) -> Self {
        Self {
            equations,
            road: Excitation::new(road, manoeuvre, t_end),
            sink: None,
            audit,
        }
    }

    /// The run's parts, borrowed apart for an integrator's loop: the equations, the
    /// excitation, and the recorder of `samples` samples into `out`.
    pub fn split<'r>(
        &'r mut self,
        out: &'r mut Response,
        samples: usize,
    ) -> (&'r mut E, &'r Excitation<'a>, Recorder<'r, 'a>) {
        let (equations, road, rec, _) = self.split_audited(out, samples);
        (equations, road, rec)
    }

    /// As [`Problem::split`], with the audit.
    pub fn split_audited<'r>(
        &'r mut self,
        out: &'r mut Response,
        samples: usize,
    ) -> (&'r mut E, &'r Excitation<'a>, Recorder<'r, 'a>, &'r A) {
        let sizes = (self.equations.dof(), self.road.inputs());
        let storage = (self.road.silent, A::ACTIVE);
        let rec = Recorder::new(out, self.sink.as_ref(), sizes, storage, samples);
        (&mut self.equations, &self.road, rec, &self.audit)
    }

    /// The equations' own breakpoints strictly inside the run (where a fixed step is split).
    pub fn splits(&self) -> Vec<f64> {
        let t_end = self.road.t_end;
        self.equations
            .breakpoints()
            .into_iter()
            .filter(|&b| b > 0.0 && b < t_end)
            .collect()
    }
}

/// The road as the integrators read it: its inputs, whether it ever moves, and its
/// breakpoints inside the run; with a manoeuvre, its frame accelerations (a_x, a_z) follow
/// the road's inputs as two more (their rates zero: the equations take no B_v for them), and
/// its knots are breakpoints too (a_x jumps at a knot of the speed).
pub(crate) struct Excitation<'a> {
    /// The excitation.
    road: &'a dyn RoadInput,
    /// The manoeuvre whose frame accelerations load the equations.
    manoeuvre: Option<&'a Manoeuvre>,
    /// The road never moves (its inputs are zero at all times).
    pub silent: bool,
    /// The road's breakpoints strictly inside (0, t_end), ascending: no step crosses one.
    pub breakpoints: Vec<f64>,
    /// The run's end.
    pub t_end: f64,
}

impl<'a> Excitation<'a> {
    fn new(road: &'a dyn RoadInput, manoeuvre: Option<&'a Manoeuvre>, t_end: f64) -> Self {
        let silent = road.is_silent() && manoeuvre.is_none();
        let mut breakpoints = if road.is_silent() {
            Vec::new()
        } else {
            road.breakpoints(0.0, t_end)
        };
        if let Some(m) = manoeuvre {
            breakpoints.extend(m.breakpoints(0.0, t_end));
            breakpoints = roverdyn_excitation::sorted_breakpoints(breakpoints);
        }
        breakpoints.retain(|&b| b > 0.0 && b < t_end);
        Self {
            road,
            manoeuvre,
            silent,
            breakpoints,
            t_end,
        }
    }

    /// Number of inputs the equations read: the road's N, and a manoeuvre's two.
    pub fn inputs(&self) -> usize {
        self.road.suspensions() + self.frame()
    }

    /// Number of frame-acceleration inputs after the road's (2 with a manoeuvre, else 0).
    pub fn frame(&self) -> usize {
        if self.manoeuvre.is_some() { 2 } else { 0 }
    }

    /// The road's inputs at t within `span` and the frame accelerations after them.
    fn inputs_within(&self, t: f64, span: (f64, f64), u: &mut [f64], u_dot: &mut [f64]) {
        let n = self.road.suspensions();
        self.road
            .inputs_within(t, span, &mut u[..n], &mut u_dot[..n]);
        if let Some(m) = self.manoeuvre {
            let (a_x, a_z) = m.accelerations_within(t, span);
            u[n..].copy_from_slice(&[a_x, a_z]);
            u_dot[n..].fill(0.0);
        }
    }

    /// The longest step the road allows between `from` and `to` ([`RoadInput::max_step`]).
    pub fn max_step(&self, from: f64, to: f64) -> f64 {
        self.road.max_step(from, to)
    }

    /// The steps of a fixed-step method over `steps` output intervals of `dt`, split at the
    /// road's breakpoints and at `splits` (the equations' own, ascending).
    pub fn pieces<'s>(&'s self, dt: f64, steps: usize, splits: &'s [f64]) -> Pieces<'s> {
        Pieces::new(&self.breakpoints, splits, self.road, dt, steps)
    }

    /// The span from t to the next breakpoint after it (or the run's end): for evaluating the
    /// right-hand limit of the inputs at t.
    pub fn span_after(&self, t: f64) -> (f64, f64) {
        let next = next_breakpoint(&self.breakpoints, t);
        (t, next.map_or(self.t_end, |&b| b.max(t)))
    }

    /// The road's inputs at t into `u`, `u_dot`, as the equations take them (`None`, and the
    /// buffers left as they are, for a road that never moves).
    ///
    /// `span` is the step t belongs to (no breakpoint inside): at a breakpoint the inputs
    /// are the one-sided limit from within it.
    pub fn read<'b>(
        &self,
        t: f64,
        span: (f64, f64),
        u: &'b mut [f64],
        u_dot: &'b mut [f64],
    ) -> RoadInputs<'b> {
        if self.silent {
            return None;
        }
        self.inputs_within(t, span, u, u_dot);
        Some((u, u_dot))
    }

    /// Reads the inputs at t (see [`Excitation::read`]) and prepares `equations` there.
    pub fn prepare<E: RightHandSide>(
        &self,
        equations: &mut E,
        t: f64,
        span: (f64, f64),
        u: &mut [f64],
        u_dot: &mut [f64],
    ) {
        equations.prepare(t, self.read(t, span, u, u_dot));
    }

    /// The road inputs at t alone (for recording a sample): `u`, `u_dot` are left as they are
    /// for a road that never moves.
    pub fn sample_inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        if self.silent {
            return;
        }
        let n = self.road.suspensions();
        self.road.inputs(t, &mut u[..n], &mut u_dot[..n]);
        if let Some(m) = self.manoeuvre {
            // At a knot the later piece's, except at the run's end, which has no later piece.
            let (a_x, a_z) = if t < self.t_end {
                m.accelerations(t)
            } else {
                let before = self.breakpoints.last().map_or(0.0, |&b| b.min(t));
                m.accelerations_within(t, (before, t))
            };
            u[n..].copy_from_slice(&[a_x, a_z]);
            u_dot[n..].fill(0.0);
        }
    }

    /// Records a knot at breakpoint t with state x, the step before it being `before`.
    pub fn knot(&self, rec: &mut Recorder<'_, '_>, t: f64, x: &[f64], before: (f64, f64)) {
        let m = self.inputs();
        let (mut u0, mut v0, mut u1, mut v1) =
            (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        self.inputs_within(t, before, &mut u0, &mut v0);
        self.inputs_within(t, self.span_after(t), &mut u1, &mut v1);
        rec.knot(t, x, (&u0, &v0), (&u1, &v1));
    }
}
