//! The random-road spectra against the time domain (used by `tests/ride.rs` and `cargo xtask
//! validate`): a long ISO 8608 run of the same road (class, band, track correlation),
//! weighted by the digital realisation of the same ISO 2631-1 filters, against the spectral
//! route's r.m.s. values.

use roverdyn::comfort::{Point, RandomRoad, WD, WK, ride};
use roverdyn::excitation::{Iso8608, MovingRoad};
use roverdyn::kinematics::{Layout, Rotation};
use roverdyn::prelude::*;
use roverdyn::response::{Method, SimulationOptions, simulate_blocks};

/// Statistical tolerance of an r.m.s. from finite runs. The road is 1000 harmonics of fixed
/// amplitude and random phase, Δn = 2.82e-3 cycles/m apart. Two errors remain in a run of T
/// seconds: (a) cross terms of neighbouring harmonics average to ~1/(Δω T), Δω = 2π Δn v
/// (0.05 at v = 2 m/s, T = 600 s); (b) the left and right tracks share their frequencies, so
/// in one realisation each harmonic pair is fully coherent with a random phase difference —
/// the tracks are independent only over the ensemble of seeds. For a quantity carried by a few
/// harmonics (the bounce, by the bottom of the band) (b) moves one run's r.m.s. by up to
/// ±16 % (seeds 1, 2, 3, 7 on the paper platform). Pooling [`SEEDS`] runs divides both by
/// √12 ≈ 3.5; 4 % bounds what is left with margin (observed ≤ 1.6 %); the spectral grid
/// (4000 frequencies), the bins' midpoint rule (≤ 1.3 % on the lowest bin's power) and the
/// 2 ms step add ~1e-3.
pub const TOLERANCE: f64 = 0.04;

/// Seconds of each run kept for the statistics, after the first 20 s.
pub const KEPT: f64 = 600.0;

/// The seeds of the pooled runs.
pub const SEEDS: [u64; 12] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];

/// Running mean square of a series.
#[derive(Default)]
struct MeanSquare {
    sum: f64,
    count: usize,
}

impl MeanSquare {
    fn add(&mut self, v: f64) {
        self.sum += v * v;
        self.count += 1;
    }

    fn rms(&self) -> f64 {
        (self.sum / self.count as f64).sqrt()
    }
}

/// (quantity, time-domain r.m.s. pooled over [`SEEDS`], spectral r.m.s.) of `platform` on a
/// class C road at `speed` with the tracks' `correlation`, at `point`: bounce, the point's
/// vertical acceleration, its Wk, Wd, Wd weighted vertical, longitudinal and lateral
/// accelerations, suspension 1's travel.
///
/// # Panics
/// If the model or the run is invalid (the callers pass committed models).
#[must_use]
pub fn ride_against_time_domain(
    platform: &Platform,
    point: Point,
    speed: f64,
    correlation: f64,
) -> Vec<(&'static str, f64, f64)> {
    let layout = Layout::of(platform);
    let system = platform.linear_system().expect("a valid model");
    let mut iso = Iso8608::class("C", 1).expect("a class");
    iso.correlation = correlation;
    let road = RandomRoad { iso, speed };
    let spectra = ride(&system, &layout, platform, &road, &point, 4000).expect("a ride");
    let mut sums: [MeanSquare; 6] = Default::default();
    for seed in SEEDS {
        iso.seed = seed;
        run_seed(platform, &system, &layout, &iso, point, speed, &mut sums);
    }
    vec![
        (
            "bounce y",
            sums[0].rms(),
            spectra.rms(&spectra.coordinates[0]),
        ),
        (
            "vertical acceleration",
            sums[1].rms(),
            spectra.rms(&spectra.point[0]),
        ),
        (
            "Wk vertical",
            sums[2].rms(),
            spectra.weighted_rms(&spectra.point[0], &WK),
        ),
        (
            "Wd longitudinal",
            sums[3].rms(),
            spectra.weighted_rms(&spectra.point[1], &WD),
        ),
        (
            "Wd lateral",
            sums[4].rms(),
            spectra.weighted_rms(&spectra.point[2], &WD),
        ),
        (
            "travel of suspension 1",
            sums[5].rms(),
            spectra.rms(&spectra.suspensions[0].travel),
        ),
    ]
}

/// One run of the road with `iso`'s seed; its samples after the first 20 s are added to `sums`.
fn run_seed(
    platform: &Platform,
    system: &LinearSystem,
    layout: &Layout,
    iso: &Iso8608,
    point: Point,
    speed: f64,
    sums: &mut [MeanSquare; 6],
) {
    let (left, right) = iso.spectral_tracks().expect("tracks");
    let points = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let moving = MovingRoad::new(points, speed, Box::new(left), Box::new(right)).expect("a road");
    let (dt, settle) = (2e-3, 20.0);
    let options = SimulationOptions {
        duration: settle + KEPT,
        dt,
        method: Method::Exact,
        ..SimulationOptions::default()
    };
    // Streamed: the statistics are accumulated sample by sample, memory stays one block.
    let mut filters = [
        WK.digital(1.0 / dt),
        WD.digital(1.0 / dt),
        WD.digital(1.0 / dt),
    ];
    let mut index = 0usize;
    let suspension = &layout.elements()[0];
    simulate_blocks(system, &moving, &options, 4096, &mut |block| {
        // Later blocks begin with the previous block's last sample.
        let first = usize::from(index > 0);
        for k in first..block.len() {
            let a = point.frame.point_velocity(block.q_ddot(k), point.position);
            let (vertical, longitudinal, lateral) = (a[1], a[0], a[2]);
            let weighted = [
                filters[0].step(vertical),
                filters[1].step(longitudinal),
                filters[2].step(lateral),
            ];
            if index as f64 * dt >= settle {
                sums[0].add(block.q(k)[0]);
                sums[1].add(vertical);
                for (sum, w) in sums[2..5].iter_mut().zip(weighted) {
                    sum.add(w);
                }
                sums[5].add(suspension.deflection(block.q(k), block.u(k), Rotation::SmallAngle));
            }
            index += 1;
        }
        Ok(())
    })
    .expect("the run");
}
