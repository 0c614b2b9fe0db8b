//! The exact discretization of the constant system: matrix exponential with first-order hold
//! on the inputs (its own route: it needs constant coefficients).

use nalgebra::DMatrix;

use crate::constant::{ConstantSystem, dot};
use crate::error::ResponseError;
use crate::problem::{Excitation, Problem};
use crate::samples::Response;

/// The constant system's state forcing at t (see [`ConstantSystem::forcing`]) with the road's
/// inputs there read into `u`, `u_dot`: whether it is zero.
fn forcing(
    system: &ConstantSystem<'_>,
    road: &Excitation<'_>,
    t: f64,
    span: (f64, f64),
    (u, u_dot): (&mut [f64], &mut [f64]),
    force: &mut [f64],
) -> bool {
    system.forcing(road.read(t, span, u, u_dot), force)
}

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

/// The exact method over `steps` output intervals of `dt`, steps split at the road's
/// breakpoints (a split step's matrices made for its length).
pub(crate) fn run(
    p: &mut Problem<'_, ConstantSystem<'_>>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let discrete = discretize(&p.equations.a, 2 * p.equations.n, dt);
    if p.equations.n == 3 {
        run_fixed::<6, 3>(p, out, &discrete, x0, dt, steps)
    } else {
        run_dynamic(p, out, &discrete, x0, dt, steps)
    }
}

/// The stepping loop on fixed-size arrays (state size `M` = 2 `N`), which the compiler
/// unrolls: the hot path for the 3-DOF platform.
fn run_fixed<const M: usize, const N: usize>(
    p: &mut Problem<'_, ConstantSystem<'_>>,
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
    let (system, road, mut rec) = p.split(out, steps + 1);
    let system = &*system;
    let (mut u, mut u_dot) = (vec![0.0; road.inputs()], vec![0.0; road.inputs()]);
    let (mut force, mut next_force) = ([0.0; N], [0.0; N]);
    let mut x: [f64; M] = std::array::from_fn(|i| x0[i]);
    let inputs = (&mut u[..], &mut u_dot[..]);
    let mut silent = forcing(system, road, 0.0, road.span_after(0.0), inputs, &mut force);
    rec.push_array::<N>(0.0, &x[..N], &x[N..], &u, &u_dot);
    if road.silent && !rec.streaming() {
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
    for piece in road.pieces(dt, steps, &[]) {
        if rec.failed() {
            break;
        }
        let span = piece.span();
        if piece.after_breakpoint {
            let inputs = (&mut u[..], &mut u_dot[..]);
            silent = forcing(system, road, piece.start, span, inputs, &mut force);
        }
        let t = piece.end(dt);
        let inputs = (&mut u[..], &mut u_dot[..]);
        let next_silent = forcing(system, road, t, span, inputs, &mut next_force);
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
                &discretize(&system.a, M, piece.h),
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
            road.knot(&mut rec, t, &x, span);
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
    p: &mut Problem<'_, ConstantSystem<'_>>,
    out: &mut Response,
    d: &Discrete,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let (system, road, mut rec) = p.split(out, steps + 1);
    let system = &*system;
    let (n, m) = (system.n, 2 * system.n);
    let (mut u, mut u_dot) = (vec![0.0; road.inputs()], vec![0.0; road.inputs()]);
    let (mut force, mut next_force) = (vec![0.0; n], vec![0.0; n]);
    let mut x = x0.to_vec();
    let mut next = vec![0.0; m];
    let inputs = (&mut u[..], &mut u_dot[..]);
    let mut silent = forcing(system, road, 0.0, road.span_after(0.0), inputs, &mut force);
    rec.push(0.0, &x, &u, &u_dot);
    let mut evaluations = 0;
    for piece in road.pieces(dt, steps, &[]) {
        if rec.failed() {
            break;
        }
        let span = piece.span();
        if piece.after_breakpoint {
            let inputs = (&mut u[..], &mut u_dot[..]);
            silent = forcing(system, road, piece.start, span, inputs, &mut force);
        }
        let t = piece.end(dt);
        let inputs = (&mut u[..], &mut u_dot[..]);
        let next_silent = forcing(system, road, t, span, inputs, &mut next_force);
        if !piece.whole {
            step(
                &discretize(&system.a, m, piece.h),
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
            road.knot(&mut rec, t, &x, span);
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
        let mut p = Problem::new(ConstantSystem::new(&system), &road, None, 0.5);
        let x0 = [0.01, 0.0, 0.002, 0.0, 0.1, 0.0];
        let d = discretize(&p.equations.a, 6, 1e-3);
        let mut a = Response::default();
        a.set_equations(&p.equations, None, &[]);
        run_fixed::<6, 3>(&mut p, &mut a, &d, &x0, 1e-3, 500).unwrap();
        let mut b = Response::default();
        b.set_equations(&p.equations, None, &[]);
        run_dynamic(&mut p, &mut b, &d, &x0, 1e-3, 500).unwrap();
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
