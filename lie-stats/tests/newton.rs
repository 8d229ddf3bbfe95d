//! The Newton step of the Karcher mean (`MeanStep::Newton`): the same mean
//! as the fixed step, to the tolerance, in fewer iterations on spread data;
//! the same bits held, produced batch by batch and pass by pass; refused
//! where a column gives no Jacobians; its sums' bytes checked.
//!
//! The comparison bound: both iterations stop once every factor's update
//! is at most `tol`. The fixed step converges linearly at a rate `r` (below
//! 0.5 on these samples, measured by the iteration counts), so its last
//! estimate is within `tol r / (1 - r) <= tol` of the mean; Newton's is
//! within `O(tol^2)`. Two estimates within `2 tol` of each other, in each
//! factor's log coordinates; an update of a few `tol` would fail.

use lie_groups::testing::SplitMix64;
use lie_groups::{Factored, GA, GT, LieGroup, LieGroupExt, Power, SO3, TangentVector};
use lie_stats::{
    MeanOptions, MeanPasses, MeanStart, MeanStep, MeanSums, ScalarKernels, StatsError,
    karcher_mean, karcher_mean_batches, karcher_mean_of_power,
};
use nalgebra::{Vector2, Vector3, Vector6};
use proptest::prelude::*;

const TOLERANCE: f64 = 1e-12;

fn options<G: LieGroupExt<Scalar = f64> + Factored>(step: MeanStep) -> MeanOptions<G> {
    MeanOptions {
        tolerance: TOLERANCE,
        step,
        ..MeanOptions::default()
    }
}

/// Rotations about a center, rotated by up to `spread` radians each.
fn rotations(n: usize, spread: f64, seed: u64) -> Vec<SO3> {
    let mut numbers = SplitMix64(seed);
    let center = SO3::exp(&Vector3::new(0.4, -1.1, 0.7));
    (0..n)
        .map(|_| {
            let w = Vector3::from_fn(|_, _| numbers.next_signed()).normalize();
            center.compose(&SO3::exp(&(w * spread * numbers.next_signed().abs())))
        })
        .collect()
}

/// Triangle deformations with rotations up to `spread`, shears up to 1 and
/// scales from `e^-1` to `e`.
fn deformations(n: usize, spread: f64, seed: u64) -> Vec<GT> {
    let mut numbers = SplitMix64(seed);
    let rotations = rotations(n, spread, seed ^ 0x5eed);
    rotations
        .into_iter()
        .map(|r| {
            let mut x = Vector6::zeros();
            x.fixed_rows_mut::<3>(0).copy_from(&r.log());
            for c in 3..6 {
                x[c] = numbers.next_signed();
            }
            GT::exp(&x)
        })
        .collect()
}

/// The largest factor's log distance between two estimates.
fn gap<G: LieGroupExt<Scalar = f64> + Factored>(a: &G, b: &G) -> f64 {
    let x = a.inverse().compose(b).log();
    a.factor_ranges()
        .iter()
        .map(|r| {
            x.as_slice()[r.clone()]
                .iter()
                .map(|c| c * c)
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Newton's mean is the fixed step's, to the bound of the file's
    /// comment, in no more iterations.
    #[test]
    fn newton_finds_the_fixed_steps_mean(seed in any::<u64>(), spread in 0.01..1.4f64, n in 2..40usize) {
        let samples = deformations(n, spread, seed);
        let fixed = karcher_mean(&samples, None, &options(MeanStep::Fixed)).unwrap();
        let newton = karcher_mean(&samples, None, &options(MeanStep::Newton)).unwrap();
        let gap = gap(&fixed.mean, &newton.mean);
        prop_assert!(gap <= 2.0 * TOLERANCE, "{gap:e}");
        prop_assert!(newton.iterations <= fixed.iterations, "{} > {}", newton.iterations, fixed.iterations);
    }
}

#[test]
fn newton_converges_quadratically_where_the_fixed_step_is_slow() {
    // Rotations up to 2.6 rad about their center: the fixed step's rate is
    // near `|I - H|`, large here; Newton's errors square each iteration.
    let samples = rotations(200, 2.6, 7);
    let fixed = karcher_mean(&samples, None, &options(MeanStep::Fixed)).unwrap();
    let newton = karcher_mean(&samples, None, &options(MeanStep::Newton)).unwrap();
    assert!(fixed.iterations >= 12, "fixed: {}", fixed.iterations);
    assert!(newton.iterations <= 6, "newton: {}", newton.iterations);
    assert!(gap(&fixed.mean, &newton.mean) <= 2.0 * TOLERANCE);
    // Every factor of a power, each G_T's three, likewise.
    let power: Vec<Power<GT>> = (0..60)
        .map(|i| Power::new(deformations(5, 1.3, 100 + i)))
        .collect();
    let fixed = karcher_mean(&power, None, &options(MeanStep::Fixed)).unwrap();
    let newton = karcher_mean(&power, None, &options(MeanStep::Newton)).unwrap();
    assert!(
        newton.iterations * 2 <= fixed.iterations,
        "{} against {}",
        newton.iterations,
        fixed.iterations
    );
    assert!(gap(&fixed.mean, &newton.mean) <= 2.0 * TOLERANCE);
}

#[test]
fn a_far_start_falls_back_to_the_fixed_step_and_still_converges() {
    // Started half a turn from the data, the local model does not hold:
    // the step is bounded, and the mean is the one from the first sample.
    let samples = rotations(50, 0.8, 11);
    let far = samples[0].compose(&SO3::exp(&Vector3::new(0.0, 2.9, 0.0)));
    let from_far = MeanOptions {
        start: MeanStart::Given(far),
        ..options(MeanStep::Newton)
    };
    let newton = karcher_mean(&samples, None, &from_far).unwrap();
    let fixed = karcher_mean(&samples, None, &options(MeanStep::Fixed)).unwrap();
    assert!(gap(&fixed.mean, &newton.mean) <= 2.0 * TOLERANCE);
    // G_A, whose exp is a bijection: far scales and shears.
    let shears: Vec<GA> = (0..30)
        .map(|i| {
            GA::exp(&Vector2::new(
                (i as f64 * 0.7).sin() * 3.0,
                (i as f64).cos() * 2.0,
            ))
        })
        .collect();
    let fixed = karcher_mean(&shears, None, &options(MeanStep::Fixed)).unwrap();
    let newton = karcher_mean(&shears, None, &options(MeanStep::Newton)).unwrap();
    assert!(
        newton.iterations < fixed.iterations,
        "{} against {}",
        newton.iterations,
        fixed.iterations
    );
    assert!(gap(&fixed.mean, &newton.mean) <= 2.0 * TOLERANCE);
}

#[test]
fn held_batched_per_factor_and_by_passes_agree() {
    let samples: Vec<Power<GT>> = (0..150)
        .map(|i| Power::new(deformations(7, 1.2, 500 + i)))
        .collect();
    let newton = options::<Power<GT>>(MeanStep::Newton);
    let held = karcher_mean(&samples, None, &newton).unwrap();
    let batched = karcher_mean_batches(samples.len(), None, &newton, |range| {
        Ok::<_, StatsError<Power<GT>>>(samples[range].to_vec())
    })
    .unwrap();
    assert_eq!(batched, held, "batch by batch: the held bits");
    // Pass by pass, one partition: the same bits; two: rounding of the merge.
    for cuts in [vec![0, 150], vec![0, 70, 150]] {
        let mut mean = MeanPasses::new(150, None, &newton, &samples[0]).unwrap();
        while !mean.is_converged() {
            let mut merged = mean.sums();
            for part in cuts.windows(2) {
                let worker =
                    MeanPasses::at_pass(150, None, &newton, mean.pass(), mean.estimate().clone())
                        .unwrap();
                let mut sums = worker.sums();
                worker
                    .add(&mut sums, part[0], &samples[part[0]..part[1]])
                    .unwrap();
                merged.merge(MeanSums::from_bytes(&sums.to_bytes()).unwrap());
            }
            mean.end_pass(merged).unwrap();
        }
        assert_eq!(mean.iterations(), held.iterations);
        match cuts.len() {
            2 => assert_eq!(mean.estimate(), &held.mean),
            _ => assert!(gap(mean.estimate(), &held.mean) <= 1e-14),
        }
    }
    // Per factor (each triangle converges on its own): the mean to the bound.
    let per_factor = karcher_mean_of_power(&samples, None, &newton, &ScalarKernels).unwrap();
    assert!(gap(&per_factor.mean, &held.mean) <= 2.0 * TOLERANCE);
}

#[test]
fn sums_of_the_two_steps_do_not_mix() {
    let samples = rotations(20, 0.5, 3);
    let newton = MeanPasses::new(20, None, &options(MeanStep::Newton), &samples[0]).unwrap();
    let fixed = MeanPasses::new(20, None, &options(MeanStep::Fixed), &samples[0]).unwrap();
    let mut newton_sums = newton.sums();
    newton.add(&mut newton_sums, 0, &samples[..10]).unwrap();
    let bytes = newton_sums.to_bytes();
    assert_eq!(MeanSums::from_bytes(&bytes).unwrap(), newton_sums);
    for cut in 0..bytes.len() {
        assert!(MeanSums::from_bytes(&bytes[..cut]).is_err(), "{cut} bytes");
    }
    let mut fixed_sums = fixed.sums();
    fixed.add(&mut fixed_sums, 10, &samples[10..]).unwrap();
    let mut mixed = newton_sums.clone();
    mixed.merge(fixed_sums.clone());
    let mut newton = newton;
    let error = newton.end_pass(mixed).unwrap_err().to_string();
    assert!(error.contains("Jacobian block entries"), "{error}");
    // A fixed step's whole sums handed to a Newton pass: refused too.
    let mut whole = fixed.sums();
    fixed.add(&mut whole, 0, &samples).unwrap();
    let error = newton.end_pass(whole).unwrap_err().to_string();
    assert!(error.contains("Jacobian block entries"), "{error}");
}
