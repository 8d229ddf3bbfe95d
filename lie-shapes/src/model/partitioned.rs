//! The streamed (sketched) fit of [`ShapeModel::fit`] of [`super::Samples::Files`]
//! driven pass by pass by a client over partitions of the population that
//! other processes encode (workers of a Dask cluster, say).
//!
//! The client holds a [`PartitionedFit`]. Each pass, it ships the pass's
//! [`PassTask`] (as bytes: the sample count, the pass, the mean or its
//! estimate, and for the sketch's later passes the basis `Q`, `d x l`) to
//! every worker; a worker encodes its partition ([`PassTask::sums_of_files`],
//! 64 meshes at a time, as the one-process fit reads them) and returns its
//! [`PartialSums`] as bytes; the client merges them ([`PartialSums::merge`])
//! and ends the pass ([`PartitionedFit::end_pass`]), or, after the last,
//! finishes ([`PartitionedFit::finish`]). The passes are the Lie mean's
//! Karcher iterations ([`lie_stats::MeanPasses`]), then the randomized range
//! finder's `power_iterations + 2` ([`lie_stats::RangeFinder`]).
//!
//! With one partition the model and coefficients are
//! [`ShapeModel::fit`]'s of the files (route [`FitRoute::Sketched`]) bit
//! for bit. With several, the partial sums of a pass are added in the order
//! merged, where the one-process fit adds sample after sample: the result
//! differs from it by that rounding (eigenvalues and coefficients within
//! about `1e-14` relative on the tests' populations). Sums that miss or
//! repeat a sample, or belong to another pass or fit, are refused; a mean
//! that does not converge in `options.mean.max_iterations` passes is
//! [`lie_stats::StatsError::NotConverged`].

use super::streamed::{Files, SampleSource, check_sketched_components};
use super::{
    Encoding, FitRoute, MeshEncoder, ModelError, ModelOptions, ModelSpace, ModelStatistics,
    ShapeModel, lie_mean_options, pga_options,
};
use crate::MeshKernels;
use lie_groups::{GA, GS, GT, LieGroup, Power, SO3};
use lie_stats::bytes::{Reader, Writer};
use lie_stats::{
    DecodeError, MeanPasses, MeanSums, PassState, RangeFinder, SketchOptions, SketchSums,
    StatsError,
};
use nalgebra::Matrix3;
use std::ops::Range;
use std::path::PathBuf;

/// Samples a worker encodes at a time (the one-process fit's batches).
const BATCH: usize = 64;

/// The tag of a [`PassTask`]'s bytes.
const TASK_TAG: &[u8; 4] = b"LSPT";

/// The client's state of a partitioned fit (see the module docs): the
/// encoder and options, and the mean's iteration or the sketch's passes.
///
/// # Example
///
/// ```
/// use lie_shapes::{Encoding, FitRoute, MeshEncoder, ModelOptions, PartialSums, PartitionedFit, ShapeModel};
/// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
/// let folder = std::env::temp_dir().join(format!("lie-shapes-doc-partitioned-{}", std::process::id()));
/// std::fs::create_dir_all(&folder)?;
/// let mut paths = Vec::new();
/// for k in 1..7 {
///     let v = vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x() * k as f64, nalgebra::Vector3::new(0.1 * (k * k) as f64, 1.0, 0.0)];
///     let path = folder.join(format!("body{k}.obj"));
///     lie_shapes::io::write_mesh(&path, &template.with_vertices(v)?)?;
///     paths.push(path);
/// }
/// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
/// let options = ModelOptions {
///     route: FitRoute::Sketched(lie_stats::SketchOptions::default()),
///     ..ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::Count(2))
/// };
/// let mut fit = PartitionedFit::for_files(encoder.clone(), &paths, &options)?;
/// let (model, coefficients) = loop {
///     // What the client ships; each worker decodes it and sums its files.
///     let task = fit.task().to_bytes();
///     let mut merged = fit.sums();
///     for (first, part) in [(0, &paths[..2]), (2, &paths[2..])] {
///         let task = lie_shapes::PassTask::from_bytes(&task)?;
///         let sums = task.sums_of_files(&encoder, &options, first, part)?.to_bytes();
///         merged.merge(PartialSums::from_bytes(&sums)?);
///     }
///     if fit.is_final_pass() {
///         break fit.finish(merged)?;
///     }
///     fit.end_pass(merged)?;
/// };
/// let with = lie_shapes::ModelOptions { coefficients: true, ..options.clone() };
/// let fit = ShapeModel::fit(encoder, lie_shapes::Samples::Files(&paths), &with)?;
/// let (whole, whole_coefficients) = (fit.model, fit.coefficients.expect("asked for"));
/// for (a, b) in model.eigenvalues().iter().zip(whole.eigenvalues()) {
///     assert!((a - b).abs() <= 1e-12 * b);
/// }
/// assert_eq!(coefficients.len(), whole_coefficients.len());
/// std::fs::remove_dir_all(&folder)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct PartitionedFit {
    encoder: MeshEncoder,
    options: ModelOptions,
    sketch: SketchOptions,
    count: usize,
    stage: Stage,
}

/// Where a partitioned fit is.
enum Stage {
    /// The Lie mean's iteration.
    Mean(MeanPasses<Power<GT>>),
    /// The sketch's passes about the converged mean (boxed: the finder is
    /// twice the mean's iteration, made once per fit).
    Sketch(Box<RangeFinder<Power<GT>, MeshKernels>>, Power<GT>),
}

impl PartitionedFit {
    /// The fit of the meshes in `paths` (the client reads the first, for
    /// the mean's start), before its first pass.
    ///
    /// # Errors
    /// [`ModelError::EncodingMismatch`] when the encoder's encoding is not
    /// `options.encoding`'s; an invalid option (a statistics error) for an
    /// encoding other than Lie, a route other than [`FitRoute::Sketched`] or
    /// a component count that is not a count; too few files (below two);
    /// [`ModelError::Mesh`] or [`ModelError::MeshFile`] for a first file
    /// that cannot be read or encoded; the mean's option errors.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn for_files(
        encoder: MeshEncoder,
        paths: &[PathBuf],
        options: &ModelOptions,
    ) -> Result<Self, ModelError> {
        Self::new(encoder, &Files(paths), options)
    }

    /// The fit of the source's samples, before its first pass.
    ///
    /// # Errors
    /// As [`PartitionedFit::for_files`], the first sample's error that of
    /// the source.
    pub(crate) fn new(
        encoder: MeshEncoder,
        source: &impl SampleSource,
        options: &ModelOptions,
    ) -> Result<Self, ModelError> {
        let sketch = partitioned_route(&encoder, options)?;
        let count = source.len();
        if count < 2 {
            return Err(StatsError::<Power<GT>>::TooFewSamples {
                needed: 2,
                found: count,
            }
            .into());
        }
        let first = Power::<GT>::take(source.batch(&encoder, 0..1)?)?;
        let first = first.first().ok_or(StatsError::<Power<GT>>::Empty)?;
        let mean = MeanPasses::new(count, None, &lie_mean_options(options), first)?;
        Ok(PartitionedFit {
            encoder,
            options: options.clone(),
            sketch,
            count,
            stage: Stage::Mean(mean),
        })
    }

    /// The sample count.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn count(&self) -> usize {
        self.count
    }

    /// The pass under way, in words ("mean iteration 3", "sketch pass 2 of
    /// 4"), for a client's progress report.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn pass_name(&self) -> String {
        match &self.stage {
            Stage::Mean(mean) => format!("mean iteration {}", mean.pass() + 1),
            Stage::Sketch(finder, _) => format!(
                "sketch pass {} of {}",
                finder.pass_state().pass() + 1,
                self.sketch.power_iterations + 2
            ),
        }
    }

    /// Whether the pass under way is the last: its merged sums go to
    /// [`PartitionedFit::finish`] rather than [`PartitionedFit::end_pass`].
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn is_final_pass(&self) -> bool {
        matches!(&self.stage, Stage::Sketch(finder, _) if finder.is_final_pass())
    }

    /// What a worker needs for the pass under way (a copy of the mean and,
    /// after the sketch's first pass, of the basis).
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn task(&self) -> PassTask {
        let stage = match &self.stage {
            Stage::Mean(mean) => TaskStage::Mean {
                pass: mean.pass(),
                estimate: mean.estimate().clone(),
            },
            Stage::Sketch(finder, mean) => TaskStage::Sketch {
                mean: mean.clone(),
                state: finder.pass_state(),
            },
        };
        PassTask {
            count: self.count,
            stage,
        }
    }

    /// The sums of no samples for the pass under way, to merge the
    /// partitions' sums into.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn sums(&self) -> PartialSums {
        match &self.stage {
            Stage::Mean(mean) => PartialSums(Partial::Mean(mean.sums())),
            Stage::Sketch(finder, _) => PartialSums(Partial::Sketch(finder.sums())),
        }
    }

    /// Ends a pass with the merged sums of every partition: the mean's
    /// estimate updated (once converged, the sketch's first pass is next),
    /// or the sketch's basis.
    ///
    /// # Errors
    /// Statistics errors: sums that miss or repeat a sample, of another
    /// pass or fit, or of the other stage; the final pass (which ends with
    /// [`PartitionedFit::finish`]); a mean that diverged, or did not
    /// converge in `options.mean.max_iterations` passes
    /// ([`StatsError::NotConverged`]).
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn end_pass(&mut self, sums: PartialSums) -> Result<(), ModelError> {
        match (&mut self.stage, sums.0) {
            (Stage::Mean(mean), Partial::Mean(sums)) => {
                if mean.end_pass(sums)? {
                    let mean = mean.estimate().clone();
                    let options = pga_options(&self.options, Some(mean.clone()));
                    let finder = RangeFinder::new(self.count, &options, &self.sketch)?;
                    self.stage = Stage::Sketch(Box::new(finder), mean);
                }
                Ok(())
            }
            (Stage::Sketch(finder, _), Partial::Sketch(sums)) => Ok(finder.end_pass(sums)?),
            (_, sums) => Err(self.wrong_stage(&PartialSums(sums))),
        }
    }

    /// The model and every sample's coefficients from the final pass's
    /// merged sums.
    ///
    /// # Errors
    /// As [`PartitionedFit::end_pass`] (this must be the final pass); the
    /// model's construction errors.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn finish(self, sums: PartialSums) -> Result<(ShapeModel, Vec<Vec<f64>>), ModelError> {
        match (self.stage, sums.0) {
            (Stage::Sketch(finder, _), Partial::Sketch(sums)) => {
                let (pga, coefficients) = finder.finish(sums)?;
                let model = ShapeModel::from_parts(self.encoder, ModelStatistics::Lie(pga))?;
                Ok((model, coefficients))
            }
            (_, sums) => Err(StatsError::<Power<GT>>::InvalidInput(format!(
                "the fit is not at its final pass, or {} sums were given",
                PartialSums(sums).kind()
            ))
            .into()),
        }
    }

    /// The error for sums of the other stage (or mixed).
    fn wrong_stage(&self, sums: &PartialSums) -> ModelError {
        let why = match &sums.0 {
            Partial::Mixed(why) => why.clone(),
            _ => format!("{} sums", sums.kind()),
        };
        StatsError::<Power<GT>>::InvalidInput(format!("{why} for the {}", self.pass_name())).into()
    }
}

/// # A program's population (generated MakeHuman bodies, files, held meshes)
#[cfg(feature = "app")]
impl PartitionedFit {
    /// The fit of a population of the `lie-bodies` program (its meshes
    /// made or read again on every pass by the worker that sums them, as
    /// the program's streamed route does: for generated bodies, body `i`
    /// made from its rows; the client makes or reads mesh 0, for the mean's
    /// start), before its first pass.
    ///
    /// # Errors
    /// As [`PartitionedFit::for_files`]; [`ModelError::Source`] for a first
    /// body that cannot be made, [`ModelError::Mesh`] for a first file
    /// that cannot be read or is not of the template's topology.
    pub fn for_population(
        encoder: MeshEncoder,
        population: &crate::app::experiment::PopulationMeshes,
        options: &ModelOptions,
    ) -> Result<Self, ModelError> {
        let template = encoder.template().clone();
        let meshes = crate::app::experiment::KeptMeshes::none(population, &template);
        let source = crate::app::experiment::Training {
            meshes: &meshes,
            count: population.len(),
        };
        Self::new(encoder, &source, options)
    }
}

#[cfg(feature = "app")]
impl PassTask {
    /// The sums of the population's meshes `range` for this pass (each
    /// made or read, and encoded, 64 at a time), as
    /// [`PassTask::sums_of_files`].
    ///
    /// # Errors
    /// [`ModelError::Source`] naming a body that cannot be made, or for a
    /// range beyond the population; [`ModelError::Mesh`] naming a file; and
    /// as [`PassTask::sums_of_files`].
    pub fn sums_of_population(
        &self,
        encoder: &MeshEncoder,
        options: &ModelOptions,
        population: &crate::app::experiment::PopulationMeshes,
        range: Range<usize>,
    ) -> Result<PartialSums, ModelError> {
        if range.start > range.end || range.end > population.len() {
            // The population's own error for a range beyond it (read nothing).
            population.get(encoder.template(), range.clone())?;
        }
        let meshes = crate::app::experiment::KeptMeshes::none(population, encoder.template());
        let source = crate::app::experiment::Training {
            meshes: &meshes,
            count: population.len(),
        };
        self.sums_of(encoder, options, range, |r| source.batch(encoder, r))
    }
}

/// That a partitioned fit can take these options: the encoder's encoding,
/// Lie, the sketched route with a count of components; the sketch's options.
fn partitioned_route(
    encoder: &MeshEncoder,
    options: &ModelOptions,
) -> Result<SketchOptions, ModelError> {
    super::check_encoder(encoder, options)?;
    let refuse = |what: &str| {
        Err(
            StatsError::<Power<GT>>::InvalidOption(format!("a partitioned fit needs {what}"))
                .into(),
        )
    };
    if options.encoding != Encoding::Lie {
        return refuse("the Lie encoding");
    }
    check_sketched_components(options)?;
    match options.route {
        FitRoute::Sketched(sketch) => Ok(sketch),
        FitRoute::Held | FitRoute::Blocked { .. } => refuse("the sketched route"),
    }
}

/// What a partition's sums take each batch: `(first, samples)`.
type AddBatch<'a> = dyn FnMut(usize, &[Power<GT>]) -> Result<(), ModelError> + 'a;

/// What the workers of one pass need, shipped from the client as bytes
/// ([`PassTask::to_bytes`]): the sample count, and for the mean's
/// iterations the pass and the estimate, for the sketch's passes the mean
/// and the [`PassState`] (the basis `Q` after the first).
///
/// # Example
///
/// See [`PartitionedFit`].
#[derive(Clone, Debug)]
pub struct PassTask {
    count: usize,
    stage: TaskStage,
}

/// The stage of a pass's task.
#[derive(Clone, Debug)]
enum TaskStage {
    Mean { pass: usize, estimate: Power<GT> },
    Sketch { mean: Power<GT>, state: PassState },
}

impl PassTask {
    /// The sums of the files `paths`, samples `first..first + paths.len()`
    /// of the fit (in its order), for this pass: each file read and encoded
    /// 64 at a time against `encoder` (the template's), the options those of
    /// the client's fit.
    ///
    /// # Errors
    /// [`ModelError::Mesh`] naming a file that cannot be read or parsed (and
    /// its line), [`ModelError::MeshFile`] naming one that cannot be encoded
    /// (by its index in the whole); the option errors of
    /// [`PartitionedFit::for_files`]; statistics errors for samples beyond
    /// the count or options of another fit (another sketch width).
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn sums_of_files(
        &self,
        encoder: &MeshEncoder,
        options: &ModelOptions,
        first: usize,
        paths: &[PathBuf],
    ) -> Result<PartialSums, ModelError> {
        let files = Files(paths);
        let local = |range: Range<usize>| {
            files
                .batch(encoder, range.start - first..range.end - first)
                .map_err(|error| match error {
                    ModelError::MeshFile { mesh, path, source } => ModelError::MeshFile {
                        mesh: mesh + first,
                        path,
                        source,
                    },
                    other => other,
                })
        };
        self.sums_of(encoder, options, first..first + paths.len(), local)
    }

    /// The sums of the samples `range`, produced a batch at a time by
    /// `batch` (given ranges of indices in the whole).
    fn sums_of(
        &self,
        encoder: &MeshEncoder,
        options: &ModelOptions,
        range: Range<usize>,
        batch: impl Fn(Range<usize>) -> Result<super::EncodedMeshes, ModelError>,
    ) -> Result<PartialSums, ModelError> {
        let sketch = partitioned_route(encoder, options)?;
        // Every batch of the range in order, 64 samples at a time, given to `add`.
        let each_batch = |add: &mut AddBatch<'_>| {
            for first in range.clone().step_by(BATCH) {
                let part = first..range.end.min(first + BATCH);
                add(first, &Power::<GT>::take(batch(part)?)?)?;
            }
            Ok::<_, ModelError>(())
        };
        let sums = match &self.stage {
            TaskStage::Mean { pass, estimate } => {
                let mean_options = lie_mean_options(options);
                let mean =
                    MeanPasses::at_pass(self.count, None, &mean_options, *pass, estimate.clone())?;
                let mut sums = mean.sums();
                each_batch(&mut |first, samples| Ok(mean.add(&mut sums, first, samples)?))?;
                Partial::Mean(sums)
            }
            TaskStage::Sketch { mean, state } => {
                let pga = pga_options(options, Some(mean.clone()));
                let mut finder = RangeFinder::at_pass(self.count, &pga, &sketch, state.clone())?;
                let mut sums = finder.sums();
                each_batch(&mut |first, samples| Ok(finder.add(&mut sums, first, samples)?))?;
                Partial::Sketch(sums)
            }
        };
        Ok(PartialSums(sums))
    }

    /// The task as bytes (tagged, versioned, little-endian; the mean per
    /// triangle as the model file stores it, `R` row-major, `U`, `V`, `S`),
    /// read back bit for bit by [`PassTask::from_bytes`]. In the sketch's
    /// later passes they hold the basis: `8 d l` bytes.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new(TASK_TAG);
        w.usize(self.count);
        let (pass, mean) = match &self.stage {
            TaskStage::Mean { pass, estimate } => (*pass, estimate),
            TaskStage::Sketch { mean, .. } => (usize::MAX, mean),
        };
        w.u64(pass as u64);
        w.usize(mean.len());
        for g in mean.factors() {
            let r = g.rotation().matrix();
            let rows: Vec<f64> = (0..9).map(|k| r[(k / 3, k % 3)]).collect();
            w.f64s(&rows);
            w.f64s(&[g.affine().u(), g.affine().v(), g.scale().scale()]);
        }
        if let TaskStage::Sketch { state, .. } = &self.stage {
            w.bytes(&state.to_bytes());
        }
        w.into_bytes()
    }

    /// The task of [`PassTask::to_bytes`], every triangle of the mean
    /// checked as an element of its group (and kept bit for bit).
    ///
    /// # Errors
    /// [`ModelError::PartialResult`] naming the field for bytes that are
    /// truncated, of another record or version, not finite, not a valid
    /// mean, or longer than the record: never a panic.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        let mut r = Reader::new(bytes, TASK_TAG, "pass task")?;
        let count = r.usize("sample count")?;
        let pass = r.u64()?;
        let triangles = r.usize("triangle count")?;
        let numbers = r.f64s(triangles.saturating_mul(12), "mean")?;
        let factors = numbers
            .chunks_exact(12)
            .enumerate()
            .map(|(triangle, c)| {
                triangle_of(c)
                    .map_err(|e| r.invalid(format!("the mean of triangle {triangle}: {e}")))
            })
            .collect::<Result<Vec<GT>, DecodeError>>()?;
        let mean = Power::new(factors);
        let stage = match usize::try_from(pass) {
            Ok(pass) if pass != usize::MAX => TaskStage::Mean {
                pass,
                estimate: mean,
            },
            _ => TaskStage::Sketch {
                mean,
                state: PassState::from_bytes(r.bytes("pass state")?)?,
            },
        };
        r.end()?;
        Ok(PassTask { count, stage })
    }
}

/// A triangle's element from its 12 numbers (`R` row-major, `U`, `V`,
/// `S`), checked, with the rotation's bits as given (not renormalized).
fn triangle_of(c: &[f64]) -> Result<GT, lie_groups::LieError> {
    let matrix = Matrix3::from_row_slice(&c[..9]);
    SO3::from_matrix(matrix)?;
    let rotation = SO3::from_matrix_unchecked(matrix);
    Ok(GT::from_parts(
        rotation,
        GA::new(c[9], c[10])?,
        GS::new(c[11])?,
    ))
}

/// A partition's sums of one pass (the mean's or the sketch's), merged by
/// the client into the sums of every sample; shipped as bytes.
///
/// # Example
///
/// See [`PartitionedFit`].
#[derive(Clone, Debug)]
pub struct PartialSums(Partial);

/// The sums of a stage, or why sums of both were merged.
#[derive(Clone, Debug)]
enum Partial {
    Mean(MeanSums),
    Sketch(SketchSums),
    Mixed(String),
}

impl PartialSums {
    /// Adds the sums of another, disjoint partition of the same pass; sums
    /// of another pass, fit or stage are refused when the pass ends
    /// (the refusal kept), never added.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn merge(&mut self, other: PartialSums) {
        match (&mut self.0, other.0) {
            (Partial::Mean(a), Partial::Mean(b)) => a.merge(b),
            (Partial::Sketch(a), Partial::Sketch(b)) => a.merge(b),
            (Partial::Mixed(_), _) => {}
            (_, Partial::Mixed(why)) => self.0 = Partial::Mixed(why),
            (_, other) => {
                let why = format!(
                    "{} sums merged into {} sums",
                    PartialSums(other).kind(),
                    self.kind()
                );
                self.0 = Partial::Mixed(why);
            }
        }
    }

    /// How many samples the sums are over.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn samples(&self) -> usize {
        match &self.0 {
            Partial::Mean(s) => s.samples(),
            Partial::Sketch(s) => s.samples(),
            Partial::Mixed(_) => 0,
        }
    }

    /// "mean" or "sketch" (or "mixed").
    fn kind(&self) -> &'static str {
        match &self.0 {
            Partial::Mean(_) => "mean",
            Partial::Sketch(_) => "sketch",
            Partial::Mixed(_) => "mixed",
        }
    }

    /// The sums as bytes (those of [`MeanSums::to_bytes`] or
    /// [`SketchSums::to_bytes`], each tagged; mixed sums are refused
    /// sums of no samples of the mean).
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn to_bytes(&self) -> Vec<u8> {
        match &self.0 {
            Partial::Mean(s) => s.to_bytes(),
            Partial::Sketch(s) => s.to_bytes(),
            Partial::Mixed(why) => {
                let mut w = Writer::new(MIXED_TAG);
                w.text(why);
                w.into_bytes()
            }
        }
    }

    /// The sums of [`PartialSums::to_bytes`], checked.
    ///
    /// # Errors
    /// [`ModelError::PartialResult`] for bytes that are neither record or
    /// not a valid one: never a panic.
    ///
    /// # Example
    ///
    /// See [`PartitionedFit`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        let sums = match bytes.get(..4) {
            Some(tag) if tag == MIXED_TAG => {
                let mut r = Reader::new(bytes, MIXED_TAG, "mixed sums")?;
                let why = r.text("refusal")?;
                r.end()?;
                Partial::Mixed(why)
            }
            _ => match MeanSums::from_bytes(bytes) {
                Err(DecodeError::Tag { .. }) => Partial::Sketch(SketchSums::from_bytes(bytes)?),
                other => Partial::Mean(other?),
            },
        };
        Ok(PartialSums(sums))
    }
}

/// The tag of mixed sums' bytes.
const MIXED_TAG: &[u8; 4] = b"LSMX";
