//! End-to-end tests of issue 32's hostile inputs: huge counts, absurd noise and positions,
//! and JSON files with a key given twice are refused (exit 2) naming the flag or field and
//! its value, and nothing is written.

use tau_tests::{Run, files, random_measurements, tau, temp_dir, thesis_geometry_json, write};

/// The repository's nominal 6-link geometry file.
fn links_geometry_json() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../crates/tau-kin/geometries/links.json"
    ))
    .expect("crates/tau-kin/geometries/links.json")
}

/// A refusal: exit code 2, `error: ` and every piece of `expect` on stderr, nothing on stdout.
fn refused(r: &Run, expect: &[&str]) {
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    for e in expect {
        assert!(r.stderr.contains(e), "{e:?} not in {}", r.stderr);
    }
    assert!(r.stdout.is_empty(), "{}", r.stdout);
}

/// Runs every case in a folder holding `given`, each refused with its texts and leaving the
/// folder as it was.
fn all_refused(given: &[(&str, &str)], cases: &[(Vec<&str>, Vec<&str>)]) {
    let d = temp_dir();
    for (name, text) in given {
        write(d.path(), name, text);
    }
    let before = files(d.path());
    for (args, expect) in cases {
        let r = tau(d.path(), args);
        refused(&r, expect);
        assert_eq!(files(d.path()), before, "{args:?} wrote a file");
    }
}

const MEASUREMENTS: &str = "x,y,z,q1,q2,q3,c1,c2,c3\n1.4,0.15,1.15,0.6,0.7,0.8,1,1,1\n";

#[test]
fn counts_above_their_limits_are_refused_naming_the_flag_value_and_limit() {
    let max = "18446744073709551615";
    let mut cases = Vec::new();
    let restarts: [&[&str]; 4] = [
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--restarts",
            max,
            "--output",
            "r.json",
        ],
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--solver",
            "hybrid",
            "--restarts",
            max,
            "--output",
            "r.json",
        ],
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--solver",
            "complex",
            "--restarts",
            max,
            "--output",
            "r.json",
        ],
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--solver",
            "hybrid",
            "--restarts",
            "1000000000",
            "--output",
            "r.json",
        ],
    ];
    for args in restarts {
        cases.push((args.to_vec(), vec!["--restarts", "limit of 10000"]));
    }
    cases.push((
        vec![
            "calibrate",
            "--measurements",
            "m.csv",
            "--solver",
            "hybrid",
            "--restarts",
            "1000000000",
        ],
        vec!["'1000000000'", "--restarts"],
    ));
    cases.push((
        vec!["demo", "--out", "d", "--poses", max, "--quiet"],
        vec!["--poses", max, "limit of 1000000"],
    ));
    cases.push((
        vec!["path", "random", "--count", max, "--output", "p.csv"],
        vec!["--count", max, "limit of 1000000"],
    ));
    cases.push((
        vec![
            "path",
            "line",
            "--from",
            "1,0,1",
            "--to",
            "1.8,0.3,1.3",
            "--count",
            max,
            "--output",
            "p.csv",
        ],
        vec!["--count", max, "limit of 1000000"],
    ));
    cases.push((
        vec!["plan", "--candidates", max, "--output", "p.csv"],
        vec!["--candidates", max, "limit of 1000000"],
    ));
    cases.push((
        vec![
            "path",
            "grid",
            "--min",
            "0.9,-0.1,0.9",
            "--max",
            "1.9,0.4,1.4",
            "--counts",
            "4294967296,4294967296,4294967296",
            "--output",
            "p.csv",
        ],
        vec![
            "--counts",
            "4294967296,4294967296,4294967296",
            "limit of 10000000",
        ],
    ));
    cases.push((
        vec![
            "path",
            "grid",
            "--min",
            "0.9,-0.1,0.9",
            "--max",
            "1.9,0.4,1.4",
            "--counts",
            "1000,1000,11",
            "--output",
            "p.csv",
        ],
        vec!["--counts", "11000000 grid nodes", "limit of 10000000"],
    ));
    all_refused(&[("m.csv", MEASUREMENTS)], &cases);
}

#[test]
fn a_small_grid_is_still_written() {
    let d = temp_dir();
    let r = tau(
        d.path(),
        &[
            "path",
            "grid",
            "--min",
            "0.9,-0.1,0.9",
            "--max",
            "1.9,0.4,1.4",
            "--counts",
            "2,2,2",
            "--output",
            "p.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let text = std::fs::read_to_string(d.path().join("p.csv")).unwrap();
    assert_eq!(text.lines().count(), 9, "{text}");
}

#[test]
fn absurd_noise_and_resolution_are_refused_naming_the_flag() {
    let poses = "x,y,z\n1.4,0.15,1.15\n";
    let mut cases = Vec::new();
    for (flag, value, why) in [
        ("--tracker-sigma-um", "1e308", "above the limit of 1e6 um"),
        (
            "--tracker-sigma-um",
            "1e-300",
            "below the least non-zero value",
        ),
        ("--encoder-sigma-um", "1e308", "above the limit of 1e6 um"),
        (
            "--encoder-resolution-um",
            "1e308",
            "above the limit of 1e6 um",
        ),
    ] {
        cases.push((
            vec![
                "simulate", "--poses", "p.csv", flag, value, "--output", "m2.csv",
            ],
            vec![flag, value, why],
        ));
    }
    for value in ["1e308", "1e-300"] {
        cases.push((
            vec![
                "calibrate",
                "--measurements",
                "m.csv",
                "--tracker-sigma-um",
                value,
            ],
            vec!["--tracker-sigma-um", value],
        ));
    }
    all_refused(&[("p.csv", poses), ("m.csv", MEASUREMENTS)], &cases);
}

#[test]
fn a_zero_tracker_sigma_without_encoder_noise_is_refused_as_input() {
    let d = temp_dir();
    random_measurements(d.path(), ("20", "3", "poses.csv"), ("3", &[]), "m.csv");
    let before = files(d.path());
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--tracker-sigma-um",
            "0",
            "--output",
            "r.json",
        ],
    );
    refused(
        &r,
        &["--tracker-sigma-um 0", "no weight", "--encoder-sigma-um"],
    );
    assert_eq!(files(d.path()), before);
    // Encoder noise alone stays a usable weighting.
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--tracker-sigma-um",
            "0",
            "--encoder-sigma-um",
            "1",
            "--quiet",
            "--output",
            "r.json",
        ],
    );
    assert_ne!(r.code, 2, "{r:?}");
}

#[test]
fn paths_refuse_points_that_can_only_be_millimetres_or_are_not_finite() {
    let out = ["--output", "p.csv"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![
                "path",
                "line",
                "--from",
                "1e308,0,1",
                "--to",
                "-1e308,0.3,1.3",
            ],
            vec!["--from", "TCP position"],
        ),
        (
            vec![
                "path",
                "line",
                "--from",
                "1000,0,1000",
                "--to",
                "1800,300,1300",
            ],
            vec![
                "--from",
                "TCP position",
                "(1000.000, 0.000, 1000.000)",
                "millimetres",
            ],
        ),
        (
            vec!["path", "line", "--from", "1,0,1", "--to", "1800,300,1300"],
            vec!["--to", "TCP position"],
        ),
        (
            vec![
                "path",
                "circle",
                "--center",
                "1.4,0.15,1.15",
                "--radius",
                "1e308",
            ],
            vec!["--radius 1e308", "too far"],
        ),
        (
            vec![
                "path",
                "circle",
                "--center",
                "1400,150,1150",
                "--radius",
                "200",
            ],
            vec!["--center", "TCP position"],
        ),
        (
            vec![
                "path",
                "grid",
                "--min",
                "900,-100,900",
                "--max",
                "1900,400,1400",
                "--counts",
                "2,2,2",
            ],
            vec!["--min", "TCP position"],
        ),
    ];
    let d = temp_dir();
    for (mut args, expect) in cases {
        args.extend(out);
        let r = tau(d.path(), &args);
        refused(&r, &expect);
        assert!(files(d.path()).is_empty(), "{args:?} wrote a file");
    }
    // The same paths in metres are written.
    for args in [
        &["path", "line", "--from", "1,0,1", "--to", "1.8,0.3,1.3"][..],
        &[
            "path",
            "circle",
            "--center",
            "1.4,0.15,1.15",
            "--radius",
            "0.2",
        ][..],
    ] {
        let r = tau(d.path(), args);
        assert_eq!(r.code, 0, "{r:?}");
    }
}

#[test]
fn a_thesis_geometry_with_an_absurd_length_is_refused_naming_it() {
    let text = thesis_geometry_json().replace("\"L1\": 1.25", "\"L1\": 1e308");
    assert!(text.contains("1e308"));
    all_refused(
        &[("g.json", &text)],
        &[(
            vec![
                "ik",
                "--model",
                "thesis",
                "--geometry",
                "g.json",
                "1.4",
                "0.15",
                "1.15",
            ],
            vec!["`L1`", "1e308", "at most 1000 m"],
        )],
    );
}

#[test]
fn json_files_with_a_key_given_twice_are_refused_naming_key_and_line() {
    let links = links_geometry_json().replacen(
        "\"length\": 1.25 }",
        "\"length\": 1.25, \"length\": 9.0 }",
        1,
    );
    assert!(links.contains("\"length\": 9.0"));
    let thesis = thesis_geometry_json().replacen("\"L1\": 1.25,", "\"L1\": 1.25, \"L1\": 9.0,", 1);
    assert!(thesis.contains("\"L1\": 9.0"));
    let frame = "{\"rotation\":[[1,0,0],[0,1,0],[0,0,1]],\n\"translation_m\":[0,0,0],\n\"translation_m\":[8,0,0]}";
    all_refused(
        &[
            ("g.json", &links),
            ("t.json", &thesis),
            ("f.json", frame),
            ("m.csv", MEASUREMENTS),
        ],
        &[
            (
                vec!["ik", "--geometry", "g.json", "1.4", "0.15", "1.15"],
                vec!["`links[0].length`", "given twice", "line 10"],
            ),
            (
                vec![
                    "validate",
                    "--geometry",
                    "g.json",
                    "--measurements",
                    "m.csv",
                ],
                vec!["`links[0].length`", "given twice", "line 10"],
            ),
            (
                vec![
                    "ik",
                    "--model",
                    "thesis",
                    "--geometry",
                    "t.json",
                    "1.4",
                    "0.15",
                    "1.15",
                ],
                vec!["`L1`", "given twice", "line 4"],
            ),
            (
                vec![
                    "validate",
                    "--measurements",
                    "m.csv",
                    "--frame",
                    "f.json",
                    "--output",
                    "v.txt",
                ],
                vec!["f.json:3", "`translation_m` is given twice"],
            ),
        ],
    );
}

#[test]
fn a_result_file_with_a_key_given_twice_is_refused_and_no_report_is_written() {
    let d = temp_dir();
    random_measurements(d.path(), ("20", "5", "poses.csv"), ("5", &[]), "m.csv");
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--quiet",
            "--output",
            "r.json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let text = std::fs::read_to_string(d.path().join("r.json")).unwrap();
    let (head, rest) = text.split_once('\n').unwrap();
    assert_eq!(head, "{");
    let twice = format!("{head}\n  \"tau_version\": \"0\",\n  \"tau_version\": \"1\",\n{rest}");
    write(d.path(), "r2.json", &twice);
    let r = tau(d.path(), &["report", "r2.json", "--out", "rep"]);
    refused(&r, &["r2.json:3", "`tau_version` is given twice"]);
    assert!(!d.path().join("rep").exists());
}

/// Every file in `dir` and its subfolders with its bytes, by path from `dir`.
fn tree(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                v.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn a_demo_into_a_folder_holding_any_file_it_writes_is_refused_without_force() {
    let d = temp_dir();
    let run = d.path().join("run");
    std::fs::create_dir(&run).unwrap();
    // A user's own files under names the demo writes; no report in the folder.
    for name in ["poses.csv", "measurements.csv", "result-full.json"] {
        write(&run, name, "mine\n");
    }
    let before = tree(d.path());
    let r = tau(d.path(), &["demo", "--out", "run", "--quiet"]);
    refused(
        &r,
        &[
            "--out run holds files this would replace: ",
            "run/poses.csv",
            "run/measurements.csv",
            "run/result-full.json",
            "nothing was written, add --force",
        ],
    );
    assert_eq!(tree(d.path()), before);
    // With --force the demo replaces them.
    let r = tau(d.path(), &["demo", "--out", "run", "--quiet", "--force"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert_ne!(std::fs::read(run.join("poses.csv")).unwrap(), b"mine\n");
    // The refusal of a second run names every file the first wrote: the list the check
    // covers is the list the demo writes.
    let written = tree(&run).len();
    let r = tau(d.path(), &["demo", "--out", "run", "--quiet"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains(&format!("and {} more;", written - 8)),
        "{written} files: {}",
        r.stderr
    );
}

#[test]
fn a_report_folder_holding_any_file_the_report_writes_is_refused_before_anything_is_written() {
    let d = temp_dir();
    random_measurements(d.path(), ("20", "5", "poses.csv"), ("5", &[]), "m.csv");
    std::fs::create_dir(d.path().join("rep")).unwrap();
    write(&d.path().join("rep"), "workspace.svg", "<svg>mine</svg>");
    let before = tree(d.path());
    let calibrate = [
        "calibrate",
        "--measurements",
        "m.csv",
        "--quiet",
        "--output",
        "r.json",
        "--report",
        "rep",
    ];
    let r = tau(d.path(), &calibrate);
    refused(
        &r,
        &[
            "--report rep holds a file this would replace: rep/workspace.svg; nothing was \
             written, add --force to replace it",
        ],
    );
    // Not even the result file: the check comes before the calibration.
    assert_eq!(tree(d.path()), before);
    let mut forced = calibrate.to_vec();
    forced.push("--force");
    let r = tau(d.path(), &forced);
    assert_eq!(r.code, 0, "{r:?}");
    let svg = std::fs::read(d.path().join("rep/workspace.svg")).unwrap();
    assert_ne!(svg, b"<svg>mine</svg>");
    // `tau report` the same: only residuals.svg is there, and it is named.
    std::fs::create_dir(d.path().join("rep2")).unwrap();
    write(&d.path().join("rep2"), "residuals.svg", "mine");
    let before = tree(d.path());
    let r = tau(d.path(), &["report", "r.json", "--out", "rep2"]);
    refused(
        &r,
        &["--out rep2 holds a file this would replace: rep2/residuals.svg"],
    );
    assert_eq!(tree(d.path()), before);
}

/// `tau path line` of three poses, written to `output`.
fn line_to(output: &str) -> Vec<&str> {
    vec![
        "path",
        "line",
        "--from",
        "1.4,0.1,1.1",
        "--to",
        "1.5,0.1,1.1",
        "--count",
        "3",
        "--output",
        output,
    ]
}

/// What `tau path line` of [`line_to`] prints without `--output`.
fn line_text() -> String {
    let d = temp_dir();
    let mut args = line_to("x");
    args.truncate(args.len() - 2);
    let r = tau(d.path(), &args);
    assert_eq!(r.code, 0, "{r:?}");
    r.stdout
}

fn kind(p: &std::path::Path) -> std::fs::FileType {
    std::fs::symlink_metadata(p).unwrap().file_type()
}

#[test]
fn a_symbolic_link_output_writes_its_target_and_stays_a_link() {
    let d = temp_dir();
    std::fs::create_dir(d.path().join("real")).unwrap();
    write(&d.path().join("real"), "poses.csv", "old\n");
    std::os::unix::fs::symlink("real/poses.csv", d.path().join("poses.csv")).unwrap();
    let r = tau(d.path(), &line_to("poses.csv"));
    assert_eq!(r.code, 0, "{r:?}");
    assert!(kind(&d.path().join("poses.csv")).is_symlink());
    let target = std::fs::read_to_string(d.path().join("real/poses.csv")).unwrap();
    assert_eq!(target, line_text());
}

#[test]
fn a_fifo_or_character_device_output_is_written_through_never_replaced() {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    let d = temp_dir();
    let fifo = d.path().join("pipe");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    // The read end is open before tau runs (non-blocking: O_NONBLOCK on Linux), so tau's
    // write neither waits nor, where the FIFO was replaced, leaves the test waiting.
    let mut reader = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(0o4000)
        .open(&fifo)
        .unwrap();
    let r = tau(d.path(), &line_to("pipe"));
    assert_eq!(r.code, 0, "{r:?}");
    let mut got = String::new();
    let _ = std::io::Read::read_to_string(&mut reader, &mut got);
    assert_eq!(got, line_text());
    assert!(kind(&d.path().join("pipe")).is_fifo());
    // A device node like /dev/null, made in the test's folder (never /dev/null itself: the
    // code before the fix would replace it).
    let made = std::process::Command::new("mknod")
        .arg(d.path().join("null"))
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let r = tau(d.path(), &line_to("null"));
        assert_eq!(r.code, 0, "{r:?}");
        assert!(kind(&d.path().join("null")).is_char_device());
    } else {
        eprintln!("skipped the character device: mknod needs CAP_MKNOD");
    }
    // A descriptor: what tau prints is what it was given to write.
    let r = tau(d.path(), &line_to("/proc/self/fd/1"));
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(r.stdout, line_text());
}

#[test]
fn a_read_only_output_is_refused_before_anything_is_written() {
    use std::os::unix::fs::PermissionsExt;
    let d = temp_dir();
    write(d.path(), "ro.csv", "mine\n");
    std::fs::set_permissions(
        d.path().join("ro.csv"),
        std::fs::Permissions::from_mode(0o444),
    )
    .unwrap();
    let r = tau(d.path(), &line_to("ro.csv"));
    refused(
        &r,
        &[
            "--output ro.csv: cannot write ro.csv: it is read-only (mode 0444); nothing was \
           written, make it writable or choose another output",
        ],
    );
    assert_eq!(
        std::fs::read_to_string(d.path().join("ro.csv")).unwrap(),
        "mine\n"
    );
    assert_eq!(files(d.path()), ["ro.csv"]);
}

/// A file of another user, in a folder anyone may write: replacing it by a rename would
/// change its owner. As root, the run is made as `nobody` through `setpriv`.
#[test]
fn a_file_this_user_may_not_write_is_refused() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let d = temp_dir();
    let uid = std::fs::metadata(d.path()).unwrap().uid();
    let dir = d.path().join("shared");
    std::fs::create_dir(&dir).unwrap();
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o777)).unwrap();
    write(&dir, "theirs.csv", "theirs\n");
    let setpriv = ["--reuid=65534", "--regid=65534", "--clear-groups"];
    let have_setpriv = uid == 0
        && std::process::Command::new("setpriv")
            .args(setpriv)
            .arg("true")
            .status()
            .is_ok_and(|s| s.success());
    if !have_setpriv {
        eprintln!(
            "skipped: needs a file owned by another user (running as uid {uid}, not root with \
             setpriv)"
        );
        return;
    }
    // The test's folder is the root's (0700): let nobody reach the shared folder.
    std::fs::set_permissions(d.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    let out = std::process::Command::new("setpriv")
        .args(setpriv)
        .arg(tau_tests::tau_bin())
        .args(line_to("theirs.csv"))
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot write theirs.csv: this user may not write it (mode 0644)"),
        "{stderr}"
    );
    let meta = std::fs::metadata(dir.join("theirs.csv")).unwrap();
    assert_eq!(meta.uid(), 0);
    assert_eq!(
        std::fs::read_to_string(dir.join("theirs.csv")).unwrap(),
        "theirs\n"
    );
}

#[test]
fn a_position_no_unit_can_explain_is_not_called_millimetres_nor_printed_in_full() {
    let d = temp_dir();
    let r = tau(d.path(), &["ik", "1e308", "0.2", "1.1"]);
    refused(
        &r,
        &[
            "TCP position (1.000e308, 0.200, 1.100) is over 1.798e308 m from the machine",
            "no position of this machine, read as metres or as millimetres; check the values",
        ],
    );
    assert!(!r.stderr.contains("--units mm"), "{}", r.stderr);
    assert!(r.stderr.len() < 300, "{}", r.stderr);
    // Ten thousand kilometres is no millimetres either; a position in millimetres still is.
    let r = tau(d.path(), &["ik", "1e7", "0.2", "1.1"]);
    refused(&r, &["read as metres or as millimetres"]);
    let r = tau(d.path(), &["ik", "1400", "200", "1100"]);
    refused(&r, &["it looks like millimetres", "pass --units mm"]);
}

#[test]
fn a_direction_of_huge_components_is_a_direction_not_zero() {
    let d = temp_dir();
    let circle = |normal: &str| {
        tau(
            d.path(),
            &[
                "path",
                "circle",
                "--center",
                "1.4,0.2,1.1",
                "--radius",
                "0.1",
                "--normal",
                normal,
                "--count",
                "6",
            ],
        )
    };
    let huge = circle("1e308,1e308,0");
    assert_eq!(huge.code, 0, "{huge:?}");
    assert_eq!(huge.stdout, circle("1,1,0").stdout);
    refused(
        &circle("0,0,0"),
        &["normal must be non-zero, got (0, 0, 0)"],
    );
    // A track direction beyond the geometry's bounds is named for what it is.
    let mut g: serde_json::Value = serde_json::from_str(&links_geometry_json()).unwrap();
    g["tracks"][0]["direction"] = serde_json::json!([1e308, 1e308, 0.0]);
    write(d.path(), "g.json", &g.to_string());
    let r = tau(
        d.path(),
        &["ik", "1.4", "0.2", "1.1", "--geometry", "g.json"],
    );
    refused(
        &r,
        &[
            "`tracks[0].direction`: must be finite, each component within 1000 (its length is of \
           no matter: a unit vector is usual), got [1e308, 1e308, 0]",
        ],
    );
    assert!(!r.stderr.contains("non-zero"), "{}", r.stderr);
}

#[test]
fn a_measurement_the_registration_cannot_use_names_its_file_once() {
    let d = temp_dir();
    random_measurements(d.path(), ("20", "5", "poses.csv"), ("5", &[]), "m.csv");
    let text = std::fs::read_to_string(d.path().join("m.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let q1 = header.iter().position(|h| *h == "q1").unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        if i == 3 {
            f[q1] = (f[q1].parse::<f64>().unwrap() + 1.5).to_string();
        }
        out += &(f.join(",") + "\n");
    }
    write(d.path(), "meas.csv", &out);
    let r = tau(
        d.path(),
        &["calibrate", "--measurements", "meas.csv", "--quiet"],
    );
    assert!(
        r.stderr.starts_with("error: meas.csv:4: measurement 3"),
        "{}",
        r.stderr
    );
    assert_eq!(r.stderr.matches("meas.csv").count(), 1, "{}", r.stderr);
}

#[test]
fn a_compensated_program_written_through_a_link_or_to_a_device_replaces_neither() {
    use std::os::unix::fs::FileTypeExt;
    let d = temp_dir();
    write(d.path(), "g.json", &links_geometry_json());
    write(
        d.path(),
        "p.nc",
        "N10 G21 G90\nN20 G1 X1300.000 Y50.000 Z1100.000 F500\nN30 X1500.000\nN40 M30\n",
    );
    let compensate = |output: &str| {
        tau(
            d.path(),
            &[
                "compensate",
                "--geometry",
                "g.json",
                "--program",
                "p.nc",
                "--output",
                output,
            ],
        )
    };
    let plain = compensate("plain.nc");
    assert_eq!(plain.code, 0, "{plain:?}");
    let expected = std::fs::read_to_string(d.path().join("plain.nc")).unwrap();
    std::os::unix::fs::symlink("real.nc", d.path().join("link.nc")).unwrap();
    let r = compensate("link.nc");
    assert_eq!(r.code, 0, "{r:?}");
    assert!(kind(&d.path().join("link.nc")).is_symlink());
    assert_eq!(
        std::fs::read_to_string(d.path().join("real.nc")).unwrap(),
        expected
    );
    let made = std::process::Command::new("mknod")
        .arg(d.path().join("null"))
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let r = compensate("null");
        assert_eq!(r.code, 0, "{r:?}");
        assert!(kind(&d.path().join("null")).is_char_device());
    } else {
        eprintln!("skipped the character device: mknod needs CAP_MKNOD");
    }
}
