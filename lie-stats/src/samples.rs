//! The samples of a fit, visited in order: borrowed, owned (dropped one by
//! one as they are visited, when the fit needs them once), or produced batch
//! by batch by the caller (never all held).

use crate::StatsError;
use crate::mean::check_samples;
use crate::split;
use lie_groups::{Factored, LieGroupExt};
use std::ops::Range;

/// Samples a batch source is asked for at a time.
pub(crate) const BATCH: usize = 64;

/// A caller's source of samples: the samples of a range of indices.
pub(crate) type BatchSource<'a, G, E> = dyn FnMut(Range<usize>) -> Result<Vec<G>, E> + 'a;

/// The samples of a fit ([`crate::Pga::fit`]), saying how they are held:
/// `&[G]` and `Vec<G>` convert into the first two (with the statistics'
/// own error type).
///
/// # Example
///
/// ```
/// use lie_groups::GS;
/// use lie_stats::{Pga, PgaOptions, Samples, StatsError};
/// let samples = vec![GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
/// let options = PgaOptions { mean: Some(GS::new(1.0)?), ..PgaOptions::default() };
/// let borrowed = Pga::fit(&samples, &options)?.pga;
/// let mut produce = |range: std::ops::Range<usize>| Ok::<_, StatsError<GS>>(samples[range].to_vec());
/// let produced = Pga::fit(Samples::Batches { count: 3, produce: &mut produce }, &options)?.pga;
/// assert_eq!(produced, borrowed);
/// assert_eq!(Pga::fit(samples.clone(), &options)?.pga, borrowed);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub enum Samples<'a, G, E> {
    /// Held by the caller.
    Borrowed(&'a [G]),
    /// Handed over: a route that stores the tangents drops each sample as
    /// soon as its tangent is stored (the samples and their tangent data
    /// are never all held together).
    Owned(Vec<G>),
    /// `count` samples produced a batch at a time, never held together:
    /// `produce(range)` returns the samples of a range of indices (ranges
    /// of at most 64, in order within a pass, asked for once per pass over
    /// the samples); each batch is checked as it comes (its length, each
    /// sample valid and of the mean's dimension) and dropped once used.
    Batches {
        /// The number of samples.
        count: usize,
        /// The samples of a range of indices, or the caller's error.
        produce: &'a mut BatchSource<'a, G, E>,
    },
}

impl<'a, G: LieGroupExt> From<&'a [G]> for Samples<'a, G, StatsError<G>> {
    fn from(samples: &'a [G]) -> Self {
        Samples::Borrowed(samples)
    }
}

impl<'a, G: LieGroupExt> From<&'a Vec<G>> for Samples<'a, G, StatsError<G>> {
    fn from(samples: &'a Vec<G>) -> Self {
        Samples::Borrowed(samples)
    }
}

impl<'a, G: LieGroupExt, const N: usize> From<&'a [G; N]> for Samples<'a, G, StatsError<G>> {
    fn from(samples: &'a [G; N]) -> Self {
        Samples::Borrowed(samples)
    }
}

impl<G: LieGroupExt> From<Vec<G>> for Samples<'_, G, StatsError<G>> {
    fn from(samples: Vec<G>) -> Self {
        Samples::Owned(samples)
    }
}

impl<G: LieGroupExt + Factored, E: From<StatsError<G>>> Samples<'_, G, E> {
    /// How many samples there are.
    pub(crate) fn count(&self) -> usize {
        match self {
            Samples::Borrowed(samples) => samples.len(),
            Samples::Owned(samples) => samples.len(),
            Samples::Batches { count, .. } => *count,
        }
    }

    /// All the samples, when they are held.
    pub(crate) fn held(&self) -> Option<&[G]> {
        match self {
            Samples::Borrowed(samples) => Some(samples),
            Samples::Owned(samples) => Some(samples),
            Samples::Batches { .. } => None,
        }
    }

    /// Calls `visit(first, chunk)` on consecutive chunks that cover every
    /// sample in order (`first` is the chunk's first index). With `consume`,
    /// owned samples are visited one at a time and each is dropped once
    /// visited (none are left). Produced batches are checked as they come:
    /// the count asked for, each sample valid and of dimension `dim`.
    pub(crate) fn visit(
        &mut self,
        consume: bool,
        dim: usize,
        mut visit: impl FnMut(usize, &[G]) -> Result<(), E>,
    ) -> Result<(), E> {
        match self {
            Samples::Borrowed(samples) => visit(0, samples),
            Samples::Owned(samples) if consume => {
                for (i, sample) in std::mem::take(samples).into_iter().enumerate() {
                    visit(i, std::slice::from_ref(&sample))?;
                }
                Ok(())
            }
            Samples::Owned(samples) => visit(0, samples),
            Samples::Batches { count, .. } => {
                let all = 0..*count;
                self.visit_range(all, dim, visit)
            }
        }
    }

    /// [`Samples::visit`] of the samples `range` (produced ones asked for
    /// from `range.start`, in batches of [`BATCH`]; held ones as one chunk),
    /// never consuming them.
    pub(crate) fn visit_range(
        &mut self,
        range: Range<usize>,
        dim: usize,
        mut visit: impl FnMut(usize, &[G]) -> Result<(), E>,
    ) -> Result<(), E> {
        match self {
            Samples::Borrowed(samples) => visit(range.start, &samples[range]),
            Samples::Owned(samples) => visit(range.start, &samples[range]),
            Samples::Batches { produce, .. } => {
                for (offset, len) in split::pieces(range.len(), BATCH) {
                    let batch_range = range.start + offset..range.start + offset + len;
                    let batch = produce(batch_range.clone())?;
                    check_batch(&batch, batch_range.clone(), dim)?;
                    visit(batch_range.start, &batch)?;
                }
                Ok(())
            }
        }
    }
}

/// That a produced batch has the samples of `range`, each valid and of
/// dimension `dim` (errors name the sample's index in the whole).
pub(crate) fn check_batch<G: LieGroupExt + Factored>(
    batch: &[G],
    range: Range<usize>,
    dim: usize,
) -> Result<(), StatsError<G>> {
    if batch.len() != range.len() {
        return Err(StatsError::InvalidInput(format!(
            "the batch source gave {} samples for indices {range:?}",
            batch.len()
        )));
    }
    let first = range.start;
    if batch[0].dim() != dim {
        return Err(StatsError::DimensionMismatch {
            index: first,
            expected: dim,
            found: batch[0].dim(),
        });
    }
    check_samples(batch).map_err(|error| match error {
        StatsError::InvalidSample { index, source } => StatsError::InvalidSample {
            index: first + index,
            source,
        },
        StatsError::DimensionMismatch {
            index,
            expected,
            found,
        } => StatsError::DimensionMismatch {
            index: first + index,
            expected,
            found,
        },
        other => other,
    })
}

/// That ranges of samples `(first, len)` cover `0..count` once each:
/// otherwise the first index that is missed or summed twice.
pub(crate) fn check_covered(covered: &[(usize, usize)], count: usize) -> Result<(), usize> {
    let mut covered = covered.to_vec();
    covered.sort_unstable();
    let mut next = 0;
    for (first, len) in covered {
        if first != next {
            return Err(next);
        }
        next += len;
    }
    match next == count {
        true => Ok(()),
        false => Err(next),
    }
}
