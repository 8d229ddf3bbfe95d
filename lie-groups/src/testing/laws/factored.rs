//! The laws of [`Factored`](crate::Factored).

use super::Case;
use crate::testing::failure::{Failure, ensure};
use crate::{Factored, LieGroupExt, Real};

/// Law 1: the factor ranges partition `0..dim` in order; law 2: the log
/// margin names a factor and is not negative.
pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let a = case.a;
    let ranges = a.factor_ranges();
    let mut next = 0;
    for (f, range) in ranges.iter().enumerate() {
        ensure(
            range.start == next && range.end > range.start,
            "factor ranges partition the coordinates",
            || format!("factor {f} is {range:?}, expected to start at {next}"),
        )?;
        next = range.end;
    }
    ensure(
        next == a.dim(),
        "factor ranges partition the coordinates",
        || format!("they end at {next}, the dimension is {}", a.dim()),
    )?;
    for g in [a, case.b, &case.exp_x] {
        if let Some((factor, margin)) = g.log_margin() {
            ensure(
                factor < ranges.len() && margin.as_f64() >= 0.0,
                "log margin names a factor and is >= 0",
                || format!("factor {factor} of {}, margin {margin:?}", ranges.len()),
            )?;
        }
    }
    Ok(())
}
