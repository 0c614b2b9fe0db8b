//! Criterion benchmarks of the modal solvers on the paper's platform (group `modal`).
//!
//! Ids: `undamped_eigen`, `undamped_polynomial`, `damped_eigen`, `damped_polynomial`,
//! `full_analysis` (static equilibrium + analysis I + analysis II + shapes), each with a
//! `fixed` (SMatrix, 3 DOF) and a `dynamic` (DMatrix, any DOF) variant.
//! Run: `cargo bench --bench modal` (figures: BENCHMARKS.md).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use roverdyn::modal::{
    ModalAnalysis, ModalOptions, System3, damped_modes_eigen, damped_modes_polynomial,
    undamped_modes_eigen, undamped_modes_polynomial,
};
use roverdyn::prelude::*;
use std::hint::black_box;

fn modal(c: &mut Criterion) {
    let system = Platform::paper()
        .linear_system()
        .expect("the paper's platform is valid");
    let fixed = System3::from_linear(&system).expect("3 DOF");
    let o = ModalOptions::default();
    let mut group = c.benchmark_group("modal");

    group.bench_function(BenchmarkId::new("undamped_eigen", "fixed"), |b| {
        b.iter(|| black_box(&fixed).undamped_eigen(&o))
    });
    group.bench_function(BenchmarkId::new("undamped_eigen", "dynamic"), |b| {
        b.iter(|| undamped_modes_eigen(black_box(&system), &o))
    });
    group.bench_function(BenchmarkId::new("undamped_polynomial", "fixed"), |b| {
        b.iter(|| black_box(&fixed).undamped_polynomial(&o))
    });
    group.bench_function(BenchmarkId::new("undamped_polynomial", "dynamic"), |b| {
        b.iter(|| undamped_modes_polynomial(black_box(&system), &o))
    });
    group.bench_function(BenchmarkId::new("damped_eigen", "fixed"), |b| {
        b.iter(|| black_box(&fixed).damped_eigen(&o))
    });
    group.bench_function(BenchmarkId::new("damped_eigen", "dynamic"), |b| {
        b.iter(|| damped_modes_eigen(black_box(&system), &o))
    });
    group.bench_function(BenchmarkId::new("damped_polynomial", "fixed"), |b| {
        b.iter(|| black_box(&fixed).damped_polynomial(&o))
    });
    group.bench_function(BenchmarkId::new("damped_polynomial", "dynamic"), |b| {
        b.iter(|| damped_modes_polynomial(black_box(&system), &o))
    });
    let undamped = fixed.undamped_eigen(&o).expect("modes");
    group.bench_function(BenchmarkId::new("damped_newton", "fixed"), |b| {
        b.iter(|| black_box(&fixed).damped_newton(black_box(&undamped), &o))
    });
    group.bench_function(BenchmarkId::new("full_analysis", "fixed"), |b| {
        b.iter(|| black_box(&fixed).analyze(&o))
    });
    group.bench_function(BenchmarkId::new("full_analysis", "dynamic"), |b| {
        b.iter(|| ModalAnalysis::of(black_box(&system), &o))
    });
    group.finish();
}

criterion_group!(benches, modal);
criterion_main!(benches);
