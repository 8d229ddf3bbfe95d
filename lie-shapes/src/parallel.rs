//! Maps over items, on rayon's pool (feature `parallel`) when it has threads
//! to spare and the work is worth splitting.

/// Below this many per-triangle items the map runs on one thread (the
/// batch encode follows it too).
pub(crate) const PARALLEL_MIN_TRIANGLES: usize = 2048;

/// `(0..n).map(f).collect()` for cheap per-triangle work, stopping at an
/// error; on rayon's pool for many items. The error returned is always the one
/// of the lowest index, as on one thread.
pub(crate) fn try_map<R: Send, E: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    try_map_from(n, PARALLEL_MIN_TRIANGLES, 512, f)
}

/// `items.iter().map(f).collect()` for heavy per-item work (a whole mesh
/// each), in parallel from two items on; the same error rule as [`try_map`].
pub(crate) fn try_map_each<T: Sync, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(usize, &T) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    try_map_indices(items.len(), |i| f(i, &items[i]))
}

/// [`try_map_each`] over the indices `0..n`: heavy work per index.
pub(crate) fn try_map_indices<R: Send, E: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    try_map_from(n, 2, 1, f)
}

/// [`try_map_each`] taking the items, each dropped once mapped (so that the
/// items and the results are not all held together).
pub(crate) fn try_map_owned<T: Send, R: Send, E: Send>(
    items: Vec<T>,
    f: impl Fn(usize, T) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    #[cfg(feature = "parallel")]
    if rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let results: Vec<Result<R, E>> = items
            .into_par_iter()
            .enumerate()
            .map(|(i, item)| f(i, item))
            .collect();
        return results.into_iter().collect();
    }
    items
        .into_iter()
        .enumerate()
        .map(|(i, item)| f(i, item))
        .collect()
}

fn try_map_from<R: Send, E: Send>(
    n: usize,
    min_items: usize,
    min_chunk: usize,
    f: impl Fn(usize) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    #[cfg(feature = "parallel")]
    if n >= min_items && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let results: Result<Vec<R>, E> = (0..n)
            .into_par_iter()
            .with_min_len(min_chunk)
            .map(&f)
            .collect();
        // Rayon reports any one error: find the first, as a sequential map would.
        return results.or_else(|_| (0..n).map(&f).collect());
    }
    #[cfg(not(feature = "parallel"))]
    let _ = (min_items, min_chunk);
    (0..n).map(f).collect()
}
