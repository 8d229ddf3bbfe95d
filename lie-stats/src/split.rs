//! Work split over rayon's threads in contiguous pieces, one per thread, so
//! that results depend on the thread count only, never on scheduling.
//! Matrix products are split by rows and each piece runs on one thread:
//! faer's own splitting of one product waits at barriers, which costs far
//! more than it gains on a busy machine.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// The threads work spreads over.
pub(crate) fn threads() -> usize {
    #[cfg(feature = "parallel")]
    return rayon::current_num_threads();
    #[cfg(not(feature = "parallel"))]
    1
}

/// `f(item)` of every item, in parallel, in order.
pub(crate) fn map<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    items.into_iter().map(f).collect()
}

/// `f(i, item)` of every item, in parallel, in order; the error of the
/// lowest index that failed, as a sequential loop would report it.
pub(crate) fn try_map<T: Send, R: Send, E: Send>(
    items: Vec<T>,
    f: impl Fn(usize, T) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    let indexed: Vec<(usize, T)> = items.into_iter().enumerate().collect();
    map(indexed, |(i, item)| f(i, item)).into_iter().collect()
}

/// The sum of `rows x columns` matrices, added in their order (so that the
/// result does not depend on which thread finished first).
pub(crate) fn sum_in_order(sums: Vec<Mat<f64>>, rows: usize, columns: usize) -> Mat<f64> {
    let mut sums = sums.into_iter();
    let first = sums.next().unwrap_or_else(|| Mat::zeros(rows, columns));
    sums.fold(first, |total, sum| total + sum)
}

/// `0..len` in consecutive pieces `(start, count)` of `size` (at least 1),
/// the last one shorter.
pub(crate) fn pieces(len: usize, size: usize) -> impl Iterator<Item = (usize, usize)> {
    let size = size.max(1);
    (0..len)
        .step_by(size)
        .map(move |start| (start, size.min(len - start)))
}

/// `rows` split into at most [`threads`] contiguous ranges `(start, len)`.
fn row_ranges(rows: usize) -> Vec<(usize, usize)> {
    pieces(rows, rows.div_ceil(threads().max(1))).collect()
}

/// `x^T v` (`x`: `d x n`, `v`: `d x k`), the rows split over the threads
/// and the pieces' sums added in order.
pub(crate) fn transpose_times(x: MatRef<'_, f64>, v: MatRef<'_, f64>) -> Mat<f64> {
    // Each piece in calls of PRODUCT_ROWS rows, as `times_by_rows` (the
    // kernel packs the right factor's rows whole).
    let piece = |(start, len): (usize, usize)| {
        let mut out = Mat::<f64>::zeros(x.ncols(), v.ncols());
        for (done, rows) in pieces(len, PRODUCT_ROWS) {
            matmul(
                out.as_mut(),
                if done == 0 {
                    Accum::Replace
                } else {
                    Accum::Add
                },
                x.subrows(start + done, rows).transpose(),
                v.subrows(start + done, rows),
                1.0,
                Par::Seq,
            );
        }
        out
    };
    let sums = map(row_ranges(x.nrows()), piece);
    sum_in_order(sums, x.ncols(), v.ncols())
}

/// `out = v a` (`v`: `d x k`, `a`: `k x n`), the rows split over the threads.
pub(crate) fn times_into(out: MatMut<'_, f64>, v: MatRef<'_, f64>, a: MatRef<'_, f64>) {
    split_product(out, v, a, Accum::Replace);
}

/// `out += v a` (`v`: `d x m`, `a`: `m x l`), the rows split over the
/// threads, each piece on one thread in calls of [`PRODUCT_ROWS`] rows:
/// each entry of `out` gets the same sum whatever the split.
pub(crate) fn add_times(out: MatMut<'_, f64>, v: MatRef<'_, f64>, a: MatRef<'_, f64>) {
    split_product(out, v, a, Accum::Add);
}

/// `out = v a` or `out += v a` (by `accum`), `out`'s rows split over the
/// threads, each piece by [`product_by_rows`].
fn split_product(mut out: MatMut<'_, f64>, v: MatRef<'_, f64>, a: MatRef<'_, f64>, accum: Accum) {
    let mut parts = Vec::new();
    let mut start = 0;
    for (_, len) in row_ranges(out.nrows()) {
        let (piece, rest) = out.split_at_row_mut(len);
        parts.push((start, piece));
        start += len;
        out = rest;
    }
    map(parts, |(start, piece): (usize, MatMut<'_, f64>)| {
        let rows = piece.nrows();
        product_by_rows(piece, v.subrows(start, rows), a, accum);
    });
}

/// Rows of the left factor per product call in [`times_by_rows`].
const PRODUCT_ROWS: usize = 4096;

/// `out = v a` on this thread, [`PRODUCT_ROWS`] rows at a time. faer's
/// kernel packs the left factor's rows into a buffer of its thread that it
/// keeps for the thread's life, sized from the last-level cache the system
/// reports (480 MB on the 2-core VM this was measured on): one call over a
/// mesh's 240,000 rows would leave about 100 MB of that buffer resident on
/// every thread, for good. In pieces the buffer stays small, and each output
/// row is the same sum, so the result is the same.
pub(crate) fn times_by_rows(out: MatMut<'_, f64>, v: MatRef<'_, f64>, a: MatRef<'_, f64>) {
    product_by_rows(out, v, a, Accum::Replace);
}

/// `out = v a` or `out += v a` (by `accum`) on this thread, [`PRODUCT_ROWS`]
/// rows at a time (see [`times_by_rows`]).
fn product_by_rows(mut out: MatMut<'_, f64>, v: MatRef<'_, f64>, a: MatRef<'_, f64>, accum: Accum) {
    for (start, rows) in pieces(out.nrows(), PRODUCT_ROWS) {
        matmul(
            out.as_mut().subrows_mut(start, rows),
            accum,
            v.subrows(start, rows),
            a,
            1.0,
            Par::Seq,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(rows: usize, columns: usize, seed: usize) -> Mat<f64> {
        Mat::from_fn(rows, columns, |i, j| {
            ((i * 31 + j * 17 + seed) % 23) as f64 / 23.0 - 0.5
        })
    }

    /// The split products against faer's unsplit ones: the same sums in
    /// another order, so within a few ulps of the entries' magnitudes
    /// (`rows * eps * max|x| max|v|` bounds the reordering).
    #[test]
    fn split_products_equal_the_direct_ones() {
        for rows in [0, 1, 7, 1000] {
            let (x, v, a) = (data(rows, 5, 1), data(rows, 3, 2), data(3, 4, 3));
            let direct = x.transpose() * &v;
            let split = transpose_times(x.as_ref(), v.as_ref());
            let bound = (rows.max(1) as f64) * f64::EPSILON * 0.25;
            for i in 0..5 {
                for j in 0..3 {
                    assert!((direct[(i, j)] - split[(i, j)]).abs() <= bound);
                }
            }
            let mut out = Mat::<f64>::zeros(rows, 4);
            times_into(out.as_mut(), v.as_ref(), a.as_ref());
            let direct = &v * &a;
            for i in 0..rows {
                for j in 0..4 {
                    assert!((direct[(i, j)] - out[(i, j)]).abs() <= 3.0 * f64::EPSILON * 0.25);
                }
            }
        }
    }

    #[test]
    fn try_map_keeps_the_order_and_reports_the_lowest_failing_index() {
        let items: Vec<usize> = (0..100).collect();
        assert_eq!(
            try_map(items.clone(), |i, x| Ok::<_, ()>(i + x)),
            Ok((0..100).map(|i| 2 * i).collect())
        );
        let result = try_map(items, |i, _| if i % 30 == 29 { Err(i) } else { Ok(()) });
        assert_eq!(result, Err(29));
    }
}
