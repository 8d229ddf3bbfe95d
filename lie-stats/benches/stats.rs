//! The Karcher mean and a 100-component PGA fit of 500 samples of
//! `GT^26756` (the MakeHuman body's triangle count). The samples are
//! synthetic: `exp` of a random combination of 30 smooth directions plus
//! noise, a stand-in for a population until the MakeHuman synthesizer lands
//! (its shape space is similarly low-dimensional). Prints the peak memory.

use criterion::{Criterion, criterion_group, criterion_main};
use lie_groups::{GT, LieGroup, Power};
use lie_stats::{ComponentCount, MeanOptions, Pga, PgaOptions, karcher_mean};
use nalgebra::DVector;
use std::hint::black_box;

const TRIANGLES: usize = 26_756;
const SAMPLES: usize = 500;
const DIRECTIONS: usize = 30;

fn population() -> Vec<Power<GT>> {
    let d = 6 * TRIANGLES;
    let mut numbers = lie_groups::testing::SplitMix64(11);
    let mut next = move || numbers.next_signed();
    let directions: Vec<DVector<f64>> = (0..DIRECTIONS)
        .map(|k| {
            DVector::from_fn(d, |i, _| {
                (0.3 / (1.0 + k as f64))
                    * ((i as f64 * 0.001 * (k + 1) as f64).sin() + 0.2 * next())
            })
        })
        .collect();
    (0..SAMPLES)
        .map(|_| {
            let mut x = DVector::from_fn(d, |_, _| 0.01 * next());
            for direction in &directions {
                x.axpy(next(), direction, 1.0);
            }
            Power::exp(&x)
        })
        .collect()
}

fn peak_memory_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn stats(c: &mut Criterion) {
    let samples = population();
    let tangent_mb = (SAMPLES * 6 * TRIANGLES * 8) as f64 / 1048576.0;
    eprintln!(
        "samples ready: peak memory {:.0} MB (tangent data {tangent_mb:.0} MB)",
        peak_memory_mb()
    );
    let options = MeanOptions::default();
    let result = karcher_mean(&samples, None, &options).unwrap();
    eprintln!(
        "mean: {} iterations, worst per-triangle update {:.1e} (triangle {}), peak memory {:.0} MB",
        result.iterations,
        result.worst_update.1,
        result.worst_update.0,
        peak_memory_mb()
    );
    let mut group = c.benchmark_group("population_500_x_GT26756");
    group.sample_size(10);
    group.bench_function("karcher_mean", |b| {
        b.iter(|| black_box(karcher_mean(black_box(&samples), None, &options).unwrap()))
    });
    let pga_options = PgaOptions {
        components: ComponentCount::Count(100),
        mean: Some(result.mean.clone()),
        ..PgaOptions::default()
    };
    group.bench_function("pga_fit_100", |b| {
        b.iter(|| black_box(Pga::fit(black_box(&samples), &pga_options).unwrap()))
    });
    group.finish();
    eprintln!("after the PGA fits: peak memory {:.0} MB", peak_memory_mb());
}

criterion_group!(benches, stats);
criterion_main!(benches);
