//! End-to-end: `tau calibrate --prior documented|estimated|off` (default estimated): the
//! prior used and its class scales in result.json and the summary, the documented scales as
//! documented, none without a prior, and the refusals.

use tau_tests::{random_measurements, tau, temp_dir};

fn calibrate(d: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["calibrate", "--measurements", "m.csv", "--output", "r.json"];
    args.extend_from_slice(extra);
    let r = tau(d, &args);
    assert_eq!(r.code, 0, "{r:?}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("r.json")).unwrap()).unwrap();
    if v["prior_kind"] != "off" {
        assert!(
            r.stdout
                .contains(&format!("prior {}: ", v["prior_kind"].as_str().unwrap()))
        );
    } else {
        assert!(
            r.stdout.contains("prior off (least squares"),
            "{}",
            r.stdout
        );
    }
    v
}

/// The documented tolerance of a class (docs/calibration.md, section 5a), written apart from
/// the library's table.
fn documented(class: &str) -> f64 {
    match class {
        "length" => 2e-3,
        "base joint" | "platform joint" | "track origin" | "track direction" | "encoder offset" => {
            1e-3
        }
        other => panic!("unexpected class {other}"),
    }
}

#[test]
fn the_prior_and_its_scales_are_recorded_and_the_flag_is_honoured() {
    let d = temp_dir();
    random_measurements(d.path(), ("60", "5", "poses.csv"), ("6", &[]), "m.csv");
    let default = calibrate(d.path(), &["--error-model", "full"]);
    assert_eq!(default["prior_kind"], "estimated");
    assert_eq!(default["prior"], true);
    let scales = default["prior_scales"].as_array().unwrap();
    assert!(scales.len() >= 5, "{scales:?}");
    let mut shrunk = 0;
    for s in scales {
        let class = s["class"].as_str().unwrap();
        let (doc, used) = (
            s["documented"].as_f64().unwrap(),
            s["used"].as_f64().unwrap(),
        );
        assert_eq!(doc, documented(class), "{s}");
        assert!(
            used <= doc * (1.0 + 1e-12) && used >= doc * 1e-3 * (1.0 - 1e-12),
            "{s}"
        );
        assert_eq!(
            s["unit"],
            if class == "track direction" {
                "rad"
            } else {
                "m"
            }
        );
        shrunk += usize::from(used < 0.9 * doc);
    }
    // The simulation's machine has exact tracks: the data shrink at least their directions.
    assert!(shrunk >= 1, "{scales:?}");
    let given = calibrate(
        d.path(),
        &["--error-model", "full", "--prior", "documented"],
    );
    assert_eq!(given["prior_kind"], "documented");
    for s in given["prior_scales"].as_array().unwrap() {
        assert_eq!(s["used"], s["documented"], "{s}");
    }
    let est = |v: &serde_json::Value| -> Vec<f64> {
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["estimate"].as_f64().unwrap())
            .collect()
    };
    assert_ne!(est(&default), est(&given));
    let off = calibrate(d.path(), &["--error-model", "full", "--prior", "off"]);
    assert_eq!(off["prior_kind"], "off");
    assert_eq!(off["prior"], false);
    assert!(off.get("prior_scales").is_none(), "{off}");
    // Without a prior the base set is chosen by rank and `max_std`: fewer parameters.
    assert!(off["rank"].as_u64().unwrap() < given["rank"].as_u64().unwrap());
}

#[test]
fn a_prior_with_complex_and_an_unknown_prior_are_refused() {
    let d = temp_dir();
    random_measurements(d.path(), ("20", "5", "poses.csv"), ("6", &[]), "m.csv");
    for prior in ["documented", "estimated"] {
        let r = tau(
            d.path(),
            &[
                "calibrate",
                "--measurements",
                "m.csv",
                "--solver",
                "complex",
                "--prior",
                prior,
            ],
        );
        assert_eq!(r.code, 2, "{r:?}");
        assert!(
            r.stderr.contains(&format!(
                "error: --prior {prior} is not available with --solver complex"
            )),
            "{}",
            r.stderr
        );
    }
    let r = tau(
        d.path(),
        &["calibrate", "--measurements", "m.csv", "--prior", "flat"],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("expected documented, estimated or off"),
        "{}",
        r.stderr
    );
    assert!(!d.path().join("r.json").exists());
}
