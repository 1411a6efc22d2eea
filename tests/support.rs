//! Helpers for the end-to-end tests of the `tau` binary.
//!
//! The binary is the one cargo built for this test run: `cargo test --workspace` builds it
//! (the `tau-cli` package has integration tests, so its binary is built before any test runs),
//! and it is found next to the test executable's folder.

pub mod reference;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

/// The result of one run of `tau`.
#[derive(Debug)]
pub struct Run {
    /// Exit code (-1 if killed by a signal).
    pub code: i32,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// Path of the `tau` binary of this build.
pub fn tau_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test> -> target/<profile>/tau
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("test executable in target/<profile>/deps");
        let bin = profile_dir.join(format!("tau{}", std::env::consts::EXE_SUFFIX));
        if !bin.exists() {
            // Run on its own (`cargo test -p tau-tests`): build the binary first.
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let mut cmd = Command::new(cargo);
            cmd.args(["build", "-p", "tau-cli", "--bin", "tau"]);
            if profile_dir.ends_with("release") {
                cmd.arg("--release");
            }
            let status = cmd.status().expect("cargo build of tau");
            assert!(status.success(), "cargo build -p tau-cli failed");
        }
        bin
    })
}

/// Runs `tau` with `args` in folder `dir`, with no standard input.
pub fn tau(dir: &Path, args: &[&str]) -> Run {
    tau_env(dir, args, &[])
}

/// The date every report of the tests is drawn on (`SOURCE_DATE_EPOCH`, 2026-12-25 00:00
/// UTC), so that two pages drawn apart are alike whatever the clock says in between.
pub const REPORT_DATE_EPOCH: &str = "1798156800";

/// Runs `tau` with `args` in folder `dir` and extra environment variables (after
/// `SOURCE_DATE_EPOCH` = [`REPORT_DATE_EPOCH`], which they may override).
pub fn tau_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let out = Command::new(tau_bin())
        .args(args)
        .env("SOURCE_DATE_EPOCH", REPORT_DATE_EPOCH)
        .envs(env.iter().copied())
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run tau");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `tau measurements merge` of a tracker export and a controller log, both in millimetres,
/// into `out` (metres), in folder `dir`.
pub fn merge_mm(dir: &Path, tracker: &str, encoders: &str, out: &str) -> Run {
    tau(
        dir,
        &[
            "measurements",
            "merge",
            "--tracker",
            tracker,
            "--encoders",
            encoders,
            "--tracker-units",
            "mm",
            "--encoder-units",
            "mm",
            "--output",
            out,
        ],
    )
}

/// The rows of a measurements file as `tau simulate` writes it (`x,y,z,q1,q2,q3,c1,c2,c3`,
/// metres; the header is checked).
pub fn simulated_rows(text: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,z,q1,q2,q3,c1,c2,c3"));
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// A controller log in millimetres (`id,q1,q2,q3,c1,c2,c3`) of the simulated `rows`, in the
/// order `order`, row `k` named `{stem}{k}`.
pub fn controller_log_mm(
    rows: &[Vec<f64>],
    order: impl IntoIterator<Item = usize>,
    stem: &str,
) -> String {
    let mut log = String::from("id,q1,q2,q3,c1,c2,c3\n");
    for k in order {
        let v = &rows[k];
        log += &format!(
            "{stem}{k},{},{},{},{},{},{}\n",
            v[3] * 1e3,
            v[4] * 1e3,
            v[5] * 1e3,
            v[6],
            v[7],
            v[8]
        );
    }
    log
}

/// Seeded random poses and their simulated measurements in folder `dir`: `tau path random
/// --count <count> --seed <path_seed> --output <poses>`, then `tau simulate --poses <poses>
/// --seed <sim_seed> <simulate...> --output <out>`. Both must succeed.
pub fn random_measurements(
    dir: &Path,
    (count, path_seed, poses): (&str, &str, &str),
    (sim_seed, simulate): (&str, &[&str]),
    out: &str,
) {
    let r = tau(
        dir,
        &[
            "path", "random", "--count", count, "--seed", path_seed, "--output", poses,
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let mut args = vec!["simulate", "--poses", poses, "--seed", sim_seed];
    args.extend(simulate);
    args.extend(["--output", out]);
    let r = tau(dir, &args);
    assert_eq!(r.code, 0, "{r:?}");
}

/// Runs `tau` with `args` in folder `dir`, with `input` on a pipe as its standard input.
pub fn tau_piped(dir: &Path, args: &[&str], input: &[u8]) -> Run {
    use std::io::Write;
    let mut child = Command::new(tau_bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run tau");
    let mut stdin = child.stdin.take().expect("piped stdin");
    // tau may stop reading early (a refused flag): a broken pipe is not the test's failure.
    let _ = stdin.write_all(input);
    drop(stdin);
    let out = child.wait_with_output().expect("wait for tau");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `tau` with `args` in folder `dir`, with the file `input` as its standard input
/// (as the shell's `< input` does).
pub fn tau_from_file(dir: &Path, args: &[&str], input: &Path) -> Run {
    let out = Command::new(tau_bin())
        .args(args)
        .current_dir(dir)
        .stdin(std::fs::File::open(input).expect("open standard input"))
        .output()
        .expect("run tau");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `tau` with `args` in folder `dir` under the given umask (set in a shell for the
/// child only: the test process's umask stays as it is).
pub fn tau_umask(dir: &Path, umask: &str, args: &[&str]) -> Run {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("umask {umask} && exec \"$0\" \"$@\""))
        .arg(tau_bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run tau in sh");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The repository's thesis geometry file, `data/thesis-geometry.json`.
pub fn thesis_geometry_json() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/thesis-geometry.json"
    ))
    .expect("data/thesis-geometry.json")
}

/// A fresh temporary folder, removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temporary folder")
}

/// Writes `text` to `dir/name` and returns the name.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    std::fs::write(dir.join(name), text).expect("write test input");
    name.to_string()
}

/// The files in `dir`, sorted.
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Parses a CSV text into rows of fields (header included).
pub fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(|s| s.to_string()).collect())
        .collect()
}
