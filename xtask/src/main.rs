//! Developer tasks for tau.
//!
//! `cargo xtask reproduce-tables [--seeds N] [--threads N]` reproduces the thesis's path
//! tables (Eq. 5.1-5.5), Tables 6.1-6.3 and Figures 6.1-6.9, adds seeded statistics and the
//! other solvers, and writes `target/reproduction/tables.json`, the SVG figures there and
//! `docs/reproduction.md` (with copies of the figures in `docs/reproduction/`).
//!
//! `cargo xtask bench-scale` times the `tau` commands on 1k / 10k / 100k-row inputs
//! (`xtask/src/bench_scale.rs`).

mod bench_scale;
mod figures;
mod markdown;
mod reproduce;
mod stats;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::time::Instant;

const USAGE: &str = "usage: cargo xtask reproduce-tables [--seeds N] [--threads N]

  --seeds N     seeded runs per simulation and solver (default 100)
  --threads N   rayon threads (default: all cores); the results do not depend on it";

/// The workspace root: the parent of this crate's manifest directory (not the target dir).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Writes `bytes` to `path` atomically ([`tau_data::write_atomic`]), creating its folder first.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().context("output path has a directory")?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    Ok(tau_data::write_atomic(path, bytes)?)
}

struct Args {
    seeds: usize,
    threads: Option<usize>,
}

fn parse(args: &[String]) -> Result<Args> {
    let mut out = Args {
        seeds: 100,
        threads: None,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| -> Result<usize> {
            let v = it
                .next()
                .with_context(|| format!("{name} needs a value\n{USAGE}"))?;
            let n: usize = v
                .parse()
                .with_context(|| format!("{name} {v:?}: not a count\n{USAGE}"))?;
            if n == 0 {
                bail!("{name} must be at least 1");
            }
            Ok(n)
        };
        match a.as_str() {
            "--seeds" => out.seeds = value("--seeds")?,
            "--threads" => out.threads = Some(value("--threads")?),
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?}\n{USAGE}"),
        }
    }
    Ok(out)
}

fn reproduce_tables(args: &Args) -> Result<()> {
    let start = Instant::now();
    let root = workspace_root();
    let out_dir = root.join("target").join("reproduction");
    let (report, figs) = reproduce::run(args.seeds);
    let json = serde_json::to_string_pretty(&report).context("serialising the report")?;
    write_atomic(&out_dir.join("tables.json"), json.as_bytes())?;
    for fig in &figs {
        let svg = figures::svg(fig).map_err(|e| anyhow::anyhow!("figure {}: {e}", fig.id))?;
        let name = format!("fig-6-{}.svg", fig.id);
        write_atomic(&out_dir.join(&name), svg.as_bytes())?;
        write_atomic(
            &root.join("docs").join("reproduction").join(&name),
            svg.as_bytes(),
        )?;
    }
    let doc = root.join("docs").join("reproduction.md");
    write_atomic(&doc, markdown::render(&report).as_bytes())?;
    eprintln!(
        "[xtask] wrote {}, {} and {} figures in {:.1} s",
        out_dir.join("tables.json").display(),
        doc.display(),
        figs.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() -> Result<()> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    match argv.first().map(String::as_str) {
        Some("reproduce-tables") => {
            let args = parse(&argv[1..])?;
            let run = || reproduce_tables(&args);
            match args.threads {
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .context("building the thread pool")?
                    .install(run),
                None => run(),
            }
        }
        Some("bench-scale") => bench_scale::main(&argv[1..], &workspace_root()),
        _ => {
            eprintln!("{USAGE}");
            std::process::exit(2);
        }
    }
}
