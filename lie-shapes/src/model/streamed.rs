//! Fitting a model on meshes whose encodings are never all held: each mesh
//! is encoded twice (once for the mean, once for its tangent), a batch or a
//! block of triangles at a time, so the fit holds the tangent data and one
//! batch rather than every encoding as well.

use super::{
    EncodedMeshes, Encoding, FitRoute, MeshEncoder, ModelError, ModelOptions, ModelSpace,
    ModelStatistics, ShapeModel, pga_options,
};
use crate::Mesh;
use crate::parallel::try_map_indices;
use lie_groups::{GT, LieGroup, Power, Rn};
use lie_stats::{
    Pga, PgaOptions, PgaRoute, StatsError, karcher_mean_batches, karcher_mean_of_power_blocks,
};
use nalgebra::DVector;
use std::ops::Range;

/// Triangles per block of the Lie mean: every mesh's factors of one block
/// are held at once (for 986 meshes, 2048 triangles x 96 bytes each: 194 MB).
const MEAN_TRIANGLES: usize = 2048;

/// Meshes encoded at a time for the Euclidean mean (the fit's own batches
/// are as large).
const MEAN_BATCH: usize = 64;

/// # Fitting without holding the encodings
impl ShapeModel {
    /// The streamed fit of [`ShapeModel::fit`] ([`super::Samples::Streamed`],
    /// [`super::Samples::Files`]) of any [`SampleSource`]: the samples
    /// produced twice (for the mean, then for the tangents), never all held;
    /// the model and every sample's coefficients.
    pub(crate) fn fit_and_project_source(
        encoder: MeshEncoder,
        source: &impl SampleSource,
        options: &ModelOptions,
        mut each_batch: impl FnMut(&EncodedMeshes),
    ) -> Result<(Self, Vec<Vec<f64>>), ModelError> {
        super::check_encoder(&encoder, options)?;
        let lie = options.encoding == Encoding::Lie;
        let found = source.len();
        if found < 2 {
            return Err(if lie {
                StatsError::<Power<GT>>::TooFewSamples { needed: 2, found }.into()
            } else {
                StatsError::<Rn>::TooFewSamples { needed: 2, found }.into()
            });
        }
        let route = options.route;
        check_sketched_components(options)?;
        super::check_mean_step(options)?;
        let (statistics, coefficients) = if lie {
            let mean = match route {
                FitRoute::Held => lie_mean(&encoder, source, options, MEAN_TRIANGLES)?,
                FitRoute::Blocked { columns } => {
                    let block = blocked_mean_triangles(columns, &encoder, found);
                    lie_mean(&encoder, source, options, block)?
                }
                FitRoute::Sketched(_) => lie_mean_by_passes(&encoder, source, options)?,
            };
            let options = streamed_options(options, mean);
            let (pga, c) = fit_batches(&encoder, source, &options, &mut each_batch)?;
            (ModelStatistics::Lie(pga), c)
        } else {
            let mean = euclidean_mean(&encoder, source, &mut each_batch)?;
            let options = streamed_options(options, mean);
            let (pga, c) = fit_batches(&encoder, source, &options, &mut |_| {})?;
            (ModelStatistics::Euclidean(pga), c)
        };
        Ok((Self::from_parts(encoder, statistics)?, coefficients))
    }
}

/// Where a streamed fit's samples come from, produced as often as the fit
/// needs them: a block of triangles of one sample as Lie elements (for the
/// Lie mean), or a run of whole samples in the encoder's space. Both must
/// give the same bits each time, and a sample's triangles must be those of
/// its whole encoding.
pub(crate) trait SampleSource: Sync {
    /// The number of samples.
    fn len(&self) -> usize;
    /// Sample `index`'s Lie elements of `triangles` (errors naming it).
    fn triangles(
        &self,
        encoder: &MeshEncoder,
        index: usize,
        triangles: Range<usize>,
    ) -> Result<Vec<GT>, ModelError>;
    /// Samples `range` in the encoder's space (errors naming the sample).
    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError>;
}

/// Mesh files, read on every pass (never held), encoded against the
/// encoder's template.
pub(crate) struct Files<'a>(pub(crate) &'a [std::path::PathBuf]);

impl Files<'_> {
    /// File `index`'s mesh.
    fn read(&self, index: usize) -> Result<Mesh, ModelError> {
        Ok(crate::io::read_mesh(&self.0[index])?)
    }

    /// A mesh's encoding error named by its file.
    fn renamed(&self, error: ModelError) -> ModelError {
        match error {
            ModelError::Deformation { mesh, source } => ModelError::MeshFile {
                mesh,
                path: self.0[mesh].clone(),
                source,
            },
            other => other,
        }
    }
}

impl SampleSource for Files<'_> {
    fn len(&self) -> usize {
        self.0.len()
    }

    fn triangles(
        &self,
        encoder: &MeshEncoder,
        mesh: usize,
        triangles: Range<usize>,
    ) -> Result<Vec<GT>, ModelError> {
        let read = self.read(mesh)?;
        (encoder.triangles_of(&read, mesh, triangles)).map_err(|error| self.renamed(error))
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        let meshes = try_map_indices(range.len(), |k| self.read(range.start + k))?;
        (encoder.encode_from(&meshes, range.start)).map_err(|error| self.renamed(error))
    }
}

/// Meshes, encoded against the encoder's template.
pub(crate) struct Meshes<'a>(pub(crate) &'a [Mesh]);

impl SampleSource for Meshes<'_> {
    fn len(&self) -> usize {
        self.0.len()
    }

    fn triangles(
        &self,
        encoder: &MeshEncoder,
        mesh: usize,
        triangles: Range<usize>,
    ) -> Result<Vec<GT>, ModelError> {
        encoder.triangles_of(&self.0[mesh], mesh, triangles)
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        encoder.encode_from(&self.0[range.clone()], range.start)
    }
}

/// The PGA options of a streamed fit about `mean`: the model's route, every
/// sample's coefficients.
fn streamed_options<G: ModelSpace>(options: &ModelOptions, mean: G) -> PgaOptions<G, G::Kernels> {
    PgaOptions {
        route: match options.route {
            FitRoute::Held => PgaRoute::Exact,
            FitRoute::Blocked { columns } => PgaRoute::Blocked { columns },
            FitRoute::Sketched(sketch) => PgaRoute::Sketched(sketch),
        },
        coefficients: true,
        ..pga_options(options, Some(mean))
    }
}

/// The fit of the source's samples, batch by batch about the given mean, by
/// `options.route`; `each_batch` sees the batches of the first pass only.
#[allow(clippy::type_complexity)]
fn fit_batches<G: ModelSpace>(
    encoder: &MeshEncoder,
    source: &impl SampleSource,
    options: &PgaOptions<G, G::Kernels>,
    each_batch: &mut dyn FnMut(&EncodedMeshes),
) -> Result<(Pga<G, G::Kernels>, Vec<Vec<f64>>), ModelError>
where
    ModelError: From<StatsError<G>>,
{
    // Every sample's first encoding is shown: the first pass asks for them
    // in order from index 0 (later ones may start anywhere).
    let mut shown = 0;
    let mut produce = |range: Range<usize>| {
        let encoded = source.batch(encoder, range.clone())?;
        if range.start == shown {
            each_batch(&encoded);
            shown = range.end;
        }
        G::take(encoded)
    };
    let samples = lie_stats::Samples::Batches {
        count: source.len(),
        produce: &mut produce,
    };
    let fit = Pga::fit(samples, options)?;
    Ok((fit.pga, fit.coefficients.unwrap_or_default()))
}

/// That a sketched fit asks for a count of components (checked before the
/// mean's passes, which would otherwise all run first).
pub(super) fn check_sketched_components(options: &ModelOptions) -> Result<(), ModelError> {
    match (options.route, options.components) {
        (FitRoute::Held | FitRoute::Blocked { .. }, _)
        | (FitRoute::Sketched(_), lie_stats::ComponentCount::Count(1..)) => Ok(()),
        (FitRoute::Sketched(_), other) => Err(super::invalid_option(
            options.encoding,
            format!("a sketched fit needs a count of at least one component, not {other:?}"),
        )),
    }
}

/// The Karcher mean of the source's Lie samples by passes over whole
/// samples (one an iteration): what a population too large for
/// [`lie_mean`]'s blocks of every sample takes.
fn lie_mean_by_passes(
    encoder: &MeshEncoder,
    source: &impl SampleSource,
    options: &ModelOptions,
) -> Result<Power<GT>, ModelError> {
    let mean_options = super::lie_mean_options(options);
    let result = karcher_mean_batches(source.len(), None, &mean_options, |range| {
        Power::<GT>::take(source.batch(encoder, range)?)
    })?;
    Ok(result.mean)
}

/// Triangles per block of the blocked route's Lie mean: every sample's
/// elements of a block hold about as many bytes as `columns` tangents.
fn blocked_mean_triangles(columns: usize, encoder: &MeshEncoder, samples: usize) -> usize {
    let triangles = encoder.template().triangle_count();
    let tangent_bytes = Encoding::Lie.tangent_dimension(triangles) * std::mem::size_of::<f64>();
    let per_triangle = samples.max(1) * std::mem::size_of::<GT>();
    (columns.saturating_mul(tangent_bytes) / per_triangle).clamp(1, triangles.max(1))
}

/// The Karcher mean of the source's Lie samples, `block` triangles of
/// every sample at a time (the same mean, bit for bit, for any block).
fn lie_mean(
    encoder: &MeshEncoder,
    source: &impl SampleSource,
    options: &ModelOptions,
    triangles_per_block: usize,
) -> Result<Power<GT>, ModelError> {
    let block = |triangles: Range<usize>| {
        try_map_indices(source.len(), |sample| {
            source
                .triangles(encoder, sample, triangles.clone())
                .map(Power::new)
        })
    };
    let triangles = encoder.template().triangle_count();
    let mean_options = super::lie_mean_options(options);
    Ok(karcher_mean_of_power_blocks(
        triangles,
        triangles_per_block,
        block,
        None,
        &mean_options,
        &crate::MeshKernels,
    )?
    .mean)
}

/// The arithmetic mean of the source's Euclidean samples (summed in order),
/// each batch shown to `each_batch`.
fn euclidean_mean(
    encoder: &MeshEncoder,
    source: &impl SampleSource,
    each_batch: &mut dyn FnMut(&EncodedMeshes),
) -> Result<Rn, ModelError> {
    let mut mean = VectorMean::default();
    for first in (0..source.len()).step_by(MEAN_BATCH) {
        let encoded = source.batch(encoder, first..source.len().min(first + MEAN_BATCH))?;
        each_batch(&encoded);
        for (k, sample) in Rn::take(encoded)?.iter().enumerate() {
            mean.add(first + k, sample)?;
        }
    }
    mean.finish()
}

/// The arithmetic mean of vectors added in index order: the Karcher mean of
/// `R^n` in closed form (one pass; the iteration takes two), the same
/// whether the vectors are held or encoded batch by batch.
#[derive(Default)]
pub(super) struct VectorMean {
    sum: Option<DVector<f64>>,
    count: usize,
}

impl VectorMean {
    /// The mean of held vectors.
    pub(super) fn of(samples: &[Rn]) -> Result<Rn, ModelError> {
        let mut mean = VectorMean::default();
        for (i, sample) in samples.iter().enumerate() {
            mean.add(i, sample)?;
        }
        mean.finish()
    }

    /// Adds sample `index` (checked: finite, of the first one's dimension).
    fn add(&mut self, index: usize, sample: &Rn) -> Result<(), ModelError> {
        sample
            .validate()
            .map_err(|source| StatsError::<Rn>::InvalidSample { index, source })?;
        match &mut self.sum {
            Some(sum) if sum.len() != sample.dim() => {
                return Err(StatsError::<Rn>::DimensionMismatch {
                    index,
                    expected: sum.len(),
                    found: sample.dim(),
                }
                .into());
            }
            Some(sum) => *sum += sample.vector(),
            None => self.sum = Some(sample.vector().clone()),
        }
        self.count += 1;
        Ok(())
    }

    fn finish(self) -> Result<Rn, ModelError> {
        let mean = self.sum.unwrap_or_default() / self.count.max(1) as f64;
        if mean.iter().any(|c| !c.is_finite()) {
            return Err(StatsError::<Rn>::InvalidInput(
                "the sum of the samples overflows".to_string(),
            )
            .into());
        }
        Ok(Rn::new(mean))
    }
}
