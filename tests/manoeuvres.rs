//! `simulate --speed-profile … [--curvature …]` and `[manoeuvre]` through the binary: the
//! contract's columns, a constant profile equal to `--speed`, and bad input refused.

mod cli_support;
use cli_support::*;
use std::path::Path;

const BUMP: [&str; 8] = [
    "--road", "bump", "--height", "0.03", "--length", "0.3", "--start", "1.5",
];

/// A one-point speed profile is the constant speed: every column of `--speed` the same to the
/// last digit, and `s,v,a_x,a_z` appended by name.
#[test]
fn a_constant_profile_prints_the_constant_speed_run_and_the_path_columns() {
    let model = "examples/tower.toml";
    let mut today = vec![
        "simulate",
        model,
        "--duration",
        "1",
        "--energy",
        "--speed",
        "2",
    ];
    today.extend(BUMP);
    let mut profile = vec!["simulate", model, "--duration", "1", "--energy"];
    profile.extend(BUMP);
    profile.extend(["--speed-profile", "0:2"]);
    let (h0, r0) = csv(&today);
    let (h1, r1) = csv(&profile);
    assert_eq!(&h1[..h0.len()], h0.as_slice());
    assert_eq!(&h1[h0.len()..], ["s", "v", "a_x", "a_z", "manoeuvre_work"]);
    assert_eq!(r0.len(), r1.len());
    for (a, b) in r0.iter().zip(&r1) {
        assert_eq!(&b[..a.len()], a.as_slice());
        let t = a[0];
        assert_eq!(&b[a.len()..], [2.0 * t, 2.0, 0.0, 0.0, 0.0]);
    }
}

/// Braking from 2 m/s at 2 m/s² on a smooth road: the path columns follow the profile, the
/// nose dives (θ < 0 while braking), the robot stops at s = 1 + 1 m, and the energy account
/// closes with the manoeuvre's work (dopri5).
#[test]
fn braking_dives_the_nose_and_the_energy_account_closes() {
    let (header, rows) = csv(&[
        "simulate",
        "examples/paper.toml",
        "--duration",
        "3",
        "--method",
        "dopri5",
        "--energy",
        "--rtol",
        "1e-11",
        "--speed-profile",
        "0:2,0.5:2,1.5:0",
    ]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (theta, s, v, a_x) = (col("theta"), col("s"), col("v"), col("a_x"));
    let (balance, work) = (col("energy_balance"), col("manoeuvre_work"));
    let at = |t: f64| &rows[(t * 1000.0).round() as usize];
    assert_eq!(at(0.25)[v].to_bits(), 2f64.to_bits());
    assert_eq!(at(1.0)[a_x].to_bits(), (-2f64).to_bits());
    assert!((at(1.0)[s] - 1.75).abs() < 1e-12);
    assert!((at(3.0)[s] - 2.0).abs() < 1e-12);
    let braking: Vec<f64> = (600..1500).map(|k| rows[k][theta]).collect();
    let mean = braking.iter().sum::<f64>() / braking.len() as f64;
    assert!(mean < 0.0, "nose down while braking: {mean}");
    let scale = rows.iter().map(|r| r[work].abs()).fold(0.0, f64::max);
    let worst = rows.iter().map(|r| r[balance].abs()).fold(0.0, f64::max);
    assert!(
        scale > 0.0 && worst < 1e-6 * scale,
        "{worst:e} of {scale:e}"
    );
}

/// Knots closer than 10 output intervals: the exact method's energy account (from its samples)
/// cannot resolve them, and says so; dopri5 does not need to.
#[test]
fn close_knots_warn_where_the_energy_account_cannot_resolve_them() {
    let profile: Vec<String> = (0..100)
        .map(|k| {
            format!(
                "{}:{}",
                k as f64 * 0.005,
                if k % 2 == 1 { 2.5 } else { 2.0 }
            )
        })
        .collect();
    let profile = profile.join(",");
    // One knot, or a steady profile of many points, does not warn.
    for quiet in ["0:2,0.005:1", "0:2,0.001:2,0.002:2"] {
        let out = roverdyn(&[
            "simulate",
            "examples/paper.toml",
            "--duration",
            "0.1",
            "--energy",
            "--speed-profile",
            quiet,
        ]);
        assert!(
            out.status.success() && out.stderr.is_empty(),
            "{quiet}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for (method, warns) in [("exact", true), ("newmark", true), ("dopri5", false)] {
        let out = roverdyn(&[
            "simulate",
            "examples/paper.toml",
            "--duration",
            "1",
            "--energy",
            "--method",
            method,
            "--speed-profile",
            &profile,
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert_eq!(
            stderr.contains("warning: the manoeuvre's knots come as close as"),
            warns,
            "{method}: {stderr}"
        );
    }
}

/// A scenario file's `[manoeuvre]` is the flags' equal.
#[test]
fn a_scenario_files_manoeuvre_equals_the_flags() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let scenario = dir.join("turning.toml");
    let model = root().join("examples/tower.toml");
    std::fs::write(
        &scenario,
        format!(
            "[simulation]\nmodel = {:?}\nduration = 1.0\nmethod = \"rk4\"\n\n[manoeuvre]\n\
             speed = [[0.0, 2.0], [0.5, 1.0]]\ncurvature = [[0.0, 0.0], [1.0, 0.2]]\n",
            model.display().to_string()
        ),
    )
    .unwrap();
    let from_file = csv(&["simulate", "--scenario", scenario.to_str().unwrap()]);
    let from_flags = csv(&[
        "simulate",
        "examples/tower.toml",
        "--duration",
        "1",
        "--method",
        "rk4",
        "--speed-profile",
        "0:2,0.5:1",
        "--curvature",
        "0:0,1:0.2",
    ]);
    assert_eq!(from_file, from_flags);
    let (header, rows) = from_file;
    let a_z = header.iter().position(|h| h == "a_z").unwrap();
    assert!(
        rows.last().unwrap()[a_z] > 0.0,
        "a right turn pushes towards +z"
    );
}

/// Bad manoeuvres: exit 2, one line naming the flag or key and the value, nothing on stdout.
#[test]
fn bad_manoeuvres_exit_2_naming_the_flag_and_the_value() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let no_height = dir.join("no_ground_height.toml");
    let paper = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let stripped: String = paper
        .lines()
        .filter(|l| !l.starts_with("ground_height"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&no_height, stripped).unwrap();
    let no_height = no_height.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--speed-profile", "0:-1"],
            "--speed-profile: `speed` point 1: the speed must be >= 0 m/s, got -1",
        ),
        (
            vec!["--speed-profile", "0.5:1"],
            "--speed-profile: `speed` point 1: the first point must be at 0, got 0.5",
        ),
        (
            vec!["--speed-profile", "0:1,2:1,2:0"],
            "`speed` point 3: the times must increase, got 2",
        ),
        (
            vec!["--speed-profile", "0:1", "--curvature", "0:0,3:1,1:0"],
            "--curvature: `curvature` point 3: the distances must increase, got 1",
        ),
        (
            vec!["--speed-profile", "0:inf"],
            "--speed-profile must be finite, got inf",
        ),
        (
            vec!["--speed-profile", "0:1;1:2"],
            "--speed-profile: `1;1:2` is not a number",
        ),
        (
            vec!["--curvature", "0:0.1"],
            "--curvature: a curvature needs a speed profile",
        ),
        (
            vec![
                "--speed-profile",
                "0:2",
                "--speed",
                "2",
                "--road",
                "iso8608",
                "--class",
                "C",
            ],
            "--speed: a constant speed cannot be given with a speed profile",
        ),
        (
            vec![
                "--speed-profile",
                "0:2,1:0",
                "--curvature",
                "0:0.1",
                "--method",
                "exact",
            ],
            "`method` = exact needs loads piecewise linear in time",
        ),
        (
            vec![
                "--speed-profile",
                "0:1",
                "--road",
                "harmonic",
                "--amplitude",
                "0.01",
                "--omega",
                "3",
            ],
            "--road harmonic: the harmonic road shakes the platform standing still",
        ),
        (
            vec!["--speed-profile", "0:1e150", "--curvature", "0:1e300"],
            "v² κ must stay finite",
        ),
        (
            vec!["--speed-profile", "0:1e300"],
            "`speed` point 1: the speed must be at most 1e150 m/s",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["simulate", "examples/paper.toml", "--duration", "0.1"];
        args.extend(&extra);
        let out = roverdyn(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{extra:?}");
        assert!(stderr.contains(expected), "{extra:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{extra:?}: {stderr}");
    }
    let long_point = dir.join("long_point.toml");
    std::fs::write(
        &long_point,
        format!(
            "[simulation]\nmodel = {:?}\nduration = 0.1\n[manoeuvre]\nspeed = [[0.0, 2.0], [0.05, 1.0, 99.0]]\n",
            root().join("examples/paper.toml").display().to_string()
        ),
    )
    .unwrap();
    let out = roverdyn(&["simulate", "--scenario", long_point.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("[manoeuvre] speed: point 2: expected two numbers [t, v], got 3"),
        "{stderr}"
    );
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--speed-profile",
        "0:1e150",
        "--duration",
        "1e160",
        "--dt",
        "1e159",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--speed-profile: the distance travelled by t = 1e160 s overflows"),
        "{stderr}"
    );
    let harmonic = dir.join("harmonic_manoeuvre.toml");
    std::fs::write(
        &harmonic,
        format!(
            "[simulation]\nmodel = {:?}\nduration = 0.1\n[excitation]\nroad = \"harmonic\"\namplitude = 0.01\nomega = 3.0\n[manoeuvre]\nspeed = [[0.0, 2.0]]\n",
            root().join("examples/paper.toml").display().to_string()
        ),
    )
    .unwrap();
    let out = roverdyn(&["simulate", "--scenario", harmonic.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("[excitation] road = \"harmonic\": the harmonic road shakes"),
        "{stderr}"
    );
    let out = roverdyn(&["simulate", no_height, "--speed-profile", "0:1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("[body]: a manoeuvre (--speed-profile) needs `ground_height`"),
        "{stderr}"
    );
}
