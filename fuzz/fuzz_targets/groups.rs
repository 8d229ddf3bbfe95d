//! Group constructors and maps from arbitrary f64 bit patterns, on every
//! group of the crate: each call returns Ok, a typed error, or (for the
//! unchecked maps) a value; none panics; and exp(log g) = g whenever both
//! checked maps succeed.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::prelude::*;
use lie_groups::{GA, GS, GT, Metric, Power, Rn, SO3, SquareMatrix, TangentVector};
use nalgebra::{DVector, Matrix3, Vector2, Vector3, Vector6};
use numbers::numbers;

/// The unchecked vocabulary must not panic on any element and tangent; the
/// checked maps must agree with each other where both succeed.
fn exercise<G: LieGroupExt<Scalar = f64>>(x: &G::Tangent, point: &G::Point, t: f64) {
    let _ = G::exp(x);
    let _ = G::vee(&G::hat(x));
    let _ = G::right_jacobian(x);
    let _ = G::left_jacobian(x);
    let _ = G::right_jacobian_inverse(x);
    let _ = G::left_jacobian_inverse(x);
    let Ok(g) = G::try_exp(x) else {
        return;
    };
    let _ = g.act(point);
    let _ = g.adjoint();
    let _ = g.interpolate(&g.inverse(), t);
    let _ = g.distance_with(&g.inverse(), &Metric::coordinate());
    let Ok(back) = g.try_log() else {
        return;
    };
    let Ok(again) = G::try_exp(&back) else {
        return;
    };
    let (m, m_again) = (g.matrix().to_dmatrix(), again.matrix().to_dmatrix());
    let size = m.amax().max(1.0);
    let gap = (&m - &m_again).amax();
    // Relative to the element's size and to how far exp(log) had to reach.
    let reach = back.as_slice().iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    assert!(
        gap <= 1e-9 * size * reach,
        "exp(log g) != g: gap {gap:e}, size {size:e}, tangent {back:?}"
    );
}

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let at = |i: usize| x.get(i).copied().unwrap_or(0.0);
    let _ = SO3::from_matrix(Matrix3::from_fn(|r, c| at(3 * r + c)));
    let _ = SO3::from_matrix_with_tolerance(Matrix3::from_fn(|r, c| at(3 * r + c)), at(9));
    let _ = SO3::from_axis_angle(&Vector3::new(at(0), at(1), at(2)), at(3));
    let _ = GA::new(at(0), at(1));
    let _ = GS::new(at(2));
    let _ = Metric::diagonal(x.iter().take(6).copied().collect());
    let t = at(7);
    let w = Vector3::new(at(0), at(1), at(2));
    exercise::<SO3>(&w, &Vector3::new(at(3), at(4), at(5)), t);
    exercise::<GA>(&Vector2::new(at(3), at(4)), &Vector2::new(at(5), at(6)), t);
    exercise::<GS>(&nalgebra::Vector1::new(at(5)), &at(6), t);
    let tangent6 = Vector6::new(at(0), at(1), at(2), at(3), at(4), at(5));
    exercise::<GT>(&tangent6, &Default::default(), t);
    // Dense matrices of runtime-sized groups grow with the square of the
    // size: a few factors are enough to reach every code path.
    let head = &x[..x.len().min(24)];
    let vector = DVector::from_column_slice(head);
    exercise::<Rn>(&vector, &vector, t);
    // As many G_T factors as the head holds whole; the head itself is a
    // tangent of the wrong length unless it is a multiple of 6.
    let _ = Power::<GT>::try_exp(&vector);
    let whole = DVector::from_column_slice(&head[..head.len() / 6 * 6]);
    let points = vec![Default::default(); whole.len() / 6];
    exercise::<Power<GT>>(&whole, &points, t);
});
