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
    pub turning: Option<crate::slewing::Ltv<'a>>,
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
        }
    }

    /// Road inputs at t into `u`, `u_dot`, and the state forcing's lower half
    /// M⁻¹(B_u u + B_v u') into `force` (length n). Returns whether the forcing is zero.
    pub fn forcing(&self, t: f64, u: &mut [f64], u_dot: &mut [f64], force: &mut [f64]) -> bool {
        if let Some(ltv) = &self.turning {
            self.road.inputs(t, u, u_dot);
            ltv.prepare(t, u, u_dot);
            return false;
        }
        if self.silent {
            return true;
        }
        self.road.inputs(t, u, u_dot);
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
pub(crate) struct Recorder<'r> {
    response: &'r mut Response,
    store_inputs: bool,
    next: usize,
}

impl<'r> Recorder<'r> {
    pub fn new(response: &'r mut Response, p: &Problem<'_>, samples: usize) -> Self {
        let (n, inputs, store_inputs) = (p.n, p.inputs, !p.silent);
        response.dof = n;
        response.inputs = inputs;
        response.q_ddot = std::sync::OnceLock::new();
        response.lower.clear();
        response.lower.extend_from_slice(&p.a[n * 2 * n..]);
        response.bu.clear();
        response.bu.extend_from_slice(&p.bu);
        response.bv.clear();
        response.bv.extend_from_slice(&p.bv);
        response.zeros.clear();
        response.zeros.resize(inputs, 0.0);
        response.evaluations = 0;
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
        }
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
    }

    /// Finishes the response, or reports the time of the first non-finite sample.
    pub fn finish(self, evaluations: usize) -> Result<(), ResponseError> {
        let r = &mut *self.response;
        let n = r.dof;
        // Drop samples never written (none, unless a solver stopped early).
        r.t.truncate(self.next);
        for v in [&mut r.q, &mut r.q_dot] {
            v.truncate(self.next * n);
        }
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
        r.evaluations = evaluations;
        Ok(())
    }
}
