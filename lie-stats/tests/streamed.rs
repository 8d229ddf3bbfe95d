//! Statistics of samples that are produced rather than held: the PGA fit of
//! batches (`PgaRoute::Exact`) and the Karcher mean of factor
//! blocks (`karcher_mean_of_power_blocks`). Both must give what the held
//! samples give, bit for bit, and name indices of the whole in errors.

mod common;

use lie_groups::{Factored, FixedLieGroup, GA, GS, GT, LieGroup, LieGroupExt, Power, Rn, SO3};
use lie_stats::ScalarKernels;
use lie_stats::{
    ComponentCount, MeanOptions, MeanStart, Pga, PgaOptions, PgaRoute, StatsError,
    karcher_mean_of_power, karcher_mean_of_power_blocks,
};
use nalgebra::{DVector, Vector3};
use proptest::prelude::*;
use std::ops::Range;

/// `n` random meshes of `triangles` triangles, `exp` of Gaussian tangents.
fn meshes(n: usize, triangles: usize, scale: f64) -> impl Strategy<Value = Vec<Power<GT>>> {
    proptest::collection::vec(
        lie_groups::testing::strategies::gaussian_tangent::<f64, DVector<f64>>(
            6 * triangles,
            scale,
        )
        .prop_map(|x| Power::exp(&x)),
        n,
    )
}

/// The samples' factors `range`, as a block source gives them.
fn factors_of(samples: &[Power<GT>], range: Range<usize>) -> Vec<Power<GT>> {
    samples
        .iter()
        .map(|s| Power::new(s.factors()[range.clone()].to_vec()))
        .collect()
}

type Fitted<G> = Result<(Pga<G>, Vec<Vec<f64>>), StatsError<G>>;

/// The fit of produced batches, with the ranges asked for.
fn fit_batches<G: LieGroupExt<Scalar = f64> + Factored>(
    samples: &[G],
    options: &PgaOptions<G>,
) -> (Fitted<G>, Vec<Range<usize>>) {
    let mut asked = Vec::new();
    let fitted = common::fit_produced(samples.len(), options, PgaRoute::Exact, |range| {
        asked.push(range.clone());
        Ok(samples[range].to_vec())
    });
    (fitted, asked)
}

/// Ranges of at most 64 in order covering `0..n`, `passes` times over.
fn covers(asked: &[Range<usize>], n: usize, passes: usize) -> bool {
    let one: Vec<Range<usize>> = (0..n).step_by(64).map(|s| s..(s + 64).min(n)).collect();
    asked.len() == passes * one.len() && asked.chunks(one.len()).all(|pass| pass == one)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The dual route (dimension 60 above the sample count): one pass, and
    /// the fit and coefficients of the held samples exactly.
    #[test]
    fn produced_batches_fit_as_held_samples_do_dual(samples in meshes(40, 10, 0.4), f32 in any::<bool>()) {
        let mean = karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels).unwrap().mean;
        let options = PgaOptions {
            components: ComponentCount::Count(5),
            mean: Some(mean),
            storage: if f32 { lie_stats::TangentStorage::F32 } else { lie_stats::TangentStorage::F64 },
            ..PgaOptions::default()
        };
        let held = common::fit_owned(samples.clone(), &options).unwrap();
        let (produced, asked) = fit_batches(&samples, &options);
        prop_assert_eq!(produced.unwrap(), held);
        prop_assert!(covers(&asked, 40, 1), "{:?}", asked);
    }

    /// The primal route (dimension 6, 70 to 140 samples: more than one
    /// batch): two passes, the same exactly.
    #[test]
    fn produced_batches_fit_as_held_samples_do_primal(n in 70usize..140, seed in any::<u64>()) {
        let mut numbers = lie_groups::testing::SplitMix64(seed);
        let samples: Vec<Power<GT>> = (0..n)
            .map(|_| Power::exp(&DVector::from_fn(6, |_, _| 0.4 * numbers.next_signed())))
            .collect();
        let mean = karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels).unwrap().mean;
        let options = PgaOptions { mean: Some(mean), ..PgaOptions::default() };
        let held = common::fit_owned(samples.clone(), &options).unwrap();
        let (produced, asked) = fit_batches(&samples, &options);
        prop_assert_eq!(produced.unwrap(), held);
        prop_assert!(covers(&asked, n, 2), "{:?}", asked);
    }

    /// Blocks of any size give the whole's mean and iteration record
    /// exactly, from each kind of start.
    #[test]
    fn blocks_average_as_the_whole_does(
        samples in meshes(6, 13, 0.5),
        block in 1usize..16,
        start in 0usize..3,
        given in meshes(1, 13, 0.3),
    ) {
        let options = MeanOptions {
            start: match start {
                0 => MeanStart::FirstSample,
                1 => MeanStart::ExpOfMeanLog,
                _ => MeanStart::Given(given[0].clone()),
            },
            ..MeanOptions::default()
        };
        let whole = karcher_mean_of_power(&samples, None, &options, &ScalarKernels).unwrap();
        let mut asked = Vec::new();
        let blocks = karcher_mean_of_power_blocks(13, block, |range| {
            asked.push(range.clone());
            Ok::<_, StatsError<Power<GT>>>(factors_of(&samples, range))
        }, None, &options, &ScalarKernels).unwrap();
        prop_assert_eq!(blocks, whole);
        let expected: Vec<Range<usize>> = (0..13).step_by(block).map(|s| s..(s + block).min(13)).collect();
        prop_assert_eq!(asked, expected);
    }
}

fn vector(values: &[f64]) -> Rn {
    Rn::new(DVector::from_vec(values.to_vec()))
}

/// 130 samples of `R^3` (three batches), with a given mean.
fn vectors() -> (Vec<Rn>, PgaOptions<Rn>) {
    let samples: Vec<Rn> = (0..130)
        .map(|i| vector(&[i as f64, (i * i % 17) as f64, 1.0 / (1.0 + i as f64)]))
        .collect();
    let mean = lie_stats::karcher_mean(&samples, None, &MeanOptions::default())
        .unwrap()
        .mean;
    let options = PgaOptions {
        mean: Some(mean),
        ..PgaOptions::default()
    };
    (samples, options)
}

#[test]
fn a_fit_of_batches_needs_its_mean() {
    let (samples, _) = vectors();
    let (fitted, asked) = fit_batches(&samples, &PgaOptions::default());
    assert!(
        matches!(fitted, Err(StatsError::InvalidOption(ref m)) if m.contains("mean")),
        "{fitted:?}"
    );
    assert!(asked.is_empty());
}

/// A bad sample in a later batch is named by its index in the whole.
#[test]
fn bad_samples_are_named_by_their_index_in_the_whole() {
    let (samples, options) = vectors();
    for (index, bad, expected) in [
        (70, vector(&[1.0, f64::NAN, 0.0]), "invalid"),
        (75, vector(&[1.0, 2.0]), "dimension"),
        (64, vector(&[1.0, 2.0]), "dimension"),
    ] {
        let mut samples = samples.clone();
        samples[index] = bad;
        let error = fit_batches(&samples, &options).0.unwrap_err();
        match &error {
            StatsError::InvalidSample { index: i, .. } => {
                assert_eq!((*i, expected), (index, "invalid"))
            }
            StatsError::DimensionMismatch {
                index: i,
                expected: 3,
                found: 2,
            } => assert_eq!((*i, expected), (index, "dimension")),
            other => panic!("sample {index}: {other:?}"),
        }
    }
}

/// A source that gives the wrong count, and a source's own error.
#[test]
fn a_source_that_fails_or_miscounts_is_reported() {
    #[derive(Debug, PartialEq)]
    enum Failure {
        Source(usize),
        Stats(String),
    }
    impl From<StatsError<Rn>> for Failure {
        fn from(e: StatsError<Rn>) -> Self {
            Failure::Stats(e.to_string())
        }
    }
    let (samples, options) = vectors();
    let failing = common::fit_produced(130, &options, PgaRoute::Exact, |range| {
        if range.start >= 64 {
            Err(Failure::Source(range.start))
        } else {
            Ok(samples[range].to_vec())
        }
    });
    assert_eq!(failing.unwrap_err(), Failure::Source(64));
    let short = common::fit_produced(130, &options, PgaRoute::Exact, |range| {
        Ok::<_, Failure>(samples[range.start..range.end - 1].to_vec())
    });
    match short.unwrap_err() {
        Failure::Stats(m) => assert!(m.contains("63 samples for indices 0..64"), "{m}"),
        other => panic!("{other:?}"),
    }
}

/// Samples whose first five factors are all the identity (their update is
/// exactly 0 from the first iteration) and whose others are random.
fn partly_still(n: usize, triangles: usize) -> Vec<Power<GT>> {
    let mut numbers = lie_groups::testing::SplitMix64(11);
    (0..n)
        .map(|_| {
            let x = DVector::from_fn(6 * triangles, |j, _| {
                if j < 30 {
                    0.0
                } else {
                    0.5 * numbers.next_signed()
                }
            });
            Power::exp(&x)
        })
        .collect()
}

/// A factor that does not converge is named by its index in the whole
/// (here 5, in the third block of two), with every factor's estimate: the
/// whole's error exactly.
#[test]
fn a_factor_that_does_not_converge_is_named_in_the_whole() {
    let samples = partly_still(5, 9);
    let options = MeanOptions {
        tolerance: 1e-300,
        max_iterations: 1,
        ..MeanOptions::default()
    };
    let whole = karcher_mean_of_power(&samples, None, &options, &ScalarKernels).unwrap_err();
    assert!(
        matches!(
            whole,
            StatsError::NotConverged {
                worst_factor: 5,
                ..
            }
        ),
        "{whole:?}"
    );
    let blocks = karcher_mean_of_power_blocks(
        9,
        2,
        |range| Ok::<_, StatsError<Power<GT>>>(factors_of(&samples, range)),
        None,
        &options,
        &ScalarKernels,
    )
    .unwrap_err();
    assert_eq!(blocks, whole);
}

/// Spread warnings (a sample rotated by more than pi/2 from the mean in
/// factor 7) name factor 7 of the whole, and an invalid factor (V < 0 in
/// factor 9 of sample 2) is named as in the whole.
#[test]
fn warnings_and_invalid_factors_name_factors_of_the_whole() {
    let mut samples = partly_still(4, 12);
    for (i, sample) in samples.iter_mut().enumerate() {
        let mut factors = sample.factors().to_vec();
        // Three at the identity, one at 2.5: the mean near 0.6, that one
        // beyond pi/2 from it.
        let angle = if i == 3 { 2.5 } else { 0.0 };
        factors[7] = GT::from_parts(
            SO3::exp(&Vector3::new(angle, 0.0, 0.0)),
            GA::identity(),
            GS::identity(),
        );
        *sample = Power::new(factors);
    }
    let by_blocks = |samples: &[Power<GT>]| {
        karcher_mean_of_power_blocks(
            12,
            3,
            |range| Ok::<_, StatsError<Power<GT>>>(factors_of(samples, range)),
            None,
            &MeanOptions::default(),
            &ScalarKernels,
        )
    };
    let whole =
        karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels).unwrap();
    let blocks = by_blocks(&samples).unwrap();
    assert!(whole.spread_warning_count > 0);
    assert!(blocks.spread_warnings.iter().all(|w| w.factor == 7));
    assert_eq!(blocks, whole);

    let mut factors = samples[2].factors().to_vec();
    factors[9] = GT::from_parts(
        SO3::identity(),
        GA::new_unchecked(0.0, -1.0),
        GS::identity(),
    );
    samples[2] = Power::new(factors);
    let whole =
        karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels).unwrap_err();
    assert!(whole.to_string().contains("factor 9"), "{whole}");
    assert_eq!(by_blocks(&samples).unwrap_err(), whole);
}

#[test]
fn bad_blocks_and_options_are_typed_errors() {
    let samples = partly_still(3, 6);
    let run = |block: usize,
               options: &MeanOptions<Power<GT>>,
               source: &dyn Fn(Range<usize>) -> Vec<Power<GT>>| {
        karcher_mean_of_power_blocks(
            6,
            block,
            |r| Ok::<_, StatsError<Power<GT>>>(source(r)),
            None,
            options,
            &ScalarKernels,
        )
        .unwrap_err()
        .to_string()
    };
    let plain = MeanOptions::default();
    let whole = |r: Range<usize>| factors_of(&samples, r);
    assert!(run(0, &plain, &whole).contains("block of 0"));
    let short = |r: Range<usize>| factors_of(&samples, r.start..r.end - 1);
    assert!(run(4, &plain, &short).contains("has 3 factors, not 4"));
    let fewer_later = |r: Range<usize>| {
        let mut s = factors_of(&samples, r.clone());
        s.truncate(if r.start == 0 { 3 } else { 2 });
        s
    };
    assert!(run(4, &plain, &fewer_later).contains("2 samples of factors 4..6, 3 of the first"));
    let wrong_start = MeanOptions {
        start: MeanStart::Given(factors_of(&samples, 0..5).remove(0)),
        ..MeanOptions::default()
    };
    assert!(run(4, &wrong_start, &whole).contains("start"));
}
