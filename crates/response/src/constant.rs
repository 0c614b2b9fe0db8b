//! The constant system x' = A x + \[0; M⁻¹(B_u u + B_v u')\] of the platform at rest (frozen
//! tower angles) in flat row-major arrays for the hot loops: the [`RightHandSide`] of
//! [`crate::simulate`], and the matrices of the exact method.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};
use roverdyn_linear::LinearSystem;

use crate::error::ResponseError;
use crate::rhs::{ImplicitStep, RightHandSide, RoadInputs};

/// A constant linear system, its first-order form in row-major arrays, and the load at the
/// last prepared time.
pub(crate) struct ConstantSystem<'a> {
    system: &'a LinearSystem,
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
    /// The lower half of b, M⁻¹(B_u u + B_v u'), at the last prepared time.
    force: Vec<f64>,
    /// Whether `force` is zero (a road that never moves then costs nothing to prepare).
    unforced: bool,
    /// u = u' = 0, for the load of a road that never moves.
    zeros: Vec<f64>,
    /// M = L Lᵀ, for the acceleration (factored on first use).
    mass_factor: Option<Cholesky<f64, Dyn>>,
    /// The implicit step's matrix M + γh C + βh² K, factored, for the (h, γ, β) of the last
    /// step (bit patterns): a run's whole output intervals share it.
    implicit: Option<([u64; 3], Cholesky<f64, Dyn>)>,
}

impl<'a> ConstantSystem<'a> {
    pub fn new(system: &'a LinearSystem) -> Self {
        let ss = system.state_space();
        let n = system.dof();
        let inputs = ss.road_displacement_input.ncols();
        let rows = |m: &DMatrix<f64>, r0: usize, nr: usize| {
            let mut out = Vec::with_capacity(nr * m.ncols());
            for r in r0..r0 + nr {
                out.extend(m.row(r).iter());
            }
            out
        };
        Self {
            system,
            n,
            inputs,
            a: rows(&ss.a, 0, 2 * n),
            bu: rows(&ss.road_displacement_input, n, n),
            bv: rows(&ss.road_velocity_input, n, n),
            force: vec![0.0; n],
            unforced: true,
            zeros: vec![0.0; inputs],
            mass_factor: None,
            implicit: None,
        }
    }

    /// The lower n rows of A (row-major): q'' = A_lower x + M⁻¹(B_u u + B_v u').
    pub fn lower(&self) -> &[f64] {
        &self.a[self.n * 2 * self.n..]
    }

    /// The state forcing's lower half M⁻¹(B_u u + B_v u') of the road's inputs into `force`
    /// (length n); whether it is zero (a road that never moves leaves `force` as it is).
    pub fn forcing(&self, road: RoadInputs<'_>, force: &mut [f64]) -> bool {
        forcing(&self.bu, &self.bv, self.inputs, road, force)
    }

    /// B_u u + B_v u' (not divided by M), for the second-order form.
    fn load(&self, road: RoadInputs<'_>) -> DVector<f64> {
        let (u, u_dot) = road.unwrap_or((&self.zeros, &self.zeros));
        self.system.road_displacement_input() * DVector::from_column_slice(u)
            + self.system.road_velocity_input() * DVector::from_column_slice(u_dot)
    }
}

/// [`ConstantSystem::forcing`] on the rows `bu`, `bv` (N = `inputs` columns).
fn forcing(bu: &[f64], bv: &[f64], inputs: usize, road: RoadInputs<'_>, force: &mut [f64]) -> bool {
    let Some((u, u_dot)) = road else {
        return true;
    };
    let silent = u.iter().chain(u_dot.iter()).all(|v| *v == 0.0);
    if silent {
        force.fill(0.0);
    } else {
        for (i, f) in force.iter_mut().enumerate() {
            let row_u = &bu[i * inputs..(i + 1) * inputs];
            let row_v = &bv[i * inputs..(i + 1) * inputs];
            *f = dot(row_u, u) + dot(row_v, u_dot);
        }
    }
    silent
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl RightHandSide for ConstantSystem<'_> {
    fn dof(&self) -> usize {
        self.n
    }

    fn prepare(&mut self, _t: f64, road: RoadInputs<'_>) {
        if road.is_some() {
            self.unforced = forcing(&self.bu, &self.bv, self.inputs, road, &mut self.force);
        } else if !self.unforced {
            self.force.fill(0.0);
            self.unforced = true;
        }
    }

    /// x' = A x + \[0; force\].
    fn derivative(&self, x: &[f64], out: &mut [f64]) {
        let m = 2 * self.n;
        for (i, o) in out.iter_mut().enumerate() {
            let row = &self.a[i * m..(i + 1) * m];
            *o = dot(row, x)
                + if i >= self.n {
                    self.force[i - self.n]
                } else {
                    0.0
                };
        }
    }

    /// q'' = M⁻¹(B_u u + B_v u' − C q' − K q), by the Cholesky factor of M.
    fn acceleration(
        &mut self,
        _t: f64,
        road: RoadInputs<'_>,
        q: &DVector<f64>,
        q_dot: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        let s = self.system;
        let rhs = self.load(road) - s.damping() * q_dot - s.stiffness() * q;
        if self.mass_factor.is_none() {
            self.mass_factor = s.mass().clone().cholesky();
        }
        let Some(factor) = &self.mass_factor else {
            return Err(ResponseError::NotPositive {
                key: "mass",
                value: f64::NAN,
            });
        };
        Ok(factor.solve(&rhs))
    }

    /// (M + γh C + βh² K) a = B_u u + B_v u' − C ṽ − K q̃; the matrix's factor is kept for the
    /// next step of the same length.
    #[inline]
    fn implicit_acceleration(
        &mut self,
        _t: f64,
        road: RoadInputs<'_>,
        step: ImplicitStep<'_>,
    ) -> Result<DVector<f64>, ResponseError> {
        let s = self.system;
        let rhs = self.load(road) - s.damping() * step.q_dot - s.stiffness() * step.q;
        self.implicit_solve(step, &rhs)
    }
}

impl ConstantSystem<'_> {
    /// The solution a of (M + γh C + βh² K) a = `rhs` for the step's (h, β, γ); the matrix's
    /// factor is kept for the next step of the same length.
    pub(crate) fn implicit_solve(
        &mut self,
        step: ImplicitStep<'_>,
        rhs: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        let s = self.system;
        let (h, beta, gamma) = (step.h, step.beta, step.gamma);
        let key = [h.to_bits(), beta.to_bits(), gamma.to_bits()];
        if !matches!(&self.implicit, Some((k, _)) if *k == key) {
            let matrix = s.mass() + s.damping() * (gamma * h) + s.stiffness() * (beta * h * h);
            self.implicit = matrix.cholesky().map(|factor| (key, factor));
        }
        let Some((_, factor)) = &self.implicit else {
            return Err(ResponseError::ImplicitMatrix { h });
        };
        Ok(factor.solve(rhs))
    }

    /// M⁻¹ v by the kept Cholesky factor of M (NaN when it is not kept or M does not factor).
    pub(crate) fn solve_mass_kept(&self, v: &DVector<f64>) -> DVector<f64> {
        match &self.mass_factor {
            Some(factor) => factor.solve(v),
            None => DVector::from_element(v.len(), f64::NAN),
        }
    }

    /// M⁻¹ v, by the Cholesky factor of M (NaN when M does not factor).
    pub(crate) fn solve_mass(&mut self, v: &DVector<f64>) -> DVector<f64> {
        if self.mass_factor.is_none() {
            self.mass_factor = self.system.mass().clone().cholesky();
        }
        match &self.mass_factor {
            Some(factor) => factor.solve(v),
            None => DVector::from_element(v.len(), f64::NAN),
        }
    }
}
