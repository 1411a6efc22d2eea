//! The accuracy section of a result file: what a report needs beyond the identification to
//! answer "how accurate is the machine now, and where": the noise floor, the predicted
//! validation RMS, the predicted TCP error over the workspace, the poses measured, and the
//! calibrated geometry with the validation measurements (so that two result files can be
//! validated on each other's set, [`super::compare()`]).
//!
//! # Noise floor
//!
//! The RMS 3-D error a perfect model would still show on the validation shots, from their
//! tracker and encoder noise ([`tau_plan`]'s noise part, `sqrt(mean_i (3 sigma_t^2 +
//! var_q |G_i|_F^2))`). The noise is the one given (the calibration's weighting noise, or the
//! demo's simulated noise); when none is known it is estimated from the calibration's
//! residuals: `sigma_t = sqrt(s^2)` per axis with the unit-weight variance factor `s^2`
//! ([`NoiseSource::Residuals`]), which a model that misfits inflates.
//!
//! # Workspace map
//!
//! The predicted TCP error `sqrt(trace(A C A^T))` ([`tau_plan`]) of the calibrated
//! machine on three slices of a box: `z` at its bottom, middle and top, `x` and `y` on a
//! lattice of [`MAP_COLUMNS`] columns and as many rows as keep the cells about square. The
//! box is the planner's ([`Region::links_default`]) for the 6-link machine, the bounding box
//! of the measured TCPs for the thesis machine. A point the calibrated machine does not reach
//! with a condition number of `dq/dt` at most [`DEFAULT_MAX_CONDITION`] has no value.

use crate::run::CalibrationRun;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::{Measurement, PoseSpec};
use tau_error::Noise;
use tau_error::{DEFAULT_MAX_CONDITION, Region};
use tau_kin::{Config, KinError, Machine, Vec3};
use tau_plan::ParameterCovariance;
use tau_plan::geometry_json;
use tau_plan::{TcpPrediction, ValidationPrediction, pose_sensitivity, predict_validation};

/// Columns (x) of each slice of the workspace map.
pub const MAP_COLUMNS: usize = 21;

/// Where the noise of the noise floor comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseSource {
    /// Given: the calibration's weighting noise, or the noise a simulation used.
    Given,
    /// Estimated from the calibration's residuals (see the module docs).
    Residuals,
}

/// A measurement as the result file stores it (metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredMeasurement {
    /// Measured TCP, metres.
    pub tcp_m: [f64; 3],
    /// Encoder readings, metres.
    pub q_m: [f64; 3],
    /// Configuration bits.
    pub config: [u8; 3],
    /// The `id` column, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
}

impl StoredMeasurement {
    /// The stored form of `m`.
    pub fn from_measurement(m: &Measurement) -> StoredMeasurement {
        StoredMeasurement {
            tcp_m: [m.tcp.x, m.tcp.y, m.tcp.z],
            q_m: [m.q.x, m.q.y, m.q.z],
            config: m.config.bits(),
            id: m.id.clone(),
        }
    }

    /// The measurement again (unit weight, no file origin).
    pub fn to_measurement(&self) -> Result<Measurement, KinError> {
        let mut m = Measurement::new(
            self.tcp_m.into(),
            self.q_m.into(),
            Config::new(self.config)?,
        );
        m.id = self.id.clone();
        Ok(m)
    }
}

/// The predicted TCP error over three slices of the workspace (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceMap {
    /// The configuration the map is computed in.
    pub config: [u8; 3],
    /// The columns' x, metres.
    pub x_m: Vec<f64>,
    /// The rows' y, metres.
    pub y_m: Vec<f64>,
    /// The slices' z, metres (bottom, middle, top).
    pub z_m: Vec<f64>,
    /// `std_um[slice][row][column]`: `sqrt(trace S)`, micrometres; `None` where not reached.
    pub std_um: Vec<Vec<Vec<Option<f64>>>>,
    /// `sqrt(mean std^2)` over the reached points, micrometres.
    pub rms_um: f64,
    /// The largest value, micrometres.
    pub max_um: f64,
    /// Points with a value.
    pub points: usize,
}

/// The accuracy section of a result file (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Accuracy {
    /// The noise the floor and the prediction assume.
    pub noise: Option<Noise>,
    /// Where that noise comes from.
    pub noise_source: NoiseSource,
    /// The noise floor of the validation shots (of the calibration shots when there is no
    /// validation set): RMS 3-D error, micrometres.
    pub noise_floor_um: Option<f64>,
    /// The predicted validation RMS, with its estimation and noise parts.
    pub predicted_validation: Option<ValidationPrediction>,
    /// The predicted TCP error over the workspace.
    pub workspace: Option<WorkspaceMap>,
    /// What could not be computed, and why.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The calibration measurements' TCPs, metres.
    pub calibration_tcp_m: Vec<[f64; 3]>,
    /// The validation measurements (empty without a validation set).
    pub validation_measurements: Vec<StoredMeasurement>,
    /// The calibrated machine's geometry document.
    pub calibrated_geometry: serde_json::Value,
}

/// The noise of the floor: `given`, else the calibration's weighting noise, else estimated
/// from its residuals (see the module docs).
fn floor_noise(run: &CalibrationRun, given: Option<&Noise>) -> (Option<Noise>, NoiseSource) {
    if let Some(n) = given.or(run.calibration.noise.as_ref()) {
        return (Some(*n), NoiseSource::Given);
    }
    let s2 = run.calibration.sigma2;
    let noise = (s2.is_finite() && s2 >= 0.0).then(|| Noise::isotropic(s2.sqrt(), 0.0));
    (noise, NoiseSource::Residuals)
}

/// The box the workspace map covers (see the module docs).
pub fn map_region(kin: &Machine, tcps: &[[f64; 3]]) -> Option<Region> {
    if let Machine::Links(_) = kin {
        return Some(Region::links_default());
    }
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for t in tcps {
        for a in 0..3 {
            min[a] = min[a].min(t[a]);
            max[a] = max[a].max(t[a]);
        }
    }
    Region::new(min, max).ok()
}

/// The values `n` points from `lo` to `hi` (one point: `lo`).
fn spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if n < 2 {
                lo
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// The workspace map of `run`'s calibrated machine over `region` in `config` (see the module
/// docs); `None` when the calibration has no covariance.
pub fn workspace_map(
    run: &CalibrationRun,
    region: &Region,
    config: Config,
) -> Result<Option<WorkspaceMap>, String> {
    let Some(cov) = ParameterCovariance::from_calibration(&run.calibration) else {
        return Ok(None);
    };
    let x = run.calibration.estimate();
    // As the calibration's tracker set-up would see it: with the frame's parameters
    // (ParameterCovariance::block_with_frame; pose_sensitivity maps the point into it).
    let block = cov
        .block_with_frame(&run.model, &x)
        .map_err(|e| e.to_string())?;
    let kin = &run.calibrated;
    let (dx, dy) = (region.max[0] - region.min[0], region.max[1] - region.min[1]);
    let rows = if dx > 0.0 {
        ((MAP_COLUMNS - 1) as f64 * dy / dx).round() as usize + 1
    } else {
        MAP_COLUMNS
    }
    .clamp(2, MAP_COLUMNS);
    let xs = spaced(region.min[0], region.max[0], MAP_COLUMNS);
    let ys = spaced(region.min[1], region.max[1], rows);
    let zs = spaced(region.min[2], region.max[2], 3);
    let points: Vec<Vec3> = zs
        .iter()
        .flat_map(|&z| {
            let xs = &xs;
            ys.iter()
                .flat_map(move |&y| xs.iter().map(move |&x| Vec3::new(x, y, z)))
        })
        .collect();
    let values: Vec<Option<f64>> = points
        .par_iter()
        .map(|t| {
            kin.check_pose(t, config, DEFAULT_MAX_CONDITION).ok()?;
            let s = pose_sensitivity(&run.model, kin, &x, &PoseSpec::new(*t, config)).ok()?;
            Some(TcpPrediction::from_covariance(t, &s.covariance(&block)).std_um)
        })
        .collect();
    let reached: Vec<f64> = values.iter().flatten().copied().collect();
    let n = reached.len();
    let rms_um = if n == 0 {
        0.0
    } else {
        (reached.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt()
    };
    let max_um = reached.iter().copied().fold(0.0, f64::max);
    let per_slice = xs.len() * ys.len();
    let std_um = values
        .chunks(per_slice)
        .map(|slice| slice.chunks(xs.len()).map(|row| row.to_vec()).collect())
        .collect();
    Ok(Some(WorkspaceMap {
        config: config.bits(),
        x_m: xs,
        y_m: ys,
        z_m: zs,
        std_um,
        rms_um,
        max_um,
        points: n,
    }))
}

/// The accuracy section of `run`, calibrated from `measurements` and validated on
/// `validation`, with the noise `given` (see the module docs). What cannot be computed is
/// left out, with a note that says why.
pub fn accuracy(
    run: &CalibrationRun,
    measurements: &[Measurement],
    validation: Option<&[Measurement]>,
    given: Option<&Noise>,
) -> Accuracy {
    let mut notes = Vec::new();
    let (noise, noise_source) = floor_noise(run, given);
    let x = run.calibration.estimate();
    let shots = validation.unwrap_or(measurements);
    let covariance = ParameterCovariance::from_calibration(&run.calibration);
    let predicted_validation = match &covariance {
        None => {
            notes.push("no prediction: the calibration has no covariance".to_string());
            None
        }
        // The shots are in the calibration's own tracker set-up: the frame's parameters
        // enter with the machine's (ParameterCovariance::block_with_frame).
        Some(cov) => cov
            .block_with_frame(&run.model, &x)
            .map_err(|e| e.to_string())
            .and_then(|block| {
                predict_validation(&run.model, &x, &block, shots, noise.as_ref())
                    .map_err(|e| e.to_string())
            })
            .map_err(|e| notes.push(format!("no predicted validation RMS: {e}")))
            .ok(),
    };
    let noise_floor_um = predicted_validation
        .as_ref()
        .and_then(|p| p.predicted_noise_rms_um);
    let calibration_tcp_m: Vec<[f64; 3]> = measurements
        .iter()
        .map(|m| [m.tcp.x, m.tcp.y, m.tcp.z])
        .collect();
    let config = measurements
        .first()
        .map_or(Config::THESIS_DEFAULT, |m| m.config);
    let all_tcps: Vec<[f64; 3]> = calibration_tcp_m
        .iter()
        .copied()
        .chain(shots.iter().map(|m| [m.tcp.x, m.tcp.y, m.tcp.z]))
        .collect();
    let workspace = match map_region(&run.calibrated, &all_tcps) {
        None => {
            notes.push("no workspace map: the measurements span no box".to_string());
            None
        }
        Some(region) => match workspace_map(run, &region, config) {
            Ok(map) => map,
            Err(e) => {
                notes.push(format!("no workspace map: {e}"));
                None
            }
        },
    };
    let geometry = geometry_json(&run.calibrated, None);
    Accuracy {
        noise,
        noise_source,
        noise_floor_um,
        predicted_validation,
        workspace,
        notes,
        calibration_tcp_m,
        validation_measurements: validation
            .unwrap_or_default()
            .iter()
            .map(StoredMeasurement::from_measurement)
            .collect(),
        calibrated_geometry: serde_json::from_str(&geometry).unwrap_or(serde_json::Value::Null),
    }
}
