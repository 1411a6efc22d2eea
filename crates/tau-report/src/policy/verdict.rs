//! The verdict of a calibration: one sentence and a pass / attention / fail badge by a stated
//! rule.
//!
//! # The rule
//!
//! With `ratio = validated RMS / predicted RMS` (the prediction: the estimate's uncertainty
//! and the validation shots' noise, [`tau_plan`]):
//!
//! - **fail**: `ratio > FAIL_RATIO` (2): the model does not explain the validation data;
//! - **pass**: `ratio <= PASS_RATIO` (1.3), no validation outliers and no identification
//!   outlier that was kept;
//! - **attention** otherwise: between the two, outliers, no validation set or no prediction.

use super::evidence::Evidence;
use serde::{Deserialize, Serialize};

/// Validated RMS at most this times the predicted passes.
pub const PASS_RATIO: f64 = 1.3;
/// Validated RMS above this times the predicted fails.
pub const FAIL_RATIO: f64 = 2.0;

/// The badge of a calibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Badge {
    /// The validation agrees with the prediction and has no outliers.
    Pass,
    /// Usable, with something to look at.
    Attention,
    /// The model does not explain the validation data.
    Fail,
}

impl Badge {
    /// `pass`, `attention` or `fail`.
    pub fn as_str(self) -> &'static str {
        match self {
            Badge::Pass => "pass",
            Badge::Attention => "attention",
            Badge::Fail => "fail",
        }
    }
}

/// The verdict: badge, the reason it got, the rule, the sentence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The badge.
    pub badge: Badge,
    /// Why this badge, with the numbers.
    pub reason: String,
    /// The rule behind every badge.
    pub rule: String,
    /// The verdict in one sentence.
    pub sentence: String,
    /// Validated RMS / predicted RMS, if both are known.
    pub ratio: Option<f64>,
}

/// The rule of the badges, as the report states it.
pub fn rule_text() -> String {
    format!(
        "pass: validated RMS within {PASS_RATIO}x the predicted RMS and no unexplained outliers; \
         fail: above {FAIL_RATIO}x the predicted RMS; attention: anything between, outliers, no \
         validation set or no prediction"
    )
}

/// A number of micrometres for a sentence: no decimals from 100, one from 10, two below.
pub fn um(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// The verdict on `e` (see the module docs).
pub fn verdict(e: &Evidence) -> Verdict {
    let unexplained = e.validation_outliers.len()
        + e.identification_outliers
            .iter()
            .filter(|o| o.action == "kept" || o.action == "flagged")
            .count();
    let ratio = match (e.after_rms_um, e.predicted_rms_um) {
        (Some(a), Some(p)) if p > 0.0 => Some(a / p),
        _ => None,
    };
    let (badge, reason) = match (e.after_rms_um, ratio) {
        (None, _) => (
            Badge::Attention,
            "not validated: no separate validation set was measured".to_string(),
        ),
        (Some(_), None) => (
            Badge::Attention,
            "no predicted RMS to hold the validation against".to_string(),
        ),
        (Some(a), Some(r)) => {
            let p = e.predicted_rms_um.unwrap_or(f64::NAN);
            if r > FAIL_RATIO {
                (
                    Badge::Fail,
                    format!(
                        "validated RMS {} um is {r:.2}x the predicted {} um (above {FAIL_RATIO}x)",
                        um(a),
                        um(p)
                    ),
                )
            } else if r <= PASS_RATIO && unexplained == 0 {
                (
                    Badge::Pass,
                    format!(
                        "validated RMS {} um is {r:.2}x the predicted {} um (within {PASS_RATIO}x), no outliers",
                        um(a),
                        um(p)
                    ),
                )
            } else if unexplained > 0 {
                (
                    Badge::Attention,
                    format!(
                        "{unexplained} outlier(s); validated RMS {} um is {r:.2}x the predicted {} um",
                        um(a),
                        um(p)
                    ),
                )
            } else {
                (
                    Badge::Attention,
                    format!(
                        "validated RMS {} um is {r:.2}x the predicted {} um (between {PASS_RATIO}x and {FAIL_RATIO}x)",
                        um(a),
                        um(p)
                    ),
                )
            }
        }
    };
    let sentence = match (e.after_rms_um, e.after_max_um) {
        (Some(a), Some(m)) => {
            let mut s = format!(
                "Calibrated with `{}`, the machine's TCP is within {} um RMS ({} um max) on {} validation poses",
                e.error_model,
                um(a),
                um(m),
                e.validation_poses
            );
            if let (Some(b), Some(bm)) = (e.before_rms_um, e.before_max_um) {
                s += &format!(", down from {} um RMS ({} um max)", um(b), um(bm));
            }
            if let Some(f) = e.noise_floor_um {
                s += &format!(
                    "; the measurement noise alone gives {} um{}",
                    um(f),
                    if e.noise_floor_estimated {
                        " (estimated from the residuals)"
                    } else {
                        ""
                    }
                );
            }
            s + "."
        }
        _ => format!(
            "Calibrated with `{}` on {} poses; not validated on a separate set, so its accuracy \
             is not known.",
            e.error_model, e.calibration_poses
        ),
    };
    Verdict {
        badge,
        reason,
        rule: rule_text(),
        sentence,
        ratio,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn validated(after: f64, predicted: f64) -> Evidence {
        Evidence {
            error_model: "full".into(),
            calibration_poses: 60,
            validation_poses: 40,
            before_rms_um: Some(18000.0),
            before_max_um: Some(26000.0),
            after_rms_um: Some(after),
            after_max_um: Some(after * 1.5),
            predicted_rms_um: Some(predicted),
            noise_floor_um: Some(17.3),
            ..Evidence::default()
        }
    }

    #[test]
    fn badges_follow_the_ratio_thresholds() {
        // 20 / 19 = 1.05 pass; 26 / 20 = 1.3 exactly pass; 30 / 20 = 1.5 attention;
        // 40 / 20 = 2.0 attention; 41 / 20 = 2.05 fail.
        for (after, predicted, badge) in [
            (20.0, 19.0, Badge::Pass),
            (26.0, 20.0, Badge::Pass),
            (30.0, 20.0, Badge::Attention),
            (40.0, 20.0, Badge::Attention),
            (41.0, 20.0, Badge::Fail),
        ] {
            let v = verdict(&validated(after, predicted));
            assert_eq!(v.badge, badge, "{after} / {predicted}: {}", v.reason);
            assert!((v.ratio.unwrap() - after / predicted).abs() < 1e-12);
        }
    }

    #[test]
    fn an_outlier_or_no_validation_is_attention() {
        let mut e = validated(20.0, 19.0);
        e.validation_outliers
            .push(super::super::evidence::FlaggedPose {
                label: "v.csv:4: measurement 3".into(),
                error_um: 900.0,
                threshold_um: 100.0,
            });
        let v = verdict(&e);
        assert_eq!(v.badge, Badge::Attention);
        assert!(v.reason.contains("1 outlier"), "{}", v.reason);
        let none = Evidence {
            error_model: "link6".into(),
            calibration_poses: 30,
            ..Evidence::default()
        };
        let v = verdict(&none);
        assert_eq!(v.badge, Badge::Attention);
        assert!(v.sentence.contains("not validated"), "{}", v.sentence);
    }

    #[test]
    fn the_sentence_carries_the_figures() {
        let v = verdict(&validated(21.4, 19.0));
        assert!(
            v.sentence
                .contains("21.4 um RMS (32.1 um max) on 40 validation poses"),
            "{}",
            v.sentence
        );
        assert!(v.sentence.contains("down from 18000 um RMS (26000 um max)"));
        assert!(v.sentence.contains("noise alone gives 17.3 um"));
    }
}
