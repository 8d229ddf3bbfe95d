//! The laws of the core [`LieGroup`](crate::LieGroup) (its `# Laws` 1 to 8,
//! 10's values and 11; the right Jacobian, law 9, and the action's
//! Jacobians are in [`jacobians`](crate::testing)).

use super::Case;
use crate::testing::failure::{Failure, fail};
use crate::testing::layout::{times, to_f64};
use crate::{Factored, LieGroupExt, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    group_laws(case)?;
    exp_log_laws(case)?;
    algebra_laws(case)?;
    adjoint_laws(case)?;
    action_laws(case)?;
    validity(case)
}

/// Laws 1, 2, 3 and 7: associativity, identity, inverse, the matrix
/// homomorphism.
fn group_laws<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b, c) = (case.a, case.b, case.c);
    let ma = case.matrix(a);
    let n = ma.nrows();
    let identity = DMatrix::<f64>::identity(n, n);
    let e = G::exp(&G::Tangent::zeros(a.dim()));
    let plain = case.plain();
    case.same_matrices(
        &case.matrix(&a.compose(b).compose(c)),
        &case.matrix(&a.compose(&b.compose(c))),
        &case.exact(&times(&times(&case.ka, &case.kb), &case.kc)),
        "associativity",
    )?;
    case.same_matrices(&case.matrix(&e.compose(a)), &ma, &plain, "left identity")?;
    case.same_matrices(&case.matrix(&a.compose(&e)), &ma, &plain, "right identity")?;
    let inverse_tolerance = case.exact(&case.ka);
    case.same_matrices(
        &case.matrix(&a.compose(&a.inverse())),
        &identity,
        &inverse_tolerance,
        "right inverse",
    )?;
    case.same_matrices(
        &case.matrix(&a.inverse().compose(a)),
        &identity,
        &inverse_tolerance,
        "left inverse",
    )?;
    case.same_matrices(
        &(ma * case.matrix(b)),
        &case.matrix(&a.compose(b)),
        &plain,
        "matrix homomorphism",
    )
}

/// Laws 4 and 5: `exp(log a) = a`, and `log(exp x) = x` in the domain.
fn exp_log_laws<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let a = case.a;
    case.same_matrices(
        &case.matrix(&G::exp(&a.log())),
        &case.matrix(a),
        &case.exact(&case.ka),
        "exp(log a) = a",
    )?;
    if case.x_in_domain {
        case.same_tangents(
            &case.exp_x.log(),
            case.x,
            &case.exact(&case.kx),
            "log(exp x) = x",
        )?;
    }
    Ok(())
}

/// Law 6: `hat` is linear, `vee` inverts it, and `exp` is the matrix
/// exponential of `hat` (against Pade's `expm`, block by block: the blocks
/// of a block-diagonal matrix exponentiate independently, and one huge
/// block would otherwise set the scaling of all).
fn algebra_laws<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (x, y) = (case.x, case.y);
    let hat = |v: &G::Tangent| to_f64(&G::hat(v).to_dmatrix());
    let s = G::Scalar::constant(0.75);
    let plain = case.plain();
    case.same_matrices(
        &hat(&(x.clone() * s + y.clone())),
        &(hat(x) * 0.75 + hat(y)),
        &plain,
        "hat is linear",
    )?;
    case.same_tangents(&G::vee(&G::hat(x)), x, &plain, "vee(hat x) = x")?;
    let hx = hat(x);
    let n = hx.nrows();
    let mut pade = DMatrix::<f64>::zeros(n, n);
    for indices in &case.layout.matrix {
        let block = hx.select_rows(indices).select_columns(indices).exp();
        for (bi, &i) in indices.iter().enumerate() {
            for (bj, &j) in indices.iter().enumerate() {
                pade[(i, j)] = block[(bi, bj)];
            }
        }
    }
    case.same_matrices(
        &case.matrix(&case.exp_x),
        &pade,
        &case
            .exact(&case.kx)
            .iter()
            .map(|t| t * 10.0)
            .collect::<Vec<_>>(),
        "exp x = expm(hat x) (Pade)",
    )
}

/// Law 8: `a exp(x) a^-1 = exp(Ad_a x)` and `hat(Ad_a x) = A hat(x) A^-1`.
fn adjoint_laws<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, x) = (case.a, case.x);
    let ad_x = a.adjoint().apply(x);
    let ma = case.matrix(a);
    let expx = case.matrix(&case.exp_x);
    let hx = to_f64(&G::hat(x).to_dmatrix());
    case.same_matrices(
        &case.matrix(&a.compose(&case.exp_x).compose(&a.inverse())),
        &case.matrix(&G::exp(&ad_x)),
        &case.exact(&times(&times(&case.ka, &case.ka), &case.block_norms(&expx))),
        "a exp(x) a^-1 = exp(Ad_a x)",
    )?;
    let one_plus: Vec<f64> = case.block_norms(&hx).iter().map(|n| 1.0 + n).collect();
    case.same_matrices(
        &to_f64(&G::hat(&ad_x).to_dmatrix()),
        &(ma * &hx * case.matrix(&a.inverse())),
        &case.exact(&times(&case.ka, &one_plus)),
        "hat(Ad_a x) = A hat(x) A^-1",
    )
}

/// Law 10's values: `act(a b, p) = act(a, act(b, p))` and `act(e, p) = p`.
fn action_laws<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b, p) = (case.a, case.b, case.p);
    let e = G::exp(&G::Tangent::zeros(a.dim()));
    case.same_points(
        &a.compose(b).act(p),
        &a.act(&b.act(p)),
        &case.exact(&times(&case.ka, &case.kb)),
        "act(a b, p) = act(a, act(b, p))",
    )?;
    case.same_points(&e.act(p), p, &case.plain(), "act(e, p) = p")
}

/// Law 11: `validate` accepts the elements the closed forms compute.
fn validity<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    for (element, what) in [(&case.exp_x, "exp(x)"), (&case.a.compose(case.b), "a b")] {
        if let Err(e) = element.validate() {
            return Err(fail(
                "validate accepts computed elements",
                format!("{what}: {e}"),
            ));
        }
    }
    Ok(())
}
