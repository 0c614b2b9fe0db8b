//! End-to-end tests of the `roverdyn` binary: the paper's example and bad input files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use approx::assert_relative_eq;
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn roverdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_roverdyn"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

#[test]
fn modal_json_reproduces_the_papers_figures() {
    let out = roverdyn(&["modal", "examples/paper.toml", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["dof"], serde_json::json!(["y", "theta", "phi"]));
    let f = |v: &Value| v.as_f64().unwrap();
    let st = doc["static_equilibrium"].as_array().unwrap();
    assert_relative_eq!(f(&st[0]), -0.005_473_058_975_438_06, max_relative = 1e-12);
    let modes = doc["undamped"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    // Ascending: the paper's ω03, ω02, ω01 to their printed 6 decimals.
    for (m, paper) in modes.iter().zip([29.809825, 34.226910, 46.624917]) {
        assert_relative_eq!(f(&m["omega"]), paper, epsilon = 5e-7);
        assert_relative_eq!(
            f(&m["frequency_hz"]),
            f(&m["omega"]) / std::f64::consts::TAU,
            max_relative = 1e-15
        );
        assert_eq!(m["normalization"], "bounce");
        assert_relative_eq!(f(&m["shape"][0]), 1.0);
    }
    assert_relative_eq!(f(&modes[1]["shape"][1]), -0.5221652, epsilon = 5e-8);
    assert_relative_eq!(f(&modes[1]["shape"][2]), 4.4414576, epsilon = 5e-8);
    assert_relative_eq!(f(&modes[2]["shape"][1]), -0.2009206, epsilon = 5e-8);
    let damped = doc["damped"].as_array().unwrap();
    assert_eq!(damped.len(), 3);
    let first = &damped[0];
    assert_relative_eq!(
        f(&first["re"]),
        -0.830_065_591_448_560_4,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        f(&first["im"]),
        29.798_712_328_405_978,
        max_relative = 1e-12
    );
    assert_eq!(first["regime"], "subcritical");
    assert_relative_eq!(
        f(&first["zeta"]),
        -f(&first["re"]) / f(&first["omega_n"]),
        max_relative = 1e-15
    );
    assert_relative_eq!(f(&first["shape_abs"][1]), 5.0356, epsilon = 1e-4);
    assert_relative_eq!(f(&first["shape_arg"][1]), 0.0243, epsilon = 1e-4);
}

#[test]
fn modal_text_shows_the_three_tables() {
    let out = roverdyn(&["modal", "examples/paper.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "Static equilibrium",
        "Analysis I",
        "Analysis II",
        "29.809825",
        "46.624917",
        "-0.2009206",
        "subcritical",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

#[test]
fn symmetric_platform_roll_mode_is_scaled_by_its_largest_component() {
    let out = roverdyn(&["modal", "tests/data/symmetric.toml", "--format", "json"]);
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let norms: Vec<&str> = doc["undamped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["normalization"].as_str().unwrap())
        .collect();
    assert_eq!(norms, ["bounce", "max", "bounce"]);
    let roll = &doc["undamped"][1]["shape"];
    assert_relative_eq!(roll[2].as_f64().unwrap(), 1.0);
    assert!(roll[0].as_f64().unwrap().abs() < 1e-12);
}

#[test]
fn overdamped_platform_lists_all_six_real_eigenvalues() {
    let out = roverdyn(&["modal", "tests/data/overdamped.toml", "--format", "json"]);
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let damped = doc["damped"].as_array().unwrap();
    assert_eq!(damped.len(), 6);
    for d in damped {
        assert_eq!(d["im"].as_f64().unwrap().to_bits(), 0.0_f64.to_bits());
        assert_eq!(d["regime"], "supercritical");
        assert!(d["re"].as_f64().unwrap() < 0.0);
    }
}

const GOOD: &str = "[body]\nmass = 144.0\nroll_inertia = 35.0\npitch_inertia = 110.0\n\n\
[[suspension]]\nx = 0.75\nz = 0.5\nstiffness = 40000.0\ndamping = 80.0\n\n\
[[suspension]]\nx = 0.75\nz = -0.3\nstiffness = 40000.0\ndamping = 80.0\n\n\
[[suspension]]\nx = -0.75\nz = 0.5\nstiffness = 50000.0\ndamping = 80.0\n";

/// Writes `text` to a file under Cargo's per-target temporary directory and runs
/// `roverdyn modal` on it; returns (stderr, stdout) after asserting exit code 2.
fn bad(name: &str, text: &str, extra: &[&str]) -> (String, String) {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let mut args = vec!["modal", p];
    args.extend_from_slice(extra);
    let out = roverdyn(&args);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        String::from_utf8(out.stderr).unwrap(),
        String::from_utf8(out.stdout).unwrap(),
    )
}

#[test]
fn bad_inputs_exit_2_with_one_message_naming_file_and_key() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "negative_stiffness.toml",
            GOOD.replace("stiffness = 50000.0", "stiffness = -5000.0"),
            vec!["suspension 3", "`stiffness` must be > 0, got -5000 N/m"],
        ),
        (
            "nan_damping.toml",
            GOOD.replacen("damping = 80.0", "damping = nan", 1),
            vec!["suspension 1", "`damping` must be finite, got NaN"],
        ),
        (
            "inf_mass.toml",
            GOOD.replace("mass = 144.0", "mass = inf"),
            vec!["body", "`mass` must be finite"],
        ),
        (
            "zero_inertia.toml",
            GOOD.replace("roll_inertia = 35.0", "roll_inertia = 0.0"),
            vec!["`roll_inertia` must be > 0"],
        ),
        (
            "negative_damping.toml",
            GOOD.replacen("damping = 80.0", "damping = -1.0", 1),
            vec!["`damping` must be >= 0"],
        ),
        (
            "unknown_key.toml",
            GOOD.replace("x = 0.75\nz = 0.5", "x = 0.75\nzz = 0.5\nz = 0.5"),
            vec!["line 8, column 1", "unknown field `zz`"],
        ),
        (
            "syntax.toml",
            GOOD.replace("mass = 144.0", "mass = = 144.0"),
            vec!["line 2, column"],
        ),
        (
            "missing_key.toml",
            GOOD.replace("pitch_inertia = 110.0\n", ""),
            vec!["missing field `pitch_inertia`"],
        ),
        (
            "wrong_type.toml",
            GOOD.replace("mass = 144.0", "mass = \"heavy\""),
            vec!["line 2", "invalid type"],
        ),
        (
            "two.toml",
            GOOD.split("\n\n[[suspension]]\nx = -0.75")
                .next()
                .unwrap()
                .to_string(),
            vec!["at least 3 suspensions are needed, got 2"],
        ),
        (
            "collinear.toml",
            GOOD.replace("z = -0.3", "z = 0.5"),
            vec!["suspension points are collinear: roll is unrestrained"],
        ),
        (
            "indefinite_mass.toml",
            GOOD.replace(
                "pitch_inertia = 110.0",
                "pitch_inertia = 110.0\nroll_pitch_product = 70.0",
            ),
            vec!["mass matrix is not positive definite"],
        ),
        (
            "negative_gravity.toml",
            format!("{GOOD}\n[environment]\ngravity = -9.81\n"),
            vec!["environment", "`gravity` must be >= 0"],
        ),
    ];
    for (name, text, needles) in cases {
        let (stderr, stdout) = bad(name, &text, &[]);
        assert!(stdout.is_empty(), "{name}: stdout {stdout:?}");
        assert_eq!(
            stderr.lines().count(),
            1,
            "{name}: one line expected, got {stderr:?}"
        );
        assert!(stderr.starts_with("error: "), "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: file not named in {stderr}");
        for needle in needles {
            assert!(
                stderr.contains(needle),
                "{name}: {needle:?} not in {stderr}"
            );
        }
        assert!(!stderr.contains("panicked") && !stderr.contains("backtrace"));
    }
}

#[test]
fn missing_file_and_bad_flag_exit_2() {
    let out = roverdyn(&["modal", "no/such/model.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("no/such/model.toml: cannot read the model file"),
        "{stderr}"
    );
    let out = roverdyn(&["modal", "examples/paper.toml", "--format", "xml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8(out.stderr).unwrap().contains("xml"));
}
