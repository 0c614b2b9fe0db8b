//! Dormand–Prince 5(4): adaptive steps under error control (rtol, atol), landing on every
//! breakpoint, with Hairer's 4th-order dense output at the output times.

use crate::audit::{Audit, INTEGRALS, add_weighted};
use crate::error::ResponseError;
use crate::events::Events;
use crate::grid::next_breakpoint;
use crate::problem::Problem;
use crate::rhs::RightHandSide;
use crate::samples::Response;

// Dormand–Prince 5(4) coefficients (Dormand & Prince 1980; Hairer, Nørsett, Wanner, Solving
// ODEs I, Table 5.2) and Hairer's dense-output coefficients (routine DOPRI5, CONTD5).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights minus 4th-order weights (the error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Smallest step dopri5 accepts, relative to the output interval.
const MIN_RELATIVE_STEP: f64 = 1e-14;

/// Most dopri5 steps (accepted or rejected) a run may take: this many…
pub const DOPRI5_BASE_STEPS: usize = 1_000_000;
/// …plus this many per output interval. An ordinary run takes a few steps per interval or
/// fewer; beyond the limit the tolerances or the excitation cannot be met in any reasonable
/// time (the fuzzing campaign found a run heading for ~10¹⁴ steps), and the run stops with
/// [`ResponseError::TooManySteps`] instead of computing for hours.
pub const DOPRI5_STEPS_PER_INTERVAL: usize = 1000;

/// `out` = Σ_j w_j k_j over the seven stage derivatives laid one after the other in `k`,
/// summed in j order for every component.
fn weighted_sum(k: &[f64], w: &[f64; 7], out: &mut [f64]) {
    out.fill(0.0);
    for (kj, wj) in k.chunks_exact(out.len()).zip(w) {
        for (o, v) in out.iter_mut().zip(kj) {
            *o += wj * v;
        }
    }
}

/// The dense output at fraction θ of the step from `x` with coefficients `dense` (ydiff, bspl,
/// r4, r5, each `x.len()` long) into `out`.
fn dense_at(dense: &[f64], x: &[f64], theta: f64, out: &mut [f64]) {
    let m = x.len();
    let theta1 = 1.0 - theta;
    let (ydiff, rest) = dense.split_at(m);
    let (bspl, rest) = rest.split_at(m);
    let (r4, r5) = rest.split_at(m);
    for i in 0..m {
        out[i] = x[i] + theta * (ydiff[i] + theta1 * (bspl[i] + theta * (r4[i] + theta1 * r5[i])));
    }
}

/// The audit's integrals at fraction θ of the step from `w` with dense coefficients `dense`.
fn dense_integrals(
    dense: &[[f64; INTEGRALS]; 4],
    w: &[f64; INTEGRALS],
    theta: f64,
) -> [f64; INTEGRALS] {
    let theta1 = 1.0 - theta;
    let [ydiff, bspl, r4, r5] = dense;
    std::array::from_fn(|c| {
        w[c] + theta * (ydiff[c] + theta1 * (bspl[c] + theta * (r4[c] + theta1 * r5[c])))
    })
}

/// Dormand–Prince 5(4) with dense output; `tolerances` = (rtol, atol). The step is shortened to
/// land on every breakpoint of the road and of the equations, so no step crosses one.
///
/// With an audit, the energy integrals are carried as four more components of the state
/// that the error control does not see: their rates at every stage, the 5th-order weights for
/// each accepted step, and the same dense output at the samples inside it.
pub(crate) fn dopri5<E: RightHandSide, Q: Audit>(
    p: &mut Problem<'_, E, Q>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
    (rtol, atol): (f64, f64),
) -> Result<(), ResponseError> {
    let t_end = steps as f64 * dt;
    let (equations, road, mut rec, audit) = p.split_audited(out, steps + 1);
    let m = 2 * equations.dof();
    // The audit's rates at the seven stages, the integrals at the step's start and end, and
    // their dense output's coefficients (as `dense` below) and value at a sample.
    let mut rates = [[0.0; INTEGRALS]; 7];
    let (mut w, mut w_new) = ([0.0; INTEGRALS], [0.0; INTEGRALS]);
    let mut w_dense = [[0.0; INTEGRALS]; 4];
    let (mut u, mut u_dot) = (vec![0.0; road.inputs()], vec![0.0; road.inputs()]);
    // The seven stage derivatives k_j, one after the other (k_j at j m .. (j + 1) m).
    let mut k = vec![0.0; 7 * m];
    let mut x = x0.to_vec();
    let mut stage = vec![0.0; m];
    let mut x_new = vec![0.0; m];
    let mut sample = vec![0.0; m];
    // The dense output's coefficients of the last accepted step (see below).
    let mut dense = vec![0.0; 4 * m];
    // The equations' breakpoints and the road's, merged.
    let breakpoints = roverdyn_excitation::sorted_breakpoints(
        equations
            .breakpoints()
            .iter()
            .chain(&road.breakpoints)
            .copied()
            .collect(),
    );
    let f = |equations: &mut E,
             t: f64,
             span: (f64, f64),
             x: &[f64],
             out: &mut [f64],
             (u, ud): (&mut [f64], &mut [f64]),
             rate: &mut [f64; INTEGRALS]| {
        let inputs = road.read(t, span, u, ud);
        equations.prepare(t, inputs);
        equations.derivative(x, out);
        if Q::ACTIVE {
            *rate = audit.rates(equations, x, inputs);
        }
    };
    let breakpoints = breakpoints.as_slice();
    let after = |t: f64| {
        (
            t,
            next_breakpoint(breakpoints, t).map_or(t_end, |&b| b.max(t)),
        )
    };
    // The switching functions of a piecewise-linear system: each event is located on the
    // dense output of the step that crosses it, and the step ends there.
    let mut events = Events::of(equations, m, road.inputs());
    // The inputs (u, u') read for stages 1–6 of the step, for its switching functions.
    let inputs = road.inputs();
    let mut stage_inputs = vec![0.0; 6 * 2 * inputs];
    if events.active() {
        road.prepare(equations, 0.0, after(0.0), &mut u, &mut u_dot);
        equations.start_modes(&x);
    }
    f(
        equations,
        0.0,
        after(0.0),
        &x,
        &mut k[..m],
        (&mut u[..], &mut u_dot[..]),
        &mut rates[0],
    );
    if Q::ACTIVE {
        rec.integrals(&w);
    }
    rec.push(0.0, &x, &u, &u_dot);
    let mut evaluations = 1;
    let scale = |a: f64, b: f64| atol + rtol * a.abs().max(b.abs());
    // Initial step (Hairer, Nørsett, Wanner II.4).
    let d0 = (x.iter().map(|v| (v / scale(*v, *v)).powi(2)).sum::<f64>() / m as f64).sqrt();
    let d1 = (k[..m]
        .iter()
        .zip(&x)
        .map(|(f, v)| (f / scale(*v, *v)).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    let mut h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h = h.min(dt);
    let (mut t, mut next_sample) = (0.0, 1usize);
    let mut factor_limit = 10.0;
    let limit = DOPRI5_BASE_STEPS.saturating_add(DOPRI5_STEPS_PER_INTERVAL.saturating_mul(steps));
    let mut taken = 0usize;
    while next_sample <= steps && !rec.failed() {
        taken += 1;
        if taken > limit {
            return Err(ResponseError::TooManySteps {
                t,
                limit,
                samples: steps,
                rtol,
                atol,
            });
        }
        if h < MIN_RELATIVE_STEP * dt.max(t) {
            return Err(ResponseError::StepTooSmall {
                t,
                step: h,
                rtol,
                atol,
            });
        }
        let mut h_step = h.min(t_end - t).max(f64::MIN_POSITIVE);
        if let Some(&b) = next_breakpoint(breakpoints, t) {
            h_step = h_step.min(b - t);
        }
        if events.active() && equations.blind_to_switching() {
            // The switching functions read the road where the dynamics does not (a wheel in
            // the air): no step longer than the output interval or than the road resolves,
            // so that the checks along it see every crossing.
            h_step = h_step.min(dt).min(road.max_step(t, t + h_step));
        }
        for s in 1..7 {
            // stage = x + h Σ_{j<s} A_sj k_j, accumulated in j order for every component.
            stage.copy_from_slice(&x);
            let (done, rest) = k.split_at_mut(s * m);
            for (j, kj) in done.chunks_exact(m).enumerate() {
                let a = h_step * A[s][j];
                for (y, kji) in stage.iter_mut().zip(kj) {
                    *y += a * kji;
                }
            }
            let span = (t, t + h_step);
            f(
                equations,
                t + C[s] * h_step,
                span,
                &stage,
                &mut rest[..m],
                (&mut u[..], &mut u_dot[..]),
                &mut rates[s],
            );
            if events.active() && !road.silent {
                // The stage's inputs, for the switching functions at its time.
                let slot = &mut stage_inputs[(s - 1) * 2 * inputs..s * 2 * inputs];
                slot[..inputs].copy_from_slice(&u);
                slot[inputs..].copy_from_slice(&u_dot);
            }
        }
        evaluations += 6;
        // Stage 7 was evaluated at the 5th-order solution itself (FSAL).
        x_new.copy_from_slice(&stage);
        // The error estimate h Σ_j E_j k_j (in `sample`, free until the dense output).
        weighted_sum(&k, &E, &mut sample);
        let mut err = 0.0;
        for ((e, a), b) in sample.iter().zip(&x).zip(&x_new) {
            err += (e * h_step / scale(*a, *b)).powi(2);
        }
        let err = (err / m as f64).sqrt();
        // A non-finite stage (the forcing or the state overflowed) gives a NaN error estimate,
        // under which no step size would ever be accepted or rejected sensibly: stop here.
        if !err.is_finite() {
            return Err(ResponseError::NonFinite { t });
        }
        if err <= 1.0 {
            let mut t_new = t + h_step;
            // Dense output for every sample inside (t, t_new]: the continuous extension's
            // coefficients (ydiff, bspl, r4, r5 per component) once per step with a sample
            // (every step while events are looked for).
            let has_sample =
                next_sample <= steps && next_sample as f64 * dt <= t_new * (1.0 + 1e-15);
            let dense_needed = has_sample || events.active();
            if dense_needed {
                let (ydiff, rest) = dense.split_at_mut(m);
                let (bspl, rest) = rest.split_at_mut(m);
                let (r4, r5) = rest.split_at_mut(m);
                weighted_sum(&k, &D, r5);
                let (first, last) = (&k[..m], &k[6 * m..]);
                for i in 0..m {
                    ydiff[i] = x_new[i] - x[i];
                    bspl[i] = h_step * first[i] - ydiff[i];
                    r5[i] *= h_step;
                    r4[i] = ydiff[i] - h_step * last[i] - bspl[i];
                }
            }
            if Q::ACTIVE {
                w_new = w;
                add_weighted(&mut w_new, h_step, &rates, &A[6]);
                if dense_needed {
                    let [ydiff, bspl, r4, r5] = &mut w_dense;
                    *r5 = [0.0; INTEGRALS];
                    add_weighted(r5, h_step, &rates, &D);
                    for c in 0..INTEGRALS {
                        ydiff[c] = w_new[c] - w[c];
                        bspl[c] = h_step * rates[0][c] - ydiff[c];
                        r4[c] = ydiff[c] - h_step * rates[6][c] - bspl[c];
                    }
                }
            }
            // The first event along the step's dense output: the step then ends there, the
            // state and the integrals being the dense output's at the event.
            let mut event = false;
            if events.active() {
                let path = |theta: f64, out: &mut [f64]| dense_at(&dense, &x, theta, out);
                // At the stages' times, whose inputs were read for the stages (stage 6 at
                // the step's end, as stage 7).
                let stored = |s: usize| Some(&stage_inputs[(s - 1) * 2 * inputs..s * 2 * inputs]);
                let checks = [
                    (C[1], stored(1)),
                    (C[2], stored(2)),
                    (C[3], stored(3)),
                    (C[4], stored(4)),
                    (1.0, stored(6)),
                ];
                let found = events.locate(equations, road, (t, h_step), &path, &checks);
                if let Some(theta) = found {
                    if Events::at_start(theta, h_step, t, dt) {
                        // Crossed where the run stands: the mode changes, the step is
                        // taken again in the new one.
                        events.cross_at_once(equations, t)?;
                        f(
                            equations,
                            t,
                            after(t),
                            &x,
                            &mut k[..m],
                            (&mut u[..], &mut u_dot[..]),
                            &mut rates[0],
                        );
                        evaluations += 1;
                        continue;
                    }
                    if theta < 1.0 {
                        t_new = t + theta * h_step;
                        dense_at(&dense, &x, theta, &mut x_new);
                        if Q::ACTIVE {
                            w_new = dense_integrals(&w_dense, &w, theta);
                        }
                    }
                    event = true;
                }
            }
            while next_sample <= steps && next_sample as f64 * dt <= t_new * (1.0 + 1e-15) {
                let ts = (next_sample as f64 * dt).min(t_new);
                let theta = (ts - t) / h_step;
                dense_at(&dense, &x, theta, &mut sample);
                if Q::ACTIVE {
                    rec.integrals(&dense_integrals(&w_dense, &w, theta));
                }
                // The inputs at the sample (q'' follows from them and the state).
                road.sample_inputs(ts, &mut u, &mut u_dot);
                rec.push(ts, &sample, &u, &u_dot);
                next_sample += 1;
            }
            x.copy_from_slice(&x_new);
            w = w_new;
            let lands_on = |list: &[f64]| {
                next_breakpoint(list, t).is_some_and(|&b| {
                    (b - t_new).abs() <= 1e-15 * t_new.abs().max(f64::MIN_POSITIVE)
                })
            };
            let on_breakpoint = lands_on(breakpoints);
            // A knot on a road breakpoint, and after every step inside a bump (see `Piece`);
            // the equations' breakpoints are no kinks of the road.
            if lands_on(&road.breakpoints) || road.max_step(t, t_new) < dt {
                road.knot(&mut rec, t_new, &x, (t, t_new));
            }
            if event {
                // On the located event: the mode changes here.
                events.cross(equations);
            }
            events.advanced();
            if on_breakpoint || event {
                // The inputs jump here (or the mode changed): the first stage of the next step
                // takes their right-hand limit, not the last stage's left-hand one.
                f(
                    equations,
                    t_new,
                    after(t_new),
                    &x,
                    &mut k[..m],
                    (&mut u[..], &mut u_dot[..]),
                    &mut rates[0],
                );
                evaluations += 1;
            } else {
                k.copy_within(6 * m.., 0);
                rates[0] = rates[6];
            }
            t = t_new;
            let factor = (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, factor_limit);
            h = h_step * factor;
            factor_limit = 10.0;
        } else {
            h = h_step * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
            factor_limit = 1.0;
        }
    }
    rec.finish(evaluations)
}
