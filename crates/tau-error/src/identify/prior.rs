//! The prior of a maximum a posteriori identification: each parameter is believed to lie
//! within a standard deviation of its nominal value, by its class (the machine's
//! manufacturing and assembly tolerance), so weakly determined parameters shrink towards
//! nominal instead of being fixed or left free to follow the noise.
//!
//! | class | names | prior standard deviation |
//! |---|---|---|
//! | link length | `link{j}.length`, `L1`, `L2_1`, ... | 2 mm |
//! | joint point | `link{j}.base.*`, `link{j}.platform.*` | 1 mm |
//! | track origin | `track{a}.origin.*` | 1 mm |
//! | track direction | `track{a}.dir.a`, `.b` | 1 mrad |
//! | encoder offset | `track{a}.encoder_offset` | 1 mm |
//! | measurement frame | `frame.x`, ..., `frame.rz` | none (`1 / s_j = 0`) |
//!
//! The measurement frame has no prior: the tracker stands wherever it was set up, and its
//! start (the closed-form registration, [`tau_data::Frame`]) is no belief about where that is,
//! only a point to start from. Its parameters are free as in least squares; the frame
//! convention ([`super::convention`]) still holds the machine-side parameters that would
//! move with it at nominal, so the machine frame stays defined.
//!
//! With whitened data residuals `W r(x)` (unit variance) the estimate minimises
//!
//! ```text
//! sum_i |W_i r_i(x)|^2 + sum_j ((x_j - x_j^nom) / s_j)^2
//! ```
//!
//! over the free parameters: the posterior mode for Gaussian noise and a Gaussian prior
//! `x_j ~ N(x_j^nom, s_j^2)`, whose expected squared error is the least of any estimate when
//! the prior holds. A parameter the data determine well (`std << s_j`) is moved by the prior
//! by a fraction `std^2 / s_j^2` of its deviation; one they hardly see stays near nominal.
//! The covariance is the posterior's, `(J^T J + S^-2)^-1` (times the variance factor).
//!
//! # Scales from the data ([`PriorKind::Estimated`])
//!
//! The documented scales are tolerances: an upper bound on how far a class may be off. On a
//! given machine a class may be much closer to nominal (tracks ground straight, say), and the
//! data say so. With [`PriorKind::Estimated`] each class `c` (one scale `s_c` for all its
//! free parameters) takes the scale that maximises the marginal likelihood (the evidence) of
//! the model linearised at the estimate, `z = B d + e`, `e ~ N(0, I)` (whitened residuals),
//! `d ~ N(0, S)`, `d = x - x^nom` over the free parameters, `B = W J`, `z = B d0 - W r(x0)`:
//!
//! ```text
//! -2 log p(z | s) = min_d (|z - B d|^2 + d^T S^-1 d) + log det S + log det(B^T B + S^-1) + const
//! ```
//!
//! (parameters without a prior, the frame's, have no `S^-1` row and no `log det S` term), over
//! `log s_c` in `[s_doc,c * 1e-3, s_doc,c]`, by coordinate search: a grid of 31 points per
//! decade-triple, then golden section in the best bracket, class by class, sweeps until no
//! scale moves by more than 0.1 % (at most 8). The lower end stands for zero: a class held
//! within 1e-3 of its tolerance (1 um, 1 urad) is held for any data of these machines. The
//! upper end keeps the documented tolerance a bound: the data may shrink a class, not widen
//! it beyond what the machine's drawing allows. Identification alternates this with the
//! fit (scales at the estimate, fit at the scales; see `identify/run.rs`).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The prior standard deviation of parameter `name` (see the module docs), parameter units;
/// infinite (no prior) for the measurement frame's parameters.
pub fn prior_sigma(name: &str) -> f64 {
    if name.starts_with("frame.") {
        f64::INFINITY
    } else if name.ends_with(".length") || name.starts_with('L') {
        2e-3
    } else {
        // Joint points, track origins, encoder offsets (m); track directions (rad).
        1e-3
    }
}

/// Which prior the identification uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PriorKind {
    /// The documented class scales (the table above).
    Documented,
    /// Per-class scales estimated from the data, bounded by the documented ones (the
    /// default: on sessions of 60 poses it is nearer the Bayes limit; docs/calibration.md).
    #[default]
    Estimated,
    /// No prior: least squares on the identifiable base set chosen by rank.
    Off,
}

impl PriorKind {
    /// The name on the command line and in files: `documented`, `estimated` or `off`.
    pub fn as_str(self) -> &'static str {
        match self {
            PriorKind::Documented => "documented",
            PriorKind::Estimated => "estimated",
            PriorKind::Off => "off",
        }
    }
}

impl fmt::Display for PriorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for PriorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "documented" => Ok(PriorKind::Documented),
            "estimated" => Ok(PriorKind::Estimated),
            "off" => Ok(PriorKind::Off),
            other => Err(format!(
                "unknown prior {other:?}; expected documented, estimated or off"
            )),
        }
    }
}

/// A parameter class of the prior: its parameters share one scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PriorClass {
    /// Link lengths.
    Length,
    /// Base joint points.
    BaseJoint,
    /// Platform joint points.
    PlatformJoint,
    /// Track origins.
    TrackOrigin,
    /// Track direction angles.
    TrackDirection,
    /// Encoder offsets.
    EncoderOffset,
    /// Any other parameter with the 1 mm default.
    Other,
}

impl PriorClass {
    /// The class of parameter `name`; `None` for the measurement frame's (no prior).
    pub fn of(name: &str) -> Option<PriorClass> {
        Some(if name.starts_with("frame.") {
            return None;
        } else if name.ends_with(".length") || name.starts_with('L') {
            PriorClass::Length
        } else if name.contains(".base.") {
            PriorClass::BaseJoint
        } else if name.contains(".platform.") {
            PriorClass::PlatformJoint
        } else if name.contains(".origin.") {
            PriorClass::TrackOrigin
        } else if name.contains(".dir.") {
            PriorClass::TrackDirection
        } else if name.ends_with(".encoder_offset") {
            PriorClass::EncoderOffset
        } else {
            PriorClass::Other
        })
    }

    /// The name in files and reports: `length`, `base joint`, ...
    pub fn as_str(self) -> &'static str {
        match self {
            PriorClass::Length => "length",
            PriorClass::BaseJoint => "base joint",
            PriorClass::PlatformJoint => "platform joint",
            PriorClass::TrackOrigin => "track origin",
            PriorClass::TrackDirection => "track direction",
            PriorClass::EncoderOffset => "encoder offset",
            PriorClass::Other => "other",
        }
    }

    /// The unit of the class's parameters and scale: `rad` for directions, else `m`.
    pub fn unit(self) -> &'static str {
        if self == PriorClass::TrackDirection {
            "rad"
        } else {
            "m"
        }
    }
}

/// The scale one class of the prior had in an identification.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PriorScale {
    /// The class (`length`, `base joint`, `platform joint`, `track origin`,
    /// `track direction`, `encoder offset`, `other`).
    pub class: String,
    /// Unit of the scales: `m`, or `rad` for track directions.
    pub unit: String,
    /// The class's free parameters (those the scale applied to).
    pub parameters: usize,
    /// The documented scale (the bound), class units.
    pub documented: f64,
    /// The scale used, class units (the documented one unless estimated).
    pub used: f64,
}

/// A Gaussian prior on every parameter of a model.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Prior {
    /// The prior means (the nominal values), parameter units.
    pub centre: Vec<f64>,
    /// `1 / s_j` per parameter (0: no prior on it).
    pub inv_sigma: Vec<f64>,
}

impl Prior {
    /// The class prior of the parameters `names` about `nominal`.
    pub fn by_class(names: &[String], nominal: &[f64]) -> Prior {
        Prior {
            centre: nominal.to_vec(),
            inv_sigma: names.iter().map(|n| 1.0 / prior_sigma(n)).collect(),
        }
    }

    /// The prior residual of parameter `j` at `x_j`, dimensionless.
    pub fn residual(&self, j: usize, x: f64) -> f64 {
        (x - self.centre[j]) * self.inv_sigma[j]
    }

    /// The class scales of this prior over the free parameters `free` of a model with
    /// parameters `names`, in class order (classes without a free parameter left out).
    pub fn scales(&self, names: &[String], free: &[usize]) -> Vec<PriorScale> {
        let mut out: Vec<(PriorClass, PriorScale)> = Vec::new();
        for &j in free {
            let Some(c) = PriorClass::of(&names[j]) else {
                continue;
            };
            match out.iter_mut().find(|(k, _)| *k == c) {
                Some((_, s)) => s.parameters += 1,
                None => out.push((
                    c,
                    PriorScale {
                        class: c.as_str().to_string(),
                        unit: c.unit().to_string(),
                        parameters: 1,
                        documented: prior_sigma(&names[j]),
                        used: 1.0 / self.inv_sigma[j],
                    },
                )),
            }
        }
        out.sort_by_key(|(c, _)| *c);
        out.into_iter().map(|(_, s)| s).collect()
    }
}

/// The lowest estimated scale as a share of the documented one (see the module docs).
pub const SCALE_FLOOR: f64 = 1e-3;

/// The negative log evidence of the linear model `z = B d + e` (see the module docs) as a
/// function of the prior's inverse scales, from the normal matrix `a = B^T B` and `b = B^T z`
/// over the free parameters: `-b^T (A + S^-1)^-1 b + log det S + log det(A + S^-1)` (the
/// constant `z^T z` left out); `inv_sigma[c] = 0` for a parameter without a prior.
/// `None` when `A + S^-1` is not positive definite.
pub(crate) fn neg_log_evidence(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    inv_sigma: &[f64],
) -> Option<f64> {
    let mut n = a.clone();
    let mut log_det_s = 0.0;
    for (c, &s) in inv_sigma.iter().enumerate() {
        n[(c, c)] += s * s;
        if s > 0.0 {
            log_det_s -= 2.0 * s.ln();
        }
    }
    let ch = n.cholesky()?;
    let log_det_n: f64 = 2.0 * ch.l_dirty().diagonal().iter().map(|v| v.ln()).sum::<f64>();
    let fit = b.dot(&ch.solve(b));
    Some(-fit + log_det_s + log_det_n)
}

/// The class scales that maximise the evidence of the linear model (see the module docs):
/// `a = B^T B`, `b = B^T z` over the free parameters `free` of a model with parameters
/// `names`; `start` the inverse scales of every parameter to start from. Returns the inverse
/// scales of every parameter (those of parameters without a class, or not free, as in
/// `start`).
pub(crate) fn estimate_scales(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    names: &[String],
    free: &[usize],
    start: &[f64],
) -> Vec<f64> {
    let class: Vec<Option<PriorClass>> = free.iter().map(|&j| PriorClass::of(&names[j])).collect();
    let mut classes: Vec<PriorClass> = class.iter().flatten().copied().collect();
    classes.sort();
    classes.dedup();
    // log s per class, from the start's (its first parameter's) scale.
    let doc = |c: PriorClass| {
        let j = free[class.iter().position(|k| *k == Some(c)).unwrap()];
        (prior_sigma(&names[j]), -start[j].ln())
    };
    let mut log_s: Vec<f64> = classes.iter().map(|&c| doc(c).1).collect();
    let inv = |log_s: &[f64]| -> Vec<f64> {
        free.iter()
            .zip(&class)
            .map(|(&j, k)| match k {
                Some(c) => (-log_s[classes.iter().position(|x| x == c).unwrap()]).exp(),
                None => start[j],
            })
            .collect()
    };
    let f = |log_s: &[f64]| neg_log_evidence(a, b, &inv(log_s)).unwrap_or(f64::INFINITY);
    for _sweep in 0..8 {
        let mut moved = 0.0f64;
        for ci in 0..classes.len() {
            let hi = doc(classes[ci]).0.ln();
            let lo = hi + SCALE_FLOOR.ln();
            let at = |v: f64| {
                let mut t = log_s.clone();
                t[ci] = v;
                f(&t)
            };
            const GRID: usize = 31;
            let step = (hi - lo) / (GRID - 1) as f64;
            let values: Vec<f64> = (0..GRID).map(|g| at(lo + step * g as f64)).collect();
            let best = (0..GRID)
                .min_by(|&p, &q| values[p].total_cmp(&values[q]).then(p.cmp(&q)))
                .unwrap();
            // Golden section in the bracket around the best grid point.
            let (mut l, mut h) = (
                lo + step * best.saturating_sub(1) as f64,
                lo + step * (best + 1).min(GRID - 1) as f64,
            );
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut p, mut q) = (h - g * (h - l), l + g * (h - l));
            let (mut fp, mut fq) = (at(p), at(q));
            for _ in 0..40 {
                if fp <= fq {
                    h = q;
                    (q, fq) = (p, fp);
                    p = h - g * (h - l);
                    fp = at(p);
                } else {
                    l = p;
                    (p, fp) = (q, fq);
                    q = l + g * (h - l);
                    fq = at(q);
                }
            }
            let mut v = 0.5 * (l + h);
            // The ends are where the grid put them when the evidence is monotone there.
            if best == 0 && values[0] <= at(v) {
                v = lo;
            } else if best == GRID - 1 && values[GRID - 1] <= at(v) {
                v = hi;
            }
            moved = moved.max((v - log_s[ci]).abs());
            log_s[ci] = v;
        }
        if moved < 1e-3 {
            break;
        }
    }
    let used = inv(&log_s);
    let mut out = start.to_vec();
    for (c, &j) in free.iter().enumerate() {
        out[j] = used[c];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_opt::Stream;

    /// A standard normal draw (Box-Muller).
    fn normal(u: &mut Stream) -> f64 {
        let a = 1.0 - u.uniform();
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * u.uniform()).cos()
    }

    /// `-2 log N(z; 0, I + B S B^T) - z^T z` from the dense covariance of the data.
    fn dense(bm: &DMatrix<f64>, z: &DVector<f64>, sigma: &[f64]) -> f64 {
        let m = bm.nrows();
        let s = DMatrix::from_diagonal(&DVector::from_iterator(
            sigma.len(),
            sigma.iter().map(|v| v * v),
        ));
        let c = DMatrix::identity(m, m) + bm * s * bm.transpose();
        let ch = c.clone().cholesky().unwrap();
        let log_det: f64 = 2.0 * ch.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
        z.dot(&ch.solve(z)) + log_det - z.dot(z)
    }

    /// A linear model of two classes, base joints off by `s_base` and track directions by
    /// `s_dir` (20 parameters each, drawn normal), 120 whitened residuals whose data
    /// standard deviation per parameter is about 20 um (urad).
    fn linear_model(
        seed: u64,
        s_base: f64,
        s_dir: f64,
    ) -> (DMatrix<f64>, DVector<f64>, Vec<String>) {
        let mut u = Stream::chacha8(seed);
        let (m, k) = (120, 40);
        let bm = DMatrix::from_fn(m, k, |_, _| {
            normal(&mut u) * 50.0 / (m as f64).sqrt() / 1e-3
        });
        let d = DVector::from_fn(k, |c, _| {
            normal(&mut u) * if c < 20 { s_base } else { s_dir }
        });
        let e = DVector::from_fn(m, |_, _| normal(&mut u));
        let z = &bm * d + e;
        let names = (0..k)
            .map(|c| {
                if c < 20 {
                    format!("link{}.base.x", c + 1)
                } else {
                    format!("track{}.dir.a", c - 19)
                }
            })
            .collect();
        (bm, z, names)
    }

    /// The evidence from the normal equations is the dense marginal likelihood's, up to the
    /// constant `z^T z`, at any scales.
    #[test]
    fn the_evidence_is_the_dense_marginal_likelihood() {
        for seed in 0..20 {
            let (bm, z, _) = linear_model(seed, 0.5e-3, 0.0);
            let mut u = Stream::chacha8(seed + 100);
            let sigma: Vec<f64> = (0..bm.ncols())
                .map(|_| 1e-3 * 10f64.powf(-3.0 * u.uniform()))
                .collect();
            let inv: Vec<f64> = sigma.iter().map(|s| 1.0 / s).collect();
            let a = bm.transpose() * &bm;
            let b = bm.transpose() * &z;
            let ours = neg_log_evidence(&a, &b, &inv).unwrap();
            let theirs = dense(&bm, &z, &sigma);
            assert!(
                (ours - theirs).abs() < 1e-6 * theirs.abs().max(1.0),
                "seed {seed}: {ours} vs {theirs}"
            );
        }
    }

    /// The estimated scales are the evidence's maximum over the box of scales (checked on a
    /// 31 x 31 grid of the dense likelihood), a class that is exact comes out below the data's
    /// standard deviation of one parameter and a class that is off near its true scale (30
    /// seeded models).
    #[test]
    fn estimated_scales_maximise_the_evidence_and_find_the_exact_class() {
        let (mut low, mut near) = (0, 0);
        for seed in 0..30 {
            let (bm, z, names) = linear_model(seed, 0.4e-3, 0.0);
            let free: Vec<usize> = (0..names.len()).collect();
            let start: Vec<f64> = names.iter().map(|n| 1.0 / prior_sigma(n)).collect();
            let a = bm.transpose() * &bm;
            let b = bm.transpose() * &z;
            let inv = estimate_scales(&a, &b, &names, &free, &start);
            let (s_base, s_dir) = (1.0 / inv[0], 1.0 / inv[20]);
            assert!(inv[..20].iter().all(|v| *v == inv[0]));
            assert!(inv[20..].iter().all(|v| *v == inv[20]));
            for s in [s_base, s_dir] {
                assert!(
                    (1e-6 * (1.0 - 1e-9)..=1e-3 * (1.0 + 1e-9)).contains(&s),
                    "{s}"
                );
            }
            let value = |sb: f64, sd: f64| {
                let sigma: Vec<f64> = (0..40).map(|c| if c < 20 { sb } else { sd }).collect();
                dense(&bm, &z, &sigma)
            };
            let ours = value(s_base, s_dir);
            let mut grid_best = f64::INFINITY;
            for p in 0..31 {
                for q in 0..31 {
                    let sb = 1e-3 * 10f64.powf(-3.0 * p as f64 / 30.0);
                    let sd = 1e-3 * 10f64.powf(-3.0 * q as f64 / 30.0);
                    grid_best = grid_best.min(value(sb, sd));
                }
            }
            assert!(
                ours <= grid_best + 1e-6,
                "seed {seed}: {ours} vs grid {grid_best}"
            );
            // The data see each parameter to about 20 um: the evidence puts an exact class
            // above that only when its 20 squared residuals exceed twice their expectation
            // (chi^2_20 > 40, p = 0.005).
            eprintln!(
                "seed {seed}: base {:.1} um, directions {:.1} urad",
                s_base * 1e6,
                s_dir * 1e6
            );
            low += usize::from(s_dir < 20e-6);
            near += usize::from((s_base / 0.4e-3 - 1.0).abs() < 0.35);
        }
        assert!(low >= 29, "{low} of 30 exact classes below 20 urad");
        assert!(near >= 27, "{near} of 30 scales within 35 % of the truth");
    }

    #[test]
    fn classes_follow_the_names() {
        assert_eq!(prior_sigma("link3.length"), 2e-3);
        assert_eq!(prior_sigma("L2_1"), 2e-3);
        assert_eq!(prior_sigma("link1.base.x"), 1e-3);
        assert_eq!(prior_sigma("track2.dir.b"), 1e-3);
        assert_eq!(prior_sigma("track1.encoder_offset"), 1e-3);
        for name in crate::model::FRAME_PARAM_NAMES {
            assert_eq!(prior_sigma(name), f64::INFINITY, "{name}");
        }
        for (name, class) in [
            ("link3.length", Some(PriorClass::Length)),
            ("L2_1", Some(PriorClass::Length)),
            ("link1.base.x", Some(PriorClass::BaseJoint)),
            ("link6.platform.z", Some(PriorClass::PlatformJoint)),
            ("track2.origin.y", Some(PriorClass::TrackOrigin)),
            ("track3.dir.b", Some(PriorClass::TrackDirection)),
            ("track1.encoder_offset", Some(PriorClass::EncoderOffset)),
            ("frame.rz", None),
        ] {
            assert_eq!(PriorClass::of(name), class, "{name}");
        }
        let p = Prior::by_class(&["frame.x".to_string()], &[0.5]);
        assert_eq!(p.inv_sigma[0], 0.0);
        assert_eq!(p.residual(0, 7.0), 0.0);
        let p = Prior::by_class(&["L1".to_string()], &[1.25]);
        assert!((p.residual(0, 1.254) - 2.0).abs() < 1e-12);
    }
}

#[cfg(test)]
mod files {
    use crate::identify::{IdentifyOptions, PriorKind, identify};
    use crate::model::{ErrorModel, ErrorModelKind};
    use crate::simulate::{Noise, simulate};
    use crate::workspace::{DEFAULT_MAX_CONDITION, Region, random};
    use tau_kin::{Config, Machine};

    /// A result file written before the prior's kind and scales were recorded still reads,
    /// and says which prior it used from `prior`; a new one reads back as written, with the
    /// documented scales as the documented table gives them.
    #[test]
    fn older_result_files_read_and_new_ones_round_trip() {
        let nominal = Machine::links_nominal();
        let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
        let poses = random(
            &nominal,
            &Region::links_default(),
            30,
            Config::THESIS_DEFAULT,
            DEFAULT_MAX_CONDITION,
            3,
        )
        .unwrap();
        let ms = simulate(&nominal, &poses, &Noise::isotropic(10e-6, 1e-6), 4).unwrap();
        for (prior, with) in [
            (PriorKind::Documented, true),
            (PriorKind::Estimated, true),
            (PriorKind::Off, false),
        ] {
            let opts = IdentifyOptions {
                prior,
                ..IdentifyOptions::default()
            };
            let cal = identify(&model, &ms, &opts).unwrap();
            assert_eq!(cal.prior, with);
            assert_eq!(cal.prior_used(), prior);
            let text = serde_json::to_string(&cal).unwrap();
            let back: crate::identify::Calibration = serde_json::from_str(&text).unwrap();
            assert_eq!(back, cal);
            if prior == PriorKind::Documented {
                assert_eq!(cal.prior_scales.len(), 1);
                assert_eq!(cal.prior_scales[0].class, "length");
                assert_eq!(cal.prior_scales[0].parameters, 6);
                assert_eq!(cal.prior_scales[0].used, 2e-3);
            }
            let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
            let map = old.as_object_mut().unwrap();
            assert!(map.remove("prior_kind").is_some());
            assert_eq!(map.remove("prior_scales").is_some(), with);
            let old: crate::identify::Calibration = serde_json::from_value(old).unwrap();
            assert_eq!(old.prior_kind, None);
            assert!(old.prior_scales.is_empty());
            let expect = if with {
                PriorKind::Documented
            } else {
                PriorKind::Off
            };
            assert_eq!(old.prior_used(), expect);
            assert_eq!(old.prior_description("u").is_none(), with);
        }
    }

    #[test]
    fn prior_names_parse_and_print_alike() {
        for k in [PriorKind::Documented, PriorKind::Estimated, PriorKind::Off] {
            assert_eq!(k.as_str().parse::<PriorKind>().unwrap(), k);
            assert_eq!(
                serde_json::to_string(&k).unwrap(),
                format!("\"{}\"", k.as_str())
            );
        }
        let e = "flat".parse::<PriorKind>().unwrap_err();
        assert!(e.contains("expected documented, estimated or off"), "{e}");
    }
}
