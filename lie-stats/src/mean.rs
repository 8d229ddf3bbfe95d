//! The interior (Karcher) mean: `mu <- mu exp(sum_i w_i log(mu^-1 p_i))`.

use crate::StatsError;
use crate::kernels::{
    FactorColumns, MAX_SPREAD_WARNINGS, PowerKernels, SampleColumn, weighted_log_sum,
};
use crate::newton;
use lie_groups::{
    Factored, FixedLieGroup, LieGroup, LieGroupExt, Metric, Power, Real, TangentVector,
};
use nalgebra::{ComplexField, RealField};
use num_traits::{One, Zero};

/// Where the mean iteration starts.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum MeanStart<G> {
    /// The first sample (the default: it moves with the data, so the mean of
    /// `g p_i` is exactly `g` times the mean of `p_i`).
    #[default]
    FirstSample,
    /// The closed-form approximation `exp(sum_i w_i log p_i)` of the paper
    /// (good for data near the identity; for data far from it, `log p_i` may
    /// wrap and the start land far from the mean).
    ExpOfMeanLog,
    /// A given element.
    Given(G),
}

/// How each iteration of a mean moves its estimate `mu`, from the weighted
/// logs `x_i = log(mu^-1 p_i)` of the samples about it.
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{karcher_mean, MeanOptions, MeanStep};
/// use nalgebra::Vector3;
/// let samples: Vec<SO3> = (0..40).map(|i| SO3::exp(&Vector3::new(1.2 * (i as f64).sin(), 0.8, 0.05 * i as f64))).collect();
/// let fixed = karcher_mean(&samples, None, &MeanOptions::default())?;
/// let newton = karcher_mean(&samples, None, &MeanOptions { step: MeanStep::Newton, ..MeanOptions::default() })?;
/// assert!(newton.iterations < fixed.iterations);
/// approx::assert_relative_eq!(newton.mean.matrix(), fixed.mean.matrix(), epsilon = 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MeanStep {
    /// `mu exp(sum_i w_i x_i)`: the fixed-point iteration, which converges
    /// linearly (docs/math.md, section 14c).
    #[default]
    Fixed,
    /// `mu exp(delta)` with `H delta = sum_i w_i x_i` factor by factor,
    /// `H = sum_i w_i J_l^-1(x_i)`: Newton's method for the mean's equation,
    /// which converges quadratically near the mean (one pass over the
    /// samples computes both sums; see
    /// [`Factored::add_left_jacobian_inverse_blocks`]). A factor takes the
    /// fixed step where its `H` is singular or its Newton step is more than
    /// twice as long as the fixed one. The means whose samples go through a
    /// caller's batch kernels ([`karcher_mean_of_power`] and
    /// [`karcher_mean_of_power_blocks`](crate::karcher_mean_of_power_blocks)
    /// with kernels other than [`ScalarKernels`](crate::ScalarKernels))
    /// refuse it.
    Newton,
}

/// The options of [`karcher_mean`].
///
/// # Example
///
/// ```
/// use lie_groups::SO3;
/// use lie_stats::MeanOptions;
/// let options = MeanOptions::<SO3> { tolerance: 1e-12, ..MeanOptions::default() };
/// assert_eq!(options.max_iterations, 100);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct MeanOptions<G: LieGroupExt + Factored> {
    /// The start of the iteration.
    pub start: MeanStart<G>,
    /// Converged when every factor's update norm (in `metric`) is at most this.
    pub tolerance: G::Scalar,
    /// The most iterations before [`StatsError::NotConverged`].
    pub max_iterations: usize,
    /// The metric of the update norms (the same as the distances').
    pub metric: Metric<G::Scalar>,
    /// Report samples whose relative element from the mean is within this of
    /// the cut locus of `log` (for SO(3): rotated by `pi - margin` or more
    /// from the mean). Default `pi/2`: data within a ball of radius below
    /// `pi/2` about the mean has a unique mean; beyond, it may not.
    pub spread_margin: G::Scalar,
    /// How each iteration steps (default [`MeanStep::Fixed`]).
    pub step: MeanStep,
}

impl<G: LieGroupExt + Factored> Default for MeanOptions<G> {
    fn default() -> Self {
        MeanOptions {
            start: MeanStart::default(),
            tolerance: G::Scalar::constant(1e-10),
            max_iterations: 100,
            metric: Metric::frobenius(),
            spread_margin: G::Scalar::frac_pi_2(),
            step: MeanStep::Fixed,
        }
    }
}

/// A sample that lies far from the mean: its relative element is within the
/// spread margin of the cut locus of `log`.
#[derive(Clone, Debug, PartialEq)]
pub struct SpreadWarning {
    /// The sample.
    pub sample: usize,
    /// The factor (triangle) concerned.
    pub factor: usize,
    /// Its distance to the cut locus (for SO(3), `pi` minus the angle).
    pub margin: f64,
}

/// A converged mean.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanResult<G: LieGroupExt + Factored> {
    /// The mean.
    pub mean: G,
    /// Iterations run.
    pub iterations: usize,
    /// Each factor's last update norm.
    pub factor_updates: Vec<G::Scalar>,
    /// The largest of them, and its factor.
    pub worst_update: (usize, G::Scalar),
    /// The first [`MAX_SPREAD_WARNINGS`] samples far from the mean.
    pub spread_warnings: Vec<SpreadWarning>,
    /// How many samples were far from the mean in some factor (each warning
    /// names the factor closest to the cut locus).
    pub spread_warning_count: usize,
}

/// The weights normalized to sum 1 (uniform when `None`), checked.
pub(crate) fn normalized_weights<G: LieGroupExt + Factored>(
    count: usize,
    weights: Option<&[G::Scalar]>,
) -> Result<Vec<G::Scalar>, StatsError<G>> {
    let Some(weights) = weights else {
        return Ok(vec![
            G::Scalar::one() / G::Scalar::constant(count as f64);
            count
        ]);
    };
    if weights.len() != count {
        return Err(StatsError::WeightCount {
            expected: count,
            found: weights.len(),
        });
    }
    if let Some((index, w)) = weights
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w >= G::Scalar::zero()))
    {
        return Err(StatsError::BadWeight {
            index,
            value: w.as_f64(),
        });
    }
    // Scaled by the largest first, so that huge weights cannot overflow the sum.
    let largest = weights.iter().fold(G::Scalar::zero(), |a, &w| a.max(w));
    if largest <= G::Scalar::zero() {
        return Err(StatsError::ZeroWeights);
    }
    let sum = weights
        .iter()
        .fold(G::Scalar::zero(), |a, &w| a + w / largest);
    Ok(weights.iter().map(|&w| w / largest / sum).collect())
}

/// Checks that samples are valid and of one size (on rayon's pool, for
/// large samples: validating a mesh costs as much as a log of it); an error
/// names the first bad sample.
pub(crate) fn check_samples<G: LieGroupExt + Factored>(samples: &[G]) -> Result<(), StatsError<G>> {
    let first = samples.first().ok_or(StatsError::Empty)?;
    let check = |(index, sample): (usize, &G)| -> Result<(), StatsError<G>> {
        if sample.dim() != first.dim() {
            return Err(StatsError::DimensionMismatch {
                index,
                expected: first.dim(),
                found: sample.dim(),
            });
        }
        sample
            .validate()
            .map_err(|source| StatsError::InvalidSample { index, source })
    };
    #[cfg(feature = "parallel")]
    if first.dim() >= PARALLEL_MIN_DIM {
        use rayon::prelude::*;
        // `find_first` keeps the sequential order's answer: the first bad sample.
        return samples
            .par_iter()
            .enumerate()
            .map(check)
            .find_first(Result::is_err)
            .unwrap_or(Ok(()));
    }
    samples.iter().enumerate().try_for_each(check)
}

/// One block's per-factor results in [`karcher_mean_of_power`].
type BlockResults<G> = Vec<Result<MeanResult<G>, StatsError<G>>>;

/// Factors per block of [`karcher_mean_of_power`]'s gather: 64 columns of
/// 500 G_T samples are 3 MB, each column (48 KB) then iterated on alone.
const FACTOR_BLOCK: usize = 64;

/// Samples of at least this dimension are checked in parallel.
#[cfg(feature = "parallel")]
const PARALLEL_MIN_DIM: usize = 1024;

/// The paper's closed-form approximation of the mean, `exp(sum_i w_i log p_i)`
/// (exact on abelian groups such as G_S and R^n).
///
/// # Errors
/// [`StatsError`] for no samples, invalid samples or bad weights;
/// [`StatsError::InvalidInput`] for a mean beyond the floating-point range.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::GS;
/// let samples = [GS::new(1.0)?, GS::new(4.0)?];
/// assert_relative_eq!(lie_stats::approximate_mean(&samples, None)?.scale(), 2.0, epsilon = 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn approximate_mean<G: LieGroupExt + Factored>(
    samples: &[G],
    weights: Option<&[G::Scalar]>,
) -> Result<G, StatsError<G>> {
    check_samples(samples)?;
    let weights = normalized_weights::<G>(samples.len(), weights)?;
    let identity = samples[0].identity_like();
    checked_mean(G::exp(&weighted_log_sum(&identity, samples, &weights)))
}

/// The mean if it is a valid element; an error saying it left the
/// floating-point range otherwise (samples at the edges of that range).
pub(crate) fn checked_mean<G: LieGroupExt + Factored>(mean: G) -> Result<G, StatsError<G>> {
    match mean.validate() {
        Ok(()) => Ok(mean),
        Err(e) => Err(StatsError::InvalidInput(format!(
            "the mean is beyond the floating-point range: {e}"
        ))),
    }
}

/// The interior (Karcher) mean of weighted samples (Section 3.4 of the paper,
/// after Fletcher et al.): the fixed point of
/// `mu <- mu exp(sum_i w_i log(mu^-1 p_i))`, or with [`MeanStep::Newton`]
/// in `options.step` the same mean by Newton's method (docs/math.md,
/// section 14c).
///
/// On SO(3) and G_S this is the Riemannian Frechet mean of the bi-invariant
/// metric; on G_A (and so on G_T) it is the group's exponential barycenter,
/// the bi-invariant group mean (`sum_i w_i log(mu^-1 p_i) = 0`). On product
/// and power groups the update is factor by factor (exp and log are), and
/// convergence is judged per factor: every factor's (every triangle's) update
/// norm must reach `options.tolerance` on its own, never one tolerance
/// spread over the dimension.
///
/// # Errors
/// [`StatsError::Empty`], [`StatsError::InvalidSample`],
/// [`StatsError::DimensionMismatch`], the weight errors,
/// [`StatsError::InvalidOption`] for a negative or non-finite tolerance, a
/// non-finite spread margin or an invalid given start,
/// [`StatsError::InvalidInput`] when the iteration diverges beyond the
/// floating-point range, and [`StatsError::NotConverged`] with the last
/// estimate.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{karcher_mean, MeanOptions};
/// use nalgebra::Vector3;
///
/// let samples: Vec<SO3> = [0.1, 0.2, 0.6].iter().map(|&t| SO3::exp(&Vector3::new(0.0, 0.0, t))).collect();
/// let result = karcher_mean(&samples, None, &MeanOptions::default())?;
/// assert_relative_eq!(result.mean.log()[2], 0.3, epsilon = 1e-12);
/// assert!(result.worst_update.1 <= 1e-10);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn karcher_mean<G: LieGroupExt + Factored>(
    samples: &[G],
    weights: Option<&[G::Scalar]>,
    options: &MeanOptions<G>,
) -> Result<MeanResult<G>, StatsError<G>> {
    check_samples(samples)?;
    let weights = normalized_weights::<G>(samples.len(), weights)?;
    check_options(options, samples[0].dim())?;
    let start = match &options.start {
        MeanStart::FirstSample => samples[0].clone(),
        MeanStart::ExpOfMeanLog => G::exp(&weighted_log_sum(
            &samples[0].identity_like(),
            samples,
            &weights,
        )),
        MeanStart::Given(start) => start.clone(),
    };
    iterate(&mut &*samples, &weights, options, start)
}

/// The mean iteration from `start` on checked samples, normalized weights
/// and checked options (shared by [`karcher_mean`] and each factor of
/// [`karcher_mean_of_power`], which checks once for all factors).
pub(crate) fn iterate<G: LieGroupExt + Factored, C: SampleColumn<G> + ?Sized>(
    column: &mut C,
    weights: &[G::Scalar],
    options: &MeanOptions<G>,
    start: G,
) -> Result<MeanResult<G>, StatsError<G>> {
    let mut mean = start;
    let ranges = mean.factor_ranges();
    let mut factor_updates = vec![G::Scalar::zero(); ranges.len()];
    for iteration in 1..=options.max_iterations {
        let update = match options.step {
            MeanStep::Fixed => column.weighted_log_sum(&mean, weights),
            MeanStep::Newton => newton_step(column, &mean, weights)?,
        };
        let (next, worst) = step(&mean, &update, &ranges, options, &mut factor_updates)?;
        mean = next;
        if worst.1 <= options.tolerance {
            let mean = checked_mean(mean)?;
            let (spread_warnings, spread_warning_count) =
                column.spread(&mean, options.spread_margin);
            return Ok(MeanResult {
                mean,
                iterations: iteration,
                factor_updates,
                worst_update: worst,
                spread_warnings,
                spread_warning_count,
            });
        }
    }
    Err(not_converged(mean, options, &factor_updates))
}

/// The Newton update about `mean` (see [`MeanStep::Newton`]).
///
/// # Errors
/// [`StatsError::InvalidOption`] for a column that gives no Jacobians.
fn newton_step<G: LieGroupExt + Factored, C: SampleColumn<G> + ?Sized>(
    column: &mut C,
    mean: &G,
    weights: &[G::Scalar],
) -> Result<G::Tangent, StatsError<G>> {
    let mut blocks = vec![G::Scalar::zero(); newton::block_len(&mean.factor_ranges())];
    match column.weighted_log_and_jacobian_sums(mean, weights, &mut blocks) {
        Some(update) => Ok(newton::newton_update(mean, &update, &blocks)),
        None => Err(StatsError::InvalidOption(
            "the Newton step needs the logs' Jacobians, which these batch kernels do not give: use MeanStep::Fixed".to_string(),
        )),
    }
}

/// One iteration of the mean from the estimate `mean` and its weighted log
/// sum `update`: the next estimate `mean exp(update)` and the worst factor's
/// update norm, each factor's (in the options' metric) written into `norms`.
///
/// # Errors
/// [`StatsError::InvalidInput`] when a factor's norm is not finite (the
/// iteration diverged).
#[allow(clippy::type_complexity)]
pub(crate) fn step<G: LieGroupExt + Factored>(
    mean: &G,
    update: &G::Tangent,
    ranges: &[std::ops::Range<usize>],
    options: &MeanOptions<G>,
    norms: &mut [G::Scalar],
) -> Result<(G, (usize, G::Scalar)), StatsError<G>> {
    let coordinates = update.as_slice();
    for (norm, range) in norms.iter_mut().zip(ranges) {
        let squared = range.clone().fold(G::Scalar::zero(), |acc, i| {
            acc + options.metric.weight(mean, i) * coordinates[i] * coordinates[i]
        });
        *norm = squared.sqrt();
    }
    let next = mean.compose(&G::exp(update));
    let worst = worst_of(norms);
    if !worst.1.is_finite() {
        return Err(StatsError::InvalidInput(format!(
            "the mean diverged (factor {} is not finite)",
            worst.0
        )));
    }
    Ok((next, worst))
}

/// The error of an iteration whose budget ran out at `mean`, with the last
/// update norms `norms`.
pub(crate) fn not_converged<G: LieGroupExt + Factored>(
    mean: G,
    options: &MeanOptions<G>,
    norms: &[G::Scalar],
) -> StatsError<G> {
    let (worst_factor, worst_update) = worst_of(norms);
    StatsError::NotConverged {
        estimate: Box::new(mean),
        iterations: options.max_iterations,
        worst_update: worst_update.as_f64(),
        worst_factor,
    }
}

pub(crate) fn worst_of<T: Real>(norms: &[T]) -> (usize, T) {
    norms
        .iter()
        .copied()
        .enumerate()
        .fold((0, T::zero()), |worst, (i, n)| {
            if n > worst.1 || !n.is_finite() {
                (i, n)
            } else {
                worst
            }
        })
}

/// The options' own errors: a tolerance that is negative or not finite, a
/// spread margin that is not finite, a given start of another dimension
/// than the samples' (`dim`) or not a valid element.
pub(crate) fn check_options<G: LieGroupExt + Factored>(
    options: &MeanOptions<G>,
    dim: usize,
) -> Result<(), StatsError<G>> {
    let tolerance = options.tolerance;
    if !(tolerance.is_finite() && tolerance >= G::Scalar::zero()) {
        return Err(StatsError::InvalidOption(format!(
            "tolerance {tolerance} must be finite and >= 0"
        )));
    }
    if !options.spread_margin.is_finite() {
        return Err(StatsError::InvalidOption(format!(
            "spread margin {} must be finite",
            options.spread_margin
        )));
    }
    if let MeanStart::Given(start) = &options.start {
        check_given(start, dim, "start")?;
    }
    Ok(())
}

/// An element the caller gave as an option (a start, a mean): it must be
/// valid and of the samples' dimension `dim`.
pub(crate) fn check_given<G: LieGroupExt + Factored>(
    element: &G,
    dim: usize,
    what: &str,
) -> Result<(), StatsError<G>> {
    if element.dim() != dim {
        return Err(StatsError::InvalidOption(format!(
            "the given {what} differs in dimension from the samples"
        )));
    }
    element
        .validate()
        .map_err(|e| StatsError::InvalidOption(format!("the given {what} is not valid: {e}")))
}

/// The Karcher mean of samples of a power group `G^N` (a mesh group `GT^N_t`),
/// with each factor's iteration run on its own, in parallel: every factor
/// (triangle) iterates only until its own update reaches the tolerance, so the
/// work is the sum of the factors' iteration counts rather than the largest
/// times `N`. The result is the same as [`karcher_mean`]'s to the tolerance.
///
/// Each factor's samples are gathered into the columns of `kernels`:
/// [`ScalarKernels`](crate::ScalarKernels) holds the samples themselves;
/// lie-shapes' mesh kernels gather G_T triangles into struct-of-arrays
/// storage for `lie_groups::batch`'s SIMD kernels (within 1e-15 relative
/// error of the scalar code's).
///
/// # Errors
/// As [`karcher_mean`]; [`StatsError::NotConverged`] names the first factor
/// that did not converge and carries every factor's last estimate;
/// [`StatsError::InvalidOption`] for [`MeanStep::Newton`] with kernels whose
/// columns give no Jacobians (those of lie-shapes' meshes; [`ScalarKernels`](crate::ScalarKernels)'
/// do).
///
/// # Example
///
/// ```
/// use lie_groups::{GT, LieGroup, LieGroupExt, Power};
/// use lie_stats::{karcher_mean, karcher_mean_of_power, MeanOptions, ScalarKernels};
/// let samples: Vec<Power<GT>> = (0..4)
///     .map(|i| Power::exp(&nalgebra::DVector::from_fn(12, |j, _| 0.05 * ((i * 7 + j) % 5) as f64)))
///     .collect();
/// let per_factor = karcher_mean_of_power(&samples, None, &MeanOptions::default(), &ScalarKernels)?.mean;
/// let joint = karcher_mean(&samples, None, &MeanOptions::default())?.mean;
/// assert!(per_factor.distance(&joint) < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn karcher_mean_of_power<G, T, K>(
    samples: &[Power<G>],
    weights: Option<&[T]>,
    options: &MeanOptions<Power<G>>,
    kernels: &K,
) -> Result<MeanResult<Power<G>>, StatsError<Power<G>>>
where
    G: FixedLieGroup<Scalar = T> + LieGroupExt + Factored,
    T: Real,
    K: PowerKernels<G>,
{
    // The samples' elements are validated as they are gathered (one read of
    // them instead of two); any error here or there is the one
    // `check_samples` names, so that it comes first, as in `karcher_mean`.
    let first = samples.first().ok_or(StatsError::Empty)?;
    let checked = |error: StatsError<Power<G>>| match check_samples(samples) {
        Err(sample_error) => sample_error,
        Ok(()) => error,
    };
    if samples.iter().any(|s| s.dim() != first.dim()) {
        return Err(checked(StatsError::InvalidInput(
            "samples differ in dimension".to_string(),
        )));
    }
    let weights = normalized_weights::<Power<G>>(samples.len(), weights).map_err(checked)?;
    check_options(options, first.dim()).map_err(checked)?;
    let factors = first.len();
    // One factor's options, built once (the checks above covered every
    // factor; `iterate` takes the start separately).
    let factor_options = MeanOptions::<G> {
        start: MeanStart::FirstSample,
        tolerance: options.tolerance,
        max_iterations: options.max_iterations,
        metric: options.metric.clone(),
        spread_margin: options.spread_margin,
        step: options.step,
    };
    let one = |column: &mut dyn SampleColumn<G>, t: usize| {
        let start = match &options.start {
            MeanStart::Given(g) => g.factors()[t].clone(),
            MeanStart::ExpOfMeanLog => G::exp(&column.weighted_log_sum(&G::identity(), &weights)),
            MeanStart::FirstSample => samples[0].factors()[t].clone(),
        };
        iterate(column, &weights, &factor_options, start)
    };
    // Factors in blocks, gathered into columns that each thread reuses
    // (the kernels' own: batches for meshes).
    let block = |columns: &mut K::Columns, b: usize| {
        let range = b * FACTOR_BLOCK..((b + 1) * FACTOR_BLOCK).min(factors);
        if !columns.gather(samples, range.clone()) {
            return None;
        }
        let results = range.enumerate().map(|(k, t)| one(columns.column(k), t));
        Some(results.collect::<Vec<_>>())
    };
    let new_columns = || kernels.factor_columns();
    let blocks = factors.div_ceil(FACTOR_BLOCK);
    #[cfg(feature = "parallel")]
    let results: Option<Vec<BlockResults<G>>> = {
        use rayon::prelude::*;
        (0..blocks)
            .into_par_iter()
            .with_min_len(4)
            .map_init(new_columns, block)
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let results: Option<Vec<BlockResults<G>>> = {
        let mut columns = new_columns();
        (0..blocks).map(|b| block(&mut columns, b)).collect()
    };
    let Some(results) = results else {
        return Err(checked(StatsError::InvalidInput(
            "a sample is not a valid element".to_string(),
        )));
    };
    merge_factors(results.into_iter().flatten(), factors)
}

/// The mean of a power from its factors' results, in factor order: the
/// first factor that did not converge (its estimate kept in the power's), or
/// the first other failure, named by its factor.
fn merge_factors<G, T>(
    results: impl Iterator<Item = Result<MeanResult<G>, StatsError<G>>>,
    factors: usize,
) -> Result<MeanResult<Power<G>>, StatsError<Power<G>>>
where
    G: FixedLieGroup<Scalar = T> + LieGroupExt + Factored,
    T: Real,
{
    let mut means = Vec::with_capacity(factors);
    let mut updates = Vec::with_capacity(factors);
    let mut iterations = 0;
    let mut warnings = Vec::new();
    let mut warning_count = 0;
    let mut failure: Option<(usize, usize, f64)> = None;
    for (t, result) in results.enumerate() {
        match result {
            Ok(r) => {
                iterations = iterations.max(r.iterations);
                updates.push(r.worst_update.1);
                warning_count += r.spread_warning_count;
                for w in r.spread_warnings {
                    if warnings.len() < MAX_SPREAD_WARNINGS {
                        warnings.push(SpreadWarning { factor: t, ..w });
                    }
                }
                means.push(r.mean);
            }
            Err(StatsError::NotConverged {
                estimate,
                iterations: its,
                worst_update,
                ..
            }) => {
                failure.get_or_insert((t, its, worst_update));
                updates.push(T::constant(worst_update));
                means.push(*estimate);
            }
            Err(other) => return Err(StatsError::InvalidInput(format!("factor {t}: {other}"))),
        }
    }
    let mean = Power::new(means);
    if let Some((worst_factor, iterations, worst_update)) = failure {
        return Err(StatsError::NotConverged {
            estimate: Box::new(mean),
            iterations,
            worst_update,
            worst_factor,
        });
    }
    let worst = worst_of(&updates);
    Ok(MeanResult {
        mean,
        iterations,
        factor_updates: updates,
        worst_update: worst,
        spread_warnings: warnings,
        spread_warning_count: warning_count,
    })
}
