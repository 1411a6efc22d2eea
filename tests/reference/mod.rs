//! An independent reference of the 6-link Gantry-Tau machine and of a laser-tracker session.
//!
//! Acceptance tests check tau's calibration, frames, tool point and compensation against this
//! module, so it shares nothing with tau but the file formats and the model's definition
//! (docs/model.md, section 2; docs/formats.md). It does not depend on any tau crate, and its
//! equations are set up differently from tau-kin's:
//!
//! - [`kinematics`]: the inverse kinematics is a closed-form sphere-line intersection per link
//!   for a trial orientation, with Newton on the three *cart agreement* equations of arms 2
//!   and 3 in a rotation vector (tau: Newton on six equations in cart positions and a rotation
//!   increment). The forward kinematics is damped Newton on the six link lengths in the
//!   position and a body-frame rotation vector relative to a fixed guess, with a
//!   finite-difference Jacobian and a continuation fallback (tau: analytic Jacobians, left
//!   increments, cluster-model starts).
//! - [`geometry`] and [`frame`]: their own readers and writers of the geometry and frame
//!   files, walked from `serde_json::Value`.
//! - [`session`]: a seeded simulator of a workshop's calibration session (true machine,
//!   tracker frame, reference nests, poses, noise) writing the files a workshop would have.
//! - [`accuracy`]: the true error of a calibrated geometry against its true machine, a rigid
//!   fit by Horn's quaternion method, and a nominal controller executing commands on the
//!   true machine.
//!
//! Units: metres and radians in memory; files in the units their format states (millimetres
//! for the session's CSV files unless chosen otherwise). Every random draw comes from a
//! `rand_chacha` generator seeded by an explicit argument.

pub mod accuracy;
pub mod frame;
pub mod geometry;
pub mod kinematics;
pub mod session;

pub use accuracy::{Accuracy, AccuracyOptions, FrameCheck, PlatformPoint};
pub use frame::Frame;
pub use geometry::{Link, Machine, Target, Track};
pub use kinematics::{Bits, IkSolution, Pose};
pub use session::{Perturbation, Session, SessionOptions};

/// A 3-vector of `f64` (metres unless stated).
pub type V3 = nalgebra::Vector3<f64>;
/// A 3 x 3 matrix of `f64`.
pub type M3 = nalgebra::Matrix3<f64>;

/// The nominal 6-link geometry of the repository, `data/gantry-tau-links.json`, as text.
pub fn nominal_links_json() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/gantry-tau-links.json"
    ))
    .expect("data/gantry-tau-links.json")
}

/// Seeded random draws: uniform in a symmetric interval and standard normal (Box-Muller).
pub(crate) mod draw {
    use rand::{Rng, RngExt, SeedableRng};
    use rand_chacha::ChaCha12Rng;

    /// A generator for one concern of a seeded run: the same `seed` and `stream` always give
    /// the same draws, and the streams of one seed are independent of each other.
    pub fn stream(seed: u64, stream: u64) -> ChaCha12Rng {
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        rng
    }

    /// Uniform in `[-half, half)`.
    pub fn symmetric<R: Rng>(rng: &mut R, half: f64) -> f64 {
        half * (2.0 * rng.random::<f64>() - 1.0)
    }

    /// Uniform in `[lo, hi)`.
    pub fn between<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * rng.random::<f64>()
    }

    /// Standard normal by the Box-Muller transform (one of the pair; the first uniform is
    /// taken from (0, 1] so the logarithm is finite).
    pub fn normal<R: Rng>(rng: &mut R) -> f64 {
        let u1 = 1.0 - rng.random::<f64>();
        let u2 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    /// The reference stays apart from tau: the package's library depends on no tau crate, and
    /// no source of this module names one.
    #[test]
    fn depends_on_no_tau_crate() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        let mut section = String::new();
        for line in manifest.lines().map(str::trim) {
            if line.starts_with('[') {
                section = line.to_string();
            } else if section.contains("dependencies") {
                assert!(!line.starts_with("tau"), "{section}: {line}");
            }
        }
        let mut files = 0;
        for entry in std::fs::read_dir(dir.join("reference")).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            for name in ["tau_kin", "tau_error", "tau_opt", "tau_report", "tau_cli"] {
                let used = format!("{name}::");
                assert!(!text.contains(&used), "{} uses {name}", path.display());
            }
            files += 1;
        }
        assert!(files >= 6);
    }
}
