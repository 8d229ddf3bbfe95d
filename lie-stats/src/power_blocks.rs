//! The Karcher mean of power-group samples (meshes) that are too many to
//! hold: the samples are produced one block of factors (triangles) at a time.

use crate::kernels::PowerKernels;
use crate::mean::{check_given, worst_of};
use crate::{
    MAX_SPREAD_WARNINGS, MeanOptions, MeanResult, MeanStart, SpreadWarning, StatsError,
    karcher_mean_of_power,
};
use lie_groups::{Factored, FixedLieGroup, LieError, LieGroupExt, Power, Real};
use std::ops::Range;

/// [`karcher_mean_of_power`] of samples with `factors` factors each, which
/// `produce(range)` hands over block by block: every sample (in the same
/// order each time) restricted to the factors `range`, for consecutive
/// ranges of at most `block` factors covering `0..factors`. Only one block's
/// samples are held at a time. Each factor iterates on its own, so the
/// result is [`karcher_mean_of_power`]'s on the whole samples, bit for bit,
/// and every factor index it reports (updates, warnings, errors) counts from
/// the first factor of the whole.
///
/// # Errors
/// `produce`'s own error, passed on; [`StatsError::InvalidOption`] for a
/// `block` of 0 or a given start of another dimension;
/// [`StatsError::InvalidInput`] when a block's samples do not have the
/// block's factor count, or a block has another sample count than the first; otherwise as [`karcher_mean_of_power`], with
/// [`StatsError::NotConverged`] naming the first factor that did not
/// converge and carrying every factor's last estimate.
///
/// # Example
///
/// ```
/// use lie_groups::{GT, LieGroup, Power};
/// use lie_stats::{karcher_mean_of_power, karcher_mean_of_power_blocks, MeanOptions, ScalarKernels, StatsError};
///
/// let samples: Vec<Power<GT>> = (0..4)
///     .map(|i| Power::exp(&nalgebra::DVector::from_fn(60, |j, _| 0.05 * ((i * 7 + j) % 5) as f64)))
///     .collect();
/// let whole = karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels)?;
/// let blocks = karcher_mean_of_power_blocks(10, 3, |range| {
///     Ok::<_, StatsError<Power<GT>>>(
///         samples.iter().map(|s| Power::new(s.factors()[range.clone()].to_vec())).collect(),
///     )
/// }, None, &MeanOptions::default(), &ScalarKernels)?;
/// assert_eq!(blocks, whole);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn karcher_mean_of_power_blocks<G, T, E, K>(
    factors: usize,
    block: usize,
    mut produce: impl FnMut(Range<usize>) -> Result<Vec<Power<G>>, E>,
    weights: Option<&[T]>,
    options: &MeanOptions<Power<G>>,
    kernels: &K,
) -> Result<MeanResult<Power<G>>, E>
where
    G: FixedLieGroup<Scalar = T> + LieGroupExt + Factored,
    T: Real,
    E: From<StatsError<Power<G>>>,
    K: PowerKernels<G>,
{
    if block == 0 {
        return Err(StatsError::InvalidOption("a block of 0 factors".to_string()).into());
    }
    if let MeanStart::Given(start) = &options.start {
        check_given(start, factors * G::DIM, "start")?;
    }
    let mut merged = Merged::default();
    let mut first = 0;
    let mut count = None;
    loop {
        let range = first..(first + block).min(factors);
        let samples = produce(range.clone())?;
        if *count.get_or_insert(samples.len()) != samples.len() {
            return Err(StatsError::InvalidInput(format!(
                "{} samples of factors {range:?}, {} of the first block",
                samples.len(),
                count.unwrap_or(0)
            ))
            .into());
        }
        if let Some(sample) = samples.iter().find(|s| s.len() != range.len()) {
            return Err(StatsError::InvalidInput(format!(
                "a sample of factors {range:?} has {} factors, not {}",
                sample.len(),
                range.len()
            ))
            .into());
        }
        // The block's own part of a given start (not a copy of the whole).
        let block_options = MeanOptions {
            start: match &options.start {
                MeanStart::Given(start) => {
                    MeanStart::Given(Power::new(start.factors()[range.clone()].to_vec()))
                }
                MeanStart::FirstSample => MeanStart::FirstSample,
                MeanStart::ExpOfMeanLog => MeanStart::ExpOfMeanLog,
            },
            tolerance: options.tolerance,
            max_iterations: options.max_iterations,
            metric: options.metric.clone(),
            spread_margin: options.spread_margin,
            step: options.step,
        };
        let result = karcher_mean_of_power(&samples, weights, &block_options, kernels);
        merged.add(result, range.start)?;
        first = range.end;
        if first >= factors {
            break;
        }
    }
    Ok(merged.finish()?)
}

/// The blocks' results, joined in factor order.
struct Merged<G: FixedLieGroup + LieGroupExt + Factored> {
    means: Vec<G>,
    updates: Vec<G::Scalar>,
    iterations: usize,
    warnings: Vec<SpreadWarning>,
    warning_count: usize,
    /// The first factor that did not converge, its iterations and update.
    failure: Option<(usize, usize, f64)>,
}

impl<G: FixedLieGroup + LieGroupExt + Factored> Default for Merged<G> {
    fn default() -> Self {
        Merged {
            means: Vec::new(),
            updates: Vec::new(),
            iterations: 0,
            warnings: Vec::new(),
            warning_count: 0,
            failure: None,
        }
    }
}

impl<G: FixedLieGroup + LieGroupExt + Factored> Merged<G> {
    /// Adds the result of the block whose first factor is `offset`.
    fn add(
        &mut self,
        result: Result<MeanResult<Power<G>>, StatsError<Power<G>>>,
        offset: usize,
    ) -> Result<(), StatsError<Power<G>>> {
        match result {
            Ok(r) => {
                self.iterations = self.iterations.max(r.iterations);
                self.updates.extend(r.factor_updates);
                self.warning_count += r.spread_warning_count;
                let room = MAX_SPREAD_WARNINGS - self.warnings.len();
                self.warnings
                    .extend(
                        r.spread_warnings
                            .into_iter()
                            .take(room)
                            .map(|w| SpreadWarning {
                                factor: w.factor + offset,
                                ..w
                            }),
                    );
                self.means.extend_from_slice(r.mean.factors());
                Ok(())
            }
            Err(StatsError::NotConverged {
                estimate,
                iterations,
                worst_update,
                worst_factor,
            }) => {
                self.failure
                    .get_or_insert((worst_factor + offset, iterations, worst_update));
                self.means.extend_from_slice(estimate.factors());
                Ok(())
            }
            Err(StatsError::InvalidSample { index, source }) => Err(StatsError::InvalidSample {
                index,
                source: shifted(source, offset),
            }),
            Err(StatsError::InvalidInput(message)) if offset > 0 => Err(StatsError::InvalidInput(
                format!("in the block from factor {offset}: {message}"),
            )),
            Err(other) => Err(other),
        }
    }

    /// The mean of all blocks, or the first block's failure to converge.
    fn finish(self) -> Result<MeanResult<Power<G>>, StatsError<Power<G>>> {
        let mean = Power::new(self.means);
        if let Some((worst_factor, iterations, worst_update)) = self.failure {
            return Err(StatsError::NotConverged {
                estimate: Box::new(mean),
                iterations,
                worst_update,
                worst_factor,
            });
        }
        Ok(MeanResult {
            mean,
            iterations: self.iterations,
            worst_update: worst_of(&self.updates),
            factor_updates: self.updates,
            spread_warnings: self.warnings,
            spread_warning_count: self.warning_count,
        })
    }
}

/// `error` with the factor it names moved by `offset`.
fn shifted(error: LieError, offset: usize) -> LieError {
    match error {
        LieError::InFactor { index, source } => LieError::InFactor {
            index: index + offset,
            source,
        },
        other => other,
    }
}
