//! `cargo xtask validate`, section 9: ride and comfort. The ISO 2631-1 weightings against the
//! standard's Table 3, and the spectral r.m.s. values against long time-domain runs weighted
//! by the digital filters. Every line is a check against a stated bound.

use std::path::Path;

use roverdyn::comfort::{Point, WD, WK};
use roverdyn::kinematics::{BodyFrame, Layout};
use roverdyn::prelude::*;
use roverdyn_suite::ride::{KEPT, SEEDS, TOLERANCE, ride_against_time_domain};

use crate::validate::line as check;

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!("\n9. Ride and comfort: ISO 2631-1 weightings, random-road spectra vs time domain");
    let mut ok = true;
    let table = include_str!("../../crates/comfort/tests/iso2631_table.csv");
    let (mut worst_k, mut worst_d, mut misprint) = (0.0f64, 0.0f64, 0.0);
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("frequency"))
    {
        let v: Vec<f64> = line.split(',').filter_map(|x| x.parse().ok()).collect();
        let (f, wk, wd) = (v[0], v[1], v[2]);
        worst_k = worst_k.max((1000.0 * WK.magnitude(f) / wk - 1.0).abs());
        if (f - 10.0).abs() < 1e-9 {
            // The table's Wd at 10 Hz reads 212: a misprint of 202 (its 1/f neighbours agree).
            misprint = (1000.0 * WD.magnitude(f) / 202.0 - 1.0).abs();
        } else {
            worst_d = worst_d.max((1000.0 * WD.magnitude(f) / wd - 1.0).abs());
        }
    }
    check(
        &mut ok,
        "Wk vs ISO 2631-1 Table 3, 37 one-third octaves 0.1-400 Hz (relative)",
        worst_k,
        1e-2,
    );
    check(
        &mut ok,
        "Wd vs Table 3, 36 one-third octaves (relative)",
        worst_d,
        1e-2,
    );
    check(
        &mut ok,
        "Wd at 10 Hz vs 202 (the table's 212 is a misprint of it)",
        misprint,
        1e-2,
    );
    let tower = Platform::from_toml_file(root.join("examples/tower.toml"))?;
    let layout = Layout::of(&tower);
    let cases = [
        (
            "paper platform, 2 m/s, independent tracks, point (0.3, 0.4, 0.2)",
            Platform::paper(),
            Point {
                frame: BodyFrame::PLATFORM,
                position: [0.3, 0.4, 0.2],
            },
            2.0,
            0.0,
        ),
        (
            "tower model, 3 m/s, rho = 0.6, the tower's centre of mass",
            tower.clone(),
            Point {
                frame: layout.tower_frame().expect("a tower"),
                position: tower.tower().expect("a tower").centre_of_mass(),
            },
            3.0,
            0.6,
        ),
    ];
    for (name, platform, point, speed, rho) in cases {
        println!(
            "  class C, {name}: {} runs of {KEPT} s (seeds pooled) vs spectra (relative, statistical bound)",
            SEEDS.len()
        );
        for (what, time, spectral) in ride_against_time_domain(&platform, point, speed, rho) {
            check(
                &mut ok,
                &format!("    {what} r.m.s."),
                (time / spectral - 1.0).abs(),
                TOLERANCE,
            );
        }
    }
    Ok(ok)
}
