//! Kinetic and potential energy, Rayleigh's dissipation function and the road's generalized
//! forces of the platform model (paper §3, items 2.2 and 2.3; docs/conventions.md "Several
//! bodies"), summed over its bodies and elements.

use roverdyn_kinematics::{BodyFrame, BodyKind, Element, Layout, Motion, Rotation, Scalar};
use roverdyn_model::{Body, Platform, Tower};

/// The tower's azimuth ψ, elevation ϑ \[rad\] and their rates \[rad/s\] at one instant.
///
/// The scalar is generic so that prescribed motions ψ(t), ϑ(t) can carry their own time
/// derivatives (a dual number in t) into the energies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TowerAngles<D> {
    /// Azimuth ψ \[rad\].
    pub azimuth: D,
    /// Elevation ϑ \[rad\].
    pub elevation: D,
    /// ψ' \[rad/s\].
    pub azimuth_rate: D,
    /// ϑ' \[rad/s\].
    pub elevation_rate: D,
}

impl<D: Scalar> TowerAngles<D> {
    /// The tower's frozen angles (ψ' = ϑ' = 0).
    #[must_use]
    pub fn frozen(tower: &Tower) -> Self {
        Self {
            azimuth: D::from(tower.azimuth()),
            elevation: D::from(tower.elevation()),
            azimuth_rate: D::from(0.0),
            elevation_rate: D::from(0.0),
        }
    }
}

/// Kinetic energy \[J\] of the platform's rigid body for rates (y', θ', φ'):
/// `T = ½ m y'² + ½ ωᵀ J ω` with ω = (φ', 0, θ') in body axes and J_xx = I_x, J_zz = I_z,
/// J_xz = J_zx = −p.
fn platform_kinetic_energy<D: Scalar>(body: &Body, q_dot: &[D]) -> D {
    let omega = [q_dot[2], q_dot[1]];
    let j_xz = -body.roll_pitch_product();
    let rotational = omega[0] * omega[0] * body.roll_inertia()
        + omega[1] * omega[1] * body.pitch_inertia()
        + omega[0] * omega[1] * (2.0 * j_xz);
    (q_dot[0] * q_dot[0] * body.mass() + rotational) * 0.5
}

/// Rotational kinetic energy \[J\] of the tower's two parts (docs/conventions.md, "Turning tower"):
///
/// ω_w = (φ_w', θ_w' sin φ_w, θ_w' cos φ_w), ω_co = R_y(ψ)ᵀ ω_w + (0, ψ', 0),
/// ω_pr = R_z(ϑ)ᵀ ω_co + (0, 0, ϑ'), T_rot = ½ ω_coᵀ J_co ω_co + ½ ω_prᵀ J_pr ω_pr
///
/// with J_co, J_pr the parts' principal (diagonal) central inertias. At ψ' = ϑ' = 0 and to
/// second order this is ½ Ωᵀ J_w Ω with Ω = (φ_w', 0, θ_w') and
/// J_w = R_y(ψ) \[J_co + R_z(ϑ) J_pr R_z(ϑ)ᵀ\] R_y(ψ)ᵀ.
#[must_use]
pub fn tower_rotational_energy<D: Scalar>(
    tower: &Tower,
    frame: &BodyFrame,
    q: &[D],
    q_dot: &[D],
    angles: &TowerAngles<D>,
) -> D {
    let w = frame.angular_velocity(q, q_dot);
    let trig = [angles.azimuth.sin_cos(), angles.elevation.sin_cos()];
    rotational_energy_of_parts(tower, w, trig, angles)
}

/// T_rot of [`tower_rotational_energy`] from the tower's angular velocity ω_w (own axes) and
/// `trig` = ((sin ψ, cos ψ), (sin ϑ, cos ϑ)); the rates come from `angles`.
pub(crate) fn rotational_energy_of_parts<D: Scalar>(
    tower: &Tower,
    w: [D; 3],
    [(s_a, c_a), (s_e, c_e)]: [(D, D); 2],
    angles: &TowerAngles<D>,
) -> D {
    let co = [
        c_a * w[0] - s_a * w[2],
        w[1] + angles.azimuth_rate,
        s_a * w[0] + c_a * w[2],
    ];
    let pr = [
        c_e * co[0] + s_e * co[1],
        c_e * co[1] - s_e * co[0],
        co[2] + angles.elevation_rate,
    ];
    let quadratic = |inertia: [f64; 3], w: [D; 3]| {
        w[0] * w[0] * inertia[0] + w[1] * w[1] * inertia[1] + w[2] * w[2] * inertia[2]
    };
    let parts = tower.parts();
    (quadratic(parts.body().principal_inertias(), co)
        + quadratic(parts.rotor().principal_inertias(), pr))
        * 0.5
}

/// Kinetic energy T \[J\] of every body for coordinates `q` and rates `q_dot` (in the order of
/// [`Layout`]), with the tower frozen at its own angles:
///
/// `T = ½ m y'² + ½ ωᵀ J ω` (platform) `+ ½ m_w |v_G|² + T_rot` (tower, v_G by the point
/// velocity rule of [`BodyFrame::point_velocity`]) `+ Σ ½ m_P |v_G,P|² + ½ Ω_Pᵀ J_P Ω_P`
/// (payloads) `+ Σ ½ m_u y_u'²` (wheels).
#[must_use]
pub fn kinetic_energy<D: Scalar>(platform: &Platform, layout: &Layout, q: &[D], q_dot: &[D]) -> D {
    let angles = platform.tower().map(TowerAngles::frozen);
    kinetic_energy_turning(platform, layout, q, q_dot, angles.as_ref())
}

/// As [`kinetic_energy`], with the tower at prescribed `angles` (and their rates); `None`
/// freezes it at its own angles.
#[must_use]
pub fn kinetic_energy_turning<D: Scalar>(
    platform: &Platform,
    layout: &Layout,
    q: &[D],
    q_dot: &[D],
    angles: Option<&TowerAngles<D>>,
) -> D {
    let mut t = kinetic_energy_but_tower_rotation(platform, layout, q_dot);
    if let (Some(tower), Some(frame)) = (platform.tower(), layout.tower_frame()) {
        let frozen = TowerAngles::frozen(tower);
        let angles = angles.unwrap_or(&frozen);
        t += tower_rotational_energy(tower, &frame, q, q_dot, angles);
    }
    t
}

/// The part of T that does not depend on the tower's angles: the platform, the tower's
/// translation (½ m_w |v_G|²) and the wheels.
pub(crate) fn kinetic_energy_but_tower_rotation<D: Scalar>(
    platform: &Platform,
    layout: &Layout,
    q_dot: &[D],
) -> D {
    let mut t = D::from(0.0);
    for body in layout.bodies() {
        match (body.kind, body.motion) {
            (BodyKind::Platform, _) => t = platform_kinetic_energy(platform.body(), q_dot),
            (BodyKind::Tower, Motion::Rigid(frame)) => {
                if let Some(tower) = platform.tower() {
                    t += translation_energy(&frame, q_dot, tower.centre_of_mass(), tower.mass());
                }
            }
            (BodyKind::Payload(i), Motion::Rigid(frame)) => {
                let p = &platform.payloads()[i];
                t += translation_energy(&frame, q_dot, p.centre_of_mass(), p.mass());
                t += payload_rotational_energy(&p.inertia(), &frame, q_dot);
            }
            (BodyKind::Wheel(i), Motion::Vertical(k)) => {
                if let Some(wheel) = platform.suspensions()[i].wheel() {
                    t += q_dot[k] * q_dot[k] * (0.5 * wheel.mass());
                }
            }
            _ => {}
        }
    }
    t
}

/// ½ m |v_G|² \[J\] of a body of `mass` whose centre of mass is at `centre_of_mass`, v_G by the
/// point velocity rule of [`BodyFrame::point_velocity`].
fn translation_energy<D: Scalar>(
    frame: &BodyFrame,
    q_dot: &[D],
    centre_of_mass: [f64; 3],
    mass: f64,
) -> D {
    let v = frame.point_velocity(q_dot, centre_of_mass);
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * (0.5 * mass)
}

/// ½ Ωᵀ J Ω \[J\] of a payload with central inertia tensor `inertia` (platform axes at rest),
/// Ω = (φ', 0, θ') its small-angle angular velocity (docs/conventions.md, "Payload bodies").
fn payload_rotational_energy<D: Scalar>(
    inertia: &nalgebra::Matrix3<f64>,
    frame: &BodyFrame,
    q_dot: &[D],
) -> D {
    let (roll, pitch) = (q_dot[frame.roll], q_dot[frame.pitch]);
    (roll * roll * inertia[(0, 0)]
        + pitch * pitch * inertia[(2, 2)]
        + roll * pitch * (2.0 * inertia[(0, 2)]))
        * 0.5
}

/// Potential energy V \[J\] for coordinates `q` and road inputs `u` \[m\] (one per suspension):
/// elastic `Σ ½ k_e δ_e²` over the elements plus gravity `Σ m_b g y_b` over the bodies, y_b the
/// vertical displacement of body b's centre of mass (y up; linear, docs/conventions.md). Zero at
/// the unloaded configuration.
///
/// # Panics
/// If `q` or `u` is shorter than the layout's coordinates or inputs.
#[must_use]
pub fn potential_energy<D: Scalar>(
    platform: &Platform,
    layout: &Layout,
    q: &[D],
    u: &[D],
    rotation: Rotation,
) -> D {
    let elastic = layout.elements().iter().fold(D::from(0.0), |acc, e| {
        acc + element_potential(e, q, u, rotation)
    });
    let g = platform.gravity();
    let mut v = elastic;
    for body in layout.bodies() {
        match (body.kind, body.motion) {
            (BodyKind::Platform, _) => v += q[0] * (platform.body().mass() * g),
            (BodyKind::Tower, Motion::Rigid(frame)) => {
                if let Some(tower) = platform.tower() {
                    v += gravity_energy(&frame, q, tower.centre_of_mass(), tower.mass() * g);
                }
            }
            (BodyKind::Payload(i), Motion::Rigid(frame)) => {
                let p = &platform.payloads()[i];
                v += gravity_energy(&frame, q, p.centre_of_mass(), p.mass() * g);
            }
            (BodyKind::Wheel(i), Motion::Vertical(k)) => {
                if let Some(wheel) = platform.suspensions()[i].wheel() {
                    v += q[k] * (wheel.mass() * g);
                }
            }
            _ => {}
        }
    }
    v
}

/// The generalized forces of a manoeuvre per unit frame acceleration (docs/conventions.md,
/// "Fundamental motion"): `Q = a_x per_a_x + a_z per_a_z` \[N, N m, … per m/s²\].
#[derive(Debug, Clone, PartialEq)]
pub struct ManoeuvreLoads {
    /// Per unit forward acceleration a_x.
    pub per_a_x: nalgebra::DVector<f64>,
    /// Per unit lateral acceleration a_z (towards +z, a right turn).
    pub per_a_z: nalgebra::DVector<f64>,
    /// m_s, the sprung bodies' total mass \[kg\] (platform, tower, payloads).
    pub sprung_mass: f64,
}

/// The d'Alembert loads of a frame acceleration (a_x, 0, a_z) as generalized forces, from the
/// virtual work of each sprung body's −m_b a at its centre of mass and of the suspensions'
/// reactions m_s a on the platform at the pitch centre (for a_x) and the roll centre (for
/// a_z), each point's displacement by [`BodyFrame::point_velocity`]'s rule. Unsprung wheels'
/// inertial forces act at the road and load nothing. `None` without `[body] ground_height`.
///
/// On the bare platform `Q_θ = m a_x (h_g − h_p)`, `Q_φ = −m a_z (h_g − h_r)`.
#[must_use]
pub fn manoeuvre_loads(platform: &Platform, layout: &Layout) -> Option<ManoeuvreLoads> {
    let heights = platform.body().heights()?;
    let n = layout.dof();
    let mut per_a_x = nalgebra::DVector::zeros(n);
    let mut per_a_z = nalgebra::DVector::zeros(n);
    // Adds the virtual work of the force (f_x, 0, f_z) per unit a_x (resp. a_z) at `r`.
    let mut unit = vec![0.0; n];
    let mut add = |frame: &BodyFrame, r: [f64; 3], f_x: f64, f_z: f64| {
        for j in 0..n {
            unit[j] = 1.0;
            let v = frame.point_velocity(&unit, r);
            unit[j] = 0.0;
            per_a_x[j] += f_x * v[0];
            per_a_z[j] += f_z * v[2];
        }
    };
    let mut sprung_mass = 0.0;
    for body in layout.bodies() {
        let Motion::Rigid(frame) = body.motion else {
            continue;
        };
        let (mass, centre) = match body.kind {
            BodyKind::Platform => (platform.body().mass(), [0.0; 3]),
            BodyKind::Tower => match platform.tower() {
                Some(t) => (t.mass(), t.centre_of_mass()),
                None => continue,
            },
            BodyKind::Payload(i) => {
                let p = &platform.payloads()[i];
                (p.mass(), p.centre_of_mass())
            }
            BodyKind::Wheel(_) => continue,
        };
        sprung_mass += mass;
        add(&frame, centre, -mass, -mass);
    }
    let below = |centre: f64| [0.0, -(heights.ground() - centre), 0.0];
    add(
        &BodyFrame::PLATFORM,
        below(heights.pitch_centre()),
        sprung_mass,
        0.0,
    );
    add(
        &BodyFrame::PLATFORM,
        below(heights.roll_centre()),
        0.0,
        sprung_mass,
    );
    Some(ManoeuvreLoads {
        per_a_x,
        per_a_z,
        sprung_mass,
    })
}

/// m g Δy(G) \[J\]: the weight m g of a body times the linear vertical displacement of its
/// centre of mass.
fn gravity_energy<D: Scalar>(
    frame: &BodyFrame,
    q: &[D],
    centre_of_mass: [f64; 3],
    weight: f64,
) -> D {
    let [x, _, z] = centre_of_mass;
    frame.vertical_displacement(q, x, z, Rotation::SmallAngle) * weight
}

/// Rayleigh dissipation function D \[W/2\] = `Σ ½ c_e δ_e'²` over the elements, for
/// coordinates `q`, rates `q_dot` and road input rates `u_dot` \[m/s\]; 2D is the power the
/// dampers dissipate.
///
/// # Panics
/// If `q`, `q_dot` or `u_dot` is shorter than the layout's coordinates or inputs.
#[must_use]
pub fn dissipation<D: Scalar>(
    layout: &Layout,
    q: &[D],
    q_dot: &[D],
    u_dot: &[D],
    rotation: Rotation,
) -> D {
    layout.elements().iter().fold(D::from(0.0), |acc, e| {
        acc + element_dissipation(e, q, q_dot, u_dot, rotation)
    })
}

/// The elastic energy ½ k δ² \[J\] of one element (δ its deflection at q, u).
pub fn element_potential<D: Scalar>(e: &Element, q: &[D], u: &[D], rotation: Rotation) -> D {
    let d = e.deflection(q, u, rotation);
    d * d * (0.5 * e.stiffness)
}

/// The Rayleigh dissipation ½ c δ'² \[W\] of one element (δ' its deflection rate).
pub fn element_dissipation<D: Scalar>(
    e: &Element,
    q: &[D],
    q_dot: &[D],
    u_dot: &[D],
    rotation: Rotation,
) -> D {
    let r = e.deflection_rate(q, q_dot, u_dot, rotation);
    r * r * (0.5 * e.damping)
}

/// Generalized non-potential forces of the road input \[N, N m, …\]:
/// `Q = B_u u + B_v u'`, evaluated with the derived input matrices of
/// [`crate::derive_equations`].
///
/// # Panics
/// If `u` or `u_dot` does not hold one value per suspension.
#[must_use]
pub fn road_generalized_forces(
    equations: &crate::EquationsOfMotion,
    u: &[f64],
    u_dot: &[f64],
) -> Vec<f64> {
    let u = nalgebra::DVector::from_column_slice(u);
    let u_dot = nalgebra::DVector::from_column_slice(u_dot);
    let q = &equations.road_displacement_input * u + &equations.road_velocity_input * u_dot;
    q.iter().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn kinetic_energy_of_pure_motions() {
        let p = Platform::paper();
        let l = Layout::of(&p);
        let t = |qd: [f64; 3]| kinetic_energy(&p, &l, &[0.0; 3], &qd);
        assert_relative_eq!(t([2.0, 0.0, 0.0]), 0.5 * 144.0 * 4.0);
        assert_relative_eq!(t([0.0, 1.0, 0.0]), 55.0);
        assert_relative_eq!(t([0.0, 0.0, 1.0]), 17.5);
    }

    /// docs/conventions.md's closed forms: `Q_θ = m a_x (h_g − h_p)`, `Q_φ = −m a_z (h_g − h_r)`
    /// on the bare platform, and with a tower `Q_θ += m_w a_x y_b`, `Q_θw = m_w a_x d_y`,
    /// `Q_φ += −m_w a_z y_b`, `Q_φw = −m_w a_z d_y` (y_b the base's height above S, d_y the
    /// centre of mass's above the base); nothing on bounce.
    #[test]
    fn manoeuvre_loads_are_the_conventions_closed_forms() {
        let paper = Platform::paper();
        let layout = Layout::of(&paper);
        assert!(
            manoeuvre_loads(&paper, &layout).is_none(),
            "no ground_height"
        );
        let (hg, hp, hr) = (0.4, 0.1, 0.05);
        let riding = |text: String| {
            // A file's own ground_height replaced by these heights.
            let text: String = text
                .lines()
                .filter(|l| !l.starts_with("ground_height"))
                .map(|l| format!("{l}\n"))
                .collect();
            let text = text.replacen(
                "[body]\n",
                "[body]\nground_height = 0.4\npitch_centre_height = 0.1\nroll_centre_height = 0.05\n",
                1,
            );
            Platform::from_toml_str(&text, std::path::Path::new("m.toml")).unwrap()
        };
        let bare = riding(paper.to_toml_string());
        let loads = manoeuvre_loads(&bare, &Layout::of(&bare)).unwrap();
        let m = 144.0;
        assert_relative_eq!(loads.sprung_mass, m);
        assert_relative_eq!(loads.per_a_x[1], m * (hg - hp), epsilon = 1e-12);
        assert_relative_eq!(loads.per_a_z[2], -m * (hg - hr), epsilon = 1e-12);
        for q in [0, 2] {
            assert!(loads.per_a_x[q].abs() < f64::MIN_POSITIVE);
        }
        for q in [0, 1] {
            assert!(loads.per_a_z[q].abs() < f64::MIN_POSITIVE);
        }
        let toml = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/tower.toml"
        ))
        .unwrap();
        let tower = riding(toml);
        let t = tower.tower().unwrap();
        let (m_w, y_b, d_y) = (t.mass(), t.base()[1], t.centre_of_mass()[1] - t.base()[1]);
        let loads = manoeuvre_loads(&tower, &Layout::of(&tower)).unwrap();
        let m_s = m + m_w;
        assert_relative_eq!(loads.sprung_mass, m_s);
        assert_relative_eq!(
            loads.per_a_x[1],
            m_s * (hg - hp) + m_w * y_b,
            epsilon = 1e-12
        );
        assert_relative_eq!(loads.per_a_x[4], m_w * d_y, epsilon = 1e-12);
        assert_relative_eq!(
            loads.per_a_z[2],
            -m_s * (hg - hr) - m_w * y_b,
            epsilon = 1e-12
        );
        assert_relative_eq!(loads.per_a_z[5], -m_w * d_y, epsilon = 1e-12);
        assert!(loads.per_a_x[0].abs() + loads.per_a_x[3].abs() < f64::MIN_POSITIVE);
    }

    #[test]
    fn potential_energy_of_a_uniform_sag() {
        let p = Platform::paper();
        let l = Layout::of(&p);
        let v = potential_energy(&p, &l, &[-0.01, 0.0, 0.0], &[0.0; 6], Rotation::SmallAngle);
        assert_relative_eq!(
            v,
            0.5 * 280_000.0 * 1e-4 - 144.0 * 9.81 * 0.01,
            epsilon = 1e-12
        );
        // Lifting every contact point by the same amount as the body leaves the springs free.
        let v = potential_energy(&p, &l, &[0.02, 0.0, 0.0], &[0.02; 6], Rotation::Exact);
        assert_relative_eq!(v, 144.0 * 9.81 * 0.02, epsilon = 1e-12);
    }

    #[test]
    fn dissipation_is_half_the_damper_power() {
        let p = Platform::paper();
        let l = Layout::of(&p);
        let d = dissipation(
            &l,
            &[0.0; 3],
            &[0.1, 0.0, 0.0],
            &[0.0; 6],
            Rotation::SmallAngle,
        );
        assert_relative_eq!(2.0 * d, 6.0 * 80.0 * 0.01, epsilon = 1e-14);
    }
}
