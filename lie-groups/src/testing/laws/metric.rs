//! The law of [`FrobeniusMetric`](crate::FrobeniusMetric): the hat basis is
//! orthogonal, each weight is `|hat e_i|_F^2`, and `|hat x|_F^2 = sum_i w_i x_i^2`.

use super::Case;
use crate::testing::failure::{Failure, ensure};
use crate::testing::layout::to_f64;
use crate::{Factored, LieGroupExt, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;
use num_traits::One;

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, x) = (case.a, case.x);
    let n = a.dim();
    let basis = |i: usize| {
        let mut e = G::Tangent::zeros(n);
        e.as_mut_slice()[i] = G::Scalar::one();
        to_f64(&G::hat(&e).to_dmatrix())
    };
    let hats: Vec<DMatrix<f64>> = (0..n).map(basis).collect();
    for i in 0..n {
        let weight = a.frobenius_weight(i).as_f64();
        ensure(
            (hats[i].norm_squared() - weight).abs() <= 1e-12 * weight.max(1.0),
            "Frobenius weight = |hat e_i|^2",
            || {
                format!(
                    "coordinate {i}: weight {weight}, |hat e_i|^2 {}",
                    hats[i].norm_squared()
                )
            },
        )?;
        for j in 0..i {
            let inner = hats[i].dot(&hats[j]);
            ensure(
                inner.abs() <= 1e-12,
                "hat basis is Frobenius-orthogonal",
                || format!("<hat e_{i}, hat e_{j}> = {inner}"),
            )?;
        }
    }
    let by_weights: f64 = (0..n)
        .map(|i| a.frobenius_weight(i).as_f64() * x.as_slice()[i].as_f64().powi(2))
        .sum();
    let direct = to_f64(&G::hat(x).to_dmatrix()).norm_squared();
    ensure(
        (by_weights - direct).abs() <= case.tolerance.relative * direct.max(1.0),
        "|hat x|_F^2 = sum_i w_i x_i^2",
        || format!("{by_weights} vs {direct}"),
    )
}
