//! A loop of one computation, for counting instructions with callgrind (BENCHMARKS.md):
//! the counts are steadier than this VM's wall times.
//!
//! ```sh
//! cargo build --release --example instruction_counts
//! valgrind --tool=callgrind target/release/examples/instruction_counts modal examples/tower.toml 1000
//! valgrind --tool=callgrind target/release/examples/instruction_counts slew 1
//! valgrind --tool=callgrind target/release/examples/instruction_counts response rk4 10
//! ```
//!
//! `modal MODEL N`: N full analyses by the Newton route (divide the total by N); `fixed MODEL
//! N`: N full analyses of a 3-DOF model on the fixed-size path (`System3::analyze`, as `cargo
//! bench --bench modal` times `full_analysis/fixed`); `slew N`: N 10 s slewing runs of
//! `examples/tower.toml` with dopri5 at 1 kHz, as `cargo bench --bench multibody` times them;
//! `response METHOD N`: N of `cargo bench --bench response`'s runs of METHOD (exact, rk4,
//! dopri5, newmark: 10 s of the paper platform's free vibration from y0 = 0.02 m at 1 kHz, the
//! buffers reused).

use roverdyn::excitation::{Slew, SmoothRoad};
use roverdyn::lagrange::TurningTower;
use roverdyn::modal::{ModalAnalysis, ModalOptions, Route, System3};
use roverdyn::prelude::*;
use roverdyn::response::{
    Method, Response, SimulationOptions, Slewing, simulate_into, simulate_slewing,
};
use std::hint::black_box;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage =
        "usage: instruction_counts modal MODEL N | fixed MODEL N | slew N | response METHOD N";
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["modal", model, n] => {
            let system = Platform::from_toml_file(model)?.linear_system()?;
            let options = ModalOptions {
                route: Route::Newton,
                ..ModalOptions::default()
            };
            for _ in 0..n.parse::<usize>()? {
                black_box(ModalAnalysis::of(black_box(&system), &options)?);
            }
        }
        ["fixed", model, n] => {
            let system = Platform::from_toml_file(model)?.linear_system()?;
            let fixed = System3::from_linear(&system).ok_or("the fixed-size path is for 3 DOF")?;
            let options = ModalOptions::default();
            for _ in 0..n.parse::<usize>()? {
                black_box(black_box(&fixed).analyze(&options)?);
            }
        }
        ["slew", n] => {
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
            let tower = Platform::from_toml_file(root.join("examples/tower.toml"))?;
            let system = tower.linear_system()?;
            let turning = TurningTower::new(&tower).ok_or("the model has no tower")?;
            let slew = Slew::new(
                (0.0, 90f64.to_radians()),
                (0.0, 30f64.to_radians()),
                0.5,
                2.0,
            )?;
            let slewing = Slewing {
                tower: &turning,
                slew: &slew,
            };
            let options = SimulationOptions {
                duration: 10.0,
                dt: 1e-3,
                method: Method::Dopri5,
                ..SimulationOptions::default()
            };
            let road = SmoothRoad { suspensions: 6 };
            for _ in 0..n.parse::<usize>()? {
                black_box(simulate_slewing(
                    black_box(&system),
                    &slewing,
                    &road,
                    &options,
                )?);
            }
        }
        ["response", method, n] => {
            let method = match *method {
                "exact" => Method::Exact,
                "rk4" => Method::Rk4,
                "dopri5" => Method::Dopri5,
                "newmark" => Method::Newmark,
                _ => return Err(usage.into()),
            };
            let system = Platform::paper().linear_system()?;
            let road = SmoothRoad { suspensions: 6 };
            let options = SimulationOptions {
                duration: 10.0,
                dt: 1e-3,
                method,
                initial: vec![0.02, 0.0, 0.0],
                ..SimulationOptions::default()
            };
            let mut out = Response::default();
            for _ in 0..n.parse::<usize>()? {
                simulate_into(black_box(&system), &road, black_box(&options), &mut out)?;
            }
        }
        _ => return Err(usage.into()),
    }
    Ok(())
}
