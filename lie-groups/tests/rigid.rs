//! SO(2), SE(2), SE(3), Sim(3) and SE_2(3) against the peers' own test
//! values (manif, Sophus), an independent series for the Jacobians, Pade's
//! matrix exponential, and at the hard places (thresholds, angles near pi).

use approx::assert_relative_eq;
use lie_groups::{
    ClosedForms, Factored, FixedLieGroup, LieError, LieGroup, LieGroupExt, SE2, SE3, SE23, SO2,
    SO3, Sim3,
};
use nalgebra::{
    DMatrix, Isometry2, Isometry3, Matrix4, Rotation2, Rotation3, SVector, Similarity3,
    UnitComplex, UnitQuaternion, Vector1, Vector2, Vector3, Vector6,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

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

/// `|A - B|_F <= tol max(1, |A|_F)`.
fn assert_matrix_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    let scale = a.norm().max(1.0);
    let error = (a - b).norm();
    assert!(
        error <= tol * scale,
        "{what}: |A - B| = {error:e}, |A| = {scale:e}\nA = {a}B = {b}"
    );
}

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

fn dense<const N: usize>(m: &nalgebra::SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(N, N, m.as_slice())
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
    // Sophus's test/core/test_sim3.cpp tangents `(upsilon, omega, sigma)`.
    let sim3_tangents: [[f64; 7]; 7] = [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.1],
        [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.1],
        [-1.0, 1.0, 0.0, 0.0, 0.0, 1.0, -0.1],
        [20.0, -1.0, 0.0, -1.0, 1.0, 0.0, -0.1],
        [30.0, 5.0, -1.0, 20.0, -1.0, 0.0, 1.5],
    ];
    for x in sim3_tangents {
        let x = SVector::<f64, 7>::from(x);
        let hat = Sim3::hat(&x);
        let expected = hat.exp();
        let tol = 1e-14 * (1.0 + hat.norm()) * expected.norm().max(1.0);
        assert_matrix_close(
            &dense(&Sim3::exp(&x).matrix()),
            &dense(&expected),
            tol,
            "Sim(3)",
        );
    }
}

/// The elements of Sophus's `test/core/test_sim3.cpp`: `RxSO3::exp(omega,
/// sigma)` is the rotation `exp(omega)` with scale `e^sigma`.
#[test]
fn sophus_sim3_elements_survive_log_and_exp() {
    let sim = |w: [f64; 3], sigma: f64, t: [f64; 3]| {
        Sim3::new(SO3::exp(&Vector3::from(w)), Vector3::from(t), sigma.exp()).unwrap()
    };
    let pi_x = sim([PI, 0.0, 0.0], 0.0, [0.0; 3]);
    let elements = [
        sim([0.2, 0.5, 0.0], 1.0, [0.0, 0.0, 0.0]),
        sim([0.2, 0.5, -1.0], 1.1, [10.0, 0.0, 0.0]),
        sim([0.0, 0.0, 0.0], 0.0, [0.0, 10.0, 5.0]),
        sim([0.0, 0.0, 0.0], 1.1, [0.0, 10.0, 5.0]),
        sim([0.0, 0.0, 0.00001], 0.0, [0.0, 0.0, 0.0]),
        sim(
            [0.0, 0.0, 0.00001],
            0.0000001,
            [1.0, -1.00000001, 2.0000000001],
        ),
        sim([0.0, 0.0, 0.00001], 0.0, [0.01, 0.0, 0.0]),
        sim([PI, 0.0, 0.0], 0.9, [4.0, -5.0, 0.0]),
        sim([0.2, 0.5, 0.0], 0.0, [0.0; 3])
            .compose(&pi_x)
            .compose(&sim([-0.2, -0.5, -0.0], 0.0, [0.0; 3])),
        sim([0.3, 0.5, 0.1], 0.0, [2.0, 0.0, -7.0])
            .compose(&pi_x)
            .compose(&sim([-0.3, -0.5, -0.1], 0.0, [0.0, 6.0, 0.0])),
    ];
    for (i, g) in elements.iter().enumerate() {
        let back = Sim3::exp(&g.log());
        assert_matrix_close(
            &dense(&back.matrix()),
            &dense(&g.matrix()),
            1e-13,
            &format!("Sim(3) {i}"),
        );
    }
}

/// `ad_x` from the algebra: column `j` is `vee([hat x, hat e_j])`.
fn small_adjoint<G: LieGroup<Scalar = f64>>(x: &G::Tangent) -> DMatrix<f64>
where
    G::Tangent: lie_groups::TangentVector<f64>,
{
    use lie_groups::{SquareMatrix, TangentVector};
    let n = x.dim();
    let hx = G::hat(x).to_dmatrix();
    let mut ad = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = G::Tangent::zeros(n);
        e.as_mut_slice()[j] = 1.0;
        let he = G::hat(&e).to_dmatrix();
        let bracket = &hx * &he - &he * &hx;
        let mut m = G::hat(&G::Tangent::zeros(n));
        for r in 0..bracket.nrows() {
            for c in 0..bracket.ncols() {
                m.set_entry(r, c, bracket[(r, c)]);
            }
        }
        for (i, &v) in G::vee(&m).as_slice().iter().enumerate() {
            ad[(i, j)] = v;
        }
    }
    ad
}

/// `J_r(x) = sum_k (-ad_x)^k / (k+1)!`, summed until the terms vanish: a
/// reference independent of every closed form (for the moderate tangents
/// used here the sum converges in well under 60 terms).
fn series_right_jacobian<G: LieGroup<Scalar = f64>>(x: &G::Tangent) -> DMatrix<f64> {
    let ad = -small_adjoint::<G>(x);
    let n = ad.nrows();
    let mut term = DMatrix::<f64>::identity(n, n);
    let mut sum = term.clone();
    for k in 1..80 {
        term = &term * &ad / (k as f64 + 1.0);
        sum += &term;
    }
    sum
}

fn check_jacobians_against_series<G: LieGroupExt<Scalar = f64>>(x: &G::Tangent, what: &str) {
    use lie_groups::SquareMatrix;
    let reference = series_right_jacobian::<G>(x);
    // Each side of a threshold the closed forms and their series agree to a
    // few ulps of the entries (their first omitted terms are below 1e-17).
    assert_matrix_close(&G::right_jacobian(x).to_dmatrix(), &reference, 1e-13, what);
    let inverse = G::right_jacobian_inverse(x).unwrap().to_dmatrix();
    let reference_inverse = reference.clone().try_inverse().unwrap();
    assert_matrix_close(&inverse, &reference_inverse, 1e-13, what);
}

/// Each side of every series threshold, the Jacobians of every new group
/// against the independent series.
#[test]
fn jacobians_each_side_of_the_thresholds() {
    let small = f64::SMALL_ANGLE;
    let series = f64::JACOBIAN_SERIES_ANGLE;
    use lie_groups::Real;
    let angles = [
        0.0,
        1e-12,
        small * (1.0 - 1e-6),
        small * (1.0 + 1e-6),
        series * (1.0 - 1e-6),
        series * (1.0 + 1e-6),
        1.0,
        3.0,
    ];
    let axis = Vector3::new(1.0, -2.0, 3.0).normalize();
    for &angle in &angles {
        let w = axis * angle;
        check_jacobians_against_series::<SE2>(&Vector3::new(0.7, -1.3, angle), "SE(2)");
        let x = Vector6::new(0.7, -1.3, 0.4, w[0], w[1], w[2]);
        check_jacobians_against_series::<SE3>(&x, "SE(3)");
        let x9 = SVector::<f64, 9>::from_column_slice(&[
            0.7, -1.3, 0.4, w[0], w[1], w[2], -0.2, 0.9, 1.1,
        ]);
        check_jacobians_against_series::<SE23>(&x9, "SE_2(3)");
        for sigma in [0.0, small * (1.0 - 1e-6), small * (1.0 + 1e-6), -0.8, 2.0] {
            let x7 =
                SVector::<f64, 7>::from_column_slice(&[0.7, -1.3, 0.4, w[0], w[1], w[2], sigma]);
            check_jacobians_against_series::<Sim3>(&x7, "Sim(3)");
        }
    }
}

/// exp and log each side of the thresholds and near pi, against Pade and
/// round trips.
#[test]
fn exp_and_log_near_zero_and_pi() {
    use lie_groups::Real;
    let small = f64::SMALL_ANGLE;
    for angle in [
        1e-300,
        1e-12,
        small * (1.0 - 1e-6),
        small * (1.0 + 1e-6),
        PI - 1e-6,
        PI - 1e-12,
    ] {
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
            let w = Vector3::new(1.0, 2.0, -0.5).normalize() * theta;
            let x6 = Vector6::new(0.3, -0.2, 5.0, w[0], w[1], w[2]);
            // Near pi the log's translation carries J_l^-1 (norm ~ pi^2/4) and
            // the axis error of a 1e-12 margin: a few hundred ulps.
            assert_relative_eq!(SE3::exp(&x6).log(), x6, epsilon = 1e-12);
        }
    }
    // At exactly pi SO(2) returns +pi for sin(pi) > 0 in floating point, and
    // both ends of the cut give the same element.
    let half_turn = SO2::exp(&Vector1::new(PI));
    assert_relative_eq!(half_turn.log()[0].abs(), PI, epsilon = 1e-15);
    assert_relative_eq!(half_turn.log_margin().unwrap().1, 0.0, epsilon = 1e-15);
}

/// manif's small-angle `ljacinv` once had the wrong sign of its `[w]x / 2`
/// term: the left and right inverse Jacobians of the rigid groups must be the
/// inverses of their own Jacobians on each side of the series threshold.
#[test]
fn small_angle_inverse_jacobian_signs() {
    for angle in [1e-5, 1e-3 * (1.0 - 1e-6), 0.1] {
        let w = Vector3::new(0.0, 0.0, angle);
        let x = Vector6::new(1.0, 2.0, 3.0, w[0], w[1], w[2]);
        let left = SE3::left_jacobian(&x) * SE3::left_jacobian_inverse(&x).unwrap();
        let right = SE3::right_jacobian(&x) * SE3::right_jacobian_inverse(&x).unwrap();
        assert_relative_eq!(left, nalgebra::Matrix6::identity(), epsilon = 1e-14);
        assert_relative_eq!(right, nalgebra::Matrix6::identity(), epsilon = 1e-14);
        // The sign itself: J_l^-1 = I - [w]x/2 + O(w^2) on the rotation block.
        let inverse = SO3::left_jacobian_inverse(&w).unwrap();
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
fn conversions_round_trip() {
    let iso2 = Isometry2::new(Vector2::new(1.0, -2.0), 2.5);
    assert_relative_eq!(
        SE2::from_isometry2(&iso2).unwrap().to_isometry2(),
        iso2,
        epsilon = 1e-15
    );
    let iso3 = Isometry3::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.3, 2.0, -1.0));
    let g = SE3::from_isometry3(&iso3).unwrap();
    assert_relative_eq!(g.to_isometry3(), iso3, epsilon = 1e-14);
    assert_relative_eq!(g.matrix(), iso3.to_homogeneous(), epsilon = 1e-14);
    let sim = Similarity3::new(
        Vector3::new(1.0, -2.0, 3.0),
        Vector3::new(0.3, 2.0, -1.0),
        0.25,
    );
    let s = Sim3::from_similarity3(&sim).unwrap();
    assert_relative_eq!(s.matrix(), sim.to_homogeneous(), epsilon = 1e-14);
    assert_relative_eq!(
        s.to_similarity3().to_homogeneous(),
        sim.to_homogeneous(),
        epsilon = 1e-14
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
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, 2.0, -1.0));
    assert_relative_eq!(
        SO3::from_unit_quaternion(&q).unwrap().to_unit_quaternion(),
        q,
        epsilon = 1e-15
    );
    // The action agrees with nalgebra's.
    let p = nalgebra::Point3::new(0.5, -4.0, 2.0);
    assert_relative_eq!(g.act(&p.coords), (iso3 * p).coords, epsilon = 1e-14);
    assert_relative_eq!(s.act(&p.coords), (sim * p).coords, epsilon = 1e-14);
}

#[test]
fn bad_input_gets_named_errors() {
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
    let reflection = Rotation2::from_matrix_unchecked(nalgebra::Matrix2::new(1.0, 0.0, 0.0, -1.0));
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

/// The action Jacobians against central differences (right perturbation of
/// the element, plain perturbation of the point).
fn check_act_jacobians<G: LieGroupExt<Scalar = f64, Point = Vector3<f64>>>(
    g: &G,
    p: &Vector3<f64>,
    what: &str,
) where
    G::ActElementJacobian: lie_groups::DenseMatrix<f64>,
{
    use lie_groups::{DenseMatrix, TangentVector};
    let (q, j_element, j_point) = g.act_with_jacobians(p);
    assert_eq!(q, g.act(p));
    let h = 1e-6;
    let n = g.dim();
    let mut fd = DMatrix::<f64>::zeros(3, n);
    for j in 0..n {
        let mut t = G::Tangent::zeros(n);
        t.as_mut_slice()[j] = h;
        let d = (g.rplus(&t).act(p) - g.rplus(&-t.clone()).act(p)) / (2.0 * h);
        fd.set_column(j, &d);
    }
    // Central differences: O(h^2) truncation and eps/h rounding, ~1e-9 here.
    assert_matrix_close(&j_element.to_dense(), &fd, 1e-8, what);
    let mut fd_point = DMatrix::<f64>::zeros(3, 3);
    for j in 0..3 {
        let mut d = Vector3::zeros();
        d[j] = h;
        fd_point.set_column(j, &((g.act(&(p + d)) - g.act(&(p - d))) / (2.0 * h)));
    }
    assert_matrix_close(&j_point.to_dense(), &fd_point, 1e-8, what);
}

#[test]
fn action_jacobians() {
    let p = Vector3::new(0.5, -4.0, 2.0);
    check_act_jacobians(
        &SE3::exp(&Vector6::new(1.0, 2.0, -3.0, 0.4, -1.1, 2.0)),
        &p,
        "SE(3)",
    );
    let x9 = SVector::<f64, 9>::from_column_slice(&[1.0, 2.0, -3.0, 0.4, -1.1, 2.0, 0.3, 0.2, 0.1]);
    check_act_jacobians(&SE23::exp(&x9), &p, "SE_2(3)");
    let x7 = SVector::<f64, 7>::from_column_slice(&[1.0, 2.0, -3.0, 0.4, -1.1, 2.0, 0.6]);
    check_act_jacobians(&Sim3::exp(&x7), &p, "Sim(3)");
    // The planar groups, through the same differences.
    use lie_groups::DenseMatrix;
    let g = SE2::exp(&Vector3::new(1.0, -2.0, 2.5));
    let p2 = Vector2::new(0.5, -4.0);
    let (_, j_element, _) = g.act_with_jacobians(&p2);
    let h = 1e-6;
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
