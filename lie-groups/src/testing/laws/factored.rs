//! The laws of [`Factored`](crate::Factored).

use super::Case;
use crate::testing::failure::{Failure, ensure, fail};
use crate::{Factored, LieGroupExt, Real, SquareMatrix};

/// Law 1: the factor ranges partition `0..dim` in order; law 2: the log
/// margin names a factor and is not negative; law 3: the left Jacobian
/// inverse's blocks (see [`jacobian_blocks`]).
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
    jacobian_blocks(case)
}

/// Law 3: `J_l^-1(x)` is zero off the factors' diagonal blocks, and
/// `add_left_jacobian_inverse_blocks` adds `weight` times those blocks
/// (to the same bits as the dense matrix gives them), failing where the
/// dense one fails.
fn jacobian_blocks<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, x) = (case.a, case.x);
    let ranges = a.factor_ranges();
    let size: usize = ranges.iter().map(|r| r.len() * r.len()).sum();
    let mut blocks = vec![G::Scalar::constant(1.0); size];
    let weight = G::Scalar::constant(0.5);
    let added = a.add_left_jacobian_inverse_blocks(x, weight, 0..ranges.len(), &mut blocks);
    let dense = match (G::left_jacobian_inverse(x), added) {
        (Ok(dense), Ok(())) => dense,
        (Err(_), Err(_)) => return Ok(()),
        (dense, added) => {
            return Err(fail(
                "left Jacobian inverse blocks",
                format!(
                    "the dense inverse gives {:?}, the blocks {added:?}",
                    dense.err()
                ),
            ));
        }
    };
    let factor_of = |i: usize| ranges.iter().position(|r| r.contains(&i));
    let largest = (0..a.dim())
        .flat_map(|i| (0..a.dim()).map(move |j| (i, j)))
        .fold(0.0_f64, |m, (i, j)| m.max(dense.entry(i, j).as_f64().abs()));
    for i in 0..a.dim() {
        for j in 0..a.dim() {
            let entry = dense.entry(i, j).as_f64();
            let off = factor_of(i) != factor_of(j);
            ensure(
                !off || entry.abs() <= case.tolerance.relative * largest,
                "J_l^-1 is block-diagonal on the factors",
                || format!("entry ({i}, {j}) is {entry:e}, across two factors"),
            )?;
        }
    }
    let mut k = 0;
    for range in &ranges {
        for i in range.clone() {
            for j in range.clone() {
                let expected = G::Scalar::constant(1.0) + weight * dense.entry(i, j);
                ensure(
                    blocks[k] == expected,
                    "left Jacobian inverse blocks",
                    || {
                        format!(
                            "block entry ({i}, {j}) is {:?}, expected {expected:?}",
                            blocks[k]
                        )
                    },
                )?;
                k += 1;
            }
        }
    }
    Ok(())
}
