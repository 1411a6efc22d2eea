//! The values of `tau ik` and `tau fk`: the machine, the positions in metres and where the
//! results go.

use super::{declared, poses};
use crate::flags::{FkArgs, Format, IkArgs};
use rayon::prelude::*;
use std::path::PathBuf;
use tau_data::{Column, Origin, PoseRows, Table, check_reading_units, typed_readings, typed_tcp};
use tau_kin::{Config, Machine, Vec3};

/// What `tau ik` solves: one typed pose or a file of poses.
pub enum IkInput {
    /// The pose typed on the command line (metres).
    One {
        /// The TCP, metres.
        tcp: Vec3,
        /// Its configuration.
        config: Config,
    },
    /// The poses of `--input`, with their lines.
    File(PoseRows),
}

/// `tau ik`: the machine, the poses and where the results go.
pub struct IkJob {
    /// The machine of `--model`, `--geometry` and `--angles`.
    pub machine: Machine,
    /// What to solve.
    pub input: IkInput,
    /// Output format.
    pub format: Format,
    /// Output file, or standard output.
    pub output: Option<PathBuf>,
}

impl IkJob {
    /// Reads the machine and the poses the flags name, in metres, checked for the unit.
    pub fn new(a: &IkArgs) -> anyhow::Result<IkJob> {
        let machine =
            super::model_machine(a.model.model, a.model.geometry.as_deref(), a.model.angles)?;
        let units = declared(a.units);
        let input = match &a.input {
            None => {
                let typed = Vec3::new(a.tcp[0], a.tcp[1], a.tcp[2]);
                IkInput::One {
                    tcp: typed_tcp(&machine, &typed, &units)?,
                    config: a.config.unwrap_or_default(),
                }
            }
            Some(path) => IkInput::File(poses(path, &machine, &units)?),
        };
        Ok(IkJob {
            machine,
            input,
            format: a.format.unwrap_or(Format::Text),
            output: a.output.clone(),
        })
    }
}

/// One row of `tau fk`: encoder readings (metres), configuration and the row's guess of the
/// tool point, if it has one.
#[derive(Clone, Copy, Debug)]
pub struct FkRow {
    /// The encoder readings q1..q3, metres.
    pub readings: Vec3,
    /// The configuration.
    pub config: Config,
    /// The starting guess of the tool point, metres (the row's own or `--near`).
    pub near: Option<Vec3>,
}

/// `tau fk`: the machine, the readings and where the results go.
pub struct FkJob {
    /// The machine of `--model`, `--geometry` and `--angles`.
    pub machine: Machine,
    /// The rows to solve: one typed on the command line or the rows of `--input`.
    pub rows: Vec<FkRow>,
    /// Whether the readings were typed (one row) rather than read from a file.
    pub single: bool,
    /// `--all`: every solution from the documented starts.
    pub all: bool,
    /// Output format.
    pub format: Format,
    /// Output file, or standard output.
    pub output: Option<PathBuf>,
}

/// The columns of a `tau fk --input` file.
const FK_COLUMNS: [Column; 9] = [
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

impl FkJob {
    /// Reads the machine and the readings the flags name, in metres, checked for the unit;
    /// `near_x..near_z` go together and exclude `--near`.
    pub fn new(a: &FkArgs) -> anyhow::Result<FkJob> {
        let machine =
            super::model_machine(a.model.model, a.model.geometry.as_deref(), a.model.angles)?;
        let units = declared(a.units);
        let unit = units.unit;
        let global_near = a.near.map(|n| Vec3::from(n.map(|v| unit.to_metres(v))));
        let rows = match &a.input {
            None => {
                let typed = Vec3::new(a.q[0], a.q[1], a.q[2]);
                vec![FkRow {
                    readings: typed_readings(&machine, &typed, &units)?,
                    config: a.config.unwrap_or_default(),
                    near: global_near,
                }]
            }
            Some(path) => {
                let table = Table::read(path, &FK_COLUMNS)?;
                table.require_rows(1, "")?;
                let has_near = ["near_x", "near_y", "near_z"].map(|c| table.has(c));
                if has_near.iter().any(|&h| h) && !has_near.iter().all(|&h| h) {
                    anyhow::bail!(
                        "{}: near_x, near_y and near_z go together; the header has only some of \
                         them",
                        table.file()
                    );
                }
                if has_near[0] && global_near.is_some() {
                    anyhow::bail!(
                        "--near has no effect on {}: its near_x, near_y and near_z columns give \
                         every row's guess; drop --near or the columns",
                        table.file()
                    );
                }
                let metres = |row, column| -> anyhow::Result<f64> {
                    Ok(unit.to_metres(table.number(row, column, None)?))
                };
                let parsed: Vec<anyhow::Result<FkRow>> = table
                    .rows()
                    .par_iter()
                    .map(|row| {
                        let readings =
                            Vec3::new(metres(row, "q1")?, metres(row, "q2")?, metres(row, "q3")?);
                        let config = Config::new([
                            table.bit(row, "c1", 1)?,
                            table.bit(row, "c2", 1)?,
                            table.bit(row, "c3", 1)?,
                        ])?;
                        let near = if has_near[0] {
                            Some(Vec3::new(
                                metres(row, "near_x")?,
                                metres(row, "near_y")?,
                                metres(row, "near_z")?,
                            ))
                        } else {
                            None
                        };
                        Ok(FkRow {
                            readings,
                            config,
                            near: near.or(global_near),
                        })
                    })
                    .collect();
                let rows = parsed.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
                let located: Vec<(Vec3, Option<Origin>)> = rows
                    .iter()
                    .zip(table.rows())
                    .map(|(r, row)| {
                        let at = Origin {
                            file: table.file().to_string(),
                            line: row.line(),
                        };
                        (r.readings, Some(at))
                    })
                    .collect();
                check_reading_units(&machine, &located, &units)?;
                rows
            }
        };
        Ok(FkJob {
            machine,
            rows,
            single: a.input.is_none(),
            all: a.all,
            format: a.format.unwrap_or(Format::Text),
            output: a.output.clone(),
        })
    }
}
