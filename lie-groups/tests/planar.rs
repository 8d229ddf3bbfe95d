//! SO(2) and SE(2): manif's reference values, the Jacobians against an
//! independent series each side of the thresholds, exp and log near 0 and
//! pi, the nalgebra conversions and the action Jacobians.

mod common;

use approx::assert_relative_eq;
use common::{
    assert_matrix_close, check_jacobians_against_series, dense, near_zero_and_pi_angles,
    threshold_angles,
};
use lie_groups::{DenseMatrix, Factored, FixedLieGroup, LieGroup, LieGroupExt, SE2, SO2};
use nalgebra::{Isometry2, Rotation2, UnitComplex, Vector1, Vector2, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

fn se2(x: f64, y: f64, angle: f64) -> SE2 {
    SE2::new(SO2::from_angle(angle).unwrap(), Vector2::new(x, y)).unwrap()
}

/// manif's `test/se2/gtest_se2.cpp` (TEST_SE2_OP_COMPOSE, TEST_SE2_BETWEEN,
/// TEST_SE2_ACT), with `SE2d(x, y, angle)`.
#[test]
fn manif_se2_values() {
    let c = se2(1.0, 1.0, FRAC_PI_2).compose(&se2(2.0, 2.0, FRAC_PI_2));
    assert_relative_eq!(*c.translation(), Vector2::new(-1.0, 3.0), epsilon = 1e-15);
    assert_relative_eq!(c.rotation().angle(), PI, epsilon = 1e-15);
    let b = se2(1.0, 1.0, PI).between(&se2(2.0, 2.0, FRAC_PI_2));
    assert_relative_eq!(*b.translation(), Vector2::new(-1.0, -1.0), epsilon = 1e-15);
    assert_relative_eq!(b.rotation().angle(), -FRAC_PI_2, epsilon = 1e-15);
    let p = Vector2::new(1.0, 1.0);
    assert_relative_eq!(
        se2(1.0, 1.0, FRAC_PI_2).act(&p),
        Vector2::new(0.0, 2.0),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        se2(1.0, 1.0, -FRAC_PI_2).act(&p),
        Vector2::new(2.0, 0.0),
        epsilon = 1e-15
    );
    assert_eq!(SE2::identity().act(&p), p);
}

/// Each side of every series threshold, SE(2)'s Jacobians against the
/// independent series.
#[test]
fn se2_jacobians_each_side_of_the_thresholds() {
    for angle in threshold_angles() {
        check_jacobians_against_series::<SE2>(&Vector3::new(0.7, -1.3, angle), "SE(2)");
    }
}

/// exp and log each side of the thresholds and near pi, against Pade and
/// round trips.
#[test]
fn exp_and_log_near_zero_and_pi() {
    for angle in near_zero_and_pi_angles() {
        for sign in [1.0, -1.0] {
            let theta = sign * angle;
            let x = Vector3::new(0.3, -0.2, theta);
            assert_relative_eq!(SE2::exp(&x).log(), x, epsilon = 1e-14);
            assert_relative_eq!(
                SO2::exp(&Vector1::new(theta)).log()[0],
                theta,
                epsilon = 1e-15
            );
            assert_matrix_close(
                &dense(&SE2::exp(&x).matrix()),
                &dense(&SE2::hat(&x).exp()),
                1e-14,
                "SE(2)",
            );
        }
    }
    // At exactly pi SO(2) returns +pi for sin(pi) > 0 in floating point, and
    // both ends of the cut give the same element.
    let half_turn = SO2::exp(&Vector1::new(PI));
    assert_relative_eq!(half_turn.log()[0].abs(), PI, epsilon = 1e-15);
    assert_relative_eq!(half_turn.log_margin().unwrap().1, 0.0, epsilon = 1e-15);
}

#[test]
fn conversions_round_trip() {
    let iso2 = Isometry2::new(Vector2::new(1.0, -2.0), 2.5);
    assert_relative_eq!(
        SE2::from_isometry2(&iso2).unwrap().to_isometry2(),
        iso2,
        epsilon = 1e-15
    );
    let c = UnitComplex::new(-2.0);
    assert_relative_eq!(
        SO2::from_unit_complex(&c).unwrap().to_unit_complex(),
        c,
        epsilon = 1e-15
    );
    let r2 = Rotation2::new(3.0);
    assert_relative_eq!(
        SO2::from_rotation2(&r2).unwrap().to_rotation2(),
        r2,
        epsilon = 1e-15
    );
}

/// The action Jacobians with respect to the element against central
/// differences (right perturbation): `O(h^2)` truncation and `eps/h`
/// rounding, about 1e-9 at `h = 1e-6`.
#[test]
fn action_jacobians() {
    let h = 1e-6;
    let g = SE2::exp(&Vector3::new(1.0, -2.0, 2.5));
    let p2 = Vector2::new(0.5, -4.0);
    let (_, j_element, _) = g.act_with_jacobians(&p2);
    for j in 0..3 {
        let mut t = Vector3::zeros();
        t[j] = h;
        let d = (g.rplus(&t).act(&p2) - g.rplus(&-t).act(&p2)) / (2.0 * h);
        let column = j_element.to_dense().column(j).into_owned();
        assert_relative_eq!(Vector2::new(column[0], column[1]), d, epsilon = 1e-8);
    }
    let r = SO2::exp(&Vector1::new(2.0));
    let (_, j_r, _) = r.act_with_jacobians(&p2);
    let d = (r.rplus(&Vector1::new(h)).act(&p2) - r.rplus(&Vector1::new(-h)).act(&p2)) / (2.0 * h);
    assert_relative_eq!(Vector2::new(j_r[0], j_r[1]), d, epsilon = 1e-8);
}
