//! The Karcher mean of samples a caller produces batch by batch: one pass
//! over them per iteration, never all held.

use crate::kernels::{SampleColumn, spread_warnings};
use crate::mean::{check_options, iterate, normalized_weights};
use crate::samples::{Samples, check_batch};
use crate::split;
use crate::{MeanOptions, MeanResult, MeanStart, SpreadWarning, StatsError};
use lie_groups::{Factored, LieGroupExt, TangentVector};
use std::ops::Range;

/// The produced samples as the mean's iteration reads them: each call is a
/// pass over them; the first error of `produce` (or of a batch's checks)
/// is kept, and every later call does nothing.
struct Passes<'a, G: LieGroupExt + Factored, E> {
    samples: Samples<'a, G, E>,
    dim: usize,
    error: Option<E>,
}

impl<G: LieGroupExt + Factored, E: From<StatsError<G>>> SampleColumn<G> for Passes<'_, G, E> {
    /// `sum_i w_i log(base^-1 p_i)`, the logs of a batch taken in parallel
    /// and added in sample order, as `karcher_mean` adds them (so the same
    /// numbers, bit for bit).
    fn weighted_log_sum(&mut self, base: &G, weights: &[G::Scalar]) -> G::Tangent {
        let mut sum = G::Tangent::zeros(self.dim);
        if self.error.is_some() {
            return sum;
        }
        let base_inverse = base.inverse();
        let result = self.samples.visit(false, self.dim, |first, chunk| {
            let logs = split::map(chunk.iter().collect(), |p| base_inverse.compose_log(p));
            for (x, &w) in logs.iter().zip(&weights[first..]) {
                for (s, &c) in sum.as_mut_slice().iter_mut().zip(x.as_slice()) {
                    *s += w * c;
                }
            }
            Ok(())
        });
        if let Err(error) = result {
            self.error = Some(error);
            return G::Tangent::zeros(self.dim);
        }
        sum
    }

    fn spread(&mut self, mean: &G, margin: G::Scalar) -> (Vec<SpreadWarning>, usize) {
        if self.error.is_some() {
            return (Vec::new(), 0);
        }
        let mean_inverse = mean.inverse();
        let mut margins = Vec::with_capacity(self.samples.count());
        let result = self.samples.visit(false, self.dim, |_, chunk| {
            let batch = split::map(chunk.iter().collect(), |p| {
                mean_inverse.compose(p).log_margin()
            });
            margins.extend(batch);
            Ok(())
        });
        if let Err(error) = result {
            self.error = Some(error);
            return (Vec::new(), 0);
        }
        spread_warnings(margins.into_iter(), margin)
    }
}

/// [`karcher_mean`](crate::karcher_mean) of `count` samples that are never
/// held together: `produce(range)` returns the samples of a range of
/// indices. It is asked first for `0..1` (the first sample: the dimension,
/// and the default start), then, once per iteration, for every sample in
/// ranges of at most 64, in order, and once more for the spread warnings
/// about the converged mean; [`MeanStart::ExpOfMeanLog`] takes one pass of
/// its own. Each batch is checked as it comes (its length, each sample valid
/// and of the first's dimension). The logs of a batch are taken in parallel
/// and added in sample order, as `karcher_mean` adds them: the result
/// (mean, iterations, per-factor update norms, warnings) is
/// `karcher_mean`'s on the same samples, bit for bit. Convergence is
/// judged per factor, as there: every factor's update norm must reach
/// `options.tolerance`.
///
/// # Errors
/// `produce`'s own error, passed on; converted into `E`:
/// [`StatsError::Empty`] for no samples, a batch of the wrong length or a
/// sample that is invalid or of another dimension, named by its index, the
/// weight and option errors of `karcher_mean`, [`StatsError::InvalidInput`]
/// when the iteration diverges, and [`StatsError::NotConverged`] (with the
/// last estimate and the worst factor's update) when the iteration budget
/// runs out: never a silent result.
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{karcher_mean, karcher_mean_batches, MeanOptions, StatsError};
/// use nalgebra::Vector3;
///
/// let sample = |i: usize| SO3::exp(&Vector3::new(0.01 * i as f64, 0.3, -0.002 * (i * i) as f64));
/// let samples: Vec<SO3> = (0..150).map(sample).collect();
/// let held = karcher_mean(&samples, None, &MeanOptions::default())?;
/// let produced = karcher_mean_batches(150, None, &MeanOptions::default(), |range| {
///     Ok::<_, StatsError<SO3>>(range.map(sample).collect())
/// })?;
/// assert_eq!(produced, held);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Panics
/// Never on valid input; a `produce` that panics unwinds through it.
pub fn karcher_mean_batches<G, E>(
    count: usize,
    weights: Option<&[G::Scalar]>,
    options: &MeanOptions<G>,
    mut produce: impl FnMut(Range<usize>) -> Result<Vec<G>, E>,
) -> Result<MeanResult<G>, E>
where
    G: LieGroupExt + Factored,
    E: From<StatsError<G>>,
{
    if count == 0 {
        return Err(StatsError::Empty.into());
    }
    let first = produce(0..1)?;
    let dim = first.first().map_or(0, |g| g.dim());
    check_batch(&first, 0..1, dim)?;
    let first = first.into_iter().next().ok_or(StatsError::<G>::Empty)?;
    let weights = normalized_weights::<G>(count, weights)?;
    check_options(options, dim)?;
    let mut passes = Passes {
        samples: Samples::Batches {
            count,
            produce: &mut produce,
        },
        dim,
        error: None,
    };
    let start = match &options.start {
        MeanStart::FirstSample => first,
        MeanStart::ExpOfMeanLog => {
            G::exp(&passes.weighted_log_sum(&first.identity_like(), &weights))
        }
        MeanStart::Given(start) => start.clone(),
    };
    let result = iterate(&mut passes, &weights, options, start);
    // A pass that failed stops the iteration (its update is zero): its error
    // is the one reported.
    if let Some(error) = passes.error {
        return Err(error);
    }
    Ok(result?)
}
