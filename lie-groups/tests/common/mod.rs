//! Helpers shared by the per-group test files (`so3.rs`, `planar.rs`,
//! `se3.rs`, `sim3.rs`): matrix comparison, the independent series
//! reference for right Jacobians, the finite-difference check of action
//! Jacobians, and the angle lists the rigid groups are checked at.
//!
//! Each test file compiles this module on its own and uses part of it.
#![allow(dead_code)]

use lie_groups::{DenseMatrix, LieGroup, LieGroupExt, Real, SquareMatrix, TangentVector};
use nalgebra::{DMatrix, Vector3};
use std::f64::consts::PI;

/// `|A - B|_F <= tol max(1, |A|_F)`.
pub fn assert_matrix_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    let scale = a.norm().max(1.0);
    let error = (a - b).norm();
    assert!(
        error <= tol * scale,
        "{what}: |A - B| = {error:e}, |A| = {scale:e}\nA = {a}B = {b}"
    );
}

/// A fixed-size square matrix as a dynamic one.
pub fn dense<const N: usize>(m: &nalgebra::SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(N, N, m.as_slice())
}

/// `ad_x` from the algebra: column `j` is `vee([hat x, hat e_j])`.
fn small_adjoint<G: LieGroup<Scalar = f64>>(x: &G::Tangent) -> DMatrix<f64> {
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

/// `J_r(x)` and `J_r^-1(x)` against the independent series.
pub fn check_jacobians_against_series<G: LieGroupExt<Scalar = f64>>(x: &G::Tangent, what: &str) {
    let reference = series_right_jacobian::<G>(x);
    // Each side of a threshold the closed forms and their series agree to a
    // few ulps of the entries (their first omitted terms are below 1e-17).
    assert_matrix_close(&G::right_jacobian(x).to_dmatrix(), &reference, 1e-13, what);
    let inverse = G::right_jacobian_inverse(x).unwrap().to_dmatrix();
    let reference_inverse = reference.clone().try_inverse().unwrap();
    assert_matrix_close(&inverse, &reference_inverse, 1e-13, what);
}

/// The rotation angles the rigid groups' Jacobians are checked at: 0, tiny,
/// each side of both series thresholds (`f64::SMALL_ANGLE`,
/// `f64::JACOBIAN_SERIES_ANGLE`), moderate and large.
pub fn threshold_angles() -> [f64; 8] {
    let small = f64::SMALL_ANGLE;
    let series = f64::JACOBIAN_SERIES_ANGLE;
    [
        0.0,
        1e-12,
        small * (1.0 - 1e-6),
        small * (1.0 + 1e-6),
        series * (1.0 - 1e-6),
        series * (1.0 + 1e-6),
        1.0,
        3.0,
    ]
}

/// The axis the rigid groups' rotations turn about in the threshold checks.
pub fn threshold_axis() -> Vector3<f64> {
    Vector3::new(1.0, -2.0, 3.0).normalize()
}

/// The angle magnitudes exp and log are checked at (each with both signs):
/// subnormal-adjacent, tiny, each side of `f64::SMALL_ANGLE`, and within
/// `1e-6` and `1e-12` of pi.
pub fn near_zero_and_pi_angles() -> [f64; 6] {
    let small = f64::SMALL_ANGLE;
    [
        1e-300,
        1e-12,
        small * (1.0 - 1e-6),
        small * (1.0 + 1e-6),
        PI - 1e-6,
        PI - 1e-12,
    ]
}

/// The action Jacobians against central differences (right perturbation of
/// the element, plain perturbation of the point).
pub fn check_act_jacobians<G: LieGroupExt<Scalar = f64, Point = Vector3<f64>>>(
    g: &G,
    p: &Vector3<f64>,
    what: &str,
) where
    G::ActElementJacobian: DenseMatrix<f64>,
{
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

/// The point the action Jacobians are checked at.
pub fn act_point() -> Vector3<f64> {
    Vector3::new(0.5, -4.0, 2.0)
}
