//! The Karcher mean (`karcher_mean_of_power`) and a 100-component PGA fit of
//! 500 samples of `GT^26756` (the MakeHuman body's triangle count), on one
//! and on two threads. The samples are synthetic: `exp` of a random
//! combination of 30 smooth directions plus noise (the `reproduce`
//! program's MakeHuman bodies have a similarly low-dimensional shape space).
//! Both run through the mesh kernels (`MeshKernels`), as the shape model's
//! fit does.
//!
//! Before the timings, each step runs once with the peak resident memory
//! (`VmHWM`) reset, and prints the memory it added above the samples as a
//! multiple of the tangent data (`500 x 160,536` f64); the PGA fit also with
//! f32 tangent storage. It also prints the GFLOP/s of faer's product of the
//! fit's shape (the lower half of a Gram matrix `X^T X`, `X` 10,485 x 500)
//! on one and two threads.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use lie_groups::{GT, LieGroup, Power};
use lie_shapes::MeshKernels;
use lie_stats::{
    ComponentCount, MeanOptions, Pga, PgaOptions, TangentStorage, karcher_mean_of_power,
};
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

/// A `/proc/self/status` figure in MB (`VmHWM`: peak resident, `VmRSS`: now).
fn memory_mb(field: &str) -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// The CPU time (user + system) of the process so far, in seconds, from
/// `/proc/self/stat` (fields 14 and 15, in clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name, which is in parentheses.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map_or("", |(_, rest)| rest)
        .split_whitespace()
        .collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    // Field 14 (utime) is the 12th after the name (state is field 3).
    match (ticks(11), ticks(12)) {
        (Some(user), Some(system)) => (user + system) / 100.0,
        _ => f64::NAN,
    }
}

/// Runs `step` once and prints its wall and CPU time (on a shared machine the
/// CPU time is the steadier figure) and the peak memory it added above what
/// was resident before (Linux resets `VmHWM` on writing 5 to `clear_refs`).
fn report_peak<R>(what: &str, tangent_mb: f64, step: impl FnOnce() -> R) -> R {
    let before = memory_mb("VmRSS:");
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let (start, cpu) = (std::time::Instant::now(), cpu_seconds());
    let result = step();
    let added = memory_mb("VmHWM:") - before;
    eprintln!(
        "{what} ({} threads): {:.2} s wall, {:.2} s CPU, peak {added:.0} MB above the samples = {:.2}x the tangent data{}",
        rayon::current_num_threads(),
        start.elapsed().as_secs_f64(),
        cpu_seconds() - cpu,
        added / tangent_mb,
        if reset { "" } else { " (peak not reset)" }
    );
    result
}

/// Best of three runs of the lower half of `X^T X` (`X`: 10,485 x 500, one
/// stored block of the fit), in GFLOP/s counting only the half computed.
fn gram_gflops(threads: usize) -> f64 {
    use faer::linalg::matmul::triangular::{BlockStructure, matmul};
    let (rows, n) = (10_485, SAMPLES);
    let x = faer::Mat::<f64>::from_fn(rows, n, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
    let mut gram = faer::Mat::<f64>::zeros(n, n);
    let par = if threads == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(threads)
    };
    let best = (0..3)
        .map(|_| {
            let start = std::time::Instant::now();
            matmul(
                gram.as_mut(),
                BlockStructure::TriangularLower,
                faer::Accum::Replace,
                x.transpose(),
                BlockStructure::Rectangular,
                x.as_ref(),
                BlockStructure::Rectangular,
                1.0,
                par,
            );
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    (n * (n + 1) * rows) as f64 / best / 1e9
}

fn stats(c: &mut Criterion) {
    eprintln!(
        "faer Gram product: {:.1} GFLOP/s on 1 thread, {:.1} on 2",
        gram_gflops(1),
        gram_gflops(2)
    );
    // As the lie-bodies program does: faer's parallel workers spin after a
    // parallel product and starve rayon's pool, on which the mean and the
    // fit run (the first mean after the 2-thread product took 4x longer).
    faer::set_global_parallelism(faer::Par::Seq);
    let samples = population();
    let tangent_mb = (SAMPLES * 6 * TRIANGLES * 8) as f64 / 1048576.0;
    eprintln!(
        "samples: {:.0} MB resident; tangent data {tangent_mb:.0} MB",
        memory_mb("VmRSS:")
    );
    let options = MeanOptions::default();
    let result = report_peak("karcher_mean_of_power", tangent_mb, || {
        karcher_mean_of_power(&samples, None, &options, &MeshKernels).unwrap()
    });
    eprintln!(
        "mean: {} iterations at most, worst per-triangle update {:.1e} (triangle {})",
        result.iterations, result.worst_update.1, result.worst_update.0,
    );
    let pga_options = PgaOptions {
        components: ComponentCount::Count(100),
        mean: Some(result.mean.clone()),
        ..PgaOptions::default()
    }
    .with_kernels(MeshKernels);
    let f64_fit = report_peak("pga_fit_100", tangent_mb, || {
        Pga::fit(&samples, &pga_options).unwrap().pga
    });
    let f32_options = PgaOptions {
        storage: TangentStorage::F32,
        ..pga_options.clone()
    };
    let f32_fit = report_peak("pga_fit_100 (f32 storage)", tangent_mb, || {
        Pga::fit(&samples, &f32_options).unwrap().pga
    });
    let largest_change = f64_fit
        .eigenvalues()
        .iter()
        .zip(f32_fit.eigenvalues())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "f32 storage: largest variance change {largest_change:.1e} (total variance {:.3})",
        f64_fit.total_variance()
    );
    drop((f64_fit, f32_fit));
    let mut group = c.benchmark_group("population_500_x_GT26756");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        // The whole measurement runs inside the pool (faer's products use
        // rayon's current pool too).
        group.bench_function(BenchmarkId::new("karcher_mean_of_power", threads), |b| {
            pool.install(|| {
                b.iter(|| {
                    black_box(karcher_mean_of_power(
                        black_box(&samples),
                        None,
                        &options,
                        &MeshKernels,
                    ))
                })
            })
        });
        group.bench_function(BenchmarkId::new("pga_fit_100", threads), |b| {
            pool.install(|| b.iter(|| black_box(Pga::fit(black_box(&samples), &pga_options))))
        });
    }
    group.finish();
}

criterion_group!(benches, stats);
criterion_main!(benches);
