//! A seeded simulator of a laser-tracker calibration session in a workshop.
//!
//! **True machine**: the nominal geometry with every parameter perturbed, uniformly in
//! `[-h, h]` ([`Perturbation`], defaults): link lengths ±2 mm; base and platform joints ±1 mm
//! per coordinate; track origins ±0.5 mm per coordinate; track directions turned by two
//! angles ±0.5 mrad about two axes normal to them, `u' = (u + tan a e1 + tan b e2) / |.|`;
//! encoder offsets ±0.5 mm; reflector offsets ±1 mm per coordinate; the tool not at all
//! (tau does not calibrate it).
//!
//! **Tracker frame** `machine = R tracker + t` ([`TrackerFrame`]): given, or drawn as
//! `R = R_tilt Rz(heading)` with the heading uniform in `[0, 2 pi)` and a tilt uniform in
//! `[0, max_tilt]` about a uniformly drawn horizontal axis, each component of `t` uniform in
//! `[-max_translation, max_translation]` (default 3 degrees, 30 m).
//!
//! **Reference nests**: fixed points on the machine's bed and frame, known in machine
//! coordinates; each is shot once (the average of static shots) with isotropic noise of
//! `nest_sigma_um` (default 2 µm) in tracker coordinates.
//!
//! **Poses**: TCP positions uniform in a box (default tau's planning box of the nominal
//! machine, `Region::links_default`: x 0.9..1.9, y -0.1..0.4, z 0.9..1.4 m), kept when the
//! true machine reaches them in the configuration (default 1,1,1), inside any track range,
//! with the condition number of the true `dq/dt` at most `max_condition` (default 50).
//! Every reflector is shot at every pose: `tracker = R^T (t + R_p offset - t_frame) + n`,
//! `n ~ N(0, sigma_t^2 I)` (default 10 µm); the encoders read
//! `q + encoder_offset + N(0, sigma_e^2)` (default 1 µm), rounded to a multiple of the
//! resolution when one is set (default none).
//!
//! The draws come from four `ChaCha12` streams of the one seed (machine, frame, poses, noise
//! of the poses, noise of the nests), so that, for example, more poses leave the machine and
//! the frame as they were.
//!
//! **Files** ([`Session::write`]), in tau's formats (docs/formats.md):
//!
//! | file | content |
//! |---|---|
//! | `true-geometry.json` | the true machine, with its reflectors and tool |
//! | `nominal-geometry.json` | what the user knows: nominal joints, reflectors and tool |
//! | `tracker.csv` | `id,target,x,y,z` (`target` only with several reflectors), tracker frame, mm (or m) |
//! | `controller.csv` | `id,q1,q2,q3,c1,c2,c3`, encoder readings, mm |
//! | `reference-points.csv` | `id,x,y,z`, the nests in the machine frame, mm |
//! | `reference-shots.csv` | `id,x,y,z`, the nests shot in the tracker frame, in the tracker's unit |
//! | `true-frame.json` | the true tracker frame, a frame file |

use super::frame::Frame;
use super::geometry::{Machine, Target};
use super::kinematics::{Bits, IkSolution, Pose, condition, dq_dpoint, ik, rotation_from_vector};
use super::{V3, draw};
use rand::Rng;
use std::path::{Path, PathBuf};

/// Half-widths of the uniform perturbations of the true machine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Link lengths, mm.
    pub length_mm: f64,
    /// Base joints, each coordinate, mm.
    pub base_mm: f64,
    /// Platform joints, each coordinate, mm.
    pub platform_mm: f64,
    /// Track origins, each coordinate, mm.
    pub origin_mm: f64,
    /// Track directions, each of two angles, mrad.
    pub direction_mrad: f64,
    /// Encoder offsets, mm.
    pub encoder_offset_mm: f64,
    /// Reflector offsets, each coordinate, mm.
    pub target_mm: f64,
    /// Tool offset, each coordinate, mm.
    pub tool_mm: f64,
}

impl Default for Perturbation {
    fn default() -> Perturbation {
        Perturbation {
            length_mm: 2.0,
            base_mm: 1.0,
            platform_mm: 1.0,
            origin_mm: 0.5,
            direction_mrad: 0.5,
            encoder_offset_mm: 0.5,
            target_mm: 1.0,
            tool_mm: 0.0,
        }
    }
}

impl Perturbation {
    /// No perturbation: the true machine is the nominal.
    pub fn none() -> Perturbation {
        Perturbation {
            length_mm: 0.0,
            base_mm: 0.0,
            platform_mm: 0.0,
            origin_mm: 0.0,
            direction_mrad: 0.0,
            encoder_offset_mm: 0.0,
            target_mm: 0.0,
            tool_mm: 0.0,
        }
    }
}

fn jitter<R: Rng>(rng: &mut R, v: &V3, half_m: f64) -> V3 {
    v + V3::from_fn(|_, _| draw::symmetric(rng, half_m))
}

/// Turns the unit vector `u` by two small angles `a`, `b` about two axes normal to it.
fn turned(u: &V3, a: f64, b: f64) -> V3 {
    let helper = if u.x.abs() < 0.9 { V3::x() } else { V3::y() };
    let e1 = u.cross(&helper).normalize();
    let e2 = u.cross(&e1);
    (u + a.tan() * e1 + b.tan() * e2).normalize()
}

/// The nominal machine with every parameter perturbed by [`Perturbation`] (draws in a fixed
/// order from stream 0 of `seed`).
pub fn perturbed_machine(nominal: &Machine, p: &Perturbation, seed: u64) -> Machine {
    perturb_with(nominal, p, &mut draw::stream(seed, 0))
}

fn perturb_with<R: Rng>(nominal: &Machine, p: &Perturbation, rng: &mut R) -> Machine {
    let mut m = nominal.clone();
    for l in &mut m.links {
        l.length += draw::symmetric(rng, p.length_mm * 1e-3);
        l.base = jitter(rng, &l.base, p.base_mm * 1e-3);
        l.platform = jitter(rng, &l.platform, p.platform_mm * 1e-3);
    }
    for t in &mut m.tracks {
        t.origin = jitter(rng, &t.origin, p.origin_mm * 1e-3);
        let a = draw::symmetric(rng, p.direction_mrad * 1e-3);
        let b = draw::symmetric(rng, p.direction_mrad * 1e-3);
        t.direction = turned(&t.direction, a, b);
        t.encoder_offset += draw::symmetric(rng, p.encoder_offset_mm * 1e-3);
    }
    for t in &mut m.targets {
        t.offset = jitter(rng, &t.offset, p.target_mm * 1e-3);
    }
    if let Some(tool) = &mut m.tool {
        *tool = jitter(rng, tool, p.tool_mm * 1e-3);
    }
    m
}

/// How the tracker stands relative to the machine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrackerFrame {
    /// This frame.
    Given(Frame),
    /// A random heading about z, a tilt up to `max_tilt_deg`, each translation component up
    /// to `max_translation_m` in size. (`tau measurements merge` refuses tracker coordinates
    /// farther than 10 times the machine's size, about 27 m, from the machine as a unit
    /// error; a session meant for it today keeps `max_translation_m` below about 15.)
    Random {
        /// Largest tilt of the tracker's z axis, degrees.
        max_tilt_deg: f64,
        /// Largest translation component, metres.
        max_translation_m: f64,
    },
}

/// The unit of the tracker's export and reference shots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
}

impl Units {
    fn scale(self) -> f64 {
        match self {
            Units::Mm => 1e3,
            Units::M => 1.0,
        }
    }
}

/// The default reflectors: name and nominal offset from the TCP, platform frame, metres.
pub const DEFAULT_TARGETS: [(&str, [f64; 3]); 3] = [
    ("R1", [0.03, -0.02, 0.08]),
    ("R2", [-0.06, 0.05, 0.06]),
    ("R3", [0.05, 0.07, -0.04]),
];

/// The default tool offset from the TCP, platform frame, metres.
pub const DEFAULT_TOOL: [f64; 3] = [0.0, 0.0, -0.15];

/// The default reference nests, machine frame, metres: four on the bed around the
/// workspace's footprint (z = 0), two raised on the frame.
pub const DEFAULT_NESTS: [[f64; 3]; 6] = [
    [0.4, -0.9, 0.0],
    [2.4, -0.9, 0.0],
    [2.4, 0.8, 0.0],
    [0.4, 0.8, 0.0],
    [1.4, -0.9, 0.9],
    [1.4, 0.8, 1.6],
];

/// tau's planning box of the nominal 6-link machine (`Region::links_default`), metres.
pub const DEFAULT_BOX: ([f64; 3], [f64; 3]) = ([0.9, -0.1, 0.9], [1.9, 0.4, 1.4]);

/// Everything a simulated session depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionOptions {
    /// The seed of every draw.
    pub seed: u64,
    /// The machine the user knows, with its reflectors and tool.
    pub nominal: Machine,
    /// How far the true machine lies from it.
    pub perturbation: Perturbation,
    /// Where the tracker stands.
    pub frame: TrackerFrame,
    /// Reference nests, machine frame, metres.
    pub nests: Vec<V3>,
    /// Noise of a nest's (averaged) shot, µm, isotropic.
    pub nest_sigma_um: f64,
    /// Number of poses.
    pub poses: usize,
    /// Box of TCP positions, metres: lower and upper corner.
    pub region: ([f64; 3], [f64; 3]),
    /// Configuration of every pose.
    pub bits: Bits,
    /// Largest condition number of the true `dq/dt` of a kept pose.
    pub max_condition: f64,
    /// Tracker noise, µm, isotropic.
    pub tracker_sigma_um: f64,
    /// Encoder noise, µm.
    pub encoder_sigma_um: f64,
    /// Encoder resolution, µm (0: none).
    pub encoder_resolution_um: f64,
    /// Unit of the tracker export and the reference shots.
    pub tracker_units: Units,
}

impl Default for SessionOptions {
    fn default() -> SessionOptions {
        let mut nominal = Machine::nominal();
        nominal.tool = Some(V3::from(DEFAULT_TOOL));
        nominal.targets = DEFAULT_TARGETS
            .iter()
            .map(|(name, o)| Target {
                name: name.to_string(),
                offset: V3::from(*o),
            })
            .collect();
        SessionOptions {
            seed: 1,
            nominal,
            perturbation: Perturbation::default(),
            frame: TrackerFrame::Random {
                max_tilt_deg: 3.0,
                max_translation_m: 30.0,
            },
            nests: DEFAULT_NESTS.iter().map(|n| V3::from(*n)).collect(),
            nest_sigma_um: 2.0,
            poses: 60,
            region: DEFAULT_BOX,
            bits: [1, 1, 1],
            max_condition: 50.0,
            tracker_sigma_um: 10.0,
            encoder_sigma_um: 1.0,
            encoder_resolution_um: 0.0,
            tracker_units: Units::Mm,
        }
    }
}

/// One reflector shot at one pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    /// The reflector's name, `None` for the TCP (no reflectors in the geometry).
    pub target: Option<String>,
    /// Its true position, machine frame, metres (no noise).
    pub machine: V3,
    /// What the tracker recorded, tracker frame, metres (with noise).
    pub tracker: V3,
}

/// One pose of the session.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseRecord {
    /// Point id (`P1`, `P2`, ...).
    pub id: String,
    /// Configuration.
    pub bits: Bits,
    /// True platform pose.
    pub pose: Pose,
    /// True cart positions, metres.
    pub q: [f64; 3],
    /// Encoder readings as logged (with noise), metres.
    pub readings: [f64; 3],
    /// The reflectors' shots.
    pub shots: Vec<Shot>,
}

/// One reference nest.
#[derive(Clone, Debug, PartialEq)]
pub struct Nest {
    /// Nest id (`N1`, ...).
    pub id: String,
    /// Its known position, machine frame, metres.
    pub machine: V3,
    /// Its shot, tracker frame, metres (with noise).
    pub tracker: V3,
}

/// A simulated session: the truth and what the workshop recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct Session {
    /// What the user knows.
    pub nominal: Machine,
    /// The true machine.
    pub truth: Machine,
    /// The true tracker frame.
    pub frame: Frame,
    /// The poses, in the order they were shot.
    pub poses: Vec<PoseRecord>,
    /// The reference nests.
    pub nests: Vec<Nest>,
    /// Candidate positions rejected (unreachable, out of range or near singular).
    pub rejected: usize,
    /// Unit of the tracker export and the reference shots.
    pub tracker_units: Units,
}

/// Paths of the files [`Session::write`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionFiles {
    /// `true-geometry.json`.
    pub true_geometry: PathBuf,
    /// `nominal-geometry.json`.
    pub nominal_geometry: PathBuf,
    /// `tracker.csv`.
    pub tracker: PathBuf,
    /// `controller.csv`.
    pub controller: PathBuf,
    /// `reference-points.csv`.
    pub reference_points: PathBuf,
    /// `reference-shots.csv`.
    pub reference_shots: PathBuf,
    /// `true-frame.json`.
    pub true_frame: PathBuf,
}

fn noise<R: Rng>(rng: &mut R, sigma_m: f64) -> V3 {
    V3::from_fn(|_, _| sigma_m * draw::normal(rng))
}

fn random_frame<R: Rng>(rng: &mut R, max_tilt_deg: f64, max_translation_m: f64) -> Frame {
    let heading = draw::between(rng, 0.0, std::f64::consts::TAU);
    let axis_angle = draw::between(rng, 0.0, std::f64::consts::TAU);
    let tilt = draw::between(rng, 0.0, max_tilt_deg.to_radians());
    let axis = V3::new(axis_angle.cos(), axis_angle.sin(), 0.0);
    let rotation =
        rotation_from_vector(&(tilt * axis)) * rotation_from_vector(&(heading * V3::z()));
    Frame {
        rotation,
        translation: V3::from_fn(|_, _| draw::symmetric(rng, max_translation_m)),
    }
}

fn poses_from<R: Rng>(
    m: &Machine,
    region: ([f64; 3], [f64; 3]),
    bits: Bits,
    max_condition: f64,
    count: usize,
    rng: &mut R,
) -> Result<(Vec<IkSolution>, usize), String> {
    let (lo, hi) = region;
    let mut kept = Vec::with_capacity(count);
    let mut rejected = 0;
    let limit = 100 * count + 1000;
    while kept.len() < count {
        if rejected > limit {
            return Err(format!(
                "only {} of {count} poses found in the box {lo:?}..{hi:?} after {rejected} \
                 rejections",
                kept.len()
            ));
        }
        let t = V3::from_fn(|k, _| draw::between(rng, lo[k], hi[k]));
        let keep = ik(m, &t, &V3::zeros(), bits).ok().filter(|s| {
            m.in_range(s.q)
                && dq_dpoint(m, &t, &V3::zeros(), bits)
                    .is_ok_and(|j| condition(&j) <= max_condition)
        });
        match keep {
            Some(s) => kept.push(s),
            None => rejected += 1,
        }
    }
    Ok((kept, rejected))
}

/// `count` seeded TCP positions uniform in `region` that `m` reaches in configuration `bits`
/// inside its track ranges with the condition number of `dq/dt` at most `max_condition`,
/// with their inverse kinematics; and the number of candidates rejected.
pub fn reachable_poses(
    m: &Machine,
    region: ([f64; 3], [f64; 3]),
    bits: Bits,
    max_condition: f64,
    count: usize,
    seed: u64,
) -> Result<(Vec<IkSolution>, usize), String> {
    poses_from(
        m,
        region,
        bits,
        max_condition,
        count,
        &mut draw::stream(seed, 2),
    )
}

fn mm(x: f64) -> String {
    format!("{}", x * 1e3)
}

impl Session {
    /// Simulates the session `opts` describes.
    pub fn simulate(opts: &SessionOptions) -> Result<Session, String> {
        let truth = perturbed_machine(&opts.nominal, &opts.perturbation, opts.seed);
        let frame = match opts.frame {
            TrackerFrame::Given(f) => f,
            TrackerFrame::Random {
                max_tilt_deg,
                max_translation_m,
            } => random_frame(
                &mut draw::stream(opts.seed, 1),
                max_tilt_deg,
                max_translation_m,
            ),
        };
        let (solutions, rejected) = reachable_poses(
            &truth,
            opts.region,
            opts.bits,
            opts.max_condition,
            opts.poses,
            opts.seed,
        )?;
        let sigma_t = opts.tracker_sigma_um * 1e-6;
        let sigma_e = opts.encoder_sigma_um * 1e-6;
        let resolution = opts.encoder_resolution_um * 1e-6;
        let offsets = truth.measured_offsets();
        let mut rng = draw::stream(opts.seed, 3);
        let poses = solutions
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let shots = offsets
                    .iter()
                    .map(|(name, offset)| {
                        let machine = s.pose.point(offset);
                        Shot {
                            target: name.clone(),
                            machine,
                            tracker: frame.to_tracker(&machine) + noise(&mut rng, sigma_t),
                        }
                    })
                    .collect();
                let exact = truth.readings(s.q);
                let readings = std::array::from_fn(|a| {
                    let r = exact[a] + sigma_e * draw::normal(&mut rng);
                    if resolution > 0.0 {
                        (r / resolution).round() * resolution
                    } else {
                        r
                    }
                });
                PoseRecord {
                    id: format!("P{}", i + 1),
                    bits: opts.bits,
                    pose: s.pose,
                    q: s.q,
                    readings,
                    shots,
                }
            })
            .collect();
        let mut rng = draw::stream(opts.seed, 4);
        let nests = opts
            .nests
            .iter()
            .enumerate()
            .map(|(i, n)| Nest {
                id: format!("N{}", i + 1),
                machine: *n,
                tracker: frame.to_tracker(n) + noise(&mut rng, opts.nest_sigma_um * 1e-6),
            })
            .collect();
        Ok(Session {
            nominal: opts.nominal.clone(),
            truth,
            frame,
            poses,
            nests,
            rejected,
            tracker_units: opts.tracker_units,
        })
    }

    /// The tracker export: `id,target,x,y,z` with several reflectors, else `id,x,y,z`;
    /// tracker frame, in the session's tracker unit.
    pub fn tracker_csv(&self) -> String {
        let several = self.truth.targets.len() > 1;
        let scale = self.tracker_units.scale();
        let mut s = String::from(if several {
            "id,target,x,y,z\n"
        } else {
            "id,x,y,z\n"
        });
        for p in &self.poses {
            for shot in &p.shots {
                s += &p.id;
                if several {
                    s += ",";
                    s += shot.target.as_deref().unwrap_or("");
                }
                for k in 0..3 {
                    s += &format!(",{}", shot.tracker[k] * scale);
                }
                s += "\n";
            }
        }
        s
    }

    /// The controller log: `id,q1,q2,q3,c1,c2,c3`, encoder readings in millimetres.
    pub fn controller_csv(&self) -> String {
        let mut s = String::from("id,q1,q2,q3,c1,c2,c3\n");
        for p in &self.poses {
            s += &format!(
                "{},{},{},{},{},{},{}\n",
                p.id,
                mm(p.readings[0]),
                mm(p.readings[1]),
                mm(p.readings[2]),
                p.bits[0],
                p.bits[1],
                p.bits[2]
            );
        }
        s
    }

    /// The reference points: `id,x,y,z`, machine frame, millimetres.
    pub fn reference_points_csv(&self) -> String {
        let mut s = String::from("id,x,y,z\n");
        for n in &self.nests {
            s += &format!(
                "{},{},{},{}\n",
                n.id,
                mm(n.machine.x),
                mm(n.machine.y),
                mm(n.machine.z)
            );
        }
        s
    }

    /// The reference shots: `id,x,y,z`, tracker frame, in the session's tracker unit.
    pub fn reference_shots_csv(&self) -> String {
        let scale = self.tracker_units.scale();
        let mut s = String::from("id,x,y,z\n");
        for n in &self.nests {
            s += &format!(
                "{},{},{},{}\n",
                n.id,
                n.tracker.x * scale,
                n.tracker.y * scale,
                n.tracker.z * scale
            );
        }
        s
    }

    /// A measurements file in the machine frame (`x,y,z,q1,q2,q3,c1,c2,c3,id`, metres): the
    /// shots mapped by the true frame. Only when one point is measured per pose.
    pub fn machine_measurements_csv(&self) -> Option<String> {
        if self.poses.first().is_some_and(|p| p.shots.len() != 1) {
            return None;
        }
        let mut s = String::from("x,y,z,q1,q2,q3,c1,c2,c3,id\n");
        for p in &self.poses {
            let x = self.frame.to_machine(&p.shots[0].tracker);
            s += &format!(
                "{},{},{},{},{},{},{},{},{},{}\n",
                x.x,
                x.y,
                x.z,
                p.readings[0],
                p.readings[1],
                p.readings[2],
                p.bits[0],
                p.bits[1],
                p.bits[2],
                p.id
            );
        }
        Some(s)
    }

    /// Writes the session's files into `dir` (see the module documentation).
    pub fn write(&self, dir: &Path) -> std::io::Result<SessionFiles> {
        let files = SessionFiles {
            true_geometry: dir.join("true-geometry.json"),
            nominal_geometry: dir.join("nominal-geometry.json"),
            tracker: dir.join("tracker.csv"),
            controller: dir.join("controller.csv"),
            reference_points: dir.join("reference-points.csv"),
            reference_shots: dir.join("reference-shots.csv"),
            true_frame: dir.join("true-frame.json"),
        };
        std::fs::write(
            &files.true_geometry,
            self.truth.to_json("true machine (reference simulation)"),
        )?;
        std::fs::write(
            &files.nominal_geometry,
            self.nominal
                .to_json("nominal machine (reference simulation)"),
        )?;
        std::fs::write(&files.tracker, self.tracker_csv())?;
        std::fs::write(&files.controller, self.controller_csv())?;
        std::fs::write(&files.reference_points, self.reference_points_csv())?;
        std::fs::write(&files.reference_shots, self.reference_shots_csv())?;
        std::fs::write(&files.true_frame, self.frame.to_json())?;
        Ok(files)
    }
}

#[cfg(test)]
mod tests {
    use super::super::frame::fit_rigid;
    use super::super::kinematics::{bits_of, fk_readings};
    use super::*;
    use crate::reference::M3;

    #[test]
    fn the_true_machine_lies_within_the_stated_perturbations() {
        let nominal = SessionOptions::default().nominal;
        let p = Perturbation::default();
        let truth = perturbed_machine(&nominal, &p, 7);
        let mut largest = [0.0f64; 4];
        for (t, n) in truth.links.iter().zip(&nominal.links) {
            largest[0] = largest[0].max((t.length - n.length).abs());
            largest[1] = largest[1].max((t.base - n.base).abs().max());
            largest[1] = largest[1].max((t.platform - n.platform).abs().max());
        }
        for (t, n) in truth.tracks.iter().zip(&nominal.tracks) {
            largest[2] = largest[2].max((t.origin - n.origin).abs().max());
            let angle = t.direction.cross(&n.direction).norm().asin();
            assert!(angle <= 2f64.sqrt() * 0.5e-3 + 1e-12, "{angle}");
            assert!(t.encoder_offset.abs() <= 0.5e-3);
            assert!((t.direction.norm() - 1.0).abs() < 1e-15);
        }
        for (t, n) in truth.targets.iter().zip(&nominal.targets) {
            largest[3] = largest[3].max((t.offset - n.offset).abs().max());
        }
        assert_eq!(truth.tool, nominal.tool);
        let bounds = [2e-3, 1e-3, 0.5e-3, 1e-3];
        for k in 0..4 {
            // Inside the bound, and not far below it (30 uniform draws or more).
            assert!(
                largest[k] <= bounds[k] && largest[k] > 0.5 * bounds[k],
                "{largest:?}"
            );
        }
        assert_eq!(perturbed_machine(&nominal, &p, 7), truth);
        assert_ne!(perturbed_machine(&nominal, &p, 8), truth);
        assert_eq!(
            perturbed_machine(&nominal, &Perturbation::none(), 7),
            nominal
        );
    }

    #[test]
    fn a_session_is_consistent_with_its_truth() {
        let opts = SessionOptions::default();
        let start = std::time::Instant::now();
        let s = Session::simulate(&opts).unwrap();
        let seconds = start.elapsed().as_secs_f64();
        eprintln!(
            "60-pose session simulated in {:.1} ms ({} candidates rejected)",
            seconds * 1e3,
            s.rejected
        );
        assert!(seconds < 2.0, "{seconds} s");
        assert_eq!(s.poses.len(), 60);
        assert_eq!(Session::simulate(&opts).unwrap(), s);

        // The frame: proper, tilted at most 3 degrees, translated at most 30 m per axis.
        let r = s.frame.rotation;
        assert!((r.transpose() * r - M3::identity()).abs().max() < 1e-14);
        assert!((r * V3::z()).z >= 3f64.to_radians().cos() - 1e-15);
        assert!(s.frame.translation.abs().max() <= 30.0);

        let mut worst_shot = 0.0f64;
        for p in &s.poses {
            assert_eq!(p.shots.len(), 3);
            assert_eq!(bits_of(&s.truth, &p.pose, p.q), Some([1, 1, 1]));
            let cond = condition(&dq_dpoint(&s.truth, &p.pose.t, &V3::zeros(), p.bits).unwrap());
            assert!(cond <= 50.0);
            for k in 0..3 {
                assert!((DEFAULT_BOX.0[k]..=DEFAULT_BOX.1[k]).contains(&p.pose.t[k]));
            }
            // The readings' forward kinematics is the true pose, to the encoder noise.
            let f = fk_readings(&s.truth, p.readings, p.bits, &p.pose).unwrap();
            assert!((f.t - p.pose.t).norm() < 50e-6);
            for (shot, (name, offset)) in p.shots.iter().zip(s.truth.measured_offsets()) {
                assert_eq!(shot.target, name);
                assert!((shot.machine - p.pose.point(&offset)).norm() < 1e-15);
                let e = (s.frame.to_machine(&shot.tracker) - shot.machine).norm();
                worst_shot = worst_shot.max(e);
            }
        }
        // 180 shots of 10 µm per axis: all within 6 sigma in 3-D, some beyond 1 sigma.
        assert!(worst_shot < 60e-6 && worst_shot > 10e-6, "{worst_shot}");

        // The nests place the tracker: a rigid fit of the shots to the known points is the
        // true frame to a few micrometres over the machine.
        let shots: Vec<V3> = s.nests.iter().map(|n| n.tracker).collect();
        let known: Vec<V3> = s.nests.iter().map(|n| n.machine).collect();
        let fit = fit_rigid(&shots, &known);
        for n in &s.nests {
            assert!((fit.to_machine(&n.tracker) - n.machine).norm() < 10e-6);
            assert!((fit.to_machine(&n.tracker) - s.frame.to_machine(&n.tracker)).norm() < 10e-6);
        }
    }

    #[test]
    fn the_files_are_the_workshops() {
        let opts = SessionOptions {
            poses: 5,
            ..SessionOptions::default()
        };
        let s = Session::simulate(&opts).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let files = s.write(dir.path()).unwrap();
        let read = |p: &PathBuf| std::fs::read_to_string(p).unwrap();

        let truth = Machine::from_json(&read(&files.true_geometry)).unwrap();
        assert_eq!(truth, s.truth);
        let nominal = Machine::from_json(&read(&files.nominal_geometry)).unwrap();
        assert_eq!(nominal, opts.nominal);
        assert_eq!(Frame::from_json(&read(&files.true_frame)).unwrap(), s.frame);

        let tracker = read(&files.tracker);
        let rows: Vec<Vec<&str>> = tracker.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(rows[0], ["id", "target", "x", "y", "z"]);
        assert_eq!(rows.len(), 1 + 5 * 3);
        assert_eq!(rows[1][..2], ["P1", "R1"]);
        assert_eq!(rows[3][..2], ["P1", "R3"]);
        let x: f64 = rows[2][2].parse().unwrap();
        assert_eq!(x, s.poses[0].shots[1].tracker.x * 1e3);

        let log = read(&files.controller);
        let rows: Vec<Vec<&str>> = log.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(rows[0], ["id", "q1", "q2", "q3", "c1", "c2", "c3"]);
        assert_eq!(rows[5][0], "P5");
        assert_eq!(rows[5][4..], ["1", "1", "1"]);
        let q2: f64 = rows[5][2].parse().unwrap();
        assert!((q2 * 1e-3 - s.poses[4].readings[1]).abs() < 1e-15);

        let points = read(&files.reference_points);
        assert!(points.starts_with("id,x,y,z\nN1,400,-900,0\n"), "{points}");
        assert_eq!(points.lines().count(), 7);
        let shots = read(&files.reference_shots);
        assert_eq!(shots.lines().count(), 7);
        assert!(shots.lines().nth(6).unwrap().starts_with("N6,"));
        assert!(s.machine_measurements_csv().is_none());

        // One reflector: no target column; no reflector: the TCP is measured; metres.
        let mut one = opts.clone();
        one.nominal.targets.truncate(1);
        one.tracker_units = Units::M;
        let s1 = Session::simulate(&one).unwrap();
        assert!(s1.tracker_csv().starts_with("id,x,y,z\nP1,"));
        let mut none = opts.clone();
        none.nominal.targets.clear();
        let s0 = Session::simulate(&none).unwrap();
        assert_eq!(s0.poses[0].shots[0].target, None);
        assert_eq!(s0.poses[0].shots[0].machine, s0.poses[0].pose.t);
        assert!(s0.truth.to_json("x").find("targets").is_none());
        let m = s0.machine_measurements_csv().unwrap();
        assert!(m.starts_with("x,y,z,q1,q2,q3,c1,c2,c3,id\n"));
        // Same seed, same truth and poses whatever the reflectors.
        assert_eq!(s0.poses[3].pose, s.poses[3].pose);
    }

    /// In the default box the condition of `dq/dt` is 5 to 10, so the limit of 50 keeps all;
    /// a limit of 6 rejects some, and a box that reaches above the workspace rejects the
    /// unreachable positions; every kept pose obeys both.
    #[test]
    fn poses_are_rejected_when_unreachable_or_ill_conditioned() {
        let m = perturbed_machine(&Machine::nominal(), &Perturbation::default(), 2);
        let (kept, rejected) = reachable_poses(&m, DEFAULT_BOX, [1, 1, 1], 50.0, 30, 5).unwrap();
        assert_eq!((kept.len(), rejected), (30, 0));
        let (kept, rejected) = reachable_poses(&m, DEFAULT_BOX, [1, 1, 1], 6.0, 30, 5).unwrap();
        assert!(rejected > 0);
        for s in &kept {
            assert!(condition(&dq_dpoint(&m, &s.pose.t, &V3::zeros(), [1, 1, 1]).unwrap()) <= 6.0);
        }
        let high = ([0.9, -0.1, 1.2], [1.9, 0.4, 1.8]);
        let (kept, rejected) = reachable_poses(&m, high, [1, 1, 1], 50.0, 30, 5).unwrap();
        assert!(rejected > 0);
        assert!(kept.iter().all(|s| s.pose.t.z >= 1.2));
        assert!(
            reachable_poses(
                &m,
                ([0.9, 0.0, 3.0], [1.0, 0.1, 3.1]),
                [1, 1, 1],
                50.0,
                3,
                5
            )
            .unwrap_err()
            .contains("only 0 of 3")
        );
    }

    #[test]
    fn noise_options_act_as_stated() {
        let opts = SessionOptions {
            poses: 40,
            tracker_sigma_um: 0.0,
            encoder_sigma_um: 0.0,
            nest_sigma_um: 0.0,
            frame: TrackerFrame::Given(Frame::identity()),
            ..SessionOptions::default()
        };
        let s = Session::simulate(&opts).unwrap();
        for p in &s.poses {
            assert_eq!(p.readings, s.truth.readings(p.q));
            for shot in &p.shots {
                assert_eq!(shot.tracker, shot.machine);
            }
        }
        let res = SessionOptions {
            encoder_sigma_um: 1.0,
            encoder_resolution_um: 5.0,
            ..opts.clone()
        };
        let s = Session::simulate(&res).unwrap();
        let mut sum = 0.0;
        for p in &s.poses {
            for a in 0..3 {
                let steps = p.readings[a] / 5e-6;
                assert!((steps - steps.round()).abs() < 1e-6);
                sum += (p.readings[a] - s.truth.readings(p.q)[a]).powi(2);
            }
        }
        // Rounding to 5 µm with 1 µm noise: RMS about sqrt(1 + 25/12) = 1.76 µm.
        let rms = (sum / 120.0).sqrt();
        assert!(rms > 1.2e-6 && rms < 2.4e-6, "{rms}");
    }
}
