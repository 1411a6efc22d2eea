//! The covariance of a calibration's estimated parameters, by parameter name: what a
//! calibrated geometry file carries ([`crate::geometry_file`]) and the prediction reads.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use tau_error::{Calibration, ErrorModel, ErrorModelKind, Noise, current_name};
use tau_kin::Machine;

/// The raw parameters of a machine (the thesis model's three lengths, the 6-link model's
/// flat parameters).
fn raw(kin: &Machine) -> Vec<f64> {
    match kin {
        Machine::Thesis(m) => m.lengths().to_vec(),
        Machine::Links(m) => m.geometry().params(),
    }
}

/// The indices of the parameters of `model` that change the machine at `x`: those whose
/// change of 1e-6 (m or rad) changes `model.apply(x)`'s raw parameters. The others (a
/// measurement frame's, say) do not move the TCP and are left out of the prediction, found
/// this way so that any parameter an error model gains is classified by what it does.
pub fn machine_parameters(model: &ErrorModel, x: &[f64]) -> Vec<usize> {
    let Ok(kin) = model.apply(x) else {
        return (0..model.len()).collect();
    };
    let base = raw(&kin);
    (0..model.len())
        .filter(|&i| {
            let mut y = x.to_vec();
            y[i] += 1e-6;
            match model.apply(&y) {
                Ok(k) => raw(&k) != base,
                Err(_) => true,
            }
        })
        .collect()
}

/// A covariance that cannot be used, naming its field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` {reason}")]
pub struct CovarianceError {
    /// The field (`covariance.matrix[2][3]`).
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

/// The covariance of the estimated parameters of a calibration (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterCovariance {
    /// The error model the parameters belong to.
    pub error_model: ErrorModelKind,
    /// The estimated parameters, in the order of the matrix's rows and columns.
    pub parameters: Vec<String>,
    /// The unit of each parameter: `m` or `rad`.
    pub units: Vec<String>,
    /// `s^2 (J^T W J)^-1`, in the parameters' units squared (m^2, m rad, rad^2), row by row.
    pub matrix: Vec<Vec<f64>>,
    /// The variance factor `s^2` it was scaled with (m^2 with unit weights; about 1 with a
    /// noise model).
    pub sigma2: f64,
    /// Residuals minus estimated parameters, `3M - k`.
    pub degrees_of_freedom: usize,
    /// The noise the calibration was weighted with: given, or estimated from its residuals
    /// (the identification's noise estimate).
    pub noise: Option<Noise>,
}

/// The block of a covariance that belongs to the machine's parameters of an error model.
#[derive(Clone, Debug, PartialEq)]
pub struct CovarianceBlock {
    /// The model's indices of the parameters, in the covariance's order.
    pub indices: Vec<usize>,
    /// Their covariance (k x k, parameter units squared).
    pub matrix: DMatrix<f64>,
    /// The covariance's parameters left out: not parameters of the machine.
    pub left_out: Vec<String>,
}

impl ParameterCovariance {
    /// The covariance of `calibration`'s estimated parameters: `corr_ij std_i std_j` over
    /// the parameters with a standard deviation; `None` when it has none.
    pub fn from_calibration(calibration: &Calibration) -> Option<ParameterCovariance> {
        let free: Vec<usize> = (0..calibration.parameters.len())
            .filter(|&i| {
                let p = &calibration.parameters[i];
                !p.fixed && p.std.is_some()
            })
            .collect();
        if free.is_empty() || !calibration.sigma2.is_finite() {
            return None;
        }
        let c = calibration.covariance(&free)?;
        let matrix = (0..free.len())
            .map(|a| (0..free.len()).map(|b| c[(a, b)]).collect())
            .collect();
        Some(ParameterCovariance {
            error_model: calibration.error_model,
            parameters: free
                .iter()
                .map(|&i| calibration.parameters[i].name.clone())
                .collect(),
            units: free
                .iter()
                .map(|&i| calibration.parameters[i].unit.clone())
                .collect(),
            matrix,
            sigma2: calibration.sigma2,
            degrees_of_freedom: calibration.degrees_of_freedom,
            noise: calibration.noise,
        })
    }

    /// The marginal covariance of the parameters for which `keep(name)` holds (the rows and
    /// columns of the others dropped); `None` when none is kept.
    pub fn marginal(&self, keep: impl Fn(&str) -> bool) -> Option<ParameterCovariance> {
        let idx: Vec<usize> = (0..self.parameters.len())
            .filter(|&i| keep(&self.parameters[i]))
            .collect();
        if idx.is_empty() {
            return None;
        }
        Some(ParameterCovariance {
            error_model: self.error_model,
            parameters: idx.iter().map(|&i| self.parameters[i].clone()).collect(),
            units: idx.iter().map(|&i| self.units[i].clone()).collect(),
            matrix: idx
                .iter()
                .map(|&i| idx.iter().map(|&j| self.matrix[i][j]).collect())
                .collect(),
            sigma2: self.sigma2,
            degrees_of_freedom: self.degrees_of_freedom,
            noise: self.noise,
        })
    }

    /// The parameters of a covariance read from a file under their current names
    /// ([`tau_error::renamed`]) for the machine `machine` it belongs to; whether a name
    /// changed.
    pub fn rename_old_parameters(&mut self, machine: &Machine) -> bool {
        let mut changed = false;
        for p in &mut self.parameters {
            let current = current_name(self.error_model, Some(machine), p);
            if current != *p {
                *p = current;
                changed = true;
            }
        }
        changed
    }

    /// Checks the covariance as a file gives it, naming the field under `path`: unique
    /// parameter names, a unit (`m` or `rad`) per parameter, a square finite symmetric matrix
    /// of their size with a non-negative diagonal, a finite non-negative `sigma2`, a valid
    /// noise.
    pub fn check(&self, path: &str) -> Result<(), CovarianceError> {
        let bad = |field: String, reason: String| CovarianceError {
            field: format!("{path}.{field}"),
            reason,
        };
        let n = self.parameters.len();
        if n == 0 {
            return Err(bad("parameters".into(), "is empty".into()));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            if self.parameters[..i].contains(p) {
                return Err(bad(format!("parameters[{i}]"), format!("repeats {p:?}")));
            }
        }
        if self.units.len() != n {
            return Err(bad(
                "units".into(),
                format!("has {} entries, for {n} parameters", self.units.len()),
            ));
        }
        for (i, u) in self.units.iter().enumerate() {
            if u != "m" && u != "rad" {
                return Err(bad(
                    format!("units[{i}]"),
                    format!("must be \"m\" or \"rad\", got {u:?}"),
                ));
            }
        }
        if self.matrix.len() != n {
            return Err(bad(
                "matrix".into(),
                format!("has {} rows, for {n} parameters", self.matrix.len()),
            ));
        }
        for (a, row) in self.matrix.iter().enumerate() {
            if row.len() != n {
                return Err(bad(
                    format!("matrix[{a}]"),
                    format!("has {} columns, for {n} parameters", row.len()),
                ));
            }
        }
        for a in 0..n {
            let d = self.matrix[a][a];
            if !(d.is_finite() && d >= 0.0) {
                return Err(bad(
                    format!("matrix[{a}][{a}]"),
                    format!(
                        "(the variance of `{}`) must be finite and not negative, got {d}",
                        self.parameters[a]
                    ),
                ));
            }
        }
        for a in 0..n {
            for b in 0..n {
                let v = self.matrix[a][b];
                if !v.is_finite() {
                    return Err(bad(
                        format!("matrix[{a}][{b}]"),
                        format!("must be finite, got {v}"),
                    ));
                }
                // Symmetric to rounding of the std x correlation x std products.
                let scale = (self.matrix[a][a] * self.matrix[b][b]).sqrt();
                if (v - self.matrix[b][a]).abs() > 1e-9 * scale {
                    return Err(bad(
                        format!("matrix[{a}][{b}]"),
                        format!(
                            "is {v} but matrix[{b}][{a}] is {}: the matrix must be symmetric",
                            self.matrix[b][a]
                        ),
                    ));
                }
            }
        }
        if let Some((field, reason)) = self.not_semidefinite() {
            return Err(bad(field, reason));
        }
        if !(self.sigma2.is_finite() && self.sigma2 >= 0.0) {
            return Err(bad(
                "sigma2".into(),
                format!("must be finite and not negative, got {}", self.sigma2),
            ));
        }
        if let Some(noise) = &self.noise {
            noise
                .validate()
                .map_err(|e| bad("noise".into(), e.to_string()))?;
        }
        Ok(())
    }

    /// Why the matrix is not positive semidefinite, or `None` where it is. The test is made
    /// on the correlation matrix `D^-1/2 C D^-1/2` (D the diagonal), whose eigenvalues lie in
    /// `[0, n]` for any covariance whatever the parameters' units, so that a variance of
    /// 1e-12 rad^2 beside one of 1e-6 m^2 is tested as strictly; it has the signs of `C`'s
    /// eigenvalues (Sylvester's law of inertia). A zero variance needs a zero row. The matrix
    /// must be square, finite and symmetric with a non-negative diagonal.
    fn not_semidefinite(&self) -> Option<(String, String)> {
        /// Rounding of the correlations a file writes, and of the eigenvalues' computation.
        const TOLERANCE: f64 = 1e-9;
        let n = self.parameters.len();
        let c = DMatrix::from_fn(n, n, |a, b| self.matrix[a][b]);
        let d: Vec<f64> = (0..n).map(|a| c[(a, a)]).collect();
        for a in 0..n {
            if let Some(b) = (0..n).find(|&b| d[a] == 0.0 && c[(a, b)] != 0.0) {
                return Some((
                    format!("matrix[{a}][{b}]"),
                    format!(
                        "is {:e} but the variance of `{}` is 0, so the matrix is not positive \
                         semidefinite, as a covariance is",
                        c[(a, b)],
                        self.parameters[a]
                    ),
                ));
            }
        }
        let smallest = |m: DMatrix<f64>| {
            m.symmetric_eigenvalues()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        };
        let corr = DMatrix::from_fn(n, n, |a, b| {
            if d[a] == 0.0 || d[b] == 0.0 {
                f64::from(u8::from(a == b))
            } else {
                c[(a, b)] / (d[a].sqrt() * d[b].sqrt())
            }
        });
        let lowest = smallest(corr);
        (lowest < -TOLERANCE).then(|| {
            (
                "matrix".to_string(),
                format!(
                    "is not positive semidefinite, as a covariance is: its smallest eigenvalue \
                     is {:.3e} (its correlation matrix's {lowest:.3e})",
                    smallest(c)
                ),
            )
        })
    }

    /// The block of the machine's parameters of `model` at `x` ([`machine_parameters`]),
    /// found by name; the covariance's other parameters are left out. A parameter the model
    /// has with another unit than the file's is an error.
    pub fn block(&self, model: &ErrorModel, x: &[f64]) -> Result<CovarianceBlock, CovarianceError> {
        self.block_of(model, machine_parameters(model, x))
    }

    /// [`block`](Self::block) with the model's measurement-frame parameters kept too: the
    /// joint block for predicting shots measured in the calibration's own tracker set-up,
    /// whose errors the frame's uncertainty and its correlation with the machine's parameters
    /// enter together (the machine parameters' marginal block alone carries the near-rigid
    /// motions the frame takes up, and over-predicts such shots by orders of magnitude).
    pub fn block_with_frame(
        &self,
        model: &ErrorModel,
        x: &[f64],
    ) -> Result<CovarianceBlock, CovarianceError> {
        let mut keep = machine_parameters(model, x);
        keep.extend(model.frame_indices());
        self.block_of(model, keep)
    }

    fn block_of(
        &self,
        model: &ErrorModel,
        machine: Vec<usize>,
    ) -> Result<CovarianceBlock, CovarianceError> {
        let mut keep = Vec::new();
        let mut left_out = Vec::new();
        for (a, name) in self.parameters.iter().enumerate() {
            match model.index_of(name) {
                Some(i) if machine.contains(&i) => {
                    if model.unit(i) != self.units[a] {
                        return Err(CovarianceError {
                            field: format!("covariance.units[{a}]"),
                            reason: format!(
                                "is {:?}, but `{name}` of error model `{}` is in {}",
                                self.units[a],
                                model.name(),
                                model.unit(i)
                            ),
                        });
                    }
                    keep.push((a, i));
                }
                _ => left_out.push(name.clone()),
            }
        }
        let k = keep.len();
        Ok(CovarianceBlock {
            indices: keep.iter().map(|&(_, i)| i).collect(),
            matrix: DMatrix::from_fn(k, k, |r, c| self.matrix[keep[r].0][keep[c].0]),
            left_out,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two(matrix: [[f64; 2]; 2]) -> ParameterCovariance {
        ParameterCovariance {
            error_model: ErrorModelKind::Link6,
            parameters: vec!["a".into(), "b".into()],
            units: vec!["m".into(), "rad".into()],
            matrix: matrix.iter().map(|r| r.to_vec()).collect(),
            sigma2: 1.0,
            degrees_of_freedom: 10,
            noise: None,
        }
    }

    /// Variances 1e-6 m^2 and 1e-14 rad^2: correlation 0.9 is a covariance, correlation 2
    /// is not, although the matrix's eigenvalue is -1e-14 beside 1e-6 (within rounding of
    /// the larger one: the test is on the correlations).
    #[test]
    fn semidefiniteness_is_tested_whatever_the_units() {
        let (a, b) = (1e-6_f64, 1e-14_f64);
        let s = (a * b).sqrt();
        assert_eq!(
            two([[a, 0.9 * s], [0.9 * s, b]]).check("covariance"),
            Ok(())
        );
        let e = two([[a, 2.0 * s], [2.0 * s, b]])
            .check("covariance")
            .unwrap_err();
        assert_eq!(e.field, "covariance.matrix");
        // Eigenvalues of the correlation matrix [[1, 2], [2, 1]]: 3 and -1.
        assert!(
            e.reason.contains("its correlation matrix's -1.000e0"),
            "{e}"
        );
        assert!(e.reason.contains("smallest eigenvalue is -"), "{e}");
        // A zero variance with a covariance beside it.
        let e = two([[a, 1e-12], [1e-12, 0.0]])
            .check("covariance")
            .unwrap_err();
        assert_eq!(e.field, "covariance.matrix[1][0]");
        assert!(e.reason.contains("the variance of `b` is 0"), "{e}");
    }
}
