use super::*;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lie-output-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_forced_commit_replaces_the_old_folder_whole_and_a_drop_changes_nothing() {
    let dir = scratch("commit");
    let target = dir.join("out");
    std::fs::create_dir_all(&target).unwrap();
    std::fs::write(target.join("stale.txt"), "old").unwrap();
    let staged = StagedFolder::new(&target, true).unwrap();
    std::fs::write(staged.path().join("new.txt"), "new").unwrap();
    // Before the commit the old folder is whole.
    assert_eq!(names(&target), ["stale.txt"]);
    staged.commit().unwrap();
    assert_eq!(names(&target), ["new.txt"]);
    let dropped = StagedFolder::new(&target, true).unwrap();
    std::fs::write(dropped.path().join("half.txt"), "half").unwrap();
    drop(dropped);
    assert_eq!(names(&target), ["new.txt"]);
    // Only the target is left in the parent: no staging or old folder.
    assert_eq!(names(&dir), ["out"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn staging_names_are_short_and_errors_name_the_target() {
    let dir = scratch("names");
    let target = dir.join("t".repeat(250));
    let staged = StagedFolder::new(&target, false).unwrap();
    let name = staged
        .path()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert!(name.starts_with(".lie-") && name.len() < 40, "{name}");
    let message = format!("{}: disk full", staged.path().join("a.obj").display());
    assert_eq!(
        staged.name_target(message),
        format!("{}: disk full", target.join("a.obj").display())
    );
    drop(staged);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_file_or_non_empty_folder_is_not_taken_as_an_output_folder() {
    let dir = scratch("refuse");
    std::fs::write(dir.join("file"), "x").unwrap();
    let file = StagedFolder::new(&dir.join("file"), true).unwrap_err();
    assert!(file.contains("is not a folder"), "{file}");
    let full = StagedFolder::new(&dir, false).unwrap_err();
    assert!(
        full.contains("not empty") && full.contains("--force"),
        "{full}"
    );
    assert!(StagedFolder::new(Path::new(""), true).is_err());
    assert_eq!(names(&dir), ["file"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_target_that_appears_during_the_run_is_refused_unless_forced() {
    let dir = scratch("appears");
    for force in [false, true] {
        let target = dir.join(format!("out-{force}"));
        let file = dir.join(format!("file-{force}"));
        let staged = StagedFolder::new(&target, force).unwrap();
        let staged_file = StagedFile::new(&file, force).unwrap();
        std::fs::write(staged.path().join("mine.txt"), "mine").unwrap();
        // Another run commits first.
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("theirs.txt"), "theirs").unwrap();
        std::fs::write(&file, "theirs").unwrap();
        let folder = staged.commit();
        let mut staged_file = staged_file;
        staged_file.write(b"mine").unwrap();
        let written = staged_file.commit();
        if force {
            assert_eq!(names(&target), ["mine.txt"]);
            assert_eq!(std::fs::read(&file).unwrap(), b"mine");
        } else {
            assert!(
                folder
                    .unwrap_err()
                    .contains("appeared while this run worked")
            );
            assert!(
                written
                    .unwrap_err()
                    .contains("appeared while this run worked")
            );
            assert_eq!(names(&target), ["theirs.txt"]);
            assert_eq!(std::fs::read(&file).unwrap(), b"theirs");
        }
    }
    // No staging entry is left either way.
    assert!(
        names(&dir).iter().all(|n| !n.starts_with(".lie-")),
        "{:?}",
        names(&dir)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stale_staging_is_removed_and_a_live_one_kept() {
    let dir = scratch("stale");
    let live = StagedFolder::new(&dir.join("live"), false).unwrap();
    let live_file = StagedFile::new(&dir.join("live.lsm"), false).unwrap();
    // A dead process's entries: the same names, no lock held.
    std::fs::create_dir_all(dir.join(".lie-4000000-0.out/meshes")).unwrap();
    std::fs::write(dir.join(".lie-4000000-1.tmp"), "half").unwrap();
    std::fs::create_dir_all(dir.join(".lie-4000000-2.old")).unwrap();
    // Not this program's: kept.
    std::fs::write(dir.join(".lie-notes.txt"), "mine").unwrap();
    assert_eq!(remove_stale_staging(&dir), 3);
    let left = names(&dir);
    assert_eq!(left.len(), 3, "{left:?}");
    assert!(live.path().is_dir());
    assert!(left.contains(&".lie-notes.txt".to_string()));
    drop((live, live_file));
    assert_eq!(names(&dir), [".lie-notes.txt"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn failed_runs_remove_the_parent_folders_they_made() {
    let dir = scratch("parents");
    let staged = StagedFolder::new(&dir.join("a/b/c"), false).unwrap();
    assert!(dir.join("a/b").is_dir());
    drop(staged);
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}
