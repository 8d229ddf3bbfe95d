//! Closed-form means of G_S and G_A (derived in docs/math.md, section 13).

use crate::StatsError;
use crate::mean::{check_samples, checked_mean, normalized_weights};
use lie_groups::{GA, GS, Real};

/// The mean of scales: the weighted geometric mean `exp(sum_i w_i ln s_i)`,
/// which is the Karcher mean of the abelian group G_S.
///
/// # Errors
/// [`StatsError`] for no samples, invalid samples or bad weights;
/// [`StatsError::InvalidInput`] for a mean beyond the floating-point range.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::GS;
/// let mean = lie_stats::gs_mean(&[GS::new(2.0)?, GS::new(8.0)?], None)?;
/// assert_relative_eq!(mean.scale(), 4.0, epsilon = 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn gs_mean<T: Real>(
    samples: &[GS<T>],
    weights: Option<&[T]>,
) -> Result<GS<T>, StatsError<GS<T>>> {
    check_samples(samples)?;
    let weights = normalized_weights::<GS<T>>(samples.len(), weights)?;
    let log = samples
        .iter()
        .zip(&weights)
        .fold(T::zero(), |acc, (s, &w)| acc + s.scale().ln() * w);
    checked_mean(GS::new_unchecked(log.exp()))
}

/// The exponential barycenter of G_A in closed form: `V` is the weighted
/// geometric mean of the `V_i`, and with `r_i = V_i / V` and
/// `g(r) = ln r/(r - 1)` (`g(1) = 1`),
/// `U = sum_i w_i U_i g(r_i) / sum_i w_i r_i g(r_i)`. It solves
/// `sum_i w_i log(mu^-1 p_i) = 0` exactly: the fixed point of the Karcher
/// iteration.
///
/// # Errors
/// [`StatsError`] for no samples, invalid samples or bad weights;
/// [`StatsError::InvalidInput`] for a mean beyond the floating-point range.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::prelude::*;
/// use lie_groups::GA;
/// let samples = [GA::new(1.0, 2.0)?, GA::new(-3.0, 0.5)?, GA::new(0.5, 1.0)?];
/// let mean = lie_stats::ga_mean(&samples, None)?;
/// let balance = samples.iter().fold(nalgebra::Vector2::zeros(), |s, p| s + mean.between(p).log());
/// assert_relative_eq!(balance, nalgebra::Vector2::zeros(), epsilon = 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn ga_mean<T: Real>(
    samples: &[GA<T>],
    weights: Option<&[T]>,
) -> Result<GA<T>, StatsError<GA<T>>> {
    check_samples(samples)?;
    let weights = normalized_weights::<GA<T>>(samples.len(), weights)?;
    let log_v = samples
        .iter()
        .zip(&weights)
        .fold(T::zero(), |acc, (a, &w)| acc + a.v().ln() * w);
    let v = log_v.exp();
    let (mut numerator, mut denominator) = (T::zero(), T::zero());
    for (a, &w) in samples.iter().zip(&weights) {
        let log_r = a.v().ln() - log_v;
        let (g, r_g) = log_ratio(log_r);
        numerator += w * a.u() * g;
        denominator += w * r_g;
    }
    checked_mean(GA::new_unchecked(numerator / denominator, v))
}

/// `g(r) = ln r / (r - 1)` and `r g(r)` given `ln r`, with the series near
/// `r = 1`, and `r g(r) = ln r / (1 - 1/r)` for `r > 1` so that a ratio
/// beyond the floating-point range still gives the finite `ln r`.
fn log_ratio<T: Real>(log_r: T) -> (T, T) {
    let r = log_r.exp();
    let d = r - T::one();
    if d.abs() < T::SMALL_V {
        let g = T::one() - d * (T::constant(0.5) - d / T::constant(3.0));
        (g, r * g)
    } else if r > T::one() {
        (log_r / d, log_r / (T::one() - T::one() / r))
    } else {
        let g = log_r / d;
        (g, r * g)
    }
}
