//! The exact PGA of produced samples whose tangents are held a block of
//! columns at a time: the Gram matrix `X^T X` a block of columns per pass,
//! then the directions `X A` in one more pass. Memory: one block of
//! tangents and the `n x n` Gram matrix, never all `n` tangents.

use super::{BatchCache, Decomposition, Pga, PgaOptions, kept_directions, scalars, unwhitened};
use crate::StatsError;
use crate::kernels::Kernels;
use crate::samples::Samples;
use crate::split;
use crate::whiten::{Whitener, add_squares, whitening_scale};
use faer::{Mat, MatRef};
use lie_groups::{Factored, LieGroupExt, Real};

/// # Fitting exactly, a block of tangents at a time
impl<G: LieGroupExt + Factored, K: Kernels<G>> Pga<G, K> {
    /// The blocked route of [`Pga::fit`] ([`super::PgaRoute::Blocked`]):
    /// the exact fit holding at most `columns` samples' tangents at a time
    /// instead of all of them: the Gram matrix `X^T X` of the whitened
    /// tangents, `columns` of its columns per pass (`ceil(count / columns)`
    /// passes, the pass of columns `s..` reading the samples from `s` on),
    /// then the directions `X a_k`: the last block's part from the block
    /// still held, the rest by one more pass over the samples before it
    /// (none when one block holds them all). It holds `columns` tangents,
    /// the `count x count` Gram matrix, one batch and the directions. Where
    /// the dimension is at most the sample count, the exact route's
    /// covariance already holds no tangents, and runs as it is (its
    /// coefficients when `project`); otherwise the coefficients come from
    /// the Gram matrix, always.
    #[allow(clippy::type_complexity)]
    pub(super) fn fit_blocked<E: From<StatsError<G>>>(
        mut samples: Samples<'_, G, E>,
        options: &PgaOptions<G, K>,
        columns: usize,
        project: bool,
    ) -> Result<(Self, Option<Vec<Vec<G::Scalar>>>), E> {
        if columns == 0 {
            return Err(StatsError::InvalidOption(
                "a blocked fit needs blocks of at least one column (PgaRoute::Blocked { columns: 0 })"
                    .to_string(),
            )
            .into());
        }
        let count = samples.count();
        let mean = Self::checked_mean(&samples, options)?;
        let d = mean.dim();
        if d <= count {
            // The mean passed on, so that held samples' is not computed again.
            let options = PgaOptions {
                mean: Some(mean),
                ..options.clone()
            };
            return Self::fit_samples(samples, &options, project);
        }
        let scale = whitening_scale(&options.metric, &mean);
        let logs = options.kernels.relative_logs(&mean);
        let whitener = Whitener {
            logs: &logs,
            scale: &scale,
            count,
        };
        let (gram, total, last) = blocked_gram(&mut samples, &whitener, columns)?;
        let decomposition = Decomposition::new::<G>(gram.clone(), true)?;
        let keep = kept_directions::<G>(
            &decomposition.values,
            total,
            count.max(d),
            options.components,
        )?;
        let leading = decomposition.vectors.as_ref().subcols(0, keep);
        let product = times_leading(&mut samples, &whitener, leading, last)?;
        let (directions, factors) = decomposition.signed(vec![product], keep);
        let root_n = (count as f64).sqrt();
        let coefficients = decomposition.sample_coefficients(&gram, &factors, root_n);
        let pga = Pga {
            mean,
            metric: options.metric.clone(),
            components: unwhitened::<G>(&directions, keep, &scale),
            eigenvalues: scalars(&decomposition.values[..keep]),
            total_variance: G::Scalar::constant(total),
            kernels: options.kernels.clone(),
            batch: BatchCache::default(),
        };
        Ok((pga, Some(coefficients)))
    }
}

/// The last block of columns of `X`, held when the Gram matrix is done:
/// its first column's index and the columns.
type LastBlock = (usize, Mat<f64>);

/// The lower half of `X^T X` (`n x n`), a block of `columns` columns per
/// pass, the total of the squares (summed in order on the first pass) and
/// the last block.
fn blocked_gram<G, L, E>(
    samples: &mut Samples<'_, G, E>,
    whitener: &Whitener<'_, L>,
    columns: usize,
) -> Result<(Mat<f64>, f64, LastBlock), E>
where
    G: LieGroupExt + Factored,
    L: crate::kernels::RelativeLogs<G>,
    E: From<StatsError<G>>,
{
    let (n, d) = (samples.count(), whitener.scale.len());
    let mut gram = Mat::<f64>::zeros(n, n);
    let mut total = 0.0;
    let mut x = Vec::new();
    let mut last = (0, Mat::<f64>::zeros(0, 0));
    for (start, width) in split::pieces(n, columns) {
        // The previous block freed before the next is allocated.
        last = (start, Mat::zeros(0, 0));
        last.1 = Mat::zeros(d, width);
        let block = &mut last.1;
        samples.visit_range(start..n, d, |first, chunk| {
            let norms = whitener.columns(chunk, &mut x);
            if start == 0 {
                add_squares(&mut total, first, &norms)?;
            }
            let chunk_x = MatRef::from_column_major_slice(&x, d, chunk.len());
            // The chunk's columns that belong to the block, stored.
            let end = (first + chunk.len()).min(start + width);
            for i in first.max(start)..end {
                block
                    .col_as_slice_mut(i - start)
                    .copy_from_slice(&x[(i - first) * d..(i - first + 1) * d]);
            }
            // Rows `first..` of the block's columns filled so far: the
            // lower half's entries `(i, j)`, `j <= i`, need no later column.
            let filled = end - start;
            let rows = split::transpose_times(chunk_x, block.as_ref().subcols(0, filled));
            for r in 0..chunk.len() {
                for c in 0..filled.min(first + r + 1 - start) {
                    gram[(first + r, start + c)] = rows[(r, c)];
                }
            }
            Ok(())
        })?;
    }
    Ok((gram, total, last))
}

/// `X A` (`d x k`, `A` the `n x k` leading eigenvectors of the Gram
/// matrix): the held last block's part, then one more pass over the
/// samples before it.
fn times_leading<G, L, E>(
    samples: &mut Samples<'_, G, E>,
    whitener: &Whitener<'_, L>,
    leading: MatRef<'_, f64>,
    (held_from, held): LastBlock,
) -> Result<Mat<f64>, E>
where
    G: LieGroupExt + Factored,
    L: crate::kernels::RelativeLogs<G>,
    E: From<StatsError<G>>,
{
    let d = whitener.scale.len();
    let mut product = Mat::<f64>::zeros(d, leading.ncols());
    split::add_times(
        product.as_mut(),
        held.as_ref(),
        leading.subrows(held_from, held.ncols()),
    );
    drop(held);
    let mut x = Vec::new();
    samples.visit_range(0..held_from, d, |first, chunk| {
        whitener.columns(chunk, &mut x);
        let chunk_x = MatRef::from_column_major_slice(&x, d, chunk.len());
        split::add_times(
            product.as_mut(),
            chunk_x,
            leading.subrows(first, chunk.len()),
        );
        Ok(())
    })?;
    Ok(product)
}
