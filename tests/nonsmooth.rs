//! Right answers on non-smooth roads: obstacles whose ends are kinks in u or jumps in u'
//! (half-sine bumps, ramp curbs) from 1 µm to 1 m long, every method against a fine
//! reference, and the energy account across the kinks.

use roverdyn::excitation::{MovingRoad, Obstacle, ObstacleShape, RoadInput};
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::{Method, Response, SimulationOptions, energy, simulate};

/// The paper platform driving at 2 m/s over a 5 cm obstacle of `length` on both tracks, 1 m
/// ahead of the centre of mass.
fn road(platform: &Platform, shape: ObstacleShape, length: f64) -> MovingRoad {
    let points = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let obstacle = || Box::new(Obstacle::new(shape, 0.05, length, 1.0).unwrap());
    MovingRoad::new(points, 2.0, obstacle(), obstacle()).unwrap()
}

/// A 2 s run at 1 ms output; `tight` sets dopri5's tolerances to rtol 1e-11, atol 1e-14 (the
/// reference), otherwise the defaults.
fn run(system: &LinearSystem, road: &dyn RoadInput, method: Method, tight: bool) -> Response {
    let mut options = SimulationOptions {
        duration: 1.2,
        dt: 1e-3,
        method,
        ..SimulationOptions::default()
    };
    if tight {
        (options.rtol, options.atol) = (1e-11, 1e-14);
    }
    simulate(system, road, &options).unwrap()
}

/// max over samples and coordinates of |a − b|, relative to the largest |b| of that coordinate.
fn deviation(a: &Response, b: &Response) -> f64 {
    assert_eq!(a.len(), b.len());
    (0..a.dof())
        .map(|i| {
            let peak = (0..b.len()).map(|k| b.q(k)[i].abs()).fold(0.0, f64::max);
            let worst = (0..b.len())
                .map(|k| (a.q(k)[i] - b.q(k)[i]).abs())
                .fold(0.0, f64::max);
            worst / peak
        })
        .fold(0.0, f64::max)
}

const LENGTHS: [f64; 7] = [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0];

/// Every method at Δt = 1 ms against dopri5 at tight tolerance over the obstacle of every
/// length, and kinetic + elastic + dissipated − road work = E(0) across the kinks.
fn sweep(shape: ObstacleShape) {
    let platform = Platform::paper();
    let system = platform.linear_system().unwrap();
    let layout = Layout::of(&platform);
    for length in LENGTHS {
        let road = road(&platform, shape, length);
        let reference = run(&system, &road, Method::Dopri5, true);
        for method in [Method::Exact, Method::Rk4, Method::Dopri5, Method::Newmark] {
            let r = run(&system, &road, method, false);
            let d = deviation(&r, &reference);
            // Observed ×2–3: the first-order hold and Newmark err by (ω h)²/12 on a bump
            // crossed in 16 steps, 0.3 %; a ramp is exact for the first-order hold.
            let tolerance = match (method, shape) {
                (Method::Exact, ObstacleShape::Ramp) => 1e-9,
                (Method::Exact | Method::Newmark, _) => 5e-3,
                (Method::Rk4 | Method::Dopri5, _) => 3e-5,
            };
            assert!(d < tolerance, "{shape:?} L = {length} m {method:?}: {d:e}");
            let e = energy(&system, &layout, &r).unwrap();
            let scale = e
                .road_work
                .iter()
                .chain(&e.dissipated)
                .map(|w| w.abs())
                .fold(0.0, f64::max);
            let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
            // Observed at most 7.7e-4 (a 5 ms bump sampled every 1 ms); before the knots the
            // account missed 1–4 % of the road work.
            assert!(
                worst < 2e-3 * scale,
                "energy {shape:?} L = {length} m {method:?}: {:e}",
                worst / scale
            );
        }
        if shape == ObstacleShape::Ramp && length <= 0.1 {
            // The platform settles 5 cm up and overshoots by at most the step response's.
            let peak = (0..reference.len())
                .map(|k| reference.q(k)[0])
                .fold(0.0, f64::max);
            assert!((0.05..0.06).contains(&peak), "L = {length} m: peak {peak}");
        }
    }
}

/// Half-sine bumps: before breakpoints dopri5 stepped over the short ones (an exactly zero
/// response) and the fixed-step methods crossed a bump shorter than Δt in one step.
#[test]
fn every_method_follows_the_reference_over_bumps_of_every_length() {
    sweep(ObstacleShape::HalfSine);
}

/// Ramp curbs make u piecewise linear and u' piecewise constant: with the steps split at the
/// ramp's ends the first-order hold is exact, so the exact method and a tight dopri5 (two
/// independent routes) agree to 1e-9 for every ramp length — the 0.1 mm curb used to peak at
/// 0.36 m instead of 0.059 m (a rate sampled inside the ramp held for a whole step).
#[test]
fn every_method_follows_the_reference_over_curbs_of_every_length() {
    sweep(ObstacleShape::Ramp);
}
