//! Per-triangle maps, on rayon's pool when it has threads to spare.

/// Below this many items the map runs on one thread.
const PARALLEL_MIN_ITEMS: usize = 2048;

/// `(0..n).map(f).collect()`, stopping at an error; on rayon's pool for many
/// items. The error returned is always the one of the lowest index, as on one
/// thread.
pub(crate) fn try_map<R: Send, E: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<R, E> + Sync + Send,
) -> Result<Vec<R>, E> {
    #[cfg(feature = "parallel")]
    if n >= PARALLEL_MIN_ITEMS && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let results: Result<Vec<R>, E> = (0..n).into_par_iter().with_min_len(512).map(&f).collect();
        // Rayon reports any one error: find the first, as a sequential map would.
        return results.or_else(|_| (0..n).map(&f).collect());
    }
    (0..n).map(f).collect()
}
