//! CSV programs: other columns kept in place, the precision of the input, units, cart
//! columns, the skip policy and the messages for bad files.

use crate::common::{csv, identity};
use tau_compensate::{CsvOptions, LengthUnit, OnUnreachable, Output, ProgramError, Target};

/// A program with every kind of field: an id, quoted text with a comma and a quote, a line
/// end inside quotes, configuration bits, spaces, exponents, a blank line, CRLF on one row.
const PROGRAM: &str = "\u{feff}id,x,note,y,z,c1,c2,c3,feed\n\
P1,1.400,plain,0.2000,1.1,1,1,1,300\n\
P2, 1.250 ,\"with, comma\",\"-0.1\",1.2e0,0,1,1,300\r\n\
\n\
P3,1.5,\"a \"\"quoted\"\" word\nover two lines\",+0.25,.95,1,0,1,\n\
P4,1.4000000000000001,x,2.5E-01,1.,1,1,1,\n";

fn named(name: &str) -> CsvOptions {
    CsvOptions {
        name: name.to_string(),
        ..CsvOptions::default()
    }
}

#[test]
fn the_identity_keeps_every_byte() {
    let (out, summary) = csv(PROGRAM, &named("p.csv"), identity).unwrap();
    assert_eq!(out, PROGRAM);
    assert_eq!(summary.targets, 4);
    assert_eq!(summary.lines, 7);
}

#[test]
fn a_shift_rewrites_x_y_z_in_their_precision_and_nothing_else() {
    let shift = |t: &Target| -> Result<[f64; 3], String> {
        let p = t.position;
        Ok([p[0] + 0.0123, p[1] - 0.0217, p[2] + 0.0071])
    };
    let (out, _) = csv(PROGRAM, &named("p.csv"), shift).unwrap();
    // Worked out by hand: 1.400 + 0.0123 = 1.4123 -> 1.412; 0.2000 - 0.0217 -> 0.1783;
    // 1.1 + 0.0071 -> 1.1; " 1.250 " keeps its spaces; "-0.1" its quotes; 1.2e0 + 0.0071 ->
    // 1.2e0 (two significant digits); +0.25 -> +0.23; .95 -> .96; 1.4000000000000001 (16
    // decimals, read as the double 1.40000000000000013) -> 1.4123000000000001; 2.5E-01 ->
    // 2.3E-01; 1. -> 1.
    let want = "\u{feff}id,x,note,y,z,c1,c2,c3,feed\n\
P1,1.412,plain,0.1783,1.1,1,1,1,300\n\
P2, 1.262 ,\"with, comma\",\"-0.1\",1.2e0,0,1,1,300\r\n\
\n\
P3,1.5,\"a \"\"quoted\"\" word\nover two lines\",+0.23,.96,1,0,1,\n\
P4,1.4123000000000001,x,2.3E-01,1.,1,1,1,\n";
    for (n, (got, want)) in out.lines().zip(want.lines()).enumerate() {
        assert_eq!(got, want, "line {}", n + 1);
    }
    assert_eq!(out, want);
}

#[test]
fn the_map_gets_metres_lines_and_configurations() {
    let mut seen = Vec::new();
    let options = CsvOptions {
        unit: LengthUnit::Millimetre,
        ..named("p.csv")
    };
    csv(
        "x,y,z,c1,c2,c3\n1400,200,1100,1,0,1\n\n1500,-100,1200,0,0,0\n",
        &options,
        |t: &Target| {
            seen.push(*t);
            Ok(t.position)
        },
    )
    .unwrap();
    assert_eq!(
        seen,
        [
            Target {
                line: 2,
                position: [1.4, 0.2, 1.1],
                config: Some([1, 0, 1]),
            },
            Target {
                line: 4,
                position: [1.5, -0.1, 1.2],
                config: Some([0, 0, 0]),
            },
        ]
    );
    let mut config = None;
    csv("z,x,y\n1,2,3\n", &named("p.csv"), |t: &Target| {
        config = Some((t.position, t.config));
        Ok(t.position)
    })
    .unwrap();
    assert_eq!(config, Some(([2.0, 3.0, 1.0], None)));
}

#[test]
fn millimetre_files_are_rewritten_in_millimetres() {
    let options = CsvOptions {
        unit: LengthUnit::Millimetre,
        ..named("p.csv")
    };
    let (out, _) = csv(
        "x,y,z\n1400.000,200.000,1100.000\n",
        &options,
        |t: &Target| {
            let p = t.position;
            Ok([p[0] + 12.3e-6, p[1], p[2] - 1e-6])
        },
    )
    .unwrap();
    assert_eq!(out, "x,y,z\n1400.012,200.000,1099.999\n");
}

#[test]
fn cart_targets_rename_the_columns_in_place() {
    let options = CsvOptions {
        output: Output::Carts,
        ..named("p.csv")
    };
    let (out, _) = csv(
        "id,\"x\",y,z,c1,c2,c3\nA,1.000,2.000,3.000,1,1,1\n",
        &options,
        |t: &Target| {
            let [x, y, z] = t.position;
            Ok([x + y, y + z, z + x])
        },
    )
    .unwrap();
    assert_eq!(out, "id,\"q1\",q2,q3,c1,c2,c3\nA,3.000,5.000,4.000,1,1,1\n");
    let e = csv("x,y,z,q1\n1,2,3,4\n", &options, identity).unwrap_err();
    assert_eq!(
        e.to_string(),
        "p.csv:1: the header has a column `q1`, which cart targets would write in place of x, y, z"
    );
    let skip = CsvOptions {
        on_unreachable: OnUnreachable::Skip,
        ..options
    };
    assert!(matches!(
        csv("x,y,z\n1,2,3\n", &skip, identity).unwrap_err(),
        ProgramError::Options(_)
    ));
}

#[test]
fn unreachable_rows_stop_or_are_skipped() {
    let reach = |t: &Target| -> Result<[f64; 3], String> {
        if t.position[0] > 1.45 {
            Err("beyond the track".to_string())
        } else {
            Ok(t.position.map(|v| v + 0.01))
        }
    };
    let program = "x,y,z\n1.40,0.20,1.10\n1.50,0.20,1.10\n1.30,0.20,1.10\n";
    let e = csv(program, &named("p.csv"), reach).unwrap_err();
    assert_eq!(
        e.to_string(),
        "p.csv:3: `1.50,0.20,1.10`: target (1.500000, 0.200000, 1.100000) m cannot be compensated: beyond the track"
    );
    let options = CsvOptions {
        on_unreachable: OnUnreachable::Skip,
        ..named("p.csv")
    };
    let (out, summary) = csv(program, &options, reach).unwrap();
    assert_eq!(
        out,
        "x,y,z\n1.41,0.21,1.11\n1.50,0.20,1.10\n1.31,0.21,1.11\n"
    );
    assert_eq!(summary.skipped.len(), 1);
    assert_eq!(summary.skipped[0].line, 3);
    assert_eq!(summary.skipped[0].reason, "beyond the track");
}

#[test]
fn bad_files_are_named_with_line_column_and_value() {
    let cases: &[(&str, &str)] = &[
        (
            "",
            "p.csv:1: the file has no header: a CSV program starts with a header naming its columns x, y, z (and optionally c1, c2, c3)",
        ),
        (
            "x,y\n1,2\n",
            "p.csv:1: the header has no column `z`: a CSV program has columns x, y, z (and optionally c1, c2, c3)",
        ),
        (
            "x,y,z,x\n",
            "p.csv:1: column `x` appears twice in the header",
        ),
        (
            "x,y,z,c1,c2\n",
            "p.csv:1: the header has c1, c2 but not all of c1, c2, c3: the configuration columns go together",
        ),
        (
            "x;y;z\n1;2;3\n",
            "p.csv:1: the header is separated by `;`, but tau reads comma-separated values with a decimal point; convert the file with `tr ';' ','`, or, if its numbers have decimal commas (\"1,25\"), with `sed 's/,/./g' | tr ';' ','`",
        ),
        (
            "x\ty\tz\n",
            "p.csv:1: the header is separated by tabs, but tau reads comma-separated values; convert the file with `tr '\\t' ','`",
        ),
        (
            "x,y,z\n1,abc,3\n",
            "p.csv:2: column `y`: \"abc\" is not a number",
        ),
        ("x,y,z\n1,,3\n", "p.csv:2: column `y`: \"\" is empty"),
        (
            "x,y,z\n\"1,25\",2,3\n",
            "p.csv:2: column `x`: \"1,25\" is not a number: write it with a decimal point, not a decimal comma",
        ),
        (
            "x,y,z\n1,2\n",
            "p.csv:2: 2 fields, but the header has 3 columns",
        ),
        (
            "x,y,z\n1,2,3,4\n",
            "p.csv:2: 4 fields, but the header has 3 columns",
        ),
        (
            "x,y,z,c1,c2,c3\n1,2,3,1,2,1\n",
            "p.csv:2: column `c2`: \"2\" is not a configuration bit (0 or 1)",
        ),
        (
            "x,y,z\n1,2,\"3\"x\n",
            "p.csv:2: field 3 has text after its closing quote",
        ),
        ("x,y,z\n1,2,\"3\n", "p.csv:2: a quoted field is not closed"),
        (
            "x,y,z\n1,2,1e999\n",
            "p.csv:2: column `z`: \"1e999\" is not a number",
        ),
    ];
    for (text, message) in cases {
        let e = csv(text, &named("p.csv"), identity).unwrap_err();
        assert_eq!(e.to_string(), *message, "{text:?}");
    }
}
