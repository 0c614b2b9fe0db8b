//! The random-road spectra against the time domain: a long ISO 8608 run of the same road
//! (the same class, band and track correlation), weighted by the digital realisation of the
//! same ISO 2631-1 filter, gives the same r.m.s. values as the spectral route.

use roverdyn::excitation::{Iso8608, MovingRoad};
use roverdyn::kinematics::{BodyFrame, Layout, Rotation};
use roverdyn::prelude::*;
use roverdyn::response::{Method, SimulationOptions, simulate_blocks};
use roverdyn_comfort::{Point, RandomRoad, WD, WK, ride};

/// Statistical tolerance of an r.m.s. from a finite run. The road is 1000 harmonics of fixed
/// amplitude and random phase, Δn = 2.82e-3 cycles/m apart: over T seconds the cross terms of
/// two harmonics average to ~1/(Δω T), Δω = 2π Δn v. With v = 2 m/s and T = 1200 s that is
/// 0.024 for neighbours; summed incoherently over the N_eff harmonics that carry a quantity
/// it leaves ≈ 1.3/(Δω T √N_eff) of its mean square, 1.5 % of the r.m.s. for N_eff ≈ 10 (an
/// acceleration dominated by the top of the band). 4 % bounds it with margin; the spectral
/// grid (4000 frequencies) and the 2 ms step add ~1e-3.
const TOLERANCE: f64 = 0.04;

/// Running mean square of a series, from sample `start` on.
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

fn check(platform: &Platform, point: Point, speed: f64, correlation: f64) {
    let layout = Layout::of(platform);
    let system = platform.linear_system().unwrap();
    let mut iso = Iso8608::class("C", 7).unwrap();
    iso.correlation = correlation;
    let road = RandomRoad { iso, speed };
    let spectra = ride(&system, &layout, platform, &road, &point, 4000).unwrap();

    let (left, right) = iso.spectral_tracks().unwrap();
    let points = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let moving = MovingRoad::new(points, speed, Box::new(left), Box::new(right)).unwrap();
    let (dt, duration, settle) = (2e-3, 1220.0, 20.0);
    let options = SimulationOptions {
        duration,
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
    let mut sums: [MeanSquare; 6] = Default::default();
    let mut index = 0usize;
    let suspension = &layout.elements()[0];
    simulate_blocks(&system, &moving, &options, 4096, &mut |block| {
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
    .unwrap();
    let cases = [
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
    ];
    for (what, time, spectral) in cases {
        let error = (time / spectral - 1.0).abs();
        println!(
            "{what}: time {time:.6e}, spectral {spectral:.6e}, {:.3} %",
            100.0 * error
        );
        assert!(
            error < TOLERANCE,
            "{what}: time domain {time}, spectral {spectral}"
        );
    }
}

#[test]
fn spectral_rms_equals_the_time_domain_on_the_paper_platform() {
    let point = Point {
        frame: BodyFrame::PLATFORM,
        position: [0.3, 0.4, 0.2],
    };
    check(&Platform::paper(), point, 2.0, 0.0);
}

#[test]
fn spectral_rms_equals_the_time_domain_at_the_tower_with_correlated_tracks() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let platform = Platform::from_toml_file(root.join("examples/tower.toml")).unwrap();
    let layout = Layout::of(&platform);
    let tower = platform.tower().unwrap();
    let point = Point {
        frame: layout.tower_frame().unwrap(),
        position: tower.centre_of_mass(),
    };
    check(&platform, point, 3.0, 0.6);
}
