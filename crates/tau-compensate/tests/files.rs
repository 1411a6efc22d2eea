//! The file functions: whole outputs or none, no output over its input.

use crate::common::identity;
use std::path::Path;
use tau_compensate::{
    CsvOptions, GcodeOptions, Grid, LengthUnit, OnUnreachable, ProgramError, Table, Target,
    rewrite_csv_file, rewrite_gcode_file,
};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn beyond(t: &Target) -> Result<[f64; 3], String> {
    if t.position[0] > 0.05 {
        Err("beyond the track".to_string())
    } else {
        Ok(t.position)
    }
}

const PROGRAM: &str = "G21\nG0 X0 Y0 Z0\nG1 X10\nG1 X60\nG1 X20\n";

#[test]
fn a_refused_program_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let (input, output) = (d.path().join("in.nc"), d.path().join("out.nc"));
    std::fs::write(&input, PROGRAM).unwrap();
    let e = rewrite_gcode_file(&input, &output, &GcodeOptions::default(), beyond).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&format!("{}:4: `G1 X60`: target", input.display())),
        "{e}"
    );
    assert_eq!(names(d.path()), ["in.nc"]);
    // An output that exists is left as it was.
    std::fs::write(&output, "old").unwrap();
    rewrite_gcode_file(&input, &output, &GcodeOptions::default(), beyond).unwrap_err();
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "old");
    assert_eq!(names(d.path()), ["in.nc", "out.nc"]);
    // Skipping writes the whole program, the unreachable line as it was.
    let skip = GcodeOptions {
        on_unreachable: OnUnreachable::Skip,
        ..GcodeOptions::default()
    };
    let summary = rewrite_gcode_file(&input, &output, &skip, beyond).unwrap();
    assert_eq!(std::fs::read_to_string(&output).unwrap(), PROGRAM);
    assert_eq!(summary.skipped.len(), 1);
    assert_eq!(names(d.path()), ["in.nc", "out.nc"]);
}

#[test]
fn the_output_is_never_the_input() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in.csv");
    std::fs::write(&input, "x,y,z\n1,2,3\n").unwrap();
    let same = d.path().join(".").join("in.csv");
    let e = rewrite_csv_file(&input, &same, &CsvOptions::default(), identity).unwrap_err();
    assert!(matches!(e, ProgramError::SameFile { .. }), "{e:?}");
    #[cfg(unix)]
    {
        let link = d.path().join("link.csv");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let e = rewrite_csv_file(&input, &link, &CsvOptions::default(), identity).unwrap_err();
        assert!(matches!(e, ProgramError::SameFile { .. }), "{e:?}");
    }
    assert_eq!(std::fs::read_to_string(&input).unwrap(), "x,y,z\n1,2,3\n");
    let output = d.path().join("out.csv");
    rewrite_csv_file(&input, &output, &CsvOptions::default(), identity).unwrap();
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "x,y,z\n1,2,3\n");
}

#[test]
fn missing_files_and_folders_are_named() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in.nc");
    let e = rewrite_gcode_file(
        &input,
        &d.path().join("o.nc"),
        &GcodeOptions::default(),
        identity,
    )
    .unwrap_err();
    assert_eq!(e.to_string(), format!("cannot read {}", input.display()));
    std::fs::write(&input, PROGRAM).unwrap();
    let output = d.path().join("no").join("o.nc");
    let e = rewrite_gcode_file(&input, &output, &GcodeOptions::default(), identity).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "cannot write {}: folder {} does not exist",
            output.display(),
            d.path().join("no").display()
        )
    );
}

#[test]
fn table_files_are_written_whole_and_read_back() {
    let d = tempfile::tempdir().unwrap();
    let grid = Grid::new([0.0; 3], [0.5; 3], [2, 3, 2]).unwrap();
    let table = Table::build(grid, "machine", "abc", |p: [f64; 3]| {
        Ok([p[0] + 1e-4 * p[1], p[1], p[2] - 2e-5])
    })
    .unwrap();
    let (csv, json) = (d.path().join("t.csv"), d.path().join("t.json"));
    table.write_csv_file(&csv, LengthUnit::Metre).unwrap();
    table.write_json_file(&json, LengthUnit::Metre).unwrap();
    assert_eq!(Table::read_csv_file(&csv).unwrap(), table);
    assert_eq!(Table::read_json_file(&json).unwrap(), table);
    assert_eq!(names(d.path()), ["t.csv", "t.json"]);
    let e = Table::read_csv_file(&d.path().join("none.csv")).unwrap_err();
    assert!(e.to_string().starts_with("cannot read "), "{e}");
}

#[cfg(unix)]
#[test]
fn a_replaced_output_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().unwrap();
    let (input, output) = (d.path().join("in.nc"), d.path().join("out.nc"));
    std::fs::write(&input, PROGRAM).unwrap();
    std::fs::write(&output, "old").unwrap();
    std::fs::set_permissions(&output, std::fs::Permissions::from_mode(0o640)).unwrap();
    rewrite_gcode_file(&input, &output, &GcodeOptions::default(), identity).unwrap();
    let mode = std::fs::metadata(&output).unwrap().permissions().mode() & 0o7777;
    assert_eq!(mode, 0o640);
}
