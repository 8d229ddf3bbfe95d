//! The checks of an output path made before any work: a name of its own, a
//! place that can hold it, and what is there already.

use super::inputs::resolve;
use super::stale::remove_stale_staging;
use crate::io::temporary::parent_folder;
use std::io::ErrorKind;
use std::path::Path;

/// Refuses a path that names no entry of its own (empty, `.`, `..`, `/`),
/// one that is or holds the working folder (which cannot be replaced), and
/// one whose place is not a folder (an ancestor that is a file).
fn check_place(output: &Path) -> Result<(), String> {
    let shown = output.display();
    if output.as_os_str().is_empty() {
        return Err("the output is an empty path (expected a file or folder name)".into());
    }
    if output.file_name().is_none() {
        return Err(format!(
            "{shown}: names no file or folder of its own (expected a name such as `out`)"
        ));
    }
    if let Ok(working) = std::env::current_dir()
        && resolve(&working).starts_with(resolve(output))
    {
        return Err(format!(
            "{shown}: is (or holds) the working folder, which cannot be replaced: write the output elsewhere"
        ));
    }
    for ancestor in output.ancestors().skip(1) {
        let ancestor = if ancestor.as_os_str().is_empty() {
            Path::new(".")
        } else {
            ancestor
        };
        match std::fs::metadata(ancestor) {
            Ok(meta) if meta.is_dir() => return Ok(()),
            Ok(_) => {
                return Err(format!(
                    "{shown}: {} is a file, not a folder (expected a folder to hold the output)",
                    ancestor.display()
                ));
            }
            Err(e) if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::NotADirectory) => {}
            Err(e) => return Err(format!("{shown}: {}: {e}", ancestor.display())),
        }
    }
    Ok(())
}

/// Checks an output folder before any work: `check_place`'s refusals; an
/// existing target must be a folder (not a file or a link), and an empty one
/// unless `force`. Stale staging entries beside and inside the target are
/// removed first (see [`remove_stale_staging`]), so that a folder that looks
/// empty is empty.
///
/// # Errors
/// A one-line message naming `target`.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::check_output_folder;
/// assert!(check_output_folder(".".as_ref(), true).unwrap_err().contains("of its own"));
/// assert!(check_output_folder(std::env::temp_dir().as_path(), false).unwrap_err().contains("--force"));
/// ```
pub fn check_output_folder(target: &Path, force: bool) -> Result<(), String> {
    check_place(target)?;
    let shown = target.display();
    remove_stale_staging(&parent_folder(target));
    match std::fs::symlink_metadata(target) {
        Err(e) if e.kind() == ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("{shown}: {e}")),
        Ok(meta) if meta.is_symlink() => Err(format!(
            "{shown}: is a symbolic link (expected an output folder; name the folder itself)"
        )),
        Ok(meta) if !meta.is_dir() => Err(format!(
            "{shown}: exists and is not a folder (expected an output folder)"
        )),
        Ok(_) => {
            remove_stale_staging(target);
            let mut entries =
                std::fs::read_dir(target).map_err(|e| format!("{shown}: cannot read: {e}"))?;
            if !force && entries.next().is_some() {
                return Err(format!(
                    "{shown}: the output folder is not empty; pass --force to replace it whole when the run succeeds"
                ));
            }
            Ok(())
        }
    }
}

/// Checks an output file before any work: `check_place`'s refusals, a
/// folder to hold it that exists; an existing entry (a file, or a link,
/// dangling or not) is refused unless `force`, a folder always. Stale
/// staging entries beside it are removed first.
///
/// # Errors
/// A one-line message naming `output`.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::check_output_file;
/// let path = std::env::temp_dir().join(format!("lie-doc-exists-{}", std::process::id()));
/// std::fs::write(&path, "old").unwrap();
/// assert!(check_output_file(&path, false).unwrap_err().contains("--force"));
/// assert!(check_output_file(&path, true).is_ok());
/// std::fs::remove_file(&path).unwrap();
/// assert!(check_output_file(&path, false).is_ok());
/// assert!(check_output_file(&path.join("x/y.obj"), false).unwrap_err().contains("does not exist"));
/// ```
pub fn check_output_file(output: &Path, force: bool) -> Result<(), String> {
    check_place(output)?;
    let shown = output.display();
    let folder = parent_folder(output);
    if !folder.is_dir() {
        return Err(format!(
            "{shown}: the folder {} does not exist (expected an existing folder to hold the file)",
            folder.display()
        ));
    }
    remove_stale_staging(&folder);
    match std::fs::symlink_metadata(output) {
        Err(e) if e.kind() == ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("{shown}: {e}")),
        Ok(meta) if meta.is_dir() => Err(format!("{shown}: is a folder (expected an output file)")),
        Ok(meta) if !force => Err(format!(
            "{shown}: exists{}; pass --force to replace it",
            if meta.is_symlink() {
                " (a symbolic link)"
            } else {
                ""
            }
        )),
        Ok(_) => Ok(()),
    }
}
