//! Elements: vertical Kelvin–Voigt springs and dampers between two attachment points. Each
//! element's deflection is written once, here; energies, matrices, forces, the energy account
//! and the output columns all follow from it.

use roverdyn_model::TravelLimit;

use crate::coordinates::Scalar;
use crate::frame::{BodyFrame, Rotation};

/// Where an end of an element is attached.
// A body frame carries its carriers' levers inline so that frames stay `Copy` (they are built
// once per layout and read, never copied in a stepping loop): the size is accepted.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attachment {
    /// The point (x, z) \[m from S\] of a body moving in bounce, pitch and roll.
    Body {
        /// The body.
        frame: BodyFrame,
        /// Longitudinal position \[m\].
        x: f64,
        /// Lateral position \[m\].
        z: f64,
    },
    /// The centre of an unsprung wheel: coordinate `index` of q, its vertical displacement.
    Wheel {
        /// Index in q.
        index: usize,
    },
    /// The road under suspension `input` (0-based): displacement u_i, up positive.
    Road {
        /// Index in u.
        input: usize,
    },
}

impl Attachment {
    /// Vertical displacement of the attachment point \[m\].
    fn displacement<D: Scalar>(&self, q: &[D], u: &[D], rotation: Rotation) -> D {
        match *self {
            Self::Body { frame, x, z } => frame.vertical_displacement(q, x, z, rotation),
            Self::Wheel { index } => q[index],
            Self::Road { input } => u[input],
        }
    }

    /// Vertical velocity of the attachment point \[m/s\].
    fn velocity<D: Scalar>(&self, q: &[D], q_dot: &[D], u_dot: &[D], rotation: Rotation) -> D {
        match *self {
            Self::Body { frame, x, z } => frame.vertical_velocity(q, q_dot, x, z, rotation),
            Self::Wheel { index } => q_dot[index],
            Self::Road { input } => u_dot[input],
        }
    }
}

/// What an element is, for output names and messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    /// A suspension between the platform and the road or its wheel.
    Suspension,
    /// A tire between a wheel and the road.
    Tire,
    /// A tower mount between the platform and the tower.
    Mount,
}

/// A vertical Kelvin–Voigt element (stiffness k, damping c) between an upper and a lower
/// attachment: its deflection (extension positive) is δ = w_upper − w_lower, with w the
/// vertical displacement of each attachment point; it pulls the upper end down with
/// k δ + c δ' and the lower end up with the same force.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// The label of its suspension or mount (`1`, `w1`, …): output columns are
    /// `deflection_<label>` (suspensions and mounts) and `tire_deflection_<label>` (tires).
    pub label: String,
    /// What it is.
    pub kind: ElementKind,
    /// Stiffness k \[N/m\].
    pub stiffness: f64,
    /// Damping c \[N s/m\].
    pub damping: f64,
    /// The end on the body above.
    pub upper: Attachment,
    /// The end below (a body point, a wheel or the road).
    pub lower: Attachment,
    /// Whether it stands on the road and can only push on it (docs/conventions.md, "Contact
    /// and travel limits"): false for a bilateral road element and for every element that
    /// does not touch the road. The linear system takes every element as bilateral.
    pub unilateral: bool,
    /// Its bump and rebound stops, if any (not in the linear system: free at static).
    pub travel: Option<TravelLimit>,
}

impl Element {
    /// Deflection δ = w_upper − w_lower \[m\] for coordinates `q` and road inputs `u`
    /// (negative: compressed). For a suspension straight on the road this is docs/conventions.md's
    /// `δ_i = y + x_i θ − z_i φ − u_i`; for a mount
    /// `δ_j = [y_w + (x_j − x_b) θ_w − (z_j − z_b) φ_w] − [y + x_j θ − z_j φ]`.
    #[must_use]
    pub fn deflection<D: Scalar>(&self, q: &[D], u: &[D], rotation: Rotation) -> D {
        let (upper, lower) = self.end_displacements(q, u, rotation);
        upper - lower
    }

    /// Vertical displacements (w_upper, w_lower) \[m\] of the two ends, whose difference is the
    /// deflection.
    #[must_use]
    pub fn end_displacements<D: Scalar>(&self, q: &[D], u: &[D], rotation: Rotation) -> (D, D) {
        (
            self.upper.displacement(q, u, rotation),
            self.lower.displacement(q, u, rotation),
        )
    }

    /// Deflection rate δ' \[m/s\]: the time derivative of [`Element::deflection`].
    #[must_use]
    pub fn deflection_rate<D: Scalar>(
        &self,
        q: &[D],
        q_dot: &[D],
        u_dot: &[D],
        rotation: Rotation,
    ) -> D {
        self.upper.velocity(q, q_dot, u_dot, rotation)
            - self.lower.velocity(q, q_dot, u_dot, rotation)
    }

    /// The element's small-angle deflection as a linear map, δ = gᵀ q − u_i: `(g, road)` with
    /// g ∈ Rⁿ (`dof` entries) and `road` the index of the road input it reads, if any. Taken
    /// from [`Element::deflection`] itself (one evaluation per coordinate of the linear map).
    #[must_use]
    pub fn gradient(&self, dof: usize, inputs: usize) -> (Vec<f64>, Option<usize>) {
        let u = vec![0.0; inputs];
        let mut q = vec![0.0; dof];
        let g = (0..dof)
            .map(|i| {
                q[i] = 1.0;
                let value = self.deflection(&q, &u, Rotation::SmallAngle);
                q[i] = 0.0;
                value
            })
            .collect();
        (g, self.road_input())
    }

    /// The road input (0-based suspension index) the element stands on, if it does.
    #[must_use]
    pub fn road_input(&self) -> Option<usize> {
        [self.upper, self.lower].iter().find_map(|a| match a {
            Attachment::Road { input } => Some(*input),
            _ => None,
        })
    }

    /// Output column names of its deflection and its force, e.g. `deflection_1`, `force_1`
    /// or `tire_deflection_1`, `tire_force_1`.
    #[must_use]
    pub fn columns(&self) -> (String, String) {
        let prefix = if self.kind == ElementKind::Tire {
            "tire_"
        } else {
            ""
        };
        (
            format!("{prefix}deflection_{}", self.label),
            format!("{prefix}force_{}", self.label),
        )
    }
}
