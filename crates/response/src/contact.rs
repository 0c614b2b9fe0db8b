//! The non-linear elements (docs/conventions.md, "Contact and travel limits"): a road element
//! that can only push ([`ContactElement::unilateral`]) and bump and rebound stops
//! ([`roverdyn_model::TravelLimit`]), as [`Contacts`]; and [`ContactSystem`], the constant
//! system with their forces — one more [`RightHandSide`], piecewise linear, whose switching
//! functions the integrators locate as events.
//!
//! The linear system takes every element as bilateral and every stop as free. An element's
//! generalized force along its gradient g (δ = gᵀq − u, δ' = gᵀq' − u') is −g T with T its
//! tension; the linear system has the dynamic part −g (k δ + c δ'). The actual tension is
//! T = k (δ_st + δ) + c δ' + T_s (T_s the stop's: k_s (δ − e) beyond the extension travel,
//! k_s (δ + r) beyond the compression travel, else 0), and for a unilateral road element zero
//! while it does not push (compression p = −(δ_st + δ) ≤ 0, or p > 0 with a compression
//! force −T ≤ 0: the damper never pulls, the stops go with it). So the system gains, per
//! element, the generalized force g · c with c = −T_s while it pushes and
//! c = k (δ_st + δ) + c δ' while it does not (the whole element cancelled).

use std::cell::RefCell;
use std::sync::Arc;

use nalgebra::DVector;
use roverdyn_kinematics::{ElementKind, Layout, Rotation};
use roverdyn_linear::LinearSystem;
use roverdyn_model::TravelLimit;

use crate::constant::{ConstantSystem, dot};
use crate::error::ResponseError;
use crate::rhs::{ImplicitStep, RightHandSide, RoadInputs};

/// One non-linear element as the equations take it: its small-angle deflection as a linear
/// map, its constants, its static deflection and what makes it non-linear.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactElement {
    /// Its index in the layout's elements (and so in [`crate::ElementOutputs`]).
    pub index: usize,
    /// Its label (`1`, `w1`, …).
    pub label: String,
    /// What it is (a unilateral road element is a suspension without a wheel or a tire).
    pub kind: ElementKind,
    /// Whether it stands on the road and only pushes.
    pub unilateral: bool,
    /// Its stops, if any.
    pub travel: Option<TravelLimit>,
    /// k \[N/m\].
    pub stiffness: f64,
    /// c \[N s/m\].
    pub damping: f64,
    /// δ_st \[m\], its deflection at static equilibrium (negative: compressed).
    pub static_deflection: f64,
    /// g: δ = gᵀq − u_road.
    gradient: Vec<f64>,
    /// The road input it stands on, if any.
    road: Option<usize>,
}

/// Where a stop stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stop {
    Free,
    Extension,
    Compression,
}

/// What an element does between two events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Mode {
    stop: Stop,
    /// A unilateral element pushes on the road (always true for a bilateral one).
    pushing: bool,
    /// A unilateral element's spring and stop tension is compressive (always true for a
    /// bilateral one): it holds energy, even while its force is clipped by the damper.
    compressed: bool,
}

impl ContactElement {
    /// δ = gᵀq − u \[m\], from static equilibrium.
    #[must_use]
    pub fn deflection(&self, q: &[f64], u: &[f64]) -> f64 {
        dot(&self.gradient, q) - self.road.map_or(0.0, |i| u[i])
    }

    /// δ' = gᵀq' − u' \[m/s\].
    #[must_use]
    pub fn deflection_rate(&self, q_dot: &[f64], u_dot: &[f64]) -> f64 {
        dot(&self.gradient, q_dot) - self.road.map_or(0.0, |i| u_dot[i])
    }

    /// Where the stops stand at deflection δ.
    fn stop_at(&self, d: f64) -> Stop {
        match self.travel {
            Some(t) if d > t.extension() => Stop::Extension,
            Some(t) if d < -t.compression() => Stop::Compression,
            _ => Stop::Free,
        }
    }

    /// The stop's tension T_s \[N\] at δ with the stops standing as `stop`.
    fn stop_tension(&self, d: f64, stop: Stop) -> f64 {
        match (self.travel, stop) {
            (Some(t), Stop::Extension) => t.stop_stiffness() * (d - t.extension()),
            (Some(t), Stop::Compression) => t.stop_stiffness() * (d + t.compression()),
            _ => 0.0,
        }
    }

    /// The road's compression p = −(δ_st + δ) \[m\].
    #[must_use]
    pub fn compression(&self, d: f64) -> f64 {
        -(self.static_deflection + d)
    }

    /// The tension k (δ_st + δ) + c δ' + T_s of the element as a bilateral one \[N\].
    fn linear_tension(&self, d: f64, rate: f64, stop: Stop) -> f64 {
        self.stiffness * (self.static_deflection + d)
            + self.damping * rate
            + self.stop_tension(d, stop)
    }

    /// The mode the element is in at δ, δ'.
    fn mode_at(&self, d: f64, rate: f64) -> Mode {
        let stop = self.stop_at(d);
        Mode {
            stop,
            pushing: !self.unilateral || self.push_function(d, rate, stop) > 0.0,
            compressed: !self.unilateral || self.spring_tension(d, stop) < 0.0,
        }
    }

    /// min(k p, −T) \[N\]: positive exactly while a unilateral element pushes (compressed, and
    /// its whole force a compression). Continuous in δ and δ'.
    fn push_function(&self, d: f64, rate: f64, stop: Stop) -> f64 {
        let p = self.compression(d);
        (self.stiffness * p).min(-self.linear_tension(d, rate, stop))
    }

    /// The element's whole tension T \[N\] at δ, δ' (its stops standing where δ puts them):
    /// zero for a unilateral element that does not push.
    #[must_use]
    pub fn tension(&self, d: f64, rate: f64) -> f64 {
        let mode = self.mode_at(d, rate);
        if mode.pushing {
            self.linear_tension(d, rate, mode.stop)
        } else {
            0.0
        }
    }

    /// The elastic part of its tension at δ \[N\] (the spring's and the stop's, where δ puts
    /// them; zero in the air for a unilateral element): the derivative of
    /// [`elastic_energy`](Self::elastic_energy) plus k δ_st.
    fn elastic_tension(&self, d: f64) -> f64 {
        let tension = self.spring_tension(d, self.stop_at(d));
        if self.unilateral {
            tension.min(0.0)
        } else {
            tension
        }
    }

    /// The spring's and the stop's tension k (δ_st + δ) + T_s \[N\] at δ with the stops
    /// standing as `stop`, whatever the contact.
    fn spring_tension(&self, d: f64, stop: Stop) -> f64 {
        self.stiffness * (self.static_deflection + d) + self.stop_tension(d, stop)
    }

    /// The elastic tension at δ with the element in `mode` (the equations' between events):
    /// a unilateral element holds energy only while its elastic force compresses it
    /// (`compressed`), so that its energy is continuous — an extension stop engaged while the
    /// spring is still compressed lets go of its energy (dissipated) as the element's force
    /// turns tensile, not at the lift-off.
    fn elastic_tension_in(&self, d: f64, mode: Mode) -> f64 {
        if !mode.compressed {
            return 0.0;
        }
        self.spring_tension(d, mode.stop)
    }

    /// Its energy relative to static equilibrium at δ \[J\], Φ(δ) = ∫₀^δ (T_el(s) − k δ_st) ds
    /// with T_el the elastic tension (the spring's and the stop's; for a unilateral element
    /// only while compressive, min(0, ·)): ½ k δ² for the linear element; with stops + ½ k_s
    /// (excess)²; for a unilateral element in the air −½ k δ_st² − k δ_st δ (the spring's
    /// energy gone, the weight lifted). Piecewise quadratic and continuous: its kinks (the
    /// travels, where the clipped tension turns zero) are the ends of exact trapezoids.
    #[must_use]
    pub fn elastic_energy(&self, d: f64) -> f64 {
        let mut kinks = vec![0.0, d];
        let inside = |x: f64| x > d.min(0.0) && x < d.max(0.0);
        if let Some(t) = self.travel {
            for x in [t.extension(), -t.compression()] {
                if inside(x) {
                    kinks.push(x);
                }
            }
        }
        kinks.sort_by(f64::total_cmp);
        if self.unilateral {
            // Where the spring-and-stop tension (linear between the travels' kinks) changes
            // sign, the clipped integrand kinks too.
            let mut roots = Vec::new();
            for w in kinks.windows(2) {
                let (a, b) = (w[0], w[1]);
                let stop = self.stop_at(0.5 * (a + b));
                let (fa, fb) = (self.spring_tension(a, stop), self.spring_tension(b, stop));
                if (fa < 0.0) != (fb < 0.0) {
                    roots.push(a + (b - a) * fa / (fa - fb));
                }
            }
            kinks.extend(roots);
            kinks.sort_by(f64::total_cmp);
        }
        if d < 0.0 {
            kinks.reverse();
        }
        let preload = self.stiffness * self.static_deflection;
        let integrand = |s: f64| self.elastic_tension(s) - preload;
        kinks
            .windows(2)
            .map(|w| 0.5 * (w[1] - w[0]) * (integrand(w[0]) + integrand(w[1])))
            .sum()
    }

    /// Whether the element pushes at δ, δ' (always for an element with bilateral contact).
    #[must_use]
    pub fn pushes(&self, d: f64, rate: f64) -> bool {
        self.mode_at(d, rate).pushing
    }

    /// Its stop's force on the upper body −T_s \[N\] at δ (0 between the travels).
    #[must_use]
    pub fn stop_force(&self, d: f64) -> f64 {
        -self.stop_tension(d, self.stop_at(d))
    }

    /// Whether the element is compressed against the road (p > 0; for an element that does
    /// not stand on the road with unilateral contact, always).
    #[must_use]
    pub fn in_contact(&self, d: f64) -> bool {
        !self.unilateral || self.compression(d) > 0.0
    }

    /// The correction to the linear element in `mode` as c = α + w_k δ + w_c δ' (the
    /// generalized force is g c), or `None` where there is none.
    fn correction(&self, mode: Mode) -> Option<(f64, f64, f64)> {
        if !mode.pushing {
            // The whole element cancelled, its static tension included.
            return Some((
                self.stiffness * self.static_deflection,
                self.stiffness,
                self.damping,
            ));
        }
        let t = self.travel?;
        let k_s = t.stop_stiffness();
        match mode.stop {
            Stop::Free => None,
            // c = −T_s = −k_s (δ − e) or −k_s (δ + r).
            Stop::Extension => Some((k_s * t.extension(), -k_s, 0.0)),
            Stop::Compression => Some((-k_s * t.compression(), -k_s, 0.0)),
        }
    }

    /// Number of its switching functions: two for the stops, two for a unilateral contact
    /// (pushing, compressed).
    fn switching_functions(&self) -> usize {
        2 * usize::from(self.travel.is_some()) + 2 * usize::from(self.unilateral)
    }
}

/// The non-linear elements of a model: every unilateral road element and every element with
/// travel limits, with what the equations need of them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Contacts {
    elements: Vec<ContactElement>,
    dof: usize,
    inputs: usize,
}

impl Contacts {
    /// The non-linear elements of `layout`, their static deflections at the static
    /// equilibrium `static_equilibrium` (q_st, the layout's coordinates).
    ///
    /// # Errors
    /// [`ResponseError::Mismatch`] when `static_equilibrium` is not the layout's length.
    pub fn of(layout: &Layout, static_equilibrium: &[f64]) -> Result<Self, ResponseError> {
        let (dof, inputs) = (layout.dof(), layout.inputs());
        if static_equilibrium.len() != dof {
            return Err(ResponseError::Mismatch {
                what: "the static equilibrium",
                expected_dof: dof,
                expected_inputs: inputs,
                dof: static_equilibrium.len(),
                inputs,
            });
        }
        let zeros = vec![0.0; inputs];
        let elements = layout
            .elements()
            .iter()
            .enumerate()
            .filter(|(_, e)| e.unilateral || e.travel.is_some())
            .map(|(index, e)| {
                let (gradient, road) = e.gradient(dof, inputs);
                ContactElement {
                    index,
                    label: e.label.clone(),
                    kind: e.kind,
                    unilateral: e.unilateral,
                    travel: e.travel,
                    stiffness: e.stiffness,
                    damping: e.damping,
                    static_deflection: e.deflection(
                        static_equilibrium,
                        &zeros,
                        Rotation::SmallAngle,
                    ),
                    gradient,
                    road,
                }
            })
            .collect();
        Ok(Self {
            elements,
            dof,
            inputs,
        })
    }

    /// Whether there is no non-linear element (the run is the linear one).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The non-linear elements, in the layout's order.
    #[must_use]
    pub fn elements(&self) -> &[ContactElement] {
        &self.elements
    }

    /// `system` with every stop engaged (K + Σ k_s g gᵀ): the stiffest the run can be, for
    /// a fixed step's stability limit.
    ///
    /// # Errors
    /// [`ResponseError::NonFinite`] when the stiffened matrix is not a valid stiffness (the
    /// caller says which run needed it).
    pub fn stiffest(&self, system: &LinearSystem) -> Result<LinearSystem, ResponseError> {
        let mut k = system.stiffness().clone();
        for e in &self.elements {
            if let Some(t) = e.travel {
                let g = DVector::from_column_slice(&e.gradient);
                k += &g * g.transpose() * t.stop_stiffness();
            }
        }
        system
            .with_stiffness(k)
            .map_err(|_| ResponseError::NonFinite { t: 0.0 })
    }

    /// Whether any element stands on the road with unilateral contact.
    #[must_use]
    pub fn has_unilateral(&self) -> bool {
        self.elements.iter().any(|e| e.unilateral)
    }

    /// Degrees of freedom and road inputs of the layout they were built from.
    #[must_use]
    pub fn sizes(&self) -> (usize, usize) {
        (self.dof, self.inputs)
    }
}

/// The non-linear elements of a run with M⁻¹ g_e of each (the constant mass): for the
/// equations and for q'' of the recorded samples.
#[derive(Debug, PartialEq)]
pub(crate) struct ContactTerms {
    pub contacts: Contacts,
    /// M⁻¹ g_e per element (n each, one after the other).
    columns: Vec<f64>,
}

impl ContactTerms {
    pub fn new(system: &mut ConstantSystem<'_>, contacts: &Contacts) -> Self {
        let mut columns = Vec::with_capacity(system.n * contacts.elements.len());
        for e in &contacts.elements {
            let column = system.solve_mass(&DVector::from_column_slice(&e.gradient));
            columns.extend(column.iter());
        }
        Self {
            contacts: contacts.clone(),
            columns,
        }
    }

    /// The terms of equations whose mass matrix changes with time (a slewing tower): M⁻¹ is
    /// applied at every evaluation instead.
    pub fn varying(contacts: &Contacts) -> Self {
        Self {
            contacts: contacts.clone(),
            columns: Vec::new(),
        }
    }

    /// Whether M⁻¹ g of each element is kept (a constant mass matrix).
    fn constant_mass(&self) -> bool {
        !self.columns.is_empty() || self.contacts.elements.is_empty()
    }

    /// The elements with M⁻¹ g of each (a constant mass matrix only).
    fn each(&self) -> impl Iterator<Item = (&ContactElement, &[f64])> {
        let n = self.contacts.dof;
        self.contacts
            .elements
            .iter()
            .zip(self.columns.chunks_exact(n.max(1)))
    }

    /// Adds to q'' (`out`, n long) the elements' corrections in the modes their state puts
    /// them in at q, q', u, u' (a recorded sample's).
    pub fn add_accelerations(
        &self,
        q: &[f64],
        q_dot: &[f64],
        u: &[f64],
        u_dot: &[f64],
        out: &mut [f64],
    ) {
        for (e, column) in self.each() {
            let (d, r) = (e.deflection(q, u), e.deflection_rate(q_dot, u_dot));
            if let Some((a, wk, wc)) = e.correction(e.mode_at(d, r)) {
                let c = a + wk * d + wc * r;
                for (o, m) in out.iter_mut().zip(column) {
                    *o += c * m;
                }
            }
        }
    }
}

/// The constant system with the non-linear elements' forces in the current mode of each; its
/// switching functions are, per element, δ − e and −(δ + r) for the stops (positive: engaged)
/// and min(k p, −T) (positive: pushing) and −(k (δ_st + δ) + T_s) (positive: the elastic
/// force compressive, p > 0 without an engaged stop) for a unilateral contact, each oriented by
/// the mode.
pub(crate) struct ContactSystem<E> {
    inner: E,
    terms: Arc<ContactTerms>,
    modes: Vec<Mode>,
    /// The inputs of the last prepared time (zeros for a road that never moves).
    u: Vec<f64>,
    u_dot: Vec<f64>,
    /// Zero inputs.
    zeros: Vec<f64>,
    /// The corrections' generalized load, for equations whose mass changes.
    load: RefCell<Vec<f64>>,
}

/// What [`ContactSystem`] needs of the equations it adds the non-linear elements to, beyond
/// the right-hand side.
pub(crate) trait Wrapped: RightHandSide {
    /// Number of road inputs (the road's and a manoeuvre's).
    fn road_inputs(&self) -> usize;

    /// `v` := M(t)⁻¹ `v` at the last prepared time (NaN where M does not factor).
    fn solve_mass(&self, v: &mut [f64]);

    /// The solution a of the implicit step's (M + γh D + βh² S) a = `rhs` at the time of
    /// the last [`RightHandSide::implicit_acceleration`].
    ///
    /// # Errors
    /// When the step's matrix does not factor, or the equations take no implicit step
    /// with contacts.
    fn implicit_solve(
        &mut self,
        step: ImplicitStep<'_>,
        rhs: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError>;
}

impl Wrapped for ConstantSystem<'_> {
    fn road_inputs(&self) -> usize {
        self.inputs
    }

    /// (The contact system keeps M⁻¹ g for a constant mass: this is the fallback.)
    fn solve_mass(&self, v: &mut [f64]) {
        let x = self.solve_mass_kept(&DVector::from_column_slice(v));
        v.copy_from_slice(x.as_slice());
    }

    fn implicit_solve(
        &mut self,
        step: ImplicitStep<'_>,
        rhs: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        ConstantSystem::implicit_solve(self, step, rhs)
    }
}

impl<E: Wrapped> ContactSystem<E> {
    pub fn new(inner: E, terms: Arc<ContactTerms>) -> Self {
        let modes = terms
            .contacts
            .elements
            .iter()
            .map(|_| Mode {
                stop: Stop::Free,
                pushing: true,
                compressed: true,
            })
            .collect();
        let (n, inputs) = (inner.dof(), inner.road_inputs());
        Self {
            u: vec![0.0; inputs],
            u_dot: vec![0.0; inputs],
            zeros: vec![0.0; inputs],
            load: RefCell::new(vec![0.0; n]),
            inner,
            terms,
            modes,
        }
    }

    /// The elements with their modes and M⁻¹ g (a constant mass matrix only).
    fn each(&self) -> impl Iterator<Item = (&ContactElement, Mode, &[f64])> {
        self.terms
            .each()
            .zip(&self.modes)
            .map(|((e, col), m)| (e, *m, col))
    }

    /// The elements with their modes.
    fn with_modes(&self) -> impl Iterator<Item = (&ContactElement, Mode)> {
        self.elements().iter().zip(self.modes.iter().copied())
    }

    /// The elements.
    fn elements(&self) -> &[ContactElement] {
        &self.terms.contacts.elements
    }

    /// Adds M⁻¹ Σ g_e c_e of the corrected elements at q, q' (the prepared inputs) to the
    /// accelerations `out` (n long): by the kept columns for a constant mass, else by one
    /// solve with M(t) at the prepared time.
    fn add_corrections(&self, q: &[f64], q_dot: &[f64], out: &mut [f64]) {
        let c = |e: &ContactElement, (alpha, wk, wc): (f64, f64, f64)| {
            alpha + wk * e.deflection(q, &self.u) + wc * e.deflection_rate(q_dot, &self.u_dot)
        };
        if self.terms.constant_mass() {
            for (e, mode, column) in self.each() {
                if let Some(k) = e.correction(mode) {
                    let c = c(e, k);
                    for (o, m) in out.iter_mut().zip(column) {
                        *o += c * m;
                    }
                }
            }
            return;
        }
        let mut load = self.load.borrow_mut();
        load.fill(0.0);
        let mut any = false;
        for (e, mode) in self.with_modes() {
            if let Some(k) = e.correction(mode) {
                let c = c(e, k);
                for (l, g) in load.iter_mut().zip(&e.gradient) {
                    *l += g * c;
                }
                any = true;
            }
        }
        if any {
            self.inner.solve_mass(&mut load);
            for (o, l) in out.iter_mut().zip(load.iter()) {
                *o += l;
            }
        }
    }
}

impl<E: Wrapped> RightHandSide for ContactSystem<E> {
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn switching_functions(&self) -> usize {
        self.elements()
            .iter()
            .map(ContactElement::switching_functions)
            .sum()
    }

    fn switching(&self, x: &[f64], road: RoadInputs<'_>, out: &mut [f64]) {
        let n = self.inner.dof();
        let (q, q_dot) = x.split_at(n);
        let (u, u_dot) = road.unwrap_or((&self.zeros, &self.zeros));
        let mut j = 0;
        for (e, mode) in self.with_modes() {
            let (d, r) = (e.deflection(q, u), e.deflection_rate(q_dot, u_dot));
            let orient = |engaged: bool, value: f64| if engaged { value } else { -value };
            if let Some(t) = e.travel {
                out[j] = orient(mode.stop == Stop::Extension, d - t.extension());
                out[j + 1] = orient(mode.stop == Stop::Compression, -(d + t.compression()));
                j += 2;
            }
            if e.unilateral {
                out[j] = orient(mode.pushing, e.push_function(d, r, e.stop_at(d)));
                out[j + 1] = orient(mode.compressed, -e.spring_tension(d, e.stop_at(d)));
                j += 2;
            }
        }
    }

    /// Per element, with its tension T in its mode and its elastic tension T_el at the state:
    /// dissipation (T − T_el) δ' (the damper, and the spring's energy lost while the force is
    /// clipped) and road power −(T − k δ_st) u', less the linear element's c δ'² and
    /// −(k δ + c δ') u'.
    fn nonlinear_rates(&self, x: &[f64]) -> [f64; 2] {
        let n = self.inner.dof();
        let (q, q_dot) = x.split_at(n);
        let (mut dissipation, mut power) = (0.0, 0.0);
        for (e, mode) in self.with_modes() {
            let (d, r) = (
                e.deflection(q, &self.u),
                e.deflection_rate(q_dot, &self.u_dot),
            );
            let tension = if mode.pushing {
                e.linear_tension(d, r, mode.stop)
            } else {
                0.0
            };
            // (The mode's elastic tension: smooth along the step, as the equations are.)
            dissipation += (tension - e.elastic_tension_in(d, mode)) * r - e.damping * r * r;
            if let Some(i) = e.road {
                let linear = e.stiffness * d + e.damping * r;
                let actual = tension - e.stiffness * e.static_deflection;
                power -= (actual - linear) * self.u_dot[i];
            }
        }
        [dissipation, power]
    }

    /// A unilateral element that does not push no longer feels the road it will meet again.
    fn blind_to_switching(&self) -> bool {
        self.modes.iter().any(|m| !m.pushing)
    }

    fn switch(&mut self, mut j: usize) {
        for (e, mode) in self.terms.contacts.elements.iter().zip(&mut self.modes) {
            if e.travel.is_some() {
                if j < 2 {
                    let side = if j == 0 {
                        Stop::Extension
                    } else {
                        Stop::Compression
                    };
                    mode.stop = if mode.stop == side { Stop::Free } else { side };
                    return;
                }
                j -= 2;
            }
            if e.unilateral {
                match j {
                    0 => mode.pushing = !mode.pushing,
                    1 => mode.compressed = !mode.compressed,
                    _ => {
                        j -= 2;
                        continue;
                    }
                }
                return;
            }
        }
    }

    fn start_modes(&mut self, x: &[f64]) {
        let n = self.inner.dof();
        let (q, q_dot) = x.split_at(n);
        for (e, mode) in self.terms.contacts.elements.iter().zip(&mut self.modes) {
            *mode = e.mode_at(
                e.deflection(q, &self.u),
                e.deflection_rate(q_dot, &self.u_dot),
            );
        }
    }

    fn prepare(&mut self, t: f64, road: RoadInputs<'_>) {
        self.inner.prepare(t, road);
        match road {
            Some((u, u_dot)) => {
                self.u.copy_from_slice(u);
                self.u_dot.copy_from_slice(u_dot);
            }
            None => {
                self.u.fill(0.0);
                self.u_dot.fill(0.0);
            }
        }
    }

    /// The wrapped equations' x' with M⁻¹ g_e c_e of every element whose mode corrects it.
    fn derivative(&self, x: &[f64], out: &mut [f64]) {
        self.inner.derivative(x, out);
        let n = self.inner.dof();
        let (q, q_dot) = x.split_at(n);
        self.add_corrections(q, q_dot, &mut out[n..]);
    }

    /// The wrapped equations' q'' (for the constant system its own solve by M's factor, so
    /// that a run whose contacts all hold is the linear run to the bit) plus M⁻¹ g_e c_e of
    /// every corrected element.
    fn acceleration(
        &mut self,
        t: f64,
        road: RoadInputs<'_>,
        q: &DVector<f64>,
        q_dot: &DVector<f64>,
    ) -> Result<DVector<f64>, ResponseError> {
        self.prepare(t, road);
        let mut a = self.inner.acceleration(t, road, q, q_dot)?;
        // (The wrapped equations' own `acceleration` prepares them at t too.)
        self.add_corrections(q.as_slice(), q_dot.as_slice(), a.as_mut_slice());
        Ok(a)
    }

    /// The wrapped equations' breakpoints (a slew's start and end).
    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints()
    }

    /// The wrapped equations' drives (a slewing tower's).
    fn drive_power(&self, x: &[f64]) -> f64 {
        self.inner.drive_power(x)
    }

    /// The constant system's implicit step with the corrections of the current modes, which
    /// are linear in q and q': with A = M + γh C + βh² K, G the corrected elements' gradients
    /// and W their weights w_k βh² + w_c γh, (A − G W Gᵀ) a = r + Σ g_e c_e(q̃, ṽ), solved by
    /// the Woodbury identity on A's kept factor.
    fn implicit_acceleration(
        &mut self,
        t: f64,
        road: RoadInputs<'_>,
        step: ImplicitStep<'_>,
    ) -> Result<DVector<f64>, ResponseError> {
        self.prepare(t, road);
        let n = self.inner.dof();
        let base = self.inner.implicit_acceleration(t, road, step)?;
        let (h, beta, gamma) = (step.h, step.beta, step.gamma);
        let mut load = DVector::zeros(n);
        let mut corrected = Vec::new();
        for (e, mode) in self.terms.contacts.elements.iter().zip(&self.modes) {
            if let Some((a, wk, wc)) = e.correction(*mode) {
                let c = a
                    + wk * e.deflection(step.q.as_slice(), &self.u)
                    + wc * e.deflection_rate(step.q_dot.as_slice(), &self.u_dot);
                for (o, g) in load.iter_mut().zip(&e.gradient) {
                    *o += g * c;
                }
                corrected.push((e, wk * beta * h * h + wc * gamma * h));
            }
        }
        if corrected.is_empty() {
            return Ok(base);
        }
        let first = &base + self.inner.implicit_solve(step, &load)?;
        let k = corrected.len();
        let mut z = Vec::with_capacity(k);
        for (e, _) in &corrected {
            z.push(
                self.inner
                    .implicit_solve(step, &DVector::from_column_slice(&e.gradient))?,
            );
        }
        // (I − W Gᵀ Z) y = W Gᵀ first, then a = first + Z y.
        let mut system = nalgebra::DMatrix::identity(k, k);
        let mut rhs = DVector::zeros(k);
        for (i, (e, w)) in corrected.iter().enumerate() {
            let g = DVector::from_column_slice(&e.gradient);
            rhs[i] = w * g.dot(&first);
            for (c, zc) in z.iter().enumerate() {
                system[(i, c)] -= w * g.dot(zc);
            }
        }
        let y = system
            .lu()
            .solve(&rhs)
            .ok_or(ResponseError::ImplicitMatrix { h })?;
        let mut a = first;
        for (zc, yc) in z.iter().zip(y.iter()) {
            a += zc * *yc;
        }
        Ok(a)
    }
}
