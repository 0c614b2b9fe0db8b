//! The sweep's typed API (`roverdyn_design::sweep`): every variant of the fast routes (M, C, K
//! assembled from the exact derivative matrices; M from the turning tower; the undamped basis
//! reused along a grid row) against a full re-analysis of the model changed by
//! `Platform::with` (the eigen route of `ModalAnalysis`, which shares nothing with the
//! sweep's Newton route but the model); the rebuilt route for the other parameters; invalid
//! variants as the model's typed errors; the Latin hypercube's strata and the Sobol design's
//! nets; the typed errors of a bad sweep.

use std::path::Path;

use roverdyn_design::DesignError;
use roverdyn_design::sweep::{Design, MAX_VARIANTS, SOBOL_AXES, SOBOL_BLOCK, Sweep, Vary};
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions};
use roverdyn_model::{ModelError, Param, Platform};

fn model(name: &str) -> Platform {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(name);
    Platform::from_toml_file(path).expect("a valid model")
}

/// The axis of `pattern` (`*` for any one segment) over `from..=to` in `steps` intervals.
fn axis(platform: &Platform, pattern: &str, from: f64, to: f64, steps: usize) -> Vary {
    let params = platform
        .params(pattern)
        .expect("the model has the parameter");
    let values = (0..=steps)
        .map(|k| from + (to - from) * k as f64 / steps as f64)
        .collect();
    Vary::new(params, values)
}

/// ω_j and ζ_j of `platform` with every axis' parameters set to the variant's values, one
/// `Platform::with` at a time, by the full analysis (eigen route).
fn reanalysed(platform: &Platform, sweep: &Sweep, values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut changed = platform.clone();
    for (vary, value) in sweep.axes().zip(values) {
        for p in &vary.params {
            changed = changed.with(p, *value).expect("a valid variant");
        }
    }
    let system = LinearSystem::from_platform(&changed).expect("valid equations");
    let analysis = ModalAnalysis::of(&system, &ModalOptions::default()).expect("the analysis");
    let omega = analysis.undamped.iter().map(|m| m.omega).collect();
    (omega, roverdyn_design::damping_ratios(&analysis))
}

/// Every variant of `sweep`, evaluated in order (the basis reused where M and K repeat),
/// equals the full re-analysis: ω and ζ to 1e-9 relative (the routes round differently: the
/// fast one adds Δp ∂K/∂p to K₀, the re-analysis derives K from the energies with the new
/// value, and solves by another algorithm).
fn every_variant_equals_a_reanalysis(platform: &Platform, sweep: &Sweep, name: &str) {
    let mut count = 0;
    for variant in sweep.evaluate(0..sweep.variants()) {
        let modes = variant.modes.expect("a valid variant");
        let (omega, zeta) = reanalysed(platform, sweep, &variant.values);
        assert_eq!(modes.omega.len(), omega.len());
        assert_eq!(modes.zeta.len(), zeta.len());
        for (a, b) in modes
            .omega
            .iter()
            .zip(&omega)
            .chain(modes.zeta.iter().zip(&zeta))
        {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "{name} variant {} {:?}: {a} vs {b}",
                variant.index,
                variant.values
            );
        }
        count += 1;
    }
    assert_eq!(count, sweep.variants());
}

/// The paper platform over a moderate box of every linear parameter kind (dampings,
/// stiffness, mass, inertias; 3 DOF: the fixed-size route), as a Latin hypercube and as a
/// grid.
#[test]
fn paper_variants_equal_a_full_reanalysis() {
    let paper = Platform::paper();
    let axes = || {
        vec![
            axis(&paper, "suspension.*.damping", 100.0, 900.0, 8),
            axis(&paper, "suspension.2.stiffness", 20_000.0, 80_000.0, 6),
            axis(&paper, "body.mass", 100.0, 200.0, 4),
            axis(&paper, "body.roll_inertia", 30.0, 40.0, 2),
            axis(&paper, "body.pitch_inertia", 60.0, 120.0, 2),
        ]
    };
    let lhs = Design::Lhs {
        samples: 60,
        seed: 7,
    };
    for design in [lhs, Design::Grid] {
        let sweep = Sweep::new(&paper, axes(), design).unwrap();
        assert!(sweep.is_fast(), "every parameter here is linear in M, C, K");
        assert_eq!(sweep.dof(), 3);
        every_variant_equals_a_reanalysis(&paper, &sweep, "paper");
    }
}

/// `count` values from `from` to `to` spaced evenly on a log scale.
fn logarithmic(from: f64, to: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| from * (to / from).powf(k as f64 / (count - 1) as f64))
        .collect()
}

/// Variants decades away from the model's values — a light body, small inertias, dampings and
/// a stiffness over twelve decades — where the fast route once parted from the re-analysis:
/// the closed-form cubic lost its small roots (a body mass of 6.4e-7 kg gave ω₁ = 0.42 rad/s
/// for 30.15), and M₀ + Δp ∂M/∂p cancelled all but its last digits (roll inertias from 1e-8 to
/// 2e-5 kg m²: 1,382 of 2,000 variants off by more than 1e-7). Every variant equals the
/// re-analysis to 1e-9, and the 50-digit reference of `scripts/graded_modes.py` to 1e-12 (ω)
/// and 1e-9 (ζ) by both routes.
#[test]
fn variants_decades_from_the_model_equal_a_reanalysis() {
    let paper = Platform::paper();
    let single = |key: &str, values: Vec<f64>| {
        let params = paper.params(key).expect("the model has the parameter");
        Sweep::new(&paper, vec![Vary::new(params, values)], Design::Grid).unwrap()
    };
    let sweeps = [
        ("body.mass", logarithmic(1e-9, 1e6, 61)),
        ("body.mass", vec![6.4e-7]),
        ("body.roll_inertia", logarithmic(1e-9, 1e5, 57)),
        (
            "body.roll_inertia",
            (1..=2000).map(|k| k as f64 * 1e-8).collect(),
        ),
        ("body.pitch_inertia", logarithmic(1e-9, 1e5, 57)),
        ("suspension.*.damping", logarithmic(1e-9, 1e6, 61)),
        ("suspension.2.stiffness", logarithmic(1e-3, 1e9, 49)),
    ];
    for (key, values) in sweeps {
        let sweep = single(key, values);
        assert!(sweep.is_fast());
        every_variant_equals_a_reanalysis(&paper, &sweep, key);
    }
    // Every damping 1e7 N s/m under a stiff suspension 2: real roots from 4.5e-3 to 4.6e5 1/s,
    // where the 3-DOF fast route's Newton iterations lost 1.8e-9 of ζ₁ (a fuzz campaign,
    // seed 10002); ζ printed by `python3 scripts/graded_modes.py` (STIFF).
    let stiff = Sweep::new(
        &paper,
        vec![
            Vary::new(
                paper.params("suspension.2.stiffness").unwrap(),
                vec![2e9, 4e9],
            ),
            Vary::new(paper.params("suspension.*.damping").unwrap(), vec![1e7]),
        ],
        Design::Grid,
    )
    .unwrap();
    let zeta = [
        [1.0012894574917384, 20.592464671813993, 1.0473800129709243],
        [1.0012894561262056, 14.5635487473585, 1.0474049513139265],
    ];
    for (variant, zeta) in stiff.evaluate(0..2).zip(zeta) {
        let modes = variant.modes.unwrap();
        for (j, (a, b)) in modes.zeta.iter().zip(zeta).enumerate() {
            assert!(
                (a - b).abs() <= 1e-11 * b,
                "{:?}: zeta_{} = {a}, the reference {b}",
                variant.values,
                j + 1
            );
        }
    }
    // (key, value, ω, ζ) printed by `python3 scripts/graded_modes.py`.
    let reference: [(&str, f64, [f64; 3], [f64; 3]); 5] = [
        (
            "body.mass",
            6.4e-7,
            [30.15382640248288, 35.77708763672559, 661437.8278419614],
            [0.027520630576995556, 0.03066607511719336, 566.9533494827763],
        ),
        (
            "body.roll_inertia",
            1e-8,
            [29.851753733093783, 43.212150533782506, 2181742.4229536294],
            [
                0.027841586611659173,
                0.03617574683284984,
                1870.0662221849504,
            ],
        ),
        (
            "body.roll_inertia",
            3.5e-8,
            [29.851753733085676, 43.21215053248275, 1166190.3790186115],
            [0.02784158661166369, 0.03617574683177329, 999.592442028805],
        ),
        (
            "body.pitch_inertia",
            1e-9,
            [34.031732791395214, 45.848571225188344, 10111874.208080526],
            [
                0.029278309007930763,
                0.040282586463302315,
                8979.798162078107,
            ],
        ),
        (
            "body.mass",
            1e9,
            [0.016065738065148102, 30.427070601444985, 36.928834953897436],
            [
                1.4144055104096132e-05,
                0.027146422463015643,
                0.03155212642048056,
            ],
        ),
    ];
    for (key, value, omega, zeta) in reference {
        let sweep = single(key, vec![value]);
        let fast = sweep.modes(&[value]).unwrap();
        let rebuilt = sweep.modes_rebuilt(&[value]).unwrap();
        for (route, modes) in [("fast", fast), ("rebuilt", rebuilt)] {
            for (j, ((a, b), (c, d))) in modes
                .omega
                .iter()
                .zip(omega)
                .zip(modes.zeta.iter().zip(zeta))
                .enumerate()
            {
                assert!(
                    (a - b).abs() <= 1e-12 * b,
                    "{route} {key} = {value}: omega_{} = {a}, the reference {b}",
                    j + 1
                );
                assert!(
                    (c - d).abs() <= 1e-9 * d,
                    "{route} {key} = {value}: zeta_{} = {c}, the reference {d}",
                    j + 1
                );
            }
        }
    }
}

/// The tower model over its angles (M from the turning tower), the mounts' damping (the last
/// axis of the grid: one undamped basis per row) and the platform's mass; and a model with
/// wheels over tires, an unsprung mass, mounts and an inertia.
#[test]
fn tower_and_wheel_variants_equal_a_full_reanalysis() {
    let tower = model("examples/tower.toml");
    let sweep = Sweep::new(
        &tower,
        vec![
            axis(&tower, "tower.azimuth_deg", 0.0, 180.0, 3),
            axis(&tower, "tower.elevation_deg", -10.0, 60.0, 2),
            axis(&tower, "body.mass", 120.0, 180.0, 2),
            axis(&tower, "tower.mount.*.damping", 50.0, 400.0, 7),
        ],
        Design::Grid,
    )
    .unwrap();
    assert!(sweep.is_fast());
    every_variant_equals_a_reanalysis(&tower, &sweep, "tower");
    let wheels = model("tests/data/tower_wheels.toml");
    let sweep = Sweep::new(
        &wheels,
        vec![
            axis(
                &wheels,
                "suspension.*.tire_stiffness",
                100_000.0,
                300_000.0,
                4,
            ),
            axis(&wheels, "suspension.1.unsprung_mass", 2.0, 10.0, 8),
            axis(&wheels, "tower.mount.*.damping", 50.0, 400.0, 7),
            axis(&wheels, "body.pitch_inertia", 80.0, 140.0, 6),
        ],
        Design::Lhs {
            samples: 40,
            seed: 3,
        },
    )
    .unwrap();
    assert!(sweep.is_fast());
    every_variant_equals_a_reanalysis(&wheels, &sweep, "tower_wheels");
}

/// A position is not linear in M, C and K: it takes the rebuilt route, and equals the
/// re-analysis too.
#[test]
fn a_position_rebuilds_the_model() {
    let tower = model("examples/tower.toml");
    let sweep = Sweep::new(
        &tower,
        vec![axis(&tower, "suspension.1.x", 0.5, 0.7, 2)],
        Design::Grid,
    )
    .unwrap();
    assert!(!sweep.is_fast());
    let values = sweep.values(1).unwrap();
    assert_eq!(sweep.modes(&values), sweep.modes_rebuilt(&values));
    every_variant_equals_a_reanalysis(&tower, &sweep, "tower positions");
}

/// A variant the model refuses is its typed error (the parameter and the value), not a
/// failed sweep; the others are computed.
#[test]
fn an_invalid_variant_is_the_models_error() {
    let paper = Platform::paper();
    let sweep = Sweep::new(
        &paper,
        vec![axis(&paper, "suspension.1.stiffness", -1000.0, 1000.0, 2)],
        Design::Grid,
    )
    .unwrap();
    let variants: Vec<_> = sweep.evaluate(0..3).collect();
    for (k, v) in variants.iter().enumerate() {
        assert_eq!(v.index, k as u64);
    }
    for invalid in &variants[..2] {
        match &invalid.modes {
            Err(DesignError::Model(ModelError::Parameter { key, value, .. })) => {
                assert_eq!(key, "suspension.1.stiffness");
                assert_eq!(value.to_bits(), invalid.values[0].to_bits());
            }
            other => panic!("variant {}: {other:?}", invalid.index),
        }
    }
    let valid = variants[2].modes.as_ref().unwrap();
    let (omega, _) = reanalysed(&paper, &sweep, &[1000.0]);
    for (a, b) in valid.omega.iter().zip(&omega) {
        assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    }
    // An index past the design, and values for other axes, are errors too.
    let past = sweep.evaluate([3]).next().unwrap();
    assert!(past.values.is_empty());
    assert_eq!(
        past.modes,
        Err(DesignError::NoSuchVariant {
            index: 3,
            variants: 3
        })
    );
    assert_eq!(
        sweep.modes(&[1.0, 2.0]),
        Err(DesignError::ValueCount { axes: 1, values: 2 })
    );
}

/// Along every axis of an LHS design each of the N strata holds exactly one point.
#[test]
fn latin_hypercube_fills_every_stratum_once() {
    let paper = Platform::paper();
    let n = 97;
    let sweep = Sweep::new(
        &paper,
        vec![
            axis(&paper, "suspension.*.damping", 100.0, 900.0, 8),
            axis(&paper, "body.mass", 100.0, 200.0, 10),
        ],
        Design::Lhs {
            samples: n,
            seed: 3,
        },
    )
    .unwrap();
    let bounds = [(100.0, 900.0), (100.0, 200.0)];
    for (axis, (from, to)) in bounds.iter().enumerate() {
        let mut seen = vec![false; n as usize];
        for v in 0..n {
            let x = sweep.values(v).unwrap()[axis];
            assert!(x >= *from && x < *to, "{x}");
            let stratum = ((x - from) / (to - from) * n as f64).floor() as usize;
            assert!(!seen[stratum], "axis {axis}: stratum {stratum} twice");
            seen[stratum] = true;
        }
    }
}

/// A Sobol design of N = 2⁸ points is a (0, 8, 2)-net in the box of two axes: every
/// elementary box of 2^a × 2^b cells (a + b = 8) holds exactly one point, so along each axis
/// every one of the N strata holds one. Points 2¹⁶ + v (the next replicate) form a net too but
/// are other points; another seed gives other points.
#[test]
fn sobol_points_form_a_net_in_every_replicate() {
    let paper = Platform::paper();
    let axes = || {
        vec![
            axis(&paper, "suspension.*.damping", 100.0, 900.0, 8),
            axis(&paper, "body.mass", 100.0, 200.0, 10),
        ]
    };
    let design = |samples, seed| Design::Sobol { samples, seed };
    let sweep = Sweep::new(&paper, axes(), design(2 * SOBOL_BLOCK, 5)).unwrap();
    let other = Sweep::new(&paper, axes(), design(2 * SOBOL_BLOCK, 6)).unwrap();
    let unit = |v: u64| {
        let x = sweep.values(v).unwrap();
        let u = [(x[0] - 100.0) / 800.0, (x[1] - 100.0) / 100.0];
        assert!(u.iter().all(|u| (0.0..1.0).contains(u)), "{v}: {x:?}");
        u
    };
    for first in [0, SOBOL_BLOCK] {
        for a in 0..=8u32 {
            let (cells_x, cells_y) = (1u64 << a, 1u64 << (8 - a));
            let mut seen = vec![false; 256];
            for v in first..first + 256 {
                let u = unit(v);
                let (i, j) = (
                    (u[0] * cells_x as f64) as u64,
                    (u[1] * cells_y as f64) as u64,
                );
                let cell = (i * cells_y + j) as usize;
                assert!(
                    !seen[cell],
                    "replicate at {first}, 2^{a} x 2^{}: cell twice",
                    8 - a
                );
                seen[cell] = true;
            }
        }
    }
    for v in 0..256 {
        assert_ne!(
            sweep.values(v),
            sweep.values(v + SOBOL_BLOCK),
            "variant {v}"
        );
        assert_ne!(sweep.values(v), other.values(v), "variant {v}");
    }
}

/// A bad sweep is a typed error carrying the axes and numbers involved.
#[test]
fn bad_sweeps_are_typed_errors() {
    let paper = Platform::paper();
    let dampers = || axis(&paper, "suspension.*.damping", 100.0, 200.0, 1);
    let err = |axes: Vec<Vary>, design| Sweep::new(&paper, axes, design).unwrap_err();
    assert_eq!(err(vec![], Design::Grid), DesignError::NoAxes);
    assert_eq!(
        err(vec![dampers(), Vary::new(vec![], vec![1.0])], Design::Grid),
        DesignError::NoParameters { axis: 1 }
    );
    let mass = || paper.params("body.mass").unwrap();
    assert_eq!(
        err(vec![Vary::new(mass(), vec![])], Design::Grid),
        DesignError::AxisValues {
            axis: 0,
            value: None
        }
    );
    assert!(matches!(
        err(vec![Vary::new(mass(), vec![1.0, f64::NAN])], Design::Grid),
        DesignError::AxisValues { axis: 0, value: Some(v) } if v.is_nan()
    ));
    let second: Param = "suspension.2.damping".parse().unwrap();
    assert_eq!(
        err(
            vec![dampers(), Vary::new(vec![second.clone()], vec![1.0])],
            Design::Grid
        ),
        DesignError::RepeatedParameter {
            param: second.clone(),
            axis: 1,
            other: 0
        }
    );
    assert_eq!(
        err(
            vec![Vary::new(vec![second.clone(), second.clone()], vec![1.0])],
            Design::Grid
        ),
        DesignError::RepeatedParameter {
            param: second,
            axis: 0,
            other: 0
        }
    );
    let many = paper
        .parameters()
        .into_iter()
        .map(|p| Vary::new(vec![p], vec![1.0]));
    let many: Vec<Vary> = many.cycle().take(SOBOL_AXES + 1).collect();
    assert_eq!(
        err(
            many,
            Design::Sobol {
                samples: 4,
                seed: 1
            }
        ),
        DesignError::SobolAxes {
            axes: SOBOL_AXES + 1,
            max: SOBOL_AXES
        }
    );
    assert_eq!(
        err(
            vec![dampers()],
            Design::Lhs {
                samples: 0,
                seed: 1
            }
        ),
        DesignError::NoSamples
    );
    assert_eq!(
        err(
            vec![dampers()],
            Design::Lhs {
                samples: MAX_VARIANTS + 1,
                seed: 1
            }
        ),
        DesignError::TooManyVariants { max: MAX_VARIANTS }
    );
    let wide = |key: &str, n| Vary::new(paper.params(key).unwrap(), vec![100.0; n]);
    let (m, r, p) = ("body.mass", "body.roll_inertia", "body.pitch_inertia");
    let exactly = vec![wide(m, 10_000), wide(r, 10_000), wide(p, 10_000)];
    assert_eq!(
        Sweep::new(&paper, exactly, Design::Grid)
            .unwrap()
            .variants(),
        MAX_VARIANTS
    );
    assert_eq!(
        err(
            vec![wide(m, 10_000), wide(r, 10_000), wide(p, 10_001)],
            Design::Grid
        ),
        DesignError::TooManyVariants { max: MAX_VARIANTS }
    );
    // The messages carry the numbers and name no flag.
    let message = DesignError::SobolAxes {
        axes: 300,
        max: 256,
    }
    .to_string();
    assert_eq!(message, "a sobol design has at most 256 axes, got 300");
    assert!(!DesignError::NoAxes.to_string().contains("--"));
}
