//! The platform: one rigid body on N ≥ 3 suspensions in a homogeneous gravity field.

use crate::body::Body;
use crate::contact::Contact;
use crate::error::{ModelError, Part, non_negative};
use crate::payload::{Carrier, Payload};
use crate::suspension::Suspension;
use crate::tower::Tower;

/// How many bodies a payload may stand above the platform (the tower and each payload count
/// one): the kinematics follows a carrier chain of at most this length.
pub const MAX_CARRIER_DEPTH: usize = 8;

/// Standard gravity used when a model does not give one \[m/s²\].
pub const DEFAULT_GRAVITY: f64 = 9.81;

/// Relative tolerance of the collinearity test on the suspension points: the points are
/// collinear when the smaller principal second moment of their (x, z) cloud is below
/// `COLLINEAR_TOLERANCE` times the larger one.
pub const COLLINEAR_TOLERANCE: f64 = 1e-12;

/// A validated platform: a [`Body`], at least three [`Suspension`]s whose points do not lie on
/// one line (so K is positive definite), gravity g ≥ 0 acting along −y, and optionally the
/// actuator [`Tower`] on its mounts, and any number of [`Payload`]s whose carriers form a tree
/// rooted at the platform. Suspension and mount labels ([`Platform::suspension_label`],
/// [`Platform::mount_label`], [`Payload::mount_label`]) are unique, so every output column has
/// its own name.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    body: Body,
    suspensions: Vec<Suspension>,
    gravity: f64,
    contact: Contact,
    tower: Option<Tower>,
    payloads: Vec<Payload>,
}

impl Platform {
    /// A platform from its parts; `gravity` in m/s² (acts along −y).
    ///
    /// # Errors
    /// [`ModelError::TooFewSuspensions`] for fewer than 3 suspensions,
    /// [`ModelError::Collinear`] when every suspension point lies on one line (a rigid-body
    /// mode would be free), [`ModelError::NotFinite`] / [`ModelError::Negative`] for gravity.
    ///
    /// # Example
    /// ```
    /// use roverdyn_model::{Body, Platform, Suspension};
    /// let body = Body::new(100.0, 20.0, 50.0, 0.0)?;
    /// let s = |i, x, z| Suspension::new(i, None, x, z, 1e4, 50.0);
    /// let platform = Platform::new(body, vec![s(1, 1.0, 0.0)?, s(2, -1.0, 0.5)?, s(3, -1.0, -0.5)?], 9.81)?;
    /// assert_eq!(platform.suspensions().len(), 3);
    /// # Ok::<(), roverdyn_model::ModelError>(())
    /// ```
    pub fn new(body: Body, suspensions: Vec<Suspension>, gravity: f64) -> Result<Self, ModelError> {
        non_negative(&Part::Environment, "gravity", gravity, "m/s^2")?;
        if suspensions.len() < 3 {
            return Err(ModelError::TooFewSuspensions {
                count: suspensions.len(),
            });
        }
        let points: Vec<(f64, f64)> = suspensions.iter().map(|s| (s.x(), s.z())).collect();
        if let Some(freedom) = collinear_freedom(&points) {
            return Err(ModelError::Collinear { freedom });
        }
        let platform = Self {
            body,
            suspensions,
            gravity,
            contact: Contact::Bilateral,
            tower: None,
            payloads: Vec::new(),
        };
        platform.check_labels()?;
        Ok(platform)
    }

    /// The same platform carrying `tower` (replacing any tower it had).
    ///
    /// # Errors
    /// [`ModelError::DuplicateName`] when a mount's label repeats a suspension's or another
    /// mount's.
    pub fn with_tower(mut self, tower: Tower) -> Result<Self, ModelError> {
        self.tower = Some(tower);
        self.check_labels()?;
        Ok(self)
    }

    /// The same platform carrying `payloads` (replacing any it had), in their order: a
    /// carrier may come before or after the payloads it carries.
    ///
    /// # Errors
    /// [`ModelError::DuplicateName`] for a payload name used twice or a mount label repeated
    /// anywhere in the model, [`ModelError::UnknownCarrier`] for an `on` that names no body
    /// (`"tower"` without a tower too), [`ModelError::CarrierCycle`],
    /// [`ModelError::CarrierChainTooDeep`].
    pub fn with_payloads(mut self, payloads: Vec<Payload>) -> Result<Self, ModelError> {
        self.payloads = payloads;
        self.check_carriers()?;
        self.check_labels()?;
        Ok(self)
    }

    /// The same platform whose road elements meet the road by `contact` (the model file's
    /// `[environment] contact`), unless a suspension sets its own.
    #[must_use]
    pub fn with_contact(mut self, contact: Contact) -> Self {
        self.contact = contact;
        self
    }

    /// The same platform with every road element meeting the road by `contact`, the
    /// suspensions' own settings replaced (the CLI's `--contact`).
    #[must_use]
    pub fn with_contact_everywhere(mut self, contact: Contact) -> Self {
        self.contact = contact;
        for s in &mut self.suspensions {
            *s = s.clone().with_contact(contact);
        }
        self
    }

    /// The model's contact (`[environment] contact`; default bilateral).
    #[must_use]
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// How the road element of suspension `index` (0-based) meets the road: its own setting,
    /// else the model's.
    #[must_use]
    pub fn contact_of(&self, index: usize) -> Contact {
        self.suspensions
            .get(index)
            .and_then(Suspension::contact)
            .unwrap_or(self.contact)
    }

    /// Whether any element is non-linear: a unilateral contact or a travel limit anywhere.
    #[must_use]
    pub fn is_nonlinear(&self) -> bool {
        let mounts = self
            .tower
            .iter()
            .flat_map(|t| t.mounts())
            .chain(self.payloads.iter().flat_map(|p| p.mounts()));
        (0..self.suspensions.len()).any(|i| self.contact_of(i) == Contact::Unilateral)
            || self.suspensions.iter().any(|s| s.travel().is_some())
            || mounts.into_iter().any(|m| m.travel().is_some())
    }

    /// The payloads, in input order (their coordinates follow the tower's in this order).
    #[must_use]
    pub fn payloads(&self) -> &[Payload] {
        &self.payloads
    }

    /// The centre of mass \[m from S\] of the rigid body called `name`: `platform` (S
    /// itself), `tower` or a payload's name; `None` when the model has no such body.
    #[must_use]
    pub fn centre_of_mass_of(&self, name: &str) -> Option<crate::Point> {
        match name {
            "platform" => Some([0.0; 3]),
            "tower" => self.tower.as_ref().map(Tower::centre_of_mass),
            _ => self.payload(name).map(Payload::centre_of_mass),
        }
    }

    /// The payload called `name`.
    #[must_use]
    pub fn payload(&self, name: &str) -> Option<&Payload> {
        self.payloads.iter().find(|p| p.name() == name)
    }

    /// The carriers from `payload`'s down to the platform (excluded): e.g. `[Tower]` for a
    /// payload on the tower, `[Payload("mast"), Platform]`… without the platform itself.
    ///
    /// # Panics
    /// Never for a validated platform (the chain ends at the platform).
    #[must_use]
    pub fn carrier_chain(&self, payload: &Payload) -> Vec<Carrier> {
        let mut chain = Vec::new();
        let mut carrier = payload.carrier().clone();
        while carrier != Carrier::Platform && chain.len() <= self.payloads.len() {
            chain.push(carrier.clone());
            carrier = match &carrier {
                Carrier::Payload(name) => self
                    .payload(name)
                    .map_or(Carrier::Platform, |p| p.carrier().clone()),
                _ => Carrier::Platform,
            };
        }
        chain
    }

    fn check_carriers(&self) -> Result<(), ModelError> {
        let part = |i: usize, p: &Payload| Part::Payload {
            index: i + 1,
            name: p.name().to_string(),
        };
        for (i, p) in self.payloads.iter().enumerate() {
            if let Some(j) = self.payloads[..i].iter().position(|o| o.name() == p.name()) {
                return Err(ModelError::DuplicateName {
                    part: part(i, p),
                    name: p.name().to_string(),
                    other: Box::new(part(j, &self.payloads[j])),
                });
            }
        }
        for (i, p) in self.payloads.iter().enumerate() {
            let known = match p.carrier() {
                Carrier::Platform => true,
                Carrier::Tower => self.tower.is_some(),
                Carrier::Payload(name) => self.payload(name).is_some(),
            };
            if !known {
                let mut names = vec!["platform".to_string()];
                if self.tower.is_some() {
                    names.push("tower".to_string());
                }
                names.extend(self.payloads.iter().map(|o| o.name().to_string()));
                return Err(ModelError::UnknownCarrier {
                    part: part(i, p),
                    on: p.carrier().name().to_string(),
                    known: format!("the bodies are {}", names.join(", ")),
                });
            }
        }
        for p in &self.payloads {
            // Follow the carriers from p: back at p within as many steps as there are
            // payloads is a cycle (one not through p is reported from its own members).
            let mut path = vec![p.name().to_string()];
            let mut carrier = p.carrier();
            while let Carrier::Payload(name) = carrier {
                path.push(name.clone());
                if name == p.name() {
                    return Err(ModelError::CarrierCycle {
                        cycle: path.join(" -> "),
                    });
                }
                match self.payload(name) {
                    Some(next) if path.len() <= self.payloads.len() => carrier = next.carrier(),
                    _ => break,
                }
            }
        }
        for (i, p) in self.payloads.iter().enumerate() {
            let depth = self.carrier_chain(p).len() + 1;
            if depth > MAX_CARRIER_DEPTH {
                return Err(ModelError::CarrierChainTooDeep {
                    part: part(i, p),
                    depth,
                    max: MAX_CARRIER_DEPTH,
                });
            }
        }
        Ok(())
    }

    /// The same platform with its tower frozen at azimuth ψ and elevation ϑ \[rad\]; a platform
    /// without a tower is returned unchanged.
    ///
    /// # Errors
    /// [`ModelError::NotFinite`] for a non-finite angle.
    pub fn with_tower_angles(mut self, azimuth: f64, elevation: f64) -> Result<Self, ModelError> {
        if let Some(tower) = self.tower.take() {
            self.tower = Some(tower.at_angles(azimuth, elevation)?);
        }
        Ok(self)
    }

    /// The actuator tower, when the platform carries one.
    #[must_use]
    pub fn tower(&self) -> Option<&Tower> {
        self.tower.as_ref()
    }

    /// The label of suspension `index` (0-based) in output names: its `name`, or its 1-based
    /// position when it has none.
    #[must_use]
    pub fn suspension_label(&self, index: usize) -> String {
        label(
            self.suspensions.get(index).and_then(Suspension::name),
            index,
            "",
        )
    }

    /// The label of tower mount `index` (0-based): its `name`, or `mount<j>` (j 1-based).
    #[must_use]
    pub fn mount_label(&self, index: usize) -> String {
        let name = self
            .tower
            .as_ref()
            .and_then(|t| t.mounts().get(index))
            .and_then(|m| m.name());
        label(name, index, "mount")
    }

    /// The key-path segment of an element in its group (param.rs): its name, or its 1-based
    /// position when it has none.
    pub(crate) fn segment(name: Option<&str>, index: usize) -> String {
        name.map_or_else(|| (index + 1).to_string(), str::to_string)
    }

    fn check_labels(&self) -> Result<(), ModelError> {
        // Within a group (the suspensions, the tower's mounts, one payload's mounts) every key
        // path segment names one element: a name such as "2" may not shadow the second,
        // unnamed, element's position.
        let tower_mounts: Vec<(Option<&str>, Part)> = self
            .tower
            .iter()
            .flat_map(|t| t.mounts().iter().enumerate())
            .map(|(j, m)| {
                let part = Part::Mount {
                    index: j + 1,
                    name: m.name().map(str::to_string),
                };
                (m.name(), part)
            })
            .collect();
        let mut groups = vec![tower_mounts];
        for p in &self.payloads {
            groups.push(
                p.mounts()
                    .iter()
                    .enumerate()
                    .map(|(j, m)| {
                        let part = Part::PayloadMount {
                            payload: p.name().to_string(),
                            index: j + 1,
                            name: m.name().map(str::to_string),
                        };
                        (m.name(), part)
                    })
                    .collect(),
            );
        }
        for group in &groups {
            for (j, (name, part)) in group.iter().enumerate() {
                let segment = Self::segment(*name, j);
                if let Some(k) = (0..j).find(|&k| Self::segment(group[k].0, k) == segment) {
                    return Err(ModelError::DuplicateName {
                        part: part.clone(),
                        name: segment,
                        other: Box::new(group[k].1.clone()),
                    });
                }
            }
        }

        let mut seen: Vec<(String, Part)> = Vec::new();
        let suspensions = self.suspensions.iter().enumerate().map(|(i, s)| {
            let part = Part::Suspension {
                index: i + 1,
                name: s.name().map(str::to_string),
            };
            (self.suspension_label(i), part)
        });
        let mounts = self
            .tower
            .iter()
            .flat_map(|t| t.mounts().iter())
            .enumerate();
        let mounts = mounts.map(|(j, m)| {
            let part = Part::Mount {
                index: j + 1,
                name: m.name().map(str::to_string),
            };
            (self.mount_label(j), part)
        });
        let payload_mounts = self.payloads.iter().flat_map(|p| {
            p.mounts().iter().enumerate().map(move |(j, m)| {
                let part = Part::PayloadMount {
                    payload: p.name().to_string(),
                    index: j + 1,
                    name: m.name().map(str::to_string),
                };
                (p.mount_label(j), part)
            })
        });
        for (name, part) in suspensions.chain(mounts).chain(payload_mounts) {
            if let Some((_, other)) = seen.iter().find(|(n, _)| *n == name) {
                return Err(ModelError::DuplicateName {
                    part,
                    name,
                    other: Box::new(other.clone()),
                });
            }
            seen.push((name, part));
        }
        Ok(())
    }

    /// The paper's platform (§7.1) in the frame of docs/conventions.md.
    #[must_use]
    pub fn paper() -> Self {
        const TABLE: [(f64, f64, f64); 6] = [
            (0.75, 0.5, 40000.0),
            (0.75, -0.3, 40000.0),
            (-0.10, 0.5, 50000.0),
            (-0.10, -0.3, 50000.0),
            (-0.75, 0.5, 50000.0),
            (-0.75, -0.3, 50000.0),
        ];
        let suspensions = TABLE
            .iter()
            .enumerate()
            .map(|(i, &(x, z, k))| Suspension::new(i + 1, Some((i + 1).to_string()), x, z, k, 80.0))
            .collect::<Result<Vec<_>, _>>()
            .expect("the paper's suspensions are valid");
        let body = Body::new(144.0, 35.0, 110.0, 0.0).expect("the paper's body is valid");
        Self::new(body, suspensions, DEFAULT_GRAVITY).expect("the paper's platform is valid")
    }

    /// The rigid body.
    #[must_use]
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The suspensions, in input order.
    #[must_use]
    pub fn suspensions(&self) -> &[Suspension] {
        &self.suspensions
    }

    /// Gravitational acceleration g \[m/s²\], acting along −y.
    #[must_use]
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
}

/// An output label: `name` with the characters a CSV header cannot hold replaced by `_`, or
/// `prefix` and the 1-based position.
pub(crate) fn label(name: Option<&str>, index: usize, prefix: &str) -> String {
    name.map_or_else(
        || format!("{prefix}{}", index + 1),
        |n| n.replace([',', ' ', '"'], "_"),
    )
}

/// Which rigid-body motion is free when all support points (x, z) lie on one line, if they do.
pub(crate) fn collinear_freedom(points: &[(f64, f64)]) -> Option<&'static str> {
    let n = points.len() as f64;
    let (mx, mz) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, z)| (a + x / n, b + z / n));
    let (mut sxx, mut szz, mut sxz) = (0.0, 0.0, 0.0);
    for &(x, z) in points {
        let (dx, dz) = (x - mx, z - mz);
        sxx += dx * dx;
        szz += dz * dz;
        sxz += dx * dz;
    }
    // Principal second moments of the point cloud.
    let mean = 0.5 * (sxx + szz);
    let radius = (0.25 * (sxx - szz).powi(2) + sxz * sxz).sqrt();
    let (large, small) = (mean + radius, mean - radius);
    if large <= 0.0 {
        return Some("all points coincide, roll and pitch are unrestrained");
    }
    if small > COLLINEAR_TOLERANCE * large {
        return None;
    }
    // Direction of the line: eigenvector of the larger moment.
    let (dir_x, dir_z) = if sxz.abs() > 0.0 {
        (large - szz, sxz)
    } else if sxx >= szz {
        (1.0, 0.0)
    } else {
        (0.0, 1.0)
    };
    let norm = dir_x.hypot(dir_z);
    if (dir_z / norm).abs() < 1e-9 {
        Some("roll is unrestrained")
    } else if (dir_x / norm).abs() < 1e-9 {
        Some("pitch is unrestrained")
    } else {
        Some("rotation about the line through the suspension points is unrestrained")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(points: &[(f64, f64)]) -> Vec<Suspension> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(x, z))| Suspension::new(i + 1, None, x, z, 1e4, 10.0).unwrap())
            .collect()
    }

    fn body() -> Body {
        Body::new(100.0, 10.0, 20.0, 0.0).unwrap()
    }

    #[test]
    fn collinear_along_x_frees_roll() {
        let err =
            Platform::new(body(), at(&[(1.0, 0.2), (0.0, 0.2), (-1.0, 0.2)]), 9.81).unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension points are collinear: roll is unrestrained"
        );
    }

    #[test]
    fn collinear_along_z_frees_pitch() {
        let err =
            Platform::new(body(), at(&[(0.3, 1.0), (0.3, 0.0), (0.3, -1.0)]), 9.81).unwrap_err();
        assert_eq!(
            err,
            ModelError::Collinear {
                freedom: "pitch is unrestrained"
            }
        );
    }

    #[test]
    fn oblique_line_and_single_point() {
        let err =
            Platform::new(body(), at(&[(1.0, 1.0), (0.0, 0.0), (-2.0, -2.0)]), 9.81).unwrap_err();
        assert!(err.to_string().contains("rotation about the line"));
        let err = Platform::new(body(), at(&[(0.5, 0.5); 3]), 9.81).unwrap_err();
        assert!(err.to_string().contains("roll and pitch are unrestrained"));
    }

    #[test]
    fn too_few_and_bad_gravity() {
        let err = Platform::new(body(), at(&[(1.0, 0.0), (0.0, 1.0)]), 9.81).unwrap_err();
        assert_eq!(err, ModelError::TooFewSuspensions { count: 2 });
        let err =
            Platform::new(body(), at(&[(1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]), -1.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "environment: `gravity` must be >= 0, got -1 m/s^2"
        );
    }

    #[test]
    fn paper_platform_matches_conventions_table() {
        let p = Platform::paper();
        assert_eq!(p.suspensions().len(), 6);
        assert_eq!(p.suspensions()[3].z().to_bits(), (-0.3_f64).to_bits());
        assert_eq!(p.suspensions()[4].x().to_bits(), (-0.75_f64).to_bits());
        assert_eq!(
            p.suspensions()[0].stiffness().to_bits(),
            40000.0_f64.to_bits()
        );
        assert_eq!(p.body().pitch_inertia().to_bits(), 110.0_f64.to_bits());
        assert_eq!(p.suspension_label(3), "4");
        assert!(p.tower().is_none());
    }

    #[test]
    fn labels_must_be_unique() {
        let s = |i, name: &str, x, z| {
            Suspension::new(i, Some(name.to_string()), x, z, 1e4, 10.0).unwrap()
        };
        let err = Platform::new(
            body(),
            vec![
                s(1, "a", 1.0, 0.0),
                s(2, "b", 0.0, 1.0),
                s(3, "a", 0.0, -1.0),
            ],
            9.81,
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "suspension 3 (\"a\"): name \"a\" is already used by suspension 1 (\"a\")"
        );
    }
}
