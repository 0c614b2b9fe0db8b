//! Typed parameters against the model files: every parameter of every bundled model reads its
//! own key path back, and a model written out and read again is the same value.

use std::path::{Path, PathBuf};

use roverdyn_model::{ModelError, Param, Platform};

fn models() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    for dir in ["examples", "tests/data"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            let is_model = path.extension().is_some_and(|e| e == "toml")
                && std::fs::read_to_string(&path)
                    .unwrap()
                    .lines()
                    .any(|l| l.trim() == "[body]");
            if is_model {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    files
}

#[test]
fn every_parameter_of_every_model_round_trips_its_key_path() {
    let mut count = 0;
    for file in models() {
        let platform = Platform::from_toml_file(&file).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let table: toml::Table = text.parse().unwrap();
        for param in platform.parameters() {
            let path = param.to_string();
            let parsed: Param = path.parse().unwrap();
            assert_eq!(parsed, param, "{}: {path}", file.display());
            assert_eq!(platform.params(&path).unwrap(), vec![param.clone()]);
            let value = platform.get(&param).unwrap();
            // The value is the file's where the file writes it.
            if let Some(written) = lookup(&table, &path) {
                assert_eq!(
                    value.to_bits(),
                    written.to_bits(),
                    "{}: {path}",
                    file.display()
                );
            }
            count += 1;
        }
        let again = Platform::from_toml_str(&platform.to_toml_string(), &file).unwrap();
        assert_eq!(again, platform, "{}", file.display());
        assert_eq!(again.parameters(), platform.parameters());
    }
    assert!(count > 300, "{count} parameters");
}

/// The number at a key path in the file's TOML, found by walking the tables (a route of its
/// own: array tables by name, else by 1-based position).
fn lookup(table: &toml::Table, path: &str) -> Option<f64> {
    let segments: Vec<&str> = path.split('.').collect();
    let mut node = toml::Value::Table(table.clone());
    let mut k = 0;
    while k < segments.len() {
        let key = segments[k];
        node = match node {
            toml::Value::Table(t) => t.get(key)?.clone(),
            toml::Value::Array(items) => {
                if let Some(found) = items
                    .iter()
                    .find(|v| v.get("name").and_then(toml::Value::as_str) == Some(key))
                {
                    found.clone()
                } else {
                    let j: usize = key.parse().ok()?;
                    items.get(j.checked_sub(1)?)?.clone()
                }
            }
            _ => return None,
        };
        if segments[..=k].ends_with(&["inertia"]) {
            let ab = segments.get(k + 1)?;
            let axis = |c: char| "xyz".find(c);
            let mut chars = ab.chars();
            let (a, b) = (axis(chars.next()?)?, axis(chars.next()?)?);
            return node.get(a)?.get(b).and_then(number);
        }
        k += 1;
    }
    number(&node)
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

#[test]
fn patterns_expand_over_one_segment() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/payloads.toml");
    let platform = Platform::from_toml_file(file).unwrap();
    let names = |pattern: &str| -> Vec<String> {
        platform
            .params(pattern)
            .unwrap()
            .iter()
            .map(ToString::to_string)
            .collect()
    };
    assert_eq!(names("suspension.*.damping").len(), 6);
    assert_eq!(names("*.mass"), ["body.mass"]);
    assert!(platform.params("suspension.*").is_err());
    assert_eq!(
        names("payload.*.mass"),
        ["payload.battery.mass", "payload.camera.mass"]
    );
    assert_eq!(names("payload.camera.mount.*.stiffness").len(), 3);
    assert_eq!(names("tower.mount.*.*").len(), 16);
    assert_eq!(
        names("payload.camera.inertia.zx"),
        ["payload.camera.inertia.xz"]
    );
    let err = platform.params("payload.*.colour").unwrap_err();
    assert!(matches!(err, ModelError::NoSuchParameter { .. }), "{err}");
    let err = platform.params("suspension.9.damping").unwrap_err();
    assert_eq!(
        err.to_string(),
        "`suspension.9.damping`: no suspension `9` (the suspensions are 1, 2, 3, 4, 5, 6)"
    );
    let err = "suspension.3.dampng".parse::<Param>().unwrap_err();
    assert_eq!(
        err.to_string(),
        "`suspension.3.dampng` is not a model parameter: a suspension has x, z, stiffness, damping, unsprung_mass, tire_stiffness, tire_damping"
    );
}

#[test]
fn with_validates_as_loading_does_and_names_the_key() {
    let paper = Platform::paper();
    let err = paper
        .with(&"suspension.3.damping".parse().unwrap(), -5.0)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "suspension.3.damping = -5: suspension 3 (\"3\"): `damping` must be >= 0, got -5 N s/m"
    );
    let err = paper.with(&Param::TowerAzimuth, 10.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "`tower.azimuth_deg`: the model has no tower"
    );
    let err = paper
        .with(&"suspension.1.tire_stiffness".parse().unwrap(), 1e5)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "`suspension.1.tire_stiffness`: suspension 1 has no unsprung wheel"
    );
    // Moving every point onto one line is refused as the file would be.
    let mut line = paper.clone();
    for i in 1..=6 {
        line = match line.with(&format!("suspension.{i}.z").parse().unwrap(), 0.5) {
            Ok(p) => p,
            Err(e) => {
                assert_eq!(
                    e.to_string(),
                    "suspension.6.z = 0.5: suspension points are collinear: roll is unrestrained"
                );
                assert_eq!(i, 6);
                return;
            }
        };
    }
    panic!("six suspensions on one line were accepted");
}

#[test]
fn tower_angles_read_back_as_written() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tower.toml");
    let tower = Platform::from_toml_file(file).unwrap();
    for deg in [30.0, 17.3, -123.456, 1e-7] {
        let turned = tower.with(&Param::TowerAzimuth, deg).unwrap();
        assert_eq!(
            turned.get(&Param::TowerAzimuth).unwrap().to_bits(),
            f64::to_bits(deg)
        );
        assert_eq!(
            turned.tower().unwrap().azimuth().to_bits(),
            deg.to_radians().to_bits()
        );
    }
}

/// `Platform::with` against the file route: the key path's value edited in the file's TOML
/// (found by walking the tables, a route of its own) and the file re-loaded give the same
/// model — the same values bit for bit, so the same matrices — or the same validation message.
#[test]
fn with_equals_reloading_the_edited_file() {
    let mut compared = 0;
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    for file in models() {
        let platform = Platform::from_toml_file(&file).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let table: toml::Table = text.parse().unwrap();
        for param in platform.parameters() {
            // A seeded pseudo-random factor in [-0.6, 1.4): some values leave the valid range.
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let factor = (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 0.6;
            let old = platform.get(&param).unwrap();
            let value = if old == 0.0 {
                factor * 0.01
            } else {
                old * factor
            };
            let path = param.to_string();
            let mut edited = table.clone();
            assert!(set(&mut edited, &path, value), "{}: {path}", file.display());
            let reloaded = Platform::from_toml_str(&toml::to_string(&edited).unwrap(), &file);
            match (platform.with(&param, value), reloaded) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(a, b, "{}: {path} = {value}", file.display());
                    for p in a.parameters() {
                        let (x, y) = (a.get(&p).unwrap(), b.get(&p).unwrap());
                        assert_eq!(x.to_bits(), y.to_bits(), "{path}: {p}");
                    }
                }
                (
                    Err(ModelError::Parameter { source, .. }),
                    Err(ModelError::InFile { source: s, .. }),
                ) => {
                    assert_eq!(source.to_string(), s.to_string(), "{path} = {value}");
                }
                (a, b) => panic!("{}: {path} = {value}: {a:?} vs {b:?}", file.display()),
            }
            compared += 1;
        }
    }
    assert!(compared > 300, "{compared}");
}

/// Sets the number at a key path in the file's TOML (inserting an optional key the file left
/// out); false when the path names nothing.
fn set(table: &mut toml::Table, path: &str, value: f64) -> bool {
    let segments: Vec<&str> = path.split('.').collect();
    // Walk on a copy and write it back.
    let mut doc = toml::Value::Table(table.clone());
    let mut node = &mut doc;
    let mut k = 0;
    while k + 1 < segments.len() {
        let key = segments[k];
        if key == "inertia" {
            let axis = |c: char| "xyz".find(c);
            let mut chars = segments[k + 1].chars();
            let (Some(a), Some(b)) = (chars.next().and_then(axis), chars.next().and_then(axis))
            else {
                return false;
            };
            let Some(rows) = node.get_mut("inertia").and_then(|v| v.as_array_mut()) else {
                return false;
            };
            rows[a].as_array_mut().unwrap()[b] = toml::Value::Float(value);
            rows[b].as_array_mut().unwrap()[a] = toml::Value::Float(value);
            *table = doc.as_table().unwrap().clone();
            return true;
        }
        node = match node {
            toml::Value::Table(t) => t
                .entry(key.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            toml::Value::Array(items) => {
                let named = items
                    .iter()
                    .position(|v| v.get("name").and_then(toml::Value::as_str) == Some(key));
                let j = match named {
                    Some(j) => j,
                    None => match key.parse::<usize>() {
                        Ok(j) if j >= 1 && j <= items.len() => j - 1,
                        _ => return false,
                    },
                };
                &mut items[j]
            }
            _ => return false,
        };
        k += 1;
    }
    let Some(t) = node.as_table_mut() else {
        return false;
    };
    t.insert(segments[k].to_string(), toml::Value::Float(value));
    *table = doc.as_table().unwrap().clone();
    true
}

/// `Param::lower_bound` is the rule `with` applies: at the bound a strict parameter is refused
/// and a non-strict one accepted; just below it both are refused (above it other rules, such
/// as I_x I_z > p², may still refuse a value).
#[test]
fn lower_bounds_are_the_rules_with_applies() {
    let mut checked = 0;
    for file in models() {
        let platform = Platform::from_toml_file(&file).unwrap();
        for param in platform.parameters() {
            let Some((bound, strict)) = param.lower_bound() else {
                continue;
            };
            let at = platform.with(&param, bound);
            assert_eq!(
                at.is_err(),
                strict,
                "{}: {param} at {bound}",
                file.display()
            );
            assert!(platform.with(&param, bound - 1e-9).is_err(), "{param}");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}
