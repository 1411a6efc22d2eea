//! Can I trust it? The consistency of a calibration: one sentence and a pass / attention /
//! fail badge by a stated rule. (Whether it is good enough is [`super::fitness()`].)
//!
//! # The rule
//!
//! With `ratio = validated RMS / predicted RMS` (the gross validation shots left out; the
//! prediction: the estimate's uncertainty and the validation shots' noise, [`tau_plan`]):
//!
//! - **fail**: `ratio > FAIL_RATIO` (2), or the variance factor of a calibration weighted
//!   with a stated noise above [`FAIL_VARIANCE_FACTOR`] (4: residuals twice the stated noise);
//! - **attention** when any of these holds, whatever the ratio:
//!   - no validation set, or no prediction to hold it against;
//!   - fewer than [`MIN_SPARE_RESIDUALS`] spare residuals `3M - rank` (the fit cannot show a
//!     misfit: the variance factor is known to `sqrt(2 / spare)`);
//!   - a stated noise and a variance factor above the 99.9 % limit of `chi2(spare) / spare`;
//!   - the outlier test off and calibration residuals above validate's gross-error threshold;
//!   - identification outliers kept in the fit (`--outliers flag`);
//!   - more than [`MAX_GROSS_SHARE`] of the validation shots gross;
//!   - `ratio > PASS_RATIO` (1.3);
//! - **pass** otherwise.
//!
//! Gross validation shots (validate's test) are left out of the figures and named; they do not
//! by themselves fail a good calibration.

use super::evidence::Evidence;
use super::stats::chi2_quantile;
use serde::{Deserialize, Serialize};

/// Validated RMS at most this times the predicted passes.
pub const PASS_RATIO: f64 = 1.3;
/// Validated RMS above this times the predicted fails.
pub const FAIL_RATIO: f64 = 2.0;
/// Spare residuals below which the fit cannot test the model.
pub const MIN_SPARE_RESIDUALS: usize = 20;
/// A variance factor above this, with a stated noise, fails.
pub const FAIL_VARIANCE_FACTOR: f64 = 4.0;
/// The level of the variance factor's test.
pub const VARIANCE_LEVEL: f64 = 0.999;
/// The largest share of gross validation shots that still passes.
pub const MAX_GROSS_SHARE: f64 = 0.1;

/// The badge of a calibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Badge {
    /// The validation agrees with the prediction and nothing says otherwise.
    Pass,
    /// Usable, with something to look at.
    Attention,
    /// The model does not explain the data.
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
    /// Validated RMS (gross shots left out) / predicted RMS, if both are known.
    pub ratio: Option<f64>,
}

/// The rule of the badges, as the report states it.
pub fn rule_text() -> String {
    format!(
        "pass: validated RMS (gross shots left out) within {PASS_RATIO}x the predicted RMS, at \
         least {MIN_SPARE_RESIDUALS} spare residuals, a variance factor near 1 for a stated \
         noise, no kept or unexamined gross measurements; fail: above {FAIL_RATIO}x the \
         predicted RMS or a variance factor above {FAIL_VARIANCE_FACTOR}; attention: anything \
         else"
    )
}

/// A number of micrometres as the report writes every one (one rule, in sentences and
/// tables): three significant figures, at least, with no decimals from 100 µm, one from 10 µm,
/// two below.
pub fn um(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a >= 99.95 {
        format!("{v:.0}")
    } else if a >= 9.995 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// A length given in micrometres, with its unit, for a sentence: micrometres by [`um`] below
/// 1 mm, millimetres to three significant figures from 1 mm (`4.97 mm`, `12.3 mm`).
pub fn length(v_um: f64) -> String {
    if v_um.is_finite() && v_um.abs() >= 999.5 {
        let mm = v_um / 1000.0;
        let a = mm.abs();
        if a >= 99.95 {
            format!("{mm:.0} mm")
        } else if a >= 9.995 {
            format!("{mm:.1} mm")
        } else {
            format!("{mm:.2} mm")
        }
    } else {
        format!("{} µm", um(v_um))
    }
}

/// The verdict on `e` (see the module docs).
pub fn verdict(e: &Evidence) -> Verdict {
    let clean_rms = e.clean.as_ref().map(|c| c.rms_um);
    let ratio = match (clean_rms, e.predicted_rms_um) {
        (Some(a), Some(p)) if p > 0.0 => Some(a / p),
        _ => None,
    };
    let mut fails: Vec<String> = Vec::new();
    let mut attention: Vec<String> = Vec::new();
    match (clean_rms, ratio) {
        (None, _) => attention.push("not validated: no separate validation set".to_string()),
        (Some(_), None) => {
            attention.push("no predicted RMS to hold the validation against".to_string())
        }
        (Some(a), Some(r)) => {
            let p = e.predicted_rms_um.unwrap_or(f64::NAN);
            let text = format!(
                "validated RMS {} µm is {r:.2}x the predicted {} µm",
                um(a),
                um(p)
            );
            if r > FAIL_RATIO {
                fails.push(format!("{text} (above {FAIL_RATIO}x)"));
            } else if r > PASS_RATIO {
                attention.push(format!("{text} (above {PASS_RATIO}x)"));
            }
        }
    }
    if e.spare_residuals < MIN_SPARE_RESIDUALS && e.calibration_poses > 0 {
        attention.push(format!(
            "only {} spare residuals (3 x {} measurements less {} identified parameters): the \
             fit cannot show a misfit (at least {MIN_SPARE_RESIDUALS} needed)",
            e.spare_residuals,
            e.calibration_poses,
            (3 * e.calibration_poses).saturating_sub(e.spare_residuals)
        ));
    }
    if e.noise_stated && e.spare_residuals > 0 && e.variance_factor.is_finite() {
        let k = e.spare_residuals as f64;
        let limit = chi2_quantile(VARIANCE_LEVEL, k) / k;
        let s2 = e.variance_factor;
        let text = format!(
            "variance factor {s2:.2}: the weighted residuals are {:.1}x the stated noise",
            s2.max(0.0).sqrt()
        );
        if s2 > FAIL_VARIANCE_FACTOR {
            fails.push(format!("{text} (above {FAIL_VARIANCE_FACTOR})"));
        } else if s2 > limit {
            attention.push(format!(
                "{text} (above the 99.9 % limit {limit:.2} for {} spare residuals)",
                e.spare_residuals
            ));
        }
    }
    if e.outlier_test_off && e.gross_calibration_residuals > 0 {
        attention.push(format!(
            "the outlier test was off and {} calibration residual(s) are gross by validate's \
             test: run with --outliers remove",
            e.gross_calibration_residuals
        ));
    }
    let kept = e
        .identification_outliers
        .iter()
        .filter(|o| o.action == "kept" || o.action == "flagged")
        .count();
    if kept > 0 {
        attention.push(format!(
            "{kept} gross measurement(s) kept in the fit (--outliers flag)"
        ));
    }
    let gross = e.validation_outliers.len();
    if e.validation_poses > 0 && gross as f64 > MAX_GROSS_SHARE * e.validation_poses as f64 {
        attention.push(format!(
            "{gross} of {} validation shots are gross (more than {:.0} %)",
            e.validation_poses,
            MAX_GROSS_SHARE * 100.0
        ));
    }
    let badge = if !fails.is_empty() {
        Badge::Fail
    } else if !attention.is_empty() {
        Badge::Attention
    } else {
        Badge::Pass
    };
    let mut parts: Vec<String> = fails.into_iter().chain(attention).collect();
    if badge == Badge::Pass
        && let (Some(a), Some(r)) = (clean_rms, ratio)
    {
        parts.push(format!(
            "validated RMS {} µm is {r:.2}x the predicted {} µm (within {PASS_RATIO}x), {} \
             spare residuals",
            um(a),
            um(e.predicted_rms_um.unwrap_or(f64::NAN)),
            e.spare_residuals
        ));
    }
    // What the trust section lists, said here too.
    let removed = e
        .identification_outliers
        .iter()
        .filter(|o| o.action == "removed")
        .count();
    if removed > 0 {
        parts.push(format!(
            "{removed} gross calibration measurement(s) removed by the identification's test"
        ));
    }
    if gross > 0 {
        parts.push(format!(
            "{gross} gross validation shot(s) left out of the figures"
        ));
    }
    if removed == 0 && gross == 0 && kept == 0 && !e.outlier_test_off {
        parts.push("no gross measurements".to_string());
    }
    let reason = parts.join("; ");
    let sentence = match &e.clean {
        Some(c) => {
            let mut s = format!(
                "Calibrated with the {} model, the TCP error is {} RMS ({} max) on {} validation \
                 poses",
                e.error_model,
                length(c.rms_um),
                length(c.max_um),
                c.poses
            );
            if gross > 0
                && let Some(a) = e.after_rms_um
            {
                s += &format!(
                    " ({gross} gross shot{} left out; {} RMS with {})",
                    if gross == 1 { "" } else { "s" },
                    length(a),
                    if gross == 1 { "it" } else { "them" }
                );
            }
            if let (Some(b), Some(bm)) = (e.before_rms_um, e.before_max_um) {
                s += &format!(
                    ", down from {} RMS ({} max) with the nominal geometry",
                    length(b),
                    length(bm)
                );
            }
            if let Some(f) = e.noise_floor_um {
                s += &format!(
                    "; the measurement noise alone gives {} ({})",
                    length(f),
                    e.noise_source
                );
            }
            s + "."
        }
        None => format!(
            "Calibrated with the {} model on {} poses; not validated on a separate set, so its \
             accuracy is not known.",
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
    use super::super::evidence::{CleanFigures, FlaggedPose, IdentificationOutlier};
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
            clean: Some(CleanFigures {
                poses: 40,
                rms_um: after,
                max_um: after * 1.5,
                per_axis_rms_um: [after / 3f64.sqrt(); 3],
            }),
            predicted_rms_um: Some(predicted),
            noise_floor_um: Some(17.3),
            noise_source: "from the noise given".into(),
            noise_stated: true,
            variance_factor: 1.05,
            spare_residuals: 135,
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

    /// The cases: 10 poses with `full` (3 spare residuals, the validation well below
    /// the prediction) and three gross shots fitted with the test off (weighted residuals 20x
    /// the stated noise) were PASS; neither may be.
    #[test]
    fn too_few_spare_residuals_or_a_misfit_with_the_test_off_never_pass() {
        let mut few = validated(38.0, 117.0);
        few.calibration_poses = 10;
        few.spare_residuals = 3;
        let v = verdict(&few);
        assert_eq!(v.badge, Badge::Attention, "{}", v.reason);
        assert!(v.reason.contains("only 3 spare residuals"), "{}", v.reason);
        let mut off = validated(132.0, 120.0);
        off.outlier_test_off = true;
        off.gross_calibration_residuals = 3;
        off.variance_factor = 400.0;
        let v = verdict(&off);
        assert_eq!(v.badge, Badge::Fail, "{}", v.reason);
        assert!(v.reason.contains("20.0x the stated noise"), "{}", v.reason);
        assert!(v.reason.contains("3 calibration residual(s) are gross"));
        // The test off and gross residuals alone (the noise estimated, so no variance test).
        off.variance_factor = 1.0;
        off.noise_stated = false;
        assert_eq!(verdict(&off).badge, Badge::Attention);
    }

    /// The variance factor's limit is the chi-square's 99.9 % quantile over the spare
    /// residuals, checked against the Wilson-Hilferty approximation
    /// `k (1 - 2/(9k) + z sqrt(2/(9k)))^3`, z = 3.090232 (good to about 0.1 % at k = 135):
    /// about 1.419 for 135 spare residuals, so 1.37 passes and 1.47 does not.
    #[test]
    fn a_variance_factor_far_above_one_is_attention() {
        let k: f64 = 135.0;
        let z = 3.090_232;
        let wh = (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3);
        assert!((wh - 1.419).abs() < 0.001, "{wh}");
        assert!((chi2_quantile(VARIANCE_LEVEL, k) / k / wh - 1.0).abs() < 2e-3);
        let mut e = validated(20.0, 19.0);
        e.variance_factor = wh - 0.05;
        assert_eq!(verdict(&e).badge, Badge::Pass);
        e.variance_factor = wh + 0.05;
        let v = verdict(&e);
        assert_eq!(v.badge, Badge::Attention, "{}", v.reason);
        assert!(v.reason.contains("99.9 % limit"), "{}", v.reason);
        // Not tested when the noise was estimated (the factor is 1 by construction).
        e.noise_stated = false;
        assert_eq!(verdict(&e).badge, Badge::Pass);
    }

    #[test]
    fn one_gross_validation_shot_is_left_out_and_named_in_the_reason() {
        let mut e = validated(18.0, 19.8);
        e.after_rms_um = Some(277.0);
        e.validation_outliers.push(FlaggedPose {
            label: "v.csv:4: measurement 3".into(),
            error_um: 1740.0,
            threshold_um: 100.0,
        });
        e.identification_outliers.push(IdentificationOutlier {
            id: "P5".into(),
            residual_um: Some(1100.0),
            test: Some(f64::INFINITY),
            action: "removed".into(),
        });
        let v = verdict(&e);
        assert_eq!(v.badge, Badge::Pass, "{}", v.reason);
        assert!((v.ratio.unwrap() - 18.0 / 19.8).abs() < 1e-12);
        assert!(v.reason.contains("1 gross validation shot(s) left out"));
        assert!(
            v.reason
                .contains("1 gross calibration measurement(s) removed")
        );
        assert!(!v.reason.contains("no gross"), "{}", v.reason);
        assert!(
            v.sentence
                .contains("1 gross shot left out; 277 µm RMS with it")
        );
        // Five of forty gross: too many to pass.
        for k in 0..4 {
            e.validation_outliers.push(FlaggedPose {
                label: format!("v.csv:{}: measurement {}", 10 + k, 9 + k),
                error_um: 900.0,
                threshold_um: 100.0,
            });
        }
        assert_eq!(verdict(&e).badge, Badge::Attention);
    }

    #[test]
    fn a_kept_outlier_or_no_validation_is_attention() {
        let mut e = validated(20.0, 19.0);
        e.identification_outliers.push(IdentificationOutlier {
            id: "P3".into(),
            residual_um: Some(900.0),
            test: Some(50.0),
            action: "flagged".into(),
        });
        let v = verdict(&e);
        assert_eq!(v.badge, Badge::Attention);
        assert!(
            v.reason.contains("1 gross measurement(s) kept"),
            "{}",
            v.reason
        );
        let none = Evidence {
            error_model: "link6".into(),
            calibration_poses: 30,
            spare_residuals: 84,
            ..Evidence::default()
        };
        let v = verdict(&none);
        assert_eq!(v.badge, Badge::Attention);
        assert!(v.sentence.contains("not validated"), "{}", v.sentence);
    }

    #[test]
    fn the_sentence_carries_the_figures_in_one_rounding() {
        let v = verdict(&validated(21.44, 19.0));
        assert!(
            v.sentence
                .contains("21.4 µm RMS (32.2 µm max) on 40 validation poses"),
            "{}",
            v.sentence
        );
        assert!(v.sentence.contains("down from 18.0 mm RMS (26.0 mm max)"));
        assert!(
            v.sentence
                .contains("noise alone gives 17.3 µm (from the noise given)")
        );
        assert!(!v.sentence.contains('`'));
        for (x, text) in [
            (4970.6, "4.97 mm"),
            (999.4, "999 µm"),
            (999.6, "1.00 mm"),
            (99.96, "100 µm"),
            (9.996, "10.0 µm"),
            (0.123, "0.12 µm"),
            (12345.0, "12.3 mm"),
        ] {
            assert_eq!(length(x), text);
        }
    }
}
