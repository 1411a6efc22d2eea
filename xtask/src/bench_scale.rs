//! `cargo xtask bench-scale`: how the `tau` commands grow with the number of rows.
//!
//! For each size N (default 1 000, 10 000 and 100 000 rows) the task writes N poses with
//! `tau path random --count N --seed 1`, measures them with `tau simulate --seed 3` (tracker
//! 10 um, encoder 1 um) on the perturbed machine of `tau demo --seed 7` (so the calibrations
//! have real errors to find), and times:
//!
//! - **read**: `tau_data::read_measurements` of the measurements file in this process (the
//!   library call every command that takes measurements makes), best of 3;
//! - **simulate**, **validate** (with the true geometry), **calibrate link6** and **calibrate
//!   full** (nominal geometry, `--output result.json`): one run each of the release `tau`
//!   binary as a child process, wall time, user + system CPU time and peak resident memory
//!   (`VmHWM`, from GNU time's `%M` when `/usr/bin/time` exists; otherwise not measured).
//!
//! The tables go to `target/bench-scale.md` and standard output; progress goes to standard
//! error. The inputs stay in `target/bench-scale/` for a second look. Timings are of one run on
//! whatever else the machine is doing: the load average before and after is in the output.

use anyhow::{Context, Result, bail};
use std::fmt::Write as _;
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const USAGE: &str = "usage: cargo xtask bench-scale [--sizes N,N,...] [--tau PATH] [--timeout-s S]

  --sizes N,...   rows per input (default 1000,10000,100000)
  --tau PATH      the tau binary to time (default target/release/tau; build it first with
                  `cargo build --release -p tau-cli`)
  --timeout-s S   wall-time limit of one command, seconds (default 1200); a command over it
                  is stopped and reported as `> S s`";

/// GNU time, which reports a child's peak resident memory.
const GNU_TIME: &str = "/usr/bin/time";

/// The targets of a 100 000-row job on a 2-core machine (docs/performance.md, "Scale").
const TARGET_ROWS: usize = 100_000;
const TARGET_READ_VALIDATE_S: f64 = 2.0;
const TARGET_LINK6_S: f64 = 10.0;
const TARGET_FULL_S: f64 = 60.0;
const TARGET_PEAK_MB: f64 = 500.0;

struct Args {
    sizes: Vec<usize>,
    tau: Option<PathBuf>,
    timeout: Duration,
}

fn parse(args: &[String]) -> Result<Args> {
    let mut out = Args {
        sizes: vec![1_000, 10_000, 100_000],
        tau: None,
        timeout: Duration::from_secs(1200),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .with_context(|| format!("{name} needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--sizes" => {
                let v = value("--sizes")?;
                out.sizes = v
                    .split(',')
                    .map(|s| match s.trim().parse::<usize>() {
                        Ok(n) if n >= 100 => Ok(n),
                        _ => bail!("--sizes {v:?}: each size is a count of at least 100"),
                    })
                    .collect::<Result<_>>()?;
            }
            "--tau" => out.tau = Some(PathBuf::from(value("--tau")?)),
            "--timeout-s" => {
                let v = value("--timeout-s")?;
                let s: u64 = v
                    .parse()
                    .ok()
                    .filter(|&s| s > 0)
                    .with_context(|| format!("--timeout-s {v:?}: not a positive count"))?;
                out.timeout = Duration::from_secs(s);
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?}\n{USAGE}"),
        }
    }
    Ok(out)
}

/// One timed run of a command.
#[derive(Clone, Copy, Debug)]
struct Timed {
    /// Wall time, seconds.
    wall_s: f64,
    /// User + system CPU time, seconds (GNU time only).
    cpu_s: Option<f64>,
    /// Peak resident memory, kilobytes (GNU time only).
    peak_kb: Option<u64>,
    /// Stopped at the time limit.
    timed_out: bool,
}

/// Runs `tau args` in `dir`, stdout to `name.out` and stderr to `name.err` there, timed, and
/// stopped (its whole process group) once it runs past `timeout`.
fn run(tau: &Path, args: &[&str], dir: &Path, name: &str, timeout: Duration) -> Result<Timed> {
    let gnu_time = Path::new(GNU_TIME).exists();
    let stats = dir.join(format!("{name}.time"));
    let mut cmd = if gnu_time {
        let mut c = Command::new(GNU_TIME);
        c.arg("-f")
            .arg("%e %U %S %M")
            .arg("-o")
            .arg(&stats)
            .arg(tau);
        c
    } else {
        Command::new(tau)
    };
    let out = std::fs::File::create(dir.join(format!("{name}.out")))?;
    let err_path = dir.join(format!("{name}.err"));
    let err = std::fs::File::create(&err_path)?;
    cmd.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        // Its own process group, so that a stop reaches tau under GNU time too.
        .process_group(0);
    let start = Instant::now();
    let mut child = cmd
        .spawn()
        .with_context(|| format!("starting {}", tau.display()))?;
    let group = child.id();
    let (done, wait) = mpsc::channel::<()>();
    let watchdog = std::thread::spawn(move || {
        if wait.recv_timeout(timeout).is_err() {
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{group}")])
                .status();
            return true;
        }
        false
    });
    let status = child.wait()?;
    let wall_s = start.elapsed().as_secs_f64();
    let _ = done.send(());
    let timed_out = watchdog.join().unwrap_or(false);
    if !timed_out && !status.success() {
        let text = std::fs::read_to_string(&err_path).unwrap_or_default();
        bail!("tau {} failed ({status}):\n{text}", args.join(" "));
    }
    let (mut cpu_s, mut peak_kb) = (None, None);
    if gnu_time && !timed_out {
        let text = std::fs::read_to_string(&stats)?;
        // The last line: a failed command's exit status line stands before it.
        let f: Vec<&str> = text
            .lines()
            .last()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        if let [_, user, sys, kb] = f[..] {
            cpu_s = Some(user.parse::<f64>()? + sys.parse::<f64>()?);
            peak_kb = Some(kb.parse()?);
        }
    }
    Ok(Timed {
        wall_s,
        cpu_s,
        peak_kb,
        timed_out,
    })
}

/// The figures of one size.
struct Size {
    rows: usize,
    read_s: f64,
    simulate: Timed,
    validate: Timed,
    link6: Timed,
    full: Timed,
    /// Size of link6's `result.json`, bytes.
    result_bytes: u64,
}

fn bench_size(tau: &Path, root: &Path, truth: &Path, rows: usize, t: Duration) -> Result<Size> {
    let dir = root.join(rows.to_string());
    std::fs::create_dir_all(&dir)?;
    let n = rows.to_string();
    let truth = truth.to_str().context("a UTF-8 path")?;
    let step = |what: &str| eprintln!("[bench-scale] {rows} rows: {what}");
    step("tau path random");
    run(
        tau,
        &[
            "path",
            "random",
            "--count",
            &n,
            "--seed",
            "1",
            "--output",
            "poses.csv",
        ],
        &dir,
        "path",
        t,
    )?;
    step("tau simulate");
    let simulate = run(
        tau,
        &[
            "simulate",
            "--geometry",
            truth,
            "--poses",
            "poses.csv",
            "--seed",
            "3",
            "--output",
            "measurements.csv",
        ],
        &dir,
        "simulate",
        t,
    )?;
    step("read (library)");
    let path = dir.join("measurements.csv");
    let mut read_s = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        let ms = tau_data::read_measurements(&path)?;
        read_s = read_s.min(start.elapsed().as_secs_f64());
        if ms.len() != rows {
            bail!("{}: {} rows, expected {rows}", path.display(), ms.len());
        }
    }
    step("tau validate");
    let validate = run(
        tau,
        &[
            "validate",
            "--geometry",
            truth,
            "--measurements",
            "measurements.csv",
        ],
        &dir,
        "validate",
        t,
    )?;
    step("tau calibrate --error-model link6");
    let link6 = run(
        tau,
        &[
            "calibrate",
            "--measurements",
            "measurements.csv",
            "--error-model",
            "link6",
            "--output",
            "result-link6.json",
            "--quiet",
        ],
        &dir,
        "calibrate-link6",
        t,
    )?;
    let result_bytes = std::fs::metadata(dir.join("result-link6.json"))?.len();
    step("tau calibrate --error-model full");
    let full = run(
        tau,
        &[
            "calibrate",
            "--measurements",
            "measurements.csv",
            "--error-model",
            "full",
            "--output",
            "result-full.json",
            "--quiet",
        ],
        &dir,
        "calibrate-full",
        t,
    )?;
    Ok(Size {
        rows,
        read_s,
        simulate,
        validate,
        link6,
        full,
        result_bytes,
    })
}

/// Seconds with three significant digits or so.
fn secs(s: f64) -> String {
    if s < 0.1 {
        format!("{s:.3} s")
    } else if s < 10.0 {
        format!("{s:.2} s")
    } else {
        format!("{s:.1} s")
    }
}

/// A count with thin groups of three digits, as the docs write them (`100 000`).
fn count(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

fn time_cell(t: &Timed, timeout: Duration) -> String {
    if t.timed_out {
        return format!("> {} s (stopped)", timeout.as_secs());
    }
    match t.cpu_s {
        Some(c) => format!("{} ({} cpu)", secs(t.wall_s), secs(c)),
        None => secs(t.wall_s),
    }
}

fn mb(t: &Timed) -> String {
    match t.peak_kb {
        Some(kb) => format!("{:.0} MB", kb as f64 / 1024.0),
        None => "-".into(),
    }
}

/// A file size in kB below 1 MB, else in MB (decimal units).
fn bytes(n: u64) -> String {
    if n < 1_000_000 {
        format!("{:.0} kB", n as f64 / 1e3)
    } else {
        format!("{:.1} MB", n as f64 / 1e6)
    }
}

fn us_per_row(s: f64, rows: usize, t: &Timed) -> String {
    if t.timed_out {
        return "-".into();
    }
    format!("{:.1}", s * 1e6 / rows as f64)
}

/// The first line of `/proc/loadavg` (1, 5 and 15-minute load averages).
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| {
            let f: Vec<&str> = s.split_whitespace().take(3).collect();
            (f.len() == 3).then(|| f.join(" / "))
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The CPU model and the number of CPUs this process may use.
fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cpus} CPUs")
}

fn render(sizes: &[Size], tau: &Path, root: &Path, timeout: Duration, load: [&str; 2]) -> String {
    let mut o = String::new();
    let gnu = Path::new(GNU_TIME).exists();
    let _ = writeln!(o, "# Scale: `cargo xtask bench-scale`\n");
    let _ = writeln!(
        o,
        "Machine: {}; load average (1 / 5 / 15 min) {} before, {} after. Binary: `{}`.",
        machine(),
        load[0],
        load[1],
        tau.strip_prefix(root).unwrap_or(tau).display()
    );
    let _ = writeln!(
        o,
        "Inputs: `tau path random --count N --seed 1` measured by `tau simulate --seed 3` \
         (tracker 10 um, encoder 1 um) on the perturbed machine of `tau demo --seed 7`. \
         Read: `tau_data::read_measurements` in the xtask process (release), best of 3. The \
         rest: one run of the binary each, wall time{}.\n",
        if gnu {
            " and, in brackets, user + system CPU time (both cores count); peak resident memory \
             from GNU time (`%M`)"
        } else {
            " (no /usr/bin/time here: no CPU time or memory)"
        }
    );
    let _ = writeln!(o, "## Time\n");
    let _ = writeln!(
        o,
        "| rows | read | simulate | validate | calibrate link6 | calibrate full |"
    );
    let _ = writeln!(o, "|---:|---:|---:|---:|---:|---:|");
    for s in sizes {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            count(s.rows),
            secs(s.read_s),
            time_cell(&s.simulate, timeout),
            time_cell(&s.validate, timeout),
            time_cell(&s.link6, timeout),
            time_cell(&s.full, timeout)
        );
    }
    let _ = writeln!(o, "\n## Wall time per row, microseconds\n");
    let _ = writeln!(
        o,
        "| rows | read | simulate | validate | calibrate link6 | calibrate full |"
    );
    let _ = writeln!(o, "|---:|---:|---:|---:|---:|---:|");
    let never = Timed {
        wall_s: 0.0,
        cpu_s: None,
        peak_kb: None,
        timed_out: false,
    };
    for s in sizes {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            count(s.rows),
            us_per_row(s.read_s, s.rows, &never),
            us_per_row(s.simulate.wall_s, s.rows, &s.simulate),
            us_per_row(s.validate.wall_s, s.rows, &s.validate),
            us_per_row(s.link6.wall_s, s.rows, &s.link6),
            us_per_row(s.full.wall_s, s.rows, &s.full)
        );
    }
    let _ = writeln!(
        o,
        "\n## Peak resident memory and result size\n\n\
         | rows | simulate | validate | calibrate link6 | calibrate full | link6 `result.json` |"
    );
    let _ = writeln!(o, "|---:|---:|---:|---:|---:|---:|");
    for s in sizes {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            count(s.rows),
            mb(&s.simulate),
            mb(&s.validate),
            mb(&s.link6),
            mb(&s.full),
            bytes(s.result_bytes)
        );
    }
    if let Some(s) = sizes.iter().find(|s| s.rows == TARGET_ROWS) {
        let verdict = |met: bool| if met { "met" } else { "**not met**" };
        let done = |t: &Timed| !t.timed_out;
        let peak = [&s.simulate, &s.validate, &s.link6, &s.full]
            .iter()
            .filter_map(|t| t.peak_kb)
            .max()
            .map(|kb| kb as f64 / 1024.0);
        let _ = writeln!(
            o,
            "\n## Targets at {} rows\n\n| target | measured | |\n|---|---:|---|",
            count(TARGET_ROWS)
        );
        let _ = writeln!(
            o,
            "| read + validate under {TARGET_READ_VALIDATE_S} s (`tau validate` reads the file) | {} | {} |",
            time_cell(&s.validate, timeout),
            verdict(done(&s.validate) && s.validate.wall_s < TARGET_READ_VALIDATE_S)
        );
        let _ = writeln!(
            o,
            "| `calibrate --error-model link6` under {TARGET_LINK6_S} s | {} | {} |",
            time_cell(&s.link6, timeout),
            verdict(done(&s.link6) && s.link6.wall_s < TARGET_LINK6_S)
        );
        let _ = writeln!(
            o,
            "| `calibrate --error-model full` under {TARGET_FULL_S} s | {} | {} |",
            time_cell(&s.full, timeout),
            verdict(done(&s.full) && s.full.wall_s < TARGET_FULL_S)
        );
        let _ = writeln!(
            o,
            "| peak memory under {TARGET_PEAK_MB} MB | {} | {} |",
            peak.map_or("-".into(), |p| format!("{p:.0} MB")),
            peak.map_or("not measured", |p| verdict(p < TARGET_PEAK_MB))
        );
    }
    o
}

/// Runs the task with the arguments after `bench-scale`, from the workspace `root`.
pub fn main(argv: &[String], root: &Path) -> Result<()> {
    let args = parse(argv)?;
    let tau = args
        .tau
        .clone()
        .unwrap_or_else(|| root.join("target").join("release").join("tau"));
    if !tau.is_file() {
        bail!(
            "{}: no tau binary; build it with `cargo build --release -p tau-cli` or pass --tau",
            tau.display()
        );
    }
    let tau = std::fs::canonicalize(&tau)?;
    let root = &std::fs::canonicalize(root)?;
    let work = root.join("target").join("bench-scale");
    if work.exists() {
        std::fs::remove_dir_all(&work).with_context(|| format!("clearing {}", work.display()))?;
    }
    std::fs::create_dir_all(&work)?;
    let before = load_average();
    eprintln!("[bench-scale] the true machine: tau demo --seed 7");
    run(
        &tau,
        &["demo", "--out", "machine", "--seed", "7", "--quiet"],
        &work,
        "demo",
        args.timeout,
    )?;
    let truth = work.join("machine").join("true-geometry.json");
    let mut sizes = Vec::new();
    for &rows in &args.sizes {
        sizes.push(bench_size(&tau, &work, &truth, rows, args.timeout)?);
    }
    let after = load_average();
    let table = render(&sizes, &tau, root, args.timeout, [&before, &after]);
    let out = root.join("target").join("bench-scale.md");
    crate::write_atomic(&out, table.as_bytes())?;
    print!("{table}");
    eprintln!("[bench-scale] wrote {}", out.display());
    Ok(())
}
