//! `cargo xtask validate`, section 11: payload trees (docs/conventions.md "Payloads: a tree of
//! bodies on mounts") against independent routes — the equations derived from the energies
//! against the hand-assembled ones, the stiff-mount limit against one composite rigid body
//! (tests/support/limits.rs), and a chain's matrices against the SymPy derivation of
//! tests/reference/payload_tree.py. Every line is a check against a stated bound.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use roverdyn::kinematics::Layout;
use roverdyn::lagrange::{DerivationOptions, assemble_equations, derive_equations};
use roverdyn::prelude::*;
use roverdyn_suite::limits::{composite_frequencies, stiffened_mounts};

/// The two payload models of the derivation and limit checks.
const MODELS: [&str; 2] = ["examples/payloads.toml", "tests/data/payload_tree.toml"];

fn check(ok: &mut bool, what: &str, value: f64, bound: f64) {
    let pass = value <= bound;
    *ok &= pass;
    println!(
        "  {what:<78} {value:>10.2e} <= {bound:.0e}  {}",
        if pass { "ok" } else { "FAIL" }
    );
}

/// |a − b| at its largest over b's largest entry (NaN for different shapes: a failed check).
fn matrix_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.shape() != b.shape() {
        return f64::NAN;
    }
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

fn vector_rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    if a.len() != b.len() {
        return f64::NAN;
    }
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!(
        "\n11. Payloads (examples/payloads.toml, tests/data/payload_tree.toml, tests/data/payload_chain.toml)"
    );
    let mut ok = true;

    for name in MODELS {
        let platform = Platform::from_toml_file(root.join(name))?;
        let dof = Layout::of(&platform).names().len();
        println!("  {name} ({dof} DOF):");

        // (a) Derived (energies, hyper-dual) vs assembled (m AᵀA per payload) at four angles.
        let mut worst: f64 = 0.0;
        for (az, el) in [(0.0, 0.0), (40.0, 15.0), (135.0, -20.0), (250.0, 60.0)] {
            let p = platform
                .clone()
                .with_tower_angles(f64::to_radians(az), f64::to_radians(el))?;
            let d = derive_equations(&p, &DerivationOptions::default());
            let a = assemble_equations(&p);
            for (x, y) in [
                (&d.mass, &a.mass),
                (&d.stiffness, &a.stiffness),
                (&d.damping, &a.damping),
                (&d.road_displacement_input, &a.road_displacement_input),
                (&d.road_velocity_input, &a.road_velocity_input),
            ] {
                worst = worst.max(matrix_rel(x, y));
            }
            worst = worst.max(vector_rel(&d.gravity_load, &a.gravity_load));
        }
        check(
            &mut ok,
            "  M, K, C, B_u, B_v, f_g: derived from T, V, D vs assembled (4 angle pairs)",
            worst,
            1e-12,
        );

        // (b) Every mount (the tower's and the payloads') stiffened: the lowest three
        // frequencies tend to those of one rigid body of all the bodies, as 1/k.
        let gap = |factor: f64| -> Result<f64, roverdyn::Error> {
            let stiff = stiffened_mounts(&platform, factor);
            let composite = composite_frequencies(&stiff);
            let modes = stiff.modal()?;
            Ok(modes
                .undamped
                .iter()
                .zip(&composite)
                .map(|(m, w)| ((m.omega - w) / w).abs())
                .fold(0.0, f64::max))
        };
        let (g2, g3, g4) = (gap(1e2)?, gap(1e3)?, gap(1e4)?);
        println!(
            "    stiff mounts: lowest three vs composite body at k x 1e2, 1e3, 1e4: {g2:.3e}, {g3:.3e}, {g4:.3e}"
        );
        check(
            &mut ok,
            "  stiff mounts: |gap(10k)/gap(k) - 0.1| (the 1/k rate), worst of two decades",
            (g3 / g2 - 0.1).abs().max((g4 / g3 - 0.1).abs()),
            2e-2,
        );
        check(
            &mut ok,
            "  stiff mounts: gap at 1e4 x the mount stiffness",
            g4,
            5e-5,
        );
    }

    // (c) The chain (a head on a mast listed before it, a box beside) against SymPy.
    // Unreadable, the reference gives no matrices: every line below fails.
    let reference = std::fs::read_to_string(root.join("tests/reference/payload_reference.json"))
        .unwrap_or_else(|e| {
            println!("    tests/reference/payload_reference.json: {e}  FAIL");
            String::new()
        });
    let chain = Platform::from_toml_file(root.join("tests/data/payload_chain.toml"))?;
    let d = derive_equations(&chain, &DerivationOptions::default());
    println!(
        "  tests/data/payload_chain.toml ({} DOF) vs SymPy (tests/reference/payload_reference.json):",
        d.mass.nrows()
    );
    // SymPy names the platform's coordinates y_platform, …; the bodies in file order as here.
    let names: Vec<String> = Layout::of(&chain)
        .names()
        .iter()
        .map(ToString::to_string)
        .collect();
    let expected: Option<Vec<String>> = bracketed(&reference, "dof").map(|list| {
        list.split(',')
            .map(|s| s.trim().trim_matches('"').replace("_platform", ""))
            .collect()
    });
    if expected.as_ref() != Some(&names) {
        println!("    coordinates: SymPy's {expected:?}, the model's {names:?}  FAIL");
        ok = false;
    }
    for (key, label, derived) in [
        ("mass", "M", &d.mass),
        ("stiffness", "K", &d.stiffness),
        ("damping", "C", &d.damping),
    ] {
        let value = reference_matrix(&reference, key).map_or(f64::NAN, |r| matrix_rel(derived, &r));
        check(
            &mut ok,
            &format!("  {label}: derived from T, V, D vs SymPy, of the matrix's largest entry"),
            value,
            1e-13,
        );
    }
    let gravity = bracketed(&reference, "gravity_load")
        .and_then(numbers)
        .map_or(f64::NAN, |f| {
            vector_rel(&d.gravity_load, &DVector::from_vec(f))
        });
    check(
        &mut ok,
        "  f_g: derived vs SymPy, of its largest entry",
        gravity,
        1e-13,
    );
    Ok(ok)
}

/// The text inside the brackets of `key`'s array in tests/reference/payload_reference.json.
/// A reader of that file's shape only (arrays of strings and of arrays of strings, numbers
/// written as strings), so that xtask needs no JSON dependency.
fn bracketed<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let body = &text[text.find(&format!("\"{key}\""))?..];
    let open = body.find('[')?;
    let mut depth = 0usize;
    for (i, ch) in body[open..].char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return Some(&body[open + 1..open + i]);
                }
            }
            _ => {}
        }
    }
    None
}

/// The numbers of a comma-separated list of quoted numbers.
fn numbers(list: &str) -> Option<Vec<f64>> {
    list.split(',')
        .map(|s| s.trim().trim_matches('"').parse().ok())
        .collect()
}

/// The square matrix under `key`: rows of quoted numbers.
fn reference_matrix(text: &str, key: &str) -> Option<DMatrix<f64>> {
    let rows: Vec<Vec<f64>> = bracketed(text, key)?
        .split(']')
        .filter_map(|row| row.split_once('[').map(|(_, r)| r))
        .map(numbers)
        .collect::<Option<_>>()?;
    let n = rows.len();
    if rows.iter().any(|r| r.len() != n) {
        return None;
    }
    Some(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}
