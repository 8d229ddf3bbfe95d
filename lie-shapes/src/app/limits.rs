//! Whether a run fits: the memory it would hold and the disk it would fill,
//! checked before any work so that an impossible size is refused with the
//! size it would need instead of aborting (or filling the disk) hours later.

use std::path::Path;

/// Bytes for a message: `"1.5 GB"` (powers of 1000, three digits).
///
/// # Example
///
/// ```
/// use lie_shapes::app::limits::show_bytes;
/// assert_eq!(show_bytes(120_000_000_000_000), "120 TB");
/// assert_eq!(show_bytes(1_500), "1.50 kB");
/// assert_eq!(show_bytes(7), "7 bytes");
/// ```
pub fn show_bytes(bytes: u128) -> String {
    const UNITS: [&str; 7] = ["kB", "MB", "GB", "TB", "PB", "EB", "ZB"];
    if bytes < 1000 {
        return format!("{bytes} bytes");
    }
    let mut value = bytes as f64 / 1000.0;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    let digits = if value >= 100.0 {
        0
    } else if value >= 10.0 {
        1
    } else {
        2
    };
    format!("{value:.digits$} {}", UNITS[unit])
}

/// A limit on the memory a run may still take, and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// The bytes left.
    pub bytes: u64,
    /// Which limit: `"available memory"`, `"the address-space limit (ulimit
    /// -v)"`, `"the data-size limit (ulimit -d)"` or `"the cgroup's memory
    /// limit"`.
    pub source: &'static str,
}

/// The address space a worker thread's allocator arena reserves (glibc keeps
/// 64 MiB per arena): it counts against `RLIMIT_AS` and `RLIMIT_DATA`,
/// though little of it is ever touched. (Near the limit glibc falls back to
/// the main arena, so this errs on the side of refusing.)
const ARENA_RESERVE: u64 = 64 << 20;

/// Memory limits at or above this are "unlimited" (cgroup v1 writes 2^63
/// rounded down to a page).
const UNLIMITED: u64 = 1 << 60;

/// The tightest limit on the memory a new allocation can take, if any is
/// known (Linux): the smallest of the host's available memory
/// (`MemAvailable`), the address-space and data-size limits less what this
/// process maps already and less an allocator arena per worker thread, and
/// the cgroup's memory limit (v2 `memory.max`, v1 `memory.limit_in_bytes`,
/// the tightest of the process's cgroup and its ancestors) less its usage
/// (reclaimable page cache not counted).
///
/// # Example
///
/// ```
/// if let Some(limit) = lie_shapes::app::limits::memory_limit() {
///     assert!(!limit.source.is_empty());
/// }
/// ```
pub fn memory_limit() -> Option<MemoryLimit> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let arenas = arena_threads(&status).saturating_mul(ARENA_RESERVE);
    let limits = std::fs::read_to_string("/proc/self/limits").unwrap_or_default();
    let rlimit_left = |name: &str, used: &str| {
        let limit = soft_limit(&limits, name)?;
        let used = kilobytes(&status, used).unwrap_or(0);
        Some(limit.saturating_sub(used).saturating_sub(arenas))
    };
    [
        (meminfo_available(), "available memory"),
        (
            rlimit_left("Max address space", "VmSize:"),
            "the address-space limit (ulimit -v)",
        ),
        (
            rlimit_left("Max data size", "VmData:"),
            "the data-size limit (ulimit -d)",
        ),
        (cgroup_left(), "the cgroup's memory limit"),
    ]
    .into_iter()
    .filter_map(|(bytes, source)| bytes.map(|bytes| MemoryLimit { bytes, source }))
    .min_by_key(|limit| limit.bytes)
}

/// The threads that may each make an allocator arena: every thread of the
/// process but the main one (which allocates from the main heap, whose
/// growth is the work itself), and at least the rayon workers (asking for
/// their count starts them). The signal handler's thread (`lie-bodies`
/// starts one first) counts too: counting the workers alone missed its
/// arena, which it makes (64 MiB of address space) at a moment that races
/// with the check, so that under `ulimit -v` near the need a run sometimes
/// passed the check and then aborted allocating.
fn arena_threads(status: &str) -> u64 {
    let workers = rayon::current_num_threads() as u64;
    let others = status
        .lines()
        .find_map(|l| l.strip_prefix("Threads:"))
        .and_then(|n| n.trim().parse::<u64>().ok())
        .map_or(0, |n| n.saturating_sub(1));
    workers.max(others)
}

/// The memory available to a new allocation: [`memory_limit`]'s bytes.
///
/// # Example
///
/// ```
/// if let Some(bytes) = lie_shapes::app::limits::available_memory() {
///     assert!(bytes > 0);
/// }
/// ```
pub fn available_memory() -> Option<u64> {
    memory_limit().map(|limit| limit.bytes)
}

/// `MemAvailable` of `/proc/meminfo`, in bytes.
fn meminfo_available() -> Option<u64> {
    kilobytes(
        &std::fs::read_to_string("/proc/meminfo").ok()?,
        "MemAvailable:",
    )
}

/// A `NAME: N kB` line of a `/proc` file, in bytes.
fn kilobytes(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find_map(|l| l.strip_prefix(name))?;
    let kb: u64 = line.trim().trim_end_matches("kB").trim().parse().ok()?;
    kb.checked_mul(1024)
}

/// The soft limit of a `/proc/self/limits` row, `None` when unlimited.
fn soft_limit(limits: &str, name: &str) -> Option<u64> {
    let row = limits.lines().find_map(|l| l.strip_prefix(name))?;
    row.split_whitespace().next()?.parse().ok()
}

/// A cgroup file's number, `None` when absent or unlimited (`max`).
fn cgroup_number(path: &Path) -> Option<u64> {
    let value: u64 = std::fs::read_to_string(path).ok()?.trim().parse().ok()?;
    (value < UNLIMITED).then_some(value)
}

/// A `NAME N` line of a cgroup's `memory.stat`.
fn stat_value(folder: &Path, name: &str) -> u64 {
    std::fs::read_to_string(folder.join("memory.stat"))
        .ok()
        .and_then(|text| {
            text.lines()
                .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.trim().parse().ok())
        })
        .unwrap_or(0)
}

/// The memory left under the cgroup limits of this process (the tightest of
/// its cgroup and their ancestors), v2 or v1.
fn cgroup_left() -> Option<u64> {
    let membership = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    cgroup_left_in(
        &membership,
        Path::new("/sys/fs/cgroup"),
        Path::new("/sys/fs/cgroup/memory"),
    )
}

/// [`cgroup_left`] of a `/proc/self/cgroup` text, with the v2 hierarchy at
/// `v2` and the v1 memory hierarchy at `v1`.
fn cgroup_left_in(membership: &str, v2: &Path, v1: &Path) -> Option<u64> {
    let mut left: Option<u64> = None;
    for line in membership.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(_), Some(controllers), Some(path)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let (root, [limit, usage, reclaimable]) = if controllers.is_empty() {
            (v2, ["memory.max", "memory.current", "inactive_file"])
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                v1,
                [
                    "memory.limit_in_bytes",
                    "memory.usage_in_bytes",
                    "total_inactive_file",
                ],
            )
        } else {
            continue;
        };
        // The process's cgroup and each ancestor up to the root (inside a
        // container the path may not exist: the root is then its cgroup).
        let relative = Path::new(path.trim_start_matches('/'));
        for ancestor in relative.ancestors() {
            let folder = root.join(ancestor);
            if let (Some(limit), Some(usage)) = (
                cgroup_number(&folder.join(limit)),
                cgroup_number(&folder.join(usage)),
            ) {
                let used = usage.saturating_sub(stat_value(&folder, reclaimable));
                let here = limit.saturating_sub(used);
                left = Some(left.map_or(here, |l| l.min(here)));
            }
        }
    }
    left
}

/// The free space of the file system that `path` (or its nearest existing
/// ancestor) is on, if known.
///
/// # Example
///
/// ```
/// let free = lie_shapes::app::limits::available_disk(&std::env::temp_dir().join("not/yet"));
/// assert!(free.is_some_and(|bytes| bytes > 0));
/// ```
pub fn available_disk(path: &Path) -> Option<u64> {
    let absolute = std::path::absolute(path).ok()?;
    let existing = absolute.ancestors().find(|p| p.exists())?;
    fs4::available_space(existing).ok()
}

/// Refuses `what` when it would need more memory than [`memory_limit`]
/// leaves. `bytes` is `None` when the size overflows (it then cannot fit
/// anywhere).
///
/// # Errors
/// A message saying what, how much it would need and how much there is.
///
/// # Example
///
/// ```
/// use lie_shapes::app::limits::fits_in_memory;
/// let refused = fits_in_memory("--n 1000000000000: the parameter table", None).unwrap_err();
/// assert!(refused.contains("more than"), "{refused}");
/// assert!(fits_in_memory("a little", Some(1000)).is_ok());
/// ```
pub fn fits_in_memory(what: &str, bytes: Option<u128>) -> Result<(), String> {
    let limit = memory_limit();
    let under = match limit {
        Some(limit) if limit.source != "available memory" => format!(" under {}", limit.source),
        _ => String::new(),
    };
    fits(what, bytes, limit.map(|l| l.bytes), "of memory", &under)
}

/// Refuses `what` when it would need more disk space than `folder`'s file
/// system has free.
///
/// # Errors
/// A message saying what, how much it would need and how much there is.
///
/// # Example
///
/// ```
/// use lie_shapes::app::limits::fits_on_disk;
/// let folder = std::env::temp_dir();
/// assert!(fits_on_disk("1000 files", Some(u128::from(u64::MAX)), &folder).is_err());
/// assert!(fits_on_disk("one file", Some(10), &folder).is_ok());
/// ```
pub fn fits_on_disk(what: &str, bytes: Option<u128>, folder: &Path) -> Result<(), String> {
    let place = format!("of disk space in {}", folder.display());
    fits(what, bytes, available_disk(folder), &place, "")
}

fn fits(
    what: &str,
    bytes: Option<u128>,
    available: Option<u64>,
    place: &str,
    under: &str,
) -> Result<(), String> {
    let free = |a: u64| format!("{} are free{under}", show_bytes(u128::from(a)));
    match (bytes, available) {
        (None, a) => Err(format!(
            "{what} would need more than {} {place}{}",
            show_bytes(u128::from(u64::MAX)),
            a.map_or(String::new(), |a| format!("; {}", free(a)))
        )),
        (Some(b), Some(a)) if b > u128::from(a) => Err(format!(
            "{what} would need {} {place}; {}",
            show_bytes(b),
            free(a)
        )),
        _ => Ok(()),
    }
}

/// `count * each`, `None` on overflow.
pub(crate) fn times(count: usize, each: usize) -> Option<u128> {
    (count as u128).checked_mul(each as u128)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_thread_but_the_main_one_is_counted_for_an_arena() {
        let workers = rayon::current_num_threads() as u64;
        // The workers and the signal handler's thread: one more than rayon's.
        let status = format!("Name:\tlie-bodies\nThreads:\t{}\n", workers + 2);
        assert_eq!(arena_threads(&status), workers + 1);
        // Never fewer than the workers, whatever the status says.
        assert_eq!(arena_threads("Threads:\t1\n"), workers);
        assert_eq!(arena_threads(""), workers);
    }

    #[test]
    fn the_tightest_cgroup_of_the_hierarchy_limits() {
        let root = std::env::temp_dir().join(format!("lie-cgroup-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let write = |path: &str, text: &str| {
            let path = root.join(path);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        };
        // v2: the parent limits to 1 MB with 0.4 MB used, 0.1 MB of it
        // reclaimable page cache; the child itself is unlimited.
        write("v2/memory.max", "max\n");
        write("v2/a/memory.max", "1000000\n");
        write("v2/a/memory.current", "400000\n");
        write("v2/a/memory.stat", "anon 300000\ninactive_file 100000\n");
        write("v2/a/b/memory.max", "max\n");
        write("v2/a/b/memory.current", "300000\n");
        let v2 = cgroup_left_in("0::/a/b\n", &root.join("v2"), &root.join("v1"));
        assert_eq!(v2, Some(700_000));
        // v1: "unlimited" is 2^63 rounded down to a page.
        write("v1/c/memory.limit_in_bytes", "9223372036854771712\n");
        write("v1/c/memory.usage_in_bytes", "5000\n");
        let none = cgroup_left_in("4:memory:/c\n", &root.join("v2"), &root.join("v1"));
        assert_eq!(none, None);
        write("v1/memory.limit_in_bytes", "8000\n");
        write("v1/memory.usage_in_bytes", "5000\n");
        let v1 = cgroup_left_in("4:cpu,memory:/c\n", &root.join("v2"), &root.join("v1"));
        assert_eq!(v1, Some(3000));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn proc_rows_are_read_in_bytes() {
        let limits = "Limit Soft Hard Units\nMax address space         1073741824           unlimited            bytes\nMax data size             unlimited            unlimited            bytes\n";
        assert_eq!(soft_limit(limits, "Max address space"), Some(1 << 30));
        assert_eq!(soft_limit(limits, "Max data size"), None);
        assert_eq!(kilobytes("VmSize:\t  2048 kB\n", "VmSize:"), Some(2 << 20));
    }
}
