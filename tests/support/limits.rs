//! Independent reference constructions for the multi-body model, shared by the tests and
//! `cargo xtask validate`: the rigid-mount composite body and the two-mass quarter car.

use nalgebra::{DMatrix, SymmetricEigen};
use roverdyn::model::{Body, Mount, Platform, Suspension, Tower, Wheel};

/// The platform with every tower mount's stiffness multiplied by `factor`.
///
/// # Panics
/// If the platform has no tower or `factor` is not positive.
#[must_use]
pub fn stiffened_mounts(platform: &Platform, factor: f64) -> Platform {
    let t = platform.tower().expect("a tower");
    let mounts = t
        .mounts()
        .iter()
        .enumerate()
        .map(|(j, m)| {
            Mount::new(
                j + 1,
                m.name().map(str::to_string),
                m.x(),
                m.z(),
                m.stiffness() * factor,
                m.damping(),
            )
            .expect("valid mount")
        })
        .collect();
    let tower = Tower::new(
        t.parts().clone(),
        t.base(),
        t.centre_of_mass(),
        mounts,
        t.azimuth(),
        t.elevation(),
    )
    .expect("valid tower");
    let bare = Platform::new(
        platform.body().clone(),
        platform.suspensions().to_vec(),
        platform.gravity(),
    )
    .expect("valid platform");
    bare.with_tower(tower).expect("valid labels")
}

/// Undamped natural frequencies \[rad/s\] (ascending) of the pencil (K, M).
#[must_use]
pub fn frequencies(stiffness: &DMatrix<f64>, mass: &DMatrix<f64>) -> Vec<f64> {
    let l = mass.clone().cholesky().expect("M positive definite").l();
    let l_inv = l.try_inverse().expect("invertible");
    let a = &l_inv * stiffness * l_inv.transpose();
    let mut w: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|v| v.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// The frequencies of one rigid body made of the platform and its tower locked to it
/// (CONVENTIONS.md, rigid-mount check): the tower's mass at G by the point-velocity rule
/// v_G = (−θ' y_g, y' + θ' x_g − φ' z_g, φ' y_g) and its central tensor J_w at its frozen angles,
/// on the platform's suspensions (K the bare platform's K = Σ k_i g_i g_iᵀ, g_i = (1, x_i, −z_i)).
///
/// # Panics
/// If the platform has no tower or has unsprung wheels.
#[must_use]
pub fn composite_frequencies(platform: &Platform) -> Vec<f64> {
    let t = platform.tower().expect("a tower");
    let b = platform.body();
    let (m, [x, y, z], j) = (t.mass(), t.centre_of_mass(), t.inertia_tensor());
    let mut mass = DMatrix::from_row_slice(
        3,
        3,
        &[
            b.mass(),
            0.0,
            0.0,
            0.0,
            b.pitch_inertia(),
            -b.roll_pitch_product(),
            0.0,
            -b.roll_pitch_product(),
            b.roll_inertia(),
        ],
    );
    // Rows of v_G in (y', θ', φ'): x, y and z components.
    let v = DMatrix::from_row_slice(3, 3, &[0.0, -y, 0.0, 1.0, x, -z, 0.0, 0.0, y]);
    mass += v.transpose() * &v * m;
    mass[(1, 1)] += j[(2, 2)];
    mass[(2, 2)] += j[(0, 0)];
    mass[(1, 2)] += j[(0, 2)];
    mass[(2, 1)] += j[(0, 2)];
    let mut k = DMatrix::zeros(3, 3);
    for s in platform.suspensions() {
        assert!(s.wheel().is_none(), "no wheels in the composite check");
        let g = nalgebra::DVector::from_vec(vec![1.0, s.x(), -s.z()]);
        k += &g * g.transpose() * s.stiffness();
    }
    frequencies(&k, &mass)
}

/// The two undamped frequencies \[rad/s\] (ascending) of the quarter car: sprung mass `m_s` on
/// a spring `k` above an unsprung mass `m_u` on a tire `k_t`, the roots λ = ω² of
/// m_s m_u λ² − (m_s (k + k_t) + m_u k) λ + k k_t = 0.
#[must_use]
pub fn quarter_car_frequencies(m_s: f64, k: f64, m_u: f64, k_t: f64) -> [f64; 2] {
    let a = m_s * m_u;
    let b = m_s * (k + k_t) + m_u * k;
    let c = k * k_t;
    let root = (b * b - 4.0 * a * c).sqrt();
    // The smaller root without cancellation: λ₁ λ₂ = c / a.
    let large = (b + root) / (2.0 * a);
    [(c / (a * large)).sqrt(), large.sqrt()]
}

/// A left/right- and front/rear-symmetric platform of mass `m` on four identical corners at
/// (±1, ±0.4) m, each a suspension `k` (undamped) on a wheel `m_u` with tire `k_t`: its bounce
/// modes are the quarter car's with m_s = m/4.
#[must_use]
pub fn four_corner_platform(m: f64, k: f64, m_u: f64, k_t: f64) -> Platform {
    let body = Body::new(m, 20.0, 60.0, 0.0).expect("valid body");
    let suspensions = [(1.0, 0.4), (1.0, -0.4), (-1.0, 0.4), (-1.0, -0.4)]
        .iter()
        .enumerate()
        .map(|(i, &(x, z))| {
            let s = Suspension::new(i + 1, None, x, z, k, 0.0).expect("valid suspension");
            let part = roverdyn::model::Part::Suspension {
                index: i + 1,
                name: None,
            };
            s.with_wheel(Wheel::new(&part, m_u, k_t, 0.0).expect("valid wheel"))
        })
        .collect();
    Platform::new(body, suspensions, 9.81).expect("valid platform")
}
