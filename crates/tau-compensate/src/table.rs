//! Volumetric compensation tables: corrections `d(node) = command(node) - node` on a regular
//! grid, interpolated trilinearly as a controller applies them, with the interpolation error
//! measured against the map, and the coarsest spacing that meets a bound on it.

use crate::program::fmt_point;
use std::path::PathBuf;

/// Why a table cannot be built, measured, read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// A grid, box, bound or text that cannot be used.
    #[error("{0}")]
    Invalid(String),
    /// The map refused a point.
    #[error("the command at {} m cannot be computed: {reason}", fmt_point(*.point))]
    Unreachable {
        /// The point, metres.
        point: [f64; 3],
        /// The map's reason.
        reason: String,
    },
    /// The map returned a command that is not a finite number.
    #[error("the command at {} m is {:?}, which is not a finite command", fmt_point(*.point), .command)]
    NotFinite {
        /// The point, metres.
        point: [f64; 3],
        /// What the map returned.
        command: [f64; 3],
    },
    /// No spacing within the node limit meets the bound.
    #[error(
        "no grid of at most {max_nodes} nodes interpolates within {bound_um} um: the finest tried, spacing {spacing_m:?} m ({nodes} nodes), has a largest error of {max_um:.3} um; raise the node limit, shrink the box or loosen the bound"
    )]
    BoundNotMet {
        /// The bound, micrometres.
        bound_um: f64,
        /// The node limit.
        max_nodes: usize,
        /// The finest spacing tried, metres per axis.
        spacing_m: [f64; 3],
        /// Its nodes.
        nodes: usize,
        /// Its largest measured error, micrometres.
        max_um: f64,
    },
    /// A table file whose line cannot be read.
    #[error("{name}:{line}: {message}")]
    Parse {
        /// The file's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A field of a table CSV file that cannot be read.
    #[error("{name}:{line}: column `{column}`: \"{value}\" {problem}")]
    Field {
        /// The file's name.
        name: String,
        /// The line (1-based).
        line: u64,
        /// The column.
        column: String,
        /// The field as written.
        value: String,
        /// What is wrong, as the rest of a sentence.
        problem: String,
    },
    /// A table file cannot be read.
    #[error("cannot read {name}")]
    Read {
        /// The file's name.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// A table file cannot be written.
    #[error("cannot write {name}")]
    Write {
        /// The file's name.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// The output's folder does not exist.
    #[error("cannot write {}: folder {} does not exist", .path.display(), .folder.display())]
    NoFolder {
        /// The output file.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
}

/// A regular grid: node `(i, j, k)` is `origin + (i sx, j sy, k sz)`, `0 <= i < nx` and so on.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    origin: [f64; 3],
    spacing: [f64; 3],
    counts: [usize; 3],
}

impl Grid {
    /// The grid with these origin (metres), spacings (metres, positive) and node counts (at
    /// least 2 per axis).
    pub fn new(
        origin: [f64; 3],
        spacing: [f64; 3],
        counts: [usize; 3],
    ) -> Result<Grid, TableError> {
        if !origin.iter().all(|o| o.is_finite()) {
            return Err(TableError::Invalid(format!(
                "the grid's origin {origin:?} is not finite"
            )));
        }
        if !spacing.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(TableError::Invalid(format!(
                "the grid's spacing {spacing:?} is not positive and finite on every axis"
            )));
        }
        if counts.iter().any(|&n| n < 2) {
            return Err(TableError::Invalid(format!(
                "the grid's counts {counts:?} are not at least 2 on every axis"
            )));
        }
        if counts
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .is_none_or(|n| n > isize::MAX as usize / 24)
        {
            return Err(TableError::Invalid(format!(
                "the grid's counts {counts:?} give more nodes than memory holds"
            )));
        }
        Ok(Grid {
            origin,
            spacing,
            counts,
        })
    }

    /// The grid from `min` to `max` (metres) with the fewest nodes whose spacing on every axis
    /// is at most `max_spacing`: on each axis `n = ceil(L / max_spacing)` intervals of `L / n`.
    pub fn covering(min: [f64; 3], max: [f64; 3], max_spacing: f64) -> Result<Grid, TableError> {
        check_box(min, max)?;
        if !(max_spacing.is_finite() && max_spacing > 0.0) {
            return Err(TableError::Invalid(format!(
                "the largest spacing {max_spacing} m is not positive and finite"
            )));
        }
        let mut spacing = [0.0; 3];
        let mut counts = [0; 3];
        for a in 0..3 {
            let length = max[a] - min[a];
            // A hair below the quotient, so that a length that is a whole number of spacings
            // is not given one interval more by rounding.
            let intervals = (length / max_spacing * (1.0 - 1e-12)).ceil().max(1.0);
            if intervals > 1e9 {
                return Err(TableError::Invalid(format!(
                    "a spacing of {max_spacing} m over {length} m gives too many nodes"
                )));
            }
            spacing[a] = length / intervals;
            counts[a] = intervals as usize + 1;
        }
        Grid::new(min, spacing, counts)
    }

    /// The first node, metres.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// The distance between neighbouring nodes on each axis, metres.
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }

    /// The nodes on each axis.
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// All nodes.
    pub fn nodes(&self) -> usize {
        self.counts.iter().product()
    }

    /// All cells (the boxes between eight neighbouring nodes).
    pub fn cells(&self) -> usize {
        self.counts.iter().map(|n| n - 1).product()
    }

    /// The last node, the corner opposite the origin, metres.
    pub fn end(&self) -> [f64; 3] {
        let mut e = [0.0; 3];
        for a in 0..3 {
            e[a] = self.origin[a] + (self.counts[a] - 1) as f64 * self.spacing[a];
        }
        e
    }

    /// Node `(i, j, k)`, metres.
    pub fn node(&self, index: [usize; 3]) -> [f64; 3] {
        self.point([index[0] as f64, index[1] as f64, index[2] as f64])
    }

    /// The position of node `index` in the order of [`Table::corrections`]: `i` fastest, then
    /// `j`, then `k`.
    pub fn index(&self, index: [usize; 3]) -> usize {
        index[0] + self.counts[0] * (index[1] + self.counts[1] * index[2])
    }

    /// The point at fractional node coordinates `u`, metres.
    fn point(&self, u: [f64; 3]) -> [f64; 3] {
        let mut p = [0.0; 3];
        for a in 0..3 {
            p[a] = self.origin[a] + u[a] * self.spacing[a];
        }
        p
    }

    /// Every node in table order.
    fn each_node(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        let [nx, ny, nz] = self.counts;
        (0..nz).flat_map(move |k| (0..ny).flat_map(move |j| (0..nx).map(move |i| [i, j, k])))
    }
}

/// A box `min < max` with finite corners, or why not.
fn check_box(min: [f64; 3], max: [f64; 3]) -> Result<(), TableError> {
    for a in 0..3 {
        if !(min[a].is_finite() && max[a].is_finite() && min[a] < max[a]) {
            return Err(TableError::Invalid(format!(
                "the box from {min:?} to {max:?} m is not a box: every max must be above its min"
            )));
        }
    }
    Ok(())
}

/// A volumetric compensation table: the correction `d = command - node` at every node of a
/// grid, metres, in the frame it names, with the checksum of what it was computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    grid: Grid,
    corrections: Vec<[f64; 3]>,
    frame: String,
    checksum: String,
}

/// The command `command(p)` at `p`, checked.
fn command_at<F>(command: &mut F, p: [f64; 3]) -> Result<[f64; 3], TableError>
where
    F: FnMut([f64; 3]) -> Result<[f64; 3], String>,
{
    let c = command(p).map_err(|reason| TableError::Unreachable { point: p, reason })?;
    if !c.iter().all(|v| v.is_finite()) {
        return Err(TableError::NotFinite {
            point: p,
            command: c,
        });
    }
    Ok(c)
}

/// `a - b`.
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Checks a name or checksum for the table's files: one line.
fn check_text(what: &str, text: &str) -> Result<(), TableError> {
    if text.chars().any(char::is_control) {
        return Err(TableError::Invalid(format!(
            "the table's {what} {text:?} holds a line end or another control character"
        )));
    }
    Ok(())
}

/// The corrections at every node of `grid`.
fn corrections_on<F>(grid: &Grid, command: &mut F) -> Result<Vec<[f64; 3]>, TableError>
where
    F: FnMut([f64; 3]) -> Result<[f64; 3], String>,
{
    let mut corrections = Vec::with_capacity(grid.nodes());
    for index in grid.each_node() {
        let p = grid.node(index);
        corrections.push(sub(command_at(command, p)?, p));
    }
    Ok(corrections)
}

impl Table {
    /// The table of `command` (metres in, metres out) on `grid`, in `frame`, computed from
    /// what `checksum` identifies (both one line of text, written into the table's files).
    pub fn build<F>(
        grid: Grid,
        frame: &str,
        checksum: &str,
        mut command: F,
    ) -> Result<Table, TableError>
    where
        F: FnMut([f64; 3]) -> Result<[f64; 3], String>,
    {
        let corrections = corrections_on(&grid, &mut command)?;
        Table::from_corrections(grid, corrections, frame, checksum)
    }

    /// The table of given corrections (metres, in the order of [`Table::corrections`]).
    pub fn from_corrections(
        grid: Grid,
        corrections: Vec<[f64; 3]>,
        frame: &str,
        checksum: &str,
    ) -> Result<Table, TableError> {
        check_text("frame", frame)?;
        check_text("checksum", checksum)?;
        if corrections.len() != grid.nodes() {
            return Err(TableError::Invalid(format!(
                "{} corrections for a grid of {} nodes",
                corrections.len(),
                grid.nodes()
            )));
        }
        if let Some(i) = corrections
            .iter()
            .position(|d| !d.iter().all(|v| v.is_finite()))
        {
            return Err(TableError::Invalid(format!(
                "correction {i} {:?} is not finite",
                corrections[i]
            )));
        }
        Ok(Table {
            grid,
            corrections,
            frame: frame.to_string(),
            checksum: checksum.to_string(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The corrections `command(node) - node`, metres, `i` fastest, then `j`, then `k`.
    pub fn corrections(&self) -> &[[f64; 3]] {
        &self.corrections
    }

    /// The frame the nodes and corrections are in.
    pub fn frame(&self) -> &str {
        &self.frame
    }

    /// The caller's checksum of what the table was computed from.
    pub fn checksum(&self) -> &str {
        &self.checksum
    }

    /// The correction at `p` (metres) as a controller interpolates it: trilinear in the cell
    /// that holds `p`, `d(p) = sum over the cell's 8 nodes of w_i w_j w_k d(node)` with
    /// `w = 1 - t` or `t` and `t` the fractional position in the cell on each axis. `None`
    /// outside the grid (what a controller does there is its own setting).
    pub fn correction(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let g = &self.grid;
        let mut cell = [0usize; 3];
        let mut t = [0.0; 3];
        for a in 0..3 {
            let u = (p[a] - g.origin[a]) / g.spacing[a];
            let last = (g.counts[a] - 1) as f64;
            // A point on the boundary, within rounding, is inside.
            if !(u >= -1e-9 && u <= last + 1e-9) {
                return None;
            }
            let f = u.floor().clamp(0.0, last - 1.0);
            cell[a] = f as usize;
            t[a] = (u - f).clamp(0.0, 1.0);
        }
        let mut d = [0.0; 3];
        for corner in 0..8 {
            let mut index = cell;
            let mut w = 1.0;
            for a in 0..3 {
                if corner >> a & 1 == 1 {
                    index[a] += 1;
                    w *= t[a];
                } else {
                    w *= 1.0 - t[a];
                }
            }
            let c = self.corrections[g.index(index)];
            for a in 0..3 {
                d[a] += w * c[a];
            }
        }
        Some(d)
    }

    /// The command a controller gives for target `p`: `p + correction(p)`; `None` outside the
    /// grid.
    pub fn command(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let d = self.correction(p)?;
        Some([p[0] + d[0], p[1] + d[1], p[2] + d[2]])
    }

    /// The interpolation error `|correction(p) - (command(p) - p)|` at the `probes` points,
    /// measured against `command`: its RMS and largest value, micrometres.
    pub fn interpolation_error<F>(
        &self,
        probes: Probes,
        mut command: F,
    ) -> Result<InterpolationError, TableError>
    where
        F: FnMut([f64; 3]) -> Result<[f64; 3], String>,
    {
        let g = &self.grid;
        let half = [
            2 * (g.counts[0] - 1),
            2 * (g.counts[1] - 1),
            2 * (g.counts[2] - 1),
        ];
        let (mut points, mut sum2, mut max2, mut max_at) = (0usize, 0.0, -1.0, g.origin);
        let (start, step) = match probes {
            Probes::CellCentres => (1, 2),
            Probes::HalfLattice => (0, 1),
        };
        for c in (start..=half[2]).step_by(step) {
            for b in (start..=half[1]).step_by(step) {
                for a in (start..=half[0]).step_by(step) {
                    if a % 2 == 0 && b % 2 == 0 && c % 2 == 0 {
                        continue;
                    }
                    let p = g.point([a as f64 / 2.0, b as f64 / 2.0, c as f64 / 2.0]);
                    let exact = sub(command_at(&mut command, p)?, p);
                    let interpolated = self.correction(p).expect("a probe is inside the grid");
                    let e = sub(interpolated, exact);
                    let e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
                    points += 1;
                    sum2 += e2;
                    if e2 > max2 {
                        max2 = e2;
                        max_at = p;
                    }
                }
            }
        }
        Ok(InterpolationError {
            probes,
            points,
            rms_um: (sum2 / points as f64).sqrt() * 1e6,
            max_um: max2.sqrt() * 1e6,
            max_at,
        })
    }
}

/// Where the interpolation error is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Probes {
    /// At the centre of every cell.
    CellCentres,
    /// At every point of the grid of half the spacing that is not a node: the cell centres,
    /// the centres of the faces and the middles of the edges. Trilinear interpolation of a
    /// quadratic field errs most at one of these whatever the signs of its curvatures (the
    /// error is `sum_a c_a 4 t_a (1 - t_a)`, `c_a = f_aa h_a^2 / 8`); at the cell centre alone
    /// curvatures of opposite sign cancel.
    #[default]
    HalfLattice,
}

/// The interpolation error of a table, measured against its map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpolationError {
    /// Where it was measured.
    pub probes: Probes,
    /// The points measured.
    pub points: usize,
    /// The RMS over the points of the error's length, micrometres.
    pub rms_um: f64,
    /// The largest error, micrometres.
    pub max_um: f64,
    /// Where the largest error is, metres.
    pub max_at: [f64; 3],
}

/// How [`choose_spacing`] searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SpacingOptions {
    /// Where the error is measured (default [`Probes::HalfLattice`]).
    pub probes: Probes,
    /// The most nodes a grid may have (default 1,000,000).
    pub max_nodes: usize,
}

impl Default for SpacingOptions {
    fn default() -> Self {
        SpacingOptions {
            probes: Probes::HalfLattice,
            max_nodes: 1_000_000,
        }
    }
}

/// One grid [`choose_spacing`] tried.
#[derive(Clone, Debug, PartialEq)]
pub struct SpacingTrial {
    /// Intervals along the box's longest side.
    pub intervals: usize,
    /// The grid's spacing, metres per axis.
    pub spacing: [f64; 3],
    /// Its nodes.
    pub nodes: usize,
    /// Its measured error.
    pub error: InterpolationError,
}

/// The grid [`choose_spacing`] chose, with its corrections.
#[derive(Clone, Debug, PartialEq)]
pub struct SpacingChoice {
    /// The grid.
    pub grid: Grid,
    /// Its corrections, metres, in table order.
    pub corrections: Vec<[f64; 3]>,
    /// Its measured error (at most the bound).
    pub error: InterpolationError,
    /// Every grid tried, in order.
    pub trials: Vec<SpacingTrial>,
}

impl SpacingChoice {
    /// The table of the chosen grid, in `frame`, with `checksum`.
    pub fn into_table(self, frame: &str, checksum: &str) -> Result<Table, TableError> {
        Table::from_corrections(self.grid, self.corrections, frame, checksum)
    }
}

/// The coarsest grid over the box `min`..`max` (metres) whose interpolation error, measured
/// against `command` at `options.probes`, is at most `max_interpolation_um` everywhere.
///
/// The search counts `n` intervals along the box's longest side `L` (spacing `h = L / n`, the
/// other sides [`Grid::covering`] with at most `h`): `n = 1, 2, 4, ...` until a grid meets the
/// bound, then bisection on `n` between the last that failed and the first that met it. Every
/// grid is built and measured, none is estimated. The grid returned always meets the bound;
/// it is the coarsest where the error falls as `n` grows, as it does for a smooth map once the
/// cells are small against its curvature.
pub fn choose_spacing<F>(
    min: [f64; 3],
    max: [f64; 3],
    max_interpolation_um: f64,
    options: &SpacingOptions,
    mut command: F,
) -> Result<SpacingChoice, TableError>
where
    F: FnMut([f64; 3]) -> Result<[f64; 3], String>,
{
    check_box(min, max)?;
    if !(max_interpolation_um.is_finite() && max_interpolation_um > 0.0) {
        return Err(TableError::Invalid(format!(
            "the bound {max_interpolation_um} um is not positive and finite"
        )));
    }
    let longest = (0..3).map(|a| max[a] - min[a]).fold(0.0, f64::max);
    let mut trials = Vec::new();
    let mut best: Option<(Grid, Vec<[f64; 3]>, InterpolationError)> = None;
    let mut finest: Option<(Grid, InterpolationError)> = None;
    // One grid tried: `Some(true)` when it meets the bound, `None` past the node limit.
    let mut trial = |n: usize,
                     trials: &mut Vec<SpacingTrial>,
                     best: &mut Option<(Grid, Vec<[f64; 3]>, InterpolationError)>,
                     finest: &mut Option<(Grid, InterpolationError)>|
     -> Result<Option<bool>, TableError> {
        let grid = Grid::covering(min, max, longest / n as f64)?;
        if grid.nodes() > options.max_nodes {
            return Ok(None);
        }
        let corrections = corrections_on(&grid, &mut command)?;
        let table = Table::from_corrections(grid, corrections, "", "")?;
        let error = table.interpolation_error(options.probes, &mut command)?;
        trials.push(SpacingTrial {
            intervals: n,
            spacing: table.grid.spacing,
            nodes: table.grid.nodes(),
            error,
        });
        let meets = error.max_um <= max_interpolation_um;
        if meets {
            *best = Some((table.grid, table.corrections, error));
        } else {
            *finest = Some((table.grid, error));
        }
        Ok(Some(meets))
    };
    let mut n = 1usize;
    loop {
        match trial(n, &mut trials, &mut best, &mut finest)? {
            Some(true) => break,
            Some(false) if n < 1 << 30 => n *= 2,
            _ => {
                let Some((grid, error)) = finest else {
                    return Err(TableError::Invalid(format!(
                        "a node limit of {} is below the nodes of the coarsest grid over the box",
                        options.max_nodes
                    )));
                };
                return Err(TableError::BoundNotMet {
                    bound_um: max_interpolation_um,
                    max_nodes: options.max_nodes,
                    spacing_m: grid.spacing,
                    nodes: grid.nodes(),
                    max_um: error.max_um,
                });
            }
        }
    }
    let (mut fails, mut meets) = (n / 2, n);
    while meets - fails > 1 {
        let mid = fails + (meets - fails) / 2;
        match trial(mid, &mut trials, &mut best, &mut finest)? {
            Some(true) => meets = mid,
            _ => fails = mid,
        }
    }
    let (grid, corrections, error) = best.expect("a grid met the bound");
    Ok(SpacingChoice {
        grid,
        corrections,
        error,
        trials,
    })
}
