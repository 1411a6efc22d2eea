//! Why a program cannot be rewritten: every error names the input, the line and what is wrong
//! with it.

use crate::program::fmt_point;
use std::path::PathBuf;

/// Why a G-code or CSV program cannot be rewritten.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProgramError {
    /// A G-code line tau compensate refuses to rewrite.
    #[error("{name}:{line}: `{text}`: {refusal}")]
    Refused {
        /// The input's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// Its text.
        text: String,
        /// Why.
        refusal: Refusal,
    },
    /// A CSV field that cannot be read.
    #[error("{name}:{line}: column `{column}`: \"{value}\" {problem}")]
    Field {
        /// The input's name.
        name: String,
        /// The line the record starts on (1-based).
        line: u64,
        /// The column's name.
        column: String,
        /// The field as written (without its quotes).
        value: String,
        /// What is wrong with it, as the rest of a sentence.
        problem: String,
    },
    /// A CSV record or header that cannot be read.
    #[error("{name}:{line}: {message}")]
    Record {
        /// The input's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// The map refused a target under [`OnUnreachable::Stop`](crate::OnUnreachable::Stop).
    #[error("{name}:{line}: `{text}`: target {} m cannot be compensated: {reason}", fmt_point(*.target))]
    Unreachable {
        /// The input's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// Its text.
        text: String,
        /// The target, metres.
        target: [f64; 3],
        /// The map's reason.
        reason: String,
    },
    /// The map returned a command that is not a finite number.
    #[error("{name}:{line}: the compensation of target {} m returned {:?}, which is not a finite command", fmt_point(*.target), .command)]
    NotFinite {
        /// The input's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// The target, metres.
        target: [f64; 3],
        /// What the map returned.
        command: [f64; 3],
    },
    /// Options that do not go together.
    #[error("{0}")]
    Options(String),
    /// The input cannot be read.
    #[error("cannot read {name}")]
    Read {
        /// The input's name.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// The output cannot be written.
    #[error("cannot write {name}")]
    Write {
        /// The output's name.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// The output's folder does not exist.
    #[error("cannot write {}: folder {} does not exist", .path.display(), .folder.display())]
    NoFolder {
        /// The output file.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// The output would replace the input.
    #[error("{} is the input and the output: write the rewritten program to another file", .output.display())]
    SameFile {
        /// The input file.
        input: PathBuf,
        /// The output file.
        output: PathBuf,
    },
}

/// Why a G-code line is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    /// `G2`/`G3`.
    #[error(
        "{code} is an arc: arcs are not rewritten (a compensated arc is no longer an arc); have the CAM post-processor write arcs as G1 segments"
    )]
    Arc {
        /// The code, e.g. `G2`.
        code: String,
    },
    /// `G91`.
    #[error(
        "{code} selects incremental distance mode: only absolute targets (G90) can be compensated; post-process the program in G90"
    )]
    Incremental {
        /// The code.
        code: String,
    },
    /// `G92`, `G92.x`, `G52`, `G10`, `G53`: a target in a frame tau does not know.
    #[error(
        "{code} {what}: its targets, or those after it, are in a frame tau compensate does not know"
    )]
    Frame {
        /// The code.
        code: String,
        /// What it does.
        what: &'static str,
    },
    /// A work coordinate system selected after the first move, other than the one in force.
    #[error(
        "{code} selects another work coordinate system than {} after the first move (line {first_move}): the targets before and after it would be in different frames; select one once, before the first move",
        .previous.as_deref().unwrap_or("the controller's active one")
    )]
    WorkOffsetChange {
        /// The code.
        code: String,
        /// The one in force, if the program selected one.
        previous: Option<String>,
        /// The line of the first move.
        first_move: u64,
    },
    /// `G28`/`G30` (and `.1`) with axis words.
    #[error(
        "{code} with axis words: they are an intermediate point and the move ends at the controller's reference position; write {code} without axis words (after a G0 to the intermediate point)"
    )]
    HomeWithAxes {
        /// The code.
        code: String,
    },
    /// `G4` with axis words.
    #[error(
        "G4 with axis words: on some controllers `G4 X..` is a dwell time, not a target; write the dwell with P"
    )]
    DwellWithAxes,
    /// `M98`, `M99`, `G65`, `G66`: subprograms and macros.
    #[error(
        "{code} calls or leaves a subprogram or macro: the position inside it depends on its caller; expand subprograms before compensating"
    )]
    Subprogram {
        /// The code.
        code: String,
    },
    /// An O word beside other words (o-word subroutines and control flow).
    #[error(
        "an O word with other words: o-word subroutines and control flow are not supported; a program number (`O1234`) stands alone on its line"
    )]
    OWord,
    /// A G code that is neither a move tau rewrites nor a modal code known to keep the targets.
    #[error("{code} {why}")]
    Unsupported {
        /// The code as written.
        code: String,
        /// Why, as the rest of a sentence.
        why: &'static str,
    },
    /// `#` parameters or `[...]` expressions.
    #[error(
        "parameters and expressions (`#`, `[...]`) are not supported: the target cannot be known without running the program"
    )]
    Expression,
    /// A move that leaves an axis to a position no line has given.
    #[error(
        "the move leaves {missing} to the position before it, which is not known (the machine's position before the program, or after G28/G30, is the controller's): name X, Y and Z on the program's first move and on the first move after a G28/G30, for example a `G0 X.. Y.. Z..` to a safe point"
    )]
    UnknownStart {
        /// The axes, e.g. `Y and Z`.
        missing: String,
    },
    /// Axis words with no `G0`/`G1` in force.
    #[error(
        "axis words with no G0 or G1 in force (before the program's first G0/G1, or after G80): write G0 or G1 on this line"
    )]
    NoMotion,
    /// A move before `G20`/`G21` when no initial unit is set.
    #[error(
        "a move before G20 or G21, and no unit is assumed: write G21 (mm) or G20 (inch) before the first move"
    )]
    NoUnit,
    /// A letter without a number.
    #[error("`{letter}` {}", if .text.is_empty() { "has no number".to_string() } else { format!("is followed by \"{}\", which is not a number", .text) })]
    Malformed {
        /// The word's letter.
        letter: char,
        /// What follows it.
        text: String,
    },
    /// A character that is no part of a word or comment.
    #[error(
        "`{ch}` is not part of a G-code word (a word is a letter and a number; comments are `(...)` and `; ...`)"
    )]
    UnexpectedCharacter {
        /// The character.
        ch: String,
    },
    /// `(` without `)`.
    #[error("a comment `(` is not closed on its line")]
    UnclosedComment,
    /// An axis word twice.
    #[error("`{letter}` appears twice on the line")]
    Repeated {
        /// The letter.
        letter: char,
    },
    /// Two codes of one modal group.
    #[error("{first} and {second} are in one modal group: a line may hold one of them")]
    TwoCodes {
        /// The first code.
        first: String,
        /// The second.
        second: String,
    },
    /// A block-delete line that changes a modal setting.
    #[error(
        "a block-delete line (`/`) that changes a modal setting ({code}): the lines after it would mean other targets with the block run and with it skipped; move {code} to a line without `/`"
    )]
    BlockDeleteModal {
        /// The code.
        code: String,
    },
    /// A move that leaves an axis to a block-delete line.
    #[error(
        "the move leaves {axis} to the block-delete line {line}, whose {axis} holds only when that block runs: name {axis} on this line"
    )]
    BlockDeleteAmbiguous {
        /// The axis letter.
        axis: char,
        /// The block-delete line.
        line: u64,
    },
    /// A word on a letter that cart targets are written on.
    #[error(
        "`{letter}` is a cart letter (cart targets q1, q2, q3 are written on {letters}), but the program uses it for something else"
    )]
    CartLetter {
        /// The letter.
        letter: char,
        /// The three cart letters.
        letters: String,
    },
}
