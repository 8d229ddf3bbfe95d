//! NaN and infinity in every float argument of the crate's public API.
//!
//! The rule tested: a checked function (`new`, `from_*`, `try_*`, the
//! Jacobian inverses, `Metric::diagonal`) returns `LieError::NonFinite`; an
//! unchecked one (`exp`, `hat`, `act`, the Jacobians, `interpolate`, the
//! `*_unchecked` constructors) propagates: its result is non-finite or fails
//! `validate`, or does not depend on the poisoned coordinate at all. No
//! finite wrong answer, and no panic.

use lie_groups::testing::Sampled;
use lie_groups::testing::strategies::{non_finite, poisoned};
use lie_groups::{
    FixedLieGroup, GA, GS, GT, LieError, LieGroup, LieGroupExt, Metric, Power, Real, Rn, SO3,
    SquareMatrix, TangentVector,
};
use nalgebra::{DVector, Matrix3, Vector2, Vector3};
use proptest::prelude::*;

type PowerGT = Power<GT>;

/// Whether `e` is a non-finite-input error, possibly inside a factor.
fn is_non_finite(e: &LieError) -> bool {
    match e {
        LieError::NonFinite { .. } => true,
        LieError::InFactor { source, .. } => is_non_finite(source),
        _ => false,
    }
}

fn entries<T: Real, M: SquareMatrix<T>>(m: &M) -> Vec<f64> {
    m.to_dmatrix().iter().map(|v| v.as_f64()).collect()
}

fn coordinates<T: Real, V: TangentVector<T>>(x: &V) -> Vec<f64> {
    x.as_slice().iter().map(|c| c.as_f64()).collect()
}

/// An unchecked map's output on a poisoned input either is not finite, or
/// equals its output on the clean input (it ignores that coordinate).
fn propagates_or_ignores(poisoned_output: &[f64], clean_output: &[f64], what: &str) {
    let finite = poisoned_output.iter().all(|v| v.is_finite());
    assert!(
        !finite || poisoned_output == clean_output,
        "{what}: a finite result {poisoned_output:?} that depends on a non-finite input \
         (clean input gives {clean_output:?})"
    );
}

/// Every map of `G` that takes a tangent, with coordinate `index` poisoned
/// (for either scalar type).
fn check_tangent_maps<G: LieGroupExt>(clean: G::Tangent, index: usize, value: G::Scalar) {
    let bad = poisoned(clean.clone(), index, value);
    let error = G::try_exp(&bad).expect_err("try_exp accepted a non-finite tangent");
    assert!(is_non_finite(&error), "try_exp: {error:?}");
    assert!(
        G::exp(&bad).validate().is_err(),
        "exp of a non-finite tangent validated"
    );
    for inverse in [
        G::right_jacobian_inverse(&bad),
        G::left_jacobian_inverse(&bad),
    ] {
        let error = inverse.expect_err("a Jacobian inverse accepted a non-finite tangent");
        assert!(is_non_finite(&error), "Jacobian inverse: {error:?}");
    }
    propagates_or_ignores(&entries(&G::hat(&bad)), &entries(&G::hat(&clean)), "hat");
    propagates_or_ignores(
        &entries(&G::right_jacobian(&bad)),
        &entries(&G::right_jacobian(&clean)),
        "right_jacobian",
    );
    propagates_or_ignores(
        &entries(&G::left_jacobian(&bad)),
        &entries(&G::left_jacobian(&clean)),
        "left_jacobian",
    );
    // vee with one poisoned matrix entry.
    let mut matrix = G::hat(&clean);
    let n = matrix.size();
    matrix.set_entry(index / n % n, index % n, value);
    propagates_or_ignores(
        &coordinates(&G::vee(&matrix)),
        &coordinates(&G::vee(&G::hat(&clean))),
        "vee",
    );
    // The metric's norm of a poisoned tangent.
    let g = G::exp(&clean);
    let norm = Metric::frobenius().norm(&g, &bad).as_f64();
    assert!(!norm.is_finite(), "norm of a non-finite tangent: {norm}");
}

/// The maps that take an element and a scalar, with `t` non-finite, and
/// those that take elements built unchecked from a poisoned tangent.
fn check_element_maps<G: LieGroupExt<Scalar = f64>>(
    a: G,
    b: G,
    t: f64,
    x: G::Tangent,
    index: usize,
) {
    let error = a
        .try_interpolate(&b, t)
        .expect_err("try_interpolate accepted t");
    assert!(is_non_finite(&error), "try_interpolate: {error:?}");
    assert!(
        a.interpolate(&b, t).validate().is_err(),
        "interpolate at t = {t} validated"
    );
    let broken = G::exp(&poisoned(x, index, t));
    assert!(broken.validate().is_err());
    assert!(broken.try_log().is_err());
    assert!(a.try_interpolate(&broken, 0.5).is_err());
    assert!(broken.try_interpolate(&a, 0.5).is_err());
    let distance = a.distance(&broken);
    assert!(
        !distance.is_finite(),
        "distance to an invalid element: {distance}"
    );
    assert!(
        a.compose(&broken).validate().is_err() && broken.inverse().validate().is_err(),
        "compose or inverse hid an invalid element"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn so3_maps(x in SO3::<f64>::tangents_for_test(), index in 0usize..9, value in non_finite()) {
        check_tangent_maps::<SO3>(x, index, value);
    }

    #[test]
    fn ga_maps(x in GA::<f64>::tangents_for_test(), index in 0usize..4, value in non_finite()) {
        check_tangent_maps::<GA>(x, index, value);
    }

    #[test]
    fn gs_maps(x in GS::<f64>::tangents_for_test(), value in non_finite()) {
        check_tangent_maps::<GS>(x, 0, value);
    }

    #[test]
    fn gt_maps(x in GT::<f64>::tangents_for_test(), index in 0usize..36, value in non_finite()) {
        check_tangent_maps::<GT>(x, index, value);
    }

    #[test]
    fn power_maps(x in PowerGT::tangents_for_test(), index in 0usize..144, value in non_finite()) {
        check_tangent_maps::<PowerGT>(x, index, value);
    }

    #[test]
    fn rn_maps(x in Rn::<f64>::tangents_for_test(), index in 0usize..25, value in non_finite()) {
        check_tangent_maps::<Rn>(x, index, value);
    }

    #[test]
    fn f32_maps(
        w in SO3::<f32>::tangents_for_test(),
        a in GA::<f32>::tangents_for_test(),
        x in GT::<f32>::tangents_for_test(),
        index in 0usize..36,
        value in non_finite::<f32>(),
    ) {
        check_tangent_maps::<SO3<f32>>(w, index, value);
        check_tangent_maps::<GA<f32>>(a, index, value);
        check_tangent_maps::<GS<f32>>(nalgebra::Vector1::new(0.5), 0, value);
        check_tangent_maps::<GT<f32>>(x, index, value);
    }

    #[test]
    fn element_maps(
        (a, b) in (SO3::<f64>::uniform(), SO3::<f64>::uniform()),
        (c, d) in (GA::<f64>::uniform(), GA::<f64>::uniform()),
        (e, f) in (GT::<f64>::uniform(), GT::<f64>::uniform()),
        t in non_finite(),
        index in 0usize..6,
    ) {
        check_element_maps(a, b, t, Vector3::new(0.1, 0.2, 0.3), index);
        check_element_maps(c, d, t, Vector2::new(0.1, 0.2), index);
        check_element_maps(GS::new(2.0).unwrap(), GS::new(0.5).unwrap(), t, nalgebra::Vector1::new(0.1), index);
        check_element_maps(e, f, t, nalgebra::Vector6::repeat(0.1), index);
        let (p, q) = (Power::new(vec![GT::identity(); 2]), Power::new(vec![GT::identity(); 2]));
        check_element_maps(p, q, t, DVector::from_element(12, 0.1), index);
        let v = Rn::new(DVector::from_element(3, 1.0));
        check_element_maps(v.clone(), v, t, DVector::from_element(3, 0.1), index);
    }

    #[test]
    fn constructors(entries in proptest::array::uniform9(-1.0f64..1.0), index in 0usize..9, value in non_finite()) {
        let mut m = Matrix3::from_row_slice(&entries);
        m[index] = value;
        assert!(matches!(SO3::from_matrix(m), Err(LieError::NonFinite { .. })));
        assert!(matches!(SO3::from_matrix_with_tolerance(m, 0.1), Err(LieError::NonFinite { .. })));
        assert!(SO3::from_matrix_unchecked(m).validate().is_err());
        // The tolerance itself, and each argument of the axis-angle form.
        assert!(SO3::<f64>::from_matrix_with_tolerance(Matrix3::identity(), value).is_err());
        let axis = poisoned(Vector3::new(entries[0], entries[1], 1.5), index, value);
        assert!(matches!(SO3::from_axis_angle(&axis, 0.5), Err(LieError::NonFinite { .. })));
        assert!(matches!(SO3::from_axis_angle(&Vector3::z(), value), Err(LieError::NonFinite { .. })));
        let (u, v) = (entries[0], entries[1].abs() + 0.1);
        assert!(matches!(GA::new(value, v), Err(LieError::NonFinite { what: "G_A entry U", .. })));
        assert!(GA::new(u, value).is_err());
        assert!(GA::new_unchecked(value, v).validate().is_err());
        assert!(GA::new_unchecked(u, value).validate().is_err());
        assert!(GS::new(value).is_err());
        assert!(GS::new_unchecked(value).validate().is_err());
        let vector = poisoned(DVector::from_row_slice(&entries), index, value);
        assert!(Rn::new(vector).validate().is_err());
        let weights = poisoned(DVector::from_element(6, 1.0), index, value);
        assert!(matches!(Metric::diagonal(weights.as_slice().to_vec()), Err(LieError::NonFinite { .. })));
    }

    #[test]
    fn scalar_helpers_propagate(value in non_finite::<f64>()) {
        let (s, c) = value.sin_and_cos();
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = (value as f32).sin_and_cos();
        assert!(s.is_nan() && c.is_nan());
        assert!(!f32::constant(value).is_finite() && !Real::as_f64(value).is_finite());
        let q = lie_groups::testing::strategies::rotation_from_quaternion(value, 0.0, 0.0, 1.0);
        assert!(!q.iter().all(|v| v.is_finite()));
        assert!(SO3::from_matrix(q).is_err());
    }

    #[test]
    fn actions_propagate(
        r in SO3::<f64>::uniform(),
        a in GA::<f64>::uniform(),
        g in GT::<f64>::uniform(),
        index in 0usize..8,
        value in non_finite(),
    ) {
        let p3 = poisoned(Vector3::new(0.5, -1.0, 2.0), index, value);
        let p2 = poisoned(Vector2::new(0.5, -1.0), index, value);
        assert!(!r.act(&p3).iter().all(|c| c.is_finite()));
        assert!(!a.act(&p2).iter().all(|c| c.is_finite()));
        assert!(!GS::new(2.0).unwrap().act(&value).is_finite());
        let moved = g.act(&((p3, p2), value));
        assert!(!(moved.0.0.iter().chain(moved.0.1.iter()).all(|c| c.is_finite()) && moved.1.is_finite()));
        let power = Power::new(vec![g; 2]);
        let points = vec![((Vector3::zeros(), Vector2::zeros()), 1.0), ((p3, p2), value)];
        let moved = power.act(&points);
        assert!(!(moved[1].0.0.iter().all(|c| c.is_finite()) && moved[1].0.1.iter().all(|c| c.is_finite()) && moved[1].1.is_finite()));
        let rn = Rn::new(DVector::from_element(3, 1.0));
        assert!(!rn.act(&poisoned(DVector::from_element(3, 0.5), index, value)).iter().all(|c| c.is_finite()));
    }
}

/// Tangents of the sampled kinds: Gaussian, near zero, and the hard places.
trait TangentsForTest: Sampled {
    fn tangents_for_test() -> BoxedStrategy<Self::Tangent> {
        lie_groups::testing::strategies::tangents::<Self::Scalar, Self::Tangent>(
            Self::sample_dim(),
            Self::hard_tangents(),
        )
    }
}

impl<G: Sampled> TangentsForTest for G {}
