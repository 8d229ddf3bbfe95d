//! The G_T exp and log as one kernel: the SO(3), G_A and G_S kernels on the
//! same register of elements, so that one pass over the columns serves all
//! three and their independent work overlaps (a division of one hides behind
//! the polynomials of another).

use super::dispatch::LaneKernel;
use super::lanes::{Arch, Checked, F};
use super::storage::Stored;
use super::{scaling, so3};
use crate::{GT, LieGroup};
use nalgebra::{Matrix3, Vector6};

/// Tangent `(w, u, v, log s)` to the rotation's nine entries, `U`, `V`, `s`.
pub(crate) struct Exp;

impl LaneKernel<6, 12> for Exp {
    #[inline(always)]
    fn lanes<S: Arch>(&self, x: [F<S>; 6]) -> Checked<S, 12> {
        let r = so3::exp([x[0], x[1], x[2]]);
        let a = scaling::ga_exp([x[3], x[4]]);
        let s = scaling::gs_exp([x[5]]);
        let v = r.values;
        Checked {
            valid: r.valid & a.valid & s.valid,
            values: [
                v[0],
                v[1],
                v[2],
                v[3],
                v[4],
                v[5],
                v[6],
                v[7],
                v[8],
                a.values[0],
                a.values[1],
                s.values[0],
            ],
        }
    }

    fn scalar(&self, x: [f64; 6]) -> [f64; 12] {
        values(&GT::exp(&Vector6::from(x)))
    }
}

/// The rotation's nine entries, `U`, `V`, `s` to the tangent `(w, u, v, log s)`.
pub(crate) struct Log;

impl LaneKernel<12, 6> for Log {
    #[inline(always)]
    fn lanes<S: Arch>(&self, g: [F<S>; 12]) -> Checked<S, 6> {
        let w = so3::log([g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8]]);
        let a = scaling::ga_log([g[9], g[10]]);
        let s = scaling::gs_log([g[11]]);
        Checked {
            valid: w.valid & a.valid & s.valid,
            values: [
                w.values[0],
                w.values[1],
                w.values[2],
                a.values[0],
                a.values[1],
                s.values[0],
            ],
        }
    }

    fn scalar(&self, g: [f64; 12]) -> [f64; 6] {
        let mut rotation = [0.0; 9];
        rotation.copy_from_slice(&g[..9]);
        let [wx, wy, wz] = so3::Log.scalar(rotation);
        let [u, v] = scaling::GaLog.scalar([g[9], g[10]]);
        let [log_s] = scaling::GsLog.scalar([g[11]]);
        [wx, wy, wz, u, v, log_s]
    }
}

/// The twelve stored values of an element: the rotation row by row, `U`, `V`, `s`.
pub(crate) fn values(g: &GT) -> [f64; 12] {
    g.to_numbers()
}

/// The element of twelve stored values (unchecked, as stored).
pub(crate) fn element(v: [f64; 12]) -> GT {
    GT::from_numbers(v)
}

/// The product `a b` of stored values, operation for operation as the
/// scalar `compose`: nalgebra's 3x3 product ([`product3`]), `(U_b + U_a
/// V_b, V_a V_b)` and `s_a s_b`, so that the product's bits equal the scalar
/// code's.
#[inline(always)]
fn compose<S: Arch>(a: &[F<S>; 12], b: &[F<S>; 12]) -> [F<S>; 12] {
    let r = product3(
        &[a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]],
        &[b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8]],
    );
    [
        r[0],
        r[1],
        r[2],
        r[3],
        r[4],
        r[5],
        r[6],
        r[7],
        r[8],
        b[9] + a[9] * b[10],
        a[10] * b[10],
        a[11] * b[11],
    ]
}

/// The product of two 3x3 matrices (row by row) as nalgebra forms it:
/// `(a_i0 b_0j + a_i1 b_1j) + a_i2 b_2j`, unfused.
#[inline(always)]
fn product3<S: Arch>(a: &[F<S>; 9], b: &[F<S>; 9]) -> [F<S>; 9] {
    let entry =
        |i: usize, j: usize| a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    [
        entry(0, 0),
        entry(0, 1),
        entry(0, 2),
        entry(1, 0),
        entry(1, 1),
        entry(1, 2),
        entry(2, 0),
        entry(2, 1),
        entry(2, 2),
    ]
}

/// The matrix `(R F^T) (s A) F` of an element's stored values in the frame
/// `F` (row by row), operation for operation as the scalar expression of
/// [`FramedExp::scalar`]: `s A` multiplies every entry of
/// [`GA::matrix3`](crate::GA::matrix3), zeros included.
#[inline(always)]
fn in_frame<S: Arch>(g: &[F<S>; 12], f: &[F<S>; 9]) -> [F<S>; 9] {
    let transposed = [f[0], f[3], f[6], f[1], f[4], f[7], f[2], f[5], f[8]];
    let back = product3(
        &[g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8]],
        &transposed,
    );
    let (one, zero, s) = (g[0].constant(1.0), g[0].constant(0.0), g[11]);
    let scaled = [
        one * s,
        g[9] * s,
        zero * s,
        zero * s,
        g[10] * s,
        zero * s,
        zero * s,
        zero * s,
        one * s,
    ];
    product3(&product3(&back, &scaled), f)
}

/// `mu exp(x)` in a frame: the mean's twelve stored values, the tangent
/// `(w, u, v, log s)` and the frame's nine entries (row by row) to the nine
/// entries (row by row) of the product's matrix in the frame, `R F^T (s A)
/// F`, then the product's `V` and `s` (what says whether it is an element).
/// The product is formed as [`compose`], the exponential as [`Exp`]: the
/// values are those of `exp`, then `compose`, then the matrix, stored
/// between.
pub(crate) struct FramedExp;

// Index loops on purpose (see `dispatch::run_lanes`).
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
impl LaneKernel<27, 11> for FramedExp {
    #[inline(always)]
    fn lanes<S: Arch>(&self, x: [F<S>; 27]) -> Checked<S, 11> {
        let mut mean = [x[0]; 12];
        for k in 0..12 {
            mean[k] = x[k];
        }
        let mut frame = [x[0]; 9];
        for k in 0..9 {
            frame[k] = x[18 + k];
        }
        let exp = Exp.lanes([x[12], x[13], x[14], x[15], x[16], x[17]]);
        let g = compose(&mean, &exp.values);
        let q = in_frame(&g, &frame);
        Checked {
            valid: exp.valid,
            values: [
                q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], g[10], g[11],
            ],
        }
    }

    fn scalar(&self, x: [f64; 27]) -> [f64; 11] {
        let mut mean = [0.0; 12];
        mean.copy_from_slice(&x[..12]);
        let g = element(mean).compose(&GT::exp(&Vector6::from_column_slice(&x[12..18])));
        let frame = Matrix3::from_row_slice(&x[18..]);
        let back = g.rotation().as_matrix() * frame.transpose();
        let q = back * (g.affine().matrix3() * g.scale().scale()) * frame;
        let mut out = [0.0; 11];
        for (k, value) in out.iter_mut().take(9).enumerate() {
            *value = q[(k / 3, k % 3)];
        }
        out[9] = g.affine().v();
        out[10] = g.scale().scale();
        out
    }
}

/// `log(a g)` of one fixed element `a` (stored values) and each stored `g`.
pub(crate) struct LeftComposeLog(pub(crate) [f64; 12]);

// Index loops on purpose (see `dispatch::run_lanes`): adaptors and slice
// copies are functions of their own, compiled outside the target features.
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
impl LaneKernel<12, 6> for LeftComposeLog {
    #[inline(always)]
    fn lanes<S: Arch>(&self, g: [F<S>; 12]) -> Checked<S, 6> {
        let simd = g[0].simd();
        let mut a = [g[0]; 12];
        for k in 0..12 {
            a[k] = F::splat(simd, self.0[k]);
        }
        Log.lanes(compose(&a, &g))
    }

    fn scalar(&self, g: [f64; 12]) -> [f64; 6] {
        compose_log_scalar(self.0, g)
    }
}

/// `log(a_i g_i)` of pairs of stored elements (`a`'s twelve values, then `g`'s).
pub(crate) struct ComposeLog;

#[allow(clippy::manual_memcpy)] // (as above)
impl LaneKernel<24, 6> for ComposeLog {
    #[inline(always)]
    fn lanes<S: Arch>(&self, x: [F<S>; 24]) -> Checked<S, 6> {
        let mut a = [x[0]; 12];
        let mut g = [x[0]; 12];
        for k in 0..12 {
            a[k] = x[k];
            g[k] = x[12 + k];
        }
        Log.lanes(compose(&a, &g))
    }

    fn scalar(&self, x: [f64; 24]) -> [f64; 6] {
        let mut a = [0.0; 12];
        let mut g = [0.0; 12];
        a.copy_from_slice(&x[..12]);
        g.copy_from_slice(&x[12..]);
        compose_log_scalar(a, g)
    }
}

/// The scalar code's `log(a g)` (what `Power::<GT>::compose_log` does per factor).
fn compose_log_scalar(a: [f64; 12], g: [f64; 12]) -> [f64; 6] {
    let x = element(a).compose(&element(g)).log();
    [x[0], x[1], x[2], x[3], x[4], x[5]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The framed kernel on lanes is its scalar twin bit for bit (pulp's
    /// one-lane portable code, whose operations are the SIMD ones), with the
    /// exponential replaced by the scalar one (the only step allowed to
    /// differ): so the product and the matrix in the frame are the scalar
    /// code's, operation for operation.
    #[test]
    fn the_lane_matrix_in_a_frame_is_the_scalar_one_bit_for_bit() {
        for n in 0..200 {
            let tangent =
                |k: usize| Vector6::from_fn(|i, _| 3.0 * ((n * 12 + k * 6 + i) as f64 * 1.3).cos());
            let (mean, x) = (GT::exp(&tangent(0)), tangent(1));
            let frame = GT::exp(&tangent(2)).rotation().as_matrix().clone_owned();
            let mut input = [0.0; 27];
            input[..12].copy_from_slice(&values(&mean));
            input[12..18].copy_from_slice(x.as_slice());
            for k in 0..9 {
                input[18 + k] = frame[(k / 3, k % 3)];
            }
            let expected = FramedExp.scalar(input);
            // The lanes' product and matrix of the scalar exponential.
            let lanes = |v: &[f64; 12]| v.map(|v| F::splat(pulp::Scalar, v));
            let g = compose(&lanes(&values(&mean)), &lanes(&values(&GT::exp(&x))));
            let f = std::array::from_fn(|k| F::splat(pulp::Scalar, input[18 + k]));
            let q = in_frame(&g, &f).map(|v| v.lanes());
            let entries: [u64; 9] = std::array::from_fn(|k| expected[k].to_bits());
            assert_eq!(q.map(f64::to_bits), entries);
            assert_eq!(g[10].lanes().to_bits(), expected[9].to_bits());
            assert_eq!(g[11].lanes().to_bits(), expected[10].to_bits());
        }
    }

    /// The lane product is the scalar `compose` bit for bit (on pulp's
    /// one-lane portable code, whose operations are the SIMD ones).
    #[test]
    fn the_lane_product_is_the_scalar_compose_bit_for_bit() {
        for n in 0..200 {
            // Angles, shears and log-scales of either sign up to 3 and 4.
            let tangent =
                |k: usize| Vector6::from_fn(|i, _| 3.0 * ((n * 12 + k * 6 + i) as f64 * 1.7).sin());
            let (a, b) = (GT::exp(&tangent(0)), GT::exp(&tangent(1)));
            let lanes = |g: &GT| values(g).map(|v| F::splat(pulp::Scalar, v));
            let product = compose(&lanes(&a), &lanes(&b)).map(|v| v.lanes());
            assert_eq!(
                product.map(f64::to_bits),
                values(&a.compose(&b)).map(f64::to_bits)
            );
        }
    }
}
