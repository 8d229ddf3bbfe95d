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
use lie_groups::batch::Backend;
use lie_groups::{GT, LieGroup, Power, Rn};
use lie_stats::{Pga, PgaOptions, StatsError, karcher_mean_batches, karcher_mean_of_power_blocks};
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
    /// [`ShapeModel::fit_and_project`] of `meshes`, encoding them as it
    /// goes instead of taking their encodings: the mean from a first pass
    /// (for the Lie encoding one block of triangles of every mesh at a time,
    /// converged triangle by triangle as [`lie_stats::karcher_mean_of_power`]
    /// does; the arithmetic mean of each batch's vectors for the Euclidean
    /// ones), then the fit of batches encoded again. Only the fit's tangent
    /// data and one batch of encodings are held: about half the memory of
    /// [`ShapeModel::fit_and_project`] with its encodings. `each_batch` sees
    /// every mesh's encoding once, batch by batch in order (for a statistic
    /// of one's own without a third encoding). The model and coefficients
    /// are [`ShapeModel::fit_and_project`]'s bit for bit (a Euclidean mean is
    /// summed in mesh order both ways).
    ///
    /// With [`FitRoute::Sketched`] in `options.route`, nothing grows with
    /// the mesh count but the coefficients: the Lie mean takes one pass over
    /// the meshes per Karcher iteration (whole meshes, not blocks of
    /// triangles of every mesh), and the PGA is the sketched one
    /// ([`lie_stats::Pga::fit_and_project_sketched`], `power_iterations + 2`
    /// more passes), which approximates the exact fit within the bound of
    /// `docs/math.md` (the sketched PGA).
    ///
    /// # Errors
    /// As [`ShapeModel::fit_and_project`]: [`ModelError::EncodingMismatch`]
    /// when the encoder's encoding is not `options.encoding`'s,
    /// [`ModelError::Deformation`] naming a mesh that cannot be encoded (for
    /// the Lie encoding, the first in the first block of triangles that has
    /// one), and the statistics' errors.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..5).map(|k| template.with_vertices(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x() * k as f64, nalgebra::Vector3::new(0.1 * (k * k) as f64, 1.0, 0.0)])).collect::<Result<_, _>>()?;
    /// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
    /// let options = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::All);
    /// let held = ShapeModel::fit_and_project(encoder.clone(), encoder.encode_all(&meshes)?, &options)?;
    /// let mut seen = 0;
    /// let (model, coefficients) = ShapeModel::fit_and_project_meshes(encoder, &meshes, &options, |batch| seen += batch.len())?;
    /// assert_eq!((seen, &coefficients), (meshes.len(), &held.1));
    /// assert_eq!(model.eigenvalues(), held.0.eigenvalues());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit_and_project_meshes(
        encoder: MeshEncoder,
        meshes: &[Mesh],
        options: &ModelOptions,
        each_batch: impl FnMut(&EncodedMeshes),
    ) -> Result<(Self, Vec<Vec<f64>>), ModelError> {
        Self::fit_and_project_source(encoder, &Meshes(meshes), options, each_batch)
    }

    /// [`ShapeModel::fit_and_project_meshes`] of any [`SampleSource`]: the
    /// samples produced twice (for the mean, then for the tangents), never
    /// all held.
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
            let options = pga_options(options, Some(mean));
            let (pga, c) = fit_batches(&encoder, source, &options, route, &mut each_batch)?;
            (ModelStatistics::Lie(pga), c)
        } else {
            let mean = euclidean_mean(&encoder, source, &mut each_batch)?;
            let options = pga_options(options, Some(mean));
            let (pga, c) = fit_batches(&encoder, source, &options, route, &mut |_| {})?;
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

/// # Fitting on mesh files read as the fit goes
impl ShapeModel {
    /// [`ShapeModel::fit_and_project_meshes`] of the meshes in `paths`
    /// (OBJ or PLY, each of the template's topology), read in this order on
    /// every pass and never all held: with [`FitRoute::Sketched`], what the
    /// fit holds does not grow with the number of files. The model and
    /// coefficients are those of [`ShapeModel::fit_and_project_meshes`] of
    /// the same meshes read into memory, bit for bit.
    ///
    /// # Errors
    /// [`ModelError::Mesh`] for a file that cannot be read or parsed (its
    /// error names the file and line), [`ModelError::MeshFile`] for one that
    /// cannot be encoded (naming the file), and otherwise as
    /// [`ShapeModel::fit_and_project_meshes`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let folder = std::env::temp_dir().join(format!("lie-shapes-doc-files-{}", std::process::id()));
    /// std::fs::create_dir_all(&folder)?;
    /// let mut paths = Vec::new();
    /// let mut meshes = Vec::new();
    /// for k in 1..5 {
    ///     let v = vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x() * k as f64, nalgebra::Vector3::new(0.1 * (k * k) as f64, 1.0, 0.0)];
    ///     let mesh = template.with_vertices(v)?;
    ///     let path = folder.join(format!("body{k}.obj"));
    ///     lie_shapes::io::write_mesh(&path, &mesh)?;
    ///     meshes.push(lie_shapes::io::read_mesh(&path)?); // as the fit reads it
    ///     paths.push(path);
    /// }
    /// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
    /// let options = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::Count(1));
    /// let from_files = ShapeModel::fit_and_project_files(encoder.clone(), &paths, &options)?;
    /// let held = ShapeModel::fit_and_project_meshes(encoder, &meshes, &options, |_| {})?;
    /// assert_eq!(from_files.0.to_bytes(), held.0.to_bytes());
    /// assert_eq!(from_files.1, held.1);
    /// std::fs::remove_dir_all(&folder)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit_and_project_files(
        encoder: MeshEncoder,
        paths: &[std::path::PathBuf],
        options: &ModelOptions,
    ) -> Result<(Self, Vec<Vec<f64>>), ModelError> {
        Self::fit_and_project_source(encoder, &Files(paths), options, |_| {})
    }
}

/// Mesh files, read on every pass (never held), encoded against the
/// encoder's template.
pub(crate) struct Files<'a>(pub(crate) &'a [std::path::PathBuf]);

impl Files<'_> {
    /// File `index`'s mesh.
    fn read(&self, index: usize) -> Result<Mesh, ModelError> {
        Ok(crate::io::read_mesh(&self.0[index])?)
    }

    /// An encoding error of file `mesh`, naming it.
    fn named(&self, mesh: usize, source: crate::DeformationError) -> ModelError {
        ModelError::MeshFile {
            mesh,
            path: self.0[mesh].clone(),
            source,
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
        encoder
            .deformation()
            .encode_triangles(Backend::best(), &self.read(mesh)?, triangles)
            .map_err(|source| self.named(mesh, source))
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        let meshes = try_map_indices(range.len(), |k| self.read(range.start + k))?;
        encoder
            .encode_from(&meshes, range.start)
            .map_err(|error| match error {
                ModelError::Deformation { mesh, source } => self.named(mesh, source),
                other => other,
            })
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
        encoder
            .deformation()
            .encode_triangles(Backend::best(), &self.0[mesh], triangles)
            .map_err(|source| ModelError::Deformation { mesh, source })
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        encoder.encode_from(&self.0[range.clone()], range.start)
    }
}

/// The fit of the source's samples, batch by batch about the given mean, by
/// `route`; `each_batch` sees the batches of the first pass only.
#[allow(clippy::type_complexity)]
fn fit_batches<G: ModelSpace>(
    encoder: &MeshEncoder,
    source: &impl SampleSource,
    options: &PgaOptions<G, G::Kernels>,
    route: FitRoute,
    each_batch: &mut dyn FnMut(&EncodedMeshes),
) -> Result<(Pga<G, G::Kernels>, Vec<Vec<f64>>), ModelError>
where
    ModelError: From<StatsError<G>>,
{
    // Every sample's first encoding is shown: the first pass asks for them
    // in order from index 0 (later ones may start anywhere).
    let mut shown = 0;
    let produce = |range: Range<usize>| {
        let encoded = source.batch(encoder, range.clone())?;
        if range.start == shown {
            each_batch(&encoded);
            shown = range.end;
        }
        G::take(encoded)
    };
    let n = source.len();
    match route {
        FitRoute::Held => Pga::fit_and_project_batches(n, options, produce),
        FitRoute::Blocked { columns } => Pga::fit_and_project_blocked(n, options, columns, produce),
        FitRoute::Sketched(sketch) => Pga::fit_and_project_sketched(n, options, &sketch, produce),
    }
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
