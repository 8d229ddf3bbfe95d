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
use crate::so3::rodrigues_entries;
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
        values: rodrigues_entries(n, s, d, cosine),
    }
}

/// The rotation vectors of row-major rotation matrices, valid where every
/// entry is finite: the scalar `log_with_half_angle`, Shepperd's largest
/// pivot as per-lane selects.
#[inline(always)]
pub(crate) fn log<S: Arch>(m: [F<S>; 9]) -> Checked<S, 3> {
    let c = |v: f64| m[0].constant(v);
    let one = c(1.0);
    let (m00, m11, m22) = (m[0], m[4], m[8]);
    let trace = m00 + m11 + m22;
    let skew = [m[7] - m[5], m[2] - m[6], m[3] - m[1]];
    let (s01, s02, s12) = (m[1] + m[3], m[2] + m[6], m[5] + m[7]);
    // The pivot: the trace, else the largest diagonal entry.
    // A register whose lanes all take the trace (every rotation below
    // pi/2, the usual mesh) skips the selects: the same values.
    let by_trace = trace.ge(m00) & trace.ge(m11) & trace.ge(m22);
    let (scalar, vector) = if (!by_trace).any() {
        let first = m00.ge(m11) & m00.ge(m22);
        let second = m11.ge(m22);
        let choose = |t: F<S>, k0: F<S>, k1: F<S>, k2: F<S>| {
            t.or_where(by_trace, k0.or_where(first, k1.or_where(second, k2)))
        };
        (
            choose(one + trace, skew[0], skew[1], skew[2]),
            [
                choose(skew[0], one + m00 - m11 - m22, s01, s02),
                choose(skew[1], s01, one + m11 - m00 - m22, s12),
                choose(skew[2], s02, s12, one + m22 - m00 - m11),
            ],
        )
    } else {
        (one + trace, skew)
    };
    // The scalar part is at least 1 on the trace's pivot, so the flip
    // happens on the diagonal's only, as in the scalar code.
    let flip = scalar.lt(c(0.0));
    let cw = (-scalar).or_where(flip, scalar);
    // Written out: `[T; N]::map` is a function of its own, compiled outside
    // the target features (it made the kernel 2.2x slower).
    let flipped = |x: F<S>| (-x).or_where(flip, x);
    let v = [flipped(vector[0]), flipped(vector[1]), flipped(vector[2])];
    let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let s = s2.sqrt();
    // A non-finite entry makes the quaternion's scalar part or its vector's
    // norm non-finite (every entry is in one of them, inf - inf is NaN), and
    // so this sum; huge finite entries may too, and merely run the scalar
    // code.
    let valid = (cw.abs() + s).le(c(f64::MAX));

    // h = atan2(s, c) by one atan of a ratio in [0, 1], w = v (2h / s).
    let lower = cw.ge(s);
    let a = atan_of_ratio(s.or_where(lower, cw), cw.or_where(lower, s));
    let h = a.or_where(lower, c(std::f64::consts::FRAC_PI_2) - a);
    let mut factor = (h + h) / s;
    // Below r = s/c = SMALL_ANGLE / 2: 2h/s = (2/c)(1 - r^2/3 + r^4/5), only
    // for a register that has a lane in it. (Multiplying by 1/3 and 1/5
    // where the scalar code divides changes these terms, below 1e-6 of the
    // result, by an ulp of theirs.)
    let small_ratio = f64::SMALL_ANGLE * 0.5;
    let small = s2.lt(c(small_ratio * small_ratio) * (cw * cw));
    if small.any() {
        let inverse = one / cw;
        let r2 = s2 * (inverse * inverse);
        let series = (inverse + inverse) * (one - r2 * c(1.0 / 3.0) + r2 * r2 * c(1.0 / 5.0));
        factor = series.or_where(small, factor);
    }
    Checked {
        valid,
        values: [v[0] * factor, v[1] * factor, v[2] * factor],
    }
}
