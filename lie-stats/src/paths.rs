//! Geodesic paths, distance matrices and the total variance.

use crate::StatsError;
use crate::mean::{check_given, check_samples};
use lie_groups::{Factored, LieGroupExt, Metric, Real};
use nalgebra::{ComplexField, DMatrix};
use num_traits::Zero;

/// The group geodesic `a exp(t log(a^-1 b))` at each `t` (outside `[0, 1]`
/// it extrapolates).
///
/// # Errors
/// [`StatsError::InvalidSample`] for an invalid end (index 0 for `a`, 1 for
/// `b`), [`StatsError::DimensionMismatch`] for ends of different sizes,
/// [`StatsError::InvalidInput`] for a non-finite `t` or a point beyond the
/// floating-point range (far extrapolation), naming the `t`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::GS;
/// let path = lie_stats::geodesic_path(&GS::new(1.0)?, &GS::new(4.0)?, &[0.0, 0.5, 1.0, 1.5])?;
/// assert_relative_eq!(path[1].scale(), 2.0, epsilon = 1e-15);
/// assert_relative_eq!(path[3].scale(), 8.0, epsilon = 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn geodesic_path<G: LieGroupExt + Factored>(
    a: &G,
    b: &G,
    ts: &[G::Scalar],
) -> Result<Vec<G>, StatsError<G>> {
    check_samples(&[a.clone(), b.clone()])?;
    let direction = a.between(b).log();
    ts.iter()
        .enumerate()
        .map(|(k, &t)| {
            let point = a.compose(&G::exp(&(direction.clone() * t)));
            match point.validate() {
                Ok(()) if t.is_finite() => Ok(point),
                _ => Err(StatsError::InvalidInput(format!(
                    "t[{k}] = {t} gives no valid point of the geodesic"
                ))),
            }
        })
        .collect()
}

/// The symmetric matrix of pairwise distances `d(p_i, p_j)` in `metric`
/// (rows in parallel).
///
/// # Errors
/// [`StatsError::InvalidSample`] or [`StatsError::DimensionMismatch`] naming
/// the first bad sample, [`StatsError::InvalidInput`] for a distance beyond
/// the floating-point range; no samples give an empty matrix.
///
/// # Example
///
/// ```
/// use lie_groups::{GS, Metric};
/// let samples = [GS::new(1.0)?, GS::new(std::f64::consts::E)?];
/// let d = lie_stats::pairwise_distances(&samples, &Metric::frobenius())?;
/// assert!((d[(0, 1)] - 1.0).abs() < 1e-15 && d[(1, 0)] == d[(0, 1)] && d[(0, 0)] == 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn pairwise_distances<G: LieGroupExt + Factored>(
    samples: &[G],
    metric: &Metric<G::Scalar>,
) -> Result<DMatrix<G::Scalar>, StatsError<G>> {
    let n = samples.len();
    if n > 0 {
        check_samples(samples)?;
    }
    let row = |i: usize| -> Vec<G::Scalar> {
        (0..n)
            .map(|j| {
                if j > i {
                    samples[i].distance_with(&samples[j], metric)
                } else {
                    G::Scalar::zero()
                }
            })
            .collect()
    };
    #[cfg(feature = "parallel")]
    let rows: Vec<Vec<G::Scalar>> = {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(row).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let rows: Vec<Vec<G::Scalar>> = (0..n).map(row).collect();
    if let Some((i, _)) = rows
        .iter()
        .enumerate()
        .find(|(_, row)| row.iter().any(|d| !d.is_finite()))
    {
        return Err(StatsError::InvalidInput(format!(
            "a distance from sample {i} overflows the floating-point range"
        )));
    }
    Ok(DMatrix::from_fn(n, n, |i, j| {
        if j > i { rows[i][j] } else { rows[j][i] }
    }))
}

/// The total variance `sum_i d(mean, p_i)^2 / n` in `metric` (0 for no samples).
///
/// # Errors
/// [`StatsError::InvalidSample`] or [`StatsError::DimensionMismatch`] naming
/// the first bad sample, [`StatsError::InvalidOption`] for an invalid mean,
/// [`StatsError::InvalidInput`] when the sum overflows.
///
/// # Example
///
/// ```
/// use lie_groups::{GS, Metric};
/// let samples = [GS::new(0.5)?, GS::new(2.0)?];
/// let v = lie_stats::total_variance(&GS::new(1.0)?, &samples, &Metric::frobenius())?;
/// assert!((v - 2f64.ln().powi(2)).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn total_variance<G: LieGroupExt + Factored>(
    mean: &G,
    samples: &[G],
    metric: &Metric<G::Scalar>,
) -> Result<G::Scalar, StatsError<G>> {
    check_given(mean, samples.first().map_or(mean.dim(), G::dim), "mean")?;
    if samples.is_empty() {
        return Ok(G::Scalar::zero());
    }
    check_samples(samples)?;
    let sum = samples.iter().fold(G::Scalar::zero(), |acc, p| {
        let d = mean.distance_with(p, metric);
        acc + d * d
    });
    if !sum.is_finite() {
        return Err(StatsError::InvalidInput(
            "the squared distances overflow the floating-point range".into(),
        ));
    }
    Ok(sum / G::Scalar::constant(samples.len() as f64))
}
