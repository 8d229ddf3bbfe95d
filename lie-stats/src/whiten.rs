//! The columns of the matrix `X` that PGA decomposes: each sample's tangent
//! at the mean, whitened by the metric (so that the metric's inner product
//! is the Euclidean one) and divided by `sqrt(n)` (so that `X X^T` is the
//! covariance), with the running total of their squares.

use crate::StatsError;
use crate::kernels::RelativeLogs;
use crate::split;
use lie_groups::{Factored, LieGroupExt, Metric, Real};

/// Per coordinate at `mean`, the square root of the metric's weight: the
/// factor that whitens a tangent (makes the metric the Euclidean one).
pub(crate) fn whitening_scale<G: LieGroupExt + Factored>(
    metric: &Metric<G::Scalar>,
    mean: &G,
) -> Vec<f64> {
    (0..mean.dim())
        .map(|j| metric.weight(mean, j).as_f64().sqrt())
        .collect()
}

/// What makes the columns of `X` from samples.
pub(crate) struct Whitener<'a, L> {
    /// The relative logs about the mean.
    pub(crate) logs: &'a L,
    /// The metric's whitening factor of each coordinate.
    pub(crate) scale: &'a [f64],
    /// The sample count `n`.
    pub(crate) count: usize,
}

impl<L> Whitener<'_, L> {
    /// `sample`'s column `x_i` written into `column` (`d` long), and its
    /// squared norm.
    pub(crate) fn column<G: LieGroupExt + Factored>(&self, sample: &G, column: &mut [f64]) -> f64
    where
        L: RelativeLogs<G>,
    {
        let root_n = (self.count as f64).sqrt();
        self.logs.write(sample, column);
        for (c, s) in column.iter_mut().zip(self.scale) {
            *c = s * *c / root_n;
        }
        column.iter().map(|c| c * c).sum::<f64>()
    }

    /// The whitened columns `x_i` of a chunk written into `x` (`d x m`,
    /// column-major, made in parallel; the buffer is kept from batch to
    /// batch, so that its pages are not mapped anew for each), with their
    /// squared norms.
    pub(crate) fn columns<G: LieGroupExt + Factored>(
        &self,
        chunk: &[G],
        x: &mut Vec<f64>,
    ) -> Vec<f64>
    where
        L: RelativeLogs<G>,
    {
        let d = self.scale.len();
        x.resize(d * chunk.len(), 0.0);
        let jobs: Vec<(&G, &mut [f64])> = chunk.iter().zip(x.chunks_mut(d.max(1))).collect();
        split::map(jobs, |(sample, column)| self.column(sample, column))
    }
}

/// Adds the squared norms of samples `first..` to `total` in order; the
/// first sample that makes it overflow is named.
pub(crate) fn add_squares<G: std::fmt::Debug>(
    total: &mut f64,
    first: usize,
    norms: &[f64],
) -> Result<(), StatsError<G>> {
    for (k, s) in norms.iter().enumerate() {
        *total += s;
        if !total.is_finite() {
            return Err(StatsError::InvalidInput(format!(
                "sample {} is too far from the mean: its squared tangent overflows",
                first + k
            )));
        }
    }
    Ok(())
}
