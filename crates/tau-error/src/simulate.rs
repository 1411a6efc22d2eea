//! Simulated measurements of a known machine, with tracker and encoder noise.
//!
//! For each commanded pose (TCP `t`, configuration `c`) of the true machine:
//!
//! ```text
//! q          = IK_true(t, c)                                   true cart positions, metres
//! t_measured = t + sigma_t(t) * (n1, n2, n3)                   tracker
//! q_measured = quantise(q + e + sigma_q * (n4, n5, n6))        encoders, e = encoder offsets
//! quantise(v) = resolution * round(v / resolution)             (no rounding at resolution 0)
//! ```
//!
//! with `n_k` independent standard normal numbers and the tracker sigma either constant
//! (isotropic) or growing with the distance from the tracker as a tracker's specification
//! states it: `sigma_t = a + b * |t - tracker|`. The normals come from the uniforms of
//! [`tau_opt::Stream::chacha8`]`(seed)` by the Box-Muller transform, six per pose in pose
//! order, so the result depends on the seed only. The normals are drawn one pose after the
//! other and the kinematics run in parallel, so the result does not depend on the number of
//! threads.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::{Measurement, PoseSpec};
use tau_kin::{KinError, Machine, Point, Vec3};
use tau_opt::Stream;

/// Why a simulation cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimulateError {
    /// A noise setting is negative or not finite.
    #[error("noise setting `{field}` = {value} {reason}")]
    InvalidNoise {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The true machine cannot reach a pose, or only with a cart outside its track's range.
    #[error("pose {index} at {tcp}: {source}")]
    Unreachable {
        /// The pose, 1-based.
        index: usize,
        /// Its TCP position, metres.
        tcp: Point,
        /// Why.
        source: KinError,
    },
}

/// Noise of the tracker's TCP measurement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum TrackerNoise {
    /// The same standard deviation on each axis, metres.
    Isotropic {
        /// Standard deviation per axis, metres.
        sigma: f64,
    },
    /// `sigma = a + b * |t - tracker|` per axis (a tracker specification's form).
    Distance {
        /// Constant part, metres.
        a: f64,
        /// Growth with distance, metres per metre.
        b: f64,
        /// Tracker position, metres.
        tracker: [f64; 3],
    },
}

/// A laser tracker's maximum permissible error as its data sheet states it (ASME B89.4.19
/// form): `MPE(d) = a + b d`, micrometres, `d` the distance from the tracker in metres;
/// written `15um+6um/m` (`--tracker-mpe`). The data sheet's MPE is taken as twice the standard
/// deviation of each coordinate: `sigma(d) = MPE(d) / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerMpe {
    /// The constant part, micrometres.
    pub a_um: f64,
    /// The growth with distance, micrometres per metre.
    pub b_um_per_m: f64,
}

/// The form [`TrackerMpe`] is written in.
pub const TRACKER_MPE_FORM: &str = "A um + B um/m, e.g. 15um+6um/m (or 15um for a constant MPE)";

impl TrackerMpe {
    /// The tracker's noise standing at `p` (metres): `sigma = MPE / 2` per axis.
    pub fn tracker_at(&self, p: &Vec3) -> TrackerNoise {
        TrackerNoise::Distance {
            a: self.a_um * 0.5e-6,
            b: self.b_um_per_m * 0.5e-6,
            tracker: [p.x, p.y, p.z],
        }
    }

    /// The tracker's noise standing at the origin of the frame the TCPs are given in (its
    /// own), with encoder noise `encoder_sigma_um`.
    pub fn noise(&self, encoder_sigma_um: f64) -> Noise {
        Noise {
            tracker: self.tracker_at(&Vec3::zeros()),
            encoder: EncoderNoise {
                sigma: encoder_sigma_um * 1e-6,
                resolution: 0.0,
            },
        }
    }
}

impl std::fmt::Display for TrackerMpe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}um+{}um/m", self.a_um, self.b_um_per_m)
    }
}

impl std::str::FromStr for TrackerMpe {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |why: &str| format!("tracker MPE {s:?}: {why}; expected {TRACKER_MPE_FORM}");
        let text: String = s.chars().filter(|c| !c.is_whitespace()).collect();
        let (a, b) = match text.split_once('+') {
            Some((a, b)) => (a, Some(b)),
            None => (text.as_str(), None),
        };
        let number = |part: &str, unit: &str| -> Result<f64, String> {
            let Some(v) = part.strip_suffix(unit) else {
                return Err(bad(&format!("{part:?} does not end in {unit}")));
            };
            match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
                _ => Err(bad(&format!("{v:?} is not a number at least 0"))),
            }
        };
        let a_um = number(a, "um")?;
        let b_um_per_m = match b {
            Some(b) => number(b, "um/m")?,
            None => 0.0,
        };
        if a_um == 0.0 && b_um_per_m == 0.0 {
            return Err(bad("a tracker without error cannot weight the residuals"));
        }
        Ok(TrackerMpe { a_um, b_um_per_m })
    }
}

/// Noise of the encoder readings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EncoderNoise {
    /// Standard deviation of the reading, metres.
    pub sigma: f64,
    /// Resolution the reading is rounded to, metres (0: no rounding).
    pub resolution: f64,
}

/// The noise of a measurement: tracker and encoders.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    /// Tracker noise.
    pub tracker: TrackerNoise,
    /// Encoder noise.
    pub encoder: EncoderNoise,
}

impl Noise {
    /// No noise at all.
    pub fn none() -> Noise {
        Noise::isotropic(0.0, 0.0)
    }

    /// Isotropic tracker noise and encoder noise without rounding, standard deviations in
    /// metres.
    pub fn isotropic(tracker_sigma: f64, encoder_sigma: f64) -> Noise {
        Noise {
            tracker: TrackerNoise::Isotropic {
                sigma: tracker_sigma,
            },
            encoder: EncoderNoise {
                sigma: encoder_sigma,
                resolution: 0.0,
            },
        }
    }

    /// The same noise with a distance-dependent tracker standing at `p` (metres, in the
    /// frame the TCPs are then given in); isotropic tracker noise is unchanged.
    pub fn with_tracker_at(self, p: &Vec3) -> Noise {
        let mut n = self;
        if let TrackerNoise::Distance { a, b, .. } = n.tracker {
            n.tracker = TrackerNoise::Distance {
                a,
                b,
                tracker: [p.x, p.y, p.z],
            };
        }
        n
    }

    /// Isotropic tracker noise, encoder noise and the encoder resolution as a user states
    /// them, micrometres, in metres.
    pub fn from_um(tracker_sigma_um: f64, encoder_sigma_um: f64, resolution_um: f64) -> Noise {
        let mut n = Noise::isotropic(tracker_sigma_um * 1e-6, encoder_sigma_um * 1e-6);
        n.encoder.resolution = resolution_um * 1e-6;
        n
    }

    /// Checks that every setting is finite and not negative.
    pub fn validate(&self) -> Result<(), SimulateError> {
        let mut fields: Vec<(&'static str, f64)> = vec![
            ("encoder.sigma", self.encoder.sigma),
            ("encoder.resolution", self.encoder.resolution),
        ];
        match self.tracker {
            TrackerNoise::Isotropic { sigma } => fields.push(("tracker.sigma", sigma)),
            TrackerNoise::Distance { a, b, tracker } => {
                fields.push(("tracker.a", a));
                fields.push(("tracker.b", b));
                for (k, v) in tracker.into_iter().enumerate() {
                    let name = [
                        "tracker.position.x",
                        "tracker.position.y",
                        "tracker.position.z",
                    ];
                    if !v.is_finite() {
                        return Err(SimulateError::InvalidNoise {
                            field: name[k],
                            value: v,
                            reason: "is not finite",
                        });
                    }
                }
            }
        }
        for (field, value) in fields {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimulateError::InvalidNoise {
                    field,
                    value,
                    reason: "must be finite and not negative",
                });
            }
        }
        Ok(())
    }

    /// The tracker's standard deviation per axis at TCP position `t`, metres.
    pub fn tracker_sigma_at(&self, t: &Vec3) -> f64 {
        match self.tracker {
            TrackerNoise::Isotropic { sigma } => sigma,
            TrackerNoise::Distance { a, b, tracker } => a + b * (t - Vec3::from(tracker)).norm(),
        }
    }

    /// The variance of an encoder reading, m^2: `sigma^2 + resolution^2 / 12` (the rounding
    /// error is uniform over one step).
    pub fn encoder_variance(&self) -> f64 {
        self.encoder.sigma.powi(2) + self.encoder.resolution.powi(2) / 12.0
    }
}

/// Standard normal numbers by the Box-Muller transform, two per pair of uniforms.
pub(crate) struct Normals {
    rng: Stream,
    spare: Option<f64>,
}

impl Normals {
    /// A stream seeded with `seed`.
    pub(crate) fn new(seed: u64) -> Normals {
        Normals {
            rng: Stream::chacha8(seed),
            spare: None,
        }
    }

    /// The next standard normal number.
    pub(crate) fn next(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 - u lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.rng.uniform();
        let u2 = self.rng.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// Simulated measurements of `truth` at `poses` (see the module docs): deterministic for a
/// seed. An unreachable pose, or one that puts a cart outside its track's range, is an error
/// naming it.
pub fn simulate(
    truth: &Machine,
    poses: &[PoseSpec],
    noise: &Noise,
    seed: u64,
) -> Result<Vec<Measurement>, SimulateError> {
    noise.validate()?;
    let mut normals = Normals::new(seed);
    let draws: Vec<[f64; 6]> = poses
        .iter()
        .map(|_| std::array::from_fn(|_| normals.next()))
        .collect();
    let sq = noise.encoder.sigma;
    let res = noise.encoder.resolution;
    let measured: Vec<Result<Measurement, SimulateError>> = poses
        .par_iter()
        .zip(&draws)
        .enumerate()
        .map(|(i, (p, n))| {
            let q = truth
                .ik(&p.tcp, p.config)
                .and_then(|q| truth.check_range(&q, &p.tcp).map(|()| q))
                .map_err(|source| SimulateError::Unreachable {
                    index: i + 1,
                    tcp: Point::from(&p.tcp),
                    source,
                })?;
            let st = noise.tracker_sigma_at(&p.tcp);
            let tcp = p.tcp + st * Vec3::new(n[0], n[1], n[2]);
            let mut reading = truth.encoder_readings(&q) + sq * Vec3::new(n[3], n[4], n[5]);
            if res > 0.0 {
                reading = reading.map(|v| res * (v / res).round());
            }
            Ok(Measurement::new(tcp, reading, p.config))
        })
        .collect();
    // The first unreachable pose is the error, as when simulated one by one.
    measured.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tracker_mpe_reads_as_the_data_sheet_writes_it_and_is_twice_sigma() {
        for (text, a, b) in [
            ("15um+6um/m", 15.0, 6.0),
            (" 15 um + 6 um/m ", 15.0, 6.0),
            ("7.5um", 7.5, 0.0),
            ("0um+2.5um/m", 0.0, 2.5),
        ] {
            let m: TrackerMpe = text.parse().unwrap();
            assert_eq!((m.a_um, m.b_um_per_m), (a, b), "{text}");
        }
        for (text, why) in [
            ("15", "\"15\" does not end in um"),
            ("15mm+6um/m", "\"15mm\" does not end in um"),
            ("15um+6um", "\"6um\" does not end in um/m"),
            ("-1um", "\"-1\" is not a number at least 0"),
            ("NaNum", "\"NaN\" is not a number at least 0"),
            ("0um+0um/m", "a tracker without error"),
        ] {
            let e = text.parse::<TrackerMpe>().unwrap_err();
            assert!(
                e.contains(why) && e.contains(TRACKER_MPE_FORM),
                "{text}: {e}"
            );
        }
        // sigma(d) = (a + b d) / 2 at distance d from the tracker, at the frame's origin
        // until placed elsewhere.
        let n = TrackerMpe {
            a_um: 15.0,
            b_um_per_m: 6.0,
        }
        .noise(1.0);
        let p = Vec3::new(3.0, 4.0, 0.0);
        assert!((n.tracker_sigma_at(&p) - 0.5 * (15.0 + 6.0 * 5.0) * 1e-6).abs() < 1e-18);
        let moved = n.with_tracker_at(&Vec3::new(3.0, 0.0, 0.0));
        assert!((moved.tracker_sigma_at(&p) - 0.5 * (15.0 + 6.0 * 4.0) * 1e-6).abs() < 1e-18);
        assert_eq!(n.encoder.sigma, 1e-6);
        let iso = Noise::isotropic(1e-5, 0.0);
        assert_eq!(iso.with_tracker_at(&p), iso);
    }

    #[test]
    fn normals_have_unit_variance_and_zero_mean() {
        let mut n = Normals::new(3);
        let k = 200_000;
        let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for _ in 0..k {
            let z = n.next();
            s1 += z;
            s2 += z * z;
            s4 += z * z * z * z;
        }
        let kf = k as f64;
        // Standard errors: mean 1/sqrt(k) = 0.0022, variance sqrt(2/k) = 0.0032,
        // fourth moment (3 for a normal) sqrt(96/k) = 0.022; bounds are 4-5 of those.
        assert!((s1 / kf).abs() < 0.01);
        assert!((s2 / kf - 1.0).abs() < 0.015);
        assert!((s4 / kf - 3.0).abs() < 0.1);
    }

    #[test]
    fn bad_noise_is_named() {
        let mut noise = Noise::isotropic(1e-5, 1e-6);
        noise.encoder.resolution = -1.0;
        assert_eq!(
            noise.validate().unwrap_err().to_string(),
            "noise setting `encoder.resolution` = -1 must be finite and not negative"
        );
        let noise = Noise {
            tracker: TrackerNoise::Distance {
                a: 1e-5,
                b: f64::NAN,
                tracker: [0.0; 3],
            },
            encoder: EncoderNoise {
                sigma: 0.0,
                resolution: 0.0,
            },
        };
        assert!(
            noise
                .validate()
                .unwrap_err()
                .to_string()
                .contains("tracker.b")
        );
    }

    #[test]
    fn distance_sigma_is_a_plus_b_times_distance() {
        let noise = Noise {
            tracker: TrackerNoise::Distance {
                a: 5e-6,
                b: 2e-6,
                tracker: [1.0, 2.0, 3.0],
            },
            encoder: EncoderNoise {
                sigma: 0.0,
                resolution: 1e-6,
            },
        };
        // Distance (3, 4, 0) -> 5 m: sigma = 5e-6 + 2e-6 * 5.
        assert!((noise.tracker_sigma_at(&Vec3::new(4.0, 6.0, 3.0)) - 15e-6).abs() < 1e-18);
        assert!((noise.encoder_variance() - 1e-12 / 12.0).abs() < 1e-27);
    }
}
