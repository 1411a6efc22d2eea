//! CSV programs (`x,y,z[,c1,c2,c3]` and any other columns) rewritten row by row: the three
//! coordinates replaced by the caller's command, every other byte kept.
//!
//! The records are split here rather than by a CSV library so that what is not rewritten
//! keeps its bytes (quotes, spaces, line ends), as the G-code rewriter keeps its lines.

use crate::error::ProgramError;
use crate::number;
use crate::program::{
    Compensate, LengthUnit, OnUnreachable, Output, Skipped, Summary, Target, line_text,
    split_line_end,
};
use std::io::{BufRead, Write};
use std::ops::Range;

/// How a CSV program is read and rewritten.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvOptions {
    /// The input's name in messages (a file's path).
    pub name: String,
    /// The unit of `x, y, z` (and of the rewritten values): metres by default.
    pub unit: LengthUnit,
    /// What to do with a target the map refuses.
    pub on_unreachable: OnUnreachable,
    /// Whether the map returns positions (columns `x, y, z` keep their names) or cart
    /// positions (the columns are renamed `q1, q2, q3` in place).
    pub output: Output,
    /// The fewest decimals a rewritten coordinate in fixed notation gets (default 0: as many
    /// as written).
    pub min_decimals: usize,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            name: "<input>".to_string(),
            unit: LengthUnit::Metre,
            on_unreachable: OnUnreachable::Stop,
            output: Output::Position,
            min_decimals: 0,
        }
    }
}

const BOM: &[u8] = b"\xEF\xBB\xBF";
const COORDINATES: [&str; 3] = ["x", "y", "z"];
const CONFIG: [&str; 3] = ["c1", "c2", "c3"];
const CARTS: [&str; 3] = ["q1", "q2", "q3"];

/// Rewrites the CSV program `input` into `output`: every row's target `(x, y, z)` becomes
/// `command(target)` in the row's unit and precision (or the cart positions, in columns
/// renamed `q1, q2, q3`); every other byte is kept.
///
/// On an error, `output` holds the rows before it: write to a file that is discarded on error
/// ([`rewrite_csv_file`](crate::rewrite_csv_file) does) for "write nothing".
pub fn rewrite_csv<R: BufRead, W: Write, C: Compensate>(
    input: R,
    output: W,
    options: &CsvOptions,
    mut compensate: C,
) -> Result<Summary, ProgramError> {
    if options.output == Output::Carts && options.on_unreachable == OnUnreachable::Skip {
        return Err(ProgramError::Options(
            "skipping unreachable targets is not possible with cart targets: a row left as it was would give its position as cart positions".to_string(),
        ));
    }
    let name = options.name.as_str();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, output);
    let write_err = |source| ProgramError::Write {
        name: "the rewritten program".to_string(),
        source,
    };
    let mut records = Records { input, line: 0 };
    let mut record = Vec::new();
    let mut fields = Vec::new();
    let mut written = Vec::new();
    let mut scratch = Vec::new();
    let mut summary = Summary::default();
    let read_err = |source| ProgramError::Read {
        name: name.to_string(),
        source,
    };
    // The header: the first record that is not blank.
    let columns = loop {
        let Some(line) = records.next(&mut record).map_err(read_err)? else {
            return Err(ProgramError::Record {
                name: name.to_string(),
                line: records.line.max(1),
                message: "the file has no header: a CSV program starts with a header naming its columns x, y, z (and optionally c1, c2, c3)".to_string(),
            });
        };
        let (body, _) = split_line_end(&record);
        if is_blank(body) {
            out.write_all(&record).map_err(write_err)?;
            continue;
        }
        let columns = header(name, line, body, &mut fields, options.output)?;
        written.clear();
        if options.output == Output::Carts {
            let mut pos = 0;
            let mut renames: Vec<(Range<usize>, &str)> = (0..3)
                .map(|a| (unquoted(body, &fields[columns.xyz[a]]), CARTS[a]))
                .collect();
            renames.sort_by_key(|r| r.0.start);
            for (range, new) in renames {
                written.extend_from_slice(&body[pos..range.start]);
                written.extend_from_slice(new.as_bytes());
                pos = range.end;
            }
            written.extend_from_slice(&record[pos..]);
        } else {
            written.extend_from_slice(&record);
        }
        out.write_all(&written).map_err(write_err)?;
        break columns;
    };
    while let Some(line) = records.next(&mut record).map_err(read_err)? {
        let (body, end) = split_line_end(&record);
        if is_blank(body) {
            out.write_all(&record).map_err(write_err)?;
            continue;
        }
        split(body, &mut fields).map_err(|message| ProgramError::Record {
            name: name.to_string(),
            line,
            message,
        })?;
        if fields.len() != columns.count {
            return Err(ProgramError::Record {
                name: name.to_string(),
                line,
                message: format!(
                    "{} fields, but the header has {} columns",
                    fields.len(),
                    columns.count
                ),
            });
        }
        let field_err = |column: &str, range: &Range<usize>, problem: &str| ProgramError::Field {
            name: name.to_string(),
            line,
            column: column.to_string(),
            value: String::from_utf8_lossy(&body[unquoted(body, range)]).into_owned(),
            problem: problem.to_string(),
        };
        let mut numbers: [(f64, number::Style, Range<usize>); 3] = Default::default();
        let mut position = [0.0; 3];
        for a in 0..3 {
            let range = &fields[columns.xyz[a]];
            let (value, style, at) = read_number(body, range)
                .map_err(|problem| field_err(COORDINATES[a], range, problem))?;
            position[a] = options.unit.to_metres(value);
            numbers[a] = (value, style, at);
        }
        let config = match columns.config {
            None => None,
            Some(c) => {
                let mut bits = [0u8; 3];
                for a in 0..3 {
                    let range = &fields[c[a]];
                    let text = &body[unquoted(body, range)];
                    bits[a] = match text.trim_ascii() {
                        b"0" => 0,
                        b"1" => 1,
                        _ => {
                            return Err(field_err(
                                CONFIG[a],
                                range,
                                "is not a configuration bit (0 or 1)",
                            ));
                        }
                    };
                }
                Some(bits)
            }
        };
        summary.targets += 1;
        let target = Target {
            line,
            position,
            config,
        };
        match compensate.command(&target) {
            Ok(command) if command.iter().all(|c| c.is_finite()) => {
                written.clear();
                let mut order = [0usize, 1, 2];
                order.sort_by_key(|&a| numbers[a].2.start);
                let mut pos = 0;
                for a in order {
                    let (value, style, at) = &numbers[a];
                    written.extend_from_slice(&body[pos..at.start]);
                    number::write_replacing(
                        &mut written,
                        &mut scratch,
                        &body[at.clone()],
                        *value,
                        options.unit.from_metres(command[a]),
                        style,
                        options.min_decimals,
                    );
                    pos = at.end;
                }
                written.extend_from_slice(&body[pos..]);
                written.extend_from_slice(end);
                out.write_all(&written).map_err(write_err)?;
            }
            Ok(command) => {
                return Err(ProgramError::NotFinite {
                    name: name.to_string(),
                    line,
                    target: position,
                    command,
                });
            }
            Err(reason) => match options.on_unreachable {
                OnUnreachable::Stop => {
                    return Err(ProgramError::Unreachable {
                        name: name.to_string(),
                        line,
                        text: line_text(body),
                        target: position,
                        reason,
                    });
                }
                OnUnreachable::Skip => {
                    out.write_all(&record).map_err(write_err)?;
                    summary.skipped.push(Skipped {
                        line,
                        text: line_text(body),
                        target: position,
                        reason,
                    });
                }
            },
        }
    }
    out.flush().map_err(write_err)?;
    summary.lines = records.line;
    Ok(summary)
}

/// Where the columns are.
struct Columns {
    count: usize,
    xyz: [usize; 3],
    config: Option<[usize; 3]>,
}

/// The columns of the header record `body` (line `line`).
fn header(
    name: &str,
    line: u64,
    body: &[u8],
    fields: &mut Vec<Range<usize>>,
    output: Output,
) -> Result<Columns, ProgramError> {
    let err = |message: String| ProgramError::Record {
        name: name.to_string(),
        line,
        message,
    };
    let text = body.strip_prefix(BOM).unwrap_or(body);
    if !text.contains(&b',') {
        if text.contains(&b';') {
            return Err(err("the header is separated by `;`, but tau reads comma-separated values with a decimal point; convert the file with `tr ';' ','`, or, if its numbers have decimal commas (\"1,25\"), with `sed 's/,/./g' | tr ';' ','`".to_string()));
        }
        if text.contains(&b'\t') {
            return Err(err("the header is separated by tabs, but tau reads comma-separated values; convert the file with `tr '\\t' ','`".to_string()));
        }
    }
    split(text, fields).map_err(err)?;
    let offset = body.len() - text.len();
    for r in fields.iter_mut() {
        *r = r.start + offset..r.end + offset;
    }
    let names: Vec<&[u8]> = fields.iter().map(|r| &body[unquoted(body, r)]).collect();
    let find = |wanted: &str| -> Result<Option<usize>, ProgramError> {
        let mut at = names
            .iter()
            .enumerate()
            .filter(|(_, n)| **n == wanted.as_bytes());
        let first = at.next().map(|(i, _)| i);
        if at.next().is_some() {
            return Err(err(format!(
                "column `{wanted}` appears twice in the header"
            )));
        }
        Ok(first)
    };
    let mut xyz = [0; 3];
    for a in 0..3 {
        xyz[a] = find(COORDINATES[a])?.ok_or_else(|| {
            err(format!(
                "the header has no column `{}`: a CSV program has columns x, y, z (and optionally c1, c2, c3)",
                COORDINATES[a]
            ))
        })?;
    }
    let c = [find(CONFIG[0])?, find(CONFIG[1])?, find(CONFIG[2])?];
    let config = match c {
        [Some(a), Some(b), Some(d)] => Some([a, b, d]),
        [None, None, None] => None,
        _ => {
            let has: Vec<&str> = (0..3)
                .filter(|&i| c[i].is_some())
                .map(|i| CONFIG[i])
                .collect();
            return Err(err(format!(
                "the header has {} but not all of c1, c2, c3: the configuration columns go together",
                has.join(", ")
            )));
        }
    };
    if output == Output::Carts {
        for q in CARTS {
            if find(q)?.is_some() {
                return Err(err(format!(
                    "the header has a column `{q}`, which cart targets would write in place of x, y, z"
                )));
            }
        }
    }
    Ok(Columns {
        count: fields.len(),
        xyz,
        config,
    })
}

/// The number in field `range` of `body`: its value, style and where its text is (inside any
/// quotes and spaces); or what is wrong with it.
fn read_number(
    body: &[u8],
    range: &Range<usize>,
) -> Result<(f64, number::Style, Range<usize>), &'static str> {
    let inner = unquoted(body, range);
    let text = &body[inner.clone()];
    let start = inner.start + text.iter().take_while(|c| c.is_ascii_whitespace()).count();
    let end = inner.end
        - text
            .iter()
            .rev()
            .take_while(|c| c.is_ascii_whitespace())
            .count();
    if start >= end {
        return Err("is empty");
    }
    let trimmed = &body[start..end];
    match number::parse(trimmed, true) {
        Some((v, style)) => Ok((v, style, start..end)),
        None => {
            let comma: Vec<u8> = trimmed
                .iter()
                .map(|&c| if c == b',' { b'.' } else { c })
                .collect();
            if trimmed.contains(&b',') && number::parse(&comma, true).is_some() {
                Err("is not a number: write it with a decimal point, not a decimal comma")
            } else {
                Err("is not a number")
            }
        }
    }
}

/// `range` without the quotes around it, if it has them.
fn unquoted(body: &[u8], range: &Range<usize>) -> Range<usize> {
    let f = &body[range.clone()];
    if f.len() >= 2 && f[0] == b'"' && f[f.len() - 1] == b'"' {
        range.start + 1..range.end - 1
    } else {
        range.clone()
    }
}

/// Whether a line holds nothing but spaces.
fn is_blank(body: &[u8]) -> bool {
    body.iter().all(|c| c.is_ascii_whitespace())
}

/// The fields of one record (without its line end), quotes included, into `fields`.
fn split(body: &[u8], fields: &mut Vec<Range<usize>>) -> Result<(), String> {
    fields.clear();
    let mut i = 0;
    loop {
        let start = i;
        if body.get(i) == Some(&b'"') {
            i += 1;
            loop {
                match body[i..].iter().position(|&c| c == b'"') {
                    None => return Err("a quoted field is not closed".to_string()),
                    Some(p) => {
                        i += p + 1;
                        if body.get(i) == Some(&b'"') {
                            i += 1;
                        } else {
                            break;
                        }
                    }
                }
            }
            if i < body.len() && body[i] != b',' {
                return Err(format!(
                    "field {} has text after its closing quote",
                    fields.len() + 1
                ));
            }
        } else {
            i += body[i..]
                .iter()
                .position(|&c| c == b',')
                .unwrap_or(body.len() - i);
        }
        fields.push(start..i);
        if i >= body.len() {
            return Ok(());
        }
        i += 1;
    }
}

/// Records of a CSV input: physical lines, joined where a quoted field holds a line end.
struct Records<R> {
    input: R,
    /// Physical lines read so far.
    line: u64,
}

impl<R: BufRead> Records<R> {
    /// The next record into `buf` (with its line end); the line it starts on.
    fn next(&mut self, buf: &mut Vec<u8>) -> std::io::Result<Option<u64>> {
        buf.clear();
        let start = self.line + 1;
        let mut quotes = 0usize;
        loop {
            let from = buf.len();
            if self.input.read_until(b'\n', buf)? == 0 {
                return Ok((!buf.is_empty()).then_some(start));
            }
            self.line += 1;
            quotes += buf[from..].iter().filter(|&&c| c == b'"').count();
            if quotes.is_multiple_of(2) {
                return Ok(Some(start));
            }
        }
    }
}
