//! The recording of a run's samples into a [`Response`], whole or handed on block by block
//! ([`Sink`], for [`crate::simulate_blocks`]), with the check that they are finite.

use std::cell::RefCell;
use std::sync::OnceLock;

use crate::audit::INTEGRALS;
use crate::error::ResponseError;
use crate::samples::{Knot, Response};

/// Hands the samples on in blocks of `block` intervals.
pub(crate) struct Sink<'a> {
    pub block: usize,
    pub each: &'a mut dyn FnMut(&Response) -> Result<(), ResponseError>,
}

/// Collects samples into a [`Response`], reusing its buffers (inputs kept only for a road
/// that is not silent).
pub(crate) struct Recorder<'r, 's> {
    response: &'r mut Response,
    store_inputs: bool,
    /// Whether the energy integrals of each sample are kept (a run with an audit).
    store_integrals: bool,
    next: usize,
    /// Streaming: the sink, the samples a block holds, and the first error (non-finite or the
    /// sink's), after which samples are dropped.
    sink: Option<&'r RefCell<Sink<'s>>>,
    capacity: usize,
    failed: Option<ResponseError>,
    /// Samples handed on so far (the shared first sample of each later block not counted).
    delivered: usize,
}

impl<'r, 's> Recorder<'r, 's> {
    /// A recorder of `samples` samples of `dof` coordinates and `inputs` road inputs into
    /// `response` (the inputs kept unless `silent`, the energy integrals if `integrals`),
    /// handed on block by block to `sink` if any.
    pub fn new(
        response: &'r mut Response,
        sink: Option<&'r RefCell<Sink<'s>>>,
        (dof, inputs): (usize, usize),
        (silent, integrals): (bool, bool),
        samples: usize,
    ) -> Self {
        let samples = sink.map_or(samples, |s| samples.min(s.borrow().block + 1));
        let (n, store_inputs) = (dof, !silent);
        response.dof = n;
        response.inputs = inputs;
        response.q_ddot = OnceLock::new();
        response.zeros.clear();
        response.zeros.resize(inputs, 0.0);
        response.evaluations = 0;
        response.knots.clear();
        let stored = if store_inputs { samples * inputs } else { 0 };
        let kept = if integrals { samples * INTEGRALS } else { 0 };
        for (v, len) in [
            (&mut response.t, samples),
            (&mut response.q, samples * n),
            (&mut response.q_dot, samples * n),
            (&mut response.u, stored),
            (&mut response.u_dot, stored),
            (&mut response.integrals, kept),
        ] {
            // Sized once; samples are then written in place (cheaper than growing the vectors).
            v.clear();
            v.resize(len, 0.0);
        }
        Self {
            response,
            store_inputs,
            store_integrals: integrals,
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
        if self.store_integrals {
            r.integrals.truncate(count * INTEGRALS);
        }
        r.q_ddot = OnceLock::new();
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
        if self.store_integrals {
            r.integrals
                .copy_within(last * INTEGRALS..count * INTEGRALS, 0);
            r.integrals.resize(self.capacity * INTEGRALS, 0.0);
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

    /// The energy integrals (dissipated, road work, drive work from t = 0) of the next sample,
    /// to be called before its [`Recorder::push`] (a run with an audit only).
    pub fn integrals(&mut self, w: &[f64; INTEGRALS]) {
        if self.failed.is_some() {
            return;
        }
        let k = self.next;
        self.response.integrals[k * INTEGRALS..(k + 1) * INTEGRALS].copy_from_slice(w);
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
        self.response.knots.push(Knot {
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
        if self.store_integrals {
            r.integrals.truncate(self.next * INTEGRALS);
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
