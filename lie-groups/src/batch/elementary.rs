//! Vectorised `sin`/`cos`, `atan`, `exp`/`expm1` and `ln`, each within about
//! one ulp on the domain its caller guarantees (`docs/math.md`, "Batch
//! kernels", has the error bounds; `tests/batch.rs` measures them against
//! the platform's libm).
//!
//! The reductions and polynomials follow fdlibm's published methods
//! (Sun Microsystems, 1993: `k_sin.c`, `k_cos.c`, `s_atan.c`, `e_log.c`), with
//! fdlibm's minimax coefficients, written here with fused multiply-adds and
//! without branches; `exp` uses the Taylor series of `expm1` (exact
//! coefficients `1/n!`) on the reduced interval instead of fdlibm's rational
//! form, so that `e^x` and `e^x - 1` come from one evaluation.

use super::lanes::{Arch, F, M, horner};

/// `1.5 * 2^52`: adding it rounds an `f64` below `2^51` to an integer, which
/// lands in the low mantissa bits.
const ROUNDING_MAGIC: f64 = 6_755_399_441_055_744.0;

/// The largest `|x|` that [`sin_cos`] reduces accurately (the quadrant count
/// stays below `2^20`, so that `n * PIO2_1` is exact).
pub(crate) const SIN_COS_LIMIT: f64 = 1.0e5;

/// The largest `|x|` for which [`exp_reduced`]'s `2^k` is a normal number
/// and `e^x` neither overflows nor underflows.
pub(crate) const EXP_LIMIT: f64 = 700.0;

// pi/2 = PIO2_1 + PIO2_1T to about 2^-85: PIO2_1 has 33 significant bits.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);

// fdlibm k_sin.c: sin(y) ~ y + S1 y^3 + ... + S6 y^13 on |y| <= pi/4.
const SIN: [f64; 6] = [
    f64::from_bits(0xBFC5_5555_5555_5549),
    f64::from_bits(0x3F81_1111_1110_F8A6),
    f64::from_bits(0xBF2A_01A0_19C1_61D5),
    f64::from_bits(0x3EC7_1DE3_57B1_FE7D),
    f64::from_bits(0xBE5A_E5E6_8A2B_9CEB),
    f64::from_bits(0x3DE5_D93A_5ACF_D57C),
];

// fdlibm k_cos.c: cos(y) ~ 1 - y^2/2 + C1 y^4 + ... + C6 y^14 on |y| <= pi/4.
const COS: [f64; 6] = [
    f64::from_bits(0x3FA5_5555_5555_554C),
    f64::from_bits(0xBF56_C16C_16C1_5177),
    f64::from_bits(0x3EFA_01A0_19CB_1590),
    f64::from_bits(0xBE92_7E4F_809C_52AD),
    f64::from_bits(0x3E21_EE9E_BDB4_B1C4),
    f64::from_bits(0xBDA8_FAE9_BE88_38D4),
];

/// `(sin x, cos x)` for `|x| <= SIN_COS_LIMIT`: `x = n pi/2 + y` with
/// `|y| <= pi/4` carried as a double-double `(y, y_lo)`, then fdlibm's
/// kernels and the quadrant `n mod 4`.
#[inline(always)]
pub(crate) fn sin_cos<S: Arch>(x: F<S>) -> (F<S>, F<S>) {
    let simd = x.simd();
    let c = |v: f64| x.constant(v);
    let (t, y, y_lo) = reduce(x, std::f64::consts::FRAC_2_PI, (PIO2_1, PIO2_1T));

    let z = y * y;
    let zw = z * z;
    // fdlibm __sin(y, y_lo, 1): y - ((z (y_lo/2 - v r) - y_lo) - v S1).
    let r_sin = z.mul_add(z.mul_add(c(SIN[3]), c(SIN[2])), c(SIN[1]))
        + (z * zw) * z.mul_add(c(SIN[5]), c(SIN[4]));
    let v = z * y;
    let sine = y - ((z * (c(0.5) * y_lo - v * r_sin) - y_lo) - v * c(SIN[0]));
    // fdlibm __cos(y, y_lo): w + (((1 - w) - z/2) + (z r - y y_lo)), w = 1 - z/2.
    let r_cos = z * z.mul_add(z.mul_add(c(COS[2]), c(COS[1])), c(COS[0]))
        + (zw * zw) * z.mul_add(z.mul_add(c(COS[5]), c(COS[4])), c(COS[3]));
    let half_z = c(0.5) * z;
    let one_minus = c(1.0) - half_z;
    let cosine = one_minus + (((c(1.0) - one_minus) - half_z) + (z * r_cos - y * y_lo));

    // The quadrant n mod 4 sits in the low bits of t's mantissa.
    let quadrant = simd.and_u64s(t.bits(), simd.splat_u64s(3));
    let is = |q: u64| M::from_raw(simd, simd.equal_u64s(quadrant, simd.splat_u64s(q)));
    let swap = is(1) | is(3);
    let s = cosine.or_where(swap, sine);
    let k = sine.or_where(swap, cosine);
    (
        (-s).or_where(is(2) | is(3), s),
        (-k).or_where(is(1) | is(2), k),
    )
}

/// Cody and Waite's reduction `x = n step + (y + y_lo)`, `n = round(x /
/// step)`, with `step = hi + lo` and `1/step` rounded: `(t, y, y_lo)`, `t`
/// holding `n` in its mantissa's low bits (`t = x/step + ROUNDING_MAGIC`).
/// `x - n hi` is exact (`hi` has few enough bits, and `n hi` lies within a
/// factor 2 of `x`); subtracting `n lo` is a two-sum, exact with its error.
#[inline(always)]
fn reduce<S: Arch>(x: F<S>, inverse_step: f64, (hi, lo): (f64, f64)) -> (F<S>, F<S>, F<S>) {
    let c = |v: f64| x.constant(v);
    let t = x.mul_add(c(inverse_step), c(ROUNDING_MAGIC));
    let n = t - c(ROUNDING_MAGIC);
    let r = (-n).mul_add(c(hi), x);
    let w = n * c(lo);
    let w_error = n.mul_add(c(lo), -w);
    let (y, sum_error) = two_sum(r, -w);
    (t, y, sum_error - w_error)
}

/// `a + b = s + e` exactly (Knuth's two-sum).
#[inline(always)]
fn two_sum<S: Arch>(a: F<S>, b: F<S>) -> (F<S>, F<S>) {
    let s = a + b;
    let b_virtual = s - a;
    let a_virtual = s - b_virtual;
    (s, (a - a_virtual) + (b - b_virtual))
}

// fdlibm s_atan.c: atan(x) ~ x - x^3 (aT0 + aT1 x^2 + ...) on |x| <= 7/16,
// split into even and odd powers of x^4.
pub(crate) const ATAN_EVEN: [f64; 6] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];
pub(crate) const ATAN_ODD: [f64; 5] = [
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
];
// atan(1/2) and atan(1) as double-doubles (fdlibm's atanhi/atanlo).
pub(crate) const ATAN_HALF: (f64, f64) = (
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
);
pub(crate) const ATAN_ONE: (f64, f64) = (
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3C81_A626_3314_5C07),
);

/// `atan(y / x)` for `|y| <= |x|`, `x != 0`: fdlibm's reduction of the
/// ratio to `|t| < 7/16` about 0, 1/2 or 1, taken from `y` and `x` directly,
/// so that one division serves both the ratio and the reduction
/// (`(2|y| - |x|)/(2|x| + |y|)` and `(|y| - |x|)/(|y| + |x|)`, with exact
/// numerators by Sterbenz's lemma), and its polynomial.
#[inline(always)]
pub(crate) fn atan_of_ratio<S: Arch>(y: F<S>, x: F<S>) -> F<S> {
    let c = |v: f64| y.constant(v);
    let (a, b) = (y.abs(), x.abs());
    let near_zero = a.lt(b * c(7.0 / 16.0));
    let near_half = a.lt(b * c(11.0 / 16.0));
    // (`2 a` as `a + a`: the same bits, on the idler adders.)
    let numerator = a.or_where(near_zero, ((a + a) - b).or_where(near_half, a - b));
    let denominator = b.or_where(near_zero, ((b + b) + a).or_where(near_half, a + b));
    let t = numerator / denominator;
    let base_hi = c(0.0).or_where(near_zero, c(ATAN_HALF.0).or_where(near_half, c(ATAN_ONE.0)));
    let base_lo = c(0.0).or_where(near_zero, c(ATAN_HALF.1).or_where(near_half, c(ATAN_ONE.1)));
    let z = t * t;
    let w = z * z;
    let series = z * horner(w, &ATAN_EVEN) + w * horner(w, &ATAN_ODD);
    let magnitude = base_hi - ((t * series - base_lo) - t);
    // The sign of y / x.
    let simd = y.simd();
    let sign = simd.and_u64s(simd.xor_u64s(y.bits(), x.bits()), simd.splat_u64s(1 << 63));
    F::from_bits(simd, simd.or_u64s(magnitude.bits(), sign))
}

// ln 2 = LN2_HI + LN2_LO; LN2_HI has 32 significant bits (fdlibm), so that
// k LN2_HI is exact for |k| < 2^21.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// `1/(n + 2)!` for `n = 0..6` and `6..12`: `expm1(r) = r + r^2 sum_n r^n/(n + 2)!`; the
/// first omitted term, `r^14/14!`, is below `2^-56 |r|` on `|r| <= ln(2)/2`.
const EXPM1_TAIL_LOW: [f64; 6] = [
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
];
const EXPM1_TAIL_HIGH: [f64; 6] = [
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `(2^k, p)` with `e^x = 2^k (1 + p)`, `k = round(x / ln 2)`, for
/// `|x| <= EXP_LIMIT`; then `e^x = fma(2^k, p, 2^k)` and
/// `e^x - 1 = fma(2^k, p, 2^k - 1)`, each rounded once.
#[inline(always)]
pub(crate) fn exp_reduced<S: Arch>(x: F<S>) -> (F<S>, F<S>) {
    let simd = x.simd();
    let (t, r, r_lo) = reduce(x, std::f64::consts::LOG2_E, (LN2_HI, LN2_LO));
    // expm1(r + r_lo) = expm1(r) + r_lo (1 + r) + O(r_lo r^2).
    // The tail in two halves (r^6 apart) to halve the dependency chain.
    let r2 = r * r;
    let r6 = r2 * r2 * r2;
    let tail = r6.mul_add(horner(r, &EXPM1_TAIL_HIGH), horner(r, &EXPM1_TAIL_LOW));
    let p = r + r2.mul_add(tail, r_lo.mul_add(r, r_lo));
    // k + 1023 into the exponent field (t's high bits shift out).
    let biased = simd.add_u64s(t.bits(), simd.splat_u64s(1023));
    let scale = F::from_bits(simd, simd.shl52(biased));
    (scale, p)
}

// fdlibm e_log.c: ln(1 + f) = 2s + s R(s^2), s = f/(2 + f), on
// sqrt(2)/2 <= 1 + f < sqrt(2); R's even and odd powers of z^2.
const LOG_EVEN: [f64; 4] = [
    f64::from_bits(0x3FE5_5555_5555_5593),
    f64::from_bits(0x3FD2_4924_9422_9359),
    f64::from_bits(0x3FC7_4664_96CB_03DE),
    f64::from_bits(0x3FC2_F112_DF3E_5244),
];
const LOG_ODD: [f64; 3] = [
    f64::from_bits(0x3FD9_9999_9997_FA04),
    f64::from_bits(0x3FCC_71C5_1D8E_78AF),
    f64::from_bits(0x3FC3_9A09_D078_C69F),
];

/// `ln x` for normal `x > 0` (`f64::MIN_POSITIVE <= x <= f64::MAX`):
/// `x = 2^k m` with `sqrt(2)/2 <= m < sqrt(2)`, then fdlibm's polynomial.
/// Near `x = 1` (`k = 0`) `f = x - 1` is exact, so the result keeps its full
/// relative precision: `ln(1 + d)` for `|d| <= 1/2` needs no separate `log1p`.
#[inline(always)]
pub(crate) fn ln<S: Arch>(x: F<S>) -> F<S> {
    let simd = x.simd();
    let c = |v: f64| x.constant(v);
    let bits = x.bits();
    // The biased exponent as an f64: (2^52 + e) - 2^52.
    let exponent_bits = simd.or_u64s(simd.shr52(bits), c(4_503_599_627_370_496.0).bits());
    let exponent = F::from_bits(simd, exponent_bits) - c(4_503_599_627_370_496.0 + 1023.0);
    let mantissa = F::from_bits(
        simd,
        simd.or_u64s(
            simd.and_u64s(bits, simd.splat_u64s((1 << 52) - 1)),
            c(1.0).bits(),
        ),
    );
    let above = mantissa.gt(c(std::f64::consts::SQRT_2));
    let m = (c(0.5) * mantissa).or_where(above, mantissa);
    let k = (exponent + c(1.0)).or_where(above, exponent);
    let f = m - c(1.0);
    let half_f2 = c(0.5) * f * f;
    let s = f / (c(2.0) + f);
    let z = s * s;
    let w = z * z;
    let r = z * horner(w, &LOG_EVEN) + w * horner(w, &LOG_ODD);
    // musl's order: s (hfsq + R) + k ln2_lo - hfsq + f + k ln2_hi.
    s.mul_add(half_f2 + r, k * c(LN2_LO)) - half_f2 + f + k * c(LN2_HI)
}
