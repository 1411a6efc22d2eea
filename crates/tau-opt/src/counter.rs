//! The one evaluation counter of every solver: evaluations, analytic Jacobians and the trace.

use crate::result::Trace;

/// Counts the evaluations of one run and records its trace.
///
/// The Complex methods count and trace every objective evaluation (through `Tracker`);
/// Levenberg-Marquardt counts every residual-vector evaluation, finite-difference ones
/// included, and traces only its trial points.
pub(crate) struct Counter {
    /// Objective or residual-vector evaluations.
    pub evaluations: usize,
    /// Calls of the problem's analytic Jacobian.
    pub jacobian_evaluations: usize,
    /// The traced values (empty when recording is off).
    pub trace: Trace,
    record: bool,
}

impl Counter {
    /// A counter at zero; `record` switches the trace on, with room for `capacity` entries.
    pub fn new(capacity: usize, record: bool) -> Self {
        Self {
            evaluations: 0,
            jacobian_evaluations: 0,
            trace: if record {
                Trace::with_capacity(capacity)
            } else {
                Trace::default()
            },
            record,
        }
    }

    /// Counts `n` evaluations.
    #[inline]
    pub fn count(&mut self, n: usize) {
        self.evaluations += n;
    }

    /// Counts one call of the analytic Jacobian.
    #[inline]
    pub fn count_jacobian(&mut self) {
        self.jacobian_evaluations += 1;
    }

    /// Appends `value` to the trace when recording.
    #[inline]
    pub fn record(&mut self, value: f64) {
        if self.record {
            self.trace.push(value);
        }
    }
}
