//! Shared proptest strategies for the workspace-wide property tests: random valid platforms
//! and random linear systems of any size.

pub mod design;
pub mod limits;
pub mod ride;

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use roverdyn::linear::LinearSystem;
use roverdyn::model::{ActuatorTower, Body, Mount, Platform, RigidPart, Suspension, Tower};

/// log-uniform values in \[lo, hi\].
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A random rigid body: m in \[10, 2000\] kg, inertias in \[0.5, 2000\] kg m², a product of
/// inertia up to half of √(I_x I_z).
pub fn body() -> impl Strategy<Value = Body> {
    (
        log_uniform(10.0, 2000.0),
        log_uniform(0.5, 2000.0),
        log_uniform(0.5, 2000.0),
        -0.5..0.5f64,
    )
        .prop_map(|(m, ix, iz, f)| Body::new(m, ix, iz, f * (ix * iz).sqrt()).expect("valid body"))
}

/// A random valid platform: 3–12 suspensions at x ∈ \[−2, 2\] m, z ∈ \[−1, 1\] m, stiffness
/// 1e3–1e6 N/m, damping from none through light to heavy (up to about three times the
/// critical value of the suspension carrying its share of the mass alone).
pub fn platform() -> impl Strategy<Value = Platform> {
    (body(), 3usize..=12)
        .prop_flat_map(|(body, n)| {
            let mass = body.mass();
            let suspension = (
                -2.0..2.0f64,
                -1.0..1.0f64,
                log_uniform(1e3, 1e6),
                prop_oneof![Just(0.0), log_uniform(1e-3, 3.0)],
            );
            (
                Just(body),
                proptest::collection::vec(suspension, n),
                Just(mass),
            )
        })
        .prop_filter_map(
            "suspension points must not be collinear",
            |(body, raw, mass)| {
                let n = raw.len() as f64;
                let suspensions = raw
                    .into_iter()
                    .enumerate()
                    .map(|(i, (x, z, k, ratio))| {
                        let c = ratio * 2.0 * (k * mass / n).sqrt();
                        Suspension::new(i + 1, None, x, z, k, c).expect("valid suspension")
                    })
                    .collect();
                let platform = Platform::new(body, suspensions, 9.81).ok()?;
                // Keep layouts a little away from collinear, where K is nearly singular.
                let k = LinearSystem::from_platform(&platform)
                    .ok()?
                    .stiffness()
                    .clone();
                let eig = nalgebra::SymmetricEigen::new(k).eigenvalues;
                (eig.min() > 1e-8 * eig.max()).then_some(platform)
            },
        )
}

/// A random symmetric positive definite n × n matrix with eigenvalues in \[lo, hi\].
pub fn spd(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = DMatrix<f64>> {
    (
        proptest::collection::vec(-1.0..1.0f64, n * n),
        proptest::collection::vec(log_uniform(lo, hi), n),
    )
        .prop_map(move |(entries, eigenvalues)| {
            let q = DMatrix::from_vec(n, n, entries).qr().q();
            &q * DMatrix::from_diagonal(&DVector::from_vec(eigenvalues)) * q.transpose()
        })
}

/// A random linear system with 2–6 degrees of freedom and no road input.
pub fn linear_system() -> impl Strategy<Value = LinearSystem> {
    (2usize..=6)
        .prop_flat_map(|n| (spd(n, 1.0, 100.0), spd(n, 0.01, 50.0), spd(n, 1e2, 1e5)))
        .prop_map(|(m, c, k)| {
            let n = m.nrows();
            LinearSystem::new(
                m,
                c,
                k,
                DMatrix::zeros(n, 0),
                DMatrix::zeros(n, 0),
                DVector::zeros(n),
            )
            .expect("SPD matrices make a valid system")
        })
}

/// All 2n eigenvalues from the one-entry-per-pair list of the damped analysis: each entry with
/// Im s > 0 stands for itself and its conjugate.
pub fn all_eigenvalues(modes: &[roverdyn::modal::DampedMode]) -> Vec<nalgebra::Complex<f64>> {
    modes
        .iter()
        .flat_map(|m| {
            if m.eigenvalue.im > 0.0 {
                vec![m.eigenvalue, m.eigenvalue.conj()]
            } else {
                vec![m.eigenvalue]
            }
        })
        .collect()
}

/// The same platform with every damping coefficient set to zero.
pub fn without_damping(p: &Platform) -> Platform {
    let suspensions = p
        .suspensions()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Suspension::new(i + 1, None, s.x(), s.z(), s.stiffness(), 0.0).expect("valid")
        })
        .collect();
    Platform::new(p.body().clone(), suspensions, p.gravity()).expect("valid")
}

/// A random rigid part of the tower: mass 1–100 kg, principal inertias 0.01–5 kg m².
fn rigid_part(which: &'static str) -> impl Strategy<Value = RigidPart> {
    (
        log_uniform(1.0, 100.0),
        log_uniform(0.01, 5.0),
        log_uniform(0.01, 5.0),
        log_uniform(0.01, 5.0),
    )
        .prop_map(move |(m, a, b, c)| RigidPart::new(which, m, a, b, c).expect("valid part"))
}

/// A random valid platform (as [`platform`]) carrying a random tower: base within the
/// platform's footprint at 0–0.5 m height, centre of mass up to 0.6 m above it, 3–6 mounts
/// of 1e4–1e6 N/m around it (not collinear), any azimuth and elevation.
pub fn tower_platform() -> impl Strategy<Value = Platform> {
    let mount = (
        -0.4..0.4f64,
        -0.4..0.4f64,
        log_uniform(1e4, 1e6),
        0.0..500.0f64,
    );
    (
        platform(),
        rigid_part("body"),
        rigid_part("rotor"),
        (-0.5..0.5f64, 0.0..0.5f64, -0.3..0.3f64),
        (-0.2..0.2f64, 0.05..0.6f64, -0.2..0.2f64),
        proptest::collection::vec(mount, 3..=6),
        (-3.2..3.2f64, -1.5..1.5f64),
    )
        .prop_filter_map(
            "mount points must not be collinear",
            |(platform, body, rotor, (bx, by, bz), (dx, dy, dz), mounts, (az, el))| {
                let mounts = mounts
                    .into_iter()
                    .enumerate()
                    .map(|(j, (x, z, k, c))| {
                        Mount::new(j + 1, None, bx + x, bz + z, k, c).expect("valid mount")
                    })
                    .collect();
                let base = [bx, by, bz];
                let centre = [bx + dx, by + dy, bz + dz];
                let parts = ActuatorTower::new(body, rotor);
                let tower = Tower::new(parts, base, centre, mounts, az, el).ok()?;
                platform.with_tower(tower).ok()
            },
        )
}
