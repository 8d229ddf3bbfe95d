//! The partitioned fits' pieces: the bytes of `SketchSums`, `PassState` and
//! `MeanSums` (round trips bit for bit; truncated, mutated or random bytes
//! an error or a valid record, never a panic), `RangeFinder::at_pass` and
//! `MeanPasses` against the one-process fits.

mod common;

use lie_groups::testing::SplitMix64;
use lie_groups::{LieGroup, Rn, SO3};
use lie_stats::{
    ComponentCount, DecodeError, MeanOptions, MeanPasses, MeanStart, MeanSums, PassState, Pga,
    PgaOptions, PgaRoute, RangeFinder, SketchOptions, SketchSums, StatsError, karcher_mean_batches,
};
use nalgebra::{DVector, Vector3};
use proptest::prelude::*;

/// `n` samples of `R^d` with coordinates uniform in `[-1, 1]` times a
/// decreasing scale (a spectrum without ties).
fn population(n: usize, d: usize, seed: u64) -> Vec<Rn> {
    let mut numbers = SplitMix64(seed);
    (0..n)
        .map(|_| {
            Rn::new(DVector::from_fn(d, |j, _| {
                numbers.next_signed() / (1.0 + j as f64)
            }))
        })
        .collect()
}

fn options(d: usize, k: usize) -> PgaOptions<Rn> {
    PgaOptions {
        components: ComponentCount::Count(k),
        mean: Some(Rn::new(DVector::zeros(d))),
        ..PgaOptions::default()
    }
}

/// The bytes of every pass's sums of a fit of `samples` summed in the
/// partitions `cuts` (each partition by a "worker" built with `at_pass`
/// from the state's bytes, in batches of 64, its sums through bytes), and
/// the fit.
#[allow(clippy::type_complexity)]
fn partitioned_fit(
    samples: &[Rn],
    cuts: &[usize],
    k: usize,
) -> Result<(Vec<Vec<u8>>, Pga<Rn>, Vec<Vec<f64>>), Box<dyn std::error::Error>> {
    let (n, d) = (samples.len(), samples[0].dim());
    let (options, sketch) = (options(d, k), SketchOptions::default());
    let mut finder = RangeFinder::new(n, &options, &sketch)?;
    let mut passes = Vec::new();
    loop {
        let state = PassState::from_bytes(&finder.pass_state().to_bytes())?;
        let mut worker = RangeFinder::at_pass(n, &options, &sketch, state)?;
        let mut merged = finder.sums();
        for w in cuts.windows(2) {
            let mut sums = worker.sums();
            // In batches of 64, as the sketched route reads them.
            for first in (w[0]..w[1]).step_by(64) {
                worker.add(&mut sums, first, &samples[first..w[1].min(first + 64)])?;
            }
            let bytes = sums.to_bytes();
            let decoded = SketchSums::from_bytes(&bytes)?;
            assert_eq!(decoded.to_bytes(), bytes, "a round trip changes the bytes");
            passes.push(bytes);
            merged.merge(decoded);
        }
        if finder.is_final_pass() {
            let (pga, coefficients) = finder.finish(merged)?;
            return Ok((passes, pga, coefficients));
        }
        finder.end_pass(merged)?;
    }
}

/// Partitions summed by workers built from shipped bytes give the fit of
/// the same partitions summed in one process, bit for bit; the fit of one
/// partition is the sketched route's bit for bit.
#[test]
fn shipped_states_and_sums_change_no_bit() -> Result<(), Box<dyn std::error::Error>> {
    let samples = population(90, 12, 3);
    let (_, one, one_c) = partitioned_fit(&samples, &[0, 90], 3)?;
    let (whole, whole_c) = common::fit_produced(
        90,
        &options(12, 3),
        PgaRoute::Sketched(SketchOptions::default()),
        |r| Ok::<_, StatsError<Rn>>(samples[r].to_vec()),
    )?;
    assert_eq!(one.eigenvalues(), whole.eigenvalues());
    assert_eq!(one_c, whole_c);
    // Three partitions: within the rounding of the merge. The spectrum's
    // gaps are wide (scales 1/(1 + j)), so 1e-12 relative bounds it with
    // room (the sums' rounding is about 90 eps relative).
    let (bytes, three, three_c) = partitioned_fit(&samples, &[0, 17, 64, 90], 3)?;
    assert_eq!(
        bytes.len(),
        3 * (SketchOptions::default().power_iterations + 2)
    );
    for (a, b) in three.eigenvalues().iter().zip(whole.eigenvalues()) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} {b}");
    }
    let scale = whole_c.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
    for (a, b) in three_c.iter().flatten().zip(whole_c.iter().flatten()) {
        assert!((a - b).abs() <= 1e-12 * scale, "{a} {b}");
    }
    Ok(())
}

/// Every proper prefix of valid bytes is an error (never a panic), as are
/// bytes with one more byte, another tag or another version.
#[test]
fn truncated_and_extended_bytes_are_errors() -> Result<(), Box<dyn std::error::Error>> {
    let samples = population(20, 5, 4);
    let (passes, _, _) = partitioned_fit(&samples, &[0, 7, 20], 2)?;
    // The first pass's (a product) and the last pass's (rows).
    for bytes in [&passes[0], &passes[passes.len() - 1]] {
        for end in 0..bytes.len() {
            assert!(
                SketchSums::from_bytes(&bytes[..end]).is_err(),
                "prefix {end}"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(matches!(
            SketchSums::from_bytes(&longer),
            Err(DecodeError::Trailing { extra: 1, .. })
        ));
        let mut version = bytes.clone();
        version[4] = 9;
        assert!(matches!(
            SketchSums::from_bytes(&version),
            Err(DecodeError::Version { found: 9, .. })
        ));
        assert!(matches!(
            MeanSums::from_bytes(bytes),
            Err(DecodeError::Tag { .. })
        ));
        assert!(PassState::from_bytes(bytes).is_err());
    }
    Ok(())
}

/// A state of another pass count or basis shape is refused by `at_pass`.
#[test]
fn a_state_of_another_fit_is_refused() -> Result<(), Box<dyn std::error::Error>> {
    let samples = population(20, 6, 5);
    let (options, sketch) = (options(6, 2), SketchOptions::default());
    let mut finder = RangeFinder::new(20, &options, &sketch)?;
    let first = finder.pass_state();
    let mut sums = finder.sums();
    finder.add(&mut sums, 0, &samples)?;
    finder.end_pass(sums)?;
    let second = finder.pass_state();
    // A basis of a wider sketch, or none after the first pass.
    let wider = SketchOptions {
        oversampling: 1,
        ..sketch
    };
    assert!(RangeFinder::at_pass(20, &options, &wider, second.clone()).is_err());
    let mut bytes = first.to_bytes();
    bytes[8] = 1; // pass 1 without a basis
    let no_basis = PassState::from_bytes(&bytes)?;
    assert!(matches!(
        RangeFinder::at_pass(20, &options, &sketch, no_basis),
        Err(StatsError::InvalidInput(_))
    ));
    let fewer = SketchOptions {
        power_iterations: 0,
        ..sketch
    };
    assert!(RangeFinder::at_pass(20, &options, &fewer, second).is_ok());
    Ok(())
}

fn rotation(i: usize) -> SO3 {
    SO3::exp(&Vector3::new(
        0.01 * i as f64,
        0.3,
        -0.002 * (i * i % 17) as f64,
    ))
}

/// `MeanPasses` over `cuts` (each partition by a worker at the pass, its
/// sums through bytes), with the options.
fn partitioned_mean(
    samples: &[SO3],
    cuts: &[usize],
    options: &MeanOptions<SO3>,
) -> Result<MeanPasses<SO3>, StatsError<SO3>> {
    let n = samples.len();
    let mut mean = MeanPasses::new(n, None, options, &samples[0])?;
    while !mean.is_converged() {
        let mut merged = mean.sums();
        for w in cuts.windows(2) {
            let worker = MeanPasses::at_pass(n, None, options, mean.pass(), *mean.estimate())?;
            let mut sums = worker.sums();
            worker.add(&mut sums, w[0], &samples[w[0]..w[1]])?;
            let bytes = sums.to_bytes();
            let decoded = MeanSums::from_bytes(&bytes).expect("valid bytes");
            assert_eq!(decoded.to_bytes(), bytes);
            merged.merge(decoded);
        }
        mean.end_pass(merged)?;
    }
    Ok(mean)
}

/// One partition: `karcher_mean_batches` bit for bit (both starts); several:
/// within the rounding of the merge, in as many iterations.
#[test]
fn the_partitioned_mean_is_the_one_process_mean() -> Result<(), Box<dyn std::error::Error>> {
    let samples: Vec<SO3> = (0..130).map(rotation).collect();
    for start in [MeanStart::FirstSample, MeanStart::ExpOfMeanLog] {
        let options = MeanOptions {
            start,
            ..MeanOptions::default()
        };
        let whole = karcher_mean_batches(130, None, &options, |r| {
            Ok::<_, StatsError<SO3>>(samples[r].to_vec())
        })?;
        let one = partitioned_mean(&samples, &[0, 130], &options)?;
        assert_eq!(one.estimate(), &whole.mean);
        assert_eq!(one.iterations(), whole.iterations);
        let three = partitioned_mean(&samples, &[0, 1, 77, 130], &options)?;
        assert_eq!(three.iterations(), whole.iterations);
        // The merge's rounding moves the sum by a few eps (of terms below 1).
        let gap = (three.estimate().matrix() - whole.mean.matrix()).norm();
        assert!(gap <= 1e-13, "{gap}");
    }
    Ok(())
}

/// A budget too small is an error with the last estimate; sums that miss,
/// repeat or mix passes are refused.
#[test]
fn no_silent_mean() -> Result<(), Box<dyn std::error::Error>> {
    let samples: Vec<SO3> = (0..40).map(rotation).collect();
    let budget = MeanOptions {
        max_iterations: 1,
        ..MeanOptions::default()
    };
    assert!(matches!(
        partitioned_mean(&samples, &[0, 20, 40], &budget),
        Err(StatsError::NotConverged { iterations: 1, .. })
    ));
    let options = MeanOptions::default();
    let mut mean = MeanPasses::new(40, None, &options, &samples[0])?;
    let sums = |ranges: &[(usize, usize)]| -> Result<MeanSums, StatsError<SO3>> {
        let mut merged = mean.sums();
        for &(a, b) in ranges {
            let mut part = mean.sums();
            mean.add(&mut part, a, &samples[a..b])?;
            merged.merge(part);
        }
        Ok(merged)
    };
    let missing = sums(&[(0, 10), (20, 40)])?;
    let repeated = sums(&[(0, 25), (20, 40)])?;
    let refused = |e: StatsError<SO3>| matches!(e, StatsError::InvalidInput(m) if m.contains("miss or repeat"));
    assert!(refused(mean.clone().end_pass(missing).unwrap_err()));
    assert!(refused(mean.clone().end_pass(repeated).unwrap_err()));
    let whole = sums(&[(0, 40)])?;
    let mut next = mean.clone();
    next.end_pass(whole.clone())?;
    // Sums of pass 1 merged into sums of pass 2: refused there.
    let mut stale = next.sums();
    stale.merge(whole);
    assert!(matches!(
        next.end_pass(stale),
        Err(StatsError::InvalidInput(_))
    ));
    mean.end_pass(sums(&[(0, 40)])?)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random bytes, and valid bytes with one byte changed, are an error or
    /// a record that writes the same bytes back: never a panic.
    #[test]
    fn random_and_mutated_bytes_never_panic(
        noise in proptest::collection::vec(any::<u8>(), 0..200),
        at in any::<prop::sample::Index>(),
        byte in any::<u8>(),
    ) {
        let _ = SketchSums::from_bytes(&noise);
        let _ = MeanSums::from_bytes(&noise);
        let _ = PassState::from_bytes(&noise);
        let samples = population(6, 3, 9);
        let finder = RangeFinder::new(6, &options(3, 1), &SketchOptions::default()).expect("fit");
        let mut finder = finder;
        let mut sums = finder.sums();
        finder.add(&mut sums, 1, &samples[1..]).expect("add");
        let mut bytes = sums.to_bytes();
        let i = at.index(bytes.len());
        bytes[i] = byte;
        if let Ok(decoded) = SketchSums::from_bytes(&bytes) {
            prop_assert_eq!(decoded.to_bytes(), bytes);
        }
        let mean = MeanPasses::new(6, None, &MeanOptions::default(), &rotation(0)).expect("mean");
        let mut sums = mean.sums();
        mean.add(&mut sums, 0, &[rotation(0), rotation(1)]).expect("add");
        let mut bytes = sums.to_bytes();
        let i = at.index(bytes.len());
        bytes[i] = byte;
        if let Ok(decoded) = MeanSums::from_bytes(&bytes) {
            prop_assert_eq!(decoded.to_bytes(), bytes);
        }
    }
}
