//! A model's maps of many meshes at once: projection of any [`Samples`],
//! synthesis of many coefficient lists with what to make of each mesh.

use super::streamed::{Files, SampleSource};
use super::{
    BATCH, EncodedMeshes, ModelError, ModelStatistics, Samples, ShapeModel, encode_as,
    invalid_option, mismatch, project_in_batches, with_statistics,
};
use crate::Mesh;
use nalgebra::Matrix3;

/// A fitted model's maps of many meshes, by matrix products over blocks of
/// meshes: see [`ShapeModel::batch`].
#[derive(Clone, Copy, Debug)]
pub struct ModelBatch<'a> {
    pub(super) model: &'a ShapeModel,
}

/// What [`ModelBatch::synthesize`] makes of each synthesized mesh: the
/// function gets the list's index (and, for
/// [`MeshSynthesis::WithMatrices`], its per-triangle matrices) and the mesh,
/// in parallel, so that no mesh has to be kept; the results come back in
/// list order.
///
/// # Example
///
/// ```
/// use lie_shapes::{Encoding, Mesh, MeshEncoder, MeshSynthesis, ModelError, ModelOptions, ShapeModel};
/// use lie_stats::ComponentCount;
/// use nalgebra::Vector3;
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
/// )?;
/// let stretched = |s: f64| template.with_vertices(
///     template.vertices().iter().map(|v| Vector3::new(s * v.x, v.y, v.z)).collect(),
/// );
/// let meshes = vec![stretched(1.0)?, stretched(1.5)?, stretched(2.0)?];
/// let options = ModelOptions::new(Encoding::Lie, ComponentCount::Count(1));
/// let model = ShapeModel::fit(MeshEncoder::new(&template, Encoding::Lie)?, &meshes, &options)?.model;
/// let lists: [&[f64]; 2] = [&[], &[1.0]];
/// let triangles = model.batch().synthesize(&lists, MeshSynthesis::WithMatrices(&|i, matrices, mesh| {
///     assert_eq!(matrices.len(), mesh.triangle_count());
///     Ok::<_, ModelError>((i, mesh.triangle_count()))
/// }))?;
/// assert_eq!(triangles, [(0, 4), (1, 4)]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub enum MeshSynthesis<'f, R, E> {
    /// Each mesh with its list's index; a Euclidean model's meshes then come
    /// from its vertex fields alone, with no element synthesized.
    /// [`MeshSynthesis::meshes`] keeps the meshes.
    #[allow(clippy::type_complexity)]
    Each(&'f (dyn Fn(usize, Mesh) -> Result<R, E> + Sync + Send)),
    /// Each mesh with its list's index and its per-triangle matrices, so
    /// that what needs both (an orientation check, say) decodes nothing
    /// twice.
    #[allow(clippy::type_complexity)]
    WithMatrices(&'f (dyn Fn(usize, &[Matrix3<f64>], Mesh) -> Result<R, E> + Sync + Send)),
}

impl<'f> MeshSynthesis<'f, Mesh, ModelError> {
    /// The meshes themselves.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, MeshSynthesis, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..4).map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect())).collect::<Result<_, _>>()?;
    /// let options = ModelOptions::new(Encoding::LieMatrices, lie_stats::ComponentCount::All);
    /// let model = ShapeModel::fit(MeshEncoder::new(&template, Encoding::LieMatrices)?, &meshes, &options)?.model;
    /// let lists: [&[f64]; 2] = [&[], &[0.5]];
    /// let made = model.batch().synthesize(&lists, MeshSynthesis::meshes())?;
    /// assert_eq!(made.len(), 2);
    /// approx::assert_relative_eq!(made[0].vertices()[1], model.mean_mesh()?.vertices()[1], epsilon = 1e-9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn meshes() -> Self {
        MeshSynthesis::Each(&|_, mesh| Ok(mesh))
    }
}

impl ModelBatch<'_> {
    /// The coefficients of each mesh of `samples`, a batch of 64 at a time
    /// (the same numbers as [`ShapeModel::project`] of each, up to
    /// rounding): meshes are encoded a batch at a time ([`Samples::Meshes`]
    /// and [`Samples::Streamed`] alike), files read a batch at a time,
    /// encodings projected as they are.
    ///
    /// # Errors
    /// [`ModelError::Deformation`] naming the first mesh that cannot be
    /// encoded, [`ModelError::Mesh`] or [`ModelError::MeshFile`] for a file
    /// that cannot be read or encoded, [`ModelError::EncodingMismatch`] for
    /// encodings of the other space, the statistics' error for encodings of
    /// another size, and the statistics' `InvalidOption` for a
    /// [`Samples::Streamed`] with a function of the batches (a fit's: a
    /// projection shows none).
    ///
    /// # Panics
    /// Never.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..5).map(|k| template.with_vertices(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x() * k as f64, nalgebra::Vector3::new(0.1 * (k * k) as f64, 1.0, 0.0)])).collect::<Result<_, _>>()?;
    /// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
    /// let options = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::All);
    /// let model = ShapeModel::fit(encoder, &meshes, &options)?.model;
    /// let all = model.batch().project(&meshes)?;
    /// approx::assert_relative_eq!(all[2][0], model.project(&meshes[2])?[0], epsilon = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn project<'s>(
        &self,
        samples: impl Into<Samples<'s>>,
    ) -> Result<Vec<Vec<f64>>, ModelError> {
        let model = self.model;
        match samples.into() {
            Samples::Meshes(meshes)
            | Samples::Streamed {
                meshes,
                each_batch: None,
            } => {
                let mut out = Vec::with_capacity(meshes.len());
                with_statistics!(&model.statistics, p => {
                    let batch = p.batch();
                    for (b, chunk) in meshes.chunks(BATCH).enumerate() {
                        let encoded = encode_as(p, &model.encoder, chunk, b * BATCH)?;
                        out.extend(batch.project(&encoded)?);
                    }
                });
                Ok(out)
            }
            Samples::Streamed { .. } => Err(invalid_option(
                model.encoding(),
                "Samples::Streamed's each_batch is a fit's; a projection shows no batches"
                    .to_string(),
            )),
            Samples::Files(paths) => {
                let files = Files(paths);
                let mut out = Vec::with_capacity(paths.len());
                for first in (0..paths.len()).step_by(BATCH) {
                    let range = first..paths.len().min(first + BATCH);
                    out.extend(self.encoded(&files.batch(&model.encoder, range)?)?);
                }
                Ok(out)
            }
            Samples::Encoded(samples) => self.encoded(samples),
            Samples::Owned(samples) => self.encoded(&samples),
        }
    }

    /// The coefficients of meshes already encoded by the model's encoder.
    fn encoded(&self, samples: &EncodedMeshes) -> Result<Vec<Vec<f64>>, ModelError> {
        match (&self.model.statistics, samples) {
            (ModelStatistics::Lie(p), EncodedMeshes::Lie(s)) => project_in_batches(p, s),
            (ModelStatistics::Euclidean(p), EncodedMeshes::Euclidean(s)) => {
                project_in_batches(p, s)
            }
            (_, samples) => Err(mismatch(self.model.encoding(), samples)),
        }
    }

    /// The meshes of many coefficient lists (each may be shorter than the
    /// number of directions), batched by matrix products and reconstructed
    /// in parallel, and what `request` makes of each ([`MeshSynthesis`];
    /// [`MeshSynthesis::meshes`] keeps them): the results in list order.
    /// The meshes are [`ShapeModel::synthesize`]'s of each list up to
    /// rounding; [`MeshSynthesis::Each`] and
    /// [`MeshSynthesis::WithMatrices`] give the same meshes, bit for bit.
    ///
    /// # Errors
    /// The first error in index order: of the synthesis (as
    /// [`ShapeModel::synthesize`], naming the list, converted into `E`) or
    /// of the request's function.
    ///
    /// # Panics
    /// Never; a request's function that panics unwinds through it.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, MeshSynthesis, ModelError, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..4).map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect())).collect::<Result<_, _>>()?;
    /// let options = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::All);
    /// let model = ShapeModel::fit(MeshEncoder::new(&template, Encoding::Lie)?, &meshes, &options)?.model;
    /// let lists: [&[f64]; 2] = [&[], &[0.5]];
    /// let sizes = model.batch().synthesize(&lists, MeshSynthesis::Each(&|i, mesh| {
    ///     Ok::<_, ModelError>((i, mesh.size()))
    /// }))?;
    /// approx::assert_relative_eq!(sizes[0].1, model.mean_mesh()?.size(), epsilon = 1e-12);
    /// assert!(model.batch().synthesize(&[&[f64::NAN][..]], MeshSynthesis::meshes()).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn synthesize<R: Send, E: From<ModelError> + Send>(
        &self,
        coefficients: &[&[f64]],
        request: MeshSynthesis<'_, R, E>,
    ) -> Result<Vec<R>, E> {
        match request {
            MeshSynthesis::Each(measure) => self.model.meshes_only(coefficients, measure),
            MeshSynthesis::WithMatrices(measure) => {
                self.model.meshes_with_matrices(coefficients, measure)
            }
        }
    }
}
