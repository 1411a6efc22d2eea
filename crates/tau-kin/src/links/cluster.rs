//! The reduced 3-link (cluster) model: each cluster collapsed into one link, in closed form.
//!
//! With `R = I` every link of arm `a` constrains the TCP alone, through its offset
//! `e_j = b_j - p_j`: `|o_a + q_a u_a + e_j - t| = L_j`. The reduced model keeps one link per
//! arm with the cluster means `e_a = mean(e_j)` and `L_a = mean(L_j)`; on nominal geometry the
//! links of a cluster are parallel and equal, so it is the 6-link model exactly.

use super::geometry::{LinkGeometry, N_ARMS};
use crate::{Config, KinError, Point, Vec3};

/// The reduced 3-link model (one collapsed link per arm, `R = I`), closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterModel {
    origin: [Vec3; N_ARMS],
    unit: [Vec3; N_ARMS],
    offset: [Vec3; N_ARMS],
    length: [f64; N_ARMS],
}

fn check_finite(what: &'static str, v: &Vec3) -> Result<(), KinError> {
    match v.iter().find(|c| !c.is_finite()) {
        Some(&value) => Err(KinError::NotFinite { what, value }),
        None => Ok(()),
    }
}

impl ClusterModel {
    /// The reduced model of a 6-link geometry (validated first): per arm the mean offset
    /// `e_a = mean_j(b_j - p_j)` and mean length `L_a = mean_j(L_j)` of its links.
    pub fn from_geometry(g: &LinkGeometry) -> Result<ClusterModel, KinError> {
        g.validate()?;
        let mut offset = [Vec3::zeros(); N_ARMS];
        let mut length = [0.0; N_ARMS];
        for a in 0..N_ARMS {
            let js = g.links_of_arm(a + 1);
            let k = js.len() as f64;
            // On nominal geometry the offsets agree to rounding, so the mean is the common
            // offset and the reduced model is the 6-link model.
            offset[a] = js
                .iter()
                .map(|&j| g.links[j].base - g.links[j].platform)
                .sum::<Vec3>()
                / k;
            length[a] = js.iter().map(|&j| g.links[j].length).sum::<f64>() / k;
        }
        ClusterModel::new(
            std::array::from_fn(|a| g.tracks[a].origin),
            std::array::from_fn(|a| g.tracks[a].direction),
            offset,
            length,
        )
    }

    /// A reduced model from track origins and directions (any non-zero length), the collapsed
    /// links' offsets `e_a` (base joint minus platform joint at `q = 0`, `R = I`) and lengths.
    pub fn new(
        origins: [Vec3; N_ARMS],
        directions: [Vec3; N_ARMS],
        offsets: [Vec3; N_ARMS],
        lengths: [f64; N_ARMS],
    ) -> Result<ClusterModel, KinError> {
        let mut unit = [Vec3::zeros(); N_ARMS];
        for a in 0..N_ARMS {
            let bad = |field: &str, reason: String| KinError::InvalidGeometry {
                field: format!("cluster[{a}].{field}"),
                reason,
            };
            if !(origins[a].iter().all(|c| c.is_finite())) {
                return Err(bad(
                    "origin",
                    format!("must be finite, got {:?}", origins[a]),
                ));
            }
            if !(offsets[a].iter().all(|c| c.is_finite())) {
                return Err(bad(
                    "offset",
                    format!("must be finite, got {:?}", offsets[a]),
                ));
            }
            let Some(u) = crate::unit_direction(&directions[a]) else {
                return Err(bad(
                    "direction",
                    format!("must be finite and non-zero, got {:?}", directions[a]),
                ));
            };
            if !(lengths[a] > 0.0 && lengths[a].is_finite()) {
                return Err(bad(
                    "length",
                    format!("must be positive and finite, got {} m", lengths[a]),
                ));
            }
            unit[a] = u;
        }
        Ok(ClusterModel {
            origin: origins,
            unit,
            offset: offsets,
            length: lengths,
        })
    }

    /// The collapsed links' offsets `e_a = b - p`, metres.
    pub fn offsets(&self) -> &[Vec3; N_ARMS] {
        &self.offset
    }

    /// The collapsed links' lengths `L_a`, metres.
    pub fn lengths(&self) -> &[f64; N_ARMS] {
        &self.length
    }

    /// Inverse kinematics in closed form: with `w = t - o_a - e_a`,
    /// `q_a = u_a·w + s_a sqrt(L_a^2 - |w - (u_a·w) u_a|^2)`, `s_a = +1` for bit 0, `-1` for
    /// bit 1. Metres.
    pub fn ik(&self, t: &Vec3, config: Config) -> Result<Vec3, KinError> {
        check_finite("TCP position", t)?;
        let mut q = Vec3::zeros();
        for a in 0..N_ARMS {
            let w = t - self.origin[a] - self.offset[a];
            let along = self.unit[a].dot(&w);
            let perp2 = (w - along * self.unit[a]).norm_squared();
            let disc = self.length[a] * self.length[a] - perp2;
            if disc < 0.0 {
                return Err(KinError::Unreachable {
                    arm: a + 1,
                    tcp: Point::from(t),
                    needed_m: perp2.sqrt(),
                    length_m: self.length[a],
                });
            }
            q[a] = along + config.sign(a) * disc.sqrt();
        }
        Ok(q)
    }

    /// Both roots of the three-sphere intersection at cart positions `q`: spheres of radius
    /// `L_a` about `c_a = o_a + q_a u_a + e_a`. With `e_x = (c_2 - c_1)/|c_2 - c_1|`, `e_y` the
    /// unit part of `c_3 - c_1` normal to `e_x`, `e_z = e_x × e_y`, `d = |c_2 - c_1|`,
    /// `i = e_x·(c_3 - c_1)`, `j = e_y·(c_3 - c_1)`:
    /// `x = (L_1^2 - L_2^2 + d^2)/(2d)`, `y = (L_1^2 - L_3^2 + i^2 + j^2)/(2j) - i x/j`,
    /// `t = c_1 + x e_x + y e_y ± sqrt(L_1^2 - x^2 - y^2) e_z` (the `+` root first).
    pub fn fk_roots(&self, q: &Vec3) -> Result<[Vec3; 2], KinError> {
        let (foot, ez, z2) = self.intersect(q)?;
        let z = z2.sqrt();
        Ok([foot + z * ez, foot - z * ez])
    }

    /// The starting points of the 6-link FK: [`ClusterModel::fk_roots`], except that spheres
    /// missing each other by less than `slack_m` still give two starts, `foot ± sqrt(-z^2) e_z`:
    /// near the tangency the averaged clusters can miss where the six links still assemble.
    pub(super) fn fk_starts(&self, q: &Vec3, slack_m: f64) -> Result<[Vec3; 2], KinError> {
        match self.intersect(q) {
            Ok((foot, ez, z2)) => {
                let z = z2.abs().sqrt();
                Ok([foot + z * ez, foot - z * ez])
            }
            Err(KinError::NoAssembly { gap_m, .. }) if gap_m < slack_m => {
                let (foot, ez, z2) = self.intersect_unchecked(q)?;
                let z = z2.abs().sqrt();
                Ok([foot + z * ez, foot - z * ez])
            }
            Err(e) => Err(e),
        }
    }

    /// `(foot, e_z, z^2)` of the three-sphere intersection; `NoAssembly` when `z^2 < 0`.
    fn intersect(&self, q: &Vec3) -> Result<(Vec3, Vec3, f64), KinError> {
        let (foot, ez, z2) = self.intersect_unchecked(q)?;
        if z2 < 0.0 {
            let x_y = (foot - self.centre(0, q)).norm();
            return Err(KinError::NoAssembly {
                q: Point::from(q),
                gap_m: x_y - self.length[0],
            });
        }
        Ok((foot, ez, z2))
    }

    fn centre(&self, a: usize, q: &Vec3) -> Vec3 {
        self.origin[a] + q[a] * self.unit[a] + self.offset[a]
    }

    fn intersect_unchecked(&self, q: &Vec3) -> Result<(Vec3, Vec3, f64), KinError> {
        check_finite("cart position", q)?;
        let c: [Vec3; N_ARMS] = std::array::from_fn(|a| self.centre(a, q));
        let [l1, l2, l3] = self.length;
        let c21 = c[1] - c[0];
        let c31 = c[2] - c[0];
        let d = c21.norm();
        let singular = |condition: f64| KinError::Singular {
            solver: "three-sphere intersection",
            at: Point::from(q),
            condition,
        };
        // Coincident or collinear centres leave the circle of solutions undetermined.
        let scale = l1.max(l2).max(l3);
        if d.is_nan() || d <= 1e-9 * scale {
            return Err(singular(f64::INFINITY));
        }
        let ex = c21 / d;
        let i = ex.dot(&c31);
        let ey_raw = c31 - i * ex;
        let j = ey_raw.norm();
        if j.is_nan() || j <= 1e-9 * scale {
            return Err(singular(c31.norm().max(d) / j));
        }
        let ey = ey_raw / j;
        let ez = ex.cross(&ey);
        let x = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
        let y = (l1 * l1 - l3 * l3 + i * i + j * j) / (2.0 * j) - i * x / j;
        let z2 = l1 * l1 - x * x - y * y;
        Ok((c[0] + x * ex + y * ey, ez, z2))
    }

    /// The configuration bits of a TCP position at cart positions `q`: per arm, 0 if
    /// `u_a · (c_a - t) > 0`, 1 if `< 0`, `None` when a link is perpendicular to its track.
    pub fn config_of(&self, t: &Vec3, q: &Vec3) -> Option<Config> {
        let mut bits = [0u8; N_ARMS];
        for (a, bit) in bits.iter_mut().enumerate() {
            let along = self.along(a, t, q);
            if along < 0.0 {
                *bit = 1;
            } else if along.is_nan() || along == 0.0 {
                return None;
            }
        }
        Config::new(bits).ok()
    }

    /// `u_a · (c_a - t)`, metres: positive when the cart is ahead of the platform joint.
    pub(super) fn along(&self, a: usize, t: &Vec3, q: &Vec3) -> f64 {
        self.unit[a].dot(&(self.centre(a, q) - t))
    }

    /// The roots of [`ClusterModel::fk_roots`] that are in configuration `config`, with their
    /// distance from `near` (metres; `NaN` without `near`), nearest first.
    pub fn fk_all(
        &self,
        q: &Vec3,
        config: Config,
        near: Option<&Vec3>,
    ) -> Result<Vec<(Vec3, f64)>, KinError> {
        let roots = self.fk_roots(q)?;
        let mut out: Vec<(Vec3, f64)> = roots
            .iter()
            .filter(|t| self.config_of(t, q) == Some(config))
            .map(|t| (*t, near.map_or(f64::NAN, |n| (t - n).norm())))
            .collect();
        if near.is_some() {
            out.sort_by(|a, b| a.1.total_cmp(&b.1));
        }
        if out.is_empty() {
            let found: Vec<String> = roots
                .iter()
                .map(|t| match self.config_of(t, q) {
                    Some(c) => c.to_string(),
                    None => "none".to_string(),
                })
                .collect();
            return Err(KinError::WrongConfiguration {
                solver: "cluster forward kinematics",
                at: Point::from(q),
                config: config.to_string(),
                detail: format!(
                    "the two roots are in configurations {}",
                    found.join(" and ")
                ),
            });
        }
        Ok(out)
    }

    /// Forward kinematics in closed form: the root of [`ClusterModel::fk_roots`] in
    /// configuration `config`; where both are, the one nearer `near` (the `+e_z` root without
    /// `near`).
    pub fn fk(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Result<Vec3, KinError> {
        Ok(self.fk_all(q, config, near)?[0].0)
    }
}
