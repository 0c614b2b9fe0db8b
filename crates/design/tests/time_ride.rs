//! The time-domain ride with unilateral contact against the frequency domain where the two
//! must agree (no wheel leaves the road: the linear model), and its verdicts where they must
//! differ.

use roverdyn_design::{ComfortRequest, comfort, time_ride};
use roverdyn_model::Platform;

fn example(name: &str) -> Platform {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(path).unwrap()
}

fn frequency_domain(platform: &Platform, class: &str, speed: f64) -> f64 {
    let request = ComfortRequest {
        class: class.into(),
        speed,
        correlation: 0.0,
        point: None,
        body: None,
        frequencies: roverdyn_comfort::DEFAULT_FREQUENCIES,
    };
    comfort(platform, &request).unwrap().weighted_rms()[3]
}

/// A gentle road (class A at 1 m/s): no wheel leaves the road, and the run's weighted r.m.s.
/// is the ensemble's within 5 % (one 10-minute realisation; measured 0.4 % and 0.2 %).
#[test]
fn on_a_gentle_road_the_time_domain_is_the_frequency_domain() {
    for name in ["paper.toml", "tower.toml"] {
        let p = example(name);
        let ride = time_ride(&p, "A", 0.0, 1.0, 600.0).unwrap();
        assert_eq!(
            ride.airborne.to_bits(),
            0.0_f64.to_bits(),
            "{name}: in the air"
        );
        let spectral = frequency_domain(&p, "A", 1.0);
        let ratio = ride.weighted_rms[3] / spectral;
        eprintln!(
            "{name}: time domain {:.4} vs frequency domain {spectral:.4} m/s^2 ({ratio:.3})",
            ride.weighted_rms[3]
        );
        assert!((ratio - 1.0).abs() < 0.05, "{name}: {ratio}");
    }
}

/// Where comfort's lift ratio says a wheel leaves the road (the tower on class C at 2 m/s,
/// suspension 5 at 1.30), the time domain finds it in the air most.
#[test]
fn past_the_linear_range_the_wheels_fly() {
    let p = example("tower.toml");
    let ride = time_ride(&p, "C", 0.0, 2.0, 60.0).unwrap();
    eprintln!("{ride:?}");
    assert!(ride.airborne > 0.1, "{}", ride.airborne);
    let (most, _) = ride
        .per_wheel
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(most, "5");
    assert!(ride.per_wheel.iter().all(|(_, f)| *f <= ride.airborne));
}

#[test]
fn bad_requests_name_the_value() {
    let p = example("paper.toml");
    let err = time_ride(&p, "Z", 0.0, 1.0, 10.0).unwrap_err().to_string();
    assert!(err.starts_with("class:"), "{err}");
    let err = time_ride(&p, "C", 0.0, -1.0, 10.0).unwrap_err().to_string();
    assert!(err.starts_with("speed:"), "{err}");
    let err = time_ride(&p, "C", 0.0, 1.0, 0.0).unwrap_err().to_string();
    assert!(err.starts_with("duration:"), "{err}");
}
