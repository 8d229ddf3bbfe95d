//! Closed-form exp/log/compose/inverse of every group, exp with its right
//! Jacobian (and the Jacobian alone), against nalgebra's
//! Pade `Matrix::exp` on the same algebra elements, and the mesh-sized batch.
//!
//! Each bench maps 16,000 distinct random inputs per iteration (a short
//! repeating set would let the branch predictor learn it); divide the time by
//! 16,000 for the cost of one call (criterion's throughput line does).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lie_groups::{ClosedForms, GA, GS, GT, LieGroup, Power, SO3};
use nalgebra::{DVector, SMatrix, SVector, Vector1, Vector2, Vector3, Vector6};
use std::hint::black_box;

const INPUTS: usize = 16_000;
/// Triangles of the paper's mesh.
const PAPER_TRIANGLES: usize = 16_218;

/// Tangents with rotation angles up to pi and |u|, |v|, |log s| up to 3.
fn tangents<const D: usize>(n: usize, seed: u64) -> Vec<SVector<f64, D>> {
    let mut numbers = lie_groups::testing::SplitMix64(seed);
    (0..n)
        .map(|_| {
            let mut x = SVector::<f64, D>::from_fn(|_, _| 3.0 * numbers.next_signed());
            if D >= 3 {
                let w = Vector3::new(x[0], x[1], x[2]);
                let scaled = w.normalize() * (std::f64::consts::PI * numbers.next_f64());
                x.fixed_rows_mut::<3>(0).copy_from(&scaled);
            }
            x
        })
        .collect()
}

/// Applies `f` to every input, keeping each result alive for the optimizer.
fn each<I, R>(inputs: &[I], f: impl Fn(&I) -> R) {
    for input in inputs {
        black_box(f(black_box(input)));
    }
}

fn bench_group<G, const D: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    xs: &[SVector<f64, D>],
    pade: fn(SMatrix<f64, M, M>) -> SMatrix<f64, M, M>,
) where
    G: ClosedForms<Scalar = f64, Tangent = SVector<f64, D>, Matrix = SMatrix<f64, M, M>>,
{
    let elements: Vec<G> = xs.iter().map(G::exp).collect();
    let others: Vec<G> = xs.iter().rev().map(G::exp).collect();
    let hats: Vec<SMatrix<f64, M, M>> = xs.iter().map(G::hat).collect();
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(xs.len() as u64));
    let pairs: Vec<(G, G)> = elements.iter().cloned().zip(others).collect();
    group.bench_function("exp", |b| b.iter(|| each(xs, G::exp)));
    group.bench_function("exp_with_jacobian", |b| {
        b.iter(|| each(xs, G::exp_with_jacobian))
    });
    group.bench_function("right_jacobian", |b| b.iter(|| each(xs, G::right_jacobian)));
    group.bench_function("log", |b| b.iter(|| each(&elements, G::log)));
    group.bench_function("compose", |b| {
        b.iter(|| each(&pairs, |(g, h)| g.compose(h)))
    });
    group.bench_function("inverse", |b| b.iter(|| each(&elements, G::inverse)));
    group.bench_function("pade_expm", |b| b.iter(|| each(&hats, |m| pade(*m))));
    group.finish();
}

fn groups(c: &mut Criterion) {
    let x6: Vec<Vector6<f64>> = tangents(INPUTS, 1);
    let x3: Vec<Vector3<f64>> = x6.iter().map(|x| x.fixed_rows::<3>(0).into()).collect();
    let x2: Vec<Vector2<f64>> = x6.iter().map(|x| x.fixed_rows::<2>(3).into()).collect();
    let x1: Vec<Vector1<f64>> = x6.iter().map(|x| Vector1::new(x[5])).collect();
    bench_group::<SO3, 3, 3>(c, "SO3", &x3, |m| m.exp());
    bench_group::<GA, 2, 2>(c, "GA", &x2, |m| m.exp());
    bench_group::<GS, 1, 1>(c, "GS", &x1, |m| m.exp());
    bench_group::<GT, 6, 6>(c, "GT", &x6, |m| m.exp());
}

/// exp and log of one mesh of the paper's size, on one thread and on all.
fn mesh_batch(c: &mut Criterion) {
    let x6: Vec<Vector6<f64>> = tangents(PAPER_TRIANGLES, 2);
    let x = DVector::from_iterator(
        6 * PAPER_TRIANGLES,
        x6.iter().flat_map(|t| t.iter().copied()),
    );
    let mesh = Power::<GT>::exp(&x);
    let mut group = c.benchmark_group("mesh_16218_GT");
    group.throughput(Throughput::Elements(PAPER_TRIANGLES as u64));
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        // The whole measurement runs inside the pool, so that only the
        // per-factor work (and rayon's split of it) is timed.
        group.bench_with_input(
            BenchmarkId::new("exp", format!("{threads}_threads")),
            &x,
            |b, x| pool.install(|| b.iter(|| black_box(Power::<GT>::exp(black_box(x))))),
        );
        group.bench_with_input(
            BenchmarkId::new("log", format!("{threads}_threads")),
            &mesh,
            |b, m| pool.install(|| b.iter(|| black_box(black_box(m).log()))),
        );
    }
    group.finish();
}

criterion_group!(benches, groups, mesh_batch);
criterion_main!(benches);
