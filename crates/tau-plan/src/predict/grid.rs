//! The workspace grid the TCP prediction is summarised over (see the [module docs](super)).

use crate::PlanError;
use tau_data::PoseSpec;
use tau_error::workspace::{Region, grid, keep_valid};
use tau_kin::{Config, Machine};

/// Points per axis of the default workspace grid.
pub const DEFAULT_GRID_COUNTS: [usize; 3] = [5, 5, 5];

/// The lattice of `counts` points over `region` ([`tau_error::workspace::grid`]) in `config`, kept
/// where `kin` reaches them with a condition number of `dq/dt` at most `max_condition`
/// ([`keep_valid`]); `NoValidGridPoint` when none is.
pub fn workspace_grid(
    kin: &Machine,
    region: &Region,
    counts: [usize; 3],
    config: Config,
    max_condition: f64,
) -> Result<Vec<PoseSpec>, PlanError> {
    let all = grid(region, counts, config)?;
    let (kept, _) = keep_valid(kin, &all, max_condition);
    if kept.is_empty() {
        return Err(PlanError::NoValidGridPoint { points: all.len() });
    }
    Ok(kept)
}
