//! What a [`ShapeModel`] is fitted on or projects, saying how the meshes
//! are held, and what a fit returns.

use super::{EncodedMeshes, ShapeModel};
use crate::Mesh;
use std::path::PathBuf;

/// The meshes of a fit ([`ShapeModel::fit`]) or of a projection
/// ([`super::ModelBatch::project`]), saying how they are held: the fit's
/// memory and passes follow from it. `&[Mesh]` converts into
/// [`Samples::Meshes`], `&EncodedMeshes` into [`Samples::Encoded`] and
/// `EncodedMeshes` into [`Samples::Owned`].
///
/// # Example
///
/// ```
/// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, Samples, ShapeModel};
/// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
/// # let meshes: Vec<_> = (1..5).map(|k| template.with_vertices(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x() * k as f64, nalgebra::Vector3::new(0.1 * (k * k) as f64, 1.0, 0.0)])).collect::<Result<_, _>>()?;
/// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
/// let options = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::All);
/// let held = ShapeModel::fit(encoder.clone(), &meshes, &options)?.model;
/// let streamed = ShapeModel::fit(encoder, Samples::streamed(&meshes), &options)?.model;
/// assert_eq!(streamed.eigenvalues(), held.eigenvalues());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub enum Samples<'a> {
    /// Meshes, all encoded first and held with the fit's tangent data (each
    /// mesh encoded once: the fastest fit, on [`super::FitRoute::Held`]
    /// only).
    Meshes(&'a [Mesh]),
    /// Meshes encoded a batch at a time as the fit goes, never all held
    /// encoded: each mesh is encoded twice (for the mean, then for its
    /// tangent), and only the fit's tangent data and one batch are held
    /// (about half the memory of [`Samples::Meshes`]); every route. The
    /// model is [`Samples::Meshes`]' bit for bit on the held route.
    Streamed {
        /// The meshes.
        meshes: &'a [Mesh],
        /// Sees every mesh's encoding once, batch by batch in order (for a
        /// statistic of one's own without a third encoding).
        each_batch: Option<&'a mut dyn FnMut(&EncodedMeshes)>,
    },
    /// Mesh files (OBJ or PLY, each of the template's topology), read in
    /// this order on every pass and never all held: [`Samples::Streamed`]
    /// of the meshes the files hold, bit for bit.
    Files(&'a [PathBuf]),
    /// Meshes already encoded by the fit's encoder, held by the caller (so
    /// that a caller who needs the encodings for more than the fit encodes
    /// each mesh once).
    Encoded(&'a EncodedMeshes),
    /// Encoded meshes handed over: the fit drops each one as soon as it has
    /// stored its tangent (the encodings and the fit's tangent data are not
    /// held together: about half the memory of [`Samples::Encoded`]).
    Owned(EncodedMeshes),
}

impl<'a> Samples<'a> {
    /// [`Samples::Streamed`] with no function of the batches.
    ///
    /// # Example
    ///
    /// ```
    /// let meshes: Vec<lie_shapes::Mesh> = Vec::new();
    /// let samples = lie_shapes::Samples::streamed(&meshes);
    /// assert!(matches!(samples, lie_shapes::Samples::Streamed { each_batch: None, .. }));
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn streamed(meshes: &'a [Mesh]) -> Self {
        Samples::Streamed {
            meshes,
            each_batch: None,
        }
    }
}

impl<'a> From<&'a [Mesh]> for Samples<'a> {
    fn from(meshes: &'a [Mesh]) -> Self {
        Samples::Meshes(meshes)
    }
}

impl<'a> From<&'a Vec<Mesh>> for Samples<'a> {
    fn from(meshes: &'a Vec<Mesh>) -> Self {
        Samples::Meshes(meshes)
    }
}

impl<'a, const N: usize> From<&'a [Mesh; N]> for Samples<'a> {
    fn from(meshes: &'a [Mesh; N]) -> Self {
        Samples::Meshes(meshes)
    }
}

impl<'a> From<&'a EncodedMeshes> for Samples<'a> {
    fn from(samples: &'a EncodedMeshes) -> Self {
        Samples::Encoded(samples)
    }
}

impl From<EncodedMeshes> for Samples<'_> {
    fn from(samples: EncodedMeshes) -> Self {
        Samples::Owned(samples)
    }
}

/// A fitted model and, when [`super::ModelOptions::coefficients`] asked
/// for them, every fitted mesh's coefficients (those
/// [`super::ModelBatch::project`] gives, up to rounding).
#[derive(Clone, Debug)]
pub struct ModelFit {
    /// The model.
    pub model: ShapeModel,
    /// Mesh `i`'s coefficients at `i`, when asked for.
    pub coefficients: Option<Vec<Vec<f64>>>,
}
