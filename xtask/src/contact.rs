//! `cargo xtask validate`, section 14: contact and stops (`simulate --contact unilateral`,
//! travel limits). The paper platform dropped from 3 cm falls freely until its first
//! suspension touches the road at the closed form's instant, and its energy account closes
//! through every touchdown and lift-off; the tower model on a class C road at 2 m/s (the
//! README's case): how long each wheel flies, no tensile road force, the account against the
//! road's work, and rk4 and newmark against dopri5 at rtol 1e-11 with their events located;
//! while every contact holds, the unilateral run is the bilateral one to the bit.

use std::path::Path;

use roverdyn::excitation::{Iso8608, MovingRoad, Obstacle, ObstacleShape, RoadInput, SmoothRoad};
use roverdyn::kinematics::Layout;
use roverdyn::model::{Contact, Platform};
use roverdyn::prelude::*;
use roverdyn::response::{
    Contacts, Method, Response, SimulationOptions, element_outputs, energy, simulate,
    simulate_with_energy,
};
use roverdyn_scenario::ContactLog;

use crate::validate::line;

/// The options of a run of `platform` with its contacts and stops.
fn with_contacts(
    platform: &Platform,
    method: Method,
    duration: f64,
    dt: f64,
) -> Result<SimulationOptions, roverdyn::Error> {
    let layout = Layout::of(platform);
    let system = platform.linear_system()?;
    let contacts = Contacts::of(&layout, system.static_equilibrium().as_slice())?;
    Ok(SimulationOptions {
        duration,
        dt,
        method,
        rtol: 1e-11,
        atol: 1e-15,
        contacts: Some(contacts),
        ..SimulationOptions::default()
    })
}

/// The largest |balance| of a run with its integrals along the steps, and the scale it is
/// compared with (the larger of the initial energy and the road's work).
fn balance(platform: &Platform, r: &Response) -> Result<(f64, f64), roverdyn::Error> {
    let layout = Layout::of(platform);
    let e = energy(&platform.linear_system()?, &layout, r)?;
    let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
    let work = e.road_work.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
    Ok((worst, work.max(e.kinetic[0] + e.elastic[0])))
}

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!("\n14. Contact and stops (simulate --contact unilateral, travel limits)");
    let mut ok = true;
    let paper = Platform::from_toml_file(root.join("examples/paper.toml"))?
        .with_contact(Contact::Unilateral);
    let system = paper.linear_system()?;
    let layout = Layout::of(&paper);
    let road = SmoothRoad {
        suspensions: paper.suspensions().len(),
    };
    // Dropped from 3 cm above static equilibrium: free fall until the first suspension's
    // compression −(δ_st + y) reaches zero, at t = √(2 (0.03 + δ_st) / g).
    let mut options = with_contacts(&paper, Method::Dopri5, 1.0, 1e-4)?;
    options.initial = vec![0.03, 0.0, 0.0];
    let r = simulate_with_energy(&system, &layout, &road as &dyn RoadInput, &options)?;
    let contacts = options
        .contacts
        .as_ref()
        .map(Contacts::elements)
        .unwrap_or_default();
    let g = paper.gravity();
    let touchdown = contacts
        .iter()
        .map(|c| (2.0 * (0.03 + c.static_deflection) / g).sqrt())
        .fold(f64::INFINITY, f64::min);
    let mut first = f64::INFINITY;
    let mut fall: f64 = 0.0;
    for k in 0..r.len() {
        let (t, q) = (r.t[k], r.q(k));
        if t <= touchdown {
            fall = fall.max((q[0] - (0.03 - 0.5 * g * t * t)).abs());
        }
        if first.is_infinite()
            && contacts
                .iter()
                .any(|c| c.in_contact(c.deflection(q, r.u(k))))
        {
            // Between this sample and the one before, where the lowest compression crossed 0.
            let p = |k: usize| {
                contacts
                    .iter()
                    .map(|c| c.compression(c.deflection(r.q(k), r.u(k))))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let (t0, p0, p1) = (r.t[k - 1], p(k - 1), p(k));
            first = t0 + (t - t0) * p0 / (p0 - p1);
        }
    }
    println!(
        "  examples/paper.toml dropped from 3 cm (dopri5 at rtol 1e-11, samples every 0.1 ms)"
    );
    line(
        &mut ok,
        "    free fall until the first touchdown: |y - (0.03 - g t^2 / 2)| [m]",
        fall,
        1e-12,
    );
    line(
        &mut ok,
        &format!("    first touchdown at {first:.6} s vs sqrt(2 (0.03 + delta_st) / g) (relative)"),
        (first - touchdown).abs() / touchdown,
        1e-6,
    );
    let (worst, scale) = balance(&paper, &r)?;
    line(
        &mut ok,
        "    energy balance through every touchdown and lift-off (of E(0))",
        worst / scale,
        1e-6,
    );
    let mut log = ContactLog::new(options.contacts.as_ref().unwrap_or(&Contacts::default()));
    log.add(&r, 0);
    println!("    {}", log.finished().summary());

    // The tower model on a class C road at 2 m/s, 10 s (seed 1), every wheel unilateral.
    let tower = Platform::from_toml_file(root.join("examples/tower.toml"))?
        .with_contact(Contact::Unilateral);
    let system = tower.linear_system()?;
    let layout = Layout::of(&tower);
    let q_st: Vec<f64> = system.static_equilibrium().iter().copied().collect();
    let points: Vec<(f64, f64)> = tower.suspensions().iter().map(|s| (s.x(), s.z())).collect();
    let (left, right) = Iso8608::class("C", 1)?.spectral_tracks()?;
    let iso = MovingRoad::new(points.clone(), 2.0, Box::new(left), Box::new(right))?;
    let options = with_contacts(&tower, Method::Dopri5, 10.0, 1e-3)?;
    let reference = simulate_with_energy(&system, &layout, &iso as &dyn RoadInput, &options)?;
    println!("  examples/tower.toml on an ISO 8608 class C road at 2 m/s for 10 s (seed 1)");
    let mut log = ContactLog::new(options.contacts.as_ref().unwrap_or(&Contacts::default()));
    log.add(&reference, 0);
    let log = log.finished();
    println!("    {}", log.summary());
    // The frequency domain's verdict on the same road (comfort's lift ratios): the wheel it
    // says lifts most is the one that flies longest.
    let request = roverdyn::design::ComfortRequest {
        class: "C".into(),
        speed: 2.0,
        correlation: 0.0,
        point: None,
        body: None,
        frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
    };
    let ride = roverdyn::design::comfort(&tower, &request);
    let (ratio, lifting) = match &ride {
        Ok(ride) => ride.largest_lift_ratio().unwrap_or((0.0, "")),
        Err(e) => {
            println!("    comfort on class C at 2 m/s: {e}  FAIL");
            (0.0, "")
        }
    };
    let longest = log
        .flights
        .iter()
        .max_by(|a, b| a.airborne.total_cmp(&b.airborne))
        .map_or("", |f| f.label.as_str());
    let agree = lifting == longest;
    ok &= agree;
    println!(
        "    comfort's largest lift ratio {ratio:.2} is suspension {lifting}'s; the longest in the air: {longest}  {}",
        if agree { "ok" } else { "FAIL" }
    );
    let out = element_outputs(&layout, &reference, Some(&q_st))?;
    let tensile = (0..reference.len())
        .flat_map(|k| out.contact_elements.iter().map(move |&e| (k, e)))
        .map(|(k, e)| -out.force[k * out.elements + e])
        .fold(0.0_f64, f64::max);
    line(
        &mut ok,
        "    largest tensile road force in any sample [N]",
        tensile,
        0.0,
    );
    let (worst, work) = balance(&tower, &reference)?;
    line(
        &mut ok,
        "    energy balance (of the road's work)",
        worst / work,
        1e-6,
    );
    let peak = (0..reference.len())
        .map(|k| reference.q(k)[0].abs())
        .fold(0.0, f64::max);
    for (method, dt, bound) in [(Method::Rk4, 1e-4, 1e-6), (Method::Newmark, 1e-4, 1e-2)] {
        let o = with_contacts(&tower, method, 10.0, dt)?;
        let got = simulate(&system, &iso as &dyn RoadInput, &o)?;
        let stride = (1e-3 / dt).round() as usize;
        let worst = (0..reference.len())
            .map(|k| (reference.q(k)[0] - got.q(k * stride)[0]).abs())
            .fold(0.0, f64::max);
        line(
            &mut ok,
            &format!(
                "    {} at dt = {dt} s vs dopri5 at rtol 1e-11: y (relative to its peak)",
                method.as_str()
            ),
            worst / peak,
            bound,
        );
    }
    // While every contact holds (a 1 mm bump), unilateral is bilateral to the bit.
    let bump = Obstacle::new(ObstacleShape::HalfSine, 0.001, 0.3, 1.0)?;
    let gentle = MovingRoad::new(points, 1.0, Box::new(bump), Box::new(bump))?;
    let linear = SimulationOptions {
        duration: 3.0,
        method: Method::Dopri5,
        ..SimulationOptions::default()
    };
    let a = simulate(&system, &gentle as &dyn RoadInput, &linear)?;
    let b = simulate(
        &system,
        &gentle as &dyn RoadInput,
        &SimulationOptions {
            contacts: options.contacts.clone(),
            ..linear.clone()
        },
    )?;
    let differ = (0..a.len())
        .flat_map(|k| a.q(k).iter().zip(b.q(k)).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    line(
        &mut ok,
        "    a 1 mm bump at 1 m/s: unilateral - bilateral, every coordinate [m]",
        differ,
        0.0,
    );
    Ok(ok)
}
