//! What the program rewriters share: the target handed to the caller's map, the unit of a
//! program, what to do with a target the map refuses, and what a rewrite reports.

/// A unit of length a program is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LengthUnit {
    /// Metres (CSV programs only; G-code has no metre mode).
    Metre,
    /// Millimetres (G-code `G21`).
    Millimetre,
    /// Inches, 25.4 mm (G-code `G20`).
    Inch,
}

impl LengthUnit {
    /// The value in metres of `v` in this unit.
    pub fn to_metres(self, v: f64) -> f64 {
        match self {
            LengthUnit::Metre => v,
            // A division is correctly rounded: 1.5 mm is the double nearest 0.0015 m.
            LengthUnit::Millimetre => v / 1000.0,
            LengthUnit::Inch => v * 0.0254,
        }
    }

    /// The value in this unit of `m` metres.
    pub fn from_metres(self, m: f64) -> f64 {
        match self {
            LengthUnit::Metre => m,
            LengthUnit::Millimetre => m * 1000.0,
            LengthUnit::Inch => m / 0.0254,
        }
    }

    /// The unit's symbol in files: `m`, `mm` or `in`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Metre => "m",
            LengthUnit::Millimetre => "mm",
            LengthUnit::Inch => "in",
        }
    }

    /// The unit of a symbol written by [`LengthUnit::symbol`].
    pub fn from_symbol(s: &str) -> Option<LengthUnit> {
        match s {
            "m" => Some(LengthUnit::Metre),
            "mm" => Some(LengthUnit::Millimetre),
            "in" => Some(LengthUnit::Inch),
            _ => None,
        }
    }
}

/// One target of a program, as the caller's map receives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The line of the program file it comes from (1-based; for CSV the line a record starts on).
    pub line: u64,
    /// The position the program means, metres, in the program's frame.
    pub position: [f64; 3],
    /// The configuration bits `c1, c2, c3` of a CSV row that has them; `None` otherwise.
    pub config: Option<[u8; 3]>,
}

/// The caller's map from a target to what the controller is to be given, in metres: a
/// compensated position (`command = FK_nominal(IK_calibrated(target))`) or the cart positions
/// `q1, q2, q3`, as [`Output`] says; `Err` with the reason when the target cannot be mapped.
pub trait Compensate {
    /// The command for `target`, metres, or why there is none.
    fn command(&mut self, target: &Target) -> Result<[f64; 3], String>;
}

impl<F> Compensate for F
where
    F: FnMut(&Target) -> Result<[f64; 3], String>,
{
    fn command(&mut self, target: &Target) -> Result<[f64; 3], String> {
        self(target)
    }
}

/// What the map returns, and so what the rewritten program holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Output {
    /// Positions `x, y, z`: the program keeps its axes and its unit.
    #[default]
    Position,
    /// Cart positions `q1, q2, q3`, written in the program's unit: in G-code on the letters of
    /// [`GcodeOptions::cart_letters`](crate::GcodeOptions::cart_letters), in CSV in columns
    /// `q1, q2, q3` in place of `x, y, z`.
    Carts,
}

/// What a rewrite does with a target the map refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OnUnreachable {
    /// Stop with an error at the first one (the file functions then write nothing).
    #[default]
    Stop,
    /// Leave its line as it was, list it in [`Summary::skipped`] and go on. Not with
    /// [`Output::Carts`]: a line left as it was would give its position as cart positions.
    Skip,
}

/// A line left as it was under [`OnUnreachable::Skip`].
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// Its line in the program file (1-based).
    pub line: u64,
    /// Its text, without the line end.
    pub text: String,
    /// The target the map refused, metres.
    pub target: [f64; 3],
    /// The map's reason.
    pub reason: String,
}

/// What a rewrite did.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Summary {
    /// Lines read (for CSV: physical lines, the header included).
    pub lines: u64,
    /// Targets given to the map (moves, or CSV rows).
    pub targets: u64,
    /// Lines left as they were because the map refused their target, in file order.
    pub skipped: Vec<Skipped>,
    /// G-code: the work coordinate system the program selects (`G54` ... `G59.3`, as written,
    /// upper case) before its first move, the frame the targets are in; `None` when it selects
    /// none (the controller's active one) and for CSV.
    pub work_offset: Option<String>,
}

/// A line's text for a message: lossy UTF-8, at most 200 characters.
pub(crate) fn line_text(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let s = s.trim_end_matches(['\r', '\n']);
    match s.char_indices().nth(200) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

/// `(x, y, z)` in metres to 6 decimals, for messages.
pub(crate) fn fmt_point(p: [f64; 3]) -> String {
    format!("({:.6}, {:.6}, {:.6})", p[0], p[1], p[2])
}

/// The line end of a line read with `read_until(b'\n')`: `\r\n`, `\n` or none.
pub(crate) fn split_line_end(line: &[u8]) -> (&[u8], &[u8]) {
    if line.ends_with(b"\r\n") {
        line.split_at(line.len() - 2)
    } else if line.ends_with(b"\n") {
        line.split_at(line.len() - 1)
    } else {
        (line, &[])
    }
}
