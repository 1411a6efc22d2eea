//! Poses and measurements: the two CSV formats of calibration, read with located errors and
//! written as text.
//!
//! - A **poses** file lists commanded TCP positions, header `x,y,z[,c1,c2,c3]` (metres; the
//!   configuration bits default to `1,1,1`, the thesis's configuration).
//! - A **measurements** file lists what the tracker and the encoders saw, header
//!   `x,y,z,q1,q2,q3[,c1,c2,c3][,id][,weight]`: the measured TCP position (metres), the three
//!   encoder readings (metres: true cart position plus encoder offset), the configuration bits
//!   (default `1,1,1`), an optional text `id` and an optional positive `weight` (default 1; it
//!   multiplies the pose's squared residuals in the identification).
//!
//! Both are in metres unless the reader is told the file's unit (`*_in` readers take a
//! [`LengthUnit`]; lengths are converted to metres as they are read, written back in metres).
//!
//! Columns may come in any order; a misspelt or repeated column is an error, as is every bad
//! field, named by file, line, column and value ([`DataError`]). Writers return the text (the
//! caller writes files atomically); numbers are written in the shortest form that reads back
//! to the same `f64`, so a write-read round trip is exact.

use crate::dialect::{Dialect, UnitFlag, parse_table};
use crate::table::{Column, DataError, Row, Table, input_name, read_input};
use crate::units::{Declared, LengthUnit};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use tau_kin::{Config, Vec3};

/// A commanded TCP position and the configuration to reach it in (a row of a poses file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSpec {
    /// TCP position, metres.
    pub tcp: Vec3,
    /// Configuration bits.
    pub config: Config,
}

impl PoseSpec {
    /// A pose from a position and a configuration.
    pub fn new(tcp: Vec3, config: Config) -> PoseSpec {
        PoseSpec { tcp, config }
    }
}

/// One measurement: the tracker's TCP position, the encoder readings and the configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Measured TCP position, metres.
    pub tcp: Vec3,
    /// Encoder readings `q_measured = q + encoder_offset`, metres.
    pub q: Vec3,
    /// Configuration bits of the pose.
    pub config: Config,
    /// An identifier for reports (the `id` column), if given.
    pub id: Option<String>,
    /// Weight of the pose in the identification (the `weight` column, default 1, > 0).
    pub weight: f64,
    /// The file and line it was read from; `None` for measurements made in memory.
    pub origin: Option<Origin>,
}

/// Where a row was read: the file (as messages name it) and the line (1-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    /// The file.
    pub file: String,
    /// The line.
    pub line: u64,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.file, self.line)
    }
}

impl Measurement {
    /// A measurement of weight 1 without an id.
    pub fn new(tcp: Vec3, q: Vec3, config: Config) -> Measurement {
        Measurement {
            tcp,
            q,
            config,
            id: None,
            weight: 1.0,
            origin: None,
        }
    }

    /// How messages name the measurement: `measurement 3` (1-based) or `measurement 3 (id P7)`,
    /// after `m.csv:4: ` (file and line) when it was read from a file.
    pub fn label(&self, index: usize) -> String {
        let at = match &self.origin {
            Some(o) => format!("{o}: "),
            None => String::new(),
        };
        match &self.id {
            Some(id) => format!("{at}measurement {} (id {id})", index + 1),
            None => format!("{at}measurement {}", index + 1),
        }
    }
}

/// The poses of a file with the line each stands on, for messages that name them.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseRows {
    /// The file, as messages name it.
    pub file: String,
    /// The poses, in file order.
    pub poses: Vec<PoseSpec>,
    /// The line (1-based) of each pose.
    pub lines: Vec<u64>,
}

impl PoseRows {
    /// Where pose `index` (0-based) was read, as `poses.csv:4`.
    pub fn origin(&self, index: usize) -> Origin {
        Origin {
            file: self.file.clone(),
            line: self.lines.get(index).copied().unwrap_or(0),
        }
    }
}

/// The columns of a poses file.
pub const POSE_COLUMNS: [Column; 6] = [
    Column::required("x"),
    Column::required("y"),
    Column::required("z"),
    Column::optional("c1"),
    Column::optional("c2"),
    Column::optional("c3"),
];

/// The columns of a measurements file.
pub const MEASUREMENT_COLUMNS: [Column; 11] = [
    Column::required("x"),
    Column::required("y"),
    Column::required("z"),
    Column::required("q1").or(&Q1_ALIASES),
    Column::required("q2").or(&Q2_ALIASES),
    Column::required("q3").or(&Q3_ALIASES),
    Column::optional("c1"),
    Column::optional("c2"),
    Column::optional("c3"),
    Column::optional("id").or(&ID_ALIASES),
    Column::optional("weight"),
];

/// Other names of the point id in tracker software and controller logs (normal forms: lower
/// case, no spaces or `_`): `Point`, `Name`, `Point Name`, `Point ID`, `Pt`, `Pt ID`.
pub const ID_ALIASES: [&str; 6] = ["point", "name", "pointname", "pointid", "pt", "ptid"];

/// The other names of an encoder reading of axis `n` (normal forms): `axis1`, `cart1`,
/// `joint1`, `j1`, `enc1`, `encoder1`, and ABB RAPID's `rax_1` (a `jointtarget`'s axis 1).
const fn axis_aliases(n: usize) -> [&'static str; 7] {
    const ALL: [[&str; 7]; 3] = [
        ["axis1", "cart1", "joint1", "j1", "enc1", "encoder1", "rax1"],
        ["axis2", "cart2", "joint2", "j2", "enc2", "encoder2", "rax2"],
        ["axis3", "cart3", "joint3", "j3", "enc3", "encoder3", "rax3"],
    ];
    ALL[n - 1]
}

/// The other names of `q1` in controller logs: `axis1`, `cart1`, `joint1`, `j1`, `enc1`,
/// `encoder1`, `rax1` (normal forms).
pub const Q1_ALIASES: [&str; 7] = axis_aliases(1);
/// The other names of `q2` in controller logs.
pub const Q2_ALIASES: [&str; 7] = axis_aliases(2);
/// The other names of `q3` in controller logs.
pub const Q3_ALIASES: [&str; 7] = axis_aliases(3);

/// Rows read from another software's file by a [`Dialect`]: the rows, the unit they were read
/// in (the flag's or the file's own) and the notes for the user (the unit's source, the
/// columns passed over).
#[derive(Clone, Debug)]
pub struct Read<T> {
    /// The rows, lengths in metres.
    pub rows: T,
    /// The unit the file was read in and how it is declared.
    pub declared: Declared,
    /// One-line notes, each starting with the file's name.
    pub notes: Vec<String>,
}

/// The configuration bits `c1..c3` of `row` (default `1,1,1`).
pub(crate) fn config_of(t: &Table, row: &Row) -> Result<Config, DataError> {
    let d = Config::THESIS_DEFAULT.bits();
    let bits = [
        t.bit(row, "c1", d[0])?,
        t.bit(row, "c2", d[1])?,
        t.bit(row, "c3", d[2])?,
    ];
    // Each bit is 0 or 1 here, so the configuration is valid.
    Config::new(bits).map_err(|e| t.invalid(row, "c1", &e.to_string()))
}

/// The three lengths in `cols` of `row`, in metres (read in `unit`).
pub(crate) fn vec3(
    t: &Table,
    row: &Row,
    cols: [&str; 3],
    unit: LengthUnit,
) -> Result<Vec3, DataError> {
    let m = |c: &str| Ok::<f64, DataError>(unit.to_metres(t.number(row, c, None)?));
    Ok(Vec3::new(m(cols[0])?, m(cols[1])?, m(cols[2])?))
}

/// `parse` of every row of `t`, in parallel; the error is the first bad row's, as when read
/// one by one.
pub(crate) fn parse_rows<T: Send>(
    t: &Table,
    parse: impl Fn(&Row) -> Result<T, DataError> + Sync + Send,
) -> Result<Vec<T>, DataError> {
    let parsed: Vec<Result<T, DataError>> = t.rows().par_iter().map(parse).collect();
    parsed.into_iter().collect()
}

/// Parses a poses file's bytes (`file` names it in messages).
pub fn parse_poses(file: &str, bytes: &[u8]) -> Result<Vec<PoseSpec>, DataError> {
    Ok(parse_pose_rows(file, bytes)?.poses)
}

/// Parses a poses file's bytes with the line of each pose (`file` names it in messages).
pub fn parse_pose_rows(file: &str, bytes: &[u8]) -> Result<PoseRows, DataError> {
    parse_pose_rows_in(file, bytes, LengthUnit::Metre)
}

/// Parses a poses file's bytes written in `unit`, positions converted to metres.
pub fn parse_pose_rows_in(
    file: &str,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<PoseRows, DataError> {
    let t = Table::parse(file, bytes, &POSE_COLUMNS)?;
    let poses = parse_rows(&t, |row| {
        Ok(PoseSpec {
            tcp: vec3(&t, row, ["x", "y", "z"], unit)?,
            config: config_of(&t, row)?,
        })
    })?;
    Ok(PoseRows {
        file: file.to_string(),
        poses,
        lines: t.rows().iter().map(|r| r.line()).collect(),
    })
}

/// Reads a poses file (standard input for `-`).
pub fn read_poses(path: &Path) -> Result<Vec<PoseSpec>, DataError> {
    Ok(read_pose_rows(path)?.poses)
}

/// Reads a poses file with the line of each pose (standard input for `-`).
pub fn read_pose_rows(path: &Path) -> Result<PoseRows, DataError> {
    read_pose_rows_in(path, LengthUnit::Metre)
}

/// Reads a poses file written in `unit` (standard input for `-`), positions in metres.
pub fn read_pose_rows_in(path: &Path, unit: LengthUnit) -> Result<PoseRows, DataError> {
    let bytes = read_input(path)?;
    parse_pose_rows_in(&input_name(path), &bytes, unit)
}

/// Parses a measurements file's bytes (`file` names it in messages).
pub fn parse_measurements(file: &str, bytes: &[u8]) -> Result<Vec<Measurement>, DataError> {
    parse_measurements_in(file, bytes, LengthUnit::Metre)
}

/// Parses a measurements file's bytes written in `unit`: positions and encoder readings are
/// converted to metres.
pub fn parse_measurements_in(
    file: &str,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<Vec<Measurement>, DataError> {
    let t = Table::parse(file, bytes, &MEASUREMENT_COLUMNS)?;
    measurements_of(&t, file, unit)
}

/// Parses a measurements file's bytes as other software writes them ([`Dialect`]): in the
/// unit of `unit`'s flag, else the file's own, else metres.
pub fn parse_measurements_as(
    file: &str,
    bytes: &[u8],
    unit: UnitFlag,
    dialect: &Dialect,
) -> Result<Read<Vec<Measurement>>, DataError> {
    let d = parse_table(file, bytes, &MEASUREMENT_COLUMNS, dialect)?;
    let (declared, note) = unit.resolve(file, d.unit.as_ref())?;
    let rows = measurements_of(&d.table, file, declared.unit)?;
    Ok(Read {
        rows,
        declared,
        notes: note.into_iter().chain(d.notes).collect(),
    })
}

/// Reads a measurements file (standard input for `-`) as [`parse_measurements_as`].
pub fn read_measurements_as(
    path: &Path,
    unit: UnitFlag,
    dialect: &Dialect,
) -> Result<Read<Vec<Measurement>>, DataError> {
    let bytes = read_input(path)?;
    parse_measurements_as(&input_name(path), &bytes, unit, dialect)
}

/// The measurements of the rows of `t` (read from `file`) in `unit`.
fn measurements_of(t: &Table, file: &str, unit: LengthUnit) -> Result<Vec<Measurement>, DataError> {
    parse_rows(t, |row| {
        let weight = t.number(row, "weight", Some(1.0))?;
        if weight <= 0.0 {
            return Err(t.invalid(row, "weight", "must be positive"));
        }
        let id = match t.text(row, "id") {
            Some("") | None => None,
            Some(s) => Some(s.to_string()),
        };
        Ok(Measurement {
            tcp: vec3(t, row, ["x", "y", "z"], unit)?,
            q: vec3(t, row, ["q1", "q2", "q3"], unit)?,
            config: config_of(t, row)?,
            id,
            weight,
            origin: Some(Origin {
                file: file.to_string(),
                line: row.line(),
            }),
        })
    })
}

/// Reads a measurements file (standard input for `-`).
pub fn read_measurements(path: &Path) -> Result<Vec<Measurement>, DataError> {
    read_measurements_in(path, LengthUnit::Metre)
}

/// Reads a measurements file written in `unit` (standard input for `-`), lengths in metres.
pub fn read_measurements_in(path: &Path, unit: LengthUnit) -> Result<Vec<Measurement>, DataError> {
    let bytes = read_input(path)?;
    parse_measurements_in(&input_name(path), &bytes, unit)
}

/// The poses as CSV text with header `x,y,z,c1,c2,c3`.
pub fn write_poses(poses: &[PoseSpec]) -> String {
    let mut s = String::from("x,y,z,c1,c2,c3\n");
    for p in poses {
        let b = p.config.bits();
        // Writing to a String cannot fail.
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            p.tcp.x, p.tcp.y, p.tcp.z, b[0], b[1], b[2]
        );
    }
    s
}

/// Quotes a text field for CSV when it needs it (comma, quote, line end or outer spaces).
pub(crate) fn csv_text(s: &str) -> String {
    let needs = s.contains([',', '"', '\n', '\r']) || s.trim() != s;
    if needs {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The measurements as CSV text with header `x,y,z,q1,q2,q3,c1,c2,c3`, followed by `id` when
/// any measurement has one and `weight` when any weight differs from 1.
pub fn write_measurements(measurements: &[Measurement]) -> String {
    let with_id = measurements.iter().any(|m| m.id.is_some());
    let with_weight = measurements.iter().any(|m| m.weight != 1.0);
    let mut s = String::from("x,y,z,q1,q2,q3,c1,c2,c3");
    if with_id {
        s.push_str(",id");
    }
    if with_weight {
        s.push_str(",weight");
    }
    s.push('\n');
    for m in measurements {
        let b = m.config.bits();
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            m.tcp.x, m.tcp.y, m.tcp.z, m.q.x, m.q.y, m.q.z, b[0], b[1], b[2]
        );
        if with_id {
            let _ = write!(s, ",{}", csv_text(m.id.as_deref().unwrap_or("")));
        }
        if with_weight {
            let _ = write!(s, ",{}", m.weight);
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dialect::{ColumnMap, Dialect, UnitFlag};

    #[test]
    fn measurements_round_trip_exactly_with_ids_and_weights() {
        let c = Config::new([1, 0, 1]).unwrap();
        let mut a = Measurement::new(
            Vec3::new(1.0 / 3.0, -0.1, 1.2e-7),
            Vec3::new(0.5, 2.0f64.sqrt(), -1e-300),
            c,
        );
        a.id = Some("P, \"one\"".to_string());
        a.weight = 0.25;
        let b = Measurement::new(Vec3::new(1.4, 0.2, 1.1), Vec3::zeros(), Config::default());
        let text = write_measurements(&[a.clone(), b.clone()]);
        assert!(
            text.starts_with("x,y,z,q1,q2,q3,c1,c2,c3,id,weight\n"),
            "{text}"
        );
        let mut back = parse_measurements("m.csv", text.as_bytes()).unwrap();
        let lines: Vec<Option<u64>> = back
            .iter()
            .map(|m| m.origin.as_ref().map(|o| o.line))
            .collect();
        assert_eq!(lines, [Some(2), Some(3)]);
        assert_eq!(back[1].label(1), "m.csv:3: measurement 2");
        for m in back.iter_mut() {
            m.origin = None;
        }
        assert_eq!(back, vec![a, b]);
    }

    /// Measurements of seeded values, ids `P1..`, weights 0.5 or 1, mixed configurations.
    fn seeded(n: usize, seed: u64) -> Vec<Measurement> {
        let mut rng = crate::test_random::Stream::chacha8(seed);
        (0..n)
            .map(|k| {
                let mut v = || rng.uniform_in(-2.0, 2.0);
                let c = Config::new([(k % 2) as u8, 1, ((k / 2) % 2) as u8]).unwrap();
                let mut m = Measurement::new(Vec3::new(v(), v(), v()), Vec3::new(v(), v(), v()), c);
                m.id = Some(format!("P{}", k + 1));
                m.weight = if k % 3 == 0 { 0.5 } else { 1.0 };
                m
            })
            .collect()
    }

    #[test]
    fn other_software_s_headers_read_as_tau_s_own() {
        // 200 seeded files of random header forms (case, aliases, order, unit suffixes,
        // comments above and among the rows, tabs, columns tau does not read), each against
        // the same measurements written by `write_measurements` and read by tau's own reader.
        let mut rng = crate::test_random::Stream::chacha8(77);
        let mut pick = |options: &[&'static str]| {
            options[((rng.uniform() * options.len() as f64) as usize).min(options.len() - 1)]
        };
        let names: [&[&str]; 11] = [
            &["x", "X", " x "],
            &["y", "Y"],
            &["z", "Z"],
            &[
                "q1", "Q1", "Axis 1", "axis_1", "Cart1", "JOINT1", "rax_1", "Enc1", "j1",
            ],
            &[
                "q2", "Q2", "Axis 2", "axis_2", "Cart2", "JOINT2", "rax_2", "Enc2", "j2",
            ],
            &[
                "q3", "Q3", "Axis 3", "axis_3", "Cart3", "JOINT3", "rax_3", "Enc3", "j3",
            ],
            &["c1", "C1"],
            &["c2", "C2"],
            &["c3", "C3"],
            &[
                "id",
                "ID",
                "Point Name",
                "point_id",
                "Name",
                "Point",
                "POINT-ID",
                "pt",
            ],
            &["weight", "Weight", "WEIGHT"],
        ];
        for case in 0..200u64 {
            let want = seeded(1 + (case as usize * 7) % 40, case);
            let canonical =
                parse_measurements("m.csv", write_measurements(&want).as_bytes()).unwrap();
            let mm = pick(&["m", "mm"]) == "mm";
            let unit_by = pick(&["flag", "comment", "suffix"]);
            let tabs = pick(&[",", "\t"]) == "\t";
            let sep = if tabs { "\t" } else { "," };
            let mut cols: Vec<usize> = (0..11).collect();
            // Fisher-Yates with the seeded stream.
            for i in (1..cols.len()).rev() {
                let j = ((pick(&["0", "1", "2", "3", "4", "5", "6", "7", "8", "9"])
                    .parse::<usize>()
                    .unwrap()
                    * (i + 1))
                    / 10)
                    .min(i);
                cols.swap(i, j);
            }
            let extra = pick(&["", "time", "temp_c"]);
            let mut header: Vec<String> = cols
                .iter()
                .map(|&c| {
                    let n = pick(names[c]).to_string();
                    if mm && unit_by == "suffix" && c < 6 {
                        format!("{n} [mm]")
                    } else {
                        n
                    }
                })
                .collect();
            if !extra.is_empty() {
                header.push(extra.to_string());
            }
            let mut text = String::new();
            if pick(&["", "c"]) == "c" {
                text += "// exported by the test\n";
            }
            if mm && unit_by == "comment" {
                text += "# units: mm\n";
            }
            text += &header.join(sep);
            text += "\n";
            let unit = if mm {
                LengthUnit::Millimetre
            } else {
                LengthUnit::Metre
            };
            for (k, m) in want.iter().enumerate() {
                let b = m.config.bits();
                let v = [
                    unit.from_metres(m.tcp.x).to_string(),
                    unit.from_metres(m.tcp.y).to_string(),
                    unit.from_metres(m.tcp.z).to_string(),
                    unit.from_metres(m.q.x).to_string(),
                    unit.from_metres(m.q.y).to_string(),
                    unit.from_metres(m.q.z).to_string(),
                    b[0].to_string(),
                    b[1].to_string(),
                    b[2].to_string(),
                    m.id.clone().unwrap(),
                    m.weight.to_string(),
                ];
                let mut fields: Vec<String> = cols.iter().map(|&c| v[c].clone()).collect();
                if !extra.is_empty() {
                    fields.push(format!("10:00:{k:02}"));
                }
                text += &fields.join(sep);
                text += "\n";
                if k % 7 == 3 {
                    text += "  # a note among the rows\n";
                }
            }
            let flag = UnitFlag::new(
                (mm && unit_by == "flag").then_some(LengthUnit::Millimetre),
                "--units",
            );
            let read = parse_measurements_as("d.csv", text.as_bytes(), flag, &Dialect::default())
                .unwrap_or_else(|e| panic!("case {case}: {e}\n{text}"));
            assert_eq!(read.declared.unit, unit, "case {case}");
            assert_eq!(
                read.notes.iter().any(|n| n.contains("not read")),
                !extra.is_empty()
            );
            assert_eq!(read.rows.len(), canonical.len());
            for (a, b) in read.rows.iter().zip(&canonical) {
                assert_eq!(
                    (&a.id, a.weight, a.config),
                    (&b.id, b.weight, b.config),
                    "case {case}"
                );
                for (x, y) in a.tcp.iter().chain(&a.q).zip(b.tcp.iter().chain(&b.q)) {
                    // Exact in metres; through millimetre text within one rounding.
                    assert!(
                        (x - y).abs() <= 2.0 * f64::EPSILON * y.abs(),
                        "case {case}: {x} {y}"
                    );
                }
            }
            // Strict refuses the column tau does not read, as tau's own reader does.
            if !extra.is_empty() {
                let strict = Dialect {
                    strict: true,
                    ..Dialect::default()
                };
                let e = parse_measurements_as("d.csv", text.as_bytes(), flag, &strict).unwrap_err();
                assert!(
                    e.to_string().contains(&format!("unknown column `{extra}`")),
                    "{e}"
                );
            }
        }
    }

    #[test]
    fn dialect_headers_that_cannot_be_read_are_refused_with_the_line() {
        let read = |text: &str, map: &str| {
            let dialect = Dialect {
                columns: if map.is_empty() {
                    ColumnMap::default()
                } else {
                    map.parse().unwrap()
                },
                ..Dialect::default()
            };
            parse_measurements_as(
                "m.csv",
                text.as_bytes(),
                UnitFlag::new(None, "--units"),
                &dialect,
            )
            .map(|r| r.rows)
        };
        let row = "1,2,3,4,5,6";
        let cases = [
            (
                format!("// c\nx,y,z,Axis1,Cart1,q2,q3\n{row},7\n"),
                "",
                "m.csv:2: columns `Axis1` and `Cart1` would all be read as `q1`: say which one with --columns q1=\"Axis1\"",
            ),
            (
                format!("x,y,z,q1,q2,q3,X\n{row},7\n"),
                "",
                "m.csv:1: columns `x` and `X` would all be read as `x`: say which one with --columns x=\"x\"",
            ),
            (
                format!("x,y,z,q1,q2,q3\n{row}\n"),
                "q1=A1",
                "m.csv:1: --columns q1=A1: the header has no column `A1` (its columns are x, y, z, q1, q2, q3)",
            ),
            (
                format!("x [mm],y [m],z,q1,q2,q3\n{row}\n"),
                "",
                "m.csv:1: column `y [m]` says metres, but column `x [mm]` says millimetres; which is it?",
            ),
            (
                format!("# units: m\nx [mm],y,z,q1,q2,q3\n{row}\n"),
                "",
                "m.csv:2: column `x [mm]` says millimetres, but `# units: m` on line 1 says metres; which is it?",
            ),
            (
                format!("x [ft],y,z,q1,q2,q3\n{row}\n"),
                "",
                "m.csv:1: column `x [ft]`: unit of length \"ft\" is not one tau reads (m or mm)",
            ),
            (
                "x,y,z,q1,q2,q3,Point Name\n1,2,3,4,5,6,\"P1\"\n1,2,3,4,five,6,P2\n".to_string(),
                "",
                "m.csv:3: column `q2`: \"five\" is not a number",
            ),
            (
                "X,Y,Z,q1,q2,q3\n1,2,3,4,5,6\n1,2,,4,5,6\n".to_string(),
                "",
                "m.csv:3: column `Z (z)`: \"\" is empty",
            ),
            (
                "x\ty\tz\tq1\tq2\tq3\n1\t2\t3\t4\t5\n".to_string(),
                "",
                "m.csv:2: 5 fields, but the header has 6 columns (x,y,z,q1,q2,q3)",
            ),
        ];
        for (text, map, msg) in cases {
            let e = read(&text, map).unwrap_err();
            assert_eq!(e.to_string(), msg, "{text:?}");
        }
        // A map reads a header no alias knows, before names and aliases.
        let ms = read(
            "E,N,U,A,B,C,x\n1,2,3,4,5,6,9\n",
            "x=E,y=N,z=U,q1=A,q2=B,q3=C",
        )
        .unwrap();
        assert_eq!(
            (ms[0].tcp, ms[0].q),
            (Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0))
        );
    }

    #[test]
    fn millimetre_files_are_read_in_metres() {
        let text = "x,y,z,q1,q2,q3,weight\n1400,-200.5,1100,1000,1200,1100,2\n";
        let mm = parse_measurements_in("m.csv", text.as_bytes(), LengthUnit::Millimetre).unwrap();
        assert_eq!(mm[0].tcp, Vec3::new(1.4, -0.2005, 1.1));
        assert_eq!(mm[0].q, Vec3::new(1.0, 1.2, 1.1));
        assert_eq!(mm[0].weight, 2.0, "a weight is no length");
        let p =
            parse_pose_rows_in("p.csv", b"x,y,z\n1400,200,1100\n", LengthUnit::Millimetre).unwrap();
        assert_eq!(p.poses[0].tcp, Vec3::new(1.4, 0.2, 1.1));
        let m = parse_measurements("m.csv", text.as_bytes()).unwrap();
        assert_eq!(m[0].tcp.x, 1400.0, "metres by default");
    }

    #[test]
    fn plain_measurements_have_the_nine_columns() {
        let m = Measurement::new(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(4.0, 5.0, 6.0),
            Config::default(),
        );
        assert_eq!(
            write_measurements(&[m]),
            "x,y,z,q1,q2,q3,c1,c2,c3\n1,2,3,4,5,6,1,1,1\n"
        );
    }

    #[test]
    fn poses_round_trip_and_default_to_111() {
        let p = vec![
            PoseSpec::new(Vec3::new(0.1, 0.2, 0.3), Config::new([0, 1, 0]).unwrap()),
            PoseSpec::new(Vec3::new(1.0 / 7.0, 0.0, -2.5), Config::default()),
        ];
        assert_eq!(parse_poses("p.csv", write_poses(&p).as_bytes()).unwrap(), p);
        let q = parse_poses("p.csv", b"z,x,y\n3,1,2\n").unwrap();
        assert_eq!(
            q,
            vec![PoseSpec::new(Vec3::new(1.0, 2.0, 3.0), Config::default())]
        );
    }

    #[test]
    fn errors_name_file_line_column_and_value() {
        let cases: [(&str, &str); 5] = [
            (
                "x,y,z,q1,q2,q3\n1,2,3,4,5,6\n1,2,3,4,five,6\n",
                "m.csv:3: column `q2`: \"five\" is not a number",
            ),
            (
                "x,y,z,q1,q2,q3,weight\n1,2,3,4,5,6,0\n",
                "m.csv:2: column `weight`: \"0\" must be positive",
            ),
            (
                "x,y,z,q1,q2,q3,c3\n1,2,3,4,5,6,2\n",
                "m.csv:2: column `c3`: \"2\" is not a configuration bit (0 or 1)",
            ),
            (
                "x,y,z,q1,q3\n1,2,3,4,6\n",
                "m.csv:1: missing column `q2` (the columns are \
                 x,y,z,q1,q2,q3,[c1],[c2],[c3],[id],[weight])",
            ),
            (
                "x,y,z,q1,q2,q3\n1,2,3,4,5,NaN\n",
                "m.csv:2: column `q3`: \"NaN\" is not a finite number",
            ),
        ];
        for (text, msg) in cases {
            let e = parse_measurements("m.csv", text.as_bytes()).unwrap_err();
            assert_eq!(e.to_string(), msg, "{text:?}");
        }
        let e = parse_poses("p.csv", b"x,y,z,q1\n1,2,3,4\n").unwrap_err();
        assert!(
            e.to_string().starts_with("p.csv:1: unknown column `q1`"),
            "{e}"
        );
    }

    #[test]
    fn the_first_bad_row_is_the_error_when_rows_are_parsed_in_parallel() {
        let mut text = String::from("x,y,z,q1,q2,q3\n");
        for k in 0..20_000 {
            let q2 = match k {
                7_000 => "five".to_string(),
                19_000 => "NaN".to_string(),
                _ => k.to_string(),
            };
            text += &format!("1,2,3,4,{q2},6\n");
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let e = pool.install(|| parse_measurements("m.csv", text.as_bytes()).unwrap_err());
        assert_eq!(
            e.to_string(),
            "m.csv:7002: column `q2`: \"five\" is not a number"
        );
    }

    #[test]
    fn reading_a_missing_file_names_it() {
        let e = read_measurements(Path::new("/nonexistent/m.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("/nonexistent/m.csv: cannot read"),
            "{e}"
        );
    }
}
