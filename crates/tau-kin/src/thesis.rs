//! The thesis's 3-DOF Gantry-Tau model (thesis ch. 3 and the appendix `invkin`).
//!
//! Three links (L1, L2_1, L3_1) join the carts to a platform that turns about y by the angle
//! beta of Eq. 3.26, computed from an auxiliary link of arm 3:
//!
//! ```text
//! L4     = 0.5 sqrt(Dp.z^2 + Ep.z^2 - 2 Dp.z Ep.z cos 120°)            (Eq. 3.21)
//! L5     = sqrt(Dp.z^2 - L4^2)                                          (Eq. 3.22)
//! LauxXZ = sqrt(L3_1^2 - L4^2 - (Y - Db.y)^2)                  (appendix `betafunction`)
//! c      = (Z - Db.z) / (LauxXZ + L5),   beta = acos(c)                 (Eq. 3.26)
//! P      = TCP + RotY(beta) * pin                                (Eq. 3.9, `pinpoint`)
//! q_i    = P_x -/+ sqrt(L_i^2 - (b_y - P_y)^2 - (b_z - P_z)^2)      (Eq. 3.6-3.8, `invkin`)
//! ```
//!
//! The text's Eq. 3.20 (`L_aux = sqrt(L31^2 + L4^2)`) differs from the code; the printed
//! tables follow the code, and so does this module (ERRATA item 2).
//!
//! The appendix passes the degree value of `acosd` to `cos`/`sin`, which take radians. Both
//! readings are offered ([`AngleReading`]); the thesis's printed tables are reproduced by
//! [`AngleReading::ThesisDegrees`] (ERRATA item 1).
//!
//! Deviations from the listing, on purpose: where the listing clamps an imaginary `LauxXZ` to
//! its real part (0) and carries on, or returns the sentinel `9e9` for an unreachable arm,
//! this module returns a typed [`KinError`]. No printed number depends on either case.

use crate::{Config, KinError, Mat3, Point, Vec3};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The thesis geometry compiled into the crate (`geometries/thesis.json`, the appendix `setup`).
pub const THESIS_GEOMETRY_JSON: &str = include_str!("../geometries/thesis.json");

/// The parameters of the appendix `setup`, metres.
///
/// Carts move along x; a cart pin (`Ab`, `Bb`, `Db`) is given at cart position 0, so the pin of
/// cart i sits at `(q_i, b_y, b_z)`. Platform pins (`Ap`, `Bp`, `Dp`) are offsets from the TCP
/// at beta = 0. `L2_2`, `L3_2`, `L3_3` are carried but not used by the 3-DOF model
/// (ERRATA item 12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisGeometry {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// Always `"m"`.
    #[serde(default = "metres")]
    pub units: String,
    /// Length of link 1 (arm 1).
    #[serde(rename = "L1")]
    pub l1: f64,
    /// Length of link 2 (arm 2, the link the model uses).
    #[serde(rename = "L2_1")]
    pub l2_1: f64,
    /// Length of link 3 (arm 2, unused by the 3-DOF model).
    #[serde(rename = "L2_2")]
    pub l2_2: f64,
    /// Length of link 4 (arm 3, the link the model uses).
    #[serde(rename = "L3_1")]
    pub l3_1: f64,
    /// Length of link 5 (arm 3, unused by the 3-DOF model).
    #[serde(rename = "L3_2")]
    pub l3_2: f64,
    /// Length of link 6 (arm 3, unused by the 3-DOF model).
    #[serde(rename = "L3_3")]
    pub l3_3: f64,
    /// Pin A on the cart of arm 1 (x is the cart offset, 0 in the thesis).
    #[serde(rename = "Ab")]
    pub ab: [f64; 3],
    /// Pin B on the cart of arm 2.
    #[serde(rename = "Bb")]
    pub bb: [f64; 3],
    /// Pin D on the cart of arm 3.
    #[serde(rename = "Db")]
    pub db: [f64; 3],
    /// Pin A on the platform, offset from the TCP.
    #[serde(rename = "Ap")]
    pub ap: [f64; 3],
    /// Pin B on the platform, offset from the TCP.
    #[serde(rename = "Bp")]
    pub bp: [f64; 3],
    /// Pin D on the platform, offset from the TCP.
    #[serde(rename = "Dp")]
    pub dp: [f64; 3],
    /// z of pin E on the platform (the second joint of the arm-3 triangle, Eq. 3.21).
    #[serde(rename = "Ep_z")]
    pub ep_z: f64,
}

fn metres() -> String {
    "m".to_string()
}

impl ThesisGeometry {
    /// The appendix `setup`.
    pub fn thesis() -> ThesisGeometry {
        // The compiled-in file is tested to parse; a failure here is a build defect.
        ThesisGeometry::from_json_str(THESIS_GEOMETRY_JSON)
            .expect("the compiled-in thesis geometry is valid")
    }

    /// Parses and validates a geometry file's text.
    pub fn from_json_str(text: &str) -> Result<ThesisGeometry, KinError> {
        let g: ThesisGeometry =
            serde_json::from_str(text).map_err(|e| KinError::InvalidGeometry {
                field: json_error_field(&e),
                reason: e.to_string(),
            })?;
        g.validate()?;
        Ok(g)
    }

    /// The geometry as pretty JSON, in the file format.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("a geometry always serialises")
    }

    /// The three lengths the model uses: `[L1, L2_1, L3_1]`.
    pub fn model_lengths(&self) -> [f64; 3] {
        [self.l1, self.l2_1, self.l3_1]
    }

    /// Checks units, finiteness, positive lengths and a real `L5`.
    pub fn validate(&self) -> Result<(), KinError> {
        if self.units != "m" {
            return Err(invalid(
                "units",
                format!("must be \"m\", found {:?}", self.units),
            ));
        }
        let lengths = [
            ("L1", self.l1),
            ("L2_1", self.l2_1),
            ("L2_2", self.l2_2),
            ("L3_1", self.l3_1),
            ("L3_2", self.l3_2),
            ("L3_3", self.l3_3),
        ];
        for (name, v) in lengths {
            if !v.is_finite() || v <= 0.0 {
                return Err(invalid(
                    name,
                    format!("must be a positive length, found {v}"),
                ));
            }
        }
        let pins = [
            ("Ab", self.ab),
            ("Bb", self.bb),
            ("Db", self.db),
            ("Ap", self.ap),
            ("Bp", self.bp),
            ("Dp", self.dp),
        ];
        for (name, p) in pins {
            for (k, v) in p.iter().enumerate() {
                if !v.is_finite() {
                    return Err(invalid(
                        &format!("{name}[{k}]"),
                        format!("is not finite: {v}"),
                    ));
                }
            }
        }
        if !self.ep_z.is_finite() {
            return Err(invalid("Ep_z", format!("is not finite: {}", self.ep_z)));
        }
        let (l4, l5sq) = aux_triangle(self.dp[2], self.ep_z);
        if l5sq.is_nan() || l5sq < 0.0 || !l4.is_finite() {
            return Err(invalid(
                "Ep_z",
                format!(
                    "with Dp.z = {} gives L5^2 = {l5sq:.6} < 0 (Eq. 3.22 has no real solution)",
                    self.dp[2]
                ),
            ));
        }
        Ok(())
    }
}

fn invalid(field: &str, reason: String) -> KinError {
    KinError::InvalidGeometry {
        field: field.to_string(),
        reason,
    }
}

/// The field named in a serde_json error message (`missing field `L1``), or `(file)`.
fn json_error_field(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    for marker in ["missing field `", "unknown field `", "duplicate field `"] {
        if let Some(start) = msg.find(marker) {
            let rest = &msg[start + marker.len()..];
            if let Some(end) = rest.find('`') {
                return rest[..end].to_string();
            }
        }
    }
    "(file)".to_string()
}

/// `L4` and `L5^2` of Eq. 3.21-3.22. `cos 120° = -1/2` exactly, as MATLAB's `cosd(120)`.
fn aux_triangle(dp_z: f64, ep_z: f64) -> (f64, f64) {
    let l4 = 0.5 * (dp_z * dp_z + ep_z * ep_z + dp_z * ep_z).sqrt();
    (l4, dp_z * dp_z - l4 * l4)
}

/// How the angle beta returned by the appendix `betafunction` reaches `cos`/`sin`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AngleReading {
    /// beta is used as an angle in radians: `cos(beta) = c`, `sin(beta) = sqrt(1 - c^2)`. The
    /// geometrically consistent reading.
    #[default]
    Radians,
    /// The degree value of `acosd(c)` is passed to `cos`/`sin` as if it were radians, as the
    /// appendix code does. Reproduces the printed path tables (ERRATA item 1).
    ThesisDegrees,
}

impl AngleReading {
    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            AngleReading::Radians => "radians",
            AngleReading::ThesisDegrees => "thesis-degrees",
        }
    }
}

impl fmt::Display for AngleReading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for AngleReading {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "radians" => Ok(AngleReading::Radians),
            "thesis-degrees" => Ok(AngleReading::ThesisDegrees),
            other => Err(format!(
                "unknown angle reading {other:?}; expected radians or thesis-degrees"
            )),
        }
    }
}

/// The platform rotation of one pose: the beta actually fed to `RotY` and its derivatives.
#[derive(Clone, Copy, Debug)]
struct Tilt {
    cos: f64,
    sin: f64,
    /// d(beta used)/dY and d(beta used)/dZ.
    dbeta_dy: f64,
    dbeta_dz: f64,
    /// d(beta used)/dL3_1 (through LauxXZ).
    dbeta_dl31: f64,
}

/// One forward-kinematics solution with its distance from the starting guess.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkSolution {
    /// TCP position, metres.
    pub tcp: Vec3,
    /// Distance from the guess, metres.
    pub distance: f64,
}

/// The thesis model: geometry, angle reading and the derived constants L4, L5.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisModel {
    geometry: ThesisGeometry,
    angles: AngleReading,
    lengths: [f64; 3],
    l4: f64,
    l5: f64,
    carts: [Vec3; 3],
    pins: [Vec3; 3],
}

/// The largest residual, metres, that forward kinematics accepts as converged.
pub const FK_TOLERANCE_M: f64 = 1e-12;
const FK_MAX_ITERATIONS: usize = 200;
/// The longest step damped Newton takes, metres: it keeps the iteration near the guess, where
/// several assembly modes lie close together (the thesis reading turns the platform by up to
/// 45 rad per metre of z).
const FK_MAX_STEP_M: f64 = 0.02;

impl ThesisModel {
    /// The default FK start: the middle of the thesis workspace (the line path of Eq. 5.1 runs
    /// x 0.84..2.1, y 0..0.54, z 0.865..1.45).
    pub const DEFAULT_FK_START: [f64; 3] = [1.4, 0.25, 1.1];

    /// A model of `geometry` read with `angles`.
    pub fn new(geometry: ThesisGeometry, angles: AngleReading) -> Result<ThesisModel, KinError> {
        geometry.validate()?;
        let (l4, l5sq) = aux_triangle(geometry.dp[2], geometry.ep_z);
        let v = |p: [f64; 3]| Vec3::new(p[0], p[1], p[2]);
        Ok(ThesisModel {
            lengths: geometry.model_lengths(),
            l4,
            l5: l5sq.sqrt(),
            carts: [v(geometry.ab), v(geometry.bb), v(geometry.db)],
            pins: [v(geometry.ap), v(geometry.bp), v(geometry.dp)],
            geometry,
            angles,
        })
    }

    /// The thesis geometry in the given reading.
    pub fn thesis(angles: AngleReading) -> ThesisModel {
        ThesisModel::new(ThesisGeometry::thesis(), angles).expect("thesis geometry is valid")
    }

    /// The geometry.
    pub fn geometry(&self) -> &ThesisGeometry {
        &self.geometry
    }

    /// The angle reading.
    pub fn angles(&self) -> AngleReading {
        self.angles
    }

    /// The lengths the model uses, `[L1, L2_1, L3_1]`, metres.
    pub fn lengths(&self) -> [f64; 3] {
        self.lengths
    }

    /// The same model with other `[L1, L2_1, L3_1]` (the thesis's three error parameters).
    /// The lengths are not validated here: a non-positive length makes every pose unreachable.
    pub fn with_lengths(&self, lengths: [f64; 3]) -> ThesisModel {
        let mut m = self.clone();
        m.lengths = lengths;
        m.geometry.l1 = lengths[0];
        m.geometry.l2_1 = lengths[1];
        m.geometry.l3_1 = lengths[2];
        m
    }

    /// `L4` and `L5` of Eq. 3.21-3.22, metres.
    pub fn auxiliary_triangle(&self) -> (f64, f64) {
        (self.l4, self.l5)
    }

    /// The angle beta fed to `RotY` at the TCP position (radians in the radian reading; in the
    /// thesis reading the degree value, used as radians).
    pub fn beta(&self, tcp: &Vec3) -> Result<f64, KinError> {
        let c = self.cos_acos(tcp)?.0;
        Ok(match self.angles {
            AngleReading::Radians => c.acos(),
            AngleReading::ThesisDegrees => c.acos().to_degrees(),
        })
    }

    /// `c = (Z - Db.z)/(LauxXZ + L5)` with `LauxXZ` and `dLauxXZ/dY`, `dLauxXZ/dL3_1`.
    fn cos_acos(&self, tcp: &Vec3) -> Result<(f64, f64, f64, f64), KinError> {
        let l31 = self.lengths[2];
        let dy = tcp.y - self.carts[2].y;
        let reach_sq = l31 * l31 - self.l4 * self.l4;
        let a = reach_sq - dy * dy;
        if a.is_nan() || a < 0.0 {
            return Err(KinError::AuxiliaryLink {
                tcp: Point::from(tcp),
                dy_m: dy.abs(),
                reach_m: reach_sq.max(0.0).sqrt(),
            });
        }
        let laux = a.sqrt();
        let den = laux + self.l5;
        let c = (tcp.z - self.carts[2].z) / den;
        if c.is_nan() || c.abs() > 1.0 {
            return Err(KinError::PlatformAngle {
                tcp: Point::from(tcp),
                cos_beta: c,
            });
        }
        Ok((c, den, -dy / laux, l31 / laux))
    }

    fn tilt(&self, tcp: &Vec3) -> Result<Tilt, KinError> {
        let (c, den, dlaux_dy, dlaux_dl31) = self.cos_acos(tcp)?;
        let dz = tcp.z - self.carts[2].z;
        // dc/dZ = 1/den; dc/dLaux = -dz/den^2.
        let dc_dz = 1.0 / den;
        let dc_dlaux = -dz / (den * den);
        let s0 = (1.0 - c * c).max(0.0).sqrt();
        // d acos(c)/dc = -1/sqrt(1 - c^2); at |c| = 1 the derivative is unbounded.
        let dacos = if s0 > 0.0 { -1.0 / s0 } else { f64::INFINITY };
        let (cos, sin, scale) = match self.angles {
            // cos(acos c) = c and sin(acos c) = sqrt(1 - c^2): no trigonometry needed.
            AngleReading::Radians => (c, s0, 1.0),
            AngleReading::ThesisDegrees => {
                let b = c.acos().to_degrees();
                (b.cos(), b.sin(), 180.0 / std::f64::consts::PI)
            }
        };
        let db_dc = scale * dacos;
        Ok(Tilt {
            cos,
            sin,
            dbeta_dy: db_dc * dc_dlaux * dlaux_dy,
            dbeta_dz: db_dc * dc_dz,
            dbeta_dl31: db_dc * dc_dlaux * dlaux_dl31,
        })
    }

    /// The three platform pins at the TCP position (appendix `pinpoint`), metres.
    pub fn platform_pins(&self, tcp: &Vec3) -> Result<[Vec3; 3], KinError> {
        let t = self.tilt(tcp)?;
        Ok(self.pins.map(|p| rot_y(t.cos, t.sin, &p) + tcp))
    }

    /// Inverse kinematics: cart positions `[q1, q2, q3]` for a TCP position and configuration
    /// (Eq. 3.6-3.8 as the appendix `invkin` computes them), metres.
    pub fn ik(&self, tcp: &Vec3, config: Config) -> Result<Vec3, KinError> {
        check_finite_point(tcp, "TCP position")?;
        let t = self.tilt(tcp)?;
        let mut q = Vec3::zeros();
        for i in 0..3 {
            let p = rot_y(t.cos, t.sin, &self.pins[i]) + tcp;
            q[i] = p.x + config.sign(i) * self.root(i, &p, tcp)?.0;
        }
        Ok(q)
    }

    /// `sqrt(L^2 - dy^2 - dz^2)` of arm `i` at platform pin `p`, with `dy`, `dz`.
    fn root(&self, i: usize, p: &Vec3, tcp: &Vec3) -> Result<(f64, f64, f64), KinError> {
        let b = &self.carts[i];
        let l = self.lengths[i];
        let dy = b.y - p.y;
        let dz = b.z - p.z;
        let r = l * l - dy * dy - dz * dz;
        if r.is_nan() || r < 0.0 {
            return Err(KinError::Unreachable {
                arm: i + 1,
                tcp: Point::from(tcp),
                needed_m: (dy * dy + dz * dz).sqrt(),
                length_m: l,
            });
        }
        Ok((r.sqrt(), dy, dz))
    }

    /// Inverse kinematics with its Jacobians: `q`, `dq/dTCP` (row i = arm i) and
    /// `dq/d[L1, L2_1, L3_1]`.
    pub fn ik_jacobians(&self, tcp: &Vec3, config: Config) -> Result<(Vec3, Mat3, Mat3), KinError> {
        check_finite_point(tcp, "TCP position")?;
        let t = self.tilt(tcp)?;
        let mut q = Vec3::zeros();
        let mut jt = Mat3::zeros();
        let mut jl = Mat3::zeros();
        for i in 0..3 {
            let pin = &self.pins[i];
            let p = rot_y(t.cos, t.sin, pin) + tcp;
            let s = config.sign(i);
            let (root, dy, dz) = self.root(i, &p, tcp)?;
            q[i] = p.x + s * root;
            // q = p_x + s sqrt(L^2 - (b_y - p_y)^2 - (b_z - p_z)^2)
            // dq/dp = (1, s dy/root, s dz/root), dq/dL = s L/root.
            let dq_dp = Vec3::new(1.0, s * dy / root, s * dz / root);
            // dp/dbeta = dRotY/dbeta * pin.
            let dp_dbeta = Vec3::new(
                -t.sin * pin.x + t.cos * pin.z,
                0.0,
                -t.cos * pin.x - t.sin * pin.z,
            );
            let dq_dbeta = dq_dp.dot(&dp_dbeta);
            jt[(i, 0)] = dq_dp.x;
            jt[(i, 1)] = dq_dp.y + dq_dbeta * t.dbeta_dy;
            jt[(i, 2)] = dq_dp.z + dq_dbeta * t.dbeta_dz;
            jl[(i, i)] += s * self.lengths[i] / root;
            jl[(i, 2)] += dq_dbeta * t.dbeta_dl31;
        }
        Ok((q, jt, jl))
    }

    /// Forward kinematics: the TCP position that gives cart positions `q` in `config`, reached
    /// from the guess `near` (default [`Self::DEFAULT_FK_START`]).
    ///
    /// A parallel machine has several assembly modes; the solution returned is one reached
    /// from the guess, two ways: damped Newton, and continuation (where the IK is defined at
    /// the guess, the cart positions move in steps from `IK(guess)` to `q` and the TCP is
    /// followed by Newton's method, each step accepted only if Newton contracts). Of the two,
    /// the one nearer the guess is returned. In the thesis reading, where several modes lie
    /// within centimetres of each other and Newton's basins are small, use [`Self::fk_all`].
    pub fn fk(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Result<Vec3, KinError> {
        check_finite_point(q, "cart positions")?;
        let guess = near
            .copied()
            .unwrap_or_else(|| Vec3::from(Self::DEFAULT_FK_START));
        check_finite_point(&guess, "FK start")?;
        match self.solve_from(&guess, q, config) {
            (Ok(a), Some(b)) if (b - guess).norm() < (a - guess).norm() => Ok(b),
            (Ok(a), _) => Ok(a),
            (Err(_), Some(b)) => Ok(b),
            (Err(e), None) => Err(e),
        }
    }

    /// The solutions reached from `start` by damped Newton and by continuation.
    fn solve_from(
        &self,
        start: &Vec3,
        q: &Vec3,
        config: Config,
    ) -> (Result<Vec3, KinError>, Option<Vec3>) {
        let direct = self.newton(start, q, config, FK_MAX_ITERATIONS, true, FK_MAX_STEP_M);
        let followed = self
            .ik(start, config)
            .ok()
            .and_then(|q0| self.follow(start, &q0, q, config))
            .and_then(|t| {
                self.newton(&t, q, config, FK_MAX_ITERATIONS, true, FK_MAX_STEP_M)
                    .ok()
            });
        (direct, followed)
    }

    /// Follows the TCP from `t0` (where IK = `q0`) as the cart positions move to `q`.
    fn follow(&self, t0: &Vec3, q0: &Vec3, q: &Vec3, config: Config) -> Option<Vec3> {
        let (mut s, mut ds, mut t) = (0.0f64, 1.0f64, *t0);
        while s < 1.0 {
            let s_new = (s + ds).min(1.0);
            let target = q0 + (q - q0) * s_new;
            match self.newton(&t, &target, config, 8, false, f64::INFINITY) {
                Ok(t_new) => {
                    (s, t) = (s_new, t_new);
                    ds *= 2.0;
                }
                Err(_) => {
                    ds *= 0.5;
                    if ds < 1e-4 {
                        return None;
                    }
                }
            }
        }
        Some(t)
    }

    /// Newton's method on `IK(t) = q` from `t0`. With `damped`, steps are cut to
    /// `FK_MAX_STEP_M` and halved while the IK is undefined at the new point or the residual
    /// does not decrease, and the iteration
    /// goes on to the limit of double precision; without it, every step must be a full step
    /// that at least halves the one before (the iteration contracts) and the residual must
    /// fall below 1e-10 m within `max_iterations`.
    fn newton(
        &self,
        t0: &Vec3,
        q: &Vec3,
        config: Config,
        max_iterations: usize,
        damped: bool,
        max_step: f64,
    ) -> Result<Vec3, KinError> {
        let mut t = *t0;
        let (qt, mut jac, _) = self.ik_jacobians(&t, config)?;
        let mut r = qt - q;
        let mut iterations = 0;
        let mut last_step = f64::INFINITY;
        let not_converged = |iterations, residual_m| KinError::NotConverged {
            solver: "forward kinematics",
            iterations,
            residual_m,
        };
        while iterations < max_iterations && r.amax() > 0.0 {
            if !damped && r.amax() <= 1e-10 {
                return Ok(t);
            }
            iterations += 1;
            let singular = |condition| KinError::Singular {
                solver: "forward kinematics",
                at: Point::from(&t),
                condition,
            };
            let sv = jac.singular_values();
            let (smax, smin) = (sv.max(), sv.min());
            if smin.is_nan() || smin <= 1e-12 * smax {
                return Err(singular(smax / smin));
            }
            let step = jac.lu().solve(&r).ok_or_else(|| singular(f64::INFINITY))?;
            if !damped {
                let size = step.norm();
                if size > 0.5 * last_step {
                    return Err(not_converged(iterations, r.amax()));
                }
                last_step = size;
                t -= step;
                let (qc, jc, _) = self.ik_jacobians(&t, config)?;
                (jac, r) = (jc, qc - q);
                continue;
            }
            let mut lambda = (max_step / step.norm()).min(1.0);
            let mut accepted = false;
            while lambda > 1e-8 {
                let cand = t - step * lambda;
                if let Ok((qc, jc, _)) = self.ik_jacobians(&cand, config) {
                    let rc = qc - q;
                    if rc.amax() < r.amax() {
                        (t, jac, r, accepted) = (cand, jc, rc, true);
                        break;
                    }
                }
                lambda *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        let tolerance = if damped { FK_TOLERANCE_M } else { 1e-10 };
        if r.amax() <= tolerance {
            Ok(t)
        } else {
            Err(not_converged(iterations, r.amax()))
        }
    }

    /// The documented FK starts of [`Self::fk_all`]: a 5 x 3 x 4 grid over x 0.4..2.4,
    /// y -0.4..0.4, z 0.3..1.5 (metres), after the guess itself.
    pub fn fk_starts(near: &Vec3) -> Vec<Vec3> {
        let mut starts = vec![*near];
        for x in [0.4, 0.9, 1.4, 1.9, 2.4] {
            for y in [-0.4, 0.0, 0.4] {
                for z in [0.3, 0.7, 1.1, 1.5] {
                    starts.push(Vec3::new(x, y, z));
                }
            }
        }
        starts
    }

    /// Every FK solution reached from [`Self::fk_starts`] (by damped Newton and by
    /// continuation, see [`Self::fk`]), distinct to 1e-8 m, nearest to the guess first.
    pub fn fk_all(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Vec<FkSolution> {
        let guess = near
            .copied()
            .unwrap_or_else(|| Vec3::from(Self::DEFAULT_FK_START));
        let mut found: Vec<FkSolution> = Vec::new();
        if check_finite_point(q, "cart positions").is_err() {
            return found;
        }
        for start in Self::fk_starts(&guess) {
            let (direct, followed) = self.solve_from(&start, q, config);
            for t in [direct.ok(), followed].into_iter().flatten() {
                if found.iter().all(|s| (s.tcp - t).amax() > 1e-8) {
                    found.push(FkSolution {
                        tcp: t,
                        distance: (t - guess).norm(),
                    });
                }
            }
        }
        found.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        found
    }

    /// The thesis's configuration rule (appendix `optimalpath`): start from `1,1,1`; for each
    /// arm in order, where its q is negative, set its bit to 0 and solve again. Returns the
    /// configuration and q.
    pub fn thesis_configuration(&self, tcp: &Vec3) -> Result<(Config, Vec3), KinError> {
        let mut config = Config::THESIS_DEFAULT;
        let mut q = self.ik(tcp, config)?;
        for arm in 0..3 {
            if q[arm] < 0.0 {
                config = config.with_bit(arm, 0)?;
                q = self.ik(tcp, config)?;
            }
        }
        Ok((config, q))
    }
}

/// `RotY(beta) * p` with `cos beta`, `sin beta` given (Eq. 3.15).
fn rot_y(c: f64, s: f64, p: &Vec3) -> Vec3 {
    Vec3::new(c * p.x + s * p.z, p.y, -s * p.x + c * p.z)
}

fn check_finite_point(v: &Vec3, what: &'static str) -> Result<(), KinError> {
    for &c in v.iter() {
        if !c.is_finite() {
            return Err(KinError::NotFinite { what, value: c });
        }
    }
    Ok(())
}

/// The thesis's line path (appendix `optimalpath`): `n` points from (2.1, 0, 1.45), stepping
/// x by -(2.1 - 0.7)/n, y by 0.6/n and z by -(1.45 - 0.8)/n. The printed path has n = 10
/// (ERRATA item 7).
pub fn thesis_line_points(n: usize) -> Vec<Vec3> {
    let mut pts = Vec::with_capacity(n);
    let (x0, y0, z0) = (2.1, 0.0, 1.45);
    let (mut x, mut y, mut z) = (x0, y0, z0);
    let nf = n as f64;
    for i in 0..n {
        if i > 0 {
            // The same recurrence as the listing, so rounding matches it.
            x -= (x0 - 0.7) / nf;
            y += 0.6 / nf;
            z -= (z0 - 0.8) / nf;
        }
        pts.push(Vec3::new(x, y, z));
    }
    pts
}

/// The thesis's circle path (Eq. 5.4): four points of a circle of radius 0.5 m about
/// (1.2, 0, 0.8) in the x-z plane, each in configuration `1,1,1` (Eq. 5.5).
pub fn thesis_circle_points() -> Vec<Vec3> {
    vec![
        Vec3::new(0.7, 0.0, 0.8),
        Vec3::new(1.2, 0.0, 1.3),
        Vec3::new(1.7, 0.0, 0.8),
        Vec3::new(1.2, 0.0, 0.3),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auxiliary_triangle_is_the_closed_form() {
        // Dp.z = Ep.z = -0.065: L4 = 0.065 sqrt(3)/2, L5 = 0.065/2.
        let m = ThesisModel::thesis(AngleReading::Radians);
        let (l4, l5) = m.auxiliary_triangle();
        assert!((l4 - 0.065 * 3f64.sqrt() / 2.0).abs() < 1e-15);
        assert!((l5 - 0.0325).abs() < 1e-15);
    }

    #[test]
    fn readings_parse_and_print() {
        for a in [AngleReading::Radians, AngleReading::ThesisDegrees] {
            assert_eq!(a.as_str().parse::<AngleReading>().unwrap(), a);
        }
        assert!("degrees".parse::<AngleReading>().is_err());
    }

    #[test]
    fn geometry_errors_name_the_field() {
        let bad = THESIS_GEOMETRY_JSON.replace("\"L2_1\": 1.09", "\"L2_1\": -1.09");
        let e = ThesisGeometry::from_json_str(&bad).unwrap_err();
        assert!(e.to_string().contains("L2_1"), "{e}");
        assert!(e.to_string().contains("-1.09"), "{e}");
        let unknown = THESIS_GEOMETRY_JSON.replace("\"L1\"", "\"L9\": 1, \"L1\"");
        let e = ThesisGeometry::from_json_str(&unknown).unwrap_err();
        assert!(
            matches!(e, KinError::InvalidGeometry { ref field, .. } if field == "L9"),
            "{e}"
        );
        let missing = THESIS_GEOMETRY_JSON.replace("\"Ep_z\": -0.065", "\"name2\": 0");
        let missing = missing.replace(",\n  \"name2\": 0", "");
        let e = ThesisGeometry::from_json_str(&missing).unwrap_err();
        assert!(e.to_string().contains("Ep_z"), "{e}");
    }

    #[test]
    fn geometry_round_trips_through_json() {
        let g = ThesisGeometry::thesis();
        assert_eq!(
            ThesisGeometry::from_json_str(&g.to_json_string()).unwrap(),
            g
        );
    }

    #[test]
    fn line_points_match_the_listing_recurrence() {
        let p = thesis_line_points(10);
        assert_eq!(p.len(), 10);
        assert!((p[9] - Vec3::new(0.84, 0.54, 0.865)).amax() < 1e-12);
    }
}
