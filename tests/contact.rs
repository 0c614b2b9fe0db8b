//! `simulate --contact` and the model's contact and travel keys through the binary: the
//! contract's columns, the summary line, the flag over the model, and bad input refused.

// The contact columns are 0 or 1 exactly, and an airborne force exactly 0: compared as such.
#![allow(clippy::float_cmp)]

mod cli_support;
use cli_support::*;

const DROP: [&str; 7] = [
    "simulate",
    "examples/paper.toml",
    "--initial",
    "y=0.03",
    "--duration",
    "0.5",
    "--contact",
];

fn column<'a>(
    header: &[String],
    rows: &'a [Vec<f64>],
    name: &str,
) -> impl Iterator<Item = f64> + 'a {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(move |r| r[i])
}

/// The paper platform dropped from 3 cm: dopri5 by default, one `contact_<label>` column per
/// suspension after today's, 1 exactly while compressed, and no tensile force then or ever
/// (absolute forces: 0 while airborne).
#[test]
fn a_drop_has_contact_columns_and_never_pulls_on_the_road() {
    let mut args = DROP.to_vec();
    args.extend(["unilateral", "--absolute"]);
    let (header, rows) = csv(&args);
    let (bilateral, _) = csv(&["simulate", "examples/paper.toml", "--duration", "0.01"]);
    assert_eq!(
        header[..bilateral.len()],
        bilateral[..],
        "today's columns first"
    );
    let added: Vec<&str> = header[bilateral.len()..]
        .iter()
        .map(String::as_str)
        .collect();
    assert_eq!(
        added,
        [
            "contact_1",
            "contact_2",
            "contact_3",
            "contact_4",
            "contact_5",
            "contact_6"
        ]
    );
    for label in 1..=6 {
        let contact: Vec<f64> = column(&header, &rows, &format!("contact_{label}")).collect();
        let force: Vec<f64> = column(&header, &rows, &format!("force_{label}")).collect();
        let deflection: Vec<f64> = column(&header, &rows, &format!("deflection_{label}")).collect();
        assert!(contact.contains(&0.0) && contact.contains(&1.0), "{label}");
        for ((c, f), d) in contact.iter().zip(&force).zip(&deflection) {
            assert!(*f >= 0.0, "suspension {label}: tensile force {f} N");
            // Compressed (absolute deflection < 0) exactly where the column says so.
            assert_eq!(
                *c == 1.0,
                *d < 0.0,
                "suspension {label}: contact {c} at deflection {d}"
            );
            if *c == 0.0 {
                assert_eq!(*f, 0.0, "suspension {label}: a force while airborne");
            }
        }
    }
    // Starting 3 cm up, above the 5 mm sag: every suspension starts in the air.
    assert!((1..=6).all(|l| column(&header, &rows, &format!("contact_{l}")).next() == Some(0.0)));
}

/// While the contact holds (a 1 mm bump) the unilateral run prints the bilateral one's
/// numbers, digit for digit, plus its contact columns (all 1).
#[test]
fn unilateral_prints_the_bilateral_run_while_every_contact_holds() {
    let base = [
        "simulate",
        "examples/paper.toml",
        "--road",
        "bump",
        "--height",
        "0.001",
        "--length",
        "0.3",
        "--speed",
        "1",
        "--duration",
        "2",
        "--method",
        "dopri5",
    ];
    let (h1, r1) = csv(&base);
    let mut args = base.to_vec();
    args.extend(["--contact", "unilateral"]);
    let (h2, r2) = csv(&args);
    assert_eq!(h2[..h1.len()], h1[..]);
    for (a, b) in r1.iter().zip(&r2) {
        assert_eq!(a[..], b[..h1.len()]);
        assert!(b[h1.len()..].iter().all(|c| *c == 1.0));
    }
}

/// The `--output` summary says how often and how long each element flew.
#[test]
fn the_summary_says_how_long_each_wheel_flew() {
    let out_path =
        std::env::temp_dir().join(format!("roverdyn-contact-{}.csv", std::process::id()));
    let out_arg = out_path.to_string_lossy().to_string();
    let mut args = DROP.to_vec();
    args.extend(["unilateral", "--output", &out_arg]);
    let out = roverdyn(&args);
    let _ = std::fs::remove_file(&out_path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().nth(1).unwrap_or_default();
    assert!(line.starts_with("contact: 1 lost the road "), "{text}");
    for label in 1..=6 {
        assert!(line.contains(&format!("{label} lost the road ")), "{line}");
    }
    assert!(
        line.contains("airborne") && line.contains("longest"),
        "{line}"
    );
}

/// A model's `[environment] contact` and travel keys, and `--contact` over them.
#[test]
fn the_flag_overrides_the_models_contact_keys() {
    let dir = std::env::temp_dir().join(format!("roverdyn-contact-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let unilateral = format!("{model}\n[environment]\ncontact = \"unilateral\"\n");
    let path = dir.join("unilateral.toml");
    // (The example may have its own [environment]: then merge the key into it.)
    let text = if model.contains("[environment]") {
        model.replacen(
            "[environment]",
            "[environment]\ncontact = \"unilateral\"",
            1,
        )
    } else {
        unilateral
    };
    std::fs::write(&path, text).unwrap();
    let p = path.to_string_lossy().to_string();
    let (header, _) = csv(&["simulate", &p, "--initial", "y=0.03", "--duration", "0.1"]);
    assert!(header.iter().any(|h| h == "contact_1"), "{header:?}");
    let (header, rows) = csv(&[
        "simulate",
        &p,
        "--initial",
        "y=0.03",
        "--duration",
        "0.1",
        "--contact",
        "bilateral",
    ]);
    assert!(
        !header.iter().any(|h| h.starts_with("contact_")),
        "{header:?}"
    );
    // Bilateral again: the exact method is the default and the suspension pulls.
    let force: Vec<f64> = column(&header, &rows, "force_1").collect();
    assert!(force.iter().any(|f| *f < 0.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bad input: exit 2, one line naming the key or flag and the value, nothing on stdout.
#[test]
fn bad_contact_input_is_refused_with_one_line() {
    let dir = std::env::temp_dir().join(format!("roverdyn-contact-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let first =
        |keys: &str| model.replacen("[[suspension]]", &format!("[[suspension]]\n{keys}"), 1);
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "sticky",
            first("contact = \"sticky\""),
            &["suspension 1", "contact", "sticky"],
        ),
        (
            "incomplete",
            first("travel_extension = 0.05\ntravel_compression = 0.05"),
            &["`stop_stiffness` is required with `travel_extension`"],
        ),
        (
            "zero travel",
            first("travel_extension = 0\ntravel_compression = 0.05\nstop_stiffness = 1e6"),
            &["`travel_extension` must be > 0, got 0 m"],
        ),
        (
            "negative stop",
            first("travel_extension = 0.05\ntravel_compression = 0.05\nstop_stiffness = -1"),
            &["`stop_stiffness` must be > 0, got -1 N/m"],
        ),
        (
            "exact with stops",
            first("travel_extension = 0.05\ntravel_compression = 0.05\nstop_stiffness = 1e6"),
            &["--method exact", "linear system"],
        ),
    ];
    for (name, text, wanted) in cases {
        let path = dir.join(format!("{}.toml", name.replace(' ', "_")));
        std::fs::write(&path, text).unwrap();
        let p = path.to_string_lossy().to_string();
        let out = roverdyn(&["simulate", &p, "--duration", "0.1", "--method", "exact"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(out.stdout.is_empty(), "{name}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
        for w in wanted {
            assert!(stderr.contains(w), "{name}: {stderr} lacks {w}");
        }
    }
    let out = roverdyn(&[
        "simulate",
        "examples/paper.toml",
        "--contact",
        "unilateral",
        "--method",
        "exact",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--method exact"));
    // A slew with contacts, every method but exact.
    for method in ["dopri5", "rk4", "newmark"] {
        let out = roverdyn(&[
            "simulate",
            "examples/tower.toml",
            "--contact",
            "unilateral",
            "--slew",
            "azimuth_deg=0:90",
            "--slew-duration",
            "0.5",
            "--duration",
            "1",
            "--method",
            method,
            "--initial",
            "y=0.03,y_w=0.03",
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `check`'s `[ride] time_domain = true`: the time-domain checks beside the frequency
/// domain's, their JSON entries marked, and bad values refused naming the key.
#[test]
fn check_rides_in_the_time_domain() {
    let dir = std::env::temp_dir().join(format!("roverdyn-check-td-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let limits = |extra: &str| {
        let path = dir.join("limits.toml");
        std::fs::write(
            &path,
            format!(
                "[ride]\nspeed = [2.0, 2.0]\npoints = 1\ntime_domain = true\nduration = 20\n{extra}"
            ),
        )
        .unwrap();
        path.to_string_lossy().to_string()
    };
    let path = limits("max_airborne = 0.9\nmax_weighted_rms = 10.0\n");
    let out = roverdyn(&[
        "check",
        "examples/tower.toml",
        "--limits",
        &path,
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let checks = doc["checks"].as_array().unwrap();
    let find = |name: &str| {
        checks
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let airborne = find("ride airborne (time domain)");
    let fraction = airborne["value"].as_f64().unwrap();
    assert!(fraction > 0.1 && fraction < 0.9, "{fraction}");
    assert_eq!(airborne["pass"], true);
    assert_eq!(airborne["time_domain"], true);
    assert!(airborne.get("linear_valid").is_none());
    let weighted = find("ride weighted_rms (time domain)");
    assert!(weighted["value"].as_f64().unwrap() > 0.5);
    assert_eq!(find("ride weighted_rms")["linear_valid"], false);
    for (extra, key) in [
        ("max_airborne = 2.0\n", "ride.max_airborne"),
        ("max_airborne = -0.1\n", "ride.max_airborne"),
    ] {
        let path = limits(extra);
        let out = roverdyn(&["check", "examples/tower.toml", "--limits", &path]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(out.stdout.is_empty());
        assert!(stderr.contains(key), "{stderr}");
    }
    let path = dir.join("limits.toml");
    std::fs::write(&path, "[ride]\ntime_domain = true\nduration = 0\n").unwrap();
    let out = roverdyn(&[
        "check",
        "examples/tower.toml",
        "--limits",
        &path.to_string_lossy(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ride.duration"));
    std::fs::remove_dir_all(&dir).unwrap();
}
