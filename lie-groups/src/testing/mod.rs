//! The group-law suite and proptest strategies (feature `testing`).
//!
//! [`LawSuite`] checks every law of the layered traits (the `# Laws` of
//! [`LieGroup`](crate::LieGroup), [`ClosedForms`](crate::ClosedForms),
//! [`LieGroupExt`](crate::LieGroupExt),
//! [`FrobeniusMetric`](crate::FrobeniusMetric) and
//! [`Factored`](crate::Factored), one module each) on samples of four kinds: random elements, `exp` of `N(0, 1)`
//! tangents, elements near the identity (`exp(1e-7 N(0, 1))`), and the group's
//! numerically hard places, in named [`samples`] sets (near the identity,
//! angles near `pi`, each side of every branch threshold, large
//! magnitudes). [`Sampled`] supplies those samples for the groups of this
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

mod case;
mod failure;
mod jacobians;
mod laws;
mod layout;
mod sampled;
pub mod samples;
pub mod strategies;
mod suite;

pub use sampled::Sampled;
pub use samples::SampleSet;
pub use suite::{LawSuite, LawViolation, Tolerance};

/// A tiny deterministic generator (SplitMix64) for benchmarks and examples
/// that need many distinct inputs without a random-number dependency.
///
/// # Example
///
/// ```
/// let mut numbers = lie_groups::testing::SplitMix64(7);
/// let x = numbers.next_f64();
/// assert!((0.0..1.0).contains(&x));
/// assert_eq!(lie_groups::testing::SplitMix64(7).next_f64(), x);
/// ```
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next number, uniform in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next number, uniform in `[-1, 1)`.
    pub fn next_signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}
