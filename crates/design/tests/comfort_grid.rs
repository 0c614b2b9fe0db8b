//! The comfort grid around lightly damped modes (issue 18, found by a fuzz campaign): a
//! payload on undamped mounts has modes of ζ ≈ 3e-5; a uniform log grid of step ζ/2 over the
//! road's band took 400,000 frequencies, and a `check` of 26 speeds 74 s. The grid is now the
//! requested one refined around each peak it does not resolve; its r.m.s. values must stay
//! within 1e-3 of a uniform grid of 900,000 frequencies (the converged answer), with a few
//! thousand frequencies, and a model whose modes the requested grid resolves keeps that grid.

use roverdyn_comfort::{DEFAULT_FREQUENCIES, RandomRoad};
use roverdyn_design::{ComfortRequest, comfort};
use roverdyn_excitation::Iso8608;
use roverdyn_model::{Param, Platform};

fn example(name: &str) -> Platform {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(path).expect("a bundled model")
}

/// The tower model with its mounts all but undamped: tower modes of ζ ≈ 1e-4 to 1e-5 within
/// the band at 20 m/s (0.2 .. 57 Hz).
fn light_tower() -> Platform {
    let platform = example("tower.toml");
    let mounts = platform.params("tower.mount.*.damping").expect("mounts");
    let values: Vec<(Param, f64)> = mounts.into_iter().map(|p| (p, 0.01)).collect();
    platform.with_values(&values).expect("a valid model")
}

fn request(speed: f64) -> ComfortRequest {
    ComfortRequest {
        class: "C".into(),
        speed,
        correlation: 0.0,
        point: None,
        body: None,
        frequencies: DEFAULT_FREQUENCIES,
    }
}

#[test]
fn a_refined_grid_matches_a_dense_one_around_light_modes() {
    let platform = light_tower();
    let refined = comfort(&platform, &request(20.0)).expect("a comfort result");
    let grid = refined.ride.frequency_hz.len();
    assert!(
        grid > DEFAULT_FREQUENCIES && grid < 10_000,
        "the refined grid has {grid} frequencies"
    );
    assert!(refined.ride.frequency_hz.windows(2).all(|w| w[0] < w[1]));
    // The converged answer: a uniform log grid of 900,000 frequencies (a step of 6e-6).
    let mut fine = request(20.0);
    fine.frequencies = 900_000;
    let dense = comfort(&platform, &fine).expect("a comfort result").ride;
    assert!(dense.frequency_hz.len() >= 900_000);
    let mut worst: (f64, String) = (0.0, String::new());
    let mut compare = |name: String, a: &[f64], b: &[f64]| {
        let (x, y) = (refined.ride.rms(a), dense.rms(b));
        let e = (x - y).abs() / y;
        if e > worst.0 {
            worst = (e, format!("{name}: {x} against {y}"));
        }
    };
    for (i, (a, b)) in refined
        .ride
        .coordinates
        .iter()
        .zip(&dense.coordinates)
        .enumerate()
    {
        compare(format!("coordinate {i}"), a, b);
    }
    for (axis, (a, b)) in refined.ride.point.iter().zip(&dense.point).enumerate() {
        compare(format!("point axis {axis}"), a, b);
    }
    for (a, b) in refined.ride.suspensions.iter().zip(&dense.suspensions) {
        compare(format!("travel {}", a.label), &a.travel, &b.travel);
        compare(format!("load {}", a.label), &a.load, &b.load);
    }
    assert!(
        worst.0 < 1e-3,
        "worst r.m.s. {:.1e} relative: {}",
        worst.0,
        worst.1
    );
}

#[test]
fn a_grid_that_resolves_every_mode_is_kept() {
    for name in ["paper.toml", "tower.toml", "payloads.toml"] {
        let platform = example(name);
        let result = comfort(&platform, &request(2.0)).expect("a comfort result");
        let (lo, hi) = RandomRoad {
            iso: Iso8608::class("C", 1).unwrap(),
            speed: 2.0,
        }
        .band_hz();
        let uniform: Vec<f64> = (0..DEFAULT_FREQUENCIES)
            .map(|k| lo * (hi / lo).powf(k as f64 / (DEFAULT_FREQUENCIES - 1) as f64))
            .collect();
        assert_eq!(result.ride.frequency_hz, uniform, "{name}");
    }
}
