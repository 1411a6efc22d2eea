//! Calibrate the six link lengths from a measurement file and print the parameter table.
//!
//! Run: `cargo run -p tau-error --example calibrate_csv [measurements.csv]` (default: the
//! bundled `examples/data/measurements.csv`, 60 simulated poses of a machine with geometry
//! errors, 10 um tracker and 1 um encoder noise).

use std::path::PathBuf;
use tau_data::read_measurements;
use tau_error::{ErrorModel, ErrorModelKind, IdentifyOptions, identify};
use tau_kin::Machine;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/examples/data/measurements.csv"
            ))
        });
    let measurements = read_measurements(&path)?;
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal)?;
    let c = identify(&model, &measurements, &IdentifyOptions::default())?;
    println!(
        "{} measurements, residual RMS {:.1} um -> {:.1} um, rank {}",
        c.measurements,
        c.rms_before * 1e6,
        c.rms_after * 1e6,
        c.rank
    );
    println!(
        "{:<14} {:>12} {:>12} {:>10} {:>8}",
        "name", "nominal_m", "estimate_m", "change_um", "std_um"
    );
    for p in &c.parameters {
        println!(
            "{:<14} {:>12.6} {:>12.6} {:>10.1} {:>8.1}",
            p.name,
            p.nominal,
            p.estimate,
            (p.estimate - p.nominal) * 1e6,
            p.std.unwrap_or(f64::NAN) * 1e6
        );
    }
    Ok(())
}
