//! The factored shape model: statistics of the shape parts of a posed
//! population, reposed on synthesis.

use super::parts::check_count;
use super::unpose::turned;
use super::{FactoringError, TrianglePose, unpose};
use crate::model::{BATCH, Meshes, SampleSource, matrices_vector};
use crate::parallel::{try_map_each, try_map_indices, try_map_owned};
use crate::{EncodedMeshes, Encoding, Mesh, MeshEncoder, ModelError, ModelOptions, ShapeModel};
use lie_groups::{GT, Power, Rn, SO3};
use nalgebra::Matrix3;
use std::ops::Range;

/// A shape model of posed bodies with the pose composed away: the
/// statistics live in the shape space (of unposed bodies), and synthesis
/// poses the shape with any pose. Two encodings: [`Encoding::Lie`] (Karcher
/// mean and PGA of the shape parts `(R_t^T R, A, S)` in `GT^N`) and its
/// Euclidean counterpart [`Encoding::LieMatrices`] (arithmetic mean and PCA
/// of the unposed matrices `R_t^T Q_t` in `R^(9N)`).
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, SO3};
/// use lie_shapes::{Blend, Encoding, FactoredModel, Mesh, ModelOptions, PartLabels, Pose, TrianglePose, rms_edge_error};
/// use lie_stats::ComponentCount;
/// use nalgebra::Vector3;
///
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let parts = PartLabels::from_labels(&template, vec![0; 4], 1)?;
/// // Bodies of growing size, each turned by its own rotation.
/// let (mut bodies, mut poses) = (Vec::new(), Vec::new());
/// for k in 0..4 {
///     let turn = SO3::exp(&Vector3::new(0.2 * k as f64, 1.0, -0.5));
///     let grown = template.vertices().iter().map(|v| turn.act(&(v * (1.0 + 0.1 * k as f64)))).collect();
///     bodies.push(template.with_vertices(grown)?);
///     poses.push(TrianglePose::new(&parts, &Pose::new(vec![turn])?, Blend::Rigid)?);
/// }
/// let options = ModelOptions::new(Encoding::Lie, ComponentCount::All);
/// let model = FactoredModel::fit(&template, &bodies, &poses, &options)?;
/// // Body 3's shape, in body 1's pose: body 1 grown to body 3's size.
/// let coefficients = model.project(&bodies[3], &poses[3])?;
/// let transferred = model.synthesize(&coefficients, &poses[1])?;
/// let expected = bodies[1].with_vertices(bodies[1].vertices().iter().map(|v| v * (1.3 / 1.1)).collect())?;
/// assert!(rms_edge_error(&transferred, &expected)? < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct FactoredModel {
    shape: ShapeModel,
}

impl FactoredModel {
    /// Fits a model to posed bodies: each is encoded against the template
    /// and unposed with its pose ([`unpose`]), then the statistics of the
    /// shape parts are fitted as [`ShapeModel::fit`] fits [`crate::Samples::Encoded`] (with
    /// `options`' metric, components and mean iteration). The shape parts
    /// are made as the fit needs them, as in
    /// [`crate::Samples::Streamed`] (for the Lie mean a block of
    /// triangles of every body at a time, then a batch of bodies at a time
    /// for the tangents), so they are never all held; the model is the fit
    /// of the held shape parts bit for bit.
    ///
    /// # Errors
    /// [`FactoringError::SizeMismatch`] for a pose count other than the body
    /// count or a pose without one rotation per template triangle (before
    /// any body is encoded); [`ModelError::EncodingMismatch`] (in
    /// [`FactoringError::Model`]) for an encoding other than
    /// [`Encoding::Lie`] and [`Encoding::LieMatrices`];
    /// [`ModelError::Deformation`] naming a body that cannot be encoded (for
    /// the Lie encoding, the first in the first block of triangles that has
    /// one); the statistics' error (fewer than two bodies, too many
    /// components).
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_groups::{FixedLieGroup, SO3};
    /// # use lie_shapes::{Encoding, FactoredModel, Mesh, ModelOptions, TrianglePose};
    /// # use lie_stats::ComponentCount;
    /// # let template = Mesh::new(
    /// #     vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y(), nalgebra::Vector3::z()],
    /// #     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    /// # )?;
    /// # let bodies: Vec<Mesh> = (1..4)
    /// #     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect()))
    /// #     .collect::<Result<_, _>>()?;
    /// let rest = TrianglePose::from_rotations(vec![SO3::identity(); 4])?;
    /// let poses = vec![rest.clone(); 3];
    /// let options = ModelOptions::new(Encoding::LieMatrices, ComponentCount::All);
    /// let model = FactoredModel::fit(&template, &bodies, &poses, &options)?;
    /// assert_eq!(model.shape_model().component_count(), 1); // the sizes span one direction
    /// let mean = model.synthesize(&[], &rest)?;
    /// assert!(lie_shapes::rms_edge_error(&mean, &bodies[1])? < 1e-12); // the mean of sizes 1, 2, 3
    /// let sumner = ModelOptions::new(Encoding::SumnerPopovic, ComponentCount::All);
    /// assert!(FactoredModel::fit(&template, &bodies, &poses, &sumner).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit(
        template: &Mesh,
        bodies: &[Mesh],
        poses: &[TrianglePose],
        options: &ModelOptions,
    ) -> Result<Self, FactoringError> {
        check_count("poses (one per body)", bodies.len(), poses.len())?;
        if !matches!(options.encoding, Encoding::Lie | Encoding::LieMatrices) {
            return Err(ModelError::EncodingMismatch {
                expected: "PGA (Lie) or PCA (Lie matrices)",
                found: options.encoding.name(),
            }
            .into());
        }
        let encoder = MeshEncoder::new(template, options.encoding)?;
        for pose in poses {
            check_count(
                "pose rotations (one per triangle)",
                template.triangle_count(),
                pose.rotations().len(),
            )?;
        }
        // The shape parts are made as the fit needs them, never all held.
        let source = PosedBodies {
            bodies: Meshes(bodies),
            poses,
        };
        let (shape, _) = ShapeModel::fit_and_project_source(encoder, &source, options, |_| {})?;
        Ok(FactoredModel { shape })
    }

    /// The model of the shape space (of unposed bodies): its encoding,
    /// eigenvalues, component count, statistics, and the meshes of its
    /// coefficients in the template's pose.
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_groups::{FixedLieGroup, SO3};
    /// # use lie_shapes::{Encoding, FactoredModel, Mesh, ModelOptions, TrianglePose};
    /// # use lie_stats::ComponentCount;
    /// # let template = Mesh::new(
    /// #     vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y(), nalgebra::Vector3::z()],
    /// #     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    /// # )?;
    /// # let bodies: Vec<Mesh> = (1..4)
    /// #     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect()))
    /// #     .collect::<Result<_, _>>()?;
    /// # let rest = TrianglePose::from_rotations(vec![SO3::identity(); 4])?;
    /// # let poses = vec![rest.clone(); 3];
    /// let model = FactoredModel::fit(&template, &bodies, &poses, &ModelOptions::new(Encoding::Lie, ComponentCount::All))?;
    /// assert_eq!(model.shape_model().encoding(), Encoding::Lie);
    /// assert_eq!(model.shape_model().eigenvalues().len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn shape_model(&self) -> &ShapeModel {
        &self.shape
    }

    /// The shape part of a posed body: its deformation from the template,
    /// unposed.
    ///
    /// # Errors
    /// [`FactoringError::Deformation`] when the body cannot be encoded,
    /// [`FactoringError::SizeMismatch`] when the pose does not fit it.
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_groups::{FixedLieGroup, SO3};
    /// # use lie_shapes::{Encoding, FactoredModel, Mesh, ModelOptions, TrianglePose};
    /// # use lie_stats::ComponentCount;
    /// # let template = Mesh::new(
    /// #     vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y(), nalgebra::Vector3::z()],
    /// #     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    /// # )?;
    /// # let bodies: Vec<Mesh> = (1..4)
    /// #     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect()))
    /// #     .collect::<Result<_, _>>()?;
    /// # let rest = TrianglePose::from_rotations(vec![SO3::identity(); 4])?;
    /// # let poses = vec![rest.clone(); 3];
    /// let model = FactoredModel::fit(&template, &bodies, &poses, &ModelOptions::new(Encoding::Lie, ComponentCount::All))?;
    /// let shape = model.shape_part(&bodies[2], &rest)?;
    /// assert!((shape.factors()[0].scale().scale() - 3.0).abs() < 1e-15);
    /// assert_eq!(model.project_shapes(&[shape])?, vec![model.project(&bodies[2], &rest)?]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn shape_part(
        &self,
        body: &Mesh,
        pose: &TrianglePose,
    ) -> Result<Power<GT>, FactoringError> {
        shape_part(self.shape.encoder(), body, pose)
    }

    /// The coefficients of a posed body's shape part on the principal
    /// directions.
    ///
    /// # Errors
    /// As [`FactoredModel::shape_part`] and [`FactoredModel::project_shapes`].
    ///
    /// # Example
    ///
    /// See [`FactoredModel`].
    pub fn project(&self, body: &Mesh, pose: &TrianglePose) -> Result<Vec<f64>, FactoringError> {
        let shape = self.shape_part(body, pose)?;
        Ok(self.project_shapes(&[shape])?.remove(0))
    }

    /// The coefficients of shape parts (points of `GT^N`, e.g. from
    /// [`unpose`]), batched as [`crate::ModelBatch::project`].
    ///
    /// # Errors
    /// [`ModelError::Deformation`] naming a shape part that cannot be decoded
    /// (Euclidean encoding), the statistics' error (a size other than the
    /// model's).
    ///
    /// # Example
    ///
    /// See [`FactoredModel::shape_part`].
    pub fn project_shapes(&self, shapes: &[Power<GT>]) -> Result<Vec<Vec<f64>>, FactoringError> {
        let encoder = self.shape.encoder();
        if encoder.encoding() == Encoding::Lie {
            return Ok(self.shape.project_lie(shapes)?);
        }
        // A batch decoded at a time: the shapes' vectors are never all held.
        let mut out = Vec::with_capacity(shapes.len());
        for (b, chunk) in shapes.chunks(BATCH).enumerate() {
            let first = b * BATCH;
            let vectors = try_map_each(chunk, |i, shape| shape_vector(encoder, shape, first + i))?;
            out.extend(
                self.shape
                    .batch()
                    .project(EncodedMeshes::Euclidean(vectors))?,
            );
        }
        Ok(out)
    }

    /// The mesh of coefficients in a pose: the shape's matrices `Q_t`
    /// ([`ShapeModel::matrices`]) turned to `R_t Q_t`, then the least-squares
    /// reconstruction (centred on the template's centroid). For the Lie
    /// encoding `R_t Q_t` is the decoded [`repose`](super::repose) of the
    /// synthesized shape part.
    ///
    /// # Errors
    /// [`FactoringError::SizeMismatch`] when the pose does not fit the
    /// template, the statistics' error (too many or non-finite
    /// coefficients), the reconstruction's.
    ///
    /// # Example
    ///
    /// See [`FactoredModel`].
    pub fn synthesize(
        &self,
        coefficients: &[f64],
        pose: &TrianglePose,
    ) -> Result<Mesh, FactoringError> {
        self.posed_mesh(self.shape.matrices(coefficients)?, pose)
    }

    /// The meshes of many coefficient lists, list `i` in `poses[i]`, as
    /// [`FactoredModel::synthesize`] of each, but synthesized in batches by
    /// matrix products and reconstructed in parallel; each mesh is handed to
    /// `measure` with its index as it is made, so that none has to be kept.
    ///
    /// # Errors
    /// [`FactoringError::SizeMismatch`] for a pose count other than the
    /// list count (or a pose that does not fit the template), as
    /// [`FactoredModel::synthesize`] converted into `E`, and the first error
    /// of `measure` (in index order).
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_groups::{FixedLieGroup, SO3};
    /// # use lie_shapes::{Encoding, FactoredModel, FactoringError, Mesh, ModelOptions, TrianglePose};
    /// # use lie_stats::ComponentCount;
    /// # let template = Mesh::new(
    /// #     vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y(), nalgebra::Vector3::z()],
    /// #     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    /// # )?;
    /// # let bodies: Vec<Mesh> = (1..4)
    /// #     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect()))
    /// #     .collect::<Result<_, _>>()?;
    /// let rest = TrianglePose::from_rotations(vec![SO3::identity(); 4])?;
    /// let poses = vec![rest.clone(); 3];
    /// let model = FactoredModel::fit(&template, &bodies, &poses, &ModelOptions::new(Encoding::Lie, ComponentCount::All))?;
    /// let coefficients = model.project(&bodies[2], &rest)?;
    /// let lists: [&[f64]; 2] = [&[], &coefficients];
    /// let one = model.synthesize(&coefficients, &rest)?;
    /// let meshes = model.synthesize_many_with(&lists, &[&rest, &rest], |i, mesh| {
    ///     Ok::<_, FactoringError>((i, mesh))
    /// })?;
    /// // Batched as one at a time (a matrix product instead of a matrix-vector
    /// // one: rounding apart).
    /// assert!(lie_shapes::rms_edge_error(&meshes[1].1, &one)? < 1e-12);
    /// assert!(lie_shapes::rms_edge_error(&meshes[0].1, &one)? > 0.1); // the mean is not body 2
    /// assert!(model.synthesize_many_with(&lists, &[&rest], |_, m| Ok::<_, FactoringError>(m)).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn synthesize_many_with<R: Send, E: From<FactoringError> + Send>(
        &self,
        coefficients: &[&[f64]],
        poses: &[&TrianglePose],
        measure: impl Fn(usize, Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E> {
        check_count(
            "poses (one per coefficient list)",
            coefficients.len(),
            poses.len(),
        )?;
        // The model's errors stop the batches; `measure`'s come out after.
        let measured = self.shape.meshes_many_with(
            coefficients,
            |i, matrices| pose_matrices(matrices, poses[i]),
            |i, _, mesh| Ok::<_, FactoringError>(measure(i, mesh)),
        )?;
        measured.into_iter().collect()
    }

    /// The mesh of a shape's matrices `Q_t` in a pose: `R_t Q_t`, then the
    /// least-squares reconstruction.
    fn posed_mesh(
        &self,
        mut matrices: Vec<Matrix3<f64>>,
        pose: &TrianglePose,
    ) -> Result<Mesh, FactoringError> {
        pose_matrices(&mut matrices, pose)?;
        Ok(self.shape.reconstructor().reconstruct(&matrices)?)
    }

    /// A posed body rebuilt from the first `k` coefficients of its shape
    /// part, in its own pose.
    ///
    /// # Errors
    /// As [`FactoredModel::project`] and [`FactoredModel::synthesize`].
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_groups::{FixedLieGroup, SO3};
    /// # use lie_shapes::{Encoding, FactoredModel, Mesh, ModelOptions, TrianglePose};
    /// # use lie_stats::ComponentCount;
    /// # let template = Mesh::new(
    /// #     vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y(), nalgebra::Vector3::z()],
    /// #     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    /// # )?;
    /// # let bodies: Vec<Mesh> = (1..4)
    /// #     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect()))
    /// #     .collect::<Result<_, _>>()?;
    /// # let rest = TrianglePose::from_rotations(vec![SO3::identity(); 4])?;
    /// # let poses = vec![rest.clone(); 3];
    /// let model = FactoredModel::fit(&template, &bodies, &poses, &ModelOptions::new(Encoding::Lie, ComponentCount::All))?;
    /// let rebuilt = model.reconstruct(&bodies[2], &rest, 1)?;
    /// assert!(lie_shapes::rms_edge_error(&rebuilt, &bodies[2])? < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reconstruct(
        &self,
        body: &Mesh,
        pose: &TrianglePose,
        k: usize,
    ) -> Result<Mesh, FactoringError> {
        let coefficients = self.project(body, pose)?;
        self.synthesize(&coefficients[..k.min(coefficients.len())], pose)
    }
}

fn shape_part(
    encoder: &MeshEncoder,
    body: &Mesh,
    pose: &TrianglePose,
) -> Result<Power<GT>, FactoringError> {
    unpose(&encoder.deformation().encode(body)?, pose)
}

/// A shape's matrices `Q_t` turned to `R_t Q_t` by a pose's rotations.
fn pose_matrices(matrices: &mut [Matrix3<f64>], pose: &TrianglePose) -> Result<(), FactoringError> {
    let rotations = pose.rotations();
    check_count(
        "pose rotations (one per triangle)",
        matrices.len(),
        rotations.len(),
    )?;
    for (q, r) in matrices.iter_mut().zip(rotations) {
        *q = r.as_matrix() * *q;
    }
    Ok(())
}

/// A shape part decoded to its matrices `R_t^T Q_t`, flattened: its vector
/// in the Euclidean encoding (errors naming it as shape `index`).
fn shape_vector(encoder: &MeshEncoder, shape: &Power<GT>, index: usize) -> Result<Rn, ModelError> {
    let matrices =
        encoder
            .deformation()
            .decode(shape)
            .map_err(|source| ModelError::Deformation {
                mesh: index,
                source,
            })?;
    Ok(Rn::new(matrices_vector(&matrices)))
}

/// Posed bodies as the samples of a streamed fit: each body's shape part
/// (its encoding unposed), of a block of triangles or whole.
struct PosedBodies<'a> {
    bodies: Meshes<'a>,
    /// One per body, each of one rotation per triangle (checked).
    poses: &'a [TrianglePose],
}

impl SampleSource for PosedBodies<'_> {
    fn len(&self) -> usize {
        self.bodies.len()
    }

    fn triangles(
        &self,
        encoder: &MeshEncoder,
        mesh: usize,
        triangles: Range<usize>,
    ) -> Result<Vec<GT>, ModelError> {
        let rotations = &self.poses[mesh].rotations()[triangles.clone()];
        let encoded = self.bodies.triangles(encoder, mesh, triangles)?;
        Ok(unposed(&encoded, rotations))
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        let first = range.start;
        let shapes = try_map_indices(range.len(), |k| {
            let mesh = first + k;
            let encoded = encoder
                .deformation()
                .encode(&self.bodies.0[mesh])
                .map_err(|source| ModelError::Deformation { mesh, source })?;
            Ok::<_, ModelError>(Power::new(unposed(
                encoded.factors(),
                self.poses[mesh].rotations(),
            )))
        })?;
        if encoder.encoding() == Encoding::Lie {
            return Ok(EncodedMeshes::Lie(shapes));
        }
        // Each shape is dropped once decoded.
        let vectors = try_map_owned(shapes, |i, shape| shape_vector(encoder, &shape, first + i))?;
        Ok(EncodedMeshes::Euclidean(vectors))
    }
}

/// Factors unposed by their rotations (as many, checked by the caller), on
/// this thread: the same bits as [`unpose`].
fn unposed(factors: &[GT], rotations: &[SO3]) -> Vec<GT> {
    factors
        .iter()
        .zip(rotations)
        .map(|(g, r)| turned(g, r, true))
        .collect()
}
