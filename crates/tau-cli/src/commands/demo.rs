//! `tau demo`: the whole job on built-in defaults. A perturbed machine is measured with
//! realistic noise, each measurement set written as a tracker session writes it (a tracker
//! export and a controller log, millimetres, two files) and merged by id with the library
//! function behind `tau measurements merge`, in the frame of a tracker standing beside the
//! machine; the merged files are calibrated with `link6` and `full` (the tracker's frame
//! estimated with the geometry), validated on the separate set, and reported; the full
//! model's calibration is deployed as a compensated sample program and a volumetric table.

use crate::flags::SummaryFormat;
use crate::output::report::{existing, list_files, write_report};
use crate::output::summary::summary_text;
use crate::output::{by_fault, pipeline_failure};
use crate::output::{demo_files, demo_report_dir};
use crate::values::{DemoJob, checksums};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use tau_compensate::LengthUnit as CompensateUnit;
use tau_compensate::{
    GcodeOptions, Grid, InterpolationError, Output, Probes, Table, TableError, Target,
    rewrite_gcode_file,
};
use tau_data::sha256_hex;
use tau_data::{
    Dialect, Frame, FrameFile, LengthUnit, Measurement, MergeOptions, SessionFile, UnitFlag,
    WriteOptions, merge_files, read_measurements, write_atomic_with, write_controller_log,
    write_measurements, write_poses, write_tracker_export,
};
use tau_error::Region;
use tau_error::simulate;
use tau_error::workspace;
use tau_error::{ErrorModel, ErrorModelKind, IdentifyOptions, ResidualKind};
use tau_error::{Perturbation, perturbed_machine};
use tau_kin::Machine;
use tau_kin::links::LinkModel;
use tau_kin::{Config, Vec3};
use tau_opt::{Stream, splitmix64};
use tau_pipeline::accuracy;
use tau_pipeline::fault::{compensate_fault, map_fault, table_fault};
use tau_pipeline::{FrameMode, FramedModel, ResultFile, calibrate};
use tau_pipeline::{MachineMap, default_nominal, default_table_box};
use tau_plan as plan;

/// Poses whose kinematic condition number exceeds this are not measured.
const MAX_CONDITION: f64 = 50.0;
/// Random candidates the calibration poses are chosen from.
const CANDIDATES: usize = 400;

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
    debug_assert!(
        demo_files(dir).contains(&dir.join(name)),
        "{name} is not in demo_files"
    );
    // The folder was checked before anything was written: without --force it holds none of
    // the demo's files, so a read-only one here is one --force asked to replace.
    let options = WriteOptions {
        replace_read_only: true,
    };
    Ok(write_atomic_with(
        &dir.join(name),
        text.as_bytes(),
        &options,
    )?)
}

/// The unit the demo's tracker and controller write, as a shop floor's usually do.
const SESSION_UNIT: LengthUnit = LengthUnit::Millimetre;

/// A measurement set as a session produces it: `{stem}tracker-export.csv` (id,x,y,z of the
/// reflector) and `{stem}controller-log.csv` (id,q1,q2,q3,c1,c2,c3), both millimetres, merged
/// by id into `merged` (metres, with the ids) as `tau measurements merge --tracker-units mm
/// --encoder-units mm` does; the measurements are read back from `merged`, as calibration
/// reads them.
fn session(
    dir: &Path,
    stem: &str,
    merged: &str,
    ms: &[Measurement],
    machine: &Machine,
) -> anyhow::Result<Vec<Measurement>> {
    let tracker = format!("{stem}tracker-export.csv");
    let log = format!("{stem}controller-log.csv");
    write_text(dir, &tracker, &write_tracker_export(ms, SESSION_UNIT))?;
    write_text(dir, &log, &write_controller_log(ms, SESSION_UNIT))?;
    let (tracker, log) = (dir.join(tracker), dir.join(log));
    // tau's own files: read strictly, as tau writes them.
    let strict = Dialect {
        strict: true,
        ..Dialect::default()
    };
    let joined = merge_files(
        machine,
        SessionFile {
            path: &tracker,
            unit: UnitFlag::new(Some(SESSION_UNIT), "--tracker-units"),
            dialect: &strict,
        },
        SessionFile {
            path: &log,
            unit: UnitFlag::new(Some(SESSION_UNIT), "--encoder-units"),
            dialect: &strict,
        },
        &MergeOptions::default(),
    )?
    .measurements;
    write_text(dir, merged, &write_measurements(&joined))?;
    Ok(read_measurements(&dir.join(merged))?)
}

/// The demo's tracker set-up (machine <- tracker): heading 90 degrees plus a seeded few,
/// tilt under half a degree, 3 m beside the machine and 1 m lower.
fn tracker_frame(seed: u64) -> Frame {
    let mut s = Stream::splitmix(splitmix64(seed ^ 5));
    let deg = std::f64::consts::PI / 180.0;
    Frame::from_rpy(
        s.symmetric(0.5 * deg),
        s.symmetric(0.5 * deg),
        (90.0 + s.symmetric(5.0)) * deg,
        Vec3::new(1.4 + s.symmetric(0.2), 3.0 + s.symmetric(0.2), 1.0),
    )
}

/// The demo's sample program, written for the nominal machine: G-code in millimetres, a
/// 200 mm square at z = 1100 mm (TCP positions; the demo's geometry has no tool).
const SAMPLE_PROGRAM: &str = "%
(tau demo: a sample program for the nominal machine, a 200 mm square at z = 1100 mm)
N10 G21 G90 G17 G94
N20 G0 X1300.000 Y50.000 Z1150.000
N30 G1 Z1100.000 F500
N40 X1500.000 F1000
N50 Y250.000
N60 X1300.000
N70 Y50.000
N80 G0 Z1150.000
N90 M30
%
";

/// The spacing of the demo's volumetric table, metres.
const TABLE_SPACING_M: f64 = 0.025;

/// What [`deploy`] wrote: the sample program's targets, the table and its measured error.
struct Deployed {
    targets: u64,
    table: Table,
    error: InterpolationError,
}

/// The deployable artefacts of a calibration: `sample.nc` and its compensated version
/// `sample-compensated.nc` (the command `FK_nominal(IK_calibrated(t))` of every target, as
/// `tau compensate` writes it), and `table-full.csv`, a volumetric table at 25 mm spacing over
/// the planning box in millimetres, with its interpolation error measured.
fn deploy(dir: &Path, calibrated: &Machine, geometry_json: &str) -> anyhow::Result<Deployed> {
    let nominal = default_nominal(calibrated).map_err(|e| by_fault(map_fault(&e), e))?;
    let map =
        MachineMap::new(calibrated.clone(), nominal).map_err(|e| by_fault(map_fault(&e), e))?;
    write_text(dir, "sample.nc", SAMPLE_PROGRAM)?;
    let options = GcodeOptions {
        min_decimals: 3,
        ..GcodeOptions::default()
    };
    let summary = rewrite_gcode_file(
        &dir.join("sample.nc"),
        &dir.join("sample-compensated.nc"),
        &options,
        |t: &Target| map.given(t, Output::Position).map(|g| g.values()),
    )
    .map_err(|e| by_fault(compensate_fault(&e), e))?;
    let fail = |e: TableError| by_fault(table_fault(&e), e);
    let (lo, hi) = default_table_box(calibrated).expect("the demo's machine is a 6-link one");
    let grid = Grid::covering(lo, hi, TABLE_SPACING_M).map_err(fail)?;
    let checksum = format!("sha256:{}", sha256_hex(geometry_json.as_bytes()));
    let table = Table::build(grid, "machine", &checksum, |p| map.node_command(p)).map_err(fail)?;
    let error = table
        .interpolation_error(Probes::HalfLattice, |p| map.node_command(p))
        .map_err(fail)?;
    table
        .write_csv_file(&dir.join("table-full.csv"), CompensateUnit::Millimetre)
        .map_err(fail)?;
    Ok(Deployed {
        targets: summary.targets,
        table,
        error,
    })
}

/// `tau demo`.
pub fn run(job: &DemoJob) -> anyhow::Result<ExitCode> {
    let dir = &job.dir;
    let seed = job.seed;
    let (tracker_sigma_um, encoder_sigma_um) = job.sigma_um;
    if !job.force {
        let taken = existing(&demo_files(dir));
        if !taken.is_empty() {
            anyhow::bail!(
                "--out {} holds files the demo would replace: {}; nothing was written, add \
                 --force to replace them",
                dir.display(),
                list_files(&taken)
            );
        }
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create folder {}", dir.display()))?;
    let bar = progress(job.quiet, 6);
    let nominal = Machine::links_nominal();
    let mut truth_geometry = perturbed_machine(seed, &Perturbation::DEMO);
    truth_geometry.name = format!("demo machine (nominal with seeded errors, seed {seed})");
    let truth = Machine::Links(LinkModel::new(truth_geometry.clone())?);

    bar.set_message("planning poses");
    // Calibration poses: the D-optimal choice for the full model among random candidates;
    // validation poses: random, from another stream.
    let region = Region::links_default();
    let full = ErrorModel::new(ErrorModelKind::Full, &nominal)?;
    let candidates = CANDIDATES.max(job.poses);
    let selection = plan::plan(
        &full,
        &region,
        candidates,
        job.poses,
        Config::THESIS_DEFAULT,
        MAX_CONDITION,
        splitmix64(seed ^ 1),
        ResidualKind::Joint,
    )?;
    let poses = selection.pose_specs();
    let vposes = workspace::random(
        &nominal,
        &region,
        job.validation_poses,
        Config::THESIS_DEFAULT,
        MAX_CONDITION,
        splitmix64(seed ^ 2),
    )?;
    bar.inc(1);

    bar.set_message("measuring");
    let measured = simulate(&truth, &poses, &job.noise, splitmix64(seed ^ 3))?;
    let vmeasured = simulate(&truth, &vposes, &job.noise, splitmix64(seed ^ 4))?;
    write_text(
        dir,
        "true-geometry.json",
        &(truth_geometry.to_json_string() + "\n"),
    )?;
    write_text(dir, "poses.csv", &write_poses(&poses))?;
    // The tracker stands beside the machine in its own frame: turned about the vertical and
    // a few metres away, as a tracker is set up; the demo measures in that frame.
    let tracker = tracker_frame(seed);
    write_text(
        dir,
        "tracker-frame-true.json",
        &FrameFile::new(&tracker, None).to_json_string(),
    )?;
    let to_tracker = tracker.inverse();
    let measured = to_tracker.map_measurements(&measured);
    let vmeasured = to_tracker.map_measurements(&vmeasured);
    let ms = session(dir, "", "measurements.csv", &measured, &nominal)?;
    let vs = session(dir, "validation-", "validation.csv", &vmeasured, &nominal)?;
    bar.inc(1);

    let inputs: Vec<(String, String)> = vec![
        ("command".into(), format!(
            "tau demo --seed {seed} --out {}{}",
            dir.display(),
            job.tolerance_um.map_or(String::new(), |t| format!(" --tolerance-um {t}"))
        )),
        ("seed".into(), seed.to_string()),
        ("true machine".into(), "true-geometry.json (nominal with seeded errors: lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm)".into()),
        ("measurements".into(), format!("measurements.csv ({} poses chosen for the full model's O1 from {candidates} random candidates), merged by id from tracker-export.csv and controller-log.csv (millimetres, in the tracker's frame: tracker-frame-true.json; estimated: frame-full.json)", ms.len())),
        ("validation".into(), format!("validation.csv ({} poses), merged from validation-tracker-export.csv and validation-controller-log.csv (millimetres)", vs.len())),
        ("noise".into(), format!("tracker sigma {tracker_sigma_um} µm per axis, encoder sigma {encoder_sigma_um} µm")),
        ("tau version".into(), env!("CARGO_PKG_VERSION").to_string()),
    ]
    .into_iter()
    .chain(checksums(&[
        ("measurements.csv", Some(&dir.join("measurements.csv"))),
        ("validation.csv", Some(&dir.join("validation.csv"))),
        ("true-geometry.json", Some(&dir.join("true-geometry.json"))),
    ]))
    .collect();
    let opts = IdentifyOptions::default();
    let mut runs = Vec::new();
    for kind in [ErrorModelKind::Link6, ErrorModelKind::Full] {
        bar.set_message(format!("calibrating {}", kind.as_str()));
        let framed = FramedModel::new(ErrorModel::new(kind, &nominal)?, FrameMode::Auto, &ms)?;
        let run = calibrate(framed, &ms, Some(&vs), &opts).map_err(pipeline_failure)?;
        if let Some(frame) = &run.frame {
            write_text(
                dir,
                &format!("frame-{}.json", kind.as_str()),
                &frame.to_json_string(),
            )?;
        }
        let mut file_inputs = inputs.clone();
        file_inputs.push(("error model".into(), run.model.name().to_string()));
        // The demo knows its noise: the floor is the simulated one.
        let name = kind.as_str();
        let mut deployable = vec![(
            format!("calibrated-{name}.json"),
            "the calibrated geometry, for tau compensate --geometry".to_string(),
        )];
        if kind == ErrorModelKind::Full {
            deployable.push((
                "sample-compensated.nc".to_string(),
                "sample.nc compensated".to_string(),
            ));
            deployable.push((
                "table-full.csv".to_string(),
                "volumetric compensation table, millimetres".to_string(),
            ));
        }
        let file = ResultFile::from_run(&run, file_inputs)
            .with_accuracy(accuracy(&run, &ms, Some(&vs), Some(&job.noise)))
            .with_deployment(job.tolerance_um, deployable);
        write_text(
            dir,
            &format!("result-{}.json", kind.as_str()),
            &(file.to_json_string()? + "\n"),
        )?;
        write_text(
            dir,
            &format!("calibrated-{}.json", kind.as_str()),
            &run.geometry_json(),
        )?;
        runs.push((run, file));
        bar.inc(1);
    }
    bar.set_message("writing the deployable artefacts");
    let (full_run, full_file) = &runs[1];
    let deployed = deploy(dir, &full_run.calibrated, &full_run.geometry_json())?;
    bar.set_message("writing the report");
    let page = write_report(
        &demo_report_dir(dir),
        full_file,
        &serde_json::to_value(full_file)?,
        None,
        true,
    )?;
    let evidence = tau_report::policy::Evidence::from_result(
        full_file,
        crate::output::report::document_outliers(&serde_json::to_value(full_file)?),
        full_file.tolerance_um,
    );
    let fitness = tau_report::policy::fitness(&evidence);
    let trust = tau_report::policy::verdict(&evidence);
    bar.inc(1);
    bar.finish_and_clear();

    let (link6_run, _) = &runs[0];
    let (before, link6_after) = link6_run.validation.as_ref().expect("demo validates");
    let full_after = &full_run.validation.as_ref().expect("demo validates").1;
    let mut out = String::new();
    out += &format!(
        "tau demo (seed {seed}): a nominal Gantry-Tau with seeded geometry errors, {} planned calibration and {} random validation poses,\n\
         tracker noise {tracker_sigma_um} um, encoder noise {encoder_sigma_um} um\n\n",
        ms.len(),
        vs.len(),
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
    let g = deployed.table.grid();
    let [nx, ny, nz] = g.counts();
    out += &format!(
        "\ndeployable (the full model's calibration, for a controller that keeps the nominal kinematics):\n\
         \x20 calibrated-full.json   the calibrated geometry: tau compensate --geometry calibrated-full.json --program P.nc --output P-compensated.nc\n\
         \x20 sample-compensated.nc  sample.nc compensated ({} targets), as that command writes it\n\
         \x20 table-full.csv         volumetric table, {} x {} x {} nodes at {:.0} mm, millimetres: trilinear interpolation error rms {:.3} um, max {:.3} um\n",
        deployed.targets,
        nx,
        ny,
        nz,
        TABLE_SPACING_M * 1000.0,
        deployed.error.rms_um,
        deployed.error.max_um
    );
    out += &format!(
        "\nis it good enough (full): {}\ncan I trust it (full): {}: {}\n",
        fitness.headline,
        trust.badge.as_str().to_uppercase(),
        trust.reason
    );
    out += &format!("\nreport: {}\nfiles:  {}\n", page.display(), dir.display());
    if job.format == SummaryFormat::Json {
        let v = serde_json::json!({
            "seed": seed,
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
            "deployable": {
                "geometry": "calibrated-full.json",
                "program": "sample-compensated.nc",
                "program_targets": deployed.targets,
                "table": "table-full.csv",
                "table_counts": [nx, ny, nz],
                "table_interpolation_rms_um": deployed.error.rms_um,
                "table_interpolation_max_um": deployed.error.max_um,
            },
            "verdict": {
                "fitness": fitness.fitness.as_str(),
                "tolerance_um": fitness.tolerance_um,
                "tolerance_is_default": fitness.tolerance_is_default,
                "rms_interval_um": fitness.interval.as_ref().map(|i| [i.lo_um, i.hi_um]),
                "headline": fitness.headline,
                "trust": trust.badge.as_str(),
            },
            "report": page.display().to_string(),
        });
        out = serde_json::to_string_pretty(&v)? + "\n";
    }
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}
