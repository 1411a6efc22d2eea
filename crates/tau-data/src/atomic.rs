//! Output files written whole or not at all: a temporary file in the target's folder, then a
//! rename over the target, so that no half-written file is ever left behind.
//!
//! The temporary file is created the way any program creates a file (`open` with
//! `O_CREAT | O_EXCL`, mode 0666), so the kernel masks it with the process's umask: a new
//! output gets the permissions a plain write would give it (0644 under the usual umask 022).
//! A file that is replaced keeps its mode.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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
        source: std::io::Error,
    },
}

/// Tells the temporary files of one process apart.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A new, empty temporary file in `dir` under a name no other file has.
fn create_temporary(dir: &Path) -> std::io::Result<(PathBuf, File)> {
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".tau-{}-{n}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((tmp, file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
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
    let (tmp, mut file) = create_temporary(dir).map_err(io)?;
    let written = (|| {
        file.write_all(bytes)?;
        // A replaced file keeps its mode; a new one keeps the umask's.
        if let Some(old) = std::fs::metadata(path).ok().filter(|m| m.is_file()) {
            file.set_permissions(old.permissions())?;
        }
        file.flush()
    })();
    drop(file);
    if let Err(source) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(source));
    }
    if let Err(source) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(WriteError::Persist {
            path: path.to_path_buf(),
            source,
        });
    }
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
        // The temporary file is gone as soon as the error is returned.
        assert_eq!(names(d.path()), ["taken"]);
        assert_eq!(std::fs::read(target.join("inside")).unwrap(), b"kept");
    }

    /// The OS's reason is the error's source only, so a chain prints it once.
    #[test]
    fn the_reason_is_the_source_not_part_of_the_message() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("taken");
        std::fs::create_dir(&target).unwrap();
        let e = write_atomic(&target, b"x").unwrap_err();
        let source = std::error::Error::source(&e).unwrap().to_string();
        assert!(!e.to_string().contains(&source), "{e} / {source}");
        assert!(std::error::Error::source(&e).unwrap().source().is_none());
    }

    #[cfg(unix)]
    mod modes {
        use super::super::write_atomic;
        use std::os::unix::fs::PermissionsExt;
        use std::path::Path;

        fn mode(p: &Path) -> u32 {
            std::fs::metadata(p).unwrap().permissions().mode() & 0o7777
        }

        /// This process's umask, as Linux reports it (the test does not change it).
        fn umask() -> Option<u32> {
            let status = std::fs::read_to_string("/proc/self/status").ok()?;
            let line = status.lines().find(|l| l.starts_with("Umask:"))?;
            u32::from_str_radix(line["Umask:".len()..].trim(), 8).ok()
        }

        #[test]
        fn a_new_file_gets_the_mode_the_umask_gives() {
            let Some(umask) = umask() else { return };
            let d = tempfile::tempdir().unwrap();
            let p = d.path().join("new.json");
            write_atomic(&p, b"{}").unwrap();
            assert_eq!(mode(&p), 0o666 & !umask, "umask {umask:o}");
            if umask == 0o022 {
                assert_eq!(mode(&p), 0o644);
            }
        }

        #[test]
        fn a_replaced_file_keeps_its_mode() {
            let d = tempfile::tempdir().unwrap();
            for wanted in [0o640, 0o664, 0o444] {
                let p = d.path().join(format!("old-{wanted:o}.csv"));
                std::fs::write(&p, b"old").unwrap();
                std::fs::set_permissions(&p, std::fs::Permissions::from_mode(wanted)).unwrap();
                write_atomic(&p, b"new").unwrap();
                assert_eq!(std::fs::read(&p).unwrap(), b"new");
                assert_eq!(mode(&p), wanted, "{wanted:o}");
            }
        }
    }
}
