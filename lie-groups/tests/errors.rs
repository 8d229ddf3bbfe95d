//! Bad input gives typed errors that name what was wrong, never a panic or NaN.

use lie_groups::{
    ClosedForms, FixedLieGroup, GA, GS, GT, LieError, LieGroup, LieGroupExt, Power, SE2, SE3, SE23,
    SO2, SO3, Sim3,
};
use nalgebra::{
    DVector, Matrix2, Matrix3, Matrix4, Rotation2, SVector, Vector1, Vector2, Vector3, Vector6,
};

#[test]
fn so3_from_matrix_rejects_each_kind_of_bad_matrix() {
    let mut nan = Matrix3::identity();
    nan[(1, 2)] = f64::NAN;
    assert!(matches!(
        SO3::from_matrix(nan),
        Err(LieError::NonFinite { .. })
    ));
    let mut infinite = Matrix3::identity();
    infinite[(0, 0)] = f64::INFINITY;
    assert!(matches!(
        SO3::from_matrix(infinite),
        Err(LieError::NonFinite { .. })
    ));
    let sheared = Matrix3::<f64>::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    match SO3::from_matrix(sheared) {
        Err(LieError::NotOrthonormal { error, tolerance }) => {
            assert!(error > 0.09 && tolerance == 1e-9);
        }
        other => panic!("{other:?}"),
    }
    let reflection = -Matrix3::<f64>::identity();
    assert!(
        matches!(SO3::from_matrix(reflection), Err(LieError::NotProperRotation { determinant }) if determinant == -1.0)
    );
    assert!(matches!(
        SO3::from_matrix(Matrix3::<f64>::zeros()),
        Err(LieError::NotOrthonormal { .. })
    ));
}

#[test]
fn so3_from_matrix_accepts_drift_within_tolerance_and_repairs_it() {
    let r = SO3::exp(&Vector3::new(0.3, -1.0, 2.0)).matrix() * (1.0 + 1e-10);
    let repaired = SO3::from_matrix(r).unwrap();
    assert!(repaired.orthogonality_error() < 1e-15);
    assert!(SO3::from_matrix(r * (1.0 + 1e-8)).is_err());
}

#[test]
fn drifted_rotation_fails_validation_until_renormalized() {
    let mut r =
        SO3::from_matrix_unchecked(SO3::exp(&Vector3::new(0.3, -1.0, 2.0)).matrix() * (1.0 + 1e-6));
    assert!(matches!(r.validate(), Err(LieError::NotOrthonormal { .. })));
    assert!(r.try_log().is_err());
    assert!(r.renormalize_if_drifted());
    assert_eq!(r.validate(), Ok(()));
}

#[test]
fn ga_and_gs_constructors_name_the_bad_entry() {
    assert_eq!(
        GA::new(1.0, 0.0).unwrap_err().to_string(),
        "G_A entry V must be > 0 (found 0)"
    );
    assert!(
        matches!(GA::new(1.0, -2.0), Err(LieError::NotPositive { value, .. }) if value == -2.0)
    );
    assert_eq!(
        GA::new(f64::NAN, 1.0).unwrap_err().to_string(),
        "G_A entry U is not finite (found NaN)"
    );
    assert!(matches!(
        GA::new(1.0, f64::INFINITY),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(GS::new(0.0), Err(LieError::NotPositive { .. })));
    assert!(matches!(GS::new(-0.0), Err(LieError::NotPositive { .. })));
    assert!(matches!(GS::new(f64::NAN), Err(LieError::NonFinite { .. })));
    assert!(
        GS::new(f64::MIN_POSITIVE / 4.0).is_ok(),
        "a subnormal scale is still positive"
    );
}

#[test]
fn try_exp_rejects_non_finite_and_overflowing_tangents() {
    assert!(matches!(
        SO3::try_exp(&Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(
        GA::try_exp(&Vector2::new(0.0, f64::INFINITY)),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(
        GA::try_exp(&Vector2::new(1.0, 1000.0)),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(
        GA::try_exp(&Vector2::new(1.0, -1000.0)),
        Err(LieError::NotPositive { .. })
    ));
    assert!(matches!(
        GS::try_exp(&Vector1::new(800.0)),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(
        GS::try_exp(&Vector1::new(-800.0)),
        Err(LieError::NotPositive { .. })
    ));
    // Large but representable: fine, and the closed form V = e^v,
    // U = u (e^v - 1) / v, each within a few rounding errors of e^700's
    // (its argument exact, libm's exp within 1 ulp, then a division).
    let a = GA::try_exp(&Vector2::new(1.0f64, 700.0)).unwrap();
    let v = 700f64.exp();
    assert!((a.v() - v).abs() <= 2.0 * f64::EPSILON * v, "{}", a.v());
    let u = (v - 1.0) / 700.0;
    assert!((a.u() - u).abs() <= 4.0 * f64::EPSILON * u, "{}", a.u());
}

#[test]
fn huge_rotation_vectors_give_finite_rotations() {
    // |w|^2 overflows above 1e154: the angle is then taken without squaring.
    for scale in [1e150, 1e200, 1e300] {
        let r = SO3::try_exp(&Vector3::new(scale, -scale, 0.5 * scale)).unwrap();
        assert!(r.orthogonality_error() < 1e-14, "scale {scale:e}");
    }
    // An angle that does not fit in f64 has no rotation: a typed error.
    let overflow = SO3::try_exp(&Vector3::new(f64::MAX, -f64::MAX, 0.0));
    assert!(
        matches!(overflow, Err(LieError::NonFinite { .. })),
        "{overflow:?}"
    );
    let tiny = SO3::exp(&Vector3::new(1e-310, 0.0, -1e-310));
    assert_eq!(tiny.validate(), Ok(()));
    assert_eq!(tiny.log()[0], 1e-310);
}

#[test]
fn try_log_rejects_invalid_elements() {
    assert!(matches!(
        GA::new_unchecked(1.0, -1.0).try_log(),
        Err(LieError::NotPositive { .. })
    ));
    assert!(matches!(
        GS::new_unchecked(f64::NAN).try_log(),
        Err(LieError::NonFinite { .. })
    ));
    assert!(matches!(
        SO3::from_matrix_unchecked(Matrix3::from_element(f64::NAN)).try_log(),
        Err(LieError::NonFinite { .. })
    ));
}

#[test]
fn power_errors_name_the_factor() {
    let mut x = DVector::zeros(18);
    x[6 + 4] = -1000.0; // factor 1: v = -1000, so V underflows to 0
    match Power::<GT>::try_exp(&x) {
        Err(LieError::InFactor { index, source }) => {
            assert_eq!(index, 1);
            assert!(matches!(*source, LieError::NotPositive { .. }));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        Power::<GT>::try_exp(&DVector::zeros(7)),
        Err(LieError::DimensionMismatch { found: 7, .. })
    ));
    let bad = Power::new(vec![
        GT::identity(),
        GT::identity(),
        GT::from_parts(SO3::identity(), GA::new_unchecked(0.0, 0.0), GS::identity()),
    ]);
    assert!(matches!(
        bad.validate(),
        Err(LieError::InFactor { index: 2, .. })
    ));
    // The range check of computed elements names the same factor, and lets
    // a finite rotation that is not orthonormal pass (factor 0 here).
    assert_eq!(bad.validate_computed(), bad.validate());
    let skewed = Power::new(vec![GT::from_parts(
        SO3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0),
        GA::identity(),
        GS::identity(),
    )]);
    assert!(skewed.validate().is_err());
    assert!(skewed.validate_computed().is_ok());
    let overflowed = Power::new(vec![
        GT::identity(),
        GT::from_parts(
            SO3::from_matrix_unchecked(nalgebra::Matrix3::identity() * f64::NAN),
            GA::identity(),
            GS::identity(),
        ),
    ]);
    assert!(matches!(
        overflowed.validate_computed(),
        Err(LieError::InFactor { index: 1, .. })
    ));
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "factor 2: G_A entry V must be > 0 (found 0)"
    );
    assert!(
        Power::<GT>::identity(2)
            .try_compose(&Power::identity(3))
            .is_err()
    );
    assert!(Power::<GT>::right_jacobian_inverse(&DVector::zeros(5)).is_err());
}

#[test]
#[should_panic(expected = "different lengths")]
fn composing_powers_of_different_lengths_panics() {
    let _ = Power::<GT>::identity(2).compose(&Power::identity(3));
}

#[test]
#[should_panic(expected = "multiple of the factor dimension")]
fn exp_of_a_misfit_tangent_panics() {
    let _ = Power::<GT>::exp(&DVector::zeros(7));
}

#[test]
fn from_axis_angle_rejects_bad_axes() {
    assert!(matches!(
        SO3::from_axis_angle(&Vector3::zeros(), 1.0),
        Err(LieError::NotPositive { .. })
    ));
    assert!(matches!(
        SO3::from_axis_angle(&Vector3::new(1.0, 0.0, 0.0), f64::NAN),
        Err(LieError::NonFinite { .. })
    ));
    let huge = SO3::from_axis_angle(&Vector3::new(1e300, 1e300, 0.0), 0.5).unwrap();
    approx::assert_relative_eq!(huge.angle(), 0.5, epsilon = 1e-15);
    let _ = Vector6::<f64>::zeros();
}

/// The rigid motions and Sim(3) check a computed element as SO(3) does: a
/// finite rotation that rounding left slightly skewed passes, anything out
/// of the floating-point range (or a scale that underflowed) is named.
#[test]
fn computed_rigid_motions_and_similarities_are_checked_for_range_only() {
    let skewed = SO3::from_matrix_unchecked(Matrix3::identity() * 2.0);
    let pose = SE3::new_unchecked(skewed, Vector3::new(1.0, 2.0, 3.0));
    assert!(pose.validate().is_err());
    assert!(pose.validate_computed().is_ok());
    let far = SE3::new_unchecked(SO3::identity(), Vector3::new(0.0, f64::INFINITY, 0.0));
    assert_eq!(far.validate_computed(), far.validate());
    assert!(far.validate_computed().is_err());
    let similar = Sim3::new_unchecked(skewed, Vector3::zeros(), 2.0);
    assert!(similar.validate().is_err());
    assert!(similar.validate_computed().is_ok());
    for (translation, scale) in [
        (Vector3::new(f64::NAN, 0.0, 0.0), 1.0),
        (Vector3::zeros(), 0.0),
    ] {
        let bad = Sim3::new_unchecked(SO3::identity(), translation, scale);
        // The same error (compared as text: NaN is not equal to itself).
        let (computed, full) = (
            bad.validate_computed().unwrap_err(),
            bad.validate().unwrap_err(),
        );
        assert_eq!(computed.to_string(), full.to_string());
    }
    let rotten = SE3::new_unchecked(
        SO3::from_matrix_unchecked(Matrix3::identity() * f64::NAN),
        Vector3::zeros(),
    );
    assert!(rotten.validate_computed().is_err());
}

#[test]
fn so2_and_rigid_motion_constructors_name_the_bad_input() {
    assert!(matches!(
        SO2::from_cos_sin(0.5, 0.5),
        Err(LieError::NotOrthonormal { .. })
    ));
    assert!(matches!(
        SO2::<f64>::from_angle(f64::NAN),
        Err(LieError::NonFinite {
            what: "SO(2) angle",
            ..
        })
    ));
    let reflection = Rotation2::from_matrix_unchecked(Matrix2::new(1.0, 0.0, 0.0, -1.0));
    assert!(SO2::from_rotation2(&reflection).is_err());
    assert!(matches!(
        SE2::new(SO2::identity(), Vector2::new(0.0, f64::INFINITY)),
        Err(LieError::NonFinite {
            what: "SE(2) translation coordinate",
            ..
        })
    ));
    assert!(matches!(
        SE3::new(SO3::identity(), Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(LieError::NonFinite {
            what: "SE(3) translation coordinate",
            ..
        })
    ));
    assert!(matches!(
        Sim3::new(SO3::identity(), Vector3::zeros(), -1.0),
        Err(LieError::NotPositive {
            what: "Sim(3) scale",
            ..
        })
    ));
    assert!(matches!(
        SE23::new(
            SO3::identity(),
            Vector3::zeros(),
            Vector3::new(f64::NAN, 0.0, 0.0)
        ),
        Err(LieError::NonFinite {
            what: "SE_2(3) velocity coordinate",
            ..
        })
    ));
    assert!(SE3::<f64>::try_exp(&Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0)).is_err());
    assert!(
        Sim3::<f64>::try_exp(&SVector::<f64, 7>::from_column_slice(&[
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e4
        ]))
        .is_err()
    );
    let bad = Matrix4::<f64>::identity() * 2.0;
    assert!(SO3::from_matrix(bad.fixed_view::<3, 3>(0, 0).into()).is_err());
}
