//! The exact PGA of produced samples a block of tangents at a time
//! (`Pga::fit` on `PgaRoute::Blocked`) against the fit that holds them all
//! (`PgaRoute::Exact`): the same to rounding, in the passes
//! its documentation counts.
//!
//! Tolerances: a Gram entry `x_i . x_j` summed in two orders differs by at
//! most `2 gamma_d |x_i| |x_j|` (Higham, Lemma 3.1), so the Gram matrices
//! differ by at most `2 gamma_d n T` in the 2-norm (`T = sum |x_i|^2`, the
//! total variance), and so do their eigenvalues (Weyl); the tests allow
//! twice that. A coefficient `sqrt(n) f_k (G a_k)_i` moves with the
//! eigenvectors, by at most that perturbation over the gap to the next
//! variance, which the populations keep wide.

mod common;

use lie_groups::testing::SplitMix64;
use lie_groups::{LieGroup, Power, Rn, SO3, TangentVector};
use lie_stats::{ComponentCount, Pga, PgaOptions, PgaRoute, StatsError, karcher_mean};
use nalgebra::{DVector, Vector3};
use std::ops::Range;

const EPS: f64 = f64::EPSILON;

/// `n` samples of `R^d`: `x_i = sum_k c_ik s_k e_k` with random unit-variance
/// `c_ik`, random vectors `e_k` and scales `s_k = 2^-k` (variances spread
/// by factors of 4, so the eigenvectors are well separated), `rank` terms.
fn population(n: usize, d: usize, rank: usize, seed: u64) -> Vec<Rn> {
    common::low_rank_population(n, d, rank, seed, 3f64.sqrt())
}

/// The options of a fit of `samples` about their mean.
fn options_about_mean<G: LieGroup + lie_groups::LieGroupExt + lie_groups::Factored>(
    samples: &[G],
    components: ComponentCount,
) -> PgaOptions<G> {
    PgaOptions {
        components,
        mean: Some(
            karcher_mean(samples, None, &Default::default())
                .unwrap()
                .mean,
        ),
        ..PgaOptions::default()
    }
}

/// The exact fit held and the blocked one, with the ranges the blocked
/// one asked for.
#[allow(clippy::type_complexity)]
fn both<G: lie_groups::LieGroupExt + lie_groups::Factored>(
    samples: &[G],
    options: &PgaOptions<G>,
    columns: usize,
) -> (
    (Pga<G>, Vec<Vec<G::Scalar>>),
    (Pga<G>, Vec<Vec<G::Scalar>>),
    Vec<Range<usize>>,
) {
    let n = samples.len();
    let held = common::fit_produced(n, options, PgaRoute::Exact, |r| {
        Ok::<_, StatsError<G>>(samples[r].to_vec())
    })
    .unwrap();
    let mut asked = Vec::new();
    let blocked = common::fit_produced(
        n,
        options,
        PgaRoute::Blocked { columns },
        |r: Range<usize>| {
            asked.push(r.clone());
            Ok::<_, StatsError<G>>(samples[r].to_vec())
        },
    )
    .unwrap();
    (held, blocked, asked)
}

/// Every number of the two fits within the bound above (the coefficients
/// and directions relative to the largest, which sets their scale).
fn assert_close<G: lie_groups::LieGroupExt<Scalar = f64> + lie_groups::Factored>(
    held: &(Pga<G>, Vec<Vec<f64>>),
    blocked: &(Pga<G>, Vec<Vec<f64>>),
    d: usize,
) {
    let n = held.1.len();
    let total = held.0.total_variance();
    let bound = 4.0 * n as f64 * (d as f64 * EPS) * total;
    assert!((blocked.0.total_variance() - total).abs() <= 2.0 * n as f64 * EPS * total);
    assert_eq!(blocked.0.eigenvalues().len(), held.0.eigenvalues().len());
    for (a, b) in blocked.0.eigenvalues().iter().zip(held.0.eigenvalues()) {
        assert!((a - b).abs() <= bound, "variance {a} vs {b}, bound {bound}");
    }
    // Directions and coefficients: the perturbation over the smallest gap
    // (a factor 4 between variances: the gap is at least 3/4 of the smaller).
    let values = held.0.eigenvalues();
    let gap = values
        .windows(2)
        .map(|w| w[0] - w[1])
        .fold(f64::INFINITY, f64::min);
    let angle = 4.0 * bound / gap;
    for (u, v) in blocked.0.components().iter().zip(held.0.components()) {
        let difference = (u.as_slice().iter().zip(v.as_slice()))
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            difference <= angle,
            "direction moved by {difference}, bound {angle}"
        );
    }
    let scale = values[0].sqrt() * (n as f64).sqrt();
    for (a, b) in blocked.1.iter().zip(&held.1) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= angle * scale, "coefficient {x} vs {y}");
        }
    }
}

#[test]
fn blocks_of_any_width_give_the_held_fit_in_the_passes_counted() {
    let (n, d) = (70, 300);
    let samples = population(n, d, 6, 11);
    let options = options_about_mean(&samples, ComponentCount::Count(5));
    // One column, a width that divides nothing, one short of all, all, more.
    for columns in [1, 29, 64, 69, 70, 200] {
        let (held, blocked, asked) = both(&samples, &options, columns);
        assert_close(&held, &blocked, d);
        // Passes: one per block of columns (from the block's first sample
        // on), then the directions' over the samples before the last block
        // (which is still held), none when one block holds them all.
        // A pass starts where a range does not continue the one before.
        let starts: Vec<usize> = (0..asked.len())
            .filter(|&i| i == 0 || asked[i].start != asked[i - 1].end)
            .map(|i| asked[i].start)
            .collect();
        let blocks = n.div_ceil(columns);
        let last = (blocks - 1) * columns;
        let mut expected: Vec<usize> = (0..blocks).map(|b| b * columns).collect();
        if last > 0 {
            expected.push(0);
        }
        assert_eq!(starts, expected, "columns {columns}");
        let read: usize = asked.iter().map(|r| r.len()).sum();
        let gram_reads: usize = (0..blocks).map(|b| n - b * columns).sum();
        assert_eq!(read, gram_reads + last, "columns {columns}");
        // Each pass asks for its samples in order, at most 64 at a time.
        assert!(asked.iter().all(|r| r.len() <= 64 && !r.is_empty()));
    }
}

#[test]
fn rank_deficient_and_all_components() {
    // Rank 3 in 40 samples: the kept count is the numerical rank, as held.
    let samples = population(40, 120, 3, 5);
    let options = options_about_mean(&samples, ComponentCount::All);
    let (held, blocked, _) = both(&samples, &options, 16);
    assert_eq!(held.0.eigenvalues().len(), 3);
    assert_close(&held, &blocked, 120);
}

#[test]
fn a_curved_group_fits_as_held() {
    // Power<SO3> samples of a 4-factor group: tangents at the Karcher mean.
    let mut numbers = SplitMix64(3);
    let samples: Vec<Power<SO3>> = (0..30)
        .map(|_| {
            Power::new(
                (0..4)
                    .map(|k| {
                        SO3::exp(&Vector3::from_fn(|_, _| {
                            numbers.next_signed() * 0.5f64.powi(k)
                        }))
                    })
                    .collect(),
            )
        })
        .collect();
    let options = options_about_mean(&samples, ComponentCount::Count(4));
    // d = 12 <= n = 30: the covariance route, which holds no tangents, runs as held.
    let (held, blocked, _) = both(&samples, &options, 7);
    assert_eq!(held, blocked);
    // d = 12 > n = 8: the blocked Gram route.
    let few = &samples[..8];
    let options = options_about_mean(few, ComponentCount::Count(4));
    let (held, blocked, _) = both(few, &options, 3);
    assert_close(&held, &blocked, 12);
}

#[test]
fn refusals_and_errors_pass_through() {
    let samples = population(10, 50, 2, 1);
    let options = options_about_mean(&samples, ComponentCount::Count(1));
    let source = |r: Range<usize>| Ok::<_, StatsError<Rn>>(samples[r].to_vec());
    let zero = common::fit_produced(10, &options, PgaRoute::Blocked { columns: 0 }, source);
    assert!(matches!(zero, Err(StatsError::InvalidOption(m)) if m.contains("at least one column")));
    // A sample that turns invalid on a later pass (a source that does not
    // give the same samples each time) is named by its index.
    let mut passes = 0;
    let flaky = common::fit_produced(
        10,
        &options,
        PgaRoute::Blocked { columns: 4 },
        |r: Range<usize>| {
            passes += usize::from(r.start == 0);
            let mut batch = samples[r.clone()].to_vec();
            if passes == 2 && r.contains(&7) {
                batch[7 - r.start] = Rn::new(DVector::from_element(50, f64::NAN));
            }
            Ok::<_, StatsError<Rn>>(batch)
        },
    );
    assert!(
        matches!(flaky, Err(StatsError::InvalidSample { index: 7, .. })),
        "{flaky:?}"
    );
    // The source's own error, passed on.
    let failing = common::fit_produced(
        10,
        &options,
        PgaRoute::Blocked { columns: 4 },
        |r: Range<usize>| {
            if r.start >= 8 {
                Err(StatsError::InvalidInput(format!("no samples {r:?}")))
            } else {
                Ok(samples[r].to_vec())
            }
        },
    );
    assert!(matches!(failing, Err(StatsError::InvalidInput(m)) if m.contains("8..10")));
    // No mean given: refused as the held fit refuses it.
    let no_mean = PgaOptions::<Rn> {
        mean: None,
        ..options.clone()
    };
    assert!(matches!(
        common::fit_produced(10, &no_mean, PgaRoute::Blocked { columns: 4 }, source),
        Err(StatsError::InvalidOption(_))
    ));
}
