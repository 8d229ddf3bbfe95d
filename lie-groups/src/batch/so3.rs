//! The SO(3) exp and log of [`SO3`](crate::SO3), lane by lane.
//!
//! Both replicate the scalar closed forms operation for operation (same
//! branches, same order of IEEE operations, no fusing), so that the only
//! differences to the scalar code come from the elementary functions of
//! [`super::elementary`]. Branches become per-lane selects; a register with a
//! lane outside the kernels' domain (non-finite input, rotation angle above
//! `2 SIN_COS_LIMIT`) is left to the scalar code.

use super::dispatch::LaneKernel;
use super::elementary::{SIN_COS_LIMIT, atan_of_ratio, sin_cos};
use super::lanes::{Arch, Checked, F};
use crate::{LieGroup, Real, SO3};
use nalgebra::{Matrix3, Vector3};

/// The SO(3) exp: rotation vector to row-major matrix.
pub(crate) struct Exp;

impl LaneKernel<3, 9> for Exp {
    #[inline(always)]
    fn lanes<S: Arch>(&self, w: [F<S>; 3]) -> Checked<S, 9> {
        exp(w)
    }

    fn scalar(&self, w: [f64; 3]) -> [f64; 9] {
        let m = SO3::exp(&Vector3::from(w)).matrix();
        std::array::from_fn(|k| m[(k / 3, k % 3)])
    }
}

/// The SO(3) log: row-major matrix to rotation vector.
pub(crate) struct Log;

impl LaneKernel<9, 3> for Log {
    #[inline(always)]
    fn lanes<S: Arch>(&self, m: [F<S>; 9]) -> Checked<S, 3> {
        log(m)
    }

    fn scalar(&self, m: [f64; 9]) -> [f64; 3] {
        let w = SO3::from_matrix_unchecked(Matrix3::from_row_slice(&m)).log();
        [w[0], w[1], w[2]]
    }
}

/// Row-major rotation matrices of `exp(w)`, valid where the angle is finite
/// and at most `2 SIN_COS_LIMIT`.
#[inline(always)]
pub(crate) fn exp<S: Arch>(w: [F<S>; 3]) -> Checked<S, 9> {
    let [x, y, z] = w;
    let c = |v: f64| x.constant(v);
    let theta2 = x * x + y * y + z * z;
    let valid = theta2.lt(c(4.0 * SIN_COS_LIMIT * SIN_COS_LIMIT)); // false for NaN
    let one = c(1.0);
    // Rodrigues with the half-angle forms.
    let theta = theta2.sqrt();
    let inverse = one / theta;
    let (sin_half, cos_half) = sin_cos(theta * c(0.5));
    // (`2 x` as `x + x`, the same bits: on the adders, which this kernel
    // leaves idler than the multipliers.)
    let twice_sin_half = sin_half + sin_half;
    let mut n = [x * inverse, y * inverse, z * inverse];
    let mut s = twice_sin_half * cos_half;
    let mut d = twice_sin_half * sin_half;
    let mut cosine = one - d;
    // The Taylor branch, R = I + a [w]x + b (w w^T - t^2 I), only for a
    // register that has a lane in it (each lane's value is its branch's
    // either way).
    let small = theta2.lt(c(f64::SMALL_ANGLE * f64::SMALL_ANGLE));
    if small.any() {
        // (Multiplying by 1/6 where the scalar code divides by 6 changes
        // these terms, below 1e-7 of the result, by an ulp of theirs: far
        // below an ulp of the result; divisions cost as much as the rest of
        // the kernel.)
        let a = one - theta2 * c(1.0 / 6.0) + theta2 * theta2 * c(1.0 / 120.0);
        let b = c(0.5) - theta2 * c(1.0 / 24.0) + theta2 * theta2 * c(1.0 / 720.0);
        n = [
            x.or_where(small, n[0]),
            y.or_where(small, n[1]),
            z.or_where(small, n[2]),
        ];
        s = a.or_where(small, s);
        d = b.or_where(small, d);
        cosine = (one - b * theta2).or_where(small, cosine);
    }
    Checked {
        valid,
        values: rodrigues(n, s, d, cosine),
    }
}

/// `R = c I + s [n]x + d n n^T`, in the order of the scalar `rodrigues`.
#[inline(always)]
fn rodrigues<S: Arch>(n: [F<S>; 3], s: F<S>, d: F<S>, c: F<S>) -> [F<S>; 9] {
    let [x, y, z] = n;
    let (dx, dy, dz) = (d * x, d * y, d * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    [
        c + dx * x,
        dx * y - sz,
        dx * z + sy,
        dx * y + sz,
        c + dy * y,
        dy * z - sx,
        dx * z - sy,
        dy * z + sx,
        c + dz * z,
    ]
}

/// The rotation vectors of row-major rotation matrices, valid where every
/// entry is finite.
#[inline(always)]
pub(crate) fn log<S: Arch>(m: [F<S>; 9]) -> Checked<S, 3> {
    let c = |v: f64| m[0].constant(v);
    let half = c(0.5);
    let cosine = (m[0] + m[4] + m[8] - c(1.0)) * half;
    let sine_axis = [
        (m[7] - m[5]) * half,
        (m[2] - m[6]) * half,
        (m[3] - m[1]) * half,
    ];
    let sine =
        (sine_axis[0] * sine_axis[0] + sine_axis[1] * sine_axis[1] + sine_axis[2] * sine_axis[2])
            .sqrt();
    let theta = angle_of(sine, cosine);
    // A non-finite entry makes the trace or the skew part non-finite (inf - inf
    // is NaN), and so this sum; huge finite entries may too, and merely run
    // the scalar code.
    let valid = (cosine.abs() + sine).le(c(f64::MAX));

    // Up to 2 pi / 3: the axis from the skew part, w = s (theta / |s|).
    let s2 = sine * sine;
    let series = c(1.0) + s2 * c(1.0 / 6.0) + s2 * s2 * c(3.0 / 40.0);
    let small = sine.lt(c(f64::SMALL_ANGLE));
    let skew_branch = cosine.gt(c(-0.5));
    if !(!skew_branch).any() {
        let theta_over_sine = series.or_where(small, theta / sine);
        let values = [
            sine_axis[0] * theta_over_sine,
            sine_axis[1] * theta_over_sine,
            sine_axis[2] * theta_over_sine,
        ];
        return Checked { valid, values };
    }

    // Beyond: the axis from the symmetric part, column k of the largest
    // diagonal entry of (1 - c) n n^T, w = +-column (theta / |column|). One
    // division serves both branches (the scalar code divides the column by
    // its norm, then multiplies by theta: within an ulp of this).
    let diagonal = [m[0] - cosine, m[4] - cosine, m[8] - cosine];
    let first = diagonal[0].ge(diagonal[1]) & diagonal[0].ge(diagonal[2]);
    let second = !first & diagonal[1].ge(diagonal[2]);
    let (s01, s02, s12) = (
        (m[1] + m[3]) * half,
        (m[2] + m[6]) * half,
        (m[5] + m[7]) * half,
    );
    let choose = |k0: F<S>, k1: F<S>, k2: F<S>| k0.or_where(first, k1.or_where(second, k2));
    let column = [
        choose(diagonal[0], s01, s02),
        choose(s01, diagonal[1], s12),
        choose(s02, s12, diagonal[2]),
    ];
    let norm = (column[0] * column[0] + column[1] * column[1] + column[2] * column[2]).sqrt();
    let along = column[0] * sine_axis[0] + column[1] * sine_axis[1] + column[2] * sine_axis[2];
    let flip = along.lt(c(0.0));
    let factor = theta / sine.or_where(skew_branch, norm);
    let factor = series.or_where(skew_branch & small, factor);
    let direction =
        |k: usize| sine_axis[k].or_where(skew_branch, (-column[k]).or_where(flip, column[k]));
    let values = [
        direction(0) * factor,
        direction(1) * factor,
        direction(2) * factor,
    ];
    Checked { valid, values }
}

/// The scalar `angle_of`: `atan2(sine, cosine)` for `sine >= 0` by one `atan`
/// of a ratio in `[-1, 1]` per octant.
#[inline(always)]
fn angle_of<S: Arch>(sine: F<S>, cosine: F<S>) -> F<S> {
    let c = |v: f64| sine.constant(v);
    let first = cosine.ge(sine);
    let middle = !first & cosine.ge(-sine);
    let a = atan_of_ratio(cosine.or_where(middle, sine), sine.or_where(middle, cosine));
    a.or_where(
        first,
        (c(std::f64::consts::FRAC_PI_2) - a).or_where(middle, c(std::f64::consts::PI) + a),
    )
}
