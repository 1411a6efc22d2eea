//! No data lost, reading from anywhere: an output never replaces an input (however its path
//! is spelt), outputs get the permissions a plain write gives, every input may be standard
//! input (`-`), and a read error prints the OS's reason once.

use std::collections::BTreeMap;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use tau_tests::{Run, tau, tau_from_file, tau_piped, tau_umask, temp_dir, write};

/// Runs `tau` in `dir` with `args` split at spaces (no argument of these tests has one).
fn run(dir: &Path, args: &str) -> Run {
    let args: Vec<&str> = args.split(' ').collect();
    tau(dir, &args)
}

fn ok(r: Run) -> Run {
    assert_eq!(r.code, 0, "{r:?}");
    r
}

/// A folder with real inputs of every kind, each one a command would read and succeed on:
/// poses `p.csv`, cart positions `q.csv`, measurements `m.csv` and `v.csv`, the nominal
/// geometry `g.json`, bounds `b.csv` and a result `r.json`.
fn inputs() -> tempfile::TempDir {
    let d = temp_dir();
    let dir = d.path();
    ok(run(dir, "path random --count 12 --seed 1 --output p.csv"));
    write(
        dir,
        "q.csv",
        "q1,q2,q3\n0.1038,0.3498,0.5964\n0.11,0.35,0.6\n",
    );
    ok(run(dir, "simulate --poses p.csv --seed 3 --output m.csv"));
    ok(run(dir, "simulate --poses p.csv --seed 4 --output v.csv"));
    let nominal = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/gantry-tau-links.json");
    std::fs::copy(nominal, dir.join("g.json")).unwrap();
    write(dir, "b.csv", "name,lower,upper\nlink5.length,1.24,1.26\n");
    ok(run(
        dir,
        "calibrate --measurements m.csv --quiet --output r.json",
    ));
    d
}

/// Every file below `dir` (symbolic links followed) and its bytes.
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if !p.is_symlink() {
                    stack.push(p);
                }
            } else {
                m.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    m
}

/// The spellings of the file `name` in `dir`: as given, `./`, absolute, through a symbolic
/// link and through a hard link (the links are made here).
fn spellings(dir: &Path, name: &str) -> Vec<String> {
    let symlink = format!("sym-{name}");
    let hard = format!("hard-{name}");
    if !dir.join(&symlink).exists() {
        std::os::unix::fs::symlink(name, dir.join(&symlink)).unwrap();
        std::fs::hard_link(dir.join(name), dir.join(&hard)).unwrap();
    }
    vec![
        name.to_string(),
        format!("./{name}"),
        dir.join(name).display().to_string(),
        symlink,
        hard,
    ]
}

fn assert_refused(dir: &Path, args: &[&str], before: &BTreeMap<PathBuf, Vec<u8>>, what: &str) {
    let r = tau(dir, args);
    assert_eq!(r.code, 2, "{what}: {args:?}: {r:?}");
    assert!(
        r.stderr.starts_with("error: ") && r.stderr.contains("would replace the input"),
        "{what}: {args:?}: {}",
        r.stderr
    );
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    assert_eq!(&contents(dir), before, "{what}: {args:?}: a file changed");
}

#[test]
fn an_output_that_is_an_input_is_refused_however_it_is_spelt() {
    let d = inputs();
    let dir = d.path();
    // Each command with a file output, and the input its output is aimed at.
    let cases: &[(&str, &str)] = &[
        ("ik --input p.csv --output", "p.csv"),
        ("ik 1.4 0.2 1.1 --geometry g.json --output", "g.json"),
        ("fk --input q.csv --output", "q.csv"),
        ("simulate --poses p.csv --output", "p.csv"),
        (
            "simulate --geometry g.json --poses p.csv --output",
            "g.json",
        ),
        ("calibrate --measurements m.csv --quiet --output", "m.csv"),
        (
            "calibrate --measurements m.csv --quiet --output-geometry",
            "m.csv",
        ),
        (
            "calibrate --measurements m.csv --geometry g.json --quiet --output-geometry",
            "g.json",
        ),
        (
            "calibrate --measurements m.csv --validation v.csv --quiet --output",
            "v.csv",
        ),
        (
            "calibrate --measurements m.csv --bounds b.csv --quiet --output",
            "b.csv",
        ),
        ("validate --measurements m.csv --output", "m.csv"),
        (
            "validate --geometry g.json --measurements m.csv --output",
            "g.json",
        ),
        ("path random --count 5 --geometry g.json --output", "g.json"),
        (
            "plan --geometry g.json --candidates 50 --count 10 --quiet --output",
            "g.json",
        ),
    ];
    for (command, input) in cases {
        for out in spellings(dir, input) {
            let before = contents(dir);
            let mut args: Vec<&str> = command.split(' ').collect();
            args.push(&out);
            assert_refused(dir, &args, &before, input);
        }
    }
}

#[test]
fn an_input_through_a_link_is_protected_from_its_target() {
    let d = inputs();
    let dir = d.path();
    spellings(dir, "m.csv");
    let before = contents(dir);
    // The input is read through the link, the output names the file itself.
    for input in ["sym-m.csv", "hard-m.csv"] {
        assert_refused(
            dir,
            &[
                "calibrate",
                "--measurements",
                input,
                "--quiet",
                "--output",
                "m.csv",
            ],
            &before,
            input,
        );
    }
}

#[test]
fn a_report_folder_never_writes_over_an_input() {
    let d = inputs();
    let dir = d.path();
    std::fs::create_dir(dir.join("rep")).unwrap();
    std::fs::copy(dir.join("m.csv"), dir.join("rep/report.html")).unwrap();
    std::fs::copy(dir.join("r.json"), dir.join("rep/residuals.svg")).unwrap();
    std::os::unix::fs::symlink("rep", dir.join("rep-link")).unwrap();
    let abs = dir.join("rep").display().to_string();
    for folder in ["rep", "./rep", "rep/", &abs, "rep-link"] {
        let before = contents(dir);
        assert_refused(
            dir,
            &[
                "calibrate",
                "--measurements",
                "rep/report.html",
                "--quiet",
                "--force",
                "--report",
                folder,
            ],
            &before,
            folder,
        );
        assert_refused(
            dir,
            &["report", "rep/residuals.svg", "--force", "--out", folder],
            &before,
            folder,
        );
    }
    // An input in the folder that the report does not write is fine.
    std::fs::copy(dir.join("m.csv"), dir.join("rep/m.csv")).unwrap();
    ok(run(
        dir,
        "calibrate --measurements rep/m.csv --quiet --force --report rep",
    ));
    assert_eq!(
        std::fs::read(dir.join("rep/m.csv")).unwrap(),
        std::fs::read(dir.join("m.csv")).unwrap()
    );
}

#[test]
fn two_outputs_that_are_one_file_are_refused() {
    let d = inputs();
    let dir = d.path();
    let before = contents(dir);
    let r = run(
        dir,
        "calibrate --measurements m.csv --quiet --output out.json --output-geometry ./out.json",
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .contains("--output out.json and --output-geometry ./out.json are the same file"),
        "{}",
        r.stderr
    );
    assert_eq!(contents(dir), before);
}

#[test]
fn standard_input_redirected_from_the_output_is_refused() {
    let d = inputs();
    let dir = d.path();
    let before = contents(dir);
    let r = tau_from_file(
        dir,
        &[
            "calibrate",
            "--measurements",
            "-",
            "--quiet",
            "--output",
            "m.csv",
        ],
        &dir.join("m.csv"),
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .contains("--output m.csv is the input --measurements <stdin>"),
        "{}",
        r.stderr
    );
    assert_eq!(contents(dir), before);
}

#[test]
fn every_input_can_be_standard_input() {
    let d = inputs();
    let dir = d.path();
    // The command with the file, the same with `-` in its place, and the file.
    let cases: &[(&str, &str)] = &[
        ("ik --input p.csv", "p.csv"),
        ("ik 1.4 0.2 1.1 --geometry g.json", "g.json"),
        ("fk --input q.csv", "q.csv"),
        ("simulate --poses p.csv --seed 3", "p.csv"),
        (
            "simulate --geometry g.json --poses p.csv --seed 3",
            "g.json",
        ),
        ("calibrate --measurements m.csv --quiet", "m.csv"),
        (
            "calibrate --measurements m.csv --geometry g.json --quiet",
            "g.json",
        ),
        (
            "calibrate --measurements m.csv --validation v.csv --quiet",
            "v.csv",
        ),
        (
            "calibrate --measurements m.csv --bounds b.csv --solver complex --seed 1 --quiet",
            "b.csv",
        ),
        ("validate --measurements m.csv", "m.csv"),
        ("validate --geometry g.json --measurements m.csv", "g.json"),
        ("observability --poses p.csv --error-model link6", "p.csv"),
        (
            "plan --geometry g.json --candidates 50 --count 10 --quiet",
            "g.json",
        ),
        ("path random --count 5 --geometry g.json", "g.json"),
    ];
    for (command, file) in cases {
        let from_file = ok(run(dir, command));
        let args: Vec<&str> = command
            .split(' ')
            .map(|a| if a == *file { "-" } else { a })
            .collect();
        let bytes = std::fs::read(dir.join(file)).unwrap();
        let from_stdin = tau_piped(dir, &args, &bytes);
        assert_eq!(from_stdin.code, 0, "{args:?}: {from_stdin:?}");
        assert_eq!(from_stdin.stdout, from_file.stdout, "{args:?}");
        assert!(!from_file.stdout.is_empty(), "{command}");
    }
    // tau report reads its result from standard input.
    ok(run(dir, "report r.json --out rep-file"));
    let bytes = std::fs::read(dir.join("r.json")).unwrap();
    ok(tau_piped(
        dir,
        &["report", "-", "--out", "rep-stdin"],
        &bytes,
    ));
    assert_eq!(
        std::fs::read(dir.join("rep-stdin/report.html")).unwrap(),
        std::fs::read(dir.join("rep-file/report.html")).unwrap()
    );
    // The result file says where the measurements came from.
    let m = std::fs::read(dir.join("m.csv")).unwrap();
    ok(tau_piped(
        dir,
        &[
            "calibrate",
            "--measurements",
            "-",
            "--quiet",
            "--output",
            "s.json",
        ],
        &m,
    ));
    let s = std::fs::read_to_string(dir.join("s.json")).unwrap();
    assert!(s.contains("\"<stdin>\""), "{s}");
}

#[test]
fn errors_on_standard_input_name_stdin() {
    let d = temp_dir();
    let dir = d.path();
    let cases: &[(&[&str], &str, &str)] = &[
        (&["ik", "--input", "-"], "", "error: <stdin>: empty file"),
        (
            &["ik", "--input", "-"],
            "x;y;z\n1,4;0,2;1,1\n",
            "error: <stdin>:1: the header is separated by `;`",
        ),
        (
            &["fk", "--input", "-"],
            "q1,q2,q3\n0.1,x,0.3\n",
            "error: <stdin>:2: column `q2`: \"x\" is not a number",
        ),
        (
            &["simulate", "--poses", "-"],
            "x,y,z\n",
            "error: <stdin>: 0 data rows",
        ),
        (
            &["validate", "--geometry", "-", "--measurements", "m.csv"],
            "{",
            "error: <stdin>: unusable geometry",
        ),
        (
            &["ik", "1.4", "0.2", "1.1", "--geometry", "-"],
            "{",
            "error: <stdin>: unusable geometry",
        ),
        (
            &["report", "-", "--out", "rep"],
            "{}",
            "error: <stdin>:1: not a calibration result",
        ),
    ];
    for (args, input, expect) in cases {
        let r = tau_piped(dir, args, input.as_bytes());
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(r.stderr.starts_with(expect), "{args:?}: {}", r.stderr);
    }
    assert!(tau_tests::files(dir).is_empty());
}

#[test]
fn two_inputs_on_standard_input_are_refused() {
    let d = temp_dir();
    let cases: &[(&[&str], &str)] = &[
        (
            &["calibrate", "--measurements", "-", "--validation", "-"],
            "--measurements and --validation both read standard input",
        ),
        (
            &["simulate", "--geometry", "-", "--poses", "-"],
            "--geometry and --poses both read standard input",
        ),
        (
            &["ik", "--input", "-", "--geometry", "-"],
            "--geometry and --input both read standard input",
        ),
        (
            &["observability", "--poses", "-", "--geometry", "-"],
            "--poses and --geometry both read standard input",
        ),
    ];
    for (args, expect) in cases {
        let r = tau_piped(d.path(), args, b"x,y,z\n1.4,0.2,1.1\n");
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(r.stderr.contains(expect), "{args:?}: {}", r.stderr);
    }
}

#[test]
fn a_read_or_write_error_prints_the_os_reason_once() {
    let d = temp_dir();
    let dir = d.path();
    for args in [
        "ik --input nothere.csv",
        "ik 1.4 0.2 1.1 --geometry nothere.json",
        "validate --geometry nothere.json --measurements nothere.csv",
        "calibrate --measurements nothere.csv",
        "report nothere.json --out rep",
    ] {
        let r = run(dir, args);
        assert_eq!(r.code, 2, "{args}: {r:?}");
        assert!(
            r.stderr.starts_with("error: nothere."),
            "{args}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(": cannot read: "), "{args}: {}", r.stderr);
        assert_eq!(r.stderr.matches("(os error 2)").count(), 1, "{}", r.stderr);
    }
    // Writing over a folder: refused, the reason once, no temporary file left behind.
    std::fs::create_dir(dir.join("taken")).unwrap();
    let r = run(
        dir,
        "path line --from 1,0,1 --to 1.8,0.3,1.3 --output taken",
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.starts_with("error: cannot write taken: "),
        "{}",
        r.stderr
    );
    assert_eq!(r.stderr.matches("(os error 21)").count(), 1, "{}", r.stderr);
    assert_eq!(tau_tests::files(dir), ["taken"]);
}

fn mode(p: &Path) -> u32 {
    std::fs::metadata(p).unwrap().permissions().mode() & 0o7777
}

#[test]
fn new_outputs_get_the_mode_the_umask_gives() {
    let d = inputs();
    let dir = d.path();
    let r = tau_umask(
        dir,
        "022",
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--quiet",
            "--output",
            "new.json",
            "--output-geometry",
            "new-geometry.json",
            "--report",
            "new-report",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    for f in ["new.json", "new-geometry.json", "new-report/report.html"] {
        assert_eq!(mode(&dir.join(f)), 0o644, "{f}");
    }
    assert_eq!(mode(&dir.join("new-report/residuals.svg")), 0o644);
    let r = tau_umask(dir, "027", &["path", "thesis-circle", "--output", "c.csv"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(mode(&dir.join("c.csv")), 0o640);
}

#[test]
fn a_replaced_output_keeps_its_mode() {
    let d = temp_dir();
    let dir = d.path();
    for wanted in [0o640, 0o664] {
        write(dir, "out.csv", "old\n");
        std::fs::set_permissions(dir.join("out.csv"), std::fs::Permissions::from_mode(wanted))
            .unwrap();
        let r = tau_umask(
            dir,
            "022",
            &["path", "thesis-circle", "--output", "out.csv"],
        );
        assert_eq!(r.code, 0, "{r:?}");
        assert!(
            std::fs::read_to_string(dir.join("out.csv"))
                .unwrap()
                .starts_with("x,y,z")
        );
        assert_eq!(mode(&dir.join("out.csv")), wanted, "{wanted:o}");
        assert_eq!(tau_tests::files(dir), ["out.csv"]);
    }
}

#[test]
fn an_output_named_dash_is_refused_and_no_file_called_dash_appears() {
    let d = inputs();
    let dir = d.path();
    let before = contents(dir);
    for args in [
        "ik --input p.csv --output -",
        "fk --input q.csv --output -",
        "simulate --poses p.csv --output -",
        "calibrate --measurements m.csv --quiet --output -",
        "calibrate --measurements m.csv --quiet --output-geometry -",
        "calibrate --measurements m.csv --quiet --output-frame -",
        "validate --measurements m.csv --output -",
        "path random --count 5 --output -",
    ] {
        let r = run(dir, args);
        assert_eq!(r.code, 2, "{args}: {r:?}");
        assert!(
            r.stderr.starts_with("error: ") && r.stderr.contains("names `-`"),
            "{args}: {}",
            r.stderr
        );
        assert!(
            !dir.join("-").exists(),
            "{args}: a file called - was written"
        );
        assert_eq!(contents(dir), before, "{args}: a file changed");
    }
}
