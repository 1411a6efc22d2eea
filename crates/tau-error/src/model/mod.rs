//! Error models: which geometry parameters a calibration estimates, their names, nominal
//! values, and the geometry they give.
//!
//! | name | kinematics | parameters |
//! |---|---|---|
//! | `thesis3` | thesis model | `L1`, `L2_1`, `L3_1` |
//! | `arm3` | 6-link | `L1`, `L2`, `L3`: one length per arm, shared by the links of a cluster |
//! | `link6` | 6-link | `link1.length` .. `link6.length` (in link order, as `full` names them) |
//! | `link6-enc` | 6-link | `link6` and `track1.encoder_offset` .. `track3.encoder_offset` |
//! | `full` | 6-link | every length, joint coordinate, track origin, track direction (2 angles) and encoder offset: 60 |
//!
//! Each model is one file of `model/kinds/` (its name, kinematics and parameter list),
//! registered by one line in the list of `model/kinds/mod.rs`, which makes [`ErrorModelKind`];
//! [`ErrorModel`] binds one to a nominal machine.
//!
//! # What `apply(x)` does
//!
//! Every parameter but the track-direction angles moves raw geometry parameters
//! ([`LinkGeometry::param_names`]) by its change from nominal: `p_k = p_k^nom + (x_i - x_i^nom)`
//! for each raw parameter `k` it drives (for `arm3`, the lengths of all the links of its arm).
//! The direction angles of `full` turn a track's direction (the equation is in `kinds/full.rs`).
//! All parameters are metres except the direction angles (radians).
//!
//! # Names
//!
//! The 6-link parameters have one name in every model that has them, the raw geometry's:
//! `link{j}.length`, `link{j}.base.{x,y,z}`, `link{j}.platform.{x,y,z}` for j = 1..6, then per
//! track a = 1..3 `track{a}.origin.{x,y,z}`, `track{a}.dir.a`, `track{a}.dir.b`,
//! `track{a}.encoder_offset` (`full` has them all; `link6` the lengths; `link6-enc` the
//! lengths and the encoder offsets). `arm3`'s parameters are arm lengths, `L1`, `L2`, `L3`,
//! and `thesis3` keeps the thesis's names `L1`, `L2_1`, `L3_1`. Files written when `link6`
//! and `link6-enc` named the lengths by arm (`L1`, `L2_1`, ... `L3_3`) read under the current
//! names: [`renamed`] is the one table of old names, and every reader of parameter names
//! from a file applies it.
//!
//! # The measurement frame
//!
//! [`ErrorModel::with_frame`] appends `frame.x`, `frame.y`, `frame.z` (metres) and
//! `frame.rx`, `frame.ry`, `frame.rz` (radians), the rigid transform from the tracker's frame
//! to the machine's ([`tau_data::Frame`]): they move no geometry (`apply(x)` ignores them) and map
//! each measured TCP into the machine frame before its residual is taken.

mod kinds;
mod renamed;
pub mod residual;
pub use kinds::ErrorModelKind;
pub(crate) use renamed::Renames;
pub use renamed::{current_name, renamed};
pub(crate) use residual::{RawJacobian, residual_jacobian};
pub use residual::{ResidualKind, residual};

use kinds::Build;
use nalgebra::DMatrix;
use tau_data::Frame;
use tau_data::Measurement;
use tau_kin::links::{LinkGeometry, LinkModel, N_PARAMS, TRACK_PARAMS_START};
use tau_kin::{Family, KinError, Machine, Mat3, Vec3};

/// Why an error model cannot be built or applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The model needs the other kind of kinematics.
    #[error(
        "error model `{model}` needs the {expected} kinematics, but the geometry is a {found} geometry"
    )]
    WrongKinematics {
        /// The error model.
        model: &'static str,
        /// The family it needs.
        expected: Family,
        /// The family given.
        found: Family,
    },
    /// A parameter vector of the wrong length.
    #[error("error model `{model}` has {expected} parameters, got {got} values")]
    ParameterCount {
        /// The error model.
        model: &'static str,
        /// Its number of parameters.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A parameter value that is not finite.
    #[error("error model `{model}`: parameter `{name}` is not finite: {value}")]
    NotFinite {
        /// The error model.
        model: &'static str,
        /// The parameter.
        name: String,
        /// The value.
        value: f64,
    },
    /// The parameters give an unusable geometry (a non-positive length, ...).
    #[error("error model `{model}`: the parameters give an unusable geometry: {source}")]
    Geometry {
        /// The error model.
        model: &'static str,
        /// What tau-kin says about it.
        source: KinError,
    },
    /// A name that is not an error model.
    #[error(
        "unknown error model {name:?}; expected one of {}",
        kinds::names_text()
    )]
    UnknownModel {
        /// The name given.
        name: String,
    },
}

/// How one model parameter drives the raw geometry.
#[derive(Clone, Debug)]
enum ParamMap {
    /// Index into the thesis model's `[L1, L2_1, L3_1]`.
    Thesis(usize),
    /// Raw 6-link parameters moved by the parameter's change from nominal.
    Shift(Vec<usize>),
    /// Angle `a` (0) or `b` (1) of the direction of track `arm` (0-based).
    Direction { arm: usize, which: usize },
    /// Correction `k` (0..6: x, y, z, rx, ry, rz) of the measurement frame; moves no geometry.
    Frame(usize),
}

/// The names of the measurement frame's six parameters, in order.
pub const FRAME_PARAM_NAMES: [&str; 6] = [
    "frame.x", "frame.y", "frame.z", "frame.rx", "frame.ry", "frame.rz",
];

/// The machine-side parameters that may define the machine frame when the measurement frame
/// is estimated, in the order they are taken (see `identify` and `docs/calibration.md`).
pub const FRAME_CONVENTION: [&str; 9] = [
    "track1.encoder_offset",
    "track1.origin.y",
    "track1.origin.z",
    "track1.dir.a",
    "track1.dir.b",
    "link1.base.y",
    "link1.base.z",
    "track1.origin.x",
    "link1.base.x",
];

/// The frame of a track direction's two angles.
#[derive(Clone, Copy, Debug)]
struct DirFrame {
    v0: Vec3,
    norm: f64,
    e1: Vec3,
    e2: Vec3,
    /// Model parameter indices of the angles a and b.
    ia: usize,
    ib: usize,
}

impl DirFrame {
    fn new(v0: Vec3, ia: usize, ib: usize) -> DirFrame {
        let norm = v0.norm();
        let u0 = v0 / norm;
        let axes = [Vec3::x(), Vec3::y(), Vec3::z()];
        let mut h = axes[0];
        for ax in axes {
            if ax.dot(&u0).abs() < h.dot(&u0).abs() {
                h = ax;
            }
        }
        let e1 = (h - h.dot(&u0) * u0).normalize();
        let e2 = u0.cross(&e1);
        DirFrame {
            v0,
            norm,
            e1,
            e2,
            ia,
            ib,
        }
    }

    /// The raw direction at angles (a, b) and its derivatives with respect to a and b.
    fn raw(&self, a: f64, b: f64) -> (Vec3, Vec3, Vec3) {
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = b.sin_cos();
        let inner = cb * self.v0 + sb * self.norm * self.e1;
        let v = ca * inner - sa * self.norm * self.e2;
        let da = -sa * inner - ca * self.norm * self.e2;
        let db = ca * (-sb * self.v0 + cb * self.norm * self.e1);
        (v, da, db)
    }
}

/// A residual with its derivatives ([`ErrorModel::residual_jacobian`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PoseJacobian {
    /// The residual, metres.
    pub residual: Vec3,
    /// `dr/dx`, 3 x n (m per parameter unit).
    pub jacobian: DMatrix<f64>,
    /// `dr/d(tracker error of the measured TCP)`.
    pub d_tracker: Mat3,
    /// `dr/d(encoder error of the readings)`.
    pub d_encoder: Mat3,
}

/// An error model bound to a nominal machine: parameter names, nominal values and
/// `apply(x) -> Machine` (see the module docs).
#[derive(Clone, Debug)]
pub struct ErrorModel {
    kind: ErrorModelKind,
    nominal_kin: Machine,
    names: Vec<String>,
    nominal: Vec<f64>,
    maps: Vec<ParamMap>,
    /// [`raw_columns`] of `maps`, found once: every pose's Jacobian needs them.
    raw_columns: Vec<usize>,
    /// The nominal raw 6-link parameters (empty for the thesis model).
    raw_nominal: Vec<f64>,
    dirs: Vec<(usize, DirFrame)>,
    /// The measurement frame's start (its rotation is `R0`, see [`tau_data::Frame`]) and the
    /// index of `frame.x`, when the frame is estimated.
    frame: Option<(Frame, usize)>,
}

/// The raw 6-link parameters (indices into
/// [`LinkGeometry::param_names`](tau_kin::links::LinkGeometry::param_names)) that `maps` move,
/// ascending: the columns of the raw Jacobian [`ErrorModel::residual_jacobian`] needs. Frame
/// parameters move none, so adding or removing the frame leaves them as they are.
fn raw_columns(maps: &[ParamMap]) -> Vec<usize> {
    let mut used = [false; N_PARAMS];
    for map in maps {
        match map {
            ParamMap::Shift(ks) => ks.iter().for_each(|&k| used[k] = true),
            ParamMap::Direction { arm, .. } => {
                let k = TRACK_PARAMS_START + 7 * arm + 3;
                used[k..k + 3].iter_mut().for_each(|u| *u = true);
            }
            ParamMap::Thesis(_) | ParamMap::Frame(_) => {}
        }
    }
    (0..N_PARAMS).filter(|&k| used[k]).collect()
}

/// Indices into the raw 6-link parameters ([`LinkGeometry::param_names`]): 7 per link
/// (length, base x y z, platform x y z), then 7 per track (origin x y z, direction x y z,
/// encoder offset).
mod raw {
    use tau_kin::links::TRACK_PARAMS_START;

    /// The length of link `j` (0-based).
    pub fn link_length(j: usize) -> usize {
        7 * j
    }

    /// Coordinate `c` (0..3: x, y, z) of the origin of track `arm` (0-based).
    pub fn track_origin(arm: usize, c: usize) -> usize {
        TRACK_PARAMS_START + 7 * arm + c
    }

    /// The encoder offset of track `arm` (0-based).
    pub fn encoder_offset(arm: usize) -> usize {
        TRACK_PARAMS_START + 7 * arm + 6
    }
}

/// The parameter list an error model's file ([`kinds`]) makes around a nominal machine: names,
/// nominal values and what each parameter drives, in order.
#[derive(Default)]
struct Params {
    names: Vec<String>,
    nominal: Vec<f64>,
    maps: Vec<ParamMap>,
    dirs: Vec<(usize, DirFrame)>,
    /// The nominal raw 6-link parameters and their names (empty for the thesis model).
    raw_nominal: Vec<f64>,
    raw_names: Vec<String>,
}

impl Params {
    fn links(g: &LinkGeometry) -> Params {
        Params {
            raw_nominal: g.params(),
            raw_names: LinkGeometry::param_names(),
            ..Params::default()
        }
    }

    fn push(&mut self, name: String, nominal: f64, map: ParamMap) {
        self.names.push(name);
        self.nominal.push(nominal);
        self.maps.push(map);
    }

    /// Length `k` (0..3) of the thesis model's `[L1, L2_1, L3_1]`, called `name`.
    fn thesis_length(&mut self, name: &str, nominal: f64, k: usize) {
        self.push(name.to_string(), nominal, ParamMap::Thesis(k));
    }

    /// The raw 6-link parameter `k` ([`raw`]), under its own name and nominal value.
    fn raw(&mut self, k: usize) {
        self.push(
            self.raw_names[k].clone(),
            self.raw_nominal[k],
            ParamMap::Shift(vec![k]),
        );
    }

    /// A parameter `name` with nominal value `nominal` that moves each of the raw parameters
    /// `ks` by its change from nominal.
    fn shift(&mut self, name: String, nominal: f64, ks: Vec<usize>) {
        self.push(name, nominal, ParamMap::Shift(ks));
    }

    /// The two angles `track{a}.dir.a`, `track{a}.dir.b` (nominal 0) that turn the direction
    /// of track `arm` (0-based), whose nominal raw direction is `v0`.
    fn direction(&mut self, arm: usize, v0: Vec3) {
        let ia = self.names.len();
        for (which, c) in ["a", "b"].into_iter().enumerate() {
            self.push(
                format!("track{}.dir.{c}", arm + 1),
                0.0,
                ParamMap::Direction { arm, which },
            );
        }
        self.dirs.push((arm, DirFrame::new(v0, ia, ia + 1)));
    }
}

impl ErrorModel {
    /// The error model `kind` around the nominal machine `nominal` (the thesis model for
    /// `thesis3`, the 6-link model for the others).
    pub fn new(kind: ErrorModelKind, nominal: &Machine) -> Result<ErrorModel, ModelError> {
        let p = match (kind.spec().build, nominal) {
            (Build::Thesis(build), Machine::Thesis(m)) => {
                let mut p = Params::default();
                build(m, &mut p);
                p
            }
            (Build::Links(build), Machine::Links(m)) => {
                let g = m.geometry();
                let mut p = Params::links(g);
                build(g, &mut p);
                p
            }
            _ => {
                return Err(ModelError::WrongKinematics {
                    model: kind.as_str(),
                    expected: kind.family(),
                    found: nominal.family(),
                });
            }
        };
        Ok(ErrorModel {
            kind,
            nominal_kin: nominal.clone(),
            names: p.names,
            nominal: p.nominal,
            raw_columns: raw_columns(&p.maps),
            maps: p.maps,
            raw_nominal: p.raw_nominal,
            dirs: p.dirs,
            frame: None,
        })
    }

    /// The model with the measurement frame's six parameters appended (`frame.x`, `frame.y`,
    /// `frame.z` in metres, `frame.rx`, `frame.ry`, `frame.rz` in radians; see
    /// [`tau_data::Frame`]): nominal translation `start.translation`, nominal angles 0 about the
    /// rotation `start.rotation`. The measured TCPs are then in the tracker's frame and
    /// [`ErrorModel::frame`] maps them into the machine's. A model that has a frame keeps it
    /// and takes the new start.
    pub fn with_frame(mut self, start: Frame) -> ErrorModel {
        if let Some((_, first)) = self.frame {
            self.names.truncate(first);
            self.nominal.truncate(first);
            self.maps.truncate(first);
        }
        let first = self.names.len();
        for (k, name) in FRAME_PARAM_NAMES.iter().enumerate() {
            self.names.push(name.to_string());
            self.nominal
                .push(if k < 3 { start.translation[k] } else { 0.0 });
            self.maps.push(ParamMap::Frame(k));
        }
        self.frame = Some((start, first));
        self
    }

    /// The model without its measurement frame (the measured TCPs in the machine frame), the
    /// model itself when it has none: the same parameters as before [`ErrorModel::with_frame`].
    pub fn without_frame(mut self) -> ErrorModel {
        if let Some((_, first)) = self.frame.take() {
            self.names.truncate(first);
            self.nominal.truncate(first);
            self.maps.truncate(first);
        }
        self
    }

    /// Whether the model estimates the measurement frame.
    pub fn has_frame(&self) -> bool {
        self.frame.is_some()
    }

    /// Indices of the six frame parameters (empty without a frame).
    pub fn frame_indices(&self) -> std::ops::Range<usize> {
        match self.frame {
            Some((_, first)) => first..first + 6,
            None => 0..0,
        }
    }

    /// Indices of the `FRAME_CONVENTION` parameters this model has, in that order (empty
    /// without a frame).
    pub fn frame_convention(&self) -> Vec<usize> {
        if self.frame.is_none() {
            return Vec::new();
        }
        FRAME_CONVENTION
            .iter()
            .filter_map(|n| self.index_of(n))
            .collect()
    }

    /// The six frame corrections of `x`.
    fn frame_corrections(&self, x: &[f64]) -> Option<(Frame, [f64; 6])> {
        self.frame
            .map(|(start, first)| (start, std::array::from_fn(|k| x[first + k])))
    }

    /// The measurement frame at parameters `x` (machine = R tracker + t); the identity when
    /// the model has no frame.
    pub fn frame(&self, x: &[f64]) -> Frame {
        match self.frame_corrections(x) {
            Some((start, c)) => start.corrected(&c),
            None => Frame::identity(),
        }
    }

    /// The measurement `m` with its TCP in the machine frame at parameters `x`.
    pub fn to_machine(&self, x: &[f64], m: &Measurement) -> Measurement {
        let mut out = m.clone();
        if self.frame.is_some() {
            out.tcp = self.frame(x).to_machine(&m.tcp);
        }
        out
    }

    /// The residual of `m` (TCP in the tracker frame when the model has a frame) under `kin`,
    /// which must be `self.apply(x)`.
    pub fn residual(
        &self,
        kin: &Machine,
        x: &[f64],
        m: &Measurement,
        kind: ResidualKind,
    ) -> Result<Vec3, KinError> {
        if self.frame.is_some() {
            residual(kin, &self.to_machine(x, m), kind)
        } else {
            residual(kin, m, kind)
        }
    }

    /// The model's kind.
    pub fn kind(&self) -> ErrorModelKind {
        self.kind
    }

    /// The model's name (`link6`, ...).
    pub fn name(&self) -> &'static str {
        self.kind.as_str()
    }

    /// The parameter names, in order.
    pub fn param_names(&self) -> &[String] {
        &self.names
    }

    /// The nominal parameter values (metres; radians for direction angles).
    pub fn nominal(&self) -> &[f64] {
        &self.nominal
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the model has no parameters (never: every model has at least three).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The nominal machine.
    pub fn nominal_kinematics(&self) -> &Machine {
        &self.nominal_kin
    }

    /// The unit of parameter `i`: `"rad"` for a direction or frame angle, `"m"` otherwise.
    pub fn unit(&self, i: usize) -> &'static str {
        match self.maps.get(i) {
            Some(ParamMap::Direction { .. }) => "rad",
            Some(ParamMap::Frame(k)) if *k >= 3 => "rad",
            _ => "m",
        }
    }

    /// Index of the parameter called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The current name of the parameter a file of this model calls `name` (a name from
    /// before a rename, [`renamed`], read as its new one).
    pub fn current_name(&self, name: &str) -> String {
        current_name(self.kind, Some(&self.nominal_kin), name)
    }

    fn check(&self, x: &[f64]) -> Result<(), ModelError> {
        if x.len() != self.len() {
            return Err(ModelError::ParameterCount {
                model: self.name(),
                expected: self.len(),
                got: x.len(),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NotFinite {
                model: self.name(),
                name: self.names[i].clone(),
                value: x[i],
            });
        }
        Ok(())
    }

    /// The raw 6-link parameters of model parameters `x`.
    fn raw_params(&self, x: &[f64]) -> Vec<f64> {
        let mut raw = self.raw_nominal.clone();
        for (i, map) in self.maps.iter().enumerate() {
            if let ParamMap::Shift(ks) = map {
                for &k in ks {
                    raw[k] = self.raw_nominal[k] + (x[i] - self.nominal[i]);
                }
            }
        }
        for (arm, f) in &self.dirs {
            let (v, _, _) = f.raw(x[f.ia], x[f.ib]);
            let k = TRACK_PARAMS_START + 7 * arm + 3;
            raw[k..k + 3].copy_from_slice(v.as_slice());
        }
        raw
    }

    /// The machine with parameters `x` (see the module docs).
    pub fn apply(&self, x: &[f64]) -> Result<Machine, ModelError> {
        self.check(x)?;
        let geometry = |source| ModelError::Geometry {
            model: self.name(),
            source,
        };
        match &self.nominal_kin {
            Machine::Thesis(m) => {
                for i in 0..3 {
                    if x[i] <= 0.0 {
                        return Err(geometry(KinError::InvalidGeometry {
                            field: self.names[i].clone(),
                            reason: format!("must be a positive length, found {}", x[i]),
                        }));
                    }
                }
                Ok(Machine::Thesis(m.with_lengths([x[0], x[1], x[2]])))
            }
            Machine::Links(m) => {
                let g = m
                    .geometry()
                    .with_params(&self.raw_params(x))
                    .map_err(geometry)?;
                Ok(Machine::Links(LinkModel::new(g).map_err(geometry)?))
            }
        }
    }

    /// The residual of `m` under `kin`, which must be `self.apply(x)`, and its Jacobian with
    /// respect to the model parameters (see [`residual`](mod@residual) for the equations).
    ///
    /// With a frame the measured TCP `p` is first mapped into the machine frame,
    /// `t = R p + T`; the frame columns are `D_t dt/d(frame)` ([`Frame::corrected_jacobian`])
    /// and the tracker sensitivity becomes `D_t R` (the tracker's errors are in its frame).
    pub fn residual_jacobian(
        &self,
        kin: &Machine,
        x: &[f64],
        m: &Measurement,
        kind: ResidualKind,
    ) -> Result<PoseJacobian, KinError> {
        let framed = self.frame_corrections(x);
        let columns = &self.raw_columns;
        let rj = match framed {
            Some(_) => residual_jacobian(kin, &self.to_machine(x, m), kind, columns)?,
            None => residual_jacobian(kin, m, kind, columns)?,
        };
        let n = self.len();
        let mut jac = DMatrix::zeros(3, n);
        match &rj.raw {
            RawJacobian::Thesis(jl) => {
                for (i, map) in self.maps.iter().enumerate() {
                    if let ParamMap::Thesis(k) = map {
                        jac.set_column(i, &jl.column(*k));
                    }
                }
            }
            RawJacobian::Links(raw) => {
                for (i, map) in self.maps.iter().enumerate() {
                    match map {
                        ParamMap::Shift(ks) => {
                            for &k in ks {
                                for row in 0..3 {
                                    jac[(row, i)] += raw[(row, k)];
                                }
                            }
                        }
                        ParamMap::Direction { arm, which } => {
                            let Some((_, f)) = self.dirs.iter().find(|(a, _)| a == arm) else {
                                continue;
                            };
                            let (_, da, db) = f.raw(x[f.ia], x[f.ib]);
                            let d = if *which == 0 { da } else { db };
                            let k = TRACK_PARAMS_START + 7 * arm + 3;
                            for row in 0..3 {
                                jac[(row, i)] = (0..3).map(|c| raw[(row, k + c)] * d[c]).sum();
                            }
                        }
                        ParamMap::Thesis(_) | ParamMap::Frame(_) => {}
                    }
                }
            }
        }
        let mut d_tracker = rj.d_tracker;
        if let (Some((start, c)), Some(first)) = (framed, self.frame.map(|f| f.1)) {
            let jf = rj.d_tracker * start.corrected_jacobian(&c, &m.tcp);
            for k in 0..6 {
                jac.set_column(first + k, &jf.column(k));
            }
            d_tracker = rj.d_tracker * start.corrected(&c).rotation;
        }
        Ok(PoseJacobian {
            residual: rj.r,
            jacobian: jac,
            d_tracker,
            d_encoder: rj.d_encoder,
        })
    }
}
