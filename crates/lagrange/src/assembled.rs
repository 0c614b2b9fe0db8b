//! The hand-assembled equations of motion of CONVENTIONS.md, kept only as the independent
//! check of [`crate::derive_equations`].

use nalgebra::{DMatrix, DVector};
use roverdyn_model::Platform;

use crate::EquationsOfMotion;

/// Assembles `M = [[m, 0, 0], [0, I_z, −p], [0, −p, I_x]]`, `K = Σ k_i g_i g_iᵀ`,
/// `C = Σ c_i g_i g_iᵀ`, `B_u = [k_i g_i]`, `B_v = [c_i g_i]`, `f_g = (−m g, 0, 0)` with
/// `g_i = (1, x_i, −z_i)` (CONVENTIONS.md; the paper's §5 sums with its errata corrected).
#[must_use]
pub fn assemble_equations(platform: &Platform) -> EquationsOfMotion {
    let b = platform.body();
    let p = b.roll_pitch_product();
    let mass = DMatrix::from_row_slice(
        3,
        3,
        &[
            b.mass(),
            0.0,
            0.0,
            0.0,
            b.pitch_inertia(),
            -p,
            0.0,
            -p,
            b.roll_inertia(),
        ],
    );
    let n_u = platform.suspensions().len();
    let mut stiffness = DMatrix::zeros(3, 3);
    let mut damping = DMatrix::zeros(3, 3);
    let mut road_displacement_input = DMatrix::zeros(3, n_u);
    let mut road_velocity_input = DMatrix::zeros(3, n_u);
    for (i, s) in platform.suspensions().iter().enumerate() {
        let g = DVector::from_vec(vec![1.0, s.x(), -s.z()]);
        let ggt = &g * g.transpose();
        stiffness += &ggt * s.stiffness();
        damping += &ggt * s.damping();
        road_displacement_input.set_column(i, &(&g * s.stiffness()));
        road_velocity_input.set_column(i, &(&g * s.damping()));
    }
    EquationsOfMotion {
        mass,
        damping,
        stiffness,
        road_displacement_input,
        road_velocity_input,
        gravity_load: DVector::from_vec(vec![-b.mass() * platform.gravity(), 0.0, 0.0]),
    }
}
