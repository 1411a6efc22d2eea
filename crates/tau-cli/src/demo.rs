//! `tau demo`: the whole job on built-in defaults. A perturbed machine is measured with
//! realistic noise, calibrated with `link6` and `full`, validated on a separate pose set, and
//! reported.

use crate::calibration::{ResultFile, Run, noise_from_um, run_calibration, summary_text};
use crate::cli::{DemoArgs, Format};
use crate::output::write_atomic;
use crate::report::write_report;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use tau_error::plan::{self, Region};
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, ResidualKind, simulate, write_measurements,
    write_poses,
};
use tau_kin::links::LinkGeometry;
use tau_kin::{Config, Machine};
use tau_opt::splitmix64;

/// A seeded stream of uniform numbers in [0, 1) (SplitMix64).
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (splitmix64(self.0) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-h, h].
    fn symmetric(&mut self, h: f64) -> f64 {
        (2.0 * self.next() - 1.0) * h
    }
}

/// Poses whose kinematic condition number exceeds this are not measured.
const MAX_CONDITION: f64 = 50.0;
/// Random candidates the calibration poses are chosen from.
const CANDIDATES: usize = 400;

/// The nominal geometry with seeded errors: lengths +-2 mm, joints +-1 mm, encoder offsets
/// +-0.5 mm.
pub fn perturbed_machine(seed: u64) -> LinkGeometry {
    let mut u = Uniform(seed);
    let mut g = LinkGeometry::nominal();
    g.name = format!("demo machine (nominal with seeded errors, seed {seed})");
    for l in g.links.iter_mut() {
        l.length += u.symmetric(0.002);
        for k in 0..3 {
            l.base[k] += u.symmetric(0.001);
            l.platform[k] += u.symmetric(0.001);
        }
    }
    for t in g.tracks.iter_mut() {
        t.encoder_offset += u.symmetric(0.0005);
    }
    g
}

fn progress(quiet: bool, steps: u64) -> ProgressBar {
    let bar = ProgressBar::new(steps);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    } else if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
        bar.set_style(style);
    }
    bar
}

fn write_text(dir: &Path, name: &str, text: &str) -> anyhow::Result<()> {
    write_atomic(&dir.join(name), text.as_bytes())
}

fn result_file(run: &Run, inputs: &[(String, String)]) -> ResultFile {
    let mut inputs = inputs.to_vec();
    inputs.push(("error model".into(), run.model.name().to_string()));
    ResultFile::from_run(run, inputs)
}

/// `tau demo`.
pub fn demo_cmd(a: &DemoArgs) -> anyhow::Result<ExitCode> {
    let dir = &a.out;
    if dir.join("report").join("report.html").exists() && !a.force {
        anyhow::bail!(
            "{} holds a demo already; add --force to overwrite it",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create folder {}", dir.display()))?;
    let bar = progress(a.quiet, 6);
    let nominal = Machine::links_nominal();
    let truth_geometry = perturbed_machine(a.seed);
    let truth = Machine::Links(tau_kin::links::LinkModel::new(truth_geometry.clone())?);

    bar.set_message("planning poses");
    // Calibration poses: the D-optimal choice for the full model among random candidates;
    // validation poses: random, from another stream.
    let region = Region::links_default();
    let full = ErrorModel::new(ErrorModelKind::Full, &nominal)?;
    let candidates = CANDIDATES.max(a.poses);
    let selection = plan::plan(
        &full,
        &region,
        candidates,
        a.poses,
        Config::THESIS_DEFAULT,
        MAX_CONDITION,
        splitmix64(a.seed ^ 1),
        ResidualKind::Joint,
    )?;
    let poses = selection.pose_specs();
    let vposes = plan::random(
        &nominal,
        &region,
        a.validation_poses,
        Config::THESIS_DEFAULT,
        MAX_CONDITION,
        splitmix64(a.seed ^ 2),
    )?;
    bar.inc(1);

    bar.set_message("measuring");
    let noise = noise_from_um(a.tracker_sigma_um, a.encoder_sigma_um, 0.0);
    let ms = simulate(&truth, &poses, &noise, splitmix64(a.seed ^ 3))?;
    let vs = simulate(&truth, &vposes, &noise, splitmix64(a.seed ^ 4))?;
    write_text(
        dir,
        "true-geometry.json",
        &(truth_geometry.to_json_string() + "\n"),
    )?;
    write_text(dir, "poses.csv", &write_poses(&poses))?;
    write_text(dir, "measurements.csv", &write_measurements(&ms))?;
    write_text(dir, "validation.csv", &write_measurements(&vs))?;
    bar.inc(1);

    let inputs: Vec<(String, String)> = vec![
        ("command".into(), format!("tau demo --seed {} --out {}", a.seed, dir.display())),
        ("seed".into(), a.seed.to_string()),
        ("true machine".into(), "true-geometry.json (nominal with seeded errors: lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm)".into()),
        ("measurements".into(), format!("measurements.csv ({} poses chosen for the full model's O1 from {candidates} random candidates)", ms.len())),
        ("validation".into(), format!("validation.csv ({} poses)", vs.len())),
        ("noise".into(), format!("tracker sigma {} um per axis, encoder sigma {} um", a.tracker_sigma_um, a.encoder_sigma_um)),
        ("tau version".into(), env!("CARGO_PKG_VERSION").to_string()),
    ];
    let opts = IdentifyOptions::default();
    let mut runs = Vec::new();
    for kind in [ErrorModelKind::Link6, ErrorModelKind::Full] {
        bar.set_message(format!("calibrating {}", kind.as_str()));
        let run = run_calibration(&nominal, kind, &ms, Some(&vs), &opts)?;
        let file = result_file(&run, &inputs);
        write_text(
            dir,
            &format!("result-{}.json", kind.as_str()),
            &(serde_json::to_string_pretty(&file)? + "\n"),
        )?;
        write_text(
            dir,
            &format!("calibrated-{}.json", kind.as_str()),
            &(run.calibrated.to_json_string() + "\n"),
        )?;
        runs.push((run, file));
        bar.inc(1);
    }
    bar.set_message("writing the report");
    let (full_run, full_file) = &runs[1];
    let page = write_report(&dir.join("report"), full_file, true)?;
    bar.inc(1);
    bar.finish_and_clear();

    let (link6_run, _) = &runs[0];
    let (before, link6_after) = link6_run.validation.as_ref().expect("demo validates");
    let full_after = &full_run.validation.as_ref().expect("demo validates").1;
    let mut out = String::new();
    out += &format!(
        "tau demo (seed {}): a nominal Gantry-Tau with seeded geometry errors, {} planned calibration and {} random validation poses,\n\
         tracker noise {} um, encoder noise {} um\n\n",
        a.seed,
        ms.len(),
        vs.len(),
        a.tracker_sigma_um,
        a.encoder_sigma_um
    );
    out += &format!(
        "validation TCP error RMS: nominal {:.1} um -> link6 {:.1} um -> full {:.1} um (max {:.1} -> {:.1} -> {:.1} um)\n\n",
        before.rms_um,
        link6_after.rms_um,
        full_after.rms_um,
        before.max_um,
        link6_after.max_um,
        full_after.max_um
    );
    out += &summary_text(full_run);
    out += &format!("\nreport: {}\nfiles:  {}\n", page.display(), dir.display());
    if a.format == Format::Json {
        let v = serde_json::json!({
            "seed": a.seed,
            "calibration_poses": ms.len(),
            "validation_poses": vs.len(),
            "validation_rms_um": {
                "nominal": before.rms_um,
                "link6": link6_after.rms_um,
                "full": full_after.rms_um,
            },
            "validation_max_um": {
                "nominal": before.max_um,
                "link6": link6_after.max_um,
                "full": full_after.max_um,
            },
            "report": page.display().to_string(),
        });
        out = serde_json::to_string_pretty(&v)? + "\n";
    }
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}
