//! The values of `tau path`, `tau plan` and `tau observability`: library values (metres,
//! regions, error models, poses), the flags' checks done.

use super::{declared, error_model, machine, noise_from_um, poses};
use crate::flags::{ObservabilityArgs, PathArgs, PathKind, PlanArgs, SummaryFormat};
use crate::output::by_fault;
use anyhow::Context;
use std::path::PathBuf;
use tau_data::PoseRows;
use tau_error::{ErrorModel, Noise, PathError, Region, ResidualKind};
use tau_kin::{Config, Machine, ThesisModel, Vec3};
use tau_pipeline::fault::path_fault;
use tau_plan as plan;

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// A region of `--min` / `--max`, refused (exit 2) if it is empty or inverted.
fn region(min: [f64; 3], max: [f64; 3]) -> anyhow::Result<Region> {
    Region::new(min, max).map_err(|e: PathError| by_fault(path_fault(&e), e))
}

/// Refuses a region whose corners can only be millimetres (exit 2, `--min` / `--max`).
fn plausible_region(kin: &Machine, region: &Region) -> anyhow::Result<()> {
    for (flag, corner) in [
        ("--min", region.at([0.0; 3])),
        ("--max", region.at([1.0; 3])),
    ] {
        kin.check_plausible_tcp(&corner).context(flag)?;
    }
    Ok(())
}

/// Refuses a point of `flag` that can only be millimetres or is absurdly far (exit 2): the
/// rule the poses file's reader applies, checked before the file is written.
fn plausible_point(kin: &Machine, flag: &str, p: [f64; 3]) -> anyhow::Result<()> {
    kin.check_plausible_tcp(&v3(p)).context(flag.to_string())
}

/// Refuses a circle with a point the poses file's reader would refuse (exit 2, `--center`,
/// `--radius`): the centre, then the point of the circle's sphere farthest from the
/// machine's centre, which no point of the circle exceeds.
fn plausible_circle(kin: &Machine, center: [f64; 3], radius: f64) -> anyhow::Result<()> {
    plausible_point(kin, "--center", center)?;
    let c = v3(center);
    let away = c - kin.centre();
    let dir = if away.norm() > 0.0 {
        away.normalize()
    } else {
        Vec3::x()
    };
    let far = c + dir * radius;
    if kin.check_plausible_tcp(&far).is_err() {
        anyhow::bail!(
            "--radius {}: the circle reaches too far from the machine, more than {} times its \
             size ({:.3} m) from its centre: it looks like millimetres; tau reads metres",
            tau_kin::error::shown(radius),
            tau_kin::PLAUSIBLE_SIZES,
            kin.size_m()
        );
    }
    Ok(())
}

/// The path `tau path` writes, in library values (metres).
pub enum PathSpec {
    /// `line`: `count` points from `from` to `to`.
    Line {
        /// First point.
        from: Vec3,
        /// Last point.
        to: Vec3,
        /// Points.
        count: usize,
        /// Configuration of every point.
        config: Config,
    },
    /// `circle`: `count` points on a circle.
    Circle {
        /// Centre.
        center: Vec3,
        /// Radius, metres.
        radius: f64,
        /// Normal of the circle's plane.
        normal: Vec3,
        /// Points.
        count: usize,
        /// Configuration of every point.
        config: Config,
    },
    /// `grid`: the nodes of a grid over a region.
    Grid {
        /// The region.
        region: Region,
        /// Nodes along x, y, z.
        counts: [usize; 3],
        /// Configuration of every point.
        config: Config,
    },
    /// `random`: valid random poses of a machine in a region.
    Random {
        /// The machine the poses must be valid for.
        machine: Box<Machine>,
        /// The region.
        region: Region,
        /// Poses.
        count: usize,
        /// Configuration of every point.
        config: Config,
        /// The largest condition number of a pose's Jacobian.
        max_condition: f64,
        /// Seed.
        seed: u64,
    },
    /// `thesis-line`: the thesis's line on its model.
    ThesisLine {
        /// The thesis model with the angle reading of `--angles`.
        model: Box<ThesisModel>,
        /// Points.
        count: usize,
    },
    /// `thesis-circle`: the thesis's circle.
    ThesisCircle,
}

/// `tau path`: the path and where its poses go.
pub struct PathJob {
    /// The path.
    pub path: PathSpec,
    /// The poses file, or standard output.
    pub output: Option<PathBuf>,
}

impl PathJob {
    /// The path the flags name; `--config` is refused on the thesis's paths, which fix it.
    pub fn new(a: &PathArgs) -> anyhow::Result<PathJob> {
        if a.config.is_some() {
            match &a.kind {
                PathKind::ThesisLine { .. } => anyhow::bail!(
                    "--config has no effect on thesis-line: the thesis's rule picks each \
                     point's configuration"
                ),
                PathKind::ThesisCircle => anyhow::bail!(
                    "--config has no effect on thesis-circle: its points are in configuration \
                     1,1,1 as the thesis prints them"
                ),
                _ => {}
            }
        }
        let config = a.config.unwrap_or_default();
        let path = match &a.kind {
            PathKind::Line { from, to, count } => {
                let kin = machine(None, None)?;
                plausible_point(&kin, "--from", *from)?;
                plausible_point(&kin, "--to", *to)?;
                PathSpec::Line {
                    from: v3(*from),
                    to: v3(*to),
                    count: *count,
                    config,
                }
            }
            PathKind::Circle {
                center,
                radius,
                normal,
                count,
            } => {
                plausible_circle(&machine(None, None)?, *center, *radius)?;
                PathSpec::Circle {
                    center: v3(*center),
                    radius: *radius,
                    normal: v3(*normal),
                    count: *count,
                    config,
                }
            }
            PathKind::Grid { min, max, counts } => {
                let region = region(*min, *max)?;
                plausible_region(&machine(None, None)?, &region)?;
                PathSpec::Grid {
                    region,
                    counts: *counts,
                    config,
                }
            }
            PathKind::Random {
                min,
                max,
                count,
                seed,
                max_condition,
                geometry,
            } => {
                let machine = machine(geometry.as_deref(), None)?;
                let region = region(*min, *max)?;
                plausible_region(&machine, &region)?;
                PathSpec::Random {
                    machine: Box::new(machine),
                    region,
                    count: *count,
                    config,
                    max_condition: *max_condition,
                    seed: *seed,
                }
            }
            PathKind::ThesisLine { count, angles } => PathSpec::ThesisLine {
                model: Box::new(ThesisModel::thesis(*angles)),
                count: *count,
            },
            PathKind::ThesisCircle => PathSpec::ThesisCircle,
        };
        Ok(PathJob {
            path,
            output: a.output.clone(),
        })
    }
}

/// `tau plan --target-um`: the target and the noise the prediction assumes.
pub struct PlanTarget {
    /// The target, micrometres RMS over the workspace grid.
    pub target_um: f64,
    /// The tracker sigma, micrometres (for the message).
    pub tracker_sigma_um: f64,
    /// The encoder sigma, micrometres (for the message).
    pub encoder_sigma_um: f64,
    /// The noise, metres.
    pub noise: Noise,
}

/// `tau plan`: the error model, the candidates' region and the selection's settings.
pub struct PlanJob {
    /// The error model on its nominal machine.
    pub model: ErrorModel,
    /// The box the candidates are drawn in.
    pub region: Region,
    /// Candidate poses.
    pub candidates: usize,
    /// Poses to choose (without a target).
    pub count: usize,
    /// Configuration of every candidate.
    pub config: Config,
    /// The largest condition number of a candidate's Jacobian.
    pub max_condition: f64,
    /// Seed of the candidates.
    pub seed: u64,
    /// The residual the identification will use.
    pub residual: ResidualKind,
    /// Poses chosen to a predicted accuracy instead of a count.
    pub target: Option<PlanTarget>,
    /// The poses file, or standard output.
    pub output: Option<PathBuf>,
    /// No progress spinner.
    pub quiet: bool,
}

impl PlanJob {
    /// Reads the geometry and builds the error model and the region the flags name.
    pub fn new(a: &PlanArgs) -> anyhow::Result<PlanJob> {
        let kin = machine(a.geometry.as_deref(), None)?;
        let model = error_model(a.error_model, &kin)?;
        let region = region(a.min, a.max)?;
        plausible_region(&kin, &region)?;
        let target = a.target_um.map(|target_um| {
            let tracker = a.tracker_sigma_um.unwrap_or(plan::DEFAULT_TRACKER_SIGMA_UM);
            let encoder = a.encoder_sigma_um.unwrap_or(plan::DEFAULT_ENCODER_SIGMA_UM);
            PlanTarget {
                target_um,
                tracker_sigma_um: tracker,
                encoder_sigma_um: encoder,
                noise: noise_from_um(tracker, encoder, 0.0),
            }
        });
        Ok(PlanJob {
            model,
            region,
            candidates: a.candidates,
            count: a.count,
            config: a.config.unwrap_or_default(),
            max_condition: a.max_condition,
            seed: a.seed,
            residual: a.residual,
            target,
            output: a.output.clone(),
            quiet: a.quiet,
        })
    }
}

/// `tau observability`: the error model and the poses.
pub struct ObservabilityJob {
    /// The error model on its nominal machine.
    pub model: ErrorModel,
    /// The poses, with their lines.
    pub poses: PoseRows,
    /// The residual of the identification.
    pub residual: ResidualKind,
    /// Output format.
    pub format: SummaryFormat,
}

impl ObservabilityJob {
    /// Reads the geometry and the poses the flags name.
    pub fn new(a: &ObservabilityArgs) -> anyhow::Result<ObservabilityJob> {
        let kin = machine(a.geometry.as_deref(), None)?;
        let model = error_model(a.error_model, &kin)?;
        let poses = poses(&a.poses, &kin, &declared(a.units))?;
        Ok(ObservabilityJob {
            model,
            poses,
            residual: a.residual,
            format: a.format,
        })
    }
}
