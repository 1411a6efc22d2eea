//! Numeric CSV tables with a fixed set of named columns, read with errors that name the file,
//! line, column and value.
//!
//! A header line names the columns; every required column must be present, optional ones may
//! be, nothing else may (so a misspelt column is an error, not a silently ignored one). A UTF-8
//! byte-order mark and CRLF line ends are accepted; blank lines are skipped. Fields are
//! separated by commas and numbers use a decimal point: a file separated by `;` or tabs, or
//! with decimal commas, is refused with a message that says how to convert it (a `;` file
//! usually has decimal commas too, so reading it as it stands would be a guess).
//!
//! The path `-` means standard input ([`read_input`]); messages name it `<stdin>`.

use std::collections::HashMap;
use std::fmt;
use std::io::Read;
use std::path::Path;

/// How messages name standard input (the path `-`).
pub const STDIN_NAME: &str = "<stdin>";

/// Whether `path` stands for standard input (it is `-`).
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How messages name the input `path`: `<stdin>` for `-`, else the path as given.
pub fn input_name(path: &Path) -> String {
    if is_stdin(path) {
        STDIN_NAME.to_string()
    } else {
        path.display().to_string()
    }
}

/// Reads all of the file `path`, or standard input where `path` is `-`.
pub fn read_input(path: &Path) -> Result<Vec<u8>, DataError> {
    let mut bytes = Vec::new();
    let read = if is_stdin(path) {
        std::io::stdin().lock().read_to_end(&mut bytes).map(|_| ())
    } else {
        std::fs::read(path).map(|b| bytes = b)
    };
    read.map_err(|source| DataError::Io {
        file: input_name(path),
        source,
    })?;
    Ok(bytes)
}

/// Reads all of the file `path`, or standard input where `path` is `-`, as UTF-8 text.
pub fn read_input_text(path: &Path) -> Result<String, DataError> {
    let bytes = read_input(path)?;
    String::from_utf8(bytes).map_err(|e| DataError::Io {
        file: input_name(path),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })
}

/// Why a data file cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// The file cannot be read (the OS's reason is the source, so a chain prints it once).
    #[error("{file}: cannot read")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file has no header line.
    #[error("{file}: empty file: expected a header line with columns {expected}")]
    Empty {
        /// The file.
        file: String,
        /// The columns expected, comma-separated.
        expected: String,
    },
    /// The header is wrong: a missing, unknown or duplicated column.
    #[error("{file}:{line}: {message}")]
    Header {
        /// The file.
        file: String,
        /// The line of the header.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A data line has the wrong number of fields or cannot be parsed as CSV.
    #[error("{file}:{line}: {message}")]
    Line {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A field has a value that cannot be used.
    #[error("{file}:{line}: column `{column}`: {value:?} {reason}")]
    Field {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// The column name.
        column: String,
        /// The value as written.
        value: String,
        /// Why it cannot be used.
        reason: String,
    },
    /// The file has fewer data rows than the job needs.
    #[error("{file}: {found} data rows, at least {needed} needed{why}")]
    TooFewRows {
        /// The file.
        file: String,
        /// Rows found.
        found: usize,
        /// Rows needed.
        needed: usize,
        /// Why that many are needed (starts with ": " when set).
        why: String,
    },
}

/// A table read from a CSV file: the header's columns and the rows as text.
#[derive(Clone, Debug)]
pub struct Table {
    file: String,
    header: Vec<String>,
    index: HashMap<String, usize>,
    rows: Vec<Row>,
    /// How messages name a column where the header calls it otherwise (`Point Name` for
    /// `id`).
    labels: HashMap<String, String>,
}

/// How the header of a file is turned into the columns' positions: tau's own names exactly
/// ([`Table::parse_with`]) or other software's names ([`crate::Dialect`]).
pub(crate) type Resolve<'a> = dyn FnOnce(
        &[String],
        u64,
        &dyn Fn(String) -> DataError,
    ) -> Result<HashMap<String, usize>, DataError>
    + 'a;

/// One data line of a [`Table`].
#[derive(Clone, Debug)]
pub struct Row {
    line: u64,
    fields: Vec<String>,
}

/// What the reader does with a header column it does not know.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UnknownColumns {
    /// Refuse it: a misspelt column is an error (every file of tau's own formats).
    #[default]
    Refuse,
    /// Keep it and ignore it (a tracker export's time or temperature columns).
    Ignore,
}

/// A column's name, whether it must be present, and the other names other software gives it.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    /// The header name.
    pub name: &'static str,
    /// Whether the header must have it.
    pub required: bool,
    /// Other header names read as this column by the readers of other software's files
    /// ([`crate::Dialect`]), in their normal form (lower case, without spaces, `_`, `-`, `.`).
    pub aliases: &'static [&'static str],
}

impl Column {
    /// A column the header must have.
    pub const fn required(name: &'static str) -> Column {
        Column {
            name,
            required: true,
            aliases: &[],
        }
    }
    /// A column the header may have.
    pub const fn optional(name: &'static str) -> Column {
        Column {
            name,
            required: false,
            aliases: &[],
        }
    }
    /// The column, also read under `aliases` (normal forms) from other software's files.
    pub const fn or(self, aliases: &'static [&'static str]) -> Column {
        Column { aliases, ..self }
    }
}

/// The line numbers of byte positions in a file, counted incrementally.
///
/// The line of a position is 1 plus the number of `\n` before the first byte at or after it
/// that is not a line end: the csv crate's own line count skips blank lines, and a record's
/// offset may stand before the line ends that precede it. The reader asks for positions in
/// file order, so the counter keeps the last position and its line and counts only the bytes
/// in between: reading a file is linear in its size, not quadratic.
struct LineCounter<'a> {
    bytes: &'a [u8],
    /// The last position asked for (after skipping line ends).
    byte: usize,
    /// The number of `\n` in `bytes[..byte]`.
    newlines: u64,
}

impl<'a> LineCounter<'a> {
    fn new(bytes: &'a [u8]) -> LineCounter<'a> {
        LineCounter {
            bytes,
            byte: 0,
            newlines: 0,
        }
    }

    /// The 1-based line of the record or error at `pos` (the start of the file for `None`).
    fn line_of(&mut self, pos: Option<&csv::Position>) -> u64 {
        let bytes = self.bytes;
        let mut byte = pos.map(|p| p.byte() as usize).unwrap_or(0).min(bytes.len());
        while byte < bytes.len() && matches!(bytes[byte], b'\r' | b'\n') {
            byte += 1;
        }
        let count = |range: &[u8]| range.iter().filter(|&&b| b == b'\n').count() as u64;
        if byte >= self.byte {
            self.newlines += count(&bytes[self.byte..byte]);
        } else {
            // Not reached by the reader (positions come in file order); exact anyway.
            self.newlines -= count(&bytes[byte..self.byte]);
        }
        self.byte = byte;
        1 + self.newlines
    }
}

/// A field separator other than the comma, as a message names it and a hint converts it.
struct Separator {
    /// How a message names it.
    name: &'static str,
    /// The command that turns a file separated by it into CSV.
    convert: &'static str,
}

/// Whether a line of `found` fields under a header of `expected` columns reads as numbers
/// written with decimal commas: exactly twice as many fields as columns (every number split
/// once at its decimal comma), and every field digits only, with an optional sign (the two
/// halves of a split decimal). A line with one field too many is an ordinary ragged line.
fn decimal_commas<'a>(
    found: usize,
    expected: usize,
    fields: impl Iterator<Item = &'a str>,
) -> bool {
    if expected == 0 || found != 2 * expected {
        return false;
    }
    fields.into_iter().all(|f| {
        let digits = f.trim().trim_start_matches(['-', '+']);
        !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
    })
}

/// The separator other than the comma that a field holds, if any (`;` or tab).
fn foreign_separator(field: &str) -> Option<Separator> {
    if field.contains('\t') {
        Some(Separator {
            name: "tabs",
            convert: "tr '\\t' ','",
        })
    } else if field.contains(';') {
        Some(Separator {
            name: "`;`",
            convert: "tr ';' ','",
        })
    } else {
        None
    }
}

/// The message for a header field that holds a `;` or a tab: the file is not comma-separated.
pub(crate) fn separator_message(field: &str) -> Option<String> {
    let sep = foreign_separator(field)?;
    Some(format!(
        "the header is separated by {}, but tau reads comma-separated values with a decimal \
         point; convert the file with `{}`, or, if its numbers have decimal commas (\"1,25\"), \
         with `sed 's/,/./g' | {}`",
        sep.name, sep.convert, sep.convert
    ))
}

/// The positions of `columns` in a header of tau's own names, refusing a missing or repeated
/// column and, unless `unknown` says to ignore them, a column not in `columns`.
fn exact_index(
    names: &[String],
    columns: &[Column],
    unknown: UnknownColumns,
    header_error: &dyn Fn(String) -> DataError,
) -> Result<HashMap<String, usize>, DataError> {
    let mut index = HashMap::new();
    for (i, name) in names.iter().enumerate() {
        if !columns.iter().any(|c| c.name == name) {
            if let Some(message) = separator_message(name) {
                return Err(header_error(message));
            }
            if unknown == UnknownColumns::Ignore {
                continue;
            }
            return Err(header_error(format!(
                "unknown column `{name}` (the columns are {})",
                Names(columns)
            )));
        }
        if index.insert(name.clone(), i).is_some() {
            return Err(header_error(format!("column `{name}` appears twice")));
        }
    }
    for c in columns.iter().filter(|c| c.required) {
        if !index.contains_key(c.name) {
            return Err(header_error(format!(
                "missing column `{}` (the columns are {})",
                c.name,
                Names(columns)
            )));
        }
    }
    Ok(index)
}

pub(crate) struct Names<'a>(pub(crate) &'a [Column]);

impl fmt::Display for Names<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self
            .0
            .iter()
            .map(|c| {
                if c.required {
                    c.name.to_string()
                } else {
                    format!("[{}]", c.name)
                }
            })
            .collect();
        f.write_str(&names.join(","))
    }
}

impl Table {
    /// Reads `path` (standard input for `-`) with the given columns.
    pub fn read(path: &Path, columns: &[Column]) -> Result<Table, DataError> {
        let bytes = read_input(path)?;
        Table::parse(&input_name(path), &bytes, columns)
    }

    /// Parses the bytes of a file named `file` (used in messages) with the given columns.
    pub fn parse(file: &str, bytes: &[u8], columns: &[Column]) -> Result<Table, DataError> {
        Table::parse_with(file, bytes, columns, UnknownColumns::Refuse)
    }

    /// Parses as [`Table::parse`], doing with columns not in `columns` what `unknown` says
    /// (ignored ones still count for the fields of every line).
    pub fn parse_with(
        file: &str,
        bytes: &[u8],
        columns: &[Column],
        unknown: UnknownColumns,
    ) -> Result<Table, DataError> {
        let resolve = |names: &[String], _: u64, header_error: &dyn Fn(String) -> DataError| {
            exact_index(names, columns, unknown, header_error)
        };
        Table::parse_resolved(file, bytes, b',', columns, Box::new(resolve))
    }

    /// Parses the bytes of a file named `file`, fields separated by `delimiter`, the header's
    /// columns placed by `resolve`.
    pub(crate) fn parse_resolved(
        file: &str,
        bytes: &[u8],
        delimiter: u8,
        columns: &[Column],
        resolve: Box<Resolve<'_>>,
    ) -> Result<Table, DataError> {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .delimiter(delimiter)
            .trim(csv::Trim::All)
            .from_reader(bytes);
        let mut records = reader.records();
        let mut lines = LineCounter::new(bytes);
        let line_error = |lines: &mut LineCounter, e: csv::Error| {
            let line = lines.line_of(e.position());
            DataError::Line {
                file: file.to_string(),
                line,
                message: format!("not valid CSV: {e}"),
            }
        };
        let header = loop {
            match records.next() {
                None => {
                    return Err(DataError::Empty {
                        file: file.to_string(),
                        expected: Names(columns).to_string(),
                    });
                }
                Some(r) => {
                    let r = r.map_err(|e| line_error(&mut lines, e))?;
                    if r.iter().all(|f| f.is_empty()) {
                        continue;
                    }
                    break r;
                }
            }
        };
        let header_line = lines.line_of(header.position());
        let names: Vec<String> = header.iter().map(|s| s.to_string()).collect();
        let header_error = |message: String| DataError::Header {
            file: file.to_string(),
            line: header_line,
            message,
        };
        let index = resolve(&names, header_line, &header_error)?;
        let mut rows = Vec::new();
        for r in records {
            let r = r.map_err(|e| line_error(&mut lines, e))?;
            let line = lines.line_of(r.position());
            if r.iter().all(|f| f.is_empty()) {
                continue;
            }
            if r.len() != names.len() {
                let mut message = format!(
                    "{} fields, but the header has {} columns ({})",
                    r.len(),
                    names.len(),
                    names.join(",")
                );
                if let Some(sep) = r.iter().find_map(foreign_separator) {
                    message += &format!(
                        "; this line is separated by {}, but fields must be separated by commas",
                        sep.name
                    );
                } else if decimal_commas(r.len(), names.len(), r.iter()) {
                    message += "; its numbers look like decimal commas (\"1,25\") in a \
                                comma-separated file, which cannot be told apart from the \
                                separators: export the file with a decimal point, or with `;` \
                                between fields and convert it with `sed 's/,/./g' | tr ';' ','`";
                }
                return Err(DataError::Line {
                    file: file.to_string(),
                    line,
                    message,
                });
            }
            rows.push(Row {
                line,
                fields: r.iter().map(|s| s.to_string()).collect(),
            });
        }
        Ok(Table {
            file: file.to_string(),
            header: names,
            index,
            rows,
            labels: HashMap::new(),
        })
    }

    /// The file name used in messages.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The header's columns, in file order.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Whether the header has `column`.
    pub fn has(&self, column: &str) -> bool {
        self.index.contains_key(column)
    }

    /// The data rows.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Fails unless the table has at least `needed` rows.
    pub fn require_rows(&self, needed: usize, why: &str) -> Result<(), DataError> {
        if self.rows.len() < needed {
            return Err(DataError::TooFewRows {
                file: self.file.clone(),
                found: self.rows.len(),
                needed,
                why: if why.is_empty() {
                    String::new()
                } else {
                    format!(": {why}")
                },
            });
        }
        Ok(())
    }

    /// The text of `column` in `row`, or `None` where the header lacks the column.
    pub fn text<'a>(&self, row: &'a Row, column: &str) -> Option<&'a str> {
        self.index.get(column).map(|&i| row.fields[i].as_str())
    }

    /// Names the columns in messages as the header writes them, where it differs from tau's
    /// name: `Point Name (id)`.
    pub(crate) fn set_labels(&mut self) {
        self.labels = self
            .index
            .iter()
            .filter(|(name, i)| self.header[**i] != **name)
            .map(|(name, i)| (name.clone(), format!("{} ({name})", self.header[*i])))
            .collect();
    }

    fn field_error(&self, row: &Row, column: &str, value: &str, reason: &str) -> DataError {
        DataError::Field {
            file: self.file.clone(),
            line: row.line,
            column: self
                .labels
                .get(column)
                .cloned()
                .unwrap_or_else(|| column.to_string()),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// The finite number in `column` of `row`; `default` where the column is absent.
    pub fn number(&self, row: &Row, column: &str, default: Option<f64>) -> Result<f64, DataError> {
        let Some(text) = self.text(row, column) else {
            return default.ok_or_else(|| self.field_error(row, column, "", "is missing"));
        };
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.field_error(row, column, text, "is not a finite number")),
            Err(_) if text.is_empty() => Err(self.field_error(row, column, text, "is empty")),
            Err(_) if text.contains(',') && text.replace(',', ".").parse::<f64>().is_ok() => {
                let reason = format!(
                    "is not a number: write it with a decimal point ({}), not a decimal comma",
                    text.replace(',', ".")
                );
                Err(self.field_error(row, column, text, &reason))
            }
            Err(_) => Err(self.field_error(row, column, text, "is not a number")),
        }
    }

    /// The configuration bit (0 or 1) in `column` of `row`; `default` where absent.
    pub fn bit(&self, row: &Row, column: &str, default: u8) -> Result<u8, DataError> {
        match self.text(row, column) {
            None => Ok(default),
            Some("0") => Ok(0),
            Some("1") => Ok(1),
            Some(other) => {
                Err(self.field_error(row, column, other, "is not a configuration bit (0 or 1)"))
            }
        }
    }

    /// An error about a field's value, for checks the caller makes.
    pub fn invalid(&self, row: &Row, column: &str, reason: &str) -> DataError {
        let value = self.text(row, column).unwrap_or("");
        self.field_error(row, column, value, reason)
    }
}

impl Row {
    /// The line of the file this row stands on (1-based).
    pub fn line(&self) -> u64 {
        self.line
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const POSES: [Column; 4] = [
        Column::required("x"),
        Column::required("y"),
        Column::optional("c1"),
        Column::optional("id"),
    ];

    fn parse(text: &str) -> Result<Table, DataError> {
        Table::parse("p.csv", text.as_bytes(), &POSES)
    }

    #[test]
    fn reads_columns_in_any_order_with_bom_and_crlf() {
        let t = parse("\u{feff}y,x,c1\r\n0.5,1.25,0\r\n\r\n-1e-3,2,1\r\n").unwrap();
        assert_eq!(t.rows().len(), 2);
        let r = &t.rows()[1];
        assert_eq!(r.line(), 4);
        assert_eq!(t.number(r, "x", None).unwrap(), 2.0);
        assert_eq!(t.number(r, "y", None).unwrap(), -1e-3);
        assert_eq!(t.bit(r, "c1", 1).unwrap(), 1);
        assert_eq!(t.bit(&t.rows()[0], "c1", 1).unwrap(), 0);
    }

    #[test]
    fn unknown_columns_are_ignored_only_when_asked() {
        let text = "time,x,temp,y\n12:00,1,20.5,2\n12:01,3,,4\n";
        let t =
            Table::parse_with("t.csv", text.as_bytes(), &POSES, UnknownColumns::Ignore).unwrap();
        let xy: Vec<(f64, f64)> = t
            .rows()
            .iter()
            .map(|r| {
                (
                    t.number(r, "x", None).unwrap(),
                    t.number(r, "y", None).unwrap(),
                )
            })
            .collect();
        assert_eq!(xy, [(1.0, 2.0), (3.0, 4.0)]);
        assert!(!t.has("time"));
        assert!(
            parse(text)
                .unwrap_err()
                .to_string()
                .contains("unknown column `time`")
        );
        // Still refused when ignoring: a missing column, a ragged line, a `;` header.
        let ignore = |s: &str| {
            Table::parse_with("t.csv", s.as_bytes(), &POSES, UnknownColumns::Ignore)
                .unwrap_err()
                .to_string()
        };
        assert!(ignore("time,x\n1,2\n").starts_with("t.csv:1: missing column `y`"));
        assert_eq!(
            ignore("time,x,y\n1,2\n"),
            "t.csv:2: 2 fields, but the header has 3 columns (time,x,y)"
        );
        assert!(ignore("x;y\n1;2\n").starts_with("t.csv:1: the header is separated by `;`"));
    }

    #[test]
    fn absent_optional_columns_take_their_default() {
        let t = parse("x,y\n1,2\n").unwrap();
        assert_eq!(t.bit(&t.rows()[0], "c1", 1).unwrap(), 1);
    }

    #[test]
    fn header_errors_name_the_column() {
        let cases = [
            (
                "x\n1\n",
                "p.csv:1: missing column `y` (the columns are x,y,[c1],[id])",
            ),
            (
                "x,y,z\n1,2,3\n",
                "p.csv:1: unknown column `z` (the columns are x,y,[c1],[id])",
            ),
            ("x,y,x\n1,2,3\n", "p.csv:1: column `x` appears twice"),
            (
                "",
                "p.csv: empty file: expected a header line with columns x,y,[c1],[id]",
            ),
        ];
        for (text, msg) in cases {
            assert_eq!(parse(text).unwrap_err().to_string(), msg, "{text:?}");
        }
    }

    #[test]
    fn field_errors_name_line_column_and_value() {
        let t = parse("x,y,c1\n1,2,1\n1,abc,2\n1,NaN,1\n1,inf,1\n1,,1\n").unwrap();
        let rows = t.rows();
        assert_eq!(
            t.number(&rows[1], "y", None).unwrap_err().to_string(),
            "p.csv:3: column `y`: \"abc\" is not a number"
        );
        assert_eq!(
            t.bit(&rows[1], "c1", 1).unwrap_err().to_string(),
            "p.csv:3: column `c1`: \"2\" is not a configuration bit (0 or 1)"
        );
        assert_eq!(
            t.number(&rows[2], "y", None).unwrap_err().to_string(),
            "p.csv:4: column `y`: \"NaN\" is not a finite number"
        );
        assert_eq!(
            t.number(&rows[3], "y", None).unwrap_err().to_string(),
            "p.csv:5: column `y`: \"inf\" is not a finite number"
        );
        assert_eq!(
            t.number(&rows[4], "y", None).unwrap_err().to_string(),
            "p.csv:6: column `y`: \"\" is empty"
        );
    }

    /// A file of `rows` data rows in the shapes that move line numbers apart from row numbers
    /// (blank and whitespace-only lines, CRLF, quoted fields spanning lines), with the line each
    /// row starts on as counted while writing it.
    fn large_file(rows: usize) -> (String, Vec<u64>) {
        let mut text = String::from("\u{feff}\r\n\nx,y,c1,id\n");
        let mut line = 4;
        let mut lines = Vec::with_capacity(rows);
        for k in 0..rows {
            match k % 7 {
                0 => {
                    text += "\n";
                    line += 1;
                }
                3 => {
                    text += "\r\n  \r\n";
                    line += 2;
                }
                _ => {}
            }
            lines.push(line);
            if k % 5 == 0 {
                // A quoted id with two line ends inside: the row starts on `line`, the next
                // one two lines further down.
                text += &format!("{k},0.5,1,\"P{k}\nsecond\r\nthird\"\r\n");
                line += 3;
            } else {
                text += &format!("{k}, -1.25e-3 ,0,id{k}\n");
                line += 1;
            }
        }
        (text, lines)
    }

    #[test]
    fn line_numbers_stay_right_deep_in_a_large_file() {
        let rows = 60_000;
        let (text, lines) = large_file(rows);
        let t = parse(&text).unwrap();
        assert_eq!(t.rows().len(), rows);
        for (k, (row, &line)) in t.rows().iter().zip(&lines).enumerate() {
            assert_eq!(row.line(), line, "row {k}");
            assert_eq!(t.number(row, "x", None).unwrap(), k as f64);
        }
        // By hand: row k = 59 999 starts on line 4 + (blank lines up to it: 8 572 rows with
        // k % 7 = 0 and 8 571 with k % 7 = 3, two lines each) + (lines of the rows before it:
        // 12 000 quoted rows of 3 lines, 47 999 of 1) = 4 + 25 714 + 83 999.
        let last = *lines.last().unwrap();
        assert_eq!(last, 109_717);

        // Row 59 999 is a one-line row (59 999 % 5 = 4), so the next line is `last + 1`.
        let next = last + 1;
        let bad_field = format!("{text}\n1,abc,0,z\n");
        let t = parse(&bad_field).unwrap();
        let row = t.rows().last().unwrap();
        assert_eq!(
            t.number(row, "y", None).unwrap_err().to_string(),
            format!("p.csv:{}: column `y`: \"abc\" is not a number", next + 1)
        );
        let ragged = format!("{text}\r\n\r\n1,2,0,a\n1,2,3\n");
        assert_eq!(
            parse(&ragged).unwrap_err().to_string(),
            format!(
                "p.csv:{}: 3 fields, but the header has 4 columns (x,y,c1,id)",
                next + 3
            )
        );
        let mut not_utf8 = format!("{text}\n1,2,0,").into_bytes();
        not_utf8.extend_from_slice(b"\xff\n");
        let e = Table::parse("p.csv", &not_utf8, &POSES)
            .unwrap_err()
            .to_string();
        let prefix = format!("p.csv:{}: not valid CSV: ", next + 1);
        assert!(e.starts_with(&prefix), "{e}");
    }

    #[test]
    fn line_counter_agrees_with_counting_from_the_start_in_any_order() {
        let (text, _) = large_file(40);
        let bytes = text.as_bytes();
        let from_start = |mut byte: usize| {
            while byte < bytes.len() && matches!(bytes[byte], b'\r' | b'\n') {
                byte += 1;
            }
            1 + bytes[..byte].iter().filter(|&&b| b == b'\n').count() as u64
        };
        let mut counter = LineCounter::new(bytes);
        let forward: Vec<usize> = (0..=bytes.len()).collect();
        let backward: Vec<usize> = forward.iter().rev().copied().collect();
        let jumps: Vec<usize> = (0..=bytes.len())
            .map(|k| k * 7919 % (bytes.len() + 1))
            .collect();
        for byte in forward.into_iter().chain(backward).chain(jumps) {
            let mut pos = csv::Position::new();
            pos.set_byte(byte as u64);
            assert_eq!(counter.line_of(Some(&pos)), from_start(byte), "byte {byte}");
        }
        assert_eq!(counter.line_of(None), 1);
    }

    #[test]
    fn ragged_lines_and_too_few_rows_are_errors() {
        let e = parse("x,y\n1,2\n1,2,3\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:3: 3 fields, but the header has 2 columns (x,y)"
        );
        let t = parse("x,y\n").unwrap();
        assert_eq!(
            t.require_rows(1, "").unwrap_err().to_string(),
            "p.csv: 0 data rows, at least 1 needed"
        );
    }

    #[test]
    fn a_semicolon_or_tab_separated_file_is_refused_with_a_conversion_hint() {
        let e = parse("x;y\n1,25;2,5\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:1: the header is separated by `;`, but tau reads comma-separated values with \
             a decimal point; convert the file with `tr ';' ','`, or, if its numbers have \
             decimal commas (\"1,25\"), with `sed 's/,/./g' | tr ';' ','`"
        );
        let e = parse("\n\nx\ty\n1\t2\n").unwrap_err().to_string();
        assert!(
            e.starts_with("p.csv:3: the header is separated by tabs,"),
            "{e}"
        );
        assert!(e.contains("`tr '\\t' ','`"), "{e}");
    }

    #[test]
    fn a_line_separated_otherwise_than_its_header_says_so() {
        let e = parse("x,y\n1;2\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:2: 1 fields, but the header has 2 columns (x,y); this line is separated by \
             `;`, but fields must be separated by commas"
        );
    }

    #[test]
    fn unquoted_decimal_commas_in_a_comma_separated_file_are_named() {
        let e = parse("x,y\n0,25,-1,5\n").unwrap_err().to_string();
        assert!(
            e.starts_with(
                "p.csv:2: 4 fields, but the header has 2 columns (x,y); its numbers look like \
                 decimal commas"
            ),
            "{e}"
        );
        assert!(e.contains("`sed 's/,/./g' | tr ';' ','`"), "{e}");
        // Fields that are not split numbers, or more than two per column: no such guess.
        for text in ["x,y\n1.5,2,3,4\n", "x,y\n1,2,3\n", "x,y\n1,a,3,4\n"] {
            let e = parse(text).unwrap_err().to_string();
            assert!(!e.contains("decimal commas"), "{text:?}: {e}");
        }
    }

    #[test]
    fn a_decimal_comma_is_named_with_its_decimal_point_form() {
        let t = parse("x,y\n\"1,25\",2\n\"1,2,3\",2\n").unwrap();
        assert_eq!(
            t.number(&t.rows()[0], "x", None).unwrap_err().to_string(),
            "p.csv:2: column `x`: \"1,25\" is not a number: write it with a decimal point \
             (1.25), not a decimal comma"
        );
        assert_eq!(
            t.number(&t.rows()[1], "x", None).unwrap_err().to_string(),
            "p.csv:3: column `x`: \"1,2,3\" is not a number"
        );
    }

    #[test]
    fn a_read_error_names_the_file_and_leaves_the_reason_to_the_source() {
        let e = Table::read(Path::new("/nonexistent/p.csv"), &POSES).unwrap_err();
        assert_eq!(e.to_string(), "/nonexistent/p.csv: cannot read");
        let source = std::error::Error::source(&e).unwrap();
        let io = source.downcast_ref::<std::io::Error>().unwrap();
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    }

    #[test]
    fn standard_input_is_named_stdin() {
        assert_eq!(input_name(Path::new("-")), "<stdin>");
        assert_eq!(input_name(Path::new("./-")), "./-");
        assert!(is_stdin(Path::new("-")) && !is_stdin(Path::new("./-")));
    }
}
