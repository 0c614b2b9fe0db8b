//! The actuator tower (paper §3, Fig. 3): a body part "co" turning in azimuth ψ and a rotor
//! "pr" turning in azimuth ψ and elevation ϑ, whose inertia in platform axes varies with
//! (ψ, ϑ), standing on ≥ 3 vertical Kelvin–Voigt mounts on the platform.

use nalgebra::Matrix3;

use crate::contact::TravelLimit;
use crate::error::{ModelError, Part, finite, positive};
use crate::platform::collinear_freedom;
use crate::suspension::check_element;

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
    /// `which` (`"body"` for the part "co", `"rotor"` for the part "pr", as the model file's
    /// tables `[tower.body]`, `[tower.rotor]`) labels error messages.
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
        let part = Part::TowerPart(which);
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

    /// The principal central inertias (I_ξ, I_η, I_ζ) \[kg m²\].
    #[must_use]
    pub fn principal_inertias(&self) -> [f64; 3] {
        [self.inertia_xi, self.inertia_eta, self.inertia_zeta]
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

/// The tower's inertias in the paper's notation (§3, corrected per docs/conventions.md) \[kg m²\].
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

    /// The body part "co" (turns in azimuth).
    #[must_use]
    pub fn body(&self) -> &RigidPart {
        &self.body
    }

    /// The rotor "pr" (turns in azimuth and elevation).
    #[must_use]
    pub fn rotor(&self) -> &RigidPart {
        &self.rotor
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
    /// rotation of the rotor about its ζ axis (docs/conventions.md). Both parts are taken to
    /// share one centre of mass, as in the paper.
    #[must_use]
    pub fn inertia_tensor(&self, azimuth: f64, elevation: f64) -> Matrix3<f64> {
        let r_y = rotation_y(azimuth);
        let r_z = rotation_z(elevation);
        let rotor = r_z * self.rotor.principal_tensor() * r_z.transpose();
        r_y * (self.body.principal_tensor() + rotor) * r_y.transpose()
    }

    /// The paper's closed forms (§3, with the errata of docs/conventions.md corrected):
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

/// One vertical Kelvin–Voigt mount between the platform and the tower, at (x, y_b, z) from S
/// (y_b the height of the tower's base plane).
///
/// Its extension (docs/conventions.md) is δ_j = \[y_w + (x_j − x_b) θ_w − (z_j − z_b) φ_w\] −
/// \[y + x_j θ − z_j φ\]. A `Mount` that exists has finite x, z, stiffness k > 0 and
/// damping c ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    name: Option<String>,
    x: f64,
    z: f64,
    stiffness: f64,
    damping: f64,
    travel: Option<TravelLimit>,
}

impl Mount {
    /// A mount at `x`, `z` \[m\] from S with stiffness \[N/m\] and damping \[N s/m\];
    /// `index` (1-based) only labels error messages.
    ///
    /// # Errors
    /// [`ModelError::NotFinite`], [`ModelError::NotPositive`] (stiffness ≤ 0),
    /// [`ModelError::Negative`] (damping < 0).
    pub fn new(
        index: usize,
        name: Option<String>,
        x: f64,
        z: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::Mount {
            index,
            name: name.clone(),
        };
        Self::of_part(&part, name, x, z, stiffness, damping)
    }

    /// A mount under the payload called `payload`, at `x`, `z` \[m from S\] with stiffness
    /// \[N/m\] and damping \[N s/m\]; `index` (1-based) only labels error messages.
    ///
    /// # Errors
    /// As [`Mount::new`].
    pub fn on_payload(
        payload: &str,
        index: usize,
        name: Option<String>,
        x: f64,
        z: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::PayloadMount {
            payload: payload.to_string(),
            index,
            name: name.clone(),
        };
        Self::of_part(&part, name, x, z, stiffness, damping)
    }

    /// A mount whose errors name `part`.
    fn of_part(
        part: &Part,
        name: Option<String>,
        x: f64,
        z: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, ModelError> {
        check_element(part, x, z, stiffness, damping)?;
        Ok(Self {
            name,
            x,
            z,
            stiffness,
            damping,
            travel: None,
        })
    }

    /// The same mount with bump and rebound stops (`None`: none).
    #[must_use]
    pub fn with_travel(mut self, travel: Option<TravelLimit>) -> Self {
        self.travel = travel;
        self
    }

    /// Its stops, if any.
    #[must_use]
    pub fn travel(&self) -> Option<&TravelLimit> {
        self.travel.as_ref()
    }

    /// The optional name given in the model file.
    #[must_use]
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Longitudinal position x \[m\] from S.
    #[must_use]
    pub fn x(&self) -> f64 {
        self.x
    }

    /// Lateral position z \[m\] from S.
    #[must_use]
    pub fn z(&self) -> f64 {
        self.z
    }

    /// Stiffness k \[N/m\].
    #[must_use]
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// Damping coefficient c \[N s/m\].
    #[must_use]
    pub fn damping(&self) -> f64 {
        self.damping
    }
}

/// A point in platform axes from S \[m\].
pub type Point = [f64; 3];

/// The tower as it stands on the platform: its two parts, the base point B in the mount plane,
/// the centre of mass G (shared by both parts, as in the paper), its ≥ 3 mounts and the frozen
/// azimuth ψ and elevation ϑ \[rad\] used by analyses at fixed angles.
///
/// A `Tower` that exists has finite points and angles and ≥ 3 mounts whose (x, z) points are
/// not collinear (so the tower's own bounce, pitch and roll are all restrained).
#[derive(Debug, Clone)]
pub struct Tower {
    parts: ActuatorTower,
    base: Point,
    centre_of_mass: Point,
    mounts: Vec<Mount>,
    azimuth: f64,
    elevation: f64,
    /// The angles in degrees as given, when they were ([`Tower::at_angles_deg`]): what
    /// `tower.azimuth_deg` reads back exactly (ψ = ψ_deg.to_radians() is what the physics uses).
    angles_deg: Option<(f64, f64)>,
}

/// Two towers are equal when their physics is: the angles compare in radians.
impl PartialEq for Tower {
    fn eq(&self, other: &Self) -> bool {
        self.parts == other.parts
            && self.base == other.base
            && self.centre_of_mass == other.centre_of_mass
            && self.mounts == other.mounts
            && self.azimuth.to_bits() == other.azimuth.to_bits()
            && self.elevation.to_bits() == other.elevation.to_bits()
    }
}

impl Tower {
    /// A tower from its parts, base B, centre of mass G \[m from S\], mounts and frozen angles
    /// ψ = `azimuth`, ϑ = `elevation` \[rad\].
    ///
    /// # Errors
    /// [`ModelError::NotFinite`] for a point or an angle, [`ModelError::TooFewMounts`],
    /// [`ModelError::MountsCollinear`].
    ///
    /// # Example
    /// ```
    /// use roverdyn_model::{ActuatorTower, Mount, RigidPart, Tower};
    /// let parts = ActuatorTower::new(
    ///     RigidPart::new("body", 18.0, 0.9, 1.2, 0.8)?,
    ///     RigidPart::new("rotor", 7.0, 0.15, 0.6, 0.55)?,
    /// );
    /// let m = |i, x, z| Mount::new(i, None, x, z, 1.5e5, 150.0);
    /// let mounts = vec![m(1, 0.25, 0.15)?, m(2, 0.25, -0.15)?, m(3, -0.15, 0.15)?, m(4, -0.15, -0.15)?];
    /// let tower = Tower::new(parts, [0.05, 0.12, 0.0], [0.06, 0.45, 0.0], mounts, 0.0, 0.0)?;
    /// assert_eq!(tower.mass(), 25.0);
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn new(
        parts: ActuatorTower,
        base: Point,
        centre_of_mass: Point,
        mounts: Vec<Mount>,
        azimuth: f64,
        elevation: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::Tower;
        for (key, p) in [("base", base), ("centre_of_mass", centre_of_mass)] {
            for v in p {
                finite(&part, key, v)?;
            }
        }
        if mounts.len() < 3 {
            return Err(ModelError::TooFewMounts {
                count: mounts.len(),
            });
        }
        let points: Vec<(f64, f64)> = mounts.iter().map(|m| (m.x, m.z)).collect();
        if let Some(freedom) = collinear_freedom(&points) {
            return Err(ModelError::MountsCollinear { freedom });
        }
        let tower = Self {
            parts,
            base,
            centre_of_mass,
            mounts,
            azimuth: 0.0,
            elevation: 0.0,
            angles_deg: None,
        };
        tower.at_angles(azimuth, elevation)
    }

    /// The same tower frozen at azimuth ψ and elevation ϑ \[rad\].
    ///
    /// # Errors
    /// [`ModelError::NotFinite`] for a non-finite angle.
    pub fn at_angles(mut self, azimuth: f64, elevation: f64) -> Result<Self, ModelError> {
        self.azimuth = finite(&Part::Tower, "azimuth_deg", azimuth)?;
        self.elevation = finite(&Part::Tower, "elevation_deg", elevation)?;
        self.angles_deg = None;
        Ok(self)
    }

    /// The same tower frozen at azimuth and elevation given in degrees (ψ = `azimuth_deg`
    /// converted by `f64::to_radians`, as a model file's `tower.azimuth_deg` is).
    ///
    /// # Errors
    /// [`ModelError::NotFinite`] for a non-finite angle.
    pub fn at_angles_deg(self, azimuth_deg: f64, elevation_deg: f64) -> Result<Self, ModelError> {
        let mut tower = self.at_angles(azimuth_deg.to_radians(), elevation_deg.to_radians())?;
        tower.angles_deg = Some((azimuth_deg, elevation_deg));
        Ok(tower)
    }

    /// Whether the angles were given in degrees ([`Tower::at_angles_deg`]).
    #[must_use]
    pub fn angles_in_degrees(&self) -> bool {
        self.angles_deg.is_some()
    }

    /// Frozen azimuth ψ \[deg\]: as given when it was given in degrees.
    #[must_use]
    pub fn azimuth_deg(&self) -> f64 {
        self.angles_deg.map_or(self.azimuth.to_degrees(), |a| a.0)
    }

    /// Frozen elevation ϑ \[deg\]: as given when it was given in degrees.
    #[must_use]
    pub fn elevation_deg(&self) -> f64 {
        self.angles_deg.map_or(self.elevation.to_degrees(), |a| a.1)
    }

    /// The two rigid parts and their inertias.
    #[must_use]
    pub fn parts(&self) -> &ActuatorTower {
        &self.parts
    }

    /// Base point B = (x_b, y_b, z_b) in the mount plane \[m from S\].
    #[must_use]
    pub fn base(&self) -> Point {
        self.base
    }

    /// Centre of mass G \[m from S\].
    #[must_use]
    pub fn centre_of_mass(&self) -> Point {
        self.centre_of_mass
    }

    /// d = G − B \[m\].
    #[must_use]
    pub fn offset(&self) -> Point {
        std::array::from_fn(|i| self.centre_of_mass[i] - self.base[i])
    }

    /// The mounts, in input order.
    #[must_use]
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    /// Frozen azimuth ψ \[rad\].
    #[must_use]
    pub fn azimuth(&self) -> f64 {
        self.azimuth
    }

    /// Frozen elevation ϑ \[rad\].
    #[must_use]
    pub fn elevation(&self) -> f64 {
        self.elevation
    }

    /// Total mass m_w \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.parts.mass()
    }

    /// The central inertia tensor J_w in platform axes at the frozen angles \[kg m²\].
    #[must_use]
    pub fn inertia_tensor(&self) -> Matrix3<f64> {
        self.parts.inertia_tensor(self.azimuth, self.elevation)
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
            RigidPart::new("body", 20.0, 1.1, 1.7, 0.9).unwrap(),
            RigidPart::new("rotor", 8.0, 0.3, 0.8, 0.7).unwrap(),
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

    fn mounts(points: &[(f64, f64)]) -> Vec<Mount> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(x, z))| Mount::new(i + 1, None, x, z, 1e5, 100.0).unwrap())
            .collect()
    }

    #[test]
    fn tower_needs_three_non_collinear_mounts() {
        let base = [0.0, 0.1, 0.0];
        let err = Tower::new(
            tower(),
            base,
            base,
            mounts(&[(0.1, 0.1), (-0.1, 0.1)]),
            0.0,
            0.0,
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "tower: at least 3 mounts are needed, got 2"
        );
        let line = mounts(&[(0.2, 0.1), (0.0, 0.1), (-0.2, 0.1)]);
        let err = Tower::new(tower(), base, base, line, 0.0, 0.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "tower: mount points are collinear: roll is unrestrained of the tower"
        );
        let ok = Tower::new(
            tower(),
            base,
            [0.01, 0.4, 0.0],
            mounts(&[(0.2, 0.1), (0.0, -0.1), (-0.2, 0.1)]),
            0.5,
            0.2,
        )
        .unwrap();
        assert_relative_eq!(ok.offset()[1], 0.30000000000000004);
        assert_relative_eq!(ok.inertia_tensor(), tower().inertia_tensor(0.5, 0.2));
        let err = ok.at_angles(f64::NAN, 0.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "tower: `azimuth_deg` must be finite, got NaN"
        );
    }

    #[test]
    fn mount_messages_name_the_table() {
        let err = Mount::new(2, None, 0.1, 0.1, -3.0, 1.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "tower.mount 2: `stiffness` must be > 0, got -3 N/m"
        );
        let err = RigidPart::new("rotor", 7.0, 0.1, -0.2, 0.3).unwrap_err();
        assert_eq!(
            err.to_string(),
            "tower.rotor: `inertia_eta` must be > 0, got -0.2 kg m^2"
        );
    }
}
