//! The value laws of [`LieGroupExt`](crate::LieGroupExt): manif's
//! vocabulary, geodesics and the distance (laws 1, 3 and 4; the Jacobian
//! laws 2 and 5 are checked with the Jacobians).

use super::Case;
use crate::testing::failure::{Failure, ensure};
use crate::testing::layout::{tangent_column, times, to_f64};
use crate::{Factored, FrobeniusMetric, LieGroupExt, Real, SquareMatrix};

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    vocabulary(case)?;
    geodesics(case)?;
    distance(case)
}

/// Law 1: `rplus`, `lplus`, `between` and their inverses `rminus`, `lminus`.
fn vocabulary<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b, x) = (case.a, case.b, case.x);
    let plain = case.plain();
    case.same_matrices(
        &case.matrix(&a.rplus(x)),
        &case.matrix(&a.compose(&case.exp_x)),
        &plain,
        "rplus = a exp(x)",
    )?;
    case.same_matrices(
        &case.matrix(&a.lplus(x)),
        &case.matrix(&case.exp_x.compose(a)),
        &plain,
        "lplus = exp(x) a",
    )?;
    case.same_elements(&a.between(b), &a.inverse().compose(b), "between = a^-1 b")?;
    if case.x_in_domain {
        let kaxk = times(&times(&case.ka, &case.kx), &case.ka);
        case.same_tangents(
            &a.rplus(x).rminus(a),
            x,
            &case.exact(&kaxk),
            "rminus(a exp(x), a) = x",
        )?;
        case.same_tangents(
            &a.lplus(x).lminus(a),
            x,
            &case.exact(&kaxk),
            "lminus(exp(x) a, a) = x",
        )?;
    }
    Ok(())
}

/// Law 3: the geodesic from `a` to `b` starts at `a` and ends at `b`.
fn geodesics<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b) = (case.a, case.b);
    let (zero, one) = (G::Scalar::constant(0.0), G::Scalar::constant(1.0));
    case.same_elements(&a.interpolate(b, zero), a, "interpolate(a, b, 0) = a")?;
    // a exp(log(a^-1 b)) = b whatever branch the log takes; the rounding of
    // a^-1 b, of exp(log) and of the product with a scale with ka^2 kb.
    case.same_matrices(
        &case.matrix(&a.interpolate(b, one)),
        &case.matrix(b),
        &case.exact(&times(&times(&case.ka, &case.ka), &case.kb)),
        "interpolate(a, b, 1) = b",
    )
}

/// Law 4, factor by factor and as a whole to the root sum of squares of the
/// factors' bounds (`|d| - |d'| <= |d - d'|` in R^factors): the definition,
/// symmetry, `d(a, a) = 0` and left invariance.
fn distance<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b, c) = (case.a, case.b, case.c);
    let tol = case.tolerance.relative;
    let factors = case.layout.len();
    let rss = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let d_ab = a.distance(b).as_f64();
    let definition = to_f64(&G::hat(&a.inverse().compose(b).log()).to_dmatrix()).norm();
    ensure(
        (d_ab - definition).abs() <= tol * (1.0 + d_ab),
        "distance = |hat log(a^-1 b)|_F",
        || format!("{d_ab} vs {definition}"),
    )?;
    let f_ab = factor_distances(case, a, b);
    let symmetric: Vec<f64> = (0..factors)
        .map(|f| tol * case.ka[f] * case.kb[f] * (1.0 + f_ab[f]))
        .collect();
    let f_ba = factor_distances(case, b, a);
    for f in 0..factors {
        ensure(
            (f_ab[f] - f_ba[f]).abs() <= symmetric[f],
            "distance is symmetric",
            || format!("factor {f}: {} vs {}", f_ab[f], f_ba[f]),
        )?;
    }
    let d_ba = b.distance(a).as_f64();
    ensure(
        (d_ab - d_ba).abs() <= rss(&symmetric),
        "distance is symmetric",
        || format!("{d_ab} vs {d_ba}"),
    )?;
    let d_aa = a.distance(a).as_f64();
    ensure(
        d_aa <= rss(&case.exact(&case.ka)),
        "distance d(a, a) = 0",
        || format!("{d_aa}"),
    )?;
    let (ca, cb) = (c.compose(a), c.compose(b));
    let f_cacb = factor_distances(case, &ca, &cb);
    let invariant: Vec<f64> = (0..factors)
        .map(|f| symmetric[f] * case.kc[f] * case.kc[f])
        .collect();
    for f in 0..factors {
        ensure(
            (f_cacb[f] - f_ab[f]).abs() <= invariant[f],
            "distance is left-invariant",
            || {
                format!(
                    "factor {f}: d(c a, c b) = {}, d(a, b) = {}",
                    f_cacb[f], f_ab[f]
                )
            },
        )?;
    }
    let d_cacb = ca.distance(&cb).as_f64();
    ensure(
        (d_cacb - d_ab).abs() <= rss(&invariant),
        "distance is left-invariant",
        || format!("d(c a, c b) = {d_cacb}, d(a, b) = {d_ab}"),
    )
}

/// The distance of each factor: `|log(g^-1 h)_f|` in the Frobenius weights.
fn factor_distances<G: LieGroupExt + Factored>(case: &Case<'_, G>, g: &G, h: &G) -> Vec<f64> {
    let v = tangent_column(&g.inverse().compose(h).log());
    case.layout
        .tangent
        .iter()
        .map(|r| {
            r.iter()
                .map(|&i| FrobeniusMetric::frobenius_weight(g, i).as_f64() * v[i] * v[i])
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}
