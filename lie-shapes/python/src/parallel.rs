//! Batches filled element by element, on rayon's pool above a size threshold.

use crate::arrays::Float;
use numpy::{Element, PyArray1, PyArrayMethods, PyReadwriteArray1};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Batches of at least this many elements run on rayon's pool (below it a
/// thread hand-off costs more than it saves: an SE(3) exp takes about 50 ns).
pub(crate) const DEFAULT_THRESHOLD: usize = 16_384;

static THRESHOLD: AtomicUsize = AtomicUsize::new(DEFAULT_THRESHOLD);

/// The current threshold.
pub(crate) fn threshold() -> usize {
    THRESHOLD.load(Ordering::Relaxed)
}

/// Sets the threshold (`usize::MAX`: never parallel).
pub(crate) fn set_threshold(elements: usize) {
    THRESHOLD.store(elements.max(1), Ordering::Relaxed);
}

/// `K` output buffers of `len` elements of `widths[k]` numbers each, filled
/// by `fill(i, [slot_0, ..., slot_K-1])` for every element `i`; see
/// [`fill_into`].
pub(crate) fn fill<T, E, F, const K: usize>(
    len: usize,
    widths: [usize; K],
    fill: F,
) -> Result<[Vec<T>; K], (usize, E)>
where
    T: Copy + Default + Send + Sync,
    E: Send,
    F: Fn(usize, [&mut [T]; K]) -> Result<(), E> + Sync,
{
    let mut buffers: [Vec<T>; K] = std::array::from_fn(|k| vec![T::default(); len * widths[k]]);
    fill_into(
        len,
        widths,
        buffers.each_mut().map(|b| b.as_mut_slice()),
        fill,
    )?;
    Ok(buffers)
}

/// A filled output: a Rust vector when small ([`crate::arrays::SMALL`]),
/// else an array numpy allocated.
pub(crate) enum Output<'py, T: Element> {
    /// A small output.
    Small(Vec<T>),
    /// A large output, allocated by numpy.
    Large(Bound<'py, PyArray1<T>>),
}

impl<'py, T: Float> Output<'py, T> {
    /// The output as a numpy array (a small one handed over without a copy).
    pub(crate) fn into_array(self, py: Python<'py>) -> Bound<'py, PyArray1<T>> {
        match self {
            Output::Small(numbers) => PyArray1::from_vec(py, numbers),
            Output::Large(array) => array,
        }
    }

    /// The output shaped `(n, *inner)`, or `inner` for a single item.
    ///
    /// # Errors
    /// numpy's, if the shape does not hold the numbers (never here).
    pub(crate) fn shaped(
        self,
        py: Python<'py>,
        batch: Option<usize>,
        inner: &[usize],
    ) -> PyResult<Bound<'py, PyAny>> {
        crate::arrays::shaped(self.into_array(py), batch, inner)
    }

    /// The first number (0 for an empty output).
    pub(crate) fn first(&self) -> T {
        match self {
            Output::Small(numbers) => numbers.first().copied().unwrap_or_default(),
            Output::Large(array) => array.get_owned(0).unwrap_or_default(),
        }
    }
}

/// `K` outputs of `len` elements of `widths[k]` numbers each, filled as
/// [`fill_into`] fills them, with the GIL released. Large ones are arrays
/// numpy allocates, so that they get its huge-page hint (a fresh `Vec` of
/// 72 MB costs 18,000 page faults, numpy's 36).
///
/// # Errors
/// The first element whose `fill` fails, in index order, with its error.
pub(crate) fn fill_arrays<'py, T, E, F, const K: usize>(
    py: Python<'py>,
    len: usize,
    widths: [usize; K],
    fill: F,
) -> Result<[Output<'py, T>; K], (usize, E)>
where
    T: Float + Send + Sync,
    E: Send,
    F: Fn(usize, [&mut [T]; K]) -> Result<(), E> + Sync,
{
    let fill = &fill;
    if widths.iter().sum::<usize>() * len <= crate::arrays::SMALL {
        let buffers = py.detach(move || self::fill(len, widths, fill))?;
        return Ok(buffers.map(Output::Small));
    }
    // Unused outputs (no Jacobians asked for) are empty vectors, not arrays.
    let outputs: [Output<'py, T>; K] = std::array::from_fn(|k| match widths[k] {
        0 => Output::Small(Vec::new()),
        w => Output::Large(PyArray1::zeros(py, len * w, false)),
    });
    {
        // Fresh arrays: never borrowed elsewhere, always contiguous.
        let mut guards: [Option<PyReadwriteArray1<'py, T>>; K] =
            outputs.each_ref().map(|output| match output {
                Output::Large(array) => Some(array.readwrite()),
                Output::Small(_) => None,
            });
        let slices = guards.each_mut().map(|guard| match guard {
            Some(guard) => guard.as_slice_mut().unwrap_or_default(),
            None => &mut [],
        });
        py.detach(move || fill_into(len, widths, slices, fill))?;
    }
    Ok(outputs)
}

/// Fills `buffers` (`len` elements of `widths[k]` numbers each) by
/// `fill(i, [slot_0, ..., slot_K-1])` for every element `i`, on rayon's pool
/// from [`threshold`] elements on. The first element whose `fill` fails (in
/// index order) is returned with its error, so an error names the same
/// element however the work was split.
pub(crate) fn fill_into<T, E, F, const K: usize>(
    len: usize,
    widths: [usize; K],
    buffers: [&mut [T]; K],
    fill: F,
) -> Result<(), (usize, E)>
where
    T: Send + Sync,
    E: Send,
    F: Fn(usize, [&mut [T]; K]) -> Result<(), E> + Sync,
{
    let chunk = if len >= threshold() {
        len.div_ceil(8 * rayon::current_num_threads()).max(1024)
    } else {
        len.max(1)
    };
    let mut pieces = Vec::with_capacity(len.div_ceil(chunk));
    {
        let mut rests = buffers;
        let mut start = 0;
        while start < len {
            let end = (start + chunk).min(len);
            let mut k = 0;
            let heads: [&mut [T]; K] = rests.each_mut().map(|rest| {
                let (head, tail) = std::mem::take(rest).split_at_mut((end - start) * widths[k]);
                *rest = tail;
                k += 1;
                head
            });
            pieces.push((start, end, heads));
            start = end;
        }
    }
    let run = |(start, end, mut heads): (usize, usize, [&mut [T]; K])| -> Result<(), (usize, E)> {
        for offset in 0..end - start {
            let mut k = 0;
            let slots: [&mut [T]; K] = heads.each_mut().map(|head| {
                let w = widths[k];
                k += 1;
                &mut head[offset * w..(offset + 1) * w]
            });
            fill(start + offset, slots).map_err(|e| (start + offset, e))?;
        }
        Ok(())
    };
    let results: Vec<Result<(), (usize, E)>> = if pieces.len() > 1 {
        pieces.into_par_iter().map(run).collect()
    } else {
        pieces.into_iter().map(run).collect()
    };
    // Pieces are in index order, and each stops at its own first failure.
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    Ok(())
}
