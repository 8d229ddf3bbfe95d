//! Temporary entries beside an output: `.lie-PID-N.SUFFIX`, short whatever
//! the output's name (so that any legal name can be written), and locked
//! (`flock`) for as long as their writer lives, so that a later run can tell
//! a dead writer's leftovers (unlocked: the kernel drops a dead process's
//! locks) from a live writer's (locked). `docs/robustness.md` has the whole
//! design.

use std::ffi::OsStr;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The suffixes of temporary entries: a file being written (`tmp`), a folder
/// being written (`out`), an old folder being replaced (`old`).
// Used by the program's cleaner (`app::output`).
#[cfg_attr(not(feature = "app"), allow(dead_code))]
pub(crate) const SUFFIXES: [&str; 3] = ["tmp", "out", "old"];

/// How many names a writer tries before giving up: a name is skipped when it
/// exists (a leftover of another process with the same id) or when a cleaner
/// holds its lock.
pub(crate) const ATTEMPTS: u64 = 1000;

/// A fresh name in `path`'s folder: `.lie-PID-N.SUFFIX`, `N` counting the
/// names this process has asked for (so concurrent writers never share one).
pub(crate) fn beside(path: &Path, suffix: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent_folder(path).join(format!(".lie-{}-{n}.{suffix}", std::process::id()))
}

/// The folder `path` is in (`.` for a bare name).
pub(crate) fn parent_folder(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether `name` is a temporary entry's: `.lie-DIGITS-DIGITS.SUFFIX`.
// Used by the program's cleaner (`app::output`).
#[cfg_attr(not(feature = "app"), allow(dead_code))]
pub(crate) fn is_temporary_name(name: &OsStr) -> bool {
    let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(".lie-")) else {
        return false;
    };
    let Some((numbers, suffix)) = rest.rsplit_once('.') else {
        return false;
    };
    let Some((pid, n)) = numbers.split_once('-') else {
        return false;
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    SUFFIXES.contains(&suffix) && digits(pid) && digits(n)
}

/// Whether `path` (not followed if a link) is still the entry `file` has open:
/// a cleaner may have removed (and someone re-created) the name between the
/// creation and the lock.
pub(crate) fn is_same_entry(path: &Path, file: &File) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::symlink_metadata(path), file.metadata()) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// Creates a new temporary file beside `path`, locked, and returns its name
/// and handle (open for writing).
///
/// # Errors
/// The I/O error of the last attempt.
pub(crate) fn create_locked_file(path: &Path) -> std::io::Result<(PathBuf, File)> {
    let mut last = std::io::Error::other("no temporary name was free");
    for _ in 0..ATTEMPTS {
        let temporary = beside(path, "tmp");
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)
        {
            Ok(file) => {
                if file.try_lock().is_ok() && is_same_entry(&temporary, &file) {
                    return Ok((temporary, file));
                }
                // A cleaner took it for a leftover between the creation and
                // the lock: it removes it; this writer takes another name.
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = e,
            Err(e) => return Err(e),
        }
    }
    Err(last)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised_and_nothing_else() {
        let made = beside(Path::new("some/folder/a.obj"), "out");
        assert_eq!(made.parent(), Some(Path::new("some/folder")));
        assert!(is_temporary_name(made.file_name().unwrap()));
        for name in [".lie-12-0.tmp", ".lie-1-99.out", ".lie-7-3.old"] {
            assert!(is_temporary_name(OsStr::new(name)), "{name}");
        }
        for name in [
            ".lie-12-0.obj",
            ".lie-x-0.tmp",
            ".lie--0.tmp",
            ".lie-12.tmp",
            "lie-12-0.tmp",
            ".lie-12-0.tmp.obj",
            ".lie-12-0-1.tmp",
        ] {
            assert!(!is_temporary_name(OsStr::new(name)), "{name}");
        }
        assert_eq!(parent_folder(Path::new("a.obj")), Path::new("."));
    }
}
