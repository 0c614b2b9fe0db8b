//! `cargo xtask validate`, section 8: non-smooth roads and the tabulated random road. Every
//! line is a check against a stated bound.

use roverdyn::excitation::{Iso8608, MovingRoad, Obstacle, ObstacleShape, Profile, RoadInput};
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::{Method, Response, SimulationOptions, energy, simulate};

fn check(ok: &mut bool, what: &str, value: f64, bound: f64) {
    let pass = value <= bound;
    *ok &= pass;
    println!(
        "  {what:<78} {value:>10.2e} <= {bound:.0e}  {}",
        if pass { "ok" } else { "FAIL" }
    );
}

/// Largest |a − b| over samples and coordinates, relative to the peak of b per coordinate.
fn deviation(a: &Response, b: &Response) -> f64 {
    (0..b.dof())
        .map(|i| {
            let peak = (0..b.len()).map(|k| b.q(k)[i].abs()).fold(0.0, f64::max);
            (0..b.len())
                .map(|k| (a.q(k)[i] - b.q(k)[i]).abs())
                .fold(0.0, f64::max)
                / peak
        })
        .fold(0.0, f64::max)
}

pub fn run() -> Result<bool, roverdyn::Error> {
    println!(
        "\n8. Non-smooth roads (paper platform at 2 m/s, 1 ms output) and the tabulated ISO 8608 road"
    );
    let mut ok = true;
    let platform = Platform::paper();
    let system = platform.linear_system()?;
    let layout = Layout::of(&platform);
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let road = |shape, length| {
        let o = || Box::new(Obstacle::new(shape, 0.05, length, 1.0).expect("valid"));
        MovingRoad::new(points.clone(), 2.0, o(), o()).expect("valid")
    };
    let run = |road: &dyn RoadInput, method, tight: bool| {
        let mut o = SimulationOptions {
            duration: 2.0,
            dt: 1e-3,
            method,
            ..SimulationOptions::default()
        };
        if tight {
            (o.rtol, o.atol) = (1e-11, 1e-14);
        }
        simulate(&system, road, &o)
    };
    // A 5 cm curb whose ramp is 0.1 mm long: u is piecewise linear, so the exact method with
    // its steps split at the ramp's ends is exact; dopri5 landing on them is a second route.
    let curb = road(ObstacleShape::Ramp, 1e-4);
    let reference = run(&curb, Method::Dopri5, true)?;
    let peak = (0..reference.len())
        .map(|k| reference.q(k)[0])
        .fold(0.0, f64::max);
    println!("  0.1 mm curb: peak bounce y = {peak:.6} m (5 cm step plus overshoot)");
    check(
        &mut ok,
        "0.1 mm curb: exact vs dopri5 (rtol 1e-11), of the peak",
        deviation(&run(&curb, Method::Exact, false)?, &reference),
        1e-9,
    );
    check(
        &mut ok,
        "0.1 mm curb: |peak - 0.055 m| (between the step and 20 % overshoot)",
        (peak - 0.055).abs(),
        5e-3,
    );
    // A 5 cm half-sine bump 5 cm long (25 ms): every method against the tight reference.
    let bump = road(ObstacleShape::HalfSine, 0.05);
    let reference = run(&bump, Method::Dopri5, true)?;
    for (method, bound) in [
        (Method::Exact, 5e-3),
        (Method::Rk4, 3e-5),
        (Method::Dopri5, 3e-5),
        (Method::Newmark, 5e-3),
    ] {
        let r = run(&bump, method, false)?;
        check(
            &mut ok,
            &format!(
                "5 cm bump: {} vs dopri5 (rtol 1e-11), of the peak",
                method.as_str()
            ),
            deviation(&r, &reference),
            bound,
        );
        let e = energy(&system, &layout, &r)?;
        let scale = e.road_work.iter().map(|w| w.abs()).fold(0.0, f64::max);
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        check(
            &mut ok,
            &format!(
                "5 cm bump: {} energy balance, of the road work",
                method.as_str()
            ),
            worst / scale,
            2e-3,
        );
    }
    // The ISO 8608 tracks as the runs use them (FFT table, quintic Hermite) vs the direct sum.
    let iso = Iso8608::class("C", 1)?;
    let (direct, _) = iso.tracks()?;
    let (table, _) = iso.spectral_tracks()?;
    let rms = |weight: &dyn Fn(f64) -> f64| {
        let sum: f64 = direct
            .components
            .iter()
            .map(|&(a, n, _)| (a * weight(n)).powi(2))
            .sum();
        (0.5 * sum).sqrt()
    };
    let (h_rms, slope_rms) = (rms(&|_| 1.0), rms(&|n| std::f64::consts::TAU * n));
    let (mut dh, mut ds): (f64, f64) = (0.0, 0.0);
    for k in 0..5000 {
        let s = 0.0917 * f64::from(k);
        let ((h, slope), (g, gs)) = (direct.height(s), table.height(s));
        dh = dh.max((h - g).abs() / h_rms);
        ds = ds.max((slope - gs).abs() / slope_rms);
    }
    check(
        &mut ok,
        "ISO 8608 class C, 0..458 m: tabulated vs direct h, of its r.m.s.",
        dh,
        1e-6,
    );
    check(
        &mut ok,
        "ISO 8608 class C, 0..458 m: tabulated vs direct h', of its r.m.s.",
        ds,
        6e-5,
    );
    Ok(ok)
}
