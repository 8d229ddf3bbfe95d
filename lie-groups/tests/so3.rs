//! SO(3): its exp and log near pi and at small angles, the sign
//! conventions of its Jacobians, and its conversions, at the cases peer
//! libraries test (Sophus) and the bugs they shipped (manif, Sophus,
//! nalgebra, Webots, pytorch3d, PointNetLK) as regression cases. The values
//! are facts taken from those projects (cited at each); the checks are this
//! crate's.

use approx::assert_relative_eq;
use lie_groups::testing::strategies::rotation_from_quaternion;
use lie_groups::testing::{LawSuite, Sampled};
use lie_groups::{ClosedForms, LieGroup, LieGroupExt, Real, SO3};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The SO(3) elements of Sophus's `test/core/test_so3.cpp` (strasdat/Sophus):
/// quaternions `(w, x, y, z)` at `w = 1e-12` (a half turn about y, less
/// 2e-12), at `w = -1` with a 1e-5 vector part (a tiny rotation written with
/// the negative scalar), exp of `(0.2, 0.5, 0)`, `(0.2, 0.5, -1)`, `0`,
/// `(0, 0, 1e-5)`, `(pi, 0, 0)`, and half turns conjugated by exp of
/// `(0.2, 0.5, 0)` and `(0.3, 0.5, 0.1)`.
fn sophus_elements() -> Vec<SO3<f64>> {
    let quaternion = |w: f64, x: f64, y: f64, z: f64| {
        let n = (w * w + x * x + y * y + z * z).sqrt();
        SO3::from_matrix_unchecked(rotation_from_quaternion(w / n, x / n, y / n, z / n))
    };
    let exp = |x: f64, y: f64, z: f64| SO3::exp(&Vector3::new(x, y, z));
    let half_turn = exp(PI, 0.0, 0.0);
    vec![
        quaternion(1e-12, 0.0, 1.0, 0.0),
        quaternion(-1.0, 1e-5, 0.0, 0.0),
        exp(0.2, 0.5, 0.0),
        exp(0.2, 0.5, -1.0),
        exp(0.0, 0.0, 0.0),
        exp(0.0, 0.0, 1e-5),
        half_turn,
        exp(0.2, 0.5, 0.0)
            .compose(&half_turn)
            .compose(&exp(-0.2, -0.5, 0.0)),
        exp(0.3, 0.5, 0.1)
            .compose(&half_turn)
            .compose(&exp(-0.3, -0.5, -0.1)),
    ]
}

/// The tangents of the same file: `0`, `e_x`, `e_y`, `(pi/2, pi/2, 0)`,
/// `(-1, 1, 0)`, and the long `(20, -1, 0)` and `(30, 5, -1)` (several turns).
fn sophus_tangents() -> Vec<Vector3<f64>> {
    vec![
        Vector3::zeros(),
        Vector3::x(),
        Vector3::y(),
        Vector3::new(PI / 2.0, PI / 2.0, 0.0),
        Vector3::new(-1.0, 1.0, 0.0),
        Vector3::new(20.0, -1.0, 0.0),
        Vector3::new(30.0, 5.0, -1.0),
    ]
}

#[test]
fn sophus_so3_cases_pass_every_law() {
    // The elements enter the suite as tangents (their logs), so every law,
    // the finite-difference Jacobians included, runs at each of them.
    let mut hard = SO3::<f64>::hard_tangents();
    hard.extend(sophus_elements().iter().map(SO3::log));
    hard.extend(sophus_tangents());
    let suite = LawSuite::<SO3<f64>>::for_group().with_hard_tangents(hard.clone());
    if let Err(violation) = suite.with_cases(64).run() {
        panic!("{violation}");
    }
    let hard32: Vec<Vector3<f32>> = hard.iter().map(|x| x.map(|c| c as f32)).collect();
    let suite = LawSuite::<SO3<f32>>::for_group().with_hard_tangents(hard32);
    if let Err(violation) = suite.with_cases(64).run() {
        panic!("{violation}");
    }
    for g in sophus_elements() {
        assert_relative_eq!(SO3::exp(&g.log()).matrix(), g.matrix(), epsilon = 1e-15);
    }
}

#[test]
fn sophus_316_log_and_its_jacobian_are_right_near_pi() {
    // Sophus issue #1 and PR #316: SO3::log mishandled the half turn (the
    // quaternion's w near 0), and its derivative there was wrong (zero
    // gradients under autodiff). Here: log accurate to a few ulps of pi, and
    // log_with_jacobian's J_r^-1(log R) against central differences
    // d/dt log(R exp(t e_j)) (step 1e-7, truncation ~1e-14, rounding
    // ~eps/1e-7 ~ 2e-9), as far from pi as the step allows.
    for axis in [
        Vector3::x(),
        Vector3::new(1.0, 1.0, 1.0).normalize(),
        Vector3::new(-0.3, 0.9, 0.1).normalize(),
    ] {
        for margin in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-9, 1e-12] {
            let w = axis * (PI - margin);
            let r = SO3::from_matrix_unchecked(quaternion_matrix(axis, PI - margin));
            let (log, jacobian) = r.log_with_jacobian().unwrap();
            assert!(
                (log - w).norm() <= 8.0 * f64::EPSILON * PI,
                "margin {margin}: {log}"
            );
            if margin > 1e-5 {
                let h = 1e-7;
                for j in 0..3 {
                    let step = Vector3::ith(j, h);
                    let fd = (r.rplus(&step).log() - r.rplus(&-step).log()) / (2.0 * h);
                    assert_relative_eq!(jacobian.column(j).into_owned(), fd, epsilon = 1e-7);
                }
            }
        }
    }
}

/// The rotation matrix of the unit quaternion `(cos(t/2), sin(t/2) n)`.
fn quaternion_matrix(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = (angle / 2.0).sin_cos();
    rotation_from_quaternion(c, s * axis[0], s * axis[1], s * axis[2])
}

#[test]
fn webots_2155_half_turn_has_the_documented_axis() {
    // Webots PR #2155 fixed its matrix-to-axis-angle conversion at pi on
    // this matrix, whose axis is (0, 1/sqrt 2, 1/sqrt 2) and angle pi.
    let r = SO3::from_matrix(Matrix3::new(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0)).unwrap();
    let half = std::f64::consts::FRAC_1_SQRT_2;
    assert_relative_eq!(r.log(), Vector3::new(0.0, half, half) * PI, epsilon = 1e-15);
}

#[test]
fn nalgebra_1382_axis_at_pi_is_found_about_every_axis() {
    // nalgebra issue #1382: Rotation3::axis takes the axis from the skew part
    // R - R^T, which vanishes at pi, so it returns None or noise there. Ours
    // reads it from the quaternion's largest pivot (a diagonal entry near
    // pi), where the skew part is not needed: exp(log R) = R at and
    // just below pi about general axes.
    for axis in [
        Vector3::y(),
        Vector3::new(1.0, 1.0, 0.0).normalize(),
        Vector3::new(1.0, -2.0, 0.5).normalize(),
        Vector3::new(-1e-3, 1.0, 2e-3).normalize(),
    ] {
        for angle in [PI, PI - 1e-15, PI - 1e-10] {
            let r = SO3::from_matrix_unchecked(quaternion_matrix(axis, angle));
            let w = r.log();
            assert_relative_eq!(w.norm(), angle, epsilon = 1e-14);
            assert!(w.normalize().dot(&axis).abs() > 1.0 - 1e-14, "{w}");
            assert_relative_eq!(SO3::exp(&w).matrix(), r.matrix(), epsilon = 1e-15);
        }
    }
}

#[test]
fn pytorch3d_188_and_pointnetlk_21_noisy_half_turns_have_a_log() {
    // pytorch3d issue #188: so3_log_map of this near-pi matrix (stored to 8
    // digits) returned [51.67, 149.47, 4244.75]. PointNetLK issue #21: its
    // so3.log of the second returned zero. Both are rotations by nearly pi,
    // orthonormal only to their digits: projected onto SO(3), their log is
    // a half turn's, and exp(log) returns the projection.
    let cases = [
        (
            Matrix3::new(
                -0.99970424,
                0.000973952,
                0.024300903,
                0.000737710,
                -0.99752367,
                0.070327967,
                0.024309222,
                0.070325091,
                0.99722791,
            ),
            1e-6,
        ),
        (
            Matrix3::new(
                -1.00000396,
                -9.55433245e-07,
                1.04267154e-06,
                1.04267254e-06,
                -0.999052394,
                4.36201482e-02,
                9.55432245e-07,
                4.36191482e-02,
                0.999051394,
            ),
            1e-4,
        ),
    ];
    for (m, tolerance) in cases {
        let r = SO3::from_matrix_with_tolerance(m, tolerance).unwrap();
        let w = r.log();
        assert!(w.norm() > 3.0 && w.norm() <= PI, "{w}");
        assert_relative_eq!(SO3::exp(&w).matrix(), r.matrix(), epsilon = 1e-14);
        assert!((r.matrix() - m).norm() < 10.0 * tolerance);
    }
}
/// Small angles, each side of both series thresholds.
fn small_angles() -> Vec<f64> {
    let (small, series) = (f64::SMALL_ANGLE, f64::JACOBIAN_SERIES_ANGLE);
    vec![
        1e-300,
        1e-12,
        1e-9,
        1e-6,
        small * (1.0 - 1e-9),
        small * (1.0 + 1e-9),
        0.1,
        series * (1.0 - 1e-9),
        series * (1.0 + 1e-9),
    ]
}

#[test]
fn manif_223_small_angle_inverse_jacobians_have_the_minus_sign() {
    // manif issue #223 (fixed in PR #224): below its small-angle threshold
    // manif returned J_l^-1 = I + W/2 (and a wrong small-angle J_l); the
    // series are J_l = I + W/2 + W^2/6 + O(t^3) and
    // J_l^-1 = I - W/2 + W^2/12 + O(t^4), J_r the same with -W.
    for t in small_angles() {
        let w = Vector3::new(1.0, -2.0, 3.0).normalize() * t;
        let skew = w.cross_matrix();
        let identity = Matrix3::identity();
        // The first omitted terms: t^3/24 |W|... in J, t^4/720 in J^-1.
        let (bound, bound_inverse) = (1e-16 + t.powi(3) / 20.0, 1e-16 + t.powi(4) / 500.0);
        let expected = |sign: f64, quadratic: f64| identity + skew * sign + skew * skew * quadratic;
        assert_relative_eq!(
            SO3::left_jacobian(&w),
            expected(0.5, 1.0 / 6.0),
            epsilon = bound
        );
        assert_relative_eq!(
            SO3::right_jacobian(&w),
            expected(-0.5, 1.0 / 6.0),
            epsilon = bound
        );
        let left_inverse = SO3::left_jacobian_inverse(&w).unwrap();
        let right_inverse = SO3::right_jacobian_inverse(&w).unwrap();
        assert_relative_eq!(
            left_inverse,
            expected(-0.5, 1.0 / 12.0),
            epsilon = bound_inverse
        );
        assert_relative_eq!(
            right_inverse,
            expected(0.5, 1.0 / 12.0),
            epsilon = bound_inverse
        );
        assert_relative_eq!(
            left_inverse * SO3::left_jacobian(&w),
            identity,
            epsilon = 1e-15
        );
        assert_relative_eq!(
            right_inverse * SO3::right_jacobian(&w),
            identity,
            epsilon = 1e-15
        );
    }
    // The same sign about z, read off one entry: J_l^-1 = I - [w]x/2 + O(w^2)
    // on the rotation block, and [w]x^2 has no (1, 0) entry for w along z,
    // so the entry is -angle/2 up to rounding (the case rigid.rs kept after
    // manif's small-angle `ljacinv` sign bug).
    for angle in [1e-5, 1e-3 * (1.0 - 1e-6), 0.1] {
        let inverse = SO3::left_jacobian_inverse(&Vector3::new(0.0, 0.0, angle)).unwrap();
        assert_relative_eq!(inverse[(1, 0)], -angle / 2.0, max_relative = 1e-6);
    }
}

/// nalgebra's axis of a half turn: a rotation by exactly pi must keep its
/// axis through the quaternion and `Rotation3` conversions (up to the sign
/// that pi leaves free).
#[test]
fn conversions_keep_half_turns() {
    let axis = Vector3::new(1.0, 2.0, 3.0).normalize();
    let r = SO3::exp(&(axis * PI));
    for back in [
        SO3::from_unit_quaternion(&r.to_unit_quaternion()).unwrap(),
        SO3::from_rotation3(&r.to_rotation3()).unwrap(),
    ] {
        let w = back.log();
        assert_relative_eq!(w.norm(), PI, epsilon = 1e-12);
        assert_relative_eq!(w.normalize().dot(&axis).abs(), 1.0, epsilon = 1e-12);
    }
}

#[test]
fn unit_quaternions_round_trip() {
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, 2.0, -1.0));
    assert_relative_eq!(
        SO3::from_unit_quaternion(&q).unwrap().to_unit_quaternion(),
        q,
        epsilon = 1e-15
    );
}
