//! The 6-link geometry: tracks, links, validation and the flat parameter vector.

use super::json;
use crate::error::shown;
use crate::{KinError, MAX_GEOMETRY_M, Vec3};

/// The nominal geometry compiled into the crate (`geometries/links.json`, identical to
/// `data/gantry-tau-links.json`).
pub const NOMINAL_LINKS_JSON: &str = include_str!("../../geometries/links.json");

/// Number of links of the machine.
pub const N_LINKS: usize = 6;
/// Number of tracks (arms) of the machine.
pub const N_ARMS: usize = 3;
/// Length of the flat geometry parameter vector: 7 per link, 7 per track.
pub const N_PARAMS: usize = 7 * N_LINKS + 7 * N_ARMS;
/// Index of the first track parameter in the flat vector (the link parameters come first).
pub const TRACK_PARAMS_START: usize = 7 * N_LINKS;

/// A linear track: cart `a` sits at `origin + q * direction / |direction|`, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Track {
    /// Point of the track line at cart position `q = 0`, metres.
    pub origin: Vec3,
    /// Direction of travel as given in the file (not necessarily of unit length).
    pub direction: Vec3,
    /// Allowed cart positions `[q_min, q_max]` (true positions, metres), if limited.
    pub range: Option<[f64; 2]>,
    /// Encoder offset, metres: the encoder reads `q + encoder_offset`.
    pub encoder_offset: f64,
}

/// One link: joins the base joint `cart(arm) + base` to the platform joint `t + R * platform`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// The arm (track) the link belongs to, 1..=3.
    pub arm: usize,
    /// Base joint, offset from the cart position on the track, metres.
    pub base: Vec3,
    /// Platform joint in platform coordinates (offset from the TCP at `R = I`), metres.
    pub platform: Vec3,
    /// Distance between the two joints, metres.
    pub length: f64,
}

/// The geometry of the 6-link model: three tracks and six links numbered as the thesis appendix
/// (1 = L1, 2 = L2_1, 3 = L2_2, 4 = L3_1, 5 = L3_2, 6 = L3_3).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkGeometry {
    /// A name for reports.
    pub name: String,
    /// Tracks of arms 1, 2 and 3.
    pub tracks: [Track; 3],
    /// Links 1..6 (index 0..5).
    pub links: [Link; 6],
    /// The tool point in platform coordinates, offset from the TCP (the point the tracker's
    /// reflector marks) at `R = I`, metres; `None`: the tool point is the TCP. Not a
    /// calibration parameter: the kinematics and the calibration work on the TCP, `tau ik` and
    /// `tau fk` on the tool point ([`LinkModel::ik_tool`](super::LinkModel::ik_tool)).
    pub tool: Option<Vec3>,
}

fn invalid(field: String, reason: String) -> KinError {
    KinError::InvalidGeometry { field, reason }
}

fn fmt3(v: &Vec3) -> String {
    format!("[{}, {}, {}]", shown(v.x), shown(v.y), shown(v.z))
}

/// Whether every coordinate is finite and within [`MAX_GEOMETRY_M`] of zero.
fn finite3(v: &Vec3) -> bool {
    v.iter().all(|c| c.abs() <= MAX_GEOMETRY_M)
}

/// Whether a length is positive and at most [`MAX_GEOMETRY_M`].
fn length_ok(v: f64) -> bool {
    v > 0.0 && v <= MAX_GEOMETRY_M
}

impl LinkGeometry {
    /// The nominal geometry: the compiled-in `geometries/links.json`.
    pub fn nominal() -> LinkGeometry {
        // The compiled-in file is tested to parse; a failure here is a build defect.
        LinkGeometry::from_json_str(NOMINAL_LINKS_JSON)
            .expect("the compiled-in 6-link geometry is valid")
    }

    /// Parses and validates a geometry file's text; unknown fields are an error, and every error
    /// names the field (a JSON path such as `links[3].length`, 0-based) and the value.
    pub fn from_json_str(s: &str) -> Result<LinkGeometry, KinError> {
        crate::json_keys::unique_keys(s)?;
        let g = json::parse(s)?;
        g.validate()?;
        Ok(g)
    }

    /// The geometry in the file format, pretty-printed (one track or link per line), ending with
    /// a newline; `range` and `encoder_offset` are written only when set / non-zero.
    /// Numbers are written in the shortest form that reads back to the same `f64`.
    pub fn to_json_string(&self) -> String {
        json::write(self)
    }

    /// Checks that every number is finite, every direction non-zero, every length positive,
    /// every range ordered, every arm in 1..=3 and every arm has at least one link.
    pub fn validate(&self) -> Result<(), KinError> {
        for (i, tr) in self.tracks.iter().enumerate() {
            let at = |f: &str| format!("tracks[{i}].{f}");
            if !finite3(&tr.origin) {
                return Err(invalid(
                    at("origin"),
                    format!(
                        "must be finite, within {MAX_GEOMETRY_M} m, got {}",
                        fmt3(&tr.origin)
                    ),
                ));
            }
            if !finite3(&tr.direction) {
                return Err(invalid(
                    at("direction"),
                    format!(
                        "must be finite, each component within {MAX_GEOMETRY_M} (its length is \
                         of no matter: a unit vector is usual), got {}",
                        fmt3(&tr.direction)
                    ),
                ));
            }
            let n = tr.direction.norm();
            // Below this the unit direction would be dominated by rounding.
            if !(n > 1e-12 && n.is_finite()) {
                return Err(invalid(
                    at("direction"),
                    format!("must be non-zero, got {} (norm {n:e})", fmt3(&tr.direction)),
                ));
            }
            if let Some([lo, hi]) = tr.range
                && !(lo.abs() <= MAX_GEOMETRY_M && hi.abs() <= MAX_GEOMETRY_M && lo < hi)
            {
                return Err(invalid(
                    at("range"),
                    format!(
                        "must be finite, within {MAX_GEOMETRY_M} m, with min < max, got \
                         [{lo}, {hi}] m"
                    ),
                ));
            }
            if tr.encoder_offset.abs() > MAX_GEOMETRY_M || tr.encoder_offset.is_nan() {
                return Err(invalid(
                    at("encoder_offset"),
                    format!(
                        "must be finite, within {MAX_GEOMETRY_M} m, got {}",
                        tr.encoder_offset
                    ),
                ));
            }
        }
        for (j, l) in self.links.iter().enumerate() {
            let at = |f: &str| format!("links[{j}].{f}");
            let which = format!("(link {})", j + 1);
            if !(1..=N_ARMS).contains(&l.arm) {
                return Err(invalid(
                    at("arm"),
                    format!("must be 1, 2 or 3, got {} {which}", l.arm),
                ));
            }
            if !finite3(&l.base) {
                return Err(invalid(
                    at("base"),
                    format!(
                        "must be finite, within {MAX_GEOMETRY_M} m, got {} {which}",
                        fmt3(&l.base)
                    ),
                ));
            }
            if !finite3(&l.platform) {
                return Err(invalid(
                    at("platform"),
                    format!(
                        "must be finite, within {MAX_GEOMETRY_M} m, got {} {which}",
                        fmt3(&l.platform)
                    ),
                ));
            }
            if !length_ok(l.length) {
                return Err(invalid(
                    at("length"),
                    format!(
                        "must be positive and at most {MAX_GEOMETRY_M} m, got {} m {which}",
                        shown(l.length)
                    ),
                ));
            }
        }
        if let Some(tool) = &self.tool
            && !finite3(tool)
        {
            return Err(invalid(
                "tool".to_string(),
                format!("must be finite, got {}", fmt3(tool)),
            ));
        }
        for arm in 1..=N_ARMS {
            if !self.links.iter().any(|l| l.arm == arm) {
                let arms: Vec<String> = self.links.iter().map(|l| l.arm.to_string()).collect();
                return Err(invalid(
                    "links".to_string(),
                    format!(
                        "arm {arm} has no link (arms of links 1..6: {})",
                        arms.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Names of the flat parameter vector, in order: for each link j = 1..6
    /// `link{j}.length`, `link{j}.base.{x,y,z}`, `link{j}.platform.{x,y,z}`; then for each track
    /// a = 1..3 `track{a}.origin.{x,y,z}`, `track{a}.dir.{x,y,z}` (raw direction components),
    /// `track{a}.encoder_offset`. [`N_PARAMS`] = 63 names.
    pub fn param_names() -> Vec<String> {
        let mut names = Vec::with_capacity(N_PARAMS);
        for j in 1..=N_LINKS {
            names.push(format!("link{j}.length"));
            for c in ["x", "y", "z"] {
                names.push(format!("link{j}.base.{c}"));
            }
            for c in ["x", "y", "z"] {
                names.push(format!("link{j}.platform.{c}"));
            }
        }
        for a in 1..=N_ARMS {
            for c in ["x", "y", "z"] {
                names.push(format!("track{a}.origin.{c}"));
            }
            for c in ["x", "y", "z"] {
                names.push(format!("track{a}.dir.{c}"));
            }
            names.push(format!("track{a}.encoder_offset"));
        }
        names
    }

    /// The flat parameter vector in the order of [`LinkGeometry::param_names`] (metres; the
    /// direction components are as stored).
    pub fn params(&self) -> Vec<f64> {
        let mut p = Vec::with_capacity(N_PARAMS);
        for l in &self.links {
            p.push(l.length);
            p.extend(l.base.iter());
            p.extend(l.platform.iter());
        }
        for tr in &self.tracks {
            p.extend(tr.origin.iter());
            p.extend(tr.direction.iter());
            p.push(tr.encoder_offset);
        }
        p
    }

    /// A copy with the flat parameters `p` (order of [`LinkGeometry::param_names`]) replacing
    /// this geometry's; name, arms and ranges are kept. The result is validated.
    pub fn with_params(&self, p: &[f64]) -> Result<LinkGeometry, KinError> {
        if p.len() != N_PARAMS {
            return Err(invalid(
                "params".to_string(),
                format!("expected {N_PARAMS} values, got {}", p.len()),
            ));
        }
        let mut g = self.clone();
        for (j, l) in g.links.iter_mut().enumerate() {
            let s = &p[7 * j..7 * j + 7];
            l.length = s[0];
            l.base = Vec3::new(s[1], s[2], s[3]);
            l.platform = Vec3::new(s[4], s[5], s[6]);
        }
        for (a, tr) in g.tracks.iter_mut().enumerate() {
            let s = &p[TRACK_PARAMS_START + 7 * a..TRACK_PARAMS_START + 7 * a + 7];
            tr.origin = Vec3::new(s[0], s[1], s[2]);
            tr.direction = Vec3::new(s[3], s[4], s[5]);
            tr.encoder_offset = s[6];
        }
        g.validate()?;
        Ok(g)
    }

    /// Encoder readings of true cart positions: `reading_a = q_a + encoder_offset_a`, metres.
    pub fn encoder_readings(&self, q: &Vec3) -> Vec3 {
        Vec3::from_fn(|a, _| q[a] + self.tracks[a].encoder_offset)
    }

    /// True cart positions of encoder readings: `q_a = reading_a - encoder_offset_a`, metres.
    pub fn positions_from_readings(&self, readings: &Vec3) -> Vec3 {
        Vec3::from_fn(|a, _| readings[a] - self.tracks[a].encoder_offset)
    }

    /// Indices (0-based) of the links of arm `arm` (1..=3), in link order.
    pub fn links_of_arm(&self, arm: usize) -> Vec<usize> {
        (0..N_LINKS).filter(|&j| self.links[j].arm == arm).collect()
    }
}
