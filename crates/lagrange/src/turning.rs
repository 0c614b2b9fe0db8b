//! The turning tower (docs/conventions.md, "Turning tower"): with the azimuth ψ(t) and elevation
//! ϑ(t) prescribed, the kinetic energy depends on time and Lagrange's equations give a linear
//! time-varying system. Its terms are derived here from the exact rotational energy of the two
//! parts by nested dual numbers: hyper-dual numbers in (q, q') for the second-order expansion,
//! whose parts are dual numbers in t for the time derivatives.

use nalgebra::{DMatrix, DVector};
use num_dual::{Dual64, DualNum, HyperDual};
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

    /// The time-varying terms at the instant where the tower's motion is `state`.
    ///
    /// Only the tower's rotational energy T_rot depends on time, and only through its own
    /// pitch and roll: T_rot is expanded in the four variables (θ_w, φ_w, θ_w', φ_w') with
    /// hyper-dual numbers, each of whose parts is a dual number in t carrying ψ' and ψ'' (or
    /// ϑ', ϑ''), so every second partial comes with its exact time derivative.
    #[must_use]
    pub fn terms(&self, state: &SlewState) -> TimeVaryingTerms {
        let n = self.dof;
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
        // The angles do not depend on q: their sines and cosines (dual in t) once.
        let lift = |(s, c): (Dual64, Dual64)| (Nested::from_re(s), Nested::from_re(c));
        let trig = [
            lift(Dual64::new(state.azimuth[0], state.azimuth[1]).sin_cos()),
            lift(Dual64::new(state.elevation[0], state.elevation[1]).sin_cos()),
        ];
        // Local variables: 0 θ_w, 1 φ_w (in q), 2 θ_w', 3 φ_w' (in q'), in a frame of their own.
        let local = BodyFrame {
            bounce: 0,
            pitch: 1,
            roll: 2,
            origin: [0.0; 3],
            carrier: None,
        };
        let energy = |a: usize, b: usize| {
            let mut v = [Nested::from(0.0); 4];
            v[a].eps1 = Dual64::from(1.0);
            v[b].eps2 = Dual64::from(1.0);
            let zero = Nested::from(0.0);
            let w = local.angular_velocity(&[zero, v[0], v[1]], &[zero, v[2], v[3]]);
            rotational_energy_of_parts(&self.tower, w, trig, &angles)
        };
        // The distinct second partials (the diagonal ones also give the gradient). The tower's
        // angular velocity does not read its pitch θ_w (R = R_z(θ) R_x(φ): ω in body axes
        // depends on φ only), so every partial in θ_w is identically zero and is not taken.
        let first_variable = usize::from(!BodyFrame::ANGULAR_VELOCITY_READS_PITCH);
        let mut second = [[Dual64::from(0.0); 4]; 4];
        let mut first = [Dual64::from(0.0); 4];
        for (a, b) in (first_variable..4).flat_map(|a| (a..4).map(move |b| (a, b))) {
            let t = energy(a, b);
            second[a][b] = t.eps1eps2;
            second[b][a] = t.eps1eps2;
            if a == b {
                first[a] = t.eps1;
            }
        }
        let (pitch, roll) = (self.frame.pitch, self.frame.roll);
        let global = [pitch, roll, pitch, roll];

        let mut mass = self.constant_mass.clone();
        let mut mass_rate = DMatrix::zeros(n, n);
        let mut gyroscopic = DMatrix::zeros(n, n);
        let mut stiffness_correction = DMatrix::zeros(n, n);
        let mut load = DVector::zeros(n);
        for i in 0..2 {
            for j in 0..2 {
                let (gi, gj) = (global[i], global[j]);
                let m = second[2 + i][2 + j];
                mass[(gi, gj)] += m.re;
                mass_rate[(gi, gj)] = m.eps;
                // N[r, c] = ∂²T/∂q'_r ∂q_c: N − Nᵀ and Ṅ − P entry by entry.
                gyroscopic[(gi, gj)] = second[2 + i][j].re - second[2 + j][i].re;
                stiffness_correction[(gi, gj)] = second[2 + i][j].eps - second[i][j].re;
            }
            // b − ȧ with b = ∂T/∂q and a = ∂T/∂q'.
            load[global[i]] = first[i].re - first[2 + i].eps;
        }
        TimeVaryingTerms {
            mass,
            mass_rate,
            gyroscopic,
            stiffness_correction,
            load,
        }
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
