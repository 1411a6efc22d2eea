//! Good enough? The validated accuracy held against the user's tolerance (`--tolerance-um`).
//!
//! # The interval of the RMS
//!
//! The validation's errors `e_i` (3-D, `N` poses, the gross shots left out) give
//! `RMS^2 = sum_i |e_i|^2 / N`. With each axis's errors independent and normal of variance
//! `s_a^2`, `N RMS^2` is a sum of three scaled chi-square(N) variables; by Satterthwaite's
//! approximation it is `c chi2(nu)` with the effective degrees of freedom
//!
//! ```text
//! nu = N (m_x + m_y + m_z)^2 / (m_x^2 + m_y^2 + m_z^2),   m_a = per-axis mean square
//! ```
//!
//! (`3N` when the axes are alike, `N` when one axis carries all the error). The two-sided
//! [`CONFIDENCE`] interval of the RMS the machine shows on poses like these is
//!
//! ```text
//! RMS sqrt(nu / chi2_{(1+L)/2}(nu))  <=  RMS_true  <=  RMS sqrt(nu / chi2_{(1-L)/2}(nu))
//! ```
//!
//! # The verdict
//!
//! - **meets T**: the interval's upper end is at most `T`;
//! - **does not meet T**: its lower end is above `T`;
//! - **cannot tell**: `T` lies inside the interval (more validation poses narrow it: its
//!   relative half-width is about `1.96 / sqrt(2 nu)`), or there is no validation set.
//!
//! The figure held against `T` is what the tracker shows, its noise included: a conservative
//! answer. The machine's own error with the tracker's noise taken out,
//! `sqrt(RMS^2 - floor^2)` with the noise floor of these shots, is given beside, with the
//! interval's ends treated alike (zero where the noise explains all of it).

pub use super::evidence::DEFAULT_TOLERANCE_UM;
use super::evidence::{Evidence, FlaggedPose};
use super::stats::chi2_quantile;
use super::verdict::um;
use serde::{Deserialize, Serialize};

/// The level of the interval of the RMS.
pub const CONFIDENCE: f64 = 0.95;

/// A validated RMS with its confidence interval (see the module docs), micrometres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RmsInterval {
    /// The RMS measured.
    pub rms_um: f64,
    /// The interval's lower end.
    pub lo_um: f64,
    /// The interval's upper end.
    pub hi_um: f64,
    /// The poses it is measured on.
    pub poses: usize,
    /// The effective degrees of freedom `nu`.
    pub dof: f64,
}

/// The effective degrees of freedom of a 3-D RMS from its per-axis RMS on `poses` poses (see
/// the module docs); `3 poses` when every axis is zero.
pub fn effective_dof(per_axis_rms_um: [f64; 3], poses: usize) -> f64 {
    let m = per_axis_rms_um.map(|r| r * r);
    let (sum, squares): (f64, f64) = (m.iter().sum(), m.iter().map(|v| v * v).sum());
    if squares > 0.0 {
        poses as f64 * sum * sum / squares
    } else {
        3.0 * poses as f64
    }
}

/// The [`CONFIDENCE`] interval of an RMS on `poses` poses with its per-axis RMS (see the
/// module docs); `None` without poses.
pub fn rms_interval(rms_um: f64, per_axis_rms_um: [f64; 3], poses: usize) -> Option<RmsInterval> {
    if poses == 0 || !rms_um.is_finite() {
        return None;
    }
    let nu = effective_dof(per_axis_rms_um, poses);
    let tail = (1.0 - CONFIDENCE) / 2.0;
    Some(RmsInterval {
        rms_um,
        lo_um: rms_um * (nu / chi2_quantile(1.0 - tail, nu)).sqrt(),
        hi_um: rms_um * (nu / chi2_quantile(tail, nu)).sqrt(),
        poses,
        dof: nu,
    })
}

/// The answer to "is it good enough".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fitness {
    /// The whole interval is within the tolerance.
    Meets,
    /// The whole interval is above it.
    DoesNotMeet,
    /// The tolerance is inside the interval, or nothing was validated.
    CannotTell,
}

impl Fitness {
    /// `meets`, `does-not-meet`, `cannot-tell`.
    pub fn as_str(self) -> &'static str {
        match self {
            Fitness::Meets => "meets",
            Fitness::DoesNotMeet => "does-not-meet",
            Fitness::CannotTell => "cannot-tell",
        }
    }
}

/// The verdict against the tolerance (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitnessVerdict {
    /// The answer.
    pub fitness: Fitness,
    /// The tolerance, micrometres RMS.
    pub tolerance_um: f64,
    /// Whether it is the default ([`DEFAULT_TOLERANCE_UM`]).
    pub tolerance_is_default: bool,
    /// The validated RMS without the gross shots, with its interval.
    pub interval: Option<RmsInterval>,
    /// The machine's own error (the tracker's noise taken out): value, lower, upper end.
    pub machine_um: Option<[f64; 3]>,
    /// The gross validation shots left out of the figures.
    pub left_out: Vec<FlaggedPose>,
    /// The answer in a few words (`Meets 25 µm RMS`).
    pub answer: String,
    /// The answer in one line, with its figures.
    pub headline: String,
    /// The figures of the answer (the headline without the answer), for the line under it.
    pub figures: String,
    /// The figures behind it: the interval, the machine's own error, what was left out.
    pub detail: String,
}

/// The tolerance as the page names it.
fn tolerance_text(e: &Evidence) -> String {
    format!(
        "{} µm RMS{}",
        e.tolerance_um,
        if e.tolerance_is_default {
            " (the default; set it with --tolerance-um)"
        } else {
            ""
        }
    )
}

/// The verdict of `e` against its tolerance (see the module docs).
pub fn fitness(e: &Evidence) -> FitnessVerdict {
    let t = e.tolerance_um;
    let interval = e
        .clean
        .as_ref()
        .and_then(|c| rms_interval(c.rms_um, c.per_axis_rms_um, c.poses));
    let Some(i) = interval else {
        return FitnessVerdict {
            fitness: Fitness::CannotTell,
            tolerance_um: t,
            tolerance_is_default: e.tolerance_is_default,
            interval: None,
            machine_um: None,
            left_out: Vec::new(),
            answer: format!("Cannot tell whether it meets {} µm RMS", t),
            figures: "no separate validation set was measured".to_string(),
            headline: format!(
                "Cannot tell whether it meets {}: no separate validation set was measured",
                tolerance_text(e)
            ),
            detail: "Measure at least 20 validation poses and run again with --validation."
                .to_string(),
        };
    };
    let fitness = if i.hi_um <= t {
        Fitness::Meets
    } else if i.lo_um > t {
        Fitness::DoesNotMeet
    } else {
        Fitness::CannotTell
    };
    let machine_um = e
        .noise_floor_um
        .map(|f| [i.rms_um, i.lo_um, i.hi_um].map(|v| (v * v - f * f).max(0.0).sqrt()));
    let pct = (CONFIDENCE * 100.0).round();
    let verb = match fitness {
        Fitness::Meets => "Meets",
        Fitness::DoesNotMeet => "Does not meet",
        Fitness::CannotTell => "Cannot tell whether it meets",
    };
    let answer = format!("{verb} {t} µm RMS");
    let mut figures = format!(
        "validated {} µm RMS ({pct} % interval {} to {} µm) on {} poses",
        um(i.rms_um),
        um(i.lo_um),
        um(i.hi_um),
        i.poses
    );
    let n_out = e.validation_outliers.len();
    if n_out > 0 {
        figures += &format!(
            ", {n_out} gross shot{} left out",
            if n_out == 1 { "" } else { "s" }
        );
    }
    let headline = format!("{verb} {}: {figures}", tolerance_text(e));
    if e.tolerance_is_default {
        figures += "; the tolerance is the default: set it with --tolerance-um";
    }
    let mut detail = match fitness {
        Fitness::Meets => format!("The whole {pct} % interval of the RMS is within {} µm.", t),
        Fitness::DoesNotMeet => format!("The whole {pct} % interval of the RMS is above {} µm.", t),
        Fitness::CannotTell => format!(
            "{} µm lies inside the {pct} % interval of the RMS; more validation poses narrow it \
             (its half-width falls as 1 / sqrt(poses)).",
            t
        ),
    };
    if let (Some(m), Some(f)) = (machine_um, e.noise_floor_um) {
        detail += &format!(
            " Without the tracker's noise ({} µm RMS on these shots, {}), the machine's own \
             error is {} µm RMS ({pct} % interval {} to {} µm).",
            um(f),
            e.noise_source,
            um(m[0]),
            um(m[1]),
            um(m[2])
        );
        if f >= t {
            detail += &format!(
                " The noise alone exceeds {} µm: this tracker cannot show that tolerance.",
                t
            );
        }
    }
    if n_out > 0 {
        detail += &format!(
            " Left out as gross shots (validate's test): {}.",
            e.validation_outliers
                .iter()
                .map(|o| format!("{} ({} µm)", o.label, um(o.error_um)))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    FitnessVerdict {
        fitness,
        tolerance_um: t,
        tolerance_is_default: e.tolerance_is_default,
        interval: Some(i),
        machine_um,
        left_out: e.validation_outliers.clone(),
        answer,
        headline,
        figures,
        detail,
    }
}

#[cfg(test)]
mod tests {
    use super::super::evidence::CleanFigures;
    use super::*;

    fn evidence(rms_um: f64, poses: usize, tolerance_um: f64) -> Evidence {
        Evidence {
            error_model: "full".into(),
            validation_poses: poses,
            clean: Some(CleanFigures {
                poses,
                rms_um,
                max_um: 2.0 * rms_um,
                per_axis_rms_um: [rms_um / 3f64.sqrt(); 3],
            }),
            noise_floor_um: Some(17.6),
            noise_source: "from the noise given".into(),
            tolerance_um,
            ..Evidence::default()
        }
    }

    /// Alike axes on 40 poses: 120 degrees of freedom, and the interval from the printed
    /// table's chi2(120) quantiles 91.573 (2.5 %) and 152.211 (97.5 %).
    #[test]
    fn the_interval_is_the_tables_on_three_n_degrees_of_freedom() {
        let i = rms_interval(20.28, [20.28 / 3f64.sqrt(); 3], 40).unwrap();
        assert!((i.dof - 120.0).abs() < 1e-9);
        let lo = 20.28 * (120.0f64 / 152.211).sqrt();
        let hi = 20.28 * (120.0f64 / 91.573).sqrt();
        assert!(
            (i.lo_um - lo).abs() < 1e-3 && (i.hi_um - hi).abs() < 1e-3,
            "{i:?}"
        );
        // One axis with all the error: N degrees of freedom; two equal axes: 2N.
        assert!((effective_dof([0.0, 5.0, 0.0], 40) - 40.0).abs() < 1e-12);
        assert!((effective_dof([3.0, 0.0, 3.0], 40) - 80.0).abs() < 1e-12);
    }

    /// The interval covers the true RMS in about 95 % of seeded simulated validations with
    /// unequal axes (1000 cases of 25 poses; the count of a true 95 % lies within 930..970
    /// with probability 0.9999).
    #[test]
    fn the_interval_covers_the_true_rms_at_its_level() {
        let mut state: u64 = 0x5eed_2026;
        let mut uniform = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut normal = move || {
            let (u, v) = (uniform().max(1e-300), uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        };
        let sigma = [12.0, 6.0, 3.0];
        let truth = sigma.iter().map(|s| s * s).sum::<f64>().sqrt();
        let (mut covered, cases, poses) = (0, 1000, 25);
        for _ in 0..cases {
            let mut sq = [0.0; 3];
            for _ in 0..poses {
                for a in 0..3 {
                    let e = sigma[a] * normal();
                    sq[a] += e * e;
                }
            }
            let per_axis = sq.map(|s| (s / poses as f64).sqrt());
            let rms = (sq.iter().sum::<f64>() / poses as f64).sqrt();
            let i = rms_interval(rms, per_axis, poses).unwrap();
            covered += usize::from(i.lo_um <= truth && truth <= i.hi_um);
        }
        assert!((930..=970).contains(&covered), "{covered} of {cases}");
    }

    #[test]
    fn the_verdict_follows_the_interval() {
        // 20.28 um on 40 poses: 95 % interval 18.0 to 23.2 um.
        for (t, want) in [
            (25.0, Fitness::Meets),
            (15.0, Fitness::DoesNotMeet),
            (19.0, Fitness::CannotTell),
            (23.0, Fitness::CannotTell),
            (18.1, Fitness::CannotTell),
            (17.9, Fitness::DoesNotMeet),
        ] {
            let v = fitness(&evidence(20.28, 40, t));
            assert_eq!(v.fitness, want, "{t}: {}", v.headline);
        }
        let v = fitness(&evidence(20.28, 40, 25.0));
        assert!(
            v.headline.starts_with(
                "Meets 25 µm RMS: validated 20.3 µm RMS (95 % interval 18.0 to 23.2 µm) on 40 \
                 poses"
            ),
            "{}",
            v.headline
        );
        // The machine's own error: sqrt(20.28^2 - 17.6^2) = 10.08 um.
        let m = v.machine_um.unwrap();
        assert!((m[0] - (20.28f64.powi(2) - 17.6f64.powi(2)).sqrt()).abs() < 1e-9);
        assert!(
            v.detail.contains("machine's own error is 10.1 µm RMS"),
            "{}",
            v.detail
        );
        // No validation: cannot tell, and the default is named as one.
        let mut none = evidence(20.0, 0, DEFAULT_TOLERANCE_UM);
        none.clean = None;
        none.tolerance_is_default = true;
        let v = fitness(&none);
        assert_eq!(v.fitness, Fitness::CannotTell);
        assert!(
            v.headline
                .contains("(the default; set it with --tolerance-um)")
        );
    }
}
