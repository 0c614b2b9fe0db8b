//! Newmark-β with β = ¼, γ = ½ (average acceleration): implicit, unconditionally stable for
//! linear systems, second order.

use nalgebra::DVector;

use crate::audit::{Audit, INTEGRALS, add_weighted};
use crate::error::ResponseError;
use crate::events::{Events, hermite};
use crate::problem::Excitation;
use crate::problem::Problem;
use crate::rhs::{ImplicitStep, RightHandSide};
use crate::samples::Response;

/// Newmark's β of the average-acceleration method.
const BETA: f64 = 0.25;
/// Newmark's γ of the average-acceleration method.
const GAMMA: f64 = 0.5;

/// Newmark-β in acceleration form: over each step of length h, with the predictors
/// q̃ = q_k + h v_k + (½ − β) h² a_k and ṽ = v_k + (1 − γ) h a_k, the acceleration a_{k+1} at
/// the step's end t_{k+1} solves the equations of motion there with
/// q_{k+1} = q̃ + β h² a_{k+1}, v_{k+1} = ṽ + γ h a_{k+1}
/// ([`RightHandSide::implicit_acceleration`]: for a linear system
/// (M + γh D + βh² S) a_{k+1} = r(t_{k+1}) − D ṽ − S q̃). Steps are split at the road's
/// breakpoints ([`crate::grid::Pieces`]), after which the acceleration restarts from the
/// inputs' right-hand limit, and at the equations' own (nothing restarts there). With an
/// audit, the energy integrals take the rates at the step's ends by the trapezoidal rule (the
/// method's own second order).
pub(crate) fn newmark<E: RightHandSide, Q: Audit>(
    p: &mut Problem<'_, E, Q>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let splits = p.splits();
    let (equations, road, mut rec, audit) = p.split_audited(out, steps + 1);
    let n = equations.dof();
    let (mut u, mut u_dot) = (vec![0.0; road.inputs()], vec![0.0; road.inputs()]);
    let mut q = DVector::from_column_slice(&x0[..n]);
    let mut v = DVector::from_column_slice(&x0[n..]);
    let inputs = road.read(0.0, road.span_after(0.0), &mut u, &mut u_dot);
    let mut events = Events::of(equations, 2 * n, road.inputs());
    if events.active() {
        let x0: Vec<f64> = q.iter().chain(v.iter()).copied().collect();
        equations.prepare(0.0, inputs);
        equations.start_modes(&x0);
    }
    let inputs = road.read(0.0, road.span_after(0.0), &mut u, &mut u_dot);
    let mut a = equations.acceleration(0.0, inputs, &q, &v)?;
    let mut x = vec![0.0; 2 * n];
    let write = |x: &mut Vec<f64>, q: &DVector<f64>, v: &DVector<f64>| {
        x[..n].copy_from_slice(q.as_slice());
        x[n..].copy_from_slice(v.as_slice());
    };
    write(&mut x, &q, &v);
    // The audit's rates at the step's start and end, and the integrals so far.
    let mut rates = [[0.0; INTEGRALS]; 2];
    let mut w = [0.0; INTEGRALS];
    if Q::ACTIVE {
        rates[0] = audit.rates(equations, &x, inputs);
        rec.integrals(&w);
    }
    rec.push(0.0, &x, &u, &u_dot);
    let mut solves = 0;
    for piece in road.pieces(dt, steps, &splits) {
        if rec.failed() {
            break;
        }
        let (h, span) = (piece.h, piece.span());
        if piece.after_breakpoint {
            // The load jumps here, and with it the acceleration: its right-hand limit.
            let inputs = road.read(piece.start, span, &mut u, &mut u_dot);
            a = equations.acceleration(piece.start, inputs, &q, &v)?;
            if Q::ACTIVE {
                write(&mut x, &q, &v);
                rates[0] = audit.rates(equations, &x, inputs);
            }
        }
        let end = piece.end(dt);
        // With events, the step is split at each one located on the cubic Hermite
        // interpolant of (q, v) and (v, a): the part up to it taken again, the mode changed,
        // the acceleration restarted there (the element's force may jump), the rest taken
        // from there.
        let mut t_now = piece.start;
        // Whether the step is still whole (no event split it): its own h and end, bit for bit.
        let mut whole = true;
        loop {
            // (Never below zero: the event may sit on the step's end.)
            let h_now = if whole { h } else { (end - t_now).max(0.0) };
            let t_end = if whole { end } else { t_now + h_now };
            let (q_new, v_new, a_new) = newmark_step(
                equations,
                road,
                (t_end, h_now),
                span,
                (&q, &v, &a),
                (&mut u, &mut u_dot),
            )?;
            solves += 1;
            if events.active() {
                let (q0, v0, a0) = (q.as_slice(), v.as_slice(), a.as_slice());
                let (q1, v1, a1) = (q_new.as_slice(), v_new.as_slice(), a_new.as_slice());
                let path = |theta: f64, out: &mut [f64]| {
                    let (oq, ov) = out.split_at_mut(n);
                    hermite(theta, h_now, (q0, v0), (q1, v1), oq);
                    hermite(theta, h_now, (v0, a0), (v1, a1), ov);
                };
                let found = events.locate(
                    equations,
                    road,
                    (t_now, h_now),
                    &path,
                    &[(0.5, None), (1.0, None)],
                );
                if let Some(theta) = found {
                    if Events::at_start(theta, h_now, t_now, dt) {
                        events.cross_at_once(equations, t_now)?;
                    } else {
                        let before = theta * h_now;
                        let t_event = t_now + before;
                        let (q_e, v_e, a_e) = newmark_step(
                            equations,
                            road,
                            (t_event, before),
                            span,
                            (&q, &v, &a),
                            (&mut u, &mut u_dot),
                        )?;
                        solves += 1;
                        if Q::ACTIVE {
                            write(&mut x, &q_e, &v_e);
                            let inputs = (!road.silent).then_some((&u[..], &u_dot[..]));
                            rates[1] = audit.rates(equations, &x, inputs);
                            add_weighted(&mut w, before, &rates, &[0.5, 0.5]);
                        }
                        (q, v) = (q_e, v_e);
                        let _ = a_e;
                        events.cross(equations);
                        events.advanced();
                        t_now = t_event;
                        whole = false;
                    }
                    // The acceleration in the new mode.
                    let inputs = road.read(t_now, span, &mut u, &mut u_dot);
                    a = equations.acceleration(t_now, inputs, &q, &v)?;
                    if Q::ACTIVE {
                        write(&mut x, &q, &v);
                        rates[0] = audit.rates(equations, &x, inputs);
                    }
                    continue;
                }
                events.advanced();
            }
            (q, v, a) = (q_new, v_new, a_new);
            if Q::ACTIVE {
                // The equations were prepared at the step's end by its implicit solve.
                write(&mut x, &q, &v);
                let inputs = (!road.silent).then_some((&u[..], &u_dot[..]));
                rates[1] = audit.rates(equations, &x, inputs);
                add_weighted(&mut w, h_now, &rates, &[0.5, 0.5]);
                rates[0] = rates[1];
            }
            break;
        }
        if Q::ACTIVE && piece.sample.is_some() {
            rec.integrals(&w);
        }
        if piece.sample.is_some() || piece.knot_at_end() {
            write(&mut x, &q, &v);
        }
        if piece.sample.is_some() {
            rec.push(end, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            road.knot(&mut rec, end, &x, span);
        }
    }
    rec.finish(solves)
}

/// q, q', q'' at the end of a step.
type Kinematic = (DVector<f64>, DVector<f64>, DVector<f64>);

/// One Newmark step over h ending at `end` from (q, v, a): the step's end (q, v, a), the
/// inputs read at `end` within `span` into `u`, `u_dot`.
fn newmark_step<E: RightHandSide>(
    equations: &mut E,
    road: &Excitation<'_>,
    (end, h): (f64, f64),
    span: (f64, f64),
    (q, v, a): (&DVector<f64>, &DVector<f64>, &DVector<f64>),
    (u, u_dot): (&mut [f64], &mut [f64]),
) -> Result<Kinematic, ResponseError> {
    let predictor_v = v + a * ((1.0 - GAMMA) * h);
    let predictor_q = q + v * h + a * ((0.5 - BETA) * h * h);
    let step = ImplicitStep {
        h,
        beta: BETA,
        gamma: GAMMA,
        q: &predictor_q,
        q_dot: &predictor_v,
    };
    let inputs = road.read(end, span, u, u_dot);
    let a_new = equations.implicit_acceleration(end, inputs, step)?;
    let q_new = predictor_q + &a_new * (BETA * h * h);
    let v_new = predictor_v + &a_new * (GAMMA * h);
    Ok((q_new, v_new, a_new))
}
