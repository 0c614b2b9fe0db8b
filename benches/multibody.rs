//! Criterion benchmarks of the multi-body model (group `multibody`): the full modal analysis
//! of the tower model (6 DOF) and of the tower on six wheels (12 DOF) by the eigen route
//! (Schur) and the Newton route (damped modes refined from the undamped), one point of the modal
//! map (M rebuilt at new angles plus the analysis), analysis I's 12 × 12 symmetric
//! eigenproblem by our solver and by nalgebra's, and a 10 s slewing run with dopri5 at
//! 1 kHz output (azimuth 0 → 90°, elevation 0 → 30° in 2 s; also with q'' of every sample),
//! and the derivation of the equations of a platform on 1000 suspensions (element by element).
//! Run: `cargo bench --bench multibody` (figures: BENCHMARKS.md).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use roverdyn::excitation::{Slew, SmoothRoad};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::{TurningTower, derive_mass_matrix};
use roverdyn::modal::{ModalAnalysis, ModalOptions, Route};
use roverdyn::prelude::*;
use roverdyn::response::{Method, SimulationOptions, Slewing, simulate_slewing};
use std::hint::black_box;

fn load(name: &str) -> Platform {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(root.join(name)).expect("a valid model")
}

/// The paper's body on `n` suspensions spread along both tracks.
fn many_suspensions(n: usize) -> Platform {
    use roverdyn::model::{Body, Suspension};
    let suspensions = (0..n)
        .map(|i| {
            let x = -0.75 + 1.5 * i as f64 / (n - 1) as f64;
            let z = if i % 2 == 0 { 0.5 } else { -0.3 };
            Suspension::new(i + 1, None, x, z, 300_000.0 / n as f64, 480.0 / n as f64)
                .expect("valid suspension")
        })
        .collect();
    let body = Body::new(144.0, 35.0, 110.0, 0.0).expect("valid body");
    Platform::new(body, suspensions, 9.81).expect("valid platform")
}

fn multibody(c: &mut Criterion) {
    let o = ModalOptions::default();
    let newton = ModalOptions {
        route: Route::Newton,
        ..o
    };
    let tower = load("examples/tower.toml");
    let wheels = load("tests/data/tower_wheels.toml");
    let mut group = c.benchmark_group("multibody");
    for (id, p) in [("tower_6dof", &tower), ("tower_wheels_12dof", &wheels)] {
        let system = p.linear_system().expect("valid");
        group.bench_function(BenchmarkId::new("full_analysis_eigen", id), |b| {
            b.iter(|| ModalAnalysis::of(black_box(&system), &o))
        });
        group.bench_function(BenchmarkId::new("full_analysis_newton", id), |b| {
            b.iter(|| ModalAnalysis::of(black_box(&system), &newton))
        });
    }
    // Analysis I's symmetric eigenproblem alone at 12 × 12 (L⁻¹ K L⁻ᵀ of the wheeled model):
    // our flat Householder + QL solver against nalgebra's SymmetricEigen.
    let system12 = wheels.linear_system().expect("valid");
    let l = system12.mass_cholesky_factor();
    let y = l.solve_lower_triangular(system12.stiffness()).expect("L");
    let reduced = l
        .solve_lower_triangular(&y.transpose())
        .expect("L")
        .transpose();
    let reduced = (&reduced + reduced.transpose()) * 0.5;
    let flat: Vec<f64> = reduced.as_slice().to_vec();
    group.bench_function(BenchmarkId::new("symmetric_eigen_12", "roverdyn"), |b| {
        b.iter(|| roverdyn_linear::symmetric_eigen(black_box(flat.clone()), 12, true))
    });
    group.bench_function(BenchmarkId::new("symmetric_eigen_12", "nalgebra"), |b| {
        b.iter(|| nalgebra::SymmetricEigen::new(black_box(reduced.clone())))
    });
    let layout = Layout::of(&tower);
    let system = tower.linear_system().expect("valid");
    group.bench_function(BenchmarkId::new("map_point", "tower_6dof"), |b| {
        b.iter(|| {
            let at = black_box(&tower)
                .clone()
                .with_tower_angles(0.7, 0.3)
                .expect("finite");
            let s = system
                .with_mass(derive_mass_matrix(&at, &layout))
                .expect("valid");
            ModalAnalysis::of(&s, &newton)
        })
    });
    let turning = TurningTower::new(&tower).expect("a tower");
    let slew = Slew::new(
        (0.0, 90f64.to_radians()),
        (0.0, 30f64.to_radians()),
        0.5,
        2.0,
    )
    .expect("valid slew");
    let slewing = Slewing {
        tower: &turning,
        slew: &slew,
    };
    let options = SimulationOptions {
        duration: 10.0,
        dt: 1e-3,
        method: Method::Dopri5,
        ..SimulationOptions::default()
    };
    let road = SmoothRoad { suspensions: 6 };
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("slew_10s", "dopri5"), |b| {
        b.iter(|| simulate_slewing(black_box(&system), &slewing, &road, &options))
    });
    // The same run with q'' of every sample asked for (computed on first use from the
    // time-varying equations, as the CLI's CSV does).
    group.bench_function(
        BenchmarkId::new("slew_10s", "dopri5_with_accelerations"),
        |b| {
            b.iter(|| {
                let r = simulate_slewing(black_box(&system), &slewing, &road, &options)
                    .expect("a valid run");
                black_box(r.q_ddot(r.len() - 1)[0])
            })
        },
    );
    let many = many_suspensions(1000);
    group.bench_function(BenchmarkId::new("derive", "suspensions_1000"), |b| {
        b.iter(|| {
            roverdyn::lagrange::derive_equations(
                black_box(&many),
                &roverdyn::lagrange::DerivationOptions::default(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, multibody);
criterion_main!(benches);
