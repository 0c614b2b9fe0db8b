//! The derivation from the energies against the hand-assembled equations for the platform with
//! its tower (frozen at several angles) and unsprung wheels.

use approx::assert_relative_eq;
use roverdyn_lagrange::{
    DerivationOptions, EquationsOfMotion, assemble_equations, derive_equations,
};
use roverdyn_model::Platform;

fn load(name: &str) -> Platform {
    let path = format!("{}/../../{name}", env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(path).unwrap()
}

fn assert_same(d: &EquationsOfMotion, a: &EquationsOfMotion) {
    let tol = 1e-13;
    for (x, y) in [
        (&d.mass, &a.mass),
        (&d.stiffness, &a.stiffness),
        (&d.damping, &a.damping),
        (&d.road_displacement_input, &a.road_displacement_input),
        (&d.road_velocity_input, &a.road_velocity_input),
    ] {
        assert_eq!(x.shape(), y.shape());
        let scale = y.amax();
        assert!((x - y).amax() <= tol * scale, "{x} vs {y}");
    }
    assert_relative_eq!(d.gravity_load, a.gravity_load, max_relative = tol);
}

#[test]
fn tower_derived_equals_assembled_at_many_angles() {
    let p = load("examples/tower.toml");
    for (az, el) in [
        (0.0, 0.0),
        (30.0, 0.0),
        (75.0, 20.0),
        (-140.0, 45.0),
        (200.0, -10.0),
    ] {
        let p = p
            .clone()
            .with_tower_angles(f64::to_radians(az), f64::to_radians(el))
            .unwrap();
        let d = derive_equations(&p, &DerivationOptions::default());
        assert_eq!(d.mass.nrows(), 6);
        assert_same(&d, &assemble_equations(&p));
    }
}

#[test]
fn tower_and_wheels_derived_equals_assembled() {
    let p = load("tests/data/tower_wheels.toml")
        .with_tower_angles(0.4, 0.3)
        .unwrap();
    let d = derive_equations(&p, &DerivationOptions::default());
    assert_eq!(d.mass.nrows(), 12);
    assert_same(&d, &assemble_equations(&p));
    // The road reaches the platform only through the tires.
    for i in 0..6 {
        let column = d.road_displacement_input.column(i);
        assert_eq!(column.iter().filter(|v| v.abs() > 0.0).count(), 1);
        assert_relative_eq!(column.amax(), 2.0e5);
    }
}

#[test]
fn exact_rotation_linearizes_like_small_angle_with_a_tower() {
    let p = load("tests/data/tower_wheels.toml");
    let small = derive_equations(&p, &DerivationOptions::default());
    let exact = derive_equations(
        &p,
        &DerivationOptions {
            rotation: roverdyn_kinematics::Rotation::Exact,
        },
    );
    assert_same(&exact, &small);
}

#[test]
fn payload_trees_derived_equal_assembled() {
    for (name, dof) in [
        ("examples/payloads.toml", 12),
        ("tests/data/payload_tree.toml", 15),
    ] {
        for (az, el) in [(0.0, 0.0), (40.0, 15.0), (-110.0, 30.0)] {
            let p = load(name)
                .with_tower_angles(f64::to_radians(az), f64::to_radians(el))
                .unwrap();
            let d = derive_equations(&p, &DerivationOptions::default());
            assert_eq!(d.mass.nrows(), dof, "{name}");
            assert_same(&d, &assemble_equations(&p));
        }
    }
}
