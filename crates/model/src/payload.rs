//! Payload bodies (docs/conventions.md, "Payload bodies: a tree of bodies on mounts"): further
//! rigid bodies, each on its own ≥ 3 vertical Kelvin–Voigt mounts on a carrier — the platform,
//! the tower's base frame or another payload.

use nalgebra::Matrix3;

use crate::error::{ModelError, Part, finite, positive};
use crate::platform::collinear_freedom;
use crate::tower::{Mount, Point};

/// The body a payload's mounts stand on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Carrier {
    /// The platform (`on = "platform"`, the default).
    Platform,
    /// The tower's base frame (`on = "tower"`): it moves with the tower's bounce, pitch and roll
    /// but does not turn with azimuth, so the payload's mounts stay put while the tower slews.
    Tower,
    /// Another payload, by name.
    Payload(String),
}

impl Carrier {
    /// The carrier from a model file's `on` value.
    #[must_use]
    pub fn from_name(on: &str) -> Self {
        match on {
            "platform" => Self::Platform,
            "tower" => Self::Tower,
            other => Self::Payload(other.to_string()),
        }
    }

    /// The `on` value that names it.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::Platform => "platform",
            Self::Tower => "tower",
            Self::Payload(name) => name,
        }
    }
}

/// Names a payload may not take: they name other bodies (`w` is the tower's coordinate
/// suffix, `y_w`).
pub const RESERVED_NAMES: [&str; 3] = ["platform", "tower", "w"];

/// A rigid payload: mass m_P, central inertia tensor J_P about its centre of mass G_P in
/// platform axes at rest, base point B_P in its mount plane and ≥ 3 mounts at (x_j, y_B, z_j)
/// between it and its [`Carrier`]. Its coordinates are `y_<name>` (vertical displacement of
/// B_P), `theta_<name>`, `phi_<name>` (absolute pitch and roll).
///
/// A `Payload` that exists has a name of `[a-z0-9_]+` that is not reserved, m_P > 0, a
/// symmetric positive definite J_P, finite points and ≥ 3 non-collinear mounts. Whether its
/// carrier exists (and the carriers form a tree) is checked by the [`crate::Platform`] that
/// carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    name: String,
    carrier: Carrier,
    mass: f64,
    inertia: Matrix3<f64>,
    base: Point,
    centre_of_mass: Point,
    mounts: Vec<Mount>,
}

impl Payload {
    /// A payload called `name` on `carrier`, of `mass` \[kg\] with central inertia tensor
    /// `inertia` \[kg m², platform axes, J_xz = −∫ x z dm\], base point B and centre of mass G
    /// \[m from S\] and its mounts; `index` (1-based) labels error messages.
    ///
    /// # Errors
    /// [`ModelError::BadName`], [`ModelError::NotFinite`], [`ModelError::NotPositive`],
    /// [`ModelError::InertiaNotSymmetric`], [`ModelError::InertiaNotPositiveDefinite`],
    /// [`ModelError::TooFewMounts`], [`ModelError::MountsCollinear`].
    ///
    /// # Example
    /// ```
    /// use nalgebra::Matrix3;
    /// use roverdyn_model::{Carrier, Mount, Payload};
    /// let m = |j, x, z| Mount::new(j, None, x, z, 2e4, 40.0);
    /// let mounts = vec![m(1, 0.3, 0.2)?, m(2, 0.3, -0.2)?, m(3, 0.1, 0.0)?];
    /// let inertia = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.5, 0.4));
    /// let battery = Payload::new(1, "battery", Carrier::Platform, 12.0, inertia,
    ///     [0.2, 0.1, 0.0], [0.2, 0.2, 0.0], mounts)?;
    /// assert_eq!(battery.name(), "battery");
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        index: usize,
        name: &str,
        carrier: Carrier,
        mass: f64,
        inertia: Matrix3<f64>,
        base: Point,
        centre_of_mass: Point,
        mounts: Vec<Mount>,
    ) -> Result<Self, ModelError> {
        let part = Part::Payload {
            index,
            name: name.to_string(),
        };
        check_name(&part, name)?;
        positive(&part, "mass", mass, "kg")?;
        for v in inertia.iter() {
            finite(&part, "inertia", *v)?;
        }
        let mut inertia = inertia;
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            // Equal as numbers (0 and -0 are one product of inertia); the stored tensor then
            // holds the upper entry on both sides, so it is symmetric to the bit.
            let (upper, lower) = (inertia[(i, j)], inertia[(j, i)]);
            #[allow(clippy::float_cmp)] // exact equality is the rule
            if upper != lower {
                return Err(ModelError::InertiaNotSymmetric {
                    part,
                    row: i + 1,
                    column: j + 1,
                    upper: inertia[(i, j)],
                    lower: inertia[(j, i)],
                });
            }
            inertia[(j, i)] = upper;
        }
        if inertia.cholesky().is_none() {
            let eigenvalues = inertia.symmetric_eigenvalues();
            return Err(ModelError::InertiaNotPositiveDefinite {
                part,
                smallest: eigenvalues.min(),
            });
        }
        for (key, p) in [("base", base), ("centre_of_mass", centre_of_mass)] {
            for v in p {
                finite(&part, key, v)?;
            }
        }
        if mounts.len() < 3 {
            return Err(ModelError::PayloadTooFewMounts {
                part,
                count: mounts.len(),
            });
        }
        let points: Vec<(f64, f64)> = mounts.iter().map(|m| (m.x(), m.z())).collect();
        if let Some(freedom) = collinear_freedom(&points) {
            return Err(ModelError::PayloadMountsCollinear { part, freedom });
        }
        Ok(Self {
            name: name.to_string(),
            carrier,
            mass,
            inertia,
            base,
            centre_of_mass,
            mounts,
        })
    }

    /// The payload's name (its coordinates are `y_<name>`, `theta_<name>`, `phi_<name>`).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The body its mounts stand on.
    #[must_use]
    pub fn carrier(&self) -> &Carrier {
        &self.carrier
    }

    /// Mass m_P \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Central inertia tensor J_P about G_P in platform axes at rest \[kg m²\].
    #[must_use]
    pub fn inertia(&self) -> Matrix3<f64> {
        self.inertia
    }

    /// Base point B_P in the mount plane \[m from S\].
    #[must_use]
    pub fn base(&self) -> Point {
        self.base
    }

    /// Centre of mass G_P \[m from S\].
    #[must_use]
    pub fn centre_of_mass(&self) -> Point {
        self.centre_of_mass
    }

    /// The mounts, in input order; they sit at height `base()[1]`.
    #[must_use]
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    /// The label of mount `index` (0-based) in output names: its `name`, or
    /// `<payload>_mount<j>` (j 1-based).
    #[must_use]
    pub fn mount_label(&self, index: usize) -> String {
        let name = self.mounts.get(index).and_then(Mount::name);
        crate::platform::label(name, index, &format!("{}_mount", self.name))
    }
}

/// A payload's name: `[a-z0-9_]+` and not one of [`RESERVED_NAMES`].
fn check_name(part: &Part, name: &str) -> Result<(), ModelError> {
    let valid = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !valid {
        return Err(ModelError::BadName {
            part: part.clone(),
            name: name.to_string(),
            reason: "a payload name is made of a-z, 0-9 and _ (it names coordinates and columns)",
        });
    }
    if RESERVED_NAMES.contains(&name) {
        return Err(ModelError::BadName {
            part: part.clone(),
            name: name.to_string(),
            reason: "the name is reserved (platform, tower and w name other bodies)",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mounts() -> Vec<Mount> {
        [(0.3, 0.2), (0.3, -0.2), (0.1, 0.0)]
            .iter()
            .enumerate()
            .map(|(j, &(x, z))| Mount::new(j + 1, None, x, z, 2e4, 40.0).unwrap())
            .collect()
    }

    fn payload(name: &str, inertia: Matrix3<f64>) -> Result<Payload, ModelError> {
        Payload::new(
            2,
            name,
            Carrier::Platform,
            5.0,
            inertia,
            [0.0, 0.1, 0.0],
            [0.0, 0.2, 0.0],
            mounts(),
        )
    }

    #[test]
    fn a_signed_zero_product_of_inertia_is_symmetric() {
        let mut t = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.5, 0.4));
        t[(0, 2)] = -0.0;
        t[(2, 0)] = 0.0;
        let p = payload("cam", t).expect("-0 and 0 are one product of inertia");
        let stored = p.inertia();
        assert_eq!(stored[(2, 0)].to_bits(), stored[(0, 2)].to_bits());
    }

    #[test]
    fn names_and_inertias_are_checked() {
        let good = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.5, 0.4));
        assert_eq!(
            payload("box_1", good).unwrap().mount_label(1),
            "box_1_mount2"
        );
        let err = payload("Camera", good).unwrap_err();
        assert_eq!(
            err.to_string(),
            "payload 2 (\"Camera\"): name \"Camera\" is not allowed: a payload name is made of a-z, 0-9 and _ (it names coordinates and columns)"
        );
        let err = payload("w", good).unwrap_err();
        assert!(err.to_string().contains("reserved"), "{err}");
        let mut skew = good;
        skew[(0, 2)] = 0.1;
        let err = payload("cam", skew).unwrap_err();
        assert_eq!(
            err.to_string(),
            "payload 2 (\"cam\"): `inertia` must be symmetric: row 1, column 3 holds 0.1 kg m^2 but row 3, column 1 holds 0 kg m^2"
        );
        skew[(2, 0)] = 0.5;
        skew[(0, 2)] = 0.5;
        let err = payload("cam", skew).unwrap_err();
        assert!(
            err.to_string()
                .contains("`inertia` must be positive definite"),
            "{err}"
        );
    }
}
