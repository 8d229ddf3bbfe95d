//! The sketched PGA fit (`Pga::fit` on `PgaRoute::Sketched`) against the exact
//! held fit (`PgaRoute::Exact`, produced samples) on a synthetic population of
//! `R^d`: `x_i = E c_i`, `E` a fixed `d x r` Gaussian matrix over `sqrt(d)`
//! (nearly orthonormal columns), `c_ir` Gaussian of standard deviation
//! `1 / (r + 1)^decay`, produced 64 samples at a time (never all held).
//!
//! ```text
//! cargo run --release -p lie-stats --example sketch_vs_held -- MODE [n d r k q p decay]
//! ```
//! `MODE`: `source` (one pass over the source, for its time and memory),
//! `held`, `sketched`, or `compare` (both fits in one run: times, their
//! ratio and the variance errors). Peak memory: run `held`, `sketched` and
//! `source` apart under `/usr/bin/time -v`.

use faer::Mat;
use lie_groups::Rn;
use lie_stats::{ComponentCount, Pga, PgaOptions, PgaRoute, Samples, SketchOptions, StatsError};
use nalgebra::DVector;
use std::time::Instant;

fn splitmix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A standard normal number from a counter (Box-Muller).
fn normal(key: u64) -> f64 {
    let (a, b) = (splitmix64(2 * key), splitmix64(2 * key + 1));
    let u1 = ((a >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = (b >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

struct Population {
    basis: Mat<f64>,
    deviations: Vec<f64>,
}

impl Population {
    fn new(d: usize, r: usize, decay: f64) -> Self {
        let scale = 1.0 / (d as f64).sqrt();
        let basis = Mat::from_fn(d, r, |j, k| scale * normal((k * d + j) as u64));
        let deviations = (0..r).map(|k| (k as f64 + 1.0).powf(-decay)).collect();
        Population { basis, deviations }
    }

    fn samples(&self, range: std::ops::Range<usize>) -> Vec<Rn> {
        let r = self.deviations.len();
        let c = Mat::from_fn(r, range.len(), |k, i| {
            self.deviations[k] * normal(((range.start + i) as u64) << 20 | k as u64 | 1 << 62)
        });
        let x = &self.basis * &c;
        (0..range.len())
            .map(|i| Rn::new(DVector::from_column_slice(x.col_as_slice(i))))
            .collect()
    }
}

type Fitted = (Pga<Rn>, Vec<Vec<f64>>);

/// `Pga::fit` of `n` produced samples on `route`, with their coefficients.
fn fit(
    n: usize,
    options: &PgaOptions<Rn>,
    route: PgaRoute,
    mut produce: impl FnMut(std::ops::Range<usize>) -> Result<Vec<Rn>, StatsError<Rn>>,
) -> Result<Fitted, StatsError<Rn>> {
    let options = PgaOptions {
        route,
        coefficients: true,
        ..options.clone()
    };
    let samples = Samples::Batches {
        count: n,
        produce: &mut produce,
    };
    let fit = Pga::fit(samples, &options)?;
    Ok((fit.pga, fit.coefficients.unwrap_or_default()))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map_or("compare", String::as_str).to_string();
    let number = |i: usize, default: f64| args.get(i).map_or(Ok(default), |a| a.parse::<f64>());
    let (n, d, r, k) = (
        number(1, 500.0)? as usize,
        number(2, 160_536.0)? as usize,
        number(3, 300.0)? as usize,
        number(4, 50.0)? as usize,
    );
    let sketch = SketchOptions {
        power_iterations: number(5, 2.0)? as usize,
        oversampling: number(6, 10.0)? as usize,
        ..SketchOptions::default()
    };
    let decay = number(7, 1.0)?;
    let population = Population::new(d, r, decay);
    let options = PgaOptions {
        components: ComponentCount::Count(k),
        mean: Some(Rn::new(DVector::zeros(d))),
        ..PgaOptions::default()
    };
    // The time spent in the source, so that the fits' own time can be told apart.
    let in_source = std::cell::Cell::new(0.0);
    let source = |range| {
        let start = Instant::now();
        let batch = population.samples(range);
        in_source.set(in_source.get() + start.elapsed().as_secs_f64());
        Ok::<_, StatsError<Rn>>(batch)
    };
    let held = || -> Result<(Fitted, f64), StatsError<Rn>> {
        let start = Instant::now();
        in_source.set(0.0);
        let fitted = fit(n, &options, PgaRoute::Exact, source)?;
        let time = start.elapsed().as_secs_f64();
        println!(
            "held: {time:.2} s, {:.2} s of it in the source",
            in_source.get()
        );
        Ok((fitted, time - in_source.get()))
    };
    let sketched = || -> Result<(Fitted, f64), StatsError<Rn>> {
        let start = Instant::now();
        in_source.set(0.0);
        let fitted = fit(n, &options, PgaRoute::Sketched(sketch), source)?;
        let time = start.elapsed().as_secs_f64();
        println!(
            "sketched: {time:.2} s, {:.2} s of it in the source",
            in_source.get()
        );
        Ok((fitted, time - in_source.get()))
    };
    println!(
        "n {n} d {d} r {r} k {k} q {} p {} decay {decay}",
        sketch.power_iterations, sketch.oversampling
    );
    match mode.as_str() {
        "source" => {
            let start = Instant::now();
            let mut checksum = 0.0;
            for first in (0..n).step_by(64) {
                let batch = population.samples(first..(first + 64).min(n));
                checksum += batch[0].vector()[0];
            }
            println!(
                "source pass {:.2} s ({checksum})",
                start.elapsed().as_secs_f64()
            );
        }
        "held" => println!("held, without the source: {:.2} s", held()?.1),
        "sketched" => println!("sketched, without the source: {:.2} s", sketched()?.1),
        _ => {
            let ((exact, exact_coefficients), held_time) = held()?;
            let ((found, coefficients), sketched_time) = sketched()?;
            println!(
                "without the source: held {held_time:.2} s, sketched {sketched_time:.2} s, ratio {:.2}",
                sketched_time / held_time
            );
            report(&exact, &exact_coefficients, &found, &coefficients, k);
        }
    }
    Ok(())
}

/// The sketched fit's variances, explained variance and coefficients
/// against the exact fit's.
fn report(
    exact: &Pga<Rn>,
    exact_coefficients: &[Vec<f64>],
    found: &Pga<Rn>,
    coefficients: &[Vec<f64>],
    k: usize,
) {
    let mut worst: f64 = 0.0;
    for (j, (a, b)) in found
        .eigenvalues()
        .iter()
        .zip(exact.eigenvalues())
        .enumerate()
    {
        let error = (a - b).abs() / b;
        worst = worst.max(error);
        if j < 5 || (j + 1) % 10 == 0 {
            println!(
                "variance {:>3}: exact {b:.6e} sketched {a:.6e} relative error {error:.2e}",
                j + 1
            );
        }
    }
    println!("worst relative variance error over k <= {k}: {worst:.3e}");
    let ratio = |p: &Pga<Rn>| p.explained_variance_ratios().iter().sum::<f64>();
    println!(
        "explained variance, k = {k}: exact {:.6} sketched {:.6}",
        ratio(exact),
        ratio(found)
    );
    // Coefficients' relative error, per direction, over all samples.
    let mut coefficient_error: f64 = 0.0;
    for c in 0..k.min(10) {
        // The directions' signs are fixed alike unless their
        // largest coordinates differ: aligned first.
        let dot: f64 = coefficients
            .iter()
            .zip(exact_coefficients)
            .map(|(a, b)| a[c] * b[c])
            .sum();
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        let (mut diff, mut norm) = (0.0, 0.0);
        for (a, b) in coefficients.iter().zip(exact_coefficients) {
            diff += (sign * a[c] - b[c]).powi(2);
            norm += b[c].powi(2);
        }
        coefficient_error = coefficient_error.max((diff / norm).sqrt());
    }
    println!("worst relative coefficient error, directions 1..10: {coefficient_error:.3e}");
}
