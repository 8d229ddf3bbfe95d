//! Staged outputs: a run writes into a locked temporary entry beside its
//! target (`.lie-PID-N.out` for a folder, `.lie-PID-N.tmp` for a file) and
//! moves it into place at the commit, atomically and without replacing
//! anything that appeared meanwhile unless `--force`. Entries left by a dead
//! run (unlocked) are removed by the next run; a live run's (locked) never.
//! `docs/robustness.md` ("Staging") has the whole design.

use super::checks::{check_output_file, check_output_folder};
use super::stale::remove_entry;
use crate::io::temporary::{self, is_same_entry, parent_folder};
use std::fs::File;
use std::io::{ErrorKind, Write as _};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The staging entries this process owns (for the signal handler), and the
/// lock a commit holds so that a signal never lands between its renames.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A locked staging entry of this process, registered for the signal handler.
#[derive(Debug)]
struct Entry {
    path: PathBuf,
    /// Holds the entry's `flock` for as long as this process writes it.
    lock: File,
}

impl Entry {
    /// Registers the entry in `registry` (the held [`LIVE`] list): the
    /// caller holds it from the entry's creation on, so that a signal
    /// arriving in between waits, and its handler then removes the entry.
    fn registered(path: PathBuf, lock: File, registry: &mut Vec<PathBuf>) -> Entry {
        registry.push(path.clone());
        Entry { path, lock }
    }
}

impl Drop for Entry {
    fn drop(&mut self) {
        live().retain(|p| p != &self.path);
    }
}

/// Removes the staging entries this process owns when SIGINT, SIGTERM or
/// SIGHUP arrives (waiting for a commit under way to finish), then dies of
/// that signal. The `lie-bodies` program calls it first thing; a library
/// user's process keeps its own signal handling.
///
/// # Errors
/// A message when the handler cannot be installed.
pub fn remove_staging_on_signals() -> Result<(), String> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
            .map_err(|e| format!("cannot install the signal handler: {e}"))?;
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Holding the lock: no commit is between its renames, and
                // no entry is created or committed from now on.
                let entries = live();
                for path in entries.iter() {
                    // The main thread may still be writing into the entry, so
                    // one removal can race a new file; remove until it is gone.
                    for _ in 0..100 {
                        remove_entry(path);
                        if std::fs::symlink_metadata(path).is_err() {
                            break;
                        }
                    }
                }
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        });
    }
    Ok(())
}

/// Creates a new locked staging folder beside `target`.
fn create_folder_entry(target: &Path) -> std::io::Result<Entry> {
    let mut last = std::io::Error::other("no staging name was free");
    for _ in 0..temporary::ATTEMPTS {
        let path = temporary::beside(target, "out");
        let mut registry = live();
        match std::fs::create_dir(&path) {
            Ok(()) => {
                let lock = File::open(&path)?;
                if lock.try_lock().is_ok() && is_same_entry(&path, &lock) {
                    return Ok(Entry::registered(path, lock, &mut registry));
                }
                // A cleaner took it for a leftover before the lock: it
                // removes it, and this run takes another name.
            }
            // A leftover of an earlier process with this process's id.
            Err(e) if e.kind() == ErrorKind::AlreadyExists => last = e,
            Err(e) => return Err(e),
        }
    }
    Err(last)
}

/// Renames `from` to `to` unless `to` exists (`AlreadyExists` then), as one
/// step: `renameat2(RENAME_NOREPLACE)`, or where a file system lacks it, a
/// hard link (which never replaces) for a file and a check before the
/// rename for a folder.
fn rename_no_replace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        use rustix::io::Errno;
        match renameat_with(CWD, from, CWD, to, RenameFlags::NOREPLACE) {
            Ok(()) => return Ok(()),
            Err(e) if e != Errno::INVAL && e != Errno::NOSYS => return Err(e.into()),
            Err(_) => {}
        }
    }
    if std::fs::symlink_metadata(from)?.is_dir() {
        if std::fs::symlink_metadata(to).is_ok() {
            return Err(ErrorKind::AlreadyExists.into());
        }
        std::fs::rename(from, to)
    } else {
        match std::fs::hard_link(from, to) {
            Ok(()) => std::fs::remove_file(from),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => Err(e),
            // A file system without hard links: a check, then the rename.
            Err(_) if std::fs::symlink_metadata(to).is_ok() => Err(ErrorKind::AlreadyExists.into()),
            Err(_) => std::fs::rename(from, to),
        }
    }
}

/// Swaps two existing entries as one step (`renameat2(RENAME_EXCHANGE)`);
/// `Ok(false)` when the file system cannot.
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        use rustix::io::Errno;
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => return Ok(true),
            Err(e) if e != Errno::INVAL && e != Errno::NOSYS => return Err(e.into()),
            Err(_) => {}
        }
    }
    let _ = (a, b);
    Ok(false)
}

/// Flushes a written tree to the disk: every file, then every folder (so
/// that after a power cut a committed output holds what was written).
fn sync_tree(root: &Path) -> std::io::Result<()> {
    let mut folders = vec![root.to_path_buf()];
    let mut files = Vec::new();
    let mut next = 0;
    while next < folders.len() {
        for entry in std::fs::read_dir(&folders[next])? {
            let entry = entry?;
            if entry.file_type()?.is_dir() {
                folders.push(entry.path());
            } else {
                files.push(entry.path());
            }
        }
        next += 1;
    }
    use rayon::prelude::*;
    files
        .par_iter()
        .chain(folders.par_iter())
        .try_for_each(|path| File::open(path)?.sync_all())
}

/// Flushes a folder's entries (a rename into it) to the disk, where the
/// file system can.
fn sync_folder(folder: &Path) {
    if let Ok(handle) = File::open(folder) {
        let _ = handle.sync_all();
    }
}

/// The environment variable of the test-only commit barrier (see
/// [`wait_at_test_barrier`]). No user sets it; only `tests/hostile_cli.rs`.
const TEST_BARRIER: &str = "LIE_SHAPES_TEST_COMMIT_BARRIER";

/// Test-only: when [`TEST_BARRIER`] names a folder, a commit first writes
/// `PID.ready` there and waits (at most 60 s) until `go` appears in it, so
/// that a test can let two runs finish their work and then commit at the
/// same moment (`two_runs_at_once_never_both_write_one_output`). Read only
/// here, in the commit path; unset, it costs one environment look-up.
fn wait_at_test_barrier() {
    let Some(folder) = std::env::var_os(TEST_BARRIER).map(PathBuf::from) else {
        return;
    };
    let _ = std::fs::write(folder.join(format!("{}.ready", std::process::id())), "");
    let start = std::time::Instant::now();
    while !folder.join("go").exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// What a commit says when its target appeared during the run.
fn appeared(target: &Path) -> String {
    format!(
        "{}: appeared while this run worked (another run?); nothing was written: pass --force to replace it",
        target.display()
    )
}

/// An output folder being written: files go into [`StagedFolder::path`] (a
/// hidden, locked folder with a short name beside the target) and
/// [`StagedFolder::commit`] puts it in the target's place. Dropped without a
/// commit, the staging folder (and any parent folder it created) is removed
/// and the target never touched.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::StagedFolder;
/// let target = std::env::temp_dir().join(format!("lie-doc-staged-{}", std::process::id()));
/// let _ = std::fs::remove_dir_all(&target);
/// let staged = StagedFolder::new(&target, false)?;
/// std::fs::write(staged.path().join("a.txt"), "new").unwrap();
/// assert!(!target.exists()); // nothing is in place before the commit
/// staged.commit()?;
/// assert_eq!(std::fs::read_to_string(target.join("a.txt")).unwrap(), "new");
/// // A second run must say --force (`true`) to replace it; dropped, it changes nothing.
/// assert!(StagedFolder::new(&target, false).is_err());
/// drop(StagedFolder::new(&target, true)?);
/// assert!(target.join("a.txt").exists());
/// std::fs::remove_dir_all(&target).unwrap();
/// # Ok::<(), String>(())
/// ```
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    entry: Entry,
    /// The parent folders this run created (removed again if it fails),
    /// deepest first.
    made_parents: Vec<PathBuf>,
    force: bool,
    committed: bool,
}

impl StagedFolder {
    /// Starts writing the folder `target`, after the checks of
    /// [`check_output_folder`] (which removes stale staging entries beside
    /// and inside it). The target's missing parent folders are created.
    ///
    /// # Errors
    /// A one-line message naming `target` when a check refuses it or the
    /// staging folder cannot be made.
    pub fn new(target: &Path, force: bool) -> Result<Self, String> {
        check_output_folder(target, force)?;
        let shown = target.display();
        let mut made_parents = Vec::new();
        let parent = parent_folder(target);
        for folder in parent.ancestors() {
            if folder.as_os_str().is_empty() || folder.exists() {
                break;
            }
            made_parents.push(folder.to_path_buf());
        }
        for folder in made_parents.iter().rev() {
            if let Err(e) = std::fs::create_dir(folder) {
                remove_empty(&made_parents);
                return Err(format!("{shown}: cannot make {}: {e}", folder.display()));
            }
        }
        match create_folder_entry(target) {
            Ok(entry) => Ok(StagedFolder {
                target: target.to_path_buf(),
                entry,
                made_parents,
                force,
                committed: false,
            }),
            Err(e) => {
                remove_empty(&made_parents);
                Err(format!(
                    "{shown}: cannot make a staging folder beside it: {e}"
                ))
            }
        }
    }

    /// The staging folder, to write into.
    pub fn path(&self) -> &Path {
        &self.entry.path
    }

    /// The folder the outputs go to in the end.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// `message` (an error from writing into the staging folder) with the
    /// staging folder's name replaced by the target's: the user asked for the
    /// target and never sees the staging name.
    pub fn name_target(&self, message: impl std::fmt::Display) -> String {
        message.to_string().replace(
            &self.entry.path.display().to_string(),
            &self.target.display().to_string(),
        )
    }

    /// Flushes the staging folder to the disk and moves it into the target's
    /// place as one rename that replaces nothing; an empty target folder is
    /// removed first. A target that is not empty (it appeared during the
    /// run, or `--force` was given) is refused without `force`, and with it
    /// swapped with the staging folder as one step (`RENAME_EXCHANGE`; two
    /// renames where the file system lacks it), the old folder then removed.
    ///
    /// # Errors
    /// A message naming the target when it appeared meanwhile (without
    /// `force`), is not a folder, or a rename fails; the target is then as
    /// it was and the staging folder removed.
    pub fn commit(mut self) -> Result<PathBuf, String> {
        let shown = self.target.display().to_string();
        sync_tree(&self.entry.path).map_err(|e| format!("{shown}: {e}"))?;
        wait_at_test_barrier();
        let guard = live();
        let old = match rename_no_replace(&self.entry.path, &self.target) {
            Ok(()) => None,
            Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                let meta = std::fs::symlink_metadata(&self.target);
                if !meta.as_ref().is_ok_and(std::fs::Metadata::is_dir) {
                    return Err(format!(
                        "{shown}: appeared while this run worked and is not a folder; nothing was written"
                    ));
                }
                // An empty folder: taken, unless someone writes into it now.
                if std::fs::remove_dir(&self.target).is_ok() {
                    rename_no_replace(&self.entry.path, &self.target)
                        .map_err(|_| appeared(&self.target))?;
                    None
                } else if !self.force {
                    return Err(appeared(&self.target));
                } else {
                    Some(self.replace_old()?)
                }
            }
            Err(e) => return Err(format!("{shown}: {e}")),
        };
        self.committed = true;
        drop(guard);
        sync_folder(&parent_folder(&self.target));
        if let Some(old) = old {
            // The old folder, now under a staging name: a kill meanwhile
            // leaves it for the next run to remove (it is not locked).
            remove_entry(&old);
        }
        Ok(self.target.clone())
    }

    /// Puts the staging folder in the place of the existing target and
    /// returns where the old target is now.
    fn replace_old(&self) -> Result<PathBuf, String> {
        let shown = self.target.display();
        if exchange(&self.entry.path, &self.target).map_err(|e| format!("{shown}: {e}"))? {
            return Ok(self.entry.path.clone());
        }
        let old = temporary::beside(&self.target, "old");
        std::fs::rename(&self.target, &old).map_err(|e| format!("{shown}: {e}"))?;
        if let Err(e) = std::fs::rename(&self.entry.path, &self.target) {
            let _ = std::fs::rename(&old, &self.target);
            return Err(format!("{shown}: {e}"));
        }
        Ok(old)
    }
}

/// Removes the folders a failed run created (deepest first), when empty.
fn remove_empty(folders: &[PathBuf]) {
    for folder in folders {
        let _ = std::fs::remove_dir(folder);
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        if !self.committed {
            remove_entry(&self.entry.path);
            remove_empty(&self.made_parents);
        }
    }
}

/// An output file being written: [`StagedFile::write`] fills a locked
/// temporary file beside the target and [`StagedFile::commit`] renames it
/// into place, replacing an existing file only with `force`. Dropped without
/// a commit, the temporary file is removed and the target never touched.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::StagedFile;
/// let target = std::env::temp_dir().join(format!("lie-doc-staged-file-{}", std::process::id()));
/// let _ = std::fs::remove_file(&target);
/// let mut staged = StagedFile::new(&target, false)?;
/// staged.write(b"model")?;
/// staged.commit()?;
/// assert_eq!(std::fs::read(&target).unwrap(), b"model");
/// assert!(StagedFile::new(&target, false).unwrap_err().contains("--force"));
/// std::fs::remove_file(&target).unwrap();
/// # Ok::<(), String>(())
/// ```
#[derive(Debug)]
pub struct StagedFile {
    target: PathBuf,
    entry: Entry,
    force: bool,
    committed: bool,
}

impl StagedFile {
    /// Starts writing the file `target`, after the checks of
    /// [`check_output_file`] (which removes stale staging entries beside it).
    ///
    /// # Errors
    /// A one-line message naming `target` when a check refuses it or the
    /// temporary file cannot be made.
    pub fn new(target: &Path, force: bool) -> Result<Self, String> {
        check_output_file(target, force)?;
        // Held from the creation to the registration (see `Entry::registered`).
        let mut registry = live();
        let (path, lock) = temporary::create_locked_file(target)
            .map_err(|e| format!("{}: {e}", target.display()))?;
        Ok(StagedFile {
            target: target.to_path_buf(),
            entry: Entry::registered(path, lock, &mut registry),
            force,
            committed: false,
        })
    }

    /// Appends `bytes` to the file.
    ///
    /// # Errors
    /// A message naming the target when the write fails (a full disk).
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.entry
            .lock
            .write_all(bytes)
            .map_err(|e| format!("{}: {e}", self.target.display()))
    }

    /// Flushes the file to the disk and renames it into place: as one step
    /// that replaces nothing without `force` (a target that appeared during
    /// the run is then refused), replacing the target with it.
    ///
    /// # Errors
    /// A message naming the target.
    pub fn commit(mut self) -> Result<PathBuf, String> {
        let shown = self.target.display().to_string();
        self.entry
            .lock
            .sync_all()
            .map_err(|e| format!("{shown}: {e}"))?;
        wait_at_test_barrier();
        let guard = live();
        let moved = if self.force {
            std::fs::rename(&self.entry.path, &self.target)
        } else {
            rename_no_replace(&self.entry.path, &self.target)
        };
        match moved {
            Ok(()) => {}
            Err(e) if e.kind() == ErrorKind::AlreadyExists => return Err(appeared(&self.target)),
            Err(e) if e.kind() == ErrorKind::IsADirectory => {
                return Err(format!(
                    "{shown}: appeared as a folder while this run worked; nothing was written"
                ));
            }
            Err(e) => return Err(format!("{shown}: {e}")),
        }
        self.committed = true;
        drop(guard);
        sync_folder(&parent_folder(&self.target));
        Ok(self.target.clone())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.committed {
            remove_entry(&self.entry.path);
        }
    }
}
