//! G-code programs rewritten line by line: every `G0`/`G1` target replaced by the caller's
//! command for it, every other byte kept.
//!
//! One pass, one line in memory at a time: the time is linear in the program and the memory
//! is that of its longest line (and of the list of skipped lines). The rules (what is refused,
//! where missing axes go, the precision) are in the crate's README, section "G-code".

use crate::error::{ProgramError, Refusal};
use crate::number::{self, Style};
use crate::program::{
    Compensate, LengthUnit, OnUnreachable, Output, Skipped, Summary, Target, line_text,
    split_line_end,
};
use std::io::{BufRead, Write};
use std::ops::Range;

/// How a G-code program is read and rewritten.
#[derive(Clone, Debug, PartialEq)]
pub struct GcodeOptions {
    /// The input's name in messages (a file's path).
    pub name: String,
    /// The unit before the program's first `G20`/`G21`: `Some(Millimetre)` by default (as
    /// `G21`, the power-on unit of most controllers); `None` refuses a move before either.
    pub initial_unit: Option<LengthUnit>,
    /// What to do with a target the map refuses.
    pub on_unreachable: OnUnreachable,
    /// Whether the map returns positions or cart positions.
    pub output: Output,
    /// With [`Output::Carts`]: the letters `q1, q2, q3` are written on, in place of `X, Y, Z`
    /// (default `X, Y, Z`: a controller that runs the three carts as its linear axes X, Y, Z).
    /// Each one of `A B C U V W X Y Z`, all different.
    pub cart_letters: [char; 3],
    /// The fewest decimals a rewritten coordinate gets (default 0: as many as written).
    pub min_decimals: usize,
}

impl Default for GcodeOptions {
    fn default() -> Self {
        GcodeOptions {
            name: "<input>".to_string(),
            initial_unit: Some(LengthUnit::Millimetre),
            on_unreachable: OnUnreachable::Stop,
            output: Output::Position,
            cart_letters: ['X', 'Y', 'Z'],
            min_decimals: 0,
        }
    }
}

impl GcodeOptions {
    /// The cart letters, upper case, once checked.
    fn checked_letters(&self) -> Result<[u8; 3], ProgramError> {
        if self.initial_unit == Some(LengthUnit::Metre) {
            return Err(ProgramError::Options(
                "G-code has no metre unit: the initial unit is millimetres (G21) or inches (G20)"
                    .to_string(),
            ));
        }
        if self.output == Output::Carts && self.on_unreachable == OnUnreachable::Skip {
            return Err(ProgramError::Options(
                "skipping unreachable targets is not possible with cart targets: a line left as it was would give its position as cart positions".to_string(),
            ));
        }
        let mut letters = [0u8; 3];
        for (i, c) in self.cart_letters.iter().enumerate() {
            let u = c.to_ascii_uppercase();
            if !"ABCUVWXYZ".contains(u) {
                return Err(ProgramError::Options(format!(
                    "cart letter `{c}` is not one of A B C U V W X Y Z"
                )));
            }
            letters[i] = u as u8;
        }
        if letters[0] == letters[1] || letters[0] == letters[2] || letters[1] == letters[2] {
            return Err(ProgramError::Options(format!(
                "the cart letters {:?} are not three different letters",
                self.cart_letters
            )));
        }
        Ok(letters)
    }
}

/// Rewrites the G-code program `input` into `output`: every move's target `t` becomes
/// `command(t)`, in the target's unit and precision; every other byte is kept.
///
/// On an error, `output` holds the lines before it: write to a file that is discarded on
/// error ([`rewrite_gcode_file`](crate::rewrite_gcode_file) does) for "write nothing".
pub fn rewrite_gcode<R: BufRead, W: Write, C: Compensate>(
    mut input: R,
    output: W,
    options: &GcodeOptions,
    mut compensate: C,
) -> Result<Summary, ProgramError> {
    let letters = options.checked_letters()?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, output);
    let write_err = |source| ProgramError::Write {
        name: "the rewritten program".to_string(),
        source,
    };
    let mut state = State::new(options, letters);
    let mut line = Vec::new();
    let mut written = Vec::new();
    let mut number = 0u64;
    loop {
        line.clear();
        let n = input
            .read_until(b'\n', &mut line)
            .map_err(|source| ProgramError::Read {
                name: options.name.clone(),
                source,
            })?;
        if n == 0 {
            break;
        }
        number += 1;
        written.clear();
        state.line(number, &line, &mut compensate, &mut written)?;
        out.write_all(&written).map_err(write_err)?;
    }
    out.flush().map_err(write_err)?;
    state.summary.lines = number;
    Ok(state.summary)
}

/// One word of a line: its letter (upper case), where it is and its number.
#[derive(Clone, Debug)]
struct Word {
    letter: u8,
    letter_at: usize,
    number: Range<usize>,
    value: f64,
    style: Style,
}

/// What a line is, beside its words.
#[derive(Clone, Copy, Debug, Default)]
struct Lexed {
    /// A `%` program delimiter line: kept as it is, not read.
    percent: bool,
    /// A `/` block-delete line.
    block_delete: bool,
}

/// The G-code motion modes tau rewrites.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Motion {
    Rapid,
    Linear,
}

/// A move found on a line, before the map is asked.
struct Move {
    /// The target, metres.
    target: [f64; 3],
    /// The words naming X, Y, Z (indices into the line's words).
    axes: [Option<usize>; 3],
    /// The unit in force on the line.
    unit: LengthUnit,
    block_delete: bool,
}

/// The modal state of the program as it is read, and of the program as it is written.
struct State<'a> {
    options: &'a GcodeOptions,
    /// The cart letters (upper case) where they replace X, Y, Z.
    rename: Option<[u8; 3]>,
    unit: Option<LengthUnit>,
    motion: Option<Motion>,
    /// The program's modal target, metres (`None` where not known yet).
    target: [Option<f64>; 3],
    /// What the controller holds after the lines written so far, metres (carts with
    /// [`Output::Carts`]).
    out: [Option<f64>; 3],
    /// The style and unit of the word each axis was last written with.
    style: [Option<(Style, LengthUnit)>; 3],
    /// The block-delete line whose axis value holds only when that block runs.
    ambiguous: [Option<u64>; 3],
    /// Axes a block-delete line wrote: what the controller holds depends on that block.
    out_ambiguous: [bool; 3],
    work_offset: Option<u16>,
    first_move: Option<u64>,
    words: Vec<Word>,
    scratch: Vec<u8>,
    summary: Summary,
}

const AXES: [u8; 3] = [b'X', b'Y', b'Z'];
const BOM: &[u8] = b"\xEF\xBB\xBF";

impl<'a> State<'a> {
    fn new(options: &'a GcodeOptions, letters: [u8; 3]) -> Self {
        State {
            options,
            rename: (options.output == Output::Carts && letters != AXES).then_some(letters),
            unit: options.initial_unit,
            motion: None,
            target: [None; 3],
            out: [None; 3],
            style: [None; 3],
            ambiguous: [None; 3],
            out_ambiguous: [false; 3],
            work_offset: None,
            first_move: None,
            words: Vec::new(),
            scratch: Vec::new(),
            summary: Summary::default(),
        }
    }

    /// Reads line `number` (with its line end) and appends what is written for it to `out`.
    fn line<C: Compensate>(
        &mut self,
        number: u64,
        line: &[u8],
        compensate: &mut C,
        out: &mut Vec<u8>,
    ) -> Result<(), ProgramError> {
        let (body, end) = split_line_end(line);
        let options = self.options;
        let refused = |refusal| ProgramError::Refused {
            name: options.name.clone(),
            line: number,
            text: line_text(body),
            refusal,
        };
        let mv = match self.analyse(number, body) {
            Ok(Some(mv)) => mv,
            Ok(None) => {
                out.extend_from_slice(line);
                return Ok(());
            }
            Err(refusal) => return Err(refused(refusal)),
        };
        self.summary.targets += 1;
        let target = Target {
            line: number,
            position: mv.target,
            config: None,
        };
        match compensate.command(&target) {
            Ok(command) if command.iter().all(|c| c.is_finite()) => {
                self.write_move(number, body, &mv, command, out);
                out.extend_from_slice(end);
            }
            Ok(command) => {
                return Err(ProgramError::NotFinite {
                    name: self.options.name.clone(),
                    line: number,
                    target: mv.target,
                    command,
                });
            }
            Err(reason) => match self.options.on_unreachable {
                OnUnreachable::Stop => {
                    return Err(ProgramError::Unreachable {
                        name: self.options.name.clone(),
                        line: number,
                        text: line_text(body),
                        target: mv.target,
                        reason,
                    });
                }
                OnUnreachable::Skip => {
                    self.keep_move(number, &mv);
                    out.extend_from_slice(line);
                    self.summary.skipped.push(Skipped {
                        line: number,
                        text: line_text(body),
                        target: mv.target,
                        reason,
                    });
                }
            },
        }
        Ok(())
    }

    /// The line's words and modal codes taken into the state; its move, if it has one.
    fn analyse(&mut self, number: u64, body: &[u8]) -> Result<Option<Move>, Refusal> {
        let lexed = lex(body, &mut self.words)?;
        if lexed.percent {
            return Ok(None);
        }
        let mut motion: Option<(Motion, u16)> = None;
        let mut cancel = false;
        let mut unit: Option<(LengthUnit, u16)> = None;
        let mut work_offset: Option<u16> = None;
        let mut home: Option<u16> = None;
        let mut dwell = false;
        let mut axes: [Option<usize>; 3] = [None; 3];
        let mut o_word = false;
        let mut others = 0;
        for (k, w) in self.words.iter().enumerate() {
            if let Some(letters) = self.rename
                && letters.contains(&w.letter)
                && !AXES.contains(&w.letter)
            {
                return Err(Refusal::CartLetter {
                    letter: w.letter as char,
                    letters: letters.iter().map(|&c| c as char).collect(),
                });
            }
            match w.letter {
                b'G' => {
                    let code = g_code(w, body)?;
                    let group = |held: Option<u16>| match held {
                        Some(first) => Err(Refusal::TwoCodes {
                            first: g_name(first),
                            second: g_name(code),
                        }),
                        None => Ok(()),
                    };
                    match code {
                        0 | 10 | 800 => {
                            group(motion.map(|m| m.1).or(cancel.then_some(800)))?;
                            match code {
                                0 => motion = Some((Motion::Rapid, code)),
                                10 => motion = Some((Motion::Linear, code)),
                                _ => cancel = true,
                            }
                        }
                        200 | 210 => {
                            group(unit.map(|u| u.1))?;
                            let u = if code == 200 {
                                LengthUnit::Inch
                            } else {
                                LengthUnit::Millimetre
                            };
                            unit = Some((u, code));
                        }
                        540 | 550 | 560 | 570 | 580 | 590 | 591 | 592 | 593 => {
                            group(work_offset)?;
                            work_offset = Some(code);
                        }
                        280 | 300 | 281 | 301 => home = Some(code),
                        40 => dwell = true,
                        // Planes, cutter radius and tool length compensation, path control,
                        // feed and spindle modes, cycle return levels, absolute mode and the
                        // arc-centre modes (arcs are refused): they leave targets as they are.
                        170 | 171 | 180 | 181 | 190 | 191 | 400 | 410 | 411 | 420 | 421 | 430
                        | 490 | 610 | 611 | 640 | 900 | 901 | 911 | 930 | 940 | 950 | 960 | 970
                        | 980 | 990 => {}
                        _ => return Err(refuse_code(code)),
                    }
                    others += 1;
                }
                b'M' => {
                    if w.value == 98.0 || w.value == 99.0 {
                        return Err(Refusal::Subprogram {
                            code: format!("M{}", w.value),
                        });
                    }
                    others += 1;
                }
                b'X' | b'Y' | b'Z' => {
                    let a = (w.letter - b'X') as usize;
                    if axes[a].is_some() {
                        return Err(Refusal::Repeated {
                            letter: w.letter as char,
                        });
                    }
                    axes[a] = Some(k);
                    others += 1;
                }
                b'O' => o_word = true,
                b'N' => {}
                _ => others += 1,
            }
        }
        if o_word && others > 0 {
            return Err(Refusal::OWord);
        }
        let has_axes = axes.iter().any(Option::is_some);
        if has_axes {
            if dwell {
                return Err(Refusal::DwellWithAxes);
            }
            if let Some(code) = home {
                return Err(Refusal::HomeWithAxes { code: g_name(code) });
            }
        }
        if lexed.block_delete {
            let modal = |code: u16| Err(Refusal::BlockDeleteModal { code: g_name(code) });
            if let Some((m, code)) = motion
                && Some(m) != self.motion
            {
                return modal(code);
            }
            if cancel && self.motion.is_some() {
                return modal(800);
            }
            if let Some((u, code)) = unit
                && Some(u) != self.unit
            {
                return modal(code);
            }
            if let Some(code) = work_offset
                && Some(code) != self.work_offset
            {
                return modal(code);
            }
            if let Some(code) = home
                && (code == 280 || code == 300)
            {
                return modal(code);
            }
        }
        if let Some((u, _)) = unit {
            self.unit = Some(u);
        }
        if cancel {
            self.motion = None;
        }
        if let Some((m, _)) = motion {
            self.motion = Some(m);
        }
        if let Some(code) = work_offset
            && Some(code) != self.work_offset
        {
            if let Some(first_move) = self.first_move {
                return Err(Refusal::WorkOffsetChange {
                    code: g_name(code),
                    previous: self.work_offset.map(g_name),
                    first_move,
                });
            }
            self.work_offset = Some(code);
            self.summary.work_offset = Some(g_name(code));
        }
        if home == Some(280) || home == Some(300) {
            // The move ends at the controller's reference position, which tau does not know.
            self.target = [None; 3];
            self.out = [None; 3];
            self.ambiguous = [None; 3];
            self.out_ambiguous = [false; 3];
        }
        if !has_axes {
            return Ok(None);
        }
        if self.motion.is_none() {
            return Err(Refusal::NoMotion);
        }
        let unit = self.unit.ok_or(Refusal::NoUnit)?;
        let mut target = [0.0; 3];
        let mut missing = Vec::new();
        for a in 0..3 {
            match (axes[a], self.target[a]) {
                (Some(k), _) => target[a] = unit.to_metres(self.words[k].value),
                (None, Some(t)) => {
                    if let Some(line) = self.ambiguous[a] {
                        return Err(Refusal::BlockDeleteAmbiguous {
                            axis: AXES[a] as char,
                            line,
                        });
                    }
                    target[a] = t;
                }
                (None, None) => missing.push(AXES[a] as char),
            }
        }
        if !missing.is_empty() {
            let names: Vec<String> = missing.iter().map(char::to_string).collect();
            return Err(Refusal::UnknownStart {
                missing: names.join(" and "),
            });
        }
        self.first_move.get_or_insert(number);
        Ok(Some(Move {
            target,
            axes,
            unit,
            block_delete: lexed.block_delete,
        }))
    }

    /// The state after a move line written as it was (its target skipped).
    fn keep_move(&mut self, number: u64, mv: &Move) {
        for a in 0..3 {
            if let Some(k) = mv.axes[a] {
                self.target[a] = Some(mv.target[a]);
                self.out[a] = Some(mv.target[a]);
                self.style[a] = Some((self.words[k].style, mv.unit));
                self.mark(a, number, mv.block_delete, true);
            }
        }
    }

    /// Records that axis `a` was named on line `number` (`named`) or only written.
    fn mark(&mut self, a: usize, number: u64, block_delete: bool, named: bool) {
        if block_delete {
            if named {
                self.ambiguous[a] = Some(number);
            }
            self.out_ambiguous[a] = true;
        } else {
            if named {
                self.ambiguous[a] = None;
            }
            self.out_ambiguous[a] = false;
        }
    }

    /// Appends the move line `body` with its coordinates replaced by `command` (metres), and
    /// the axes it does not name where the controller's value differs, to `out`.
    fn write_move(
        &mut self,
        number: u64,
        body: &[u8],
        mv: &Move,
        command: [f64; 3],
        out: &mut Vec<u8>,
    ) {
        let unit = mv.unit;
        let last = mv
            .axes
            .iter()
            .flatten()
            .copied()
            .max()
            .expect("a move names an axis");
        let mut pos = 0;
        for k in 0..self.words.len() {
            let w = &self.words[k];
            let Some(a) = AXES.iter().position(|&c| c == w.letter) else {
                continue;
            };
            out.extend_from_slice(&body[pos..w.letter_at]);
            out.push(self.letter(a, body[w.letter_at]));
            out.extend_from_slice(&body[w.letter_at + 1..w.number.start]);
            let value = number::write_replacing(
                out,
                &mut self.scratch,
                &body[w.number.clone()],
                w.value,
                unit.from_metres(command[a]),
                &w.style,
                self.options.min_decimals,
            );
            self.out[a] = Some(unit.to_metres(value));
            self.style[a] = Some((w.style, unit));
            self.target[a] = Some(mv.target[a]);
            pos = w.number.end;
            if k == last {
                self.append_missing(number, body, mv, command, out);
            }
        }
        out.extend_from_slice(&body[pos..]);
        for a in 0..3 {
            if mv.axes[a].is_some() {
                self.mark(a, number, mv.block_delete, true);
            }
        }
    }

    /// Appends the words for the axes the move does not name, where the controller's value,
    /// printed as the word would be, differs from the command's.
    fn append_missing(
        &mut self,
        number: u64,
        body: &[u8],
        mv: &Move,
        command: [f64; 3],
        out: &mut Vec<u8>,
    ) {
        let unit = mv.unit;
        let last = &self.words[mv.axes.iter().flatten().copied().max().expect("an axis")];
        // The blank before the last axis word, else the one after it; none on a line whose
        // words touch (`G1X1F100`); a space where the word stands alone.
        let before = last.letter_at.checked_sub(1).map(|i| body[i]);
        let after = body.get(last.number.end).copied();
        let separator = match (before, after) {
            (Some(c @ (b' ' | b'\t')), _) | (_, Some(c @ (b' ' | b'\t'))) => Some(c),
            (None | Some(b'/'), None) => Some(b' '),
            _ => None,
        };
        let (case, line_style) = (body[last.letter_at], last.style);
        for a in 0..3 {
            if mv.axes[a].is_some() {
                continue;
            }
            let style = match self.style[a] {
                Some((s, u)) if u == unit => s,
                _ => line_style,
            };
            let v = unit.from_metres(command[a]);
            let min = self.options.min_decimals;
            if let Some(held) = self.out[a]
                && !self.out_ambiguous[a]
                && number::prints_same(&mut self.scratch, v, unit.from_metres(held), &style, min)
            {
                continue;
            }
            if let Some(c) = separator {
                out.push(c);
            }
            out.push(self.letter(a, case));
            let value = number::write(out, v, &style, min);
            self.out[a] = Some(unit.to_metres(value));
            self.style[a] = Some((style, unit));
            self.mark(a, number, mv.block_delete, false);
        }
    }

    /// The letter axis `a` is written on, in the case of `like`.
    fn letter(&self, a: usize, like: u8) -> u8 {
        let upper = match self.rename {
            Some(letters) => letters[a],
            None => AXES[a],
        };
        if like.is_ascii_lowercase() {
            upper.to_ascii_lowercase()
        } else {
            upper
        }
    }
}

/// The words of `body` into `words`; comments, spaces and `N` numbers are kept by the caller
/// copying the bytes between words.
fn lex(body: &[u8], words: &mut Vec<Word>) -> Result<Lexed, Refusal> {
    words.clear();
    let mut lexed = Lexed::default();
    let mut i = if body.starts_with(BOM) { BOM.len() } else { 0 };
    let blank = |c: u8| c == b' ' || c == b'\t' || c == b'\r';
    while i < body.len() && blank(body[i]) {
        i += 1;
    }
    match body.get(i) {
        Some(b'%') => {
            lexed.percent = true;
            return Ok(lexed);
        }
        Some(b'/') => {
            lexed.block_delete = true;
            i += 1;
        }
        _ => {}
    }
    while i < body.len() {
        let c = body[i];
        if blank(c) {
            i += 1;
            continue;
        }
        match c {
            b'(' => match body[i + 1..].iter().position(|&c| c == b')') {
                Some(p) => i += p + 2,
                None => return Err(Refusal::UnclosedComment),
            },
            b';' => break,
            b'#' | b'[' | b']' => return Err(Refusal::Expression),
            c if c.is_ascii_alphabetic() => {
                let letter_at = i;
                i += 1;
                while i < body.len() && (body[i] == b' ' || body[i] == b'\t') {
                    i += 1;
                }
                let start = i;
                while i < body.len() && matches!(body[i], b'0'..=b'9' | b'.' | b'+' | b'-') {
                    i += 1;
                }
                let text = &body[start..i];
                match number::parse(text, false) {
                    Some((value, style)) => words.push(Word {
                        letter: c.to_ascii_uppercase(),
                        letter_at,
                        number: start..i,
                        value,
                        style,
                    }),
                    None if text.is_empty() && matches!(body.get(i), Some(b'#' | b'[')) => {
                        return Err(Refusal::Expression);
                    }
                    None if words.iter().any(|w| w.letter == b'O') => return Err(Refusal::OWord),
                    None => {
                        return Err(Refusal::Malformed {
                            letter: c.to_ascii_uppercase() as char,
                            text: String::from_utf8_lossy(text).into_owned(),
                        });
                    }
                }
            }
            _ => {
                let len = utf8_len(c).min(body.len() - i);
                return Err(Refusal::UnexpectedCharacter {
                    ch: String::from_utf8_lossy(&body[i..i + len]).into_owned(),
                });
            }
        }
    }
    Ok(lexed)
}

/// The length of the UTF-8 sequence that starts with `c` (1 for a stray byte).
fn utf8_len(c: u8) -> usize {
    match c {
        0xC0..=0xDF => 2,
        0xE0..=0xEF => 3,
        0xF0..=0xF7 => 4,
        _ => 1,
    }
}

/// A G word's code in tenths (`G59.1` is 591), or its refusal.
fn g_code(w: &Word, body: &[u8]) -> Result<u16, Refusal> {
    let tenths = w.value * 10.0;
    if w.value < 0.0 || tenths > 9999.0 || (tenths - tenths.round()).abs() > 1e-6 {
        return Err(Refusal::Unsupported {
            code: format!("G{}", String::from_utf8_lossy(&body[w.number.clone()])),
            why: "is not a G code",
        });
    }
    Ok(tenths.round() as u16)
}

/// The name of a G code in tenths: `G1`, `G59.1`.
fn g_name(tenths: u16) -> String {
    if tenths.is_multiple_of(10) {
        format!("G{}", tenths / 10)
    } else {
        format!("G{}.{}", tenths / 10, tenths % 10)
    }
}

/// Why a G code (tenths) that is not kept is refused.
fn refuse_code(code: u16) -> Refusal {
    let name = g_name(code);
    let frame = |what| Refusal::Frame {
        code: g_name(code),
        what,
    };
    let unsupported = |why| Refusal::Unsupported {
        code: g_name(code),
        why,
    };
    match code {
        20 | 30 => Refusal::Arc { code: name },
        910 => Refusal::Incremental { code: name },
        920..=923 | 520 => frame("sets a coordinate offset"),
        100 => frame("writes offsets or tool data into the controller"),
        530 => frame("moves in machine coordinates"),
        650 | 660 | 661 | 670 => Refusal::Subprogram { code: name },
        730 | 740 | 760 | 810..=899 => {
            unsupported("is a canned cycle: the controller computes its moves")
        }
        380..=389 | 310 => unsupported("is a probing move"),
        320 | 330 | 331 => unsupported("is a threading move"),
        50..=69 => unsupported("is a spline move"),
        120 | 130 => unsupported("is a circular pocket (an arc)"),
        150 | 160 => unsupported("switches polar coordinates: X and Y would not be a position"),
        501 | 510 | 511 | 680 | 681 | 682 | 690 => {
            unsupported("scales, mirrors or rotates the coordinate system")
        }
        70 | 80 => unsupported("switches lathe diameter or radius mode"),
        _ => unsupported(
            "is not one of the codes tau compensate keeps (G0 G1 G4 G17-G19 G20 G21 G28 G30 G40-G43 G49 G54-G59.3 G61 G64 G80 G90 G90.1 G91.1 G93-G99: see the README, G-code)",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(line: &str) -> Vec<(char, String)> {
        let mut w = Vec::new();
        lex(line.as_bytes(), &mut w).unwrap();
        w.iter()
            .map(|w| (w.letter as char, line[w.number.clone()].to_string()))
            .collect()
    }

    #[test]
    fn lexes_words_comments_and_spaces() {
        assert_eq!(
            words("N10 g1x1.5 Y -2 (a (comment) Z 3. ; rest X9"),
            [
                ('N', "10".to_string()),
                ('G', "1".to_string()),
                ('X', "1.5".to_string()),
                ('Y', "-2".to_string()),
                ('Z', "3.".to_string())
            ]
        );
    }

    #[test]
    fn g_names() {
        assert_eq!(g_name(10), "G1");
        assert_eq!(g_name(591), "G59.1");
    }
}
