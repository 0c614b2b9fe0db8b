//! The equations of motion while the tower slews ([`Slewing`]): the linear time-varying system
//! of docs/conventions.md ("Turning tower") relative to the static equilibrium q_st,
//!
//! `M(t) x'' + (C + Ṁ + N − Nᵀ) x' + (K + Ṅ − P) x = B_u u + B_v u' + (b − ȧ) − (Ṅ − P) q_st`,
//!
//! with the terms of `roverdyn_lagrange::TurningTower` at every evaluation time: the
//! [`RightHandSide`] of [`crate::simulate_slewing`].

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use roverdyn_excitation::Slew;
use roverdyn_lagrange::{SlewState, TurningTower};
use roverdyn_linear::LinearSystem;

use crate::error::ResponseError;
use crate::rhs::{ImplicitStep, RightHandSide, RoadInputs};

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
    /// The tower's coordinates and, in their rows and columns, Ṁ and Ṅ − P (the drives'
    /// power, [`RightHandSide::drive_power`]).
    coordinates: [usize; 2],
    mass_rate: [[f64; 2]; 2],
    stiffness_correction: [[f64; 2]; 2],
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

/// `v` := (L Lᵀ)⁻¹ `v` for the row-major lower-triangular factor `l` (n × n): L y = v, then
/// Lᵀ x = y, in place.
#[inline(always)]
fn solve_factored(l: &[f64], n: usize, v: &mut [f64]) {
    for i in 0..n {
        let mut sum = v[i];
        for j in 0..i {
            sum -= l[i * n + j] * v[j];
        }
        v[i] = sum / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut sum = v[i];
        for j in i + 1..n {
            sum -= l[j * n + i] * v[j];
        }
        v[i] = sum / l[i * n + i];
    }
}

/// Row-major copy of a matrix.
fn rows(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows() * m.ncols())
        .map(|k| m[(k / m.ncols(), k % m.ncols())])
        .collect()
}

/// What the time-varying right-hand side is made of, owned: a slewing run's
/// [`crate::Response`] keeps it to compute q'' of its samples on first use.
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

    /// r = drive + B_u u + B_v u' into `load`.
    fn road_load(&self, drive: &[f64], u: &[f64], u_dot: &[f64], load: &mut [f64]) {
        // Compiled for the common numbers of suspensions (the loops unrolled) and for any.
        match self.inputs {
            4 => self.road_load_sized::<4>(drive, u, u_dot, load),
            6 => self.road_load_sized::<6>(drive, u, u_dot, load),
            _ => self.road_load_sized::<0>(drive, u, u_dot, load),
        }
    }

    /// [`Equations::road_load`] for `M` road inputs (0: any number).
    #[inline(always)]
    fn road_load_sized<const M: usize>(
        &self,
        drive: &[f64],
        u: &[f64],
        u_dot: &[f64],
        load: &mut [f64],
    ) {
        let m = if M == 0 { self.inputs } else { M };
        let (u, u_dot) = (&u[..m], &u_dot[..m]);
        let rows = self.bu.chunks_exact(m).zip(self.bv.chunks_exact(m));
        for ((out, (bu, bv)), d) in load.iter_mut().zip(rows).zip(drive) {
            *out = d
                + bu.iter().zip(u).map(|(b, x)| b * x).sum::<f64>()
                + bv.iter().zip(u_dot).map(|(b, x)| b * x).sum::<f64>();
        }
    }

    /// The matrices at t with road inputs u, u' into `at`, reusing what `at` holds. M(t) is a
    /// sum of the constant positive definite part and the tower's positive semidefinite
    /// rotational inertia; should it still fail to factor, `at` is left empty (the derivative
    /// is then NaN and the run ends with [`ResponseError::NonFinite`] at that time).
    ///
    /// The matrices depend on t only through the tower's motion: when that is the same as in
    /// `at` (before and after the slew, the tower is at rest at fixed angles) they are reused
    /// as they are, and only the road's part of the load is recomputed.
    fn prepare(&self, at: &mut Option<At>, t: f64, u: &[f64], u_dot: &[f64]) {
        let state = self.state(t);
        if let Some(same) = at.as_mut().filter(|a| a.state == state) {
            let mut load = std::mem::take(&mut same.load);
            self.road_load(&same.drive, u, u_dot, &mut load);
            same.load = load;
            return;
        }
        // Only the tower's 2 × 2 block changes: the buffers of the last evaluation keep the
        // constant parts, and the factor's rows before the block stay as they are.
        let block = self.tower.block(&state);
        let n = self.n;
        let (mut next, first) = match at.take() {
            Some(last) => (last, block.coordinates[0].min(block.coordinates[1])),
            None => (
                At {
                    state,
                    mass: self.mass.clone(),
                    factor: vec![0.0; n * n],
                    damping: self.damping.clone(),
                    stiffness: self.stiffness.clone(),
                    drive: vec![0.0; n],
                    coordinates: block.coordinates,
                    mass_rate: [[0.0; 2]; 2],
                    stiffness_correction: [[0.0; 2]; 2],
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
                next.mass[at] = self.mass[at] + block.mass[i][j];
                next.damping[at] =
                    self.damping[at] + block.mass_rate[i][j] + block.gyroscopic[i][j];
                next.stiffness[at] = self.stiffness[at] + block.stiffness_correction[i][j];
                shift += block.stiffness_correction[i][j] * self.q_static[g[j]];
            }
            next.drive[g[i]] = block.load[i] - shift;
        }
        next.coordinates = g;
        next.mass_rate = block.mass_rate;
        next.stiffness_correction = block.stiffness_correction;
        if !cholesky_rows(&next.mass, &mut next.factor, n, first) {
            return;
        }
        next.state = state;
        let mut with_road = std::mem::take(&mut next.load);
        self.road_load(&next.drive, u, u_dot, &mut with_road);
        next.load = with_road;
        *at = Some(next);
    }
}

/// The right-hand side of the time-varying system, with the matrices of the last time it was
/// prepared for kept (an integrator evaluates several stages at one time).
pub(crate) struct SlewingSystem {
    eq: Arc<Equations>,
    at: Option<At>,
    /// u = u' = 0, the inputs of a road that never moves.
    zeros: Vec<f64>,
}

impl From<Arc<Equations>> for SlewingSystem {
    fn from(eq: Arc<Equations>) -> Self {
        let zeros = vec![0.0; eq.inputs];
        Self {
            eq,
            at: None,
            zeros,
        }
    }
}

impl SlewingSystem {
    pub fn new(system: &LinearSystem, slewing: Slewing<'_>) -> Self {
        Self::from(Arc::new(Equations::new(system, slewing)))
    }

    /// The equations, to be kept by the response.
    pub fn equations(&self) -> Arc<Equations> {
        Arc::clone(&self.eq)
    }

    /// [`RightHandSide::derivative`] for `N` coordinates (0: any number).
    #[inline(always)]
    fn derivative_sized<const N: usize>(&self, x: &[f64], out: &mut [f64]) {
        let n = if N == 0 { self.eq.n } else { N };
        let Some(at) = self.at.as_ref() else {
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
        solve_factored(&at.factor[..n * n], n, accelerations);
    }
}

impl crate::contact::Wrapped for SlewingSystem {
    fn road_inputs(&self) -> usize {
        self.eq.inputs
    }

    /// By the factor L Lᵀ of M(t) at the prepared time (NaN where it did not factor).
    fn solve_mass(&self, v: &mut [f64]) {
        let n = self.eq.n;
        let Some(at) = self.at.as_ref() else {
            v.fill(f64::NAN);
            return;
        };
        solve_factored(&at.factor[..n * n], n, v);
    }

    /// (M + γh D + βh² S) a = `rhs` with the matrices at the prepared time (the step's end,
    /// prepared by the implicit acceleration just taken).
    fn implicit_solve(
        &mut self,
        step: ImplicitStep<'_>,
        rhs: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        let h = step.h;
        let Some(at) = self.at.as_ref() else {
            return Err(ResponseError::ImplicitMatrix { h });
        };
        self.effective(at, step)
            .lu()
            .solve(rhs)
            .ok_or(ResponseError::ImplicitMatrix { h })
    }
}

impl RightHandSide for SlewingSystem {
    fn dof(&self) -> usize {
        self.eq.n
    }

    /// The slew's start and end, where its jerk jumps.
    fn breakpoints(&self) -> Vec<f64> {
        self.eq.slew.breakpoints().to_vec()
    }

    fn prepare(&mut self, t: f64, road: RoadInputs<'_>) {
        let (u, u_dot) = road.unwrap_or((&self.zeros, &self.zeros));
        self.eq.prepare(&mut self.at, t, u, u_dot);
    }

    /// x' = (x', M⁻¹(r − D x' − S x)) with the matrices last prepared.
    fn derivative(&self, x: &[f64], out: &mut [f64]) {
        // Compiled for the common sizes (the loops unrolled) and for any size.
        match self.eq.n {
            6 => self.derivative_sized::<6>(x, out),
            9 => self.derivative_sized::<9>(x, out),
            12 => self.derivative_sized::<12>(x, out),
            _ => self.derivative_sized::<0>(x, out),
        }
    }

    /// x'ᵀ r − ½ x'ᵀ Ṁ x' − x'ᵀ (Ṅ − P) x over the tower's rows and columns (the only ones
    /// where these terms live), with the matrices last prepared; NaN where they could not be.
    fn drive_power(&self, x: &[f64]) -> f64 {
        let Some(at) = self.at.as_ref() else {
            return f64::NAN;
        };
        let n = self.eq.n;
        let g = at.coordinates;
        let (q, v) = (&x[..n], &x[n..2 * n]);
        let mut power = 0.0;
        for i in 0..2 {
            let mut inertia = 0.0;
            let mut stiffness = 0.0;
            for j in 0..2 {
                inertia += at.mass_rate[i][j] * v[g[j]];
                stiffness += at.stiffness_correction[i][j] * q[g[j]];
            }
            power += v[g[i]] * (at.drive[g[i]] - 0.5 * inertia - stiffness);
        }
        power
    }

    /// (M + γh D + βh² S) a = r − D ṽ − S q̃ with D, S, r at t, by LU.
    fn implicit_acceleration(
        &mut self,
        t: f64,
        road: RoadInputs<'_>,
        step: ImplicitStep<'_>,
    ) -> Result<DVector<f64>, ResponseError> {
        self.prepare(t, road);
        let n = self.eq.n;
        let Some(at) = self.at.as_ref() else {
            return Err(ResponseError::NonFinite { t });
        };
        let matrix = |a: &[f64]| DMatrix::from_row_slice(n, n, a);
        let (damping, stiffness) = (matrix(&at.damping), matrix(&at.stiffness));
        let effective = self.effective(at, step);
        let rhs =
            DVector::from_column_slice(&at.load) - &damping * step.q_dot - &stiffness * step.q;
        effective
            .lu()
            .solve(&rhs)
            .ok_or(ResponseError::NonFinite { t })
    }
}

impl SlewingSystem {
    /// The implicit step's matrix M + γh D + βh² S at the matrices `at`.
    fn effective(&self, at: &At, step: ImplicitStep<'_>) -> DMatrix<f64> {
        let (n, h) = (self.eq.n, step.h);
        let matrix = |a: &[f64]| DMatrix::from_row_slice(n, n, a);
        let l = DMatrix::from_row_slice(n, n, &at.factor);
        let (damping, stiffness) = (matrix(&at.damping), matrix(&at.stiffness));
        &l * l.transpose() + &damping * (step.gamma * h) + &stiffness * (step.beta * h * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constant::ConstantSystem;
    use roverdyn_model::Platform;

    /// A slew that stands still at the model's frozen angles describes the constant system:
    /// the two implementations of the trait, each with its own arithmetic, agree on x', on
    /// q'' and on Newmark's implicit acceleration, with road inputs and without (`None` after
    /// inputs means zero inputs, not the last ones), to 1e-12 of the largest component.
    #[test]
    fn a_slew_standing_still_is_the_constant_system() {
        let file =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tower.toml");
        let platform = Platform::from_toml_file(file).unwrap();
        let system = LinearSystem::from_platform(&platform).unwrap();
        let tower = TurningTower::new(&platform).unwrap();
        let slew = Slew::new((0.0, 0.0), (0.0, 0.0), 0.5, 1.0).unwrap();
        let slewing = Slewing {
            tower: &tower,
            slew: &slew,
        };
        let mut moving = SlewingSystem::new(&system, slewing);
        let mut constant = ConstantSystem::new(&system);
        let (n, inputs) = (system.dof(), constant.inputs);
        let wave = |len: usize, scale: f64, phase: f64| -> Vec<f64> {
            (0..len)
                .map(|i| scale * (0.731 * (i as f64 + phase)).sin())
                .collect()
        };
        let x = wave(2 * n, 0.01, 1.0);
        let (u, u_dot) = (wave(inputs, 0.005, 2.0), wave(inputs, 0.05, 3.0));
        let (q, v) = (
            DVector::from_column_slice(&x[..n]),
            DVector::from_column_slice(&x[n..]),
        );
        let close = |a: &[f64], b: &[f64], what: &str| {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (p, r)) in a.iter().zip(b).enumerate() {
                assert!((p - r).abs() <= 1e-12 * scale, "{what} {i}: {p} vs {r}");
            }
        };
        for t in [0.0, 0.9, 2.0] {
            for road in [None, Some((&u[..], &u_dot[..]))] {
                let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
                moving.prepare(t, road);
                constant.prepare(t, road);
                moving.derivative(&x, &mut a);
                constant.derivative(&x, &mut b);
                close(&a, &b, "x'");
                let a = moving.acceleration(t, road, &q, &v).unwrap();
                let b = constant.acceleration(t, road, &q, &v).unwrap();
                close(a.as_slice(), b.as_slice(), "q''");
                let step = ImplicitStep {
                    h: 1e-3,
                    beta: 0.25,
                    gamma: 0.5,
                    q: &q,
                    q_dot: &v,
                };
                let a = moving.implicit_acceleration(t, road, step).unwrap();
                let b = constant.implicit_acceleration(t, road, step).unwrap();
                close(a.as_slice(), b.as_slice(), "implicit q''");
            }
        }
    }
}
