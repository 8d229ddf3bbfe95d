//! The fits the tests compare, through the one entry point `Pga::fit`:
//! produced or owned samples, with every sample's coefficients; and the
//! low-rank populations of `R^d` the route tests fit.
#![allow(dead_code)] // each test file uses its own part

use lie_groups::{Factored, LieGroupExt};
use lie_stats::{Pga, PgaOptions, PgaRoute, Samples, StatsError};
use std::ops::Range;

/// Analysis and coefficients, as the tests compare them.
pub type Fitted<G> = (Pga<G>, Vec<Vec<<G as lie_groups::LieGroup>::Scalar>>);

/// `Pga::fit` of `count` samples from `produce` on `route`, with every
/// sample's coefficients.
#[allow(dead_code)]
pub fn fit_produced<G: LieGroupExt + Factored, E: From<StatsError<G>>>(
    count: usize,
    options: &PgaOptions<G>,
    route: PgaRoute,
    mut produce: impl FnMut(Range<usize>) -> Result<Vec<G>, E>,
) -> Result<Fitted<G>, E> {
    let options = PgaOptions {
        route,
        coefficients: true,
        ..options.clone()
    };
    let samples = Samples::Batches {
        count,
        produce: &mut produce,
    };
    let fit = Pga::fit(samples, &options)?;
    Ok((
        fit.pga,
        fit.coefficients.expect("coefficients were asked for"),
    ))
}

/// `Pga::fit` of owned samples (each dropped once its tangent is stored)
/// on the exact route, with every sample's coefficients.
#[allow(dead_code)]
pub fn fit_owned<G: LieGroupExt + Factored>(
    samples: Vec<G>,
    options: &PgaOptions<G>,
) -> Result<Fitted<G>, StatsError<G>> {
    let options = PgaOptions {
        coefficients: true,
        ..options.clone()
    };
    let fit = Pga::fit(samples, &options)?;
    Ok((
        fit.pga,
        fit.coefficients.expect("coefficients were asked for"),
    ))
}

/// `n` samples `x_i = sum_k c_ik spread 2^-k e_k` of `R^d`: `rank` random
/// directions `e_k` and coefficients `c_ik` uniform in `[-1, 1]` of seed
/// `seed` (variances apart by factors of 4, so the eigenvectors are well
/// separated).
pub fn low_rank_population(
    n: usize,
    d: usize,
    rank: usize,
    seed: u64,
    spread: f64,
) -> Vec<lie_groups::Rn> {
    let mut numbers = lie_groups::testing::SplitMix64(seed);
    let directions: Vec<nalgebra::DVector<f64>> = (0..rank)
        .map(|_| nalgebra::DVector::from_fn(d, |_, _| numbers.next_signed()))
        .collect();
    (0..n)
        .map(|_| {
            let mut x = nalgebra::DVector::zeros(d);
            for (k, e) in directions.iter().enumerate() {
                x += e * (numbers.next_signed() * spread * 0.5f64.powi(k as i32));
            }
            lie_groups::Rn::new(x)
        })
        .collect()
}
