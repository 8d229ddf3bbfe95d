//! The group-law suite and proptest strategies (feature `testing`).
//!
//! [`LawSuite`] checks every law of [`LieGroup`](crate::LieGroup) (see its
//! `# Laws`) on samples of four kinds: random elements, `exp` of `N(0, 1)`
//! tangents, elements near the identity (`exp(1e-7 N(0, 1))`), and the group's
//! numerically hard places (angles near `pi`, `v` near 0, each side of every
//! series threshold). [`Sampled`] supplies those samples for the groups of this
//! crate; a user's own group needs only strategies, as in [`LawSuite::new`].
//!
//! # Example
//!
//! ```
//! use lie_groups::{GT, SO3};
//! use lie_groups::testing::LawSuite;
//!
//! LawSuite::<SO3<f64>>::for_group().with_cases(64).run().unwrap();
//! LawSuite::<GT<f32>>::for_group().with_cases(64).run().unwrap();
//! ```

mod laws;
mod sampled;
pub mod strategies;

pub use laws::{LawSuite, LawViolation, Tolerance};
pub use sampled::Sampled;
