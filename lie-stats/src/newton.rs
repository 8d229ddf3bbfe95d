//! The Newton step of a mean (docs/math.md, section 14c): beside the
//! weighted log sum `F = sum_i w_i x_i`, `x_i = log(mu^-1 p_i)`, a pass sums
//! the blocks of `H = sum_i w_i J_l^-1(x_i)` on the factors, and the step
//! solves `H delta = F` factor by factor. Where the fixed step
//! `mu exp(F)` converges linearly (at a rate near `|I - H|`), this one
//! converges quadratically: for means by passes over large populations,
//! each iteration saved is a pass over the data.

use crate::split;
use lie_groups::{Factored, LieGroupExt, Real, TangentVector};

use nalgebra::DMatrix;
use std::ops::Range;

/// Factors per piece of the parallel block sums (each piece sums its
/// factors sample after sample, so the sums are the serial ones to the bit
/// whatever the thread count).
const FACTORS_PER_PIECE: usize = 512;

/// How much longer than the fixed step a factor's Newton step may be: past
/// it the local model is not trusted and the factor takes the fixed step.
const LONGEST_STEP: f64 = 2.0;

/// The number of block entries of `factors`: the sum of their squared sizes.
pub(crate) fn block_len(factors: &[Range<usize>]) -> usize {
    factors.iter().map(|r| r.len() * r.len()).sum()
}

/// Adds `sum_i w_i J_l^-1(x_i)` on the factors of `estimate` to `blocks`
/// (`logs[i]` the log of sample `i`, `weights[i]` its weight), in
/// parallel over pieces of factors, each summed in sample order. A piece
/// whose blocks cannot be computed (a singular `J_l`, which logs of angle
/// at most pi never meet) is set to zero, which [`newton_update`] answers
/// with the fixed step.
pub(crate) fn add_jacobian_blocks<G: LieGroupExt + Factored>(
    estimate: &G,
    logs: &[G::Tangent],
    weights: &[G::Scalar],
    blocks: &mut [G::Scalar],
) {
    let ranges = estimate.factor_ranges();
    let mut pieces = Vec::new();
    let mut rest = blocks;
    for (start, len) in split::pieces(ranges.len(), FACTORS_PER_PIECE) {
        let factors = start..start + len;
        let (piece, tail) = rest.split_at_mut(block_len(&ranges[factors.clone()]));
        pieces.push((factors, piece));
        rest = tail;
    }
    split::map(pieces, |(factors, piece)| {
        for (x, &w) in logs.iter().zip(weights) {
            if estimate
                .add_left_jacobian_inverse_blocks(x, w, factors.clone(), piece)
                .is_err()
            {
                piece.fill(G::Scalar::constant(0.0));
                return;
            }
        }
    });
}

/// The Newton update `delta` from the weighted log sum `update` and the
/// summed blocks: per factor the solution of `H_k delta_k = F_k`, or the
/// fixed step `F_k` where `H_k` is singular, not finite, or the solution
/// is more than [`LONGEST_STEP`] times as long as `F_k` (far from the mean,
/// where the quadratic model does not hold).
pub(crate) fn newton_update<G: LieGroupExt + Factored>(
    estimate: &G,
    update: &G::Tangent,
    blocks: &[G::Scalar],
) -> G::Tangent {
    let mut delta = update.clone();
    let coordinates = delta.as_mut_slice();
    let mut offset = 0;
    for range in estimate.factor_ranges() {
        let m = range.len();
        let h = DMatrix::from_fn(m, m, |i, j| blocks[offset + i * m + j].as_f64());
        offset += m * m;
        let f = nalgebra::DVector::from_fn(m, |i, _| update.as_slice()[range.start + i].as_f64());
        let Some(step) = h.lu().solve(&f) else {
            continue;
        };
        let trusted = step.iter().all(|s| s.is_finite()) && step.norm() <= LONGEST_STEP * f.norm();
        if trusted {
            for (c, s) in coordinates[range].iter_mut().zip(step.iter()) {
                *c = G::Scalar::constant(*s);
            }
        }
    }
    delta
}
