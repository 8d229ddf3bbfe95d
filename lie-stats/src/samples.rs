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

/// The samples of a fit.
pub(crate) enum Samples<'a, G, E> {
    Borrowed(&'a [G]),
    Owned(Vec<G>),
    Batches {
        count: usize,
        produce: &'a mut BatchSource<'a, G, E>,
    },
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
