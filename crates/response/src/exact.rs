//! The exact discretization: matrix exponential with first-order hold on the inputs.

use nalgebra::DMatrix;

use crate::dense::{Problem, Recorder, dot};
use crate::{Response, ResponseError};

/// Φ = e^{AΔt}, Γ_a and Γ_b (each 2n × 2n, row-major) of the first-order-hold step
/// x_{k+1} = Φ x_k + Γ_a b_k + Γ_b (b_{k+1} − b_k), from the exponential of
/// [[AΔt, IΔt, 0], [0, 0, I], [0, 0, 0]].
pub(crate) fn discretize(a: &[f64], m: usize, dt: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut big = DMatrix::zeros(3 * m, 3 * m);
    for i in 0..m {
        for j in 0..m {
            big[(i, j)] = a[i * m + j] * dt;
        }
        big[(i, m + i)] = dt;
        big[(m + i, 2 * m + i)] = 1.0;
    }
    let e = big.exp();
    let block = |c0: usize| {
        let mut out = Vec::with_capacity(m * m);
        for i in 0..m {
            for j in 0..m {
                out.push(e[(i, c0 + j)]);
            }
        }
        out
    };
    (block(0), block(m), block(2 * m))
}

pub(crate) fn run(
    p: &Problem<'_>,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<Response, ResponseError> {
    let (n, m) = (p.n, 2 * p.n);
    let (phi, gamma_a, gamma_b) = discretize(&p.a, m, dt);
    let mut rec = Recorder::new(n, p.inputs, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let (mut force, mut next_force) = (vec![0.0; n], vec![0.0; n]);
    let mut x = x0.to_vec();
    let mut next = vec![0.0; m];
    let mut derivative = vec![0.0; m];
    let mut silent = p.forcing(0.0, &mut u, &mut u_dot, &mut force);
    p.derivative(&x, &force, &mut derivative);
    rec.push(0.0, &x, &derivative[n..], &u, &u_dot)?;
    for k in 1..=steps {
        let t = k as f64 * dt;
        let next_silent = p.forcing(t, &mut u, &mut u_dot, &mut next_force);
        for i in 0..m {
            let mut v = dot(&phi[i * m..(i + 1) * m], &x);
            if !(silent && next_silent) {
                // b has zero upper half: only the columns n..2n of Γ_a, Γ_b act.
                let ga = &gamma_a[i * m + n..(i + 1) * m];
                let gb = &gamma_b[i * m + n..(i + 1) * m];
                for j in 0..n {
                    v += ga[j] * force[j] + gb[j] * (next_force[j] - force[j]);
                }
            }
            next[i] = v;
        }
        std::mem::swap(&mut x, &mut next);
        std::mem::swap(&mut force, &mut next_force);
        silent = next_silent;
        p.derivative(&x, &force, &mut derivative);
        rec.push(t, &x, &derivative[n..], &u, &u_dot)?;
    }
    Ok(rec.finish(steps))
}
