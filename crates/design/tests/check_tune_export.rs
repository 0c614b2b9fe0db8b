//! `check`, `tune` and `state_space` against independent routes: the modal analysis read
//! directly, the static equilibrium solved directly, and the point acceleration from M q'' =
//! −C q' − K q + B_u u + B_v u' by a dense solve.

use std::f64::consts::TAU;

use approx::assert_relative_eq;
use nalgebra::DVector;
use roverdyn_design::{Band, DesignError, FreeGroup, Limits, Relation, check, state_space, tune};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalAnalysis, ModalOptions};
use roverdyn_model::{Param, Platform};

fn example(name: &str) -> Platform {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(path).expect("a bundled example")
}

/// A few speeds keep the ride part quick; the modal and static parts are what is checked.
fn quick_limits() -> Limits {
    let mut limits = Limits::default();
    limits.ride.points = 2;
    limits
}

#[test]
fn check_values_equal_the_modal_analysis_and_the_static_equilibrium() {
    let paper = Platform::paper();
    let mut limits = quick_limits();
    limits.band.push(Band {
        name: "motor".into(),
        from_hz: 4.0,
        to_hz: 6.0,
    });
    let report = check(&paper, &limits).unwrap();
    let names: Vec<&str> = report.results.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "separation",
            "damping",
            "band motor",
            "ride weighted_rms",
            "ride lift_ratio",
            "static sag",
            "static tilt"
        ]
    );
    let system = LinearSystem::from_platform(&paper).unwrap();
    let analysis = ModalAnalysis::of(&system, &ModalOptions::default()).unwrap();
    let omega: Vec<f64> = analysis.undamped.iter().map(|m| m.omega).collect();
    let gap = omega
        .windows(2)
        .map(|w| (w[1] - w[0]) / w[0])
        .fold(f64::INFINITY, f64::min);
    let zeta = analysis
        .damped
        .iter()
        .map(|m| -m.eigenvalue.re / m.eigenvalue.norm())
        .fold(f64::INFINITY, f64::min);
    let nearest = omega
        .iter()
        .map(|w| w / TAU)
        .min_by(|a, b| (a - 5.0).abs().total_cmp(&(b - 5.0).abs()))
        .unwrap();
    let q = system.static_equilibrium();
    let by_name = |n: &str| report.results.iter().find(|r| r.name == n).unwrap();
    assert_relative_eq!(by_name("separation").value, gap, max_relative = 1e-12);
    assert_relative_eq!(by_name("damping").value, zeta, max_relative = 1e-9);
    assert_relative_eq!(by_name("band motor").value, nearest, max_relative = 1e-12);
    assert_eq!(by_name("static sag").value.to_bits(), q[0].abs().to_bits());
    let tilt = q[1].abs().max(q[2].abs()).to_degrees();
    assert_relative_eq!(by_name("static tilt").value, tilt, max_relative = 1e-15);
    // Verdicts follow the relation of value to limit.
    for r in &report.results {
        let holds = match r.relation {
            Relation::AtLeast => r.value >= r.limit,
            Relation::AtMost => r.value <= r.limit,
            Relation::Outside => true, // the band's verdict is inside/outside, checked below
        };
        if r.relation != Relation::Outside {
            assert_eq!(r.pass, holds, "{}", r.name);
        }
    }
    let inside = (4.0..=6.0).contains(&nearest);
    assert_eq!(by_name("band motor").pass, !inside);
    assert_eq!(report.passed(), report.failed() == 0);
}

#[test]
fn a_tower_model_is_checked_at_every_point_of_its_envelope() {
    let tower = example("tower.toml");
    let mut limits = quick_limits();
    limits.tower_envelope.azimuth_deg = [0.0, 90.0];
    limits.tower_envelope.elevation_deg = [0.0, 30.0];
    limits.tower_envelope.step_deg = 45.0; // azimuths 0, 45, 90; elevations 0, 30
    assert_eq!(limits.tower_envelope.angles().len(), 6);
    let report = check(&tower, &limits).unwrap();
    let system = LinearSystem::from_platform(&tower).unwrap();
    let turning = roverdyn_lagrange::TurningTower::new(&tower).unwrap();
    let points = roverdyn_design::map(&turning, &system, &limits.tower_envelope.angles()).unwrap();
    let worst_gap = points
        .iter()
        .flat_map(|p| p.omega.windows(2).map(|w| (w[1] - w[0]) / w[0]))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(report.results[0].value.to_bits(), worst_gap.to_bits());
    assert!(report.results[0].detail.contains(" at azimuth "));
}

#[test]
fn limits_out_of_range_are_named_by_their_key() {
    let paper = Platform::paper();
    type Spoil = Box<dyn Fn(&mut Limits)>;
    let cases: Vec<(&str, Spoil)> = vec![
        ("min_damping", Box::new(|l| l.min_damping = -0.1)),
        ("ride.class", Box::new(|l| l.ride.class = "Z".into())),
        ("ride.speed", Box::new(|l| l.ride.speed = [3.0, 1.0])),
        ("ride.points", Box::new(|l| l.ride.points = 0)),
        ("ride.correlation", Box::new(|l| l.ride.correlation = 1.5)),
        ("static.max_sag", Box::new(|l| l.statics.max_sag = f64::NAN)),
        (
            "tower_envelope.step_deg",
            Box::new(|l| l.tower_envelope.step_deg = 0.0),
        ),
        (
            "band 1",
            Box::new(|l| {
                l.band.push(Band {
                    name: "b".into(),
                    from_hz: 6.0,
                    to_hz: 5.0,
                });
            }),
        ),
    ];
    for (key, spoil) in cases {
        let mut limits = Limits::default();
        spoil(&mut limits);
        match check(&paper, &limits) {
            Err(DesignError::Limit { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: expected a Limit error, got {other:?}"),
        }
    }
}

#[test]
fn tune_leaves_a_passing_model_with_its_groups_at_the_tuned_values() {
    let paper = Platform::paper();
    // examples/damping.toml: limits a damper change can meet.
    let mut limits = quick_limits();
    limits.min_damping = 0.2;
    limits.ride.speed = [0.5, 1.5];
    limits.ride.max_weighted_rms = 1.25;
    limits.ride.max_lift_ratio = 1.1;
    let dampers = paper.params("suspension.*.damping").unwrap();
    let free = [FreeGroup {
        params: dampers.clone(),
        min: 50.0,
        max: 5000.0,
    }];
    let tuned = tune(&paper, &limits, &free).unwrap();
    assert!(!tuned.before.passed());
    assert!(tuned.passes(), "{:?}", tuned.after);
    let after = tuned.groups[0].after;
    assert!((50.0..=5000.0).contains(&after));
    for p in &dampers {
        assert_eq!(tuned.platform.get(p).unwrap().to_bits(), after.to_bits());
        assert_eq!(
            tuned.groups[0].before[0].to_bits(),
            paper.get(p).unwrap().to_bits()
        );
    }
    // The least change: the smallest damping ratio ends close above its limit.
    let zeta = tuned.after.results[1].value;
    assert!(
        zeta >= 0.2 && (zeta - 0.2) / 0.2 < 5e-3,
        "zeta {zeta} not just above 0.2"
    );
    // A recheck of the tuned model gives the report's own verdicts.
    assert_eq!(check(&tuned.platform, &limits).unwrap(), tuned.after);
}

#[test]
fn tune_refuses_unusable_groups() {
    let paper = Platform::paper();
    let param: Param = "body.mass".parse().unwrap();
    for (group, expected) in [
        (
            FreeGroup {
                params: vec![],
                min: 1.0,
                max: 2.0,
            },
            "free 1: has no parameter",
        ),
        (
            FreeGroup {
                params: vec![param.clone()],
                min: 2.0,
                max: 1.0,
            },
            "free 1: needs finite min < max, got 2 .. 1",
        ),
    ] {
        let e = tune(&paper, &Limits::default(), &[group]).unwrap_err();
        assert_eq!(e.to_string(), expected);
    }
}

#[test]
fn state_space_outputs_equal_the_point_acceleration_from_the_equations_of_motion() {
    for model in [
        Platform::paper(),
        example("tower.toml"),
        example("payloads.toml"),
    ] {
        let system = LinearSystem::from_platform(&model).unwrap();
        let layout = Layout::of(&model);
        let n = system.dof();
        let bodies: Vec<String> = layout
            .bodies()
            .iter()
            .filter(|b| b.frame().is_some())
            .map(|b| b.name.clone())
            .collect();
        for body in &bodies {
            let point = [0.3, -0.2, 0.15];
            let ss = state_space(&model, Some(point), Some(body)).unwrap();
            let inputs = ss.b.ncols() / 2;
            // A state and an input, deterministic and of mixed signs.
            let x = DVector::from_fn(2 * n, |i, _| ((i as f64 + 1.0) * 0.37).sin() * 1e-2);
            let w = DVector::from_fn(2 * inputs, |i, _| ((i as f64 + 2.0) * 0.71).cos() * 1e-2);
            let y = &ss.c * &x + &ss.d * &w;
            // The second route: q'' from the equations of motion, then the point's rule.
            let (q, q_dot) = (x.rows(0, n), x.rows(n, n));
            let (u, u_dot) = (w.rows(0, inputs), w.rows(inputs, inputs));
            let rhs = -(system.damping() * q_dot) - system.stiffness() * q
                + system.road_displacement_input() * u
                + system.road_velocity_input() * u_dot;
            let q_ddot = system.mass().clone().lu().solve(&rhs).unwrap();
            let frame = layout.frame_of(body).unwrap();
            let a = frame.point_velocity(q_ddot.as_slice(), point);
            let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (k, v) in [a[1], a[0], a[2]].iter().enumerate() {
                assert!(
                    (y[n + k] - v).abs() <= 1e-10 * scale,
                    "{body}: output {} {} vs {v}",
                    ss.outputs[n + k],
                    y[n + k]
                );
            }
            for k in 0..n {
                assert_eq!(
                    y[k].to_bits(),
                    x[k].to_bits(),
                    "{body}: coordinate output {k}"
                );
            }
            assert_eq!(ss.body, *body);
            assert_eq!(ss.states.len(), 2 * n);
            assert_eq!(ss.outputs.len(), n + 3);
        }
    }
    assert!(matches!(
        state_space(&Platform::paper(), None, Some("tower")),
        Err(DesignError::NoSuchBody { .. })
    ));
    assert!(matches!(
        state_space(&Platform::paper(), Some([f64::NAN, 0.0, 0.0]), None),
        Err(DesignError::Request { what: "point", .. })
    ));
}

#[test]
fn tune_against_a_zero_limit_stays_finite_and_within_its_budget() {
    // Issue 18: a zero limit made every violation infinite, so the search never converged
    // (1,202 evaluations, minutes) and reported the unchanged model.
    let paper = Platform::paper();
    let mut limits = quick_limits();
    limits.ride.points = 1;
    // Only the sag fails: no design meets a zero limit (the sag is never exactly zero).
    limits.min_damping = 0.0;
    limits.ride.max_lift_ratio = 1e3;
    limits.statics.max_sag = 0.0;
    let free = [FreeGroup {
        params: paper.params("suspension.*.stiffness").unwrap(),
        min: 1e4,
        max: 1e6,
    }];
    let tuned = tune(&paper, &limits, &free).unwrap();
    let sag = |r: &roverdyn_design::CheckReport| {
        r.results
            .iter()
            .find(|c| c.name == "static sag")
            .unwrap()
            .value
    };
    assert!(!tuned.passes());
    assert!(
        tuned.evaluations <= 1000,
        "{} evaluations",
        tuned.evaluations
    );
    // The best design is the stiffest: the sag falls as the stiffness rises.
    assert!(sag(&tuned.after) < 0.2 * sag(&tuned.before), "{tuned:?}");
    assert!(tuned.groups[0].after > 0.9e6, "{}", tuned.groups[0].after);
}

#[test]
fn tune_does_not_search_for_a_check_the_free_parameters_cannot_move() {
    // A fuzz campaign (seed 11001): a sag limit of 1e-300 against the dampers of a 12-DOF
    // model spent the whole budget, over two minutes, on a check no damping changes.
    let paper = Platform::paper();
    let mut limits = quick_limits();
    limits.ride.points = 1;
    limits.statics.max_sag = 1e-300;
    let free = [FreeGroup {
        params: paper.params("suspension.*.damping").unwrap(),
        min: 10.0,
        max: 5000.0,
    }];
    let tuned = tune(&paper, &limits, &free).unwrap();
    assert!(!tuned.passes());
    assert_eq!(tuned.unreachable.as_deref(), Some("static sag"));
    assert_eq!(tuned.evaluations, 2, "the start and one vertex");
    // A check the dampers do move keeps the search: ζ against a reachable limit.
    let mut reachable = quick_limits();
    reachable.ride.points = 1;
    reachable.min_damping = 0.1;
    reachable.ride.max_weighted_rms = 1e3;
    reachable.ride.max_lift_ratio = 1e3;
    let tuned = tune(&paper, &reachable, &free).unwrap();
    assert!(tuned.unreachable.is_none() && tuned.passes(), "{tuned:?}");
}

#[test]
fn tune_stops_at_its_evaluation_budget_with_the_best_design_seen() {
    let paper = Platform::paper();
    let mut limits = quick_limits();
    limits.ride.points = 1;
    limits.min_damping = 0.99; // unreachable: the search runs until the budget stops it
    let free: Vec<FreeGroup> = paper
        .params("suspension.*.damping")
        .unwrap()
        .into_iter()
        .map(|p| FreeGroup {
            params: vec![p],
            min: 10.0,
            max: 5000.0,
        })
        .collect();
    let options = roverdyn_design::TuneOptions {
        max_iterations: 400,
        max_evaluations: 25,
    };
    let tuned = roverdyn_design::tune_with(&paper, &limits, &free, &options).unwrap();
    assert_eq!(tuned.evaluations, 25);
    assert!(!tuned.passes());
    // The best seen is no worse than the start.
    let zeta = |r: &roverdyn_design::CheckReport| r.results[1].value;
    assert!(zeta(&tuned.after) >= zeta(&tuned.before));
}

#[test]
fn tune_refuses_a_parameter_in_two_groups() {
    let paper = Platform::paper();
    let all = paper.params("suspension.*.damping").unwrap();
    let one: Param = "suspension.1.damping".parse().unwrap();
    let groups = [
        FreeGroup {
            params: all,
            min: 10.0,
            max: 5000.0,
        },
        FreeGroup {
            params: vec![one.clone()],
            min: 10.0,
            max: 5000.0,
        },
    ];
    let e = tune(&paper, &Limits::default(), &groups).unwrap_err();
    assert_eq!(
        e.to_string(),
        "free 2: `suspension.1.damping` is in free 1 already"
    );
    let twice = [FreeGroup {
        params: vec![one.clone(), one],
        min: 10.0,
        max: 5000.0,
    }];
    let e = tune(&paper, &Limits::default(), &twice).unwrap_err();
    assert_eq!(
        e.to_string(),
        "free 1: `suspension.1.damping` is named twice"
    );
}

#[test]
fn sensitivity_to_a_tiny_rotor_inertia_agrees_with_re_analyses() {
    // Issue 18: the difference step was absolute (±1e-6), so an inertia of 1e-7 kg m² moved
    // to a negative value and was refused.
    let param: Param = "tower.rotor.inertia_xi".parse().unwrap();
    let tower = example("tower.toml").with(&param, 1e-7).unwrap();
    let s = roverdyn_design::sensitivity(&tower).unwrap();
    let k = s.parameters.iter().position(|p| *p == param).unwrap();
    let omega = |p: &Platform| -> Vec<f64> {
        let system = LinearSystem::from_platform(p).unwrap();
        let a = ModalAnalysis::of(&system, &ModalOptions::default()).unwrap();
        a.undamped.iter().map(|m| m.omega).collect()
    };
    let h = 1e-9; // 1 % of the value
    let (up, down) = (
        omega(&tower.with(&param, 1e-7 + h).unwrap()),
        omega(&tower.with(&param, 1e-7 - h).unwrap()),
    );
    for j in 0..up.len() {
        let difference = (up[j] - down[j]) / (2.0 * h);
        let analytic = s.d_omega[j][k];
        assert!(
            (analytic - difference).abs() <= 1e-4 * difference.abs().max(1.0),
            "mode {j}: {analytic} vs {difference}"
        );
    }
    // A zero damping (its bound) differences forward, not into a negative value.
    let damper: Param = "tower.mount.w1.damping".parse().unwrap();
    let undamped_mount = example("tower.toml").with(&damper, 0.0).unwrap();
    let m = roverdyn_design::matrix_derivatives(&undamped_mount, &damper).unwrap();
    let c = roverdyn_design::closed_form_derivatives(
        &undamped_mount,
        &Layout::of(&undamped_mount),
        &damper,
    )
    .expect("a mount damping has a closed form");
    assert!(
        (&m[1] - &c[1]).amax() <= 1e-6 * c[1].amax(),
        "{} vs {}",
        m[1],
        c[1]
    );
}

#[test]
fn a_coarse_comfort_grid_is_refined_to_within_one_percent_of_the_converged_ride() {
    // Issue 18: `--frequencies 2` was taken as given, 35 % off the converged weighted r.m.s.
    let models = [
        Platform::paper(),
        example("tower.toml"),
        example("payloads.toml"),
        Platform::from_toml_file(format!(
            "{}/../../tests/data/overdamped.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    ];
    for model in &models {
        for speed in [0.5, 3.0] {
            let request = |frequencies| roverdyn_design::ComfortRequest {
                class: "C".into(),
                speed,
                correlation: 0.0,
                point: None,
                body: None,
                frequencies,
            };
            let coarse = roverdyn_design::comfort(model, &request(2)).unwrap();
            let fine = roverdyn_design::comfort(model, &request(50_000)).unwrap();
            assert!(coarse.ride.frequency_hz.len() > 2);
            for (a, b) in coarse.numbers().zip(fine.numbers()).take(8) {
                assert!(
                    (a - b).abs() <= 0.01 * b.abs(),
                    "{speed} m/s, {} frequencies: {a} vs {b}",
                    coarse.ride.frequency_hz.len()
                );
            }
            let loads = |c: &roverdyn_design::Comfort| -> Vec<f64> {
                c.ride
                    .suspensions
                    .iter()
                    .map(|s| c.ride.rms(&s.load))
                    .collect()
            };
            for (a, b) in loads(&coarse).iter().zip(loads(&fine)) {
                assert!((a - b).abs() <= 0.01 * b.abs(), "load {a} vs {b}");
            }
        }
    }
}
