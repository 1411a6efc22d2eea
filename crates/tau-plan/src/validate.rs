//! Validation on a separate measurement set: the TCP position error of a machine model.
//!
//! For each measurement the model's TCP is the forward kinematics of the measured encoder
//! readings minus the model's encoder offsets, the solution of the measurement's
//! configuration nearest the measured TCP; the error is
//!
//! ```text
//! e_i = FK(q_measured,i - offset) - t_measured,i                 (3-D, micrometres)
//! rms_um = sqrt( sum_i |e_i|^2 / M ),   max_um = max_i |e_i|
//! per_axis_rms_um[a] = sqrt( sum_i e_ia^2 / M ),   per_axis_max_um[a] = max_i |e_ia|
//! ```
//!
//! # Gross errors
//!
//! A pose whose error is implausible for the noise (a mistyped row, a tracker that lost its
//! target) is flagged by a robust test on the error magnitudes `d_i = |e_i|`, which a few
//! gross errors cannot mask:
//!
//! ```text
//! sigma_r   = 1.4826 * median_i | d_i - median(d) |       (MAD, scaled to a normal's sigma)
//! threshold = max( median(d) + K * sigma_r, FLOOR )        K = 5, FLOOR = 100 um
//! outlier   : d_i > threshold
//! ```
//!
//! ([`OUTLIER_K`], [`OUTLIER_FLOOR_UM`]). For pure tracker noise (`d` of three normals of one
//! sigma) the threshold is about 4.7 sigma, passed by chance once in 15 000 poses; the floor
//! keeps a near-perfect fit from flagging rounding. The headline figures are those of **all**
//! poses, as before: nothing is dropped silently. The flagged poses are listed
//! ([`ValidationReport::outliers`]) and the figures without them are given beside
//! ([`ValidationReport::without_outliers`]); both are absent (serialised: left out) when no
//! pose is flagged, so a result file without gross errors is unchanged.

use tau_data::Measurement;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_kin::{KinError, Machine, Vec3};

/// Why a validation cannot be done.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// No measurements were given.
    #[error("no measurements to validate with")]
    NoMeasurements,
    /// The model has no forward kinematics solution for a measurement.
    #[error("{label}: no forward kinematics solution: {source}")]
    Measurement {
        /// The measurement (`measurement 3 (id P7)`).
        label: String,
        /// Why.
        source: KinError,
    },
}

/// The TCP position errors of a model on a measurement set (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    /// Number of measurements.
    pub poses: usize,
    /// `sqrt(mean |e|^2)`, micrometres.
    pub rms_um: f64,
    /// `max |e|`, micrometres.
    pub max_um: f64,
    /// Mean of `|e|`, micrometres.
    pub mean_um: f64,
    /// RMS per axis x, y, z, micrometres.
    pub per_axis_rms_um: [f64; 3],
    /// Largest absolute error per axis, micrometres.
    pub per_axis_max_um: [f64; 3],
    /// The error of each measurement, micrometres.
    pub per_pose_um: Vec<[f64; 3]>,
    /// The poses whose error is implausible for the noise (see the module docs), in order;
    /// empty when none (and then not serialised).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outliers: Vec<Outlier>,
    /// The figures of the poses that are not outliers; `None` when there are no outliers (the
    /// figures above are then the same).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub without_outliers: Option<ErrorFigures>,
}

/// `K` of the outlier test: sigmas (robust, from the MAD) above the median error.
pub const OUTLIER_K: f64 = 5.0;
/// The floor of the outlier threshold, micrometres.
pub const OUTLIER_FLOOR_UM: f64 = 100.0;

/// A pose whose error is implausible for the noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outlier {
    /// The measurement, 1-based.
    pub measurement: usize,
    /// The line of the measurements file it stands on, if read from one.
    pub line: Option<u64>,
    /// How messages name it: `v.csv:4: measurement 3 (id P7)`.
    pub label: String,
    /// Its error `|e|`, micrometres.
    pub error_um: f64,
    /// The threshold it exceeds, micrometres.
    pub threshold_um: f64,
}

/// The summary figures of a set of TCP errors (see the module docs), micrometres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorFigures {
    /// Number of poses.
    pub poses: usize,
    /// `sqrt(mean |e|^2)`, micrometres.
    pub rms_um: f64,
    /// `max |e|`, micrometres.
    pub max_um: f64,
    /// Mean of `|e|`, micrometres.
    pub mean_um: f64,
    /// RMS per axis x, y, z, micrometres.
    pub per_axis_rms_um: [f64; 3],
    /// Largest absolute error per axis, micrometres.
    pub per_axis_max_um: [f64; 3],
}

impl ErrorFigures {
    /// The figures of `errors` (micrometres; at least one).
    fn of(errors: &[Vec3]) -> ErrorFigures {
        let n = errors.len() as f64;
        ErrorFigures {
            poses: errors.len(),
            rms_um: (errors.iter().map(|e| e.norm_squared()).sum::<f64>() / n).sqrt(),
            max_um: errors.iter().map(|e| e.norm()).fold(0.0, f64::max),
            mean_um: errors.iter().map(|e| e.norm()).sum::<f64>() / n,
            per_axis_rms_um: std::array::from_fn(|a| {
                (errors.iter().map(|e| e[a] * e[a]).sum::<f64>() / n).sqrt()
            }),
            per_axis_max_um: std::array::from_fn(|a| {
                errors.iter().map(|e| e[a].abs()).fold(0.0, f64::max)
            }),
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The outlier threshold of error magnitudes `d` (micrometres, at least one; see the module
/// docs): `max(median + K * 1.4826 * MAD, FLOOR)`.
pub fn outlier_threshold_um(d: &[f64]) -> f64 {
    let mut v = d.to_vec();
    let med = median(&mut v);
    let mut dev: Vec<f64> = d.iter().map(|x| (x - med).abs()).collect();
    let sigma_r = 1.4826 * median(&mut dev);
    (med + OUTLIER_K * sigma_r).max(OUTLIER_FLOOR_UM)
}

impl ValidationReport {
    /// The report as `tau validate --format json` writes it: pretty-printed, ending with a
    /// newline, with `outliers` always present (`[]` when none).
    pub fn to_json_string(&self) -> Result<String, serde_json::Error> {
        self.to_json_string_with::<()>(None)
    }

    /// [`to_json_string`](Self::to_json_string) with the fields of `extra` (a struct, e.g.
    /// the predicted figures) after the report's.
    pub fn to_json_string_with<T: Serialize>(
        &self,
        extra: Option<&T>,
    ) -> Result<String, serde_json::Error> {
        #[derive(Serialize)]
        struct Always<'a, T> {
            #[serde(flatten)]
            report: &'a ValidationReport,
            // Written only where the report itself leaves the empty list out.
            #[serde(skip_serializing_if = "Option::is_none")]
            outliers: Option<[Outlier; 0]>,
            #[serde(flatten)]
            extra: Option<&'a T>,
        }
        let always = Always {
            report: self,
            outliers: self.outliers.is_empty().then_some([]),
            extra,
        };
        Ok(serde_json::to_string_pretty(&always)? + "\n")
    }
}

/// The validation report of `kin` on `measurements` (see the module docs).
pub fn validate(
    kin: &Machine,
    measurements: &[Measurement],
) -> Result<ValidationReport, ValidateError> {
    if measurements.is_empty() {
        return Err(ValidateError::NoMeasurements);
    }
    // Each measurement's FK in parallel; the sums below stay in measurement order, so the
    // report does not depend on the number of threads.
    let errors: Vec<Result<Vec3, ValidateError>> = measurements
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let q = kin.positions_from_readings(&m.q);
            let t = kin
                .fk(&q, m.config, &m.tcp)
                .map_err(|source| ValidateError::Measurement {
                    label: m.label(i),
                    source,
                })?;
            Ok((t - m.tcp) * 1e6)
        })
        .collect();
    // The first failing measurement is the error, as when validated one by one.
    let errors: Vec<Vec3> = errors.into_iter().collect::<Result<_, _>>()?;
    let all = ErrorFigures::of(&errors);
    let d: Vec<f64> = errors.iter().map(|e| e.norm()).collect();
    let threshold_um = outlier_threshold_um(&d);
    let outliers: Vec<Outlier> = (0..d.len())
        .filter(|&i| d[i] > threshold_um)
        .map(|i| Outlier {
            measurement: i + 1,
            line: measurements[i].origin.as_ref().map(|o| o.line),
            label: measurements[i].label(i),
            error_um: d[i],
            threshold_um,
        })
        .collect();
    // The threshold is at least the median, so at least half the poses remain.
    let kept: Vec<Vec3> = (0..d.len())
        .filter(|&i| d[i] <= threshold_um)
        .map(|i| errors[i])
        .collect();
    Ok(ValidationReport {
        poses: all.poses,
        rms_um: all.rms_um,
        max_um: all.max_um,
        mean_um: all.mean_um,
        per_axis_rms_um: all.per_axis_rms_um,
        per_axis_max_um: all.per_axis_max_um,
        per_pose_um: errors.iter().map(|e| [e.x, e.y, e.z]).collect(),
        without_outliers: (!outliers.is_empty()).then(|| ErrorFigures::of(&kept)),
        outliers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_data::parse_measurements;
    use tau_kin::Config;

    #[test]
    fn the_threshold_is_median_plus_five_robust_sigmas_or_the_floor() {
        // d = 10, 20, 30, 40, 1000: median 30, |d - 30| = 20, 10, 0, 10, 970 -> MAD 10,
        // sigma_r 14.826, threshold 30 + 5 * 14.826 = 104.13.
        let t = outlier_threshold_um(&[10.0, 20.0, 30.0, 40.0, 1000.0]);
        assert!((t - (30.0 + 5.0 * 14.826)).abs() < 1e-9, "{t}");
        assert_eq!(outlier_threshold_um(&[1.0, 1.0, 1.0]), OUTLIER_FLOOR_UM);
    }

    #[test]
    fn a_gross_error_is_named_and_left_out_of_the_second_figures() {
        let kin = Machine::links_nominal();
        let c = Config::default();
        let mut text = String::from("x,y,z,q1,q2,q3\n");
        // Exact measurements of 8 poses with errors of 0..35 um in x, and one 4.2 m off.
        for k in 0..8 {
            let t = Vec3::new(1.2 + 0.05 * k as f64, 0.1, 1.1);
            let q = kin.ik(&t, c).unwrap();
            let dx = 5e-6 * k as f64;
            text += &format!("{},{},{},{},{},{}\n", t.x + dx, t.y, t.z, q.x, q.y, q.z);
        }
        let t = Vec3::new(1.4, 0.2, 1.2);
        let q = kin.ik(&t, c).unwrap();
        text += &format!("{},{},{},{},{},{}\n", t.x, t.y, t.z + 4.2, q.x, q.y, q.z);
        let ms = parse_measurements("v.csv", text.as_bytes()).unwrap();
        let v = validate(&kin, &ms).unwrap();
        assert_eq!(v.poses, 9);
        assert!(v.max_um > 4.19e6, "{}", v.max_um);
        assert_eq!(v.outliers.len(), 1, "{:?}", v.outliers);
        let o = &v.outliers[0];
        assert_eq!((o.measurement, o.line), (9, Some(10)));
        assert_eq!(o.label, "v.csv:10: measurement 9");
        assert!((o.error_um - 4.2e6).abs() < 1.0, "{}", o.error_um);
        assert_eq!(o.threshold_um, OUTLIER_FLOOR_UM);
        let w = v.without_outliers.as_ref().unwrap();
        assert_eq!(w.poses, 8);
        // The 8 kept errors are 0, 5, ..., 35 um (to the kinematics' rounding).
        assert!((w.max_um - 35.0).abs() < 1e-3, "{}", w.max_um);
        let json = v.to_json_string().unwrap();
        assert!(json.contains("\"outliers\": [\n    {"), "{json}");
        assert_eq!(json.matches("\"outliers\"").count(), 1);
        // Without the gross error nothing is flagged; the key is still written, empty.
        let v = validate(&kin, &ms[..8]).unwrap();
        assert!(v.outliers.is_empty() && v.without_outliers.is_none());
        let json = v.to_json_string().unwrap();
        assert!(json.ends_with("  ],\n  \"outliers\": []\n}\n"), "{json}");
        assert!(!serde_json::to_string(&v).unwrap().contains("outliers"));
    }
}
