//! Sim(3): Sophus's elements (rotations by exactly pi among them) and
//! tangents, the Jacobians against an independent series each side of the
//! thresholds (of the rotation angle and of the log-scale), the nalgebra
//! conversions and the action Jacobians.

mod common;

use approx::assert_relative_eq;
use common::{
    act_point, assert_matrix_close, check_act_jacobians, check_jacobians_against_series, dense,
    threshold_angles, threshold_axis,
};
use lie_groups::{LieGroup, Real, SO3, Sim3};
use nalgebra::{SVector, Similarity3, Vector3};
use std::f64::consts::PI;

/// Sophus's `test/core/test_sim3.cpp` tangents `(upsilon, omega, sigma)`.
const SOPHUS_SIM3_TANGENTS: [[f64; 7]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.1],
    [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.1],
    [-1.0, 1.0, 0.0, 0.0, 0.0, 1.0, -0.1],
    [20.0, -1.0, 0.0, -1.0, 1.0, 0.0, -0.1],
    [30.0, 5.0, -1.0, 20.0, -1.0, 0.0, 1.5],
];

/// Closed-form exp against nalgebra's Pade `expm` of the algebra element
/// (independent of every closed form here), on the peers' tangents; the
/// tolerance grows with `|hat x|` as Pade's scaling-and-squaring error does.
#[test]
fn sophus_tangents_against_pade() {
    for x in SOPHUS_SIM3_TANGENTS {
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

/// Each side of every series threshold of the rotation angle, with the
/// log-scale at 0, each side of `f64::SMALL_ANGLE` (where `(e^z - 1)/z`
/// switches to its series), and moderate, the Jacobians against the
/// independent series.
#[test]
fn jacobians_each_side_of_the_thresholds() {
    let small = f64::SMALL_ANGLE;
    for angle in threshold_angles() {
        let w = threshold_axis() * angle;
        for sigma in [0.0, small * (1.0 - 1e-6), small * (1.0 + 1e-6), -0.8, 2.0] {
            let x7 =
                SVector::<f64, 7>::from_column_slice(&[0.7, -1.3, 0.4, w[0], w[1], w[2], sigma]);
            check_jacobians_against_series::<Sim3>(&x7, "Sim(3)");
        }
    }
}

#[test]
fn conversions_round_trip_and_act_as_nalgebra() {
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
    let p = nalgebra::Point3::from(act_point());
    assert_relative_eq!(s.act(&p.coords), (sim * p).coords, epsilon = 1e-14);
}

#[test]
fn action_jacobians() {
    let x7 = SVector::<f64, 7>::from_column_slice(&[1.0, 2.0, -3.0, 0.4, -1.1, 2.0, 0.6]);
    check_act_jacobians(&Sim3::exp(&x7), &act_point(), "Sim(3)");
}
