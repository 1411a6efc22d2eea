//! The residual of one measurement, in joint or Cartesian space, and its derivatives with
//! respect to the raw geometry parameters through the implicit function theorem.
//!
//! # Joint space (the thesis's choice)
//!
//! `r = (q_measured - e) - IK(t_measured; p)`, metres of cart position, `e` the encoder
//! offsets. The 6-link IK solves the link equations `g(t, delta, q; p) = 0` (six equations,
//! [`LinkModel::residuals`](tau_kin::links::LinkModel::residuals)) for the cart positions `q`
//! and the platform rotation `delta` at the given `t`. Differentiating `g = 0`:
//!
//! ```text
//! [dg/dq | dg/ddelta] [dq/dp; ddelta/dp] = -dg/dp      =>  dr/dp = -dq/dp,  dr/de = -I
//! ```
//!
//! # Cartesian space
//!
//! `r = t_measured - FK(q_measured - e; p)`, metres of TCP position, the FK solution nearest
//! the measured TCP. With `t` and `delta` the unknowns at the given `q`:
//!
//! ```text
//! [dg/dt | dg/ddelta] [dt/dp; ddelta/dp] = -dg/dp       =>  dr/dp = -dt/dp
//! [dg/dt | dg/ddelta] [dt/dq; ddelta/dq] = -dg/dq       =>  dr/de = +dt/dq
//! ```
//!
//! For the thesis model (no rotation unknowns) the IK `q(t; L)` is explicit: in joint space
//! `dr/dL = -dq/dL`; in Cartesian space `q(FK(q; L); L) = q` gives `dt/dL = -(dq/dt)^-1 dq/dL`
//! and `dr/dL = (dq/dt)^-1 dq/dL`.
//!
//! Each residual also carries its sensitivity to the measurement noise, for weighting:
//! joint space `dr/d(t noise) = -dq/dt`, `dr/d(encoder noise) = I`; Cartesian space
//! `dr/d(t noise) = I`, `dr/d(encoder noise) = -dt/dq`.

use nalgebra::{Matrix6, Matrix6xX, SMatrix};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tau_data::Measurement;
use tau_kin::linalg::{solve3, solve6_both};
use tau_kin::links::{N_PARAMS, TRACK_PARAMS_START};
use tau_kin::{KinError, Machine, Mat3, Point, Vec3};

/// Where the residuals of the identification are taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ResidualKind {
    /// `r = q_measured - offset - IK(t_measured)`, metres of cart position (the thesis's).
    #[default]
    Joint,
    /// `r = t_measured - FK(q_measured - offset)`, metres of TCP position.
    Cartesian,
}

impl ResidualKind {
    /// The name used on the command line and in files: `joint` or `cartesian`.
    pub fn as_str(self) -> &'static str {
        match self {
            ResidualKind::Joint => "joint",
            ResidualKind::Cartesian => "cartesian",
        }
    }
}

impl fmt::Display for ResidualKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ResidualKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "joint" => Ok(ResidualKind::Joint),
            "cartesian" => Ok(ResidualKind::Cartesian),
            other => Err(format!(
                "unknown residual {other:?}; expected joint or cartesian"
            )),
        }
    }
}

/// The residual of one measurement (see the module docs), metres.
pub fn residual(kin: &Machine, m: &Measurement, kind: ResidualKind) -> Result<Vec3, KinError> {
    match kind {
        ResidualKind::Joint => {
            let q = kin.ik(&m.tcp, m.config)?;
            Ok(kin.positions_from_readings(&m.q) - q)
        }
        ResidualKind::Cartesian => {
            let q = kin.positions_from_readings(&m.q);
            Ok(m.tcp - kin.fk(&q, m.config, &m.tcp)?)
        }
    }
}

/// Derivatives of a residual with respect to the raw parameters of its kinematics.
#[derive(Clone, Debug)]
pub(crate) enum RawJacobian {
    /// `dr/d[L1, L2_1, L3_1]` of the thesis model.
    Thesis(Mat3),
    /// `dr/dp` for the 63 flat 6-link parameters
    /// ([`LinkGeometry::param_names`](tau_kin::links::LinkGeometry::param_names)), the encoder
    /// offset columns included.
    Links(Box<SMatrix<f64, 3, N_PARAMS>>),
}

/// A residual with its parameter and noise derivatives.
#[derive(Clone, Debug)]
pub(crate) struct ResidualJacobian {
    /// The residual, metres.
    pub r: Vec3,
    /// `dr/d(raw parameters)`.
    pub raw: RawJacobian,
    /// `dr/d(tracker error of the measured TCP)`.
    pub d_tracker: Mat3,
    /// `dr/d(encoder error of the readings)`.
    pub d_encoder: Mat3,
}

/// The columns `columns` of the constraint Jacobian `params`, side by side.
fn gather(params: &SMatrix<f64, 6, N_PARAMS>, columns: &[usize]) -> Matrix6xX<f64> {
    Matrix6xX::from_fn(columns.len(), |r, c| params[(r, columns[c])])
}

/// The first three rows of the solved columns `x`, each in its raw column `columns[c]`, the
/// other columns zero.
fn scatter(x: &Matrix6xX<f64>, columns: &[usize]) -> SMatrix<f64, 3, N_PARAMS> {
    let mut raw = SMatrix::<f64, 3, N_PARAMS>::zeros();
    for (c, &k) in columns.iter().enumerate() {
        raw.fixed_view_mut::<3, 1>(0, k)
            .copy_from(&x.fixed_view::<3, 1>(0, c));
    }
    raw
}

/// The `Singular` error of a failed solve at `at`, naming `solver`.
fn singular(solver: &'static str, at: &Vec3) -> impl FnOnce(f64) -> KinError {
    let at = Point::from(at);
    move |condition| KinError::Singular {
        solver,
        at,
        condition,
    }
}

/// The residual of `m` and its derivatives (see the module docs). Of a 6-link machine's raw
/// Jacobian only the columns `columns` (ascending) are computed, the others left zero: a model
/// that moves 6 of the 63 raw parameters solves for 6 columns, not 63 (each column's solution
/// is the same bits either way, [`solve6_both`]); the encoder offsets' columns are always
/// filled.
pub(crate) fn residual_jacobian(
    kin: &Machine,
    m: &Measurement,
    kind: ResidualKind,
    columns: &[usize],
) -> Result<ResidualJacobian, KinError> {
    match (kin, kind) {
        (Machine::Thesis(model), ResidualKind::Joint) => {
            let (q, jt, jl) = model.ik_jacobians(&m.tcp, m.config)?;
            Ok(ResidualJacobian {
                r: m.q - q,
                raw: RawJacobian::Thesis(-jl),
                d_tracker: -jt,
                d_encoder: Mat3::identity(),
            })
        }
        (Machine::Thesis(model), ResidualKind::Cartesian) => {
            let t = model.fk(&m.q, m.config, Some(&m.tcp))?;
            let (_, jt, jl) = model.ik_jacobians(&t, m.config)?;
            let inv = solve3(&jt, &Mat3::identity()).map_err(singular("Cartesian residual", &t))?;
            Ok(ResidualJacobian {
                r: m.tcp - t,
                raw: RawJacobian::Thesis(inv * jl),
                d_tracker: Mat3::identity(),
                d_encoder: -inv,
            })
        }
        (Machine::Links(model), ResidualKind::Joint) => {
            let (q, pose) = model.ik(&m.tcp, m.config)?;
            let cj = model.jacobians(&pose, &q);
            let mut a = Matrix6::zeros();
            a.fixed_view_mut::<6, 3>(0, 0).copy_from(&cj.q);
            a.fixed_view_mut::<6, 3>(0, 3)
                .copy_from(&cj.pose.fixed_view::<6, 3>(0, 3));
            let jt: SMatrix<f64, 6, 3> = cj.pose.fixed_view::<6, 3>(0, 0).into_owned();
            let (xp, xt) = solve6_both(&a, &gather(&cj.params, columns), &jt, f64::INFINITY)
                .map_err(singular("joint-space residual", &m.tcp))?;
            // dq/dp = -xp[0..3]; r = q_m - e - q  =>  dr/dp = xp[0..3].
            let mut raw = scatter(&xp, columns);
            for arm in 0..3 {
                raw[(arm, TRACK_PARAMS_START + 7 * arm + 6)] = -1.0;
            }
            Ok(ResidualJacobian {
                r: model.geometry().positions_from_readings(&m.q) - q,
                raw: RawJacobian::Links(Box::new(raw)),
                // dq/dt = -xt[0..3], and dr/dt = -dq/dt.
                d_tracker: xt.fixed_rows::<3>(0).into_owned(),
                d_encoder: Mat3::identity(),
            })
        }
        (Machine::Links(model), ResidualKind::Cartesian) => {
            let q = model.geometry().positions_from_readings(&m.q);
            let pose = model.fk(&q, m.config, Some(&m.tcp))?;
            let cj = model.jacobians(&pose, &q);
            let (xp, xq) =
                solve6_both(&cj.pose, &gather(&cj.params, columns), &cj.q, f64::INFINITY)
                    .map_err(singular("Cartesian residual", &pose.t))?;
            // dt/dp = -xp[0..3] and r = t_m - t  =>  dr/dp = xp[0..3];
            // dt/dq = -xq[0..3] and dr/de = dt/dq.
            let mut raw = scatter(&xp, columns);
            let dt_dq: Mat3 = -xq.fixed_rows::<3>(0).into_owned();
            for arm in 0..3 {
                raw.set_column(TRACK_PARAMS_START + 7 * arm + 6, &dt_dq.column(arm));
            }
            Ok(ResidualJacobian {
                r: m.tcp - pose.t,
                raw: RawJacobian::Links(Box::new(raw)),
                d_tracker: Mat3::identity(),
                d_encoder: -dt_dq,
            })
        }
    }
}
