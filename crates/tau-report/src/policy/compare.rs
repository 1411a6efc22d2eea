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
//!
//! # Frames
//!
//! The validation shots are in their session's tracker frame. Machine `a` on `b`'s set is
//! validated twice: with `a`'s own tracker frame (right when the tracker stood where it stood
//! for `a`: one session, or the same set), and with a frame fitted to the set
//! ([`tau_error::fit_frame`], six parameters taken from the set: right when the tracker
//! moved, a little optimistic). The `frame.*` parameters are corrections of each run's own
//! starting registration, so they are not compared as parameters; the two frames are
//! compared as rigid motions instead: `D = T_b T_a^-1` (machine frame of `a` to that of `b`
//! for one tracker point), its angle and the displacement `D(c) - c` at the middle `c` of the
//! workspace map, with standard deviations from the two frames' covariances (propagated by
//! central differences; the frames' estimates are independent).

use serde::{Deserialize, Serialize};
use tau_kin::{AngleReading, Machine, Vec3};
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
    /// RMS, max (micrometres) and poses with a frame fitted to the set.
    pub registered: Option<(f64, f64, usize)>,
    /// Why there are no figures.
    pub note: Option<String>,
}

/// The difference of the two tracker frames as a rigid motion (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameChange {
    /// The point the displacement is taken at (the middle of the workspace), metres.
    pub at_m: [f64; 3],
    /// `|D(c) - c|`, micrometres.
    pub displacement_um: f64,
    /// Its standard deviation, micrometres (`None` without both covariances).
    pub displacement_std_um: Option<f64>,
    /// The angle of `D`'s rotation, microradians.
    pub angle_urad: f64,
    /// Its standard deviation, microradians.
    pub angle_std_urad: Option<f64>,
}

impl FrameChange {
    /// The larger of the two significances (`|value| / std`), if known.
    pub fn significance(&self) -> Option<f64> {
        match (self.displacement_std_um, self.angle_std_urad) {
            (Some(d), Some(a)) if d > 0.0 && a > 0.0 => {
                Some((self.displacement_um / d).max(self.angle_urad / a))
            }
            _ => None,
        }
    }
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
    /// The two tracker frames compared, when both runs estimated one.
    pub frame: Option<FrameChange>,
    /// What the reader must know: different models, parameters fixed in one run only.
    pub warnings: Vec<String>,
    /// The comparison in one line.
    pub verdict: String,
}

/// The angle of a rotation matrix, radians.
fn angle_of(r: &tau_kin::Mat3) -> f64 {
    ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// `(D(c) - c, rotation vector of D)` for frames `fa`, `fb` corrected by `ca`, `cb`.
fn difference(
    fa: &tau_data::Frame,
    ca: &[f64; 6],
    fb: &tau_data::Frame,
    cb: &[f64; 6],
    c: &Vec3,
) -> [f64; 6] {
    let a = fa.corrected(ca);
    let b = fb.corrected(cb);
    let d = b.compose(&a.inverse());
    let moved = d.to_machine(c) - c;
    let r = d.rotation;
    let th = angle_of(&r);
    let axis = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let w = if th > 1e-12 {
        axis * (th / (2.0 * th.sin()))
    } else {
        axis * 0.5
    };
    [moved.x, moved.y, moved.z, w.x, w.y, w.z]
}

/// The two frames compared at `c` (see the module docs).
pub fn frame_change(a: &tau_data::FrameFile, b: &tau_data::FrameFile, c: [f64; 3]) -> FrameChange {
    let (fa, fb) = (a.frame(), b.frame());
    let base = |f: &tau_data::Frame| {
        [
            f.translation.x,
            f.translation.y,
            f.translation.z,
            0.0,
            0.0,
            0.0,
        ]
    };
    let (ca, cb) = (base(&fa), base(&fb));
    let at = Vec3::new(c[0], c[1], c[2]);
    let v = difference(&fa, &ca, &fb, &cb, &at);
    let disp = Vec3::new(v[0], v[1], v[2]);
    let rot = Vec3::new(v[3], v[4], v[5]);
    // Covariance of v: J_a C_a J_a^T + J_b C_b J_b^T, J by central differences (steps of
    // 1 um and 1 urad alike, far inside the linear range of both).
    let cov = match (a.covariance, b.covariance) {
        (Some(sa), Some(sb)) => {
            let mut total = [[0.0f64; 6]; 6];
            for (which, cov) in [(0usize, sa), (1, sb)] {
                let mut jac = [[0.0f64; 6]; 6];
                for k in 0..6 {
                    let h = 1e-6;
                    let (mut up, mut down) = if which == 0 { (ca, ca) } else { (cb, cb) };
                    up[k] += h;
                    down[k] -= h;
                    let (vu, vd) = if which == 0 {
                        (
                            difference(&fa, &up, &fb, &cb, &at),
                            difference(&fa, &down, &fb, &cb, &at),
                        )
                    } else {
                        (
                            difference(&fa, &ca, &fb, &up, &at),
                            difference(&fa, &ca, &fb, &down, &at),
                        )
                    };
                    for r in 0..6 {
                        jac[r][k] = (vu[r] - vd[r]) / (2.0 * h);
                    }
                }
                for i in 0..6 {
                    for j in 0..6 {
                        let mut sum = 0.0;
                        for k in 0..6 {
                            for l in 0..6 {
                                sum += jac[i][k] * cov[k][l] * jac[j][l];
                            }
                        }
                        total[i][j] += sum;
                    }
                }
            }
            Some(total)
        }
        _ => None,
    };
    // The std of a length along its own direction: sqrt(u^T C u).
    let along = |v: &Vec3, off: usize, cov: &[[f64; 6]; 6]| {
        let n = v.norm();
        let u = if n > 0.0 {
            v / n
        } else {
            Vec3::new(1.0, 0.0, 0.0)
        };
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += u[i] * cov[off + i][off + j] * u[j];
            }
        }
        s.max(0.0).sqrt()
    };
    FrameChange {
        at_m: c,
        displacement_um: disp.norm() * 1e6,
        displacement_std_um: cov.as_ref().map(|c| along(&disp, 0, c) * 1e6),
        angle_urad: rot.norm() * 1e6,
        angle_std_urad: cov.as_ref().map(|c| along(&rot, 3, c) * 1e6),
    }
}

/// The middle of a result's workspace map, metres (the origin without one).
fn middle(r: &ResultFile) -> [f64; 3] {
    let mid = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        _ => 0.0,
    };
    r.accuracy
        .as_ref()
        .and_then(|a| a.workspace.as_ref())
        .map_or([0.0; 3], |m| [mid(&m.x_m), mid(&m.y_m), mid(&m.z_m)])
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
        registered: None,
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
    let machine: Machine = match parse_geometry(&geometry, AngleReading::Radians) {
        Ok(g) => g.machine,
        Err(e) => return fail(format!("{}'s calibrated geometry: {e}", names[0])),
    };
    let ms: Result<Vec<_>, _> = set.iter().map(|m| m.to_measurement()).collect();
    let ms = match ms {
        Ok(ms) => ms,
        Err(e) => return fail(format!("{}'s validation measurements: {e}", names[1])),
    };
    // The set is in its session's tracker frame when that run estimated one; the machine's
    // own frame maps it (the same tracker set-up), else the set's run's frame.
    let frame = machine_of.frame.as_ref().or(set_of.frame.as_ref());
    let own = match (frame, set_of.frame.is_some()) {
        (Some(f), true) => f.frame().map_measurements(&ms),
        _ => ms.clone(),
    };
    let registered = tau_error::fit_frame(&machine, &ms)
        .ok()
        .map(|f| f.frame.frame().map_measurements(&ms))
        .and_then(|m| validate(&machine, &m).ok())
        .map(|v| (v.rms_um, v.max_um, v.poses));
    match validate(&machine, &own) {
        Ok(v) => CrossValidation {
            label: label.to_string(),
            figures: Some((v.rms_um, v.max_um, v.poses)),
            own_rms_um,
            registered,
            note: None,
        },
        Err(e) => CrossValidation {
            registered,
            ..fail(e.to_string())
        },
    }
}

/// Compares `a` and `b`, named `names` in the texts (see the module docs).
pub fn compare(a: &ResultFile, b: &ResultFile, names: [&str; 2]) -> Comparison {
    let estimated = |r: &ResultFile| -> Vec<(String, String, f64, f64)> {
        r.calibration
            .parameters
            .iter()
            .filter(|p| !p.fixed && !p.name.starts_with("frame."))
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
    let significant: Vec<String> = sig.iter().map(|p| p.name.clone()).collect();
    // Significant rows first (most significant first), then the rest in a's order.
    let mut rows: Vec<ParameterChange> = sig.into_iter().cloned().collect();
    rows.extend(
        parameters
            .iter()
            .filter(|p| p.significance <= SIGNIFICANT_SIGMAS || p.significance.is_nan())
            .cloned(),
    );
    let models = [
        a.calibration.error_model.as_str().to_string(),
        b.calibration.error_model.as_str().to_string(),
    ];
    let mut warnings = Vec::new();
    if models[0] != models[1] {
        warnings.push(format!(
            "different error models ({} and {}): a simpler model's parameters take up the errors \
             it leaves out, so their changes show what it absorbs, not a change of the machine",
            models[0], models[1]
        ));
    }
    let fixed = |r: &ResultFile| -> Vec<String> {
        r.calibration
            .parameters
            .iter()
            .filter(|p| p.fixed)
            .map(|p| p.name.clone())
            .collect()
    };
    let (fa, fb) = (fixed(a), fixed(b));
    let only_a: Vec<&String> = fa.iter().filter(|n| !fb.contains(n)).collect();
    let only_b: Vec<&String> = fb.iter().filter(|n| !fa.contains(n)).collect();
    if models[0] == models[1] && (!only_a.is_empty() || !only_b.is_empty()) {
        let list = |v: &[&String]| {
            let shown: Vec<&str> = v.iter().take(5).map(|s| s.as_str()).collect();
            let more = v.len().saturating_sub(5);
            if more > 0 {
                format!("{} and {more} more", shown.join(", "))
            } else {
                shown.join(", ")
            }
        };
        warnings.push(format!(
            "the runs fixed different parameters (fixed in {} only: {}; in {} only: {}): the \
             estimated parameters then take up different combinations, and their changes are \
             not of one quantity",
            names[0],
            if only_a.is_empty() {
                "none".to_string()
            } else {
                list(&only_a)
            },
            names[1],
            if only_b.is_empty() {
                "none".to_string()
            } else {
                list(&only_b)
            }
        ));
    }
    let frame = match (&a.frame, &b.frame) {
        (Some(x), Some(y)) => Some(frame_change(x, y, middle(a))),
        _ => None,
    };
    let frame_moved = frame
        .as_ref()
        .and_then(FrameChange::significance)
        .is_some_and(|s| s > SIGNIFICANT_SIGMAS);
    let mut verdict = if significant.is_empty() {
        format!(
            "No parameter changed by more than {SIGNIFICANT_SIGMAS} standard deviations ({} \
             compared)",
            rows.len()
        )
    } else {
        format!(
            "{} of {} parameters changed by more than {SIGNIFICANT_SIGMAS} standard deviations: \
             {}",
            significant.len(),
            rows.len(),
            significant.join(", ")
        )
    };
    if let Some(f) = &frame {
        verdict += &format!(
            "; the tracker frames differ by {} and {} µrad{}",
            super::verdict::length(f.displacement_um),
            super::verdict::um(f.angle_urad),
            if frame_moved {
                " (significant: the tracker moved between the runs, or the models place the \
                 machine frame differently)"
            } else {
                " (within their uncertainty)"
            }
        );
    }
    verdict += ".";
    Comparison {
        error_models: models,
        significant,
        parameters: rows,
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
        frame,
        warnings,
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_data::{Frame, FrameFile};

    /// A frame turned by `angle` about z and moved by `t`: the difference of two such frames
    /// is the closed form `R_z(b - a)`, displacement `R_d c + t_d - c`.
    #[test]
    fn the_frame_difference_is_the_closed_form_rigid_motion() {
        let fa = Frame::from_rpy(0.0, 0.0, 0.3, Vec3::new(1.0, 2.0, 0.5));
        let fb = Frame::from_rpy(0.0, 0.0, 0.3 + 2e-4, Vec3::new(1.0 + 5e-5, 2.0, 0.5));
        let cov = {
            let mut c = [[0.0; 6]; 6];
            for (k, row) in c.iter_mut().enumerate() {
                row[k] = 1e-10;
            }
            c
        };
        let c = [1.4, 0.15, 1.15];
        let d = frame_change(
            &FrameFile::new(&fa, Some(cov)),
            &FrameFile::new(&fb, Some(cov)),
            c,
        );
        // D = T_b T_a^-1: rotation R_z(2e-4), t_d = t_b - R_d t_a.
        let rd = Frame::from_rpy(0.0, 0.0, 2e-4, Vec3::zeros()).rotation;
        let ta = Vec3::new(1.0, 2.0, 0.5);
        let tb = Vec3::new(1.0 + 5e-5, 2.0, 0.5);
        let p = Vec3::new(c[0], c[1], c[2]);
        let want = rd * p + (tb - rd * ta) - p;
        assert!(
            (d.displacement_um - want.norm() * 1e6).abs() < 1e-6,
            "{d:?}"
        );
        assert!((d.angle_urad - 200.0).abs() < 1e-6, "{d:?}");
        // The angle's std: about z, the sum of the two frames' variances (1e-10 rad^2 each):
        // sqrt(2e-10) rad = 14.14 urad.
        assert!(
            (d.angle_std_urad.unwrap() - 2e-10f64.sqrt() * 1e6).abs() < 0.01,
            "{d:?}"
        );
        // Identical frames differ by nothing.
        let same = frame_change(
            &FrameFile::new(&fa, Some(cov)),
            &FrameFile::new(&fa, Some(cov)),
            c,
        );
        assert!(
            same.displacement_um < 1e-6 && same.angle_urad < 1e-6,
            "{same:?}"
        );
    }
}
