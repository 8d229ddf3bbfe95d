//! Meshes, exact triangle deformations in G_T, least-squares reconstruction
//! and the Euclidean baseline of *Lie Bodies* (Freifeld & Black, ECCV 2012).
//!
//! - [`Mesh`] and [`io`]: triangle meshes, OBJ and PLY files, directories of
//!   registered meshes.
//! - [`CanonicalTriangle`], [`encode_triangle`], [`DeformationTemplate`]: the
//!   deformation of each template triangle `X` to its target `Y` as the unique
//!   `(R, A, S)` in G_T with `Y = R R_X^T A S R_X X` (Eq. 2), for a whole mesh
//!   a point of `GT^N_t`, and back to 3x3 matrices.
//! - [`Reconstructor`]: the least-squares mesh from per-triangle matrices,
//!   factored once per template.
//! - [`sumner_popovic_gradients`] ([`SumnerPopovicGradients`] prepared once)
//!   and [`RegularizedGradients`]: the Euclidean
//!   baselines (Sumner-Popovic's, and the paper's smoothness-regularized one).
//! - [`rms_edge_error`], [`mean_vertex_error`], [`LengthUnit`]: the paper's
//!   error measures.
//! - [`PartLabels`], [`Pose`], [`TrianglePose`], [`unpose`], [`repose`],
//!   [`estimate_pose`], [`FactoredModel`]: pose and shape factored by group
//!   composition, `(R, A, S) -> (R_b^T R, A, S)` per triangle of part `b`.
//!
//! # Threads
//!
//! With the `parallel` feature (default) the per-triangle and per-mesh work
//! runs on rayon's pool. faer's own parallel kernels (its products and
//! sparse solves under `faer::get_global_parallelism()`) spin in their
//! worker threads after they finish, which starves that pool: on the
//! `lie-bodies` program's data a mesh's logs ran 15 times slower after one
//! parallel faer product. Programs that use this crate's parallel maps
//! should run faer on one thread, as `lie-bodies` does:
//! `faer::set_global_parallelism(faer::Par::Seq)`.
//!
//! # Example
//!
//! ```
//! use approx::assert_relative_eq;
//! use lie_shapes::{DeformationTemplate, Mesh, Reconstructor, rms_edge_error};
//! use nalgebra::Vector3;
//!
//! let template = Mesh::new(
//!     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
//!     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
//! )?;
//! let target = template.with_vertices(
//!     template.vertices().iter().map(|v| Vector3::new(2.0 * v.x, v.y + v.z, 0.5 * v.z)).collect(),
//! )?;
//! let encoded = DeformationTemplate::new(&template)?;
//! let deformation = encoded.encode(&target)?;          // a point of GT^4
//! let matrices = encoded.decode(&deformation)?;        // Q_t = R R_X^T A S R_X
//! let rebuilt = Reconstructor::new(&template)?.reconstruct(&matrices)?;
//! assert!(rms_edge_error(&rebuilt, &target)? < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#[cfg(feature = "app")]
pub mod app;
mod baseline;
mod batch_encode;
mod canonical;
mod deformation;
mod error;
mod factoring;
pub mod io;
mod mesh;
mod mesh_kernels;
mod metrics;
mod model;
mod parallel;
mod reconstruction;
mod regularized;
mod sparse;
#[cfg(feature = "testing")]
pub mod testing;
mod triangle_deformation;

pub use baseline::{SumnerPopovicGradients, sumner_popovic_gradients};
pub use canonical::{CanonicalTriangle, DEGENERACY_TOLERANCE, Degeneracy, SMALLEST_EDGE};
pub use deformation::DeformationTemplate;
pub use error::{DeformationError, Location, MeshError, ReconstructionError};
pub use factoring::{
    Blend, FactoredModel, FactoringError, PartLabels, Pose, TrianglePose, estimate_pose, repose,
    repose_mesh, unpose,
};
pub use mesh::Mesh;
pub use mesh_kernels::{MeshColumns, MeshKernels, MeshLogs, TriangleColumn};
pub use metrics::{LengthUnit, mean_vertex_error, rms_edge_error, rms_edge_error_on};
pub use model::{
    EncodedMeshes, Encoding, FitRoute, GeodesicPath, MeshEncoder, MeshSynthesis, ModelBatch,
    ModelError, ModelFileError, ModelFit, ModelOptions, ModelStatistics, PartialSums,
    PartitionedFit, PassTask, Samples, ShapeModel, geodesic_distance, interpolate_meshes,
    model_file_checksum,
};
pub use reconstruction::Reconstructor;
pub use regularized::{RegularizedError, RegularizedGradients, SMOOTHNESS_RIDGE};
pub use triangle_deformation::{deformation_matrix, encode_triangle};
