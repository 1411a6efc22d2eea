//! The facts of a calibration that the verdict and the advice are drawn from, as plain data
//! (so that each rule is tested on facts made up for it).

use serde::{Deserialize, Serialize};
use tau_pipeline::{ResultFile, WorkspaceMap};

/// A validation pose flagged as a gross error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlaggedPose {
    /// How messages name it: `v.csv:4: measurement 3 (id P7)`.
    pub label: String,
    /// Its error, micrometres.
    pub error_um: f64,
    /// The threshold it exceeds, micrometres.
    pub threshold_um: f64,
}

/// An outlier of the identification, as a result file lists it (`outliers`, when the
/// identification tests for them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentificationOutlier {
    /// The measurement (its id or number).
    pub id: String,
    /// Its residual, micrometres, if given.
    pub residual_um: Option<f64>,
    /// The test value, if given.
    pub test: Option<f64>,
    /// What was done with it (`removed`, `down-weighted`, `kept`).
    pub action: String,
}

/// The predicted error of one slice of the workspace map where it exceeds a target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThinRegion {
    /// The slice's height, metres.
    pub z_m: f64,
    /// The box of the points above the target: x from, to; y from, to (metres).
    pub x_m: [f64; 2],
    /// y from, to (metres).
    pub y_m: [f64; 2],
    /// The largest predicted error there, micrometres.
    pub max_um: f64,
    /// Where it is largest: x, y (metres).
    pub worst_m: [f64; 2],
    /// The share of the slice's reached points above the target (0 to 1).
    pub share: f64,
    /// What `tau plan --target-um` gives for this region (`plan_region`), when computed.
    #[serde(default)]
    pub plan: Option<RegionPlan>,
}

/// A calibration planned to the target over a thin region (`tau plan --target-um`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionPlan {
    /// The planner's box, metres: lower and upper corner.
    pub min_m: [f64; 3],
    /// Upper corner, metres.
    pub max_m: [f64; 3],
    /// Poses the planner chooses to reach the target; `None` when all the candidates cannot.
    pub poses: Option<usize>,
    /// What the planned poses reach (or all the candidates, when they cannot), micrometres.
    pub reached_um: f64,
    /// The command that plans them.
    pub command: String,
}

/// Candidates `tau plan` draws by default.
pub const PLAN_CANDIDATES: usize = 400;
/// The seed `tau plan` uses by default.
pub const PLAN_SEED: u64 = 1;

/// The planner on region `r` of `map` (the slice's box in x and y, half the slice spacing
/// above and below it, a cell wider where the box is a line) for error model `kind` on
/// `machine` (the built-in nominal one, which the command's `tau plan` uses) with `noise`,
/// to `target_um`: exactly what the command it returns computes.
pub fn plan_region(
    r: &ThinRegion,
    map: &WorkspaceMap,
    kind: tau_error::ErrorModelKind,
    machine: &tau_kin::Machine,
    noise: &tau_error::Noise,
    target_um: f64,
) -> Option<RegionPlan> {
    let step = |v: &[f64]| {
        if v.len() > 1 {
            (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64
        } else {
            0.1
        }
    };
    let (dx, dy, dz) = (step(&map.x_m), step(&map.y_m), step(&map.z_m));
    let widen = |lo: f64, hi: f64, d: f64| {
        if hi > lo {
            (lo, hi)
        } else {
            (lo - d / 2.0, hi + d / 2.0)
        }
    };
    let (x0, x1) = widen(r.x_m[0], r.x_m[1], dx);
    let (y0, y1) = widen(r.y_m[0], r.y_m[1], dy);
    let (zlo, zhi) = (
        map.z_m.first().copied().unwrap_or(r.z_m),
        map.z_m.last().copied().unwrap_or(r.z_m),
    );
    let (z0, z1) = widen((r.z_m - dz / 2.0).max(zlo), (r.z_m + dz / 2.0).min(zhi), dz);
    let round = |v: f64| (v * 1000.0).round() / 1000.0;
    let min_m = [round(x0), round(y0), round(z0)];
    let max_m = [round(x1), round(y1), round(z1)];
    let region = tau_error::Region::new(min_m, max_m).ok()?;
    let model = tau_error::ErrorModel::new(kind, machine).ok()?;
    let config = tau_kin::Config::new(map.config).ok()?;
    let (ts, es) = match noise.tracker {
        tau_error::TrackerNoise::Isotropic { sigma } => (sigma * 1e6, noise.encoder.sigma * 1e6),
        _ => (
            tau_plan::DEFAULT_TRACKER_SIGMA_UM,
            tau_plan::DEFAULT_ENCODER_SIGMA_UM,
        ),
    };
    let plan_noise = tau_error::Noise::isotropic(ts * 1e-6, es * 1e-6);
    let target = (target_um * 100.0).round() / 100.0;
    let result = tau_plan::plan_region_to_target(
        &model,
        &region,
        PLAN_CANDIDATES,
        config,
        tau_error::DEFAULT_MAX_CONDITION,
        PLAN_SEED,
        tau_error::ResidualKind::Joint,
        &plan_noise,
        target,
    );
    let (poses, reached_um) = match result {
        Ok(p) => (Some(p.poses.len()), p.predicted_rms_um),
        Err(tau_plan::PlanError::TargetUnreachable { reached_um, .. }) => (None, reached_um),
        Err(_) => return None,
    };
    let c = map.config;
    let command = format!(
        "tau plan --error-model {} --min {},{},{} --max {},{},{} --config {},{},{} \
         --target-um {target} --tracker-sigma-um {ts} --encoder-sigma-um {es} --output \
         poses-z{:.0}.csv",
        kind.as_str(),
        min_m[0],
        min_m[1],
        min_m[2],
        max_m[0],
        max_m[1],
        max_m[2],
        c[0],
        c[1],
        c[2],
        r.z_m * 1000.0
    );
    Some(RegionPlan {
        min_m,
        max_m,
        poses,
        reached_um,
        command,
    })
}

/// The tolerance when none is given, micrometres RMS of the TCP position error
/// ([`super::fitness()`]).
pub const DEFAULT_TOLERANCE_UM: f64 = 50.0;

/// The validation figures the verdict holds against the tolerance: those of the poses that are
/// not gross shots (all poses when none is), micrometres.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CleanFigures {
    /// Poses.
    pub poses: usize,
    /// RMS of the 3-D error.
    pub rms_um: f64,
    /// Largest 3-D error.
    pub max_um: f64,
    /// RMS per axis x, y, z.
    pub per_axis_rms_um: [f64; 3],
}

/// The facts of a calibration the verdict and the advice use.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// The error model's name.
    pub error_model: String,
    /// Calibration measurements.
    pub calibration_poses: usize,
    /// Validation poses (0: no validation set).
    pub validation_poses: usize,
    /// Validation RMS with the nominal geometry, micrometres.
    pub before_rms_um: Option<f64>,
    /// Validation max with the nominal geometry, micrometres.
    pub before_max_um: Option<f64>,
    /// Validation RMS with the calibrated geometry, micrometres.
    pub after_rms_um: Option<f64>,
    /// Validation max with the calibrated geometry, micrometres.
    pub after_max_um: Option<f64>,
    /// The predicted validation RMS, micrometres.
    pub predicted_rms_um: Option<f64>,
    /// The noise floor of the validation shots, micrometres.
    pub noise_floor_um: Option<f64>,
    /// Whether the floor was estimated from the residuals (not given).
    pub noise_floor_estimated: bool,
    /// Validation poses flagged as gross errors.
    pub validation_outliers: Vec<FlaggedPose>,
    /// The identification's outliers.
    pub identification_outliers: Vec<IdentificationOutlier>,
    /// The validation figures without the gross shots (`None`: no validation set).
    pub clean: Option<CleanFigures>,
    /// The tolerance the verdict holds the accuracy against, micrometres RMS.
    pub tolerance_um: f64,
    /// Whether that is the default tolerance.
    pub tolerance_is_default: bool,
    /// Where the noise floor's noise comes from, in words (`given`, `estimated by the
    /// identification`, ...).
    pub noise_source: String,
    /// Whether the noise the calibration was weighted with was stated by the user (so that
    /// its variance factor tests the model).
    pub noise_stated: bool,
    /// The calibration's variance factor `|W r|^2 / (3M - rank)`.
    pub variance_factor: f64,
    /// The calibration's spare residuals `3M - rank`.
    pub spare_residuals: usize,
    /// Whether the identification's outlier test was off.
    pub outlier_test_off: bool,
    /// Calibration residuals above validate's gross-error threshold (of their own
    /// magnitudes); counted whatever the outlier action, read when the test was off.
    pub gross_calibration_residuals: usize,
    /// The condition number of the identified base set: `s_1 / s_rank` of the column-scaled
    /// Jacobian's singular values (0 when not known).
    pub base_condition: f64,
    /// The estimation part of the predicted validation RMS, micrometres.
    pub predicted_estimation_um: Option<f64>,
    /// Whether the floor's noise is the identification's estimate (not given).
    pub noise_floor_from_estimate: bool,
    /// The smallest number of poses the model needs (its base set over 3, rounded up); 0
    /// when not known.
    pub poses_needed: usize,
    /// Condition number of the identification Jacobian.
    pub condition_number: f64,
    /// Calibration measurements outside the track ranges: their messages.
    pub out_of_range: Vec<String>,
    /// The slices of the workspace map where the predicted error exceeds the region target
    /// (see [`thin_regions`]), with that target.
    pub thin_regions: Vec<ThinRegion>,
    /// The target of `thin_regions`, micrometres.
    pub region_target_um: Option<f64>,
}

/// A number as a result document writes it: a JSON number, or `"inf"`, `"-inf"`, `"nan"`
/// (`tau_data::json_number`).
fn number(v: &serde_json::Value) -> Option<f64> {
    match v {
        serde_json::Value::String(s) => match s.as_str() {
            "inf" => Some(f64::INFINITY),
            "-inf" => Some(f64::NEG_INFINITY),
            "nan" => Some(f64::NAN),
            _ => None,
        },
        other => other.as_f64(),
    }
}

/// The identification outliers of a result document, read leniently from its `outliers`
/// list (objects with `id`, `residual_um` or `residual`, `test`, `action`); none when it has
/// no such list.
pub fn identification_outliers(document: &serde_json::Value) -> Vec<IdentificationOutlier> {
    let Some(list) = document.get("outliers").and_then(|v| v.as_array()) else {
        return Vec::new();
    };
    let text = |v: Option<&serde_json::Value>| match v {
        Some(serde_json::Value::String(s)) => Some(s.clone()),
        Some(serde_json::Value::Null) | None => None,
        Some(other) => Some(other.to_string()),
    };
    list.iter()
        .map(|o| IdentificationOutlier {
            id: text(o.get("id"))
                .or_else(|| text(o.get("measurement")))
                .unwrap_or_else(|| "?".to_string()),
            residual_um: o
                .get("residual_um")
                .and_then(|v| v.as_f64())
                .or_else(|| o.get("residual").and_then(|v| v.as_f64()).map(|r| r * 1e6)),
            test: o
                .get("test")
                .or_else(|| o.get("test_value"))
                .and_then(number),
            action: text(o.get("action")).unwrap_or_else(|| "flagged".to_string()),
        })
        .collect()
}

impl Evidence {
    /// The validated RMS the verdicts use: without the gross shots when known, else of all
    /// poses.
    pub fn validated_rms_um(&self) -> Option<f64> {
        self.clean.as_ref().map(|c| c.rms_um).or(self.after_rms_um)
    }

    /// The evidence of a result file, with the identification outliers found in its
    /// document ([`identification_outliers`]);
    /// `tolerance_um`: the user's tolerance, `None` for the default.
    pub fn from_result(
        r: &ResultFile,
        outliers: Vec<IdentificationOutlier>,
        tolerance_um: Option<f64>,
    ) -> Evidence {
        let c = &r.calibration;
        let acc = r.accuracy.as_ref();
        let after = r.validation_after.as_ref();
        let floor = acc.and_then(|a| a.noise_floor_um);
        let target = floor.map(|f| f * REGION_TARGET_OF_FLOOR);
        // The planner plans on the nominal machine (`tau plan` without --geometry), so that
        // the command shown computes the count shown; a thesis machine needs its geometry
        // file, which the result does not name: no plan there.
        let machine = acc
            .filter(|a| !a.calibrated_geometry.is_null())
            .and_then(|a| {
                tau_plan::parse_geometry(
                    &a.calibrated_geometry.to_string(),
                    tau_kin::AngleReading::Radians,
                )
                .ok()
            })
            .filter(|g| matches!(g.machine, tau_kin::Machine::Links(_)))
            .map(|_| tau_kin::Machine::links_nominal());
        let noise = acc
            .and_then(|a| a.noise)
            .unwrap_or_else(|| tau_error::Noise::isotropic(10e-6, 1e-6));
        let thin_regions = match (acc.and_then(|a| a.workspace.as_ref()), target) {
            (Some(map), Some(t)) => thin_regions(map, t)
                .into_iter()
                .map(|mut r| {
                    r.plan = machine
                        .as_ref()
                        .and_then(|m| plan_region(&r, map, c.error_model, m, &noise, t));
                    r
                })
                .collect(),
            _ => Vec::new(),
        };
        Evidence {
            error_model: c.error_model.as_str().to_string(),
            calibration_poses: c.measurements,
            validation_poses: after.map_or(0, |v| v.poses),
            before_rms_um: r.validation_before.as_ref().map(|v| v.rms_um),
            before_max_um: r.validation_before.as_ref().map(|v| v.max_um),
            after_rms_um: after.map(|v| v.rms_um),
            after_max_um: after.map(|v| v.max_um),
            predicted_rms_um: acc
                .and_then(|a| a.predicted_validation.as_ref())
                .and_then(|p| p.predicted_rms_um),
            noise_floor_um: floor,
            noise_floor_estimated: acc
                .is_some_and(|a| a.noise_source == tau_pipeline::NoiseSource::Residuals),
            validation_outliers: after
                .map(|v| {
                    v.outliers
                        .iter()
                        .map(|o| FlaggedPose {
                            label: o.label.clone(),
                            error_um: o.error_um,
                            threshold_um: o.threshold_um,
                        })
                        .collect()
                })
                .unwrap_or_default(),
            identification_outliers: outliers,
            clean: after.map(|v| match &v.without_outliers {
                Some(w) => CleanFigures {
                    poses: w.poses,
                    rms_um: w.rms_um,
                    max_um: w.max_um,
                    per_axis_rms_um: w.per_axis_rms_um,
                },
                None => CleanFigures {
                    poses: v.poses,
                    rms_um: v.rms_um,
                    max_um: v.max_um,
                    per_axis_rms_um: v.per_axis_rms_um,
                },
            }),
            tolerance_um: tolerance_um.unwrap_or(DEFAULT_TOLERANCE_UM),
            tolerance_is_default: tolerance_um.is_none(),
            noise_source: noise_source_words(r),
            noise_stated: c
                .noise_estimate
                .as_ref()
                .is_some_and(|n| n.source == tau_error::NoiseSource::Given),
            variance_factor: c.sigma2,
            spare_residuals: c.degrees_of_freedom,
            outlier_test_off: c.outlier_action == tau_error::OutlierAction::Off,
            gross_calibration_residuals: gross_residuals(&c.residuals_after),
            poses_needed: c.rank.div_ceil(3),
            base_condition: match (c.singular_values.first(), c.rank) {
                (Some(&top), k) if k > 0 && k <= c.singular_values.len() => {
                    let low = c.singular_values[k - 1];
                    if low > 0.0 { top / low } else { f64::INFINITY }
                }
                _ => 0.0,
            },
            predicted_estimation_um: acc
                .and_then(|a| a.predicted_validation.as_ref())
                .map(|p| p.predicted_estimation_rms_um),
            noise_floor_from_estimate: noise_source_words(r).starts_with("estimated by"),
            condition_number: c.condition_number,
            out_of_range: r
                .measurements_out_of_range
                .iter()
                .map(|f| f.message.clone())
                .collect(),
            thin_regions,
            region_target_um: target,
        }
    }
}

/// Where the noise floor's noise comes from, in words: the noise given to the run (or the
/// demo's simulated noise), the identification's estimate, or the residuals' variance.
pub fn noise_source_words(r: &ResultFile) -> String {
    let Some(acc) = r.accuracy.as_ref() else {
        return String::new();
    };
    let c = &r.calibration;
    match acc.noise_source {
        tau_pipeline::NoiseSource::Residuals => {
            "estimated from the residuals; no noise was given".to_string()
        }
        tau_pipeline::NoiseSource::Given => {
            let estimated = c
                .noise_estimate
                .as_ref()
                .is_some_and(|n| n.source == tau_error::NoiseSource::Estimated);
            if estimated && acc.noise == c.noise {
                "estimated by the identification; no noise was given".to_string()
            } else {
                "from the noise given".to_string()
            }
        }
    }
}

/// Residual magnitudes (metres, 3-D) above validate's gross-error threshold
/// ([`tau_plan::outlier_threshold_um`]) of their own magnitudes.
fn gross_residuals(residuals: &[[f64; 3]]) -> usize {
    if residuals.is_empty() {
        return 0;
    }
    let d: Vec<f64> = residuals
        .iter()
        .map(|r| (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt() * 1e6)
        .collect();
    let t = tau_plan::outlier_threshold_um(&d);
    d.iter().filter(|&&v| v > t).count()
}

/// Names of a fixed parameter's reason shown at most.
const PLAIN_NAMES: usize = 3;

/// A fixed parameter's reason ([`tau_error::FixedParameter`]) in
/// plain words: "cannot be told apart from: a, b, c and 5 more" with at most three names; a
/// reason of another form is returned as it is.
pub fn fixed_in_plain_words(reason: &str) -> String {
    let Some(start) = reason.find("combination of ") else {
        return reason.to_string();
    };
    let list = &reason[start + "combination of ".len()..];
    let list = list.split(" (distance").next().unwrap_or(list);
    let (shown, more) = match list.rfind(" and ") {
        Some(k) => {
            let n = list[k + 5..]
                .split(' ')
                .next()
                .and_then(|n| n.parse::<usize>().ok())
                .unwrap_or(0);
            (&list[..k], n)
        }
        None => (list, 0),
    };
    let names: Vec<&str> = shown
        .split(", ")
        .map(|item| item.split(" (").next().unwrap_or(item).trim())
        .filter(|n| !n.is_empty())
        .collect();
    let total = names.len() + more;
    let mut s = String::from("cannot be told apart from ");
    s += &names
        .iter()
        .take(PLAIN_NAMES)
        .copied()
        .collect::<Vec<_>>()
        .join(", ");
    if total > PLAIN_NAMES.min(names.len()) {
        s += &format!(" and {} more", total - PLAIN_NAMES.min(names.len()));
    }
    if reason.contains("standard deviation") {
        s = format!("too poorly determined: {s}");
    }
    s
}

/// The target of the predicted workspace error, as a fraction of the noise floor.
pub const REGION_TARGET_OF_FLOOR: f64 = 1.0;

/// The slices of `map` where the predicted error exceeds `target_um`: per slice the box of
/// the points above it and their largest value.
pub fn thin_regions(map: &WorkspaceMap, target_um: f64) -> Vec<ThinRegion> {
    let mut out = Vec::new();
    for (s, slice) in map.std_um.iter().enumerate() {
        let mut x = [f64::INFINITY, f64::NEG_INFINITY];
        let mut y = [f64::INFINITY, f64::NEG_INFINITY];
        let mut max_um = 0.0f64;
        let mut worst_m = [0.0; 2];
        let (mut above, mut reached) = (0usize, 0usize);
        for (r, row) in slice.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                reached += usize::from(v.is_some());
                if let Some(v) = v.filter(|v| *v > target_um) {
                    above += 1;
                    x = [x[0].min(map.x_m[c]), x[1].max(map.x_m[c])];
                    y = [y[0].min(map.y_m[r]), y[1].max(map.y_m[r])];
                    if v > max_um {
                        max_um = v;
                        worst_m = [map.x_m[c], map.y_m[r]];
                    }
                }
            }
        }
        if above > 0 {
            out.push(ThinRegion {
                z_m: map.z_m[s],
                x_m: x,
                y_m: y,
                max_um,
                worst_m,
                share: above as f64 / reached as f64,
                plan: None,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_in_plain_words_name_at_most_three() {
        let r = "linear combination of link1.base.y (+0.7276), link3.base.x (+0.4), \
                 link2.platform.x (+0.4), link4.base.x (+0.39), link6.base.y (-0.4503), \
                 track3.origin.x (-0.13) and 2 more (distance 1.4e-16 from their span)";
        // 6 shown + 2 more = 8 names; 3 named, 5 more.
        assert_eq!(
            fixed_in_plain_words(r),
            "cannot be told apart from link1.base.y, link3.base.x, link2.platform.x and 5 more"
        );
        assert_eq!(
            fixed_in_plain_words(
                "linear combination of link1.platform.z (-1) (distance 1.4e-16 from their span)"
            ),
            "cannot be told apart from link1.platform.z"
        );
        let p = "predicted standard deviation 2.0e-2 exceeds 1e-3 (nearly a linear combination \
                 of link2.platform.x (+0.8003), track2.origin.x (+0.4712) and 16 more; distance \
                 8.6e-5 from their span)";
        assert_eq!(
            fixed_in_plain_words(p),
            "too poorly determined: cannot be told apart from link2.platform.x, track2.origin.x \
             and 16 more"
        );
        assert_eq!(fixed_in_plain_words("no effect"), "no effect");
    }

    #[test]
    fn outliers_are_read_leniently_and_absent_lists_give_none() {
        let doc = serde_json::json!({"outliers": [
            {"id": "P3", "residual": 4.0e-4, "test": 9.5, "action": "removed"},
            {"measurement": 7, "residual_um": 250.0},
            {"id": "P9", "test": "inf", "action": "removed"}
        ]});
        let o = identification_outliers(&doc);
        assert_eq!(o.len(), 3);
        assert_eq!(o[2].test, Some(f64::INFINITY));
        assert_eq!(o[0].id, "P3");
        assert!((o[0].residual_um.unwrap() - 400.0).abs() < 1e-9);
        assert_eq!(o[0].test, Some(9.5));
        assert_eq!(o[0].action, "removed");
        assert_eq!(o[1].id, "7");
        assert_eq!(o[1].residual_um, Some(250.0));
        assert_eq!(o[1].action, "flagged");
        assert!(identification_outliers(&serde_json::json!({"rank": 3})).is_empty());
    }
}
