//! Geodesic paths, distance matrices and the total variance.

use lie_groups::{LieGroup, Metric, Real};
use nalgebra::DMatrix;
use num_traits::Zero;

/// The group geodesic `a exp(t log(a^-1 b))` at each `t` (outside `[0, 1]`
/// it extrapolates).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::GS;
/// let path = lie_stats::geodesic_path(&GS::new(1.0)?, &GS::new(4.0)?, &[0.0, 0.5, 1.0, 1.5]);
/// assert_relative_eq!(path[1].scale(), 2.0, epsilon = 1e-15);
/// assert_relative_eq!(path[3].scale(), 8.0, epsilon = 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn geodesic_path<G: LieGroup>(a: &G, b: &G, ts: &[G::Scalar]) -> Vec<G> {
    let direction = a.between(b).log();
    ts.iter()
        .map(|&t| a.compose(&G::exp(&(direction.clone() * t))))
        .collect()
}

/// The symmetric matrix of pairwise distances `d(p_i, p_j)` in `metric`
/// (rows in parallel).
///
/// # Example
///
/// ```
/// use lie_groups::{GS, Metric};
/// let samples = [GS::new(1.0)?, GS::new(std::f64::consts::E)?];
/// let d = lie_stats::pairwise_distances(&samples, &Metric::frobenius());
/// assert!((d[(0, 1)] - 1.0).abs() < 1e-15 && d[(1, 0)] == d[(0, 1)] && d[(0, 0)] == 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn pairwise_distances<G: LieGroup>(
    samples: &[G],
    metric: &Metric<G::Scalar>,
) -> DMatrix<G::Scalar> {
    let n = samples.len();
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
    DMatrix::from_fn(n, n, |i, j| if j > i { rows[i][j] } else { rows[j][i] })
}

/// The total variance `sum_i d(mean, p_i)^2 / n` in `metric` (0 for no samples).
///
/// # Example
///
/// ```
/// use lie_groups::{GS, Metric};
/// let samples = [GS::new(0.5)?, GS::new(2.0)?];
/// let v = lie_stats::total_variance(&GS::new(1.0)?, &samples, &Metric::frobenius());
/// assert!((v - 2f64.ln().powi(2)).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn total_variance<G: LieGroup>(
    mean: &G,
    samples: &[G],
    metric: &Metric<G::Scalar>,
) -> G::Scalar {
    if samples.is_empty() {
        return G::Scalar::zero();
    }
    let sum = samples.iter().fold(G::Scalar::zero(), |acc, p| {
        let d = mean.distance_with(p, metric);
        acc + d * d
    });
    sum / G::Scalar::constant(samples.len() as f64)
}
