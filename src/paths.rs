//! Output paths: checked before any work, and file errors that say what
//! grit was doing, to which path, and why in words ("cannot create the
//! folder out/a: out is a file, not a folder"), never a bare OS error.

use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// A file or folder grit could not write.
#[derive(Debug, thiserror::Error)]
#[error("cannot {doing} {}: {why}", path.display())]
pub struct PathError {
    /// What grit was doing: "create the folder", "write the summary", …
    pub doing: &'static str,
    pub path: PathBuf,
    pub why: String,
}

impl PathError {
    /// `error`, met while `doing` something to `path`, explained.
    pub fn new(doing: &'static str, path: &Path, error: &std::io::Error) -> PathError {
        PathError {
            doing,
            path: path.to_path_buf(),
            why: explain(path, error),
        }
    }
}

/// Creates the folder `dir` and its parents (nothing when it exists),
/// after [`check_dir`].
pub fn create_dir(dir: &Path) -> Result<(), PathError> {
    check_dir(dir)?;
    std::fs::create_dir_all(dir).map_err(|e| PathError::new("create the folder", dir, &e))
}

/// Checks, without writing anything, that the folder `dir` exists or can be
/// made: neither it nor a part of its path is a file.
pub fn check_dir(dir: &Path) -> Result<(), PathError> {
    let why = if dir.is_file() {
        "a file of that name exists".to_string()
    } else {
        match file_in_the_way(dir) {
            Some(why) => why,
            None => return Ok(()),
        }
    };
    Err(PathError {
        doing: "create the folder",
        path: dir.to_path_buf(),
        why,
    })
}

/// Checks, without writing anything, that the file `path` can be created
/// or replaced: it is not a folder, and no part of its folder's path is a
/// file. A missing folder is fine (the run creates it).
pub fn check_file(doing: &'static str, path: &Path) -> Result<(), PathError> {
    let why = if path.is_dir() {
        "it is a folder".to_string()
    } else {
        match file_in_the_way(path) {
            Some(why) => why,
            None => return Ok(()),
        }
    };
    Err(PathError {
        doing,
        path: path.to_path_buf(),
        why,
    })
}

/// "F is a file, not a folder" for the first part F of `path`'s folders
/// that is a file.
fn file_in_the_way(path: &Path) -> Option<String> {
    let file = path.ancestors().skip(1).find(|a| a.is_file())?;
    Some(format!("{} is a file, not a folder", file.display()))
}

/// The reason of `error` on `path` in words: which part of the path is in
/// the way, or the OS's reason without its number.
pub fn explain(path: &Path, error: &std::io::Error) -> String {
    if let Some(why) = file_in_the_way(path) {
        return why;
    }
    match error.kind() {
        ErrorKind::AlreadyExists if path.is_file() => "a file of that name exists".into(),
        ErrorKind::IsADirectory => "it is a folder".into(),
        ErrorKind::PermissionDenied => {
            let dir = path.ancestors().skip(1).find(|a| a.exists());
            match dir.filter(|d| !d.as_os_str().is_empty()) {
                Some(d) => format!("permission denied (in {})", d.display()),
                None => "permission denied".into(),
            }
        }
        ErrorKind::ReadOnlyFilesystem => "the file system is read-only".into(),
        ErrorKind::StorageFull => "no space left on the device".into(),
        ErrorKind::NotFound => "a folder of its path does not exist".into(),
        _ => {
            let text = error.to_string();
            match text.find(" (os error") {
                Some(k) => text[..k].to_string(),
                None => text,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("grit-paths-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn each_kind_of_path_in_the_way_is_named() {
        let dir = scratch("kinds");
        let file = dir.join("afile");
        std::fs::write(&file, "x").unwrap();
        let e = create_dir(&file).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "cannot create the folder {}: a file of that name exists",
                file.display()
            )
        );
        let under = file.join("sub").join("deeper");
        let e = create_dir(&under).unwrap_err();
        assert!(
            e.to_string()
                .ends_with(&format!(": {} is a file, not a folder", file.display())),
            "{e}"
        );
        let e = check_file("write the summary", &dir).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("cannot write the summary {}: it is a folder", dir.display())
        );
        let e = check_file("write the trajectory", &file.join("x.nc")).unwrap_err();
        assert!(
            e.to_string().contains("afile is a file, not a folder"),
            "{e}"
        );
        // fine: a new file in a folder still to be made, a file to replace
        check_file("write the trajectory", &dir.join("new").join("x.nc")).unwrap();
        check_file("write the trajectory", &file).unwrap();
        assert_eq!(
            check_dir(&file).unwrap_err().why,
            "a file of that name exists"
        );
        assert!(
            check_dir(&under)
                .unwrap_err()
                .why
                .ends_with("is a file, not a folder")
        );
        check_dir(&dir.join("a").join("b")).unwrap();
        create_dir(&dir.join("a").join("b")).unwrap();
        assert!(dir.join("a").join("b").is_dir());
    }

    #[test]
    fn an_os_reason_loses_its_number() {
        let e = std::io::Error::from_raw_os_error(22);
        let why = explain(Path::new("/nonexistent-grit-x"), &e);
        assert!(!why.contains("os error"), "{why}");
        assert!(!why.is_empty());
    }
}
