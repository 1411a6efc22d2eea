#![doc = include_str!("../README.md")]

mod common;
mod complex;
mod complex_family;
mod complex_rf;
mod counter;
mod covariance;
mod error;
mod hybrid;
mod lm;
mod polish;
mod problem;
pub mod random;
mod restarts;
mod result;
mod rounds;
pub mod tall;

pub use common::{Population, Sampling};
pub use complex::{ComplexOptions, complex, complex_with_uniforms, retraction_epsilon};
pub use complex_rf::{
    ComplexRfOptions, NoiseScale, complex_rf, complex_rf_with_uniforms, forgetting_constant,
};
pub use covariance::{Covariance, covariance, covariance_with_factor, variance_factor};
pub use error::{EvalError, OptError};
pub use hybrid::{
    GlobalLocal, GlobalMethod, HybridOptions, HybridResult, global_then_local, hybrid,
};
pub use lm::{LmOptions, LmResult, levenberg_marquardt, numerical_jacobian};
pub use polish::{gauss_newton_polish, lm_restarted};
pub use problem::{Bounds, FnObjective, LeastSquares, Objective, SumOfSquares};
pub use random::{Stream, run_seed, splitmix64};
pub use restarts::{RestartsResult, RunStats, best_index, par_indexed, restarts, restarts_indexed};
pub use result::{SolverResult, StopReason, Trace};
pub use rounds::{
    GaussNewtonStep, LinearizedProblem, RoundsOptions, RoundsResult, gauss_newton_rounds,
};
pub use tall::r_factor;
