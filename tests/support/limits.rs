//! Independent reference constructions for the multi-body model, shared by the tests and
//! `cargo xtask validate`: the rigid-mount composite body and the two-mass quarter car.

use nalgebra::{DMatrix, SymmetricEigen};
use roverdyn::model::{Body, Platform, Suspension, Wheel};

/// The platform with every mount's stiffness (the tower's and every payload's) multiplied by
/// `factor`, through the model's typed parameters.
///
/// # Panics
/// If the platform has no mounts or `factor` is not positive.
#[must_use]
pub fn stiffened_mounts(platform: &Platform, factor: f64) -> Platform {
    let mut values = Vec::new();
    for pattern in ["tower.mount.*.stiffness", "payload.*.mount.*.stiffness"] {
        for param in platform.params(pattern).unwrap_or_default() {
            let k = platform.get(&param).expect("a listed parameter");
            values.push((param, k * factor));
        }
    }
    assert!(!values.is_empty(), "a model with mounts");
    platform
        .with_values(&values)
        .expect("stiffer mounts are valid")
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

/// The frequencies of one rigid body made of the platform and every mounted body (the tower,
/// the payloads) locked to it (docs/conventions.md, rigid-mount check): each body's mass at its
/// centre of mass G by the platform's point-velocity rule
/// v_G = (−θ' y_g, y' + θ' x_g − φ' z_g, φ' y_g) and its central tensor J (the tower's at its
/// frozen angles), on the platform's suspensions (K the bare platform's K = Σ k_i g_i g_iᵀ,
/// g_i = (1, x_i, −z_i)).
///
/// # Panics
/// If the platform has unsprung wheels.
#[must_use]
pub fn composite_frequencies(platform: &Platform) -> Vec<f64> {
    let b = platform.body();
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
    let tower = platform
        .tower()
        .map(|t| (t.mass(), t.centre_of_mass(), t.inertia_tensor()));
    let payloads = platform
        .payloads()
        .iter()
        .map(|p| (p.mass(), p.centre_of_mass(), p.inertia()));
    for (m, [x, y, z], j) in tower.into_iter().chain(payloads) {
        // Rows of v_G in (y', θ', φ'): x, y and z components.
        let v = DMatrix::from_row_slice(3, 3, &[0.0, -y, 0.0, 1.0, x, -z, 0.0, 0.0, y]);
        mass += v.transpose() * &v * m;
        mass[(1, 1)] += j[(2, 2)];
        mass[(2, 2)] += j[(0, 0)];
        mass[(1, 2)] += j[(0, 2)];
        mass[(2, 1)] += j[(0, 2)];
    }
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

/// The time-varying terms of the turning tower by hand (second route to
/// `roverdyn::lagrange::TurningTower::terms`), from the closed forms of docs/conventions.md:
/// to second order the parts' rotational energy is ½ Ωᵀ J_w Ω + ω_wᵀ h with
/// ω_w ≈ (φ_w', θ_w' φ_w, θ_w'), Ω = (φ_w', 0, θ_w') and the relative angular momentum
/// h = R_y(ψ) [J_co (0, ψ', 0) + R_z(ϑ) J_pr (R_z(ϑ)ᵀ (0, ψ', 0) + (0, 0, ϑ'))], so
/// a = (h_z, h_x) on (θ_w, φ_w), N[θ_w, φ_w] = h_y, P = 0, b = 0. Time derivatives by central
/// differences of step `dt` along ψ(t) = ψ + ψ'τ + ½ψ''τ² (and ϑ alike).
///
/// Returns the blocks on (θ_w, φ_w), see [`HandTerms`].
///
/// # Panics
/// If the platform has no tower.
#[must_use]
pub fn hand_turning_terms(
    platform: &Platform,
    state: &roverdyn::lagrange::SlewState,
    dt: f64,
) -> HandTerms {
    use nalgebra::{Matrix3, Vector3};
    let parts = platform.tower().expect("a tower").parts();
    let diag = |i: [f64; 3]| Matrix3::from_diagonal(&Vector3::new(i[0], i[1], i[2]));
    let (j_co, j_pr) = (
        diag(parts.body().principal_inertias()),
        diag(parts.rotor().principal_inertias()),
    );
    let rot_y = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    };
    let rot_z = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    };
    // (J_w block, a, N[θ_w, φ_w]) at time offset τ along the motion.
    let at = |tau: f64| {
        let [psi, psi_r, psi_a] = state.azimuth;
        let [el, el_r, el_a] = state.elevation;
        let (psi, psi_r) = (
            psi + psi_r * tau + 0.5 * psi_a * tau * tau,
            psi_r + psi_a * tau,
        );
        let (el, el_r) = (el + el_r * tau + 0.5 * el_a * tau * tau, el_r + el_a * tau);
        let jw = parts.inertia_tensor(psi, el);
        let up = Vector3::new(0.0, psi_r, 0.0);
        let h = rot_y(psi)
            * (j_co * up
                + rot_z(el) * j_pr * (rot_z(el).transpose() * up + Vector3::new(0.0, 0.0, el_r)));
        let block = [jw[(2, 2)], jw[(0, 2)], jw[(2, 0)], jw[(0, 0)]];
        (block, [h[2], h[0]], h[1])
    };
    let (m0, _, n0) = at(0.0);
    let (mp, ap, np) = at(dt);
    let (mm, am, nm) = at(-dt);
    let rate = |p: f64, m: f64| (p - m) / (2.0 * dt);
    let mass_rate = std::array::from_fn(|i| rate(mp[i], mm[i]));
    let gyroscopic = [0.0, n0, -n0, 0.0];
    let n_rate = rate(np, nm);
    let stiffness_correction = [0.0, n_rate, 0.0, 0.0];
    let load = [-rate(ap[0], am[0]), -rate(ap[1], am[1])];
    HandTerms {
        mass: m0,
        mass_rate,
        gyroscopic,
        stiffness_correction,
        load,
    }
}

/// The turning tower's terms on (θ_w, φ_w) by hand: 2 × 2 blocks row-major
/// \[θθ, θφ, φθ, φφ\] and the load (θ_w, φ_w).
#[derive(Debug, Clone, Copy)]
pub struct HandTerms {
    /// The tower's rotational part of M.
    pub mass: [f64; 4],
    /// Its rate of change Ṁ.
    pub mass_rate: [f64; 4],
    /// N − Nᵀ.
    pub gyroscopic: [f64; 4],
    /// Ṅ − P.
    pub stiffness_correction: [f64; 4],
    /// b − ȧ.
    pub load: [f64; 2],
}
