//! What to do next: concrete advice computed from a calibration's [`Evidence`], each item
//! from one stated rule (its id, threshold and text are listed in `docs/report.md`).
//!
//! | id | fires when | says |
//! |---|---|---|
//! | `no-validation` | no validation set | measure at least [`MIN_VALIDATION_POSES`] poses apart from the calibration's |
//! | `few-validation-poses` | fewer than [`MIN_VALIDATION_POSES`] validation poses | the RMS is known to about `1/sqrt(2n)`; measure more |
//! | `remeasure-outliers` | validation poses flagged as gross errors | re-measure those poses |
//! | `identification-outliers` | the identification flagged or removed measurements | re-measure them |
//! | `use-full` | the model is not `full` and the validated RMS (gross shots left out) exceeds [`MISFIT_OF_FLOOR`] x the noise floor (a given floor) | errors the model leaves out are large: calibrate with `full` (with fewer than [`FULL_MIN_POSES`] calibration poses: measure that many first) |
//! | `model-misfit` | validated RMS (gross shots left out) above [`PASS_RATIO`] x the predicted (and `use-full` did not fire) | the model does not explain the data: check the setup |
//! | `noise-unknown` | the noise was not given (estimated from the residuals, or by the identification) | give the tracker's noise so that misfit and noise can be told apart |
//! | `ill-conditioned` | the identified base set's condition number above [`MAX_CONDITION`] and the estimate's share of the predicted validation RMS above the noise's | parameters trade off and it shows at the TCP: plan the poses for this model |
//! | `out-of-range` | calibration readings outside the track ranges | check those measurements |
//! | `thin-region` | on a slice of the workspace map the predicted error exceeds [`REGION_TARGET_OF_FLOOR`](super::evidence::REGION_TARGET_OF_FLOOR) x the noise floor | add `N` poses in that box, `N = ceil(M ((e_max / target)^2 - 1))` |
//!
//! The number of poses of `thin-region` assumes the estimation error falls as
//! `1 / sqrt(poses)` near the added poses (a set of `M` poses grown to `M'` scales the
//! covariance by `M / M'`): to bring `e_max` to the target takes `M' = M (e_max/target)^2`.
//! The target, the noise floor, keeps the estimation's share of the validated RMS below
//! `sqrt(1 + 1) - 1 = 41 %` everywhere on the map.

use super::evidence::{Evidence, PLAN_CANDIDATES};
use super::verdict::{PASS_RATIO, um};
use serde::{Deserialize, Serialize};

/// Fewer validation poses than this draws `few-validation-poses`.
pub const MIN_VALIDATION_POSES: usize = 20;
/// `use-full` fires above this multiple of the noise floor.
pub const MISFIT_OF_FLOOR: f64 = 3.0;
/// `ill-conditioned` fires above this condition number (of the base set).
pub const MAX_CONDITION: f64 = 1e4;
/// A thin region covering at least this share of its slice is called the whole slice.
pub const WHOLE_SLICE: f64 = 0.9;
/// The fewest calibration poses `use-full` proposes `full` with.
pub const FULL_MIN_POSES: usize = 10;
/// Outliers named in one advice item at most (the rest are counted).
const MAX_NAMED: usize = 5;

/// One item of advice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Advice {
    /// The rule's id (see the module docs).
    pub rule: String,
    /// What to do, with the numbers.
    pub text: String,
}

fn item(rule: &str, text: String) -> Advice {
    Advice {
        rule: rule.to_string(),
        text,
    }
}

fn named(labels: &[String]) -> String {
    let mut s = labels
        .iter()
        .take(MAX_NAMED)
        .cloned()
        .collect::<Vec<_>>()
        .join("; ");
    if labels.len() > MAX_NAMED {
        s += &format!("; and {} more", labels.len() - MAX_NAMED);
    }
    s
}

/// Poses to add so that a predicted error `e_um` falls to `target_um` on a set of `m` poses
/// (see the module docs).
pub fn poses_to_add(m: usize, e_um: f64, target_um: f64) -> usize {
    let grow = (e_um / target_um).powi(2) - 1.0;
    if !(grow.is_finite() && grow > 0.0) {
        return 0;
    }
    (m as f64 * grow).ceil() as usize
}

/// The advice for `e`, in the order of the module docs' table.
pub fn advise(e: &Evidence) -> Vec<Advice> {
    let mut out = Vec::new();
    if e.validation_poses == 0 {
        out.push(item(
            "no-validation",
            format!(
                "Measure a validation set: at least {MIN_VALIDATION_POSES} poses apart from the \
                 calibration's, spread over the workspace, and calibrate with --validation; until \
                 then the accuracy is not known."
            ),
        ));
    } else if e.validation_poses < MIN_VALIDATION_POSES {
        out.push(item(
            "few-validation-poses",
            format!(
                "Only {} validation poses: their RMS is known to about +-{:.0} % (1/sqrt(2n)); \
                 measure at least {} more.",
                e.validation_poses,
                100.0 / (2.0 * e.validation_poses as f64).sqrt(),
                MIN_VALIDATION_POSES - e.validation_poses
            ),
        ));
    }
    if !e.validation_outliers.is_empty() {
        let labels: Vec<String> = e
            .validation_outliers
            .iter()
            .map(|o| {
                format!(
                    "{} ({} µm > {} µm)",
                    o.label,
                    um(o.error_um),
                    um(o.threshold_um)
                )
            })
            .collect();
        out.push(item(
            "remeasure-outliers",
            format!(
                "Re-measure validation pose(s) {}: their errors are implausible for the noise \
                 (a mistyped row, a lost target); the figures without them are in the trust \
                 section.",
                named(&labels)
            ),
        ));
    }
    if !e.identification_outliers.is_empty() {
        let labels: Vec<String> = e
            .identification_outliers
            .iter()
            .map(|o| format!("{} ({})", o.id, o.action))
            .collect();
        out.push(item(
            "identification-outliers",
            format!(
                "Re-measure calibration measurement(s) {}: the identification found them \
                 inconsistent with the others.",
                named(&labels)
            ),
        ));
    }
    let mut use_full = false;
    let validated = e.validated_rms_um();
    if let (Some(a), Some(f)) = (validated, e.noise_floor_um)
        && e.error_model != "full"
        && !e.noise_floor_estimated
        && f > 0.0
        && a > MISFIT_OF_FLOOR * f
    {
        use_full = true;
        let then = if e.calibration_poses < FULL_MIN_POSES {
            format!(
                "measure at least {} more calibration poses (full needs {FULL_MIN_POSES}), then \
                 calibrate with --error-model full",
                FULL_MIN_POSES - e.calibration_poses
            )
        } else {
            "calibrate with --error-model full".to_string()
        };
        out.push(item(
            "use-full",
            format!(
                "The model {} leaves {} µm RMS on validation, {:.0}x the noise floor of {} µm: \
                 the errors it does not model (joint positions, tracks) are large; {then}.",
                e.error_model,
                um(a),
                a / f,
                um(f)
            ),
        ));
    }
    if let (Some(a), Some(p)) = (validated, e.predicted_rms_um)
        && !use_full
        && p > 0.0
        && a > PASS_RATIO * p
    {
        out.push(item(
            "model-misfit",
            format!(
                "The validated RMS {} µm is {:.1}x the predicted {} µm: the model does not \
                 explain the data. Check the setup (tracker registration and drift, temperature, a \
                 loose joint, the noise figures) before trusting the calibration.",
                um(a),
                a / p,
                um(p)
            ),
        ));
    }
    if e.noise_floor_estimated || e.noise_floor_from_estimate {
        out.push(item(
            "noise-unknown",
            format!(
                "No noise was given: the noise floor is {}, which a misfitting model inflates; \
                 give the tracker's noise (--tracker-sigma-um, --encoder-sigma-um, or \
                 --tracker-mpe) so that the report can tell model errors from noise.",
                if e.noise_floor_estimated {
                    "estimated from the calibration's residuals"
                } else {
                    "the identification's estimate"
                }
            ),
        ));
    }
    let shows = match (e.predicted_estimation_um, e.noise_floor_um) {
        (Some(est), Some(f)) => est > f,
        _ => true,
    };
    if e.base_condition > MAX_CONDITION && shows {
        let target = e
            .noise_floor_um
            .map_or(String::new(), |f| format!(" --target-um {}", um(f)));
        out.push(item(
            "ill-conditioned",
            format!(
                "The identified parameters' condition number is {:.2e} (above \
                 {MAX_CONDITION:.0e}) and the estimate's uncertainty ({} µm) exceeds the \
                 noise on validation: parameters trade off against each other where it matters; \
                 choose the poses for this model: tau plan --error-model {}{target}.",
                e.base_condition,
                e.predicted_estimation_um.map_or("-".to_string(), um),
                e.error_model
            ),
        ));
    }
    if !e.out_of_range.is_empty() {
        out.push(item(
            "out-of-range",
            format!(
                "Check {} calibration measurement(s) whose readings lie outside the track \
                 ranges: {}.",
                e.out_of_range.len(),
                named(&e.out_of_range)
            ),
        ));
    }
    if let Some(t) = e.region_target_um {
        for r in &e.thin_regions {
            let place = if r.share >= WHOLE_SLICE {
                format!("on the whole slice ({:.0} % of it)", r.share * 100.0)
            } else {
                format!(
                    "on {:.0} % of the slice (x {:.3}..{:.3} m, y {:.3}..{:.3} m)",
                    r.share * 100.0,
                    r.x_m[0],
                    r.x_m[1],
                    r.y_m[0],
                    r.y_m[1]
                )
            };
            let head = format!(
                "At z = {:.3} m the predicted TCP error exceeds the target {} µm (the noise \
                 floor) {place}, up to {} µm at x {:.3} m, y {:.3} m",
                r.z_m,
                um(t),
                um(r.max_um),
                r.worst_m[0],
                r.worst_m[1]
            );
            let text = match &r.plan {
                Some(p) => match p.poses {
                    Some(n) => format!(
                        "{head}: the planner reaches it there with {n} poses ({} µm): {}; \
                         measure them and calibrate with these and the poses you have.",
                        um(p.reached_um),
                        p.command
                    ),
                    None => format!(
                        "{head}: even {PLAN_CANDIDATES} candidate poses there reach only {} µm \
                         ({}): more poses do not get there; a better tracker (less noise) or \
                         another model does.",
                        um(p.reached_um),
                        p.command
                    ),
                },
                None => {
                    let n = poses_to_add(e.calibration_poses, r.max_um, t);
                    format!(
                        "{head}: add about {n} poses around there (a rule of thumb; tau plan \
                         --target-um chooses them)."
                    )
                }
            };
            out.push(item("thin-region", text));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::evidence::{FlaggedPose, IdentificationOutlier, thin_regions};
    use super::*;
    use tau_pipeline::WorkspaceMap;

    /// A good calibration: no rule fires.
    fn good() -> Evidence {
        Evidence {
            error_model: "full".into(),
            calibration_poses: 60,
            validation_poses: 40,
            before_rms_um: Some(18000.0),
            before_max_um: Some(26000.0),
            after_rms_um: Some(21.0),
            after_max_um: Some(32.0),
            predicted_rms_um: Some(19.5),
            noise_floor_um: Some(17.4),
            noise_floor_estimated: false,
            condition_number: 3.9e3,
            base_condition: 3.9e3,
            predicted_estimation_um: Some(6.3),
            region_target_um: Some(8.7),
            ..Evidence::default()
        }
    }

    fn rules(e: &Evidence) -> Vec<String> {
        advise(e).into_iter().map(|a| a.rule).collect()
    }

    #[test]
    fn a_good_calibration_draws_no_advice() {
        assert!(advise(&good()).is_empty(), "{:?}", advise(&good()));
    }

    #[test]
    fn no_validation_set() {
        let e = Evidence {
            validation_poses: 0,
            after_rms_um: None,
            after_max_um: None,
            ..good()
        };
        assert_eq!(rules(&e), ["no-validation"]);
    }

    #[test]
    fn few_validation_poses() {
        let e = Evidence {
            validation_poses: 8,
            ..good()
        };
        let a = advise(&e);
        assert_eq!(a[0].rule, "few-validation-poses");
        // 1/sqrt(16) = 25 %; 20 - 8 = 12 more.
        assert!(
            a[0].text.contains("+-25 %") && a[0].text.contains("12 more"),
            "{}",
            a[0].text
        );
        let e19 = Evidence {
            validation_poses: 19,
            ..good()
        };
        assert_eq!(rules(&e19), ["few-validation-poses"]);
        let e20 = Evidence {
            validation_poses: 20,
            ..good()
        };
        assert!(rules(&e20).is_empty());
    }

    #[test]
    fn validation_outliers_are_named_for_remeasurement() {
        let mut e = good();
        for k in [3, 9] {
            e.validation_outliers.push(FlaggedPose {
                label: format!("v.csv:{}: measurement {k}", k + 1),
                error_um: 900.0 + k as f64,
                threshold_um: 100.0,
            });
        }
        let a = advise(&e);
        assert_eq!(rules(&e), ["remeasure-outliers"]);
        assert!(
            a[0].text
                .contains("v.csv:4: measurement 3 (903 µm > 100 µm)"),
            "{}",
            a[0].text
        );
        assert!(a[0].text.contains("v.csv:10: measurement 9"));
    }

    #[test]
    fn identification_outliers_are_named() {
        let mut e = good();
        e.identification_outliers.push(IdentificationOutlier {
            id: "P17".into(),
            residual_um: Some(400.0),
            test: Some(12.0),
            action: "removed".into(),
        });
        let a = advise(&e);
        assert_eq!(rules(&e), ["identification-outliers"]);
        assert!(a[0].text.contains("P17 (removed)"), "{}", a[0].text);
    }

    #[test]
    fn a_simpler_model_far_above_the_floor_draws_use_full() {
        // link6 leaves 600 um against a 17.4 um floor: 34x > 3x.
        let e = Evidence {
            error_model: "link6".into(),
            after_rms_um: Some(600.0),
            predicted_rms_um: Some(590.0),
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["use-full"]);
        assert!(
            a[0].text.contains("leaves 600 µm") && a[0].text.contains("34x"),
            "{}",
            a[0].text
        );
        // Just below 3x the floor (52.2 um) it does not fire.
        let e = Evidence {
            error_model: "link6".into(),
            after_rms_um: Some(52.0),
            predicted_rms_um: Some(50.0),
            ..good()
        };
        assert!(rules(&e).is_empty());
        // The full model far above the floor is a misfit, not a call for `full`.
        let e = Evidence {
            after_rms_um: Some(600.0),
            ..good()
        };
        assert_eq!(rules(&e), ["model-misfit"]);
    }

    #[test]
    fn validated_far_above_predicted_draws_model_misfit() {
        // 30 / 19.5 = 1.54 > 1.3.
        let e = Evidence {
            after_rms_um: Some(30.0),
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["model-misfit"]);
        assert!(
            a[0].text.contains("1.5x the predicted 19.5 µm"),
            "{}",
            a[0].text
        );
        // 25 / 19.5 = 1.28 <= 1.3: silent.
        let e = Evidence {
            after_rms_um: Some(25.0),
            ..good()
        };
        assert!(rules(&e).is_empty());
    }

    #[test]
    fn an_estimated_floor_draws_noise_unknown_and_no_use_full() {
        let e = Evidence {
            error_model: "link6".into(),
            after_rms_um: Some(600.0),
            predicted_rms_um: Some(590.0),
            noise_floor_estimated: true,
            ..good()
        };
        assert_eq!(rules(&e), ["noise-unknown"]);
    }

    /// Judged on the base set, and only where the trade-offs show at the TCP: the demo's
    /// 5.3e8 with an estimate of 6.4 um under a 17.6 um noise floor is silent.
    #[test]
    fn a_high_condition_number_draws_ill_conditioned_where_it_shows() {
        let e = Evidence {
            base_condition: 2e4,
            predicted_estimation_um: Some(20.0),
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["ill-conditioned"]);
        assert!(a[0].text.contains("2.00e4"), "{}", a[0].text);
        assert!(
            a[0].text
                .contains("tau plan --error-model full --target-um 17.4"),
            "{}",
            a[0].text
        );
        let demo = Evidence {
            base_condition: 5.3e8,
            predicted_estimation_um: Some(6.35),
            noise_floor_um: Some(17.6),
            ..good()
        };
        assert!(rules(&demo).is_empty());
        // The raw condition number alone no longer fires it.
        let raw = Evidence {
            condition_number: 5.3e8,
            ..good()
        };
        assert!(rules(&raw).is_empty());
    }

    #[test]
    fn use_full_with_too_few_poses_asks_for_the_poses_first() {
        let e = Evidence {
            error_model: "link6".into(),
            calibration_poses: 5,
            after_rms_um: Some(600.0),
            predicted_rms_um: Some(590.0),
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["use-full"]);
        assert!(
            a[0].text
                .contains("measure at least 5 more calibration poses (full needs 10)"),
            "{}",
            a[0].text
        );
    }

    #[test]
    fn an_identification_estimate_of_the_noise_draws_noise_unknown() {
        let e = Evidence {
            noise_floor_from_estimate: true,
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["noise-unknown"]);
        assert!(a[0].text.contains("the identification's estimate"));
    }

    #[test]
    fn readings_out_of_range_are_named() {
        let e = Evidence {
            out_of_range: vec!["m.csv:7: measurement 6: arm 2 reading 2.1 m".into()],
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["out-of-range"]);
        assert!(a[0].text.contains("m.csv:7"), "{}", a[0].text);
    }

    fn map() -> WorkspaceMap {
        // Two slices of 3 x 2 points; the top slice is above 8.7 um at x 1.5..2, y 0.5.
        WorkspaceMap {
            config: [1, 1, 1],
            x_m: vec![1.0, 1.5, 2.0],
            y_m: vec![0.0, 0.5],
            z_m: vec![1.0, 1.4],
            std_um: vec![
                vec![
                    vec![Some(3.0), Some(4.0), None],
                    vec![Some(5.0), Some(6.0), Some(7.0)],
                ],
                vec![
                    vec![Some(3.0), Some(4.0), None],
                    vec![Some(5.0), Some(12.0), Some(17.4)],
                ],
            ],
            rms_um: 0.0,
            max_um: 17.4,
            points: 10,
        }
    }

    #[test]
    fn thin_regions_are_the_boxes_above_the_target() {
        let r = thin_regions(&map(), 8.7);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].z_m, 1.4);
        assert_eq!(r[0].x_m, [1.5, 2.0]);
        assert_eq!(r[0].y_m, [0.5, 0.5]);
        assert_eq!(r[0].max_um, 17.4);
        assert_eq!(r[0].worst_m, [2.0, 0.5]);
        // 2 of the slice's 5 reached points.
        assert_eq!(r[0].share, 0.4);
    }

    #[test]
    fn a_thin_region_draws_the_poses_to_add() {
        let e = Evidence {
            thin_regions: thin_regions(&map(), 8.7),
            ..good()
        };
        let a = advise(&e);
        assert_eq!(rules(&e), ["thin-region"]);
        // 17.4 is twice the target 8.7: 60 ((2)^2 - 1) = 180 poses.
        assert!(a[0].text.contains("add about 180 poses"), "{}", a[0].text);
        assert!(a[0].text.contains("z = 1.400 m") && a[0].text.contains("x 1.500..2.000 m"));
        assert!(
            a[0].text.contains("on 40 % of the slice")
                && a[0].text.contains("up to 17.4 µm at x 2.000 m, y 0.500 m"),
            "{}",
            a[0].text
        );
    }

    #[test]
    fn poses_to_add_scale_with_the_square_of_the_excess() {
        assert_eq!(poses_to_add(60, 17.4, 8.7), 180);
        // (10 / 8)^2 - 1 = 0.5625; 40 * 0.5625 = 22.5 -> 23.
        assert_eq!(poses_to_add(40, 10.0, 8.0), 23);
        assert_eq!(poses_to_add(40, 8.0, 8.0), 0);
        assert_eq!(poses_to_add(40, 5.0, 8.0), 0);
    }
}
