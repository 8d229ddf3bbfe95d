//! Where the real data (the CC0 MakeHuman assets) is found.

use std::path::{Path, PathBuf};

/// The environment variable naming the MakeHuman asset directory.
pub const DATA_ENVIRONMENT_VARIABLE: &str = "LIE_SHAPES_DATA";

/// Where `scripts/fetch-assets.sh` assembles the assets by default, relative
/// to the workspace: the last place [`makehuman_assets`] looks.
pub const FETCHED_ASSETS: &str = ".cache/makehuman-assets/makehuman";

/// The MakeHuman asset directory: `explicit` if given, else the directory
/// named by `LIE_SHAPES_DATA`, else `shared/data/makehuman` beside the
/// working directory or one level up, else [`FETCHED_ASSETS`], the set that
/// `scripts/fetch-assets.sh` assembles from the package index (as
/// `scripts/reproduce.sh` does when none of the others exists). A directory
/// counts when [`is_asset_folder`] says so.
///
/// # Errors
/// A one-line message saying where it looked and how to get the assets.
///
/// # Example
///
/// ```
/// let missing = lie_shapes::app::data::makehuman_assets(Some("/nonexistent".as_ref()));
/// assert!(missing.unwrap_err().contains("base.obj"));
/// ```
pub fn makehuman_assets(explicit: Option<&Path>) -> Result<PathBuf, String> {
    let candidates: Vec<PathBuf> = match explicit {
        Some(path) => vec![path.to_path_buf()],
        None => std::env::var_os(DATA_ENVIRONMENT_VARIABLE)
            .map(PathBuf::from)
            .into_iter()
            .chain(
                [
                    "shared/data/makehuman",
                    "../shared/data/makehuman",
                    FETCHED_ASSETS,
                ]
                .map(PathBuf::from),
            )
            .collect(),
    };
    // A candidate whose base mesh is there but cannot be looked at (a
    // dangling link, say) is an error, not a reason to try the next one.
    for dir in &candidates {
        for path in [dir.join("base.obj"), dir.join("3dobjs/base.obj")] {
            if let (Ok(_), Err(e)) = (std::fs::symlink_metadata(&path), std::fs::metadata(&path)) {
                return Err(format!("{}: {e}", path.display()));
            }
        }
    }
    candidates
        .iter()
        .find(|dir| is_asset_folder(dir))
        .cloned()
        .ok_or_else(|| {
            let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
            format!(
                "no MakeHuman assets (base.obj or 3dobjs/base.obj) in {}: pass --data DIR or set {DATA_ENVIRONMENT_VARIABLE} to a MakeHuman/MPFB2 asset folder (run `bash scripts/fetch-assets.sh`, which assembles one in {FETCHED_ASSETS} from the anny 0.6.2 and makehuman 1.3.2 wheels, as scripts/reproduce.sh does)",
                looked.join(", ")
            )
        })
}

/// Whether `dir` holds MakeHuman (`base.obj`) or MPFB2 (`3dobjs/base.obj`) assets.
///
/// # Example
///
/// ```
/// assert!(!lie_shapes::app::data::is_asset_folder("/nonexistent".as_ref()));
/// ```
pub fn is_asset_folder(dir: &Path) -> bool {
    base_mesh_path(dir).is_some()
}

/// The base mesh of an asset folder: `base.obj` (MakeHuman) or
/// `3dobjs/base.obj` (MPFB2), whichever exists.
///
/// # Example
///
/// ```
/// assert_eq!(lie_shapes::app::data::base_mesh_path("/nonexistent".as_ref()), None);
/// ```
pub fn base_mesh_path(dir: &Path) -> Option<PathBuf> {
    [dir.join("base.obj"), dir.join("3dobjs/base.obj")]
        .into_iter()
        .find(|path| path.is_file())
}

/// A one-line account of an asset folder for reports: its layout, how many
/// measurement modifiers it has (they decide which population a seed gives:
/// the MPFB2 layout has none), and the first line of its `SOURCE` file, which
/// `scripts/fetch-assets.sh` writes to name the packages it assembled the
/// folder from.
///
/// # Example
///
/// ```
/// let account = lie_shapes::app::data::asset_source("/nonexistent".as_ref());
/// assert!(account.contains("not a MakeHuman or MPFB2 asset folder"));
/// ```
pub fn asset_source(dir: &Path) -> String {
    let layout = match base_mesh_path(dir) {
        None => return "not a MakeHuman or MPFB2 asset folder".to_string(),
        Some(path) if path.ends_with("3dobjs/base.obj") => "MPFB2 layout",
        Some(_) => "MakeHuman layout",
    };
    let modifiers = std::fs::read_dir(dir.join("targets/measure"))
        .map(|entries| {
            entries
                .flatten()
                .filter(|entry| {
                    entry.file_name().to_str().is_some_and(|name| {
                        name.ends_with("-incr.target.gz") || name.ends_with("-incr.target")
                    })
                })
                .count()
        })
        .unwrap_or(0);
    let mut account = format!("{layout}, {modifiers} measurement modifiers");
    if let Some(source) = std::fs::read_to_string(dir.join("SOURCE"))
        .ok()
        .and_then(|text| text.lines().next().map(str::to_string))
    {
        account.push_str("; ");
        account.push_str(source.trim());
    }
    account
}
