//! Outputs that would destroy inputs: an output is refused, with or without
//! `--force`, when it is, holds or lies inside anything the run reads, with
//! every path resolved after symbolic links, `..` and hard links.

use std::path::{Component, Path, PathBuf};

/// Refuses an output that is one of the inputs (a file or a folder the run
/// reads), a folder that holds one (replacing it would destroy the input),
/// or a path inside an input folder (writing there would change what the
/// run, and every later run, reads). Symbolic links, `..` and hard links
/// are seen through: name each file read through a link (the meshes of a
/// folder, say) so that the file it points to is protected too.
///
/// # Errors
/// A one-line message naming both paths.
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::refuse_overwriting_inputs;
/// let dir = std::env::temp_dir().join(format!("lie-doc-inputs-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let input = dir.join("a.obj");
/// std::fs::write(&input, "v 0 0 0").unwrap();
/// assert!(refuse_overwriting_inputs(&dir.join("sub/../a.obj"), &[&input]).is_err());
/// assert!(refuse_overwriting_inputs(&dir, &[&input]).is_err()); // the folder holding it
/// assert!(refuse_overwriting_inputs(&dir.join("out"), &[&dir]).is_err()); // inside an input folder
/// assert!(refuse_overwriting_inputs(&dir.join("b.obj"), &[&input]).is_ok());
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn refuse_overwriting_inputs(output: &Path, inputs: &[&Path]) -> Result<(), String> {
    if output.as_os_str().is_empty() {
        return Err("the output is an empty path (expected a file or folder name)".into());
    }
    let resolved_output = resolve(output);
    let resolved: Vec<PathBuf> = inputs.iter().map(|input| resolve(input)).collect();
    // The most direct relation first: the input itself, then a folder that
    // holds it, then a folder it is inside.
    let relations: [(&str, &dyn Fn(usize) -> bool); 3] = [
        ("would overwrite the input", &|i| {
            resolved[i] == resolved_output || same_file(output, inputs[i])
        }),
        ("would replace the folder holding the input", &|i| {
            resolved[i].starts_with(&resolved_output)
        }),
        ("lies inside the input folder", &|i| {
            resolved_output.starts_with(&resolved[i])
        }),
    ];
    for (how, holds) in relations {
        if let Some(i) = (0..inputs.len()).find(|&i| holds(i)) {
            return Err(format!(
                "the output {} {how} {}: write the output elsewhere",
                output.display(),
                inputs[i].display()
            ));
        }
    }
    Ok(())
}

/// The paths through which a folder's contents are read: the folder and
/// every entry inside it (followed into linked folders, each once), for
/// [`refuse_overwriting_inputs`], which resolves each to what it points to
/// (and names the entry, a link say, in its message).
///
/// # Example
///
/// ```
/// use lie_shapes::app::output::{folder_inputs, refuse_overwriting_inputs};
/// let dir = std::env::temp_dir().join(format!("lie-doc-folder-inputs-{}", std::process::id()));
/// let elsewhere = dir.with_extension("elsewhere");
/// std::fs::create_dir_all(dir.join("sub")).unwrap();
/// std::fs::create_dir_all(&elsewhere).unwrap();
/// #[cfg(unix)]
/// {
///     std::os::unix::fs::symlink(&elsewhere, dir.join("sub/linked")).unwrap();
///     let inputs = folder_inputs(&dir);
///     let refs: Vec<&std::path::Path> = inputs.iter().map(|p| p.as_path()).collect();
///     assert!(refuse_overwriting_inputs(&elsewhere, &refs).is_err());
/// }
/// std::fs::remove_dir_all(&dir).unwrap();
/// std::fs::remove_dir_all(&elsewhere).unwrap();
/// ```
pub fn folder_inputs(folder: &Path) -> Vec<PathBuf> {
    let mut inputs = vec![folder.to_path_buf()];
    let mut stack = vec![folder.to_path_buf()];
    let mut seen = vec![resolve(folder)];
    while let Some(next) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&next) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            if kind.is_dir() || kind.is_symlink() {
                let real = resolve(&path);
                if real.is_dir() && !seen.contains(&real) {
                    seen.push(real);
                    stack.push(path.clone());
                }
            }
            inputs.push(path);
        }
    }
    inputs
}

/// Whether two existing paths are one file (hard links included).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    let _ = (a, b);
    false
}

/// `path` made absolute with symbolic links resolved, for a path that may not
/// exist yet: component by component, each existing prefix canonicalized,
/// `..` and `.` applied to what is not there.
pub(super) fn resolve(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut resolved = PathBuf::new();
    for component in absolute.components() {
        match component {
            Component::ParentDir => {
                resolved.pop();
            }
            Component::CurDir => {}
            other => {
                resolved.push(other);
                if let Ok(real) = std::fs::canonicalize(&resolved) {
                    resolved = real;
                }
            }
        }
    }
    resolved
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lie-inputs-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn inputs_are_seen_through_links_and_dots() {
        let dir = scratch("links");
        let input = dir.join("a.obj");
        std::fs::write(&input, "v 0 0 0").unwrap();
        std::fs::hard_link(&input, dir.join("hard.obj")).unwrap();
        assert!(refuse_overwriting_inputs(&dir.join("hard.obj"), &[&input]).is_err());
        assert!(refuse_overwriting_inputs(&dir.join("./x/../a.obj"), &[&input]).is_err());
        assert!(refuse_overwriting_inputs(&dir.join("a.obj.bak"), &[&input]).is_ok());
        // A folder beside the input's, of which the input's is a prefix as text.
        assert!(refuse_overwriting_inputs(&dir.join("a"), &[&input]).is_ok());
        // Inside an input folder, and a folder holding one.
        let inside = refuse_overwriting_inputs(&dir.join("out/deeper"), &[&dir]).unwrap_err();
        assert!(inside.contains("lies inside the input folder"), "{inside}");
        let holds = refuse_overwriting_inputs(&dir, &[&input]).unwrap_err();
        assert!(
            holds.contains("would replace the folder holding"),
            "{holds}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
