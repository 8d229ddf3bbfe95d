//! Accuracy against independent references, at the numerically hard places.

use approx::assert_relative_eq;
use lie_groups::testing::strategies::rotation_from_quaternion;
use lie_groups::{ClosedForms, FixedLieGroup, GA, GS, GT, LieGroup, LieGroupExt, Real, SO3};
use nalgebra::{Matrix3, Matrix6, Vector2, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

/// The rotation matrix of the unit quaternion (cos(t/2), sin(t/2) n): an
/// independent construction, accurate to a few ulps at every angle.
fn quaternion_matrix(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let n = axis.normalize();
    let (s, w) = (angle / 2.0).sin_cos();
    rotation_from_quaternion(w, s * n[0], s * n[1], s * n[2])
}

fn hard_angles() -> Vec<f64> {
    let small = f64::SMALL_ANGLE;
    let series = f64::JACOBIAN_SERIES_ANGLE;
    vec![
        1e-300,
        1e-12,
        1e-8,
        small * (1.0 - 1e-9),
        small * (1.0 + 1e-9),
        series * (1.0 - 1e-9),
        series * (1.0 + 1e-9),
        0.5,
        1.0,
        2.0 * PI / 3.0 - 1e-9,
        2.0 * PI / 3.0 + 1e-9,
        2.5,
        PI - 1e-3,
        PI - 1e-6,
        PI - 1e-9,
        PI - 1e-12,
    ]
}

fn axes() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(1.0, 2.0, 3.0).normalize(),
        Vector3::new(-0.3, 0.1, 0.9).normalize(),
    ]
}

#[test]
fn so3_exp_matches_quaternion_construction_at_hard_angles() {
    for angle in hard_angles() {
        for axis in axes() {
            let r = SO3::exp(&(axis * angle)).matrix();
            let reference = quaternion_matrix(axis, angle);
            let error = (r - reference).amax();
            assert!(
                error <= 4.0 * EPS,
                "angle {angle}: exp differs by {error:e}"
            );
        }
    }
}

#[test]
fn so3_log_is_accurate_to_a_few_ulps_at_every_angle() {
    // The reference matrix carries a few ulps of rounding itself, so the angle
    // is recoverable to a few ulps of max(angle, 1) near pi and relatively
    // near 0, where the skew entries hold it to full relative precision.
    for angle in hard_angles() {
        for axis in axes() {
            let w = axis * angle;
            let reference = SO3::from_matrix_unchecked(quaternion_matrix(axis, angle));
            let log = reference.log();
            let error = (log - w).norm();
            let bound = if angle < 1.0 {
                8.0 * EPS * angle
            } else {
                8.0 * EPS * PI
            };
            assert!(
                error <= bound,
                "angle {angle}: |log - w| = {error:e} > {bound:e}"
            );
        }
    }
}

#[test]
fn nalgebra_scaled_axis_loses_precision_where_ours_does_not() {
    // Why SO3::log does not build on nalgebra's acos-based scaled_axis.
    let angle = 1e-6;
    let axis = Vector3::new(1.0, 2.0, 3.0).normalize();
    let matrix = quaternion_matrix(axis, angle);
    let ours = (SO3::from_matrix_unchecked(matrix).log() - axis * angle).norm() / angle;
    let theirs = (nalgebra::Rotation3::from_matrix_unchecked(matrix).scaled_axis() - axis * angle)
        .norm()
        / angle;
    assert!(ours < 1e-14, "ours: {ours:e}");
    assert!(
        theirs > 1e-12,
        "nalgebra's relative error {theirs:e} was expected to be large"
    );
}

#[test]
fn so3_log_at_exactly_pi_returns_the_documented_axis() {
    for axis in axes() {
        let r =
            SO3::from_matrix_unchecked(Matrix3::identity() * -1.0 + axis * axis.transpose() * 2.0);
        let w = r.log();
        assert_relative_eq!(w.norm(), PI, epsilon = 1e-15);
        let largest = w.iamax();
        assert!(
            w[largest] > 0.0,
            "largest coordinate of {w} must be positive"
        );
        assert_relative_eq!(SO3::exp(&w).matrix(), r.matrix(), epsilon = 1e-15);
    }
}

/// (e^v - 1)/v by its Taylor series with 40 terms: exact to an ulp for |v| <= 1.
fn phi_reference(v: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 2..42 {
        term *= v / k as f64;
        sum += term;
    }
    sum
}

fn hard_vs() -> Vec<f64> {
    let small = f64::SMALL_V;
    let series = f64::JACOBIAN_SERIES_V;
    let mut vs = vec![
        1e-300,
        1e-12,
        1e-9,
        small * (1.0 - 1e-6),
        small * (1.0 + 1e-6),
    ];
    vs.extend([
        series * (1.0 - 1e-9),
        series * (1.0 + 1e-9),
        0.3,
        1.0 - 1e-12,
        1.0,
    ]);
    vs.iter().flat_map(|&v| [v, -v]).collect()
}

#[test]
fn ga_exp_matches_series_reference_each_side_of_its_thresholds() {
    for v in hard_vs() {
        let a = GA::exp(&Vector2::new(2.0, v));
        assert_relative_eq!(a.u(), 2.0 * phi_reference(v), max_relative = 2.0 * EPS);
        assert_relative_eq!(a.v(), v.exp(), max_relative = 2.0 * EPS);
    }
}

#[test]
fn ga_log_is_accurate_near_v_equal_one() {
    for v in hard_vs() {
        let x = Vector2::new(-1.5, v);
        let a = GA::new(-1.5 * phi_reference(v), v.exp()).unwrap();
        let log = a.log();
        assert_relative_eq!(log[1], v, max_relative = 4.0 * EPS);
        assert_relative_eq!(log[0], x[0], max_relative = 4.0 * EPS);
    }
    // The log's own branches are on V - 1: each side of 1 +- SMALL_V and of 1 +- 1/2.
    for d in [
        f64::SMALL_V * (1.0 - 1e-6),
        f64::SMALL_V * (1.0 + 1e-6),
        0.5 - 1e-12,
        0.5 + 1e-12,
    ] {
        for d in [d, -d] {
            let a = GA::new(1.0, 1.0 + d).unwrap();
            let log = a.log();
            assert_relative_eq!(log[1], d.ln_1p(), max_relative = 2.0 * EPS);
            assert_relative_eq!(
                log[0] * phi_reference(log[1]),
                1.0,
                max_relative = 4.0 * EPS
            );
        }
    }
}

#[test]
fn gt_closed_form_agrees_with_pade_to_1e_13() {
    let config = ProptestConfig::with_cases(2000);
    proptest!(config, |(w in proptest::array::uniform3(-1.0f64..1.0),
                         angle in 0.0..PI,
                         u in -3.0f64..3.0, v in -3.0f64..3.0, log_s in -3.0f64..3.0)| {
        let axis = Vector3::from(w);
        prop_assume!(axis.norm() > 1e-3);
        let w = axis.normalize() * angle;
        let x = Vector6::new(w[0], w[1], w[2], u, v, log_s);
        let closed = GT::exp(&x).matrix();
        let pade: Matrix6<f64> = GT::hat(&x).exp();
        let relative = (closed - pade).norm() / pade.norm();
        prop_assert!(relative <= 1e-13, "relative difference {relative:e} at {x}");
    });
}

#[test]
fn f32_agrees_with_f64_at_hard_places() {
    for angle in hard_angles() {
        for axis in axes() {
            let w = axis * angle;
            let r64 = SO3::exp(&w).matrix();
            let r32 = SO3::<f32>::exp(&w.map(|c| c as f32))
                .matrix()
                .map(f64::from);
            assert!((r64 - r32).amax() < 1e-6, "angle {angle}");
        }
    }
    for v in hard_vs() {
        let a64 = GA::exp(&Vector2::new(1.0, v));
        let a32 = GA::<f32>::exp(&Vector2::new(1.0, v as f32));
        assert_relative_eq!(f64::from(a32.u()), a64.u(), max_relative = 1e-6);
    }
}

#[test]
fn jacobians_are_continuous_across_their_series_thresholds() {
    // Each side by a few ulps, so that the Jacobian itself barely moves.
    let (down, up) = (1.0 - 4.0 * EPS, 1.0 + 4.0 * EPS);
    for t in [f64::JACOBIAN_SERIES_ANGLE, f64::SMALL_ANGLE] {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let below = SO3::right_jacobian(&(axis * t * down));
        let above = SO3::right_jacobian(&(axis * t * up));
        assert_relative_eq!(below, above, epsilon = 1e-14);
        let below = SO3::right_jacobian_inverse(&(axis * t * down)).unwrap();
        let above = SO3::right_jacobian_inverse(&(axis * t * up)).unwrap();
        assert_relative_eq!(below, above, epsilon = 1e-14);
    }
    let v = f64::JACOBIAN_SERIES_V;
    for v in [v, -v] {
        let below = GA::right_jacobian(&Vector2::new(3.0, v * down));
        let above = GA::right_jacobian(&Vector2::new(3.0, v * up));
        assert_relative_eq!(below, above, epsilon = 1e-14);
    }
}

#[test]
fn so3_jacobian_inverse_is_singular_at_two_pi() {
    let w = Vector3::new(0.0, 0.0, 2.0 * PI);
    assert!(SO3::right_jacobian_inverse(&w).is_err());
    assert!(SO3::left_jacobian_inverse(&w).is_err());
    assert!(SO3::right_jacobian_inverse(&Vector3::new(0.0, 0.0, 2.0 * PI - 1e-9)).is_err());
    assert!(SO3::right_jacobian_inverse(&Vector3::new(0.0, 0.0, 2.0 * PI - 1e-6)).is_ok());
    assert!(SO3::right_jacobian_inverse(&Vector3::new(0.0, 0.0, 6.0)).is_ok());
}

#[test]
fn so3_jacobian_closed_form_matches_a_published_value() {
    // J_r(w) for w = (0, 0, t) is the rotation-block [[sin t/t, (1-cos t)/t], [-(1-cos t)/t, sin t/t]] plus 1 on z.
    let t: f64 = 1.3;
    let j = SO3::right_jacobian(&Vector3::new(0.0, 0.0, t));
    let (s, c) = t.sin_cos();
    let expected = Matrix3::new(
        s / t,
        (1.0 - c) / t,
        0.0,
        -(1.0 - c) / t,
        s / t,
        0.0,
        0.0,
        0.0,
        1.0,
    );
    assert_relative_eq!(j, expected, epsilon = 1e-15);
}

#[test]
fn gs_and_ga_jacobians_match_their_closed_forms() {
    let v: f64 = 0.7;
    let j = GA::right_jacobian(&Vector2::new(2.0, v));
    let phi = v.exp_m1() / v;
    let psi = (v.exp() - 1.0 - v) / (v * v);
    assert_relative_eq!(
        j,
        nalgebra::Matrix2::new(phi, -2.0 * psi, 0.0, 1.0),
        epsilon = 1e-15
    );
    assert_eq!(
        GS::right_jacobian(&nalgebra::Vector1::new(5.0))[(0, 0)],
        1.0
    );
}

#[test]
fn gt_matrix_is_the_block_diagonal_embedding_of_eq_5() {
    let g = GT::from_parts(
        SO3::exp(&Vector3::new(0.1, 0.2, 0.3)),
        GA::new(0.5, 2.0).unwrap(),
        GS::new(3.0).unwrap(),
    );
    let m = g.matrix();
    assert_eq!(m.fixed_view::<3, 3>(0, 0), g.rotation().matrix());
    assert_eq!(m.fixed_view::<2, 2>(3, 3), g.affine().matrix());
    assert_eq!(m[(5, 5)], 3.0);
    let off_blocks = m.iter().filter(|&&x| x != 0.0).count();
    assert_eq!(
        off_blocks,
        9 + 3 + 1,
        "only the blocks' entries are nonzero"
    );
    assert_eq!(GT::<f64>::identity().matrix(), Matrix6::identity());
}

/// `J_r^-1` of G_A in its overflow-free form, against the inverse of `J_r`
/// on each side of the series threshold (0.1), of `SMALL_V` (1e-8), and out
/// to |v| = 700, where `J_r` itself is still finite; beyond, only the
/// inverse is, and it tends to `[[0, u/v], [0, 1]]` (v -> +inf) and
/// `[[|v|, u], [0, 1]]` (v -> -inf).
#[test]
fn ga_jacobian_inverse_is_accurate_and_finite() {
    for v in [
        0.0f64, 1e-300, 0.99e-8, 1.01e-8, 1e-4, 0.0999, 0.1001, 0.5, 1.0, 20.0, 300.0, 700.0,
    ] {
        for v in [v, -v] {
            let x = Vector2::new(1.7, v);
            let inverse = GA::<f64>::right_jacobian_inverse(&x).unwrap();
            let reference = GA::right_jacobian(&x).try_inverse().unwrap();
            for (a, b) in inverse.iter().zip(reference.iter()) {
                assert!(
                    (a - b).abs() <= 1e-14 * b.abs().max(1e-300) + 1e-300,
                    "v = {v}: {a} vs {b}"
                );
            }
        }
    }
    let far = GA::<f64>::right_jacobian_inverse(&Vector2::new(2.0, 1e6)).unwrap();
    assert_eq!(far[(0, 0)], 0.0);
    assert!((far[(0, 1)] - 2e-6).abs() < 1e-20);
    let far = GA::<f64>::right_jacobian_inverse(&Vector2::new(2.0, -1e6)).unwrap();
    assert!((far[(0, 0)] - 1e6).abs() < 1e-9 && (far[(0, 1)] - 2.0 * (1.0 - 1e-6)).abs() < 1e-15);
}
