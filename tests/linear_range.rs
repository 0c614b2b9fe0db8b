//! Honest answers past the linear range (issue 21, first part): a ride whose contact load's
//! r.m.s. exceeds a third of the static load (the wheel leaves the road beyond three standard
//! deviations) is said to be outside the linear model's range — a warning naming the
//! suspension and the speed, and `linear_valid: false` beside the ride's numbers — by
//! `comfort`, `check` and `report`; a gentle ride is not.

mod cli_support;
use cli_support::*;
use std::path::Path;

use std::process::Output;

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).expect("a JSON document")
}

/// The library's verdict against the lift ratio it is made from, on both sides of 1/3.
#[test]
fn the_verdict_is_the_lift_ratio_against_a_third() {
    use roverdyn::design::{ComfortRequest, LINEAR_LIFT_RATIO, comfort};
    let tower = roverdyn::model::Platform::from_toml_file(root().join("examples/tower.toml"))
        .expect("the example loads");
    for (class, speed) in [("C", 2.0), ("A", 0.5), ("B", 1.0), ("D", 3.0)] {
        let request = ComfortRequest {
            class: class.into(),
            speed,
            correlation: 0.0,
            point: None,
            body: None,
            frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
        };
        let ride = comfort(&tower, &request).expect("a ride");
        let (ratio, _) = ride.largest_lift_ratio().expect("contacts carry load");
        assert_eq!(
            ride.linear_valid(),
            ratio <= LINEAR_LIFT_RATIO,
            "{class} {speed}"
        );
    }
}

#[test]
fn comfort_says_when_a_wheel_leaves_the_road() {
    let out = roverdyn(&[
        "comfort",
        "examples/tower.toml",
        "--class",
        "C",
        "--speed",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let doc = json(&out);
    assert_eq!(doc["linear_valid"], false);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("warning: suspension 5 at 2 m/s: lift ratio 1.30"),
        "{stderr}"
    );
    // A smooth road at walking pace keeps every wheel down: no warning.
    let out = roverdyn(&[
        "comfort",
        "examples/paper.toml",
        "--class",
        "A",
        "--speed",
        "0.5",
        "--format",
        "json",
    ]);
    assert_eq!(json(&out)["linear_valid"], true);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn check_and_report_say_it_beside_the_ride() {
    let out = roverdyn(&[
        "check",
        "examples/paper.toml",
        "--limits",
        "examples/limits.toml",
        "--format",
        "json",
    ]);
    let doc = json(&out);
    let rides: Vec<&serde_json::Value> = doc["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .filter(|c| c["name"].as_str().is_some_and(|n| n.starts_with("ride ")))
        .collect();
    assert!(!rides.is_empty());
    let lift = rides
        .iter()
        .find(|c| c["name"] == "ride lift_ratio")
        .and_then(|c| c["value"].as_f64())
        .expect("the lift ratio check");
    let valid = lift <= 1.0 / 3.0;
    for ride in &rides {
        assert_eq!(ride["linear_valid"], valid, "{ride}");
    }
    // Only the ride checks carry the key.
    for c in doc["checks"].as_array().expect("checks") {
        let ride = c["name"].as_str().is_some_and(|n| n.starts_with("ride "));
        assert_eq!(c.get("linear_valid").is_some(), ride, "{c}");
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.contains("warning: [ride]: suspension"),
        !valid,
        "{stderr}"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let page = dir.join("linear_range_report.html");
    let out = roverdyn(&[
        "report",
        "examples/tower.toml",
        "--limits",
        "examples/damping.toml",
        "--output",
        page.to_str().expect("a path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&page).expect("the page");
    assert!(html.contains("linear range (lift ratio ≤ 1/3)"));
}
