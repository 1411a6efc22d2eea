//! Every list of the error models' names is the library's: `tau calibrate`, `tau plan` and
//! `tau observability` (their `--help` and their parser), the Python stub's `ErrorModelName`,
//! and the tables of docs/calibration.md and docs/formats.md list exactly
//! `tau_error::ErrorModelKind::ALL`, in its order.

use std::path::Path;
use std::process::{Command, Output};
use tau_error::ErrorModelKind;

fn tau(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tau"))
        .args(args)
        .output()
        .unwrap()
}

fn library() -> Vec<String> {
    ErrorModelKind::ALL
        .iter()
        .map(|k| k.as_str().to_string())
        .collect()
}

fn repository_file(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The texts between backticks in `s`.
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The possible values `--help` lists for `--error-model`.
fn help_names(command: &str) -> Vec<String> {
    let out = tau(&[command, "--help"]);
    assert!(out.status.success(), "tau {command} --help");
    let help = String::from_utf8(out.stdout).unwrap();
    let at = help
        .find("--error-model <")
        .unwrap_or_else(|| panic!("tau {command} --help has no --error-model:\n{help}"));
    let rest = &help[at..];
    let start = rest.find("[possible values: ").expect("possible values") + 18;
    let end = start + rest[start..].find(']').unwrap();
    rest[start..end].split(", ").map(str::to_string).collect()
}

#[test]
fn the_command_line_lists_and_parses_the_librarys_error_models() {
    for command in ["calibrate", "plan", "observability"] {
        assert_eq!(help_names(command), library(), "tau {command} --help");
    }
    // Every name parses: the command goes on past the flag (to the missing file, or to the
    // thesis model thesis3 needs).
    for name in library() {
        let out = tau(&[
            "observability",
            "--poses",
            "/nonexistent/p.csv",
            "--error-model",
            &name,
        ]);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("invalid value"), "{name}: {err}");
        assert!(!err.contains("unknown error model"), "{name}: {err}");
    }
    // Another name is refused with the library's message, which lists the library's names.
    let out = tau(&[
        "calibrate",
        "--measurements",
        "m.csv",
        "--error-model",
        "link7",
    ]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    let message = "link7".parse::<ErrorModelKind>().unwrap_err().to_string();
    assert!(err.contains(&message), "{err}");
    assert!(message.contains(&library().join(", ")), "{message}");
}

#[test]
fn the_python_stub_lists_the_librarys_error_models() {
    let stub = repository_file("crates/tau-py/python/tau/__init__.pyi");
    let line = stub
        .lines()
        .find(|l| l.starts_with("ErrorModelName = Literal["))
        .expect("the stub defines ErrorModelName");
    let names: Vec<String> = line
        .split('"')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    assert_eq!(names, library(), "{line}");
}

#[test]
fn the_docs_list_the_librarys_error_models() {
    // docs/calibration.md, section 3: one table row per model, its name first.
    let calibration = repository_file("docs/calibration.md");
    let section = calibration
        .split("\n## 3. Error models\n")
        .nth(1)
        .expect("docs/calibration.md has section 3");
    let rows: Vec<String> = section
        .lines()
        .skip_while(|l| !l.starts_with("| name |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| backticked(l.split('|').nth(1).unwrap()).concat())
        .collect();
    assert_eq!(rows, library(), "docs/calibration.md, section 3");
    // docs/formats.md: the `error_model` rows of the covariance and of the result file.
    let formats = repository_file("docs/formats.md");
    let rows: Vec<&str> = formats
        .lines()
        .filter(|l| l.starts_with("| `error_model` |"))
        .collect();
    assert_eq!(rows.len(), 2, "docs/formats.md's error_model rows");
    for row in rows {
        let meaning = row.split('|').nth(2).unwrap();
        assert_eq!(backticked(meaning), library(), "docs/formats.md: {row}");
    }
}
