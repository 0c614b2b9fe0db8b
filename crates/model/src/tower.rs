//! The actuator tower: a body part "co" turning in azimuth ψ and a rotor "pr" turning in
//! azimuth ψ and elevation ϑ, whose inertia in platform axes varies with (ψ, ϑ) (paper §3).

use nalgebra::Matrix3;

use crate::error::{ModelError, Part, positive};

/// A rigid part with mass and principal central inertias about its own axes
/// ξ (along the barrel/arm, forward at ψ = ϑ = 0), η (up), ζ (to the right).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidPart {
    mass: f64,
    inertia_xi: f64,
    inertia_eta: f64,
    inertia_zeta: f64,
}

impl RigidPart {
    /// A part of mass `mass` \[kg\] with principal central inertias I_ξ, I_η, I_ζ \[kg m²\];
    /// `which` (`"co"` or `"pr"`) labels error messages.
    ///
    /// # Errors
    /// [`ModelError::NotFinite`] or [`ModelError::NotPositive`] for any value.
    pub fn new(
        which: &'static str,
        mass: f64,
        inertia_xi: f64,
        inertia_eta: f64,
        inertia_zeta: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::Tower(which);
        positive(&part, "mass", mass, "kg")?;
        positive(&part, "inertia_xi", inertia_xi, "kg m^2")?;
        positive(&part, "inertia_eta", inertia_eta, "kg m^2")?;
        positive(&part, "inertia_zeta", inertia_zeta, "kg m^2")?;
        Ok(Self {
            mass,
            inertia_xi,
            inertia_eta,
            inertia_zeta,
        })
    }

    /// Mass \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The central inertia tensor in the part's own axes, diag(I_ξ, I_η, I_ζ) \[kg m²\].
    #[must_use]
    pub fn principal_tensor(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&nalgebra::Vector3::new(
            self.inertia_xi,
            self.inertia_eta,
            self.inertia_zeta,
        ))
    }
}

/// The tower's inertias in the paper's notation (§3, corrected per CONVENTIONS.md) \[kg m²\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TowerInertias {
    /// I_wx, about the platform's x axis (roll).
    pub roll: f64,
    /// I_wz, about the platform's z axis (pitch).
    pub pitch: f64,
    /// The deviation moment I_wxz = −J_xz.
    pub deviation: f64,
}

/// The actuator tower: body part "co" (azimuth only) and rotor "pr" (azimuth and elevation).
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorTower {
    body: RigidPart,
    rotor: RigidPart,
}

impl ActuatorTower {
    /// A tower from its body part "co" and its rotor "pr".
    #[must_use]
    pub fn new(body: RigidPart, rotor: RigidPart) -> Self {
        Self { body, rotor }
    }

    /// Total mass m_w = m_co + m_pr \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.body.mass + self.rotor.mass
    }

    /// The tower's central inertia tensor in platform axes \[kg m²\] at azimuth ψ and
    /// elevation ϑ \[rad\]:
    ///
    /// J_w = R_y(ψ) \[J_co + R_z(ϑ) J_pr R_z(ϑ)ᵀ\] R_y(ψ)ᵀ,
    ///
    /// with ψ a right-handed rotation about the vertical y axis and ϑ a right-handed
    /// rotation of the rotor about its ζ axis (CONVENTIONS.md). Both parts are taken to
    /// share one centre of mass, as in the paper.
    #[must_use]
    pub fn inertia_tensor(&self, azimuth: f64, elevation: f64) -> Matrix3<f64> {
        let r_y = rotation_y(azimuth);
        let r_z = rotation_z(elevation);
        let rotor = r_z * self.rotor.principal_tensor() * r_z.transpose();
        r_y * (self.body.principal_tensor() + rotor) * r_y.transpose()
    }

    /// The paper's closed forms (§3, with the errata of CONVENTIONS.md corrected):
    ///
    /// - I_wx  = (I_ξco + I_ξpr cos²ϑ + I_ηpr sin²ϑ) cos²ψ + (I_ζco + I_ζpr) sin²ψ
    /// - I_wz  = (I_ξco + I_ξpr cos²ϑ + I_ηpr sin²ϑ) sin²ψ + (I_ζco + I_ζpr) cos²ψ
    /// - I_wxz = (I_ξco + I_ξpr cos²ϑ + I_ηpr sin²ϑ − I_ζco − I_ζpr) sin ψ cos ψ
    ///
    /// They equal J_xx, J_zz and −J_xz of [`ActuatorTower::inertia_tensor`].
    #[must_use]
    pub fn paper_inertias(&self, azimuth: f64, elevation: f64) -> TowerInertias {
        let (co, pr) = (&self.body, &self.rotor);
        let (s_e, c_e) = elevation.sin_cos();
        let (s_a, c_a) = azimuth.sin_cos();
        let along = co.inertia_xi + pr.inertia_xi * c_e * c_e + pr.inertia_eta * s_e * s_e;
        let across = co.inertia_zeta + pr.inertia_zeta;
        TowerInertias {
            roll: along * c_a * c_a + across * s_a * s_a,
            pitch: along * s_a * s_a + across * c_a * c_a,
            deviation: (along - across) * s_a * c_a,
        }
    }
}

fn rotation_y(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rotation_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn tower() -> ActuatorTower {
        ActuatorTower::new(
            RigidPart::new("co", 20.0, 1.1, 1.7, 0.9).unwrap(),
            RigidPart::new("pr", 8.0, 0.3, 0.8, 0.7).unwrap(),
        )
    }

    #[test]
    fn paper_closed_forms_equal_tensor_entries_over_a_grid() {
        let t = tower();
        for i in 0..24 {
            for j in 0..12 {
                let psi = f64::from(i) * 0.29 - 3.0;
                let theta = f64::from(j) * 0.17 - 1.0;
                let jw = t.inertia_tensor(psi, theta);
                let p = t.paper_inertias(psi, theta);
                assert_relative_eq!(p.roll, jw[(0, 0)], epsilon = 1e-14);
                assert_relative_eq!(p.pitch, jw[(2, 2)], epsilon = 1e-14);
                assert_relative_eq!(p.deviation, -jw[(0, 2)], epsilon = 1e-14);
                assert_relative_eq!(jw, jw.transpose(), epsilon = 1e-15);
            }
        }
    }

    #[test]
    fn rotations_keep_the_trace() {
        let t = tower();
        let trace0 = t.inertia_tensor(0.0, 0.0).trace();
        assert_relative_eq!(t.inertia_tensor(0.7, -0.4).trace(), trace0, epsilon = 1e-13);
        assert_relative_eq!(trace0, 1.1 + 1.7 + 0.9 + 0.3 + 0.8 + 0.7, epsilon = 1e-13);
    }

    #[test]
    fn at_zero_angles_the_tensor_is_the_sum_of_principal_tensors() {
        let t = tower();
        let p = t.paper_inertias(0.0, 0.0);
        assert_relative_eq!(p.roll, 1.4, epsilon = 1e-15);
        assert_relative_eq!(p.pitch, 1.6, epsilon = 1e-15);
        assert_relative_eq!(p.deviation, 0.0);
        assert_relative_eq!(t.mass(), 28.0);
    }
}
