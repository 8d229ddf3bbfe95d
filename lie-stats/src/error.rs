//! The typed errors of the statistics.

use thiserror::Error;

/// What went wrong in a statistic over samples of a group `G`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StatsError<G: std::fmt::Debug> {
    /// No samples were given.
    #[error("no samples")]
    Empty,
    /// Fewer samples than the statistic needs.
    #[error("{needed} samples needed, {found} given")]
    TooFewSamples {
        /// How many are needed.
        needed: usize,
        /// How many were given.
        found: usize,
    },
    /// A sample is not a valid, finite element.
    #[error("sample {index} is invalid: {source}")]
    InvalidSample {
        /// The sample's index.
        index: usize,
        /// What is wrong with it.
        source: lie_groups::LieError,
    },
    /// A sample differs in size from the first.
    #[error("sample {index} has dimension {found}, the first has {expected}")]
    DimensionMismatch {
        /// The sample's index.
        index: usize,
        /// The first sample's dimension.
        expected: usize,
        /// This sample's dimension.
        found: usize,
    },
    /// A weight is negative or not finite.
    #[error("weight {index} is {value} (weights must be finite and >= 0)")]
    BadWeight {
        /// The weight's index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The weights sum to zero.
    #[error("the weights sum to zero")]
    ZeroWeights,
    /// The weights are not one per sample.
    #[error("{found} weights for {expected} samples")]
    WeightCount {
        /// The number of samples.
        expected: usize,
        /// The number of weights.
        found: usize,
    },
    /// The mean iteration did not converge; the last estimate is kept.
    #[error(
        "the mean did not converge in {iterations} iterations: factor {worst_factor} still moves by {worst_update:e}"
    )]
    NotConverged {
        /// The last estimate.
        estimate: Box<G>,
        /// The iterations run.
        iterations: usize,
        /// The largest last update norm, over factors.
        worst_update: f64,
        /// The factor with that update.
        worst_factor: usize,
    },
    /// More components than the data has were asked for.
    #[error("{requested} components requested, {available} available")]
    TooManyComponents {
        /// The number requested.
        requested: usize,
        /// The most there are (`min(samples, dimension)`).
        available: usize,
    },
    /// An option is out of its range.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// A tangent vector or coefficient is not finite, or of the wrong size.
    #[error("{0}")]
    InvalidInput(String),
    /// The eigendecomposition failed.
    #[error("the eigendecomposition did not converge")]
    Eigendecomposition,
}
