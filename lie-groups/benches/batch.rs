//! Batch exp and log of one mesh of the paper's size (16,218 triangles), one
//! thread: today's `Power<GT>` (a `Vec` of elements, the scalar closed form
//! per factor) against the struct-of-arrays kernels on every backend this
//! processor has, in the same run.
//!
//! `soa/*` time the kernels alone on storage that is already struct-of-arrays
//! (the output buffers reused); `via_power/*` add the conversions from and to
//! `Power<GT>` and flat tangents. `synthesis_16218_GT` times a shape
//! model's synthesis of one mesh: the matrices of `mu exp(x)` in each
//! triangle's frame, staged or in one kernel pass.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lie_groups::batch::{Backend, GtBatch, So3Batch, TangentBatch};
use lie_groups::{GT, LieGroup, Power, SO3};
use nalgebra::{DVector, Vector3};
use std::hint::black_box;

/// Triangles of the paper's mesh.
const PAPER_TRIANGLES: usize = 16_218;

/// Tangents with rotation angles up to pi and |u|, |v|, |log s| up to 3 (as
/// in `benches/groups.rs`).
fn tangents(n: usize, seed: u64) -> DVector<f64> {
    let mut numbers = lie_groups::testing::SplitMix64(seed);
    let mut x = Vec::with_capacity(6 * n);
    for _ in 0..n {
        let mut t: Vec<f64> = (0..6).map(|_| 3.0 * numbers.next_signed()).collect();
        let w = Vector3::new(t[0], t[1], t[2]).normalize()
            * (std::f64::consts::PI * numbers.next_f64());
        t[..3].copy_from_slice(w.as_slice());
        x.extend(t);
    }
    DVector::from_vec(x)
}

fn mesh_batch(c: &mut Criterion) {
    let x = tangents(PAPER_TRIANGLES, 2);
    let mesh = Power::<GT>::exp(&x);
    let soa_tangents = TangentBatch::<6>::from_interleaved(x.as_slice()).unwrap();
    let soa_mesh = GtBatch::from(&mesh);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("batch_16218_GT");
    group.throughput(Throughput::Elements(PAPER_TRIANGLES as u64));
    // The per-factor maps of `Power` run inside a one-thread pool; the
    // kernels never use rayon.
    group.bench_function("power/exp", |b| {
        pool.install(|| b.iter(|| black_box(Power::<GT>::exp(black_box(&x)))))
    });
    group.bench_function("power/log", |b| {
        pool.install(|| b.iter(|| black_box(black_box(&mesh).log())))
    });
    {
        for backend in Backend::available() {
            if backend == Backend::Portable {
                continue; // a testing aid, not a contender
            }
            let mut out = GtBatch::default();
            group.bench_with_input(
                BenchmarkId::new("soa/exp", format!("{backend:?}")),
                &soa_tangents,
                |b, x| b.iter(|| out.exp_into(black_box(x), backend)),
            );
            let mut back = TangentBatch::default();
            group.bench_with_input(
                BenchmarkId::new("soa/log", format!("{backend:?}")),
                &soa_mesh,
                |b, g| b.iter(|| g.log_into(black_box(&mut back), backend)),
            );
        }
        group.bench_function("via_power/exp", |b| {
            b.iter(|| black_box(lie_groups::batch::exp_mesh(black_box(&x)).unwrap()))
        });
        group.bench_function("via_power/log", |b| {
            b.iter(|| black_box(lie_groups::batch::log_mesh(black_box(&mesh))))
        });
    }
    group.finish();
}

/// A shape model's synthesis of one mesh, one thread: the matrices
/// `R F^T (s A) F` of `mu_i exp(x_i)` in each element's frame, staged
/// (`exp_mesh`, then `compose`, then the matrix of each factor, each step
/// writing a whole mesh) against `GtBatch::exp_matrices_in_frames_into` (one kernel
/// pass, the matrices reused).
fn synthesis(c: &mut Criterion) {
    let x = tangents(PAPER_TRIANGLES, 4);
    let mean = Power::<GT>::exp(&tangents(PAPER_TRIANGLES, 5));
    let frames: Vec<SO3> = (0..PAPER_TRIANGLES)
        .map(|i| SO3::exp(&Vector3::new(0.3, -0.2 * i as f64, 0.001 * i as f64)))
        .collect();
    let (means, frames_batch) = (GtBatch::from(&mean), So3Batch::from_elements(&frames));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("synthesis_16218_GT");
    group.throughput(Throughput::Elements(PAPER_TRIANGLES as u64));
    group.bench_function("staged", |b| {
        pool.install(|| {
            b.iter(|| {
                let g = mean.compose(&lie_groups::batch::exp_mesh(black_box(&x)).unwrap());
                let matrices: Vec<_> = g
                    .factors()
                    .iter()
                    .zip(&frames)
                    .map(|(h, f)| {
                        let f = f.as_matrix();
                        let back = h.rotation().as_matrix() * f.transpose();
                        back * (h.affine().matrix3() * h.scale().scale()) * f
                    })
                    .collect();
                black_box(matrices)
            })
        })
    });
    for backend in Backend::available() {
        if backend == Backend::Portable {
            continue;
        }
        let mut out = Vec::new();
        group.bench_function(BenchmarkId::new("framed", format!("{backend:?}")), |b| {
            b.iter(|| {
                means
                    .exp_matrices_in_frames_into(
                        &frames_batch,
                        black_box(x.as_slice()),
                        &mut out,
                        backend,
                    )
                    .unwrap()
            })
        });
    }
    group.finish();
}

/// The kernels on 2,048 elements, whose columns stay in the L1/L2 caches:
/// the difference to the mesh's per-element time is the cost of memory.
fn cache_resident(c: &mut Criterion) {
    const N: usize = 2_048;
    let x = tangents(N, 3);
    let soa_tangents = TangentBatch::<6>::from_interleaved(x.as_slice()).unwrap();
    let soa_mesh = GtBatch::exp(&soa_tangents);
    let mut group = c.benchmark_group("batch_2048_GT");
    group.throughput(Throughput::Elements(N as u64));
    let backend = Backend::best();
    let mut out = GtBatch::default();
    group.bench_function(BenchmarkId::new("soa/exp", format!("{backend:?}")), |b| {
        b.iter(|| out.exp_into(black_box(&soa_tangents), backend))
    });
    let mut back = TangentBatch::default();
    group.bench_function(BenchmarkId::new("soa/log", format!("{backend:?}")), |b| {
        b.iter(|| soa_mesh.log_into(black_box(&mut back), backend))
    });
    group.finish();
}

criterion_group!(benches, mesh_batch, synthesis, cache_resident);
criterion_main!(benches);
