//! Statistics on Lie groups, generic over [`lie_groups::LieGroup`]: they
//! serve SO(3) alone, G_T, the mesh group `GT^N`, plain vectors
//! ([`lie_groups::Rn`], where they are the Euclidean ones), or a user's group.
//!
//! - [`karcher_mean`]: the interior mean, converged per factor (per
//!   triangle of a mesh), [`karcher_mean_of_power_blocks`] for meshes
//!   produced a block of triangles at a time; [`approximate_mean`], the paper's
//!   `exp(mean log)`; [`ga_mean`] and [`gs_mean`] in closed form.
//! - [`karcher_mean_batches`]: the same mean of samples produced batch by
//!   batch, one pass per iteration; [`MeanPasses`] pass by pass, on sums
//!   merged from partitions.
//! - [`Pga`]: principal geodesic analysis (PCA in the tangent space at the
//!   mean, in the metric of the distances), with projection and synthesis;
//!   [`Pga::fit`] on [`PgaRoute::Sketched`] fits it in memory that does not grow
//!   with the sample count (a randomized range finder, [`SketchOptions`];
//!   [`RangeFinder`] pass by pass, on sums merged from partitions), and
//!   [`PgaRoute::Blocked`] exactly, a block of tangents at a time.
//! - [`geodesic_path`], [`pairwise_distances`], [`total_variance`].
//!
//! # Example
//!
//! ```
//! use approx::assert_relative_eq;
//! use lie_groups::prelude::*;
//! use lie_groups::GT;
//! use lie_stats::{karcher_mean, total_variance, MeanOptions};
//! use nalgebra::Vector6;
//!
//! let a = GT::exp(&Vector6::<f64>::new(0.1, 0.2, 0.0, 0.3, -0.1, 0.2));
//! let b = GT::exp(&Vector6::new(-0.3, 0.0, 0.4, -0.2, 0.3, 0.0));
//! let mean = karcher_mean(&[a, b], None, &MeanOptions::default())?.mean;
//! // Two points: the mean is the midpoint of their geodesic.
//! assert_relative_eq!(mean.matrix(), a.interpolate(&b, 0.5).matrix(), epsilon = 1e-10);
//! let spread = total_variance(&mean, &[a, b], &lie_groups::Metric::frobenius())?;
//! assert_relative_eq!(spread, (a.distance(&b) / 2.0).powi(2), epsilon = 1e-10);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod batch_mean;
pub mod bytes;
mod closed_form;
mod error;
mod kernels;
mod mean;
mod newton;
mod paths;
mod pga;
mod power_blocks;
mod samples;
mod sketch;
mod split;
mod tangents;
mod whiten;

pub use batch_mean::{MeanPasses, MeanSums, karcher_mean_batches};
pub use bytes::DecodeError;
pub use closed_form::{ga_mean, gs_mean};
pub use error::StatsError;
pub use kernels::{
    FactorColumns, Kernels, MAX_SPREAD_WARNINGS, PowerKernels, RelativeLogs, SampleColumn,
    ScalarKernels, ScalarLogs, spread_warnings,
};
pub use mean::{
    MeanOptions, MeanResult, MeanStart, MeanStep, SpreadWarning, approximate_mean, karcher_mean,
    karcher_mean_of_power,
};
pub use paths::{geodesic_path, pairwise_distances, total_variance};
pub use pga::{ComponentCount, Fit, Pga, PgaBatch, PgaOptions, PgaRoute, Synthesis};
pub use power_blocks::karcher_mean_of_power_blocks;
pub use samples::Samples;
pub use sketch::{PassState, RangeFinder, SketchOptions, SketchSums};
pub use tangents::TangentStorage;
