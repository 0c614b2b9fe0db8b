//! The exact discretization: matrix exponential with first-order hold on the inputs.

use nalgebra::DMatrix;

use crate::dense::{Pieces, Problem, Recorder, dot};
use crate::{Response, ResponseError};

/// Φ = e^{AΔt}, Γ_a and Γ_b (each 2n × 2n, row-major) of the first-order-hold step
/// x_{k+1} = Φ x_k + Γ_a b_k + Γ_b (b_{k+1} − b_k), from the exponential of
/// [\[AΔt, IΔt, 0\], \[0, 0, I\], \[0, 0, 0\]].
/// The first-order-hold step matrices, row-major 2n × 2n.
pub(crate) struct Discrete {
    phi: Vec<f64>,
    gamma_a: Vec<f64>,
    gamma_b: Vec<f64>,
}

pub(crate) fn discretize(a: &[f64], m: usize, dt: f64) -> Discrete {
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
    Discrete {
        phi: block(0),
        gamma_a: block(m),
        gamma_b: block(2 * m),
    }
}

pub(crate) fn run(
    p: &Problem<'_>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let discrete = discretize(&p.a, 2 * p.n, dt);
    if p.n == 3 {
        run_fixed::<6, 3>(p, out, &discrete, x0, dt, steps)
    } else {
        run_dynamic(p, out, &discrete, x0, dt, steps)
    }
}

/// The stepping loop on fixed-size arrays (state size `M` = 2 `N`), which the compiler
/// unrolls: the hot path for the 3-DOF platform.
fn run_fixed<const M: usize, const N: usize>(
    p: &Problem<'_>,
    out: &mut Response,
    d: &Discrete,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let phi: [[f64; M]; M] = std::array::from_fn(|i| std::array::from_fn(|j| d.phi[i * M + j]));
    let propagate = |x: &[f64; M]| -> [f64; M] {
        std::array::from_fn(|i| (0..M).map(|j| phi[i][j] * x[j]).sum())
    };
    // Only the lower half of b is non-zero: columns N..M of Γ_a and Γ_b act.
    let ga: [[f64; M]; N] =
        std::array::from_fn(|j| std::array::from_fn(|i| d.gamma_a[i * M + N + j]));
    let gb: [[f64; M]; N] =
        std::array::from_fn(|j| std::array::from_fn(|i| d.gamma_b[i * M + N + j]));
    let mut rec = Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let (mut force, mut next_force) = ([0.0; N], [0.0; N]);
    let mut x: [f64; M] = std::array::from_fn(|i| x0[i]);
    let t_end = steps as f64 * dt;
    let mut silent = p.forcing(
        0.0,
        p.span_after(0.0, t_end),
        &mut u,
        &mut u_dot,
        &mut force,
    );
    rec.push_array::<N>(0.0, &x[..N], &x[N..], &u, &u_dot);
    if p.silent && !rec.streaming() {
        // Free vibration: x_{k+1} = Φ x_k written straight into the output buffers.
        let (t_out, q_out, v_out) = rec.fill_rest(steps);
        for (k, ((t, q), v)) in t_out
            .iter_mut()
            .zip(q_out.chunks_exact_mut(N))
            .zip(v_out.chunks_exact_mut(N))
            .enumerate()
        {
            x = propagate(&x);
            *t = (k + 1) as f64 * dt;
            q.copy_from_slice(&x[..N]);
            v.copy_from_slice(&x[N..]);
        }
        return rec.finish(steps);
    }
    let mut evaluations = 0;
    for piece in Pieces::new(p, dt, steps) {
        if rec.failed() {
            break;
        }
        let span = piece.span();
        if piece.after_breakpoint {
            silent = p.forcing(piece.start, span, &mut u, &mut u_dot, &mut force);
        }
        let t = piece.end(dt);
        let next_silent = p.forcing(t, span, &mut u, &mut u_dot, &mut next_force);
        if piece.whole {
            let mut next = propagate(&x);
            if !(silent && next_silent) {
                for j in 0..N {
                    let (a, b) = (force[j], next_force[j] - force[j]);
                    for i in 0..M {
                        next[i] += ga[j][i] * a + gb[j][i] * b;
                    }
                }
            }
            x = next;
        } else {
            let mut next = [0.0; M];
            step(
                &discretize(&p.a, M, piece.h),
                N,
                &x,
                &force,
                &next_force,
                &mut next,
            );
            x = next;
        }
        force = next_force;
        silent = next_silent;
        evaluations += 1;
        if piece.sample.is_some() {
            rec.push_array::<N>(t, &x[..N], &x[N..], &u, &u_dot);
        }
        if piece.knot_at_end() {
            p.knot(&mut rec, t, &x, span, t_end);
        }
    }
    rec.finish(evaluations)
}

/// One first-order-hold step x ← Φ x + Γ_a b_0 + Γ_b (b_1 − b_0) of `d` for n DOF (b has a
/// zero upper half: only the columns n..2n of Γ_a, Γ_b act), into `next`.
fn step(d: &Discrete, n: usize, x: &[f64], force: &[f64], next_force: &[f64], next: &mut [f64]) {
    let m = 2 * n;
    for (i, slot) in next.iter_mut().enumerate() {
        let mut v = dot(&d.phi[i * m..(i + 1) * m], x);
        let ga = &d.gamma_a[i * m + n..(i + 1) * m];
        let gb = &d.gamma_b[i * m + n..(i + 1) * m];
        for j in 0..n {
            v += ga[j] * force[j] + gb[j] * (next_force[j] - force[j]);
        }
        *slot = v;
    }
}

/// The stepping loop for any size.
fn run_dynamic(
    p: &Problem<'_>,
    out: &mut Response,
    d: &Discrete,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let (n, m) = (p.n, 2 * p.n);
    let mut rec = Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let (mut force, mut next_force) = (vec![0.0; n], vec![0.0; n]);
    let mut x = x0.to_vec();
    let mut next = vec![0.0; m];
    let t_end = steps as f64 * dt;
    let mut silent = p.forcing(
        0.0,
        p.span_after(0.0, t_end),
        &mut u,
        &mut u_dot,
        &mut force,
    );
    rec.push(0.0, &x, &u, &u_dot);
    let mut evaluations = 0;
    for piece in Pieces::new(p, dt, steps) {
        if rec.failed() {
            break;
        }
        let span = piece.span();
        if piece.after_breakpoint {
            silent = p.forcing(piece.start, span, &mut u, &mut u_dot, &mut force);
        }
        let t = piece.end(dt);
        let next_silent = p.forcing(t, span, &mut u, &mut u_dot, &mut next_force);
        if !piece.whole {
            step(
                &discretize(&p.a, m, piece.h),
                n,
                &x,
                &force,
                &next_force,
                &mut next,
            );
        } else if silent && next_silent {
            for (i, slot) in next.iter_mut().enumerate() {
                *slot = dot(&d.phi[i * m..(i + 1) * m], &x);
            }
        } else {
            step(d, n, &x, &force, &next_force, &mut next);
        }
        std::mem::swap(&mut x, &mut next);
        std::mem::swap(&mut force, &mut next_force);
        silent = next_silent;
        evaluations += 1;
        if piece.sample.is_some() {
            rec.push(t, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            p.knot(&mut rec, t, &x, span, t_end);
        }
    }
    rec.finish(evaluations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use roverdyn_excitation::Harmonic;
    use roverdyn_linear::LinearSystem;
    use roverdyn_model::Platform;

    #[test]
    fn fixed_and_dynamic_loops_agree() {
        let system = LinearSystem::from_platform(&Platform::paper()).unwrap();
        let road = Harmonic::uniform(6, 0.01, 31.0, 0.2).unwrap();
        let p = Problem::new(&system, &road);
        let x0 = [0.01, 0.0, 0.002, 0.0, 0.1, 0.0];
        let d = discretize(&p.a, 6, 1e-3);
        let mut a = Response::default();
        run_fixed::<6, 3>(&p, &mut a, &d, &x0, 1e-3, 500).unwrap();
        let mut b = Response::default();
        run_dynamic(&p, &mut b, &d, &x0, 1e-3, 500).unwrap();
        for k in 0..a.len() {
            for i in 0..3 {
                assert!((a.q(k)[i] - b.q(k)[i]).abs() <= 1e-15 + 1e-12 * b.q(k)[i].abs());
                assert!(
                    (a.q_ddot(k)[i] - b.q_ddot(k)[i]).abs() <= 1e-12 * (1.0 + b.q_ddot(k)[i].abs())
                );
            }
        }
    }
}
