//! Analytic Jacobians of the thesis IK: `dq/dTCP` and `dq/d[L1, L2_1, L3_1]`, through the
//! platform angle (Eq. 3.26) and the arm roots (Eq. 3.6-3.8).

use super::{AngleReading, ThesisModel, check_finite_point, ik::unreachable};
use crate::{Config, KinError, Mat3, Vec3};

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

impl ThesisModel {
    /// The rotation at the TCP with the derivatives of the angle used.
    fn tilt(&self, tcp: &Vec3) -> Result<Tilt, KinError> {
        let (cos, sin, laux, c) = self.rotation_at(tcp)?;
        let (aux_dy, dz) = self.terms().aux(tcp.y, tcp.z);
        let den = laux + self.terms().l5();
        // dLauxXZ/dY and dLauxXZ/dL3_1 of LauxXZ = sqrt(L3_1^2 - L4^2 - (Y - Db.y)^2).
        let (dlaux_dy, dlaux_dl31) = (-aux_dy / laux, self.lengths()[2] / laux);
        // dc/dZ = 1/den; dc/dLaux = -dz/den^2.
        let dc_dz = 1.0 / den;
        let dc_dlaux = -dz / (den * den);
        let s0 = (1.0 - c * c).max(0.0).sqrt();
        // d acos(c)/dc = -1/sqrt(1 - c^2); at |c| = 1 the derivative is unbounded.
        let dacos = if s0 > 0.0 { -1.0 / s0 } else { f64::INFINITY };
        let scale = match self.angles() {
            AngleReading::Radians => 1.0,
            AngleReading::ThesisDegrees => 180.0 / std::f64::consts::PI,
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

    /// Inverse kinematics with its Jacobians: `q`, `dq/dTCP` (row i = arm i) and
    /// `dq/d[L1, L2_1, L3_1]`.
    pub fn ik_jacobians(&self, tcp: &Vec3, config: Config) -> Result<(Vec3, Mat3, Mat3), KinError> {
        check_finite_point(tcp, "TCP position")?;
        let t = self.tilt(tcp)?;
        let lengths = self.lengths();
        let mut q = Vec3::zeros();
        let mut jt = Mat3::zeros();
        let mut jl = Mat3::zeros();
        for i in 0..3 {
            let [px, pz] = self.pin_offset_xz(i);
            let s = config.sign(i);
            let [x, dy, dz, r] = self.arm_terms(t.cos, t.sin, tcp, i);
            if r.is_nan() || r < 0.0 {
                return Err(unreachable(i, tcp, dy * dy, dz, lengths[i]));
            }
            let root = r.sqrt();
            q[i] = x + s * root;
            // q = p_x + s sqrt(L^2 - (b_y - p_y)^2 - (b_z - p_z)^2)
            // dq/dp = (1, s dy/root, s dz/root), dq/dL = s L/root.
            let dq_dp = Vec3::new(1.0, s * dy / root, s * dz / root);
            // dp/dbeta = dRotY/dbeta * pin.
            let dp_dbeta = Vec3::new(-t.sin * px + t.cos * pz, 0.0, -t.cos * px - t.sin * pz);
            let dq_dbeta = dq_dp.dot(&dp_dbeta);
            jt[(i, 0)] = dq_dp.x;
            jt[(i, 1)] = dq_dp.y + dq_dbeta * t.dbeta_dy;
            jt[(i, 2)] = dq_dp.z + dq_dbeta * t.dbeta_dz;
            jl[(i, i)] += s * lengths[i] / root;
            jl[(i, 2)] += dq_dbeta * t.dbeta_dl31;
        }
        Ok((q, jt, jl))
    }
}
