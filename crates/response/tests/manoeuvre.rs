//! Driving manoeuvres (docs/conventions.md, "Fundamental motion"): the frame accelerations'
//! loads in every method, the road read along the path, against independent constructions.

use nalgebra::DVector;
use roverdyn_excitation::{
    Manoeuvre, MovingRoad, Obstacle, ObstacleShape, RoadInput, Slew, SmoothRoad,
};
use roverdyn_kinematics::Layout;
use roverdyn_lagrange::{TurningTower, manoeuvre_loads};
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;
use roverdyn_response::*;

/// An example model (with `[body] ground_height`), its layout and its linear system.
fn example(name: &str) -> (Platform, Layout, LinearSystem) {
    let path = format!("{}/../../examples/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let platform = Platform::from_toml_file(path).unwrap();
    let layout = Layout::of(&platform);
    let system = LinearSystem::from_platform(&platform).unwrap();
    (platform, layout, system)
}

fn points(platform: &Platform) -> Vec<(f64, f64)> {
    platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect()
}

/// A half-sine bump 3 cm high and 0.3 m long starting `at` metres ahead of S, on both tracks.
fn bump(at: f64) -> Box<Obstacle> {
    Box::new(Obstacle::new(ObstacleShape::HalfSine, 0.03, 0.3, at).unwrap())
}

fn drive(platform: &Platform, layout: &Layout, manoeuvre: &Manoeuvre) -> Option<Drive> {
    Some(Drive {
        manoeuvre: manoeuvre.clone(),
        loads: manoeuvre_loads(platform, layout).unwrap(),
    })
}

const METHODS: [Method; 4] = [Method::Exact, Method::Rk4, Method::Dopri5, Method::Newmark];

/// A constant speed given as a one-point profile reads the road exactly as the constant-speed
/// road does, in every method: the same run to the last bit; and the steady manoeuvre's loads
/// (a_x = a_z = 0) change no number.
#[test]
fn a_constant_speed_profile_is_todays_constant_speed_run_bit_for_bit() {
    let (platform, layout, system) = example("paper");
    let today = MovingRoad::new(points(&platform), 2.0, bump(0.6), bump(0.6)).unwrap();
    let steady = Manoeuvre::new(&[(0.0, 2.0)], &[]).unwrap();
    let along = MovingRoad::along(points(&platform), steady.clone(), bump(0.6), bump(0.6));
    assert_eq!(today.breakpoints(0.0, 1.0), along.breakpoints(0.0, 1.0));
    for method in METHODS {
        let options = SimulationOptions {
            duration: 1.0,
            dt: 1e-3,
            method,
            ..SimulationOptions::default()
        };
        let a = simulate(&system, &today, &options).unwrap();
        let b = simulate(&system, &along, &options).unwrap();
        assert_eq!(a, b, "{method:?}");
        let loaded = SimulationOptions {
            drive: drive(&platform, &layout, &steady),
            ..options.clone()
        };
        let c = simulate(&system, &along, &loaded).unwrap();
        assert_eq!(a.t, c.t, "{method:?}");
        for k in 0..a.len() {
            assert_eq!(a.q(k), c.q(k), "{method:?} at sample {k}");
            assert_eq!(a.u(k), c.u(k), "{method:?} at sample {k}");
        }
        assert_eq!(c.frame_accelerations(7), Some((0.0, 0.0)));
    }
}

/// Braking at a constant 1/3 m/s² on a smooth road, the platform started at q = K⁻¹ Q_x a_x
/// (the quasi-static answer, nose down: θ < 0) stays there in every method; a steady right
/// turn at K⁻¹ Q_z a_z (the left side down: φ < 0) likewise. Started at rest, it settles there.
#[test]
fn constant_deceleration_and_a_steady_turn_settle_at_k_inverse_q() {
    for name in ["paper", "tower"] {
        let (platform, layout, system) = example(name);
        let loads = manoeuvre_loads(&platform, &layout).unwrap();
        let k = system.stiffness().clone().cholesky().unwrap();
        let cases = [
            (
                Manoeuvre::new(&[(0.0, 10.0), (30.0, 0.0)], &[]).unwrap(),
                k.solve(&loads.per_a_x) * (-1.0 / 3.0),
                1usize,
            ),
            (
                Manoeuvre::new(&[(0.0, 3.0)], &[(0.0, 0.1)]).unwrap(),
                k.solve(&loads.per_a_z) * 0.9,
                2usize,
            ),
        ];
        for (manoeuvre, settled, angle) in cases {
            assert!(settled[angle] < 0.0, "{name}: the sign of the conventions");
            let road = SmoothRoad {
                suspensions: platform.suspensions().len(),
            };
            for method in METHODS {
                let options = SimulationOptions {
                    duration: 5.0,
                    dt: 1e-3,
                    method,
                    rtol: 1e-11,
                    atol: 1e-15,
                    initial: settled.as_slice().to_vec(),
                    drive: drive(&platform, &layout, &manoeuvre),
                    ..SimulationOptions::default()
                };
                let r = simulate(&system, &road, &options).unwrap();
                let worst = (0..r.len())
                    .map(|k| (&DVector::from_column_slice(r.q(k)) - &settled).amax())
                    .fold(0.0, f64::max);
                assert!(
                    worst < 1e-10 * settled.amax(),
                    "{name} {method:?}: {worst:e} off K⁻¹Q"
                );
                let from_rest = SimulationOptions {
                    duration: 30.0,
                    initial: Vec::new(),
                    ..options
                };
                let r = simulate(&system, &road, &from_rest).unwrap();
                let last = DVector::from_column_slice(r.q(r.len() - 1));
                let error = (&last - &settled).amax() / settled.amax();
                assert!(
                    error < 1e-6,
                    "{name} {method:?}: {error:e} from K⁻¹Q after 30 s"
                );
            }
        }
    }
}

/// The tower model braking from 2 m/s at 2 m/s² while it crosses a bump: every method against
/// dopri5 at rtol 1e-11 (exact, rk4 and newmark at their own orders: Δt = 1e-4 s).
#[test]
fn every_method_over_a_bump_while_braking_agrees_with_a_tight_dopri5() {
    let (platform, layout, system) = example("tower");
    let braking = Manoeuvre::new(&[(0.0, 2.0), (0.2, 2.0), (1.2, 0.0)], &[]).unwrap();
    let road = MovingRoad::along(points(&platform), braking.clone(), bump(1.5), bump(1.5));
    // The bump is crossed while braking: the front suspension reaches it at s = 1.5 − x_front.
    let front = points(&platform)
        .iter()
        .map(|p| p.0)
        .fold(f64::MIN, f64::max);
    let reach = braking.time_at(1.5 - front).unwrap();
    assert!(reach > 0.2 && reach < 1.2, "{reach}");
    let run = |method, dt, rtol| {
        let options = SimulationOptions {
            duration: 2.0,
            dt,
            method,
            rtol,
            atol: 1e-15,
            drive: drive(&platform, &layout, &braking),
            ..SimulationOptions::default()
        };
        simulate(&system, &road, &options).unwrap()
    };
    let reference = run(Method::Dopri5, 1e-4, 1e-11);
    let scale = (0..reference.len())
        .flat_map(|k| reference.q(k).to_vec())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    for (method, tolerance) in [
        // Measured: 1.2e-9, 1.5e-11, 2.2e-7 (the first-order hold on the bump), 8.1e-6.
        (Method::Dopri5, 1e-8),
        (Method::Rk4, 1e-9),
        (Method::Exact, 1e-6),
        (Method::Newmark, 5e-5),
    ] {
        let r = run(method, 1e-4, 1e-9);
        let mut worst = 0.0f64;
        for k in 0..r.len() {
            for (a, b) in r.q(k).iter().zip(reference.q(k)) {
                worst = worst.max((a - b).abs());
            }
        }
        let relative = worst / scale;
        eprintln!("{method:?}: {relative:e}");
        assert!(relative < tolerance, "{method:?}: {relative:e} of the peak");
    }
}

/// The energy account closes with the manoeuvre's work: kinetic + elastic + dissipated −
/// road work − manoeuvre work = E(0), braking over a bump (from the samples) and turning while
/// the tower slews (along the steps).
#[test]
fn the_energy_account_includes_the_manoeuvres_work() {
    let (platform, layout, system) = example("tower");
    let braking = Manoeuvre::new(&[(0.0, 2.0), (0.2, 2.0), (1.2, 0.0)], &[]).unwrap();
    let road = MovingRoad::along(points(&platform), braking.clone(), bump(1.5), bump(1.5));
    let options = SimulationOptions {
        duration: 2.0,
        dt: 1e-4,
        method: Method::Dopri5,
        rtol: 1e-11,
        atol: 1e-15,
        drive: drive(&platform, &layout, &braking),
        ..SimulationOptions::default()
    };
    let r = simulate(&system, &road, &options).unwrap();
    let e = energy(&system, &layout, &r).unwrap();
    let last = r.len() - 1;
    let work = e.manoeuvre_work.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    assert!(work > 1e-3, "the braking does work: {work}");
    let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-6 * work, "balance {worst:e} against {work:e}");
    assert!(e.road_work[last].abs() > 0.0);

    // Turning right at 2 m/s on a tightening curve while the tower slews.
    let turning = Manoeuvre::new(&[(0.0, 2.0)], &[(0.0, 0.0), (2.0, 0.2)]).unwrap();
    let tower = TurningTower::new(&platform).unwrap();
    let slew = Slew::new((0.0, 1.5), (0.2, 0.2), 0.3, 0.5).unwrap();
    let slewing = Slewing {
        tower: &tower,
        slew: &slew,
    };
    let road = MovingRoad::along(points(&platform), turning.clone(), bump(1.0), bump(1.0));
    // The balance measures each method's integration of the rates along its steps (Newmark's
    // trapezoid is second order).
    for (method, tolerance) in [
        (Method::Dopri5, 1e-6),
        (Method::Rk4, 1e-6),
        (Method::Newmark, 1e-3),
    ] {
        let options = SimulationOptions {
            duration: 1.5,
            dt: 1e-4,
            method,
            drive: drive(&platform, &layout, &turning),
            ..SimulationOptions::default()
        };
        let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &options).unwrap();
        let e = energy_slewing(&system, &layout, &r, &slewing).unwrap();
        let scale = e
            .manoeuvre_work
            .iter()
            .chain(&e.drive_work)
            .fold(0.0f64, |m, w| m.max(w.abs()));
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        assert!(
            e.manoeuvre_work.iter().any(|w| w.abs() > 1e-4),
            "{method:?}"
        );
        assert!(
            worst < tolerance * scale,
            "{method:?}: balance {worst:e} against {scale:e}"
        );
    }
}

/// A speed that jumps between 2 and 2.5 m/s at every millisecond (a knot at every sample):
/// the energy integrals taken along the steps close the account (dopri5 to 1e-7 of the work,
/// rk4 to its own order), where Simpson's rule on the samples cannot see the motion between
/// them; the same run with the account from the samples (`simulate`) is far off.
#[test]
fn knots_at_every_sample_are_accounted_along_the_steps() {
    let (platform, layout, system) = example("paper");
    let points: Vec<(f64, f64)> = (0..3000)
        .map(|k| (k as f64 * 1e-3, if k % 2 == 1 { 2.5 } else { 2.0 }))
        .collect();
    let jerky = Manoeuvre::new(&points, &[]).unwrap();
    let road = SmoothRoad { suspensions: 6 };
    let balance = |r: &Response| {
        let e = energy(&system, &layout, r).unwrap();
        let work = e.manoeuvre_work.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        worst / work
    };
    for (method, tolerance) in [(Method::Dopri5, 1e-7), (Method::Rk4, 1e-4)] {
        let options = SimulationOptions {
            duration: 3.0,
            dt: 1e-3,
            method,
            rtol: 1e-11,
            atol: 1e-15,
            drive: drive(&platform, &layout, &jerky),
            ..SimulationOptions::default()
        };
        let along = simulate_with_energy(&system, &layout, &road, &options).unwrap();
        assert!(along.has_step_integrals());
        let relative = balance(&along);
        assert!(relative < tolerance, "{method:?}: {relative:e}");
        let sampled = simulate(&system, &road, &options).unwrap();
        assert!(!sampled.has_step_integrals());
        assert!(
            balance(&sampled) > 0.1,
            "{method:?}: the samples alone miss it"
        );
        // The same trajectory either way.
        assert_eq!(along.q(2999), sampled.q(2999));
    }
}

/// The sample at the run's end on a knot of the speed takes the piece before it (there is no
/// piece after it in the run), in every method; a response refused before its first sample
/// reports no inputs rather than underflowing.
#[test]
fn the_last_sample_on_a_knot_takes_the_piece_before() {
    let (platform, layout, system) = example("paper");
    let stop = Manoeuvre::new(&[(0.0, 2.0), (1.0, 0.0)], &[]).unwrap();
    let road = SmoothRoad { suspensions: 6 };
    for method in METHODS {
        let options = SimulationOptions {
            duration: 1.0,
            dt: 1e-3,
            method,
            drive: drive(&platform, &layout, &stop),
            ..SimulationOptions::default()
        };
        let r = simulate(&system, &road, &options).unwrap();
        let (a_x, _) = r.frame_accelerations(r.len() - 1).unwrap();
        assert_eq!(a_x.to_bits(), (-2f64).to_bits(), "{method:?}");
    }
    let refused = SimulationOptions {
        duration: 1.0,
        dt: 1.0,
        method: Method::Rk4,
        drive: drive(&platform, &layout, &stop),
        ..SimulationOptions::default()
    };
    let mut out = Response::default();
    assert!(simulate_into(&system, &road, &refused, &mut out).is_err());
    assert_eq!(out.inputs(), 0);
}

/// The exact method needs loads piecewise linear in time: refused for a change of speed on a
/// curved path, accepted for a straight path or a constant speed on any curvature.
#[test]
fn exact_is_refused_where_its_hold_is_not_exact() {
    let (platform, layout, system) = example("paper");
    let road = SmoothRoad { suspensions: 6 };
    let run = |speed: &[(f64, f64)], curvature: &[(f64, f64)]| {
        let m = Manoeuvre::new(speed, curvature).unwrap();
        let options = SimulationOptions {
            duration: 1.0,
            drive: drive(&platform, &layout, &m),
            ..SimulationOptions::default()
        };
        simulate(&system, &road, &options)
    };
    let refused = run(&[(0.0, 2.0), (1.0, 1.0)], &[(0.0, 0.1)]).unwrap_err();
    assert_eq!(refused, ResponseError::ExactManoeuvre);
    assert!(refused.to_string().contains("`method` = exact"));
    assert!(run(&[(0.0, 2.0), (1.0, 1.0)], &[]).is_ok());
    assert!(run(&[(0.0, 2.0)], &[(0.0, 0.0), (1.0, 0.3)]).is_ok());
}
