//! The rigid platform body: mass and rotational inertias about its centre of mass S.

use crate::error::{ModelError, Part, finite, positive};

/// The platform body, a rigid mass with inertias about the centre of mass S.
///
/// Frame (docs/conventions.md): x forward, y up, z to the right. With
/// q = (y, θ, φ) the body's mass matrix is
///
/// ```text
///     | m   0     0  |
/// M = | 0   I_z  -p  |      p = roll_pitch_product = ∫ x z dm   [kg m²]
///     | 0  -p    I_x |
/// ```
///
/// so the inertia-tensor entry J_xz = −p (the paper's "deviation moment" convention, §3).
/// A `Body` that exists has m > 0, I_x > 0, I_z > 0 and I_x I_z > p² (M positive definite).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    mass: f64,
    roll_inertia: f64,
    pitch_inertia: f64,
    roll_pitch_product: f64,
    heights: Option<Heights>,
}

/// How high the platform rides (docs/conventions.md, "Fundamental motion"): S above the road at
/// rest, and the pitch and roll centres at which the suspensions' horizontal reactions act
/// during a manoeuvre. A `Heights` that exists has 0 < `ground` and 0 ≤ each centre < `ground`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heights {
    ground: f64,
    pitch_centre: f64,
    roll_centre: f64,
}

impl Heights {
    /// S at `ground` \[m\] above the road, the pitch centre at `pitch_centre` and the roll
    /// centre at `roll_centre` \[m above the road\] (0: at the road, no anti-dive or anti-roll
    /// geometry).
    ///
    /// # Errors
    /// [`ModelError::NotFinite`], [`ModelError::NotPositive`] for `ground_height` ≤ 0,
    /// [`ModelError::Negative`] for a centre below the road,
    /// [`ModelError::CentreAboveGround`] for a centre at or above S.
    pub fn new(ground: f64, pitch_centre: f64, roll_centre: f64) -> Result<Self, ModelError> {
        let part = Part::Body;
        positive(&part, "ground_height", ground, "m")?;
        for (key, value) in [
            ("pitch_centre_height", pitch_centre),
            ("roll_centre_height", roll_centre),
        ] {
            finite(&part, key, value)?;
            if value < 0.0 {
                return Err(ModelError::Negative {
                    part: part.clone(),
                    key,
                    value,
                    unit: "m",
                });
            }
            if value >= ground {
                return Err(ModelError::CentreAboveGround { key, value, ground });
            }
        }
        Ok(Self {
            ground,
            pitch_centre,
            roll_centre,
        })
    }

    /// h_g: the height of S above the road at rest \[m\].
    #[must_use]
    pub fn ground(&self) -> f64 {
        self.ground
    }

    /// h_p: the pitch centre's height above the road \[m\].
    #[must_use]
    pub fn pitch_centre(&self) -> f64 {
        self.pitch_centre
    }

    /// h_r: the roll centre's height above the road \[m\].
    #[must_use]
    pub fn roll_centre(&self) -> f64 {
        self.roll_centre
    }
}

impl Body {
    /// A body with mass `mass` \[kg\], roll inertia I_x `roll_inertia` \[kg m²\] about x,
    /// pitch inertia I_z `pitch_inertia` \[kg m²\] about z and product of inertia
    /// p = ∫ x z dm `roll_pitch_product` \[kg m²\].
    ///
    /// # Errors
    /// [`ModelError::NotFinite`], [`ModelError::NotPositive`] for a non-positive mass or
    /// inertia, [`ModelError::MassMatrixNotPositiveDefinite`] when I_x I_z ≤ p².
    ///
    /// # Example
    /// ```
    /// let body = roverdyn_model::Body::new(144.0, 35.0, 110.0, 0.0)?;
    /// assert_eq!(body.mass(), 144.0);
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn new(
        mass: f64,
        roll_inertia: f64,
        pitch_inertia: f64,
        roll_pitch_product: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::Body;
        positive(&part, "mass", mass, "kg")?;
        positive(&part, "roll_inertia", roll_inertia, "kg m^2")?;
        positive(&part, "pitch_inertia", pitch_inertia, "kg m^2")?;
        finite(&part, "roll_pitch_product", roll_pitch_product)?;
        let product_of_inertias = roll_inertia * pitch_inertia;
        let product_squared = roll_pitch_product * roll_pitch_product;
        if product_of_inertias <= product_squared {
            return Err(ModelError::MassMatrixNotPositiveDefinite {
                product_of_inertias,
                product_squared,
            });
        }
        Ok(Self {
            mass,
            roll_inertia,
            pitch_inertia,
            roll_pitch_product,
            heights: None,
        })
    }

    /// The same body riding at `heights` (a manoeuvre needs them).
    #[must_use]
    pub fn with_heights(mut self, heights: Heights) -> Self {
        self.heights = Some(heights);
        self
    }

    /// How high it rides, when the model says (`[body] ground_height`).
    #[must_use]
    pub fn heights(&self) -> Option<Heights> {
        self.heights
    }

    /// Mass m \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Roll inertia I_x about the x axis through S \[kg m²\].
    #[must_use]
    pub fn roll_inertia(&self) -> f64 {
        self.roll_inertia
    }

    /// Pitch inertia I_z about the z axis through S \[kg m²\].
    #[must_use]
    pub fn pitch_inertia(&self) -> f64 {
        self.pitch_inertia
    }

    /// Product of inertia p = ∫ x z dm \[kg m²\]; the mass matrix holds −p at (θ, φ).
    #[must_use]
    pub fn roll_pitch_product(&self) -> f64 {
        self.roll_pitch_product
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_positive_mass_with_the_number() {
        let err = Body::new(-1.0, 35.0, 110.0, 0.0).unwrap_err();
        assert_eq!(err.to_string(), "body: `mass` must be > 0, got -1 kg");
    }

    #[test]
    fn rejects_indefinite_rotational_block() {
        let err = Body::new(144.0, 35.0, 110.0, 70.0).unwrap_err();
        assert!(matches!(
            err,
            ModelError::MassMatrixNotPositiveDefinite { .. }
        ));
    }

    #[test]
    fn heights_keep_the_centres_between_the_road_and_s() {
        let h = Heights::new(0.4, 0.1, 0.0).unwrap();
        assert_eq!(
            (h.ground(), h.pitch_centre(), h.roll_centre()),
            (0.4, 0.1, 0.0)
        );
        let message = |g, p, r| Heights::new(g, p, r).unwrap_err().to_string();
        assert_eq!(
            message(0.0, 0.0, 0.0),
            "body: `ground_height` must be > 0, got 0 m"
        );
        assert_eq!(
            message(0.4, 0.4, 0.0),
            "body: `pitch_centre_height` = 0.4 m must be below `ground_height` = 0.4 m (a centre is between the road and S)"
        );
        assert_eq!(
            message(0.4, 0.0, -0.1),
            "body: `roll_centre_height` must be >= 0, got -0.1 m"
        );
        assert_eq!(
            message(0.4, f64::NAN, 0.0),
            "body: `pitch_centre_height` must be finite, got NaN"
        );
    }

    #[test]
    fn rejects_nan_inertia() {
        let err = Body::new(144.0, f64::NAN, 110.0, 0.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "body: `roll_inertia` must be finite, got NaN"
        );
    }
}
