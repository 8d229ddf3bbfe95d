//! The power group: per-factor results, identical on one thread and many.

use approx::assert_relative_eq;
use lie_groups::{GT, LieGroup, LieGroupExt, Power};
use nalgebra::{DVector, Vector6};

fn mesh_tangent(n: usize) -> DVector<f64> {
    DVector::from_fn(6 * n, |i, _| ((i * 7919) % 1000) as f64 / 500.0 - 1.0)
}

#[test]
fn large_powers_agree_with_factor_by_factor_maps() {
    // 5000 factors is above the parallel threshold.
    let n = 5000;
    let x = mesh_tangent(n);
    let y = mesh_tangent(n).map(|c| -0.5 * c);
    let (p, q) = (Power::<GT>::exp(&x), Power::<GT>::exp(&y));
    let pq = p.compose(&q);
    let inverse = p.inverse();
    let log = p.log();
    for i in [0, 1, 2047, 2048, 4999] {
        let xi = Power::<GT>::factor_tangent(&x, i);
        let yi = Power::<GT>::factor_tangent(&y, i);
        assert_eq!(p.factors()[i], GT::exp(&xi));
        assert_eq!(pq.factors()[i], GT::exp(&xi).compose(&GT::exp(&yi)));
        assert_eq!(inverse.factors()[i], GT::exp(&xi).inverse());
        let logi: Vector6<f64> = Power::<GT>::factor_tangent(&log, i);
        assert_eq!(logi, GT::exp(&xi).log());
        assert_relative_eq!(logi, xi, epsilon = 1e-14);
    }
}

#[test]
fn power_distance_is_the_root_sum_of_squares_of_factor_distances() {
    let x = mesh_tangent(40);
    let p = Power::<GT>::exp(&x);
    let q = Power::<GT>::identity(40);
    let squares: f64 = p
        .factors()
        .iter()
        .zip(q.factors())
        .map(|(a, b)| a.distance(b).powi(2))
        .sum();
    assert_relative_eq!(p.distance(&q), squares.sqrt(), epsilon = 1e-13);
}
