//! The statistics on the rigid-motion groups: the Karcher mean of SE(3)
//! samples against an independent iteration on 4x4 matrices, PGA on SE(3)
//! with known principal directions, geodesic paths, and the mean on SE(2),
//! Sim(3) and SE_2(3).

use approx::assert_relative_eq;
use lie_groups::{
    Factored, FixedLieGroup, LieGroup, LieGroupExt, Metric, SE2, SE3, SE23, SO3, Sim3,
};
use lie_stats::{MeanOptions, Pga, PgaOptions, geodesic_path, karcher_mean, total_variance};
use nalgebra::{Matrix4, SVector, Vector3, Vector6};

/// A deterministic spread of SE(3) samples: rotations up to about 0.9 rad
/// and translations up to about 2 around a fixed pose.
fn se3_samples(n: usize) -> Vec<SE3> {
    let mut numbers = lie_groups::testing::SplitMix64(11);
    let centre = SE3::exp(&Vector6::new(1.0, -2.0, 0.5, 0.3, -0.4, 1.2));
    (0..n)
        .map(|_| {
            let x = Vector6::from_fn(|i, _| {
                let scale = if i < 3 { 2.0 } else { 0.5 };
                scale * numbers.next_signed()
            });
            centre.compose(&SE3::exp(&x))
        })
        .collect()
}

/// The principal square root by the Denman-Beavers iteration.
fn sqrtm(m: &Matrix4<f64>) -> Matrix4<f64> {
    let (mut y, mut z) = (*m, Matrix4::identity());
    for _ in 0..60 {
        let y_inverse = y.try_inverse().unwrap();
        let z_inverse = z.try_inverse().unwrap();
        y = (y + z_inverse) * 0.5;
        z = (z + y_inverse) * 0.5;
    }
    y
}

/// The principal matrix logarithm by inverse scaling and squaring: square
/// roots until `|M - I| < 1/16`, then the Mercator series (terms below
/// 1e-20 after 20 of them), times `2^k`. Independent of every closed form
/// of `lie-groups`.
fn logm(m: &Matrix4<f64>) -> Matrix4<f64> {
    let mut a = *m;
    let mut squarings = 0;
    while (a - Matrix4::identity()).norm() > 1.0 / 16.0 {
        a = sqrtm(&a);
        squarings += 1;
    }
    let d = a - Matrix4::identity();
    let mut power = d;
    let mut sum = Matrix4::zeros();
    for k in 1..=24 {
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        sum += power * (sign / k as f64);
        power *= d;
    }
    sum * 2f64.powi(squarings)
}

/// The Karcher mean of SE(3) samples from `lie_stats` against the same fixed
/// point `M <- M expm(mean_i logm(M^-1 P_i))` computed on 4x4 matrices with
/// Pade's `expm` and the `logm` above.
#[test]
fn se3_karcher_mean_matches_an_independent_matrix_iteration() {
    let samples = se3_samples(25);
    let result = karcher_mean(&samples, None, &MeanOptions::default()).unwrap();
    let matrices: Vec<Matrix4<f64>> = samples.iter().map(LieGroup::matrix).collect();
    let mut mean = matrices[0];
    for _ in 0..100 {
        let inverse = mean.try_inverse().unwrap();
        let step = matrices
            .iter()
            .map(|p| logm(&(inverse * p)))
            .fold(Matrix4::zeros(), |acc, l| acc + l)
            / matrices.len() as f64;
        mean *= step.exp();
        if step.norm() < 1e-14 {
            break;
        }
    }
    // Both iterations stop at a gradient norm near 1e-10 (the lie_stats
    // tolerance); the fixed point moves by about that much.
    assert_relative_eq!(result.mean.matrix(), mean, epsilon = 1e-9);
    // The mean is the exponential barycenter: the logs sum to zero there.
    let inverse = result.mean.inverse();
    let gradient: Vector6<f64> = samples.iter().map(|p| inverse.compose(p).log()).sum();
    assert!(gradient.norm() / samples.len() as f64 <= 1e-9);
}

/// Two Frobenius-orthonormal directions of se(3) (weights 1 on `rho`, 2 on
/// `theta`).
fn directions() -> (Vector6<f64>, Vector6<f64>) {
    let r = std::f64::consts::FRAC_1_SQRT_2;
    (
        Vector6::new(0.6, 0.0, 0.0, 0.0, 0.0, 0.8 * r),
        Vector6::new(0.0, 0.6, 0.0, 0.8 * r, 0.0, 0.0),
    )
}

fn frobenius_dot(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    (0..6)
        .map(|i| if i < 3 { 1.0 } else { 2.0 } * a[i] * b[i])
        .sum()
}

/// PGA on SE(3) samples `mu exp(a v1 + b v2)` in symmetric pairs (so that
/// `mu` is their Karcher mean) with uncorrelated `a`, `b`: the components
/// are `v1` and `v2`, the eigenvalues the mean squares of `a` and `b`, and
/// two components reconstruct every sample.
#[test]
fn se3_pga_recovers_known_directions() {
    let mu = SE3::exp(&Vector6::new(-1.0, 0.5, 2.0, 0.7, 0.1, -0.9));
    let (v1, v2) = directions();
    let coefficients = [(0.9, 0.0), (0.0, 0.3), (0.6, 0.2), (0.6, -0.2)];
    let samples: Vec<SE3> = coefficients
        .iter()
        .flat_map(|&(a, b)| [(a, b), (-a, -b)])
        .map(|(a, b)| mu.compose(&SE3::exp(&(v1 * a + v2 * b))))
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    assert_relative_eq!(pga.mean().matrix(), mu.matrix(), epsilon = 1e-10);
    let count = samples.len() as f64;
    let a2: f64 = coefficients.iter().map(|c| 2.0 * c.0 * c.0).sum::<f64>() / count;
    let b2: f64 = coefficients.iter().map(|c| 2.0 * c.1 * c.1).sum::<f64>() / count;
    let eigenvalues = pga.eigenvalues();
    // Whatever the normalization (n or n - 1), the ratio and the sum hold.
    assert_relative_eq!(eigenvalues[0] / eigenvalues[1], a2 / b2, epsilon = 1e-8);
    // And the values: the population variances (1/n) sum a_i^2 = 1.53/4 and
    // (1/n) sum b_i^2 = 0.17/4 (v1 and v2 are unit in the metric). The
    // variance (1/n) sum <x_i, v>^2 moves with the tangents by at most
    // 2 sqrt(lambda) max |dx_i| (Cauchy-Schwarz); each tangent moves with the
    // mean's error d by J^-1 = ad/(1 - exp(-ad)) (norm at most
    // 1 + z/2 + z^2/12 + ... < 2.5 for |ad_x| <= 2 |x| <= 1.9) plus its own
    // rounding (1e-13 relative, the kernels' sweep); the eigensolver adds a
    // few eps of the total. An n - 1 normalization (x 8/7) or a metric
    // weight of 1 on theta fails by far more.
    assert!((a2 - 0.3825).abs() <= 4.0 * f64::EPSILON && (b2 - 0.0425).abs() <= f64::EPSILON);
    let d = pga.mean().distance(&mu);
    let largest = coefficients
        .iter()
        .map(|c| c.0.hypot(c.1))
        .fold(0.0, f64::max);
    let tangent_error = 2.5 * d + 1e-13 * largest;
    for (value, expected) in eigenvalues[..2].iter().zip([0.3825f64, 0.0425]) {
        let bound = 2.0 * expected.sqrt() * tangent_error + 16.0 * f64::EPSILON * 0.425;
        assert!(
            (value - expected).abs() <= bound,
            "{value} against {expected} (bound {bound:e}, mean off by {d:e})"
        );
    }
    let total = total_variance(pga.mean(), &samples, &Metric::frobenius()).unwrap();
    assert_relative_eq!(
        eigenvalues[0] + eigenvalues[1],
        pga.total_variance(),
        epsilon = 1e-9
    );
    assert!(eigenvalues[2..].iter().all(|&l| l.abs() < 1e-9 * total));
    let components = pga.components();
    assert_relative_eq!(
        frobenius_dot(&components[0], &v1).abs(),
        1.0,
        epsilon = 1e-8
    );
    assert_relative_eq!(
        frobenius_dot(&components[1], &v2).abs(),
        1.0,
        epsilon = 1e-8
    );
    for p in &samples {
        assert!(pga.reconstruct(p, 2).unwrap().distance(p) < 1e-9);
    }
}

/// The geodesic path between two poses is the screw motion
/// `A expm(t logm(A^-1 B))`, at constant speed.
#[test]
fn se3_geodesic_path_is_the_screw_motion() {
    let a = SE3::exp(&Vector6::new(1.0, 2.0, -1.0, 0.2, 0.3, -0.1));
    let b = SE3::exp(&Vector6::new(-2.0, 0.5, 3.0, -1.0, 1.5, 0.5));
    let ts = [0.0, 0.25, 0.5, 1.0, 1.5];
    let path = geodesic_path(&a, &b, &ts).unwrap();
    let (ma, mb) = (a.matrix(), b.matrix());
    let direction = logm(&(ma.try_inverse().unwrap() * mb));
    let d = a.distance(&b);
    for (&t, p) in ts.iter().zip(&path) {
        assert_relative_eq!(p.matrix(), ma * (direction * t).exp(), epsilon = 1e-12);
        assert_relative_eq!(a.distance(p), t * d, epsilon = 1e-12);
    }
}

/// The mean's fixed point on the other new groups: the weighted logs about
/// the mean sum to zero.
fn mean_is_a_barycenter<G: LieGroupExt<Scalar = f64> + Factored>(samples: &[G])
where
    G::Tangent: std::iter::Sum,
{
    use lie_groups::TangentVector;
    let result = karcher_mean(samples, None, &MeanOptions::default()).unwrap();
    let inverse = result.mean.inverse();
    let gradient: G::Tangent = samples.iter().map(|p| inverse.compose(p).log()).sum();
    let norm: f64 = gradient
        .as_slice()
        .iter()
        .map(|c| c * c)
        .sum::<f64>()
        .sqrt();
    assert!(norm / samples.len() as f64 <= 1e-9, "{norm}");
}

#[test]
fn means_on_se2_sim3_and_se23() {
    let mut numbers = lie_groups::testing::SplitMix64(5);
    let mut next = || numbers.next_signed();
    let se2: Vec<SE2> = (0..12)
        .map(|_| SE2::exp(&Vector3::new(2.0 * next(), 2.0 * next(), next())))
        .collect();
    mean_is_a_barycenter(&se2);
    let sim3: Vec<Sim3> = (0..12)
        .map(|_| Sim3::exp(&SVector::<f64, 7>::from_fn(|_, _| 0.7 * next())))
        .collect();
    mean_is_a_barycenter(&sim3);
    let se23: Vec<SE23> = (0..12)
        .map(|_| SE23::exp(&SVector::<f64, 9>::from_fn(|_, _| 0.7 * next())))
        .collect();
    mean_is_a_barycenter(&se23);
    // A pure rotation subgroup: the SE(3) mean of rotations about the origin
    // is the SO(3) mean, with zero translation.
    let rotations: Vec<SO3> = (0..6)
        .map(|k| SO3::exp(&Vector3::new(0.1 * k as f64, -0.2, 0.3)))
        .collect();
    let poses: Vec<SE3> = rotations
        .iter()
        .map(|r| SE3::new_unchecked(*r, Vector3::zeros()))
        .collect();
    let so3_mean = karcher_mean(&rotations, None, &MeanOptions::default())
        .unwrap()
        .mean;
    let se3_mean = karcher_mean(&poses, None, &MeanOptions::default())
        .unwrap()
        .mean;
    assert_relative_eq!(
        *se3_mean.rotation().as_matrix(),
        *so3_mean.as_matrix(),
        epsilon = 1e-10
    );
    assert_relative_eq!(se3_mean.translation().norm(), 0.0, epsilon = 1e-12);
    assert_eq!(SE3::<f64>::identity().dim(), 6);
}
