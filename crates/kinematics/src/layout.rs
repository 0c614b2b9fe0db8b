//! The layout of a platform model: its bodies, its generalized coordinates in their fixed
//! order, and its elements.

use roverdyn_model::Platform;

use crate::coordinates::{Coordinate, DOF_NAMES, Quantity, TOWER_DOF_NAMES};
use crate::elements::{Attachment, Element, ElementKind};
use crate::frame::{BodyFrame, Rotation};

/// The bodies, coordinates and elements of a [`Platform`] (docs/conventions.md, "Several bodies").
///
/// Coordinates, in this order everywhere: `y, theta, phi` (the platform), then
/// `y_w, theta_w, phi_w` when there is a tower (its base B's vertical displacement and its
/// absolute pitch and roll), then `wheel_<label>` for each suspension with an unsprung mass.
/// Elements, in this order: per suspension its spring/damper (to the road, or to its wheel)
/// followed by its tire when it has a wheel; then the tower's mounts.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    coordinates: Vec<Coordinate>,
    tower: Option<BodyFrame>,
    wheels: Vec<Option<usize>>,
    elements: Vec<Element>,
    inputs: usize,
}

impl Layout {
    /// The layout of `platform`.
    ///
    /// # Example
    /// ```
    /// let layout = roverdyn_kinematics::Layout::of(&roverdyn_model::Platform::paper());
    /// assert_eq!(layout.names(), ["y", "theta", "phi"]);
    /// assert_eq!(layout.elements().len(), 6);
    /// ```
    #[must_use]
    pub fn of(platform: &Platform) -> Self {
        let mut coordinates: Vec<Coordinate> = rigid(DOF_NAMES).collect();
        let tower = platform.tower().map(|t| {
            let first = coordinates.len();
            coordinates.extend(rigid(TOWER_DOF_NAMES));
            BodyFrame {
                bounce: first,
                pitch: first + 1,
                roll: first + 2,
                origin: t.base(),
                carrier: Some((BodyFrame::PLATFORM.pitch, BodyFrame::PLATFORM.roll)),
            }
        });
        let wheels: Vec<Option<usize>> = platform
            .suspensions()
            .iter()
            .enumerate()
            .map(|(i, s)| {
                s.wheel().map(|_| {
                    coordinates.push(Coordinate {
                        name: format!("wheel_{}", platform.suspension_label(i)),
                        quantity: Quantity::Length,
                    });
                    coordinates.len() - 1
                })
            })
            .collect();
        let mut elements = Vec::new();
        for (i, s) in platform.suspensions().iter().enumerate() {
            let label = platform.suspension_label(i);
            let road = Attachment::Road { input: i };
            let point = Attachment::Body {
                frame: BodyFrame::PLATFORM,
                x: s.x(),
                z: s.z(),
            };
            match (s.wheel(), wheels[i]) {
                (Some(wheel), Some(index)) => {
                    let hub = Attachment::Wheel { index };
                    elements.push(element(
                        &label,
                        ElementKind::Suspension,
                        s.stiffness(),
                        s.damping(),
                        point,
                        hub,
                    ));
                    elements.push(element(
                        &label,
                        ElementKind::Tire,
                        wheel.tire_stiffness(),
                        wheel.tire_damping(),
                        hub,
                        road,
                    ));
                }
                _ => elements.push(element(
                    &label,
                    ElementKind::Suspension,
                    s.stiffness(),
                    s.damping(),
                    point,
                    road,
                )),
            }
        }
        if let (Some(t), Some(frame)) = (platform.tower(), tower) {
            for (j, m) in t.mounts().iter().enumerate() {
                let on = |frame| Attachment::Body {
                    frame,
                    x: m.x(),
                    z: m.z(),
                };
                elements.push(element(
                    &platform.mount_label(j),
                    ElementKind::Mount,
                    m.stiffness(),
                    m.damping(),
                    on(frame),
                    on(BodyFrame::PLATFORM),
                ));
            }
        }
        Self {
            coordinates,
            tower,
            wheels,
            elements,
            inputs: platform.suspensions().len(),
        }
    }

    /// Number of generalized coordinates n.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of road inputs N (one per suspension).
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// The coordinates in their order.
    #[must_use]
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    /// The coordinate names in their order.
    #[must_use]
    pub fn names(&self) -> Vec<&str> {
        self.coordinates.iter().map(|c| c.name.as_str()).collect()
    }

    /// Index of the coordinate called `name`.
    #[must_use]
    pub fn index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// The platform's frame (coordinates 0, 1, 2).
    #[must_use]
    pub fn platform_frame(&self) -> BodyFrame {
        BodyFrame::PLATFORM
    }

    /// The tower's frame, when there is a tower.
    #[must_use]
    pub fn tower_frame(&self) -> Option<BodyFrame> {
        self.tower
    }

    /// The coordinate index of suspension `i`'s wheel, when it has one.
    #[must_use]
    pub fn wheel_coordinate(&self, i: usize) -> Option<usize> {
        self.wheels.get(i).copied().flatten()
    }

    /// The elements in their order.
    #[must_use]
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Deflection of every element at `q` with no road input, e.g. the static deflections at
    /// the static equilibrium q_st (paper eq. 6, computed by the linear crate).
    ///
    /// # Panics
    /// If `q` has fewer than [`Layout::dof`] entries.
    #[must_use]
    pub fn deflections(&self, q: &[f64]) -> Vec<f64> {
        let u = vec![0.0; self.inputs];
        self.elements
            .iter()
            .map(|e| e.deflection(q, &u, Rotation::SmallAngle))
            .collect()
    }
}

/// A rigid body's bounce, pitch and roll coordinates.
fn rigid(names: [&'static str; 3]) -> impl Iterator<Item = Coordinate> {
    names
        .into_iter()
        .zip([Quantity::Length, Quantity::Angle, Quantity::Angle])
        .map(|(name, quantity)| Coordinate {
            name: name.to_string(),
            quantity,
        })
}

fn element(
    label: &str,
    kind: ElementKind,
    stiffness: f64,
    damping: f64,
    upper: Attachment,
    lower: Attachment,
) -> Element {
    Element {
        label: label.to_string(),
        kind,
        stiffness,
        damping,
        upper,
        lower,
    }
}
