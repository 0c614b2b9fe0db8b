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
        }
    }

    /// Road inputs at t into `u`, `u_dot`, and the state forcing's lower half
    /// M⁻¹(B_u u + B_v u') into `force` (length n). Returns whether the forcing is zero.
    pub fn forcing(&self, t: f64, u: &mut [f64], u_dot: &mut [f64], force: &mut [f64]) -> bool {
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

    /// x' = A x + [0; force] into `out`.
    pub fn derivative(&self, x: &[f64], force: &[f64], out: &mut [f64]) {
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

/// Collects samples into a [`Response`].
pub(crate) struct Recorder {
    response: Response,
}

impl Recorder {
    pub fn new(n: usize, inputs: usize, samples: usize) -> Self {
        Self {
            response: Response {
                dof: n,
                inputs,
                t: Vec::with_capacity(samples),
                q: Vec::with_capacity(samples * n),
                q_dot: Vec::with_capacity(samples * n),
                q_ddot: Vec::with_capacity(samples * n),
                u: Vec::with_capacity(samples * inputs),
                u_dot: Vec::with_capacity(samples * inputs),
                evaluations: 0,
            },
        }
    }

    /// Records sample (t, x, q'') with the inputs; errors if anything is non-finite.
    pub fn push(
        &mut self,
        t: f64,
        x: &[f64],
        q_ddot: &[f64],
        u: &[f64],
        u_dot: &[f64],
    ) -> Result<(), ResponseError> {
        let n = self.response.dof;
        if !x.iter().chain(q_ddot).all(|v| v.is_finite()) {
            return Err(ResponseError::NonFinite { t });
        }
        let r = &mut self.response;
        r.t.push(t);
        r.q.extend_from_slice(&x[..n]);
        r.q_dot.extend_from_slice(&x[n..]);
        r.q_ddot.extend_from_slice(q_ddot);
        r.u.extend_from_slice(u);
        r.u_dot.extend_from_slice(u_dot);
        Ok(())
    }

    pub fn finish(mut self, evaluations: usize) -> Response {
        self.response.evaluations = evaluations;
        self.response
    }
}
