//! Files as other software writes them: the header forms of tracker exports and controller
//! logs, read without a hand edit.
//!
//! A [`Dialect`] reader of a CSV table (the readers `*_as`) accepts, beyond tau's own form:
//!
//! - **Header names** in any case, with spaces, `_`, `-` and `.` ignored (`Point Name`,
//!   `point_name`, `POINTNAME` are one name), and the aliases of each column ([`Column::or`]:
//!   `point`, `name`, `point name`, `point id` for `id`; `axis1`, `cart1`, `joint1`, `j1`,
//!   `enc1`, `encoder1`, `rax_1` for `q1`). tau's own name wins over an alias; two aliases of
//!   one column in a header are refused as ambiguous.
//! - **A column map** ([`ColumnMap`], `--columns id="Point Name",x=X`): the named header
//!   column is read as the tau column, before any name or alias.
//! - **A unit in a column's name**: `X [mm]`, `x (m)`; every such unit must agree.
//! - **Comment lines** starting with `//` or `#`, above the header or among the rows (outside
//!   a quoted field); a comment `units: mm` (or `unit = millimetres`, ...) declares the file's
//!   unit.
//! - **Tabs** between fields, where the header line has tabs and no comma.
//! - **Columns tau does not read** (a `time` column, ...): passed over with a note naming
//!   them; refused with [`Dialect::strict`] (tau's own rule). A column that is one letter off a
//!   missing column of four letters or more (`wieght`) is refused in any case: a misspelt
//!   column is an error, not a silently ignored one.
//!
//! The declared unit of a file is then the flag's where one is given, else the file's own
//! (comment or column names), else metres; a flag that contradicts the file is refused
//! ([`UnitFlag::resolve`]).

use crate::table::{Column, DataError, Names, Table, separator_message};
use crate::units::{Declared, LengthUnit};
use std::borrow::Cow;
use std::collections::HashMap;
use std::str::FromStr;

/// An explicit column map: which header column each tau column is read from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ColumnMap {
    /// (tau column, header name), in the order given.
    pairs: Vec<(String, String)>,
}

impl ColumnMap {
    /// The pairs (tau column, header name), in the order given.
    pub fn pairs(&self) -> &[(String, String)] {
        &self.pairs
    }

    /// Whether the map names no column.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}

/// Splits `s` at the commas outside double quotes.
fn split_outside_quotes(s: &str) -> Vec<String> {
    let (mut parts, mut part, mut quoted) = (Vec::new(), String::new(), false);
    for ch in s.chars() {
        match ch {
            '"' => {
                quoted = !quoted;
                part.push(ch);
            }
            ',' if !quoted => parts.push(std::mem::take(&mut part)),
            _ => part.push(ch),
        }
    }
    parts.push(part);
    parts
}

impl FromStr for ColumnMap {
    type Err = String;
    /// `id="Point Name",x=X,y=Y,z=Z`: pairs `tau column=header name` separated by commas, a
    /// header name in double quotes where it holds a comma.
    fn from_str(s: &str) -> Result<ColumnMap, String> {
        let mut pairs: Vec<(String, String)> = Vec::new();
        for part in split_outside_quotes(s) {
            let Some((key, value)) = part.split_once('=') else {
                return Err(format!(
                    "{part:?} is not COLUMN=HEADER (e.g. id=\"Point Name\",x=X)"
                ));
            };
            let key = key.trim().to_ascii_lowercase();
            let value = value.trim();
            let value = value
                .strip_prefix('"')
                .and_then(|v| v.strip_suffix('"'))
                .unwrap_or(value)
                .trim();
            if key.is_empty() || value.is_empty() {
                return Err(format!("{part:?}: both sides of `=` must be given"));
            }
            if pairs.iter().any(|(k, _)| *k == key) {
                return Err(format!("column `{key}` is mapped twice"));
            }
            pairs.push((key, value.to_string()));
        }
        Ok(ColumnMap { pairs })
    }
}

/// How a reader takes a file written by other software (see the module docs).
#[derive(Clone, Debug)]
pub struct Dialect {
    /// The explicit column map.
    pub columns: ColumnMap,
    /// Refuse columns tau does not read (tau's own rule for its files).
    pub strict: bool,
    /// The flag of the column map, named in hints (`--columns`, `--tracker-columns`).
    pub flag: &'static str,
}

impl Default for Dialect {
    fn default() -> Dialect {
        Dialect {
            columns: ColumnMap::default(),
            strict: false,
            flag: "--columns",
        }
    }
}

impl Dialect {
    /// No column map, unread columns passed over, hints naming `flag`.
    pub fn new(flag: &'static str) -> Dialect {
        Dialect {
            flag,
            ..Dialect::default()
        }
    }
}

/// A unit a file states itself: in a comment or in its columns' names.
#[derive(Clone, Debug, PartialEq)]
pub struct FileUnit {
    /// The unit.
    pub unit: LengthUnit,
    /// The line that states it.
    pub line: u64,
    /// How it is stated, for messages: "`// units: mm`" or "column `X [mm]`".
    pub stated: String,
}

/// The unit flag of a file: the unit given on the command line, if any, and the flag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnitFlag {
    /// The unit the flag gives; `None`: not given.
    pub given: Option<LengthUnit>,
    /// The flag, named in messages and fixes (`--units`, `--tracker-units`).
    pub flag: &'static str,
}

impl UnitFlag {
    /// A flag named `flag` giving `given`.
    pub const fn new(given: Option<LengthUnit>, flag: &'static str) -> UnitFlag {
        UnitFlag { given, flag }
    }

    /// The unit the file `file` is read in: the flag's, else the one the file states, else
    /// metres; a flag against the file's statement is refused. With a note where the unit
    /// comes from the file.
    pub fn resolve(
        &self,
        file: &str,
        stated: Option<&FileUnit>,
    ) -> Result<(Declared, Option<String>), DataError> {
        match (self.given, stated) {
            (Some(g), Some(s)) if g != s.unit => Err(DataError::Header {
                file: file.to_string(),
                line: s.line,
                message: format!(
                    "{} says the file is in {}, but {} {} reads it as {}; drop the flag or make \
                     the two agree",
                    s.stated,
                    s.unit.name(),
                    self.flag,
                    g.symbol(),
                    g.name()
                ),
            }),
            (Some(g), _) => Ok((Declared::new(g, self.flag), None)),
            (None, Some(s)) => Ok((
                Declared::new(s.unit, self.flag),
                Some(format!(
                    "{file}: read in {}, as its line {} says ({})",
                    s.unit.name(),
                    s.line,
                    s.stated
                )),
            )),
            (None, None) => Ok((Declared::new(LengthUnit::Metre, self.flag), None)),
        }
    }
}

/// A comment line of a file: its line (1-based) and its text after the `//` or `#`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Comment {
    pub line: u64,
    pub text: String,
    /// The line as written, for messages.
    pub raw: String,
}

/// Whether a line, leading blanks dropped, is a comment: it starts with `//` or `#`.
pub(crate) fn comment_text(line: &str) -> Option<&str> {
    let t = line.trim_start();
    t.strip_prefix("//").or_else(|| t.strip_prefix('#'))
}

/// The bytes with every comment line emptied (its line end kept, so line numbers stay), and
/// the comments. A line inside a quoted field (an odd number of `"` before it) is no comment.
pub(crate) fn strip_comments(bytes: &[u8]) -> (Cow<'_, [u8]>, Vec<Comment>) {
    let mut comments = Vec::new();
    let mut out: Option<Vec<u8>> = None;
    let mut quoted = false;
    let mut start = 0;
    let mut line = 1u64;
    while start < bytes.len() {
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| start + p);
        let text = &bytes[start..end];
        let body = text.strip_suffix(b"\r").unwrap_or(text);
        let first = body.iter().position(|b| !matches!(b, b' ' | b'\t'));
        let is_comment =
            !quoted && first.is_some_and(|f| body[f] == b'#' || body[f..].starts_with(b"//"));
        if is_comment {
            let raw = String::from_utf8_lossy(body).trim().to_string();
            let text = comment_text(&raw).unwrap_or("").trim().to_string();
            comments.push(Comment { line, text, raw });
            let o = out.get_or_insert_with(|| bytes[..start].to_vec());
            if end < bytes.len() {
                o.push(b'\n');
            }
        } else {
            quoted ^= text.iter().filter(|&&b| b == b'"').count() % 2 == 1;
            if let Some(o) = out.as_mut() {
                o.extend_from_slice(&bytes[start..(end + 1).min(bytes.len())]);
            }
        }
        start = end + 1;
        line += 1;
    }
    match out {
        Some(o) => (Cow::Owned(o), comments),
        None => (Cow::Borrowed(bytes), comments),
    }
}

/// The unit a word names (`mm`, `millimetres`, `Millimeters`, `m`, `metres`, ...); `Err`
/// with the word for another unit of length (`in`, `inches`, `ft`, `cm`, ...).
pub(crate) fn unit_word(word: &str) -> Option<Result<LengthUnit, String>> {
    let w = word
        .trim_matches(|c: char| !c.is_ascii_alphanumeric())
        .to_ascii_lowercase();
    match w.as_str() {
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => {
            Some(Ok(LengthUnit::Millimetre))
        }
        "m" | "meter" | "meters" | "metre" | "metres" => Some(Ok(LengthUnit::Metre)),
        "in" | "inch" | "inches" | "ft" | "feet" | "foot" | "cm" | "centimeter" | "centimeters"
        | "centimetre" | "centimetres" | "um" | "micron" | "microns" => {
            Some(Err(word.trim().to_string()))
        }
        _ => None,
    }
}

/// The value of a `key: value` (or `key = value`) comment whose key holds `key`
/// (case-insensitive): `units: mm`, `Units = Millimeters`, `SA Version: 2023.1`.
pub(crate) fn comment_value<'a>(c: &'a Comment, key: &str) -> Option<&'a str> {
    let (k, v) = c.text.split_once([':', '='])?;
    let k = k.trim().to_ascii_lowercase();
    k.contains(key).then(|| v.trim())
}

/// The unit the comments state (`units: mm`); an unknown unit of length, or two comments
/// that disagree, are refused with the line.
pub(crate) fn comment_unit(
    file: &str,
    comments: &[Comment],
) -> Result<Option<FileUnit>, DataError> {
    let mut found: Option<FileUnit> = None;
    for c in comments {
        let Some(value) = comment_value(c, "unit") else {
            continue;
        };
        // The first word that is a unit: `mm`, or `Millimeters` of `Millimeters, Degrees`.
        let unit = value.split([' ', ',', ';', '\t']).find_map(unit_word);
        let unit = match unit {
            Some(Ok(u)) => u,
            Some(Err(w)) => {
                return Err(DataError::Header {
                    file: file.to_string(),
                    line: c.line,
                    message: format!(
                        "`{}`: unit of length {w:?} is not one tau reads (m or mm); export \
                         the file in millimetres or metres",
                        c.raw
                    ),
                });
            }
            None => continue,
        };
        let stated = FileUnit {
            unit,
            line: c.line,
            stated: format!("`{}`", c.raw),
        };
        match &found {
            Some(f) if f.unit != unit => {
                return Err(DataError::Header {
                    file: file.to_string(),
                    line: c.line,
                    message: format!(
                        "{} says {}, but line {} says {} ({}); which is it?",
                        stated.stated,
                        unit.name(),
                        f.line,
                        f.unit.name(),
                        f.stated
                    ),
                });
            }
            Some(_) => {}
            None => found = Some(stated),
        }
    }
    Ok(found)
}

/// The normal form of a header name: lower case, without spaces, `_`, `-` and `.`.
pub(crate) fn normal(name: &str) -> String {
    name.chars()
        .filter(|c| !matches!(c, ' ' | '\t' | '_' | '-' | '.'))
        .flat_map(char::to_lowercase)
        .collect()
}

/// A header name without a trailing unit in brackets (`X [mm]`, `x (m)`), and the unit.
fn unit_suffix(name: &str) -> (&str, Option<Result<LengthUnit, String>>) {
    let t = name.trim_end();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(inner) = t.strip_suffix(close)
            && let Some(at) = inner.rfind(open)
            && let Some(unit) = unit_word(&inner[at + 1..])
        {
            return (inner[..at].trim_end(), Some(unit));
        }
    }
    (t, None)
}

/// Edit distance of two short names (insertions, deletions, substitutions, transpositions).
fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// What the header of a dialect file says beyond the columns' places.
#[derive(Clone, Debug, Default)]
pub(crate) struct HeaderFacts {
    /// The unit the column names state (`X [mm]`).
    pub unit: Option<FileUnit>,
    /// The columns passed over, as written.
    pub unused: Vec<String>,
}

/// The positions of `columns` in the header `names` read by `dialect` (see the module docs).
pub(crate) fn resolve(
    names: &[String],
    header_line: u64,
    columns: &[Column],
    dialect: &Dialect,
    header_error: &dyn Fn(String) -> DataError,
) -> Result<(HashMap<String, usize>, HeaderFacts), DataError> {
    let mut facts = HeaderFacts::default();
    let mut bases: Vec<String> = Vec::with_capacity(names.len());
    for name in names {
        if let Some(message) = separator_message(name) {
            return Err(header_error(message));
        }
        let (base, unit) = unit_suffix(name);
        match unit {
            Some(Ok(u)) => match &facts.unit {
                Some(f) if f.unit != u => {
                    return Err(header_error(format!(
                        "column `{name}` says {}, but {} says {}; which is it?",
                        u.name(),
                        f.stated,
                        f.unit.name()
                    )));
                }
                Some(_) => {}
                None => {
                    facts.unit = Some(FileUnit {
                        unit: u,
                        line: header_line,
                        stated: format!("column `{name}`"),
                    })
                }
            },
            Some(Err(w)) => {
                return Err(header_error(format!(
                    "column `{name}`: unit of length {w:?} is not one tau reads (m or mm)"
                )));
            }
            None => {}
        }
        bases.push(normal(base));
    }
    let known = |key: &str| columns.iter().any(|c| c.name == key);
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut claimed = vec![false; names.len()];
    for (key, value) in dialect.columns.pairs() {
        if !known(key) {
            return Err(header_error(format!(
                "{} {key}={value}: `{key}` is not a column of this file (its columns are {})",
                dialect.flag,
                Names(columns)
            )));
        }
        let exact: Vec<usize> = (0..names.len()).filter(|&i| names[i] == *value).collect();
        let found = if exact.is_empty() {
            let v = normal(value);
            (0..names.len())
                .filter(|&i| normal(&names[i]) == v || bases[i] == v)
                .collect()
        } else {
            exact
        };
        match found[..] {
            [i] => {
                if claimed[i] {
                    return Err(header_error(format!(
                        "{} maps column `{}` twice",
                        dialect.flag, names[i]
                    )));
                }
                claimed[i] = true;
                index.insert(key.clone(), i);
            }
            [] => {
                return Err(header_error(format!(
                    "{} {key}={value}: the header has no column `{value}` (its columns are {})",
                    dialect.flag,
                    names.join(", ")
                )));
            }
            _ => {
                return Err(header_error(format!(
                    "{} {key}={value}: {} columns of the header are `{value}`",
                    dialect.flag,
                    found.len()
                )));
            }
        }
    }
    for c in columns {
        if index.contains_key(c.name) {
            continue;
        }
        let free = |i: &usize| !claimed[*i];
        let own: Vec<usize> = (0..names.len())
            .filter(free)
            .filter(|&i| bases[i] == c.name)
            .collect();
        if own.len() > 1 && own.iter().all(|&i| names[i] == names[own[0]]) {
            return Err(header_error(format!(
                "column `{}` appears twice",
                names[own[0]]
            )));
        }
        let found = if own.is_empty() {
            (0..names.len())
                .filter(free)
                .filter(|&i| c.aliases.contains(&bases[i].as_str()))
                .collect()
        } else {
            own
        };
        match found[..] {
            [] => {}
            [i] => {
                claimed[i] = true;
                index.insert(c.name.to_string(), i);
            }
            _ => {
                let listed: Vec<String> =
                    found.iter().map(|&i| format!("`{}`", names[i])).collect();
                return Err(header_error(format!(
                    "columns {} would all be read as `{}`: say which one with {} {}=\"{}\"",
                    listed.join(" and "),
                    c.name,
                    dialect.flag,
                    c.name,
                    names[found[0]]
                )));
            }
        }
    }
    let unused: Vec<usize> = (0..names.len()).filter(|&i| !claimed[i]).collect();
    for &i in &unused {
        let name = &names[i];
        if dialect.strict {
            return Err(header_error(format!(
                "unknown column `{name}` (the columns are {})",
                Names(columns)
            )));
        }
        let near = columns.iter().find(|c| {
            !index.contains_key(c.name)
                && c.name.len() >= 4
                && bases[i].len() >= 4
                && distance(&bases[i], c.name) == 1
        });
        if let Some(c) = near {
            return Err(header_error(format!(
                "column `{name}` is not one tau reads, but is one letter off `{}`: rename it, \
                 or map it with {} {}=\"{name}\"",
                c.name, dialect.flag, c.name
            )));
        }
    }
    for c in columns.iter().filter(|c| c.required) {
        if !index.contains_key(c.name) {
            let mut message = format!(
                "missing column `{}` (the columns are {})",
                c.name,
                Names(columns)
            );
            if !unused.is_empty() {
                let listed: Vec<String> =
                    unused.iter().map(|&i| format!("`{}`", names[i])).collect();
                message += &format!(
                    "; the header's columns not read are {}: map one with {} {}=NAME",
                    listed.join(", "),
                    dialect.flag,
                    c.name
                );
            }
            return Err(header_error(message));
        }
    }
    facts.unused = unused.iter().map(|&i| names[i].clone()).collect();
    Ok((index, facts))
}

/// The field separator of a dialect file: a tab where the first line that is not blank has a
/// tab and no comma, else the comma.
pub(crate) fn delimiter(bytes: &[u8]) -> u8 {
    let first = bytes
        .split(|&b| b == b'\n')
        .find(|l| l.iter().any(|b| !b.is_ascii_whitespace()));
    match first {
        Some(l) if l.contains(&b'\t') && !l.contains(&b',') => b'\t',
        _ => b',',
    }
}

/// A table read by a [`Dialect`]: the table, the unit the file states and the notes for the
/// user (columns passed over).
pub(crate) struct DialectTable {
    pub table: Table,
    pub unit: Option<FileUnit>,
    pub notes: Vec<String>,
}

/// Parses the bytes of a file named `file` with `columns`, read by `dialect`.
pub(crate) fn parse_table(
    file: &str,
    bytes: &[u8],
    columns: &[Column],
    dialect: &Dialect,
) -> Result<DialectTable, DataError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let (bytes, comments) = strip_comments(bytes);
    let delim = delimiter(&bytes);
    let facts = std::cell::RefCell::new(HeaderFacts::default());
    let resolve = |names: &[String], line: u64, header_error: &dyn Fn(String) -> DataError| {
        let (index, f) = resolve(names, line, columns, dialect, header_error)?;
        *facts.borrow_mut() = f;
        Ok(index)
    };
    let mut table = Table::parse_resolved(file, &bytes, delim, columns, Box::new(resolve))?;
    table.set_labels();
    let facts = facts.into_inner();
    let commented = comment_unit(file, &comments)?;
    let unit = match (commented, facts.unit) {
        (Some(c), Some(h)) if c.unit != h.unit => {
            return Err(DataError::Header {
                file: file.to_string(),
                line: h.line,
                message: format!(
                    "{} says {}, but {} on line {} says {}; which is it?",
                    h.stated,
                    h.unit.name(),
                    c.stated,
                    c.line,
                    c.unit.name()
                ),
            });
        }
        (Some(c), _) => Some(c),
        (None, h) => h,
    };
    let mut notes = Vec::new();
    // A row that starts with `#` or `//` is taken for a comment: say so, lest a point be
    // dropped unseen.
    let header_line = bytes
        .split(|&b| b == b'\n')
        .position(|l| l.iter().any(|b| !b.is_ascii_whitespace()))
        .map_or(0, |i| i as u64 + 1);
    let among: Vec<String> = comments
        .iter()
        .filter(|c| c.line > header_line)
        .map(|c| c.line.to_string())
        .collect();
    if !among.is_empty() {
        let shown = among.len().min(5);
        notes.push(format!(
            "{file}: {} comment line{} among the rows skipped (line{} {}{})",
            among.len(),
            if among.len() == 1 { "" } else { "s" },
            if among.len() == 1 { "" } else { "s" },
            among[..shown].join(", "),
            if among.len() > shown { ", ..." } else { "" }
        ));
    }
    if !facts.unused.is_empty() {
        let listed: Vec<String> = facts.unused.iter().map(|n| format!("`{n}`")).collect();
        notes.push(format!(
            "{file}: column{} {} not read (tau reads {}; {} refuses such columns)",
            if listed.len() == 1 { "" } else { "s" },
            listed.join(", "),
            Names(columns),
            "--strict"
        ));
    }
    Ok(DialectTable { table, unit, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_maps_parse_with_quoted_names() {
        let m: ColumnMap = "id=\"Point Name\",x=X, y = Y ,Z=\"a, b\"".parse().unwrap();
        let pairs: Vec<(&str, &str)> = m
            .pairs()
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        assert_eq!(
            pairs,
            [("id", "Point Name"), ("x", "X"), ("y", "Y"), ("z", "a, b")]
        );
        let m: ColumnMap = "id=Point Name".parse().unwrap();
        assert_eq!(m.pairs()[0].1, "Point Name");
        for bad in ["id", "id=", "=X", "x=X,x=Y"] {
            assert!(bad.parse::<ColumnMap>().is_err(), "{bad}");
        }
    }

    #[test]
    fn comments_are_emptied_keeping_the_lines() {
        let text = "// units: mm\n# frame: A\nid,x\n\"a\n# not a comment\",1\n  // two\r\nb,2";
        let (bytes, comments) = strip_comments(text.as_bytes());
        let got = std::str::from_utf8(&bytes).unwrap();
        assert_eq!(got, "\n\nid,x\n\"a\n# not a comment\",1\n\nb,2");
        let lines: Vec<u64> = comments.iter().map(|c| c.line).collect();
        assert_eq!(lines, [1, 2, 6]);
        assert_eq!(comments[0].text, "units: mm");
        assert_eq!(comments[2].raw, "// two");
        let (b, c) = strip_comments(b"x,y\n1,2\n");
        assert!(matches!(b, Cow::Borrowed(_)) && c.is_empty());
    }

    #[test]
    fn unit_comments_and_suffixes_name_the_unit() {
        let (_, c) = strip_comments(b"// SA version 2023\n// Units: Millimeters, Degrees\n");
        let u = comment_unit("f", &c).unwrap().unwrap();
        assert_eq!((u.unit, u.line), (LengthUnit::Millimetre, 2));
        let (_, c) = strip_comments(b"# unit = m\n");
        assert_eq!(
            comment_unit("f", &c).unwrap().unwrap().unit,
            LengthUnit::Metre
        );
        let (_, c) = strip_comments(b"// units: inches\n");
        let e = comment_unit("f", &c).unwrap_err().to_string();
        assert_eq!(
            e,
            "f:1: `// units: inches`: unit of length \"inches\" is not one tau reads (m or mm); \
             export the file in millimetres or metres"
        );
        let (_, c) = strip_comments(b"// units: mm\n// units: m\n");
        assert!(
            comment_unit("f", &c)
                .unwrap_err()
                .to_string()
                .starts_with("f:2: ")
        );
        assert_eq!(unit_suffix("X [mm]").0, "X");
        assert_eq!(unit_suffix("x (m)").1, Some(Ok(LengthUnit::Metre)));
        assert_eq!(unit_suffix("Point (A)"), ("Point (A)", None));
    }

    #[test]
    fn the_flag_wins_only_where_the_file_agrees() {
        let mm = FileUnit {
            unit: LengthUnit::Millimetre,
            line: 3,
            stated: "`// units: mm`".into(),
        };
        let none = UnitFlag::new(None, "--units");
        let (d, note) = none.resolve("T.csv", Some(&mm)).unwrap();
        assert_eq!(d.unit, LengthUnit::Millimetre);
        assert_eq!(
            note.unwrap(),
            "T.csv: read in millimetres, as its line 3 says (`// units: mm`)"
        );
        assert_eq!(
            none.resolve("T.csv", None).unwrap().0.unit,
            LengthUnit::Metre
        );
        let m = UnitFlag::new(Some(LengthUnit::Metre), "--tracker-units");
        assert_eq!(
            m.resolve("T.csv", Some(&mm)).unwrap_err().to_string(),
            "T.csv:3: `// units: mm` says the file is in millimetres, but --tracker-units m \
             reads it as metres; drop the flag or make the two agree"
        );
        let given = UnitFlag::new(Some(LengthUnit::Millimetre), "--units");
        assert_eq!(given.resolve("T.csv", Some(&mm)).unwrap().1, None);
    }

    #[test]
    fn edit_distance_counts_one_slip() {
        assert_eq!(distance("weight", "wieght"), 1);
        assert_eq!(distance("weight", "weigt"), 1);
        assert_eq!(distance("weight", "height"), 1);
        assert_eq!(distance("weight", "time"), 5);
        assert_eq!(distance("", "abc"), 3);
    }
}
