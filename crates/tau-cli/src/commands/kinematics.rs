//! `tau ik` and `tau fk`.

use crate::flags::Format;
use crate::output::{JobFailed, emit, kin_error_is_input, num};
use crate::values::{FkJob, FkRow, IkInput, IkJob};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::process::ExitCode;
use tau_kin::{Config, KinError, MachineJoints, MachinePose, Vec3};

/// The numbers one row prints: q (for IK, encoder readings) or the TCP (for FK), metres, and
/// the platform orientation as a rotation vector, radians, where the model has one.
#[derive(Clone, Copy, Debug)]
struct Printed {
    values: Vec3,
    rotation: Option<Vec3>,
}

impl From<MachineJoints> for Printed {
    fn from(j: MachineJoints) -> Printed {
        Printed {
            values: j.readings,
            rotation: j.rotation,
        }
    }
}

impl From<MachinePose> for Printed {
    fn from(p: MachinePose) -> Printed {
        Printed {
            values: p.tcp,
            rotation: p.rotation,
        }
    }
}

/// A short status for a CSV row: `ok` or the reason.
fn status(r: &Result<Printed, KinError>) -> String {
    match r {
        Ok(_) => "ok".to_string(),
        Err(e) => e.to_string(),
    }
}

/// One solved row: inputs, configuration, result.
struct Solved {
    input: Vec3,
    config: Config,
    result: Result<Printed, KinError>,
    distance: Option<f64>,
}

fn csv_text(
    header: &[&str],
    rows: &[Solved],
    with_distance: bool,
    with_rotation: bool,
) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<&str> = header.to_vec();
    if with_rotation {
        for (k, name) in ["rx", "ry", "rz"].into_iter().enumerate() {
            head.insert(header.len() - 1 + k, name);
        }
    }
    if with_distance {
        head.insert(head.len() - 1, "distance");
    }
    w.write_record(&head)?;
    for r in rows {
        let mut rec: Vec<String> = r.input.iter().map(|&v| num(v)).collect();
        rec.extend(r.config.bits().iter().map(|b| b.to_string()));
        let width = if with_rotation { 6 } else { 3 };
        match &r.result {
            Ok(s) => {
                rec.extend(s.values.iter().map(|&x| num(x)));
                if let Some(rv) = s.rotation.filter(|_| with_rotation) {
                    rec.extend(rv.iter().map(|&x| num(x)));
                }
            }
            Err(_) => rec.extend(std::iter::repeat_n(String::new(), width)),
        }
        if with_distance {
            rec.push(r.distance.map(num).unwrap_or_default());
        }
        rec.push(status(&r.result));
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

fn json_text(names: [&str; 2], rows: &[Solved]) -> String {
    let items: Vec<Value> = rows
        .iter()
        .map(|r| {
            let mut o = serde_json::Map::new();
            o.insert(names[0].into(), json!(r.input.as_slice()));
            o.insert("config".into(), json!(r.config.bits()));
            o.insert(
                names[1].into(),
                match &r.result {
                    Ok(s) => json!(s.values.as_slice()),
                    Err(_) => Value::Null,
                },
            );
            if let Ok(Printed {
                rotation: Some(rv), ..
            }) = &r.result
            {
                o.insert("rotation_vector".into(), json!(rv.as_slice()));
            }
            if let Some(d) = r.distance {
                o.insert("distance".into(), json!(d));
            }
            o.insert("status".into(), json!(status(&r.result)));
            Value::Object(o)
        })
        .collect();
    serde_json::to_string_pretty(&items).expect("JSON of numbers") + "\n"
}

/// Turns a single-pose failure into the command's error (exit 1 or 2 by its kind).
fn single_failure(e: &KinError) -> anyhow::Error {
    if kin_error_is_input(e) {
        anyhow::Error::new(e.clone())
    } else {
        anyhow::Error::new(JobFailed(e.to_string()))
    }
}

fn finish(rows: &[Solved]) -> ExitCode {
    if rows.iter().all(|r| r.result.is_ok()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

const IK_HEADER: [&str; 10] = ["x", "y", "z", "c1", "c2", "c3", "q1", "q2", "q3", "status"];
const FK_HEADER: [&str; 10] = ["q1", "q2", "q3", "c1", "c2", "c3", "x", "y", "z", "status"];

struct Layout<'a> {
    header: &'a [&'a str],
    names: [&'a str; 2],
    single: bool,
    with_distance: bool,
    with_rotation: bool,
}

fn render(layout: &Layout, rows: &[Solved], format: Format) -> anyhow::Result<String> {
    let csv = || {
        csv_text(
            layout.header,
            rows,
            layout.with_distance,
            layout.with_rotation,
        )
    };
    Ok(match format {
        Format::Json => json_text(layout.names, rows),
        Format::Csv => csv()?,
        Format::Text if layout.single && !layout.with_distance => {
            let s = rows[0]
                .result
                .as_ref()
                .expect("single failures return early");
            let v = s.values;
            let mut line = format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]));
            if let Some(rv) = s.rotation {
                line += &format!("  rotation {} {} {}", num(rv[0]), num(rv[1]), num(rv[2]));
            }
            line + "\n"
        }
        Format::Text => csv()?,
    })
}

/// `tau ik`.
pub fn ik(job: &IkJob) -> anyhow::Result<ExitCode> {
    let machine = &job.machine;
    let ik = |t: &Vec3, config| machine.ik_tool_joints(t, config).map(Printed::from);
    let rows = match &job.input {
        IkInput::One { tcp, config } => {
            let result = ik(tcp, *config);
            if let Err(e) = &result {
                return Err(single_failure(e));
            }
            vec![Solved {
                input: *tcp,
                config: *config,
                result,
                distance: None,
            }]
        }
        // Rows are independent: solved in parallel, in file order.
        IkInput::File(located) => located
            .poses
            .par_iter()
            .map(|p| Solved {
                input: p.tcp,
                config: p.config,
                result: ik(&p.tcp, p.config),
                distance: None,
            })
            .collect(),
    };
    let layout = Layout {
        header: &IK_HEADER,
        names: ["tcp", "q"],
        single: matches!(job.input, IkInput::One { .. }),
        with_distance: false,
        with_rotation: machine.has_orientation(),
    };
    let text = render(&layout, &rows, job.format)?;
    emit(job.output.as_deref(), &text)?;
    Ok(finish(&rows))
}

/// `tau fk`.
pub fn fk(job: &FkJob) -> anyhow::Result<ExitCode> {
    let machine = &job.machine;
    // Each row starts from its own guess, else the previous row's solution, else the model's
    // documented start. With --all, or a guess on every row, no row depends on the one before
    // and the rows are solved in parallel (in file order).
    let solve = |&FkRow {
                     readings: q,
                     config,
                     near,
                 }: &FkRow,
                 previous: Option<Vec3>| {
        // The q typed or read are encoder readings; the kinematics take true cart positions.
        let positions = machine.positions_from_readings(&q);
        // A guess of the tool point (the TCP where the geometry has no tool offset).
        let guess = near
            .or(previous)
            .unwrap_or_else(|| machine.default_tool_guess());
        let fk = || {
            machine
                .fk_tool_pose(&positions, config, &guess)
                .map(Printed::from)
        };
        let row = |result, distance| Solved {
            input: q,
            config,
            result,
            distance,
        };
        // Readings that put a cart outside its track's range are no pose of the machine.
        if let Err(e) = machine.check_range(&positions, &positions) {
            return vec![row(Err(e), None)];
        }
        if !job.all {
            return vec![row(fk(), None)];
        }
        match machine.fk_all_tool(&positions, config, &guess) {
            Err(e) => vec![row(Err(e), None)],
            Ok(sols) if sols.is_empty() => vec![row(fk(), None)],
            Ok(sols) => sols
                .into_iter()
                .map(|(pose, d)| row(Ok(pose.into()), Some(d)))
                .collect(),
        }
    };
    let rows: Vec<Solved> = if job.all || job.rows.iter().all(|r| r.near.is_some()) {
        let solved: Vec<Vec<Solved>> = job.rows.par_iter().map(|r| solve(r, None)).collect();
        solved.into_iter().flatten().collect()
    } else {
        let mut rows = Vec::with_capacity(job.rows.len());
        let mut previous: Option<Vec3> = None;
        for i in &job.rows {
            let solved = solve(i, previous);
            if let Some(Ok(s)) = solved.last().map(|s| &s.result) {
                previous = Some(s.values);
            }
            rows.extend(solved);
        }
        rows
    };
    if let (true, Err(e)) = (job.single, &rows[0].result) {
        return Err(single_failure(e));
    }
    let layout = Layout {
        header: &FK_HEADER,
        names: ["q", "tcp"],
        single: job.single,
        with_distance: job.all,
        with_rotation: machine.has_orientation(),
    };
    let text = render(&layout, &rows, job.format)?;
    emit(job.output.as_deref(), &text)?;
    Ok(finish(&rows))
}
