//! The first-order problem x' = A x + b(t) in flat row-major arrays for the hot loops, and the
//! collection of samples into a [`Response`].

use roverdyn_excitation::RoadInput;
use roverdyn_linear::LinearSystem;

use crate::{Response, ResponseError};

/// A, the state input matrices and the road, in row-major arrays.
pub(crate) struct Problem<'a> {
    /// Degrees of freedom n (state size 2n).
    pub n: usize,
    /// Number of road inputs N.
    pub inputs: usize,
    /// A (2n × 2n), row-major.
    pub a: Vec<f64>,
    /// M⁻¹ B_u (n × N), row-major.
    pub bu: Vec<f64>,
    /// M⁻¹ B_v (n × N), row-major.
    pub bv: Vec<f64>,
    /// The excitation.
    pub road: &'a dyn RoadInput,
    /// The road never moves (its inputs are zero at all times).
    pub silent: bool,
    /// The time-varying system of a slewing tower, replacing A when present.
    pub turning: Option<crate::slewing::Ltv>,
    /// The road's breakpoints inside the run (ascending): no step crosses one.
    pub breakpoints: Vec<f64>,
    /// Where samples go block by block instead of into one response (see
    /// [`crate::simulate_blocks`]).
    pub sink: Option<std::cell::RefCell<Sink<'a>>>,
}

/// Hands the samples on in blocks of `block` intervals.
pub(crate) struct Sink<'a> {
    pub block: usize,
    pub each: &'a mut dyn FnMut(&Response) -> Result<(), ResponseError>,
}

/// One step of a fixed-step method: from `start` over `h`, ending on output sample `sample`
/// (`None`: it ends on a breakpoint inside the output interval).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub start: f64,
    pub h: f64,
    pub sample: Option<usize>,
    /// Whether `start` is a breakpoint: the inputs there jump, so values carried over from
    /// the previous step (the left limit) must be evaluated again from the right.
    pub after_breakpoint: bool,
    /// Whether the step ends on a breakpoint (the solver records a [`crate::Knot`] there).
    pub ends_on_breakpoint: bool,
    /// Whether the step is a whole output interval, h = Δt exactly (the solver may use
    /// matrices prepared for Δt).
    pub whole: bool,
}

impl Piece {
    /// Whether the solver records a [`crate::Knot`] at the step's end: on a breakpoint, and
    /// at the end of every step inside an output interval (a bump crossed in several steps:
    /// the energy account then integrates over those steps, not across the bump).
    pub fn knot_at_end(&self) -> bool {
        self.ends_on_breakpoint || self.sample.is_none()
    }

    /// The time the step ends at: an output sample's own k Δt (the unsplit methods'
    /// arithmetic, bit for bit), else start + h.
    pub fn end(&self, dt: f64) -> f64 {
        self.sample.map_or(self.start + self.h, |k| k as f64 * dt)
    }

    /// The step's interval, for one-sided input evaluation.
    pub fn span(&self) -> (f64, f64) {
        (self.start, self.start + self.h)
    }
}

/// Breakpoints closer than this (relative to the output interval) to a step's end are taken
/// as on it: no sliver of a step is made.
const BREAKPOINT_SNAP: f64 = 1e-9;

/// The output grid t_k = k Δt, k = 0..=steps, each output interval split at the breakpoints
/// inside it. Without a breakpoint inside, a segment starts at k Δt with h = Δt exactly (the
/// unsplit method's arithmetic, bit for bit).
struct Segments<'b> {
    breakpoints: &'b [f64],
    cursor: usize,
    dt: f64,
    steps: usize,
    /// Index of the output interval being walked.
    k: usize,
    /// Start of the next piece.
    t: f64,
    /// Whether the current output interval has been split already (`t` is a breakpoint).
    split: bool,
    after_breakpoint: bool,
}

impl<'b> Segments<'b> {
    fn new(breakpoints: &'b [f64], dt: f64, steps: usize) -> Self {
        let mut pieces = Self {
            breakpoints,
            cursor: 0,
            dt,
            steps,
            k: 0,
            t: 0.0,
            split: false,
            after_breakpoint: false,
        };
        pieces.after_breakpoint = pieces.skip_to(0.0);
        pieces
    }

    /// Advances the cursor past breakpoints at or before `t` (within the snap); whether one
    /// was there.
    fn skip_to(&mut self, t: f64) -> bool {
        let mut hit = false;
        while let Some(&b) = self.breakpoints.get(self.cursor) {
            if b > t + BREAKPOINT_SNAP * self.dt {
                break;
            }
            hit |= b >= t - BREAKPOINT_SNAP * self.dt;
            self.cursor += 1;
        }
        hit
    }
}

impl Iterator for Segments<'_> {
    type Item = Piece;

    fn next(&mut self) -> Option<Piece> {
        if self.k >= self.steps {
            return None;
        }
        let grid_start = self.k as f64 * self.dt;
        let end = (self.k + 1) as f64 * self.dt;
        let after_breakpoint = self.after_breakpoint;
        if let Some(&b) = self.breakpoints.get(self.cursor) {
            if b < end - BREAKPOINT_SNAP * self.dt {
                let start = self.t;
                self.t = b;
                self.split = true;
                self.after_breakpoint = self.skip_to(b);
                return Some(Piece {
                    start,
                    h: b - start,
                    sample: None,
                    after_breakpoint,
                    ends_on_breakpoint: true,
                    whole: false,
                });
            }
        }
        let whole = !self.split;
        let (start, h) = if whole {
            (grid_start, self.dt)
        } else {
            (self.t, end - self.t)
        };
        self.k += 1;
        self.t = end;
        self.split = false;
        self.after_breakpoint = self.skip_to(end);
        Some(Piece {
            start,
            h,
            sample: Some(self.k),
            after_breakpoint,
            ends_on_breakpoint: self.after_breakpoint,
            whole,
        })
    }
}

/// Most steps one output interval is divided into for the road's sake: 16 per half-sine bump
/// leaves room for several bumps in one interval, and a bump of 1e-300 m (which the model
/// accepts, whose effect is nil) cannot turn a run into 10⁶ matrix exponentials per step.
const MAX_STEPS_PER_SEGMENT: f64 = 256.0;

/// The steps of a fixed-step method: the [`Segments`] of the output grid, each divided further
/// into equal steps no longer than the road's [`RoadInput::max_step`] there (a bump shorter
/// than Δt is crossed in several steps, not one).
pub(crate) struct Pieces<'b> {
    segments: Segments<'b>,
    road: &'b dyn RoadInput,
    /// The segment being divided, the length of its steps and how many remain.
    current: Option<(Piece, f64, usize)>,
    /// Index of the next step within the current segment.
    index: usize,
}

impl<'b> Pieces<'b> {
    pub fn new(p: &'b Problem<'_>, dt: f64, steps: usize) -> Self {
        Self {
            segments: Segments::new(&p.breakpoints, dt, steps),
            road: p.road,
            current: None,
            index: 0,
        }
    }
}

impl Iterator for Pieces<'_> {
    type Item = Piece;

    fn next(&mut self) -> Option<Piece> {
        if self.current.is_none() {
            let segment = self.segments.next()?;
            let limit = self.road.max_step(segment.start, segment.start + segment.h);
            let count = if segment.h > limit {
                (segment.h / limit).ceil().min(MAX_STEPS_PER_SEGMENT) as usize
            } else {
                1
            };
            if count == 1 {
                return Some(segment);
            }
            self.current = Some((segment, segment.h / count as f64, count));
            self.index = 0;
        }
        let (segment, h, count) = self.current?;
        let i = self.index;
        self.index += 1;
        let last = i + 1 == count;
        if last {
            self.current = None;
        }
        let start = segment.start + i as f64 * h;
        Some(Piece {
            start,
            h: if last {
                segment.start + segment.h - start
            } else {
                h
            },
            sample: if last { segment.sample } else { None },
            after_breakpoint: i == 0 && segment.after_breakpoint,
            ends_on_breakpoint: last && segment.ends_on_breakpoint,
            whole: false,
        })
    }
}

impl<'a> Problem<'a> {
    pub fn new(system: &LinearSystem, road: &'a dyn RoadInput) -> Self {
        let ss = system.state_space();
        let n = system.dof();
        let inputs = ss.road_displacement_input.ncols();
        let rows = |m: &nalgebra::DMatrix<f64>, r0: usize, nr: usize| {
            let mut out = Vec::with_capacity(nr * m.ncols());
            for r in r0..r0 + nr {
                out.extend(m.row(r).iter());
            }
            out
        };
        Self {
            n,
            inputs,
            a: rows(&ss.a, 0, 2 * n),
            bu: rows(&ss.road_displacement_input, n, n),
            bv: rows(&ss.road_velocity_input, n, n),
            road,
            silent: road.is_silent(),
            turning: None,
            breakpoints: Vec::new(),
            sink: None,
        }
    }

    /// The road's breakpoints strictly inside (0, t_end), for the solvers to honour.
    pub fn with_breakpoints(mut self, t_end: f64) -> Self {
        if !self.silent {
            self.breakpoints = self
                .road
                .breakpoints(0.0, t_end)
                .into_iter()
                .filter(|&b| b > 0.0 && b < t_end)
                .collect();
        }
        self
    }

    /// The span from t to the next breakpoint after it (or `t_end`): for evaluating the
    /// right-hand limit of the inputs at t.
    pub fn span_after(&self, t: f64, t_end: f64) -> (f64, f64) {
        let next = crate::integrators::next_breakpoint(&self.breakpoints, t);
        (t, next.map_or(t_end, |&b| b.max(t)))
    }

    /// Road inputs at t into `u`, `u_dot`, and the state forcing's lower half
    /// M⁻¹(B_u u + B_v u') into `force` (length n). Returns whether the forcing is zero.
    ///
    /// `span` is the step t belongs to (no breakpoint inside): at a breakpoint the inputs
    /// are the one-sided limit from within it.
    pub fn forcing(
        &self,
        t: f64,
        span: (f64, f64),
        u: &mut [f64],
        u_dot: &mut [f64],
        force: &mut [f64],
    ) -> bool {
        if let Some(ltv) = &self.turning {
            self.road.inputs_within(t, span, u, u_dot);
            ltv.prepare(t, u, u_dot);
            return false;
        }
        if self.silent {
            return true;
        }
        self.road.inputs_within(t, span, u, u_dot);
        let silent = u.iter().chain(u_dot.iter()).all(|v| *v == 0.0);
        if silent {
            force.fill(0.0);
        } else {
            for (i, f) in force.iter_mut().enumerate() {
                let row_u = &self.bu[i * self.inputs..(i + 1) * self.inputs];
                let row_v = &self.bv[i * self.inputs..(i + 1) * self.inputs];
                *f = dot(row_u, u) + dot(row_v, u_dot);
            }
        }
        silent
    }

    /// Records a knot at breakpoint t with state x, the step before it being `before`.
    pub fn knot(
        &self,
        rec: &mut Recorder<'_, '_>,
        t: f64,
        x: &[f64],
        before: (f64, f64),
        t_end: f64,
    ) {
        let m = self.inputs;
        let (mut u0, mut v0, mut u1, mut v1) =
            (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        self.road.inputs_within(t, before, &mut u0, &mut v0);
        self.road
            .inputs_within(t, self.span_after(t, t_end), &mut u1, &mut v1);
        rec.knot(t, x, (&u0, &v0), (&u1, &v1));
    }

    /// The road inputs at t alone (for recording a sample): `u`, `u_dot` are left as they are
    /// for a silent road.
    pub fn inputs(&self, t: f64, u: &mut [f64], u_dot: &mut [f64]) {
        if !self.silent {
            self.road.inputs(t, u, u_dot);
        }
    }

    /// x' = A x + \[0; force\] into `out` (for a slewing tower: the time-varying right-hand
    /// side at the time of the last [`Problem::forcing`]).
    pub fn derivative(&self, x: &[f64], force: &[f64], out: &mut [f64]) {
        if let Some(ltv) = &self.turning {
            ltv.derivative(x, out);
            return;
        }
        let m = 2 * self.n;
        for (i, o) in out.iter_mut().enumerate() {
            let row = &self.a[i * m..(i + 1) * m];
            *o = dot(row, x) + if i >= self.n { force[i - self.n] } else { 0.0 };
        }
    }
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Collects samples into a [`Response`], reusing its buffers (inputs kept only for a road
/// that is not silent).
pub(crate) struct Recorder<'r, 's> {
    response: &'r mut Response,
    store_inputs: bool,
    next: usize,
    /// Streaming: the sink, the samples a block holds, and the first error (non-finite or the
    /// sink's), after which samples are dropped.
    sink: Option<&'r std::cell::RefCell<Sink<'s>>>,
    capacity: usize,
    failed: Option<ResponseError>,
    /// Samples handed on so far (the shared first sample of each later block not counted).
    delivered: usize,
}

impl<'r, 's> Recorder<'r, 's> {
    pub fn new(response: &'r mut Response, p: &'r Problem<'s>, samples: usize) -> Self {
        let sink = p.sink.as_ref();
        let samples = sink.map_or(samples, |s| samples.min(s.borrow().block + 1));
        let (n, inputs, store_inputs) = (p.n, p.inputs, !p.silent);
        response.dof = n;
        response.inputs = inputs;
        response.q_ddot = std::sync::OnceLock::new();
        response.slewing = None;
        response.lower.clear();
        response.lower.extend_from_slice(&p.a[n * 2 * n..]);
        response.bu.clear();
        response.bu.extend_from_slice(&p.bu);
        response.bv.clear();
        response.bv.extend_from_slice(&p.bv);
        response.zeros.clear();
        response.zeros.resize(inputs, 0.0);
        response.evaluations = 0;
        response.knots.clear();
        let stored = if store_inputs { samples * inputs } else { 0 };
        for (v, len) in [
            (&mut response.t, samples),
            (&mut response.q, samples * n),
            (&mut response.q_dot, samples * n),
            (&mut response.u, stored),
            (&mut response.u_dot, stored),
        ] {
            // Sized once; samples are then written in place (cheaper than growing the vectors).
            v.clear();
            v.resize(len, 0.0);
        }
        Self {
            response,
            store_inputs,
            next: 0,
            sink,
            capacity: samples,
            failed: None,
            delivered: 0,
        }
    }

    /// Whether a streaming run has failed (the solver may stop early).
    pub fn failed(&self) -> bool {
        self.failed.is_some()
    }

    /// Streaming: when the block is full, checks it, hands it on and keeps its last sample
    /// as the first of the next block.
    fn maybe_flush(&mut self) {
        if self.sink.is_some() && self.next == self.capacity {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let Some(sink) = self.sink else {
            return;
        };
        if self.failed.is_some() || self.next == 0 {
            return;
        }
        let (n, m, count) = (self.response.dof, self.response.inputs, self.next);
        let stored = self.store_inputs;
        let r = &mut *self.response;
        for (v, len) in [
            (&mut r.t, count),
            (&mut r.q, count * n),
            (&mut r.q_dot, count * n),
        ] {
            v.truncate(len);
        }
        if stored {
            r.u.truncate(count * m);
            r.u_dot.truncate(count * m);
        }
        r.q_ddot = std::sync::OnceLock::new();
        if let Err(e) = check_finite(r) {
            self.failed = Some(e);
            return;
        }
        let first = usize::from(self.delivered > 0);
        if let Err(e) = (sink.borrow_mut().each)(r) {
            self.failed = Some(e);
            return;
        }
        self.delivered += count - first;
        // The last sample starts the next block; knots before it are done with.
        let last = count - 1;
        let t_last = r.t[last];
        r.t[0] = t_last;
        r.q.copy_within(last * n..count * n, 0);
        r.q_dot.copy_within(last * n..count * n, 0);
        if stored {
            r.u.copy_within(last * m..count * m, 0);
            r.u_dot.copy_within(last * m..count * m, 0);
        }
        r.knots.retain(|k| k.t >= t_last);
        let capacity = self.capacity;
        for (v, len) in [
            (&mut r.t, capacity),
            (&mut r.q, capacity * n),
            (&mut r.q_dot, capacity * n),
        ] {
            v.resize(len, 0.0);
        }
        if stored {
            r.u.resize(capacity * m, 0.0);
            r.u_dot.resize(capacity * m, 0.0);
        }
        self.next = 1;
    }

    /// Whether samples are handed on block by block (no fast path that fills the whole
    /// response at once).
    pub fn streaming(&self) -> bool {
        self.sink.is_some()
    }

    /// As [`Recorder::push`] for a state of compile-time size (the 3-DOF hot path).
    #[inline]
    pub fn push_array<const N: usize>(
        &mut self,
        t: f64,
        q: &[f64],
        q_dot: &[f64],
        u: &[f64],
        u_dot: &[f64],
    ) {
        if self.failed.is_some() {
            return;
        }
        let (k, r) = (self.next, &mut *self.response);
        r.t[k] = t;
        r.q[k * N..(k + 1) * N].copy_from_slice(&q[..N]);
        r.q_dot[k * N..(k + 1) * N].copy_from_slice(&q_dot[..N]);
        if self.store_inputs {
            let m = r.inputs;
            r.u[k * m..(k + 1) * m].copy_from_slice(u);
            r.u_dot[k * m..(k + 1) * m].copy_from_slice(u_dot);
        }
        self.next += 1;
        self.maybe_flush();
    }

    /// The buffers of the next `count` samples (t, q, q'), to be filled by the caller (a
    /// silent road: no inputs are stored).
    pub fn fill_rest(&mut self, count: usize) -> (&mut [f64], &mut [f64], &mut [f64]) {
        let (k, n) = (self.next, self.response.dof);
        self.next += count;
        let r = &mut *self.response;
        (
            &mut r.t[k..k + count],
            &mut r.q[k * n..(k + count) * n],
            &mut r.q_dot[k * n..(k + count) * n],
        )
    }

    /// Records the next sample (t, x = (q, q')) with the inputs.
    #[inline]
    pub fn push(&mut self, t: f64, x: &[f64], u: &[f64], u_dot: &[f64]) {
        // A streamed run that failed keeps its full block and takes no more samples (the
        // solver stops at its next check).
        if self.failed.is_some() {
            return;
        }
        let (n, k, r) = (self.response.dof, self.next, &mut *self.response);
        r.t[k] = t;
        r.q[k * n..(k + 1) * n].copy_from_slice(&x[..n]);
        r.q_dot[k * n..(k + 1) * n].copy_from_slice(&x[n..2 * n]);
        if self.store_inputs {
            let m = r.inputs;
            r.u[k * m..(k + 1) * m].copy_from_slice(u);
            r.u_dot[k * m..(k + 1) * m].copy_from_slice(u_dot);
        }
        self.next += 1;
        self.maybe_flush();
    }

    /// Records a [`crate::Knot`] at breakpoint t: the state x there and the inputs' limits
    /// from before (`before` = (u, u')) and after (`after`).
    pub fn knot(&mut self, t: f64, x: &[f64], before: (&[f64], &[f64]), after: (&[f64], &[f64])) {
        let n = self.response.dof;
        self.response.knots.push(crate::Knot {
            t,
            q: x[..n].to_vec(),
            q_dot: x[n..2 * n].to_vec(),
            u: [before.0.to_vec(), after.0.to_vec()],
            u_dot: [before.1.to_vec(), after.1.to_vec()],
        });
    }

    /// Finishes the response, or reports the time of the first non-finite sample. Streaming:
    /// hands on the last block; the response then holds that block.
    pub fn finish(mut self, evaluations: usize) -> Result<(), ResponseError> {
        if self.sink.is_some() {
            if self.next > usize::from(self.delivered > 0) {
                self.flush();
            }
            self.response.evaluations = evaluations;
            return self.failed.map_or(Ok(()), Err);
        }
        let r = &mut *self.response;
        let n = r.dof;
        // Drop samples never written (none, unless a solver stopped early).
        r.t.truncate(self.next);
        for v in [&mut r.q, &mut r.q_dot] {
            v.truncate(self.next * n);
        }
        check_finite(r)?;
        r.evaluations = evaluations;
        Ok(())
    }
}

/// The time of the first sample of `r` whose q or q' is not finite, as an error.
fn check_finite(r: &Response) -> Result<(), ResponseError> {
    let n = r.dof;
    {
        // v · 0 is 0 for every finite v and NaN otherwise; the sample is searched only when
        // something is non-finite.
        let probe = |v: &[f64]| {
            // Four independent lanes, so the compiler can vectorize the pass.
            let mut lanes = [0.0; 4];
            for chunk in v.chunks(4) {
                for (lane, x) in lanes.iter_mut().zip(chunk) {
                    *lane += x * 0.0;
                }
            }
            lanes.iter().sum::<f64>()
        };
        let all_finite = (probe(&r.q) + probe(&r.q_dot)).is_finite();
        if !all_finite {
            let bad = (0..r.t.len())
                .find(|&k| {
                    r.q[k * n..(k + 1) * n]
                        .iter()
                        .chain(&r.q_dot[k * n..(k + 1) * n])
                        .any(|v| !v.is_finite())
                })
                .unwrap_or(0);
            return Err(ResponseError::NonFinite { t: r.t[bad] });
        }
    }
    Ok(())
}
