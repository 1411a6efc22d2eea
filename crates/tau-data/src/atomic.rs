//! Output files written whole or not at all: a temporary file in the target's folder, then a
//! rename over the target, so that no half-written file is ever left behind.
//!
//! The temporary file is created the way any program creates a file (`open` with
//! `O_CREAT | O_EXCL`, mode 0666), so the kernel masks it with the process's umask: a new
//! output gets the permissions a plain write would give it (0644 under the usual umask 022).
//! A file that is replaced keeps its mode.
//!
//! An output that is not a regular file is written as the user means it, never replaced:
//! - a symbolic link is followed: its target is written (atomically, if a regular file, and
//!   created if missing) and the link stays;
//! - a character device (`/dev/null`, a terminal) or a FIFO is opened and written through;
//! - a file descriptor under `/proc` (`/dev/stdout`, `/dev/fd/N`, `/proc/self/fd/N`) is opened
//!   and appended to, whatever it is open on;
//! - a block device or a socket is refused.
//!
//! A regular file that is read-only (no write permission for anyone, or none for this user) is
//! refused unless [`WriteOptions::replace_read_only`].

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
    /// The file exists and is read-only: no write permission for anyone, or none for this
    /// user.
    #[error(
        "cannot write {}: {reason} (mode {:04o}); nothing was written, make it writable or \
         choose another output",
        .path.display(),
        .mode
    )]
    ReadOnly {
        /// The file.
        path: PathBuf,
        /// Its permission bits.
        mode: u32,
        /// `it is read-only` (for anyone) or `this user may not write it`.
        reason: &'static str,
    },
    /// The file is one tau never writes: a block device or a socket.
    #[error("cannot write {}: it is {kind}; tau writes regular files, FIFOs and character devices", .path.display())]
    Special {
        /// The file.
        path: PathBuf,
        /// What it is: `a block device`, `a socket`.
        kind: &'static str,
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

/// How an output may be written.
#[derive(Debug, Clone, Copy, Default)]
pub struct WriteOptions {
    /// Replace a read-only regular file (its mode kept), as `--force` asks.
    pub replace_read_only: bool,
}

/// How an output is written.
#[derive(Debug, PartialEq)]
enum Plan {
    /// A regular file, new or replaced, at this path (a link's target): atomically.
    Replace(PathBuf),
    /// A character device, a FIFO or a descriptor under `/proc`: opened and written through.
    Through(PathBuf),
}

/// Symbolic links followed before a path is given up on (Linux's own limit).
const MAX_LINKS: usize = 40;

/// How `path` is written under `options` (see the module docs), or why it is not.
fn plan(path: &Path, options: &WriteOptions) -> Result<Plan, WriteError> {
    let io = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut target = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        // What a descriptor is open on is the kernel's to follow, not a path to rename over.
        if target.starts_with("/proc") {
            return Ok(Plan::Through(path.to_path_buf()));
        }
        let meta = match std::fs::symlink_metadata(&target) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Plan::Replace(target)),
            Err(e) => return Err(io(e)),
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            let link = std::fs::read_link(&target).map_err(io)?;
            target = match target.parent() {
                Some(dir) if link.is_relative() => dir.join(link),
                _ => link,
            };
            continue;
        }
        if kind.is_file() {
            if !options.replace_read_only {
                read_only(&target, &meta)?;
            }
            return Ok(Plan::Replace(target));
        }
        if kind.is_dir() {
            // The rename fails, naming the path (a folder is never replaced).
            return Ok(Plan::Replace(target));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            let special = if kind.is_block_device() {
                Some("a block device")
            } else if kind.is_socket() {
                Some("a socket")
            } else {
                None
            };
            if let Some(kind) = special {
                return Err(WriteError::Special {
                    path: path.to_path_buf(),
                    kind,
                });
            }
        }
        return Ok(Plan::Through(target));
    }
    Err(io(std::io::Error::other(format!(
        "more than {MAX_LINKS} symbolic links"
    ))))
}

/// Refuses a regular file nobody may write (root too), or this user may not.
fn read_only(path: &Path, meta: &std::fs::Metadata) -> Result<(), WriteError> {
    #[cfg(unix)]
    let mode = {
        use std::os::unix::fs::PermissionsExt;
        meta.permissions().mode() & 0o7777
    };
    #[cfg(not(unix))]
    let mode = if meta.permissions().readonly() {
        0o444
    } else {
        0o644
    };
    let refused = |reason| WriteError::ReadOnly {
        path: path.to_path_buf(),
        mode,
        reason,
    };
    if mode & 0o222 == 0 {
        return Err(refused("it is read-only"));
    }
    // Opening for writing (without truncating) is the kernel's own test of this user's right.
    match OpenOptions::new().write(true).open(path) {
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => {
            Err(refused("this user may not write it"))
        }
        _ => Ok(()),
    }
}

/// Refuses, before anything is written, an output [`write_atomic_with`] would refuse.
pub fn check_output(path: &Path, options: &WriteOptions) -> Result<(), WriteError> {
    plan(path, options).map(|_| ())
}

/// Writes `bytes` to `path` atomically (see the module docs); the folder must exist; a
/// read-only file is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, bytes, &WriteOptions::default())
}

/// Writes `bytes` to `path` as the module docs say, under `options`.
pub fn write_atomic_with(
    path: &Path,
    bytes: &[u8],
    options: &WriteOptions,
) -> Result<(), WriteError> {
    match plan(path, options)? {
        Plan::Replace(target) => replace(&target, bytes),
        Plan::Through(target) => OpenOptions::new()
            .append(true)
            .open(&target)
            .and_then(|mut f| f.write_all(bytes).and_then(|()| f.flush()))
            .map_err(|source| WriteError::Io {
                path: path.to_path_buf(),
                source,
            }),
    }
}

/// Writes the regular file `path` by a temporary file renamed over it.
fn replace(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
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
            // A read-only one (0444) is refused: `a_read_only_file_is_refused_unless_asked`.
            for wanted in [0o640, 0o664, 0o600] {
                let p = d.path().join(format!("old-{wanted:o}.csv"));
                std::fs::write(&p, b"old").unwrap();
                std::fs::set_permissions(&p, std::fs::Permissions::from_mode(wanted)).unwrap();
                write_atomic(&p, b"new").unwrap();
                assert_eq!(std::fs::read(&p).unwrap(), b"new");
                assert_eq!(mode(&p), wanted, "{wanted:o}");
            }
        }
    }

    /// Outputs that are not regular files: written through or refused, never replaced.
    #[cfg(target_os = "linux")]
    mod specials {
        use super::super::{Plan, WriteError, WriteOptions, plan, write_atomic, write_atomic_with};
        use std::os::unix::fs::{FileTypeExt, OpenOptionsExt, PermissionsExt};
        use std::path::Path;
        use std::process::Command;

        fn mode(p: &Path) -> u32 {
            std::fs::metadata(p).unwrap().permissions().mode() & 0o7777
        }

        fn is_root() -> bool {
            std::fs::read_to_string("/proc/self/status")
                .ok()
                .and_then(|s| {
                    let line = s.lines().find(|l| l.starts_with("Uid:"))?.to_string();
                    line.split_whitespace().nth(2).map(|euid| euid == "0")
                })
                .unwrap_or(false)
        }

        /// `mknod path kind major minor`; false (and why, printed) where it cannot be made.
        fn mknod(path: &Path, kind: &str, major: &str, minor: &str) -> bool {
            let made = Command::new("mknod")
                .arg(path)
                .args([kind, major, minor])
                .status()
                .is_ok_and(|s| s.success());
            if !made {
                eprintln!("skipped: mknod {} {kind} needs CAP_MKNOD", path.display());
            }
            made
        }

        #[test]
        fn a_symbolic_link_is_followed_and_kept() {
            let d = tempfile::tempdir().unwrap();
            std::fs::create_dir(d.path().join("real")).unwrap();
            std::fs::write(d.path().join("real/r.json"), b"old").unwrap();
            let link = d.path().join("r.json");
            std::os::unix::fs::symlink("real/r.json", &link).unwrap();
            write_atomic(&link, b"new").unwrap();
            assert!(
                std::fs::symlink_metadata(&link)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
            assert_eq!(std::fs::read(d.path().join("real/r.json")).unwrap(), b"new");
            // A dangling link: its target is created.
            let dangling = d.path().join("d.json");
            std::os::unix::fs::symlink("real/new.json", &dangling).unwrap();
            write_atomic(&dangling, b"made").unwrap();
            assert!(
                std::fs::symlink_metadata(&dangling)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
            assert_eq!(
                std::fs::read(d.path().join("real/new.json")).unwrap(),
                b"made"
            );
        }

        #[test]
        fn a_descriptor_under_proc_is_appended_to_and_its_link_kept() {
            let d = tempfile::tempdir().unwrap();
            let file = d.path().join("open.txt");
            std::fs::write(&file, b"kept;").unwrap();
            let open = std::fs::File::open(&file).unwrap();
            let fd = std::os::fd::AsRawFd::as_raw_fd(&open);
            let link = d.path().join("stdout");
            std::os::unix::fs::symlink(format!("/proc/self/fd/{fd}"), &link).unwrap();
            assert_eq!(
                plan(&link, &WriteOptions::default()).unwrap(),
                Plan::Through(link.clone())
            );
            write_atomic(&link, b"added").unwrap();
            assert_eq!(std::fs::read(&file).unwrap(), b"kept;added");
            assert!(
                std::fs::symlink_metadata(&link)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
        }

        #[test]
        fn a_fifo_is_written_through_to_its_reader() {
            let d = tempfile::tempdir().unwrap();
            let fifo = d.path().join("pipe");
            let made = Command::new("mkfifo").arg(&fifo).status();
            if !made.is_ok_and(|s| s.success()) {
                eprintln!("skipped: mkfifo is not available");
                return;
            }
            // The read end is open first (O_NONBLOCK on Linux): the write does not wait, and
            // a FIFO replaced by a file leaves nothing to wait for.
            let mut reader = std::fs::OpenOptions::new()
                .read(true)
                .custom_flags(0o4000)
                .open(&fifo)
                .unwrap();
            write_atomic(&fifo, b"through").unwrap();
            let mut got = Vec::new();
            let _ = std::io::Read::read_to_end(&mut reader, &mut got);
            assert_eq!(got, b"through");
            assert!(
                std::fs::symlink_metadata(&fifo)
                    .unwrap()
                    .file_type()
                    .is_fifo()
            );
        }

        #[test]
        fn a_character_device_is_written_through_and_a_block_device_refused() {
            let d = tempfile::tempdir().unwrap();
            let null = d.path().join("null");
            if mknod(&null, "c", "1", "3") {
                write_atomic(&null, b"gone").unwrap();
                let kind = std::fs::symlink_metadata(&null).unwrap().file_type();
                assert!(kind.is_char_device());
            }
            let block = d.path().join("block");
            if mknod(&block, "b", "7", "250") {
                let e = write_atomic(&block, b"x").unwrap_err();
                assert!(matches!(e, WriteError::Special { .. }), "{e:?}");
                assert_eq!(
                    e.to_string(),
                    format!(
                        "cannot write {}: it is a block device; tau writes regular files, \
                         FIFOs and character devices",
                        block.display()
                    )
                );
                let kind = std::fs::symlink_metadata(&block).unwrap().file_type();
                assert!(kind.is_block_device());
            }
        }

        #[test]
        fn a_read_only_file_is_refused_unless_asked_and_then_keeps_its_mode() {
            let d = tempfile::tempdir().unwrap();
            let p = d.path().join("ro.csv");
            std::fs::write(&p, b"old").unwrap();
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o444)).unwrap();
            let e = write_atomic(&p, b"new").unwrap_err();
            assert_eq!(
                e.to_string(),
                format!(
                    "cannot write {}: it is read-only (mode 0444); nothing was written, make it \
                     writable or choose another output",
                    p.display()
                )
            );
            assert_eq!(std::fs::read(&p).unwrap(), b"old");
            let force = WriteOptions {
                replace_read_only: true,
            };
            write_atomic_with(&p, b"new", &force).unwrap();
            assert_eq!(std::fs::read(&p).unwrap(), b"new");
            assert_eq!(mode(&p), 0o444);
        }

        #[test]
        fn a_file_this_user_may_not_write_is_refused() {
            let d = tempfile::tempdir().unwrap();
            let p = d.path().join("theirs.csv");
            std::fs::write(&p, b"old").unwrap();
            // Others may write, the owner may not: the owner's bits decide for the owner.
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o466)).unwrap();
            if is_root() {
                eprintln!(
                    "skipped one assertion: running as root, who may write any file; a mode \
                     with a write bit is root's to replace"
                );
                write_atomic(&p, b"new").unwrap();
                return;
            }
            let e = write_atomic(&p, b"new").unwrap_err();
            assert!(
                matches!(e, WriteError::ReadOnly { mode: 0o466, .. }),
                "{e:?}"
            );
            assert_eq!(std::fs::read(&p).unwrap(), b"old");
        }
    }
}
