//! Time integrators: classical RK4, Dormand–Prince 5(4) with dense output, Newmark-β.

use nalgebra::{Complex, DVector, Schur};
use roverdyn_linear::LinearSystem;

use crate::dense::{Pieces, Problem, Recorder};
use crate::{Response, ResponseError};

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
    let eigenvalues = Schur::new(a).complex_eigenvalues();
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

pub(crate) fn rk4(
    p: &Problem<'_>,
    out: &mut Response,
    system: &LinearSystem,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    check_rk4_step(system, dt)?;
    rk4_unchecked(p, out, x0, dt, steps)
}

/// RK4 without the stability check (the caller made it). An output interval with road
/// breakpoints inside is split there ([`Pieces`]); after a breakpoint the first stage is
/// evaluated again with the inputs' right-hand limit.
pub(crate) fn rk4_unchecked(
    p: &Problem<'_>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    let (n, m) = (p.n, 2 * p.n);
    let mut rec = Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let mut force = vec![0.0; n];
    let mut x = x0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
    );
    let t_end = steps as f64 * dt;
    p.forcing(
        0.0,
        p.span_after(0.0, t_end),
        &mut u,
        &mut u_dot,
        &mut force,
    );
    p.derivative(&x, &force, &mut k1);
    rec.push(0.0, &x, &u, &u_dot);
    let mut evaluations = 1;
    for piece in Pieces::new(p, dt, steps) {
        if rec.failed() {
            break;
        }
        let (t, h, span) = (piece.start, piece.h, piece.span());
        if piece.after_breakpoint {
            p.forcing(t, span, &mut u, &mut u_dot, &mut force);
            p.derivative(&x, &force, &mut k1);
            evaluations += 1;
        }
        // k1 holds f(t, x) from the previous step.
        for i in 0..m {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        p.forcing(t + 0.5 * h, span, &mut u, &mut u_dot, &mut force);
        p.derivative(&tmp, &force, &mut k2);
        for i in 0..m {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        p.derivative(&tmp, &force, &mut k3);
        for i in 0..m {
            tmp[i] = x[i] + h * k3[i];
        }
        p.forcing(t + h, span, &mut u, &mut u_dot, &mut force);
        p.derivative(&tmp, &force, &mut k4);
        for i in 0..m {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        p.derivative(&x, &force, &mut k1);
        evaluations += 4;
        if let Some(k) = piece.sample {
            rec.push(k as f64 * dt, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            p.knot(&mut rec, t + h, &x, span, t_end);
        }
    }
    rec.finish(evaluations)
}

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

/// The first of the ascending `breakpoints` after t (beyond rounding: a step that landed on
/// one is past it).
pub(crate) fn next_breakpoint(breakpoints: &[f64], t: f64) -> Option<&f64> {
    let threshold = t * (1.0 + 1e-15) + f64::MIN_POSITIVE;
    breakpoints.get(breakpoints.partition_point(|&b| b <= threshold))
}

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

/// Dormand–Prince 5(4) with dense output; `tolerances` = (rtol, atol). The step is shortened to
/// land on every time in `breakpoints` (ascending), so no step crosses one.
pub(crate) fn dopri5(
    p: &Problem<'_>,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
    (rtol, atol): (f64, f64),
    breakpoints: &[f64],
) -> Result<(), ResponseError> {
    let (n, m) = (p.n, 2 * p.n);
    let t_end = steps as f64 * dt;
    let mut rec = Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let mut force = vec![0.0; n];
    // The seven stage derivatives k_j, one after the other (k_j at j m .. (j + 1) m).
    let mut k = vec![0.0; 7 * m];
    let mut x = x0.to_vec();
    let mut stage = vec![0.0; m];
    let mut x_new = vec![0.0; m];
    let mut sample = vec![0.0; m];
    // The dense output's coefficients of the last accepted step (see below).
    let mut dense = vec![0.0; 4 * m];
    let mut f =
        |t: f64, span: (f64, f64), x: &[f64], out: &mut [f64], u: &mut [f64], ud: &mut [f64]| {
            p.forcing(t, span, u, ud, &mut force);
            p.derivative(x, &force, out);
        };
    // The slew's breakpoints and the road's, merged.
    let breakpoints = roverdyn_excitation::sorted_breakpoints(
        breakpoints.iter().chain(&p.breakpoints).copied().collect(),
    );
    let breakpoints = breakpoints.as_slice();
    let after = |t: f64| {
        (
            t,
            next_breakpoint(breakpoints, t).map_or(t_end, |&b| b.max(t)),
        )
    };
    f(0.0, after(0.0), &x, &mut k[..m], &mut u, &mut u_dot);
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
                t + C[s] * h_step,
                span,
                &stage,
                &mut rest[..m],
                &mut u,
                &mut u_dot,
            );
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
            let t_new = t + h_step;
            // Dense output for every sample inside (t, t_new]: the continuous extension's
            // coefficients (ydiff, bspl, r4, r5 per component) once per step with a sample.
            let has_sample =
                next_sample <= steps && next_sample as f64 * dt <= t_new * (1.0 + 1e-15);
            if has_sample {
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
            while next_sample <= steps && next_sample as f64 * dt <= t_new * (1.0 + 1e-15) {
                let ts = (next_sample as f64 * dt).min(t_new);
                let theta = (ts - t) / h_step;
                let theta1 = 1.0 - theta;
                let (ydiff, rest) = dense.split_at(m);
                let (bspl, rest) = rest.split_at(m);
                let (r4, r5) = rest.split_at(m);
                for i in 0..m {
                    sample[i] = x[i]
                        + theta
                            * (ydiff[i] + theta1 * (bspl[i] + theta * (r4[i] + theta1 * r5[i])));
                }
                // The inputs at the sample (q'' follows from them and the state).
                p.inputs(ts, &mut u, &mut u_dot);
                rec.push(ts, &sample, &u, &u_dot);
                next_sample += 1;
            }
            x.copy_from_slice(&x_new);
            let lands_on = |list: &[f64]| {
                next_breakpoint(list, t).is_some_and(|&b| {
                    (b - t_new).abs() <= 1e-15 * t_new.abs().max(f64::MIN_POSITIVE)
                })
            };
            let on_breakpoint = lands_on(breakpoints);
            // A knot on a road breakpoint, and after every step inside a bump (see `Piece`);
            // the slew's breakpoints are no kinks of the road.
            if lands_on(&p.breakpoints) || p.road.max_step(t, t_new) < dt {
                p.knot(&mut rec, t_new, &x, (t, t_new), t_end);
            }
            if on_breakpoint {
                // The inputs jump here: the first stage of the next step takes their
                // right-hand limit, not the last stage's left-hand one.
                f(t_new, after(t_new), &x, &mut k[..m], &mut u, &mut u_dot);
                evaluations += 1;
            } else {
                k.copy_within(6 * m.., 0);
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

/// Newmark's β of the average-acceleration method.
pub(crate) const NEWMARK_BETA: f64 = 0.25;
/// Newmark's γ of the average-acceleration method.
pub(crate) const NEWMARK_GAMMA: f64 = 0.5;

/// Newmark-β with β = ¼, γ = ½ (average acceleration), in acceleration form:
/// (M + γΔt C + βΔt² K) a_{k+1} = w_{k+1} − C (v_k + (1−γ)Δt a_k) − K (x_k + Δt v_k + (½−β)Δt² a_k),
/// then x_{k+1} = x_k + Δt v_k + Δt² ((½−β) a_k + β a_{k+1}), v_{k+1} = v_k + Δt ((1−γ) a_k + γ a_{k+1}).
pub(crate) fn newmark(
    p: &Problem<'_>,
    out: &mut Response,
    system: &LinearSystem,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    use self::{NEWMARK_BETA as BETA, NEWMARK_GAMMA as GAMMA};
    let n = p.n;
    let (mm, cc, kk) = (system.mass(), system.damping(), system.stiffness());
    let bu = system.road_displacement_input();
    let bv = system.road_velocity_input();
    let effective = |h: f64| (mm + cc * (GAMMA * h) + kk * (BETA * h * h)).cholesky();
    let Some(factor) = effective(dt) else {
        return Err(ResponseError::NotPositive {
            key: "dt",
            value: dt,
        });
    };
    let mut rec = Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let load = |u: &[f64], ud: &[f64]| {
        bu * DVector::from_column_slice(u) + bv * DVector::from_column_slice(ud)
    };
    let mut q = DVector::from_column_slice(&x0[..n]);
    let mut v = DVector::from_column_slice(&x0[n..]);
    let t_end = steps as f64 * dt;
    p.road
        .inputs_within(0.0, p.span_after(0.0, t_end), &mut u, &mut u_dot);
    let Some(m_factor) = mm.clone().cholesky() else {
        return Err(ResponseError::NotPositive {
            key: "mass",
            value: f64::NAN,
        });
    };
    let mut a = m_factor.solve(&(load(&u, &u_dot) - cc * &v - kk * &q));
    let mut x = vec![0.0; 2 * n];
    let write = |x: &mut Vec<f64>, q: &DVector<f64>, v: &DVector<f64>| {
        x[..n].copy_from_slice(q.as_slice());
        x[n..].copy_from_slice(v.as_slice());
    };
    write(&mut x, &q, &v);
    rec.push(0.0, &x, &u, &u_dot);
    let mut solves = 0;
    for piece in Pieces::new(p, dt, steps) {
        if rec.failed() {
            break;
        }
        let (h, span) = (piece.h, piece.span());
        if piece.after_breakpoint {
            // The load jumps here, and with it the acceleration: its right-hand limit.
            p.road.inputs_within(piece.start, span, &mut u, &mut u_dot);
            a = m_factor.solve(&(load(&u, &u_dot) - cc * &v - kk * &q));
        }
        let end = piece.end(dt);
        p.road.inputs_within(end, span, &mut u, &mut u_dot);
        let predictor_v = &v + &a * ((1.0 - GAMMA) * h);
        let predictor_q = &q + &v * h + &a * ((0.5 - BETA) * h * h);
        let rhs = load(&u, &u_dot) - cc * &predictor_v - kk * &predictor_q;
        let a_new = if piece.whole {
            factor.solve(&rhs)
        } else {
            effective(h)
                .ok_or(ResponseError::NotPositive {
                    key: "dt",
                    value: h,
                })?
                .solve(&rhs)
        };
        q = predictor_q + &a_new * (BETA * h * h);
        v = predictor_v + &a_new * (GAMMA * h);
        a = a_new;
        solves += 1;
        if piece.sample.is_some() || piece.knot_at_end() {
            write(&mut x, &q, &v);
        }
        if let Some(k) = piece.sample {
            rec.push(k as f64 * dt, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            p.knot(&mut rec, end, &x, span, t_end);
        }
    }
    rec.finish(solves)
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
