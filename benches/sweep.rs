//! Criterion benchmarks of the sweep's variant evaluation (group `sweep`): one variant of the
//! paper platform with all six dampers and all six stiffnesses varied (the 3-DOF fixed-size
//! route), and one of the tower model over azimuth × mount damping (M from the turning
//! tower, C replaced, the Newton analysis), by `roverdyn_design::sweep::Sweep::modes`; the
//! values are drawn by the design as `sweep` draws them, a random variant each time (nothing
//! shared between variants). Then the tower's grid as the command computes it:
//! `roverdyn_scenario::sweep::Sweep::run` over 11 azimuths × 71 dampings on one thread, CSV
//! text included, where a row of dampings shares the undamped modes of its M and
//! K (reported per variant: `row/…` time ÷ 781). The whole-process figures (output written)
//! are in BENCHMARKS.md, *Sweeps*.
//! Run: `cargo bench --bench sweep`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use roverdyn_scenario::LoadedModel;
use roverdyn_scenario::sweep::{Design, Sweep, Vary};
use std::hint::black_box;

fn prepared(model: &str, keys: &[&str]) -> Sweep {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = LoadedModel::read(&root.join(model)).expect("a valid model");
    let axes = keys
        .iter()
        .map(|k| Vary::parse(k).expect("a range"))
        .collect();
    Sweep::new(text, axes, Design::Grid).expect("a valid sweep")
}

fn sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("sweep");
    let cases = [
        (
            "paper_dampers_stiffnesses",
            prepared(
                "examples/paper.toml",
                &[
                    "suspension.*.damping=100:1098:1",
                    "suspension.*.stiffness=30000:59970:30",
                ],
            ),
        ),
        (
            "tower_azimuth_damping",
            prepared(
                "examples/tower.toml",
                &[
                    "tower.azimuth_deg=0:180:0.1",
                    "tower.mount.*.damping=50:400:5",
                ],
            ),
        ),
    ];
    for (id, sweep) in &cases {
        let mut v = 0u64;
        group.bench_function(BenchmarkId::new("variant", id), |b| {
            b.iter(|| {
                let sweep = sweep.typed();
                v = (v + 7919) % sweep.variants();
                let values = sweep.values(v).expect("a variant of the design");
                sweep.modes(black_box(&values))
            })
        });
    }
    let grid = prepared(
        "examples/tower.toml",
        &[
            "tower.azimuth_deg=30:31:0.1",
            "tower.mount.*.damping=50:400:5",
        ],
    );
    assert_eq!(grid.variants(), 781);
    group.bench_function(BenchmarkId::new("row", "tower_azimuth_damping_781"), |b| {
        b.iter(|| {
            let mut bytes = 0;
            grid.run((1, 1), 0, 1, &mut |text, _| {
                bytes += text.len();
                Ok(())
            })
            .expect("the sweep runs");
            black_box(bytes)
        })
    });
    group.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
