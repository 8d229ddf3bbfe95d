//! A register of `f64` lanes with the arithmetic operators, over `pulp`'s
//! instruction sets, so that the kernels read like the scalar closed forms.
//!
//! Every operator is one IEEE-754 operation per lane (correctly rounded, as
//! in scalar code); only [`F::mul_add`] fuses. Everything is
//! `#[inline(always)]`: the kernels are compiled inside `pulp`'s
//! `target_feature` functions only when inlined there.

use pulp::Simd;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// An instruction set the kernels run on: `pulp`'s [`Simd`] plus the 64-bit
/// shifts that the generic trait lacks (for building and reading exponents).
pub(crate) trait Arch: Simd {
    /// Each lane shifted left by 52 bits (an integer into the exponent field).
    fn shl52(self, a: Self::u64s) -> Self::u64s;
    /// Each lane shifted right by 52 bits (the exponent field into an integer).
    fn shr52(self, a: Self::u64s) -> Self::u64s;
    /// Whether the mask holds in any lane.
    fn any(self, mask: Self::m64s) -> bool;
}

impl Arch for pulp::Scalar {
    #[inline(always)]
    fn shl52(self, a: u64) -> u64 {
        a << 52
    }
    #[inline(always)]
    fn shr52(self, a: u64) -> u64 {
        a >> 52
    }
    #[inline(always)]
    fn any(self, mask: bool) -> bool {
        mask
    }
}

#[cfg(target_arch = "x86_64")]
impl Arch for pulp::x86::V3 {
    #[inline(always)]
    fn shl52(self, a: Self::u64s) -> Self::u64s {
        self.shl_const_u64x4::<52>(a)
    }
    #[inline(always)]
    fn shr52(self, a: Self::u64s) -> Self::u64s {
        self.shr_const_u64x4::<52>(a)
    }
    #[inline(always)]
    fn any(self, mask: Self::m64s) -> bool {
        self.avx._mm256_movemask_pd(pulp::cast(mask)) != 0
    }
}

/// AVX2 two registers at a time (`pulp` runs each operation on both halves).
#[cfg(target_arch = "x86_64")]
impl Arch for pulp::x86::V3_512b {
    #[inline(always)]
    fn shl52(self, a: Self::u64s) -> Self::u64s {
        let [low, high]: [pulp::u64x4; 2] = pulp::cast(a);
        pulp::cast([self.0.shl52(low), self.0.shl52(high)])
    }
    #[inline(always)]
    fn shr52(self, a: Self::u64s) -> Self::u64s {
        let [low, high]: [pulp::u64x4; 2] = pulp::cast(a);
        pulp::cast([self.0.shr52(low), self.0.shr52(high)])
    }
    #[inline(always)]
    fn any(self, mask: Self::m64s) -> bool {
        let [low, high]: [pulp::m64x4; 2] = pulp::cast(mask);
        self.0.any(self.0.or_m64s(low, high))
    }
}

#[cfg(target_arch = "x86_64")]
impl Arch for pulp::x86::V4 {
    #[inline(always)]
    fn shl52(self, a: Self::u64s) -> Self::u64s {
        self.shl_const_u64x8::<52>(a)
    }
    #[inline(always)]
    fn shr52(self, a: Self::u64s) -> Self::u64s {
        self.shr_const_u64x8::<52>(a)
    }
    #[inline(always)]
    fn any(self, mask: Self::m64s) -> bool {
        mask.0 != 0
    }
}

/// One register of `f64` lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F<S: Simd> {
    simd: S,
    lanes: S::f64s,
}

/// One lane mask (the result of a comparison).
#[derive(Clone, Copy, Debug)]
pub(crate) struct M<S: Simd> {
    simd: S,
    mask: S::m64s,
}

impl<S: Arch> F<S> {
    #[inline(always)]
    pub(crate) fn new(simd: S, lanes: S::f64s) -> Self {
        F { simd, lanes }
    }

    #[inline(always)]
    pub(crate) fn splat(simd: S, value: f64) -> Self {
        F::new(simd, simd.splat_f64s(value))
    }

    /// The same instruction set's register of `value`.
    #[inline(always)]
    pub(crate) fn constant(self, value: f64) -> Self {
        F::splat(self.simd, value)
    }

    #[inline(always)]
    pub(crate) fn lanes(self) -> S::f64s {
        self.lanes
    }

    /// `self * b + c` with one rounding.
    #[inline(always)]
    pub(crate) fn mul_add(self, b: Self, c: Self) -> Self {
        F::new(
            self.simd,
            self.simd.mul_add_f64s(self.lanes, b.lanes, c.lanes),
        )
    }

    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        F::new(self.simd, self.simd.sqrt_f64s(self.lanes))
    }

    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        F::new(self.simd, self.simd.abs_f64s(self.lanes))
    }

    #[inline(always)]
    pub(crate) fn lt(self, other: Self) -> M<S> {
        M::new(self.simd, self.simd.less_than_f64s(self.lanes, other.lanes))
    }

    #[inline(always)]
    pub(crate) fn le(self, other: Self) -> M<S> {
        M::new(
            self.simd,
            self.simd.less_than_or_equal_f64s(self.lanes, other.lanes),
        )
    }

    #[inline(always)]
    pub(crate) fn gt(self, other: Self) -> M<S> {
        other.lt(self)
    }

    #[inline(always)]
    pub(crate) fn ge(self, other: Self) -> M<S> {
        other.le(self)
    }

    /// `self` where `mask` holds, `other` elsewhere.
    #[inline(always)]
    pub(crate) fn or_where(self, mask: M<S>, other: Self) -> Self {
        F::new(
            self.simd,
            self.simd.select_f64s(mask.mask, self.lanes, other.lanes),
        )
    }

    #[inline(always)]
    pub(crate) fn bits(self) -> S::u64s {
        self.simd.transmute_u64s_f64s(self.lanes)
    }

    #[inline(always)]
    pub(crate) fn from_bits(simd: S, bits: S::u64s) -> Self {
        F::new(simd, simd.transmute_f64s_u64s(bits))
    }

    #[inline(always)]
    pub(crate) fn simd(self) -> S {
        self.simd
    }
}

/// `sum_k coefficients[k] x^k` by Horner's rule with fused steps.
///
/// A plain loop: iterator adaptors and array maps are separate functions,
/// compiled without the target features, where the lane operations would
/// become calls.
#[inline(always)]
pub(crate) fn horner<S: Arch, const N: usize>(x: F<S>, coefficients: &[f64; N]) -> F<S> {
    let mut acc = x.constant(coefficients[N - 1]);
    let mut k = N - 1;
    while k > 0 {
        k -= 1;
        acc = acc.mul_add(x, x.constant(coefficients[k]));
    }
    acc
}

impl<S: Arch> M<S> {
    #[inline(always)]
    fn new(simd: S, mask: S::m64s) -> Self {
        M { simd, mask }
    }

    /// The mask of a comparison made with `simd` directly.
    #[inline(always)]
    pub(crate) fn from_raw(simd: S, mask: S::m64s) -> Self {
        M::new(simd, mask)
    }

    /// Whether the mask holds in any lane.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        self.simd.any(self.mask)
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident, $simd_op:ident) => {
        impl<S: Arch> $trait for F<S> {
            type Output = F<S>;
            #[inline(always)]
            fn $method(self, other: F<S>) -> F<S> {
                F::new(self.simd, self.simd.$simd_op(self.lanes, other.lanes))
            }
        }
    };
}

binary!(Add, add, add_f64s);
binary!(Sub, sub, sub_f64s);
binary!(Mul, mul, mul_f64s);
binary!(Div, div, div_f64s);

impl<S: Arch> Neg for F<S> {
    type Output = F<S>;
    #[inline(always)]
    fn neg(self) -> F<S> {
        F::new(self.simd, self.simd.neg_f64s(self.lanes))
    }
}

impl<S: Arch> BitAnd for M<S> {
    type Output = M<S>;
    #[inline(always)]
    fn bitand(self, other: M<S>) -> M<S> {
        M::new(self.simd, self.simd.and_m64s(self.mask, other.mask))
    }
}

impl<S: Arch> BitOr for M<S> {
    type Output = M<S>;
    #[inline(always)]
    fn bitor(self, other: M<S>) -> M<S> {
        M::new(self.simd, self.simd.or_m64s(self.mask, other.mask))
    }
}

impl<S: Arch> Not for M<S> {
    type Output = M<S>;
    #[inline(always)]
    fn not(self) -> M<S> {
        M::new(self.simd, self.simd.not_m64s(self.mask))
    }
}

/// A kernel's outputs, with the lanes whose inputs lay in its domain.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Checked<S: Simd, const N: usize> {
    /// Where the values are valid (elsewhere the scalar code must run).
    pub(crate) valid: M<S>,
    /// The outputs.
    pub(crate) values: [F<S>; N],
}
