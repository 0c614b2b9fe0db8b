//! The layout of a platform model: its bodies, its generalized coordinates in their fixed
//! order, and its elements.

use roverdyn_model::{Carrier, Contact, Platform};

use crate::coordinates::{Coordinate, DOF_NAMES, Quantity, TOWER_DOF_NAMES};
use crate::elements::{Attachment, Element, ElementKind};
use crate::frame::{BodyFrame, Lever, MAX_LEVERS, Rotation};

/// What a body of the layout is: which part of the model owns its inertia.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// The platform (the model's `Body`).
    Platform,
    /// The actuator tower.
    Tower,
    /// The payload at this position of `Platform::payloads`.
    Payload(usize),
    /// The unsprung wheel under the suspension at this position.
    Wheel(usize),
}

/// How a body moves.
// A body frame carries its carriers' levers inline so that frames stay `Copy` (they are built
// once per layout and read, never copied in a stepping loop): the size is accepted.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Bounce, pitch and roll of a rigid body.
    Rigid(BodyFrame),
    /// Vertical translation only: the coordinate at this index (an unsprung wheel).
    Vertical(usize),
}

/// One body of a layout: what it is, its name (`platform`, `tower`, the payload's name,
/// `wheel_<label>`), how it moves and the body it stands on (an index into
/// [`Layout::bodies`]; `None` for the platform and for wheels, which stand on the road).
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutBody {
    /// What it is.
    pub kind: BodyKind,
    /// Its name.
    pub name: String,
    /// How it moves.
    pub motion: Motion,
    /// The body it stands on.
    pub carrier: Option<usize>,
}

impl LayoutBody {
    /// The rigid body's frame (`None` for a wheel).
    #[must_use]
    pub fn frame(&self) -> Option<BodyFrame> {
        match self.motion {
            Motion::Rigid(frame) => Some(frame),
            Motion::Vertical(_) => None,
        }
    }
}

/// The bodies, coordinates and elements of a [`Platform`] (docs/conventions.md, "Several bodies").
///
/// Bodies, in this order: the platform, the tower, the payloads in the model's order, the
/// wheels. Coordinates, in the same order: `y, theta, phi` (the platform), then
/// `y_w, theta_w, phi_w` when there is a tower (its base B's vertical displacement and its
/// absolute pitch and roll), then `y_<name>, theta_<name>, phi_<name>` per payload, then
/// `wheel_<label>` for each suspension with an unsprung mass.
/// Elements, in this order: per suspension its spring/damper (to the road, or to its wheel)
/// followed by its tire when it has a wheel; then the tower's mounts; then each payload's.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    coordinates: Vec<Coordinate>,
    bodies: Vec<LayoutBody>,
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
        let mut coordinates: Vec<Coordinate> = rigid(DOF_NAMES.map(str::to_string)).collect();
        let mut bodies = vec![LayoutBody {
            kind: BodyKind::Platform,
            name: "platform".to_string(),
            motion: Motion::Rigid(BodyFrame::PLATFORM),
            carrier: None,
        }];
        let tower_first = coordinates.len();
        if platform.tower().is_some() {
            coordinates.extend(rigid(TOWER_DOF_NAMES.map(str::to_string)));
        }
        let payloads = platform.payloads();
        let payload_first = coordinates.len();
        for p in payloads {
            let n = p.name();
            coordinates.extend(rigid([
                format!("y_{n}"),
                format!("theta_{n}"),
                format!("phi_{n}"),
            ]));
        }
        let payload_index = |name: &str| payloads.iter().position(|p| p.name() == name);
        // A rigid body whose coordinates start at `first`, with base point `base` on
        // `carrier`: its levers follow the carriers down to the platform (docs/conventions.md,
        // the displacement rule applied recursively).
        let frame = |first: usize, base: [f64; 3], carrier: &Carrier| {
            let mut carriers = [None; MAX_LEVERS];
            let mut height = base[1];
            let mut below = carrier.clone();
            for slot in &mut carriers {
                let (pitch, roll, origin_height, next) = match &below {
                    Carrier::Platform => (1, 2, 0.0, None),
                    Carrier::Tower => {
                        let y_b = platform.tower().map_or(0.0, |t| t.base()[1]);
                        (
                            tower_first + 1,
                            tower_first + 2,
                            y_b,
                            Some(Carrier::Platform),
                        )
                    }
                    Carrier::Payload(name) => {
                        let k = payload_index(name).expect("a validated carrier exists");
                        let first = payload_first + 3 * k;
                        let p = &payloads[k];
                        (first + 1, first + 2, p.base()[1], Some(p.carrier().clone()))
                    }
                };
                *slot = Some(Lever {
                    pitch,
                    roll,
                    height: height - origin_height,
                });
                height = origin_height;
                match next {
                    Some(c) => below = c,
                    None => break,
                }
            }
            BodyFrame {
                bounce: first,
                pitch: first + 1,
                roll: first + 2,
                origin: base,
                carriers,
            }
        };
        let body_index = |carrier: &Carrier| match carrier {
            Carrier::Platform => 0,
            Carrier::Tower => 1,
            Carrier::Payload(name) => {
                1 + usize::from(platform.tower().is_some())
                    + payload_index(name).expect("a validated carrier exists")
            }
        };
        if let Some(t) = platform.tower() {
            bodies.push(LayoutBody {
                kind: BodyKind::Tower,
                name: "tower".to_string(),
                motion: Motion::Rigid(frame(tower_first, t.base(), &Carrier::Platform)),
                carrier: Some(0),
            });
        }
        for (i, p) in payloads.iter().enumerate() {
            bodies.push(LayoutBody {
                kind: BodyKind::Payload(i),
                name: p.name().to_string(),
                motion: Motion::Rigid(frame(payload_first + 3 * i, p.base(), p.carrier())),
                carrier: Some(body_index(p.carrier())),
            });
        }
        let wheels: Vec<Option<usize>> = platform
            .suspensions()
            .iter()
            .enumerate()
            .map(|(i, s)| {
                s.wheel().map(|_| {
                    let name = format!("wheel_{}", platform.suspension_label(i));
                    coordinates.push(Coordinate {
                        name: name.clone(),
                        quantity: Quantity::Length,
                    });
                    let index = coordinates.len() - 1;
                    bodies.push(LayoutBody {
                        kind: BodyKind::Wheel(i),
                        name,
                        motion: Motion::Vertical(index),
                        carrier: None,
                    });
                    index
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
            // The stops act on the suspension's spring; the road element (the tire with a
            // wheel, else the suspension itself) meets the road by the suspension's contact.
            let unilateral = platform.contact_of(i) == Contact::Unilateral;
            let travel = s.travel().copied();
            match (s.wheel(), wheels[i]) {
                (Some(wheel), Some(index)) => {
                    let hub = Attachment::Wheel { index };
                    let mut spring = element(
                        &label,
                        ElementKind::Suspension,
                        s.stiffness(),
                        s.damping(),
                        point,
                        hub,
                    );
                    spring.travel = travel;
                    elements.push(spring);
                    let mut tire = element(
                        &label,
                        ElementKind::Tire,
                        wheel.tire_stiffness(),
                        wheel.tire_damping(),
                        hub,
                        road,
                    );
                    tire.unilateral = unilateral;
                    elements.push(tire);
                }
                _ => {
                    let mut spring = element(
                        &label,
                        ElementKind::Suspension,
                        s.stiffness(),
                        s.damping(),
                        point,
                        road,
                    );
                    spring.travel = travel;
                    spring.unilateral = unilateral;
                    elements.push(spring);
                }
            }
        }
        // Mounts: between each mounted body and its carrier, at the mount's (x, z).
        let mounted = platform
            .tower()
            .map(|t| {
                (
                    t.mounts(),
                    (0..t.mounts().len())
                        .map(|j| platform.mount_label(j))
                        .collect::<Vec<_>>(),
                )
            })
            .into_iter()
            .chain(payloads.iter().map(|p| {
                (
                    p.mounts(),
                    (0..p.mounts().len()).map(|j| p.mount_label(j)).collect(),
                )
            }));
        let rigid_bodies: Vec<&LayoutBody> = bodies
            .iter()
            .filter(|b| matches!(b.kind, BodyKind::Tower | BodyKind::Payload(_)))
            .collect();
        for ((mounts, labels), body) in mounted.zip(rigid_bodies) {
            let frame = body.frame().expect("mounted bodies are rigid");
            let below = bodies[body.carrier.expect("mounted bodies stand on a carrier")]
                .frame()
                .expect("carriers are rigid");
            for (m, label) in mounts.iter().zip(labels) {
                let on = |frame| Attachment::Body {
                    frame,
                    x: m.x(),
                    z: m.z(),
                };
                let mut mount = element(
                    &label,
                    ElementKind::Mount,
                    m.stiffness(),
                    m.damping(),
                    on(frame),
                    on(below),
                );
                mount.travel = m.travel().copied();
                elements.push(mount);
            }
        }
        Self {
            coordinates,
            bodies,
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
        self.frame_of("tower")
    }

    /// The bodies in their order (platform, tower, payloads, wheels).
    #[must_use]
    pub fn bodies(&self) -> &[LayoutBody] {
        &self.bodies
    }

    /// The frame of the rigid body called `name` (`platform`, `tower` or a payload's name).
    #[must_use]
    pub fn frame_of(&self, name: &str) -> Option<BodyFrame> {
        self.bodies
            .iter()
            .find(|b| b.name == name)
            .and_then(LayoutBody::frame)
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
fn rigid(names: [String; 3]) -> impl Iterator<Item = Coordinate> {
    names
        .into_iter()
        .zip([Quantity::Length, Quantity::Angle, Quantity::Angle])
        .map(|(name, quantity)| Coordinate { name, quantity })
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
        unilateral: false,
        travel: None,
    }
}
