//! The random-road spectra against the time domain (`roverdyn_suite::ride`): twelve 600 s ISO
//! 8608 runs of the same road (seeds pooled), weighted by the digital ISO 2631-1 filters, give
//! the spectral route's r.m.s. values within the stated statistical tolerance.

use roverdyn::comfort::Point;
use roverdyn::kinematics::{BodyFrame, Layout};
use roverdyn::prelude::*;
use roverdyn_suite::ride::{TOLERANCE, ride_against_time_domain};

fn assert_agree(rows: &[(&str, f64, f64)]) {
    for (what, time, spectral) in rows {
        let error = (time / spectral - 1.0).abs();
        println!(
            "{what}: time {time:.6e}, spectral {spectral:.6e}, {:.3} %",
            100.0 * error
        );
        assert!(
            error < TOLERANCE,
            "{what}: time domain {time}, spectral {spectral}"
        );
    }
}

#[test]
fn spectral_rms_equals_the_time_domain_on_the_paper_platform() {
    let point = Point {
        frame: BodyFrame::PLATFORM,
        position: [0.3, 0.4, 0.2],
    };
    assert_agree(&ride_against_time_domain(
        &Platform::paper(),
        point,
        2.0,
        0.0,
    ));
}

#[test]
fn spectral_rms_equals_the_time_domain_at_the_tower_with_correlated_tracks() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let platform = Platform::from_toml_file(root.join("examples/tower.toml")).unwrap();
    let layout = Layout::of(&platform);
    let point = Point {
        frame: layout.tower_frame().unwrap(),
        position: platform.tower().unwrap().centre_of_mass(),
    };
    assert_agree(&ride_against_time_domain(&platform, point, 3.0, 0.6));
}
