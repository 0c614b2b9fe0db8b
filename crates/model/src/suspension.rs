//! One Kelvin–Voigt suspension: a vertical spring and dashpot in parallel between the
//! body point (x, z) and the road contact point.

use crate::contact::{Contact, TravelLimit};
use crate::error::{ModelError, Part, finite, non_negative, positive};

/// A vertical Kelvin–Voigt suspension at body point (x, z) relative to S.
///
/// Its deflection (docs/conventions.md) is δ = y + x θ − z φ − u, with u the road input at the
/// contact point (up positive); it pushes on the body with −k δ − c δ'.
/// A `Suspension` that exists has finite x, z, stiffness k > 0 and damping c ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspension {
    name: Option<String>,
    x: f64,
    z: f64,
    stiffness: f64,
    damping: f64,
    wheel: Option<Wheel>,
    contact: Option<Contact>,
    travel: Option<TravelLimit>,
}

/// An unsprung wheel under a suspension: mass m_u on a tire (k_t, c_t) that reaches the road.
///
/// With a wheel, the suspension acts between the platform point and the wheel centre,
/// δ_s = (y + x θ − z φ) − y_u, and the tire between the wheel and the road, δ_t = y_u − u
/// (docs/conventions.md). A `Wheel` that exists has m_u > 0, k_t > 0, c_t ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    mass: f64,
    tire_stiffness: f64,
    tire_damping: f64,
}

impl Wheel {
    /// A wheel of `mass` \[kg\] on a tire of `tire_stiffness` \[N/m\] and `tire_damping`
    /// \[N s/m\]; `part` labels error messages (the suspension it belongs to).
    ///
    /// # Errors
    /// [`ModelError::NotFinite`], [`ModelError::NotPositive`], [`ModelError::Negative`].
    pub fn new(
        part: &Part,
        mass: f64,
        tire_stiffness: f64,
        tire_damping: f64,
    ) -> Result<Self, ModelError> {
        positive(part, "unsprung_mass", mass, "kg")?;
        positive(part, "tire_stiffness", tire_stiffness, "N/m")?;
        non_negative(part, "tire_damping", tire_damping, "N s/m")?;
        Ok(Self {
            mass,
            tire_stiffness,
            tire_damping,
        })
    }

    /// Unsprung mass m_u \[kg\].
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Tire stiffness k_t \[N/m\].
    #[must_use]
    pub fn tire_stiffness(&self) -> f64 {
        self.tire_stiffness
    }

    /// Tire damping c_t \[N s/m\].
    #[must_use]
    pub fn tire_damping(&self) -> f64 {
        self.tire_damping
    }
}

/// Validates the point and the Kelvin–Voigt constants of a vertical element.
pub(crate) fn check_element(
    part: &Part,
    x: f64,
    z: f64,
    stiffness: f64,
    damping: f64,
) -> Result<(), ModelError> {
    let name = match part {
        Part::Suspension { name, .. }
        | Part::Mount { name, .. }
        | Part::PayloadMount { name, .. } => name.as_deref(),
        _ => None,
    };
    // The name becomes output columns (`force_<name>`): no control characters, commas or
    // quotes, which would break a CSV header or a terminal.
    if let Some(name) = name.filter(|n| n.chars().any(|c| c.is_control() || c == ',' || c == '"')) {
        return Err(ModelError::BadName {
            part: part.clone(),
            name: name.to_string(),
            reason: "an element's name holds no control characters, commas or quotes (it names output columns)",
        });
    }
    finite(part, "x", x)?;
    finite(part, "z", z)?;
    positive(part, "stiffness", stiffness, "N/m")?;
    non_negative(part, "damping", damping, "N s/m")?;
    Ok(())
}

impl Suspension {
    /// A suspension at `x` \[m\] (+ forward of S), `z` \[m\] (+ to the right) with stiffness
    /// `stiffness` \[N/m\] and damping `damping` \[N s/m\].
    ///
    /// `index` (1-based) only labels error messages.
    ///
    /// # Errors
    /// [`ModelError::NotFinite`], [`ModelError::NotPositive`] (stiffness ≤ 0),
    /// [`ModelError::Negative`] (damping < 0).
    ///
    /// # Example
    /// ```
    /// let s = roverdyn_model::Suspension::new(1, Some("1".into()), 0.75, 0.5, 40000.0, 80.0)?;
    /// assert_eq!(s.stiffness(), 40000.0);
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn new(
        index: usize,
        name: Option<String>,
        x: f64,
        z: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, ModelError> {
        let part = Part::Suspension {
            index,
            name: name.clone(),
        };
        check_element(&part, x, z, stiffness, damping)?;
        Ok(Self {
            name,
            x,
            z,
            stiffness,
            damping,
            wheel: None,
            contact: None,
            travel: None,
        })
    }

    /// The same suspension on an unsprung wheel.
    #[must_use]
    pub fn with_wheel(mut self, wheel: Wheel) -> Self {
        self.wheel = Some(wheel);
        self
    }

    /// The same suspension meeting the road by `contact` whatever the model's
    /// `[environment] contact` says (its road element: the tire with a wheel, else itself).
    #[must_use]
    pub fn with_contact(mut self, contact: Contact) -> Self {
        self.contact = Some(contact);
        self
    }

    /// The contact this suspension sets for itself (`None`: the model's).
    #[must_use]
    pub fn contact(&self) -> Option<Contact> {
        self.contact
    }

    /// The same suspension with bump and rebound stops on its spring (`None`: none).
    #[must_use]
    pub fn with_travel(mut self, travel: Option<TravelLimit>) -> Self {
        self.travel = travel;
        self
    }

    /// The stops on its spring, if any.
    #[must_use]
    pub fn travel(&self) -> Option<&TravelLimit> {
        self.travel.as_ref()
    }

    /// The unsprung wheel, when the suspension has one.
    #[must_use]
    pub fn wheel(&self) -> Option<&Wheel> {
        self.wheel.as_ref()
    }

    /// The optional name given in the model file.
    #[must_use]
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Longitudinal position x \[m\], + forward of S.
    #[must_use]
    pub fn x(&self) -> f64 {
        self.x
    }

    /// Lateral position z \[m\], + to the right of S.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_suspension_key_and_value() {
        let err = Suspension::new(3, None, -0.1, 0.5, -5000.0, 80.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 3: `stiffness` must be > 0, got -5000 N/m"
        );
    }

    #[test]
    fn negative_damping_is_rejected_zero_is_not() {
        assert!(Suspension::new(1, None, 0.0, 0.0, 1.0, 0.0).is_ok());
        let err = Suspension::new(2, Some("rear".into()), 0.0, 0.0, 1.0, -1.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 2 (\"rear\"): `damping` must be >= 0, got -1 N s/m"
        );
    }
}
