//! The named sample sets of the groups' numerically hard places: near the
//! identity, near a half turn, each side of every branch threshold of the
//! closed forms, and large magnitudes. [`Sampled::sample_set`] gives each
//! group's tangents of a set; the functions here give them as elements, and
//! [`LawSuite::for_sample_set`](super::LawSuite::for_sample_set) runs every
//! law on one set.
//!
//! # Example
//!
//! ```
//! use lie_groups::{LieGroup, SO3};
//! use lie_groups::testing::samples;
//! // Every rotation of the set turns by nearly pi.
//! assert!(samples::near_pi::<SO3<f64>>().iter().all(|r| r.log().norm() > 3.14));
//! ```

use super::Sampled;

/// A named set of hard places (see the module documentation).
///
/// # Example
///
/// ```
/// use lie_groups::testing::{SampleSet, Sampled};
/// assert!(lie_groups::GS::<f64>::sample_set(SampleSet::NearPi).is_empty());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SampleSet {
    /// At and near the identity: zero, subnormal and tiny tangents.
    NearZero,
    /// Rotation angles at and within `1e-6` to `1e-12` of `pi`, where the
    /// log's axis comes from the quaternion's largest pivot and `exp` stops
    /// being injective.
    NearPi,
    /// Each side of every branch threshold of `exp`, `log` and the Jacobians
    /// (the series constants of [`Real`](crate::Real), the switches of the
    /// log's pivot and of its arctangent's reduction, ...), and moderate
    /// values between them.
    Thresholds,
    /// Large magnitudes: far from the identity, below overflow.
    Large,
}

impl SampleSet {
    /// Every set, in the order the law suite checks them.
    pub const ALL: [SampleSet; 4] = [
        SampleSet::NearZero,
        SampleSet::NearPi,
        SampleSet::Thresholds,
        SampleSet::Large,
    ];
}

/// The elements `exp(x)` of the tangents `x` of one set.
///
/// # Example
///
/// ```
/// use lie_groups::testing::{samples, SampleSet};
/// assert!(!samples::elements::<lie_groups::GA<f64>>(SampleSet::Thresholds).is_empty());
/// ```
pub fn elements<G: Sampled>(set: SampleSet) -> Vec<G> {
    G::sample_set(set).iter().map(G::exp).collect()
}

/// The elements at and near the identity ([`SampleSet::NearZero`]).
///
/// # Example
///
/// ```
/// use lie_groups::{FixedLieGroup, SO3};
/// assert_eq!(lie_groups::testing::samples::near_zero::<SO3<f64>>()[0], SO3::identity());
/// ```
pub fn near_zero<G: Sampled>() -> Vec<G> {
    elements(SampleSet::NearZero)
}

/// The elements near a half turn ([`SampleSet::NearPi`]); empty for a group
/// without rotations.
///
/// # Example
///
/// ```
/// assert!(lie_groups::testing::samples::near_pi::<lie_groups::GA<f64>>().is_empty());
/// ```
pub fn near_pi<G: Sampled>() -> Vec<G> {
    elements(SampleSet::NearPi)
}

/// The elements each side of every branch threshold
/// ([`SampleSet::Thresholds`]).
///
/// # Example
///
/// ```
/// assert!(!lie_groups::testing::samples::thresholds::<lie_groups::SE3<f32>>().is_empty());
/// ```
pub fn thresholds<G: Sampled>() -> Vec<G> {
    elements(SampleSet::Thresholds)
}

/// The elements of large magnitude ([`SampleSet::Large`]).
///
/// # Example
///
/// ```
/// assert!(!lie_groups::testing::samples::large::<lie_groups::GS<f64>>().is_empty());
/// ```
pub fn large<G: Sampled>() -> Vec<G> {
    elements(SampleSet::Large)
}
