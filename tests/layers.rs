//! The crates' layers point one way: cli -> report, error -> (kin, opt). `tau-opt` knows
//! nothing about robots and `tau-kin` nothing about optimisers; checked on the manifests.

use std::path::Path;

/// The names of the `tau-*` packages a manifest depends on, in any dependency section.
fn tau_dependencies(crate_dir: &str) -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(crate_dir)
        .join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line.contains("dependencies");
            continue;
        }
        if in_deps && line.starts_with("tau-") {
            let name = line.split(['.', '=', ' ']).next().unwrap().to_string();
            deps.push(name);
        }
    }
    deps.sort();
    deps
}

#[test]
fn dependencies_point_down_the_layers() {
    assert_eq!(tau_dependencies("crates/tau-kin"), Vec::<String>::new());
    assert_eq!(tau_dependencies("crates/tau-opt"), Vec::<String>::new());
    assert_eq!(tau_dependencies("crates/tau-report"), Vec::<String>::new());
    // The compensation crate takes the kinematics as the caller's closure.
    assert_eq!(
        tau_dependencies("crates/tau-compensate"),
        Vec::<String>::new()
    );
    assert_eq!(tau_dependencies("crates/tau-error"), ["tau-kin", "tau-opt"]);
    let cli = tau_dependencies("crates/tau-cli");
    for d in ["tau-error", "tau-kin", "tau-opt", "tau-report"] {
        assert!(cli.contains(&d.to_string()), "{cli:?}");
    }
}
