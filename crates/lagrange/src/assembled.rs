//! The hand-assembled equations of motion of docs/conventions.md, kept only as the independent
//! check of [`crate::derive_equations`].

use nalgebra::{DMatrix, DVector};
use roverdyn_kinematics::{BodyFrame, BodyKind, Layout, Motion};
use roverdyn_model::Platform;

use crate::EquationsOfMotion;

/// Assembles the equations of docs/conventions.md by hand (the paper's §5 sums with its errata
/// corrected, and the tower's and wheels' entries as docs/conventions.md lists them):
///
/// - platform: `M = [[m, 0, 0], [0, I_z, −p], [0, −p, I_x]]`, `f_g = (−m g, 0, 0)`;
/// - tower (mass m_w, base height y_b, d = G − B, J_w = the tensor of
///   [`roverdyn_model::ActuatorTower::inertia_tensor`]): `M[θ,θ] += m_w y_b²`,
///   `M[φ,φ] += m_w y_b²`, `M[θ,θ_w] = M[φ,φ_w] = m_w y_b d_y`, `M[y_w,y_w] = m_w`,
///   `M[y_w,θ_w] = m_w d_x`, `M[y_w,φ_w] = −m_w d_z`, `M[θ_w,θ_w] = J_zz + m_w (d_x² + d_y²)`,
///   `M[φ_w,φ_w] = J_xx + m_w (d_y² + d_z²)`, `M[θ_w,φ_w] = J_xz − m_w d_x d_z`;
///   `f_g += −m_w g (1, d_x, −d_z)` on (y_w, θ_w, φ_w);
/// - wheels: `M[y_u,y_u] = m_u`, `f_g = −m_u g`;
/// - every element: `K += k g gᵀ`, `C += c g gᵀ`, and for an element on the road under
///   suspension i, column i of B_u and B_v gets `k g`, `c g`; with g_p = e_y + x e_θ − z e_φ
///   for the platform point, g = g_p (suspension on the road), g_p − e_u (suspension on its
///   wheel), e_u (tire), e_yw + (x_j − x_b) e_θw − (z_j − z_b) e_φw − g_p (mount j);
/// - payloads (docs/conventions.md, "Payload bodies"): `M += m_P AᵀA` with A the three rows of
///   the centre of mass's velocity (its own pitch and roll at lever d_y, its carriers' at their
///   levers), `+ J_P` on (θ_P, φ_P); `f_g −= m_P g (1, d_x, −d_z)`; mount j between the
///   payload's point and its carrier's point at (x_j, z_j).
#[must_use]
pub fn assemble_equations(platform: &Platform) -> EquationsOfMotion {
    let layout = Layout::of(platform);
    let (n, n_u) = (layout.dof(), layout.inputs());
    let g_acc = platform.gravity();
    let b = platform.body();
    let p = b.roll_pitch_product();
    let mut mass = DMatrix::zeros(n, n);
    mass[(0, 0)] = b.mass();
    mass[(1, 1)] = b.pitch_inertia();
    mass[(2, 2)] = b.roll_inertia();
    mass[(1, 2)] = -p;
    mass[(2, 1)] = -p;
    let mut gravity_load = DVector::zeros(n);
    gravity_load[0] = -b.mass() * g_acc;

    let platform_point = |x: f64, z: f64| {
        let mut g = DVector::zeros(n);
        g[0] = 1.0;
        g[1] = x;
        g[2] = -z;
        g
    };
    let mut stiffness = DMatrix::zeros(n, n);
    let mut damping = DMatrix::zeros(n, n);
    let mut road_displacement_input = DMatrix::zeros(n, n_u);
    let mut road_velocity_input = DMatrix::zeros(n, n_u);
    let mut add = |g: DVector<f64>, k: f64, c: f64, road: Option<usize>| {
        let ggt = &g * g.transpose();
        stiffness += &ggt * k;
        damping += &ggt * c;
        if let Some(i) = road {
            road_displacement_input.set_column(i, &(&g * k));
            road_velocity_input.set_column(i, &(&g * c));
        }
    };
    for (i, s) in platform.suspensions().iter().enumerate() {
        let g = platform_point(s.x(), s.z());
        match (s.wheel(), layout.wheel_coordinate(i)) {
            (Some(wheel), Some(u)) => {
                let mut to_wheel = g;
                to_wheel[u] -= 1.0;
                add(to_wheel, s.stiffness(), s.damping(), None);
                let mut tire = DVector::zeros(n);
                tire[u] = 1.0;
                add(tire, wheel.tire_stiffness(), wheel.tire_damping(), Some(i));
                mass[(u, u)] = wheel.mass();
                gravity_load[u] = -wheel.mass() * g_acc;
            }
            _ => add(g, s.stiffness(), s.damping(), Some(i)),
        }
    }
    if let (Some(t), Some(f)) = (platform.tower(), layout.tower_frame()) {
        let (yw, tw, pw) = (f.bounce, f.pitch, f.roll);
        let (m_w, [x_b, y_b, z_b], d) = (t.mass(), t.base(), t.offset());
        let j = t.inertia_tensor();
        mass[(1, 1)] += m_w * y_b * y_b;
        mass[(2, 2)] += m_w * y_b * y_b;
        let entries = [
            (1, tw, m_w * y_b * d[1]),
            (2, pw, m_w * y_b * d[1]),
            (yw, yw, m_w),
            (yw, tw, m_w * d[0]),
            (yw, pw, -m_w * d[2]),
            (tw, tw, j[(2, 2)] + m_w * (d[0] * d[0] + d[1] * d[1])),
            (pw, pw, j[(0, 0)] + m_w * (d[1] * d[1] + d[2] * d[2])),
            (tw, pw, j[(0, 2)] - m_w * d[0] * d[2]),
        ];
        for (r, c, v) in entries {
            mass[(r, c)] = v;
            mass[(c, r)] = v;
        }
        gravity_load[yw] = -m_w * g_acc;
        gravity_load[tw] = -m_w * g_acc * d[0];
        gravity_load[pw] = m_w * g_acc * d[2];
        for m in t.mounts() {
            let mut g = -platform_point(m.x(), m.z());
            g[yw] += 1.0;
            g[tw] += m.x() - x_b;
            g[pw] -= m.z() - z_b;
            add(g, m.stiffness(), m.damping(), None);
        }
    }
    // Payloads: M += m_P AᵀA with A the rows of v_G (the point-velocity rule, its levers
    // written out), + J_P on (θ_P, φ_P); f_g −= m_P g (1, d_x, −d_z); each mount
    // g = g_P(x_j, z_j) − g_carrier(x_j, z_j).
    let point = |f: &BodyFrame, x: f64, z: f64| {
        let mut g = DVector::zeros(n);
        g[f.bounce] = 1.0;
        g[f.pitch] = x - f.origin[0];
        g[f.roll] = -(z - f.origin[2]);
        g
    };
    for body in layout.bodies() {
        let (BodyKind::Payload(i), Motion::Rigid(f)) = (body.kind, body.motion) else {
            continue;
        };
        let p = &platform.payloads()[i];
        let below = body
            .carrier
            .and_then(|c| layout.bodies()[c].frame())
            .expect("a payload stands on a rigid carrier");
        let (m_p, centre) = (p.mass(), p.centre_of_mass());
        let d: [f64; 3] = std::array::from_fn(|k| centre[k] - f.origin[k]);
        let (mut ax, mut ay, mut az) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
        ax[f.pitch] = -d[1];
        ay[f.bounce] = 1.0;
        ay[f.pitch] = d[0];
        ay[f.roll] = -d[2];
        az[f.roll] = d[1];
        for lever in f.carriers.iter().flatten() {
            ax[lever.pitch] -= lever.height;
            az[lever.roll] += lever.height;
        }
        mass += (&ax * ax.transpose() + &ay * ay.transpose() + &az * az.transpose()) * m_p;
        let j = p.inertia();
        mass[(f.pitch, f.pitch)] += j[(2, 2)];
        mass[(f.roll, f.roll)] += j[(0, 0)];
        mass[(f.pitch, f.roll)] += j[(0, 2)];
        mass[(f.roll, f.pitch)] += j[(0, 2)];
        gravity_load[f.bounce] -= m_p * g_acc;
        gravity_load[f.pitch] -= m_p * g_acc * d[0];
        gravity_load[f.roll] += m_p * g_acc * d[2];
        for m in p.mounts() {
            let g = point(&f, m.x(), m.z()) - point(&below, m.x(), m.z());
            add(g, m.stiffness(), m.damping(), None);
        }
    }
    EquationsOfMotion {
        mass,
        damping,
        stiffness,
        road_displacement_input,
        road_velocity_input,
        gravity_load,
    }
}
