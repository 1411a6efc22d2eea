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
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let p = Prior::by_class(&["frame.x".to_string()], &[0.5]);
        assert_eq!(p.inv_sigma[0], 0.0);
        assert_eq!(p.residual(0, 7.0), 0.0);
        let p = Prior::by_class(&["L1".to_string()], &[1.25]);
        assert!((p.residual(0, 1.254) - 2.0).abs() < 1e-12);
    }
}
