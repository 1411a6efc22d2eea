//! A measurement session as it comes off the shop floor: the laser tracker's export and the
//! controller's encoder log, two files joined by the point id into one measurements file.
//!
//! - A **tracker export** has header `id,x,y,z` and any further columns (time, temperature,
//!   ...), which are kept out of the join and ignored; `x,y,z` is the reflector's centre in
//!   the file's unit.
//! - A **controller log** has header `id,q1,q2,q3[,c1,c2,c3]`: the encoder readings in the
//!   file's unit and the configuration bits (default `1,1,1`); other columns are refused.
//!
//! [`merge`] joins them by `id`, in any row order, in linear time (a hash map of the tracker's
//! ids). An id in one file only, an id repeated within a file, an empty id and every field that
//! does not parse are errors naming file, line and value. The measurements come in the
//! controller log's order, carry their id (so every later message names the point the operator
//! recorded) and the tracker row as their origin.

use crate::dialect::{Dialect, UnitFlag, parse_table};
use crate::ids::{IdRule, join};
use crate::measurement::{
    ID_ALIASES, Measurement, Origin, Q1_ALIASES, Q2_ALIASES, Q3_ALIASES, Read, config_of, csv_text,
    parse_rows, vec3,
};
use crate::sa_ascii::{looks_like_point_list, parse_point_export, uncertainty_weights};
use crate::screen::{check_reading_units, check_tcp_spread};
use crate::table::{Column, DataError, Row, Table, UnknownColumns, input_name, read_input};
use crate::units::LengthUnit;
use std::collections::HashMap;
use std::fmt;
use std::path::Path;
use tau_kin::{Config, Machine, Vec3};

/// The columns of a tracker export that tau reads (others are ignored).
pub const TRACKER_COLUMNS: [Column; 4] = [
    Column::required("id").or(&ID_ALIASES),
    Column::required("x"),
    Column::required("y"),
    Column::required("z"),
];

/// The columns of a controller log.
pub const CONTROLLER_COLUMNS: [Column; 7] = [
    Column::required("id").or(&ID_ALIASES),
    Column::required("q1").or(&Q1_ALIASES),
    Column::required("q2").or(&Q2_ALIASES),
    Column::required("q3").or(&Q3_ALIASES),
    Column::optional("c1"),
    Column::optional("c2"),
    Column::optional("c3"),
];

/// One point of a tracker export: the reflector's centre, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerPoint {
    /// The point's id.
    pub id: String,
    /// The reflector's centre, metres.
    pub tcp: Vec3,
    /// The weight of the point's measurement: 1, or from the uncertainties of a point export
    /// (see [`crate::sa_ascii`]).
    pub weight: f64,
    /// Where the row was read.
    pub origin: Origin,
}

/// The form of a tracker export.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackerFormat {
    /// CSV with a header (`id,x,y,z` and the forms of [`Dialect`]).
    Csv,
    /// The metrology software's ASCII point export, `Collection::Group::Target x y z`.
    SaAscii,
}

impl TrackerFormat {
    /// Every form, in the order offered.
    pub const ALL: [TrackerFormat; 2] = [TrackerFormat::Csv, TrackerFormat::SaAscii];

    /// The name on the command line: `csv` or `sa-ascii`.
    pub fn as_str(self) -> &'static str {
        match self {
            TrackerFormat::Csv => "csv",
            TrackerFormat::SaAscii => "sa-ascii",
        }
    }
}

impl std::str::FromStr for TrackerFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<TrackerFormat, String> {
        TrackerFormat::ALL
            .into_iter()
            .find(|f| f.as_str() == s)
            .ok_or_else(|| format!("unknown tracker format {s:?}: expected csv or sa-ascii"))
    }
}

/// One row of a controller log: the encoder readings of a point, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct EncoderRow {
    /// The point's id.
    pub id: String,
    /// Encoder readings, metres.
    pub q: Vec3,
    /// Configuration bits.
    pub config: Config,
    /// Where the row was read.
    pub origin: Origin,
}

/// An id and where it stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdAt {
    /// The id.
    pub id: String,
    /// Its row.
    pub origin: Origin,
}

/// Why two files of a session cannot be merged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// A file cannot be read, or a row of it does not parse.
    #[error(transparent)]
    Data(#[from] DataError),
    /// An id the `--id-pattern` does not match.
    #[error("{at}: id `{id}` does not match --id-pattern '{pattern}'")]
    IdNoMatch {
        /// The id.
        id: String,
        /// Its row.
        at: Origin,
        /// The pattern.
        pattern: String,
    },
    /// Two ids of one file give one key under the `--id-pattern`.
    #[error(
        "{at}: id `{id}` reads as `{key}` under --id-pattern '{pattern}', as line {}'s `{}` \
         does; every point needs a key of its own",
        first.origin.line,
        first.id
    )]
    SameKey {
        /// The second id.
        id: String,
        /// The key both give.
        key: String,
        /// The second row.
        at: Origin,
        /// The first id and its row.
        first: Box<IdAt>,
        /// The pattern.
        pattern: String,
    },
    /// An id stands on two rows of one file.
    #[error(
        "{at}: id `{id}` appears twice in the file (first on line {first_line}); every point \
         needs an id of its own"
    )]
    RepeatedId {
        /// The id.
        id: String,
        /// The second row with it.
        at: Origin,
        /// The line of the first.
        first_line: u64,
    },
    /// Ids found in one file only.
    #[error("{}{hint}", unmatched_message(.tracker_file, .encoder_file, .tracker_only, .encoder_only))]
    Unmatched {
        /// The first ids of each file side by side and the pattern that would join them,
        /// where no id is shared or a pattern joins them all; else empty.
        hint: String,
        /// The tracker export, as messages name it.
        tracker_file: String,
        /// The controller log, as messages name it.
        encoder_file: String,
        /// Tracker points without encoder readings, in file order.
        tracker_only: Vec<IdAt>,
        /// Encoder rows without a tracker point, in file order.
        encoder_only: Vec<IdAt>,
    },
}

/// How many ids of each side a message lists before "and N more".
const LISTED: usize = 5;

fn unmatched_message(
    tracker_file: &str,
    encoder_file: &str,
    tracker_only: &[IdAt],
    encoder_only: &[IdAt],
) -> String {
    let side = |ids: &[IdAt], other: &str| -> Option<String> {
        if ids.is_empty() {
            return None;
        }
        let mut parts: Vec<String> = ids
            .iter()
            .take(LISTED)
            .map(|i| format!("{}: id `{}` has no row in {other}", i.origin, i.id))
            .collect();
        if ids.len() > LISTED {
            parts.push(format!("and {} more", ids.len() - LISTED));
        }
        Some(parts.join("; "))
    };
    let n = tracker_only.len() + encoder_only.len();
    let sides: Vec<String> = [
        side(tracker_only, encoder_file),
        side(encoder_only, tracker_file),
    ]
    .into_iter()
    .flatten()
    .collect();
    format!(
        "{n} point id{} in one file only, nothing merged: {}",
        if n == 1 { "" } else { "s" },
        sides.join("; ")
    )
}

fn origin(t: &Table, row: &Row) -> Origin {
    Origin {
        file: t.file().to_string(),
        line: row.line(),
    }
}

fn id_of(t: &Table, row: &Row) -> Result<String, DataError> {
    match t.text(row, "id") {
        Some(s) if !s.is_empty() => Ok(s.to_string()),
        _ => Err(t.invalid(row, "id", "is empty: every row needs the id of its point")),
    }
}

/// Parses a tracker export's bytes written in `unit` (`file` names it in messages).
pub fn parse_tracker_export(
    file: &str,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<Vec<TrackerPoint>, DataError> {
    let t = Table::parse_with(file, bytes, &TRACKER_COLUMNS, UnknownColumns::Ignore)?;
    tracker_points(&t, unit)
}

fn tracker_points(t: &Table, unit: LengthUnit) -> Result<Vec<TrackerPoint>, DataError> {
    parse_rows(t, |row| {
        Ok(TrackerPoint {
            id: id_of(t, row)?,
            tcp: vec3(t, row, ["x", "y", "z"], unit)?,
            weight: 1.0,
            origin: origin(t, row),
        })
    })
}

/// How a tracker export is read beyond its header: its form and whether a point export's
/// uncertainties weigh the points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrackerForm {
    /// The form; `None`: as the file's form says.
    pub format: Option<TrackerFormat>,
    /// Whether a point export's uncertainties set the weights (else every point weighs 1).
    pub weigh: bool,
}

impl Default for TrackerForm {
    fn default() -> TrackerForm {
        TrackerForm {
            format: None,
            weigh: true,
        }
    }
}

/// Parses a tracker export's bytes as other software writes them: a CSV read by `dialect`,
/// or the metrology software's ASCII point export ([`crate::sa_ascii`]), as `form.format`
/// says or, where it is `None`, as the file's form says. In the unit of `unit`'s flag, else
/// the file's own, else metres.
pub fn parse_tracker_export_as(
    file: &str,
    bytes: &[u8],
    unit: UnitFlag,
    dialect: &Dialect,
    form: TrackerForm,
) -> Result<Read<Vec<TrackerPoint>>, DataError> {
    let format = form.format.unwrap_or(if looks_like_point_list(bytes) {
        TrackerFormat::SaAscii
    } else {
        TrackerFormat::Csv
    });
    if format == TrackerFormat::Csv {
        let d = parse_table(file, bytes, &TRACKER_COLUMNS, dialect)?;
        let (declared, note) = unit.resolve(file, d.unit.as_ref())?;
        return Ok(Read {
            rows: tracker_points(&d.table, declared.unit)?,
            declared,
            notes: note.into_iter().chain(d.notes).collect(),
        });
    }
    if let Some((key, value)) = dialect.columns.pairs().first() {
        return Err(DataError::Header {
            file: file.to_string(),
            line: 1,
            message: format!(
                "{} {key}={value}: a point export has no header to map (its lines are `Name x \
                 y z [uncertainty] [...]`); drop the flag",
                dialect.flag
            ),
        });
    }
    let e = parse_point_export(file, bytes)?;
    let (declared, note) = unit.resolve(file, e.unit.as_ref())?;
    let line_error = |line: u64, message: String| DataError::Line {
        file: file.to_string(),
        line,
        message,
    };
    if dialect.strict
        && let Some(p) = e.points.iter().find(|p| p.extra > 0)
    {
        return Err(line_error(
            p.line,
            format!(
                "{} fields after x y z and the uncertainty, which tau does not read (refused \
                 with --strict)",
                p.extra
            ),
        ));
    }
    let with_sigma = e.points.iter().filter(|p| p.sigma.is_some()).count();
    let weights = if with_sigma == 0 || !form.weigh {
        None
    } else {
        if let (Some(a), Some(b)) = (
            e.points.iter().find(|p| p.sigma.is_some()),
            e.points.iter().find(|p| p.sigma.is_none()),
        ) {
            return Err(line_error(
                b.line,
                format!(
                    "no uncertainty after x y z, but line {} has one: give every point's or none",
                    a.line
                ),
            ));
        }
        let sigma: Vec<f64> = e.points.iter().map(|p| p.sigma.unwrap_or(0.0)).collect();
        match uncertainty_weights(&sigma) {
            Ok(w) => w,
            Err(i) => {
                let p = &e.points[i];
                return Err(DataError::Field {
                    file: file.to_string(),
                    line: p.line,
                    column: "uncertainty".to_string(),
                    value: p.sigma.unwrap_or(0.0).to_string(),
                    reason: "is zero, but other points have one: a point measured without \
                             error cannot be weighed"
                        .to_string(),
                });
            }
        }
    };
    let mut notes: Vec<String> = note.into_iter().collect();
    let mut said = vec![format!("{} points", e.points.len())];
    if let Some(v) = &e.version {
        said.push(format!("version {v}"));
    }
    if let Some(f) = &e.frame {
        said.push(format!("frame `{f}`"));
    }
    let grouped = e.points.iter().any(|p| p.name != p.id);
    let mut how = Vec::new();
    if grouped {
        how.push("the id is each name's last `::` part".to_string());
    }
    match &weights {
        Some(_) => how.push(
            "each point's uncertainty sets its weight (1/sigma^2, scaled to a mean of 1)"
                .to_string(),
        ),
        None if with_sigma > 0 && !form.weigh => {
            how.push("the uncertainties not used (--ignore-uncertainty): weights 1".to_string())
        }
        None if with_sigma > 0 => {
            how.push("the uncertainties are all 0 (not computed): weights 1".to_string())
        }
        None => {}
    }
    if e.points.iter().any(|p| p.extra > 0) {
        how.push("fields after those (time stamps, comments) not read".to_string());
    }
    notes.push(format!(
        "{file}: read as a metrology-software ASCII point export ({}){}",
        said.join(", "),
        if how.is_empty() {
            String::new()
        } else {
            format!("; {}", how.join("; "))
        }
    ));
    let rows = e
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| TrackerPoint {
            id: p.id.clone(),
            tcp: Vec3::from(p.xyz.map(|v| declared.unit.to_metres(v))),
            weight: weights.as_ref().map_or(1.0, |w| w[i]),
            origin: Origin {
                file: file.to_string(),
                line: p.line,
            },
        })
        .collect();
    Ok(Read {
        rows,
        declared,
        notes,
    })
}

/// Reads a tracker export written in `unit` (standard input for `-`).
pub fn read_tracker_export(path: &Path, unit: LengthUnit) -> Result<Vec<TrackerPoint>, DataError> {
    let bytes = read_input(path)?;
    parse_tracker_export(&input_name(path), &bytes, unit)
}

/// Parses a controller log's bytes written in `unit` (`file` names it in messages).
pub fn parse_controller_log(
    file: &str,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<Vec<EncoderRow>, DataError> {
    let t = Table::parse(file, bytes, &CONTROLLER_COLUMNS)?;
    encoder_rows(&t, unit)
}

fn encoder_rows(t: &Table, unit: LengthUnit) -> Result<Vec<EncoderRow>, DataError> {
    parse_rows(t, |row| {
        Ok(EncoderRow {
            id: id_of(t, row)?,
            q: vec3(t, row, ["q1", "q2", "q3"], unit)?,
            config: config_of(t, row)?,
            origin: origin(t, row),
        })
    })
}

/// Parses a controller log's bytes as other software writes them ([`Dialect`]), in the unit
/// of `unit`'s flag, else the file's own, else metres.
pub fn parse_controller_log_as(
    file: &str,
    bytes: &[u8],
    unit: UnitFlag,
    dialect: &Dialect,
) -> Result<Read<Vec<EncoderRow>>, DataError> {
    let d = parse_table(file, bytes, &CONTROLLER_COLUMNS, dialect)?;
    let (declared, note) = unit.resolve(file, d.unit.as_ref())?;
    Ok(Read {
        rows: encoder_rows(&d.table, declared.unit)?,
        declared,
        notes: note.into_iter().chain(d.notes).collect(),
    })
}

/// Reads a controller log written in `unit` (standard input for `-`).
pub fn read_controller_log(path: &Path, unit: LengthUnit) -> Result<Vec<EncoderRow>, DataError> {
    let bytes = read_input(path)?;
    parse_controller_log(&input_name(path), &bytes, unit)
}

/// The rows of each id, refusing an id on two rows.
fn index<'a>(
    rows: impl Iterator<Item = (&'a str, &'a Origin)>,
) -> Result<HashMap<&'a str, &'a Origin>, SessionError> {
    let mut seen: HashMap<&str, &Origin> = HashMap::new();
    for (id, at) in rows {
        if let Some(first) = seen.insert(id, at) {
            return Err(SessionError::RepeatedId {
                id: id.to_string(),
                at: at.clone(),
                first_line: first.line,
            });
        }
    }
    Ok(seen)
}

/// Joins a tracker export and a controller log by id (see the module docs): one measurement
/// per point, in the controller log's order, with the id and the tracker row as its origin.
/// `tracker_file` and `encoder_file` name the files in messages (they matter only where one
/// file is empty).
pub fn merge(
    tracker: &[TrackerPoint],
    encoders: &[EncoderRow],
    tracker_file: &str,
    encoder_file: &str,
) -> Result<Vec<Measurement>, SessionError> {
    Ok(merge_by(
        tracker,
        encoders,
        tracker_file,
        encoder_file,
        &IdRule::exact(),
    )?
    .0)
}

/// Refuses two ids of one side that give one key under `rule`'s pattern.
fn distinct_keys<'a>(
    ids: impl Iterator<Item = (&'a str, &'a Origin)>,
    rule: &IdRule,
) -> Result<(), SessionError> {
    let Some(pattern) = rule.source() else {
        return Ok(());
    };
    let mut seen: HashMap<&str, (&str, &Origin)> = HashMap::new();
    for (id, at) in ids {
        let Some(key) = rule.key(id) else {
            return Err(SessionError::IdNoMatch {
                id: id.to_string(),
                at: at.clone(),
                pattern: pattern.to_string(),
            });
        };
        if let Some((first, first_at)) = seen.insert(key, (id, at)) {
            return Err(SessionError::SameKey {
                id: id.to_string(),
                key: key.to_string(),
                at: at.clone(),
                first: Box::new(IdAt {
                    id: first.to_string(),
                    origin: first_at.clone(),
                }),
                pattern: pattern.to_string(),
            });
        }
    }
    Ok(())
}

/// [`merge`] with the ids joined by `rule` ([`crate::ids`]), and the note of how they were
/// joined where it was not as they are.
pub fn merge_by(
    tracker: &[TrackerPoint],
    encoders: &[EncoderRow],
    tracker_file: &str,
    encoder_file: &str,
    rule: &IdRule,
) -> Result<(Vec<Measurement>, Option<String>), SessionError> {
    index(tracker.iter().map(|p| (p.id.as_str(), &p.origin)))?;
    index(encoders.iter().map(|r| (r.id.as_str(), &r.origin)))?;
    distinct_keys(tracker.iter().map(|p| (p.id.as_str(), &p.origin)), rule)?;
    distinct_keys(encoders.iter().map(|r| (r.id.as_str(), &r.origin)), rule)?;
    let file_of = |rows: Option<&Origin>, given: &str| {
        rows.map_or_else(|| given.to_string(), |o| o.file.clone())
    };
    let tracker_file = file_of(tracker.first().map(|p| &p.origin), tracker_file);
    let encoder_file = file_of(encoders.first().map(|r| &r.origin), encoder_file);
    let tids: Vec<&str> = tracker.iter().map(|p| p.id.as_str()).collect();
    let eids: Vec<&str> = encoders.iter().map(|r| r.id.as_str()).collect();
    let joined = join(&tids, &eids, rule, [&tracker_file, &encoder_file]);
    let hint = match joined {
        Ok(j) => {
            let ms = encoders
                .iter()
                .zip(&j.tracker_of)
                .map(|(r, &i)| {
                    let p = &tracker[i];
                    let mut m = Measurement::new(p.tcp, r.q, r.config);
                    m.id = Some(r.id.clone());
                    m.weight = p.weight;
                    m.origin = Some(p.origin.clone());
                    m
                })
                .collect();
            return Ok((ms, j.note));
        }
        Err(h) => h,
    };
    // The ids as they are (through the pattern) that have no partner, listed with their rows.
    let key = |id: &str| rule.key(id).unwrap_or(id).to_string();
    let tkeys: std::collections::HashSet<String> = tids.iter().map(|i| key(i)).collect();
    let ekeys: std::collections::HashSet<String> = eids.iter().map(|i| key(i)).collect();
    let tracker_only: Vec<IdAt> = tracker
        .iter()
        .filter(|p| !ekeys.contains(&key(&p.id)))
        .map(|p| IdAt {
            id: p.id.clone(),
            origin: p.origin.clone(),
        })
        .collect();
    let encoder_only: Vec<IdAt> = encoders
        .iter()
        .filter(|r| !tkeys.contains(&key(&r.id)))
        .map(|r| IdAt {
            id: r.id.clone(),
            origin: r.origin.clone(),
        })
        .collect();
    // Side by side where nothing is shared or a pattern joins them all: a different way of
    // writing ids, not points missing from one file.
    let shared = tracker.len() - tracker_only.len();
    let offers = hint.contains("--id-pattern '");
    Err(SessionError::Unmatched {
        hint: if shared == 0 || offers {
            hint
        } else {
            String::new()
        },
        tracker_file,
        encoder_file,
        tracker_only,
        encoder_only,
    })
}

/// One file of a session: where it is, its unit flag and how it is read.
#[derive(Clone, Copy, Debug)]
pub struct SessionFile<'a> {
    /// The file (`-`: standard input).
    pub path: &'a Path,
    /// Its unit flag (the unit given, if any, and the flag's name).
    pub unit: UnitFlag,
    /// How its header is read.
    pub dialect: &'a Dialect,
}

/// How `tau measurements merge` reads the tracker export and joins the ids.
#[derive(Clone, Debug, Default)]
pub struct MergeOptions {
    /// The tracker export's form, and whether a point export's uncertainties weigh.
    pub tracker_form: TrackerForm,
    /// How ids are joined.
    pub ids: IdRule,
}

/// The measurements of a session, with the notes for the user (units from the files, columns
/// passed over, how ids were joined).
#[derive(Clone, Debug)]
pub struct Merged {
    /// The measurements, metres, in the controller log's order.
    pub measurements: Vec<Measurement>,
    /// One-line notes.
    pub notes: Vec<String>,
}

fn no_rows(file: &str) -> SessionError {
    SessionError::Data(DataError::TooFewRows {
        file: file.to_string(),
        found: 0,
        needed: 1,
        why: String::new(),
    })
}

/// Reads a tracker export and a controller log in their declared units, refuses values the
/// unit cannot explain on `machine` (the tracker's by the spread of its points,
/// [`check_tcp_spread`]; the encoders' by [`check_reading_units`]) and an empty file, and
/// joins them ([`merge_by`]): what `tau measurements merge` does before writing.
pub fn merge_files(
    machine: &Machine,
    tracker: SessionFile,
    encoders: SessionFile,
    options: &MergeOptions,
) -> Result<Merged, SessionError> {
    let (tracker_name, encoder_name) = (input_name(tracker.path), input_name(encoders.path));
    let bytes = read_input(tracker.path)?;
    let points = parse_tracker_export_as(
        &tracker_name,
        &bytes,
        tracker.unit,
        tracker.dialect,
        options.tracker_form,
    )?;
    if points.rows.is_empty() {
        return Err(no_rows(&tracker_name));
    }
    let bytes = read_input(encoders.path)?;
    let rows = parse_controller_log_as(&encoder_name, &bytes, encoders.unit, encoders.dialect)?;
    if rows.rows.is_empty() {
        return Err(no_rows(&encoder_name));
    }
    let located: Vec<_> = points
        .rows
        .iter()
        .map(|p| (p.tcp, Some(p.origin.clone())))
        .collect();
    check_tcp_spread(machine, &located, &points.declared)?;
    let located: Vec<_> = rows
        .rows
        .iter()
        .map(|r| (r.q, Some(r.origin.clone())))
        .collect();
    check_reading_units(machine, &located, &rows.declared)?;
    let (measurements, note) = merge_by(
        &points.rows,
        &rows.rows,
        &tracker_name,
        &encoder_name,
        &options.ids,
    )?;
    let notes = points
        .notes
        .into_iter()
        .chain(rows.notes)
        .chain(note)
        .collect();
    Ok(Merged {
        measurements,
        notes,
    })
}

/// The id of measurement `index` (0-based) in a session file: its own, else `P1`, `P2`, ...
fn session_id(m: &Measurement, index: usize) -> String {
    m.id.clone().unwrap_or_else(|| format!("P{}", index + 1))
}

/// The measurements' TCP positions as a tracker export in `unit`: header `id,x,y,z`, ids as in
/// [`write_controller_log`] (the measurement's own, else `P1`, `P2`, ...).
pub fn write_tracker_export(measurements: &[Measurement], unit: LengthUnit) -> String {
    let mut s = String::from("id,x,y,z\n");
    for (i, m) in measurements.iter().enumerate() {
        let t = m.tcp.map(|v| unit.from_metres(v));
        s += &format!("{},{},{},{}\n", csv_text(&session_id(m, i)), t.x, t.y, t.z);
    }
    s
}

/// The measurements' encoder readings as a controller log in `unit`: header
/// `id,q1,q2,q3,c1,c2,c3`, ids as in [`write_tracker_export`].
pub fn write_controller_log(measurements: &[Measurement], unit: LengthUnit) -> String {
    let mut s = String::from("id,q1,q2,q3,c1,c2,c3\n");
    for (i, m) in measurements.iter().enumerate() {
        let q = m.q.map(|v| unit.from_metres(v));
        let b = m.config.bits();
        s += &format!(
            "{},{},{},{},{},{},{}\n",
            csv_text(&session_id(m, i)),
            q.x,
            q.y,
            q.z,
            b[0],
            b[1],
            b[2]
        );
    }
    s
}

impl fmt::Display for IdAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: id `{}`", self.origin, self.id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dialect::{Dialect, UnitFlag};
    use crate::measurement::{parse_measurements, write_measurements};
    use crate::test_random::Stream;

    /// Fisher-Yates with the seeded stream.
    fn shuffle<T>(v: &mut [T], rng: &mut Stream) {
        for i in (1..v.len()).rev() {
            let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
            v.swap(i, j);
        }
    }

    const T: &str = "id,time,x,y,z,temp_c\n\
                     P1,10:00:01,1400,200,1100,20.1\n\
                     P2,10:00:09,1500.5,-100,1200,20.2\n\
                     P3,10:00:17,1600,0,1000.25,20.2\n";
    const E: &str =
        "id,q1,q2,q3,c1,c2,c3\nP3,1.6,1.7,1.8,1,0,1\nP1,1,1.1,1.2,1,1,1\nP2,1.3,1.4,1.5,0,1,1\n";

    fn both(t: &str, e: &str) -> Result<Vec<Measurement>, SessionError> {
        let tracker = parse_tracker_export("T.csv", t.as_bytes(), LengthUnit::Millimetre)?;
        let encoders = parse_controller_log("E.csv", e.as_bytes(), LengthUnit::Metre)?;
        merge(&tracker, &encoders, "T.csv", "E.csv")
    }

    #[test]
    fn merges_by_id_in_the_controller_log_s_order_with_extra_columns_ignored() {
        let ms = both(T, E).unwrap();
        let ids: Vec<&str> = ms.iter().map(|m| m.id.as_deref().unwrap()).collect();
        assert_eq!(ids, ["P3", "P1", "P2"]);
        assert_eq!(ms[0].tcp, Vec3::new(1.6, 0.0, 1.00025));
        assert_eq!(ms[0].q, Vec3::new(1.6, 1.7, 1.8));
        assert_eq!(ms[0].config.bits(), [1, 0, 1]);
        assert_eq!(ms[2].tcp, Vec3::new(1.5005, -0.1, 1.2));
        assert_eq!(ms[2].config.bits(), [0, 1, 1]);
        assert_eq!(ms[1].origin.as_ref().unwrap().to_string(), "T.csv:2");
        // The merged file keeps the ids and reads back to the same measurements.
        let text = write_measurements(&ms);
        let back = parse_measurements("M.csv", text.as_bytes()).unwrap();
        for (a, b) in ms.iter().zip(&back) {
            assert_eq!((a.tcp, a.q, a.config, &a.id), (b.tcp, b.q, b.config, &b.id));
        }
    }

    #[test]
    fn shuffled_sessions_merge_to_the_same_measurements() {
        // 40 seeded sessions of 1..300 points, both files shuffled independently: every
        // measurement is the point's own tracker row and encoder row, in the log's order.
        let mut rng = Stream::chacha8(13);
        for _ in 0..40 {
            let n = 1 + (rng.uniform() * 299.0) as usize;
            let mut tracker: Vec<(String, [f64; 3])> = (0..n)
                .map(|k| {
                    let p = [0.0; 3].map(|_: f64| rng.uniform_in(-2000.0, 2000.0));
                    (format!("pt-{k}"), p)
                })
                .collect();
            let q_of = |k: usize| [k as f64 * 0.001, 1.0 + k as f64 * 1e-4, -0.5];
            let mut log: Vec<usize> = (0..n).collect();
            shuffle(&mut tracker, &mut rng);
            shuffle(&mut log, &mut rng);
            let mut t = String::from("x,note,id,z,y\n");
            for (id, p) in &tracker {
                t += &format!("{},\"a, b\",{id},{},{}\n", p[0], p[2], p[1]);
            }
            let mut e = String::from("q3,id,q1,q2\n");
            for &k in &log {
                let q = q_of(k);
                e += &format!("{},pt-{k},{},{}\n", q[2], q[0], q[1]);
            }
            let ms = both(&t, &e).unwrap();
            assert_eq!(ms.len(), n);
            for (m, &k) in ms.iter().zip(&log) {
                let id = format!("pt-{k}");
                assert_eq!(m.id.as_deref(), Some(id.as_str()));
                let p = tracker.iter().find(|(i, _)| *i == id).unwrap().1;
                assert_eq!(m.tcp, Vec3::from(p.map(|v| v / 1e3)));
                assert_eq!(m.q, Vec3::from(q_of(k)));
            }
        }
    }

    #[test]
    fn written_sessions_read_back_and_merge_to_the_measurements() {
        // Positions and readings through millimetres and back: within one rounding of the
        // metres (x * 1e3 then / 1e3 is off by at most an ulp), ids and bits exact.
        let mut rng = Stream::chacha8(5);
        let ms: Vec<Measurement> = (0..200)
            .map(|k| {
                let v = |rng: &mut Stream| {
                    Vec3::new(rng.uniform_in(0.5, 2.0), rng.uniform_in(-0.2, 0.5), 1.1)
                };
                let c = Config::new([(k % 2) as u8, 1, ((k / 2) % 2) as u8]).unwrap();
                let mut m = Measurement::new(v(&mut rng), v(&mut rng), c);
                if k % 3 == 0 {
                    m.id = Some(format!("pt, {k}"));
                }
                m
            })
            .collect();
        let mm = LengthUnit::Millimetre;
        let t =
            parse_tracker_export("T.csv", write_tracker_export(&ms, mm).as_bytes(), mm).unwrap();
        let e =
            parse_controller_log("E.csv", write_controller_log(&ms, mm).as_bytes(), mm).unwrap();
        let back = merge(&t, &e, "T.csv", "E.csv").unwrap();
        for (k, (a, b)) in ms.iter().zip(&back).enumerate() {
            let id = a.id.clone().unwrap_or(format!("P{}", k + 1));
            assert_eq!(b.id.as_deref(), Some(id.as_str()));
            assert_eq!(a.config, b.config);
            for (x, y) in a.tcp.iter().chain(&a.q).zip(b.tcp.iter().chain(&b.q)) {
                assert!((x - y).abs() <= f64::EPSILON * x.abs(), "{x} {y}");
            }
        }
    }

    #[test]
    fn ids_in_one_file_only_are_named_with_file_and_line() {
        let e = "id,q1,q2,q3\nP1,1,1.1,1.2\nP9,1,1,1\nP2,1.3,1.4,1.5\n";
        let err = both(T, e).unwrap_err().to_string();
        assert_eq!(
            err,
            "2 point ids in one file only, nothing merged: T.csv:4: id `P3` has no row in \
             E.csv; E.csv:3: id `P9` has no row in T.csv"
        );
        let many: String = (0..8).map(|k| format!("X{k},1,1,1\n")).collect();
        let err = both(T, &format!("id,q1,q2,q3\n{many}"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("11 point ids in one file only"), "{err}");
        assert!(
            err.contains("T.csv:2: id `P1` has no row in E.csv"),
            "{err}"
        );
        assert!(
            err.contains("E.csv:6: id `X4` has no row in T.csv; and 3 more"),
            "{err}"
        );
    }

    #[test]
    fn repeated_and_empty_ids_and_bad_fields_are_named() {
        let t = format!("{T}P2,10:01,1,2,3,20\n");
        assert_eq!(
            both(&t, E).unwrap_err().to_string(),
            "T.csv:5: id `P2` appears twice in the file (first on line 3); every point needs \
             an id of its own"
        );
        let e = format!("{E}P1,1,1,1,1,1,1\n");
        assert_eq!(
            both(T, &e).unwrap_err().to_string(),
            "E.csv:5: id `P1` appears twice in the file (first on line 3); every point needs \
             an id of its own"
        );
        let cases = [
            (
                "id,x,y,z\nP1,1400,,1100\n",
                E,
                "T.csv:2: column `y`: \"\" is empty",
            ),
            (
                "id,x,y,z,time\nP1,1400,200\n",
                E,
                "T.csv:2: 3 fields, but the header has 5 columns (id,x,y,z,time)",
            ),
            (
                "id,x,y\nP1,1400,200\n",
                E,
                "T.csv:1: missing column `z` (the columns are id,x,y,z)",
            ),
            (
                "id,x,y,z\n,1400,200,1100\n",
                E,
                "T.csv:2: column `id`: \"\" is empty: every row needs the id of its point",
            ),
            (
                T,
                "id,q1,q2,q3\nP1,1,1.1,one\n",
                "E.csv:2: column `q3`: \"one\" is not a number",
            ),
            (
                T,
                "id,q1,q2,q3,time\nP1,1,1,1,0\n",
                "E.csv:1: unknown column `time` (the columns are id,q1,q2,q3,[c1],[c2],[c3])",
            ),
        ];
        for (t, e, msg) in cases {
            assert_eq!(both(t, e).unwrap_err().to_string(), msg, "{t:?} {e:?}");
        }
    }

    fn tracker_as(text: &str) -> Result<Read<Vec<TrackerPoint>>, DataError> {
        let unit = UnitFlag::new(None, "--tracker-units");
        parse_tracker_export_as(
            "T.txt",
            text.as_bytes(),
            unit,
            &Dialect::new("--tracker-columns"),
            TrackerForm::default(),
        )
    }

    #[test]
    fn a_pattern_keys_the_ids_and_refuses_what_it_does_not_match_or_merges() {
        let t = tracker_as("id,x,y,z\nA::P1,1,2,3\nB::P1,1,2,3\nC::P2,1,2,3\n")
            .unwrap()
            .rows;
        let unit = UnitFlag::new(None, "--encoder-units");
        let e = parse_controller_log_as(
            "E.csv",
            b"id,q1,q2,q3\nP1,1,1,1\nP2,1,1,1\nP3,1,1,1\n",
            unit,
            &Dialect::default(),
        )
        .unwrap()
        .rows;
        let rule = IdRule::pattern(r"::(P\d)$").unwrap();
        assert_eq!(
            merge_by(&t, &e, "T.txt", "E.csv", &rule)
                .unwrap_err()
                .to_string(),
            "T.txt:3: id `B::P1` reads as `P1` under --id-pattern '::(P\\d)$', as line 2's \
             `A::P1` does; every point needs a key of its own"
        );
        assert_eq!(
            merge_by(&t, &e, "T.txt", "E.csv", &IdRule::pattern("^[AB]").unwrap())
                .unwrap_err()
                .to_string(),
            "T.txt:4: id `C::P2` does not match --id-pattern '^[AB]'"
        );
        // Two tracker points under one key: no automatic form joins them either.
        let err = merge_by(&t, &e, "T.txt", "E.csv", &IdRule::exact())
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("6 point ids in one file only, nothing merged: "),
            "{err}"
        );
        assert!(err.contains("no simple pattern joins them"), "{err}");
    }

    #[test]
    fn a_point_export_s_uncertainties_become_the_measurements_weights() {
        let sa = "// Units: mm\nS::G::P001 1400 200 1100 0.01\nS::G::P002 1500 -100 1200 0.02\n";
        let t = tracker_as(sa).unwrap();
        assert_eq!(t.declared.unit, LengthUnit::Millimetre);
        assert_eq!(t.rows[1].tcp, Vec3::new(1.5, -0.1, 1.2));
        assert_eq!(t.rows[1].origin.to_string(), "T.txt:3");
        let e = parse_controller_log(
            "E.csv",
            b"id,q1,q2,q3\nP2,1,1,1\nP1,2,2,2\n",
            LengthUnit::Metre,
        )
        .unwrap();
        let (ms, note) = merge_by(&t.rows, &e, "T.txt", "E.csv", &IdRule::exact()).unwrap();
        // By hand: inverse variances 1e4 and 2.5e3, mean 6.25e3: weights 0.4 (P2) and 1.6.
        let w: Vec<f64> = ms.iter().map(|m| m.weight).collect();
        assert!(
            (w[0] - 0.4).abs() < 1e-15 && (w[1] - 1.6).abs() < 1e-15,
            "{w:?}"
        );
        assert_eq!(
            note.unwrap(),
            "T.txt and E.csv: 2 point ids joined one to one after dropping zero padding \
             (`P002` = `P2`)"
        );
        assert!(t.notes[0].starts_with("T.txt: read in millimetres, as its line 1 says"));
        assert!(
            t.notes[1].contains("each point's uncertainty sets its weight"),
            "{:?}",
            t.notes
        );
        // The CSV reader names a column as its header writes it.
        let e = tracker_as("Point Name,X,Y,Z\n,1,2,3\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "T.txt:2: column `Point Name (id)`: \"\" is empty: every row needs the id of its point"
        );
        // A map has no header to read in a point export.
        let d = Dialect {
            columns: "id=Name".parse().unwrap(),
            ..Dialect::new("--tracker-columns")
        };
        let e = parse_tracker_export_as(
            "T.txt",
            sa.as_bytes(),
            UnitFlag::new(None, "-"),
            &d,
            TrackerForm::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("T.txt:1: --tracker-columns id=Name: a point export has no header"),
            "{e}"
        );
    }

    #[test]
    fn a_large_session_merges() {
        let n = 100_000;
        let mut t = String::from("id,x,y,z,time\n");
        let mut e = String::from("id,q1,q2,q3\n");
        for k in 0..n {
            t += &format!("P{k},{},{},1100,{k}\n", 1000 + k % 900, k % 300);
            e += &format!("P{},1,1.1,1.2\n", n - 1 - k);
        }
        let ms = both(&t, &e).unwrap();
        assert_eq!(ms.len(), n);
        let last = &ms[n - 1];
        assert_eq!(last.id.as_deref(), Some("P0"));
        assert_eq!(last.tcp, Vec3::new(1.0, 0.0, 1.1));
    }
}
