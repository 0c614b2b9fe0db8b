//! How a road element meets the road ([`Contact`]) and the bump and rebound stops of an
//! element ([`TravelLimit`]): the model's non-linear elements (docs/conventions.md, "Contact
//! and travel limits"). They do not enter the linear system: at static equilibrium every
//! contact is compressed and every stop free.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, Part, positive};

/// Whether the element that touches the road (the suspension without a wheel, the tire with
/// one) can pull on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contact {
    /// The linear element: its force k p + c p' at every compression p, tensile too.
    #[default]
    Bilateral,
    /// The element only pushes: max(0, k p + c p') while compressed (p > 0), nothing while
    /// airborne.
    Unilateral,
}

impl Contact {
    /// The spelling of model files and flags: `bilateral`, `unilateral`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Bilateral => "bilateral",
            Self::Unilateral => "unilateral",
        }
    }
}

impl fmt::Display for Contact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A contact spelled neither `bilateral` nor `unilateral`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown contact \"{0}\": expected \"bilateral\" or \"unilateral\"")]
pub struct UnknownContact(pub String);

impl FromStr for Contact {
    type Err = UnknownContact;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "bilateral" => Ok(Self::Bilateral),
            "unilateral" => Ok(Self::Unilateral),
            other => Err(UnknownContact(other.to_string())),
        }
    }
}

/// Bump and rebound stops on an element (a suspension's spring or a mount): beyond a travel
/// `extension` e or `compression` r from static, a stop of stiffness k_s acts on the element's
/// upper body with `−k_s (δ − e)` for δ > e and `−k_s (δ + r)` for δ < −r (δ the deflection
/// from static, extension positive). A `TravelLimit` that exists has e, r and k_s finite and
/// > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TravelLimit {
    extension: f64,
    compression: f64,
    stop_stiffness: f64,
}

impl TravelLimit {
    /// Stops at `extension` \[m\] and `compression` \[m\] from static with stiffness
    /// `stop_stiffness` \[N/m\]; `part` labels error messages.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] (or [`ModelError::NotFinite`]) naming the key.
    ///
    /// # Example
    /// ```
    /// use roverdyn_model::{Part, TravelLimit};
    /// let part = Part::Suspension { index: 1, name: None };
    /// let stops = TravelLimit::new(&part, 0.04, 0.03, 1e6)?;
    /// assert_eq!(stops.compression(), 0.03);
    /// let err = TravelLimit::new(&part, 0.04, 0.0, 1e6).unwrap_err();
    /// assert_eq!(err.to_string(), "suspension 1: `travel_compression` must be > 0, got 0 m");
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn new(
        part: &Part,
        extension: f64,
        compression: f64,
        stop_stiffness: f64,
    ) -> Result<Self, ModelError> {
        positive(part, "travel_extension", extension, "m")?;
        positive(part, "travel_compression", compression, "m")?;
        positive(part, "stop_stiffness", stop_stiffness, "N/m")?;
        Ok(Self {
            extension,
            compression,
            stop_stiffness,
        })
    }

    /// The three keys of a model file's table: all three or none.
    ///
    /// # Errors
    /// [`ModelError::Requires`] naming the first missing key and one that was given, or the
    /// errors of [`TravelLimit::new`].
    pub(crate) fn from_keys(
        part: &Part,
        extension: Option<f64>,
        compression: Option<f64>,
        stop_stiffness: Option<f64>,
    ) -> Result<Option<Self>, ModelError> {
        let keys = [
            ("travel_extension", extension),
            ("travel_compression", compression),
            ("stop_stiffness", stop_stiffness),
        ];
        let given = keys.iter().find(|(_, v)| v.is_some()).map(|(k, _)| *k);
        let missing = keys.iter().find(|(_, v)| v.is_none()).map(|(k, _)| *k);
        match (given, missing) {
            (None, _) => Ok(None),
            (Some(with), Some(key)) => Err(ModelError::Requires {
                part: part.clone(),
                key,
                with,
            }),
            (Some(_), None) => Self::new(
                part,
                extension.unwrap_or_default(),
                compression.unwrap_or_default(),
                stop_stiffness.unwrap_or_default(),
            )
            .map(Some),
        }
    }

    /// Travel in extension e \[m\] from static.
    #[must_use]
    pub fn extension(&self) -> f64 {
        self.extension
    }

    /// Travel in compression r \[m\] from static.
    #[must_use]
    pub fn compression(&self) -> f64 {
        self.compression
    }

    /// The stops' stiffness k_s \[N/m\].
    #[must_use]
    pub fn stop_stiffness(&self) -> f64 {
        self.stop_stiffness
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_spellings_round_trip() {
        for c in [Contact::Bilateral, Contact::Unilateral] {
            assert_eq!(c.as_str().parse::<Contact>(), Ok(c));
        }
        assert_eq!(
            "Unilateral".parse::<Contact>().unwrap_err().to_string(),
            "unknown contact \"Unilateral\": expected \"bilateral\" or \"unilateral\""
        );
    }

    #[test]
    fn travel_keys_all_or_none() {
        let part = Part::Suspension {
            index: 2,
            name: None,
        };
        assert_eq!(TravelLimit::from_keys(&part, None, None, None), Ok(None));
        let err = TravelLimit::from_keys(&part, Some(0.1), None, Some(1e5)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 2: `travel_compression` is required with `travel_extension`"
        );
        let err = TravelLimit::from_keys(&part, Some(0.1), Some(0.1), Some(-1.0)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 2: `stop_stiffness` must be > 0, got -1 N/m"
        );
        let ok = TravelLimit::from_keys(&part, Some(0.1), Some(0.05), Some(1e5)).unwrap();
        assert_eq!(ok.map(|t| t.extension()), Some(0.1));
    }
}

#[cfg(test)]
mod file_tests {
    use crate::{Contact, Platform};

    fn paper_with(environment: &str, suspension_keys: &str) -> String {
        let text = Platform::paper().to_toml_string();
        let text = text.replacen(
            "[environment]\n",
            &format!("[environment]\n{environment}\n"),
            1,
        );
        text.replacen(
            "[[suspension]]\n",
            &format!("[[suspension]]\n{suspension_keys}\n"),
            1,
        )
    }

    #[test]
    fn contact_and_travel_keys_load_and_round_trip() {
        let text = paper_with(
            "contact = \"unilateral\"",
            "contact = \"bilateral\"\ntravel_extension = 0.05\ntravel_compression = 0.04\nstop_stiffness = 2e6",
        );
        let p = Platform::from_toml_str(&text, "m.toml".as_ref()).unwrap();
        assert_eq!(p.contact(), Contact::Unilateral);
        assert_eq!(p.contact_of(0), Contact::Bilateral);
        assert_eq!(p.contact_of(1), Contact::Unilateral);
        assert_eq!(
            p.suspensions()[0].travel().map(|t| t.stop_stiffness()),
            Some(2e6)
        );
        assert!(p.is_nonlinear());
        let again = Platform::from_toml_str(&p.to_toml_string(), "m.toml".as_ref()).unwrap();
        assert_eq!(again, p);
        assert!(!Platform::paper().is_nonlinear());
    }

    #[test]
    fn bad_contact_and_travel_name_the_key() {
        let err =
            Platform::from_toml_str(&paper_with("contact = \"sticky\"", ""), "m.toml".as_ref())
                .unwrap_err()
                .to_string();
        assert!(
            err.contains("environment.contact") && err.contains("sticky"),
            "{err}"
        );
        let err =
            Platform::from_toml_str(&paper_with("", "stop_stiffness = 1e6"), "m.toml".as_ref())
                .unwrap_err()
                .to_string();
        assert_eq!(
            err,
            "m.toml: suspension 1 (\"1\"): `travel_extension` is required with `stop_stiffness`"
        );
    }
}
