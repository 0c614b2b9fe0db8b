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

/// A value with control characters (an escape sequence, a bell, a line break) is quoted in the
/// message with their escapes: printed raw it would recolour the terminal, ring it, or split
/// the one-line message.
#[test]
fn messages_escape_the_control_characters_they_quote() {
    let out = roverdyn(&[
        "map",
        "examples/tower.toml",
        "--azimuth",
        "0:1\u{1b}[31mX\n:1",
        "--elevation",
        "0:0:1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(r"1\u{1b}[31mX"),
        "the value is quoted with its escapes: {stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!stderr.trim_end().chars().any(char::is_control), "{stderr}");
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
            vec!["line 2", "body.mass: invalid type"],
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
            "tiny_mass.toml",
            GOOD.replace("mass = 144.0", "mass = 1e-300"),
            vec![
                "eigenvalue omega^2",
                "the mass matrix is too badly scaled for double precision",
                "1e-300 to 1.1e2",
            ],
        ),
        (
            "tiny_negative_mass.toml",
            GOOD.replace("mass = 144.0", "mass = -1e-300"),
            vec!["body: `mass` must be > 0, got -1e-300 kg"],
        ),
        (
            "huge_negative_stiffness.toml",
            GOOD.replacen("stiffness = 40000.0", "stiffness = -3.5e200", 1),
            vec!["`stiffness` must be > 0, got -3.5e200 N/m"],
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

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn simulate_writes_the_contract_csv_equal_to_the_library_response() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("free.csv");
    let o = out.to_str().unwrap();
    let run = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--initial",
        "y=0.02",
        "--duration",
        "10",
        "--dt",
        "0.001",
        "--output",
        o,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header[..7],
        ["t", "y", "theta", "phi", "y_dot", "theta_dot", "phi_dot"]
    );
    assert_eq!(rows.len(), 10_001);
    assert_relative_eq!(rows[10_000][0], 10.0, epsilon = 1e-12);
    // The CLI prints shortest round-trip numbers: the library's response, bit for bit.
    use roverdyn::prelude::*;
    use roverdyn::response::{SimulationOptions, simulate};
    let system = Platform::paper().linear_system().unwrap();
    let options = SimulationOptions {
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let r = simulate(
        &system,
        &roverdyn::excitation::SmoothRoad { suspensions: 6 },
        &options,
    )
    .unwrap();
    for k in [0, 1, 777, 10_000] {
        for i in 0..3 {
            assert_eq!(rows[k][1 + i].to_bits(), r.q(k)[i].to_bits());
            assert_eq!(rows[k][4 + i].to_bits(), r.q_dot(k)[i].to_bits());
        }
    }
}

#[test]
fn simulate_scenario_with_per_suspension_harmonics_and_energy_columns() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenario");
    std::fs::create_dir_all(&dir).unwrap();
    let model = root().join("examples/paper.toml");
    let scenario = dir.join("run.toml");
    std::fs::write(
        &scenario,
        format!(
            "[simulation]\nmodel = {:?}\nduration = 1.0\ndt = 0.002\nmethod = \"newmark\"\noutput = \"run.csv\"\nplot = \"run.svg\"\nenergy = true\n\n[excitation]\nroad = \"harmonic\"\namplitude = [0.02, 0.0, 0.02, 0.0, 0.02, 0.0]\nomega = 30.0\nphase = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0]\n",
            model.to_str().unwrap()
        ),
    )
    .unwrap();
    let run = roverdyn(&["simulate", "--scenario", scenario.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (header, rows) = read_csv(&dir.join("run.csv"));
    assert_eq!(rows.len(), 501);
    assert_eq!(header.last().unwrap(), "energy_balance");
    assert!(header.contains(&"force_6".to_string()));
    let svg = std::fs::read_to_string(dir.join("run.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("θ [rad]") && svg.contains("t [s]"));
    // The title names the case, not a path; the road input is drawn, identical inputs once.
    assert!(svg.contains("paper.toml — harmonic road input, A = each 0.02, 0, 0.02"));
    assert!(!svg.contains(model.to_str().unwrap()));
    assert!(svg.contains("road input under each suspension"));
    assert!(
        svg.contains("— 2, 4, 6"),
        "the three silent inputs share one curve"
    );
    assert!(svg.contains(
        "from rest at static equilibrium; relative to static equilibrium; method newmark"
    ));
    // The same figure as PNG, chosen by the extension.
    let png = dir.join("run.png");
    let run = roverdyn(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (width, height, inked) = decode_png(&png);
    assert_eq!((width, height), svg_size(&svg), "PNG and SVG have one size");
    assert!(inked > 0.2, "the PNG is not blank ({inked})");
}

/// Width, height and the fraction of pixels unlike the background (the top-left pixel) of a
/// PNG file, decoded by the `png` crate.
fn decode_png(path: &Path) -> (u32, u32, f64) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let pixels = &pixels[..info.buffer_size()];
    let channels = info.color_type.samples();
    let background = &pixels[..channels];
    let unlike = pixels.chunks(channels).filter(|p| *p != background).count();
    (
        info.width,
        info.height,
        unlike as f64 / (pixels.len() / channels) as f64,
    )
}

/// The width and height an SVG document declares.
fn svg_size(svg: &str) -> (u32, u32) {
    let number = |key: &str| -> u32 {
        let start = svg.find(key).unwrap() + key.len();
        let end = start + svg[start..].find('"').unwrap();
        svg[start..end].parse::<f64>().unwrap().ceil() as u32
    };
    (number("width=\""), number("height=\""))
}

#[test]
fn modal_plot_draws_every_mode() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    for (model, modes) in [("examples/paper.toml", 3), ("examples/tower.toml", 6)] {
        let svg_path = dir.join(format!("modes-{modes}.svg"));
        let png_path = dir.join(format!("modes-{modes}.png"));
        for path in [&svg_path, &png_path] {
            let out = roverdyn(&[
                "modal",
                model,
                "--format",
                "json",
                "--plot",
                path.to_str().unwrap(),
            ]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            // stdout stays one JSON document.
            let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(doc["undamped"].as_array().unwrap().len(), modes);
        }
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        for j in 1..=modes {
            assert!(svg.contains(&format!("mode {j}: ω = ")), "mode {j} drawn");
        }
        assert_eq!(svg.matches("side: x forward").count(), modes);
        let name = Path::new(model).file_name().unwrap().to_str().unwrap();
        assert!(
            svg.contains(&format!("{name} — undamped mode shapes")),
            "title names the case"
        );
        let (width, height, inked) = decode_png(&png_path);
        assert_eq!((width, height), svg_size(&svg));
        assert!(inked > 0.2, "{inked}");
    }
    // The paper's first mode (ascending) is ω03 = 29.8098 rad/s.
    let svg = std::fs::read_to_string(dir.join("modes-3.svg")).unwrap();
    assert!(svg.contains("mode 1: ω = 29.8098 rad/s (paper ω03)"));
    let out = roverdyn(&["modal", "examples/paper.toml", "--plot", "modes.pdf"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

#[test]
fn simulate_moving_roads_run() {
    let profile = Path::new(env!("CARGO_TARGET_TMPDIR")).join("road.csv");
    std::fs::write(
        &profile,
        "distance,left,right\n-2,0,0\n5,0.01,0.0\n20,0,0.02\n",
    )
    .unwrap();
    for args in [
        vec![
            "--road", "bump", "--height", "0.05", "--length", "0.3", "--speed", "2", "--track",
            "left",
        ],
        vec![
            "--road", "curb", "--height", "-0.04", "--length", "0.1", "--speed", "1.5", "--start",
            "0.5",
        ],
        vec![
            "--road", "iso8608", "--class", "C", "--speed", "3", "--seed", "42",
        ],
        vec![
            "--road",
            "profile",
            "--profile",
            profile.to_str().unwrap(),
            "--speed",
            "2",
        ],
    ] {
        let mut all = vec![
            "simulate",
            "examples/paper.toml",
            "--duration",
            "2",
            "--dt",
            "0.005",
        ];
        all.extend(args.iter().copied());
        let out = roverdyn(&all);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(text.lines().count(), 402, "{args:?}");
        let moved = text.lines().skip(1).any(|l| {
            l.split(',')
                .nth(1)
                .is_some_and(|y| y.parse::<f64>().unwrap().abs() > 1e-5)
        });
        assert!(moved, "{args:?}: the road should move the platform");
    }
}

#[test]
fn simulate_bad_inputs_exit_2() {
    let profile = Path::new(env!("CARGO_TARGET_TMPDIR")).join("short_road.csv");
    std::fs::write(&profile, "distance,left,right\n0,0,0\n1,0.01,0.0\n").unwrap();
    let bad_profile = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_road.csv");
    std::fs::write(&bad_profile, "distance,left,right\n0,0,0\n1,nan,0.0\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--dt", "0"], "`dt` must be finite and > 0, got 0"),
        (
            vec!["--duration", "-1"],
            "`duration` must be finite and > 0, got -1",
        ),
        (
            vec!["--initial", "z=1"],
            "--initial: unknown coordinate `z`",
        ),
        (
            vec!["--initial", "y=abc"],
            "--initial: `abc` is not a number",
        ),
        (
            vec!["--road", "harmonic", "--amplitude", "0.02"],
            "--road harmonic needs --omega",
        ),
        (
            vec!["--road", "bump", "--amplitude", "0.02"],
            "--amplitude does not apply to --road bump",
        ),
        (
            vec![
                "--road", "bump", "--height", "0.1", "--length", "0", "--speed", "1",
            ],
            "`length` must be finite and > 0 m",
        ),
        (
            vec!["--road", "iso8608", "--class", "J", "--speed", "1"],
            "`class` must be one of A",
        ),
        (
            vec!["--method", "rk4", "--dt", "0.1"],
            "exceeds the stability limit",
        ),
        (
            vec!["--plot", "x.pdf"],
            "unknown plot format \"pdf\", use .svg or .png",
        ),
        (
            vec![
                "--road",
                "profile",
                "--profile",
                profile.to_str().unwrap(),
                "--speed",
                "2",
            ],
            "the road profile covers 0 m to 1 m",
        ),
        (
            vec![
                "--road",
                "profile",
                "--profile",
                bad_profile.to_str().unwrap(),
                "--speed",
                "2",
            ],
            "line 3: `left` must be finite",
        ),
        (
            vec!["--method", "dopri5", "--rtol", "0"],
            "`rtol` must be finite and > 0",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["simulate", "examples/paper.toml", "--duration", "0.5"];
        all.extend(args.iter().copied());
        let out = roverdyn(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: {needle:?} not in {stderr}"
        );
    }
    let scenario = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_scenario.toml");
    std::fs::write(
        &scenario,
        "[simulation]\nmodel = \"x.toml\"\ndurtion = 1.0\n",
    )
    .unwrap();
    let out = roverdyn(&["simulate", "--scenario", scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("bad_scenario.toml: line 3") && stderr.contains("unknown field `durtion`"),
        "{stderr}"
    );
}

#[test]
fn frf_csv_peaks_at_the_natural_frequencies() {
    let out = roverdyn(&[
        "frf",
        "examples/paper.toml",
        "--from",
        "20",
        "--to",
        "60",
        "--points",
        "4001",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..4],
        ["omega", "frequency_hz", "bounce_y_mag", "bounce_y_phase"]
    );
    assert_eq!(header.len(), 2 + 4 * 3 * 2);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4001);
    // Pitch response to the pitch pattern peaks at the lowest mode (ω03 = 29.81, pitch-dominated).
    let col = header.iter().position(|h| *h == "pitch_theta_mag").unwrap();
    let peak = rows
        .iter()
        .max_by(|a, b| a[col].total_cmp(&b[col]))
        .unwrap();
    assert!((peak[0] - 29.8).abs() < 0.2, "peak at {}", peak[0]);
    let out = roverdyn(&["frf", "examples/paper.toml", "--from", "10", "--to", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8(out.stderr)
            .unwrap()
            .contains("0 < from < to")
    );
}

/// The tower example with one line replaced.
fn tower_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("examples/tower.toml")).unwrap();
    assert!(text.contains(from), "{from:?} not in examples/tower.toml");
    text.replacen(from, to, 1)
}

#[test]
fn modal_of_the_tower_names_every_coordinate() {
    let out = roverdyn(&["modal", "examples/tower.toml", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        doc["dof"],
        serde_json::json!(["y", "theta", "phi", "y_w", "theta_w", "phi_w"])
    );
    assert_eq!(doc["static_equilibrium"].as_array().unwrap().len(), 6);
    let modes = doc["undamped"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    assert!(
        modes
            .iter()
            .all(|m| m["shape"].as_array().unwrap().len() == 6)
    );
    // Flags override the file's angles; a quarter turn changes the frequencies.
    let turned = roverdyn(&[
        "modal",
        "examples/tower.toml",
        "--azimuth",
        "90",
        "--format",
        "json",
    ]);
    let turned: Value = serde_json::from_slice(&turned.stdout).unwrap();
    let w = |d: &Value, j: usize| d["undamped"][j]["omega"].as_f64().unwrap();
    assert!((0..6).any(|j| (w(&doc, j) - w(&turned, j)).abs() > 1e-6 * w(&doc, j)));
    let text = roverdyn(&["modal", "tests/data/tower_wheels.toml"]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("(12 DOF, 6 suspensions"), "{text}");
    assert!(
        text.contains("wheel_6") && text.contains("mu_theta_w"),
        "{text}"
    );
    let bare = roverdyn(&["modal", "examples/paper.toml", "--azimuth", "10"]);
    assert_eq!(bare.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bare.stderr).contains("need a [tower] table"));
}

#[test]
fn bad_tower_and_wheel_values_exit_2_naming_the_key() {
    let wheel_good = GOOD.replacen(
        "damping = 80.0",
        "damping = 80.0\nunsprung_mass = 6.0\ntire_stiffness = 2e5",
        1,
    );
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "mount_stiffness.toml",
            tower_with(
                "name = \"w2\"                  # front left\nx = 0.25\nz = -0.15\nstiffness = 1.5e5",
                "name = \"w2\"\nx = 0.25\nz = -0.15\nstiffness = -3.0",
            ),
            vec!["tower.mount 2 (\"w2\"): `stiffness` must be > 0, got -3 N/m"],
        ),
        (
            "rotor_mass_type.toml",
            tower_with("mass = 7.0", "mass = \"heavy\""),
            vec!["tower.rotor.mass: invalid type: string \"heavy\""],
        ),
        (
            "body_inertia.toml",
            tower_with("inertia_eta = 1.2", "inertia_eta = -1.2"),
            vec!["tower.body: `inertia_eta` must be > 0, got -1.2 kg m^2"],
        ),
        (
            "azimuth_nan.toml",
            tower_with("azimuth_deg = 0.0", "azimuth_deg = nan"),
            vec!["tower: `azimuth_deg` must be finite, got NaN"],
        ),
        (
            "base_missing.toml",
            tower_with(
                "base = { x = 0.05, y = 0.12, z = 0.0 }",
                "base = { x = 0.05, z = 0.0 }",
            ),
            vec!["tower.base: missing field `y`"],
        ),
        (
            "two_mounts.toml",
            {
                let t = tower_with(
                    "[[tower.mount]]\nname = \"w3\"",
                    "[[tower.mountx]]\nname = \"w3\"",
                );
                t.split("[[tower.mountx]]").next().unwrap().to_string()
            },
            vec!["tower: at least 3 mounts are needed, got 2"],
        ),
        (
            "tower_unknown.toml",
            tower_with("azimuth_deg = 0.0", "azimuth_deg = 0.0\nspin = 1.0"),
            vec!["tower: unknown field `spin`"],
        ),
        (
            "tire_missing.toml",
            GOOD.replacen("damping = 80.0", "damping = 80.0\nunsprung_mass = 6.0", 1),
            vec!["suspension 1: `tire_stiffness` is required with `unsprung_mass`"],
        ),
        (
            "tire_negative.toml",
            wheel_good.replace(
                "tire_stiffness = 2e5",
                "tire_stiffness = 2e5\ntire_damping = -4.0",
            ),
            vec!["suspension 1: `tire_damping` must be >= 0, got -4 N s/m"],
        ),
        (
            "unsprung_zero.toml",
            wheel_good.replace("unsprung_mass = 6.0", "unsprung_mass = 0.0"),
            vec!["suspension 1: `unsprung_mass` must be > 0, got 0 kg"],
        ),
    ];
    for (name, text, needles) in cases {
        let (stderr, stdout) = bad(name, &text, &[]);
        assert!(stdout.is_empty(), "{name}: stdout {stdout:?}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr:?}");
        assert!(stderr.contains(name), "{name}: file not named in {stderr}");
        for needle in needles {
            assert!(
                stderr.contains(needle),
                "{name}: {needle:?} not in {stderr}"
            );
        }
    }
    let (stderr, _) = bad(
        "tower_ok.toml",
        &tower_with("x", "x"),
        &["--elevation", "inf"],
    );
    assert!(stderr.contains("--elevation must be finite"), "{stderr}");
}

/// examples/payloads.toml (a battery box on the platform, a camera on the tower) with each
/// `(from, to)` replaced once.
fn payloads_with(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(root().join("examples/payloads.toml")).unwrap();
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "{from:?} not in examples/payloads.toml"
        );
        text = text.replacen(from, to, 1);
    }
    text
}

/// examples/payloads.toml without the text from `from` up to (not including) `to` (the end of
/// the file when `to` is empty).
fn payloads_without(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("examples/payloads.toml")).unwrap();
    let start = text
        .find(from)
        .expect("the start is in examples/payloads.toml");
    let end = if to.is_empty() {
        text.len()
    } else {
        start + text[start..].find(to).expect("the end follows the start")
    };
    format!("{}{}", &text[..start], &text[end..])
}

/// The temporary directory of the payload models (each test writes files of its own names).
fn payload_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("payloads");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `roverdyn modal` on each `(file name, text, needles)`: exit 2, nothing on stdout, one line on
/// stderr naming the file, `payload` and every needle (the name, key or value at fault), no
/// panic and no control character.
fn refused_payloads(cases: &[(&str, String, Vec<&str>)]) {
    let dir = payload_dir();
    for (name, text, needles) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = roverdyn(&["modal", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(out.stdout.is_empty(), "{name}: stdout {:?}", out.stdout);
        assert_eq!(
            stderr.lines().count(),
            1,
            "{name}: one line expected: {stderr:?}"
        );
        assert!(stderr.starts_with("error: "), "{name}: {stderr}");
        assert!(
            stderr.contains(path.to_str().unwrap()),
            "{name}: the file is not named in {stderr}"
        );
        assert!(
            stderr.contains("payload"),
            "{name}: `payload` not in {stderr}"
        );
        for needle in needles {
            assert!(
                stderr.contains(needle),
                "{name}: {needle:?} not in {stderr}"
            );
        }
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert!(
            !stderr.trim_end().chars().any(char::is_control),
            "{name}: {stderr:?}"
        );
    }
}

#[test]
fn a_cycle_of_payload_carriers_exits_2_naming_it() {
    refused_payloads(&[
        (
            "cycle_of_two.toml",
            payloads_with(&[
                ("on = \"platform\"", "on = \"camera\""),
                ("on = \"tower\"", "on = \"battery\""),
            ]),
            vec!["the carriers form a cycle: battery -> camera -> battery"],
        ),
        (
            "cycle_of_one.toml",
            payloads_with(&[("on = \"tower\"", "on = \"camera\"")]),
            vec!["the carriers form a cycle: camera -> camera"],
        ),
    ]);
}

#[test]
fn an_unknown_payload_carrier_exits_2_naming_it() {
    refused_payloads(&[
        (
            "unknown_carrier.toml",
            payloads_with(&[("on = \"tower\"", "on = \"turret\"")]),
            vec![
                "payload 2 (\"camera\")",
                "`on` = \"turret\" names no body of the model",
                "platform, tower, battery, camera",
            ],
        ),
        (
            "tower_without_tower.toml",
            payloads_without("[tower]", "# A 12 kg battery box"),
            vec![
                "payload 2 (\"camera\")",
                "`on` = \"tower\" names no body of the model",
                "(the bodies are platform, battery, camera)",
            ],
        ),
    ]);
}

#[test]
fn a_duplicate_or_reserved_payload_name_exits_2_naming_it() {
    refused_payloads(&[
        (
            "duplicate_payload.toml",
            payloads_with(&[("name = \"camera\"", "name = \"battery\"")]),
            vec![
                "payload 2 (\"battery\"): name \"battery\" is already used by payload 1 (\"battery\")",
            ],
        ),
        (
            "reserved_platform.toml",
            payloads_with(&[("name = \"camera\"", "name = \"platform\"")]),
            vec![
                "payload 2 (\"platform\"): name \"platform\" is not allowed",
                "reserved",
            ],
        ),
        (
            "reserved_tower.toml",
            payloads_with(&[("name = \"battery\"", "name = \"tower\"")]),
            vec![
                "payload 1 (\"tower\"): name \"tower\" is not allowed",
                "reserved",
            ],
        ),
        (
            "reserved_w.toml",
            payloads_with(&[("name = \"camera\"", "name = \"w\"")]),
            vec!["payload 2 (\"w\"): name \"w\" is not allowed", "reserved"],
        ),
    ]);
}

#[test]
fn a_mount_name_used_twice_in_the_model_exits_2_naming_both() {
    refused_payloads(&[
        (
            "mount_as_other_payloads.toml",
            payloads_with(&[("name = \"c1\"", "name = \"b1\"")]),
            vec![
                "payload \"camera\" mount 1 (\"b1\"): name \"b1\" is already used by payload \"battery\" mount 1 (\"b1\")",
            ],
        ),
        (
            "mount_as_own.toml",
            payloads_with(&[("name = \"c2\"", "name = \"c1\"")]),
            vec![
                "payload \"camera\" mount 2 (\"c1\"): name \"c1\" is already used by payload \"camera\" mount 1 (\"c1\")",
            ],
        ),
        (
            "mount_as_towers.toml",
            payloads_with(&[("name = \"b3\"", "name = \"w3\"")]),
            vec![
                "payload \"battery\" mount 3 (\"w3\"): name \"w3\" is already used by tower.mount 3 (\"w3\")",
            ],
        ),
        (
            "mount_as_suspension.toml",
            payloads_with(&[("name = \"c3\"", "name = \"6\"")]),
            vec![
                "payload \"camera\" mount 3 (\"6\"): name \"6\" is already used by suspension 6 (\"6\")",
            ],
        ),
    ]);
}

#[test]
fn too_few_or_collinear_payload_mounts_exit_2_naming_the_payload() {
    refused_payloads(&[
        (
            "two_payload_mounts.toml",
            payloads_without("[[payload.mount]]\nname = \"c3\"", ""),
            vec!["payload 2 (\"camera\"): at least 3 mounts are needed, got 2"],
        ),
        (
            "no_payload_mounts.toml",
            payloads_without("[[payload.mount]]\nname = \"c1\"", ""),
            vec!["payload 2 (\"camera\"): at least 3 mounts are needed, got 0"],
        ),
        (
            "collinear_payload_mounts.toml",
            payloads_with(&[("name = \"c3\"\nx = 0.05", "name = \"c3\"\nx = 0.16")]),
            vec!["payload 2 (\"camera\"): mount points are collinear: pitch is unrestrained"],
        ),
        (
            "collinear_battery_mounts.toml",
            payloads_with(&[
                (
                    "name = \"b1\"\nx = -0.33\nz = 0.10",
                    "name = \"b1\"\nx = -0.33\nz = 0.0",
                ),
                (
                    "name = \"b2\"\nx = -0.33\nz = -0.10",
                    "name = \"b2\"\nx = -0.45\nz = 0.0",
                ),
                (
                    "name = \"b4\"\nx = -0.57\nz = -0.10",
                    "name = \"b4\"\nx = -0.57\nz = 0.0",
                ),
                (
                    "name = \"b3\"\nx = -0.57\nz = 0.10",
                    "name = \"b3\"\nx = -0.50\nz = 0.0",
                ),
            ]),
            vec!["payload 1 (\"battery\"): mount points are collinear: roll is unrestrained"],
        ),
    ]);
}

#[test]
fn a_payload_inertia_not_symmetric_positive_definite_exits_2_naming_it() {
    refused_payloads(&[
        (
            "inertia_asymmetric.toml",
            payloads_with(&[("[0.0002, 0.0,    0.0077]]", "[0.0003, 0.0,    0.0077]]")]),
            vec![
                "payload 2 (\"camera\"): `inertia` must be symmetric",
                "row 1, column 3 holds 0.0002 kg m^2 but row 3, column 1 holds 0.0003 kg m^2",
            ],
        ),
        (
            "inertia_negative.toml",
            payloads_with(&[("[[0.0881,", "[[-0.0881,")]),
            vec![
                "payload 1 (\"battery\"): `inertia` must be positive definite",
                "its smallest eigenvalue is -0.0881 kg m^2",
            ],
        ),
        (
            "inertia_indefinite.toml",
            payloads_with(&[
                ("[[0.0060, 0.0,    0.0002]", "[[0.0060, 0.0,    0.01]"),
                ("[0.0002, 0.0,    0.0077]]", "[0.01, 0.0,    0.0077]]"),
            ]),
            vec![
                "payload 2 (\"camera\"): `inertia` must be positive definite",
                "its smallest eigenvalue is -0.0031",
            ],
        ),
        (
            "inertia_nan.toml",
            payloads_with(&[("[0.0,    0.0077, 0.0]", "[0.0,    nan, 0.0]")]),
            vec!["payload 2 (\"camera\"): `inertia` must be finite, got NaN"],
        ),
    ]);
}

#[test]
fn a_bad_payload_name_exits_2_quoting_it() {
    refused_payloads(&[
        (
            "name_upper.toml",
            payloads_with(&[("name = \"camera\"", "name = \"Camera\"")]),
            vec![
                "payload 2 (\"Camera\"): name \"Camera\" is not allowed",
                "a-z, 0-9 and _",
            ],
        ),
        (
            "name_dash.toml",
            payloads_with(&[("name = \"battery\"", "name = \"battery-1\"")]),
            vec!["payload 1 (\"battery-1\"): name \"battery-1\" is not allowed"],
        ),
        (
            "name_empty.toml",
            payloads_with(&[("name = \"camera\"", "name = \"\"")]),
            vec!["payload 2 (\"\"): name \"\" is not allowed"],
        ),
        (
            "name_escape.toml",
            payloads_with(&[("name = \"camera\"", "name = \"cam\\u001b[31m\"")]),
            vec![r#"name "cam\u{1b}[31m" is not allowed"#],
        ),
        (
            "name_missing.toml",
            payloads_with(&[("name = \"camera\"\n", "")]),
            vec!["missing field `name`"],
        ),
    ]);
}

/// The modal document of `text` (written as `name`): its `dof` and undamped frequencies.
fn modal_of(name: &str, text: &str) -> (Vec<String>, Vec<f64>) {
    let path = payload_dir().join(name);
    std::fs::write(&path, text).unwrap();
    let out = roverdyn(&["modal", path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "{name}");
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let dof = doc["dof"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let omega = doc["undamped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["omega"].as_f64().unwrap())
        .collect();
    (dof, omega)
}

#[test]
fn a_payload_listed_before_its_carrier_is_the_same_model() {
    // The battery rides on the camera, which the file lists after it; the same two tables in
    // the other order are the same model, with the coordinates in file order.
    let before = payloads_with(&[("on = \"platform\"", "on = \"camera\"")]);
    let battery = before.find("# A 12 kg battery box").unwrap();
    let camera = before.find("# A 2.5 kg camera head").unwrap();
    let after = format!(
        "{}{}\n{}",
        &before[..battery],
        &before[camera..],
        &before[battery..camera]
    );
    let (dof_before, w_before) = modal_of("carried_before_carrier.toml", &before);
    let (dof_after, w_after) = modal_of("carried_after_carrier.toml", &after);
    let coordinates = |names: [&str; 2]| -> Vec<String> {
        let mut dof: Vec<String> = ["y", "theta", "phi", "y_w", "theta_w", "phi_w"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for n in names {
            dof.extend(["y_", "theta_", "phi_"].iter().map(|c| format!("{c}{n}")));
        }
        dof
    };
    assert_eq!(dof_before, coordinates(["battery", "camera"]));
    assert_eq!(dof_after, coordinates(["camera", "battery"]));
    assert_eq!(w_before.len(), 12);
    for (a, b) in w_before.iter().zip(&w_after) {
        assert_relative_eq!(*a, *b, max_relative = 1e-10);
    }
}

#[test]
fn modal_json_of_the_payloads_example_names_their_coordinates() {
    let out = roverdyn(&["modal", "examples/payloads.toml", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        doc["dof"],
        serde_json::json!([
            "y",
            "theta",
            "phi",
            "y_w",
            "theta_w",
            "phi_w",
            "y_battery",
            "theta_battery",
            "phi_battery",
            "y_camera",
            "theta_camera",
            "phi_camera"
        ])
    );
    assert_eq!(doc["static_equilibrium"].as_array().unwrap().len(), 12);
    let modes = doc["undamped"].as_array().unwrap();
    assert_eq!(modes.len(), 12);
    assert!(
        modes
            .iter()
            .all(|m| m["shape"].as_array().unwrap().len() == 12)
    );
}

#[test]
fn simulate_tower_and_wheels_writes_every_coordinate_and_element() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tower_wheels.csv");
    let run = roverdyn(&[
        "simulate",
        "tests/data/tower_wheels.toml",
        "--initial",
        "y=0.01,theta_w=0.002,wheel_3=-0.004",
        "--duration",
        "1",
        "--energy",
        "--method",
        "dopri5",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header[..13].join(","),
        "t,y,theta,phi,y_dot,theta_dot,phi_dot,y_w,y_w_dot,theta_w,theta_w_dot,phi_w,phi_w_dot"
    );
    for name in [
        "wheel_3",
        "wheel_3_dot",
        "theta_w_ddot",
        "tire_deflection_6",
        "deflection_w4",
        "force_w1",
        "azimuth_deg",
        "elevation_deg",
        "energy_balance",
    ] {
        assert!(header.iter().any(|h| h == name), "{name} missing");
    }
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_relative_eq!(rows[0][col("theta_w")], 0.002);
    assert_relative_eq!(rows[0][col("wheel_3")], -0.004);
    // Mount w1's extension at t = 0 from its formula: tower up by the base's lift, less the platform point.
    let (xj, zj, xb) = (0.25, 0.15, 0.05);
    let expected = (xj - xb) * 0.002 - (0.01 + xj * 0.0 - zj * 0.0);
    assert_relative_eq!(rows[0][col("deflection_w1")], expected, epsilon = 1e-15);
    let e0 = rows[0][col("kinetic")] + rows[0][col("elastic")];
    let worst = rows
        .iter()
        .map(|r| r[col("energy_balance")].abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4 * e0, "{worst:e} of {e0:e}");
    let bad = roverdyn(&[
        "simulate",
        "examples/tower.toml",
        "--initial",
        "wheel_1=0.1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8(bad.stderr).unwrap();
    assert!(
        msg.contains(
            "unknown coordinate `wheel_1`, expected one of y, theta, phi, y_w, theta_w, phi_w"
        ),
        "{msg}"
    );
}

/// A map grid whose step is longer than its range is refused (`0:360:1e300` was one point at
/// 360°), and an extreme grid's angle columns and summary are in shortest digits (`1e300`,
/// not 301 digits) that read back to the grid's angles.
#[test]
fn map_grids_that_do_not_fit_are_refused_and_extreme_angles_are_short() {
    for grid in ["0:360:1e300", "0:1e-10:1", "50:400:1e12"] {
        let out = roverdyn(&["map", "examples/tower.toml", "--azimuth", grid]);
        let msg = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{grid}: {msg}");
        assert!(out.stdout.is_empty());
        assert!(
            msg.starts_with("error: --azimuth: the step") && msg.contains("does not divide"),
            "{grid}: {msg}"
        );
    }
    let out = roverdyn(&[
        "map",
        "examples/tower.toml",
        "--azimuth",
        "0:2e300:1e300",
        "--elevation",
        "-1e-7",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for (row, azimuth) in rows.iter().zip([0.0, 1e300, 2e300]) {
        assert!(row.iter().all(|field| field.len() <= 24), "{row:?}");
        assert_eq!(
            row[0].parse::<f64>().unwrap().to_bits(),
            f64::to_bits(azimuth)
        );
        assert_eq!(row[1], "-1e-7");
    }
    assert_eq!((rows[1][0], rows[2][0]), ("1e300", "2e300"));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("extreme-map.csv");
    let out = roverdyn(&[
        "map",
        "examples/tower.toml",
        "--azimuth",
        "1e300",
        "--output",
        path.to_str().unwrap(),
    ]);
    let summary = String::from_utf8(out.stdout).unwrap();
    assert!(summary.contains("at azimuth 1e300 deg,"), "{summary}");
}

/// SIGTERM, SIGINT or SIGHUP during a run removes its temporary output file (a killed run once
/// left `.NAME.roverdyn-PID.tmp` behind) and ends the process by the signal; no output file
/// appears — for a plain streamed run, and for one with a figure and a slew (streamed too
/// since issue 18: the figure is written only at the end, beside the CSV).
#[cfg(unix)]
#[test]
fn a_signal_removes_the_temporary_output_files() {
    use std::os::unix::process::ExitStatusExt;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("signal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let figure = dir.join("long.svg");
    let plain: &[&str] = &["examples/paper.toml", "--initial", "y=0.01"];
    let slewing: &[&str] = &[
        "examples/tower.toml",
        "--slew",
        "azimuth_deg=0:90",
        "--slew-duration",
        "5000",
        "--energy",
        "--plot",
        figure.to_str().unwrap(),
    ];
    for ((signal, number), case) in [("TERM", 15), ("INT", 2), ("HUP", 1)]
        .into_iter()
        .flat_map(|s| [(s, plain), (s, slewing)])
    {
        let csv = dir.join("long.csv");
        // A long streamed run: its CSV grows in a temporary sibling until it ends.
        let mut child = Command::new(env!("CARGO_BIN_EXE_roverdyn"))
            .arg("simulate")
            .args(case)
            .args(["--duration", "10000", "--dt", "0.001", "--output"])
            .arg(&csv)
            .current_dir(root())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let temporary = dir.join(format!(".long.csv.roverdyn-{}.tmp", child.id()));
        let start = std::time::Instant::now();
        while !temporary.exists() {
            if let Some(status) = child.try_wait().unwrap() {
                panic!("the run ended before its temporary appeared: {status:?}");
            }
            assert!(
                start.elapsed().as_secs() < 60,
                "no temporary {} within 60 s",
                temporary.display()
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let sent = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "SIG{signal}: {status:?}");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "SIG{signal} left {left:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_writes_the_grid_and_names_the_closest_approach() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (csv, svg) = (dir.join("map.csv"), dir.join("map.svg"));
    let out = roverdyn(&[
        "map",
        "examples/tower.toml",
        "--azimuth",
        "0:180:30",
        "--elevation",
        "-10:20:15",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = String::from_utf8(out.stdout).unwrap();
    assert!(summary.contains("closest approach: omega_"), "{summary}");
    assert!(summary.contains("beat period 2 pi/gap = "), "{summary}");
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header.join(","),
        "azimuth_deg,elevation_deg,omega_1,omega_2,omega_3,omega_4,omega_5,omega_6,zeta_1,zeta_2,zeta_3,zeta_4,zeta_5,zeta_6"
    );
    assert_eq!(rows.len(), 7 * 3);
    assert_relative_eq!(rows[20][0], 180.0);
    assert_relative_eq!(rows[20][1], 20.0);
    // The grid's first point equals `modal` at those angles; psi and psi + 180 deg agree.
    let modal = roverdyn(&[
        "modal",
        "examples/tower.toml",
        "--azimuth",
        "0",
        "--elevation",
        "-10",
        "--format",
        "json",
    ]);
    let doc: Value = serde_json::from_slice(&modal.stdout).unwrap();
    for j in 0..6 {
        let w = doc["undamped"][j]["omega"].as_f64().unwrap();
        assert_relative_eq!(rows[0][2 + j], w, max_relative = 1e-12);
        assert_relative_eq!(rows[0][2 + j], rows[6][2 + j], max_relative = 1e-12);
        assert!(rows[0][8 + j] > 0.0 && rows[0][8 + j] < 1.0);
    }
    // The smallest adjacent gap of the CSV is the one the summary names.
    let gap = rows
        .iter()
        .flat_map(|r| (3..8).map(move |j| r[j] - r[j - 1]))
        .fold(f64::INFINITY, f64::min);
    assert!(
        summary.contains(&format!("differ by {gap:.6} rad/s")),
        "{gap} {summary}"
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    for (args, needle) in [
        (
            vec!["map", "examples/paper.toml", "--azimuth", "0:90:10"],
            "needs a [tower] table",
        ),
        (
            vec!["map", "examples/tower.toml", "--azimuth", "0:90:7"],
            "does not divide",
        ),
        (
            vec!["map", "examples/tower.toml", "--azimuth", "90:0:10"],
            "FROM <= TO",
        ),
        (
            vec!["map", "examples/tower.toml", "--azimuth", "0:1e9:1e-3"],
            "more than the 1000000",
        ),
        (
            vec!["map", "examples/tower.toml", "--elevation", "0:x:1"],
            "`x` is not a finite number",
        ),
        (
            vec!["map", "examples/tower.toml", "--plot", "m.svg"],
            "at least two points",
        ),
    ] {
        let out = roverdyn(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(needle), "{args:?}: {msg}");
    }
}

#[test]
fn simulate_slewing_tower_writes_angles_and_drive_work() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let out = dir.join("slew.csv");
    let run = roverdyn(&[
        "simulate",
        "examples/tower.toml",
        "--slew",
        "azimuth_deg=0:90,elevation_deg=10:40",
        "--slew-duration",
        "1.5",
        "--slew-start",
        "0.25",
        "--duration",
        "2",
        "--energy",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary = String::from_utf8(run.stdout).unwrap();
    assert!(
        summary.contains("method dopri5"),
        "the default with --slew: {summary}"
    );
    let (header, rows) = read_csv(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (az, el) = (col("azimuth_deg"), col("elevation_deg"));
    assert_relative_eq!(rows[0][az], 0.0);
    assert_relative_eq!(rows[0][el], 10.0, epsilon = 1e-12);
    assert_relative_eq!(rows[250][az], 0.0);
    assert_relative_eq!(rows[1000][az], 45.0, epsilon = 1e-9);
    assert_relative_eq!(rows[2000][az], 90.0, epsilon = 1e-12);
    assert_relative_eq!(rows[2000][el], 40.0, epsilon = 1e-12);
    // From rest at static equilibrium; the drives do work and the account balances.
    assert!(rows[0][col("theta_w")].abs() <= 0.0 && rows[0][col("y_dot")].abs() <= 0.0);
    let drive = rows
        .iter()
        .map(|r| r[col("drive_work")].abs())
        .fold(0.0, f64::max);
    let worst = rows
        .iter()
        .map(|r| r[col("energy_balance")].abs())
        .fold(0.0, f64::max);
    assert!(
        drive > 0.0 && worst < 1e-6 * drive,
        "{worst:e} vs {drive:e}"
    );
    let peak = rows
        .iter()
        .map(|r| r[col("phi_w")].abs())
        .fold(0.0, f64::max);
    assert!(peak > 1e-7, "the slew shakes the tower: {peak:e}");

    // The same slew from a scenario file, with the keys of the flags.
    let scenario = dir.join("slew_scenario.toml");
    std::fs::write(
        &scenario,
        format!(
            "[simulation]\nmodel = \"{}\"\nduration = 2.0\n\n[slew]\nazimuth_deg = \"0:90\"\nelevation_deg = [10.0, 40.0]\nduration = 1.5\nstart = 0.25\n",
            root().join("examples/tower.toml").display()
        ),
    )
    .unwrap();
    let from_file = roverdyn(&["simulate", "--scenario", scenario.to_str().unwrap()]);
    assert!(
        from_file.status.success(),
        "{}",
        String::from_utf8_lossy(&from_file.stderr)
    );
    let flags = roverdyn(&[
        "simulate",
        "examples/tower.toml",
        "--slew",
        "azimuth_deg=0:90,elevation_deg=10:40",
        "--slew-duration",
        "1.5",
        "--slew-start",
        "0.25",
        "--duration",
        "2",
    ]);
    assert_eq!(from_file.stdout, flags.stdout);

    for (args, needle) in [
        (
            vec![
                "--slew",
                "azimuth_deg=0:90",
                "--slew-duration",
                "1",
                "--method",
                "exact",
            ],
            "method `exact` cannot integrate a slewing tower",
        ),
        (
            vec!["--slew", "azimuth_deg=0:90"],
            "--slew needs --slew-duration",
        ),
        (
            vec!["--slew", "roll=0:90", "--slew-duration", "1"],
            "unknown angle `roll`",
        ),
        (
            vec!["--slew", "azimuth_deg=0", "--slew-duration", "1"],
            "expected FROM:TO",
        ),
        (
            vec!["--slew", "azimuth_deg=0:90", "--slew-duration", "-1"],
            "`slew-duration` must be > 0 s",
        ),
        (vec!["--slew-duration", "1"], "--slew-duration needs --slew"),
        (
            vec![
                "--slew",
                "azimuth_deg=0:90",
                "--slew-duration",
                "0.01",
                "--method",
                "rk4",
            ],
            "rk4 with dt = 0.001 s would step over the 0.01 s slew",
        ),
        (
            vec!["--slew", "azimuth_deg=0:1e300", "--slew-duration", "1e-300"],
            "`slew-duration` must be long enough for the slew's angles",
        ),
    ] {
        let mut all = vec!["simulate", "examples/tower.toml", "--duration", "1"];
        all.extend(args.iter());
        let out = roverdyn(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(needle), "{args:?}: {msg}");
    }
    let bare = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--slew",
        "azimuth_deg=0:90",
        "--slew-duration",
        "1",
    ]);
    assert_eq!(bare.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bare.stderr).contains("--slew needs a [tower] table"));
}

/// Issue 18, the command as reported: a 90° azimuth slew in 1 ms at the default dt = 1 ms gave
/// `drive_work` 0 and `energy_balance` 12.7 J (kinetic 12.6 J): the drive power was
/// integrated at the samples, where it is zero. Taken along the integrator's steps, the drives'
/// work is the 12.9 J the tower gains, and the balance closes within 1e-6 of it (measured
/// 1.2e-9), on stdout and streamed to a file alike.
#[test]
fn a_slew_between_two_samples_counts_its_drive_work() {
    let args = [
        "simulate",
        "examples/tower.toml",
        "--duration",
        "1",
        "--slew",
        "azimuth_deg=0:90",
        "--slew-duration",
        "1e-3",
        "--energy",
    ];
    let printed = roverdyn(&args);
    assert_eq!(
        printed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&printed.stderr)
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("short_slew_stdout.csv");
    std::fs::write(&path, &printed.stdout).unwrap();
    let (header, rows) = read_csv(&path);
    assert_eq!(rows.len(), 1001);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (drive, balance, kinetic) = (col("drive_work"), col("energy_balance"), col("kinetic"));
    let last = &rows[rows.len() - 1];
    // The slew is over by the second sample: its work is all there, and stays.
    assert!(
        last[drive] > 10.0 && last[drive] < 15.0,
        "drive work {} J",
        last[drive]
    );
    assert!((rows[1][drive] - last[drive]).abs() < 1e-9 * last[drive]);
    assert!(rows[1][kinetic] > 1.0, "the slew sets the tower moving");
    let worst = rows.iter().map(|r| r[balance].abs()).fold(0.0, f64::max);
    assert!(
        worst <= 1e-6 * last[drive],
        "balance {worst:e} J of {} J",
        last[drive]
    );
    // Streamed to a file, the same text.
    let file = dir.join("short_slew_file.csv");
    let mut streamed = args.to_vec();
    streamed.extend(["--output", file.to_str().unwrap()]);
    let written = roverdyn(&streamed);
    assert_eq!(written.status.code(), Some(0));
    assert!(std::fs::read(&file).unwrap() == printed.stdout);
}

/// As `sweep` and `map` (issue 18): `simulate --output` onto its own model file, scenario
/// file or road profile is refused before anything is written, and the input is intact.
#[test]
fn simulate_refuses_an_output_that_is_one_of_its_inputs() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("simulate-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("model.toml");
    let original = std::fs::read(root().join("examples/paper.toml")).unwrap();
    std::fs::write(&model, &original).unwrap();
    let scenario = dir.join("scenario.toml");
    let scenario_text = "[simulation]\nmodel = \"model.toml\"\nduration = 0.1\n";
    std::fs::write(&scenario, scenario_text).unwrap();
    let profile = dir.join("road.csv");
    let profile_text = "distance,left,right\n-10,0,0\n100,0.01,0.01\n";
    std::fs::write(&profile, profile_text).unwrap();
    let (m, s, p) = (
        model.to_str().unwrap(),
        scenario.to_str().unwrap(),
        profile.to_str().unwrap(),
    );
    for (args, needle) in [
        (
            vec!["simulate", m, "--duration", "0.1", "--output", m],
            format!("--output {m}: is the model file this run reads"),
        ),
        (
            vec!["simulate", "--scenario", s, "--output", s],
            format!("--output {s}: is the scenario file this run reads"),
        ),
        (
            vec![
                "simulate",
                m,
                "--duration",
                "0.1",
                "--road",
                "profile",
                "--profile",
                p,
                "--speed",
                "1",
                "--output",
                p,
            ],
            format!("--output {p}: is the road profile this run reads"),
        ),
    ] {
        let out = roverdyn(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(&needle), "{args:?}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    assert_eq!(std::fs::read(&model).unwrap(), original);
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), scenario_text);
    assert_eq!(std::fs::read_to_string(&profile).unwrap(), profile_text);
}

/// Issue 18: a 1e-12 s slew ran, and the platform reached y = 3e6 m. A slew shorter than
/// 1e-6 × max(its start, dt) is refused up front, naming the flag or the file's key and the
/// bound; one at the bound runs.
#[test]
fn simulate_refuses_a_slew_too_short_for_double_precision() {
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "examples/tower.toml", "--duration", "0.6"];
        args.extend(extra);
        roverdyn(&args)
    };
    for (args, needle) in [
        (
            vec!["--slew", "azimuth_deg=0:90", "--slew-duration", "1e-12"],
            "--slew-duration: 1e-12 s is shorter than 1e-9 s, the shortest slew the run \
             resolves in double precision (1e-6 x max(slew start, dt))",
        ),
        (
            vec![
                "--slew",
                "azimuth_deg=0:90",
                "--slew-duration",
                "4e-7",
                "--slew-start",
                "0.5",
            ],
            "--slew-duration: 4e-7 s is shorter than 5e-7 s",
        ),
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let scenario = dir.join("short_slew.toml");
    std::fs::write(
        &scenario,
        format!(
            "[simulation]\nmodel = {:?}\nduration = 0.6\n[slew]\nazimuth_deg = \"0:90\"\nduration = 1e-7\nstart = 0.5\n",
            root().join("examples/tower.toml").display().to_string()
        ),
    )
    .unwrap();
    let out = roverdyn(&["simulate", "--scenario", scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(
        msg.contains("short_slew.toml: [slew] duration: 1e-7 s is shorter than 5e-7 s"),
        "{msg}"
    );
    let at_bound = run(&["--slew", "azimuth_deg=0:90", "--slew-duration", "1e-9"]);
    assert_eq!(
        at_bound.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&at_bound.stderr)
    );
}

/// Issue 18: `--duration 1600 --dt 1e-4 --plot p.png` with the CSV on stdout aborted
/// (`memory allocation of 4800000491 bytes failed`; where it did not, it peaked at 4.35 GB):
/// the estimate counted the samples, not the element outputs and the CSV text. Kept whole,
/// such a run is refused before it starts, saying how to run it, and writes nothing.
#[test]
fn simulate_refuses_up_front_what_stdout_cannot_hold() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let figure = dir.join("too_large.png");
    let _ = std::fs::remove_file(&figure);
    let started = std::time::Instant::now();
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--duration",
        "1600",
        "--dt",
        "1e-4",
        "--plot",
        figure.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(
        msg.contains("1.600000e7 samples would need")
            && msg.contains("or write the CSV with --output FILE, which streams it"),
        "{msg}"
    );
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "refused before the run"
    );
    assert!(!figure.exists());
}

/// With `--output`, a run streams whatever else it writes — a figure, a slew, a slew's energy
/// account, a weighted point: the CSV is the one the whole run prints on stdout byte for byte
/// (a frozen run's energy integrals, taken block by block, differ from the whole run's by
/// rounding: left out here), and the figure (kept as the envelopes it draws) the whole run's
/// figure. 10,001 samples: three blocks of the stream, and more than the figure's 3,000 points
/// per curve.
#[test]
fn simulate_streams_figures_and_slews_as_the_whole_run_writes_them() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let cases: [&[&str]; 2] = [
        &[
            "examples/tower.toml",
            "--slew",
            "azimuth_deg=0:90,elevation_deg=0:30",
            "--slew-duration",
            "2",
            "--slew-start",
            "0.5",
            "--road",
            "bump",
            "--height",
            "0.03",
            "--length",
            "0.3",
            "--speed",
            "1.5",
            "--energy",
            "--point",
            "0.1,0.5,0",
            "--weighted",
        ],
        &[
            "examples/paper.toml",
            "--road",
            "iso8608",
            "--class",
            "C",
            "--speed",
            "2",
            "--absolute",
        ],
    ];
    for (k, case) in cases.iter().enumerate() {
        let whole_png = dir.join(format!("whole_{k}.svg"));
        let streamed_png = dir.join(format!("streamed_{k}.svg"));
        let csv = dir.join(format!("streamed_{k}.csv"));
        let mut whole = vec!["simulate"];
        whole.extend(case.iter());
        whole.extend(["--plot", whole_png.to_str().unwrap()]);
        let printed = roverdyn(&whole);
        assert_eq!(
            printed.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&printed.stderr)
        );
        let mut streamed = vec!["simulate"];
        streamed.extend(case.iter());
        streamed.extend([
            "--output",
            csv.to_str().unwrap(),
            "--plot",
            streamed_png.to_str().unwrap(),
        ]);
        let written = roverdyn(&streamed);
        assert_eq!(written.status.code(), Some(0));
        let summary = String::from_utf8(written.stdout).unwrap();
        assert!(summary.contains("(10001 samples, t = 0..10 s"), "{summary}");
        assert!(summary.ends_with(&format!("wrote {}\n", streamed_png.display())));
        assert!(
            std::fs::read(&csv).unwrap() == printed.stdout,
            "case {k}: the CSV"
        );
        assert!(
            std::fs::read(&whole_png).unwrap() == std::fs::read(&streamed_png).unwrap(),
            "case {k}: the figure"
        );
    }
    // One file for both is refused before anything is written.
    let same = dir.join("same.svg");
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--output",
        same.to_str().unwrap(),
        "--plot",
        same.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot both be written to one file"));
    assert!(!same.exists());
}

/// A streamed run with a figure keeps one block and the figure's envelopes: 10⁶ samples run in
/// a 256 MiB address space (before, the whole response, its element outputs and a 300 MB text
/// buffer were allocated, and the run aborted).
#[cfg(unix)]
#[test]
fn a_streamed_run_with_a_figure_runs_in_bounded_memory() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let figure = dir.join("bounded.svg");
    let out = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 262144 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_roverdyn"))
        .args([
            "simulate",
            "examples/paper.toml",
            "--duration",
            "100",
            "--dt",
            "1e-4",
            "--initial",
            "y=0.02",
            "--output",
            "/dev/null",
            "--plot",
            figure.to_str().unwrap(),
        ])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("1000001 samples")
    );
    assert!(std::fs::metadata(&figure).unwrap().len() > 10_000);
}

#[test]
fn modal_azimuth_rate_adds_the_gyroscopic_terms() {
    let json = |args: &[&str]| -> Value {
        let out = roverdyn(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let still = json(&["modal", "examples/tower.toml", "--format", "json"]);
    let turning = json(&[
        "modal",
        "examples/tower.toml",
        "--azimuth-rate",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(turning["tower"]["azimuth_rate"], 3.0);
    assert_eq!(still["undamped"], turning["undamped"]);
    let im = |d: &Value, j: usize| d["damped"][j]["im"].as_f64().unwrap();
    assert!((0..6).any(|j| (im(&still, j) - im(&turning, j)).abs() > 1e-6));
    let bare = roverdyn(&["modal", "examples/paper.toml", "--azimuth-rate", "3"]);
    assert_eq!(bare.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bare.stderr).contains("--azimuth-rate needs a [tower]"));
    let huge = roverdyn(&["modal", "examples/tower.toml", "--azimuth-rate", "1e200"]);
    assert_eq!(huge.status.code(), Some(2));
    assert!(huge.stdout.is_empty());
    assert!(String::from_utf8_lossy(&huge.stderr).contains("fail the Vieta check"));
}

/// Newmark with a step too coarse for the stiffest mode still answers (exit 0, the CSV on
/// stdout) but says so on stderr; with a fine step it is silent.
#[test]
fn newmark_warns_when_its_step_is_too_coarse() {
    let coarse = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--method",
        "newmark",
        "--dt",
        "0.02",
        "--duration",
        "1",
    ]);
    assert_eq!(coarse.status.code(), Some(0));
    assert!(coarse.stdout.starts_with(b"t,y,theta,phi"));
    let msg = String::from_utf8(coarse.stderr).unwrap();
    assert!(
        msg.contains("warning: newmark with dt = 0.02 s takes 6.74 steps per period"),
        "{msg}"
    );
    let fine = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--method",
        "newmark",
        "--duration",
        "1",
    ]);
    assert_eq!(fine.status.code(), Some(0));
    assert!(fine.stderr.is_empty());
}

/// Small things a new user hit: each is exit 2 with one line on stderr and nothing on stdout,
/// never a panic.
#[test]
fn extreme_flags_and_usage_errors_are_one_line_errors() {
    for (args, needle) in [
        (
            vec![
                "frf",
                "examples/paper.toml",
                "--points",
                "18446744073709551615",
            ],
            "a frequency sweep takes at most 1000000 points",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--duration", "1e17"],
            "samples would need",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--duration", "1e6"],
            "or write the CSV with --output FILE, which streams it",
        ),
        (
            vec![
                "simulate",
                "examples/paper.toml",
                "--duration",
                "1e9",
                "--dt",
                "1e-6",
            ],
            "1.000000e15 samples",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--rtol", "1e-6"],
            "--rtol sets dopri5's tolerance, but the method is exact",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--bogus"],
            "unexpected argument '--bogus' found (see --help)",
        ),
        (
            vec!["modal"],
            "the following required arguments were not provided: <MODEL> (see --help)",
        ),
        // Extreme values are written in scientific notation, not as 300 digits.
        (
            vec!["simulate", "examples/paper.toml", "--duration", "1e-310"],
            "`duration` = 1e-310 s must be a whole multiple of `dt` = 0.001 s",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--dt", "1e300"],
            "`dt` = 1e300 s",
        ),
        (
            vec!["map", "examples/tower.toml", "--azimuth", "0:1e300:1"],
            "--azimuth: 1e300 points, more than the 1000000 a map computes",
        ),
        (
            vec![
                "map",
                "examples/tower.toml",
                "--azimuth",
                "-1.7e308:1.7e308:1",
            ],
            "-1.7e308..1.7e308 in steps of 1 has more points than a double counts",
        ),
        // A sweep whose range overflows the ratio to/from, and one beyond ω²‖M‖'s range.
        (
            vec![
                "frf",
                "examples/paper.toml",
                "--from",
                "1e-300",
                "--to",
                "1e300",
            ],
            "rad/s is beyond floating-point range for this model",
        ),
        (
            vec!["frf", "examples/tower.toml", "--from", "1", "--to", "1e200"],
            "omega = 1.1927193611970181e153 rad/s is beyond floating-point range",
        ),
    ] {
        let out = roverdyn(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert_eq!(msg.trim_end().lines().count(), 1, "{args:?}: {msg}");
        assert!(!msg.contains("panicked"), "{args:?}: {msg}");
        assert!(!msg.contains("NaN"), "{args:?}: {msg}");
        assert!(msg.len() < 300, "{args:?}: {msg}");
    }
}

/// A reader that closes the pipe early (`simulate … | head -1`) ends the run quietly.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_roverdyn"))
        .args(["simulate", "examples/paper.toml", "--duration", "20"])
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .expect("piped")
        .read_exact(&mut first)
        .expect("some output");
    assert_eq!(&first[..13], b"t,y,theta,phi");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("it ends");
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.is_empty(), "{msg}");
    assert_eq!(out.status.code(), Some(0));
}

/// A run that fails after computing (here: the figure cannot be written) leaves none of its
/// files behind, not even the CSV that could have been written.
#[test]
fn a_failed_run_leaves_no_partial_output() {
    let dir = std::env::temp_dir().join(format!("roverdyn-partial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("out.csv");
    let plot = dir.join("missing-directory").join("plot.svg");
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--duration",
        "0.1",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("cannot write the"), "{msg}");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(
        left.iter().all(|e| e.as_ref().unwrap().path().is_dir()),
        "{left:?}"
    );
    assert!(!csv.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A body of 1e300 kg beside inertias of 35 and 110 kg m²: its bounce root (1e-148 rad/s)
/// is below what the state-space eigenproblem resolves next to the 30 rad/s pitch and roll, so
/// the analysis is an error naming the lost digits, never a ζ of NaN or null.
#[test]
fn an_absurd_mass_is_an_error_not_a_nan() {
    let text = std::fs::read_to_string(root().join("examples/paper.toml"))
        .unwrap()
        .replace("mass = 144.0 ", "mass = 1e300 ");
    let path = std::env::temp_dir().join(format!("roverdyn-heavy-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    for format in ["text", "json"] {
        let out = roverdyn(&["modal", path.to_str().unwrap(), "--format", format]);
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains("fail the Vieta check"), "{msg}");
    }
    std::fs::remove_file(&path).unwrap();
}

/// A CSV written to a file streams block by block: the same rows as the in-memory run (the
/// energy integrals, taken block by block, within 1e-8 J of 334 J of road work), and a run
/// that fails on the way leaves no file behind.
#[test]
fn streamed_csv_matches_the_in_memory_run_and_fails_cleanly() {
    let dir = std::env::temp_dir().join(format!("roverdyn-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("streamed.csv");
    let args = [
        "simulate",
        "examples/paper.toml",
        "--road",
        "bump",
        "--height",
        "0.05",
        "--length",
        "0.05",
        "--speed",
        "2",
        "--duration",
        "12",
        "--energy",
    ];
    let whole = roverdyn(&args);
    assert_eq!(whole.status.code(), Some(0));
    let mut streamed_args = args.to_vec();
    streamed_args.extend(["--output", file.to_str().unwrap()]);
    let out = roverdyn(&streamed_args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("(12001 samples")
    );
    let streamed = std::fs::read_to_string(&file).unwrap();
    let whole = String::from_utf8(whole.stdout).unwrap();
    let (a, b): (Vec<&str>, Vec<&str>) = (streamed.lines().collect(), whole.lines().collect());
    assert_eq!(a.len(), 12002);
    assert_eq!(a[0], b[0]);
    let energy_columns = a[0].split(',').position(|c| c == "dissipated").unwrap();
    for (x, y) in a[1..].iter().zip(&b[1..]) {
        for (i, (u, v)) in x.split(',').zip(y.split(',')).enumerate() {
            let (u, v): (f64, f64) = (u.parse().unwrap(), v.parse().unwrap());
            let tolerance = if i >= energy_columns { 1e-8 } else { 0.0 };
            assert!((u - v).abs() <= tolerance, "column {i}: {u} vs {v}");
        }
    }
    // Energies that overflow at t = 1 ms: an error, and neither the file nor a temporary left.
    let failed = dir.join("failed.csv");
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--road",
        "harmonic",
        "--amplitude",
        "1e300",
        "--omega",
        "30",
        "--energy",
        "--output",
        failed.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["streamed.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A streamed run is bounded too: 10⁹ samples to a file are refused before the run starts
/// (found by the fuzzing campaign, which filled the disk).
#[test]
fn a_streamed_run_is_bounded() {
    let file = std::env::temp_dir().join(format!("roverdyn-huge-{}.csv", std::process::id()));
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--duration",
        "1e6",
        "--dt",
        "1e-3",
        "--output",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("1.000000e9 samples"), "{msg}");
    assert!(!file.exists());
}

/// The scenario crate gives a Rust user what `simulate --scenario` does: the same file read,
/// the same merge and road, the same CSV byte for byte.
#[test]
fn the_scenario_library_writes_the_commands_csv() {
    use roverdyn_scenario::{Overrides, Scenario, ScenarioFile, SimulateCsv};
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let from_cli = dir.join("resonance-cli.csv");
    let path = root().join("examples/resonance.toml");
    let out = roverdyn(&[
        "simulate",
        "--scenario",
        path.to_str().unwrap(),
        "--output",
        from_cli.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = ScenarioFile::from_toml_file(&path).unwrap();
    let scenario =
        Scenario::resolve(&file, Some(&path), &Overrides::default(), &mut Vec::new()).unwrap();
    let mut text = String::new();
    SimulateCsv {
        platform: &scenario.platform,
        layout: &scenario.layout,
        system: &scenario.system,
        absolute: scenario.absolute,
        energy: scenario.energy,
        point: scenario.point,
        manoeuvre: scenario.manoeuvre.as_ref(),
    }
    .stream(
        scenario.road.as_ref(),
        &scenario.options,
        scenario.slewing().as_ref(),
        &mut |block| {
            text.push_str(block);
            Ok(())
        },
        &mut |_, _| {},
    )
    .unwrap();
    assert_eq!(std::fs::read_to_string(&from_cli).unwrap(), text);
}

/// `comfort`: the JSON document's keys exactly, its numbers consistent with each other, and
/// the library's ride behind it.
#[test]
fn comfort_json_keeps_its_keys_and_agrees_with_the_library() {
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = doc
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        keys,
        [
            "speed",
            "class",
            "point",
            "acceleration_rms",
            "weighted_rms",
            "comfort",
            "linear_valid",
            "coordinates",
            "suspensions",
            "spectrum"
        ]
    );
    let weighted = &doc["weighted_rms"];
    let [v, x, y, total] =
        ["vertical", "longitudinal", "lateral", "total"].map(|k| weighted[k].as_f64().unwrap());
    assert!((total - (v * v + x * x + y * y).sqrt()).abs() <= 1e-12 * total);
    // The default point is the tower's centre of mass (examples/tower.toml: G = (0.06, 0.45, 0)).
    assert_eq!(doc["point"]["body"], "tower");
    assert_eq!(
        doc["point"]["position"],
        serde_json::json!([0.06, 0.45, 0.0])
    );
    assert_eq!(
        doc["coordinates"]
            .as_object()
            .unwrap()
            .keys()
            .collect::<Vec<_>>(),
        ["y", "theta", "phi", "y_w", "theta_w", "phi_w"]
    );
    for (_, s) in doc["suspensions"].as_object().unwrap() {
        for key in ["travel_rms", "dynamic_load_rms", "static_load"] {
            assert!(s[key].as_f64().unwrap() > 0.0, "{key}");
        }
    }
    let static_total: f64 = doc["suspensions"]
        .as_object()
        .unwrap()
        .values()
        .map(|s| s["static_load"].as_f64().unwrap())
        .sum();
    // The suspensions carry the whole weight: (144 + 25) kg × 9.81 m/s².
    assert!(
        (static_total - 169.0 * 9.81).abs() < 1e-9 * static_total,
        "{static_total}"
    );
    let spectrum = &doc["spectrum"];
    let f = spectrum["frequency_hz"].as_array().unwrap();
    assert_eq!(f.len(), 2000);
    assert!((f[0].as_f64().unwrap() - 0.011 * 2.0).abs() < 1e-15);
    assert_eq!(
        spectrum["vertical_acceleration_psd"]
            .as_array()
            .unwrap()
            .len(),
        2000
    );
    // The text form prints the same total.
    let text = roverdyn(&[
        "comfort",
        "examples/tower.toml",
        "--class",
        "C",
        "--speed",
        "2",
    ]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(
        text.contains(&format!("total weighted (k = 1): {total:.6} m/s²")),
        "{text}"
    );
    assert!(text.contains(doc["comfort"].as_str().unwrap()));
}

#[test]
fn comfort_refuses_bad_requests_in_one_line() {
    for (args, needle) in [
        (
            vec!["--class", "Z", "--speed", "2"],
            "--class: `class` must be one of A, B, C, D, E, F, G, H, got \"Z\"",
        ),
        (
            vec!["--class", "C", "--speed", "-2"],
            "--speed: must be > 0 m/s, got -2",
        ),
        (
            vec!["--class", "C", "--speed", "2", "--correlation", "1.5"],
            "--correlation: must be in [0, 1], got 1.5",
        ),
        (
            vec!["--class", "C", "--speed", "2", "--point", "1,2"],
            "'--point <POINT>': expected x,y,z",
        ),
        (
            vec!["--class", "C", "--speed", "2", "--body", "tower"],
            "--body tower needs a [tower] table",
        ),
        (
            vec!["--class", "C", "--speed", "2", "--frequencies", "1"],
            "the frequency grid needs 2 to 1000000 points",
        ),
    ] {
        let mut all = vec!["comfort", "examples/paper.toml"];
        all.extend(args.iter());
        let out = roverdyn(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        assert!(out.stdout.is_empty());
        let message = String::from_utf8(out.stderr).unwrap();
        assert!(message.contains(needle), "{all:?}: {message}");
        assert_eq!(message.trim_end().lines().count(), 1, "{message}");
    }
}

/// `simulate --point --weighted`: the point's accelerations are its small-angle map of q'', the
/// weighted columns are the digital ISO 2631-1 filters of those, and a streamed run writes the
/// same text as a whole one.
#[test]
fn simulate_point_columns_are_the_points_weighted_accelerations() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("point.csv");
    let args = [
        "simulate",
        "examples/tower.toml",
        "--road",
        "iso8608",
        "--class",
        "C",
        "--speed",
        "2",
        "--duration",
        "20",
        "--point",
        "0.06,0.45,0.1",
        "--weighted",
    ];
    let whole = roverdyn(&args);
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let mut streamed_args = args.to_vec();
    streamed_args.extend(["--output", path.to_str().unwrap()]);
    let streamed = roverdyn(&streamed_args);
    assert!(streamed.status.success());
    assert_eq!(
        std::fs::read(&path).unwrap(),
        whole.stdout,
        "streamed = whole"
    );
    let (header, rows) = read_csv(&path);
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(
        header[header.len() - 6..],
        [
            "point_acc_vertical",
            "point_acc_longitudinal",
            "point_acc_lateral",
            "point_acc_vertical_wk",
            "point_acc_longitudinal_wd",
            "point_acc_lateral_wd"
        ]
    );
    // The tower's frame: origin B = (0.05, 0.12, 0), carried horizontally by the platform.
    let (yw, tw, pw, t, p) = (
        column("y_w_ddot"),
        column("theta_w_ddot"),
        column("phi_w_ddot"),
        column("theta_ddot"),
        column("phi_ddot"),
    );
    let (vertical, longitudinal, lateral) = (
        column("point_acc_vertical"),
        column("point_acc_longitudinal"),
        column("point_acc_lateral"),
    );
    for r in &rows {
        let v = r[yw] + (0.06 - 0.05) * r[tw] - 0.1 * r[pw];
        let x = -0.12 * r[t] - (0.45 - 0.12) * r[tw];
        let z = 0.12 * r[p] + (0.45 - 0.12) * r[pw];
        for (got, want) in [(r[vertical], v), (r[longitudinal], x), (r[lateral], z)] {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
    }
    let series = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
    use roverdyn::comfort::{WD, WK};
    for (filter, from, to) in [
        (WK, vertical, column("point_acc_vertical_wk")),
        (WD, longitudinal, column("point_acc_longitudinal_wd")),
        (WD, lateral, column("point_acc_lateral_wd")),
    ] {
        let expected = filter.digital(1000.0).filter(&series(from));
        for (got, want) in series(to).iter().zip(&expected) {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
    }
    let out = roverdyn(&["simulate", "examples/paper.toml", "--weighted"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--point x,y,z"));
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--point",
        "0,0,0",
        "--body",
        "tower",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--body tower needs a [tower] table"));
}

#[test]
fn comfort_plot_draws_the_weighted_spectra() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (svg_path, png_path) = (dir.join("comfort.svg"), dir.join("comfort.png"));
    for path in [&svg_path, &png_path] {
        let out = roverdyn(&[
            "comfort",
            "examples/tower.toml",
            "--class",
            "C",
            "--speed",
            "2",
            "--format",
            "json",
            "--plot",
            path.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("stdout stays JSON");
    }
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    for text in [
        "vertical (Wk)",
        "longitudinal (Wd)",
        "lateral (Wd)",
        "f [Hz]",
        "tower.toml — ISO 8608 class C at 2 m/s",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let (w, h, inked) = decode_png(&png_path);
    assert_eq!((w, h), svg_size(&svg));
    assert!(inked > 0.2);
}

/// `check`: exit 1 with the report when a limit fails, 0 when all pass, 2 for a bad limits
/// file; the values are the analyses' own (the damping check is the smallest ζ of `modal`).
#[test]
fn check_exit_codes_and_values() {
    let out = roverdyn(&["check", "examples/paper.toml", "--format", "json"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["pass"], false);
    let checks = doc["checks"].as_array().unwrap();
    for c in checks {
        let keys: Vec<&str> = c.as_object().unwrap().keys().map(String::as_str).collect();
        // The ride checks add whether they are inside the linear range.
        if c["name"].as_str().unwrap().starts_with("ride ") {
            assert_eq!(
                keys,
                ["name", "value", "limit", "pass", "detail", "linear_valid"]
            );
        } else {
            assert_eq!(keys, ["name", "value", "limit", "pass", "detail"]);
        }
    }
    let value = |name: &str| {
        checks
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("{name}"))["value"]
            .as_f64()
            .unwrap()
    };
    let modal = roverdyn(&["modal", "examples/paper.toml", "--format", "json"]);
    let modal: serde_json::Value = serde_json::from_slice(&modal.stdout).unwrap();
    let zeta = modal["damped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["zeta"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(
        (value("damping") - zeta).abs() < 1e-12,
        "the paper's ζ ≈ 0.028"
    );
    let omega: Vec<f64> = modal["undamped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["omega"].as_f64().unwrap())
        .collect();
    let gap = omega
        .windows(2)
        .map(|w| (w[1] - w[0]) / w[0])
        .fold(f64::INFINITY, f64::min);
    assert!((value("separation") - gap).abs() < 1e-12);
    assert!((value("static sag") - 0.005473).abs() < 1e-6);

    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let lenient = dir.join("lenient.toml");
    std::fs::write(
        &lenient,
        "min_separation = 0.05\nmin_damping = 0.01\n[ride]\nspeed = [0.5, 1.0]\npoints = 3\nclass = \"A\"\nmax_weighted_rms = 5.0\nmax_lift_ratio = 2.0\n",
    )
    .unwrap();
    let out = roverdyn(&[
        "check",
        "examples/paper.toml",
        "--limits",
        lenient.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("all checks pass"));

    // A band holding ω03 = 29.81 rad/s = 4.744 Hz fails and names the mode.
    let band = dir.join("band.toml");
    std::fs::write(
        &band,
        "[[band]]\nname = \"tower\"\nfrom_hz = 4.5\nto_hz = 5.0\n",
    )
    .unwrap();
    let out = roverdyn(&[
        "check",
        "examples/paper.toml",
        "--limits",
        band.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().find(|l| l.contains("band tower")).unwrap();
    assert!(
        line.contains("FAIL") && line.contains("f_1 = 4.7444 Hz") && line.contains("inside"),
        "{line}"
    );

    for (body, needle) in [
        (
            "min_damping = -1\n",
            "min_damping: must be finite and >= 0, got -1",
        ),
        ("zz = 1\n", "unknown field `zz`"),
        (
            "[ride]\nspeed = [3, 1]\n",
            "ride.speed: needs 0 < FROM <= TO m/s, got [3, 1]",
        ),
        (
            "[[band]]\nname = \"b\"\nfrom_hz = 5\nto_hz = 4\n",
            "band 1: needs 0 <= from_hz < to_hz",
        ),
        (
            "[ride]\nmax_weighted_rms = \"high\"\n",
            "ride.max_weighted_rms: invalid type",
        ),
        // The limits file's key, not a flag the command does not have.
        (
            "[ride]\nclass = \"Z\"\n",
            "bad-limits.toml: ride.class: `class` must be one of A, B, C",
        ),
    ] {
        let bad = dir.join("bad-limits.toml");
        std::fs::write(&bad, body).unwrap();
        let out = roverdyn(&[
            "check",
            "examples/paper.toml",
            "--limits",
            bad.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{body}");
        assert!(out.stdout.is_empty());
        let message = String::from_utf8(out.stderr).unwrap();
        assert!(
            message.contains(needle) && message.contains("bad-limits.toml"),
            "{body}: {message}"
        );
    }
}

#[test]
fn sensitivity_json_keeps_its_keys() {
    let out = roverdyn(&["sensitivity", "examples/tower.toml", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = doc
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(keys, ["parameters", "d_omega", "d_zeta", "d_re", "d_im"]);
    let parameters = doc["parameters"].as_array().unwrap();
    assert!(parameters.iter().any(|p| p == "tower.mount.w1.stiffness"));
    for key in ["d_omega", "d_zeta", "d_re", "d_im"] {
        let rows = doc[key].as_array().unwrap();
        assert_eq!(rows.len(), 6, "{key}: one row per mode");
        assert!(
            rows.iter()
                .all(|r| r.as_array().unwrap().len() == parameters.len())
        );
    }
    let bad = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad-model.toml");
    std::fs::write(&bad, "[body]\nmass = \"heavy\"\n").unwrap();
    let out = roverdyn(&["sensitivity", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

/// `tune`: the dampers of the paper platform raised until every mode has ζ ≥ 0.2, by the
/// smallest change; the written model passes `check`; an impossible limit exits 1 and writes
/// nothing; a free key that matches nothing exits 2.
#[test]
fn tune_json_is_the_text_reports_numbers_and_names_the_file_it_wrote() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let tuned = dir.join("tuned-json.toml");
    let _ = std::fs::remove_file(&tuned);
    let args = |format: &str, output: &Path| {
        roverdyn(&[
            "tune",
            "examples/paper.toml",
            "--limits",
            "examples/damping.toml",
            "--free",
            "examples/free.toml",
            "--output",
            output.to_str().unwrap(),
            "--format",
            format,
        ])
    };
    let out = args("json", &tuned);
    assert_eq!(out.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["pass"], true);
    assert_eq!(doc["output"], tuned.to_str().unwrap());
    assert!(tuned.exists());
    let parameters = doc["parameters"].as_array().unwrap();
    assert_eq!(parameters.len(), 6, "every suspension's damping");
    for (i, p) in parameters.iter().enumerate() {
        assert_eq!(p["key"], format!("suspension.{}.damping", i + 1));
        assert_eq!(p["group"], 1);
        assert_eq!(p["before"], 80.0);
        assert_eq!(p["after"], parameters[0]["after"]);
    }
    // The document's numbers are the text report's (six digits there).
    let text =
        String::from_utf8_lossy(&args("text", &dir.join("tuned-text.toml")).stdout).into_owned();
    let after = parameters[0]["after"].as_f64().unwrap();
    assert!(text.contains(&format!("-> {after:>14.6}")), "{text}");
    assert_eq!(doc["before"]["pass"], false);
    assert_eq!(doc["after"]["pass"], true);
    let evaluations = doc["evaluations"].as_u64().unwrap();
    assert!(
        text.contains(&format!("({evaluations} evaluations)")),
        "{text}"
    );
    // A failed tune writes nothing, says so with `output` null, and exits 1.
    let impossible = dir.join("impossible-json.toml");
    std::fs::write(
        &impossible,
        "min_damping = 0.99\n[ride]\npoints = 2\nspeed = [0.5, 1.0]\n",
    )
    .unwrap();
    let missing = dir.join("not-written-json.toml");
    let _ = std::fs::remove_file(&missing);
    let out = roverdyn(&[
        "tune",
        "examples/paper.toml",
        "--limits",
        impossible.to_str().unwrap(),
        "--free",
        "examples/free.toml",
        "--output",
        missing.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["pass"], false);
    assert!(doc["output"].is_null());
    assert!(!missing.exists());
}

#[test]
fn tune_meets_the_limits_with_the_smallest_change() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let tuned = dir.join("tuned.toml");
    let _ = std::fs::remove_file(&tuned);
    let out = roverdyn(&[
        "tune",
        "examples/paper.toml",
        "--limits",
        "examples/damping.toml",
        "--free",
        "examples/free.toml",
        "--output",
        tuned.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let check = roverdyn(&[
        "check",
        tuned.to_str().unwrap(),
        "--limits",
        "examples/damping.toml",
        "--format",
        "json",
    ]);
    assert_eq!(check.status.code(), Some(0), "the tuned model passes check");
    let doc: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    let damping = doc["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "damping")
        .unwrap()["value"]
        .as_f64()
        .unwrap();
    // The smallest change: ζ lands on its limit, not beyond it.
    assert!((0.2..0.2005).contains(&damping), "{damping}");

    let impossible = dir.join("impossible.toml");
    std::fs::write(
        &impossible,
        "min_damping = 0.99\n[ride]\npoints = 2\nspeed = [0.5, 1.0]\n",
    )
    .unwrap();
    let missing = dir.join("not-written.toml");
    let _ = std::fs::remove_file(&missing);
    let out = roverdyn(&[
        "tune",
        "examples/paper.toml",
        "--limits",
        impossible.to_str().unwrap(),
        "--free",
        "examples/free.toml",
        "--output",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stdout)
            .contains("no design within the bounds passes: damping")
    );
    assert!(!missing.exists());

    let free = dir.join("free-bad.toml");
    std::fs::write(
        &free,
        "[[free]]\nkeys = [\"suspension.*.springiness\"]\nmin = 1.0\nmax = 2.0\n",
    )
    .unwrap();
    let out = roverdyn(&[
        "tune",
        "examples/paper.toml",
        "--free",
        free.to_str().unwrap(),
        "--output",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    // The free-parameter file and its group are named, the model file not (twice or at all).
    assert!(
        message.contains(
            "free-bad.toml: free 1: `suspension.*.springiness`: no parameter of the model matches"
        ),
        "{message}"
    );
    assert!(!message.contains("paper.toml"), "{message}");
    assert!(out.stdout.is_empty());

    // One parameter in two groups is refused, naming the later group.
    std::fs::write(
        &free,
        "[[free]]\nkeys = [\"suspension.*.damping\"]\nmin = 10.0\nmax = 5000.0\n\
         [[free]]\nkeys = [\"suspension.1.damping\"]\nmin = 10.0\nmax = 5000.0\n",
    )
    .unwrap();
    let out = roverdyn(&[
        "tune",
        "examples/paper.toml",
        "--free",
        free.to_str().unwrap(),
        "--output",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("free-bad.toml: free 2: `suspension.1.damping` is in free 1 already")
    );
}

/// `report` over a tower envelope of extreme ranges: the report's map keeps to its point cap
/// (it panicked on a capacity overflow for ±1e300, and ran for minutes for 0..1e7 in steps of
/// 1e6).
#[test]
fn report_map_keeps_to_its_point_cap_on_extreme_envelopes() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    for (i, envelope) in [
        "azimuth_deg = [-1e300, 1e300]\nstep_deg = 1e299\n",
        "azimuth_deg = [0.0, 1e7]\nstep_deg = 1e6\n",
    ]
    .iter()
    .enumerate()
    {
        let limits = dir.join(format!("envelope-{i}.toml"));
        std::fs::write(
            &limits,
            format!("[ride]\npoints = 1\n[tower_envelope]\n{envelope}"),
        )
        .unwrap();
        let page = dir.join(format!("envelope-{i}.html"));
        let out = roverdyn(&[
            "report",
            "examples/tower.toml",
            "--limits",
            limits.to_str().unwrap(),
            "--output",
            page.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{envelope}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let html = std::fs::read_to_string(&page).unwrap();
        assert!(html.contains("over the tower's envelope"), "{envelope}");
    }
}

/// `report`: one self-contained page with every section, its figures inline.
#[test]
fn report_is_one_self_contained_page() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    for (model, svgs, map) in [
        ("examples/tower.toml", 4, true),
        ("examples/paper.toml", 3, false),
    ] {
        let path = dir.join("report.html");
        let out = roverdyn(&["report", model, "--output", path.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let html = std::fs::read_to_string(&path).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
        for heading in [
            "1. Model",
            "2. Static equilibrium",
            "3. Analysis I",
            "4. Analysis II",
            "5. Mode shapes",
            "6. Frequency response",
            "8. Comfort against speed",
            "9. Design check",
        ] {
            assert!(html.contains(heading), "{model}: {heading}");
        }
        assert_eq!(
            html.contains("7. Natural frequencies over the tower"),
            map,
            "{model}"
        );
        // Both examples ride at a height: the load transfer's tables, limits' numbers.
        assert!(html.contains("10. Manoeuvres: load transfer"), "{model}");
        let limits = roverdyn(&["limits", model, "--format", "json"]);
        let limits: serde_json::Value = serde_json::from_slice(&limits.stdout).unwrap();
        let braking = limits["braking"]["limit"].as_f64().unwrap();
        assert!(html.contains(&format!("<td>{braking:.4}</td>")), "{model}");
        assert_eq!(html.matches("<svg ").count(), svgs, "{model}");
        // Nothing is loaded from elsewhere (the SVG namespace is a name, not a load).
        let page = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        for external in [
            "src=", "http://", "https://", "<link", "<script", "url(http",
        ] {
            assert!(!page.contains(external), "{model}: {external}");
        }
        assert!(
            html.contains("class=\"fail\">FAIL"),
            "the examples fail some default limits"
        );
    }
    // Angles are shown as written: 30° in the file is not 29.999999999999996° after the
    // radian round trip, in the report, `modal`'s JSON and `map`'s default grid.
    let model = dir.join("tower_30.toml");
    let text = std::fs::read_to_string(root().join("examples/tower.toml")).unwrap();
    std::fs::write(
        &model,
        text.replace("azimuth_deg = 0.0 ", "azimuth_deg = 30.0")
            .replace("elevation_deg = 0.0 ", "elevation_deg = 10.0"),
    )
    .unwrap();
    let model = model.to_str().unwrap();
    let path = dir.join("report_30.html");
    let out = roverdyn(&["report", model, "--output", path.to_str().unwrap()]);
    assert!(out.status.success());
    let html = std::fs::read_to_string(&path).unwrap();
    assert!(html.contains("azimuth 30°, elevation 10°"), "{html}");
    let modal: serde_json::Value =
        serde_json::from_slice(&roverdyn(&["modal", model, "--format", "json"]).stdout).unwrap();
    assert_eq!(modal["tower"]["azimuth_deg"], serde_json::json!(30.0));
    let map = String::from_utf8(roverdyn(&["map", model]).stdout).unwrap();
    assert!(map.lines().nth(1).unwrap().starts_with("30,10,"), "{map}");
}

/// The fuzzing campaign found a dopri5 run heading for ~10¹⁴ steps (it computed for hours):
/// the number of steps is bounded, so such a run ends with exit 2 and a message saying why.
#[test]
fn dopri5_work_is_bounded() {
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--method",
        "dopri5",
        "--duration",
        "0.002",
        "--road",
        "harmonic",
        "--amplitude",
        "0.02",
        "--omega",
        "1e9",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let message = String::from_utf8(out.stderr).unwrap();
    assert!(
        message.contains("dopri5 took more than 1002000 steps"),
        "{message}"
    );
}

/// An output path that is a named pipe (as `/dev/null` or `/dev/stdout` are devices) is
/// written in place, streamed or whole, and stays a pipe; renaming a temporary over it would
/// replace it by a regular file. A symbolic link is followed: the file it names gets the
/// output and the link stays a link.
#[cfg(unix)]
#[test]
fn devices_pipes_and_links_are_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = std::env::temp_dir().join(format!("roverdyn-special-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("pipe.csv");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let runs: [&[&str]; 2] = [
        &["simulate", "examples/paper.toml", "--duration", "0.05"],
        &["frf", "examples/paper.toml", "--points", "20"],
    ];
    for args in runs {
        let path = fifo.clone();
        let reader = std::thread::spawn(move || std::fs::read_to_string(path).unwrap());
        let mut all = args.to_vec();
        all.extend(["--output", fifo.to_str().unwrap()]);
        let out = roverdyn(&all);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        // Checked before joining: a replaced pipe would leave the reader waiting forever.
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "{args:?} replaced the pipe");
        let text = reader.join().unwrap();
        assert!(text.lines().count() > 10, "{args:?}: {text}");
    }
    let real = dir.join("real.csv");
    let link = dir.join("link.csv");
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--duration",
        "0.05",
        "--output",
        link.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert!(std::fs::read_to_string(&real).unwrap().starts_with("t,"));
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 3, "a temporary was left: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The rows of the JSON matrix `doc[key]` (a list of lists of numbers).
fn matrix_of(doc: &Value, key: &str) -> Vec<Vec<f64>> {
    doc[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// `export`: A's eigenvalues are `modal`'s damped eigenvalues (both members of each pair), and
/// on a free run the point-acceleration rows C x (u = 0) reproduce `simulate --point`'s
/// columns, sample by sample.
#[test]
fn exported_state_space_matches_modal_and_simulate() {
    for model in ["examples/paper.toml", "examples/tower.toml"] {
        let out = roverdyn(&["export", model]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
        let (a, c) = (matrix_of(&doc, "A"), matrix_of(&doc, "C"));
        let n2 = a.len();
        let eig = nalgebra::DMatrix::from_fn(n2, n2, |i, j| a[i][j]).complex_eigenvalues();
        let modal = roverdyn(&["modal", model, "--format", "json"]);
        let modal: Value = serde_json::from_slice(&modal.stdout).unwrap();
        for d in modal["damped"].as_array().unwrap() {
            let s = nalgebra::Complex::new(d["re"].as_f64().unwrap(), d["im"].as_f64().unwrap());
            let nearest = eig
                .iter()
                .map(|e| (e - s).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1e-9 * s.norm(),
                "{model}: {s} not among A's eigenvalues"
            );
        }
        // A free run from a bounce displacement: no road, so y = C x.
        let sim = roverdyn(&[
            "simulate",
            model,
            "--duration",
            "0.05",
            "--initial",
            "y=0.01",
            "--point",
            "0.1,0.3,-0.2",
            "--body",
            "platform",
        ]);
        assert_eq!(sim.status.code(), Some(0));
        let export = roverdyn(&[
            "export",
            model,
            "--point",
            "0.1,0.3,-0.2",
            "--body",
            "platform",
        ]);
        let doc: Value = serde_json::from_slice(&export.stdout).unwrap();
        let c_point = matrix_of(&doc, "C").split_off(c.len() - 3);
        let states: Vec<String> = doc["states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        let csv = String::from_utf8(sim.stdout).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let state_columns: Vec<usize> = states.iter().map(|s| column(s)).collect();
        let outputs = [
            "point_acc_vertical",
            "point_acc_longitudinal",
            "point_acc_lateral",
        ];
        for line in lines.step_by(10) {
            let row: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            for (k, name) in outputs.iter().enumerate() {
                let predicted: f64 = c_point[k]
                    .iter()
                    .zip(&state_columns)
                    .map(|(ck, &col)| ck * row[col])
                    .sum();
                let simulated = row[column(name)];
                assert!(
                    (predicted - simulated).abs() <= 1e-9 * (1.0 + simulated.abs()),
                    "{model} t = {}: {name} {predicted} vs {simulated}",
                    row[0]
                );
            }
        }
    }
}

/// Issue 18's messages: one line, shortest digits, the flag or key named, nothing accepted
/// silently. Each case failed before its fix.
#[test]
fn messages_are_one_line_with_the_shortest_digits_and_refuse_what_they_cannot_mean() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("messages");
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| -> String {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let paper = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let huge_limit = file("huge-limit.toml", "min_separation = 1e300\n");
    let huge_envelope = file(
        "huge-envelope.toml",
        "[tower_envelope]\nazimuth_deg = [-1e300, 1e300]\nstep_deg = 1.0\n",
    );
    let one_angle = file(
        "one-angle.toml",
        "[slew]\nazimuth_deg = [0.0]\nduration = 1.0\n",
    );
    let control = file(
        "control.toml",
        &paper.replacen("name = \"2\"", "name = \"2\\u001b[31m\"", 1),
    );
    let comma = file(
        "comma.toml",
        &paper.replacen("name = \"2\"", "name = \"a,b\"", 1),
    );
    let same = dir.join("same.svg");
    let same = same.to_str().unwrap();
    // (arguments, exit code, what stdout or stderr holds, what it must not hold)
    let cases: Vec<(Vec<&str>, i32, &str, &str)> = vec![
        (
            vec!["check", "examples/paper.toml", "--limits", &huge_limit],
            1,
            ">= 1e300 ",
            "00000000000",
        ),
        (
            vec!["check", "examples/tower.toml", "--limits", &huge_envelope],
            2,
            "e302 grid points",
            "0000000000000000000",
        ),
        (
            vec![
                "comfort",
                "examples/paper.toml",
                "--class",
                "C",
                "--speed",
                "1e-300",
            ],
            0,
            "at 1e-300 m/s",
            "00000000000",
        ),
        (
            vec![
                "simulate",
                "examples/paper.toml",
                "--duration",
                "0.01",
                "--output",
                same,
                "--plot",
                same,
            ],
            2,
            "cannot both be written to one file",
            "No such file",
        ),
        (
            vec!["simulate", "examples/tower.toml", "--scenario", &one_angle],
            2,
            "slew.azimuth_deg: expected [FROM, TO] in degrees (two numbers), got 1 number",
            "untagged",
        ),
        (
            vec![],
            2,
            "error: roverdyn needs a command: modal, simulate",
            "Usage",
        ),
        (vec!["modal", &control], 2, "is not allowed", "\u{1b}"),
        (
            vec!["modal", &comma],
            2,
            "name \"a,b\" is not allowed",
            "omega",
        ),
        (
            vec![
                "simulate",
                "examples/tower.toml",
                "--slew",
                "",
                "--slew-duration",
                "1",
            ],
            2,
            "--slew: expected azimuth_deg=FROM:TO",
            "t,y",
        ),
        (
            vec![
                "simulate",
                "examples/tower.toml",
                "--slew",
                "azimuth_deg=0:90,azimuth_deg=0:10",
                "--slew-duration",
                "1",
            ],
            2,
            "--slew: `azimuth_deg` is given twice",
            "t,y",
        ),
        (
            vec!["simulate", "examples/paper.toml", "--initial", "y=1,y=2"],
            2,
            "--initial: `y` is given twice",
            "t,y",
        ),
    ];
    for (args, code, needle, absent) in cases {
        let out = roverdyn(&args);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
        let text = if code == 2 { &stderr } else { &stdout };
        assert!(text.contains(needle), "{args:?}: {text}");
        assert!(!text.contains(absent), "{args:?}: {text}");
        if code == 2 {
            assert!(stdout.is_empty(), "{args:?}");
            assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        }
    }
    assert!(!Path::new(same).exists());
}

/// A Newmark step so long that dt² K overflows has no step matrix: the message says so (it
/// said "`dt` must be finite and > 0, got 1e300", which 1e300 is), exit 2, nothing on stdout.
#[test]
fn a_newmark_step_whose_matrix_overflows_is_refused_for_what_it_is() {
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--method",
        "newmark",
        "--dt",
        "1e300",
        "--duration",
        "1e300",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("error: `dt` = 1e300 s: the implicit step's matrix M + gamma dt C + beta dt^2 K is not positive definite"),
        "{stderr}"
    );
    // The coarse-step warning names the step in shortest digits, not 301 of them.
    assert!(
        stderr.contains("warning: newmark with dt = 1e300 s takes"),
        "{stderr}"
    );
    // A step the run refuses gets its error alone, no accuracy warning beside it.
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--method",
        "newmark",
        "--dt",
        "inf",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "error: `dt` must be finite and > 0, got inf\n"
    );
}

/// `limits`: the JSON and the text carry the same numbers; the ride speed limit only with a
/// `[ride]` table; a model without `ground_height` and a centre above S are refused.
#[test]
fn limits_reports_the_unloading_accelerations_and_refuses_what_it_cannot_answer() {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = roverdyn(args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let doc = json(&["limits", "examples/paper.toml", "--format", "json"]);
    assert!(
        doc["ride_speed_limit"].is_null(),
        "no [ride] without a limits file"
    );
    let loads = doc["loads"].as_array().unwrap();
    assert_eq!(loads.len(), 6);
    let weight: f64 = loads.iter().map(|l| l["static"].as_f64().unwrap()).sum();
    assert!((weight - 144.0 * 9.81).abs() < 1e-9, "{weight}");
    let braking = doc["braking"]["limit"].as_f64().unwrap();
    let turns = doc["turns"].as_array().unwrap();
    assert_eq!(turns.len(), 4, "the default radii 5, 10, 20, 50 m");
    let lateral = doc["turning_right"]["limit"]
        .as_f64()
        .unwrap()
        .min(doc["turning_left"]["limit"].as_f64().unwrap());
    assert_eq!(turns[1]["radius"], 10.0);
    assert!((turns[1]["speed"].as_f64().unwrap() - (lateral * 10.0).sqrt()).abs() < 1e-12);
    let text = roverdyn(&["limits", "examples/paper.toml"]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains(&format!("braking        {braking:>9.4} m/s²")),
        "{text}"
    );
    let with_ride = json(&[
        "limits",
        "examples/tower.toml",
        "--limits",
        "examples/damping.toml",
        "--format",
        "json",
    ]);
    let ride = &with_ride["ride_speed_limit"];
    assert_eq!(ride["class"], "C");
    let speed = ride["speed"].as_f64().unwrap();
    assert!(speed > 0.1 && speed < 20.0, "{ride}");
    assert!(ride["check"].as_str().unwrap().starts_with("ride "));

    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let refused = |model: &str, extra: &[&str]| {
        let path = dir.join("limits-model.toml");
        std::fs::write(&path, model).unwrap();
        let mut args = vec!["limits", path.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = roverdyn(&args);
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let paper = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let bare = paper.replace("ground_height = 0.45", "");
    assert!(refused(&bare, &[]).contains("ground_height: the model has no [body] ground_height"));
    let high = paper.replace(
        "ground_height = 0.45",
        "ground_height = 0.45\nroll_centre_height = 0.5",
    );
    assert!(
        refused(&high, &[])
            .contains("`roll_centre_height` = 0.5 m must be below `ground_height` = 0.45 m"),
    );
    let orphan = bare.replace("[body]\n", "[body]\npitch_centre_height = 0.1\n");
    assert!(
        refused(&orphan, &[]).contains("`ground_height` is required with `pitch_centre_height`")
    );
    let limits = dir.join("limits-radius.toml");
    std::fs::write(&limits, "[manoeuvre]\nradius = [10.0, -5.0]\n").unwrap();
    let message = refused(&paper, &["--limits", limits.to_str().unwrap()]);
    assert!(
        message.contains("manoeuvre.radius 2: must be finite and > 0 m, got -5"),
        "{message}"
    );
}

/// `check`'s `[manoeuvre]` limits hold the model to `limits`' own numbers, and need the model's
/// ride height.
#[test]
fn check_holds_the_manoeuvre_limits_to_the_load_transfer() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let limits = dir.join("manoeuvre-limits.toml");
    std::fs::write(
        &limits,
        "[manoeuvre]\nmin_braking = 6.0\nmin_lateral = 4.0\n",
    )
    .unwrap();
    let out = roverdyn(&[
        "check",
        "examples/tower.toml",
        "--limits",
        limits.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1), "the braking limit fails");
    let check: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let value = |name: &str| {
        check["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()
            .clone()
    };
    let out = roverdyn(&["limits", "examples/tower.toml", "--format", "json"]);
    let limits_doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let braking = value("manoeuvre braking");
    assert_eq!(braking["value"], limits_doc["braking"]["limit"]);
    assert_eq!(braking["pass"], false);
    let lateral = value("manoeuvre lateral");
    let right = limits_doc["turning_right"]["limit"].as_f64().unwrap();
    let left = limits_doc["turning_left"]["limit"].as_f64().unwrap();
    assert_eq!(
        lateral["value"].as_f64().unwrap().to_bits(),
        right.min(left).to_bits()
    );
    assert_eq!(lateral["pass"], true);
    // Without ground_height the model cannot answer: refused, naming the key.
    let model = dir.join("no-height.toml");
    let text = std::fs::read_to_string(root().join("examples/paper.toml"))
        .unwrap()
        .replace("ground_height = 0.45", "");
    std::fs::write(&model, text).unwrap();
    let out = roverdyn(&[
        "check",
        model.to_str().unwrap(),
        "--limits",
        limits.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("ground_height: the model has no [body] ground_height"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
