//! Two calibrations of one machine side by side (before and after a reconfiguration, two
//! sessions): the change of each parameter both estimate, with its significance, and the
//! accuracy of each calibrated machine on the other's validation set.
//!
//! ```text
//! change = b - a,   std = sqrt(std_a^2 + std_b^2),   significance = |change| / std
//! ```
//!
//! A change is significant above [`SIGNIFICANT_SIGMAS`] (3) standard deviations: the two
//! estimates are independent (two measurement sets), so under "nothing changed" the
//! significance is the absolute value of a standard normal, above 3 once in 370 parameters.
//! The cross-validation uses the calibrated geometry and the validation measurements each
//! result file carries ([`super::Accuracy`]); a file without them (written by an older tau,
//! or calibrated without a validation set) is said to lack them, and the rest is compared.

use serde::{Deserialize, Serialize};
use tau_kin::AngleReading;
use tau_pipeline::{Accuracy, ResultFile};
use tau_plan::parse_geometry;
use tau_plan::validate;

/// Changes above this many standard deviations are significant.
pub const SIGNIFICANT_SIGMAS: f64 = 3.0;

/// One parameter both calibrations estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterChange {
    /// Name.
    pub name: String,
    /// Unit: `m` or `rad`.
    pub unit: String,
    /// Estimate of the first calibration.
    pub a: f64,
    /// Estimate of the second.
    pub b: f64,
    /// `b - a`.
    pub change: f64,
    /// `sqrt(std_a^2 + std_b^2)`.
    pub std: f64,
    /// `|change| / std`.
    pub significance: f64,
}

/// One calibrated machine on the other's validation set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossValidation {
    /// `a on b's validation set`.
    pub label: String,
    /// The RMS and max TCP error, micrometres, and the poses; `None` with `note` when it
    /// could not be computed.
    pub figures: Option<(f64, f64, usize)>,
    /// The RMS of the set's own calibration on it, micrometres.
    pub own_rms_um: Option<f64>,
    /// Why there are no figures.
    pub note: Option<String>,
}

/// Two calibrations compared (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The error models of a and b.
    pub error_models: [String; 2],
    /// The parameters both estimate, in a's order.
    pub parameters: Vec<ParameterChange>,
    /// Names of the parameters whose change is significant, most significant first.
    pub significant: Vec<String>,
    /// Parameters only one of them estimates: (name, `a` or `b`).
    pub estimated_in_one: Vec<(String, String)>,
    /// a on b's validation set, b on a's.
    pub cross: Vec<CrossValidation>,
}

fn cross(
    label: &str,
    machine_of: &ResultFile,
    set_of: &ResultFile,
    names: [&str; 2],
) -> CrossValidation {
    let own_rms_um = set_of.validation_after.as_ref().map(|v| v.rms_um);
    let fail = |note: String| CrossValidation {
        label: label.to_string(),
        figures: None,
        own_rms_um,
        note: Some(note),
    };
    let geometry = match machine_of.accuracy.as_ref() {
        Some(Accuracy {
            calibrated_geometry,
            ..
        }) if !calibrated_geometry.is_null() => calibrated_geometry.to_string(),
        _ => return fail(format!("{} carries no calibrated geometry", names[0])),
    };
    let set = match set_of.accuracy.as_ref() {
        Some(a) if !a.validation_measurements.is_empty() => &a.validation_measurements,
        _ => return fail(format!("{} carries no validation measurements", names[1])),
    };
    let machine = match parse_geometry(&geometry, AngleReading::Radians) {
        Ok(g) => g.machine,
        Err(e) => return fail(format!("{}'s calibrated geometry: {e}", names[0])),
    };
    let ms: Result<Vec<_>, _> = set.iter().map(|m| m.to_measurement()).collect();
    let ms = match ms {
        Ok(ms) => ms,
        Err(e) => return fail(format!("{}'s validation measurements: {e}", names[1])),
    };
    match validate(&machine, &ms) {
        Ok(v) => CrossValidation {
            label: label.to_string(),
            figures: Some((v.rms_um, v.max_um, v.poses)),
            own_rms_um,
            note: None,
        },
        Err(e) => fail(e.to_string()),
    }
}

/// Compares `a` and `b`, named `names` in the texts (see the module docs).
pub fn compare(a: &ResultFile, b: &ResultFile, names: [&str; 2]) -> Comparison {
    let estimated = |r: &ResultFile| -> Vec<(String, String, f64, f64)> {
        r.calibration
            .parameters
            .iter()
            .filter(|p| !p.fixed)
            .filter_map(|p| Some((p.name.clone(), p.unit.clone(), p.estimate, p.std?)))
            .collect()
    };
    let (ea, eb) = (estimated(a), estimated(b));
    let mut parameters = Vec::new();
    let mut estimated_in_one = Vec::new();
    for (name, unit, va, sa) in &ea {
        match eb.iter().find(|p| &p.0 == name) {
            Some((_, _, vb, sb)) => {
                let change = vb - va;
                let std = sa.hypot(*sb);
                parameters.push(ParameterChange {
                    name: name.clone(),
                    unit: unit.clone(),
                    a: *va,
                    b: *vb,
                    change,
                    std,
                    significance: if std > 0.0 {
                        change.abs() / std
                    } else {
                        f64::INFINITY
                    },
                });
            }
            None => estimated_in_one.push((name.clone(), names[0].to_string())),
        }
    }
    for (name, ..) in &eb {
        if !ea.iter().any(|p| &p.0 == name) {
            estimated_in_one.push((name.clone(), names[1].to_string()));
        }
    }
    let mut sig: Vec<&ParameterChange> = parameters
        .iter()
        .filter(|p| p.significance > SIGNIFICANT_SIGMAS)
        .collect();
    sig.sort_by(|x, y| y.significance.total_cmp(&x.significance));
    Comparison {
        error_models: [
            a.calibration.error_model.as_str().to_string(),
            b.calibration.error_model.as_str().to_string(),
        ],
        significant: sig.iter().map(|p| p.name.clone()).collect(),
        parameters,
        estimated_in_one,
        cross: vec![
            cross(
                &format!("{} on {}'s validation set", names[0], names[1]),
                a,
                b,
                names,
            ),
            cross(
                &format!("{} on {}'s validation set", names[1], names[0]),
                b,
                a,
                [names[1], names[0]],
            ),
        ],
    }
}
