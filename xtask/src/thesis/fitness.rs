//! The appendix `fitness_function` on a path ([`ThesisFitness`], see the module docs of
//! [`crate::thesis`]), evaluated through tau-kin's blocked thesis IK ([`PoseBlock`]).

use super::Pose;
use serde::{Deserialize, Serialize};
use std::fmt;
use tau_kin::thesis::{LANES, ModelTerms, PoseBlock, PoseTerms, lanes};
use tau_kin::{AngleReading, KinError, ThesisModel};
use tau_opt::Objective;

/// How cart positions that are not real are treated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sentinel {
    /// As the appendix code: a non-real `q` becomes `9e9` in the measured and in the predicted
    /// values alike, so that a cell where both are `9e9` drops out of the fitness.
    #[default]
    Thesis9e9,
    /// Poses the nominal machine cannot reach are excluded up front; a trial that cannot reach
    /// a kept pose gets the sentinel in `zhat` (a penalty against a real measured value).
    Exclude,
}

impl Sentinel {
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Sentinel::Thesis9e9 => "thesis-9e9",
            Sentinel::Exclude => "exclude",
        }
    }
}

impl fmt::Display for Sentinel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a thesis fitness cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ThesisError {
    /// The path has no poses.
    #[error("the calibration path has no poses")]
    EmptyPath,
    /// With [`Sentinel::Exclude`], no pose of the path is reachable with the nominal lengths.
    #[error("none of the {poses} poses is reachable with the nominal lengths; the first: {first}")]
    NoReachablePose {
        /// Number of poses of the path.
        poses: usize,
        /// Why the first pose is unreachable.
        first: KinError,
    },
    /// A pose has a TCP coordinate that is not finite.
    #[error("pose {index}: {source}")]
    InvalidPose {
        /// Pose index, 0-based.
        index: usize,
        /// What is wrong.
        source: KinError,
    },
}

/// A pose left out of the measured set by [`Sentinel::Exclude`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExcludedPose {
    /// Index in the path, 0-based.
    pub index: usize,
    /// TCP position, metres.
    pub tcp: [f64; 3],
    /// Why the nominal machine cannot reach it.
    pub reason: KinError,
}

/// The widest instruction set this CPU has for [`ThesisFitness::rmse`], detected once: AVX2
/// where present (pulp's `V3`), else the portable build. The evaluation is the same IEEE
/// operations in the same order on either (Rust never fuses a multiply and an add, and the
/// blocked IK calls no libm), so the result is the same bits (tested); AVX2 runs four poses per
/// instruction instead of two (docs/performance.md).
fn simd() -> pulp::Arch {
    static ARCH: std::sync::OnceLock<pulp::Arch> = std::sync::OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}

/// [`ThesisFitness::rmse_blocks`] as an operation pulp compiles for the detected instruction set.
struct Rmse<'a> {
    fitness: &'a ThesisFitness,
    lengths: &'a [f64; 3],
}

impl pulp::WithSimd for Rmse<'_> {
    type Output = [f64; 3];
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> [f64; 3] {
        self.fitness.rmse_blocks(self.lengths)
    }
}

/// How a sum of `n` squares becomes their mean, fixed when the fitness is built.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mean {
    /// `v * (1 / n)`, where `1 / n` is exact (`n` a power of two): the same rounding of the
    /// same number as `v / n`, with a multiplication in place of a division.
    Times(f64),
    /// `v / n`.
    Over(f64),
}

impl Mean {
    fn of(n: usize) -> Mean {
        if n.is_power_of_two() {
            Mean::Times(1.0 / n as f64)
        } else {
            Mean::Over(n as f64)
        }
    }
}

/// [`LANES`] poses of the fitness: the poses for tau-kin's blocked IK and their measured `z`.
#[derive(Clone, Debug, PartialEq)]
struct Block {
    poses: PoseBlock,
    /// Measured `z[arm][lane]`, padded as the poses are.
    measured: [[f64; LANES]; 3],
}

impl Block {
    /// `s[arm]` plus the squared residuals of the block's poses, added pose by pose in path
    /// order, as the scalar definition adds them.
    #[inline(always)]
    fn add_squares(
        &self,
        terms: &ModelTerms,
        lengths: &[f64; 3],
        reach_sq: f64,
        clamp: bool,
        mut s: [f64; 3],
    ) -> [f64; 3] {
        let zhat = self.poses.q(terms, lengths, reach_sq, clamp);
        let mut sq = [[0.0f64; LANES]; 3];
        for k in 0..3 {
            for i in 0..LANES {
                let d = self.measured[k][i] - zhat[k][i];
                sq[k][i] = d * d;
            }
        }
        // A full block with a fixed trip count, which the compiler unrolls.
        let used = self.poses.poses();
        if used == LANES {
            for i in 0..LANES {
                for k in 0..3 {
                    s[k] += sq[k][i];
                }
            }
        } else {
            for k in 0..3 {
                for v in &sq[k][..used] {
                    s[k] += v;
                }
            }
        }
        s
    }
}

/// The appendix `fitness_function` on a path, minimised as `f = E_1 + E_2 + E_3` (metres).
///
/// See the module docs for the equation and the two [`Sentinel`] modes.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisFitness {
    pub(super) terms: ModelTerms,
    sentinel: Sentinel,
    pub(super) poses: Vec<PoseTerms>,
    /// The same poses in blocks of [`LANES`], structure of arrays, for [`Self::rmse`].
    blocks: Vec<Block>,
    /// The mean of the kept poses' squares.
    mean: Mean,
    /// Indices (in the path) of the poses used.
    pub(super) kept: Vec<usize>,
    /// Measured `z`, one row per kept pose (`9e9` in not-real cells with `Thesis9e9`).
    pub(super) measured: Vec<[f64; 3]>,
    excluded: Vec<ExcludedPose>,
    /// `(pose index in the path, arm 0..3)` where the measured value is the sentinel.
    hidden: Vec<(usize, usize)>,
    pub(super) path: Vec<Pose>,
}

impl ThesisFitness {
    /// The fitness of a simulated calibration: the "measured" `z` is the IK of `nominal` (the
    /// true lengths and the angle reading) on `poses`.
    pub fn simulated(
        nominal: &ThesisModel,
        poses: &[Pose],
        sentinel: Sentinel,
    ) -> Result<ThesisFitness, ThesisError> {
        if poses.is_empty() {
            return Err(ThesisError::EmptyPath);
        }
        let terms = *nominal.terms();
        let lengths = nominal.lengths();
        let reach_sq = terms.reach_sq(lengths[2]);
        let mut out = ThesisFitness {
            terms,
            sentinel,
            poses: Vec::new(),
            blocks: Vec::new(),
            mean: Mean::Over(1.0),
            kept: Vec::new(),
            measured: Vec::new(),
            excluded: Vec::new(),
            hidden: Vec::new(),
            path: poses.to_vec(),
        };
        for (index, pose) in poses.iter().enumerate() {
            let nonfinite = pose.tcp.iter().find(|v| !v.is_finite());
            if let Some(&value) = nonfinite {
                return Err(ThesisError::InvalidPose {
                    index,
                    source: KinError::NotFinite {
                        what: "TCP position",
                        value,
                    },
                });
            }
            let pc = terms.pose(&pose.tcp, pose.config);
            match sentinel {
                Sentinel::Thesis9e9 => {
                    let (q, fail) = terms.pose_q(&pc, &lengths, reach_sq, true);
                    for k in 0..3 {
                        if fail & (1 << k) != 0 {
                            out.hidden.push((index, k));
                        }
                    }
                    out.poses.push(pc);
                    out.kept.push(index);
                    out.measured.push(q);
                }
                Sentinel::Exclude => match nominal.ik(&pose.tcp, pose.config) {
                    Ok(q) => {
                        out.poses.push(pc);
                        out.kept.push(index);
                        out.measured.push([q.x, q.y, q.z]);
                    }
                    Err(reason) => out.excluded.push(ExcludedPose {
                        index,
                        tcp: [pose.tcp.x, pose.tcp.y, pose.tcp.z],
                        reason,
                    }),
                },
            }
        }
        out.blocks = PoseBlock::pack(&out.poses)
            .into_iter()
            .zip(lanes(&out.measured))
            .map(|(poses, measured)| Block { poses, measured })
            .collect();
        out.mean = Mean::of(out.poses.len());
        if out.poses.is_empty() {
            return Err(ThesisError::NoReachablePose {
                poses: poses.len(),
                first: out.excluded[0].reason.clone(),
            });
        }
        Ok(out)
    }

    /// The angle reading of the model.
    pub fn angles(&self) -> AngleReading {
        self.terms.angles()
    }

    /// The sentinel mode.
    pub fn sentinel(&self) -> Sentinel {
        self.sentinel
    }

    /// The whole path given to the constructor.
    pub fn path(&self) -> &[Pose] {
        &self.path
    }

    /// Indices (in the path) of the poses in the fitness.
    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// Poses excluded up front ([`Sentinel::Exclude`] only).
    pub fn excluded(&self) -> &[ExcludedPose] {
        &self.excluded
    }

    /// `(pose index, arm 0..3)` whose measured value is the sentinel ([`Sentinel::Thesis9e9`]).
    pub fn hidden_cells(&self) -> &[(usize, usize)] {
        &self.hidden
    }

    /// The measured `z`, one row per kept pose, metres.
    pub fn measured(&self) -> &[[f64; 3]] {
        &self.measured
    }

    /// Number of poses in the fitness (`n` of the mean).
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether the fitness has no pose (never true for a constructed fitness).
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// The predicted `zhat`, one row per kept pose, with the sentinel in not-real cells, and
    /// the bit mask of not-real arms per pose (bit k for arm k + 1).
    pub fn predict(&self, lengths: &[f64; 3]) -> Vec<([f64; 3], u8)> {
        let reach_sq = self.terms.reach_sq(lengths[2]);
        let clamp = self.sentinel == Sentinel::Thesis9e9;
        self.poses
            .iter()
            .map(|p| self.terms.pose_q(p, lengths, reach_sq, clamp))
            .collect()
    }

    /// The per-actuator RMSE `[E_1, E_2, E_3]`, metres (with the sentinel in `zhat` where a
    /// trial cannot reach).
    #[inline]
    pub fn rmse(&self, lengths: &[f64; 3]) -> [f64; 3] {
        simd().dispatch(Rmse {
            fitness: self,
            lengths,
        })
    }

    /// [`Self::rmse`] in the instruction set of its caller: inlined into pulp's dispatch, and
    /// called directly (the portable build) by the test that compares the two.
    #[inline(always)]
    fn rmse_blocks(&self, lengths: &[f64; 3]) -> [f64; 3] {
        let reach_sq = self.terms.reach_sq(lengths[2]);
        let clamp = self.sentinel == Sentinel::Thesis9e9;
        // The first block apart, from -0.0: `-0.0 + v` is `v` for every `v` (and `0.0 + v` is
        // too for the squares here, never -0.0), so the compiler drops the first addition.
        let mut blocks = self.blocks.iter();
        let mut s = [-0.0; 3];
        if let Some(first) = blocks.next() {
            s = first.add_squares(&self.terms, lengths, reach_sq, clamp, s);
        }
        for b in blocks {
            s = b.add_squares(&self.terms, lengths, reach_sq, clamp, s);
        }
        let mean = match self.mean {
            Mean::Times(inv_n) => s.map(|v| v * inv_n),
            Mean::Over(n) => s.map(|v| v / n),
        };
        mean.map(f64::sqrt)
    }

    /// [`Self::rmse`] pose by pose through the scalar IK (the reference for the blocked form).
    pub fn rmse_scalar(&self, lengths: &[f64; 3]) -> [f64; 3] {
        let reach_sq = self.terms.reach_sq(lengths[2]);
        let clamp = self.sentinel == Sentinel::Thesis9e9;
        let mut s = [0.0f64; 3];
        for (p, z) in self.poses.iter().zip(&self.measured) {
            let (q, _) = self.terms.pose_q(p, lengths, reach_sq, clamp);
            for k in 0..3 {
                let d = z[k] - q[k];
                s[k] += d * d;
            }
        }
        let n = self.poses.len() as f64;
        s.map(|v| (v / n).sqrt())
    }

    /// `f = E_1 + E_2 + E_3`, metres (the printed "Final RMSE" at the best point).
    #[inline]
    pub fn value(&self, lengths: &[f64; 3]) -> f64 {
        let e = self.rmse(lengths);
        e[0] + e[1] + e[2]
    }

    /// The appendix's `fitness = -f`.
    pub fn thesis_fitness(&self, lengths: &[f64; 3]) -> f64 {
        -self.value(lengths)
    }
}

impl Objective for ThesisFitness {
    fn dim(&self) -> usize {
        3
    }
    fn value(&self, x: &[f64]) -> f64 {
        ThesisFitness::value(self, &[x[0], x[1], x[2]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_print() {
        assert_eq!(Sentinel::Thesis9e9.to_string(), "thesis-9e9");
    }

    #[test]
    fn the_dispatched_evaluation_is_the_portable_one_bit_for_bit() {
        // On a CPU with AVX2 and FMA the dispatch must take pulp's V3, else this compares the
        // portable build with itself.
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            assert!(matches!(simd(), pulp::Arch::V3(_)), "{:?}", simd());
        }
        use super::super::PathKind;
        // The line (one full block, every c above 1/2), the circle (one padded block, c below
        // 1/2 too), and both (two blocks).
        let line = PathKind::Line.poses();
        let circle = PathKind::Circle.poses();
        let both: Vec<Pose> = line.iter().chain(&circle).cloned().collect();
        let mut u = tau_opt::Stream::splitmix(17);
        for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
            for poses in [&line, &circle, &both] {
                for sentinel in [Sentinel::Thesis9e9, Sentinel::Exclude] {
                    let f = ThesisFitness::simulated(&ThesisModel::thesis(angles), poses, sentinel)
                        .unwrap();
                    for _ in 0..2000 {
                        let x = [
                            u.uniform_in(1.0, 1.5),
                            u.uniform_in(0.9, 1.3),
                            u.uniform_in(1.0, 1.5),
                        ];
                        let (a, b) = (f.rmse(&x), f.rmse_blocks(&x));
                        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{angles} {x:?}");
                    }
                }
            }
        }
    }
}
