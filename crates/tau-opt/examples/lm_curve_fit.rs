//! Levenberg-Marquardt on a curve fit, y = a exp(-b t) + c, with the covariance of the
//! estimate.
//!
//! Run: `cargo run -p tau-opt --example lm_curve_fit`

use tau_opt::{EvalError, LeastSquares, LmOptions, levenberg_marquardt};

/// Data of y = 2 exp(-1.3 t) + 0.5 with a fixed, known perturbation.
struct Decay {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl LeastSquares for Decay {
    fn dim(&self) -> usize {
        3
    }
    fn residual_count(&self) -> usize {
        self.t.len()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        for (i, (&t, &y)) in self.t.iter().zip(&self.y).enumerate() {
            r[i] = x[0] * (-x[1] * t).exp() + x[2] - y;
        }
        Ok(())
    }
    fn jacobian(&self, x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
        for (i, &t) in self.t.iter().enumerate() {
            let e = (-x[1] * t).exp();
            jac[3 * i] = e;
            jac[3 * i + 1] = -x[0] * t * e;
            jac[3 * i + 2] = 1.0;
        }
        Some(Ok(()))
    }
}

fn main() -> Result<(), tau_opt::OptError> {
    let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.1).collect();
    let y = t
        .iter()
        .enumerate()
        .map(|(i, &t)| 2.0 * (-1.3 * t).exp() + 0.5 + 0.01 * ((i * 7919 % 13) as f64 - 6.0) / 6.0)
        .collect();
    let problem = Decay { t, y };
    let r = levenberg_marquardt(&problem, &[1.0, 1.0, 0.0], None, &LmOptions::default())?;
    let c = r
        .solution
        .covariance
        .clone()
        .expect("LM reports its covariance");
    let cov = c.matrix.clone().unwrap_or_default();
    for (k, name) in ["a", "b", "c"].iter().enumerate() {
        let std = cov.get(4 * k).map(|v| v.sqrt()).unwrap_or(f64::NAN);
        println!("{name} = {:.5} +- {:.5}", r.solution.x[k], std);
    }
    println!(
        "sigma^2 = {:.3e}, rank {}, {} evaluations, stop {:?}",
        c.sigma2, c.rank, r.solution.evaluations, r.solution.stop
    );
    Ok(())
}
