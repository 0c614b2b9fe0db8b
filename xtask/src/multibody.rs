//! `cargo xtask validate`, section 7: the platform with its actuator tower and unsprung wheels
//! (docs/conventions.md "Several bodies", "Turning tower") against independent limits and routes.

use std::path::Path;

use nalgebra::DMatrix;
use roverdyn::excitation::{Slew, SmoothRoad};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::{
    DerivationOptions, SlewState, TurningTower, assemble_equations, derive_equations,
};
use roverdyn::modal::{ModalOptions, damped_modes_gyroscopic};
use roverdyn::prelude::*;
use roverdyn::response::{
    Method, SimulationOptions, Slewing, energy_slewing, simulate_slewing,
    simulate_slewing_with_energy,
};
use roverdyn_suite::limits::{
    composite_frequencies, four_corner_platform, hand_turning_terms, quarter_car_frequencies,
    stiffened_mounts,
};

/// One check: its value against its bound.
struct Checks {
    ok: bool,
}

impl Checks {
    fn check(&mut self, what: &str, value: f64, bound: f64) {
        let pass = value <= bound;
        self.ok &= pass;
        println!(
            "  {what:<78} {value:>10.2e} <= {bound:.0e}  {}",
            if pass { "ok" } else { "FAIL" }
        );
    }
}

fn matrix_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!(
        "\n7. The platform with its tower (examples/tower.toml) and wheels (tests/data/tower_wheels.toml)"
    );
    let mut c = Checks { ok: true };
    let tower = Platform::from_toml_file(root.join("examples/tower.toml"))?;
    let wheels = Platform::from_toml_file(root.join("tests/data/tower_wheels.toml"))?;

    // Derived (energies, hyper-dual) vs assembled (docs/conventions.md's entries) at several angles.
    let mut worst: f64 = 0.0;
    for p in [&tower, &wheels] {
        for (az, el) in [(0.0, 0.0), (40.0, 15.0), (135.0, -20.0), (250.0, 60.0)] {
            let q = p
                .clone()
                .with_tower_angles(f64::to_radians(az), f64::to_radians(el))?;
            let d = derive_equations(&q, &DerivationOptions::default());
            let a = assemble_equations(&q);
            for (x, y) in [
                (&d.mass, &a.mass),
                (&d.stiffness, &a.stiffness),
                (&d.damping, &a.damping),
                (&d.road_displacement_input, &a.road_displacement_input),
            ] {
                worst = worst.max(matrix_rel(x, y));
            }
        }
    }
    c.check(
        "M, K, C, B_u: derived from T, V, D vs assembled (6 and 12 DOF, 4 angle pairs)",
        worst,
        1e-12,
    );

    // Rigid-mount limit: the lowest three frequencies tend to the composite body's as 1/k.
    let gap = |factor: f64| -> Result<f64, roverdyn::Error> {
        let stiff = stiffened_mounts(&tower, factor);
        let composite = composite_frequencies(&stiff);
        let modes = stiff.modal()?;
        Ok(modes
            .undamped
            .iter()
            .zip(&composite)
            .map(|(m, w)| ((m.omega - w) / w).abs())
            .fold(0.0, f64::max))
    };
    let (g2, g3, g4) = (gap(1e2)?, gap(1e3)?, gap(1e4)?);
    println!(
        "  rigid mounts: lowest three vs composite body at k x 1e2, 1e3, 1e4: {g2:.3e}, {g3:.3e}, {g4:.3e}"
    );
    c.check(
        "rigid-mount limit: |gap(10k)/gap(k) - 0.1| (the 1/k rate), worst of two decades",
        (g3 / g2 - 0.1).abs().max((g4 / g3 - 0.1).abs()),
        2e-2,
    );
    c.check(
        "rigid-mount limit: gap at 1e4 x the mount stiffness",
        g4,
        1e-5,
    );

    // Quarter car: four identical symmetric corners.
    let (m, k, m_u, k_t) = (120.0, 2.5e4, 7.0, 1.8e5);
    let corners = four_corner_platform(m, k, m_u, k_t).modal()?;
    let quarter = quarter_car_frequencies(m / 4.0, k, m_u, k_t);
    let off = quarter
        .iter()
        .map(|w| {
            corners
                .undamped
                .iter()
                .map(|mode| (mode.omega - w).abs() / w)
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    println!(
        "  quarter car (m/4 = 30 kg, k = 25 kN/m, m_u = 7 kg, k_t = 180 kN/m): {:.6} and {:.6} rad/s",
        quarter[0], quarter[1]
    );
    c.check(
        "wheels: bounce pair of four symmetric corners vs the two-mass closed form",
        off,
        1e-12,
    );

    // π-periodicity in azimuth.
    let frequencies = |az: f64, el: f64| -> Result<Vec<f64>, roverdyn::Error> {
        let q = tower
            .clone()
            .with_tower_angles(az.to_radians(), el.to_radians())?;
        Ok(q.modal()?.undamped.iter().map(|m| m.omega).collect())
    };
    let mut periodic: f64 = 0.0;
    for (az, el) in [(17.0, 0.0), (64.0, 25.0), (-110.0, 50.0)] {
        let (a, b) = (frequencies(az, el)?, frequencies(az + 180.0, el)?);
        for (x, y) in a.iter().zip(&b) {
            periodic = periodic.max((x - y).abs() / y);
        }
    }
    c.check(
        "modal map: frequencies at psi and psi + 180 deg (3 angle pairs)",
        periodic,
        1e-12,
    );

    // The turning tower: AD of the exact T_rot vs the hand formulas with central differences.
    let Some(turning) = TurningTower::new(&tower) else {
        println!("  examples/tower.toml has no [tower] table  FAIL");
        return Ok(false);
    };
    let mut worst: f64 = 0.0;
    for state in [
        SlewState {
            azimuth: [0.4, 1.3, -0.7],
            elevation: [0.3, 0.5, 2.0],
        },
        SlewState {
            azimuth: [-1.9, 2.2, 0.4],
            elevation: [-0.2, -0.8, -1.1],
        },
    ] {
        let ad = turning.terms(&state);
        let hand = hand_turning_terms(&tower, &state, 1e-4);
        let (t, f) = (4, 5);
        let block = |m: &DMatrix<f64>| [m[(t, t)], m[(t, f)], m[(f, t)], m[(f, f)]];
        for (a, b) in [
            (block(&ad.mass_rate), hand.mass_rate),
            (block(&ad.gyroscopic), hand.gyroscopic),
            (block(&ad.stiffness_correction), hand.stiffness_correction),
        ] {
            for i in 0..4 {
                worst = worst.max((a[i] - b[i]).abs() / (1.0 + b[i].abs()));
            }
        }
        for (i, g) in [t, f].into_iter().enumerate() {
            worst = worst.max((ad.load[g] - hand.load[i]).abs() / (1.0 + hand.load[i].abs()));
        }
    }
    c.check("turning tower: Mdot, N - N^T, Ndot - P, b - adot by AD vs hand formulas + central differences", worst, 1e-7);
    let (psi, acc) = (0.8, 3.0);
    let reaction = turning.terms(&SlewState {
        azimuth: [psi, 0.0, 0.0],
        elevation: [0.2, 0.0, acc],
    });
    let i_zeta = tower
        .tower()
        .map_or(0.0, |t| t.parts().rotor().principal_inertias()[2]);
    c.check(
        "elevation drive: b - adot = -I_zeta,pr theta'' (cos psi, sin psi) on (theta_w, phi_w)",
        (reaction.load[4] + i_zeta * acc * psi.cos())
            .abs()
            .max((reaction.load[5] + i_zeta * acc * psi.sin()).abs()),
        1e-13,
    );

    // Axisymmetric tower slewing at a constant rate: the closed-form split of its pitch/roll pair
    // is checked in tests/multibody.rs on a fixed base; here the gyroscopic matrix of the example.
    let w = 2.0;
    let spin = turning.terms(&SlewState {
        azimuth: [0.0, w, 0.0],
        elevation: [0.0, 0.0, 0.0],
    });
    let parts = tower.tower().map(|t| {
        (
            t.parts().body().principal_inertias(),
            t.parts().rotor().principal_inertias(),
        )
    });
    let eta = parts.map_or(0.0, |(a, b)| a[1] + b[1]);
    c.check(
        "constant slew at elevation 0: G skew with G[theta_w, phi_w] = psi' (I_eta,co + I_eta,pr)",
        (&spin.gyroscopic + spin.gyroscopic.transpose())
            .amax()
            .max((spin.gyroscopic[(4, 5)] - w * eta).abs()),
        1e-13,
    );
    let system = tower.linear_system()?;
    let slewing_modes = damped_modes_gyroscopic(
        &system.with_mass(spin.mass.clone())?,
        &(&spin.mass_rate + &spin.gyroscopic),
        &spin.stiffness_correction,
        &ModalOptions::default(),
    )?;
    println!(
        "  analysis II slewing at {w} rad/s: omega* = {}",
        slewing_modes
            .iter()
            .map(|m| format!("{:.4}", m.eigenvalue.im))
            .collect::<Vec<_>>()
            .join(", ")
    );

    // A slew run: the energy account closes with the drives' work; a slow one is quasi-static.
    let slew = Slew::new((0.0, 1.6), (0.0, 0.5), 0.3, 1.5)?;
    let slewing = Slewing {
        tower: &turning,
        slew: &slew,
    };
    let options = SimulationOptions {
        duration: 3.0,
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-13,
        ..SimulationOptions::default()
    };
    let road = SmoothRoad { suspensions: 6 };
    let layout = Layout::of(&tower);
    let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &options)?;
    let e = energy_slewing(&system, &layout, &r, &slewing)?;
    let drive = e.drive_work.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let balance = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
    c.check(
        "slew 92 deg / 29 deg in 1.5 s (dopri5): |E + dissipated - drive work - E(0)| / drive work",
        balance / drive,
        1e-6,
    );
    let slow = Slew::new((0.0, 3.0), (0.0, 0.6), 0.0, 20.0)?;
    let slowing = Slewing {
        tower: &turning,
        slew: &slow,
    };
    let r = simulate_slewing(
        &system,
        &slowing,
        &road,
        &SimulationOptions {
            duration: 20.0,
            ..options.clone()
        },
    )?;
    let q_st = system.static_equilibrium();
    let (mut worst, mut peak): (f64, f64) = (0.0, 0.0);
    for k in (2000..18000).step_by(500) {
        let terms = turning.terms(&slowing.state(r.t[k]));
        let a = system.stiffness() + &terms.stiffness_correction;
        let rhs = &terms.load - &terms.stiffness_correction * &q_st;
        if let Some(x) = a.lu().solve(&rhs) {
            for i in [4, 5] {
                worst = worst.max((r.q(k)[i] - x[i]).abs());
                peak = peak.max(x[i].abs());
            }
        }
    }
    c.check(
        "slow slew (20 s): tower pitch/roll vs the quasi-static solution, of its peak",
        worst / peak.max(f64::MIN_POSITIVE),
        5e-3,
    );
    Ok(c.ok)
}
