//! The G_T exp and log as one kernel: the SO(3), G_A and G_S kernels on the
//! same register of elements, so that one pass over the columns serves all
//! three and their independent work overlaps (a division of one hides behind
//! the polynomials of another).

use super::dispatch::LaneKernel;
use super::lanes::{Arch, Checked, F};
use super::{scaling, so3};
use crate::{GA, GS, GT, LieGroup, SO3};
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
    let m = g.rotation().as_matrix();
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
        g.affine().u(),
        g.affine().v(),
        g.scale().scale(),
    ]
}

/// The element of twelve stored values (unchecked, as stored).
pub(crate) fn element(v: [f64; 12]) -> GT {
    let rotation = Matrix3::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
    GT::from_parts(
        SO3::from_matrix_unchecked(rotation),
        GA::new_unchecked(v[9], v[10]),
        GS::new_unchecked(v[11]),
    )
}

/// The product `a b` of stored values, operation for operation as the
/// scalar `compose`: nalgebra's 3x3 product (`(a_i0 b_0j + a_i1 b_1j) +
/// a_i2 b_2j`, unfused), `(U_b + U_a V_b, V_a V_b)` and `s_a s_b`, so that
/// the product's bits equal the scalar code's.
#[inline(always)]
fn compose<S: Arch>(a: &[F<S>; 12], b: &[F<S>; 12]) -> [F<S>; 12] {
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
        b[9] + a[9] * b[10],
        a[10] * b[10],
        a[11] * b[11],
    ]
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
