//! The Jacobians of every operation of [`LieGroupExt`](crate::LieGroupExt)
//! (its law 5): log, compose, inverse, between, rplus and rminus, each
//! returning the plain operation's value, against finite differences under
//! right perturbations of every argument.

use super::{ElementOutput, along, basis, log_is_smooth_within, nudge};
use crate::testing::case::Case;
use crate::testing::failure::Failure;
use crate::testing::layout::{times, to_f64};
use crate::{Factored, LieGroupExt, SquareMatrix};

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    log(case)?;
    compose_and_between(case)?;
    inverse(case)?;
    rplus(case)?;
    rminus(case)
}

/// How close to the cut locus a log may be and still be differenced.
fn usable_log<G: LieGroupExt + Factored>(case: &Case<'_, G>, g: &G) -> bool {
    log_is_smooth_within(g, 4.0 * case.tolerance.step)
}

fn log<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let a = case.a;
    let n = a.dim();
    let log_a = a.log();
    let forward = to_f64(&G::right_jacobian(&log_a).to_dmatrix());
    if let Some((value, j)) =
        case.unless_singular(a.log_with_jacobian(), &forward, "log_with_jacobian")?
    {
        case.same_tangents(
            &value,
            &log_a,
            &case.exact(&case.ka),
            "log_with_jacobian value = log",
        )?;
        if usable_log(case, a) {
            case.log_jacobian(
                &to_f64(&j.to_dmatrix()),
                n,
                |i, s| a.rplus(&basis::<G>(n, i, s)),
                &case.ka,
                "log Jacobian = finite differences",
            )?;
        }
    }
    Ok(())
}

/// `a b` and `a^-1 b`, with respect to each argument.
fn compose_and_between<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    binary(case, "compose", G::compose, G::compose_with_jacobians)?;
    binary(case, "between", G::between, G::between_with_jacobians)
}

/// A product-like operation `op(a, b)`: its value with Jacobians is `op`,
/// and each Jacobian matches finite differences in its argument.
fn binary<G: LieGroupExt + Factored>(
    case: &Case<'_, G>,
    name: &str,
    op: impl Fn(&G, &G) -> G,
    op_with_jacobians: impl Fn(&G, &G) -> (G, G::Jacobian, G::Jacobian),
) -> Result<(), Failure> {
    let (a, b) = (case.a, case.b);
    let n = a.dim();
    let kab = times(&case.ka, &case.kb);
    let output = op(a, b);
    let (value, ja, jb) = op_with_jacobians(a, b);
    let law = format!("{name}_with_jacobians value = {name}");
    case.same_elements(&value, &output, &law)?;
    let fd = case.element_differences(n, |i, s| op(&nudge(a, n, i, s), b), &output);
    let law = format!("{name} Jacobian wrt a = finite differences");
    case.jacobian(&to_f64(&ja.to_dmatrix()), &fd, &kab, &law)?;
    let fd = case.element_differences(n, |i, s| op(a, &nudge(b, n, i, s)), &output);
    let law = format!("{name} Jacobian wrt b = finite differences");
    case.jacobian(&to_f64(&jb.to_dmatrix()), &fd, &kab, &law)
}

fn inverse<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let a = case.a;
    let n = a.dim();
    let a_inverse = a.inverse();
    let (value, j) = a.inverse_with_jacobian();
    case.same_elements(&value, &a_inverse, "inverse_with_jacobian value = inverse")?;
    let fd = case.element_differences(n, |i, s| nudge(a, n, i, s).inverse(), &a_inverse);
    let law = "inverse Jacobian = finite differences";
    case.jacobian(&to_f64(&j.to_dmatrix()), &fd, &case.ka, law)
}

fn rplus<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, x) = (case.a, case.x);
    let n = a.dim();
    let kax = times(&case.ka, &case.kx);
    let moved = a.rplus(x);
    let (value, ja, jx) = a.rplus_with_jacobians(x);
    case.same_elements(&value, &moved, "rplus_with_jacobians value = rplus")?;
    let fd = case.element_differences(n, |i, s| nudge(a, n, i, s).rplus(x), &moved);
    let law = "rplus Jacobian wrt a = finite differences";
    case.jacobian(&to_f64(&ja.to_dmatrix()), &fd, &kax, law)?;
    let fd = case.differences(
        n,
        &case.tangent_steps(x),
        |i, s| a.rplus(&along::<G>(x, i, s)),
        |g| g.clone(),
        ElementOutput::Right(&moved),
    );
    let law = "rplus Jacobian wrt x = finite differences";
    case.jacobian(&to_f64(&jx.to_dmatrix()), &fd, &kax, law)
}

fn rminus<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b) = (case.a, case.b);
    let n = a.dim();
    let kab = times(&case.ka, &case.kb);
    let d = a.rminus(b);
    let forward = to_f64(&G::right_jacobian(&d).to_dmatrix());
    let Some((value, ja, jb)) = case.unless_singular(
        a.rminus_with_jacobians(b),
        &forward,
        "rminus_with_jacobians",
    )?
    else {
        return Ok(());
    };
    case.same_tangents(
        &value,
        &d,
        &case.exact(&kab),
        "rminus_with_jacobians value = rminus",
    )?;
    if usable_log(case, &b.between(a)) {
        case.log_jacobian(
            &to_f64(&ja.to_dmatrix()),
            n,
            |i, s| b.between(&nudge(a, n, i, s)),
            &kab,
            "rminus Jacobian wrt a = finite differences",
        )?;
        case.log_jacobian(
            &to_f64(&jb.to_dmatrix()),
            n,
            |i, s| nudge(b, n, i, s).between(a),
            &kab,
            "rminus Jacobian wrt b = finite differences",
        )?;
    }
    Ok(())
}
