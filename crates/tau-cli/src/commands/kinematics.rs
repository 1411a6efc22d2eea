//! `tau ik` and `tau fk`.

use crate::flags::{AngleArg, FkArgs, Format, IkArgs, ModelArgs, ModelKind};
use crate::output::{JobFailed, emit, kin_error_is_input, num};
use crate::values::{self, declared};
use anyhow::Context;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::process::ExitCode;
use tau_data::{
    Column, LengthUnit, Origin, Table, check_reading_units, input_name, read_input_text,
    typed_readings, typed_tcp,
};
use tau_error::geometry_text;
use tau_kin::links::{LinkGeometry, LinkModel};
use tau_kin::{
    Config, KinError, Machine, MachineJoints, MachinePose, ThesisGeometry, ThesisModel, Vec3,
};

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

/// A geometry file's text without the covariance a calibrated geometry carries (the
/// kinematics do not use it).
fn read_text(path: &std::path::Path) -> anyhow::Result<String> {
    Ok(geometry_text(&read_input_text(path)?).into_owned())
}

/// The machine of `--model`, `--geometry` and `--angles`: the family the flag names (not the
/// one the file looks like), the built-in geometry without `--geometry`.
fn load_machine(args: &ModelArgs) -> anyhow::Result<Machine> {
    let unusable = |path: &std::path::Path| format!("{}: unusable geometry", input_name(path));
    match args.model {
        ModelKind::Thesis => {
            let angles = args.angles.unwrap_or(AngleArg::Radians).into();
            let geometry = match &args.geometry {
                None => ThesisGeometry::thesis(),
                Some(path) => ThesisGeometry::from_json_str(&read_text(path)?)
                    .with_context(|| unusable(path))?,
            };
            Ok(Machine::Thesis(ThesisModel::new(geometry, angles)?))
        }
        ModelKind::Links => {
            if args.angles.is_some() {
                anyhow::bail!("--angles applies to the thesis model only; add --model thesis");
            }
            let geometry = match &args.geometry {
                None => LinkGeometry::nominal(),
                Some(path) => LinkGeometry::from_json_str(&read_text(path)?)
                    .with_context(|| unusable(path))?,
            };
            Ok(Machine::Links(LinkModel::new(geometry)?))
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
pub fn ik(a: &IkArgs) -> anyhow::Result<ExitCode> {
    let machine = load_machine(&a.model)?;
    let format = a.format.unwrap_or(Format::Text);
    let units = declared(a.units);
    let ik = |t: &Vec3, config| machine.ik_tool_joints(t, config).map(Printed::from);
    let rows = match &a.input {
        None => {
            let typed = Vec3::new(a.tcp[0], a.tcp[1], a.tcp[2]);
            let t = typed_tcp(&machine, &typed, &units)?;
            let config = a.config.unwrap_or_default();
            let result = ik(&t, config);
            if let Err(e) = &result {
                return Err(single_failure(e));
            }
            vec![Solved {
                input: t,
                config,
                result,
                distance: None,
            }]
        }
        Some(path) => {
            let located = values::poses(path, &machine, &units)?;
            // Rows are independent: solved in parallel, in file order.
            located
                .poses
                .par_iter()
                .map(|p| Solved {
                    input: p.tcp,
                    config: p.config,
                    result: ik(&p.tcp, p.config),
                    distance: None,
                })
                .collect()
        }
    };
    let layout = Layout {
        header: &IK_HEADER,
        names: ["tcp", "q"],
        single: a.input.is_none(),
        with_distance: false,
        with_rotation: machine.has_orientation(),
    };
    let text = render(&layout, &rows, format)?;
    emit(a.output.as_deref(), &text)?;
    Ok(finish(&rows))
}

/// `tau fk`.
pub fn fk(a: &FkArgs) -> anyhow::Result<ExitCode> {
    let machine = load_machine(&a.model)?;
    let format = a.format.unwrap_or(Format::Text);
    let units = declared(a.units);
    let unit: LengthUnit = units.unit;
    let global_near = a.near.map(|n| Vec3::from(n.map(|v| unit.to_metres(v))));
    let mut inputs: Vec<(Vec3, Config, Option<Vec3>)> = Vec::new();
    match &a.input {
        None => {
            let typed = Vec3::new(a.q[0], a.q[1], a.q[2]);
            let q = typed_readings(&machine, &typed, &units)?;
            inputs.push((q, a.config.unwrap_or_default(), global_near));
        }
        Some(path) => {
            const COLUMNS: [Column; 9] = [
                Column::required("q1"),
                Column::required("q2"),
                Column::required("q3"),
                Column::optional("c1"),
                Column::optional("c2"),
                Column::optional("c3"),
                Column::optional("near_x"),
                Column::optional("near_y"),
                Column::optional("near_z"),
            ];
            let table = Table::read(path, &COLUMNS)?;
            table.require_rows(1, "")?;
            let near_columns = ["near_x", "near_y", "near_z"];
            let has_near = near_columns.map(|c| table.has(c));
            if has_near.iter().any(|&h| h) && !has_near.iter().all(|&h| h) {
                anyhow::bail!(
                    "{}: near_x, near_y and near_z go together; the header has only some of them",
                    table.file()
                );
            }
            if has_near[0] && global_near.is_some() {
                anyhow::bail!(
                    "--near has no effect on {}: its near_x, near_y and near_z columns give every \
                     row's guess; drop --near or the columns",
                    table.file()
                );
            }
            let parsed: Vec<anyhow::Result<(Vec3, Config, Option<Vec3>)>> = table
                .rows()
                .par_iter()
                .map(|row| {
                    let q = Vec3::new(
                        unit.to_metres(table.number(row, "q1", None)?),
                        unit.to_metres(table.number(row, "q2", None)?),
                        unit.to_metres(table.number(row, "q3", None)?),
                    );
                    let config = Config::new([
                        table.bit(row, "c1", 1)?,
                        table.bit(row, "c2", 1)?,
                        table.bit(row, "c3", 1)?,
                    ])?;
                    let near = if has_near[0] {
                        Some(Vec3::new(
                            unit.to_metres(table.number(row, "near_x", None)?),
                            unit.to_metres(table.number(row, "near_y", None)?),
                            unit.to_metres(table.number(row, "near_z", None)?),
                        ))
                    } else {
                        None
                    };
                    Ok((q, config, near.or(global_near)))
                })
                .collect();
            inputs = parsed.into_iter().collect::<anyhow::Result<_>>()?;
            let located: Vec<(Vec3, Option<Origin>)> = inputs
                .iter()
                .zip(table.rows())
                .map(|((q, ..), row)| {
                    let at = Origin {
                        file: table.file().to_string(),
                        line: row.line(),
                    };
                    (*q, Some(at))
                })
                .collect();
            check_reading_units(&machine, &located, &units)?;
        }
    }
    // Each row starts from its own guess, else the previous row's solution, else the model's
    // documented start. With --all, or a guess on every row, no row depends on the one before
    // and the rows are solved in parallel (in file order).
    let solve = |&(q, config, near): &(Vec3, Config, Option<Vec3>), previous: Option<Vec3>| {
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
        if !a.all {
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
    let rows: Vec<Solved> = if a.all || inputs.iter().all(|i| i.2.is_some()) {
        let solved: Vec<Vec<Solved>> = inputs.par_iter().map(|i| solve(i, None)).collect();
        solved.into_iter().flatten().collect()
    } else {
        let mut rows = Vec::with_capacity(inputs.len());
        let mut previous: Option<Vec3> = None;
        for i in &inputs {
            let solved = solve(i, previous);
            if let Some(Ok(s)) = solved.last().map(|s| &s.result) {
                previous = Some(s.values);
            }
            rows.extend(solved);
        }
        rows
    };
    if let (None, Err(e)) = (&a.input, &rows[0].result) {
        return Err(single_failure(e));
    }
    let layout = Layout {
        header: &FK_HEADER,
        names: ["q", "tcp"],
        single: a.input.is_none(),
        with_distance: a.all,
        with_rotation: machine.has_orientation(),
    };
    let text = render(&layout, &rows, format)?;
    emit(a.output.as_deref(), &text)?;
    Ok(finish(&rows))
}
