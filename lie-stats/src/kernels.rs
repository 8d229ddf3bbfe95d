//! The kernels statistics run samples through: the group's own closed
//! forms ([`ScalarKernels`]), or batch kernels a caller knows for its group
//! (lie-shapes gives meshes, `Power<GT>`, the SIMD kernels of
//! `lie_groups::batch`). A route is chosen by the caller, by type: nothing
//! here inspects a group to find one.

use crate::{SpreadWarning, split};
use lie_groups::{Factored, FixedLieGroup, LieGroup, LieGroupExt, Power, Real, TangentVector};
use std::fmt::Debug;
use std::ops::Range;

/// How many spread warnings a result keeps (the count is always complete).
pub const MAX_SPREAD_WARNINGS: usize = 100;

/// What a principal geodesic analysis computes through kernels: the
/// relative logs of samples about its mean, and elements about it.
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{Kernels, RelativeLogs, ScalarKernels};
/// use nalgebra::Vector3;
/// let (mean, x) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), Vector3::new(0.0, 0.4, 0.0));
/// let p = ScalarKernels.at_mean(&mean, &x);
/// let mut out = [0.0; 3];
/// ScalarKernels.relative_logs(&mean).write(&p, &mut out);
/// approx::assert_relative_eq!(Vector3::from(out), x, epsilon = 1e-15);
/// ```
pub trait Kernels<G: LieGroupExt + Factored>:
    Clone + Debug + Default + PartialEq + Send + Sync
{
    /// The logs about one mean, prepared once for many samples.
    type RelativeLogs: RelativeLogs<G>;
    /// `log(mean^-1 p)` of the samples `p` to come.
    fn relative_logs(&self, mean: &G) -> Self::RelativeLogs;
    /// `mean exp(x)`.
    fn at_mean(&self, mean: &G, x: &G::Tangent) -> G;
}

/// The relative logs `log(mean^-1 p)` about one mean (see [`Kernels`]).
pub trait RelativeLogs<G: LieGroup>: Send + Sync {
    /// Writes `log(mean^-1 sample)` as `f64` coordinates into `out`
    /// (`sample.dim()` long).
    fn write(&self, sample: &G, out: &mut [f64]);
}

/// One factor's samples as a mean's iteration reads them.
pub trait SampleColumn<F: LieGroupExt + Factored> {
    /// `sum_i w_i log(base^-1 p_i)`, summed sample by sample.
    fn weighted_log_sum(&mut self, base: &F, weights: &[F::Scalar]) -> F::Tangent;
    /// [`SampleColumn::weighted_log_sum`], adding to `blocks` the same
    /// weights times the blocks of `J_l^-1` of each log on the factors
    /// ([`Factored::add_left_jacobian_inverse_blocks`], for
    /// [`MeanStep::Newton`](crate::MeanStep::Newton)). `None` (the default)
    /// for a column that gives no Jacobians: its mean takes the fixed step
    /// only.
    fn weighted_log_and_jacobian_sums(
        &mut self,
        base: &F,
        weights: &[F::Scalar],
        blocks: &mut [F::Scalar],
    ) -> Option<F::Tangent> {
        let _ = (base, weights, blocks);
        None
    }
    /// The samples whose relative element from the mean is within `margin`
    /// of the cut locus: the first [`MAX_SPREAD_WARNINGS`], and the count
    /// (see [`spread_warnings`]).
    fn spread(&mut self, mean: &F, margin: F::Scalar) -> (Vec<SpreadWarning>, usize);
}

/// Columns that consecutive factors of a power group's samples are
/// gathered into, a block at a time (one set per thread, reused), so that
/// each sample's factors of the block are read in one contiguous run.
pub trait FactorColumns<F: FixedLieGroup + LieGroupExt + Factored>: Send {
    /// Overwrites column `k` with factor `factors.start + k` of every
    /// sample; whether every one of them is a valid element.
    fn gather(&mut self, samples: &[Power<F>], factors: Range<usize>) -> bool;
    /// Column `k` of the last gather.
    fn column(&mut self, k: usize) -> &mut dyn SampleColumn<F>;
}

/// The kernels of a power group's mean, which iterates factor by factor
/// ([`karcher_mean_of_power`](crate::karcher_mean_of_power)).
pub trait PowerKernels<F: FixedLieGroup + LieGroupExt + Factored>: Kernels<Power<F>> {
    /// The columns one thread gathers factors into.
    type Columns: FactorColumns<F>;
    /// A new, empty set of columns.
    fn factor_columns(&self) -> Self::Columns;
}

/// The group's own closed forms, sample by sample: the route every group
/// has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScalarKernels;

/// [`ScalarKernels`]' relative logs: `compose_log` with the stored inverse.
#[derive(Clone, Debug)]
pub struct ScalarLogs<G> {
    mean_inverse: G,
}

impl<G: LieGroupExt + Factored> RelativeLogs<G> for ScalarLogs<G> {
    fn write(&self, sample: &G, out: &mut [f64]) {
        let x = self.mean_inverse.compose_log(sample);
        for (o, c) in out.iter_mut().zip(x.as_slice()) {
            *o = c.as_f64();
        }
    }
}

impl<G: LieGroupExt + Factored> Kernels<G> for ScalarKernels {
    type RelativeLogs = ScalarLogs<G>;

    fn relative_logs(&self, mean: &G) -> ScalarLogs<G> {
        ScalarLogs {
            mean_inverse: mean.inverse(),
        }
    }

    fn at_mean(&self, mean: &G, x: &G::Tangent) -> G {
        mean.rplus(x)
    }
}

impl<F: FixedLieGroup + LieGroupExt + Factored> PowerKernels<F> for ScalarKernels {
    type Columns = Vec<Vec<F>>;

    fn factor_columns(&self) -> Vec<Vec<F>> {
        Vec::new()
    }
}

/// The weighted sum `sum_i w_i log(base^-1 p_i)`, accumulated in place.
pub(crate) fn weighted_log_sum<G: LieGroupExt + Factored>(
    base: &G,
    samples: &[G],
    weights: &[G::Scalar],
) -> G::Tangent {
    let base_inverse = base.inverse();
    let mut sum = G::Tangent::zeros(base.dim());
    for (p, &w) in samples.iter().zip(weights) {
        let x = base_inverse.compose_log(p);
        for (s, &c) in sum.as_mut_slice().iter_mut().zip(x.as_slice()) {
            *s += w * c;
        }
    }
    sum
}

/// [`weighted_log_sum`] with the logs' Jacobian blocks added to `blocks`,
/// [`LOG_CHUNK`] logs held at a time.
pub(crate) fn weighted_log_and_jacobian_sums<G: LieGroupExt + Factored>(
    base: &G,
    samples: &[G],
    weights: &[G::Scalar],
    blocks: &mut [G::Scalar],
) -> G::Tangent {
    let base_inverse = base.inverse();
    let mut sum = G::Tangent::zeros(base.dim());
    for (chunk, chunk_weights) in samples.chunks(LOG_CHUNK).zip(weights.chunks(LOG_CHUNK)) {
        add_weighted_logs(
            sum.as_mut_slice(),
            Some(&mut *blocks),
            &base_inverse,
            chunk,
            chunk_weights,
        );
    }
    sum
}

/// Logs held at a time by [`weighted_log_and_jacobian_sums`].
const LOG_CHUNK: usize = 64;

/// Adds `w_i log(base^-1 p_i)` of a chunk's samples `p_i` to `sum`, the
/// logs taken in parallel and added in sample order (`weights` from the
/// chunk's first sample on); with `blocks`, their Jacobian blocks too (the
/// Newton step's).
pub(crate) fn add_weighted_logs<G: LieGroupExt + Factored>(
    sum: &mut [G::Scalar],
    blocks: Option<&mut [G::Scalar]>,
    base_inverse: &G,
    chunk: &[G],
    weights: &[G::Scalar],
) {
    let logs = split::map(chunk.iter().collect(), |p| base_inverse.compose_log(p));
    for (x, &w) in logs.iter().zip(weights) {
        for (s, &c) in sum.iter_mut().zip(x.as_slice()) {
            *s += w * c;
        }
    }
    if let Some(blocks) = blocks {
        // The inverse has the estimate's factors, which is all the blocks read of it.
        crate::newton::add_jacobian_blocks(base_inverse, &logs, &weights[..logs.len()], blocks);
    }
}

impl<G: LieGroupExt + Factored> SampleColumn<G> for &[G] {
    fn weighted_log_sum(&mut self, base: &G, weights: &[G::Scalar]) -> G::Tangent {
        weighted_log_sum(base, self, weights)
    }

    fn weighted_log_and_jacobian_sums(
        &mut self,
        base: &G,
        weights: &[G::Scalar],
        blocks: &mut [G::Scalar],
    ) -> Option<G::Tangent> {
        Some(weighted_log_and_jacobian_sums(base, self, weights, blocks))
    }

    fn spread(&mut self, mean: &G, margin: G::Scalar) -> (Vec<SpreadWarning>, usize) {
        let mean_inverse = mean.inverse();
        let margins = self.iter().map(|p| mean_inverse.compose(p).log_margin());
        spread_warnings(margins, margin)
    }
}

impl<G: FixedLieGroup + LieGroupExt + Factored> SampleColumn<G> for Vec<G> {
    fn weighted_log_sum(&mut self, base: &G, weights: &[G::Scalar]) -> G::Tangent {
        weighted_log_sum(base, self, weights)
    }

    fn weighted_log_and_jacobian_sums(
        &mut self,
        base: &G,
        weights: &[G::Scalar],
        blocks: &mut [G::Scalar],
    ) -> Option<G::Tangent> {
        (&mut self.as_slice()).weighted_log_and_jacobian_sums(base, weights, blocks)
    }

    fn spread(&mut self, mean: &G, margin: G::Scalar) -> (Vec<SpreadWarning>, usize) {
        (&mut self.as_slice()).spread(mean, margin)
    }
}

impl<G: FixedLieGroup + LieGroupExt + Factored> FactorColumns<G> for Vec<Vec<G>> {
    fn gather(&mut self, samples: &[Power<G>], factors: Range<usize>) -> bool {
        self.resize_with(factors.len(), Vec::new);
        self.iter_mut().for_each(Vec::clear);
        let mut valid = true;
        for sample in samples {
            for (column, g) in self.iter_mut().zip(&sample.factors()[factors.clone()]) {
                valid &= g.validate().is_ok();
                column.push(g.clone());
            }
        }
        valid
    }

    fn column(&mut self, k: usize) -> &mut dyn SampleColumn<G> {
        &mut self[k]
    }
}

/// The warnings of samples (in order) whose margin, with its factor, is at
/// most `margin` (the first [`MAX_SPREAD_WARNINGS`]), and their count;
/// `None` for a sample of a group without a cut locus.
///
/// # Example
///
/// ```
/// let margins = [Some((0, 0.1)), None, Some((0, 3.0)), Some((0, 0.2))];
/// let (warnings, count) = lie_stats::spread_warnings(margins.into_iter(), 0.5);
/// assert_eq!((warnings[1].sample, count), (3, 2));
/// ```
pub fn spread_warnings<T: Real>(
    margins: impl Iterator<Item = Option<(usize, T)>>,
    margin: T,
) -> (Vec<SpreadWarning>, usize) {
    let mut warnings = Vec::new();
    let mut count = 0;
    for (sample, closest) in margins.enumerate() {
        let Some((factor, closest)) = closest else {
            continue;
        };
        if closest <= margin {
            count += 1;
            if warnings.len() < MAX_SPREAD_WARNINGS {
                warnings.push(SpreadWarning {
                    sample,
                    factor,
                    margin: closest.as_f64(),
                });
            }
        }
    }
    (warnings, count)
}
