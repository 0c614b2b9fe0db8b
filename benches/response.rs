//! Criterion benchmarks of the time-response methods and the frequency response on the
//! paper's platform (group `response`): 10 s of free vibration from y0 = 0.02 m with 1 kHz
//! output, a 10 s ISO 8608 class C run at 2 m/s, and the transmissibility at 10,000
//! frequencies. Before timing, each method's largest
//! state error against the exact solution is printed (BENCHMARKS.md). Group `manoeuvre`: 10 s
//! over a 3 cm bump on `examples/paper.toml`, at a constant 2 m/s and braking from 2 to 1 m/s
//! on the bump (`--speed-profile 0:2,0.4:2,0.9:1`), side by side, exact and dopri5.
//! Group `contact`: 10 s on an ISO 8608 class C road at 2 m/s on `examples/tower.toml`
//! (seed 1), dopri5 with bilateral contact and with unilateral contact (every wheel leaves
//! the road some 10–30 times; each event located), side by side.
//! Run: `cargo bench --bench response`.

use criterion::{Criterion, criterion_group, criterion_main};
use roverdyn::excitation::{Iso8608, Manoeuvre, MovingRoad, Obstacle, ObstacleShape, SmoothRoad};
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::frf::{InputPattern, frequency_response, log_frequencies};
use roverdyn::response::{
    Contacts, Drive, Method, Response, SimulationOptions, simulate, simulate_into, state,
};
use std::hint::black_box;

fn response(c: &mut Criterion) {
    let platform = Platform::paper();
    let system = platform.linear_system().expect("valid");
    let road = SmoothRoad { suspensions: 6 };
    let options = |method| SimulationOptions {
        duration: 10.0,
        dt: 1e-3,
        method,
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let exact = simulate(&system, &road, &options(Method::Exact)).expect("exact");
    for method in [Method::Exact, Method::Rk4, Method::Dopri5, Method::Newmark] {
        let r = simulate(&system, &road, &options(method)).expect("runs");
        let q_err = (0..r.len())
            .map(|k| {
                (0..3)
                    .map(|i| (r.q(k)[i] - exact.q(k)[i]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        let x_err = (0..r.len())
            .map(|k| (state(&r, k) - state(&exact, k)).amax())
            .fold(0.0, f64::max);
        eprintln!(
            "response/{}: max |q - q_exact| = {q_err:.2e}, max |x - x_exact| = {x_err:.2e}, {} evaluations",
            method.as_str(),
            r.evaluations
        );
    }
    let mut group = c.benchmark_group("response");
    for method in [Method::Exact, Method::Rk4, Method::Dopri5, Method::Newmark] {
        let o = options(method);
        // The output buffers are reused between runs, as in a parameter sweep: what is timed is
        // the computation, not the page faults of a fresh 1 MB allocation.
        let mut out = Response::default();
        group.bench_function(method.as_str(), |b| {
            b.iter(|| simulate_into(black_box(&system), &road, black_box(&o), &mut out))
        });
    }
    // A 10 s ISO 8608 class C road at 2 m/s: the tracks tabulated by FFT, then the exact
    // method (the CLI's `--road iso8608` path, output formatting aside).
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let iso = Iso8608::class("C", 1).expect("class");
    let iso_options = SimulationOptions {
        initial: Vec::new(),
        ..options(Method::Exact)
    };
    let mut out = Response::default();
    group.bench_function("iso8608_10s", |b| {
        b.iter(|| {
            let (left, right) = iso.spectral_tracks().expect("valid");
            let road = MovingRoad::new(points.clone(), 2.0, Box::new(left), Box::new(right))
                .expect("valid");
            simulate_into(black_box(&system), &road, &iso_options, &mut out)
        })
    });
    let omegas = log_frequencies(0.1, 1000.0, 10_000).expect("range");
    let patterns = vec![InputPattern::Bounce.weights(&platform)];
    group.bench_function("frf_10000", |b| {
        b.iter(|| {
            frequency_response(black_box(&system), &patterns, black_box(&omegas)).expect("damped")
        })
    });
    group.finish();
}

/// A manoeuvre over a bump against the same run at constant speed: what the frame
/// accelerations' two inputs, the path's distance and its knots cost.
fn manoeuvre(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/paper.toml");
    let platform = Platform::from_toml_file(path).expect("the example loads");
    let system = platform.linear_system().expect("valid");
    let layout = Layout::of(&platform);
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let bump = || Box::new(Obstacle::new(ObstacleShape::HalfSine, 0.03, 0.3, 1.5).expect("valid"));
    let braking = Manoeuvre::new(&[(0.0, 2.0), (0.4, 2.0), (0.9, 1.0)], &[]).expect("valid");
    let constant = MovingRoad::new(points.clone(), 2.0, bump(), bump()).expect("valid");
    let along = MovingRoad::along(points, braking.clone(), bump(), bump());
    let drive = Drive {
        manoeuvre: braking,
        loads: roverdyn::lagrange::manoeuvre_loads(&platform, &layout).expect("ground_height"),
    };
    let mut group = c.benchmark_group("manoeuvre");
    for method in [Method::Exact, Method::Dopri5] {
        let options = SimulationOptions {
            duration: 10.0,
            dt: 1e-3,
            method,
            ..SimulationOptions::default()
        };
        let driven = SimulationOptions {
            drive: Some(drive.clone()),
            ..options.clone()
        };
        let mut out = Response::default();
        group.bench_function(format!("bump_10s_constant/{}", method.as_str()), |b| {
            b.iter(|| simulate_into(black_box(&system), &constant, black_box(&options), &mut out))
        });
        group.bench_function(format!("bump_10s_braking/{}", method.as_str()), |b| {
            b.iter(|| simulate_into(black_box(&system), &along, black_box(&driven), &mut out))
        });
    }
    group.finish();
}

fn contact(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tower.toml");
    let bilateral = Platform::from_toml_file(path).expect("the example loads");
    let unilateral = bilateral
        .clone()
        .with_contact(roverdyn::model::Contact::Unilateral);
    let system = bilateral.linear_system().expect("valid");
    let layout = Layout::of(&unilateral);
    let contacts = Contacts::of(&layout, system.static_equilibrium().as_slice()).expect("fits");
    let points: Vec<(f64, f64)> = bilateral
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let (left, right) = Iso8608::class("C", 1)
        .expect("class")
        .spectral_tracks()
        .expect("valid");
    let road = MovingRoad::new(points, 2.0, Box::new(left), Box::new(right)).expect("valid");
    let linear = SimulationOptions {
        duration: 10.0,
        dt: 1e-3,
        method: Method::Dopri5,
        ..SimulationOptions::default()
    };
    let with_contacts = SimulationOptions {
        contacts: Some(contacts),
        ..linear.clone()
    };
    let mut group = c.benchmark_group("contact");
    let mut out = Response::default();
    group.bench_function("iso8608_C_10s/bilateral", |b| {
        b.iter(|| simulate_into(black_box(&system), &road, black_box(&linear), &mut out))
    });
    group.bench_function("iso8608_C_10s/unilateral", |b| {
        b.iter(|| {
            simulate_into(
                black_box(&system),
                &road,
                black_box(&with_contacts),
                &mut out,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, response, manoeuvre, contact);
criterion_main!(benches);
