//! A user of the model, excitation and response crates: the paper's platform driving at 2 m/s
//! over a 5 cm half-sine bump 30 cm long, its peak bounce and pitch, and the energy balance.
//! Run: `cargo run --example road_response`.

use roverdyn_excitation::{MovingRoad, Obstacle, ObstacleShape};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;
use roverdyn_response::{Method, SimulationOptions, energy, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let platform = Platform::paper();
    let system = LinearSystem::from_platform(&platform)?;
    // Each suspension reads its track at its own x: the rear ones meet the bump later.
    let points = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let bump = || Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.3, 1.0).map(Box::new);
    let road = MovingRoad::new(points, 2.0, bump()?, bump()?)?;
    let options = SimulationOptions {
        duration: 4.0,
        dt: 1e-3,
        method: Method::Dopri5,
        ..SimulationOptions::default()
    };
    let response = simulate(&system, &road, &options)?;
    let peak = |i: usize| {
        (0..response.len())
            .map(|k| response.q(k)[i].abs())
            .fold(0.0, f64::max)
    };
    println!(
        "peak bounce {:.4} m, pitch {:.4} rad, roll {:.2e} rad",
        peak(0),
        peak(1),
        peak(2)
    );
    let account = energy(&system, &Layout::of(&platform), &response)?;
    let last = response.len() - 1;
    println!(
        "road work {:.3} J, dissipated {:.3} J, energy balance {:.2e} J",
        account.road_work[last],
        account.dissipated[last],
        account.balance(last)
    );
    Ok(())
}
