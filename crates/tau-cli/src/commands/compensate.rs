//! `tau compensate`: a program rewritten through the calibration (compensated positions or
//! cart targets), or a volumetric compensation table. The map from target to command is
//! `tau_pipeline::MachineMap`; the rewriting, the grids and the files are tau-compensate's.

use crate::output::{JobFailed, by_fault, spinner};
use crate::values::{CompensateJob, CompensateTask, ProgramKind, ProgramTask, TableTask};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::process::ExitCode;
use tau_compensate::{
    CsvOptions, GcodeOptions, Grid, InterpolationError, LengthUnit, OnUnreachable, Output, Probes,
    ProgramError, SpacingOptions, Summary, Table, TableError, Target, choose_spacing, rewrite_csv,
    rewrite_csv_file, rewrite_gcode, rewrite_gcode_file,
};
use tau_data::{Declared, implausible_message};
use tau_kin::{KinError, Machine, Vec3};
use tau_pipeline::fault::{compensate_fault, table_fault};
use tau_pipeline::{MachineMap, target_config};

/// The frame a table's nodes and corrections are in: the calibrated geometry's.
const TABLE_FRAME: &str = "machine";

/// `tau compensate`.
pub fn run(job: CompensateJob) -> anyhow::Result<ExitCode> {
    let CompensateJob {
        map,
        geometry,
        nominal,
        checksum,
        tool_note,
        task,
    } = job;
    if let Some(note) = tool_note {
        eprintln!("{note}");
    }
    let names = Names { geometry, nominal };
    match task {
        CompensateTask::Program(p) => program(&map, &names, *p),
        CompensateTask::Table(t) => table(&map, &names, &checksum, &t),
    }
}

/// How the messages name the two geometries.
struct Names {
    geometry: String,
    nominal: String,
}

fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The unit a program's targets are screened in, for the message of a target in the wrong
/// unit.
fn unit_reason(kind: &ProgramKind, e: &KinError) -> String {
    match kind {
        ProgramKind::Csv(o) => {
            let unit = match o.unit {
                LengthUnit::Millimetre => tau_data::LengthUnit::Millimetre,
                _ => tau_data::LengthUnit::Metre,
            };
            implausible_message(e, &Declared::new(unit, "--units"))
        }
        ProgramKind::Gcode(_) => match e {
            KinError::Implausible {
                what,
                value,
                distance_m,
                size_m,
                factor,
                ..
            } => format!(
                "{what} {value} is {} m from the machine, more than {factor} times \
                 its size ({size_m:.3} m): no position of this machine in the program's unit \
                 (G21 millimetres, G20 inches; millimetres before either); check the program",
                tau_kin::error::distance(*distance_m)
            ),
            other => other.to_string(),
        },
    }
}

/// The first pass over the program: its syntax, as the rewrite reads it, and the unit of
/// every target, with no kinematics; a refused line or a target no position of the machine
/// in the program's unit is unusable input (exit 2), found before any target is compensated.
/// A CSV program declared in millimetres whose every target would be a position of the
/// machine read in metres is refused as a file in metres.
fn screen(machine: &Machine, input: &Path, kind: &ProgramKind) -> anyhow::Result<()> {
    let name = input.display().to_string();
    let file = File::open(input).map_err(|source| ProgramError::Read {
        name: name.clone(),
        source,
    })?;
    let reader = BufReader::new(file);
    let mut all_metres = true;
    let mut largest = (0.0f64, 0u64);
    let metres_read = |p: &[f64; 3]| match kind {
        ProgramKind::Csv(o) if o.unit == LengthUnit::Millimetre => {
            Some(p.map(|v| LengthUnit::Millimetre.from_metres(v)))
        }
        _ => None,
    };
    let check = |t: &Target| -> Result<[f64; 3], String> {
        let p = v3(t.position);
        machine
            .check_plausible_tcp(&p)
            .map_err(|e| unit_reason(kind, &e))?;
        if let Some(raw) = metres_read(&t.position) {
            all_metres &= machine.check_plausible_tcp(&v3(raw)).is_ok();
            for v in raw {
                if v.abs() > largest.0.abs() {
                    largest = (v, t.line);
                }
            }
        }
        Ok(t.position)
    };
    let sink = std::io::sink();
    let result = match kind {
        ProgramKind::Gcode(o) => {
            let options = GcodeOptions {
                name: name.clone(),
                on_unreachable: OnUnreachable::Stop,
                ..o.clone()
            };
            rewrite_gcode(reader, sink, &options, check)
        }
        ProgramKind::Csv(o) => {
            let options = CsvOptions {
                name: name.clone(),
                on_unreachable: OnUnreachable::Stop,
                ..o.clone()
            };
            rewrite_csv(reader, sink, &options, check)
        }
    };
    let summary = match result {
        Ok(s) => s,
        Err(ProgramError::Unreachable {
            name,
            line,
            text,
            reason,
            ..
        }) => anyhow::bail!("{name}:{line}: `{text}`: {reason}"),
        Err(e) => return Err(by_fault(compensate_fault(&e), e)),
    };
    if summary.targets == 0 {
        anyhow::bail!("{name}: no target to compensate (no G0/G1 move, or no row)");
    }
    if metres_read(&[0.0; 3]).is_some() && all_metres {
        anyhow::bail!(
            "{name}:{}: every target of the program is a position of the machine read in \
             metres (the largest value, {}, too), none read in millimetres: the program is in \
             metres; leave --units mm out",
            largest.1,
            largest.0
        );
    }
    Ok(())
}

/// `tau compensate --program`.
fn program(map: &MachineMap, names: &Names, task: ProgramTask) -> anyhow::Result<ExitCode> {
    let ProgramTask {
        input,
        output,
        kind,
        mut verify,
    } = task;
    screen(map.calibrated(), &input, &kind)?;
    let output_kind = match &kind {
        ProgramKind::Gcode(o) => o.output,
        ProgramKind::Csv(o) => o.output,
    };
    let carts = output_kind == Output::Carts;
    let mut check = verify.as_mut().map(|(v, _)| v);
    let compensate = |t: &Target| -> Result<[f64; 3], String> {
        let given = map.given(t, output_kind)?;
        if let Some(v) = check.as_mut() {
            v.add(&v3(t.position), target_config(t)?, given);
        }
        Ok(given.values())
    };
    let bar = spinner(false, "compensating the program");
    let (summary, what) = match &kind {
        ProgramKind::Gcode(o) => (
            rewrite_gcode_file(&input, &output, o, compensate),
            "G-code".to_string(),
        ),
        ProgramKind::Csv(o) => (
            rewrite_csv_file(&input, &output, o, compensate),
            format!("CSV, {}", o.unit.symbol()),
        ),
    };
    bar.finish_and_clear();
    let summary = summary.map_err(|e| by_fault(compensate_fault(&e), e))?;
    let shown = input.display();
    for s in &summary.skipped {
        eprintln!(
            "warning: {shown}:{}: `{}`: left as it was (--skip-unreachable): target ({:.6}, \
             {:.6}, {:.6}) m: {}",
            s.line, s.text, s.target[0], s.target[1], s.target[2], s.reason
        );
    }
    if let Some(code) = &summary.work_offset {
        eprintln!(
            "note: {shown} selects {code} before its first move: its targets were compensated \
             as coordinates of the machine frame (the calibrated geometry's), which they are \
             only where {code}'s offset on the controller is zero"
        );
    }
    print!(
        "{}",
        program_text(map, names, &output, &what, &summary, carts)
    );
    if let Some((v, truth)) = &verify {
        print!("{}", verify_text(v, truth));
    }
    Ok(ExitCode::SUCCESS)
}

/// What a rewrite did, for standard output.
fn program_text(
    map: &MachineMap,
    names: &Names,
    output: &Path,
    what: &str,
    summary: &Summary,
    carts: bool,
) -> String {
    let done = summary.targets - summary.skipped.len() as u64;
    let mut s = if carts {
        format!(
            "{}: {} lines ({what}), {done} targets written as the encoder readings q1..q3 of {}\n",
            output.display(),
            summary.lines,
            names.geometry
        )
    } else {
        format!(
            "{}: {} lines ({what}), {done} targets compensated: FK_nominal(IK_calibrated(t)) at \
             the tool point, {} on {}\n",
            output.display(),
            summary.lines,
            names.geometry,
            names.nominal
        )
    };
    if !summary.skipped.is_empty() {
        s += &format!(
            "{} targets the calibrated machine cannot reach left as they were (listed on \
             stderr)\n",
            summary.skipped.len()
        );
    }
    if map.calibrated().tool_offset().is_none() {
        s += "the tool point is the TCP: the calibrated geometry has no `tool`\n";
    }
    s
}

/// The check against a true machine, for standard output.
fn verify_text(v: &tau_pipeline::Verification, truth: &str) -> String {
    let (b, a) = (v.before(), v.after());
    let mut s = format!(
        "verify with {truth} ({} targets): true tool-point error before compensation rms {:.3} \
         um, max {:.3} um; after rms {:.3} um, max {:.3} um\n",
        a.points, b.rms_um, b.max_um, a.rms_um, a.max_um
    );
    if v.failed() > 0 {
        s += &format!(
            "{} targets the true machine cannot execute are left out of the figures\n",
            v.failed()
        );
    }
    s
}

/// A table's error, by its fault, with what to do where a node is out of reach.
fn table_failure(e: TableError) -> anyhow::Error {
    match e {
        TableError::Unreachable { .. } => anyhow::Error::new(JobFailed(format!(
            "{e}: the table's box reaches where the calibrated machine cannot; give a smaller \
             box with --min and --max; nothing was written"
        ))),
        e => by_fault(table_fault(&e), e),
    }
}

/// A table, its measured error, and the bound and grids tried where the spacing was chosen.
type Built = (Table, InterpolationError, Option<(f64, usize)>);

/// The table of `command` on the task's grid: the spacing given (checked against the bound if
/// one is given too), or the coarsest that meets the bound.
fn build<F>(command: F, checksum: &str, task: &TableTask) -> anyhow::Result<Built>
where
    F: Fn([f64; 3]) -> Result<[f64; 3], String> + Copy,
{
    match (task.spacing_m, task.bound_um) {
        (Some(spacing), bound) => {
            let grid = Grid::covering(task.min, task.max, spacing).map_err(table_failure)?;
            let table =
                Table::build(grid, TABLE_FRAME, checksum, command).map_err(table_failure)?;
            let error = table
                .interpolation_error(Probes::HalfLattice, command)
                .map_err(table_failure)?;
            if let Some(b) = bound
                && error.max_um > b
            {
                return Err(anyhow::Error::new(JobFailed(format!(
                    "a table of spacing {} mm interpolates within {:.3} um at most, more than \
                     --max-interpolation-um {b}: give a finer --spacing-mm, or leave it out to \
                     have the coarsest spacing that meets {b} um chosen; nothing was written",
                    spacing * 1000.0,
                    error.max_um
                ))));
            }
            Ok((table, error, None))
        }
        (None, Some(bound)) => {
            let choice = choose_spacing(
                task.min,
                task.max,
                bound,
                &SpacingOptions::default(),
                command,
            )
            .map_err(table_failure)?;
            let error = choice.error;
            let tried = choice.trials.len();
            let table = choice
                .into_table(TABLE_FRAME, checksum)
                .map_err(table_failure)?;
            Ok((table, error, Some((bound, tried))))
        }
        (None, None) => unreachable!("values refuses --table without a spacing or a bound"),
    }
}

/// `tau compensate --table`.
fn table(
    map: &MachineMap,
    names: &Names,
    checksum: &str,
    task: &TableTask,
) -> anyhow::Result<ExitCode> {
    let command = |p: [f64; 3]| map.node_command(p);
    let bar = spinner(false, "building and measuring the table");
    let built = build(command, checksum, task);
    bar.finish_and_clear();
    let (table, error, chosen) = built?;
    if task.json {
        table.write_json_file(&task.output, task.unit)
    } else {
        table.write_csv_file(&task.output, task.unit)
    }
    .map_err(table_failure)?;
    print!("{}", table_text(&table, &error, chosen, names, task));
    Ok(ExitCode::SUCCESS)
}

/// What a table holds, for standard output.
fn table_text(
    table: &Table,
    error: &InterpolationError,
    chosen: Option<(f64, usize)>,
    names: &Names,
    task: &TableTask,
) -> String {
    let g = table.grid();
    let [nx, ny, nz] = g.counts();
    let sp = g.spacing().map(|v| v * 1000.0);
    let (lo, hi) = (g.origin(), g.end());
    let largest = table
        .corrections()
        .iter()
        .map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
        .fold(0.0, f64::max);
    let mut s = format!(
        "{}: volumetric table of {} on {}, {nx} x {ny} x {nz} = {} nodes, spacing {:.3} x \
         {:.3} x {:.3} mm, box ({}, {}, {})..({}, {}, {}) m{}, written in {}, frame {}, {}\n",
        task.output.display(),
        names.geometry,
        names.nominal,
        g.nodes(),
        sp[0],
        sp[1],
        sp[2],
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        if task.default_box {
            " (the default: the 6-link planning box moved by the tool offset)"
        } else {
            ""
        },
        task.unit.symbol(),
        table.frame(),
        table.checksum()
    );
    s += &format!("largest correction {:.3} um\n", largest * 1e6);
    s += &format!(
        "interpolation error (trilinear, against the model at {} points: the cells' centres, \
         face centres and edge midpoints): rms {:.3} um, max {:.3} um at ({:.6}, {:.6}, {:.6}) \
         m\n",
        error.points, error.rms_um, error.max_um, error.max_at[0], error.max_at[1], error.max_at[2]
    );
    if let Some((bound, tried)) = chosen {
        s += &format!(
            "spacing chosen for --max-interpolation-um {bound}: the coarsest of {tried} grids \
             tried (each built and measured) that meets it\n"
        );
    }
    s
}
