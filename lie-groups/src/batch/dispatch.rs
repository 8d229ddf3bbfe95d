//! Which instruction set runs the kernels, chosen at run time, and the loop
//! that feeds them columns register by register.

use super::lanes::{Arch, Checked, F};

/// Where the batch kernels run.
///
/// [`Backend::best`] picks the widest instruction set the processor has, at
/// run time, so that a binary built without `-C target-cpu` still uses
/// AVX-512 or AVX2; without either it runs the scalar closed forms. Asking
/// for a backend the processor lacks runs [`Backend::Scalar`] instead.
///
/// Every backend gives the same results to within 1e-15 relative error (the
/// SIMD ones agree with each other bit for bit: see `docs/math.md`).
///
/// # Example
///
/// ```
/// use lie_groups::batch::Backend;
/// let best = Backend::best();
/// assert!(best.is_available());
/// assert!(Backend::available().contains(&Backend::Scalar));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Backend {
    /// The crate's scalar closed forms, element by element (the reference).
    Scalar,
    /// The SIMD kernels on one lane of portable scalar code: the same
    /// arithmetic as the SIMD backends, lane for lane (for testing; slow
    /// where fused multiply-adds are emulated in software).
    Portable,
    /// AVX2 with FMA: four lanes per register. The crate's kernels step two
    /// registers (eight lanes) at a time; [`Backend::vectorize`] hands out
    /// one.
    Avx2,
    /// AVX-512 (F, BW, CD, DQ, VL), eight lanes.
    Avx512,
}

impl Backend {
    /// The fastest backend this processor has.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::Backend;
    /// assert_ne!(Backend::best(), Backend::Portable);
    /// ```
    pub fn best() -> Self {
        [Backend::Avx512, Backend::Avx2]
            .into_iter()
            .find(|b| b.is_available())
            .unwrap_or(Backend::Scalar)
    }

    /// Whether this processor can run the backend.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::Backend;
    /// assert!(Backend::Scalar.is_available());
    /// assert!(Backend::Portable.is_available());
    /// ```
    pub fn is_available(self) -> bool {
        match self {
            Backend::Scalar | Backend::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            Backend::Avx2 | Backend::Avx512 => false,
        }
    }

    /// Runs `op` on this backend's instruction set: `pulp`'s AVX-512 or AVX2
    /// types, or [`pulp::Scalar`] (one lane of portable code) for
    /// [`Backend::Portable`], for [`Backend::Scalar`] and for a backend the
    /// processor lacks. For kernels outside this crate written over
    /// [`pulp::Simd`]; a caller that has a scalar reference runs it itself
    /// on [`Backend::Scalar`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::Backend;
    /// use pulp::{Simd, WithSimd};
    ///
    /// struct Lanes;
    /// impl WithSimd for Lanes {
    ///     type Output = usize;
    ///     #[inline(always)]
    ///     fn with_simd<S: Simd>(self, _simd: S) -> usize {
    ///         S::F64_LANES
    ///     }
    /// }
    /// assert_eq!(Backend::Portable.vectorize(Lanes), 1);
    /// assert!(Backend::best().vectorize(Lanes) >= 1);
    /// ```
    #[inline]
    pub fn vectorize<Op: pulp::WithSimd>(self, op: Op) -> Op::Output {
        match self {
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => match pulp::x86::V4::try_new() {
                Some(simd) => pulp::Simd::vectorize(simd, op),
                None => pulp::Simd::vectorize(pulp::Scalar, op),
            },
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => match pulp::x86::V3::try_new() {
                Some(simd) => pulp::Simd::vectorize(simd, op),
                None => pulp::Simd::vectorize(pulp::Scalar, op),
            },
            _ => pulp::Simd::vectorize(pulp::Scalar, op),
        }
    }

    /// Every backend this processor can run, the reference first.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::Backend;
    /// assert_eq!(Backend::available()[0], Backend::Scalar);
    /// ```
    pub fn available() -> Vec<Self> {
        [
            Backend::Scalar,
            Backend::Portable,
            Backend::Avx2,
            Backend::Avx512,
        ]
        .into_iter()
        .filter(|b| b.is_available())
        .collect()
    }
}

/// Maps `I` input columns to `O` output columns element by element: with
/// `lanes` a register at a time on a SIMD backend, with `scalar` on
/// [`Backend::Scalar`] and for every register where `lanes` declines.
///
/// All columns must have one length (the storage types guarantee it).
pub(crate) fn map_columns<const I: usize, const O: usize>(
    backend: Backend,
    inputs: [&[f64]; I],
    outputs: [&mut [f64]; O],
    kernel: &impl LaneKernel<I, O>,
) {
    match backend {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 => match pulp::x86::V4::try_new() {
            Some(simd) => simd.vectorize(
                #[inline(always)]
                || run_lanes(simd, inputs, outputs, kernel),
            ),
            None => map_scalar(inputs, outputs, kernel),
        },
        #[cfg(target_arch = "x86_64")]
        // AVX2 steps two registers at a time (`pulp`'s 512-bit view of it):
        // the kernels are long chains of dependent operations, and two
        // independent chains per step kept the adders and multipliers busier
        // (7-20% faster on a Zen 3 core; within the domain the same bits).
        Backend::Avx2 => match pulp::x86::V3::try_new() {
            Some(simd) => simd.vectorize(
                #[inline(always)]
                || run_lanes(pulp::x86::V3_512b(simd), inputs, outputs, kernel),
            ),
            None => map_scalar(inputs, outputs, kernel),
        },
        Backend::Portable => run_lanes(pulp::Scalar, inputs, outputs, kernel),
        _ => map_scalar(inputs, outputs, kernel),
    }
}

/// A kernel over registers with its scalar twin.
pub(crate) trait LaneKernel<const I: usize, const O: usize> {
    /// The outputs of one register of inputs; a register with an invalid
    /// lane goes to [`LaneKernel::scalar`] whole.
    fn lanes<S: Arch>(&self, inputs: [F<S>; I]) -> Checked<S, O>;
    /// The outputs of one element: the crate's scalar closed form.
    fn scalar(&self, inputs: [f64; I]) -> [f64; O];
}

fn map_scalar<const I: usize, const O: usize>(
    inputs: [&[f64]; I],
    mut outputs: [&mut [f64]; O],
    kernel: &impl LaneKernel<I, O>,
) {
    for i in 0..inputs[0].len() {
        scalar_at(i, &inputs, &mut outputs, kernel);
    }
}

#[inline(always)]
fn scalar_at<const I: usize, const O: usize>(
    i: usize,
    inputs: &[&[f64]; I],
    outputs: &mut [&mut [f64]; O],
    kernel: &impl LaneKernel<I, O>,
) {
    let results = kernel.scalar(std::array::from_fn(|k| inputs[k][i]));
    for (column, value) in outputs.iter_mut().zip(results) {
        column[i] = value;
    }
}

/// The widest step, in `f64` lanes (AVX-512's register, AVX2's two).
const MAX_LANES: usize = 8;

// Index loops on purpose: iterator adaptors are functions of their own,
// compiled outside the target features unless inlined.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn run_lanes<S: Arch, const I: usize, const O: usize>(
    simd: S,
    inputs: [&[f64]; I],
    mut outputs: [&mut [f64]; O],
    kernel: &impl LaneKernel<I, O>,
) {
    let lanes = S::F64_LANES;
    assert!(lanes <= MAX_LANES, "{lanes} lanes exceed the tail buffer");
    let len = inputs[0].len();
    let body = len / lanes * lanes;
    // Registers the kernel declined, redone in scalar code after the pass.
    let mut declined = Vec::new();
    let mut x = [F::splat(simd, 0.0); I];
    {
        // Plain loops and indices only (see `lanes::horner`).
        let mut registers: [&[S::f64s]; I] = [&[]; I];
        for k in 0..I {
            registers[k] = S::as_simd_f64s(inputs[k]).0;
        }
        let out: [&mut [S::f64s]; O] = outputs
            .each_mut()
            .map(|column| S::as_mut_simd_f64s(column).0);
        for r in 0..body / lanes {
            for k in 0..I {
                x[k] = F::new(simd, registers[k][r]);
            }
            let y = kernel.lanes(x);
            if (!y.valid).any() {
                declined.push(r * lanes..(r + 1) * lanes);
            } else {
                for k in 0..O {
                    out[k][r] = y.values[k].lanes();
                }
            }
        }
    }
    if body < len {
        // The tail, padded with copies of its last element (so that padding
        // never sends the register to the scalar code).
        let tail = len - body;
        let mut buffer = [0.0; MAX_LANES];
        for k in 0..I {
            let column = &inputs[k][body..];
            buffer[..lanes].fill(column[tail - 1]);
            buffer[..tail].copy_from_slice(column);
            x[k] = F::new(simd, S::as_simd_f64s(&buffer[..lanes]).0[0]);
        }
        let y = kernel.lanes(x);
        if (!y.valid).any() {
            declined.push(body..len);
        } else {
            for k in 0..O {
                S::as_mut_simd_f64s(&mut buffer[..lanes]).0[0] = y.values[k].lanes();
                outputs[k][body..].copy_from_slice(&buffer[..tail]);
            }
        }
    }
    for range in declined {
        for i in range {
            scalar_at(i, &inputs, &mut outputs, kernel);
        }
    }
}
