//! The value laws of [`ClosedForms`](crate::ClosedForms): each replaceable
//! operation agrees with its generic derivation (laws 3 to 5 here; the
//! Jacobian forms, laws 1 and 2, are checked with the Jacobians).

use super::Case;
use crate::testing::failure::{Failure, ensure, fail};
use crate::testing::layout::times;
use crate::testing::strategies::poisoned;
use crate::{Factored, LieGroupExt, Real};

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, b, x) = (case.a, case.b, case.x);
    case.same_tangents(
        &a.compose_log(b),
        &a.compose(b).log(),
        &case.exact(&times(&case.ka, &case.kb)),
        "compose_log(a, b) = log(a b)",
    )?;
    try_exp(case, x)?;
    // What `validate` accepts, `validate_computed` accepts; so does it
    // every element the closed forms make.
    for (element, what) in [
        (a, "a sample"),
        (&case.exp_x, "exp(x)"),
        (&a.compose(b), "a b"),
    ] {
        if element.validate().is_ok() && element.validate_computed().is_err() {
            return Err(fail(
                "validate_computed",
                format!("{what} passes validate only"),
            ));
        }
        if let Err(e) = element.validate_computed() {
            return Err(fail("validate_computed", format!("{what}: {e}")));
        }
    }
    Ok(())
}

/// Law 4: `try_exp(x)` is `exp(x)` where that is valid, and an error for a
/// tangent with a NaN coordinate.
fn try_exp<G: LieGroupExt + Factored>(case: &Case<'_, G>, x: &G::Tangent) -> Result<(), Failure> {
    match G::try_exp(x) {
        Ok(g) => case.same_elements(&g, &case.exp_x, "try_exp(x) = exp(x)")?,
        Err(e) => ensure(
            case.exp_x.validate().is_err(),
            "try_exp(x) = exp(x)",
            || format!("refused a valid exp(x): {e}"),
        )?,
    }
    let poisoned_x = poisoned(x.clone(), 0, G::Scalar::constant(f64::NAN));
    ensure(
        G::try_exp(&poisoned_x).is_err(),
        "try_exp refuses a NaN tangent",
        || format!("accepted {poisoned_x:?}"),
    )
}
