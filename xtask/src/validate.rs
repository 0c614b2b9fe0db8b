//! `cargo xtask validate`: the paper's §7.2 figures, cross-checks of independent routes, and
//! the errata of the printed formulas evaluated on the paper's data.

use std::path::Path;
use std::process::ExitCode;

use nalgebra::DMatrix;
use roverdyn::kinematics::Rotation;
use roverdyn::lagrange::{DerivationOptions, assemble_equations, derive_equations};
use roverdyn::modal::{MatrixPolynomial, damped_modes_polynomial, undamped_modes_polynomial};
use roverdyn::model::{ActuatorTower, RigidPart};
use roverdyn::prelude::*;

/// Cross-checks of two independent routes must agree to this relative difference.
const CROSS_CHECK_TOLERANCE: f64 = 1e-10;

/// A figure as the paper prints it: its text fixes the decimals it was rounded to.
struct Printed {
    name: &'static str,
    text: &'static str,
}

impl Printed {
    fn value(&self) -> f64 {
        self.text.parse().unwrap_or(f64::NAN)
    }

    /// Half a unit in the last printed decimal: the largest difference rounding explains.
    fn rounding_bound(&self) -> f64 {
        let decimals = self.text.split('.').nth(1).map_or(0, str::len);
        0.5 * 10f64.powi(-(decimals as i32))
    }
}

pub fn run(root: &Path) -> ExitCode {
    match validate(root) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            println!("\nvalidate: FAILED");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn validate(root: &Path) -> Result<bool, roverdyn::Error> {
    let path = root.join("examples/paper.toml");
    let platform = Platform::from_toml_file(&path)?;
    let mut ok = true;
    // The file adds a ride height the paper does not give (0.45 m, for `limits`).
    let paper = Platform::paper();
    let riding = roverdyn::model::Heights::new(0.45, 0.0, 0.0)?;
    let expected = Platform::new(
        paper.body().clone().with_heights(riding),
        paper.suspensions().to_vec(),
        paper.gravity(),
    )?;
    if platform != expected {
        println!("examples/paper.toml differs from Platform::paper() at a ride height of 0.45 m");
        ok = false;
    }
    let system = platform.linear_system()?;
    let options = ModalOptions::default();
    let analysis = ModalAnalysis::of(&system, &options)?;
    // Paper numbering: mode 1 is the highest frequency; tools list them ascending.
    let mode = |j: usize| &analysis.undamped[3 - j];

    println!(
        "roverdyn validate — Dziopa, Zuska, Więckowski, §7.2 (paper numbering: mode 1 is the highest)\n"
    );
    println!(
        "1. Printed figures (ok: the computed value rounds to the printed one, |diff| <= half a unit in its last decimal)"
    );
    println!(
        "  {:<10} {:>14} {:>20} {:>15} {:>10}  ok",
        "quantity", "paper", "roverdyn", "relative error", "bound"
    );
    let rows = [
        (
            Printed {
                name: "omega_01",
                text: "46.624917",
            },
            mode(1).omega,
        ),
        (
            Printed {
                name: "omega_02",
                text: "34.226910",
            },
            mode(2).omega,
        ),
        (
            Printed {
                name: "omega_03",
                text: "29.809825",
            },
            mode(3).omega,
        ),
        (
            Printed {
                name: "mu_21",
                text: "-0.2009206",
            },
            mode(1).shape[1],
        ),
        (
            Printed {
                name: "mu_22",
                text: "-0.5221652",
            },
            mode(2).shape[1],
        ),
        (
            Printed {
                name: "mu_32",
                text: "4.4414576",
            },
            mode(2).shape[2],
        ),
    ];
    for (printed, computed) in rows {
        let paper = printed.value();
        let pass = (computed - paper).abs() <= printed.rounding_bound();
        ok &= pass;
        println!(
            "  {:<10} {:>14} {:>20.12} {:>15.3e} {:>10.1e}  {}",
            printed.name,
            printed.text,
            computed,
            ((computed - paper) / paper).abs(),
            printed.rounding_bound() / paper.abs(),
            if pass { "ok" } else { "FAIL" }
        );
    }

    println!("\n2. Values the paper's extracted text lost (information: computed; mu_1j = 1)");
    for (name, value) in [
        ("mu_31", mode(1).shape[2]),
        ("mu_23", mode(3).shape[1]),
        ("mu_33", mode(3).shape[2]),
    ] {
        println!("  {name:<10} {value:>20.12}");
    }

    println!("\n3. Independent routes (ok: relative difference <= {CROSS_CHECK_TOLERANCE:e})");
    let mut check = |name: &str, difference: f64| {
        let pass = difference <= CROSS_CHECK_TOLERANCE;
        ok &= pass;
        println!(
            "  {name:<64} {difference:>10.2e}  {}",
            if pass { "ok" } else { "FAIL" }
        );
    };
    let poly_undamped = undamped_modes_polynomial(&system, &options)?;
    let d_omega = analysis
        .undamped
        .iter()
        .zip(&poly_undamped)
        .map(|(a, b)| rel(a.omega, b.omega))
        .fold(0.0, f64::max);
    let d_shape = analysis
        .undamped
        .iter()
        .zip(&poly_undamped)
        .map(|(a, b)| (&a.shape - &b.shape).norm() / a.shape.norm())
        .fold(0.0, f64::max);
    check(
        "analysis I: omega, symmetric eigen vs det(K - w^2 M) roots",
        d_omega,
    );
    check(
        "analysis I: shapes, symmetric eigen vs null vectors of eq. (10)",
        d_shape,
    );
    let poly_damped = damped_modes_polynomial(&system, &options)?;
    let d_s = analysis
        .damped
        .iter()
        .zip(&poly_damped)
        .map(|(a, b)| (a.eigenvalue - b.eigenvalue).norm() / a.eigenvalue.norm())
        .fold(0.0, f64::max);
    let d_mu = analysis
        .damped
        .iter()
        .zip(&poly_damped)
        .map(|(a, b)| (&a.shape - &b.shape).norm() / a.shape.norm())
        .fold(0.0, f64::max);
    check(
        "analysis II: s, state-space Schur vs det(M s^2 + C s + K) roots",
        d_s,
    );
    check(
        "analysis II: complex shapes, both routes (eqs. 15-17)",
        d_mu,
    );
    let derived = derive_equations(&platform, &DerivationOptions::default());
    let exact = derive_equations(
        &platform,
        &DerivationOptions {
            rotation: Rotation::Exact,
        },
    );
    let assembled = assemble_equations(&platform);
    for (name, a, b) in [
        ("M = d2T/dq'2 vs assembled", &derived.mass, &assembled.mass),
        (
            "K = d2V/dq2 vs assembled",
            &derived.stiffness,
            &assembled.stiffness,
        ),
        (
            "C = d2D/dq'2 vs assembled",
            &derived.damping,
            &assembled.damping,
        ),
        (
            "B_u = -d2V/dq du vs assembled",
            &derived.road_displacement_input,
            &assembled.road_displacement_input,
        ),
        (
            "B_v = -d2D/dq' du' vs assembled",
            &derived.road_velocity_input,
            &assembled.road_velocity_input,
        ),
        (
            "K from exact-rotation V vs small-angle V",
            &exact.stiffness,
            &derived.stiffness,
        ),
    ] {
        check(&format!("Lagrange: {name}"), matrix_rel(a, b));
    }
    check(
        "Lagrange: f_g = -dV/dq vs assembled",
        (&derived.gravity_load - &assembled.gravity_load).norm() / assembled.gravity_load.norm(),
    );
    let quadratic = MatrixPolynomial::damped(system.mass(), system.damping(), system.stiffness())?;
    let closed = quadratic.determinant_coefficients();
    let sampled = quadratic.determinant_by_interpolation();
    let scale = closed.iter().fold(0.0_f64, |s, c| s.max(c.abs()));
    let d_coeff = closed
        .iter()
        .zip(&sampled)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max);
    check(
        "eq. (11) coefficients: closed form vs sampled det (of max coeff)",
        d_coeff,
    );

    errata(&system, &analysis);
    ok &= crate::figures::run(&platform, &system, &analysis)?;
    ok &= crate::multibody::run(root)?;
    ok &= crate::roads::run()?;
    ok &= crate::comfort::run(root)?;
    match crate::design::run(root) {
        Ok(passed) => ok &= passed,
        Err(e) => {
            println!("  design commands: {e}  FAIL");
            ok = false;
        }
    }
    ok &= crate::payloads::run(root)?;
    ok &= crate::manoeuvres::run(root)?;
    ok &= crate::driving::run(root)?;
    ok &= crate::contact::run(root)?;
    if ok {
        println!("\nvalidate: all checks passed");
    }
    Ok(ok)
}

/// One bounded check of a validate section: what, the value, `<= bound`, ok or FAIL.
pub(crate) fn line(ok: &mut bool, what: &str, value: f64, bound: f64) {
    let pass = value <= bound;
    *ok &= pass;
    println!(
        "  {what:<78} {value:>10.2e} <= {bound:.0e}  {}",
        if pass { "ok" } else { "FAIL" }
    );
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

fn matrix_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// Each printed formula with a typo, evaluated as printed and as derived from the energies.
fn errata(system: &LinearSystem, analysis: &ModalAnalysis) {
    println!(
        "\n4. Errata of the printed formulas (information: printed term vs derived term, on the paper's data)"
    );
    let row = |what: &str, printed: f64, derived: f64| {
        println!("  {what:<72} printed {printed:>14.6e}   derived {derived:>14.6e}");
    };
    let p = Platform::paper();
    let s = p.suspensions();
    let (l1, l2, l3) = (0.75, 0.10, 0.75);
    let pair = |f: fn(&roverdyn::model::Suspension) -> f64, a: usize| f(&s[a]) + f(&s[a + 1]);
    let stiff = |x: &roverdyn::model::Suspension| x.stiffness();
    let damp = |x: &roverdyn::model::Suspension| x.damping();
    let k = system.stiffness();
    let c = system.damping();
    row(
        "k_thth = L1^2(k11+k12) - L2^2(k13+k14) - L3^2(k15+k16) [N m]",
        l1 * l1 * pair(stiff, 0) - l2 * l2 * pair(stiff, 2) - l3 * l3 * pair(stiff, 4),
        k[(1, 1)],
    );
    row(
        "c_thth = L1^2(c11+c12) - L2^2(c13+c14) - L3^2(c15+c16) [N m s]",
        l1 * l1 * pair(damp, 0) - l2 * l2 * pair(damp, 2) - l3 * l3 * pair(damp, 4),
        c[(1, 1)],
    );
    let cof = [
        k[(1, 1)] * k[(2, 2)] - k[(1, 2)] * k[(2, 1)],
        k[(2, 0)] * k[(1, 2)] - k[(2, 2)] * k[(1, 0)],
        k[(1, 0)] * k[(2, 1)] - k[(1, 1)] * k[(2, 0)],
    ];
    row(
        "b0 = k_yy (cofactor_1 + cofactor_2 + cofactor_3)",
        k[(0, 0)] * (cof[0] + cof[1] + cof[2]),
        k.determinant(),
    );
    let (m, iz, ix) = (
        system.mass()[(0, 0)],
        system.mass()[(1, 1)],
        system.mass()[(2, 2)],
    );
    let b0 = k.determinant();
    let b1 = m * cof[0]
        + iz * (k[(0, 0)] * k[(2, 2)] - k[(0, 2)] * k[(2, 0)])
        + ix * (k[(0, 0)] * k[(1, 1)] - k[(0, 1)] * k[(1, 0)]);
    let b1_printed = m * cof[0]
        + ix * (k[(0, 0)] * k[(1, 1)] - k[(0, 0)] * k[(1, 0)])
        + iz * (k[(0, 0)] * k[(2, 2)] - k[(0, 0)] * k[(2, 0)]);
    let b2 = m * ix * k[(1, 1)] + m * iz * k[(2, 2)] + ix * iz * k[(0, 0)];
    let b3 = m * ix * iz;
    row(
        "b1 (extracted text: k_yy k_thy where k_yth k_thy belongs)",
        b1_printed,
        b1,
    );
    let w2 = analysis.undamped[2].omega.powi(2);
    row(
        "eq. (7) at omega_01^2, all '+' vs alternating signs (rel. to b0)",
        (b0 + b1 * w2 + b2 * w2 * w2 + b3 * w2 * w2 * w2) / b0,
        (b0 - b1 * w2 + b2 * w2 * w2 - b3 * w2 * w2 * w2) / b0,
    );
    let mode2 = &analysis.undamped[1];
    row(
        "eqs. (9)/(14): phi amplitude ratio of mode 2, A_2j vs A_3j",
        mode2.shape[1],
        mode2.shape[2],
    );
    let residual = |w: f64| {
        ((k[(0, 0)] - m * w * w) * mode2.shape[0]
            + k[(0, 1)] * mode2.shape[1]
            + k[(0, 2)] * mode2.shape[2])
            / k[(0, 0)]
    };
    row(
        "eq. (10) row 1 for mode 2 with omega_01 vs omega_02 (rel. to k_yy)",
        residual(analysis.undamped[2].omega),
        residual(mode2.omega),
    );
    let (a, w, t) = (0.02, analysis.undamped[2].omega, 0.1);
    row(
        "option 2: u_1 at t = 0.1 s, A sin(w + a) vs A sin(w t + a) [m]",
        a * w.sin(),
        a * (w * t).sin(),
    );
    row(
        "option 2: u_6' at t = 0.1 s, A cos(w t + a) vs A w cos(w t + a) [m/s]",
        a * (w * t).cos(),
        a * w * (w * t).cos(),
    );
    // The paper gives no tower data: an illustrative tower shows the size of the typos.
    if let (Ok(co), Ok(pr)) = (
        RigidPart::new("body", 30.0, 1.2, 1.5, 0.9),
        RigidPart::new("rotor", 8.0, 0.2, 0.6, 0.5),
    ) {
        let tower = ActuatorTower::new(co, pr);
        let (psi, theta) = (30f64.to_radians(), 20f64.to_radians());
        let exact = tower.paper_inertias(psi, theta);
        let sp = psi.sin();
        let (se, ce) = theta.sin_cos();
        let along = 1.2 + 0.2 * ce * ce + 0.6 * se * se;
        println!(
            "  (tower rows: illustrative tower co = 30 kg (1.2, 1.5, 0.9), pr = 8 kg (0.2, 0.6, 0.5) kg m^2, psi = 30 deg, elevation = 20 deg)"
        );
        row(
            "tower I_wz without + (I_zco + I_zpr) cos^2 psi [kg m^2]",
            along * sp * sp,
            exact.pitch,
        );
        row(
            "tower I_wxz with I_zpr for I_xipr, no sin psi cos psi [kg m^2]",
            1.2 + 0.5 * ce * ce + 0.6 * se * se - 0.9 - 0.5,
            exact.deviation,
        );
    }
}
