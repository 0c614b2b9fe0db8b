//! The turning tower (docs/conventions.md, "Turning tower"): with the azimuth ψ(t) and elevation
//! ϑ(t) prescribed, the kinetic energy depends on time and Lagrange's equations give a linear
//! time-varying system. Its terms are derived here from the exact rotational energy of the two
//! parts by nested dual numbers: hyper-dual numbers in (q, q') for the second-order expansion,
//! whose parts are dual numbers in t for the time derivatives.

use nalgebra::{DMatrix, DVector};
use num_dual::{Dual64, DualNum, HyperDual, HyperDual64};
use roverdyn_kinematics::{BodyFrame, Layout};
use roverdyn_model::{Platform, Tower};

use crate::derive::hessian;
use crate::energy::{TowerAngles, kinetic_energy_but_tower_rotation, rotational_energy_of_parts};

/// The tower's prescribed motion at one instant: `[angle, rate, acceleration]` of the azimuth
/// ψ and of the elevation ϑ \[rad, rad/s, rad/s²\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlewState {
    /// (ψ, ψ', ψ'').
    pub azimuth: [f64; 3],
    /// (ϑ, ϑ', ϑ'').
    pub elevation: [f64; 3],
}

impl SlewState {
    /// The tower at rest at (ψ, ϑ) \[rad\].
    #[must_use]
    pub fn at_rest(azimuth: f64, elevation: f64) -> Self {
        Self {
            azimuth: [azimuth, 0.0, 0.0],
            elevation: [elevation, 0.0, 0.0],
        }
    }
}

/// The terms of the linear time-varying equations at one instant (docs/conventions.md):
///
/// `M q'' + (C + Ṁ + N − Nᵀ) q' + (K + Ṅ − P) q = B_u u + B_v u' + f_g + b − ȧ`,
///
/// from the expansion T ≈ T₀ + aᵀq' + bᵀq + ½ q'ᵀM q' + q'ᵀN q + ½ qᵀP q about q = q' = 0.
/// Relative to the static equilibrium (q = q_st + x) the load −(Ṅ − P) q_st is added to b − ȧ.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeVaryingTerms {
    /// M(t) (n × n, symmetric positive definite).
    pub mass: DMatrix<f64>,
    /// Ṁ(t), the rate of change of the inertia (symmetric).
    pub mass_rate: DMatrix<f64>,
    /// N − Nᵀ, the gyroscopic matrix (skew).
    pub gyroscopic: DMatrix<f64>,
    /// Ṅ − P, added to K.
    pub stiffness_correction: DMatrix<f64>,
    /// b − ȧ, the slewing reaction loads \[N, N m\].
    pub load: DVector<f64>,
}

/// The tower's share of [`TimeVaryingTerms`]: every time-varying term lives in the rows and
/// columns of the tower's pitch θ_w and roll φ_w (T_rot reads no other coordinate), so it is a
/// 2 × 2 block (`[θ_w, φ_w]` order) and two loads. The full matrices are the constant parts plus
/// this block at [`TowerBlock::coordinates`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TowerBlock {
    /// The global indices of θ_w and φ_w, in that order.
    pub coordinates: [usize; 2],
    /// The tower's rotational inertia, added to the constant part of M.
    pub mass: [[f64; 2]; 2],
    /// Its rate of change Ṁ.
    pub mass_rate: [[f64; 2]; 2],
    /// N − Nᵀ.
    pub gyroscopic: [[f64; 2]; 2],
    /// Ṅ − P.
    pub stiffness_correction: [[f64; 2]; 2],
    /// b − ȧ \[N m\].
    pub load: [f64; 2],
}

/// A platform whose tower turns: the constant part of M, prepared once, and what
/// [`TurningTower::terms`] needs to derive the time-varying part at any instant.
#[derive(Debug, Clone, PartialEq)]
pub struct TurningTower {
    constant_mass: DMatrix<f64>,
    tower: Tower,
    frame: BodyFrame,
    dof: usize,
}

type Nested = HyperDual<Dual64>;

/// The distinct second partials of T_rot the terms need, as (a, b) over the local variables
/// 0 θ_w, 1 φ_w (in q), 2 θ_w', 3 φ_w' (in q').
///
/// Two kinds are identically zero and are not taken:
/// - every partial in θ_w: the tower's angular velocity does not read its pitch
///   (R = R_z(θ) R_x(φ): ω in body axes depends on φ only; a kinematics test checks the flag);
/// - the partials in q alone, ∂T/∂q and ∂²T/∂q² (b and P): at q' = 0 the tower's own angular
///   velocity A(q) q' vanishes for every q, and the slew's rates enter in the parts' own axes,
///   so T_rot at q' = 0 does not depend on q (a test evaluates these partials and finds zero).
const PAIRS: [(usize, usize); 5] = {
    assert!(!BodyFrame::ANGULAR_VELOCITY_READS_PITCH);
    [(1, 2), (1, 3), (2, 2), (2, 3), (3, 3)]
};

impl TurningTower {
    /// Prepares `platform`'s tower for turning; `None` when it has no tower.
    #[must_use]
    pub fn new(platform: &Platform) -> Option<Self> {
        let layout = Layout::of(platform);
        let tower = platform.tower()?.clone();
        let frame = layout.tower_frame()?;
        let dof = layout.dof();
        let constant_mass = hessian(
            |v| kinetic_energy_but_tower_rotation(platform, &layout, v),
            dof,
        );
        Some(Self {
            constant_mass,
            tower,
            frame,
            dof,
        })
    }

    /// Number of coordinates n.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The part of M that does not depend on the tower's angles (the platform, the tower's
    /// translation, the wheels).
    #[must_use]
    pub fn constant_mass(&self) -> &DMatrix<f64> {
        &self.constant_mass
    }

    /// The hyper-dual partial (a, b) of T_rot at q = q' = 0 (local variables as in [`PAIRS`])
    /// with the tower's motion `state`: each part a dual number in t.
    fn partial(&self, state: &SlewState, a: usize, b: usize) -> Nested {
        let in_time = |[value, rate, acceleration]: [f64; 3]| {
            (
                Nested::from_re(Dual64::new(value, rate)),
                Nested::from_re(Dual64::new(rate, acceleration)),
            )
        };
        let (azimuth, azimuth_rate) = in_time(state.azimuth);
        let (elevation, elevation_rate) = in_time(state.elevation);
        let angles = TowerAngles {
            azimuth,
            elevation,
            azimuth_rate,
            elevation_rate,
        };
        // The angles do not depend on q: their sines and cosines are dual in t only.
        let lift = |(s, c): (Dual64, Dual64)| (Nested::from_re(s), Nested::from_re(c));
        let trig = [
            lift(Dual64::new(state.azimuth[0], state.azimuth[1]).sin_cos()),
            lift(Dual64::new(state.elevation[0], state.elevation[1]).sin_cos()),
        ];
        self.partial_with(&angles, trig, a, b)
    }

    /// The partial (a, b) of T_rot at q = q' = 0 for any inner scalar `T` of the hyper-dual
    /// numbers (a dual number in t while slewing, f64 at rest), with the angles' sines and
    /// cosines in `trig`.
    fn partial_with<T: DualNum<Primitive = f64> + Copy>(
        &self,
        angles: &TowerAngles<HyperDual<T>>,
        trig: [(HyperDual<T>, HyperDual<T>); 2],
        a: usize,
        b: usize,
    ) -> HyperDual<T> {
        // The four local variables in a frame of their own.
        let local = BodyFrame {
            bounce: 0,
            pitch: 1,
            roll: 2,
            origin: [0.0; 3],
            carriers: [None; roverdyn_kinematics::MAX_LEVERS],
        };
        let zero = HyperDual::from(0.0);
        let mut v = [zero; 4];
        v[a].eps1 = T::one();
        v[b].eps2 = T::one();
        let w = local.angular_velocity(&[zero, v[0], v[1]], &[zero, v[2], v[3]]);
        rotational_energy_of_parts(&self.tower, w, trig, angles)
    }

    /// M with the tower at rest at azimuth ψ and elevation ϑ \[rad\]: the same matrix as
    /// [`TurningTower::terms`]' `mass` for [`SlewState::at_rest`], from the three second
    /// partials in (θ_w', φ_w') alone with real hyper-dual numbers (no time derivatives) —
    /// what a modal map or a sweep over the angles needs.
    #[must_use]
    pub fn mass_at_rest(&self, azimuth: f64, elevation: f64) -> DMatrix<f64> {
        let angles = TowerAngles {
            azimuth: HyperDual64::from(azimuth),
            elevation: HyperDual64::from(elevation),
            azimuth_rate: HyperDual64::from(0.0),
            elevation_rate: HyperDual64::from(0.0),
        };
        let lift = |(s, c): (f64, f64)| (HyperDual64::from(s), HyperDual64::from(c));
        let trig = [lift(azimuth.sin_cos()), lift(elevation.sin_cos())];
        let mut mass = self.constant_mass.clone();
        let g = [self.frame.pitch, self.frame.roll];
        for (a, b) in [(2, 2), (2, 3), (3, 3)] {
            let m = self.partial_with(&angles, trig, a, b).eps1eps2;
            let (i, j) = (g[a - 2], g[b - 2]);
            mass[(i, j)] += m;
            if i != j {
                mass[(j, i)] += m;
            }
        }
        mass
    }

    /// The time-varying terms' 2 × 2 block at the instant where the tower's motion is `state`
    /// (see [`TurningTower::terms`]).
    ///
    /// Only the tower's rotational energy T_rot depends on time, and only through its own
    /// pitch and roll: T_rot is expanded in the four variables (θ_w, φ_w, θ_w', φ_w') with
    /// hyper-dual numbers, each of whose parts is a dual number in t carrying ψ' and ψ'' (or
    /// ϑ', ϑ''), so every second partial comes with its exact time derivative.
    #[must_use]
    pub fn block(&self, state: &SlewState) -> TowerBlock {
        let mut second = [[Dual64::from(0.0); 4]; 4];
        let mut first = [Dual64::from(0.0); 4];
        for (a, b) in PAIRS {
            let t = self.partial(state, a, b);
            second[a][b] = t.eps1eps2;
            second[b][a] = t.eps1eps2;
            // The gradient: ∂T/∂v_b from eps2 (every velocity variable is some pair's b).
            first[b] = t.eps2;
        }
        let mut block = TowerBlock {
            coordinates: [self.frame.pitch, self.frame.roll],
            mass: [[0.0; 2]; 2],
            mass_rate: [[0.0; 2]; 2],
            gyroscopic: [[0.0; 2]; 2],
            stiffness_correction: [[0.0; 2]; 2],
            load: [0.0; 2],
        };
        for i in 0..2 {
            for j in 0..2 {
                let m = second[2 + i][2 + j];
                block.mass[i][j] = m.re;
                block.mass_rate[i][j] = m.eps;
                // N[r, c] = ∂²T/∂q'_r ∂q_c: N − Nᵀ and Ṅ − P entry by entry.
                block.gyroscopic[i][j] = second[2 + i][j].re - second[2 + j][i].re;
                block.stiffness_correction[i][j] = second[2 + i][j].eps - second[i][j].re;
            }
            // b − ȧ with b = ∂T/∂q and a = ∂T/∂q'.
            block.load[i] = first[i].re - first[2 + i].eps;
        }
        block
    }

    /// The time-varying terms at the instant where the tower's motion is `state`: the
    /// constant parts with [`TurningTower::block`] at the tower's coordinates.
    #[must_use]
    pub fn terms(&self, state: &SlewState) -> TimeVaryingTerms {
        let n = self.dof;
        let block = self.block(state);
        let mut terms = TimeVaryingTerms {
            mass: self.constant_mass.clone(),
            mass_rate: DMatrix::zeros(n, n),
            gyroscopic: DMatrix::zeros(n, n),
            stiffness_correction: DMatrix::zeros(n, n),
            load: DVector::zeros(n),
        };
        let g = block.coordinates;
        for i in 0..2 {
            for j in 0..2 {
                terms.mass[(g[i], g[j])] += block.mass[i][j];
                terms.mass_rate[(g[i], g[j])] = block.mass_rate[i][j];
                terms.gyroscopic[(g[i], g[j])] = block.gyroscopic[i][j];
                terms.stiffness_correction[(g[i], g[j])] = block.stiffness_correction[i][j];
            }
            terms.load[g[i]] = block.load[i];
        }
        terms
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive_mass_matrix;
    use approx::assert_relative_eq;
    use roverdyn_model::{ActuatorTower, Body, Mount, RigidPart, Suspension};

    fn platform() -> Platform {
        let s = |i, x, z| Suspension::new(i, None, x, z, 4e4, 80.0).unwrap();
        let p = Platform::new(
            Body::new(144.0, 35.0, 110.0, 0.0).unwrap(),
            vec![
                s(1, 0.7, 0.4),
                s(2, 0.7, -0.4),
                s(3, -0.7, 0.4),
                s(4, -0.7, -0.4),
            ],
            9.81,
        )
        .unwrap();
        let parts = ActuatorTower::new(
            RigidPart::new("body", 18.0, 0.9, 1.2, 0.8).unwrap(),
            RigidPart::new("rotor", 7.0, 0.15, 0.6, 0.55).unwrap(),
        );
        let m = |j, x, z| Mount::new(j, None, x, z, 1.5e5, 150.0).unwrap();
        let mounts = vec![m(1, 0.25, 0.15), m(2, 0.25, -0.15), m(3, -0.15, 0.0)];
        let tower = Tower::new(
            parts,
            [0.05, 0.12, 0.0],
            [0.06, 0.45, 0.02],
            mounts,
            0.3,
            0.2,
        );
        p.with_tower(tower.unwrap()).unwrap()
    }

    #[test]
    fn at_rest_the_terms_are_the_frozen_system() {
        let p = platform();
        let turning = TurningTower::new(&p).unwrap();
        let t = turning.terms(&SlewState::at_rest(0.3, 0.2));
        let frozen = derive_mass_matrix(&p, &Layout::of(&p));
        assert_relative_eq!(t.mass, frozen, max_relative = 1e-14);
        for rest in [&t.mass_rate, &t.gyroscopic, &t.stiffness_correction] {
            assert!(rest.amax() <= 0.0);
        }
        assert!(t.load.amax() <= 0.0);
    }

    #[test]
    fn mass_at_rest_is_the_terms_mass() {
        let turning = TurningTower::new(&platform()).unwrap();
        for k in 0..12 {
            let (psi, theta) = (0.55 * f64::from(k) - 3.0, 0.13 * f64::from(k));
            let fast = turning.mass_at_rest(psi, theta);
            let full = turning.terms(&SlewState::at_rest(psi, theta)).mass;
            assert_relative_eq!(fast, full, max_relative = 1e-15);
            assert_eq!(fast, fast.transpose());
        }
    }

    #[test]
    fn the_partials_not_taken_are_identically_zero() {
        // PAIRS leaves out every partial in θ_w and those in q alone; evaluated, they vanish
        // with their time derivatives at any motion of the tower.
        let turning = TurningTower::new(&platform()).unwrap();
        let zero = Dual64::from(0.0);
        for k in 0..20 {
            let x = f64::from(k);
            let state = SlewState {
                azimuth: [0.37 * x - 2.0, 1.3 - 0.2 * x, 0.9 * (0.5 * x).sin()],
                elevation: [0.05 * x, 0.4 * (0.3 * x).cos(), -0.7 + 0.1 * x],
            };
            for (a, b) in [(0, 0), (0, 1), (1, 1)] {
                let t = turning.partial(&state, a, b);
                assert_eq!([t.eps1, t.eps2, t.eps1eps2], [zero; 3], "({a}, {b}) at {k}");
            }
            for b in [2, 3] {
                let t = turning.partial(&state, 0, b);
                assert_eq!([t.eps1, t.eps1eps2], [zero; 2], "(0, {b}) at {k}");
                assert!(
                    t.eps2.re.abs() + t.eps2.eps.abs() > 0.0,
                    "∂T/∂v_{b} is not zero"
                );
            }
        }
    }

    #[test]
    fn elevation_drive_reaction_is_minus_i_zeta_theta_ddot() {
        // ψ fixed, only ϑ accelerating: b − ȧ = −I_ζpr ϑ'' (sin ψ, cos ψ) on (φ_w, θ_w).
        let p = platform();
        let turning = TurningTower::new(&p).unwrap();
        let (psi, acc) = (0.7, 2.5);
        let t = turning.terms(&SlewState {
            azimuth: [psi, 0.0, 0.0],
            elevation: [0.4, 0.0, acc],
        });
        assert_relative_eq!(t.load[4], -0.55 * acc * psi.cos(), max_relative = 1e-14);
        assert_relative_eq!(t.load[5], -0.55 * acc * psi.sin(), max_relative = 1e-14);
        assert!(t.load[0].abs() <= 0.0);
    }

    #[test]
    fn constant_slew_of_an_axisymmetric_tower_is_purely_gyroscopic() {
        let mut p = platform();
        let parts = ActuatorTower::new(
            RigidPart::new("body", 18.0, 0.9, 1.2, 0.9).unwrap(),
            RigidPart::new("rotor", 7.0, 0.5, 0.6, 0.5).unwrap(),
        );
        let t = p.tower().unwrap();
        let tower = Tower::new(
            parts,
            t.base(),
            t.centre_of_mass(),
            t.mounts().to_vec(),
            0.3,
            0.0,
        );
        p = p.with_tower(tower.unwrap()).unwrap();
        let turning = TurningTower::new(&p).unwrap();
        let w = 1.7;
        let terms = turning.terms(&SlewState {
            azimuth: [0.3, w, 0.0],
            elevation: [0.0, 0.0, 0.0],
        });
        let g = &terms.gyroscopic;
        assert_relative_eq!(g.clone(), -g.transpose());
        // G[θ_w, φ_w] = ψ' (I_ηco + I_ηpr).
        assert_relative_eq!(g[(4, 5)], w * (1.2 + 0.6), max_relative = 1e-14);
        assert_eq!(g.iter().filter(|v| v.abs() > 0.0).count(), 2);
        assert!(terms.mass_rate.amax() < 1e-15);
        assert!(terms.stiffness_correction.amax() < 1e-15);
        assert!(terms.load.amax() < 1e-15);
    }
}
