//! Meshes into an encoding's space: `GT^N` for the Lie encoding, `R^(9N)`
//! (the 3x3 matrices, row-major) for the Euclidean ones.

use super::{Encoding, ModelError};
use crate::parallel::try_map_each;
use crate::{
    DeformationError, DeformationTemplate, Mesh, RegularizedGradients, SumnerPopovicGradients,
};
use lie_groups::{GT, Power, Rn};
use nalgebra::{DVector, Matrix3};

/// Encodes meshes of one template's topology in one [`Encoding`]: the
/// template's frames, and for the regularized encoding its factored solver,
/// prepared once.
///
/// # Example
///
/// ```
/// use lie_shapes::{EncodedMeshes, Encoding, Mesh, MeshEncoder};
/// use nalgebra::Vector3;
///
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let encoder = MeshEncoder::new(&template, Encoding::LieMatrices)?;
/// let encoded = encoder.encode_all(&[template.clone()])?;
/// assert_eq!(encoded.len(), 1);
/// // The template deforms onto itself by identity matrices.
/// let q = encoder.matrices_of(&encoded, 0)?;
/// assert!((q[2] - nalgebra::Matrix3::identity()).norm() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct MeshEncoder {
    encoding: Encoding,
    deformation: DeformationTemplate,
    regularized: Option<RegularizedGradients>,
    sumner_popovic: Option<SumnerPopovicGradients>,
}

/// Meshes in one encoding's space, in the order given.
#[derive(Clone, Debug, PartialEq)]
pub enum EncodedMeshes {
    /// Points of `GT^N` (the Lie encoding).
    Lie(Vec<Power<GT>>),
    /// Vectors of `R^(9N)`: per triangle its 3x3 matrix, row-major.
    Euclidean(Vec<Rn>),
}

impl EncodedMeshes {
    /// How many meshes.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_shapes::EncodedMeshes::Euclidean(Vec::new()).len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        match self {
            EncodedMeshes::Lie(v) => v.len(),
            EncodedMeshes::Euclidean(v) => v.len(),
        }
    }

    /// Whether there are none.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_shapes::EncodedMeshes::Lie(Vec::new()).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Per-triangle 3x3 matrices flattened row-major into a vector of `R^(9N)`.
pub(crate) fn matrices_vector(matrices: &[Matrix3<f64>]) -> DVector<f64> {
    // A plain loop over output rows: the flattening iterator adaptors ran at
    // a fraction of memory speed.
    let mut flat = vec![0.0; matrices.len() * 9];
    for (row, q) in flat.chunks_exact_mut(9).zip(matrices) {
        for i in 0..3 {
            for j in 0..3 {
                row[3 * i + j] = q[(i, j)];
            }
        }
    }
    DVector::from_vec(flat)
}

/// The per-triangle 3x3 matrices of a vector of `R^(9N)`.
pub(crate) fn vector_matrices(x: &DVector<f64>) -> Vec<Matrix3<f64>> {
    x.as_slice()
        .chunks_exact(9)
        .map(Matrix3::from_row_slice)
        .collect()
}

impl MeshEncoder {
    /// Prepares the encoding of meshes of `template`'s topology.
    ///
    /// # Errors
    /// [`ModelError::Template`] for a degenerate template triangle;
    /// [`ModelError::Reconstruction`] when the regularized encoding's system
    /// cannot be factored.
    pub fn new(template: &Mesh, encoding: Encoding) -> Result<Self, ModelError> {
        let deformation = DeformationTemplate::new(template).map_err(ModelError::Template)?;
        let regularized = if encoding == Encoding::Regularized {
            Some(RegularizedGradients::new(template)?)
        } else {
            None
        };
        let sumner_popovic = if encoding == Encoding::SumnerPopovic {
            Some(SumnerPopovicGradients::new(template).map_err(ModelError::Template)?)
        } else {
            None
        };
        Ok(MeshEncoder {
            encoding,
            deformation,
            regularized,
            sumner_popovic,
        })
    }

    /// The encoding.
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let encoder = lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?;
    /// assert_eq!(encoder.encoding(), lie_shapes::Encoding::Lie);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The template's frames (the Lie encoding of any mesh, whatever this
    /// encoder's encoding).
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let encoder = lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::SumnerPopovic)?;
    /// assert_eq!(encoder.deformation().mesh(), &template);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn deformation(&self) -> &DeformationTemplate {
        &self.deformation
    }

    /// The template mesh.
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let encoder = lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?;
    /// assert_eq!(encoder.template().triangle_count(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn template(&self) -> &Mesh {
        self.deformation.mesh()
    }

    /// The per-triangle 3x3 matrices of `mesh` in this encoding: the decoded
    /// `(R, A, S)` for the Lie encodings, the gradients for the others.
    ///
    /// # Errors
    /// The [`DeformationError`] of the mesh (topology, degenerate or
    /// non-finite triangles).
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let encoder = lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?;
    /// let twice = template.with_vertices(template.vertices().iter().map(|v| 2.0 * v).collect())?;
    /// let q = encoder.matrices(&twice)?;
    /// assert!((q[0] * template.triangle_edges(0)[0] - twice.triangle_edges(0)[0]).norm() < 1e-14);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn matrices(&self, mesh: &Mesh) -> Result<Vec<Matrix3<f64>>, DeformationError> {
        match (&self.sumner_popovic, &self.regularized) {
            (Some(gradients), _) => gradients.gradients(mesh),
            (_, Some(solver)) => solver.gradients(mesh),
            _ => self.deformation.decode(&self.deformation.encode(mesh)?),
        }
    }

    /// One mesh in this encoding's space.
    pub(crate) fn encode_lie(&self, mesh: &Mesh) -> Result<Power<GT>, DeformationError> {
        self.deformation.encode(mesh)
    }

    /// One mesh as a vector of `R^(9N)` (its [`MeshEncoder::matrices`]).
    pub(crate) fn encode_euclidean(&self, mesh: &Mesh) -> Result<Rn, DeformationError> {
        Ok(Rn::new(matrices_vector(&self.matrices(mesh)?)))
    }

    /// Every mesh in this encoding's space (in parallel with `parallel`).
    ///
    /// # Errors
    /// [`ModelError::Deformation`] naming the first mesh (by its index) that
    /// cannot be encoded.
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// let encoder = lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?;
    /// let flat = template.with_vertices(vec![nalgebra::Vector3::zeros(); 3])?;
    /// let error = encoder.encode_all(&[template.clone(), flat]).unwrap_err();
    /// assert!(matches!(error, lie_shapes::ModelError::Deformation { mesh: 1, .. }));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn encode_all(&self, meshes: &[Mesh]) -> Result<EncodedMeshes, ModelError> {
        self.encode_from(meshes, 0)
    }

    /// The Lie encodings of `triangles` of `mesh`, the mesh at `index` of the
    /// population (for the error's index): what a sample source gives for
    /// the mean a block of triangles at a time.
    pub(crate) fn triangles_of(
        &self,
        mesh: &Mesh,
        index: usize,
        triangles: std::ops::Range<usize>,
    ) -> Result<Vec<GT>, ModelError> {
        (self.deformation())
            .encode_triangles(lie_groups::batch::Backend::best(), mesh, triangles)
            .map_err(|source| ModelError::Deformation {
                mesh: index,
                source,
            })
    }

    /// [`MeshEncoder::encode_all`] of meshes that start at index `first` of a
    /// longer list (for the indices in errors).
    pub(crate) fn encode_from(
        &self,
        meshes: &[Mesh],
        first: usize,
    ) -> Result<EncodedMeshes, ModelError> {
        let wrap = |i: usize| {
            move |source| ModelError::Deformation {
                mesh: first + i,
                source,
            }
        };
        Ok(if self.encoding == Encoding::Lie {
            EncodedMeshes::Lie(try_map_each(meshes, |i, m| {
                self.encode_lie(m).map_err(wrap(i))
            })?)
        } else {
            EncodedMeshes::Euclidean(try_map_each(meshes, |i, m| {
                self.encode_euclidean(m).map_err(wrap(i))
            })?)
        })
    }

    /// The per-triangle 3x3 matrices of the encoded mesh at `index`.
    ///
    /// # Errors
    /// [`ModelError::Deformation`] when a Lie element does not decode (it is
    /// not a valid element).
    ///
    /// # Panics
    /// When `index` is out of range.
    pub fn matrices_of(
        &self,
        encoded: &EncodedMeshes,
        index: usize,
    ) -> Result<Vec<Matrix3<f64>>, ModelError> {
        match encoded {
            EncodedMeshes::Lie(v) => {
                self.deformation
                    .decode(&v[index])
                    .map_err(|source| ModelError::Deformation {
                        mesh: index,
                        source,
                    })
            }
            EncodedMeshes::Euclidean(v) => Ok(vector_matrices(v[index].vector())),
        }
    }
}
