//! Principal geodesic analysis, linearized: PCA of the samples' tangents at
//! the mean, in the metric's inner product.

use crate::kernels::{Kernels, RelativeLogs, ScalarKernels};
use crate::mean::{check_given, check_samples};
use crate::samples::{Samples, check_batch};
use crate::sketch::{RangeFinder, SketchOptions, Sketched};
use crate::split;
use crate::tangents::{StreamedCovariance, TangentBlocks, TangentStorage};
use crate::whiten::{Whitener, add_squares, whitening_scale};
use crate::{MeanOptions, StatsError, karcher_mean};
use faer::{Mat, MatRef};
use lie_groups::{Factored, LieGroupExt, Metric, Real, TangentVector};
use nalgebra::ComplexField;
use num_traits::Zero;
use std::sync::OnceLock;

mod blocked;

/// How many principal directions to keep.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ComponentCount {
    /// All with nonzero variance.
    #[default]
    All,
    /// Exactly this many.
    Count(usize),
    /// The fewest whose variances sum to at least this fraction (in `(0, 1]`)
    /// of the total.
    VarianceFraction(f64),
}

/// The options of [`Pga::fit`]: what to keep, about which mean, by which
/// route, and whether the samples' coefficients come back too.
///
/// # Example
///
/// ```
/// use lie_stats::{ComponentCount, PgaOptions, PgaRoute};
/// let options = PgaOptions::<lie_groups::GT> { components: ComponentCount::Count(10), ..PgaOptions::default() };
/// assert!(options.mean.is_none());
/// assert_eq!((options.route, options.coefficients), (PgaRoute::Exact, false));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PgaOptions<G: LieGroupExt + Factored, K = ScalarKernels> {
    /// How many directions to keep.
    pub components: ComponentCount,
    /// The inner product (the same as the distances'; default Frobenius).
    pub metric: Metric<G::Scalar>,
    /// The mean to analyse about; `None`: the Karcher mean of the samples.
    pub mean: Option<G>,
    /// The options of that Karcher mean.
    pub mean_options: MeanOptions<G>,
    /// The precision of the tangent data held during the fit.
    pub storage: TangentStorage,
    /// The kernels of the samples' relative logs and of synthesis, kept by
    /// the fitted analysis ([`ScalarKernels`] by default).
    pub kernels: K,
    /// How the fit reaches the decomposition ([`PgaRoute::Exact`] by default).
    pub route: PgaRoute,
    /// Whether [`Fit::coefficients`] holds every sample's coefficients
    /// (false by default: the analysis alone).
    pub coefficients: bool,
}

/// How [`Pga::fit`] reaches its decomposition. Every route takes any
/// [`Samples`]; the blocked and sketched ones need the mean given
/// (`options.mean`) for produced samples, as the exact one does.
///
/// # Example
///
/// ```
/// use lie_stats::{PgaRoute, SketchOptions};
/// assert_eq!(PgaRoute::default(), PgaRoute::Exact);
/// assert_ne!(PgaRoute::Sketched(SketchOptions::default()), PgaRoute::Blocked { columns: 64 });
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PgaRoute {
    /// The exact fit: by the dual (Gram-matrix, `n x n`) decomposition with
    /// every tangent stored when the dimension exceeds the sample count, by
    /// the primal (`d x d`) covariance streamed over the samples otherwise.
    #[default]
    Exact,
    /// The exact fit holding at most `columns` samples' tangents at a time:
    /// the Gram matrix a block of columns per pass, then the directions in
    /// one more pass (`pga/blocked.rs`; where the dimension is at most the
    /// sample count, the exact route, which holds no tangents). Equal to
    /// the exact route to rounding (the same dot products summed in another
    /// order); `options.storage` plays no part (the block is held in f64).
    Blocked {
        /// Samples whose tangents are held at a time (at least 1).
        columns: usize,
    },
    /// The randomized range finder with a fixed sketch, in memory that does
    /// not grow with the sample count times the dimension (Halko, Martinsson
    /// & Tropp 2011, Algorithms 4.3 and 4.4; `docs/math.md` section 14a):
    /// see [`RangeFinder`], which runs it pass by pass. `options.components`
    /// must be a [`ComponentCount::Count`]; `options.storage` plays no part.
    Sketched(SketchOptions),
}

/// A fitted analysis and, when [`PgaOptions::coefficients`] asked for them,
/// every sample's coefficients (as [`Pga::project`] gives them, up to
/// rounding).
#[derive(Clone, Debug, PartialEq)]
pub struct Fit<G: LieGroupExt + Factored, K: Kernels<G> = ScalarKernels> {
    /// The analysis.
    pub pga: Pga<G, K>,
    /// Sample `i`'s coefficients at `i`, when asked for.
    pub coefficients: Option<Vec<Vec<G::Scalar>>>,
}

impl<G: LieGroupExt + Factored> Default for PgaOptions<G> {
    fn default() -> Self {
        PgaOptions {
            components: ComponentCount::All,
            metric: Metric::frobenius(),
            mean: None,
            mean_options: MeanOptions::default(),
            storage: TangentStorage::default(),
            kernels: ScalarKernels,
            route: PgaRoute::Exact,
            coefficients: false,
        }
    }
}

impl<G: LieGroupExt + Factored, K> PgaOptions<G, K> {
    /// The same options with other kernels.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_stats::{PgaOptions, ScalarKernels};
    /// let options = PgaOptions::<lie_groups::SO3>::default().with_kernels(ScalarKernels);
    /// assert_eq!(options.kernels, ScalarKernels);
    /// ```
    pub fn with_kernels<L>(self, kernels: L) -> PgaOptions<G, L> {
        PgaOptions {
            components: self.components,
            metric: self.metric,
            mean: self.mean,
            mean_options: self.mean_options,
            storage: self.storage,
            kernels,
            route: self.route,
            coefficients: self.coefficients,
        }
    }
}

/// A fitted principal geodesic analysis: the mean `mu`, orthonormal (in the
/// metric) tangent directions `V_k` at `mu` with their variances, and the maps
/// between samples and coefficients. Synthesis is `mu exp(sum_k a_k V_k)`
/// (not `exp(log mu + sum_k a_k V_k)`, which differs on non-abelian groups).
///
/// The variance is the population one, `(1/n) sum_i <x_i, V_k>^2` with
/// `x_i = log(mu^-1 p_i)`, so that the eigenvalues sum to the total variance
/// `(1/n) sum_i d(mu, p_i)^2`. On [`lie_groups::Rn`] this is PCA.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SO3};
/// use lie_stats::{Pga, PgaOptions};
/// use nalgebra::Vector3;
///
/// let samples: Vec<SO3> = [-0.2, -0.1, 0.1, 0.2]
///     .iter()
///     .map(|&t| SO3::exp(&Vector3::new(t, 0.5 * t, 0.0)))
///     .collect();
/// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
/// assert_eq!(pga.eigenvalues().len(), 1); // one direction carries all variance
/// let a = pga.project(&samples[3])?;
/// assert_relative_eq!(pga.synthesize(&a)?.matrix(), samples[3].matrix(), epsilon = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Pga<G: LieGroupExt + Factored, K: Kernels<G> = ScalarKernels> {
    mean: G,
    metric: Metric<G::Scalar>,
    components: Vec<G::Tangent>,
    eigenvalues: Vec<G::Scalar>,
    total_variance: G::Scalar,
    kernels: K,
    batch: BatchCache<G, K>,
}

/// What [`Pga::batch`] builds on first use and keeps: the directions as one
/// matrix, the metric's weights and the logs at the mean (its inverse). A clone starts
/// without it and equality ignores it: it is derived from the other fields.
struct BatchCache<G: LieGroupExt + Factored, K: Kernels<G>>(
    OnceLock<BatchMatrices<K::RelativeLogs>>,
);

struct BatchMatrices<L> {
    /// Column `c` is direction `c`, in `f64`.
    directions: Mat<f64>,
    /// The metric's weight of each coordinate at the mean.
    weights: Vec<f64>,
    logs: L,
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> Default for BatchCache<G, K> {
    fn default() -> Self {
        BatchCache(OnceLock::new())
    }
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> Clone for BatchCache<G, K> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> PartialEq for BatchCache<G, K> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> std::fmt::Debug for BatchCache<G, K> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "built"
        } else {
            "not built"
        })
    }
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> Pga<G, K> {
    /// Fits the analysis by `options.route`: the mean (`options.mean`, or
    /// the Karcher mean of held samples), the tangents `log(mu^-1 p_i)`,
    /// and the eigen-decomposition of their covariance in the metric.
    /// Deterministic: each direction's largest-magnitude (metric-scaled)
    /// coordinate is positive. For meshes (`Power<GT>`) the logs run through
    /// `lie_groups::batch`'s SIMD kernels where the processor has them
    /// (within 1e-15 relative error of the scalar code).
    ///
    /// The samples say how they are held ([`Samples`]): borrowed (`&[G]`),
    /// owned (`Vec<G>`, each dropped as soon as its tangent is stored, so
    /// that the samples and their tangent data are not held together), or
    /// produced a batch at a time and never held together (the mean must
    /// then be given; on the exact route's primal case and for the
    /// coefficients they are asked for again).
    ///
    /// The routes ([`PgaRoute`]): [`PgaRoute::Exact`], by the dual
    /// (Gram-matrix, `n x n`) route when the dimension exceeds the sample
    /// count and the primal (`d x d`) one otherwise; [`PgaRoute::Blocked`],
    /// the same decomposition a block of tangents at a time;
    /// [`PgaRoute::Sketched`], the randomized range finder, which reads the
    /// samples `power_iterations + 2` times and holds two `d x l` matrices
    /// (`l = k + oversampling`): each variance at most the exact one and
    /// within `2 sqrt(lambda_j) |(I - Q Q^T) X|` of it, the total variance
    /// exact.
    ///
    /// With `options.coefficients`, every sample's coefficients come back
    /// too, as [`Pga::project`] would give them up to rounding: on the dual
    /// and blocked routes from the decomposition itself, `sqrt(n) (G a_k)_i
    /// / sqrt(lambda_k)` (no second pass; `docs/math.md` section 14), on the
    /// sketched one as `sqrt(n) B^T U`, on the primal one by projecting the
    /// samples after the fit.
    ///
    /// # Errors
    /// [`StatsError::TooFewSamples`] below two samples, the sample and mean
    /// errors of [`karcher_mean`], [`StatsError::TooManyComponents`] when
    /// more directions are requested than have nonzero variance (or than
    /// the sketch finds), [`StatsError::InvalidOption`] for a variance
    /// fraction outside `(0, 1]`, produced samples without `options.mean`,
    /// [`PgaRoute::Blocked`] with 0 columns or [`PgaRoute::Sketched`]
    /// without a count of at least one component; for produced samples,
    /// `produce`'s own error, passed on, and a batch of the wrong length or
    /// a sample that is invalid or of another dimension than the mean,
    /// named by its index; [`StatsError::InvalidInput`] for a sample whose
    /// squared tangent overflows. Errors of the statistics are converted
    /// into `E`.
    ///
    /// # Panics
    /// Never on valid input; a `produce` that panics unwinds through it.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, Rn};
    /// use lie_stats::{Pga, PgaOptions, PgaRoute, Samples, StatsError};
    /// use nalgebra::DVector;
    ///
    /// let sample = |i: usize| Rn::new(DVector::from_fn(200, |j, _| ((i * 7 + j * 3) % 5) as f64 + (i * j) as f64 * 1e-3));
    /// let samples: Vec<Rn> = (0..100).map(sample).collect();
    /// // Borrowed samples, the analysis alone.
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// // Produced samples about that mean, 30 tangents at a time, with
    /// // every sample's coefficients.
    /// let options = PgaOptions {
    ///     mean: Some(pga.mean().clone()),
    ///     route: PgaRoute::Blocked { columns: 30 },
    ///     coefficients: true,
    ///     ..PgaOptions::default()
    /// };
    /// let mut produce = |range: std::ops::Range<usize>| Ok::<_, StatsError<Rn>>(range.map(sample).collect());
    /// let fit = Pga::fit(Samples::Batches { count: 100, produce: &mut produce }, &options)?;
    /// assert_relative_eq!(fit.pga.eigenvalues()[0], pga.eigenvalues()[0], max_relative = 1e-12);
    /// let coefficients = fit.coefficients.expect("asked for");
    /// assert_relative_eq!(coefficients[17][0], pga.project(&samples[17])?[0], epsilon = 1e-10);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit<'a, E>(
        samples: impl Into<Samples<'a, G, E>>,
        options: &PgaOptions<G, K>,
    ) -> Result<Fit<G, K>, E>
    where
        G: 'a,
        E: From<StatsError<G>> + 'a,
    {
        let samples = samples.into();
        let project = options.coefficients;
        let (pga, coefficients) = match options.route {
            PgaRoute::Exact => Self::fit_samples(samples, options, project)?,
            PgaRoute::Blocked { columns } => {
                let (pga, c) = Self::fit_blocked(samples, options, columns, project)?;
                (pga, c.filter(|_| project))
            }
            PgaRoute::Sketched(sketch) => {
                let (pga, c) = Self::fit_sketched(samples, options, &sketch)?;
                (pga, Some(c).filter(|_| project))
            }
        };
        Ok(Fit { pga, coefficients })
    }

    /// The sketched route of [`Pga::fit`]: the range finder's passes over
    /// the samples, then its decomposition and every sample's coefficients.
    #[allow(clippy::type_complexity)]
    fn fit_sketched<E: From<StatsError<G>>>(
        mut samples: Samples<'_, G, E>,
        options: &PgaOptions<G, K>,
        sketch: &SketchOptions,
    ) -> Result<(Self, Vec<Vec<G::Scalar>>), E> {
        let mut finder = RangeFinder::new(samples.count(), options, sketch)?;
        let d = finder_dim(options);
        // Produced batches are checked as they come; held samples here.
        if let Some(all) = samples.held() {
            check_batch(all, 0..all.len(), d)?;
        }
        loop {
            let mut sums = finder.sums();
            samples.visit(false, d, |first, chunk| {
                finder.add_checked(&mut sums, first, chunk)?;
                Ok(())
            })?;
            if finder.is_final_pass() {
                return Ok(finder.finish(sums)?);
            }
            finder.end_pass(sums)?;
        }
    }

    /// The analysis of a sketched fit's decomposition `found` (whitened by
    /// `scale`), and every sample's coefficients.
    #[allow(clippy::type_complexity)]
    pub(crate) fn from_sketched(
        options: &PgaOptions<G, K>,
        mean: G,
        scale: &[f64],
        found: Sketched,
    ) -> Result<(Self, Vec<Vec<G::Scalar>>), StatsError<G>> {
        let (d, count) = (mean.dim(), found.coefficients.nrows());
        let keep =
            kept_directions::<G>(&found.values, found.total, count.max(d), options.components)?;
        let coefficients = (0..count)
            .map(|i| {
                (0..keep)
                    .map(|c| G::Scalar::constant(found.coefficients[(i, c)]))
                    .collect()
            })
            .collect();
        let pga = Pga {
            mean,
            metric: options.metric.clone(),
            components: unwhitened::<G>(std::slice::from_ref(&found.directions), keep, scale),
            eigenvalues: scalars(&found.values[..keep]),
            total_variance: G::Scalar::constant(found.total),
            kernels: options.kernels.clone(),
            batch: BatchCache::default(),
        };
        Ok((pga, coefficients))
    }

    /// The fit of [`Pga::fit`] and, when `project`, the samples' coefficients.
    #[allow(clippy::type_complexity)]
    fn fit_samples<E: From<StatsError<G>>>(
        mut samples: Samples<'_, G, E>,
        options: &PgaOptions<G, K>,
        project: bool,
    ) -> Result<(Self, Option<Vec<Vec<G::Scalar>>>), E> {
        let n = samples.count();
        let mean = Self::checked_mean(&samples, options)?;
        let d = mean.dim();
        let scale = whitening_scale(&options.metric, &mean);
        // Columns: metric-whitened tangents over sqrt(n), so that X X^T is
        // the covariance.
        let relative_logs = options.kernels.relative_logs(&mean);
        let root_n = (n as f64).sqrt();
        let whitener = Whitener {
            logs: &relative_logs,
            scale: &scale,
            count: n,
        };
        // The running sum in sample order, so that the first sample to
        // overflow it is named whatever ran in parallel.
        let mut total = 0.0;
        // The dual route needs the data twice (the Gram matrix, then the
        // directions `X a_k`): it stores it, dropping owned samples as it
        // goes. The primal one streams it.
        let (decomposition, tangents, gram) = if d > n {
            let mut tangents = TangentBlocks::reserved(d, n, options.storage);
            // A few samples' columns made at once, in parallel (one at a
            // time, this loop held the fits to one thread for half their
            // time), then stored in order.
            let mut columns: Vec<Vec<f64>> = Vec::new();
            samples.visit(true, d, |first, chunk| {
                for (start, count) in split::pieces(chunk.len(), WHITENED_AT_ONCE) {
                    let part = &chunk[start..start + count];
                    columns.resize_with(count.max(columns.len()), || vec![0.0; d]);
                    let jobs: Vec<(&G, &mut Vec<f64>)> = part.iter().zip(&mut columns).collect();
                    let squares = split::map(jobs, |(sample, column)| whitener.column(sample, column));
                    for (k, (squares, column)) in squares.into_iter().zip(&columns).enumerate() {
                        let i = first + start + k;
                        add_squares(&mut total, i, &[squares])?;
                        tangents.push_column(column).map_err(|j| {
                            StatsError::InvalidInput(format!(
                                "sample {i}: tangent coordinate {j} is beyond the f32 range of the tangent storage"
                            ))
                        })?;
                    }
                }
                Ok(())
            })?;
            let gram = tangents.gram();
            let kept = project.then(|| gram.clone());
            (Decomposition::new::<G>(gram, true)?, Some(tangents), kept)
        } else {
            let mut covariance = StreamedCovariance::new(d, n);
            samples.visit(false, d, |first, chunk| {
                for (k, sample) in chunk.iter().enumerate() {
                    let squares = whitener.column(sample, covariance.next_column());
                    add_squares(&mut total, first + k, &[squares])?;
                }
                Ok(())
            })?;
            (
                Decomposition::new::<G>(covariance.finish(), false)?,
                None,
                None,
            )
        };
        let values = &decomposition.values;
        let keep = kept_directions::<G>(values, total, n.max(d), options.components)?;
        let (directions, factors) = decomposition.directions(tangents, keep);
        let pga = Pga {
            mean,
            metric: options.metric.clone(),
            components: unwhitened::<G>(&directions, keep, &scale),
            eigenvalues: scalars(&values[..keep]),
            total_variance: G::Scalar::constant(total),
            kernels: options.kernels.clone(),
            batch: BatchCache::default(),
        };
        let coefficients = match gram {
            Some(gram) => Some(decomposition.sample_coefficients(&gram, &factors, root_n)),
            None if project => Some(pga.project_samples(&mut samples)?),
            None => None,
        };
        Ok((pga, coefficients))
    }

    /// The coefficients of every sample, by another pass over them.
    fn project_samples<E: From<StatsError<G>>>(
        &self,
        samples: &mut Samples<'_, G, E>,
    ) -> Result<Vec<Vec<G::Scalar>>, E> {
        let batch = self.batch();
        let mut coefficients = Vec::with_capacity(samples.count());
        samples.visit(false, self.mean.dim(), |_, chunk| {
            coefficients.extend(batch.project(chunk)?);
            Ok(())
        })?;
        Ok(coefficients)
    }

    /// The checks of a fit's samples and options, then the mean: the one
    /// given, or the Karcher mean of held samples.
    fn checked_mean<E: From<StatsError<G>>>(
        samples: &Samples<'_, G, E>,
        options: &PgaOptions<G, K>,
    ) -> Result<G, E> {
        let n = samples.count();
        if n < 2 {
            return Err(StatsError::TooFewSamples {
                needed: 2,
                found: n,
            }
            .into());
        }
        if let Some(all) = samples.held() {
            check_samples(all)?;
        }
        if let ComponentCount::VarianceFraction(f) = options.components
            && !(f > 0.0 && f <= 1.0)
        {
            return Err(StatsError::InvalidOption(format!(
                "variance fraction {f} is not in (0, 1]"
            ))
            .into());
        }
        let mean = match (&options.mean, samples.held()) {
            (Some(mean), held) => {
                check_given(mean, held.map_or(mean.dim(), |all| all[0].dim()), "mean")?;
                mean.clone()
            }
            (None, Some(all)) => karcher_mean(all, None, &options.mean_options)?.mean,
            (None, None) => {
                return Err(StatsError::InvalidOption(
                    "a fit of produced samples needs the mean given (options.mean)".to_string(),
                )
                .into());
            }
        };
        Ok(mean)
    }

    /// The same analysis with other kernels.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GS;
    /// use lie_stats::{Pga, PgaOptions, ScalarKernels};
    /// let samples = [GS::new(0.5)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert_eq!(pga.clone().with_kernels(ScalarKernels), pga);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_kernels<L: Kernels<G>>(self, kernels: L) -> Pga<G, L> {
        Pga {
            mean: self.mean,
            metric: self.metric,
            components: self.components,
            eigenvalues: self.eigenvalues,
            total_variance: self.total_variance,
            kernels,
            batch: BatchCache::default(),
        }
    }

    /// The mean `mu`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!((pga.mean().scale() - 1.0).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn mean(&self) -> &G {
        &self.mean
    }

    /// The metric the analysis was fitted in.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 2] = [GS::new(0.5)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert_eq!(pga.metric(), &Metric::frobenius());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn metric(&self) -> &Metric<G::Scalar> {
        &self.metric
    }

    /// The principal directions `V_k` (tangents at `mu`, orthonormal in the metric).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert_eq!(pga.components().len(), 1);
    /// assert!((pga.components()[0][0].abs() - 1.0).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn components(&self) -> &[G::Tangent] {
        &self.components
    }

    /// The variance along each direction, decreasing.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!((pga.eigenvalues()[0] - 2.0 * 2f64.ln().powi(2) / 3.0).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn eigenvalues(&self) -> &[G::Scalar] {
        &self.eigenvalues
    }

    /// The standard deviation along each direction, `sqrt` of its variance.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!((pga.standard_deviations()[0].powi(2) - pga.eigenvalues()[0]).abs() < 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn standard_deviations(&self) -> Vec<G::Scalar> {
        self.eigenvalues.iter().map(|v| v.sqrt()).collect()
    }

    /// The total variance `(1/n) sum_i d(mu, p_i)^2` of the fitted samples.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!((pga.total_variance() - pga.eigenvalues()[0]).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn total_variance(&self) -> G::Scalar {
        self.total_variance
    }

    /// Each direction's share of the total variance.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, Metric};
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples: [GS<f64>; 3] = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!((pga.explained_variance_ratios()[0] - 1.0).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn explained_variance_ratios(&self) -> Vec<G::Scalar> {
        self.eigenvalues
            .iter()
            .map(|&v| v / self.total_variance)
            .collect()
    }

    /// The coefficients `a_k = <log(mu^-1 p), V_k>` of an element.
    ///
    /// # Errors
    /// [`StatsError::InvalidSample`] for an invalid element,
    /// [`StatsError::DimensionMismatch`] for one of another size,
    /// [`StatsError::InvalidInput`] for one so far from the mean that its
    /// coefficients overflow.
    pub fn project(&self, element: &G) -> Result<Vec<G::Scalar>, StatsError<G>> {
        if element.dim() != self.mean.dim() {
            return Err(StatsError::DimensionMismatch {
                index: 0,
                expected: self.mean.dim(),
                found: element.dim(),
            });
        }
        element
            .validate()
            .map_err(|source| StatsError::InvalidSample { index: 0, source })?;
        let x = self.mean.between(element).log();
        let coefficients: Vec<G::Scalar> = self
            .components
            .iter()
            .map(|v| self.metric.inner(&self.mean, &x, v))
            .collect();
        finite_coefficients(coefficients, 0)
    }

    /// The directions as matrices, built on the first call and kept, for
    /// projecting and synthesizing many elements by matrix products (the
    /// same numbers as [`Pga::project`] and [`Pga::synthesize`] of each, far
    /// faster for many elements of a large group: the directions are read
    /// once per block of elements instead of once per element).
    pub fn batch(&self) -> PgaBatch<'_, G, K> {
        let matrices = self.batch.0.get_or_init(|| {
            let (d, k) = (self.mean.dim(), self.components.len());
            BatchMatrices {
                directions: Mat::<f64>::from_fn(d, k, |j, c| {
                    self.components[c].as_slice()[j].as_f64()
                }),
                weights: (0..d)
                    .map(|j| self.metric.weight(&self.mean, j).as_f64())
                    .collect(),
                logs: self.kernels.relative_logs(&self.mean),
            }
        });
        PgaBatch {
            pga: self,
            matrices,
        }
    }

    /// The element `mu exp(sum_k a_k V_k)` for the first `a.len()` directions.
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] for more coefficients than directions, a
    /// non-finite one, or coefficients so large that the element leaves the
    /// floating-point range.
    pub fn synthesize(&self, coefficients: &[G::Scalar]) -> Result<G, StatsError<G>> {
        if coefficients.len() > self.components.len() {
            return Err(StatsError::InvalidInput(format!(
                "{} coefficients for {} directions",
                coefficients.len(),
                self.components.len()
            )));
        }
        if let Some(k) = coefficients.iter().position(|a| !a.is_finite()) {
            return Err(StatsError::InvalidInput(format!(
                "coefficient {k} is not finite"
            )));
        }
        // Accumulated in place: a sum of owned vectors would copy every
        // direction once per coefficient.
        let mut x = G::Tangent::zeros(self.mean.dim());
        let sum = x.as_mut_slice();
        for (&a, v) in coefficients.iter().zip(&self.components) {
            for (s, &c) in sum.iter_mut().zip(v.as_slice()) {
                *s += c * a;
            }
        }
        synthesized(self.kernels.at_mean(&self.mean, &x), 0)
    }

    /// The element rebuilt from its first `k` coefficients.
    ///
    /// # Errors
    /// As [`Pga::project`] and [`Pga::synthesize`].
    pub fn reconstruct(&self, element: &G, k: usize) -> Result<G, StatsError<G>> {
        let coefficients = self.project(element)?;
        self.synthesize(&coefficients[..k.min(coefficients.len())])
    }
}

/// # Construction from stored parts
impl<G: LieGroupExt + Factored> Pga<G> {
    /// An analysis from its parts (e.g. as stored by a saved model), checked,
    /// on the scalar kernels (see [`Pga::with_kernels`]).
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when counts or sizes disagree, a value is
    /// not finite, or a variance is negative.
    pub fn from_parts(
        mean: G,
        metric: Metric<G::Scalar>,
        components: Vec<G::Tangent>,
        eigenvalues: Vec<G::Scalar>,
        total_variance: G::Scalar,
    ) -> Result<Self, StatsError<G>> {
        let invalid = |m: &str| Err(StatsError::InvalidInput(m.to_string()));
        if components.len() != eigenvalues.len() {
            return invalid("one eigenvalue per component is needed");
        }
        if components
            .iter()
            .any(|c| c.dim() != mean.dim() || !c.is_finite())
        {
            return invalid("a component is not a finite tangent of the mean's dimension");
        }
        if eigenvalues
            .iter()
            .chain([&total_variance])
            .any(|v| !(v.is_finite() && *v >= G::Scalar::zero()))
        {
            return invalid("variances must be finite and >= 0");
        }
        mean.validate()
            .map_err(|source| StatsError::InvalidSample { index: 0, source })?;
        Ok(Pga {
            mean,
            metric,
            components,
            eigenvalues,
            total_variance,
            kernels: ScalarKernels,
            batch: BatchCache::default(),
        })
    }
}

/// The coefficients of element `index`, if they are finite.
fn finite_coefficients<G: LieGroupExt + Factored>(
    coefficients: Vec<G::Scalar>,
    index: usize,
) -> Result<Vec<G::Scalar>, StatsError<G>> {
    if coefficients.iter().all(|a| a.is_finite()) {
        Ok(coefficients)
    } else {
        Err(StatsError::InvalidInput(format!(
            "element {index} is so far from the mean that its coefficients overflow"
        )))
    }
}

/// The synthesized element `index`, if it is in the floating-point range
/// (it is `mu exp(x)`: valid by construction otherwise).
fn synthesized<G: LieGroupExt + Factored>(element: G, index: usize) -> Result<G, StatsError<G>> {
    element.validate_computed().map_err(|e| {
        StatsError::InvalidInput(format!(
            "coefficient list {index} leaves the floating-point range: {e}"
        ))
    })?;
    Ok(element)
}

/// The eigen-decomposition of the covariance `X X^T`, by the route that
/// factors the smaller of `X X^T` (primal) and the Gram matrix `X^T X` (dual).
pub(crate) struct Decomposition {
    /// Eigenvalues, decreasing, clamped at 0.
    values: Vec<f64>,
    /// Eigenvectors of the factored matrix, column `k` for `values[k]`.
    vectors: Mat<f64>,
    dual: bool,
}

impl Decomposition {
    /// Of the factored matrix, whose lower half is filled.
    fn new<G: std::fmt::Debug>(matrix: Mat<f64>, dual: bool) -> Result<Self, StatsError<G>> {
        let eigen = matrix
            .self_adjoint_eigen(faer::Side::Lower)
            .map_err(|_| StatsError::Eigendecomposition)?;
        let size = matrix.nrows();
        let (s, u) = (eigen.S().column_vector(), eigen.U());
        // faer sorts increasing: reverse into decreasing order.
        let values = (0..size).rev().map(|k| s[k].max(0.0)).collect();
        let vectors = Mat::from_fn(size, size, |i, k| u[(i, size - 1 - k)]);
        Ok(Decomposition {
            values,
            vectors,
            dual,
        })
    }

    /// The first `count` unit eigenvectors of `X X^T` as columns, in row
    /// blocks, sign-fixed (largest-magnitude entry positive): in the dual
    /// route `u_k = X a_k / sqrt(lambda_k)`, one matrix product for all,
    /// block by block (`tangents`, freed as it goes). With them, the factor
    /// each column was multiplied by (`+-1 / sqrt(lambda_k)` dual, `+-1` primal).
    fn directions(
        &self,
        tangents: Option<TangentBlocks>,
        count: usize,
    ) -> (Vec<Mat<f64>>, Vec<f64>) {
        let leading = self.vectors.as_ref().subcols(0, count);
        let blocks = match tangents {
            Some(tangents) if self.dual => tangents.times(leading),
            _ => vec![leading.to_owned()],
        };
        self.signed(blocks, count)
    }

    /// The directions `blocks` (rows in blocks; column `k` is `X a_k` on
    /// the dual route, `a_k` on the primal one) made unit and sign-fixed, as
    /// [`Decomposition::directions`] returns them, with their factors.
    fn signed(&self, mut blocks: Vec<Mat<f64>>, count: usize) -> (Vec<Mat<f64>>, Vec<f64>) {
        let mut factors = Vec::with_capacity(count);
        for k in 0..count {
            let norm = if self.dual {
                self.values[k].sqrt()
            } else {
                1.0
            };
            let largest =
                blocks
                    .iter()
                    .flat_map(|b| b.col(k).iter().copied())
                    .fold(0.0f64, |best, c| {
                        if c.abs() > best.abs() * (1.0 + 1e-12) {
                            c
                        } else {
                            best
                        }
                    });
            let factor = if largest < 0.0 {
                -1.0 / norm
            } else {
                1.0 / norm
            };
            for block in &mut blocks {
                for c in block.col_as_slice_mut(k) {
                    *c *= factor;
                }
            }
            factors.push(factor);
        }
        (blocks, factors)
    }

    /// On the dual route, sample `i`'s coefficient on direction `k`:
    /// `<t_i, V_k> = sqrt(n) x_i . u_k = sqrt(n) f_k (G a_k)_i`, with `x_i`
    /// the whitened column, `f_k` the direction's factor and `G = X^T X`
    /// (its lower half given). Taken as `G a_k` rather than `lambda_k a_k`
    /// so that it is the projection onto the computed direction even where
    /// a computed eigenvector is not exact (close eigenvalues).
    fn sample_coefficients<S: Real>(
        &self,
        gram: &Mat<f64>,
        factors: &[f64],
        root_n: f64,
    ) -> Vec<Vec<S>> {
        let n = gram.nrows();
        let symmetric = Mat::<f64>::from_fn(
            n,
            n,
            |i, j| {
                if i >= j { gram[(i, j)] } else { gram[(j, i)] }
            },
        );
        let product = &symmetric * self.vectors.as_ref().subcols(0, factors.len());
        (0..n)
            .map(|i| {
                factors
                    .iter()
                    .enumerate()
                    .map(|(k, f)| S::constant(root_n * f * product[(i, k)]))
                    .collect()
            })
            .collect()
    }
}

/// What [`PgaBatch::synthesize`] makes of the elements of coefficient lists.
/// The functions get list indices (`first` the block's first list's) and
/// return the results, which come back in list order.
///
/// # Example
///
/// ```
/// use lie_groups::GS;
/// use lie_stats::{Pga, PgaOptions, StatsError, Synthesis};
/// let samples = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
/// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
/// let lists: Vec<&[f64]> = vec![&[0.5]; 100];
/// let blocks = pga.batch().synthesize(&lists, Synthesis::Blocks(&mut |first, lists, elements: Vec<GS>| {
///     Ok::<_, StatsError<GS>>(vec![(first, lists.len(), elements.len())])
/// }))?;
/// assert_eq!(blocks, [(0, 64, 64), (64, 36, 36)]);
/// let sizes = pga.batch().synthesize(&lists[..2], Synthesis::Tangents(&mut |_, _, tangents| {
///     Ok::<_, StatsError<GS>>(tangents.iter().map(|x| x.len()).collect())
/// }))?;
/// assert_eq!(sizes, [1, 1]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub enum Synthesis<'f, G: LieGroupExt, R, E> {
    /// Each element handed to the function with its list's index as soon as
    /// it is made (in parallel, a block at a time), so that no element has
    /// to be kept; [`Synthesis::elements`] keeps them.
    #[allow(clippy::type_complexity)]
    Each(&'f (dyn Fn(usize, G) -> Result<R, E> + Sync + Send)),
    /// Each block of at most 64 elements (made in parallel) handed over with
    /// the index of its first list and its lists: for work that is itself
    /// batched over a block (a product of the block's coefficients with a
    /// matrix of one's own, say).
    #[allow(clippy::type_complexity)]
    Blocks(&'f mut dyn FnMut(usize, &[&[G::Scalar]], Vec<G>) -> Result<Vec<R>, E>),
    /// Each block's tangents `x = sum_k a_k V_k` before the exponential
    /// (column `i` for list `first + i`, `f64` coordinates; no element is
    /// made, [`PgaBatch::element`] of a column is its element): for callers
    /// that go from the tangent straight to something else (a mesh's
    /// matrices in one pass, say).
    #[allow(clippy::type_complexity)]
    Tangents(&'f mut dyn FnMut(usize, &[&[G::Scalar]], &[&[f64]]) -> Result<Vec<R>, E>),
}

impl<'f, G: LieGroupExt + 'f> Synthesis<'f, G, G, StatsError<G>> {
    /// The elements themselves.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GS;
    /// use lie_stats::{Pga, PgaOptions, Synthesis};
    /// let samples = [GS::new(0.5)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// let lists: [&[f64]; 1] = [&[]];
    /// assert_eq!(pga.batch().synthesize(&lists, Synthesis::elements())?, [pga.mean().clone()]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn elements() -> Self {
        Synthesis::Each(&|_, element| Ok(element))
    }
}

/// A fitted analysis with its directions as matrices: see [`Pga::batch`].
pub struct PgaBatch<'a, G: LieGroupExt + Factored, K: Kernels<G> = ScalarKernels> {
    pga: &'a Pga<G, K>,
    matrices: &'a BatchMatrices<K::RelativeLogs>,
}

/// Elements per matrix product.
const BLOCK: usize = 64;

/// Samples whitened at once by a dual fit: enough to keep every thread busy,
/// few enough that their columns (2 MB each for a body) stay a small part of
/// the fit's memory.
const WHITENED_AT_ONCE: usize = 8;

impl<G: LieGroupExt + Factored, K: Kernels<G>> PgaBatch<'_, G, K> {
    /// The coefficients of each element.
    ///
    /// # Errors
    /// As [`Pga::project`], naming the element's index.
    pub fn project(&self, elements: &[G]) -> Result<Vec<Vec<G::Scalar>>, StatsError<G>> {
        let BatchMatrices {
            directions,
            weights,
            logs,
        } = self.matrices;
        let (d, k) = (directions.nrows(), directions.ncols());
        let mut out = Vec::with_capacity(elements.len());
        // Column i (`d` consecutive numbers) is the weighted tangent of element
        // i, one buffer for all blocks; the logs run in parallel over the
        // block's elements.
        let mut x = vec![0.0; d * BLOCK.min(elements.len())];
        for (b, block) in elements.chunks(BLOCK).enumerate() {
            // With dimension 0 each element's column is empty.
            let slices: Vec<&mut [f64]> = match d {
                0 => block.iter().map(|_| Default::default()).collect(),
                _ => x.chunks_mut(d).collect(),
            };
            let columns: Vec<_> = slices.into_iter().zip(block).collect();
            split::try_map(columns, |i, (column, element)| {
                let index = b * BLOCK + i;
                if element.dim() != d {
                    return Err(StatsError::DimensionMismatch {
                        index,
                        expected: d,
                        found: element.dim(),
                    });
                }
                element
                    .validate()
                    .map_err(|source| StatsError::InvalidSample { index, source })?;
                logs.write(element, column);
                for (c, w) in column.iter_mut().zip(weights) {
                    *c *= w;
                }
                Ok(())
            })?;
            let used = MatRef::from_column_major_slice(&x[..d * block.len()], d, block.len());
            let coefficients = split::transpose_times(used, directions.as_ref());
            for i in 0..block.len() {
                let row = (0..k)
                    .map(|c| G::Scalar::constant(coefficients[(i, c)]))
                    .collect();
                out.push(finite_coefficients(row, b * BLOCK + i)?);
            }
        }
        Ok(out)
    }

    /// The elements `mu exp(sum_k a_k V_k)` of coefficient lists (each may
    /// be shorter than the number of directions), a block of 64 lists at a
    /// time by one matrix product (one tangent buffer for every block), and
    /// what `request` makes of them (see [`Synthesis`]): the elements
    /// themselves ([`Synthesis::elements`]), each handed to a function as it
    /// is made, each block of elements, or each block of tangents before the
    /// exponential. The results in list order.
    ///
    /// # Errors
    /// As [`Pga::synthesize`] (converted into `E`), naming the list: more
    /// coefficients than directions, a non-finite one, or an element that
    /// leaves the floating-point range (not checked for
    /// [`Synthesis::Tangents`], which makes no element); and the request's
    /// function's first error (in index order); no later block is made.
    ///
    /// # Panics
    /// Never; a request's function that panics unwinds through it.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GS, LieGroup};
    /// use lie_stats::{Pga, PgaOptions, StatsError, Synthesis};
    /// let samples = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// let lists: [&[f64]; 3] = [&[-1.0], &[], &[1.0]];
    /// let elements = pga.batch().synthesize(&lists, Synthesis::elements())?;
    /// assert_relative_eq!(elements[1].scale(), pga.mean().scale(), epsilon = 1e-15);
    /// assert_relative_eq!(elements[2].scale(), pga.synthesize(&[1.0])?.scale(), epsilon = 1e-15);
    /// let above = pga.batch().synthesize(&lists, Synthesis::Each(&|i, element: GS| {
    ///     Ok::<_, StatsError<GS>>((i, element.scale() > pga.mean().scale()))
    /// }))?;
    /// assert_eq!(above, [(0, false), (1, false), (2, true)]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn synthesize<R: Send, E: From<StatsError<G>> + Send>(
        &self,
        coefficients: &[&[G::Scalar]],
        request: Synthesis<'_, G, R, E>,
    ) -> Result<Vec<R>, E> {
        let mut out = Vec::with_capacity(coefficients.len());
        match request {
            Synthesis::Each(use_element) => {
                self.element_blocks::<E>(coefficients, |first, _, elements| {
                    let indexed: Vec<(usize, G)> = (first..).zip(elements).collect();
                    out.extend(split::try_map(indexed, |_, (i, g)| use_element(i, g))?);
                    Ok(())
                })?
            }
            Synthesis::Blocks(use_block) => {
                self.element_blocks::<E>(coefficients, |first, lists, elements| {
                    out.extend(use_block(first, lists, elements)?);
                    Ok(())
                })?
            }
            Synthesis::Tangents(use_block) => {
                self.tangent_blocks::<E>(coefficients, |first, lists, tangents| {
                    out.extend(use_block(first, lists, tangents)?);
                    Ok(())
                })?
            }
        }
        Ok(out)
    }

    /// The elements of the coefficient lists a block of at most 64 at a
    /// time (made in parallel), each block handed to `use_block(first,
    /// lists, elements)`.
    fn element_blocks<E: From<StatsError<G>> + Send>(
        &self,
        coefficients: &[&[G::Scalar]],
        mut use_block: impl FnMut(usize, &[&[G::Scalar]], Vec<G>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.tangent_blocks(coefficients, |first, lists, tangents| {
            let elements = split::try_map(tangents.to_vec(), |i, tangent| {
                self.element(tangent, first + i)
            })?;
            use_block(first, lists, elements)
        })
    }

    /// Each block's tangents `x = sum_k a_k V_k` (column `i` for list
    /// `first + i`, `f64` coordinates), handed to `use_block(first, lists,
    /// tangents)`.
    fn tangent_blocks<E: From<StatsError<G>>>(
        &self,
        coefficients: &[&[G::Scalar]],
        mut use_block: impl FnMut(usize, &[&[G::Scalar]], &[&[f64]]) -> Result<(), E>,
    ) -> Result<(), E> {
        let directions = &self.matrices.directions;
        let d = directions.nrows();
        // One buffer for every block's tangents (a fresh one per block would
        // be mapped and faulted in anew: 123 MB for a block of meshes).
        let mut tangents = Mat::<f64>::zeros(d, BLOCK.min(coefficients.len()));
        for (b, block) in coefficients.chunks(BLOCK).enumerate() {
            self.check_coefficients(block, b * BLOCK)?;
            // Only the directions some list of the block uses enter the product.
            let used = block.iter().map(|c| c.len()).max().unwrap_or(0);
            let a = Mat::<f64>::from_fn(used, block.len(), |j, i| {
                block[i].get(j).map_or(0.0, |v| v.as_f64())
            });
            split::times_into(
                tangents.as_mut().subcols_mut(0, block.len()),
                directions.as_ref().subcols(0, used),
                a.as_ref(),
            );
            let columns: Vec<&[f64]> = (0..block.len()).map(|i| tangents.col_as_slice(i)).collect();
            use_block(b * BLOCK, block, &columns)?;
        }
        Ok(())
    }

    /// That every list holds at most as many coefficients as there are
    /// directions, all finite, as the syntheses check them (list `i` is
    /// number `first + i` in the error): for a caller that uses the lists
    /// without synthesizing the elements (a linear model's meshes, say).
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] naming the first list that fails.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GS;
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert!(pga.batch().check_coefficients(&[&[1.0], &[]], 0).is_ok());
    /// let error = pga.batch().check_coefficients(&[&[1.0], &[f64::NAN]], 10).unwrap_err();
    /// assert!(error.to_string().contains("list 11: coefficient 0 is not finite"));
    /// assert!(pga.batch().check_coefficients(&[&[1.0, 2.0]], 0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn check_coefficients(
        &self,
        coefficients: &[&[G::Scalar]],
        first: usize,
    ) -> Result<(), StatsError<G>> {
        let k = self.matrices.directions.ncols();
        for (i, c) in coefficients.iter().enumerate() {
            if c.len() > k {
                return Err(StatsError::InvalidInput(format!(
                    "list {}: {} coefficients for {k} directions",
                    first + i,
                    c.len()
                )));
            }
            if let Some(j) = c.iter().position(|v| !v.is_finite()) {
                return Err(StatsError::InvalidInput(format!(
                    "list {}: coefficient {j} is not finite",
                    first + i
                )));
            }
        }
        Ok(())
    }

    /// The element `mu exp(x)` of a tangent that [`Synthesis::Tangents`]
    /// handed out for list `index`: what [`Synthesis::Blocks`] makes of it.
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] naming list `index` when `x` has the
    /// wrong length or the element leaves the floating-point range.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GS;
    /// use lie_stats::{Pga, PgaOptions};
    /// let samples = [GS::new(0.5)?, GS::new(1.0)?, GS::new(2.0)?];
    /// let pga = Pga::fit(&samples, &PgaOptions::default())?.pga;
    /// assert_eq!(pga.batch().element(&[0.0], 0)?, *pga.mean());
    /// assert!(pga.batch().element(&[800.0], 3).unwrap_err().to_string().contains("list 3"));
    /// assert!(pga.batch().element(&[0.0, 0.0], 0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn element(&self, x: &[f64], index: usize) -> Result<G, StatsError<G>> {
        let d = self.pga.mean.dim();
        if x.len() != d {
            return Err(StatsError::InvalidInput(format!(
                "coefficient list {index}: a tangent of {} coordinates for dimension {d}",
                x.len()
            )));
        }
        let mut tangent = G::Tangent::zeros(d);
        for (t, &c) in tangent.as_mut_slice().iter_mut().zip(x) {
            *t = G::Scalar::constant(c);
        }
        synthesized(self.pga.kernels.at_mean(&self.pga.mean, &tangent), index)
    }
}

/// The first `keep` directions as tangents: the whitened directions'
/// columns (in blocks of coordinates) divided back by the metric's scale.
fn unwhitened<G: LieGroupExt + Factored>(
    directions: &[Mat<f64>],
    keep: usize,
    scale: &[f64],
) -> Vec<G::Tangent> {
    (0..keep)
        .map(|k| {
            let coordinates: Vec<G::Scalar> = directions
                .iter()
                .flat_map(|block| block.col(k).iter().copied())
                .zip(scale)
                .map(|(c, s)| G::Scalar::constant(c / s))
                .collect();
            G::Tangent::from_slice(&coordinates)
        })
        .collect()
}

/// The dimension of the given mean (checked by [`RangeFinder::new`]).
fn finder_dim<G: LieGroupExt + Factored, K>(options: &PgaOptions<G, K>) -> usize {
    options.mean.as_ref().map_or(0, |mean| mean.dim())
}

/// The numbers in the group's scalar type.
fn scalars<T: Real>(values: &[f64]) -> Vec<T> {
    values.iter().map(|&v| T::constant(v)).collect()
}

/// How many directions a fit keeps: those `components` asks for, within the
/// numerical rank (the variances above `1e-12 size` of the largest, `size`
/// the larger of the sample count and the dimension: rounding's scale).
fn kept_directions<G: LieGroupExt + Factored>(
    values: &[f64],
    total: f64,
    size: usize,
    components: ComponentCount,
) -> Result<usize, StatsError<G>> {
    let largest = values.first().copied().unwrap_or(0.0);
    let rank = values
        .iter()
        .take_while(|&&v| v > largest * 1e-12 * (size as f64) && v > 0.0)
        .count();
    match components {
        ComponentCount::All => Ok(rank),
        ComponentCount::Count(k) if k > rank => Err(StatsError::TooManyComponents {
            requested: k,
            available: rank,
        }),
        ComponentCount::Count(k) => Ok(k),
        ComponentCount::VarianceFraction(f) => {
            let mut sum = 0.0;
            Ok(values[..rank]
                .iter()
                .position(|&v| {
                    sum += v;
                    sum >= f * total * (1.0 - 1e-12)
                })
                .map_or(rank, |k| k + 1))
        }
    }
}
