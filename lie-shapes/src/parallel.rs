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
        // Collected by index, each result written once into its place
        // (collecting into `Result<Vec<_>, _>` directly goes through a list
        // of pieces copied together: 17% of a profile of the Lie Table 1);
        // the first error is then the one of the lowest index.
        let results: Vec<Result<R, E>> = (0..n)
            .into_par_iter()
            .with_min_len(min_chunk)
            .map(&f)
            .collect();
        return results.into_iter().collect();
    }
    #[cfg(not(feature = "parallel"))]
    let _ = (min_items, min_chunk);
    (0..n).map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Items 3,000 and 5,000 fail (on different rayon pieces): the error is
    /// always item 3,000's, on any number of threads, and no item is mapped
    /// twice (one thread stops at the error; more map every item once).
    #[test]
    fn the_error_is_the_lowest_index_and_results_keep_their_order() {
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let calls: Vec<std::sync::atomic::AtomicUsize> = (0..6000)
                .map(|_| std::sync::atomic::AtomicUsize::new(0))
                .collect();
            let f = |i: usize| {
                calls[i].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if i == 3000 || i == 5000 {
                    Err(i)
                } else {
                    Ok(2 * i)
                }
            };
            assert_eq!(pool.install(|| try_map(6000, f)), Err(3000));
            // Each item once at most, and every one up to the error once; on
            // the pool every one (the map does not stop early), on one
            // thread none after it.
            let counts: Vec<usize> = calls
                .iter()
                .map(|c| c.load(std::sync::atomic::Ordering::Relaxed))
                .collect();
            assert!(counts[..=3000].iter().all(|&c| c == 1), "{threads} threads");
            let after = if threads > 1 && cfg!(feature = "parallel") {
                1
            } else {
                0
            };
            assert!(
                counts[3001..].iter().all(|&c| c == after),
                "{threads} threads"
            );
            let doubled = pool
                .install(|| try_map(6000, |i| Ok::<_, ()>(2 * i)))
                .unwrap();
            assert!(doubled.iter().enumerate().all(|(i, &x)| x == 2 * i));
            let each = pool.install(|| try_map_indices(3, |i| if i == 0 { Ok(i) } else { Err(i) }));
            assert_eq!(each, Err(1));
        }
    }
}
