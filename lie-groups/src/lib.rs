//! Closed-form Lie groups for 3D shape.
//!
//! The groups of *Lie Bodies* (Freifeld & Black, ECCV 2012) and the machinery
//! to combine them, behind one trait, [`LieGroup`]:
//!
//! | type | group | tangent coordinates |
//! |---|---|---|
//! | [`SO3`] | rotations of R^3 | rotation vector `w` |
//! | [`GA`] | `[[1, U], [0, V]]`, `V > 0` | `(u, v)` |
//! | [`GS`] | positive scales | `log s` |
//! | [`Product`] | `A x B`, nestable | `(x_A, x_B)` |
//! | [`GT`] | SO(3) x G_A x G_S | `(w_x, w_y, w_z, u, v, log S)` |
//! | [`Power`] | `G^N`, runtime `N` (a mesh: `GT^N_t`) | the factors' in turn |
//! | [`Rn`] | R^n under addition (plain vectors) | the vector |
//! | [`SO2`] | rotations of the plane | angle `theta` |
//! | [`SE2`] | rigid motions of the plane | `(rho_x, rho_y, theta)` |
//! | [`SE3`] | rigid motions of space | `(rho, theta)` |
//! | [`Sim3`] | similarities of space (`s R p + t`) | `(rho, theta, sigma = log s)` |
//! | [`SE23`] | extended poses `(R, p, v)` | `(rho, theta, nu)` |
//! | [`Rigid`] | a rotation with `K` columns (SE_K(3); SE(2), SE(3), SE_2(3) are its instances) | `(rho_1, theta, rho_2, ..)` |
//!
//! The rigid-motion groups follow manif's coordinates and right-perturbation
//! convention (Sim(3) Sophus's) and convert to and from nalgebra's
//! `UnitComplex`, `Rotation2/3`, `UnitQuaternion`, `Isometry2/3` and
//! `Similarity3`.
//!
//! For a whole mesh at once, [`batch`] stores `GT^N` as struct-of-arrays and
//! runs exp and log in SIMD kernels chosen at run time (AVX-512, AVX2).
//!
//! Every `exp` and `log` is closed form, with small-argument series only where
//! the closed form is singular or cancels; thresholds are per scalar type
//! ([`Real`]), and `f32` and `f64` both work. Distances use the paper's
//! Frobenius metric by default ([`Metric`]).
//!
//! Every group speaks manif's vocabulary: `rplus`/`rminus`/`lplus`/`lminus`,
//! and the value of each operation together with its right-perturbation
//! Jacobians (`compose_with_jacobians`, `log_with_jacobian`,
//! `act_with_jacobians`, ...; see [`LieGroup`]), which products and powers
//! assemble block-diagonally from their factors.
//!
//! The `testing` feature exports the group-law suite and proptest strategies
//! ([`testing`]), which run on every group of this crate and on a user's own.
//! The `serde` feature derives `Serialize`/`Deserialize` for the elements
//! (tangents are nalgebra vectors, serialized through nalgebra's
//! `serde-serialize`); JSON round-trips are exact. Deserialized elements are
//! unchecked, like the `*_unchecked` constructors: call
//! [`LieGroup::validate`] on untrusted input.
//!
//! # Example
//!
//! ```
//! use approx::assert_relative_eq;
//! use lie_groups::{GT, LieGroup, LieGroupExt};
//! use nalgebra::Vector6;
//!
//! let a = GT::exp(&Vector6::new(0.1, 0.2, 0.3, 0.1, -0.2, 0.05));
//! let b = GT::exp(&Vector6::new(-0.3, 0.1, 0.0, 0.4, 0.2, -0.1));
//! let path: Vec<GT> = (0..=4).map(|k| a.interpolate(&b, k as f64 / 4.0)).collect();
//! assert_relative_eq!(path[4].matrix(), b.matrix(), epsilon = 1e-13);
//! assert_relative_eq!(a.distance(&path[1]), a.distance(&b) / 4.0, epsilon = 1e-13);
//! ```

pub mod batch;
mod closed_forms;
mod error;
mod factored;
mod ga;
mod group;
mod gs;
mod gt;
mod linear;
mod metric;
mod power;
mod product;
mod real;
mod rigid;
mod rn;
mod se2;
mod se23;
mod se3;
mod sim3;
mod so2;
mod so3;
mod vocabulary;

#[cfg(feature = "testing")]
pub mod testing;

pub use closed_forms::ClosedForms;
pub use error::LieError;
pub use factored::Factored;
pub use ga::GA;
pub use group::{FixedLieGroup, LieGroup};
pub use gs::GS;
pub use gt::GT;
pub use linear::{DenseMatrix, PointCoordinates, SquareMatrix, TangentVector};
pub use metric::{FrobeniusMetric, Metric};
pub use power::Power;
pub use product::Product;
pub use real::Real;
pub use rigid::{LinearAction, MotionNames, Rigid, RotationGroup};
pub use rn::Rn;
pub use se2::SE2;
pub use se3::SE3;
pub use se23::SE23;
pub use sim3::Sim3;
pub use so2::SO2;
pub use so3::SO3;
pub use vocabulary::LieGroupExt;

/// Every trait of the crate, for a glob import: `use lie_groups::prelude::*;`.
pub mod prelude {
    pub use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieGroup, LieGroupExt};
}
