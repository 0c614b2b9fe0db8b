//! `cargo xtask validate`, section 13: manoeuvres in the time domain (`simulate
//! --speed-profile … --curvature …`). A long gentle braking and a steady turn settle where the
//! quasi-static load transfer of section 12 says (the contacts' forces of the time-domain run
//! against `limits`' N_st + a ∂N/∂a, two routes: the response's element forces and K⁻¹ Q); the
//! README's braking from 2 m/s at 2 m/s² with the tower: its dive, its energy account with the
//! manoeuvre's work, and every method against dopri5 at rtol 1e-11.

use std::path::Path;

use roverdyn::design::load_transfer;
use roverdyn::excitation::{Manoeuvre, RoadInput, SmoothRoad};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::manoeuvre_loads;
use roverdyn::model::Platform;
use roverdyn::prelude::*;
use roverdyn::response::{
    Drive, Method, Response, SimulationOptions, element_outputs, energy, simulate,
};

use crate::validate::line;

/// The model's response to `manoeuvre` on a smooth road by `method` at Δt = 1 ms (dopri5 at
/// rtol 1e-11); the message of what went wrong.
fn drive(
    platform: &Platform,
    manoeuvre: &Manoeuvre,
    duration: f64,
    method: Method,
) -> Result<Response, String> {
    let layout = Layout::of(platform);
    let system = platform.linear_system().map_err(|e| e.to_string())?;
    let loads = manoeuvre_loads(platform, &layout).ok_or("the model has no ground_height")?;
    let options = SimulationOptions {
        duration,
        dt: 1e-3,
        method,
        rtol: 1e-11,
        atol: 1e-15,
        drive: Some(Drive {
            manoeuvre: manoeuvre.clone(),
            loads,
        }),
        ..SimulationOptions::default()
    };
    let road = SmoothRoad {
        suspensions: platform.suspensions().len(),
    };
    simulate(&system, &road as &dyn RoadInput, &options).map_err(|e| e.to_string())
}

/// The road contacts' loads N_i \[N\] (compression positive) at the response's last sample:
/// the force of each element standing on the road, static equilibrium included.
fn contact_loads(platform: &Platform, r: &Response) -> Result<Vec<f64>, roverdyn::Error> {
    let layout = Layout::of(platform);
    let q_st: Vec<f64> = platform
        .linear_system()?
        .static_equilibrium()
        .iter()
        .copied()
        .collect();
    let out = element_outputs(&layout, r, Some(&q_st))?;
    let last = r.len() - 1;
    let mut loads = vec![0.0; platform.suspensions().len()];
    for (e, element) in layout.elements().iter().enumerate() {
        if let Some(i) = element.road_input() {
            loads[i] = out.force[last * out.elements + e];
        }
    }
    Ok(loads)
}

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!("\n13. Manoeuvres in the time domain (simulate --speed-profile, --curvature)");
    let mut ok = true;
    for name in ["paper.toml", "tower.toml"] {
        let platform = Platform::from_toml_file(root.join("examples").join(name))?;
        let transfer = match load_transfer(&platform) {
            Ok(t) => t,
            Err(e) => {
                println!("  examples/{name}: {e}  FAIL");
                ok = false;
                continue;
            }
        };
        println!("  examples/{name}");
        // Braking from 10 m/s at 0.5 m/s² for 20 s; a steady right turn at 2 m/s on a path
        // whose curvature grows to 0.2 1/m over its first 2 m (a_z = 0.8 m/s²).
        let cases = [
            (
                "braking at 0.5 m/s², after 19 s",
                Manoeuvre::new(&[(0.0, 10.0), (20.0, 0.0)], &[])?,
                19.0,
                (-0.5, 0.0),
            ),
            (
                "turning right at 0.8 m/s², after 19 s",
                Manoeuvre::new(&[(0.0, 2.0)], &[(0.0, 0.0), (2.0, 0.2)])?,
                19.0,
                (0.0, 0.8),
            ),
        ];
        for (what, manoeuvre, duration, (a_x, a_z)) in cases {
            let r = match drive(&platform, &manoeuvre, duration, Method::Dopri5) {
                Ok(r) => r,
                Err(e) => {
                    println!("    {what}: {e}  FAIL");
                    ok = false;
                    continue;
                }
            };
            let simulated = contact_loads(&platform, &r)?;
            let worst = transfer
                .loads
                .iter()
                .zip(&simulated)
                .map(|(l, n)| {
                    let quasi_static = l.static_load + a_x * l.per_a_x + a_z * l.per_a_z;
                    (n - quasi_static).abs() / l.static_load
                })
                .fold(0.0, f64::max);
            line(
                &mut ok,
                &format!("    {what}: contact loads vs limits' N_st + a dN/da (relative)"),
                worst,
                1e-6,
            );
        }
    }
    // The README's case: the tower model brakes from 2 m/s at 2 m/s² (t = 0.5 … 1.5 s).
    let platform = Platform::from_toml_file(root.join("examples/tower.toml"))?;
    let braking = Manoeuvre::new(&[(0.0, 2.0), (0.5, 2.0), (1.5, 0.0)], &[])?;
    let reference = match drive(&platform, &braking, 3.0, Method::Dopri5) {
        Ok(r) => r,
        Err(e) => {
            println!("  examples/tower.toml braking: {e}  FAIL");
            return Ok(false);
        }
    };
    let layout = Layout::of(&platform);
    let system = platform.linear_system()?;
    let names = layout.names();
    let index = |name: &str| names.iter().position(|n| *n == name).unwrap_or(0);
    let dive = |coordinate: usize| {
        (0..reference.len())
            .map(|k| reference.q(k)[coordinate])
            .fold(f64::INFINITY, f64::min)
    };
    println!(
        "  examples/tower.toml braking from 2 m/s at 2 m/s²: the nose dives to θ = {:.4} mrad, \
         the tower to θ_w = {:.4} mrad",
        dive(index("theta")) * 1e3,
        dive(index("theta_w")) * 1e3
    );
    let e = energy(&system, &layout, &reference)?;
    let work = e.manoeuvre_work.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let balance = (0..reference.len())
        .map(|k| e.balance(k).abs())
        .fold(0.0, f64::max);
    println!("    the manoeuvre's work peaks at {work:.4} J");
    line(
        &mut ok,
        "    energy balance with the manoeuvre's work, Simpson on the 1 ms samples (relative)",
        balance / work,
        1e-6,
    );
    let peak = (0..reference.len())
        .flat_map(|k| reference.q(k).to_vec())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    for (method, bound) in [
        (Method::Exact, 1e-9),
        (Method::Rk4, 1e-6),
        (Method::Newmark, 1e-2),
    ] {
        let r = match drive(&platform, &braking, 3.0, method) {
            Ok(r) => r,
            Err(e) => {
                println!("    {}: {e}  FAIL", method.as_str());
                ok = false;
                continue;
            }
        };
        let worst = (0..r.len())
            .flat_map(|k| {
                let (a, b) = (r.q(k).to_vec(), reference.q(k).to_vec());
                a.into_iter().zip(b).map(|(x, y)| (x - y).abs())
            })
            .fold(0.0, f64::max);
        line(
            &mut ok,
            &format!(
                "    {} at dt = 1 ms vs dopri5 at rtol 1e-11 (relative to the peak)",
                method.as_str()
            ),
            worst / peak,
            bound,
        );
    }
    Ok(ok)
}
