//! Output files written whole or not at all: a temporary file in the target's folder, then a
//! rename over the target, so that no half-written file is ever left behind.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a file cannot be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The folder the file would go into does not exist.
    #[error("cannot write {}: folder {} does not exist", .path.display(), .folder.display())]
    NoFolder {
        /// The file.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// The temporary file cannot be created or written.
    #[error("cannot write {}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The temporary file cannot be renamed over the target.
    #[error("cannot write {}", .path.display())]
    Persist {
        /// The file.
        path: PathBuf,
        /// Why.
        source: tempfile::PersistError,
    },
}

/// Writes `bytes` to `path` atomically (see the module docs); the folder must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(WriteError::NoFolder {
            path: path.to_path_buf(),
            folder: dir.to_path_buf(),
        });
    }
    let io = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.persist(path).map_err(|source| WriteError::Persist {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_and_replaces_the_file_and_leaves_nothing_else() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("out.txt");
        write_atomic(&p, b"first\n").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"first\n");
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        assert_eq!(names(d.path()), ["out.txt"]);
    }

    #[test]
    fn a_missing_folder_is_an_error_naming_file_and_folder() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("no").join("out.txt");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(matches!(e, WriteError::NoFolder { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            format!(
                "cannot write {}: folder {} does not exist",
                p.display(),
                d.path().join("no").display()
            )
        );
        assert_eq!(names(d.path()), Vec::<String>::new());
    }

    #[test]
    fn a_failed_rename_keeps_the_old_target_and_removes_the_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("taken");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("inside"), b"kept").unwrap();
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(matches!(e, WriteError::Persist { .. }), "{e:?}");
        assert_eq!(e.to_string(), format!("cannot write {}", target.display()));
        // The error holds the temporary file until it is dropped.
        drop(e);
        assert_eq!(names(d.path()), ["taken"]);
        assert_eq!(std::fs::read(target.join("inside")).unwrap(), b"kept");
    }
}
