//! Criterion benchmarks of the designer's commands: the random-road ride (group `comfort`): one
//! speed, 2000 frequencies, on the paper platform and the tower model (6 DOF) with the
//! payload's acceleration, as `roverdyn comfort` computes it; and the sensitivities of the
//! paper platform to all its parameters (group `sensitivity`). Run: `cargo bench --bench
//! comfort` (figures: BENCHMARKS.md).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use roverdyn::comfort::{Point, RandomRoad, ride};
use roverdyn::excitation::Iso8608;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use std::hint::black_box;

fn comfort(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut group = c.benchmark_group("comfort");
    for (id, file) in [
        ("paper_3dof", "examples/paper.toml"),
        ("tower_6dof", "examples/tower.toml"),
    ] {
        let platform = Platform::from_toml_file(root.join(file)).expect("a valid model");
        let layout = Layout::of(&platform);
        let system = platform.linear_system().expect("valid");
        let point = Point {
            frame: layout.tower_frame().unwrap_or(layout.platform_frame()),
            position: platform.tower().map_or([0.0; 3], |t| t.centre_of_mass()),
        };
        let road = RandomRoad {
            iso: Iso8608::class("C", 1).expect("a class"),
            speed: 2.0,
        };
        group.bench_function(BenchmarkId::new("ride_2000", id), |b| {
            b.iter(|| ride(black_box(&system), &layout, &platform, &road, &point, 2000))
        });
    }
    group.finish();
    let text =
        roverdyn_scenario::LoadedModel::read(&root.join("examples/paper.toml")).expect("a model");
    c.bench_function("sensitivity/paper_all_parameters", |b| {
        b.iter(|| roverdyn_scenario::sensitivity(black_box(&text)))
    });
}

criterion_group!(benches, comfort);
criterion_main!(benches);
