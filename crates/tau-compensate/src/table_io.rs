//! The table's files: CSV with a comment header, and JSON of the same content (the format is
//! in the crate's FORMAT.md). Values are written in the unit the caller names, each number in
//! its shortest form that reads back to the same `f64`.

use crate::program::LengthUnit;
use crate::table::{Grid, Table, TableError};
use std::io::{BufRead, Read, Write};

/// The format's name, in both files.
pub const TABLE_FORMAT: &str = "tau-volumetric/1";
/// The node order, as the files state it.
const ORDER: &str = "i fastest, then j, then k; node (i, j, k) = origin + (i sx, j sy, k sz)";
/// What the corrections are, as the files state it.
const CORRECTION: &str = "d = command - node; a controller commands p + trilinear(d)(p)";
/// The CSV column header.
const COLUMNS: &str = "i,j,k,x,y,z,dx,dy,dz";
const BOM: &str = "\u{feff}";

/// `v` in `unit`, three numbers joined by `sep`.
fn triple(v: [f64; 3], unit: LengthUnit, sep: &str) -> String {
    let [a, b, c] = v.map(|x| unit.from_metres(x));
    format!("{a}{sep}{b}{sep}{c}")
}

impl Table {
    /// Writes the table as CSV in `unit` (see FORMAT.md): the comment header, the column
    /// header `i,j,k,x,y,z,dx,dy,dz`, one row per node.
    pub fn write_csv<W: Write>(&self, output: W, unit: LengthUnit) -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(output);
        let g = self.grid();
        let [nx, ny, nz] = g.counts();
        writeln!(out, "# format: {TABLE_FORMAT}")?;
        writeln!(out, "# frame: {}", self.frame())?;
        writeln!(out, "# checksum: {}", self.checksum())?;
        writeln!(out, "# units: {}", unit.symbol())?;
        writeln!(out, "# origin: {}", triple(g.origin(), unit, ","))?;
        writeln!(out, "# spacing: {}", triple(g.spacing(), unit, ","))?;
        writeln!(out, "# counts: {nx},{ny},{nz}")?;
        writeln!(out, "# order: {ORDER}")?;
        writeln!(out, "# correction: {CORRECTION}")?;
        writeln!(out, "{COLUMNS}")?;
        let mut n = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = triple(g.node([i, j, k]), unit, ",");
                    let d = triple(self.corrections()[n], unit, ",");
                    writeln!(out, "{i},{j},{k},{p},{d}")?;
                    n += 1;
                }
            }
        }
        out.flush()
    }

    /// Writes the table as JSON in `unit` (see FORMAT.md): the header's fields, then
    /// `corrections`, one `[dx, dy, dz]` per line in node order.
    pub fn write_json<W: Write>(&self, output: W, unit: LengthUnit) -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(output);
        let g = self.grid();
        let [nx, ny, nz] = g.counts();
        let s = |t: &str| serde_json::to_string(t).expect("a string serialises");
        writeln!(out, "{{")?;
        writeln!(out, "  \"format\": {},", s(TABLE_FORMAT))?;
        writeln!(out, "  \"frame\": {},", s(self.frame()))?;
        writeln!(out, "  \"checksum\": {},", s(self.checksum()))?;
        writeln!(out, "  \"units\": {},", s(unit.symbol()))?;
        writeln!(out, "  \"origin\": [{}],", triple(g.origin(), unit, ", "))?;
        writeln!(out, "  \"spacing\": [{}],", triple(g.spacing(), unit, ", "))?;
        writeln!(out, "  \"counts\": [{nx}, {ny}, {nz}],")?;
        writeln!(out, "  \"order\": {},", s(ORDER))?;
        writeln!(out, "  \"correction\": {},", s(CORRECTION))?;
        writeln!(out, "  \"corrections\": [")?;
        let last = self.corrections().len() - 1;
        for (n, d) in self.corrections().iter().enumerate() {
            let comma = if n == last { "" } else { "," };
            writeln!(out, "    [{}]{comma}", triple(*d, unit, ", "))?;
        }
        writeln!(out, "  ]")?;
        writeln!(out, "}}")?;
        out.flush()
    }

    /// Reads a table CSV file written by [`Table::write_csv`] (`name` for messages); values
    /// are converted to metres.
    pub fn read_csv<R: BufRead>(mut input: R, name: &str) -> Result<Table, TableError> {
        let parse = |line: u64, message: String| TableError::Parse {
            name: name.to_string(),
            line,
            message,
        };
        let mut buf = Vec::new();
        let mut number = 0u64;
        let mut read_line = |buf: &mut Vec<u8>, number: &mut u64| -> Result<bool, TableError> {
            buf.clear();
            let n = input
                .read_until(b'\n', buf)
                .map_err(|source| TableError::Read {
                    name: name.to_string(),
                    source,
                })?;
            if n > 0 {
                *number += 1;
            }
            Ok(n > 0)
        };
        let text_of = |buf: &[u8], number: u64| -> Result<String, TableError> {
            let s = std::str::from_utf8(buf).map_err(|_| parse(number, "is not UTF-8".into()))?;
            let s = s.strip_suffix('\n').unwrap_or(s);
            let s = s.strip_suffix('\r').unwrap_or(s);
            let s = if number == 1 {
                s.strip_prefix(BOM).unwrap_or(s)
            } else {
                s
            };
            Ok(s.to_string())
        };
        // The comment header: `# key: value` lines, then the column header.
        let mut header: [Option<(String, u64)>; 9] = Default::default();
        const KEYS: [&str; 9] = [
            "format",
            "frame",
            "checksum",
            "units",
            "origin",
            "spacing",
            "counts",
            "order",
            "correction",
        ];
        loop {
            if !read_line(&mut buf, &mut number)? {
                return Err(parse(
                    number.max(1),
                    format!("the file ends before its column header `{COLUMNS}`"),
                ));
            }
            let text = text_of(&buf, number)?;
            if let Some(rest) = text.strip_prefix('#') {
                let rest = rest.strip_prefix(' ').unwrap_or(rest);
                let Some((key, value)) = rest.split_once(':') else {
                    return Err(parse(
                        number,
                        format!("the comment `{text}` is not `# key: value`"),
                    ));
                };
                let value = value.strip_prefix(' ').unwrap_or(value);
                let Some(slot) = KEYS.iter().position(|k| *k == key) else {
                    return Err(parse(
                        number,
                        format!(
                            "`# {key}:` is not a key of a table file (format, frame, checksum, units, origin, spacing, counts, order, correction)"
                        ),
                    ));
                };
                if let Some((_, first)) = &header[slot] {
                    return Err(parse(
                        number,
                        format!("`# {key}:` appears twice (first on line {first})"),
                    ));
                }
                header[slot] = Some((value.to_string(), number));
                continue;
            }
            if text.trim().is_empty() {
                continue;
            }
            if text != COLUMNS {
                return Err(parse(
                    number,
                    format!("the column header is `{text}`, but a table file has `{COLUMNS}`"),
                ));
            }
            break;
        }
        let columns_line = number;
        let get = |slot: usize| -> Result<(&str, u64), TableError> {
            header[slot]
                .as_ref()
                .map(|(v, l)| (v.as_str(), *l))
                .ok_or_else(|| {
                    parse(
                        columns_line,
                        format!("no `# {}:` line before the column header", KEYS[slot]),
                    )
                })
        };
        let (format, line) = get(0)?;
        if format != TABLE_FORMAT {
            return Err(parse(
                line,
                format!("`# format:` \"{format}\" is not {TABLE_FORMAT}"),
            ));
        }
        let (frame, _) = get(1)?;
        let (checksum, _) = get(2)?;
        let (units, line) = get(3)?;
        let unit = LengthUnit::from_symbol(units)
            .ok_or_else(|| parse(line, format!("`# units:` \"{units}\" is not m, mm or in")))?;
        let three = |slot: usize| -> Result<[f64; 3], TableError> {
            let (v, line) = get(slot)?;
            numbers3(v).ok_or_else(|| {
                parse(
                    line,
                    format!(
                        "`# {}:` \"{v}\" is not three numbers separated by commas",
                        KEYS[slot]
                    ),
                )
            })
        };
        let origin = three(4)?;
        let spacing = three(5)?;
        let (counts_text, counts_line) = get(6)?;
        let counts = counts3(counts_text).ok_or_else(|| {
            parse(
                counts_line,
                format!(
                    "`# counts:` \"{counts_text}\" is not three whole numbers separated by commas"
                ),
            )
        })?;
        let grid = Grid::new(
            origin.map(|v| unit.to_metres(v)),
            spacing.map(|v| unit.to_metres(v)),
            counts,
        )
        .map_err(|e| parse(counts_line, e.to_string()))?;
        let nodes = grid.nodes();
        let mut corrections = Vec::with_capacity(nodes);
        const NAMES: [&str; 9] = ["i", "j", "k", "x", "y", "z", "dx", "dy", "dz"];
        while read_line(&mut buf, &mut number)? {
            let text = text_of(&buf, number)?;
            if text.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = text.split(',').collect();
            if fields.len() != 9 {
                return Err(parse(
                    number,
                    format!("{} fields, but a row has 9 ({COLUMNS})", fields.len()),
                ));
            }
            let n = corrections.len();
            if n == nodes {
                return Err(parse(
                    number,
                    format!(
                        "more rows than the {nodes} nodes of counts {} x {} x {}",
                        counts[0], counts[1], counts[2]
                    ),
                ));
            }
            let index = [
                n % counts[0],
                (n / counts[0]) % counts[1],
                n / (counts[0] * counts[1]),
            ];
            let field = |c: usize, problem: String| TableError::Field {
                name: name.to_string(),
                line: number,
                column: NAMES[c].to_string(),
                value: fields[c].to_string(),
                problem,
            };
            for a in 0..3 {
                if fields[a].trim().parse::<usize>().ok() != Some(index[a]) {
                    return Err(field(
                        a,
                        format!(
                            "is not {}: row {} is node ({}, {}, {}), the rows go i fastest, then j, then k",
                            index[a],
                            n + 1,
                            index[0],
                            index[1],
                            index[2]
                        ),
                    ));
                }
            }
            let mut value = [0.0; 6];
            for c in 3..9 {
                value[c - 3] = fields[c]
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| field(c, "is not a number".to_string()))?;
            }
            for a in 0..3 {
                let node = origin[a] + index[a] as f64 * spacing[a];
                if (value[a] - node).abs() > 1e-6 * spacing[a] {
                    return Err(field(
                        3 + a,
                        format!(
                            "is not the {} of node ({}, {}, {}), {node}",
                            NAMES[3 + a],
                            index[0],
                            index[1],
                            index[2]
                        ),
                    ));
                }
            }
            corrections.push([
                unit.to_metres(value[3]),
                unit.to_metres(value[4]),
                unit.to_metres(value[5]),
            ]);
        }
        if corrections.len() != nodes {
            return Err(parse(
                number,
                format!(
                    "{} rows, but counts {} x {} x {} give {nodes} nodes",
                    corrections.len(),
                    counts[0],
                    counts[1],
                    counts[2]
                ),
            ));
        }
        Table::from_corrections(grid, corrections, frame, checksum)
            .map_err(|e| parse(columns_line, e.to_string()))
    }

    /// Reads a table JSON file written by [`Table::write_json`] (`name` for messages); values
    /// are converted to metres.
    pub fn read_json<R: Read>(input: R, name: &str) -> Result<Table, TableError> {
        let file: TableFile = serde_json::from_reader(input).map_err(|e| {
            if e.is_io() {
                return TableError::Read {
                    name: name.to_string(),
                    source: e.into(),
                };
            }
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let message = e.to_string();
            TableError::Parse {
                name: name.to_string(),
                line: e.line() as u64,
                message: message
                    .strip_suffix(&suffix)
                    .unwrap_or(&message)
                    .to_string(),
            }
        })?;
        let field = |field: &str, message: String| {
            TableError::Invalid(format!("{name}: field `{field}`: {message}"))
        };
        if file.format != TABLE_FORMAT {
            return Err(field(
                "format",
                format!("\"{}\" is not {TABLE_FORMAT}", file.format),
            ));
        }
        let unit = LengthUnit::from_symbol(&file.units)
            .ok_or_else(|| field("units", format!("\"{}\" is not m, mm or in", file.units)))?;
        let grid = Grid::new(
            file.origin.map(|v| unit.to_metres(v)),
            file.spacing.map(|v| unit.to_metres(v)),
            file.counts,
        )
        .map_err(|e| field("counts", e.to_string()))?;
        if file.corrections.len() != grid.nodes() {
            return Err(field(
                "corrections",
                format!(
                    "{} corrections, but counts {:?} give {} nodes",
                    file.corrections.len(),
                    file.counts,
                    grid.nodes()
                ),
            ));
        }
        let corrections = file
            .corrections
            .iter()
            .map(|d| d.map(|v| unit.to_metres(v)))
            .collect();
        Table::from_corrections(grid, corrections, &file.frame, &file.checksum)
            .map_err(|e| TableError::Invalid(format!("{name}: {e}")))
    }
}

/// A table JSON file as it is read.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    format: String,
    frame: String,
    checksum: String,
    units: String,
    origin: [f64; 3],
    spacing: [f64; 3],
    counts: [usize; 3],
    #[allow(dead_code)]
    order: Option<String>,
    #[allow(dead_code)]
    correction: Option<String>,
    corrections: Vec<[f64; 3]>,
}

/// Three finite numbers separated by commas.
fn numbers3(s: &str) -> Option<[f64; 3]> {
    let mut it = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|v| v.is_finite()));
    let v = [it.next()??, it.next()??, it.next()??];
    it.next().is_none().then_some(v)
}

/// Three whole numbers separated by commas.
fn counts3(s: &str) -> Option<[usize; 3]> {
    let mut it = s.split(',').map(|p| p.trim().parse::<usize>().ok());
    let v = [it.next()??, it.next()??, it.next()??];
    it.next().is_none().then_some(v)
}
