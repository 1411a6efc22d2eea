//! Bookkeeping shared by the population methods: evaluation counting, trace, best so far,
//! population sizes and start designs.

use serde::{Deserialize, Serialize};

use crate::counter::Counter;
use crate::error::OptError;
use crate::problem::{Bounds, Objective};
use crate::result::sanitize;

/// How many points the complex has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub enum Population {
    /// `round(1.5 (n + 1))`, as the thesis's appendix code computes it (MATLAB `round`, half
    /// away from zero): 3, 5, 6, 8, 9 points for n = 1..5.
    #[default]
    ThesisCode,
    /// `2^n + 1`, as the thesis's text states.
    ThesisText,
    /// `2 n` points, Box's (1965) recommendation and the usual Complex-RF choice (at least 2).
    TwiceDimension,
    /// Exactly this many points (at least 2, so that the centroid of the others exists).
    Fixed(usize),
}

impl Population {
    /// Number of points for an `n`-parameter problem.
    pub fn size(self, n: usize) -> Result<usize, OptError> {
        let k = match self {
            // (n + 1) * 1.5 is exact in f64 for any realistic n; f64::round rounds half away
            // from zero like MATLAB's round.
            Population::ThesisCode => ((n as f64 + 1.0) * 1.5).round() as usize,
            Population::ThesisText => u32::try_from(n)
                .ok()
                .and_then(|e| 2usize.checked_pow(e))
                .and_then(|p| p.checked_add(1))
                .ok_or_else(|| OptError::InvalidOption {
                    name: "population",
                    reason: format!("2^{n} + 1 points do not fit in usize"),
                })?,
            Population::TwiceDimension => (2 * n).max(2),
            Population::Fixed(k) => k,
        };
        if k < 2 {
            return Err(OptError::PopulationTooSmall {
                population: k,
                required: 2,
            });
        }
        Ok(k)
    }
}

/// How the initial complex is spread over the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub enum Sampling {
    /// Independent uniform coordinates, drawn point by point, coordinate by coordinate.
    Uniform,
    /// Latin hypercube (McKay, Beckman and Conover, Technometrics 21(2), 1979): each coordinate
    /// axis is cut into k equal strata and every stratum holds exactly one point.
    #[default]
    LatinHypercube,
}

/// Checks the problem against the bounds.
pub(crate) fn check_problem(dim: usize, bounds: &Bounds) -> Result<(), OptError> {
    if dim == 0 {
        return Err(OptError::ZeroDimension);
    }
    if bounds.dim() != dim {
        return Err(OptError::DimensionMismatch {
            what: "bounds",
            expected: dim,
            got: bounds.dim(),
        });
    }
    Ok(())
}

/// Rejects a NaN or infinite target (a target of -infinity would be legal but useless, and an
/// infinite target would stop at once, so both are refused as mistakes).
pub(crate) fn check_target(target: Option<f64>) -> Result<(), OptError> {
    match target {
        Some(t) if !t.is_finite() => Err(OptError::InvalidOption {
            name: "target",
            reason: format!("must be finite, got {t}"),
        }),
        _ => Ok(()),
    }
}

/// A positive finite parameter.
pub(crate) fn check_positive(name: &'static str, v: f64) -> Result<(), OptError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(OptError::InvalidOption {
            name,
            reason: format!("must be finite and > 0, got {v}"),
        })
    }
}

/// Flattens a caller's initial population (row = point) after checking it.
pub(crate) fn flatten_population(rows: &[Vec<f64>], bounds: &Bounds) -> Result<Vec<f64>, OptError> {
    if rows.len() < 2 {
        return Err(OptError::PopulationTooSmall {
            population: rows.len(),
            required: 2,
        });
    }
    let n = bounds.dim();
    let mut flat = Vec::with_capacity(rows.len() * n);
    for (i, row) in rows.iter().enumerate() {
        if row.len() != n {
            return Err(OptError::DimensionMismatch {
                what: "initial population row",
                expected: n,
                got: row.len(),
            });
        }
        bounds.check_point(row, i * n)?;
        flat.extend_from_slice(row);
    }
    Ok(flat)
}

/// The start complex of the Complex methods: the given initial population (checked against
/// the bounds), else `draw(size)` with the size of `population` for dimension `n`; an
/// evaluation budget smaller than the complex is an error.
pub(crate) fn start_population(
    initial: Option<&[Vec<f64>]>,
    population: Population,
    n: usize,
    bounds: &Bounds,
    max_evaluations: usize,
    draw: impl FnOnce(usize) -> Vec<f64>,
) -> Result<(Vec<f64>, usize), OptError> {
    let given = match initial {
        Some(rows) => flatten_population(rows, bounds)?,
        None => Vec::new(),
    };
    let size = if given.is_empty() {
        population.size(n)?
    } else {
        given.len() / n
    };
    if max_evaluations < size {
        return Err(OptError::BudgetTooSmall {
            max_evaluations,
            population: size,
        });
    }
    let pop = if given.is_empty() { draw(size) } else { given };
    Ok((pop, size))
}

/// Uniform start, `x_ij = lower_j + (upper_j - lower_j) u`, with the uniforms taken point by
/// point and, within a point, coordinate by coordinate (row-major). MATLAB's `rand(n_pop, n)`
/// fills column-major; the thesis does not depend on that order, so this crate fixes row-major.
pub(crate) fn sample_uniform(
    k: usize,
    bounds: &Bounds,
    uniform: &mut impl FnMut() -> f64,
) -> Vec<f64> {
    let n = bounds.dim();
    let mut pop = Vec::with_capacity(k * n);
    for _ in 0..k {
        for j in 0..n {
            pop.push(bounds.lower()[j] + bounds.width(j) * uniform());
        }
    }
    pop
}

/// Latin hypercube start: for each coordinate j (in order) a Fisher-Yates permutation of the
/// strata 0..k (swap index `floor(u (i + 1))` for i = k-1 down to 1), then point by point,
/// coordinate by coordinate, `x_ij = lower_j + width_j (perm_j[i] + u) / k`.
pub(crate) fn sample_latin_hypercube(
    k: usize,
    bounds: &Bounds,
    uniform: &mut impl FnMut() -> f64,
) -> Vec<f64> {
    let n = bounds.dim();
    let mut perms: Vec<Vec<usize>> = Vec::with_capacity(n);
    for _ in 0..n {
        let mut p: Vec<usize> = (0..k).collect();
        for i in (1..k).rev() {
            // u in [0, 1) gives an index in 0..=i; `min` guards a source that returns 1.0.
            let s = ((uniform() * (i + 1) as f64) as usize).min(i);
            p.swap(i, s);
        }
        perms.push(p);
    }
    let mut pop = Vec::with_capacity(k * n);
    for i in 0..k {
        for (j, p) in perms.iter().enumerate() {
            let t = (p[i] as f64 + uniform()) / k as f64;
            pop.push(bounds.lower()[j] + bounds.width(j) * t);
        }
    }
    pop
}

/// Counts evaluations and records the trace (through the one [`Counter`]) and remembers the
/// best point ever evaluated.
pub(crate) struct Tracker<'a, O: ?Sized> {
    obj: &'a O,
    pub counter: Counter,
    pub best_value: f64,
    pub best_x: Vec<f64>,
    target: Option<f64>,
}

impl<'a, O: Objective + ?Sized> Tracker<'a, O> {
    pub fn new(obj: &'a O, n: usize, capacity: usize, record: bool, target: Option<f64>) -> Self {
        Self {
            obj,
            counter: Counter::new(capacity, record),
            best_value: f64::INFINITY,
            best_x: vec![f64::NAN; n],
            target,
        }
    }

    /// f(x) with NaN mapped to +infinity; counted, traced, best updated on strict improvement
    /// (so the first of equal values is kept). The first evaluation always sets the best.
    pub fn eval(&mut self, x: &[f64]) -> f64 {
        let v = sanitize(self.obj.value(x));
        self.counter.count(1);
        self.counter.record(v);
        if v < self.best_value || self.counter.evaluations == 1 {
            self.best_value = v;
            self.best_x.copy_from_slice(x);
        }
        v
    }

    /// Evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.counter.evaluations
    }

    /// Whether the best value so far is at or below the target.
    pub fn target_reached(&self) -> bool {
        self.target.is_some_and(|t| self.best_value <= t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn population_sizes_follow_the_thesis_formulas() {
        // round(1.5 (n+1)): n=1 -> 3, n=2 -> 4.5 -> 5 (half away from zero), n=3 -> 6, n=4 -> 7.5 -> 8.
        let code: Vec<usize> = (1..=4)
            .map(|n| Population::ThesisCode.size(n).unwrap())
            .collect();
        assert_eq!(code, vec![3, 5, 6, 8]);
        // 2^n + 1: n=3 -> 9.
        assert_eq!(Population::ThesisText.size(3).unwrap(), 9);
        assert_eq!(Population::TwiceDimension.size(3).unwrap(), 6);
        assert_eq!(Population::TwiceDimension.size(1).unwrap(), 2);
        assert_eq!(
            Population::Fixed(1).size(3),
            Err(OptError::PopulationTooSmall {
                population: 1,
                required: 2
            })
        );
        assert!(matches!(
            Population::ThesisText.size(200),
            Err(OptError::InvalidOption { .. })
        ));
    }

    #[test]
    fn latin_hypercube_puts_one_point_in_each_stratum() {
        let b = Bounds::new(vec![0.0, -1.0], vec![5.0, 1.0]).unwrap();
        let mut state = 0.123_f64;
        // A deterministic stand-in for a uniform stream (irrational rotation mod 1).
        let mut u = move || {
            state = (state + 0.618_033_988_749_894_9) % 1.0;
            state
        };
        let k = 5;
        let pop = sample_latin_hypercube(k, &b, &mut u);
        for j in 0..2 {
            let mut strata: Vec<usize> = (0..k)
                .map(|i| ((pop[i * 2 + j] - b.lower()[j]) / b.width(j) * k as f64) as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, vec![0, 1, 2, 3, 4]);
        }
    }
}
