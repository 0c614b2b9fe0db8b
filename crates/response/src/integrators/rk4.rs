//! The classical Runge–Kutta method of order 4 with a fixed step, and its stability limit.

use nalgebra::{Complex, Schur};
use roverdyn_linear::LinearSystem;

use crate::audit::{Audit, INTEGRALS, add_weighted};
use crate::error::ResponseError;
use crate::events::{Events, hermite};
use crate::problem::Problem;
use crate::rhs::RightHandSide;
use crate::samples::Response;

/// The largest stable RK4 step for eigenvalue λ: the boundary of |R(hλ)| ≤ 1 along the ray,
/// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, by bisection.
fn rk4_limit(lambda: Complex<f64>) -> f64 {
    let r = |h: f64| {
        let z = lambda * h;
        (Complex::new(1.0, 0.0) + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
    };
    let scale = lambda.norm();
    if scale == 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 3.2 / scale);
    if r(hi) <= 1.0 {
        return hi;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if r(mid) <= 1.0 + 1e-15 {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// Checks Δt against the RK4 stability limit of every eigenvalue of A.
pub(crate) fn check_rk4_step(system: &LinearSystem, dt: f64) -> Result<(), ResponseError> {
    let a = system.state_space().a;
    if a.iter().any(|v| !v.is_finite()) {
        return Err(ResponseError::Rk4Overflow { dt });
    }
    let eigenvalues = Schur::new(a).complex_eigenvalues();
    if eigenvalues
        .iter()
        .any(|l| !(l.re.is_finite() && l.im.is_finite()))
    {
        return Err(ResponseError::Rk4Overflow { dt });
    }
    let (limit, eigenvalue) = eigenvalues.iter().map(|&l| (rk4_limit(l), l.norm())).fold(
        (f64::INFINITY, 0.0),
        |acc, x| if x.0 < acc.0 { x } else { acc },
    );
    if dt > limit {
        return Err(ResponseError::StabilityLimit {
            method: "rk4",
            dt,
            limit,
            eigenvalue,
        });
    }
    Ok(())
}

/// RK4's weights b = (1, 2, 2, 1)/6.
const RK4_WEIGHTS: [f64; 4] = [1.0 / 6.0, 2.0 / 6.0, 2.0 / 6.0, 1.0 / 6.0];

/// RK4 over `steps` output intervals of `dt` (the caller has checked the stability limit). An
/// output interval with road breakpoints inside is split there ([`crate::grid::Pieces`]);
/// after a breakpoint the first stage is evaluated again with the inputs' right-hand limit.
/// The equations' own breakpoints split the step too (nothing restarts there). With an
/// audit, the energy integrals take the stages' rates with RK4's weights.
pub(crate) fn rk4<E: RightHandSide, Q: Audit>(
    p: &mut Problem<'_, E, Q>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let splits = p.splits();
    let (equations, road, mut rec, audit) = p.split_audited(out, steps + 1);
    let m = 2 * equations.dof();
    // The audit's rates at the four stages, and the integrals so far.
    let mut rates = [[0.0; INTEGRALS]; 4];
    let mut w = [0.0; INTEGRALS];
    let (mut u, mut u_dot) = (vec![0.0; road.inputs()], vec![0.0; road.inputs()]);
    let mut x = x0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
    );
    let silent = road.silent;
    // The rates at state `x`, `equations` prepared with the inputs in `u`, `u_dot`.
    let at = |equations: &E, x: &[f64], u: &[f64], u_dot: &[f64]| {
        audit.rates(equations, x, (!silent).then_some((u, u_dot)))
    };
    let mut events = Events::of(equations, m, road.inputs());
    road.prepare(equations, 0.0, road.span_after(0.0), &mut u, &mut u_dot);
    if events.active() {
        equations.start_modes(&x);
    }
    equations.derivative(&x, &mut k1);
    if Q::ACTIVE {
        rates[0] = at(equations, &x, &u, &u_dot);
        rec.integrals(&w);
    }
    rec.push(0.0, &x, &u, &u_dot);
    let mut evaluations = 1;
    // One RK4 step from (t, x) over h with k1 = f(t, x): x and k1 become the step's end and
    // f there, `rates` the audit's at the four stages.
    let step = |equations: &mut E,
                (t, h): (f64, f64),
                span: (f64, f64),
                x: &mut [f64],
                [k1, k2, k3, k4, tmp]: [&mut Vec<f64>; 5],
                (u, u_dot): (&mut [f64], &mut [f64]),
                rates: &mut [[f64; INTEGRALS]; 4]| {
        for i in 0..m {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        road.prepare(equations, t + 0.5 * h, span, u, u_dot);
        equations.derivative(tmp, k2);
        if Q::ACTIVE {
            rates[1] = at(equations, tmp, u, u_dot);
        }
        for i in 0..m {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        equations.derivative(tmp, k3);
        if Q::ACTIVE {
            rates[2] = at(equations, tmp, u, u_dot);
        }
        for i in 0..m {
            tmp[i] = x[i] + h * k3[i];
        }
        road.prepare(equations, t + h, span, u, u_dot);
        equations.derivative(tmp, k4);
        if Q::ACTIVE {
            rates[3] = at(equations, tmp, u, u_dot);
        }
        for i in 0..m {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        equations.derivative(x, k1);
    };
    // A step's start (x, f) while events are looked for along it.
    let (mut x_start, mut f_start) = (vec![0.0; m], vec![0.0; m]);
    for piece in road.pieces(dt, steps, &splits) {
        if rec.failed() {
            break;
        }
        let (t, h, span) = (piece.start, piece.h, piece.span());
        if piece.after_breakpoint {
            road.prepare(equations, t, span, &mut u, &mut u_dot);
            equations.derivative(&x, &mut k1);
            evaluations += 1;
            if Q::ACTIVE {
                rates[0] = at(equations, &x, &u, &u_dot);
            }
        }
        // k1 holds f(t, x) from the previous step. With events, the step is split at each
        // one located on its cubic Hermite interpolant: the part up to it taken again, the
        // mode changed, the rest taken from there.
        let (mut t_now, mut h_now) = (t, h);
        loop {
            if events.active() {
                x_start.copy_from_slice(&x);
                f_start.copy_from_slice(&k1);
            }
            let buffers = [&mut k1, &mut k2, &mut k3, &mut k4, &mut tmp];
            step(
                equations,
                (t_now, h_now),
                span,
                &mut x,
                buffers,
                (&mut u, &mut u_dot),
                &mut rates,
            );
            evaluations += 4;
            if events.active() {
                let path = |theta: f64, out: &mut [f64]| {
                    hermite(theta, h_now, (&x_start, &f_start), (&x, &k1), out);
                };
                let found = events.locate(
                    equations,
                    road,
                    (t_now, h_now),
                    &path,
                    &[(0.5, None), (1.0, None)],
                );
                if let Some(theta) = found {
                    x.copy_from_slice(&x_start);
                    k1.copy_from_slice(&f_start);
                    let before = theta * h_now;
                    if Events::at_start(theta, h_now, t_now, dt) {
                        events.cross_at_once(equations, t_now)?;
                    } else {
                        let buffers = [&mut k1, &mut k2, &mut k3, &mut k4, &mut tmp];
                        step(
                            equations,
                            (t_now, before),
                            span,
                            &mut x,
                            buffers,
                            (&mut u, &mut u_dot),
                            &mut rates,
                        );
                        evaluations += 4;
                        if Q::ACTIVE {
                            add_weighted(&mut w, before, &rates, &RK4_WEIGHTS);
                        }
                        events.cross(equations);
                        events.advanced();
                        t_now += before;
                        // (Never below zero: the event may sit on the step's end.)
                        h_now = (piece.end(dt) - t_now).max(0.0);
                    }
                    road.prepare(equations, t_now, span, &mut u, &mut u_dot);
                    equations.derivative(&x, &mut k1);
                    evaluations += 1;
                    if Q::ACTIVE {
                        rates[0] = at(equations, &x, &u, &u_dot);
                    }
                    continue;
                }
                events.advanced();
            }
            break;
        }
        if Q::ACTIVE {
            add_weighted(&mut w, h_now, &rates, &RK4_WEIGHTS);
            rates[0] = at(equations, &x, &u, &u_dot);
        }
        if let Some(k) = piece.sample {
            if Q::ACTIVE {
                rec.integrals(&w);
            }
            rec.push(k as f64 * dt, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            road.knot(&mut rec, t + h, &x, span);
        }
    }
    rec.finish(evaluations)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_limit_on_the_axes() {
        // Imaginary axis: 2√2; negative real axis: 2.785293563…
        assert!((rk4_limit(Complex::new(0.0, 1.0)) - 2.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!((rk4_limit(Complex::new(-1.0, 0.0)) - 2.785_293_563_405_282).abs() < 1e-9);
    }
}
