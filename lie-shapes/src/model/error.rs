//! What can go wrong fitting, using or loading a shape model.

use crate::{DeformationError, MeshError, ReconstructionError};
use lie_groups::{GT, Power, Rn};
use lie_stats::StatsError;
use std::path::PathBuf;
use thiserror::Error;

/// What went wrong fitting or using a shape model.
///
/// Each variant keeps the error it wraps as its type: a template problem, the
/// mesh of a list that failed (by its index), a statistics error of the Lie or
/// of a Euclidean encoding.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A mesh is invalid or differs from the template, or a file failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The template cannot carry deformations (a degenerate triangle).
    #[error("template: {0}")]
    Template(#[source] DeformationError),
    /// The mesh at `mesh` of the meshes given cannot be encoded.
    #[error("mesh {mesh}: {source}")]
    Deformation {
        /// The mesh's index in the list given (for two meshes: 0 and 1).
        mesh: usize,
        /// The error.
        #[source]
        source: DeformationError,
    },
    /// The mesh file at `mesh` of the files given cannot be encoded.
    #[error("{} (mesh {mesh}): {source}", path.display())]
    MeshFile {
        /// The file's index in the list given.
        mesh: usize,
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: DeformationError,
    },
    /// The bytes of a partitioned fit's pass task or partial sums are not
    /// valid (see [`PartitionedFit`](crate::PartitionedFit)).
    #[error("partitioned fit: {0}")]
    PartialResult(#[from] lie_stats::DecodeError),
    /// The mesh at `mesh` of a source that makes its meshes when asked (a
    /// generated population) could not be made.
    #[error("mesh {mesh}: {source}")]
    Source {
        /// The mesh's index in the source.
        mesh: usize,
        /// Why.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The one mesh given cannot be encoded.
    #[error("{0}")]
    Encode(#[source] DeformationError),
    /// A synthesized deformation cannot be turned into matrices (it left the
    /// group's floating-point range).
    #[error("the synthesized deformation is not valid: {0}")]
    Decode(#[source] DeformationError),
    /// The reconstruction (or the factorization of its system) failed.
    #[error(transparent)]
    Reconstruction(#[from] ReconstructionError),
    /// The statistics in `GT^N` failed.
    #[error("statistics in GT^N: {0}")]
    LieStatistics(#[from] StatsError<Power<GT>>),
    /// The statistics in `R^(9N)` failed.
    #[error("statistics in R^(9N): {0}")]
    EuclideanStatistics(#[from] StatsError<Rn>),
    /// Samples or an encoder of one encoding were given for another.
    #[error("{found} given where {expected} is needed")]
    EncodingMismatch {
        /// What the model needs.
        expected: &'static str,
        /// What was given.
        found: &'static str,
    },
    /// A metric's diagonal weights do not divide the tangent dimension (they
    /// repeat to fill it, so their count must divide it).
    #[error(
        "{weights} metric weights do not divide the tangent dimension {dimension} (expected a divisor of it, such as the 6 coordinates of a G_T factor or the 9 of a matrix)"
    )]
    MetricWeights {
        /// The weights given.
        weights: usize,
        /// The tangent dimension.
        dimension: usize,
    },
    /// A saved model cannot be read: which file, and what is wrong in it.
    #[error("{}{problem}", path.as_ref().map_or_else(String::new, |p| format!("{}: ", p.display())))]
    File {
        /// The file (`None` for bytes given directly).
        path: Option<PathBuf>,
        /// What is wrong.
        #[source]
        problem: ModelFileError,
    },
}

/// What is wrong with the bytes of a saved model (see [`crate::ShapeModel::from_bytes`]):
/// each field is checked against the bytes present and against the others.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ModelFileError {
    /// The bytes do not start with the format's magic.
    #[error("not a lie-shapes model file (no LIESHAPE header)")]
    NotAModel,
    /// A version this program does not read.
    #[error("model file version {found}; this program reads versions 1 and 2")]
    Version {
        /// The file's version.
        found: u32,
    },
    /// The checksum does not match the bytes.
    #[error("model file corrupted (checksum mismatch) or truncated")]
    Checksum,
    /// A field runs past the end.
    #[error("model file truncated: {needed} bytes needed at byte {at}, {present} present")]
    Truncated {
        /// The bytes the field needs.
        needed: usize,
        /// Where it starts.
        at: usize,
        /// The bytes present (without the checksum).
        present: usize,
    },
    /// A count too large for this machine (or its products).
    #[error("the {what} {value} is too large for this machine")]
    TooLarge {
        /// Which count.
        what: &'static str,
        /// Its value.
        value: u64,
    },
    /// An encoding byte other than 0 to 3.
    #[error("unknown encoding {0} (expected 0 to 3)")]
    UnknownEncoding(u8),
    /// A metric byte other than 0 to 2.
    #[error("unknown metric {0} (expected 0 to 2)")]
    UnknownMetric(u8),
    /// A NaN or infinite number.
    #[error("the {what} holds a non-finite number (at byte {at})")]
    NonFinite {
        /// Which field.
        what: &'static str,
        /// Where.
        at: usize,
    },
    /// Bad metric weights (none, negative, zero).
    #[error("metric weights: {0}")]
    MetricWeights(#[source] lie_groups::LieError),
    /// The template's vertices and triangles do not make a mesh.
    #[error("the template: {0}")]
    Template(#[source] MeshError),
    /// The template cannot carry deformations or be reconstructed from.
    #[error("the template: {0}")]
    DegenerateTemplate(String),
    /// The tangent dimension does not match the triangles and the encoding.
    #[error(
        "tangent dimension {found} does not match {triangles} triangles (expected {expected} for this encoding)"
    )]
    TangentDimension {
        /// The file's dimension.
        found: usize,
        /// The dimension the triangles give.
        expected: usize,
        /// The template's triangles.
        triangles: usize,
    },
    /// The metric's weights do not fit the tangent dimension.
    #[error("{weights} metric weights do not divide the tangent dimension {dimension}")]
    WeightCount {
        /// The weights.
        weights: usize,
        /// The dimension.
        dimension: usize,
    },
    /// More components than the tangent space has dimensions.
    #[error("{components} components in a tangent space of dimension {dimension}")]
    TooManyComponents {
        /// The file's component count.
        components: usize,
        /// The tangent dimension.
        dimension: usize,
    },
    /// A variance that is negative, increasing along the components, or more
    /// than the total.
    #[error("{0}")]
    Variances(String),
    /// A triangle's mean deformation is not an element of G_T.
    #[error("the mean of triangle {triangle}: {source}")]
    Mean {
        /// The triangle.
        triangle: usize,
        /// What is wrong.
        #[source]
        source: lie_groups::LieError,
    },
    /// Two components (or one with itself) whose inner product in the
    /// model's metric is not 0 (or 1) within the tolerance the fit's
    /// rounding allows (see the derivation in `model/file.rs`). Components
    /// are numbered from 0, `first <= second`.
    #[error(
        "{}: their inner product in the model's metric is {inner:e}, expected {} within {tolerance:e} (the components must be orthonormal)",
        if first == second { format!("component {first}") } else { format!("components {first} and {second}") },
        if first == second { 1 } else { 0 }
    )]
    NotOrthonormal {
        /// The first component.
        first: usize,
        /// The second (the first again for its norm).
        second: usize,
        /// Their inner product in the model's metric.
        inner: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// Bytes after the last field.
    #[error("{0} unexpected bytes at the end")]
    Trailing(usize),
    /// The statistics refused the parts.
    #[error("the statistics: {0}")]
    Statistics(String),
}

impl ModelError {
    /// A [`ModelError::File`] without a file (bytes given directly).
    pub(crate) fn in_bytes(problem: ModelFileError) -> Self {
        ModelError::File {
            path: None,
            problem,
        }
    }
}

impl ModelError {
    /// Whether this is an error of the statistics (of either encoding).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::ModelError;
    /// let e = ModelError::LieStatistics(lie_stats::StatsError::Empty);
    /// assert!(e.is_statistics());
    /// assert!(!ModelError::MetricWeights { weights: 5, dimension: 48 }.is_statistics());
    /// ```
    pub fn is_statistics(&self) -> bool {
        matches!(
            self,
            ModelError::LieStatistics(_) | ModelError::EuclideanStatistics(_)
        )
    }
}

/// The regularized solver's failure as a model error: a degenerate template
/// triangle, or the factorization.
impl From<crate::RegularizedError> for ModelError {
    fn from(e: crate::RegularizedError) -> Self {
        match e {
            crate::RegularizedError::Deformation(source) => ModelError::Template(source),
            crate::RegularizedError::Factorization(e) => ModelError::Reconstruction(e),
        }
    }
}
