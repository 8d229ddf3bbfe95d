//! Encoding, decoding, Sumner-Popovic and regularized gradients, factorizations and one
//! reconstruction solve on the 26,756-triangle MakeHuman body (with a smooth
//! non-rigid warp of it as the target). Needs the MakeHuman data
//! (`LIE_SHAPES_DATA`); without it, says so and measures nothing.

use criterion::{Criterion, criterion_group, criterion_main};
use lie_groups::batch::Backend;
use lie_shapes::{
    DeformationTemplate, Reconstructor, RegularizedGradients, SumnerPopovicGradients,
    sumner_popovic_gradients,
};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn shapes(c: &mut Criterion) {
    // As the lie-bodies program does: faer's parallel workers spin and
    // starve rayon's pool, on which the per-triangle maps run.
    faer::set_global_parallelism(faer::Par::Seq);
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let template = DeformationTemplate::new(&body).unwrap();
    let deformation = template.encode(&target).unwrap();
    let matrices = template.decode(&deformation).unwrap();
    let solver = Reconstructor::new(&body).unwrap();
    let prepared = SumnerPopovicGradients::new(&body).unwrap();
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("makehuman_body_26756");
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("encode/{threads}_threads"), |b| {
            pool.install(|| b.iter(|| black_box(template.encode(black_box(&target)).unwrap())))
        });
        group.bench_function(format!("decode/{threads}_threads"), |b| {
            pool.install(|| b.iter(|| black_box(template.decode(black_box(&deformation)).unwrap())))
        });
        group.bench_function(format!("sumner_popovic/{threads}_threads"), |b| {
            pool.install(|| {
                b.iter(|| black_box(sumner_popovic_gradients(&body, black_box(&target)).unwrap()))
            })
        });
        // The template's frames inverted once (as the model's encoder does).
        group.bench_function(format!("sumner_popovic_prepared/{threads}_threads"), |b| {
            pool.install(|| b.iter(|| black_box(prepared.gradients(black_box(&target)).unwrap())))
        });
    }
    let smooth = RegularizedGradients::new(&body).unwrap();
    group.bench_function("regularized_gradients", |b| {
        b.iter(|| black_box(smooth.gradients(black_box(&target)).unwrap()))
    });
    group.sample_size(20);
    group.bench_function("regularized_factorize", |b| {
        b.iter(|| black_box(RegularizedGradients::new(black_box(&body)).unwrap()))
    });
    group.bench_function("factorize", |b| {
        b.iter(|| black_box(Reconstructor::new(black_box(&body)).unwrap()))
    });
    group.bench_function("solve_xyz", |b| {
        b.iter(|| black_box(solver.reconstruct(black_box(&matrices)).unwrap()))
    });
    // Four meshes side by side (one read of the factor): per iteration four
    // solves, against four of `solve_xyz`.
    let four: [&[nalgebra::Matrix3<f64>]; 4] = [&matrices; 4];
    group.bench_function("solve_xyz_four_side_by_side", |b| {
        b.iter(|| black_box(solver.reconstruct_many(black_box(&four))))
    });
    group.finish();
}

/// Encoding on every backend side by side (`Scalar` is `encode_triangle`
/// triangle by triangle, the code before the SIMD encoder), on one thread
/// and on all.
fn encode_backends(c: &mut Criterion) {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let template = DeformationTemplate::new(&body).unwrap();
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("makehuman_body_26756_encode");
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for backend in Backend::available() {
            group.bench_function(format!("{backend:?}/{threads}_threads"), |b| {
                pool.install(|| {
                    b.iter(|| black_box(template.encode_with(backend, black_box(&target)).unwrap()))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, shapes, encode_backends);
criterion_main!(benches);
