//! Unilateral contact and travel limits (docs/conventions.md, "Contact and travel limits"):
//! the piecewise-linear system with its events located, against closed forms and against
//! dopri5 at a tight tolerance.

use roverdyn_excitation::{Harmonic, MovingRoad, Obstacle, ObstacleShape, RoadInput, SmoothRoad};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_model::{Body, Contact, Platform, Suspension, TravelLimit};
use roverdyn_response::*;

const MASS: f64 = 100.0;
const K: f64 = 2.5e4;
const C: f64 = 200.0;
const G: f64 = 9.81;

/// A body of 100 kg on four equal suspensions at (±0.5, ±0.4) m: its bounce is a single mass
/// on 4k and 4c (pitch and roll never start).
fn square(contact: Contact, travel: Option<TravelLimit>) -> Platform {
    let body = Body::new(MASS, 8.0, 12.0, 0.0).unwrap();
    let corners = [(0.5, 0.4), (0.5, -0.4), (-0.5, 0.4), (-0.5, -0.4)];
    let suspensions = corners
        .iter()
        .enumerate()
        .map(|(i, &(x, z))| {
            Suspension::new(i + 1, None, x, z, K, C)
                .unwrap()
                .with_travel(travel)
        })
        .collect();
    Platform::new(body, suspensions, G)
        .unwrap()
        .with_contact(contact)
}

/// The options of a run of `platform` with its non-linear elements.
fn options(platform: &Platform, method: Method, duration: f64, dt: f64) -> SimulationOptions {
    let layout = Layout::of(platform);
    let system = LinearSystem::from_platform(platform).unwrap();
    let contacts = Contacts::of(&layout, system.static_equilibrium().as_slice()).unwrap();
    SimulationOptions {
        duration,
        dt,
        method,
        contacts: Some(contacts),
        ..SimulationOptions::default()
    }
}

fn run(platform: &Platform, road: &dyn RoadInput, options: &SimulationOptions) -> Response {
    let system = LinearSystem::from_platform(platform).unwrap();
    simulate(&system, road, options).unwrap()
}

/// The drop's closed form: free fall from `h` above static until the suspensions reach their
/// unloaded length (the static sag s above static), then the damped oscillation of the mass on
/// 4k, 4c from that instant, while the suspensions push. Returns (y, the time of touchdown).
fn drop_closed_form(h: f64, t: f64) -> (f64, f64) {
    let (k, c) = (4.0 * K, 4.0 * C);
    let s = MASS * G / k;
    let t_c = (2.0 * (h - s) / G).sqrt();
    if t <= t_c {
        return (h - 0.5 * G * t * t, t_c);
    }
    let v_c = -G * t_c;
    let omega = (k / MASS).sqrt();
    let zeta = c / (2.0 * (k * MASS).sqrt());
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let tau = t - t_c;
    let b = (v_c + zeta * omega * s) / omega_d;
    let y = (-zeta * omega * tau).exp() * (s * (omega_d * tau).cos() + b * (omega_d * tau).sin());
    (y, t_c)
}

#[test]
fn a_drop_is_free_fall_then_a_damped_oscillation_from_the_touchdown() {
    let platform = square(Contact::Unilateral, None);
    let h = 0.03;
    let mut o = options(&platform, Method::Dopri5, 0.2, 1e-3);
    (o.rtol, o.atol) = (1e-12, 1e-15);
    o.initial = vec![h, 0.0, 0.0];
    let road = SmoothRoad { suspensions: 4 };
    let r = run(&platform, &road, &o);
    let (_, t_c) = drop_closed_form(h, 0.0);
    let omega_d = (4.0 * K / MASS).sqrt();
    // Until the compression phase is past its deepest point and back (the suspensions push
    // throughout: checked on the closed form's force).
    let window = t_c + 0.8 * std::f64::consts::PI / omega_d;
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for k in 0..r.len() {
        let t = r.t[k];
        if t > window {
            break;
        }
        let (y, _) = drop_closed_form(h, t);
        worst = worst.max((r.q(k)[0] - y).abs());
        compared += 1;
        assert!(
            r.q(k)[1].abs() < 1e-12 && r.q(k)[2].abs() < 1e-12,
            "pitch or roll at {t}"
        );
    }
    assert!(compared > 100, "{compared} samples compared");
    eprintln!("drop against its closed form: {worst:.2e} m over {compared} samples");
    assert!(worst < 1e-12, "drop against its closed form: {worst:e} m");
}

#[test]
fn while_every_contact_holds_unilateral_is_bilateral_to_the_bit() {
    // A 1 mm bump at 1 m/s: the paper platform never comes near lifting a wheel.
    let bilateral = Platform::paper();
    let unilateral = Platform::paper().with_contact(Contact::Unilateral);
    let bump = Obstacle::new(ObstacleShape::HalfSine, 0.001, 0.3, 0.5).unwrap();
    let points: Vec<(f64, f64)> = bilateral
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let road = MovingRoad::new(points, 1.0, Box::new(bump), Box::new(bump)).unwrap();
    for method in [Method::Dopri5, Method::Rk4, Method::Newmark] {
        let linear = SimulationOptions {
            duration: 3.0,
            method,
            ..SimulationOptions::default()
        };
        let a = run(&bilateral, &road, &linear);
        let b = run(&unilateral, &road, &options(&unilateral, method, 3.0, 1e-3));
        assert_eq!(a.len(), b.len());
        let mut worst: f64 = 0.0;
        for k in 0..a.len() {
            for (x, y) in a.q(k).iter().zip(b.q(k)) {
                worst = worst.max((x - y).abs());
            }
        }
        eprintln!("{}: unilateral - bilateral {worst:e}", method.as_str());
        assert_eq!(
            worst.to_bits(),
            0.0_f64.to_bits(),
            "{}: {worst:e}",
            method.as_str()
        );
        // And the recorded inputs and q'' too (the samples' columns), to the bit.
        for k in 0..a.len() {
            assert_eq!(a.u(k), b.u(k), "{}", method.as_str());
            assert_eq!(a.q_ddot(k), b.q_ddot(k), "{}", method.as_str());
        }
    }
}

/// Every method against dopri5 at rtol 1e-11 with events, relative to the peak of y.
fn against_reference(
    platform: &Platform,
    road: &dyn RoadInput,
    initial: &[f64],
    duration: f64,
    bounds: [(Method, f64, f64); 2],
) {
    let mut reference = options(platform, Method::Dopri5, duration, 1e-3);
    (reference.rtol, reference.atol) = (1e-11, 1e-14);
    reference.initial = initial.to_vec();
    let want = run(platform, road, &reference);
    let peak = (0..want.len())
        .map(|k| want.q(k)[0].abs())
        .fold(0.0, f64::max);
    for (method, dt, bound) in bounds {
        let mut o = options(platform, method, duration, dt);
        o.initial = initial.to_vec();
        let got = run(platform, road, &o);
        let stride = (1e-3 / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for k in 0..want.len() {
            for (x, y) in want.q(k).iter().zip(got.q(k * stride)) {
                worst = worst.max((x - y).abs());
            }
        }
        let relative = worst / peak;
        eprintln!(
            "{} at {dt} s against dopri5 (rtol 1e-11): {relative:.2e} of the peak",
            method.as_str()
        );
        assert!(
            relative < bound,
            "{} at {dt} s: {relative:e} of the peak",
            method.as_str()
        );
    }
}

#[test]
fn every_method_agrees_with_dopri5_on_a_drop() {
    let platform = square(Contact::Unilateral, None);
    let road = SmoothRoad { suspensions: 4 };
    against_reference(
        &platform,
        &road,
        &[0.03, 0.0, 0.0],
        1.0,
        [(Method::Rk4, 1e-4, 1e-10), (Method::Newmark, 1e-4, 1e-5)],
    );
}

#[test]
fn every_method_agrees_with_dopri5_on_a_harmonic_road_above_the_lift_off_amplitude() {
    // The square's bounce at its natural frequency, 2 cm on every wheel: past the static sag
    // of 9.8 mm, so the wheels leave the road every cycle; stops at ±15 mm too.
    let stops = TravelLimit::new(&roverdyn_model::Part::Environment, 0.015, 0.015, 2e5).unwrap();
    let platform = square(Contact::Unilateral, Some(stops));
    let f = (4.0 * K / MASS).sqrt() / std::f64::consts::TAU;
    let road = Harmonic::uniform(4, 0.02, std::f64::consts::TAU * f, 0.0).unwrap();
    against_reference(
        &platform,
        &road,
        &[0.0; 3],
        2.0,
        [(Method::Rk4, 1e-4, 1e-9), (Method::Newmark, 1e-4, 5e-5)],
    );
}

#[test]
fn the_exact_method_is_refused_with_contact() {
    let platform = square(Contact::Unilateral, None);
    let system = LinearSystem::from_platform(&platform).unwrap();
    let o = options(&platform, Method::Exact, 1.0, 1e-3);
    let err = simulate(&system, &SmoothRoad { suspensions: 4 }, &o).unwrap_err();
    assert_eq!(err, ResponseError::ExactContact);
    assert!(err.to_string().contains("`method` = exact"), "{err}");
}

/// Over a range of harmonic roads past lift-off (with stops): no sample shows a tensile road
/// force, the wheels do leave the road, and the samples' q'' (from the clipped forces at each
/// sample's state) is the trajectory's own — the central difference of q' — away from the
/// events: a step across a lift-off would have pulled the body down with a tensile force the
/// samples do not show.
#[test]
fn no_tensile_road_force_and_the_trajectory_obeys_the_clipped_forces() {
    let stops = TravelLimit::new(&roverdyn_model::Part::Environment, 0.012, 0.02, 5e5).unwrap();
    let platform = square(Contact::Unilateral, Some(stops));
    let layout = Layout::of(&platform);
    let system = LinearSystem::from_platform(&platform).unwrap();
    let q_st = system.static_equilibrium();
    let dt = 1e-4;
    for (amplitude, hz) in [(0.012, 3.0), (0.02, 5.03), (0.03, 8.0), (0.05, 2.0)] {
        let road = Harmonic::uniform(4, amplitude, std::f64::consts::TAU * hz, 0.3).unwrap();
        let mut o = options(&platform, Method::Dopri5, 1.0, dt);
        (o.rtol, o.atol) = (1e-10, 1e-13);
        let r = run(&platform, &road, &o);
        let out = element_outputs(&layout, &r, Some(q_st.as_slice())).unwrap();
        let contacts = out.contact_elements.len();
        assert_eq!(contacts, 4);
        let airborne = out.contact.iter().filter(|c| !**c).count();
        assert!(
            airborne > 0,
            "{amplitude} m at {hz} Hz: never left the road"
        );
        for k in 0..r.len() {
            for &e in &out.contact_elements {
                let force = out.force[k * out.elements + e];
                assert!(
                    force >= 0.0,
                    "{amplitude} m at {hz} Hz: tensile road force {force} N at {}",
                    r.t[k]
                );
            }
        }
        let mut worst: f64 = 0.0;
        let scale = (0..r.len())
            .map(|k| r.q_ddot(k)[0].abs())
            .fold(0.0, f64::max);
        for k in 1..r.len() - 1 {
            let flags = |k: usize| &out.contact[k * contacts..(k + 1) * contacts];
            if flags(k - 1) != flags(k + 1) {
                continue;
            }
            let difference = (r.q_dot(k + 1)[0] - r.q_dot(k - 1)[0]) / (2.0 * dt);
            worst = worst.max((difference - r.q_ddot(k)[0]).abs());
        }
        eprintln!(
            "{amplitude} m at {hz} Hz: {airborne} airborne contact samples, q'' against the trajectory {:.2e} of its peak",
            worst / scale
        );
        assert!(
            worst < 1e-2 * scale,
            "{amplitude} m at {hz} Hz: q'' off the trajectory by {worst} m/s^2"
        );
    }
}

/// The energy account through contacts and stops, its integrals along the steps: on a
/// harmonic road past lift-off with stops, kinetic + elastic (with the weight lifted) +
/// dissipated (the dampers, and the springs' energy lost while clipped) − road work stays
/// within 1e-6 of the road work (dopri5, rk4; measured 2.8e-9, 4.4e-11), 1e-5 (newmark at
/// 0.1 ms, second order; measured 2.5e-6).
#[test]
fn the_energy_account_closes_through_contacts_and_stops() {
    let stops = TravelLimit::new(&roverdyn_model::Part::Environment, 0.012, 0.02, 5e5).unwrap();
    let platform = square(Contact::Unilateral, Some(stops));
    let layout = Layout::of(&platform);
    let system = LinearSystem::from_platform(&platform).unwrap();
    let road = Harmonic::uniform(4, 0.02, std::f64::consts::TAU * 5.03, 0.3).unwrap();
    for (method, dt, bound) in [
        (Method::Dopri5, 1e-3, 1e-6),
        (Method::Rk4, 1e-4, 1e-6),
        (Method::Newmark, 1e-4, 1e-5),
    ] {
        let o = options(&platform, method, 2.0, dt);
        let r = simulate_with_energy(&system, &layout, &road, &o).unwrap();
        let e = energy(&system, &layout, &r).unwrap();
        let work = e.road_work.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        eprintln!(
            "{}: balance {:.2e} of the road work {work:.1} J",
            method.as_str(),
            worst / work
        );
        assert!(work > 1.0, "{work} J");
        assert!(
            worst < bound * work,
            "{}: {:.2e} of the road work",
            method.as_str(),
            worst / work
        );
    }
    // A run without its integrals along the steps has no account with contacts.
    let o = options(&platform, Method::Dopri5, 0.5, 1e-3);
    let r = simulate(&system, &road, &o).unwrap();
    assert_eq!(
        energy(&system, &layout, &r).unwrap_err(),
        ResponseError::NoStepIntegrals
    );
}

/// The tower slewing 180° in 0.3 s while the platform, dropped from 4 cm with every wheel
/// unilateral, lands (the slewing system with the contacts' forces, M(t)⁻¹ at every
/// evaluation): the energy account with the drives' work closes (dopri5, rk4; newmark to its
/// second order), the methods agree, and while every contact holds (a gentle slew at rest)
/// the run is the bilateral slewing run to the bit.
#[test]
fn contacts_while_the_tower_slews() {
    use roverdyn_excitation::Slew;
    use roverdyn_lagrange::TurningTower;
    let path = format!("{}/../../examples/tower.toml", env!("CARGO_MANIFEST_DIR"));
    let tower = Platform::from_toml_file(path).unwrap();
    let unilateral = tower.clone().with_contact(Contact::Unilateral);
    let system = LinearSystem::from_platform(&tower).unwrap();
    let layout = Layout::of(&unilateral);
    let turning = TurningTower::new(&tower).unwrap();
    let road = SmoothRoad { suspensions: 6 };
    let fast = Slew::new((0.0, std::f64::consts::PI), (0.0, 0.0), 0.05, 0.3).unwrap();
    let slewing = Slewing {
        tower: &turning,
        slew: &fast,
    };
    let mut runs = Vec::new();
    for method in [Method::Dopri5, Method::Rk4] {
        let mut o = options(&unilateral, method, 1.0, 1e-4);
        // The tower's base moves with the platform.
        o.initial = vec![0.04, 0.0, 0.0, 0.04, 0.0, 0.0];
        let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &o).unwrap();
        let e = energy_slewing(&system, &layout, &r, &slewing).unwrap();
        let scale = e.kinetic[0] + e.elastic[0];
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        let out = element_outputs(&layout, &r, None).unwrap();
        assert!(
            out.contact.iter().any(|c| !c),
            "the wheels start in the air"
        );
        eprintln!(
            "slewing with contacts, {}: balance {:.2e} of E(0) {scale:.1} J",
            method.as_str(),
            worst / scale
        );
        assert!(
            worst < 1e-6 * scale,
            "{}: {:.2e}",
            method.as_str(),
            worst / scale
        );
        runs.push(r);
    }
    let peak = (0..runs[0].len())
        .map(|k| runs[0].q(k)[0].abs())
        .fold(0.0, f64::max);
    let differ = (0..runs[0].len())
        .flat_map(|k| {
            runs[0]
                .q(k)
                .iter()
                .zip(runs[1].q(k))
                .map(|(a, b)| (a - b).abs())
        })
        .fold(0.0, f64::max);
    eprintln!(
        "slewing with contacts: rk4 vs dopri5 {:.2e} of the peak",
        differ / peak
    );
    assert!(differ < 1e-6 * peak, "{:.2e}", differ / peak);
    // A gentle slew on a smooth road: every contact holds.
    let gentle = Slew::new((0.0, 0.3), (0.0, 0.0), 0.1, 2.0).unwrap();
    let slewing = Slewing {
        tower: &turning,
        slew: &gentle,
    };
    for method in [Method::Dopri5, Method::Rk4] {
        let linear = SimulationOptions {
            duration: 3.0,
            method,
            ..SimulationOptions::default()
        };
        let a = simulate_slewing(&system, &slewing, &road, &linear).unwrap();
        let b = simulate_slewing(
            &system,
            &slewing,
            &road,
            &options(&unilateral, method, 3.0, 1e-3),
        )
        .unwrap();
        for k in 0..a.len() {
            assert_eq!(a.q(k), b.q(k), "{}", method.as_str());
            assert_eq!(a.q_ddot(k), b.q_ddot(k), "{}", method.as_str());
        }
    }
    // Newmark too: bilateral to the bit while every contact holds, and through the fast
    // slew's landing its energy within its second order.
    let linear = SimulationOptions {
        duration: 3.0,
        method: Method::Newmark,
        ..SimulationOptions::default()
    };
    let a = simulate_slewing(&system, &slewing, &road, &linear).unwrap();
    let b = simulate_slewing(
        &system,
        &slewing,
        &road,
        &options(&unilateral, Method::Newmark, 3.0, 1e-3),
    )
    .unwrap();
    for k in 0..a.len() {
        assert_eq!(a.q(k), b.q(k), "newmark");
    }
    let slewing = Slewing {
        tower: &turning,
        slew: &fast,
    };
    let mut o = options(&unilateral, Method::Newmark, 1.0, 1e-4);
    o.initial = vec![0.04, 0.0, 0.0, 0.04, 0.0, 0.0];
    let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &o).unwrap();
    let e = energy_slewing(&system, &layout, &r, &slewing).unwrap();
    let scale = e.kinetic[0] + e.elastic[0];
    let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
    let differ = (0..runs[0].len())
        .map(|k| (runs[0].q(k)[0] - r.q(k)[0]).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "slewing with contacts, newmark: balance {:.2e} of E(0), y against dopri5 {:.2e} of the peak",
        worst / scale,
        differ / peak
    );
    // (Measured 2.7e-6 and 8.5e-6.)
    assert!(worst < 1e-5 * scale, "newmark: {:.2e}", worst / scale);
    assert!(differ < 1e-4 * peak, "newmark: {:.2e}", differ / peak);
}

/// Braking over a bump with every wheel unilateral (the frame accelerations as two more
/// inputs of the contact system): the account with the manoeuvre's and the road's work
/// closes (dopri5, rk4; newmark to its second order) and the methods agree.
#[test]
fn contacts_under_a_manoeuvre() {
    use roverdyn_excitation::Manoeuvre;
    use roverdyn_lagrange::manoeuvre_loads;
    let path = format!("{}/../../examples/tower.toml", env!("CARGO_MANIFEST_DIR"));
    let tower = Platform::from_toml_file(path)
        .unwrap()
        .with_contact(Contact::Unilateral);
    let system = LinearSystem::from_platform(&tower).unwrap();
    let layout = Layout::of(&tower);
    let points: Vec<(f64, f64)> = tower.suspensions().iter().map(|s| (s.x(), s.z())).collect();
    let braking = Manoeuvre::new(&[(0.0, 2.0), (0.5, 2.0), (1.5, 0.0)], &[]).unwrap();
    let bump = Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.3, 1.2).unwrap();
    let road = MovingRoad::along(points, braking.clone(), Box::new(bump), Box::new(bump));
    let drive = Drive {
        manoeuvre: braking,
        loads: manoeuvre_loads(&tower, &layout).unwrap(),
    };
    let mut runs = Vec::new();
    for (method, bound) in [
        (Method::Dopri5, 1e-6),
        (Method::Rk4, 1e-6),
        (Method::Newmark, 1e-5),
    ] {
        let mut o = options(&tower, method, 3.0, 1e-4);
        o.drive = Some(drive.clone());
        let r = simulate_with_energy(&system, &layout, &road, &o).unwrap();
        let e = energy(&system, &layout, &r).unwrap();
        let out = element_outputs(&layout, &r, None).unwrap();
        assert!(
            out.contact.iter().any(|c| !c),
            "{}: a wheel leaves the road",
            method.as_str()
        );
        let work = (0..r.len())
            .map(|k| e.road_work[k].abs().max(e.manoeuvre_work[k].abs()))
            .fold(0.0, f64::max);
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        eprintln!(
            "braking with contacts, {}: balance {:.2e} of {work:.1} J",
            method.as_str(),
            worst / work
        );
        assert!(
            worst < bound * work,
            "{}: {:.2e}",
            method.as_str(),
            worst / work
        );
        runs.push(r);
    }
    let peak = (0..runs[0].len())
        .map(|k| runs[0].q(k)[0].abs())
        .fold(0.0, f64::max);
    for (r, bound) in runs[1..].iter().zip([1e-6, 1e-3]) {
        let differ = (0..r.len())
            .map(|k| (runs[0].q(k)[0] - r.q(k)[0]).abs())
            .fold(0.0, f64::max);
        assert!(differ < bound * peak, "{:.2e}", differ / peak);
    }
}
