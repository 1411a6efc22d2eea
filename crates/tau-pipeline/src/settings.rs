//! The settings of a calibration as a user states them, and the one conversion of them into
//! the library's values: the error model, the measurement frame, the [`IdentifyOptions`] and
//! the `inputs` a [`ResultFile`](super::ResultFile) records. `tau calibrate` fills these from
//! its flags and the Python package from its keyword arguments, so both refuse the same
//! combinations with the same messages and record the same inputs. The messages name the
//! settings by their command-line flags (`--seed`, ...), the names the documentation uses.

use crate::bounds::{BoundsError, read_bounds};
use crate::default_error_model;
use crate::frame::FrameMode;
use std::path::{Path, PathBuf};
use tau_data::sha256_hex;
use tau_data::{input_name, is_stdin};
use tau_error::{ErrorModel, ErrorModelKind, ModelError, ResidualKind};
use tau_error::{IdentifyOptions, OutlierAction, PriorKind, SolverKind};
use tau_error::{Noise, TrackerMpe};
use tau_kin::Machine;

/// Default of the seed of the runs (`--seed`).
pub const DEFAULT_SEED: u64 = 0;
/// Default half-width of the bounds around nominal, millimetres (`--bound-half-width-mm`).
pub const DEFAULT_BOUND_HALF_WIDTH_MM: f64 = 20.0;

/// Settings that cannot be used together, or a bounds file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// A combination of settings that would have no effect or cannot be honoured; the message
    /// says which and what to do.
    #[error("{0}")]
    Refused(String),
    /// The bounds file cannot be used.
    #[error(transparent)]
    Bounds(#[from] BoundsError),
    /// The error model does not fit the machine.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Where a calibration's input came from, for the result's `inputs`: a file (named as messages
/// name it, with its SHA-256 unless it is standard input) or something made in memory (a
/// label, no checksum).
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A file (`-`: standard input).
    File(&'a Path),
    /// Data made in memory, by how the inputs name it.
    Memory(&'a str),
}

impl Source<'_> {
    fn label(&self) -> String {
        match self {
            Source::File(p) => input_name(p),
            Source::Memory(label) => label.to_string(),
        }
    }

    fn file(&self) -> Option<&Path> {
        match self {
            Source::File(p) => Some(p),
            Source::Memory(_) => None,
        }
    }
}

/// The sources of a calibration's inputs.
#[derive(Clone, Copy, Debug)]
pub struct Sources<'a> {
    /// The calibration measurements.
    pub measurements: Source<'a>,
    /// The nominal geometry; `None`: the built-in nominal 6-link geometry.
    pub geometry: Option<Source<'a>>,
    /// The validation set, if any.
    pub validation: Option<Source<'a>>,
}

/// How a calibration is to run, as stated (`None`: the default, which may depend on the model
/// or the solver).
#[derive(Clone, Debug)]
pub struct CalibrateSettings {
    /// The error model; default [`default_error_model`] of the machine.
    pub error_model: Option<ErrorModelKind>,
    /// The measured TCPs' frame; default estimate for a 6-link model, machine for thesis3.
    pub frame: Option<FrameMode>,
    /// Whether the estimated frame is to be written (refused without an estimated frame).
    pub output_frame: bool,
    /// The solver.
    pub solver: SolverKind,
    /// The residuals.
    pub residual: ResidualKind,
    /// Independent runs.
    pub restarts: usize,
    /// Master seed of the runs; default [`DEFAULT_SEED`].
    pub seed: Option<u64>,
    /// A bounds file (CSV `name,lower,upper`).
    pub bounds: Option<PathBuf>,
    /// Half-width of the default bounds, millimetres; default [`DEFAULT_BOUND_HALF_WIDTH_MM`].
    pub bound_half_width_mm: Option<f64>,
    /// Tracker noise the residuals are weighted with, micrometres; default: estimated.
    pub tracker_sigma_um: Option<f64>,
    /// The tracker's data-sheet error `A um + B um/m` (distance from the tracker, at the
    /// origin of the measurements' frame), instead of `tracker_sigma_um`; default: estimated.
    pub tracker_mpe: Option<TrackerMpe>,
    /// Encoder noise for the weighting, micrometres (default 0); only with the tracker noise.
    pub encoder_sigma_um: Option<f64>,
    /// Gross measurements; default remove (flag for complex).
    pub outliers: Option<OutlierAction>,
    /// The class prior (`documented`, `estimated`, `off`); default the identification's
    /// ([`IdentifyOptions::default`]), none for complex, which refuses one.
    pub prior: Option<PriorKind>,
}

impl Default for CalibrateSettings {
    /// The defaults of `tau calibrate`: lm, joint residuals, one run, everything else unset.
    fn default() -> Self {
        CalibrateSettings {
            error_model: None,
            frame: None,
            output_frame: false,
            solver: SolverKind::Lm,
            residual: ResidualKind::Joint,
            restarts: 1,
            seed: None,
            bounds: None,
            bound_half_width_mm: None,
            tracker_sigma_um: None,
            tracker_mpe: None,
            encoder_sigma_um: None,
            outliers: None,
            prior: None,
        }
    }
}

fn refused(message: String) -> SettingsError {
    SettingsError::Refused(message)
}

impl CalibrateSettings {
    /// Refuses the settings that would have no effect: a seed or bounds for `lm` with one run
    /// (unbounded, from nominal, no random start), `remove` with complex, encoder noise without
    /// tracker noise (the weighting is switched on by the tracker noise).
    pub fn check(&self) -> Result<(), SettingsError> {
        if self.solver == SolverKind::Lm && self.restarts <= 1 {
            let unused = [
                (self.seed.is_some(), "--seed"),
                (self.bounds.is_some(), "--bounds"),
                (self.bound_half_width_mm.is_some(), "--bound-half-width-mm"),
            ];
            if let Some((_, flag)) = unused.iter().find(|(given, _)| *given) {
                return Err(refused(format!(
                    "{flag} has no effect with --solver lm and one run: lm runs unbounded from \
                     nominal; use --solver complex or hybrid, or --restarts N (N > 1) for lm \
                     runs from seeded starts inside the bounds"
                )));
            }
        }
        if self.solver == SolverKind::Complex && self.outliers == Some(OutlierAction::Remove) {
            return Err(refused(
                "--outliers remove is not available with --solver complex: the thesis fitness \
                 keeps every measurement; use --outliers flag (complex's default) or --solver lm"
                    .to_string(),
            ));
        }
        if self.solver == SolverKind::Complex
            && let Some(p @ (PriorKind::Documented | PriorKind::Estimated)) = self.prior
        {
            return Err(refused(format!(
                "--prior {p} is not available with --solver complex: the thesis fitness has no \
                 prior; use --prior off (complex's only one) or --solver lm"
            )));
        }
        if self.tracker_mpe.is_some() && self.tracker_sigma_um.is_some() {
            return Err(refused(
                "--tracker-mpe and --tracker-sigma-um both state the tracker's noise; give one"
                    .to_string(),
            ));
        }
        if self.encoder_sigma_um.is_some()
            && self.tracker_sigma_um.is_none()
            && self.tracker_mpe.is_none()
        {
            return Err(refused(
                "--encoder-sigma-um needs --tracker-sigma-um or --tracker-mpe: the noise \
                 weighting is switched on by the tracker noise (give --tracker-sigma-um 0 for \
                 encoder noise alone)"
                    .to_string(),
            ));
        }
        if self.tracker_sigma_um == Some(0.0) && self.encoder_sigma_um.unwrap_or(0.0) == 0.0 {
            return Err(refused(
                "--tracker-sigma-um 0 with no encoder noise states noiseless measurements,                  which give the residuals no weight; give the tracker's noise (> 0), or an                  --encoder-sigma-um above 0 for encoder noise alone, or leave both out to                  estimate the noise"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// The error model on `nominal`: the one set, or the machine's default.
    pub fn error_model(&self, nominal: &Machine) -> Result<ErrorModel, ModelError> {
        let kind = self
            .error_model
            .unwrap_or_else(|| default_error_model(nominal));
        ErrorModel::new(kind, nominal)
    }

    /// The frame of the measured TCPs: the one set, or auto for a 6-link model and machine
    /// for thesis3; auto or estimate with thesis3, and writing the frame without estimating
    /// it, are refused.
    pub fn frame_mode(&self, model: &ErrorModel) -> Result<FrameMode, SettingsError> {
        self.frame_mode_for(model, false)
    }

    /// [`CalibrateSettings::frame_mode`] when `nests` says whether the tracker frame is given
    /// by reference points: the measurements are then mapped into the machine frame before
    /// the calibration, so the mode is machine; `--frame auto` or `estimate` is refused, and
    /// the frame may be written (it is the nests').
    pub fn frame_mode_for(
        &self,
        model: &ErrorModel,
        nests: bool,
    ) -> Result<FrameMode, SettingsError> {
        if nests {
            if let Some(mode @ (FrameMode::Auto | FrameMode::Estimate)) = self.frame {
                return Err(refused(format!(
                    "--frame {} estimates the tracker frame, but --reference-points and                      --reference-shots give it: the measurements are mapped into the machine                      frame the nests define and calibrated there (drop --frame {}, or the                      reference flags)",
                    mode.as_str(),
                    mode.as_str()
                )));
            }
            if let Some(mpe) = &self.tracker_mpe {
                return Err(refused(format!(
                    "--tracker-mpe {mpe} is not available with reference points yet: give                      --tracker-sigma-um"
                )));
            }
            return Ok(FrameMode::Machine);
        }
        let thesis = model.kind() == ErrorModelKind::Thesis3;
        let mode = self.frame.unwrap_or(if thesis {
            FrameMode::Machine
        } else {
            FrameMode::Auto
        });
        if thesis && mode != FrameMode::Machine {
            return Err(refused(format!(
                "--frame {} applies to the 6-link error models; thesis3's measurements must be in \
                 the machine frame (--frame machine, the default for thesis3)",
                mode.as_str()
            )));
        }
        if mode == FrameMode::Machine
            && let Some(mpe) = &self.tracker_mpe
        {
            return Err(refused(format!(
                "--tracker-mpe {mpe} grows with the distance from the tracker, which stands at the \
                 origin of its own frame; with --frame machine the measurements are not in it and \
                 the tracker's position is unknown (drop --frame machine, or give \
                 --tracker-sigma-um)"
            )));
        }
        if mode == FrameMode::Machine && self.output_frame {
            return Err(refused(
                "--output-frame needs the frame estimated; with --frame machine there is no frame \
                 to write (drop --frame machine, or --output-frame)"
                    .to_string(),
            ));
        }
        Ok(mode)
    }

    /// The outlier action: as set, else remove (flag for complex, which cannot remove).
    pub fn outlier_action(&self) -> OutlierAction {
        self.outliers
            .unwrap_or(if self.solver == SolverKind::Complex {
                OutlierAction::Flag
            } else {
                OutlierAction::Remove
            })
    }

    /// The class prior: as set, else the identification's default (off for complex).
    pub fn prior_kind(&self) -> PriorKind {
        self.prior.unwrap_or(if self.solver == SolverKind::Complex {
            PriorKind::Off
        } else {
            IdentifyOptions::default().prior
        })
    }

    /// The half-width of the default bounds, millimetres.
    pub fn bound_half_width_mm(&self) -> f64 {
        self.bound_half_width_mm
            .unwrap_or(DEFAULT_BOUND_HALF_WIDTH_MM)
    }

    /// The noise the residuals are weighted with, metres, if the tracker noise is set.
    pub fn noise(&self) -> Option<Noise> {
        let encoder = self.encoder_sigma_um.unwrap_or(0.0);
        match (&self.tracker_mpe, self.tracker_sigma_um) {
            (Some(mpe), _) => Some(mpe.noise(encoder)),
            (None, s) => s.map(|s| Noise::from_um(s, encoder, 0.0)),
        }
    }

    /// The identification's options (reads the bounds file).
    pub fn identify_options(&self, model: &ErrorModel) -> Result<IdentifyOptions, SettingsError> {
        let mut opts = IdentifyOptions {
            residual: self.residual,
            solver: self.solver,
            restarts: self.restarts,
            seed: self.seed.unwrap_or(DEFAULT_SEED),
            bound_half_width: self.bound_half_width_mm() * 1e-3,
            outliers: self.outlier_action(),
            prior: self.prior_kind(),
            noise: self.noise(),
            ..IdentifyOptions::default()
        };
        if let Some(p) = &self.bounds {
            opts.bounds = Some(read_bounds(p, model, opts.bound_half_width)?);
        }
        Ok(opts)
    }

    /// The inputs that repeat the run, for the result file: the equivalent `tau calibrate`'s
    /// files and settings, the tau version, and the SHA-256 of each input file.
    pub fn inputs(
        &self,
        sources: &Sources,
        model: &ErrorModel,
        frame: FrameMode,
    ) -> Vec<(String, String)> {
        let label = |s: Option<&Source>, default: &str| {
            s.map(Source::label).unwrap_or_else(|| default.to_string())
        };
        let bounds = match &self.bounds {
            Some(p) => input_name(p),
            None => format!("nominal +- {} mm", self.bound_half_width_mm()),
        };
        let encoder = self.encoder_sigma_um.unwrap_or(0.0);
        let noise = match (&self.tracker_mpe, self.tracker_sigma_um) {
            (Some(mpe), _) => format!(
                "given: tracker MPE {mpe} (sigma = MPE / 2 per axis, distance from the tracker at \
                 the measurements' origin), encoder {encoder} µm"
            ),
            (None, Some(t)) => format!("given: tracker {t} µm, encoder {encoder} µm"),
            (None, None) => "estimated from the residuals".to_string(),
        };
        let pairs: [(&str, String); 15] = [
            ("command", "tau calibrate".to_string()),
            ("measurements", sources.measurements.label()),
            (
                "geometry",
                label(
                    sources.geometry.as_ref(),
                    "built-in nominal 6-link geometry",
                ),
            ),
            ("validation", label(sources.validation.as_ref(), "none")),
            ("error model", model.name().to_string()),
            ("frame", frame.as_str().to_string()),
            ("solver", self.solver.to_string()),
            ("residual", self.residual.as_str().to_string()),
            ("restarts", self.restarts.to_string()),
            ("seed", self.seed.unwrap_or(DEFAULT_SEED).to_string()),
            ("bounds", bounds),
            ("outliers", self.outlier_action().to_string()),
            ("prior", self.prior_kind().to_string()),
            ("noise", noise),
            ("tau version", env!("CARGO_PKG_VERSION").to_string()),
        ];
        let files = [
            ("measurements", sources.measurements.file()),
            ("geometry", sources.geometry.as_ref().and_then(Source::file)),
            (
                "validation",
                sources.validation.as_ref().and_then(Source::file),
            ),
            ("bounds", self.bounds.as_deref()),
        ];
        pairs
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .chain(checksums(&files))
            .collect()
    }
}

/// `LABEL sha256` and the SHA-256 of each file given (not standard input), for the inputs of
/// a result: a report shows them, so that the files on disk can be checked against the run.
pub fn checksums(files: &[(&str, Option<&Path>)]) -> Vec<(String, String)> {
    files
        .iter()
        .filter_map(|(label, p)| {
            let p = (*p)?;
            if is_stdin(p) {
                return None;
            }
            let bytes = std::fs::read(p).ok()?;
            Some((format!("{label} sha256"), sha256_hex(&bytes)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link6() -> ErrorModel {
        ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap()
    }

    #[test]
    fn defaults_follow_the_solver_and_the_model() {
        let s = CalibrateSettings::default();
        assert_eq!(s.outlier_action(), OutlierAction::Remove);
        let complex = CalibrateSettings {
            solver: SolverKind::Complex,
            ..CalibrateSettings::default()
        };
        assert_eq!(complex.outlier_action(), OutlierAction::Flag);
        assert_eq!(s.frame_mode(&link6()).unwrap(), FrameMode::Auto);
        let thesis = ErrorModel::new(
            ErrorModelKind::Thesis3,
            &Machine::thesis(tau_kin::AngleReading::Radians),
        )
        .unwrap();
        assert_eq!(s.frame_mode(&thesis).unwrap(), FrameMode::Machine);
        let o = s.identify_options(&link6()).unwrap();
        assert_eq!((o.seed, o.bound_half_width, o.noise), (0, 0.02, None));
    }

    #[test]
    fn settings_without_effect_are_refused_by_their_flags() {
        let seeded = CalibrateSettings {
            seed: Some(3),
            ..CalibrateSettings::default()
        };
        let e = seeded.check().unwrap_err().to_string();
        assert!(
            e.starts_with("--seed has no effect with --solver lm"),
            "{e}"
        );
        let encoder_alone = CalibrateSettings {
            encoder_sigma_um: Some(1.0),
            ..CalibrateSettings::default()
        };
        let e = encoder_alone.check().unwrap_err().to_string();
        assert!(
            e.starts_with("--encoder-sigma-um needs --tracker-sigma-um"),
            "{e}"
        );
        let frame_file = CalibrateSettings {
            frame: Some(FrameMode::Machine),
            output_frame: true,
            ..CalibrateSettings::default()
        };
        let e = frame_file.frame_mode(&link6()).unwrap_err().to_string();
        assert!(
            e.starts_with("--output-frame needs the frame estimated"),
            "{e}"
        );
    }

    #[test]
    fn with_reference_points_the_frame_is_the_machine_frame_and_estimating_it_is_refused() {
        let s = CalibrateSettings {
            output_frame: true,
            ..CalibrateSettings::default()
        };
        assert_eq!(
            s.frame_mode_for(&link6(), true).unwrap(),
            FrameMode::Machine
        );
        for mode in [FrameMode::Auto, FrameMode::Estimate] {
            let s = CalibrateSettings {
                frame: Some(mode),
                ..CalibrateSettings::default()
            };
            let e = s.frame_mode_for(&link6(), true).unwrap_err().to_string();
            let want = format!("--frame {} estimates the tracker frame", mode.as_str());
            assert!(e.starts_with(&want), "{e}");
        }
        let machine = CalibrateSettings {
            frame: Some(FrameMode::Machine),
            ..CalibrateSettings::default()
        };
        assert_eq!(
            machine.frame_mode_for(&link6(), true).unwrap(),
            FrameMode::Machine
        );
    }

    #[test]
    fn inputs_name_memory_sources_without_a_checksum_and_files_with_theirs() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("m.csv");
        std::fs::write(&p, b"abc").unwrap();
        let s = CalibrateSettings {
            tracker_sigma_um: Some(10.0),
            ..CalibrateSettings::default()
        };
        let sources = Sources {
            measurements: Source::File(&p),
            geometry: None,
            validation: Some(Source::Memory("(in memory)")),
        };
        let inputs = s.inputs(&sources, &link6(), FrameMode::Estimate);
        let get = |k: &str| inputs.iter().find(|(l, _)| l == k).map(|(_, v)| v.clone());
        assert_eq!(get("validation").as_deref(), Some("(in memory)"));
        assert_eq!(get("validation sha256"), None);
        assert_eq!(
            get("geometry").as_deref(),
            Some("built-in nominal 6-link geometry")
        );
        assert_eq!(
            get("noise").as_deref(),
            Some("given: tracker 10 µm, encoder 0 µm")
        );
        // SHA-256("abc"), FIPS 180-2 appendix B.1.
        assert_eq!(
            get("measurements sha256").as_deref(),
            Some("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")
        );
    }
}
