//! The computations of `cargo xtask reproduce-tables`: path tables, Simulations 1-9 with the
//! thesis's Complex method (one reproduction run and seeded repetitions), the other solvers on
//! the same problems, and the figures behind the findings.

use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;
use tau_kin::thesis::{
    LINE_POINTS_PRINTED, PRINTED_CIRCLE_CONFIG, PRINTED_CIRCLE_TRACKER, PRINTED_LINE_CONFIG,
    PRINTED_LINE_ENC, PRINTED_LINE_TRACKER, PathRow, optimalpath_row, thesis_invkin,
};
use tau_kin::{AngleReading, Config, KinError, ThesisModel, Vec3};
use tau_opt::{
    ComplexOptions, ComplexRfOptions, GlobalMethod, LmOptions, LmResult, OptError, Population,
    RestartsResult, SolverResult, Stream, best_index, complex, complex_rf, global_then_local,
    levenberg_marquardt, par_indexed, restarts, run_seed,
};
use xtask::thesis::{
    NOMINAL_LENGTHS, PathKind, Printed, SIMULATIONS, Sentinel, Simulation, ThesisFitness,
    circle_table, line_table,
};

use crate::stats::{Cluster, clusters, median, percentile};

/// A run succeeds when its final `f = E_1 + E_2 + E_3` is below this (metres), or (for the
/// least-squares solvers) its lengths are within this of the truth.
pub const SUCCESS_M: f64 = 1e-6;
/// End points closer than this in every coordinate are one cluster, metres.
const CLUSTER_TOL_M: f64 = 1e-4;
/// Log-spaced evaluation indices at which best-so-far curves are kept for the figures.
const CURVE_SAMPLES: usize = 120;
/// Evaluations of the Complex-RF stage of the hybrid.
pub const HYBRID_GLOBAL_EVALUATIONS: usize = 300;
/// Master seeds: the seeded repetitions of Simulation k use `run_seed(MASTER + k, i)`.
pub const COMPLEX_MASTER: u64 = 0;
/// Restarts of the reproduction run: the best of this many Complex runs.
pub const RESTARTS: usize = 8;
/// Master seed of the restarts: Simulation k restarts with `run_seed(RESTARTS_MASTER + k, i)`,
/// i < [`RESTARTS`] (fixed before any of these runs was looked at).
pub const RESTARTS_MASTER: u64 = 0;
/// Master seed offset of Complex-RF.
pub const COMPLEX_RF_MASTER: u64 = 100;
/// Master seed offset of the LM starts.
pub const LM_MASTER: u64 = 200;
/// Master seed offset of the hybrid.
pub const HYBRID_MASTER: u64 = 300;
/// Master seed of the box samples (feasible share).
const BOX_MASTER: u64 = 400;
/// Box samples per simulation and reading.
const BOX_SAMPLES: usize = 20_000;

/// The two readings, the printed one first.
pub const READINGS: [AngleReading; 2] = [AngleReading::ThesisDegrees, AngleReading::Radians];

/// Everything `tables.json` holds.
#[derive(Debug, Serialize)]
pub struct Report {
    /// Schema name and version.
    pub schema: &'static str,
    /// How to regenerate.
    pub command: &'static str,
    /// Seeded runs per simulation and solver.
    pub seeds: usize,
    /// Rayon threads used (the results do not depend on it).
    pub threads: usize,
    /// The success threshold, metres.
    pub success_threshold_m: f64,
    /// The true lengths `[L1, L2_1, L3_1]`, metres.
    pub nominal: [f64; 3],
    /// Eq. 5.1-5.5.
    pub paths: Paths,
    /// Simulations 1-9.
    pub simulations: Vec<SimReport>,
    /// Numbers behind the findings section.
    pub findings: Findings,
    /// Timing of this run.
    pub timing: Timing,
}

/// The path tables in both readings beside the print.
#[derive(Debug, Serialize)]
pub struct Paths {
    /// The 10-point line of the appendix (Eq. 5.1-5.3 are its first 8 rows).
    pub line: PathTables,
    /// The circle of Eq. 5.4-5.5.
    pub circle: PathTables,
}

/// One path's table, computed in both readings.
#[derive(Debug, Serialize)]
pub struct PathTables {
    /// Computed in the thesis-degrees reading.
    pub thesis_degrees: Vec<PathRow>,
    /// Computed in the radian reading.
    pub radians: Vec<PathRow>,
    /// The printed TCP rows.
    pub printed_tracker: Vec<[f64; 3]>,
    /// The printed cart positions (line only).
    pub printed_enc: Option<Vec<[f64; 3]>>,
    /// The printed configurations.
    pub printed_config: Vec<[u8; 3]>,
    /// Per reading: rows whose q, rounded to 4 decimals, equal the print (line only).
    pub rows_matching_q: BTreeMap<String, usize>,
    /// Per reading: largest |q - printed q| over the real cells (line only), metres.
    pub max_abs_q_diff_m: BTreeMap<String, f64>,
    /// Per reading: rows whose configuration equals the print.
    pub rows_matching_config: BTreeMap<String, usize>,
    /// Per reading: the configuration the appendix `optimalpath` rule would pick per row
    /// (the table's own configurations are the printed ones for the circle).
    pub rule_config: BTreeMap<String, Vec<[u8; 3]>>,
}

/// One simulation: the thesis's settings, our reproduction run in the printed reading and
/// its seeded statistics, the radian reading, variants and the other solvers.
#[derive(Debug, Serialize)]
pub struct SimReport {
    /// 1 to 9.
    pub id: u8,
    /// "6.1", "6.2" or "6.3".
    pub table: &'static str,
    /// "line" or "circle".
    pub path: PathKind,
    /// Lower bounds, metres.
    pub lower: [f64; 3],
    /// Upper bounds, metres.
    pub upper: [f64; 3],
    /// The listing's `gen_max`.
    pub generations: usize,
    /// Objective evaluations of one run (`gen_max - 1`).
    pub evaluations: usize,
    /// The reading of the fields below (thesis-degrees, the printed one).
    pub reading: AngleReading,
    /// Seed of the reproduction run (= id, fixed before any run).
    pub seed: u64,
    /// Best `[L1, L2_1, L3_1]` of the reproduction run, metres.
    pub best: [f64; 3],
    /// Its `f = E_1 + E_2 + E_3`, metres.
    pub final_rmse: f64,
    /// Wall time of the reproduction run, seconds.
    pub seconds: f64,
    /// First evaluation (1-based) at which the best value fell below 1e-6.
    pub evaluations_to_1e6: Option<usize>,
    /// Whether the run prints as the thesis does (best to 4 decimals, RMSE to 6).
    pub matches_print: bool,
    /// Best `[L1, L2_1, L3_1]` of the best of [`RESTARTS`] restarts, metres.
    pub restarts_best: [f64; 3],
    /// Its `f = E_1 + E_2 + E_3`, metres.
    pub restarts_final_rmse: f64,
    /// The restarts' seeds, `run_seed(RESTARTS_MASTER + id, i)` for i < [`RESTARTS`].
    pub restarts_seeds: Vec<u64>,
    /// Index of the restart that is best (`tau_opt::best_index`).
    pub restarts_best_index: usize,
    /// Whether the best of the restarts prints as the thesis does.
    pub restarts_matches_print: bool,
    /// Probability that all [`RESTARTS`] restarts fail, estimated from the seeded share of
    /// successes `p` as `(1 - p)^RESTARTS`.
    pub restarts_miss_probability: f64,
    /// The thesis's printed values.
    pub printed: Printed,
    /// Seeded repetitions in this reading.
    pub seeds: SeedStats,
    /// The same in the radian reading.
    pub radians: ReadingRun,
    /// The text's population `2^n + 1 = 9` (thesis-degrees, same seeds).
    pub population_text: SeedStats,
    /// The honest exclusion of the unreachable measured pose instead of the sentinel
    /// (thesis-degrees, same seeds; circle only: on the line the two are the same fitness).
    pub honest: Option<SeedStats>,
    /// Complex-RF, LM and the hybrid, both readings.
    pub solvers: Vec<SolverReport>,
}

/// The reproduction run and statistics of one reading.
#[derive(Debug, Serialize)]
pub struct ReadingRun {
    /// The reading.
    pub reading: AngleReading,
    /// Seed of the run.
    pub seed: u64,
    /// Best lengths, metres.
    pub best: [f64; 3],
    /// Final `f`, metres.
    pub final_rmse: f64,
    /// Wall time, seconds.
    pub seconds: f64,
    /// First evaluation at which the best value fell below 1e-6.
    pub evaluations_to_1e6: Option<usize>,
    /// Whether it prints as the thesis does.
    pub matches_print: bool,
    /// Best lengths of the best of [`RESTARTS`] restarts, metres.
    pub restarts_best: [f64; 3],
    /// Its final `f`, metres.
    pub restarts_final_rmse: f64,
    /// The restarts' seeds.
    pub restarts_seeds: Vec<u64>,
    /// Index of the restart that is best.
    pub restarts_best_index: usize,
    /// Whether the best of the restarts prints as the thesis does.
    pub restarts_matches_print: bool,
    /// `(1 - share_success)^RESTARTS` of the seeded repetitions.
    pub restarts_miss_probability: f64,
    /// Seeded repetitions.
    pub seeds: SeedStats,
}

/// Statistics over seeded runs (or random starts).
#[derive(Debug, Clone, Serialize)]
pub struct SeedStats {
    /// Number of runs.
    pub runs: usize,
    /// Run i used `run_seed(master_seed, i)`.
    pub master_seed: u64,
    /// Median final `f`, metres.
    pub median_final_rmse: f64,
    /// 90th percentile (nearest rank) of the final `f`, metres.
    pub p90_final_rmse: f64,
    /// Share of runs with final `f < 1e-6`.
    pub share_below_1e6: f64,
    /// Share of runs that succeed (`f < 1e-6` or lengths within 1e-6 of the truth).
    pub share_success: f64,
    /// Share of runs whose best rounds to [1.2500 1.0900 1.2500].
    pub share_best_4dp: f64,
    /// Runs whose best value fell below 1e-6 at some evaluation.
    pub reached_1e6: usize,
    /// Median over those runs of the first evaluation below 1e-6.
    pub median_evaluations_to_1e6: Option<f64>,
    /// Median evaluations per run, over the runs that could start.
    pub median_evaluations: f64,
    /// Wall time of all runs (on all threads), seconds.
    pub seconds: f64,
    /// Where the runs that did not succeed ended, grouped to 1e-4 m.
    pub failures_end_at: Vec<Cluster>,
}

/// Another solver on the same problem.
#[derive(Debug, Serialize)]
pub struct SolverReport {
    /// "complex-rf", "lm" or "hybrid".
    pub solver: &'static str,
    /// The reading.
    pub reading: AngleReading,
    /// What the solver minimises and how it starts.
    pub setup: String,
    /// Best lengths of the best run, metres.
    pub best: [f64; 3],
    /// Its final `f`, metres.
    pub final_rmse: f64,
    /// Wall time of all runs, seconds.
    pub seconds: f64,
    /// Statistics over the runs.
    pub seeds: SeedStats,
    /// Median Jacobian evaluations per run that could start (LM and hybrid).
    pub median_jacobian_evaluations: Option<f64>,
    /// Starts at which the residuals cannot be computed (LM).
    pub infeasible_starts: usize,
    /// Stop reasons and their counts.
    pub stops: BTreeMap<String, usize>,
}

/// The numbers behind the findings.
#[derive(Debug, Serialize)]
pub struct Findings {
    /// Circle point 4: the length arm 2 needs with the nominal L3_1, per reading, metres.
    pub circle_arm2_needs_m: BTreeMap<String, f64>,
    /// The cells `(pose, arm)` (0-based) whose measured value is the sentinel.
    pub circle_hidden_cells: Vec<(usize, usize)>,
    /// Per simulation and reading: share of the box where some pose is unreachable by the
    /// trial lengths (honest mode infeasible).
    pub share_box_unreachable: BTreeMap<String, f64>,
    /// Per simulation and reading: share of the box where the thesis fitness is >= 1e9 (a
    /// sentinel stands against a real value).
    pub share_box_sentinel: BTreeMap<String, f64>,
    /// Per reading: share of the box of Simulations 7-9 where the trial L2_1 reaches the
    /// circle's 4th point (where the sentinel stands against a real zhat).
    pub share_box_arm2_reaches_point4: BTreeMap<String, f64>,
    /// Per reading and bounds: local minima `(L3_1, E_3)` of E_3, which depends on L3_1 alone.
    pub e3_local_minima: BTreeMap<String, Vec<(f64, f64)>>,
    /// Per reading: share of the 100 seeds of Simulation 1 whose final f is at most the
    /// printed 0.000676.
    pub sim1_share_at_or_below_print: BTreeMap<String, f64>,
    /// Sum of the printed times, seconds.
    pub printed_seconds_total: f64,
}

/// Timing of this run.
#[derive(Debug, Serialize)]
pub struct Timing {
    /// Wall time of the whole command, seconds.
    pub total_seconds: f64,
    /// Per path and reading: one-thread time of one fitness evaluation, nanoseconds.
    pub ns_per_fitness: BTreeMap<String, f64>,
    /// Per reading: wall time of the seeded Complex runs per evaluation (all threads, search
    /// bookkeeping included), nanoseconds.
    pub ns_per_complex_evaluation: BTreeMap<String, f64>,
}

/// What the figures need and the JSON does not hold.
pub struct FigureData {
    /// Simulation id.
    pub id: u8,
    /// Values evaluated by the reproduction run (thesis-degrees).
    pub evaluated: Vec<f64>,
    /// Best so far of the reproduction run.
    pub best: Vec<f64>,
    /// Evaluation indices (1-based) of the curves.
    pub curve_at: Vec<usize>,
    /// Median, 10th and 90th percentile of the best so far over the seeds, per reading.
    pub bands: Vec<(AngleReading, Vec<[f64; 3]>)>,
}

/// One seeded run reduced to what the statistics need.
struct RunSummary {
    x: [f64; 3],
    value: f64,
    evaluations: usize,
    jacobian_evaluations: usize,
    evals_to_success: Option<usize>,
    curve: Vec<f64>,
    stop: String,
    infeasible_start: bool,
}

fn x3(x: &[f64]) -> [f64; 3] {
    [x[0], x[1], x[2]]
}

fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// Whether the lengths print as [1.2500 1.0900 1.2500].
fn best_4dp(x: &[f64; 3]) -> bool {
    (0..3).all(|j| round4(x[j]) == NOMINAL_LENGTHS[j])
}

fn near_truth(x: &[f64; 3]) -> bool {
    (0..3).all(|j| (x[j] - NOMINAL_LENGTHS[j]).abs() <= SUCCESS_M)
}

/// Whether a run prints as the thesis printed: best to 4 decimals and RMSE to 6 decimals.
fn prints_as(sim: &Simulation, x: &[f64; 3], value: f64) -> bool {
    let rmse6 = (value * 1e6).round() / 1e6;
    (0..3).all(|j| round4(x[j]) == sim.printed.best[j]) && rmse6 == sim.printed.final_rmse
}

/// Log-spaced 1-based evaluation indices 1..=n.
fn curve_indices(n: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..CURVE_SAMPLES)
        .map(|k| {
            let t = k as f64 / (CURVE_SAMPLES - 1) as f64;
            ((n as f64).powf(t).round() as usize).clamp(1, n)
        })
        .collect();
    out.dedup();
    out
}

fn summarise(r: &SolverResult, at: &[usize]) -> RunSummary {
    let best = &r.trace.best;
    RunSummary {
        x: x3(&r.x),
        value: r.value,
        evaluations: r.evaluations,
        jacobian_evaluations: 0,
        evals_to_success: best.iter().position(|&v| v < SUCCESS_M).map(|k| k + 1),
        curve: at
            .iter()
            .map(|&k| best.get(k - 1).or(best.last()).copied().unwrap_or(f64::NAN))
            .collect(),
        stop: format!("{:?}", r.stop),
        infeasible_start: false,
    }
}

fn stats(runs: &[RunSummary], master_seed: u64, seconds: f64) -> SeedStats {
    let n = runs.len();
    let values: Vec<f64> = runs.iter().map(|r| r.value).collect();
    let share = |pred: &dyn Fn(&RunSummary) -> bool| {
        runs.iter().filter(|r| pred(r)).count() as f64 / n as f64
    };
    let success = |r: &RunSummary| r.value < SUCCESS_M || near_truth(&r.x);
    let hits: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.evals_to_success.map(|k| k as f64))
        .collect();
    // Over the runs that could start (an unevaluable LM start makes no evaluation).
    let evals: Vec<f64> = runs
        .iter()
        .filter(|r| !r.infeasible_start)
        .map(|r| r.evaluations as f64)
        .collect();
    let ends: Vec<([f64; 3], f64)> = runs
        .iter()
        .filter(|r| !success(r) && !r.infeasible_start)
        .map(|r| (r.x, r.value))
        .collect();
    let mut failures_end_at = clusters(&ends, CLUSTER_TOL_M);
    failures_end_at.truncate(5);
    SeedStats {
        runs: n,
        master_seed,
        median_final_rmse: median(&values).unwrap_or(f64::NAN),
        p90_final_rmse: percentile(&values, 90.0).unwrap_or(f64::NAN),
        share_below_1e6: share(&|r| r.value < SUCCESS_M),
        share_success: share(&success),
        share_best_4dp: share(&|r| best_4dp(&r.x)),
        reached_1e6: hits.len(),
        median_evaluations_to_1e6: median(&hits),
        median_evaluations: median(&evals).unwrap_or(f64::NAN),
        seconds,
        failures_end_at,
    }
}

/// Runs `f(i)` for i in 0..n on the rayon pool (`tau_opt::par_indexed`, results in index
/// order), with the wall time in seconds.
fn par_runs<F: Fn(usize) -> RunSummary + Sync + Send>(n: usize, f: F) -> (Vec<RunSummary>, f64) {
    let t = Instant::now();
    let runs = par_indexed(n, f);
    (runs, t.elapsed().as_secs_f64())
}

fn complex_seeds(
    sim: &Simulation,
    fitness: &ThesisFitness,
    population: Population,
    master: u64,
    seeds: usize,
    at: &[usize],
) -> (Vec<RunSummary>, SeedStats) {
    let bounds = sim.bounds();
    let (runs, secs) = par_runs(seeds, |i| {
        let opts = ComplexOptions {
            population,
            ..sim.complex_options(run_seed(master, i))
        };
        summarise(
            &complex(fitness, &bounds, &opts).expect("valid options"),
            at,
        )
    });
    let st = stats(&runs, master, secs);
    (runs, st)
}

/// The reproduction run of a simulation: the best of [`RESTARTS`] independent runs of the
/// thesis's Complex method (the table's budget each) on `fitness`, run in parallel by
/// `tau_opt::restarts` with the seeds `run_seed(RESTARTS_MASTER + id, i)`, i < [`RESTARTS`].
pub fn best_of_restarts(sim: &Simulation, fitness: &ThesisFitness) -> RestartsResult {
    let bounds = sim.bounds();
    restarts(
        RESTARTS,
        RESTARTS_MASTER + sim.id as u64,
        Some(SUCCESS_M),
        |seed| complex(fitness, &bounds, &sim.complex_options(seed)),
    )
    .expect("valid options")
}

/// The probability that `runs` independent runs all fail when one succeeds with `share`.
fn miss_probability(share: f64, runs: usize) -> f64 {
    (1.0 - share).powi(runs as i32)
}

/// A uniform point of the simulation's box for the LM starts and box samples: coordinate j
/// from uniform j of `Stream::counter(seed)` (`(splitmix64(seed + j) >> 11) 2^-53`).
fn in_box(sim: &Simulation, seed: u64) -> [f64; 3] {
    let mut u = Stream::counter(seed);
    std::array::from_fn(|j| u.uniform_in(sim.lower[j], sim.upper[j]))
}

fn lm_options() -> LmOptions {
    LmOptions {
        record_trace: false,
        ..LmOptions::default()
    }
}

/// An LM run from `x0` on the honest least-squares problem, after `extra_evaluations` of an
/// earlier stage; an infeasible start is a failed run.
fn lm_summary(
    ls: &xtask::thesis::ThesisLeastSquares,
    x0: [f64; 3],
    lm: Result<LmResult, OptError>,
    extra_evaluations: usize,
) -> RunSummary {
    match lm {
        Ok(r) => {
            let x = x3(&r.solution.x);
            let value = ls.fitness().value(&x);
            RunSummary {
                x,
                value,
                evaluations: r.solution.evaluations + extra_evaluations,
                jacobian_evaluations: r.jacobian_evaluations,
                evals_to_success: None,
                curve: Vec::new(),
                stop: format!("{:?}", r.solution.stop),
                infeasible_start: false,
            }
        }
        Err(e) => RunSummary {
            x: x0,
            value: f64::INFINITY,
            evaluations: extra_evaluations,
            jacobian_evaluations: 0,
            evals_to_success: None,
            curve: Vec::new(),
            stop: match e {
                OptError::StartNotEvaluable { .. } => "StartNotEvaluable".to_string(),
                other => format!("{other}"),
            },
            infeasible_start: true,
        },
    }
}

fn solver_report(
    solver: &'static str,
    reading: AngleReading,
    setup: String,
    runs: &[RunSummary],
    master: u64,
    secs: f64,
    with_jacobians: bool,
) -> SolverReport {
    let values: Vec<f64> = runs.iter().map(|r| r.value).collect();
    let best = &runs[best_index(&values).expect("at least one run")];
    let mut stops = BTreeMap::new();
    for r in runs {
        *stops.entry(r.stop.clone()).or_insert(0) += 1;
    }
    let jac: Vec<f64> = runs
        .iter()
        .filter(|r| !r.infeasible_start)
        .map(|r| r.jacobian_evaluations as f64)
        .collect();
    SolverReport {
        solver,
        reading,
        setup,
        best: best.x,
        final_rmse: best.value,
        seconds: secs,
        seeds: stats(runs, master, secs),
        median_jacobian_evaluations: if with_jacobians { median(&jac) } else { None },
        infeasible_starts: runs.iter().filter(|r| r.infeasible_start).count(),
        stops,
    }
}

fn other_solvers(sim: &Simulation, reading: AngleReading, seeds: usize) -> Vec<SolverReport> {
    let fitness = sim.fitness(reading, Sentinel::Thesis9e9);
    let ls = sim.least_squares(reading);
    let bounds = sim.bounds();
    let id = sim.id as u64;
    let at = curve_indices(sim.generations - 1);

    let master = COMPLEX_RF_MASTER + id;
    let (runs, secs) = par_runs(seeds, |i| {
        let opts = ComplexRfOptions {
            max_evaluations: sim.generations - 1,
            seed: run_seed(master, i),
            ..ComplexRfOptions::default()
        };
        summarise(
            &complex_rf(&fitness, &bounds, &opts).expect("valid options"),
            &at,
        )
    });
    let crf = solver_report(
        "complex-rf",
        reading,
        format!(
            "tau-opt defaults (2n = 6 points, Latin hypercube start, alpha 1.3, beta 0.3, \
             gamma 0.3, spread tolerance 1e-6) on the thesis fitness f with the sentinel, \
             budget {} evaluations",
            sim.generations - 1
        ),
        &runs,
        master,
        secs,
        false,
    );

    let master = LM_MASTER + id;
    let (runs, secs) = par_runs(seeds, |i| {
        let x0 = in_box(sim, run_seed(master, i));
        let lm = levenberg_marquardt(&ls, &x0, Some(&bounds), &lm_options());
        lm_summary(&ls, x0, lm, 0)
    });
    let lm = solver_report(
        "lm",
        reading,
        format!(
            "tau-opt bounded LM (defaults) on the residuals z - zhat ({} residuals: poses the \
             nominal machine cannot reach excluded), analytic Jacobian, start uniform in the \
             bounds",
            ls.fitness().len() * 3
        ),
        &runs,
        master,
        secs,
        true,
    );

    let master = HYBRID_MASTER + id;
    let global = GlobalMethod::ComplexRf(ComplexRfOptions {
        max_evaluations: HYBRID_GLOBAL_EVALUATIONS,
        record_trace: false,
        ..ComplexRfOptions::default()
    });
    let (runs, secs) = par_runs(seeds, |i| {
        let h = global_then_local(
            &fitness,
            &ls,
            &bounds,
            &global,
            run_seed(master, i),
            &lm_options(),
        )
        .expect("valid options");
        lm_summary(&ls, x3(&h.global.x), h.local, h.global.evaluations)
    });
    let hybrid = solver_report(
        "hybrid",
        reading,
        format!(
            "one Complex-RF run of {HYBRID_GLOBAL_EVALUATIONS} evaluations on f (with the \
             sentinel), then LM as above from its best point; evaluations of both stages counted"
        ),
        &runs,
        master,
        secs,
        true,
    );
    vec![crf, lm, hybrid]
}

fn band(runs: &[RunSummary], at: &[usize]) -> Vec<[f64; 3]> {
    (0..at.len())
        .map(|k| {
            let v: Vec<f64> = runs.iter().map(|r| r.curve[k]).collect();
            [
                median(&v).unwrap_or(f64::NAN),
                percentile(&v, 10.0).unwrap_or(f64::NAN),
                percentile(&v, 90.0).unwrap_or(f64::NAN),
            ]
        })
        .collect()
}

fn reading_key(a: AngleReading) -> String {
    a.as_str().to_string()
}

/// Runs one simulation in full.
fn simulation(sim: &Simulation, seeds: usize) -> (SimReport, FigureData, Vec<f64>) {
    let id = sim.id as u64;
    let bounds = sim.bounds();
    let at = curve_indices(sim.generations - 1);
    let mut bands = Vec::new();
    let mut per_reading = Vec::new();
    let mut repro_trace = (Vec::new(), Vec::new());
    let mut ns_per_eval = Vec::new();
    let mut sim1_values = Vec::new();
    for reading in READINGS {
        let fitness = sim.fitness(reading, Sentinel::Thesis9e9);
        let t = Instant::now();
        let r = complex(&fitness, &bounds, &sim.complex_options(id)).expect("valid options");
        let seconds = t.elapsed().as_secs_f64();
        let x = x3(&r.x);
        let best8 = best_of_restarts(sim, &fitness);
        let x8 = x3(&best8.best.x);
        let (runs, st) = complex_seeds(
            sim,
            &fitness,
            Population::ThesisCode,
            COMPLEX_MASTER + id,
            seeds,
            &at,
        );
        ns_per_eval
            .push(st.seconds * 1e9 / runs.iter().map(|r| r.evaluations).sum::<usize>() as f64);
        if sim.id == 1 {
            sim1_values.push(
                runs.iter()
                    .filter(|r| r.value <= sim.printed.final_rmse)
                    .count() as f64
                    / runs.len() as f64,
            );
        }
        bands.push((reading, band(&runs, &at)));
        eprintln!(
            "[xtask]   simulation {} {reading}: run with seed {id}: f = {:.3e} in {:.3} s; \
             best of {RESTARTS}: f = {:.3e} (restart {}); {seeds} seeds: {:.0} % below 1e-6 \
             ({:.2} s)",
            sim.id,
            r.value,
            seconds,
            best8.best.value,
            best8.best_index,
            100.0 * st.share_below_1e6,
            st.seconds
        );
        if reading == AngleReading::ThesisDegrees {
            repro_trace = (r.trace.evaluated.clone(), r.trace.best.clone());
        }
        per_reading.push(ReadingRun {
            reading,
            seed: id,
            best: x,
            final_rmse: r.value,
            seconds,
            evaluations_to_1e6: r
                .trace
                .best
                .iter()
                .position(|&v| v < SUCCESS_M)
                .map(|k| k + 1),
            matches_print: prints_as(sim, &x, r.value),
            restarts_best: x8,
            restarts_final_rmse: best8.best.value,
            restarts_seeds: best8.runs.iter().map(|r| r.seed).collect(),
            restarts_best_index: best8.best_index,
            restarts_matches_print: prints_as(sim, &x8, best8.best.value),
            restarts_miss_probability: miss_probability(st.share_success, RESTARTS),
            seeds: st,
        });
    }
    let degrees = AngleReading::ThesisDegrees;
    let fitness = sim.fitness(degrees, Sentinel::Thesis9e9);
    let (_, population_text) = complex_seeds(
        sim,
        &fitness,
        Population::ThesisText,
        COMPLEX_MASTER + id,
        seeds,
        &at,
    );
    let honest = (sim.path == PathKind::Circle).then(|| {
        let honest_f = sim.fitness(degrees, Sentinel::Exclude);
        complex_seeds(
            sim,
            &honest_f,
            Population::ThesisCode,
            COMPLEX_MASTER + id,
            seeds,
            &at,
        )
        .1
    });
    let mut solvers = Vec::new();
    for reading in READINGS {
        solvers.extend(other_solvers(sim, reading, seeds));
    }
    let radians = per_reading.pop().expect("two readings");
    let main = per_reading.pop().expect("two readings");
    let report = SimReport {
        id: sim.id,
        table: sim.table,
        path: sim.path,
        lower: sim.lower,
        upper: sim.upper,
        generations: sim.generations,
        evaluations: sim.generations - 1,
        reading: main.reading,
        seed: main.seed,
        best: main.best,
        final_rmse: main.final_rmse,
        seconds: main.seconds,
        evaluations_to_1e6: main.evaluations_to_1e6,
        matches_print: main.matches_print,
        restarts_best: main.restarts_best,
        restarts_final_rmse: main.restarts_final_rmse,
        restarts_seeds: main.restarts_seeds,
        restarts_best_index: main.restarts_best_index,
        restarts_matches_print: main.restarts_matches_print,
        restarts_miss_probability: main.restarts_miss_probability,
        printed: sim.printed,
        seeds: main.seeds,
        radians,
        population_text,
        honest,
        solvers,
    };
    let fig = FigureData {
        id: sim.id,
        evaluated: repro_trace.0,
        best: repro_trace.1,
        curve_at: at,
        bands,
    };
    let mut extra = ns_per_eval;
    extra.extend(sim1_values);
    (report, fig, extra)
}

fn path_tables(
    rows_deg: Vec<PathRow>,
    rows_rad: Vec<PathRow>,
    tracker: &[[f64; 3]],
    enc: Option<&[[f64; 3]]>,
    config: &[[u8; 3]],
) -> PathTables {
    let mut rows_matching_q = BTreeMap::new();
    let mut max_abs_q_diff_m = BTreeMap::new();
    let mut rows_matching_config = BTreeMap::new();
    let mut rule_config = BTreeMap::new();
    for (reading, rows) in [
        (AngleReading::ThesisDegrees, &rows_deg),
        (AngleReading::Radians, &rows_rad),
    ] {
        if let Some(enc) = enc {
            let mut matching = 0;
            let mut worst = 0.0f64;
            for (row, printed) in rows.iter().zip(enc) {
                if (0..3).all(|k| round4(row.q[k]) == printed[k]) {
                    matching += 1;
                }
                for k in 0..3 {
                    if !row.not_real[k] {
                        worst = worst.max((row.q[k] - printed[k]).abs());
                    }
                }
            }
            rows_matching_q.insert(reading_key(reading), matching);
            max_abs_q_diff_m.insert(reading_key(reading), worst);
        }
        let cfg = rows
            .iter()
            .zip(config)
            .filter(|(r, c)| r.config == **c)
            .count();
        rows_matching_config.insert(reading_key(reading), cfg);
        let model = ThesisModel::thesis(reading);
        rule_config.insert(
            reading_key(reading),
            rows.iter()
                .map(|r| optimalpath_row(&model, &Vec3::from(r.tcp)).config)
                .collect(),
        );
    }
    PathTables {
        thesis_degrees: rows_deg,
        radians: rows_rad,
        printed_tracker: tracker.to_vec(),
        printed_enc: enc.map(|e| e.to_vec()),
        printed_config: config.to_vec(),
        rows_matching_q,
        max_abs_q_diff_m,
        rows_matching_config,
        rule_config,
    }
}

fn paths() -> Paths {
    Paths {
        line: path_tables(
            line_table(AngleReading::ThesisDegrees, LINE_POINTS_PRINTED),
            line_table(AngleReading::Radians, LINE_POINTS_PRINTED),
            &PRINTED_LINE_TRACKER,
            Some(&PRINTED_LINE_ENC),
            &PRINTED_LINE_CONFIG,
        ),
        circle: path_tables(
            circle_table(AngleReading::ThesisDegrees),
            circle_table(AngleReading::Radians),
            &PRINTED_CIRCLE_TRACKER,
            None,
            &PRINTED_CIRCLE_CONFIG,
        ),
    }
}

/// Local minima of E_3 over L3_1 on a grid of step 1e-5 m (E_3 does not depend on L1, L2_1).
fn e3_minima(reading: AngleReading, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let f = ThesisFitness::simulated(
        &ThesisModel::thesis(reading),
        &PathKind::Line.poses(),
        Sentinel::Thesis9e9,
    )
    .expect("reachable");
    let n = ((hi - lo) / 1e-5).round() as usize;
    let v: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let l3 = lo + (hi - lo) * k as f64 / n as f64;
            (l3, f.rmse(&[NOMINAL_LENGTHS[0], NOMINAL_LENGTHS[1], l3])[2])
        })
        .collect();
    let real = |e: f64| e < 1e3;
    let mut out = Vec::new();
    for k in 0..v.len() {
        let e = v[k].1;
        if !real(e) {
            continue;
        }
        let left = k == 0 || !real(v[k - 1].1) || v[k - 1].1 > e;
        let right = k + 1 == v.len() || !real(v[k + 1].1) || v[k + 1].1 >= e;
        if left && right {
            out.push((v[k].0, e));
        }
    }
    out
}

fn findings(sims: &[SimReport], sim1_share: BTreeMap<String, f64>) -> Findings {
    let mut needs = BTreeMap::new();
    for reading in READINGS {
        let m = ThesisModel::thesis(reading);
        if let Err(KinError::Unreachable { needed_m, .. }) =
            m.ik(&Vec3::new(1.2, 0.0, 0.3), Config::THESIS_DEFAULT)
        {
            needs.insert(reading_key(reading), needed_m);
        }
    }
    let hidden = SIMULATIONS[6]
        .fitness(AngleReading::ThesisDegrees, Sentinel::Thesis9e9)
        .hidden_cells()
        .to_vec();
    let mut unreachable = BTreeMap::new();
    let mut sentinel = BTreeMap::new();
    for sim in &SIMULATIONS {
        for reading in READINGS {
            let honest = sim.fitness(reading, Sentinel::Exclude);
            let thesis = sim.fitness(reading, Sentinel::Thesis9e9);
            let (a, b): (usize, usize) = (0..BOX_SAMPLES)
                .into_par_iter()
                .map(|i| {
                    let x = in_box(sim, run_seed(BOX_MASTER + sim.id as u64, i));
                    (
                        usize::from(honest.predict(&x).iter().any(|(_, fail)| *fail != 0)),
                        usize::from(thesis.value(&x) >= 1e9),
                    )
                })
                .reduce(|| (0, 0), |p, q| (p.0 + q.0, p.1 + q.1));
            let key = format!("{}/{reading}", sim.id);
            unreachable.insert(key.clone(), a as f64 / BOX_SAMPLES as f64);
            sentinel.insert(key, b as f64 / BOX_SAMPLES as f64);
        }
    }
    let mut reach4 = BTreeMap::new();
    let sim7 = &SIMULATIONS[6];
    for reading in READINGS {
        let model = ThesisModel::thesis(reading);
        let p4 = Vec3::new(1.2, 0.0, 0.3);
        let hits: usize = (0..BOX_SAMPLES)
            .into_par_iter()
            .map(|i| {
                let x = in_box(sim7, run_seed(BOX_MASTER + 7, i));
                let (_, not_real) =
                    thesis_invkin(&model.with_lengths(x), &p4, Config::THESIS_DEFAULT);
                usize::from(!not_real[1])
            })
            .sum();
        reach4.insert(reading_key(reading), hits as f64 / BOX_SAMPLES as f64);
    }
    let mut e3 = BTreeMap::new();
    for reading in READINGS {
        for (lo, hi) in [(1.22, 1.28), (1.20, 1.30), (1.18, 1.32)] {
            e3.insert(
                format!("{reading}/{lo:.2}-{hi:.2}"),
                e3_minima(reading, lo, hi),
            );
        }
    }
    let _ = sims;
    Findings {
        circle_arm2_needs_m: needs,
        circle_hidden_cells: hidden,
        share_box_unreachable: unreachable,
        share_box_sentinel: sentinel,
        share_box_arm2_reaches_point4: reach4,
        e3_local_minima: e3,
        sim1_share_at_or_below_print: sim1_share,
        printed_seconds_total: SIMULATIONS.iter().map(|s| s.printed.seconds).sum(),
    }
}

/// One-thread time per fitness evaluation, nanoseconds (median of 5 batches).
fn time_fitness(kind: PathKind, reading: AngleReading) -> f64 {
    let f = ThesisFitness::simulated(
        &ThesisModel::thesis(reading),
        &kind.poses(),
        Sentinel::Thesis9e9,
    )
    .expect("reachable");
    let batch = 200_000;
    let mut per = Vec::new();
    for b in 0..5 {
        let t = Instant::now();
        let mut acc = 0.0;
        for k in 0..batch {
            let d = ((k + b) % 64) as f64 * 1e-5;
            acc += f.value(std::hint::black_box(&[1.25 + d, 1.09 - d, 1.25 + 0.5 * d]));
        }
        std::hint::black_box(acc);
        per.push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
    }
    median(&per).unwrap_or(f64::NAN)
}

/// Runs everything.
pub fn run(seeds: usize) -> (Report, Vec<FigureData>) {
    let start = Instant::now();
    eprintln!("[xtask] path tables (Eq. 5.1-5.5)");
    let paths = paths();
    let mut sims = Vec::new();
    let mut figures = Vec::new();
    let mut ns_complex: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut sim1_share = BTreeMap::new();
    for sim in &SIMULATIONS {
        eprintln!(
            "[xtask] simulation {} (Table {}, {} path, {} generations)",
            sim.id, sim.table, sim.path, sim.generations
        );
        let (report, fig, extra) = simulation(sim, seeds);
        for (k, reading) in READINGS.iter().enumerate() {
            ns_complex
                .entry(reading_key(*reading))
                .or_default()
                .push(extra[k]);
            if sim.id == 1 {
                sim1_share.insert(reading_key(*reading), extra[2 + k]);
            }
        }
        sims.push(report);
        figures.push(fig);
    }
    eprintln!("[xtask] findings: box samples, E_3 profiles");
    let findings = findings(&sims, sim1_share);
    eprintln!("[xtask] timing the fitness on one thread");
    let mut ns_per_fitness = BTreeMap::new();
    for kind in [PathKind::Line, PathKind::Circle] {
        for reading in READINGS {
            ns_per_fitness.insert(format!("{kind}/{reading}"), time_fitness(kind, reading));
        }
    }
    let ns_per_complex_evaluation = ns_complex
        .into_iter()
        .map(|(k, v)| (k, median(&v).unwrap_or(f64::NAN)))
        .collect();
    let report = Report {
        schema: "tau-reproduction/1",
        command: "cargo xtask reproduce-tables",
        seeds,
        threads: rayon::current_num_threads(),
        success_threshold_m: SUCCESS_M,
        nominal: NOMINAL_LENGTHS,
        paths,
        simulations: sims,
        findings,
        timing: Timing {
            total_seconds: start.elapsed().as_secs_f64(),
            ns_per_fitness,
            ns_per_complex_evaluation,
        },
    };
    (report, figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The best of 8 of Simulation 2 (printed reading) is the run, among the 8 Complex runs
    /// with seeds `run_seed(2, 0..8)` made one by one here, that `tau_opt::best_index` picks:
    /// the same seeds, the same value and lengths bit for bit, the same index.
    #[test]
    fn best_of_restarts_uses_run_seed_k_0_to_8_and_tau_opts_rule() {
        let sim = &SIMULATIONS[1];
        assert_eq!(sim.id, 2);
        let fitness = sim.fitness(AngleReading::ThesisDegrees, Sentinel::Thesis9e9);
        let r = best_of_restarts(sim, &fitness);
        let seeds: Vec<u64> = (0..8).map(|i| run_seed(2, i)).collect();
        assert_eq!(r.runs.iter().map(|s| s.seed).collect::<Vec<_>>(), seeds);
        let one_by_one: Vec<SolverResult> = seeds
            .iter()
            .map(|&seed| complex(&fitness, &sim.bounds(), &sim.complex_options(seed)).unwrap())
            .collect();
        let values: Vec<f64> = one_by_one.iter().map(|r| r.value).collect();
        assert_eq!(r.runs.iter().map(|s| s.value).collect::<Vec<_>>(), values);
        let best = best_index(&values).unwrap();
        assert_eq!(r.best_index, best);
        assert_eq!(r.best.x, one_by_one[best].x);
        assert_eq!(r.best.value, values[best]);
        // The choice matters: the 8 runs do not all end at the same value.
        assert!(values.iter().any(|&v| v != values[best]));
    }

    #[test]
    fn miss_probability_is_the_share_of_failures_to_the_power_of_the_runs() {
        assert_eq!(miss_probability(1.0, 8), 0.0);
        assert_eq!(miss_probability(0.0, 8), 1.0);
        assert!((miss_probability(0.8, 8) - 0.2f64.powi(8)).abs() < 1e-18);
        assert!((miss_probability(0.47, 8) - 6.226e-3).abs() < 1e-6);
    }
}
