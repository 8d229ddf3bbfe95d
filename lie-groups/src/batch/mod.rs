//! Batch exp and log of many group elements at once: struct-of-arrays
//! storage and SIMD kernels chosen at run time.
//!
//! A mesh of `N_t` triangle deformations as a [`GtBatch`] holds one column
//! per matrix entry or coordinate ([`So3Batch`], [`GaBatch`], [`GsBatch`]),
//! and tangents as a [`TangentBatch`]; `exp` and `log` then map whole
//! registers of elements, and [`GtBatch::left_compose_log_into`] and
//! [`GtBatch::compose_log_mesh_into`] form products and take their logs in
//! one pass (the relative logs `log(mu^-1 p)` of statistics);
//! [`GtBatch::exp_matrices_in_frames_into`] goes the other way, from
//! tangents to the matrices of `mu exp(x)` in each element's frame (a shape
//! model's synthesis). Every batch is one generic struct-of-arrays type,
//! [`Batch`], of values that say how they are [`Stored`].
//! [`Backend::best`] picks AVX-512 or AVX2 (with FMA) when the processor has
//! them (a binary needs no `-C target-cpu`), and the scalar closed forms
//! otherwise.
//!
//! The kernels replicate the scalar closed forms of [`SO3`](crate::SO3),
//! [`GA`](crate::GA) and [`GS`](crate::GS) branch for branch, with
//! vectorised `sin`/`cos`, `atan`, `exp` and `ln` of about one ulp; every
//! result lies within 1e-15 relative error of the scalar code (measured over
//! the whole input range in `tests/batch.rs`; the bounds are in
//! `docs/math.md`). Registers holding an input outside the kernels' domain
//! (non-finite, a rotation angle above 2e5, `|v|` or `|log s|` above 700, an
//! entry `V` or `s` that is not a normal positive number) run the scalar code.
//!
//! # Example
//!
//! ```
//! use approx::assert_relative_eq;
//! use lie_groups::batch::{GtBatch, TangentBatch};
//! use lie_groups::{GT, LieGroup, LieGroupExt, Power};
//! use nalgebra::DVector;
//!
//! let x = DVector::from_fn(6 * 1000, |i, _| ((i * 7919) % 1000) as f64 / 400.0 - 1.25);
//! let tangents = TangentBatch::from_interleaved(x.as_slice())?;
//! let mesh = GtBatch::exp(&tangents);
//! let reference = Power::<GT>::exp(&x);
//! assert!(mesh.to_power().distance(&reference) < 1e-13);
//! let back = mesh.log();
//! assert_relative_eq!(DVector::from_vec(back.to_interleaved()), x, max_relative = 1e-13);
//! # Ok::<(), lie_groups::LieError>(())
//! ```

mod dispatch;
pub(crate) mod elementary;
mod groups;
mod gt;
mod lanes;
mod mesh;
mod scaling;
mod so3;
mod storage;

pub use dispatch::Backend;
pub use groups::{GaBatch, GsBatch, GtBatch, So3Batch};
pub use mesh::{exp_mesh, log_mesh};
pub use storage::{Batch, Stored, TangentBatch};
