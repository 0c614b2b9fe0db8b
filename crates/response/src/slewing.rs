//! The response while the tower slews: the linear time-varying system of docs/conventions.md
//! ("Turning tower") relative to the static equilibrium q_st,
//!
//! `M(t) x'' + (C + Ṁ + N − Nᵀ) x' + (K + Ṅ − P) x = B_u u + B_v u' + (b − ȧ) − (Ṅ − P) q_st`,
//!
//! with the terms of `roverdyn_lagrange::TurningTower` at every evaluation time.

use std::cell::RefCell;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use roverdyn_excitation::Slew;
use roverdyn_kinematics::Layout;
use roverdyn_lagrange::{SlewState, TimeVaryingTerms, TurningTower};
use roverdyn_linear::LinearSystem;

use crate::accounting::{Energies, cumulative, energy};
use crate::{Response, ResponseError};

/// A slewing tower: its prepared time-varying terms and its prescribed motion.
#[derive(Debug, Clone, Copy)]
pub struct Slewing<'a> {
    /// The tower's time-varying terms.
    pub tower: &'a TurningTower,
    /// ψ(t), ϑ(t).
    pub slew: &'a Slew,
}

impl Slewing<'_> {
    /// The tower's motion at t as the derivation needs it.
    #[must_use]
    pub fn state(&self, t: f64) -> SlewState {
        let (azimuth, elevation) = self.slew.state(t);
        SlewState { azimuth, elevation }
    }
}

/// The matrices of the time-varying system at one time, ready for x'' = M⁻¹(r − D x' − S x),
/// in flat row-major arrays for the hot loop.
struct At {
    /// The tower's motion these matrices belong to.
    state: SlewState,
    /// M(t).
    mass: Vec<f64>,
    /// Its Cholesky factor M = L Lᵀ, L lower triangular (L_ij at `i n + j`, zero above).
    factor: Vec<f64>,
    /// D = C + Ṁ + N − Nᵀ.
    damping: Vec<f64>,
    /// S = K + Ṅ − P.
    stiffness: Vec<f64>,
    /// The drives' part of r: (b − ȧ) − (Ṅ − P) q_st.
    drive: Vec<f64>,
    /// r with the road's B_u u + B_v u' at the prepared time.
    load: Vec<f64>,
}

/// Rows `first..n` of the Cholesky factor L of the row-major n × n matrix `m` = L Lᵀ into
/// `l` (row-major, lower triangle), the rows before `first` being in `l` already (they depend on
/// the rows of `m` before `first` only). False when `m` is not positive definite.
fn cholesky_rows(m: &[f64], l: &mut [f64], n: usize, first: usize) -> bool {
    for i in first..n {
        for j in 0..=i {
            let mut sum = m[i * n + j];
            for k in 0..j {
                sum -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                // Not positive, or NaN.
                if sum.is_nan() || sum <= 0.0 {
                    return false;
                }
                l[i * n + i] = sum.sqrt();
            } else {
                l[i * n + j] = sum / l[j * n + j];
            }
        }
    }
    true
}

/// Row-major copy of a matrix.
fn rows(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows() * m.ncols())
        .map(|k| m[(k / m.ncols(), k % m.ncols())])
        .collect()
}

/// What the time-varying right-hand side is made of, owned: a slewing run's [`Response`] keeps
/// it to compute q'' of its samples on first use.
#[derive(Debug, PartialEq)]
pub(crate) struct Equations {
    tower: TurningTower,
    slew: Slew,
    n: usize,
    inputs: usize,
    /// The constant parts of M (without the tower's rotational inertia), C and K, row-major.
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    /// B_u and B_v, row-major.
    bu: Vec<f64>,
    bv: Vec<f64>,
    q_static: DVector<f64>,
}

impl Equations {
    pub fn new(system: &LinearSystem, slewing: Slewing<'_>) -> Self {
        Self {
            tower: slewing.tower.clone(),
            slew: *slewing.slew,
            n: system.dof(),
            inputs: system.road_displacement_input().ncols(),
            mass: rows(slewing.tower.constant_mass()),
            damping: rows(system.damping()),
            stiffness: rows(system.stiffness()),
            bu: rows(system.road_displacement_input()),
            bv: rows(system.road_velocity_input()),
            q_static: system.static_equilibrium(),
        }
    }

    fn state(&self, t: f64) -> SlewState {
        Slewing {
            tower: &self.tower,
            slew: &self.slew,
        }
        .state(t)
    }

    /// q'' at every sample of `response` (whose road inputs are its recorded u, u'), from
    /// the time-varying equations.
    pub fn accelerations(self: &Arc<Self>, response: &Response) -> Vec<f64> {
        let ltv = Ltv::from(Arc::clone(self));
        let n = response.dof();
        let mut x = vec![0.0; 2 * n];
        let mut out = vec![0.0; 2 * n];
        let mut all = Vec::with_capacity(response.len() * n);
        for k in 0..response.len() {
            ltv.prepare(response.t[k], response.u(k), response.u_dot(k));
            x[..n].copy_from_slice(response.q(k));
            x[n..].copy_from_slice(response.q_dot(k));
            ltv.derivative(&x, &mut out);
            all.extend_from_slice(&out[n..]);
        }
        all
    }
}

/// The right-hand side of the time-varying system, with the matrices of the last time it was
/// asked for kept (an integrator evaluates several stages at one time).
pub(crate) struct Ltv {
    eq: Arc<Equations>,
    at: RefCell<Option<At>>,
}

impl From<Arc<Equations>> for Ltv {
    fn from(eq: Arc<Equations>) -> Self {
        Self {
            eq,
            at: RefCell::new(None),
        }
    }
}

impl Ltv {
    pub fn new(system: &LinearSystem, slewing: Slewing<'_>) -> Self {
        Self::from(Arc::new(Equations::new(system, slewing)))
    }

    /// The equations, to be kept by the response.
    pub fn equations(&self) -> Arc<Equations> {
        Arc::clone(&self.eq)
    }

    /// r = drive + B_u u + B_v u' into `load`.
    fn road_load(&self, drive: &[f64], u: &[f64], u_dot: &[f64], load: &mut [f64]) {
        // Compiled for the common numbers of suspensions (the loops unrolled) and for any.
        match self.eq.inputs {
            4 => self.road_load_sized::<4>(drive, u, u_dot, load),
            6 => self.road_load_sized::<6>(drive, u, u_dot, load),
            _ => self.road_load_sized::<0>(drive, u, u_dot, load),
        }
    }

    /// [`Ltv::road_load`] for `M` road inputs (0: any number).
    #[inline(always)]
    fn road_load_sized<const M: usize>(
        &self,
        drive: &[f64],
        u: &[f64],
        u_dot: &[f64],
        load: &mut [f64],
    ) {
        let m = if M == 0 { self.eq.inputs } else { M };
        let (u, u_dot) = (&u[..m], &u_dot[..m]);
        let rows = self.eq.bu.chunks_exact(m).zip(self.eq.bv.chunks_exact(m));
        for ((out, (bu, bv)), d) in load.iter_mut().zip(rows).zip(drive) {
            *out = d
                + bu.iter().zip(u).map(|(b, x)| b * x).sum::<f64>()
                + bv.iter().zip(u_dot).map(|(b, x)| b * x).sum::<f64>();
        }
    }

    /// Prepares the matrices at t with road inputs u, u'. M(t) is a sum of the constant
    /// positive definite part and the tower's positive semidefinite rotational inertia; should
    /// it still fail to factor, the derivative is NaN and the run ends with
    /// [`ResponseError::NonFinite`] at that time.
    ///
    /// The matrices depend on t only through the tower's motion: when that is the same as at
    /// the last call (before and after the slew, the tower is at rest at fixed angles) they are
    /// reused as they are, and only the road's part of the load is recomputed.
    pub fn prepare(&self, t: f64, u: &[f64], u_dot: &[f64]) {
        let state = self.eq.state(t);
        let mut at = self.at.borrow_mut();
        if let Some(same) = at.as_mut().filter(|a| a.state == state) {
            let mut load = std::mem::take(&mut same.load);
            self.road_load(&same.drive, u, u_dot, &mut load);
            same.load = load;
            return;
        }
        // Only the tower's 2 × 2 block changes: the buffers of the last evaluation keep the
        // constant parts, and the factor's rows before the block stay as they are.
        let block = self.eq.tower.block(&state);
        let eq = &*self.eq;
        let n = eq.n;
        let (mut next, first) = match at.take() {
            Some(last) => (last, block.coordinates[0].min(block.coordinates[1])),
            None => (
                At {
                    state,
                    mass: eq.mass.clone(),
                    factor: vec![0.0; n * n],
                    damping: eq.damping.clone(),
                    stiffness: eq.stiffness.clone(),
                    drive: vec![0.0; n],
                    load: vec![0.0; n],
                },
                0,
            ),
        };
        let g = block.coordinates;
        for i in 0..2 {
            let mut shift = 0.0;
            for j in 0..2 {
                let at = g[i] * n + g[j];
                next.mass[at] = eq.mass[at] + block.mass[i][j];
                next.damping[at] = eq.damping[at] + block.mass_rate[i][j] + block.gyroscopic[i][j];
                next.stiffness[at] = eq.stiffness[at] + block.stiffness_correction[i][j];
                shift += block.stiffness_correction[i][j] * eq.q_static[g[j]];
            }
            next.drive[g[i]] = block.load[i] - shift;
        }
        if !cholesky_rows(&next.mass, &mut next.factor, n, first) {
            return;
        }
        next.state = state;
        let mut with_road = std::mem::take(&mut next.load);
        self.road_load(&next.drive, u, u_dot, &mut with_road);
        next.load = with_road;
        *at = Some(next);
    }

    /// x' = (x', M⁻¹(r − D x' − S x)) into `out` with the matrices last prepared.
    pub fn derivative(&self, x: &[f64], out: &mut [f64]) {
        // Compiled for the common sizes (the loops unrolled) and for any size.
        match self.eq.n {
            6 => self.derivative_sized::<6>(x, out),
            9 => self.derivative_sized::<9>(x, out),
            12 => self.derivative_sized::<12>(x, out),
            _ => self.derivative_sized::<0>(x, out),
        }
    }

    /// [`Ltv::derivative`] for `N` coordinates (0: any number).
    #[inline(always)]
    fn derivative_sized<const N: usize>(&self, x: &[f64], out: &mut [f64]) {
        let n = if N == 0 { self.eq.n } else { N };
        let at = self.at.borrow();
        let Some(at) = at.as_ref() else {
            out.fill(f64::NAN);
            return;
        };
        let (q, v) = (&x[..n], &x[n..2 * n]);
        let (rates, accelerations) = out[..2 * n].split_at_mut(n);
        rates.copy_from_slice(v);
        // rhs = r − D v − S q, then L y = rhs and Lᵀ a = y in place.
        let (damping, stiffness) = (&at.damping[..n * n], &at.stiffness[..n * n]);
        let rows = damping.chunks_exact(n).zip(stiffness.chunks_exact(n));
        for ((out, (d, s)), r) in accelerations.iter_mut().zip(rows).zip(&at.load[..n]) {
            *out = r
                - d.iter().zip(v).map(|(a, b)| a * b).sum::<f64>()
                - s.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
        }
        let l = &at.factor[..n * n];
        for i in 0..n {
            let mut sum = accelerations[i];
            for j in 0..i {
                sum -= l[i * n + j] * accelerations[j];
            }
            accelerations[i] = sum / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut sum = accelerations[i];
            for j in i + 1..n {
                sum -= l[j * n + i] * accelerations[j];
            }
            accelerations[i] = sum / l[i * n + i];
        }
    }
}

/// The energy account of a slewing run (see [`Energies`]): T = ½ x'ᵀ M(t) x' with the mass
/// matrix at each sample's angles, and the work of the slewing drives
///
/// `drive_work = ∫ [x'ᵀ r(t) − ½ x'ᵀ Ṁ x' − x'ᵀ (Ṅ − P) x] dt`, r = (b − ȧ) − (Ṅ − P) q_st,
///
/// so that kinetic + elastic + dissipated − road_work − drive_work = E(0) (the gyroscopic
/// term does no work).
///
/// # Errors
/// [`ResponseError::Mismatch`] if the system, the layout or the tower is not the response's.
pub fn energy_slewing(
    system: &LinearSystem,
    layout: &Layout,
    response: &Response,
    slewing: &Slewing<'_>,
) -> Result<Energies, ResponseError> {
    let mut account = energy(system, layout, response)?;
    let tower_dof = slewing.tower.terms(&slewing.state(0.0)).mass.nrows();
    crate::accounting::fits(
        "the slewing tower",
        (tower_dof, system.road_displacement_input().ncols()),
        response,
    )?;
    let q_static = system.static_equilibrium();
    let mut power = Vec::with_capacity(response.len());
    let mut last: Option<(SlewState, TimeVaryingTerms)> = None;
    for k in 0..response.len() {
        // The terms of the last sample again while the tower's motion is the same.
        let state = slewing.state(response.t[k]);
        if last.as_ref().is_none_or(|(s, _)| *s != state) {
            last = Some((state, slewing.tower.terms(&state)));
        }
        let Some((_, terms)) = &last else {
            continue;
        };
        let x = DVector::from_column_slice(response.q(k));
        let v = DVector::from_column_slice(response.q_dot(k));
        account.kinetic[k] = 0.5 * v.dot(&(&terms.mass * &v));
        let r = &terms.load - &terms.stiffness_correction * &q_static;
        power.push(
            v.dot(&r)
                - 0.5 * v.dot(&(&terms.mass_rate * &v))
                - v.dot(&(&terms.stiffness_correction * &x)),
        );
    }
    account.drive_work = cumulative(&response.t, &power);
    Ok(account)
}

/// Newmark-β (β = ¼, γ = ½) on the time-varying system: at each new time t_{k+1},
/// (M + γΔt D + βΔt² S) a_{k+1} = r − D ṽ − S x̃ with the predictors
/// x̃ = x_k + Δt v_k + (½ − β)Δt² a_k, ṽ = v_k + (1 − γ)Δt a_k and D, S, r at t_{k+1};
/// steps are split at the road's breakpoints as in the frozen Newmark.
pub(crate) fn newmark(
    p: &crate::dense::Problem<'_>,
    ltv: &Ltv,
    out: &mut Response,
    x0: &[f64],
    dt: f64,
    steps: usize,
) -> Result<(), ResponseError> {
    use crate::integrators::{NEWMARK_BETA as BETA, NEWMARK_GAMMA as GAMMA};
    let n = p.n;
    let mut rec = crate::dense::Recorder::new(out, p, steps + 1);
    let (mut u, mut u_dot) = (vec![0.0; p.inputs], vec![0.0; p.inputs]);
    let mut x = x0.to_vec();
    let mut rate = vec![0.0; 2 * n];
    let t_end = steps as f64 * dt;
    p.road
        .inputs_within(0.0, p.span_after(0.0, t_end), &mut u, &mut u_dot);
    ltv.prepare(0.0, &u, &u_dot);
    ltv.derivative(&x, &mut rate);
    let mut a = DVector::from_column_slice(&rate[n..]);
    rec.push(0.0, &x, &u, &u_dot);
    let mut solves = 0;
    for piece in crate::dense::Pieces::new(p, dt, steps) {
        if rec.failed() {
            break;
        }
        let (h, span) = (piece.h, piece.span());
        if piece.after_breakpoint {
            // The road's load jumps here: the acceleration's right-hand limit.
            p.road.inputs_within(piece.start, span, &mut u, &mut u_dot);
            ltv.prepare(piece.start, &u, &u_dot);
            ltv.derivative(&x, &mut rate);
            a = DVector::from_column_slice(&rate[n..]);
        }
        let t = piece.end(dt);
        p.road.inputs_within(t, span, &mut u, &mut u_dot);
        ltv.prepare(t, &u, &u_dot);
        let q = DVector::from_column_slice(&x[..n]);
        let v = DVector::from_column_slice(&x[n..]);
        let predictor_v = &v + &a * ((1.0 - GAMMA) * h);
        let predictor_q = &q + &v * h + &a * ((0.5 - BETA) * h * h);
        let a_new = {
            let at = ltv.at.borrow();
            let Some(at) = at.as_ref() else {
                return Err(ResponseError::NonFinite { t });
            };
            let matrix = |a: &[f64]| DMatrix::from_row_slice(n, n, a);
            let l = DMatrix::from_row_slice(n, n, &at.factor);
            let (damping, stiffness) = (matrix(&at.damping), matrix(&at.stiffness));
            let effective =
                &l * l.transpose() + &damping * (GAMMA * h) + &stiffness * (BETA * h * h);
            let rhs = DVector::from_column_slice(&at.load)
                - &damping * &predictor_v
                - &stiffness * &predictor_q;
            effective
                .lu()
                .solve(&rhs)
                .ok_or(ResponseError::NonFinite { t })?
        };
        let q = predictor_q + &a_new * (BETA * h * h);
        let v = predictor_v + &a_new * (GAMMA * h);
        a = a_new;
        x[..n].copy_from_slice(q.as_slice());
        x[n..].copy_from_slice(v.as_slice());
        solves += 1;
        if piece.sample.is_some() {
            rec.push(t, &x, &u, &u_dot);
        }
        if piece.knot_at_end() {
            p.knot(&mut rec, t, &x, span, t_end);
        }
    }
    rec.finish(solves)
}
