//! G-code rewriting: a realistic program through the identity, a constant shift and a small
//! rotation, compared line by line with expectations written independently; every refusal
//! names its line; cart targets; the skip policy.

use crate::common::{gcode, identity, named};
use tau_compensate::{
    GcodeOptions, LengthUnit, OnUnreachable, Output, ProgramError, Refusal, Target,
};

/// A two-operation program as a CAM post-processor writes it: header, tool change, a contour
/// in millimetres, one in inches, comments of both kinds, line numbers, feeds, modal moves
/// without G words, a block-delete line, spaces inside words, upper and lower case.
const PROGRAM: &str = "%
O1001 (BRACKET OP1)
(T1 D10 FLAT ENDMILL, MM)
N10 G90 G94 G17 G21 G54
N20 T1 M6
N30 S12000 M3
N40 G0 X0. Y0. Z25.
N50 G43 H1 Z15.000
N60 G0 X12.500 Y-8.250
N70 G1 Z-1.500 F300.
N80 X62.500 F1200.
N90 Y41.750
N100 x12.5 ; back along x, one decimal
N110 Y -8.250
N120 G0Z15.000
(SECOND CONTOUR, INCH)
N130 G20
N140 G0 X1.0000 Y2.0000
N150 G1 Z-.0600 F20.
N160 x1.5000 y2.2500
N170 Y2.5 (fewer decimals)
/N175 X1.5000 Y2.5000 Z-.0600
N178 X1.6000 Y2.6000 Z-.0600
N180 G0 Z1.
N190 G21
N200 G0 Z50.000
N210 M5
N220 M30
%
";

/// `PROGRAM` shifted by (0.0123, -0.0217, 0.0071) mm, worked out by hand: each coordinate
/// rounded to its word's decimals, an unchanged rounding keeps its text (`X0.`, `Z25.`,
/// `x12.5`, `Y2.5`, `Z1.`), and on line N200 the X and Y the controller holds (rounded in
/// inches) differ in millimetres from the shifted targets, so they are appended.
const SHIFTED: &str = "%
O1001 (BRACKET OP1)
(T1 D10 FLAT ENDMILL, MM)
N10 G90 G94 G17 G21 G54
N20 T1 M6
N30 S12000 M3
N40 G0 X0. Y0. Z25.
N50 G43 H1 Z15.007
N60 G0 X12.512 Y-8.272
N70 G1 Z-1.493 F300.
N80 X62.512 F1200.
N90 Y41.728
N100 x12.5 ; back along x, one decimal
N110 Y -8.272
N120 G0Z15.007
(SECOND CONTOUR, INCH)
N130 G20
N140 G0 X1.0005 Y1.9991
N150 G1 Z-.0597 F20.
N160 x1.5005 y2.2491
N170 Y2.5 (fewer decimals)
/N175 X1.5005 Y2.4991 Z-.0597
N178 X1.6005 Y2.5991 Z-.0597
N180 G0 Z1.
N190 G21
N200 G0 Z50.007 X40.652 Y66.018
N210 M5
N220 M30
%
";

const SHIFT: [f64; 3] = [0.0123e-3, -0.0217e-3, 0.0071e-3];

fn shift(t: &Target) -> Result<[f64; 3], String> {
    let p = t.position;
    Ok([p[0] + SHIFT[0], p[1] + SHIFT[1], p[2] + SHIFT[2]])
}

#[test]
fn the_identity_keeps_every_byte() {
    for program in [PROGRAM.to_string(), PROGRAM.replace('\n', "\r\n")] {
        let (out, summary) = gcode(&program, &named("prog.nc"), identity).unwrap();
        assert_eq!(out, program);
        assert_eq!(summary.lines, 29);
        assert_eq!(summary.targets, 17);
        assert_eq!(summary.work_offset.as_deref(), Some("G54"));
        assert!(summary.skipped.is_empty());
    }
}

#[test]
fn a_shift_rewrites_only_the_coordinates() {
    let (out, _) = gcode(PROGRAM, &named("prog.nc"), shift).unwrap();
    for (n, (got, want)) in out.lines().zip(SHIFTED.lines()).enumerate() {
        assert_eq!(got, want, "line {}", n + 1);
    }
    assert_eq!(out, SHIFTED);
    // CRLF line ends are kept as they are, line by line.
    let mixed = PROGRAM.replacen('\n', "\r\n", 12);
    let (out, _) = gcode(&mixed, &named("prog.nc"), shift).unwrap();
    assert_eq!(out, SHIFTED.replacen('\n', "\r\n", 12));
}

#[test]
fn the_map_gets_line_numbers_and_metres() {
    let mut seen = Vec::new();
    gcode(PROGRAM, &named("prog.nc"), |t: &Target| {
        seen.push((t.line, t.position, t.config));
        Ok(t.position)
    })
    .unwrap();
    assert_eq!(seen[0], (7, [0.0, 0.0, 0.025], None));
    assert_eq!(seen[1], (8, [0.0, 0.0, 0.015], None));
    // N140 in inches: X 1 in, Y 2 in, Z still the 15 mm of N120.
    let (line, p, _) = seen[9];
    assert_eq!(line, 18);
    assert!((p[0] - 0.0254).abs() < 1e-15 && (p[1] - 0.0508).abs() < 1e-15);
    assert!((p[2] - 0.015).abs() < 1e-15);
}

/// One line of the rotation test: a line kept as it is, a unit change, or a move with its
/// words before, its axis words and what follows them.
enum Line {
    Raw(&'static str),
    Unit(&'static str, LengthUnit),
    Move(&'static str, &'static [(char, &'static str)], &'static str),
}

/// A rotation by 0.3 mrad about the vertical through (0.1, 0.05) m, and a tilt of z by
/// 0.1 mm/m of x: every axis's command depends on the others.
fn rotate(t: &Target) -> Result<[f64; 3], String> {
    let [x, y, z] = t.position;
    let (s, c) = 3e-4f64.sin_cos();
    let (dx, dy) = (x - 0.1, y - 0.05);
    Ok([0.1 + c * dx - s * dy, 0.05 + s * dx + c * dy, z + 1e-4 * x])
}

#[test]
fn a_rotation_writes_the_axes_a_line_leaves_out() {
    use Line::*;
    let lines = [
        Unit("G21", LengthUnit::Millimetre),
        Move(
            "G0 ",
            &[('X', "200.000"), ('Y', "50.000"), ('Z', "30.000")],
            "",
        ),
        Move("G1 ", &[('Z', "-2.000")], " F400"),
        Move("", &[('X', "350.000")], " (only x)"),
        Move("", &[('Y', "150.00")], ""),
        Raw("M8"),
        Move("", &[('Y', "150.00"), ('X', "200.000")], " ; both"),
        Unit("G20", LengthUnit::Inch),
        Move("", &[('Z', "-0.1000")], ""),
        Move("", &[('X', "10.0000")], ""),
        Unit("G21", LengthUnit::Millimetre),
        Move("", &[('Y', "100.0")], ""),
    ];
    // The program, and what it must become, built from the same description.
    let mut program = String::new();
    let mut expected = String::new();
    let mut unit = LengthUnit::Millimetre;
    let mut target = [0.0; 3];
    let mut held = [0.0; 3];
    let mut decimals: [(usize, LengthUnit); 3] = [(0, unit); 3];
    let print = |v: f64, d: usize| format!("{v:.d$}");
    for line in &lines {
        match line {
            Raw(t) => {
                program += &format!("{t}\n");
                expected += &format!("{t}\n");
            }
            Unit(t, u) => {
                unit = *u;
                program += &format!("{t}\n");
                expected += &format!("{t}\n");
            }
            Move(before, words, after) => {
                let mut named = [false; 3];
                let mut line_decimals = 0;
                for (letter, text) in words.iter() {
                    let a = (*letter as u8 - b'X') as usize;
                    named[a] = true;
                    target[a] = unit.to_metres(text.parse().unwrap());
                    line_decimals = text.len() - text.find('.').unwrap() - 1;
                    decimals[a] = (line_decimals, unit);
                }
                let command = rotate(&Target {
                    line: 0,
                    position: target,
                    config: None,
                })
                .unwrap();
                program += before;
                expected += before;
                for (letter, text) in words.iter() {
                    let a = (*letter as u8 - b'X') as usize;
                    let d = decimals[a].0;
                    let v = unit.from_metres(command[a]);
                    program += &format!("{letter}{text} ");
                    expected += &format!("{letter}{} ", print(v, d));
                    held[a] = unit.to_metres(print(v, d).parse().unwrap());
                }
                program.pop();
                expected.pop();
                for a in 0..3 {
                    if named[a] {
                        continue;
                    }
                    let d = if decimals[a].1 == unit {
                        decimals[a].0
                    } else {
                        line_decimals
                    };
                    let now = print(unit.from_metres(command[a]), d);
                    if now != print(unit.from_metres(held[a]), d) {
                        expected += &format!(" {}{now}", (b'X' + a as u8) as char);
                        held[a] = unit.to_metres(now.parse().unwrap());
                        decimals[a] = (d, unit);
                    }
                }
                program += &format!("{after}\n");
                expected += &format!("{after}\n");
            }
        }
    }
    let (out, _) = gcode(&program, &named("rot.nc"), rotate).unwrap();
    for (n, (got, want)) in out.lines().zip(expected.lines()).enumerate() {
        assert_eq!(got, want, "line {}", n + 1);
    }
    assert_eq!(out, expected);
    // The description does append axes: the test sees the rule at work.
    assert!(out.contains("X350.000 Y"), "{out}");
    // A move along z alone leaves x and y where they are: nothing appended; a move along x
    // alone moves y and z.
    assert_eq!(out.lines().nth(2), Some("G1 Z-1.980 F400"));
    assert_eq!(
        out.lines().nth(3),
        Some("X350.000 Y50.075 Z-1.965 (only x)")
    );
}

/// The program `text` must be refused at line `line` for a reason that says `says`.
fn refused(text: &str, line: u64, says: &str) -> Refusal {
    refused_with(text, line, says, &named("prog.nc"))
}

fn refused_with(text: &str, line: u64, says: &str, options: &GcodeOptions) -> Refusal {
    let e = gcode(text, options, identity).unwrap_err();
    let message = e.to_string();
    let line_text = text.lines().nth(line as usize - 1).unwrap();
    assert!(
        message.starts_with(&format!("prog.nc:{line}: `{line_text}`: ")),
        "{message}"
    );
    assert!(message.contains(says), "{message}");
    match e {
        ProgramError::Refused {
            refusal, line: l, ..
        } => {
            assert_eq!(l, line);
            refusal
        }
        e => panic!("{e:?}"),
    }
}

const START: &str = "G21 G90\nG0 X0 Y0 Z10\n";

#[test]
fn each_refusal_names_its_line() {
    let p = |rest: &str| format!("{START}{rest}");
    assert!(matches!(
        refused(&p("G2 X1 Y1 I1 J0\n"), 3, "G2 is an arc"),
        Refusal::Arc { .. }
    ));
    refused(&p("G1 X1\nG03 X2 Y2 R1\n"), 4, "G3 is an arc");
    assert!(matches!(
        refused(&p("G91\nG0 X1\n"), 3, "incremental"),
        Refusal::Incremental { .. }
    ));
    refused(&p("G92 X0 Y0 Z0\n"), 3, "G92 sets a coordinate offset");
    refused(&p("G92.1\n"), 3, "G92.1 sets a coordinate offset");
    refused(&p("G52 X10\n"), 3, "G52 sets a coordinate offset");
    refused(&p("G10 L2 P1 X0\n"), 3, "G10 writes offsets");
    refused(&p("G53 G0 Z0\n"), 3, "G53 moves in machine coordinates");
    refused(&p("G28 Z5\n"), 3, "G28 with axis words");
    refused(&p("G30 X0 Y0\n"), 3, "G30 with axis words");
    refused(
        &p("G55\n"),
        3,
        "G55 selects another work coordinate system than the controller's active one after the first move (line 2)",
    );
    refused(
        &format!("G54\n{START}G59.1\n"),
        4,
        "G59.1 selects another work coordinate system than G54",
    );
    refused("G21\nG0 X1 Y2\n", 2, "leaves Z to the position before it");
    refused("G21\nG0 X1\n", 2, "leaves Y and Z");
    refused(&p("G28\nG1 X5 Z2\n"), 4, "leaves Y");
    refused(
        &p("G1 X1.2.3\n"),
        3,
        "`X` is followed by \"1.2.3\", which is not a number",
    );
    refused(&p("G1 X-\n"), 3, "`X` is followed by \"-\"");
    refused(&p("G1 X Y2\n"), 3, "`X` has no number");
    refused("G21\nX1 Y2 Z3\n", 2, "no G0 or G1 in force");
    refused(&p("G80\nX1\n"), 4, "no G0 or G1 in force");
    refused(&p("G1 X#1\n"), 3, "parameters and expressions");
    refused(&p("G1 X[1+2]\n"), 3, "parameters and expressions");
    refused(&p("G1 X1 (unclosed\n"), 3, "not closed");
    refused(&p("G1 X1 X2\n"), 3, "`X` appears twice");
    refused(&p("G0 G1 X1\n"), 3, "G0 and G1 are in one modal group");
    refused(&p("G20 G21\n"), 3, "G20 and G21 are in one modal group");
    refused(&p("M98 P1000\n"), 3, "M98 calls or leaves a subprogram");
    refused(&p("M99\n"), 3, "M99 calls or leaves a subprogram");
    refused(&p("G65 P9001\n"), 3, "G65 calls or leaves a subprogram");
    refused(&p("o100 sub\n"), 3, "o-word subroutines");
    refused(&p("O100 G1 X1\n"), 3, "o-word subroutines");
    refused(&p("G81 X1 Y1 Z-1 R1\n"), 3, "G81 is a canned cycle");
    refused(&p("G38.2 Z-10 F100\n"), 3, "G38.2 is a probing move");
    refused(&p("G5.1 X1 I1 J1\n"), 3, "G5.1 is a spline move");
    refused(&p("G16\n"), 3, "G16 switches polar coordinates");
    refused(&p("G68 X0 Y0 R45\n"), 3, "G68 scales, mirrors or rotates");
    refused(&p("G7\n"), 3, "G7 switches lathe diameter");
    refused(&p("G33 Z-10 K1\n"), 3, "G33 is a threading move");
    refused(
        &p("G123\n"),
        3,
        "G123 is not one of the codes tau compensate keeps",
    );
    refused(&p("G1.25 X1\n"), 3, "G1.25 is not a G code");
    refused(&p("G4 X1.5\n"), 3, "G4 with axis words");
    refused(&p("G1 X1 *45\n"), 3, "`*` is not part of a G-code word");
    refused(&p("G1 X1 / Y2\n"), 3, "`/` is not part of a G-code word");
    refused(&p("G1 X1 Ö\n"), 3, "`Ö` is not part of a G-code word");
    refused(
        &p("/G1 X1 Y1 Z1\n"),
        3,
        "block-delete line (`/`) that changes a modal setting (G1)",
    );
    refused(&p("/G20\n"), 3, "(G20)");
    refused(&p("/G28\n"), 3, "(G28)");
    refused(
        &p("G1 X1 Y1 Z1\n/X5\nY3\n"),
        5,
        "leaves X to the block-delete line 4, whose X holds only when that block runs",
    );
    let no_unit = GcodeOptions {
        initial_unit: None,
        ..named("prog.nc")
    };
    refused_with(
        "G90\nG0 X0 Y0 Z0\n",
        2,
        "a move before G20 or G21",
        &no_unit,
    );
}

#[test]
fn what_is_kept_is_kept() {
    // Codes that leave targets as they are, arcs' own modes included, and a program number.
    let p = format!(
        "O1234\n{START}G91.1\nG90.1\nG17 G40 G49 G80 G64 G61 G94 G93 G95 G96 G97 G98 G99\nG41 D1\nG42\nG1 X1\nG4 P0.5\nG28\nG0 X1 Y1 Z1\nG28.1\nG30\nG0 X2 Y2 Z2\nM3 S1000\nT2 M6\nG43 H2 Z5\n"
    );
    let (out, summary) = gcode(&p, &named("prog.nc"), identity).unwrap();
    assert_eq!(out, p);
    assert_eq!(summary.work_offset, None);
    // The work offset chosen before the first move is reported; choosing it again is no change.
    let p = format!("G55\n{START}G55\nG1 X1\n");
    let (out, summary) = gcode(&p, &named("prog.nc"), identity).unwrap();
    assert_eq!(out, p);
    assert_eq!(summary.work_offset.as_deref(), Some("G55"));
    // Blank lines, a byte-order mark, `%` lines with text, a last line without a line end.
    let p = format!("\u{feff}% start\n\n{START}\t\nG1 X1 Y2\n%");
    assert_eq!(gcode(&p, &named("prog.nc"), identity).unwrap().0, p);
    // A block-delete line that names every axis its successor leaves out.
    let p = format!("{START}/X5 Y5 Z5\nG0 X1 Y1 Z1\nX2\n");
    assert_eq!(gcode(&p, &named("prog.nc"), identity).unwrap().0, p);
}

#[test]
fn missing_axes_follow_the_last_axis_word() {
    let up = |t: &Target| -> Result<[f64; 3], String> {
        let p = t.position;
        Ok([p[0], p[1] + 0.001 * p[0], p[2]])
    };
    let (out, _) = gcode(
        "G21\nG0 X0 Y0 Z0\nG1 X10 F100 (cut)\nG1X20.5F100\nG1 Y3 X30.25 M8\n",
        &named("p"),
        up,
    )
    .unwrap();
    assert_eq!(
        out,
        // 10 mm of x lifts y by 0.01 mm: at Y's 0 decimals nothing to write; 20.5 mm by 0.0205
        // (still 0); the last line names Y itself.
        "G21\nG0 X0 Y0 Z0\nG1 X10 F100 (cut)\nG1X20.5F100\nG1 Y3 X30.25 M8\n"
    );
    let (out, _) = gcode(
        "G21\nG0 X0 Y0.000 Z0\nG1 X10 F100 (cut)\nG1X20.5F100\ng1 x30.25 m8\n",
        &named("p"),
        up,
    )
    .unwrap();
    assert_eq!(
        out,
        "G21\nG0 X0 Y0.000 Z0\nG1 X10 Y0.010 F100 (cut)\nG1X20.5Y0.021F100\ng1 x30.25 y0.030 m8\n"
    );
}

#[test]
fn min_decimals_raise_the_precision_of_rewritten_words() {
    let options = GcodeOptions {
        min_decimals: 4,
        ..named("p")
    };
    let (out, _) = gcode("G21\nG0 X10 Y20. Z.5\n", &options, |t: &Target| {
        Ok(t.position.map(|v| v + 1.23456e-6))
    })
    .unwrap();
    assert_eq!(out, "G21\nG0 X10.0012 Y20.0012 Z.5012\n");
    // An unchanged value keeps its text even so.
    let (out, _) = gcode("G21\nG0 X10 Y20. Z.5\n", &options, identity).unwrap();
    assert_eq!(out, "G21\nG0 X10 Y20. Z.5\n");
}

/// Cart positions of a made-up machine: each cart a sum of two coordinates.
fn carts(t: &Target) -> Result<[f64; 3], String> {
    let [x, y, z] = t.position;
    Ok([x + y, y + z, z + x])
}

#[test]
fn cart_targets_on_x_y_z_or_other_letters() {
    let program = "G21\nG0 X10.000 Y20.000 Z30.000 F500\nG1 X15.000 (x only)\n";
    let options = GcodeOptions {
        output: Output::Carts,
        ..named("p")
    };
    let (out, _) = gcode(program, &options, carts).unwrap();
    assert_eq!(
        out,
        "G21\nG0 X30.000 Y50.000 Z40.000 F500\nG1 X35.000 Z45.000 (x only)\n"
    );
    let options = GcodeOptions {
        output: Output::Carts,
        cart_letters: ['U', 'V', 'W'],
        ..named("p")
    };
    let (out, _) = gcode(program, &options, carts).unwrap();
    assert_eq!(
        out,
        "G21\nG0 U30.000 V50.000 W40.000 F500\nG1 U35.000 W45.000 (x only)\n"
    );
    let e = gcode("G21\nG0 X0 Y0 Z0 U1\n", &options, carts).unwrap_err();
    assert_eq!(
        e.to_string(),
        "p:2: `G0 X0 Y0 Z0 U1`: `U` is a cart letter (cart targets q1, q2, q3 are written on UVW), but the program uses it for something else"
    );
    // Skipping would leave positions where carts are expected.
    let options = GcodeOptions {
        output: Output::Carts,
        on_unreachable: OnUnreachable::Skip,
        ..named("p")
    };
    assert!(matches!(
        gcode(program, &options, carts).unwrap_err(),
        ProgramError::Options(_)
    ));
    for letters in [['X', 'X', 'Z'], ['X', 'Y', 'F']] {
        let options = GcodeOptions {
            output: Output::Carts,
            cart_letters: letters,
            ..named("p")
        };
        assert!(matches!(
            gcode(program, &options, carts).unwrap_err(),
            ProgramError::Options(_)
        ));
    }
}

/// Refuses targets with x above 50 mm.
fn reach(t: &Target) -> Result<[f64; 3], String> {
    if t.position[0] > 0.05 {
        return Err(format!("x {:.3} m is beyond the track", t.position[0]));
    }
    shift(t)
}

#[test]
fn unreachable_targets_stop_or_are_skipped() {
    let program = "G21\nG0 X0.000 Y0.000 Z10.000\nG1 X60.000\nY5.000\nX40.000 Y6.000\n";
    let e = gcode(program, &named("prog.nc"), reach).unwrap_err();
    assert_eq!(
        e.to_string(),
        "prog.nc:3: `G1 X60.000`: target (0.060000, 0.000000, 0.010000) m cannot be compensated: x 0.060 m is beyond the track"
    );
    let options = GcodeOptions {
        on_unreachable: OnUnreachable::Skip,
        ..named("prog.nc")
    };
    let (out, summary) = gcode(program, &options, reach).unwrap();
    // Lines 3 and 4 stay as they were; the controller then holds the unshifted X 60 and Y 5,
    // so line 5 (reachable again) gets its own shifted words and writes nothing else.
    assert_eq!(
        out,
        "G21\nG0 X0.012 Y-0.022 Z10.007\nG1 X60.000\nY5.000\nX40.012 Y5.978\n"
    );
    let lines: Vec<u64> = summary.skipped.iter().map(|s| s.line).collect();
    assert_eq!(lines, [3, 4]);
    assert_eq!(summary.skipped[1].text, "Y5.000");
    assert_eq!(summary.skipped[1].target, [0.06, 0.005, 0.01]);
    assert!(summary.skipped[0].reason.contains("beyond the track"));
}

#[test]
fn a_command_that_is_not_finite_is_an_error() {
    let e = gcode("G21\nG0 X0 Y0 Z0\n", &named("p"), |_: &Target| {
        Ok([f64::NAN, 0.0, 0.0])
    })
    .unwrap_err();
    assert!(
        matches!(e, ProgramError::NotFinite { line: 2, .. }),
        "{e:?}"
    );
}

#[test]
fn metres_are_no_g_code_unit() {
    let options = GcodeOptions {
        initial_unit: Some(LengthUnit::Metre),
        ..named("p")
    };
    assert!(matches!(
        gcode("G0 X0 Y0 Z0\n", &options, identity).unwrap_err(),
        ProgramError::Options(_)
    ));
    // Inches before the first G20/G21 when asked for.
    let options = GcodeOptions {
        initial_unit: Some(LengthUnit::Inch),
        ..named("p")
    };
    let mut first = None;
    gcode("G0 X1 Y0 Z0\n", &options, |t: &Target| {
        first.get_or_insert(t.position);
        Ok(t.position)
    })
    .unwrap();
    assert_eq!(first, Some([0.0254, 0.0, 0.0]));
}
