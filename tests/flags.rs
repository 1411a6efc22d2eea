//! End-to-end tests of issue 16: every flag is honoured or refused (exit 2, a message naming
//! it, nothing written), the least number of measurements is one number, and `plan` and
//! `observability` print the same figures for the same poses.

use std::path::Path;
use tau_tests::{Run, files, tau, temp_dir, thesis_geometry_json, write};

/// `n` random poses (seed `seed`) and their noisy measurements in `dir`: `{name}.csv`.
fn measurements(dir: &Path, name: &str, n: usize, seed: u64) {
    let (count, seed) = (n.to_string(), seed.to_string());
    let r = tau(
        dir,
        &[
            "path",
            "random",
            "--count",
            &count,
            "--seed",
            &seed,
            "--output",
            "poses.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let out = format!("{name}.csv");
    let r = tau(
        dir,
        &[
            "simulate",
            "--poses",
            "poses.csv",
            "--seed",
            &seed,
            "--output",
            &out,
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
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

#[test]
fn format_csv_is_refused_where_there_is_no_csv() {
    let d = temp_dir();
    measurements(d.path(), "m", 12, 1);
    let before = files(d.path());
    let runs: [&[&str]; 4] = [
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--format",
            "csv",
            "--output",
            "r.json",
        ],
        &["validate", "--measurements", "m.csv", "--format", "csv"],
        &["observability", "--poses", "poses.csv", "--format", "csv"],
        &["demo", "--out", "demo", "--format", "csv", "--quiet"],
    ];
    for args in runs {
        let r = tau(d.path(), args);
        refused(&r, &["invalid value 'csv'", "--format", "text, json"]);
    }
    assert_eq!(files(d.path()), before, "a refused command wrote a file");
}

#[test]
fn encoder_sigma_needs_tracker_sigma_and_is_honoured_with_it() {
    let d = temp_dir();
    measurements(d.path(), "m", 12, 1);
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--encoder-sigma-um",
            "1",
            "--output",
            "r.json",
        ],
    );
    refused(&r, &["--encoder-sigma-um needs --tracker-sigma-um"]);
    assert!(!d.path().join("r.json").exists());
    // With the tracker's noise given (here none), the encoder's is the weighting's.
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--tracker-sigma-um",
            "0",
            "--encoder-sigma-um",
            "2",
            "--output",
            "r.json",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r.json")).unwrap()).unwrap();
    let noise = &result["noise"];
    assert_eq!(noise["encoder"]["sigma"].as_f64(), Some(2e-6), "{noise}");
    assert_eq!(noise["tracker"]["sigma"].as_f64(), Some(0.0), "{noise}");
}

#[test]
fn lm_with_one_run_refuses_a_seed_and_bounds() {
    let d = temp_dir();
    measurements(d.path(), "m", 12, 1);
    write(
        d.path(),
        "b.csv",
        "name,lower,upper\nlink1.length,1.2,1.3\n",
    );
    let cases: [(&[&str], &str); 4] = [
        (&["--seed", "3"], "--seed"),
        (&["--bounds", "b.csv"], "--bounds"),
        (&["--bound-half-width-mm", "5"], "--bound-half-width-mm"),
        (
            &["--solver", "lm", "--restarts", "1", "--seed", "3"],
            "--seed",
        ),
    ];
    for (extra, flag) in cases {
        let mut args = vec!["calibrate", "--measurements", "m.csv", "--output", "r.json"];
        args.extend_from_slice(extra);
        let r = tau(d.path(), &args);
        refused(
            &r,
            &[
                &format!("{flag} has no effect with --solver lm and one run"),
                "--restarts",
            ],
        );
        assert!(!d.path().join("r.json").exists());
    }
    // With more runs the seed and the bounds choose the starts, and the result records them.
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--restarts",
            "2",
            "--seed",
            "3",
            "--bound-half-width-mm",
            "5",
            "--output",
            "r.json",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let text = std::fs::read_to_string(d.path().join("r.json")).unwrap();
    let result: serde_json::Value = serde_json::from_str(&text).unwrap();
    let inputs = result["inputs"].as_array().unwrap();
    let input = |name: &str| {
        inputs
            .iter()
            .find(|p| p[0] == name)
            .map(|p| p[1].as_str().unwrap().to_string())
    };
    assert_eq!(input("seed").as_deref(), Some("3"));
    assert_eq!(input("bounds").as_deref(), Some("nominal +- 5 mm"));
    assert_eq!(result["stats"]["runs"].as_u64(), Some(2));
}

#[test]
fn force_without_report_is_refused() {
    let d = temp_dir();
    measurements(d.path(), "m", 12, 1);
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--force",
            "--output",
            "r.json",
        ],
    );
    refused(&r, &["--report"]);
    assert!(!d.path().join("r.json").exists());
}

/// `tau ik` / `tau fk` read `--geometry` as every command does (either format) and refuse a
/// file of the other family than `--model` names, saying which it is; the same file with the
/// matching `--model` gives the numbers `tau fk` inverts.
#[test]
fn a_geometry_of_the_other_family_than_model_is_refused() {
    let d = temp_dir();
    let thesis = write(d.path(), "thesis.json", &thesis_geometry_json());
    let links = format!(
        "{}/../data/gantry-tau-links.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "1.4",
            "0.2",
            "1.1",
            "--model",
            "thesis",
            "--geometry",
            &links,
        ],
    );
    refused(
        &r,
        &[
            "is a 6-link geometry",
            "--model thesis needs a thesis geometry",
        ],
    );
    let r = tau(
        d.path(),
        &["fk", "0.2", "0.5", "0.5", "--geometry", &thesis],
    );
    refused(
        &r,
        &["thesis.json is a thesis geometry", "add --model thesis"],
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "1.4",
            "0.2",
            "1.1",
            "--model",
            "thesis",
            "--geometry",
            &thesis,
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let q: Vec<&str> = r.stdout.split_whitespace().collect();
    let mut args = vec![
        "fk",
        "--model",
        "thesis",
        "--geometry",
        &thesis,
        "--near",
        "1.4,0.2,1.1",
    ];
    args.splice(1..1, q.iter().copied());
    let back = tau(d.path(), &args);
    assert_eq!(back.code, 0, "{back:?}");
    let tcp: Vec<f64> = back
        .stdout
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    for (got, want) in tcp.iter().zip([1.4, 0.2, 1.1]) {
        assert!((got - want).abs() < 1e-9, "{}", back.stdout);
    }
}

#[test]
fn angles_without_a_thesis_geometry_are_refused() {
    let d = temp_dir();
    measurements(d.path(), "m", 12, 1);
    let links = format!(
        "{}/../data/gantry-tau-links.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let runs: [&[&str]; 4] = [
        &[
            "simulate",
            "--poses",
            "poses.csv",
            "--angles",
            "radians",
            "--output",
            "out.csv",
        ],
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--angles",
            "thesis-degrees",
            "--output",
            "out.csv",
        ],
        &[
            "validate",
            "--measurements",
            "m.csv",
            "--angles",
            "radians",
            "--output",
            "out.csv",
        ],
        &[
            "validate",
            "--geometry",
            &links,
            "--measurements",
            "m.csv",
            "--angles",
            "radians",
            "--output",
            "out.csv",
        ],
    ];
    for args in runs {
        let r = tau(d.path(), args);
        refused(
            &r,
            &[
                "--angles applies to a thesis geometry only",
                "6-link geometry",
            ],
        );
        assert!(!d.path().join("out.csv").exists());
    }
}

#[test]
fn config_on_the_thesis_paths_is_refused() {
    let d = temp_dir();
    for (kind, reason) in [
        ("thesis-line", "the thesis's rule picks"),
        ("thesis-circle", "configuration 1,1,1"),
    ] {
        let r = tau(
            d.path(),
            &["path", kind, "--config", "0,1,1", "--output", "p.csv"],
        );
        refused(&r, &[&format!("--config has no effect on {kind}"), reason]);
        assert!(!d.path().join("p.csv").exists());
    }
}

#[test]
fn plan_and_observability_state_their_default_error_model() {
    let d = temp_dir();
    for cmd in ["plan", "observability"] {
        let r = tau(d.path(), &[cmd, "--help"]);
        assert_eq!(r.code, 0, "{r:?}");
        // clap wraps long help lines: compare the words.
        let help = r.stdout.split_whitespace().collect::<Vec<_>>().join(" ");
        let flag = help
            .find("--error-model <ERROR_MODEL>")
            .expect("--error-model");
        assert!(
            help[flag..].contains("default: link6, or thesis3 for a thesis geometry"),
            "{cmd}: {help}"
        );
    }
}

#[test]
fn the_least_number_of_measurements_is_one_number() {
    let d = temp_dir();
    measurements(d.path(), "m", 10, 3);
    let all = std::fs::read_to_string(d.path().join("m.csv")).unwrap();
    let lines: Vec<&str> = all.lines().collect();
    // Before, these gave "at least 4", "5", "9" and "10".
    for n in [1, 3, 4, 8, 9] {
        write(d.path(), "few.csv", &(lines[..=n].join("\n") + "\n"));
        let r = tau(
            d.path(),
            &[
                "calibrate",
                "--measurements",
                "few.csv",
                "--error-model",
                "full",
                "--output",
                "r.json",
            ],
        );
        refused(
            &r,
            &[
                &format!("{n} measurements give {} residuals", 3 * n),
                "27 identifiable parameters of `full` at nominal",
                "at least 10 measurements are needed",
            ],
        );
        assert!(!d.path().join("r.json").exists());
    }
    // The minimum is enough.
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--error-model",
            "full",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    // link6 has its own number, whatever the count given.
    for n in [1, 2] {
        write(d.path(), "few.csv", &(lines[..=n].join("\n") + "\n"));
        let r = tau(
            d.path(),
            &[
                "calibrate",
                "--measurements",
                "few.csv",
                "--frame",
                "machine",
            ],
        );
        refused(
            &r,
            &[
                "6 identifiable parameters of `link6`",
                "at least 3 measurements are needed",
            ],
        );
    }
}

/// The lines of the figures: `O1 .. O4` and the singular values.
fn figures(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.starts_with("O1 ") || l.starts_with("singular values"))
        .map(str::to_string)
        .collect()
}

#[test]
fn plan_and_observability_print_the_same_figures_for_the_same_poses() {
    let d = temp_dir();
    // Seeds for which the candidates' base set and the chosen poses' own differ for `full`.
    for (count, candidates, seed) in [("20", "100", "2"), ("12", "60", "5")] {
        let r = tau(
            d.path(),
            &[
                "plan",
                "--error-model",
                "full",
                "--count",
                count,
                "--candidates",
                candidates,
                "--seed",
                seed,
                "--output",
                "P.csv",
                "--quiet",
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
        let planned = figures(&r.stderr);
        assert_eq!(planned.len(), 2, "{}", r.stderr);
        let r = tau(
            d.path(),
            &["observability", "--poses", "P.csv", "--error-model", "full"],
        );
        assert_eq!(r.code, 0, "{r:?}");
        assert_eq!(planned, figures(&r.stdout), "seed {seed}");
    }
}

#[test]
fn near_is_refused_for_a_file_with_near_columns() {
    let d = temp_dir();
    write(
        d.path(),
        "q.csv",
        "q1,q2,q3,near_x,near_y,near_z\n0.1852,0.5270,0.5062,1.4,0.3,1.1\n",
    );
    let r = tau(
        d.path(),
        &[
            "fk",
            "--input",
            "q.csv",
            "--near",
            "1.4,0.3,1.1",
            "--model",
            "thesis",
            "--output",
            "out.csv",
        ],
    );
    refused(&r, &["--near has no effect on q.csv", "near_x"]);
    assert!(!d.path().join("out.csv").exists());
    // Without the columns, --near is every row's guess.
    write(d.path(), "q.csv", "q1,q2,q3\n0.1852,0.5270,0.5062\n");
    let r = tau(
        d.path(),
        &[
            "fk",
            "--input",
            "q.csv",
            "--near",
            "1.4,0.3,1.1",
            "--model",
            "thesis",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
}
