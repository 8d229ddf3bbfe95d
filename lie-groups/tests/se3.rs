//! SE(3) and SE_2(3), the motions over SO(3): manif's action values,
//! Sophus's elements (rotations by exactly pi among them) and tangents, the
//! Jacobians against an independent series each side of the thresholds,
//! exp and log near 0 and pi, the small-angle inverse Jacobians, the
//! nalgebra conversions and the action Jacobians.

mod common;

use approx::assert_relative_eq;
use common::{
    act_point, assert_matrix_close, check_act_jacobians, check_jacobians_against_series, dense,
    near_zero_and_pi_angles, threshold_angles, threshold_axis,
};
use lie_groups::{ClosedForms, LieGroup, LieGroupExt, SE3, SE23, SO3};
use nalgebra::{DMatrix, Isometry3, Matrix6, Rotation3, SVector, Vector3, Vector6};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// manif's `test/se3/gtest_se3.cpp` (TEST_SE3_ACT): `SE3d(x, y, z, roll,
/// pitch, yaw)`, the rotation `Rz(yaw) Ry(pitch) Rx(roll)`.
#[test]
fn manif_se3_act_values() {
    let pose = |t: [f64; 3], roll: f64, pitch: f64, yaw: f64| {
        let r = Rotation3::from_euler_angles(roll, pitch, yaw);
        SE3::new(SO3::from_rotation3(&r).unwrap(), Vector3::from(t)).unwrap()
    };
    let p = Vector3::new(1.0, 1.0, 1.0);
    let a = pose([1.0, 1.0, 1.0], PI, FRAC_PI_2, FRAC_PI_4).act(&p);
    assert_relative_eq!(a, Vector3::new(1.0, -0.414213562373, 0.0), epsilon = 1e-12);
    let b = pose([-1.0, -1.0, -1.0], FRAC_PI_4, -FRAC_PI_2, -PI).act(&p);
    assert_relative_eq!(b, Vector3::new(0.414213562373, -1.0, 0.0), epsilon = 1e-12);
}

fn se3_from(w: [f64; 3], t: [f64; 3]) -> SE3 {
    SE3::new(SO3::exp(&Vector3::from(w)), Vector3::from(t)).unwrap()
}

/// The elements of Sophus's `test/core/test_se3.cpp`, among them rotations
/// by exactly pi and pi rotations conjugated by others (where Sophus's log
/// once lost the axis: the regression case).
fn sophus_se3_elements() -> Vec<SE3> {
    let pi_x = se3_from([PI, 0.0, 0.0], [0.0; 3]);
    vec![
        se3_from([0.2, 0.5, 0.0], [0.0, 0.0, 0.0]),
        se3_from([0.2, 0.5, -1.0], [10.0, 0.0, 0.0]),
        se3_from([0.0, 0.0, 0.0], [0.0, 100.0, 5.0]),
        se3_from([0.0, 0.0, 0.00001], [0.0, 0.0, 0.0]),
        se3_from([0.0, 0.0, 0.00001], [0.0, -0.00000001, 0.0000000001]),
        se3_from([0.0, 0.0, 0.00001], [0.01, 0.0, 0.0]),
        se3_from([PI, 0.0, 0.0], [4.0, -5.0, 0.0]),
        se3_from([0.2, 0.5, 0.0], [0.0; 3])
            .compose(&pi_x)
            .compose(&se3_from([-0.2, -0.5, -0.0], [0.0; 3])),
        se3_from([0.3, 0.5, 0.1], [2.0, 0.0, -7.0])
            .compose(&pi_x)
            .compose(&se3_from([-0.3, -0.5, -0.1], [0.0, 6.0, 0.0])),
    ]
}

/// The tangents of Sophus's `test/core/test_se3.cpp` (`(upsilon, omega)`, the
/// order used here), including rotation vectors far beyond pi.
const SOPHUS_SE3_TANGENTS: [[f64; 6]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 1.0, 0.0, 0.0],
    [0.0, -5.0, 10.0, 0.0, 0.0, 0.0],
    [-1.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    [20.0, -1.0, 0.0, -1.0, 1.0, 0.0],
    [30.0, 5.0, -1.0, 20.0, -1.0, 0.0],
];

#[test]
fn sophus_se3_elements_survive_log_and_exp_including_near_pi() {
    for (i, g) in sophus_se3_elements().iter().enumerate() {
        let x = g.log();
        // exp(log g) = g to rounding: the translation's J_l^-1 at pi has norm
        // about pi^2/4, so a few hundred ulps of |t|.
        let back = SE3::exp(&x);
        assert_matrix_close(
            &DMatrix::from_column_slice(4, 4, back.matrix().as_slice()),
            &DMatrix::from_column_slice(4, 4, g.matrix().as_slice()),
            1e-13,
            &format!("Sophus SE(3) element {i}"),
        );
        let angle = Vector3::new(x[3], x[4], x[5]).norm();
        assert!(angle <= PI * (1.0 + 1e-15), "element {i}: angle {angle}");
    }
    // The same in f32, to its precision (about 20 ulps of 100).
    for (i, g) in sophus_se3_elements().iter().enumerate() {
        let g32 = SE3::new_unchecked(
            SO3::from_matrix_unchecked(g.rotation().as_matrix().map(|c| c as f32)),
            g.translation().map(|c| c as f32),
        );
        let back = SE3::exp(&g32.log()).matrix().map(f64::from);
        let m = g.matrix();
        let error = (back - m).norm() / m.norm().max(1.0);
        assert!(error < 2e-6, "f32 Sophus element {i}: {error:e}");
    }
}

/// Closed-form exp against nalgebra's Pade `expm` of the algebra element
/// (independent of every closed form here), on the peers' tangents; the
/// tolerance grows with `|hat x|` as Pade's scaling-and-squaring error does.
#[test]
fn sophus_tangents_against_pade() {
    for x in SOPHUS_SE3_TANGENTS {
        let x = Vector6::from(x);
        let hat = SE3::hat(&x);
        let tol = 1e-14 * (1.0 + hat.norm());
        assert_matrix_close(
            &dense(&SE3::exp(&x).matrix()),
            &dense(&hat.exp()),
            tol,
            "SE(3)",
        );
    }
}

/// Each side of every series threshold, the Jacobians of SE(3) and SE_2(3)
/// against the independent series.
#[test]
fn jacobians_each_side_of_the_thresholds() {
    for angle in threshold_angles() {
        let w = threshold_axis() * angle;
        let x = Vector6::new(0.7, -1.3, 0.4, w[0], w[1], w[2]);
        check_jacobians_against_series::<SE3>(&x, "SE(3)");
        let x9 = SVector::<f64, 9>::from_column_slice(&[
            0.7, -1.3, 0.4, w[0], w[1], w[2], -0.2, 0.9, 1.1,
        ]);
        check_jacobians_against_series::<SE23>(&x9, "SE_2(3)");
    }
}

/// exp and log each side of the thresholds and near pi, as round trips.
#[test]
fn exp_and_log_near_zero_and_pi() {
    for angle in near_zero_and_pi_angles() {
        for sign in [1.0, -1.0] {
            let w = Vector3::new(1.0, 2.0, -0.5).normalize() * (sign * angle);
            let x6 = Vector6::new(0.3, -0.2, 5.0, w[0], w[1], w[2]);
            // Near pi the log's translation carries J_l^-1 (norm ~ pi^2/4) and
            // the axis error of a 1e-12 margin: a few hundred ulps.
            assert_relative_eq!(SE3::exp(&x6).log(), x6, epsilon = 1e-12);
        }
    }
}

/// manif's small-angle `ljacinv` once had the wrong sign of its `[w]x / 2`
/// term: the left and right inverse Jacobians of SE(3) must be the inverses
/// of its own Jacobians on each side of the series threshold (the sign on
/// the rotation block itself is checked in `so3.rs`).
#[test]
fn small_angle_inverse_jacobians_invert_the_jacobians() {
    for angle in [1e-5, 1e-3 * (1.0 - 1e-6), 0.1] {
        let x = Vector6::new(1.0, 2.0, 3.0, 0.0, 0.0, angle);
        let left = SE3::left_jacobian(&x) * SE3::left_jacobian_inverse(&x).unwrap();
        let right = SE3::right_jacobian(&x) * SE3::right_jacobian_inverse(&x).unwrap();
        assert_relative_eq!(left, Matrix6::identity(), epsilon = 1e-14);
        assert_relative_eq!(right, Matrix6::identity(), epsilon = 1e-14);
    }
}

#[test]
fn conversions_round_trip_and_act_as_nalgebra() {
    let iso3 = Isometry3::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.3, 2.0, -1.0));
    let g = SE3::from_isometry3(&iso3).unwrap();
    assert_relative_eq!(g.to_isometry3(), iso3, epsilon = 1e-14);
    assert_relative_eq!(g.matrix(), iso3.to_homogeneous(), epsilon = 1e-14);
    let p = nalgebra::Point3::from(act_point());
    assert_relative_eq!(g.act(&p.coords), (iso3 * p).coords, epsilon = 1e-14);
}

#[test]
fn action_jacobians() {
    let p = act_point();
    check_act_jacobians(
        &SE3::exp(&Vector6::new(1.0, 2.0, -3.0, 0.4, -1.1, 2.0)),
        &p,
        "SE(3)",
    );
    let x9 = SVector::<f64, 9>::from_column_slice(&[1.0, 2.0, -3.0, 0.4, -1.1, 2.0, 0.3, 0.2, 0.1]);
    check_act_jacobians(&SE23::exp(&x9), &p, "SE_2(3)");
}
