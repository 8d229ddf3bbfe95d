//! The rigid-motion groups: SE(3) exp, log, compose, act and exp with its
//! right Jacobian, SE(3) compose and act against nalgebra's `Isometry3` on
//! the same data in the same run, and every new group's closed-form exp
//! against Pade's `expm` of the same algebra elements.
//!
//! Each bench maps 16,000 distinct random inputs per iteration (see
//! `groups.rs`); criterion's throughput line gives the cost of one call.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lie_groups::{ClosedForms, LieGroup, SE2, SE3, SE23, SO2, Sim3};
use nalgebra::{Isometry3, SMatrix, SVector, Vector3, Vector6};
use std::hint::black_box;

const INPUTS: usize = 16_000;

/// Tangents whose rotation part (coordinates 3..6 when `D >= 6`, the last
/// one for the planar groups) has an angle up to pi, the rest up to 3.
fn tangents<const D: usize>(seed: u64) -> Vec<SVector<f64, D>> {
    let mut numbers = lie_groups::testing::SplitMix64(seed);
    (0..INPUTS)
        .map(|_| {
            let mut x = SVector::<f64, D>::from_fn(|_, _| 3.0 * numbers.next_signed());
            if D >= 6 {
                let w = Vector3::new(x[3], x[4], x[5]);
                let scaled = w.normalize() * (std::f64::consts::PI * numbers.next_f64());
                x.fixed_rows_mut::<3>(3).copy_from(&scaled);
            } else {
                x[D - 1] = std::f64::consts::PI * numbers.next_signed();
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

fn se3(c: &mut Criterion) {
    let xs: Vec<Vector6<f64>> = tangents(1);
    let elements: Vec<SE3> = xs.iter().map(SE3::exp).collect();
    let pairs: Vec<(SE3, SE3)> = elements
        .iter()
        .cloned()
        .zip(elements.iter().rev().cloned())
        .collect();
    let points: Vec<(SE3, Vector3<f64>)> = elements
        .iter()
        .zip(xs.iter().rev())
        .map(|(g, x)| (*g, Vector3::new(x[0], x[1], x[2])))
        .collect();
    let isometry_pairs: Vec<(Isometry3<f64>, Isometry3<f64>)> = pairs
        .iter()
        .map(|(a, b)| (a.to_isometry3(), b.to_isometry3()))
        .collect();
    let isometry_points: Vec<(Isometry3<f64>, nalgebra::Point3<f64>)> = points
        .iter()
        .map(|(g, p)| (g.to_isometry3(), nalgebra::Point3::from(*p)))
        .collect();
    let mut group = c.benchmark_group("SE3");
    group.throughput(Throughput::Elements(INPUTS as u64));
    group.bench_function("exp", |b| b.iter(|| each(&xs, SE3::exp)));
    group.bench_function("log", |b| b.iter(|| each(&elements, SE3::log)));
    group.bench_function("compose", |b| {
        b.iter(|| each(&pairs, |(g, h)| g.compose(h)))
    });
    group.bench_function("act", |b| b.iter(|| each(&points, |(g, p)| g.act(p))));
    group.bench_function("exp_with_jacobian", |b| {
        b.iter(|| each(&xs, SE3::exp_with_jacobian))
    });
    group.bench_function("isometry3_compose", |b| {
        b.iter(|| each(&isometry_pairs, |(g, h)| g * h))
    });
    group.bench_function("isometry3_act", |b| {
        b.iter(|| each(&isometry_points, |(g, p)| g * p))
    });
    group.finish();
}

fn closed_form_against_pade<G, const D: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    seed: u64,
    pade: fn(SMatrix<f64, M, M>) -> SMatrix<f64, M, M>,
) where
    G: LieGroup<Scalar = f64, Tangent = SVector<f64, D>, Matrix = SMatrix<f64, M, M>>,
{
    let xs: Vec<SVector<f64, D>> = tangents(seed);
    let hats: Vec<SMatrix<f64, M, M>> = xs.iter().map(G::hat).collect();
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(INPUTS as u64));
    group.bench_function("exp", |b| b.iter(|| each(&xs, G::exp)));
    group.bench_function("pade_expm", |b| b.iter(|| each(&hats, |m| pade(*m))));
    group.finish();
}

fn pade(c: &mut Criterion) {
    closed_form_against_pade::<SO2, 1, 2>(c, "SO2", 2, |m| m.exp());
    closed_form_against_pade::<SE2, 3, 3>(c, "SE2", 3, |m| m.exp());
    closed_form_against_pade::<SE3, 6, 4>(c, "SE3_pade", 4, |m| m.exp());
    closed_form_against_pade::<Sim3, 7, 4>(c, "Sim3", 5, |m| m.exp());
    closed_form_against_pade::<SE23, 9, 5>(c, "SE23", 6, |m| m.exp());
}

criterion_group!(benches, se3, pade);
criterion_main!(benches);
