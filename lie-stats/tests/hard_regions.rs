//! The mean and PGA where they are hard: relative rotations near `pi`
//! (the log's symmetric-part branch, beyond `cos theta = -1/2`), checked
//! against closed forms and the mean's own balance condition
//! `sum_i w_i log(mu^-1 g_i) = 0`, not against another path of the same
//! algorithm.

use lie_groups::SO3;
use lie_groups::prelude::*;
use lie_stats::{MeanOptions, Pga, PgaOptions, karcher_mean};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

/// The mean's stopping tolerance here (an update norm, in the metric).
const TOLERANCE: f64 = 1e-13;

/// Relative accuracy of one `exp`, `log` or product of the lie-groups
/// kernels over the whole angle range (its reference sweep's bound).
const KERNEL: f64 = 1e-13;

fn unit(theta: f64, phi: f64) -> Vector3<f64> {
    Vector3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// The Frobenius norm of an so(3) tangent (`sqrt(2)` times its length).
fn metric_norm(x: &Vector3<f64>) -> f64 {
    2f64.sqrt() * x.norm()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Two rotations `a` and `a exp(angle n)` with the angle up to within
    /// 1e-9 of `pi`: their weighted mean is `a exp(w angle n)` (the
    /// geodesic), and the relative logs from it, of angles `w angle` and
    /// `(1 - w) angle` (up to `0.99 pi`: both branches of the log), balance.
    ///
    /// Both points lie on one geodesic through the start `a`, where the logs
    /// are exactly linear in the position: the first update is
    /// `w log(a^-1 b)` and lands on the mean, the second is rounding and
    /// stops. So the distance to the closed form is the rounding of that
    /// first step (one log of `angle`, one exp and one product, each within
    /// `KERNEL` relative: at most `3 KERNEL angle` in angle, `sqrt(2)` times
    /// that in distance) plus the last update (at most `TOLERANCE`). The
    /// balance at the returned mean is then at most the weighted sum of the
    /// logs' changes, each log's differential of norm at most
    /// `(t/2)/sin(t/2) < pi/2` at angle `t < pi` (`J^-1`'s largest singular
    /// value) times the mean's error, plus each log's own rounding.
    #[test]
    fn two_rotations_nearly_opposite_have_the_geodesic_mean_and_balance(
        start in proptest::array::uniform3(-2.0f64..2.0),
        (theta, phi) in (0.0f64..PI, 0.0f64..2.0 * PI),
        gap in prop_oneof![1e-9f64..1e-6, 1e-6f64..1e-3, 1e-3f64..1.0],
        w in 0.01f64..0.99,
    ) {
        let a = SO3::exp(&Vector3::from(start));
        let axis = unit(theta, phi);
        let angle = PI - gap;
        let b = a.compose(&SO3::exp(&(axis * angle)));
        let options = MeanOptions { tolerance: TOLERANCE, ..MeanOptions::default() };
        let mean = karcher_mean(&[a, b], Some(&[1.0 - w, w]), &options).unwrap().mean;
        let expected = a.compose(&SO3::exp(&(axis * (w * angle))));
        let d = mean.distance(&expected);
        let bound = TOLERANCE + 2f64.sqrt() * 3.0 * KERNEL * angle;
        prop_assert!(d <= bound, "distance {:e} > {:e}", d, bound);
        let inverse = mean.inverse();
        let balance = inverse.compose(&a).log() * (1.0 - w) + inverse.compose(&b).log() * w;
        let balance_bound = PI / 2.0 * d + 2f64.sqrt() * KERNEL * angle;
        prop_assert!(
            metric_norm(&balance) <= balance_bound,
            "balance {:e} > {:e}", metric_norm(&balance), balance_bound
        );
    }

    /// PGA of `n - 1` copies of `a` and one `b = a exp(angle n)`, the angle
    /// within 1e-9 of `pi`: the mean is `a exp(angle n / n)` and the logs at
    /// it are `-angle n / n` (`n - 1` times) and `(n - 1) angle n / n`, up to
    /// `0.83 pi` (the log's symmetric-part branch). So there is one
    /// component, `n` (unit in the Frobenius metric: `n / sqrt 2`), of
    /// population variance `2 angle^2 (n - 1) / n^2`, the rest vanish, and
    /// one component rebuilds `b`.
    ///
    /// The variance `(1/n) sum <x_i, v>^2` moves with the tangents by at most
    /// `2 sqrt(lambda) max |dx_i|` (Cauchy-Schwarz), and each tangent by the
    /// log's differential (at most `pi/2`) times the mean's error plus its
    /// own rounding: the mean's error as in the two-point test above.
    #[test]
    fn pga_of_a_nearly_opposite_outlier_has_the_closed_form_variance(
        start in proptest::array::uniform3(-2.0f64..2.0),
        (theta, phi) in (0.0f64..PI, 0.0f64..2.0 * PI),
        gap in prop_oneof![1e-9f64..1e-6, 1e-6f64..1e-3, 1e-3f64..1.0],
        n in 2usize..7,
    ) {
        let a = SO3::exp(&Vector3::from(start));
        let axis = unit(theta, phi);
        let angle = PI - gap;
        let b = a.compose(&SO3::exp(&(axis * angle)));
        let mut samples = vec![a; n - 1];
        samples.push(b);
        let options = PgaOptions {
            mean_options: MeanOptions { tolerance: TOLERANCE, ..MeanOptions::default() },
            ..PgaOptions::default()
        };
        let pga = Pga::fit(&samples, &options).unwrap().pga;
        let count = n as f64;
        let expected_mean = a.compose(&SO3::exp(&(axis * (angle / count))));
        let mean_error = pga.mean().distance(&expected_mean);
        prop_assert!(mean_error <= TOLERANCE + 2f64.sqrt() * 3.0 * KERNEL * angle);
        let lambda = 2.0 * angle * angle * (count - 1.0) / (count * count);
        let tangent_error = PI / 2.0 * mean_error + 2f64.sqrt() * KERNEL * angle;
        // And the eigensolver's backward error, a few eps of the total.
        let bound = 2.0 * lambda.sqrt() * tangent_error + 16.0 * f64::EPSILON * lambda;
        let eigenvalues = pga.eigenvalues();
        prop_assert!(
            (eigenvalues[0] - lambda).abs() <= bound,
            "{:e} against {:e} (bound {:e})", eigenvalues[0], lambda, bound
        );
        prop_assert!(eigenvalues[1..].iter().all(|l| l.abs() <= bound), "{:?}", eigenvalues);
        let direction = pga.components()[0].normalize();
        prop_assert!((direction.dot(&axis).abs() - 1.0).abs() <= tangent_error / lambda.sqrt());
        let rebuilt = pga.reconstruct(&b, 1).unwrap();
        prop_assert!(rebuilt.distance(&b) <= 2.0 * tangent_error + 2f64.sqrt() * 3.0 * KERNEL * angle);
    }
}
