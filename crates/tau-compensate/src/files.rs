//! Programs and tables read from and written to files. Every output is written atomically (a
//! temporary file in the output's folder, renamed over the output once it is whole), so an
//! error leaves no file and no half-written one; a new output gets the permissions an ordinary
//! write gives it, a replaced one keeps its own. No function replaces its input.

use crate::csv_program::{CsvOptions, rewrite_csv};
use crate::error::ProgramError;
use crate::gcode::{GcodeOptions, rewrite_gcode};
use crate::program::{Compensate, LengthUnit, Summary};
use crate::table::{Table, TableError};
use std::fs::{File, OpenOptions};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an atomic write failed.
enum Failure {
    /// The output's folder does not exist.
    NoFolder(PathBuf),
    /// Creating, writing or renaming the temporary file failed.
    Io(std::io::Error),
}

/// Tells the temporary files of one process apart.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Where an output goes: a regular file (new, or replaced) at this path, a symbolic link's
/// target; or `None` for a file written through, never replaced: a character device
/// (`/dev/null`), a FIFO, a descriptor under `/proc` (`/dev/stdout`). tau-data's
/// `write_atomic` follows the same rules (and refuses what the CLI refuses before this runs:
/// read-only files, block devices, sockets).
fn regular_target(path: &Path) -> std::io::Result<Option<PathBuf>> {
    let mut target = path.to_path_buf();
    // Linux's own limit of links followed.
    for _ in 0..40 {
        if target.starts_with("/proc") {
            return Ok(None);
        }
        let meta = match std::fs::symlink_metadata(&target) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Some(target)),
            Err(e) => return Err(e),
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            let link = std::fs::read_link(&target)?;
            target = match target.parent() {
                Some(dir) if link.is_relative() => dir.join(link),
                _ => link,
            };
            continue;
        }
        return Ok((kind.is_file() || kind.is_dir()).then_some(target));
    }
    Err(std::io::Error::other("more than 40 symbolic links"))
}

/// Runs `write` on a new temporary file in the folder of `path` (or of the file a symbolic
/// link names) and renames it over that file when `write` succeeds; removes it otherwise. A
/// character device, a FIFO or a descriptor is opened and written through instead.
fn write_atomic<T, E>(
    path: &Path,
    write: impl FnOnce(&File) -> Result<T, E>,
    fail: impl Fn(Failure) -> E,
) -> Result<T, E> {
    let target = match regular_target(path) {
        Ok(Some(target)) => target,
        Ok(None) => {
            let file = OpenOptions::new()
                .append(true)
                .open(path)
                .map_err(|e| fail(Failure::Io(e)))?;
            return write(&file);
        }
        Err(e) => return Err(fail(Failure::Io(e))),
    };
    let path = target.as_path();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(fail(Failure::NoFolder(dir.to_path_buf())));
    }
    let (tmp, file) = loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".tau-{}-{n}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => break (tmp, file),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(fail(Failure::Io(e))),
        }
    };
    let result = write(&file).and_then(|value| {
        // A replaced file keeps its mode; a new one keeps the umask's.
        if let Some(old) = std::fs::metadata(path).ok().filter(|m| m.is_file()) {
            file.set_permissions(old.permissions())
                .map_err(|e| fail(Failure::Io(e)))?;
        }
        Ok(value)
    });
    drop(file);
    match result {
        Ok(value) => match std::fs::rename(&tmp, path) {
            Ok(()) => Ok(value),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(fail(Failure::Io(e)))
            }
        },
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Whether `a` and `b` name one file: the same (device, inode) where both exist, or the same
/// path once made absolute with symbolic links resolved.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b))
            && (ma.dev(), ma.ino()) == (mb.dev(), mb.ino())
        {
            return true;
        }
    }
    matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y)
}

/// `p` absolute with symbolic links resolved; for a file that does not exist yet, its folder
/// resolved and its name.
fn resolved(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(name))
}

/// Opens a program's input, refusing an output that is the input.
fn open_program(input: &Path, output: &Path) -> Result<BufReader<File>, ProgramError> {
    if same_file(input, output) {
        return Err(ProgramError::SameFile {
            input: input.to_path_buf(),
            output: output.to_path_buf(),
        });
    }
    File::open(input)
        .map(BufReader::new)
        .map_err(|source| ProgramError::Read {
            name: input.display().to_string(),
            source,
        })
}

/// The error of a failed atomic write of a program to `output`.
fn program_failure(output: &Path) -> impl Fn(Failure) -> ProgramError + '_ {
    move |f| match f {
        Failure::NoFolder(folder) => ProgramError::NoFolder {
            path: output.to_path_buf(),
            folder,
        },
        Failure::Io(source) => ProgramError::Write {
            name: output.display().to_string(),
            source,
        },
    }
}

/// A write error of the stream rewriter named by the output file.
fn named(output: &Path) -> impl Fn(ProgramError) -> ProgramError + '_ {
    move |e| match e {
        ProgramError::Write { source, .. } => ProgramError::Write {
            name: output.display().to_string(),
            source,
        },
        e => e,
    }
}

/// [`rewrite_gcode`] from file `input` to file `output`, written atomically: on any error,
/// `output` is left as it was. Messages name `input` (`options.name` is not used).
pub fn rewrite_gcode_file<C: Compensate>(
    input: &Path,
    output: &Path,
    options: &GcodeOptions,
    compensate: C,
) -> Result<Summary, ProgramError> {
    let reader = open_program(input, output)?;
    let options = GcodeOptions {
        name: input.display().to_string(),
        ..options.clone()
    };
    write_atomic(
        output,
        |w| rewrite_gcode(reader, w, &options, compensate).map_err(named(output)),
        program_failure(output),
    )
}

/// [`rewrite_csv`] from file `input` to file `output`, written atomically: on any error,
/// `output` is left as it was. Messages name `input` (`options.name` is not used).
pub fn rewrite_csv_file<C: Compensate>(
    input: &Path,
    output: &Path,
    options: &CsvOptions,
    compensate: C,
) -> Result<Summary, ProgramError> {
    let reader = open_program(input, output)?;
    let options = CsvOptions {
        name: input.display().to_string(),
        ..options.clone()
    };
    write_atomic(
        output,
        |w| rewrite_csv(reader, w, &options, compensate).map_err(named(output)),
        program_failure(output),
    )
}

/// The error of a failed atomic write of a table to `path`.
fn table_failure(path: &Path) -> impl Fn(Failure) -> TableError + '_ {
    move |f| match f {
        Failure::NoFolder(folder) => TableError::NoFolder {
            path: path.to_path_buf(),
            folder,
        },
        Failure::Io(source) => TableError::Write {
            name: path.display().to_string(),
            source,
        },
    }
}

impl Table {
    /// [`Table::write_csv`] to file `path`, atomically.
    pub fn write_csv_file(&self, path: &Path, unit: LengthUnit) -> Result<(), TableError> {
        write_atomic(
            path,
            |w| {
                self.write_csv(w, unit)
                    .map_err(|e| table_failure(path)(Failure::Io(e)))
            },
            table_failure(path),
        )
    }

    /// [`Table::write_json`] to file `path`, atomically.
    pub fn write_json_file(&self, path: &Path, unit: LengthUnit) -> Result<(), TableError> {
        write_atomic(
            path,
            |w| {
                self.write_json(w, unit)
                    .map_err(|e| table_failure(path)(Failure::Io(e)))
            },
            table_failure(path),
        )
    }

    /// [`Table::read_csv`] from file `path`.
    pub fn read_csv_file(path: &Path) -> Result<Table, TableError> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|source| TableError::Read {
            name: name.clone(),
            source,
        })?;
        Table::read_csv(BufReader::new(file), &name)
    }

    /// [`Table::read_json`] from file `path`.
    pub fn read_json_file(path: &Path) -> Result<Table, TableError> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|source| TableError::Read {
            name: name.clone(),
            source,
        })?;
        Table::read_json(BufReader::new(file), &name)
    }
}
