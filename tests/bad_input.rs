//! The bad-input matrix: the real binary on broken files and flags. Each case gives the
//! expected exit code (2 unusable input, 1 valid input but the job cannot be done), a message
//! that names the file, line, field and value, no panic, and no output file left behind.

use tau_tests::{files, tau, temp_dir, write};

/// One case: a file's content, the command's extra arguments, the expected exit code and the
/// texts the error message must contain.
struct Case {
    name: &'static str,
    content: &'static str,
    code: i32,
    expect: &'static [&'static str],
}

fn run_matrix(command: &str, extra: &[&str], cases: &[Case]) {
    for case in cases {
        let d = temp_dir();
        let input = write(d.path(), "in.csv", case.content);
        let mut args = vec![command, "--input", &input, "--output", "out.csv"];
        args.extend_from_slice(extra);
        let r = tau(d.path(), &args);
        assert_eq!(r.code, case.code, "{}: {r:?}", case.name);
        assert!(
            !r.stderr.contains("panicked"),
            "{}: {}",
            case.name,
            r.stderr
        );
        if case.code == 2 {
            assert_eq!(
                files(d.path()),
                ["in.csv"],
                "{}: output left behind",
                case.name
            );
            assert!(
                r.stderr.starts_with("error: "),
                "{}: {}",
                case.name,
                r.stderr
            );
        }
        for e in case.expect {
            assert!(
                r.stderr.contains(e),
                "{}: {:?} not in {}",
                case.name,
                e,
                r.stderr
            );
        }
    }
}

const POSE_CASES: &[Case] = &[
    Case {
        name: "empty file",
        content: "",
        code: 2,
        expect: &["in.csv: empty file", "x,y,z"],
    },
    Case {
        name: "header only",
        content: "x,y,z\n",
        code: 2,
        expect: &["in.csv: 0 data rows"],
    },
    Case {
        name: "missing column",
        content: "x,y\n1,2\n",
        code: 2,
        expect: &["in.csv:1:", "missing column `z`"],
    },
    Case {
        name: "extra column",
        content: "x,y,z,w\n1,2,3,4\n",
        code: 2,
        expect: &["in.csv:1:", "unknown column `w`"],
    },
    Case {
        name: "wrong column name",
        content: "x,y,Z\n1,0.2,1.1\n",
        code: 2,
        expect: &["in.csv:1:", "unknown column `Z`"],
    },
    Case {
        name: "duplicated header",
        content: "x,y,z,x\n1,0.2,1.1,1\n",
        code: 2,
        expect: &["in.csv:1:", "column `x` appears twice"],
    },
    Case {
        name: "ragged line",
        content: "x,y,z\n1.4,0.2,1.1\n1.4,0.2\n",
        code: 2,
        expect: &["in.csv:3:", "2 fields"],
    },
    Case {
        name: "non-numeric field",
        content: "x,y,z\n1.4,0.2,1.1\n1.4,abc,1.1\n",
        code: 2,
        expect: &["in.csv:3:", "`y`", "\"abc\"", "not a number"],
    },
    Case {
        name: "NaN",
        content: "x,y,z\n1.4,0.2,NaN\n",
        code: 2,
        expect: &["in.csv:2:", "`z`", "\"NaN\"", "not a finite number"],
    },
    Case {
        name: "inf",
        content: "x,y,z\n-inf,0.2,1.1\n",
        code: 2,
        expect: &["in.csv:2:", "`x`", "\"-inf\""],
    },
    Case {
        name: "configuration bit 2",
        content: "x,y,z,c1,c2,c3\n1.4,0.2,1.1,1,2,1\n",
        code: 2,
        expect: &["in.csv:2:", "`c2`", "\"2\"", "0 or 1"],
    },
    Case {
        name: "semicolon separator and decimal commas",
        content: "x;y;z\n1,4;0,2;1,1\n",
        code: 2,
        expect: &[
            "in.csv:1:",
            "separated by `;`",
            "comma-separated",
            "`tr ';' ','`",
            "decimal commas",
            "`sed 's/,/./g' | tr ';' ','`",
        ],
    },
    Case {
        name: "tab separator",
        content: "x\ty\tz\n1.4\t0.2\t1.1\n",
        code: 2,
        expect: &["in.csv:1:", "separated by tabs", "`tr '\\t' ','`"],
    },
    Case {
        name: "quoted decimal comma",
        content: "x,y,z\n\"1,4\",0.2,1.1\n",
        code: 2,
        expect: &["in.csv:2:", "`x`", "\"1,4\"", "decimal point (1.4)"],
    },
    Case {
        name: "semicolon line under a comma header",
        content: "x,y,z\n1.4;0.2;1.1\n",
        code: 2,
        expect: &["in.csv:2:", "1 fields", "separated by `;`"],
    },
    Case {
        name: "unreachable pose",
        content: "x,y,z\n1.4,0.2,1.1\n1.2,0,-2.5\n",
        code: 1,
        expect: &[],
    },
];

#[test]
fn ik_pose_files() {
    run_matrix("ik", &[], POSE_CASES);
}

#[test]
fn ik_pose_files_with_the_thesis_model() {
    run_matrix("ik", &["--model", "thesis"], POSE_CASES);
}

#[test]
fn crlf_and_byte_order_mark_are_accepted() {
    let d = temp_dir();
    let input = write(
        d.path(),
        "in.csv",
        "\u{feff}x,y,z\r\n1.4,0.2,1.1\r\n1.3,0.1,1.2\r\n",
    );
    let r = tau(d.path(), &["ik", "--input", &input]);
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(r.stdout.lines().count(), 3);
    let input = write(
        d.path(),
        "q.csv",
        "\u{feff}q1,q2,q3\r\n0.1038,0.3498,0.5964\r\n",
    );
    let r = tau(d.path(), &["fk", "--input", &input]);
    assert_eq!(r.code, 0, "{r:?}");
}

#[test]
fn fk_joint_files() {
    let cases = [
        Case {
            name: "missing q3",
            content: "q1,q2\n0.1,0.3\n",
            code: 2,
            expect: &["in.csv:1:", "missing column `q3`"],
        },
        Case {
            name: "near incomplete",
            content: "q1,q2,q3,near_x\n0.1,0.3,0.6,1\n",
            code: 2,
            expect: &["in.csv", "near_x, near_y and near_z go together"],
        },
        Case {
            name: "non-numeric",
            content: "q1,q2,q3\n0.1,0.3,x\n",
            code: 2,
            expect: &["in.csv:2:", "`q3`", "\"x\""],
        },
        Case {
            name: "no assembly",
            content: "q1,q2,q3\n0.1,0.3,0.6\n5,-5,9\n",
            code: 1,
            expect: &[],
        },
    ];
    run_matrix("fk", &[], &cases);
}

#[test]
fn missing_input_and_output_folders_are_named() {
    let d = temp_dir();
    let r = tau(d.path(), &["ik", "--input", "nothere.csv"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("nothere.csv") && r.stderr.contains("cannot read"),
        "{}",
        r.stderr
    );
    write(d.path(), "p.csv", "x,y,z\n1.4,0.2,1.1\n");
    let r = tau(
        d.path(),
        &["ik", "--input", "p.csv", "--output", "no/dir/q.csv"],
    );
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("no/dir/q.csv") && r.stderr.contains("does not exist"),
        "{}",
        r.stderr
    );
    assert_eq!(files(d.path()), ["p.csv"]);
}

/// The nominal 6-link geometry with one edit.
fn links_geometry(edit: impl Fn(&mut serde_json::Value)) -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/gantry-tau-links.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn broken_geometry_files() {
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "missing field",
            links_geometry(|v| {
                v["links"][1].as_object_mut().unwrap().remove("length");
            }),
            &["g.json", "links[1]", "length"],
        ),
        (
            "unknown field",
            links_geometry(|v| v["links"][0]["colour"] = serde_json::json!("red")),
            &["g.json", "colour"],
        ),
        (
            "negative length",
            links_geometry(|v| v["links"][4]["length"] = serde_json::json!(-1.25)),
            &["g.json", "links[4].length", "-1.25"],
        ),
        (
            "zero direction",
            links_geometry(|v| v["tracks"][1]["direction"] = serde_json::json!([0.0, 0.0, 0.0])),
            &["g.json", "tracks[1].direction"],
        ),
        (
            "NaN",
            links_geometry(|v| v["links"][2]["length"] = serde_json::json!(1.09))
                .replacen("1.09", "NaN", 1),
            &["g.json", "links"],
        ),
        ("not JSON", "{ \"name\": ".to_string(), &["g.json"]),
    ];
    for (name, text, expect) in cases {
        let d = temp_dir();
        let g = write(d.path(), "g.json", &text);
        let r = tau(
            d.path(),
            &[
                "ik",
                "1.4",
                "0.2",
                "1.1",
                "--geometry",
                &g,
                "--output",
                "out.csv",
            ],
        );
        assert_eq!(r.code, 2, "{name}: {r:?}");
        for e in expect {
            assert!(r.stderr.contains(e), "{name}: {e:?} not in {}", r.stderr);
        }
        assert!(!r.stderr.contains("panicked"), "{name}");
        assert_eq!(files(d.path()), ["g.json"], "{name}");
    }
}

/// Runs `tau <args>` on a measurement file with `content`; checks code, messages and that no
/// output file is left behind.
fn measurement_case(name: &str, args: &[&str], content: &str, code: i32, expect: &[&str]) {
    let d = temp_dir();
    write(d.path(), "m.csv", content);
    let r = tau(d.path(), args);
    assert_eq!(r.code, code, "{name}: {r:?}");
    assert!(!r.stderr.contains("panicked"), "{name}: {}", r.stderr);
    for e in expect {
        assert!(r.stderr.contains(e), "{name}: {e:?} not in {}", r.stderr);
    }
    assert_eq!(files(d.path()), ["m.csv"], "{name}: output left behind");
}

const GOOD_ROW: &str = "1.4,0.2,1.1,0.1038,0.3498,0.5964,1,1,1";

#[test]
fn broken_measurement_files_for_calibrate_and_validate() {
    let header = "x,y,z,q1,q2,q3,c1,c2,c3";
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("empty file", String::new(), vec!["m.csv: empty file"]),
        (
            "header only",
            format!("{header}\n"),
            vec!["m.csv", "0 data rows"],
        ),
        (
            "missing column",
            "x,y,z,q1,q2,c1,c2,c3\n1,2,3,4,5,1,1,1\n".into(),
            vec!["m.csv:1:", "missing column `q3`"],
        ),
        (
            "wrong column name",
            "x,y,z,q1,q2,q4,c1,c2,c3\n".to_string() + GOOD_ROW + "\n",
            vec!["m.csv:1:", "missing column `q3`", "not read are `q4`"],
        ),
        (
            "non-numeric",
            format!("{header}\n{GOOD_ROW}\n1.4,0.2,1.1,0.1,x,0.5,1,1,1\n"),
            vec!["m.csv:3:", "`q2`", "\"x\""],
        ),
        (
            "NaN",
            format!("{header}\n1.4,0.2,NaN,0.1,0.3,0.5,1,1,1\n"),
            vec!["m.csv:2:", "`z`", "\"NaN\""],
        ),
        (
            "configuration bit",
            format!("{header}\n1.4,0.2,1.1,0.1,0.3,0.5,1,3,1\n"),
            vec!["m.csv:2:", "`c2`", "\"3\""],
        ),
        (
            "duplicated header",
            format!("{header},x\n{GOOD_ROW},1\n"),
            vec!["m.csv:1:", "column `x` appears twice"],
        ),
    ];
    for (name, content, expect) in &cases {
        measurement_case(
            name,
            &["calibrate", "--measurements", "m.csv", "--output", "r.json"],
            content,
            2,
            expect,
        );
        measurement_case(
            name,
            &["validate", "--measurements", "m.csv", "--output", "v.txt"],
            content,
            2,
            expect,
        );
    }
}

#[test]
fn simulate_refuses_unreachable_poses_and_negative_noise() {
    let d = temp_dir();
    write(d.path(), "p.csv", "x,y,z\n1.4,0.2,1.1\n1.2,0.0,-2.5\n");
    let r = tau(
        d.path(),
        &["simulate", "--poses", "p.csv", "--output", "m.csv"],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(r.stderr.contains("pose 2"), "{}", r.stderr);
    write(d.path(), "p.csv", "x,y,z\n1.4,0.2,1.1\n");
    let r = tau(
        d.path(),
        &[
            "simulate",
            "--poses",
            "p.csv",
            "--tracker-sigma-um",
            "-1",
            "--output",
            "m.csv",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.contains("negative"), "{}", r.stderr);
    assert_eq!(files(d.path()), ["p.csv"]);
}
