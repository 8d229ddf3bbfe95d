//! Stale staging: the entries a dead run left beside its target, found by
//! their names and their free locks, and removed by the next run.

use crate::io::temporary::{is_same_entry, is_temporary_name};
use std::fs::File;
use std::path::Path;

/// Removes the stale staging entries in `folder`: entries named as this
/// program names them (`.lie-PID-N.tmp`, `.out` or `.old`) whose lock is
/// free, so that the process that wrote them is dead (the kernel releases a
/// dead process's locks, also after `kill -9`, and none survives a reboot).
/// A live run's entries are locked and left alone. Returns how many were
/// removed.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::remove_stale_staging;
/// let dir = std::env::temp_dir().join(format!("lie-doc-stale-{}", std::process::id()));
/// std::fs::create_dir_all(dir.join(".lie-999999-0.out"))?;
/// std::fs::write(dir.join(".lie-999999-1.tmp"), "half")?;
/// std::fs::write(dir.join("mine.txt"), "kept")?;
/// assert_eq!(remove_stale_staging(&dir), 2);
/// assert_eq!(std::fs::read_dir(&dir)?.count(), 1);
/// std::fs::remove_dir_all(&dir)?;
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn remove_stale_staging(folder: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        if !is_temporary_name(&entry.file_name()) {
            continue;
        }
        let path = entry.path();
        let kind = std::fs::symlink_metadata(&path).map(|m| m.file_type());
        if !kind.is_ok_and(|k| k.is_dir() || k.is_file()) {
            continue;
        }
        let Ok(handle) = File::open(&path) else {
            continue;
        };
        // Locked: a live run's. Free: its writer is dead; the entry is
        // removed while this process holds the lock, and only if the name
        // still is the entry that was locked.
        if handle.try_lock().is_ok() && is_same_entry(&path, &handle) {
            remove_entry(&path);
            removed += 1;
        }
    }
    removed
}

/// Removes a file or a folder (a link itself, never what it points to).
pub(super) fn remove_entry(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}
