//! The exp and log of [`GA`](crate::GA) and [`GS`](crate::GS), lane by lane.
//!
//! As in [`super::so3`]: the scalar closed forms' branches and operations,
//! with per-lane selects; `None` hands a register to the scalar code (an
//! exponent beyond `EXP_LIMIT`, an entry that is not a normal positive number).

use super::dispatch::LaneKernel;
use super::elementary::{EXP_LIMIT, exp_reduced, ln};
use super::lanes::{Arch, Checked, F, M};
use crate::{GA, GS, LieGroup, Real};
use nalgebra::{Vector1, Vector2};

/// The G_A exp: `(u, v)` to `(U, V)`.
pub(crate) struct GaExp;

impl LaneKernel<2, 2> for GaExp {
    #[inline(always)]
    fn lanes<S: Arch>(&self, x: [F<S>; 2]) -> Checked<S, 2> {
        ga_exp(x)
    }

    fn scalar(&self, x: [f64; 2]) -> [f64; 2] {
        let g = GA::exp(&Vector2::from(x));
        [g.u(), g.v()]
    }
}

/// The G_A log: `(U, V)` to `(u, v)`.
pub(crate) struct GaLog;

impl LaneKernel<2, 2> for GaLog {
    #[inline(always)]
    fn lanes<S: Arch>(&self, g: [F<S>; 2]) -> Checked<S, 2> {
        ga_log(g)
    }

    fn scalar(&self, [u, v]: [f64; 2]) -> [f64; 2] {
        let x = GA::new_unchecked(u, v).log();
        [x[0], x[1]]
    }
}

/// The G_S exp: `log s` to `s`.
pub(crate) struct GsExp;

impl LaneKernel<1, 1> for GsExp {
    #[inline(always)]
    fn lanes<S: Arch>(&self, x: [F<S>; 1]) -> Checked<S, 1> {
        gs_exp(x)
    }

    fn scalar(&self, x: [f64; 1]) -> [f64; 1] {
        [GS::exp(&Vector1::from(x)).scale()]
    }
}

/// The G_S log: `s` to `log s`.
pub(crate) struct GsLog;

impl LaneKernel<1, 1> for GsLog {
    #[inline(always)]
    fn lanes<S: Arch>(&self, s: [F<S>; 1]) -> Checked<S, 1> {
        gs_log(s)
    }

    fn scalar(&self, [s]: [f64; 1]) -> [f64; 1] {
        [GS::new_unchecked(s).log()[0]]
    }
}

/// `(u (e^v - 1)/v, e^v)`, the G_A exp of `(u, v)`, valid for `|v| <= EXP_LIMIT`.
#[inline(always)]
pub(crate) fn ga_exp<S: Arch>([u, v]: [F<S>; 2]) -> Checked<S, 2> {
    let c = |x: f64| v.constant(x);
    let magnitude = v.abs();
    let valid = magnitude.le(c(EXP_LIMIT));
    let one = c(1.0);
    let (scale, p) = exp_reduced(v);
    // |v| <= 1: expm1 (so that 1 + expm1 keeps e^v's relative precision);
    // beyond: e^v, from which e^v - 1 no longer cancels.
    let expm1 = scale.mul_add(p, scale - one);
    let e = scale.mul_add(p, scale);
    let near_one = magnitude.le(one);
    let phi = expm1.or_where(near_one, e - one) / v;
    let e = (one + expm1).or_where(near_one, e);
    let small = magnitude.lt(c(f64::SMALL_V));
    // The series only for a register with a lane that needs it (as in
    // `so3::exp`); (v * (1/6) for the scalar v / 6: see there).
    let (phi, e) = if small.any() {
        (
            (one + v * (c(0.5) + v * c(1.0 / 6.0))).or_where(small, phi),
            (one + v * (one + v * c(0.5))).or_where(small, e),
        )
    } else {
        (phi, e)
    };
    Checked {
        valid,
        values: [u * phi, e],
    }
}

/// `(U ln V/(V - 1), ln V)`, the G_A log of `(U, V)`, valid for normal `V > 0`.
#[inline(always)]
pub(crate) fn ga_log<S: Arch>([u, v]: [F<S>; 2]) -> Checked<S, 2> {
    let c = |x: f64| v.constant(x);
    let one = c(1.0);
    let d = v - one;
    // ln V equals the scalar code's ln_1p(d) for |d| <= 1/2 (d is exact there).
    let log_v = ln(v);
    let small = d.abs().lt(c(f64::SMALL_V));
    let series = one - d * (c(0.5) - d * c(1.0 / 3.0)); // (see `so3::exp`)
    let ratio = series.or_where(small, log_v / d);
    let log_v = (d * series).or_where(small, log_v);
    Checked {
        valid: is_normal_positive(v),
        values: [u * ratio, log_v],
    }
}

/// `e^x`, the G_S exp of `log s`, valid for `|x| <= EXP_LIMIT`.
#[inline(always)]
pub(crate) fn gs_exp<S: Arch>([x]: [F<S>; 1]) -> Checked<S, 1> {
    let (scale, p) = exp_reduced(x);
    Checked {
        valid: x.abs().le(x.constant(EXP_LIMIT)),
        values: [scale.mul_add(p, scale)],
    }
}

/// `ln s`, the G_S log, valid for normal `s > 0`.
#[inline(always)]
pub(crate) fn gs_log<S: Arch>([s]: [F<S>; 1]) -> Checked<S, 1> {
    Checked {
        valid: is_normal_positive(s),
        values: [ln(s)],
    }
}

/// `f64::MIN_POSITIVE <= x <= f64::MAX` (false for NaN).
#[inline(always)]
fn is_normal_positive<S: Arch>(x: F<S>) -> M<S> {
    x.ge(x.constant(f64::MIN_POSITIVE)) & x.le(x.constant(f64::MAX))
}
