//! The Karcher mean of samples a caller produces batch by batch: one pass
//! over them per iteration, never all held.

use crate::bytes::{DecodeError, Reader, Writer};
use crate::kernels::{SampleColumn, add_weighted_logs, spread_warnings};
use crate::mean::{
    check_given, check_options, checked_mean, iterate, normalized_weights, not_converged, step,
};
use crate::samples::{Samples, check_batch, check_covered};
use crate::{MeanOptions, MeanResult, MeanStart, MeanStep, SpreadWarning, StatsError};
use crate::{newton, split};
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

impl<G: LieGroupExt + Factored, E: From<StatsError<G>>> Passes<'_, G, E> {
    /// One pass's `sum_i w_i log(base^-1 p_i)`, the logs of a batch taken
    /// in parallel and added in sample order, as `karcher_mean` adds them
    /// (so the same numbers, bit for bit); with `blocks`, their Jacobian
    /// blocks added there too. A failed pass keeps its error and sums zero.
    fn pass_sums(
        &mut self,
        base: &G,
        weights: &[G::Scalar],
        mut blocks: Option<&mut [G::Scalar]>,
    ) -> G::Tangent {
        let mut sum = G::Tangent::zeros(self.dim);
        if self.error.is_some() {
            return sum;
        }
        let base_inverse = base.inverse();
        let result = self.samples.visit(false, self.dim, |first, chunk| {
            let weights = &weights[first..];
            add_weighted_logs(
                sum.as_mut_slice(),
                blocks.as_deref_mut(),
                &base_inverse,
                chunk,
                weights,
            );
            Ok(())
        });
        if let Err(error) = result {
            self.error = Some(error);
            return G::Tangent::zeros(self.dim);
        }
        sum
    }
}

impl<G: LieGroupExt + Factored, E: From<StatsError<G>>> SampleColumn<G> for Passes<'_, G, E> {
    fn weighted_log_sum(&mut self, base: &G, weights: &[G::Scalar]) -> G::Tangent {
        self.pass_sums(base, weights, None)
    }

    fn weighted_log_and_jacobian_sums(
        &mut self,
        base: &G,
        weights: &[G::Scalar],
        blocks: &mut [G::Scalar],
    ) -> Option<G::Tangent> {
        Some(self.pass_sums(base, weights, Some(blocks)))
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

/// One pass's sums of a [`MeanPasses`] over a range of samples: the
/// weighted log sum `sum_i w_i log(mu^-1 p_i)` about the estimate `mu` of
/// the pass, and the ranges of samples summed. The sums of disjoint ranges
/// [`MeanSums::merge`] into the sums of their union (in the order merged:
/// the one-process sum adds sample after sample, so sums merged from
/// several partitions differ from it by rounding only).
///
/// # Example
///
/// See [`MeanPasses`].
#[derive(Clone, Debug, PartialEq)]
pub struct MeanSums {
    /// The sample count and dimension of the mean these sums are of.
    fit: (usize, usize),
    pass: usize,
    covered: Vec<(usize, usize)>,
    /// Why a merge was refused (reported by `end_pass`).
    refused: Option<String>,
    sum: Vec<f64>,
    /// The Newton step's Jacobian blocks (empty for the fixed step).
    blocks: Vec<f64>,
}

/// The tag of [`MeanSums`]' bytes.
const MEAN_TAG: &[u8; 4] = b"LSMN";

impl MeanSums {
    /// How many samples these sums are over.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn samples(&self) -> usize {
        self.covered.iter().map(|c| c.1).sum()
    }

    /// Adds the sums of another, disjoint range of samples of the same
    /// pass. Sums of another pass or mean are not added: the refusal is
    /// kept and reported by [`MeanPasses::end_pass`] (as are samples summed
    /// twice or missed), never a wrong mean.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn merge(&mut self, other: MeanSums) {
        if self.refused.is_none() {
            self.refused = other.refused;
        }
        if (self.fit, self.pass) != (other.fit, other.pass) {
            self.refused.get_or_insert_with(|| {
                format!(
                    "mean sums of pass {} over {:?} (samples, dimension) merged into sums of pass {} over {:?}",
                    other.pass, other.fit, self.pass, self.fit
                )
            });
            return;
        }
        if self.blocks.len() != other.blocks.len() {
            self.refused.get_or_insert_with(|| {
                format!(
                    "mean sums with {} Jacobian block entries merged into sums with {}",
                    other.blocks.len(),
                    self.blocks.len()
                )
            });
            return;
        }
        self.covered.extend(other.covered);
        for (s, o) in self.sum.iter_mut().zip(&other.sum) {
            *s += o;
        }
        for (s, o) in self.blocks.iter_mut().zip(&other.blocks) {
            *s += o;
        }
    }

    /// The sums as bytes (tagged, versioned, little-endian), read back bit
    /// for bit by [`MeanSums::from_bytes`].
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new(MEAN_TAG);
        w.usize(self.fit.0);
        w.usize(self.fit.1);
        w.usize(self.pass);
        w.ranges(&self.covered);
        w.optional_text(self.refused.as_deref());
        w.f64s(&self.sum);
        w.usize(self.blocks.len());
        w.f64s(&self.blocks);
        w.0
    }

    /// The sums of [`MeanSums::to_bytes`], checked (ranges within the
    /// sample count, a sum of the dimension's length, finite).
    ///
    /// # Errors
    /// [`DecodeError`] naming the field for bytes that are truncated, of
    /// another record or version, inconsistent, non-finite, or longer than
    /// the record: never a panic.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(bytes, MEAN_TAG, "mean sums")?;
        let count = r.usize("sample count")?;
        let dim = r.usize("dimension")?;
        let pass = r.usize("pass")?;
        let covered = r.ranges(count)?;
        let refused = r.optional_text("refusal")?;
        let sum = r.f64s(dim, "sum")?;
        let block_count = r.usize("Jacobian block count")?;
        let blocks = r.f64s(block_count, "Jacobian blocks")?;
        r.end()?;
        Ok(MeanSums {
            fit: (count, dim),
            pass,
            covered,
            refused,
            sum,
            blocks,
        })
    }
}

/// The Karcher mean of [`karcher_mean_batches`] pass by pass, for a caller
/// that sums each pass over partitions of the samples apart (in other
/// processes, say) and merges the partial sums: [`MeanPasses::sums`] and
/// [`MeanPasses::add`] make a partition's [`MeanSums`] about the estimate of
/// the pass under way ([`MeanPasses::estimate`]), [`MeanSums::merge`] adds
/// them, and [`MeanPasses::end_pass`] takes the merged sums and updates the
/// estimate by the iteration of `karcher_mean` (the same stopping rule, per
/// factor). A process that sums a partition builds the mean at the pass
/// with [`MeanPasses::at_pass`] from the estimate and pass index. With the
/// sums of one partition the result is `karcher_mean_batches`' bit for bit;
/// merged from several, it differs by the rounding of the merge (the
/// one-process sum adds sample after sample). The spread warnings of
/// `karcher_mean_batches` (one more pass) are not computed.
///
/// Samples are of a group whose scalars are `f64` (the sums' bytes are).
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{karcher_mean_batches, MeanOptions, MeanPasses, MeanSums, StatsError};
/// use nalgebra::Vector3;
///
/// let sample = |i: usize| SO3::exp(&Vector3::new(0.01 * i as f64, 0.3, -0.002 * (i * i) as f64));
/// let samples: Vec<SO3> = (0..150).map(sample).collect();
/// let options = MeanOptions::default();
/// let mut mean = MeanPasses::new(150, None, &options, &samples[0])?;
/// while !mean.is_converged() {
///     // Two partitions, each summed by a "worker" at the pass's estimate.
///     let mut merged = mean.sums();
///     for (first, part) in [(0, &samples[..60]), (60, &samples[60..])] {
///         let worker = MeanPasses::at_pass(150, None, &options, mean.pass(), mean.estimate().clone())?;
///         let mut sums = worker.sums();
///         worker.add(&mut sums, first, part)?;
///         merged.merge(MeanSums::from_bytes(&sums.to_bytes())?);
///     }
///     assert_eq!(merged.samples(), 150);
///     mean.end_pass(merged)?;
/// }
/// let whole = karcher_mean_batches(150, None, &options, |range| {
///     Ok::<_, StatsError<SO3>>(samples[range].to_vec())
/// })?;
/// assert_eq!(mean.iterations(), whole.iterations);
/// let gap = (mean.estimate().matrix() - whole.mean.matrix()).norm();
/// assert!(gap <= 1e-14, "{gap}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct MeanPasses<G: LieGroupExt<Scalar = f64> + Factored> {
    count: usize,
    weights: Vec<f64>,
    options: MeanOptions<G>,
    estimate: G,
    pass: usize,
    /// The first pass is the start's (`exp` of the weighted log sum about
    /// the identity, [`MeanStart::ExpOfMeanLog`]), not an iteration's.
    start_pass: bool,
    iterations: usize,
    converged: bool,
    norms: Vec<f64>,
}

impl<G: LieGroupExt<Scalar = f64> + Factored> MeanPasses<G> {
    /// The mean of `count` samples (weights as in `karcher_mean`, `None`
    /// for equal ones), before its first pass; `first` is sample 0 (the
    /// dimension, and the default start).
    ///
    /// # Errors
    /// [`StatsError::Empty`] for no samples; `first` invalid, the weight
    /// and option errors of `karcher_mean`; [`StatsError::NotConverged`]
    /// for a budget of no iterations.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn new(
        count: usize,
        weights: Option<&[f64]>,
        options: &MeanOptions<G>,
        first: &G,
    ) -> Result<Self, StatsError<G>> {
        if count == 0 {
            return Err(StatsError::Empty);
        }
        check_batch(std::slice::from_ref(first), 0..1, first.dim())?;
        let (estimate, start_pass) = match &options.start {
            MeanStart::FirstSample => (first.clone(), false),
            MeanStart::ExpOfMeanLog => (first.identity_like(), true),
            MeanStart::Given(start) => (start.clone(), false),
        };
        Self::at_pass(count, weights, options, 0, estimate).map(|mut mean| {
            mean.start_pass = start_pass;
            mean
        })
    }

    /// The mean at pass `pass` (0 is the first) about the estimate
    /// `estimate` of another process's [`MeanPasses`] ([`MeanPasses::pass`]
    /// and [`MeanPasses::estimate`]), for summing a partition of the
    /// samples: its sums are those the other would make, bit for bit.
    ///
    /// # Errors
    /// As [`MeanPasses::new`]; [`StatsError::InvalidOption`] for an
    /// estimate that is not valid; [`StatsError::InvalidInput`] for a pass
    /// beyond the iteration budget.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn at_pass(
        count: usize,
        weights: Option<&[f64]>,
        options: &MeanOptions<G>,
        pass: usize,
        estimate: G,
    ) -> Result<Self, StatsError<G>> {
        if count == 0 {
            return Err(StatsError::Empty);
        }
        let dim = estimate.dim();
        check_given(&estimate, dim, "estimate")?;
        let weights = normalized_weights::<G>(count, weights)?;
        check_options(options, dim)?;
        let start_pass = usize::from(matches!(options.start, MeanStart::ExpOfMeanLog));
        if pass >= options.max_iterations + start_pass {
            return Err(if options.max_iterations == 0 {
                not_converged(estimate, options, &[])
            } else {
                StatsError::InvalidInput(format!(
                    "pass {pass} of a mean of at most {} passes",
                    options.max_iterations + start_pass
                ))
            });
        }
        Ok(MeanPasses {
            norms: vec![0.0; estimate.factor_ranges().len()],
            count,
            weights,
            options: options.clone(),
            estimate,
            pass,
            start_pass: false,
            iterations: pass.saturating_sub(start_pass),
            converged: false,
        })
    }

    /// The pass under way (0 is the first).
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn pass(&self) -> usize {
        self.pass
    }

    /// The estimate the pass under way sums logs about (once converged,
    /// the mean).
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn estimate(&self) -> &G {
        &self.estimate
    }

    /// The iterations run (the start's pass not counted).
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Whether the last pass met the tolerance: [`MeanPasses::estimate`]
    /// is the mean.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn is_converged(&self) -> bool {
        self.converged
    }

    /// The sums of no samples, for the pass under way.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn sums(&self) -> MeanSums {
        MeanSums {
            fit: (self.count, self.estimate.dim()),
            pass: self.pass,
            covered: Vec::new(),
            refused: None,
            sum: vec![0.0; self.estimate.dim()],
            blocks: vec![0.0; self.block_count()],
        }
    }

    /// Whether the pass under way sums Jacobian blocks: a Newton step's
    /// pass, not the start's (which every process tells from the options
    /// and the pass index alone).
    fn takes_newton_step(&self) -> bool {
        let start = self.pass == 0 && matches!(self.options.start, MeanStart::ExpOfMeanLog);
        self.options.step == MeanStep::Newton && !start
    }

    /// The Jacobian block entries of the pass under way's sums (none for
    /// a fixed step's).
    fn block_count(&self) -> usize {
        match self.takes_newton_step() {
            true => newton::block_len(&self.estimate.factor_ranges()),
            false => 0,
        }
    }

    /// Adds the weighted logs of the samples `first..first + samples.len()`
    /// about the estimate to `sums`, in sample order (the logs taken in
    /// parallel).
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when the range is beyond the count or
    /// the sums are of another pass or mean; [`StatsError::InvalidSample`]
    /// and [`StatsError::DimensionMismatch`] naming the sample by its index
    /// in the whole.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn add(
        &self,
        sums: &mut MeanSums,
        first: usize,
        samples: &[G],
    ) -> Result<(), StatsError<G>> {
        let end = first.saturating_add(samples.len());
        if end > self.count || sums.pass != self.pass || sums.fit != self.sums().fit {
            return Err(StatsError::InvalidInput(format!(
                "samples {first}..{end} of {} (pass {} of mean sums of pass {})",
                self.count, self.pass, sums.pass
            )));
        }
        if samples.is_empty() {
            return Ok(());
        }
        check_batch(samples, first..end, self.estimate.dim())?;
        let inverse = self.estimate.inverse();
        let blocks = (!sums.blocks.is_empty()).then_some(&mut sums.blocks[..]);
        add_weighted_logs(
            &mut sums.sum,
            blocks,
            &inverse,
            samples,
            &self.weights[first..],
        );
        sums.covered.push((first, samples.len()));
        Ok(())
    }

    /// Ends the pass with its merged sums: the estimate updated (the
    /// start's pass gives the start). Returns whether the mean converged.
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when the sums are not over every sample
    /// once, are of another pass or mean, the mean has converged already, or
    /// the iteration diverged; [`StatsError::NotConverged`] (the last
    /// estimate and the worst factor's update) when this pass was the
    /// budget's last and the tolerance is not met: never a silent result.
    ///
    /// # Example
    ///
    /// See [`MeanPasses`].
    pub fn end_pass(&mut self, sums: MeanSums) -> Result<bool, StatsError<G>> {
        let invalid = |m: String| Err(StatsError::InvalidInput(m));
        if self.converged {
            return invalid("the mean has converged: no more passes".to_string());
        }
        if let Some(refused) = sums.refused {
            return invalid(refused);
        }
        if (sums.fit, sums.pass) != (self.sums().fit, self.pass) {
            return invalid(format!(
                "mean sums of pass {} over {:?} for pass {} over {:?} (samples, dimension)",
                sums.pass,
                sums.fit,
                self.pass,
                self.sums().fit
            ));
        }
        if let Err(next) = check_covered(&sums.covered, self.count) {
            return invalid(format!(
                "the mean sums of pass {} miss or repeat samples from index {next}",
                self.pass + 1
            ));
        }
        if sums.blocks.len() != self.block_count() {
            return invalid(format!(
                "mean sums of pass {} with {} Jacobian block entries, not {}",
                self.pass + 1,
                sums.blocks.len(),
                self.block_count()
            ));
        }
        let mut update = G::Tangent::from_slice(&sums.sum);
        if self.takes_newton_step() {
            update = newton::newton_update(&self.estimate, &update, &sums.blocks);
        }
        self.pass += 1;
        if std::mem::take(&mut self.start_pass) {
            self.estimate = G::exp(&update);
            return Ok(false);
        }
        let (next, worst) = step(
            &self.estimate,
            &update,
            &self.estimate.factor_ranges(),
            &self.options,
            &mut self.norms,
        )?;
        self.iterations += 1;
        if worst.1 <= self.options.tolerance {
            self.estimate = checked_mean(next)?;
            self.converged = true;
            return Ok(true);
        }
        self.estimate = next;
        if self.iterations >= self.options.max_iterations {
            return Err(not_converged(
                self.estimate.clone(),
                &self.options,
                &self.norms,
            ));
        }
        Ok(false)
    }
}
