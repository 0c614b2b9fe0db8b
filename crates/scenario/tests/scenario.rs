//! The merge rules, the road builder and the result schemas, as a library user meets them.

use std::path::{Path, PathBuf};

use roverdyn::excitation::ObstacleShape;
use roverdyn::response::Method;
use roverdyn_scenario::{
    ExcitationTable, MethodName, ModalReport, Overrides, PerSuspension, RoadKind, RoadSpec,
    Scenario, ScenarioError, ScenarioFile, SimulateCsv, SimulationTable, Track,
};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn resolve(
    file: &ScenarioFile,
    path: Option<&Path>,
    flags: &Overrides,
) -> Result<Scenario, ScenarioError> {
    Scenario::resolve(file, path, flags, &mut Vec::new())
}

#[test]
fn a_flag_wins_over_the_file_and_the_files_paths_are_relative_to_it() {
    let path = examples().join("resonance.toml");
    let file = ScenarioFile::from_toml_file(&path).unwrap();
    let from_file = resolve(&file, Some(&path), &Overrides::default()).unwrap();
    // The file's model is relative to the file's folder.
    assert_eq!(from_file.model, examples().join("paper.toml"));
    assert_eq!(from_file.output, Some(examples().join("resonance.csv")));
    let flags = Overrides {
        dt: Some(0.002),
        method: Some(MethodName::Rk4),
        amplitude: Some(0.005),
        output: Some("elsewhere.csv".into()),
        ..Overrides::default()
    };
    let merged = resolve(&file, Some(&path), &flags).unwrap();
    assert_eq!(merged.options.method, Method::Rk4);
    assert!((merged.options.dt - 0.002).abs() < 1e-18);
    assert!((merged.options.duration - from_file.options.duration).abs() < 1e-18);
    // A flag's path is taken as given (relative to the working directory).
    assert_eq!(merged.output, Some(PathBuf::from("elsewhere.csv")));
    match (&from_file.road_spec, &merged.road_spec) {
        (
            RoadSpec::Harmonic { omega: a, .. },
            RoadSpec::Harmonic {
                amplitude,
                omega: b,
                ..
            },
        ) => {
            assert_eq!(amplitude, &vec![0.005; 6], "the flag sets every suspension");
            assert_eq!(a, b, "omega stays the file's");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn per_suspension_values_and_their_count() {
    let model = examples().join("paper.toml");
    let file = |amplitude| ScenarioFile {
        simulation: SimulationTable {
            model: Some(model.clone()),
            duration: Some(0.1),
            ..SimulationTable::default()
        },
        excitation: ExcitationTable {
            road: Some(RoadKind::Harmonic),
            amplitude: Some(amplitude),
            omega: Some(PerSuspension::One(30.0)),
            ..ExcitationTable::default()
        },
        slew: None,
        manoeuvre: None,
    };
    let many = vec![0.01, 0.0, 0.02, 0.0, 0.03, 0.0];
    let s = resolve(
        &file(PerSuspension::Many(many.clone())),
        None,
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(
        s.road_spec,
        RoadSpec::Harmonic {
            amplitude: many,
            omega: vec![30.0; 6],
            phase: vec![0.0; 6]
        }
    );
    let e = resolve(
        &file(PerSuspension::Many(vec![0.01, 0.02])),
        None,
        &Overrides::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::Count {
                expected: 6,
                got: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "--scenario: [excitation] amplitude must hold 6 values (one per suspension), got 2"
    );
}

#[test]
fn misplaced_and_missing_road_options_are_typed_errors() {
    let flags = Overrides {
        model: Some(examples().join("paper.toml")),
        road: Some(RoadKind::Bump),
        height: Some(0.05),
        ..Overrides::default()
    };
    let e = resolve(&ScenarioFile::default(), None, &flags).unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::Missing {
                road: "bump",
                option: "length"
            }
        ),
        "{e:?}"
    );
    let flags = Overrides {
        length: Some(0.3),
        speed: Some(2.0),
        track: Some(Track::Left),
        ..flags
    };
    let s = resolve(&ScenarioFile::default(), None, &flags).unwrap();
    assert!(matches!(
        s.road_spec,
        RoadSpec::Obstacle {
            shape: ObstacleShape::HalfSine,
            track: Track::Left,
            ..
        }
    ));
    assert_eq!(
        s.title(),
        "half-sine bump 0.05 m over 0.3 m at 2 m/s, left track only"
    );
    let flags = Overrides {
        class: Some("C".into()),
        ..flags
    };
    let e = resolve(&ScenarioFile::default(), None, &flags).unwrap_err();
    assert_eq!(e.to_string(), "--class does not apply to --road bump");
    // A file's key is held to the same rule as a flag.
    let file = ScenarioFile {
        excitation: ExcitationTable {
            road: Some(RoadKind::Harmonic),
            amplitude: Some(PerSuspension::One(0.01)),
            omega: Some(PerSuspension::One(30.0)),
            height: Some(0.05),
            ..ExcitationTable::default()
        },
        ..ScenarioFile::default()
    };
    let flags = Overrides {
        model: Some(examples().join("paper.toml")),
        ..Overrides::default()
    };
    let e = resolve(&file, Some(Path::new("run.toml")), &flags).unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::MisplacedKey {
                road: "harmonic",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "run.toml: [excitation] height does not apply to road harmonic"
    );
}

#[test]
fn the_library_enforces_a_profiles_coverage() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let profile = dir.join("short-road.csv");
    std::fs::write(&profile, "distance,left,right\n-2,0,0\n3,0.01,0\n").unwrap();
    let spec = RoadSpec::Profile {
        path: profile.clone(),
        speed: 1.0,
    };
    let platform = roverdyn::model::Platform::paper();
    assert!(spec.build(&platform, 1.0, None).is_ok());
    // Ten seconds at 1 m/s take the front suspension to 10.75 m: beyond the profile's end.
    let Err(e) = spec.build(&platform, 10.0, None) else {
        panic!("a profile too short for the run was accepted")
    };
    assert!(matches!(e, ScenarioError::Profile { .. }), "{e:?}");
    assert!(e.to_string().contains("short-road.csv"), "{e}");
}

#[test]
fn a_files_tolerance_under_a_method_flag_is_a_warning_else_an_error() {
    let file = ScenarioFile {
        simulation: SimulationTable {
            model: Some(examples().join("paper.toml")),
            duration: Some(0.1),
            method: Some(MethodName::Newmark),
            rtol: Some(1e-6),
            ..SimulationTable::default()
        },
        ..ScenarioFile::default()
    };
    let e = resolve(&file, Some(Path::new("run.toml")), &Overrides::default()).unwrap_err();
    assert!(matches!(e, ScenarioError::Tolerance { .. }), "{e:?}");
    let mut warnings = Vec::new();
    let flags = Overrides {
        method: Some(MethodName::Exact),
        ..Overrides::default()
    };
    Scenario::resolve(&file, Some(Path::new("run.toml")), &flags, &mut warnings).unwrap();
    assert_eq!(
        warnings,
        [
            "run.toml: [simulation] `rtol` sets dopri5's tolerance, but the method is exact (a fixed step); it is ignored"
        ]
    );
}

#[test]
fn streamed_and_whole_csv_are_the_same_text() {
    let flags = Overrides {
        model: Some(examples().join("tower.toml")),
        duration: Some(12.0),
        road: Some(RoadKind::Iso8608),
        class: Some("C".into()),
        speed: Some(2.0),
        energy: true,
        absolute: true,
        ..Overrides::default()
    };
    let s = resolve(&ScenarioFile::default(), None, &flags).unwrap();
    let csv = SimulateCsv {
        platform: &s.platform,
        layout: &s.layout,
        system: &s.system,
        absolute: s.absolute,
        energy: s.energy,
        point: None,
        manoeuvre: None,
    };
    let response = roverdyn::response::simulate(&s.system, s.road.as_ref(), &s.options).unwrap();
    let whole = csv.whole(&response, None).unwrap();
    let mut streamed = String::new();
    let run = csv
        .stream(
            s.road.as_ref(),
            &s.options,
            None,
            &mut |text| {
                streamed.push_str(text);
                Ok(())
            },
            &mut |_, _| {},
        )
        .unwrap();
    assert_eq!(run.samples, 12_001);
    // 12 001 samples are three blocks: the rows are the same, the energy integrals taken
    // block by block agree to rounding (docs/cli.md: 3e-11 of the road work).
    let (a, b): (Vec<&str>, Vec<&str>) = (whole.lines().collect(), streamed.lines().collect());
    assert_eq!(a.len(), b.len());
    assert_eq!(a[0], b[0]);
    let energy_columns = 6;
    for (x, y) in a.iter().zip(&b).skip(1) {
        let (x, y): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        let n = x.len() - energy_columns;
        assert_eq!(x[..n], y[..n]);
        for (u, v) in x[n..].iter().zip(&y[n..]) {
            let (u, v): (f64, f64) = (u.parse().unwrap(), v.parse().unwrap());
            assert!((u - v).abs() <= 1e-9 * (1.0 + u.abs()), "{u} vs {v}");
        }
    }
}

#[test]
fn the_modal_report_keeps_its_keys_in_order() {
    let platform = roverdyn::model::Platform::paper();
    let layout = roverdyn::kinematics::Layout::of(&platform);
    use roverdyn::prelude::*;
    let analysis = platform.modal().unwrap();
    let json = ModalReport::new(&platform, &layout, &analysis, 0.0).to_json();
    let keys: Vec<usize> = [
        "\"dof\"",
        "\"static_equilibrium\"",
        "\"undamped\"",
        "\"damped\"",
    ]
    .iter()
    .map(|k| json.find(k).unwrap())
    .collect();
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "{json}");
    assert!(!json.contains("\"tower\""), "no tower, no tower key");
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let omega = doc["undamped"][2]["omega"].as_f64().unwrap();
    assert!((omega - 46.624917).abs() < 5e-7, "the paper's ω01");
}
