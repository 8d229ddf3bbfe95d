//! exp's Jacobians: `J_r` (the core's law 9), `J_l` (the vocabulary's law
//! 2), `exp_with_jacobian` (the closed forms' law 2) and the inverses (the
//! closed forms' law 1 and the vocabulary's law 2), against finite
//! differences.

use super::{ElementOutput, along, basis, log_is_smooth_within};
use crate::testing::case::Case;
use crate::testing::failure::Failure;
use crate::testing::layout::{close_blocks, to_f64};
use crate::{Factored, LieError, LieGroupExt, SquareMatrix};
use nalgebra::DMatrix;

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (x, exp_x) = (case.x, &case.exp_x);
    let n = exp_x.dim();
    let jr = to_f64(&G::right_jacobian(x).to_dmatrix());
    let fd_right = case.differences(
        n,
        &case.tangent_steps(x),
        |j, s| G::exp(&along::<G>(x, j, s)),
        |g| g.clone(),
        ElementOutput::Right(exp_x),
    );
    case.jacobian(
        &jr,
        &fd_right,
        &case.kx,
        "right Jacobian = finite differences",
    )?;
    let jl = to_f64(&G::left_jacobian(x).to_dmatrix());
    let fd_left = case.differences(
        n,
        &case.tangent_steps(x),
        |j, s| G::exp(&along::<G>(x, j, s)),
        |g| g.clone(),
        ElementOutput::Left(exp_x),
    );
    case.jacobian(
        &jl,
        &fd_left,
        &case.kx,
        "left Jacobian = finite differences",
    )?;
    let (value, j) = G::exp_with_jacobian(x);
    case.same_elements(&value, exp_x, "exp_with_jacobian value = exp")?;
    case.jacobian(
        &to_f64(&j.to_dmatrix()),
        &fd_right,
        &case.kx,
        "exp_with_jacobian = finite differences",
    )?;
    // d/dt log(exp(x) exp(t)) = J_r^-1(x) where log(exp x) = x, and never an
    // error where J is invertible; on the left likewise.
    inverse(case, G::right_jacobian_inverse(x), &jr, "right", |j, s| {
        exp_x.compose(&G::exp(&basis::<G>(n, j, s)))
    })?;
    inverse(case, G::left_jacobian_inverse(x), &jl, "left", |j, s| {
        G::exp(&basis::<G>(n, j, s)).compose(exp_x)
    })
}

/// One side's inverse Jacobian: its product with the forward Jacobian is
/// the identity, and it is the derivative of `log` at `exp(x)` perturbed on
/// that side.
fn inverse<G: LieGroupExt + Factored>(
    case: &Case<'_, G>,
    result: Result<G::Jacobian, LieError>,
    forward: &DMatrix<f64>,
    side: &str,
    perturbed: impl Fn(usize, f64) -> G,
) -> Result<(), Failure> {
    let law = format!("{side} Jacobian inverse");
    let Some(inverse) = case.unless_singular(result, forward, &law)? else {
        return Ok(());
    };
    let inverse = to_f64(&inverse.to_dmatrix());
    let n = inverse.nrows();
    let k = forward.norm() * inverse.norm();
    let tangents = &case.layout.tangent;
    close_blocks(
        &(&inverse * forward),
        &DMatrix::<f64>::identity(n, n),
        tangents,
        tangents,
        &vec![case.tolerance.relative * k; case.layout.len()],
        &format!("{law} * J_{} = I", &side[..1]),
    )?;
    if case.x_in_domain && log_is_smooth_within(&case.exp_x, 4.0 * case.tolerance.step) {
        case.log_jacobian(
            &inverse,
            n,
            perturbed,
            &case.kx,
            &format!("{law} = finite differences"),
        )?;
    }
    Ok(())
}
