//! The frame of a calibration, chosen once: where the measured TCPs are (`--frame`) and the
//! error model that follows from it.
//!
//! [`FramedModel::new`] is the one place a frame choice becomes a model: for
//! [`FrameMode::Machine`] the model as it is; for [`FrameMode::Estimate`] and
//! [`FrameMode::Auto`] the model with the six parameters of the measurement frame
//! ([`ErrorModel::with_frame`]), started at the closed-form registration of the measured TCPs
//! onto the nominal forward kinematics of their readings ([`register_measurements`]).
//! [`crate::calibrate`] takes the framed model and acts on its mode (auto tests the frame
//! against the identity), so nothing above the library repeats the pair.

use tau_data::{Frame, FrameError, Measurement, register_measurements};
use tau_error::ErrorModel;

/// The frame the measured TCPs are in (`--frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameMode {
    /// A tracker's frame, estimated as with `Estimate`, then held at the identity (the
    /// calibration of `Machine`) when the data cannot tell it from the identity
    /// ([`tau_data::IdentityTest`]); the default for the 6-link models.
    Auto,
    /// A tracker's frame: its six parameters are estimated with the geometry.
    Estimate,
    /// Already in the machine frame.
    Machine,
}

impl FrameMode {
    /// Every frame choice, in the order they are offered.
    pub const ALL: [FrameMode; 3] = [FrameMode::Auto, FrameMode::Estimate, FrameMode::Machine];

    /// The name on the command line and in the result's inputs.
    pub fn as_str(self) -> &'static str {
        match self {
            FrameMode::Auto => "auto",
            FrameMode::Estimate => "estimate",
            FrameMode::Machine => "machine",
        }
    }
}

impl std::str::FromStr for FrameMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(FrameMode::Auto),
            "estimate" => Ok(FrameMode::Estimate),
            "machine" => Ok(FrameMode::Machine),
            other => Err(format!(
                "unknown frame {other:?}; expected auto, estimate or machine"
            )),
        }
    }
}

/// An error model with the frame its [`FrameMode`] asks for (see the module docs); built
/// only by [`FramedModel::new`].
#[derive(Clone, Debug)]
pub struct FramedModel {
    model: ErrorModel,
    mode: FrameMode,
}

impl FramedModel {
    /// `model` (without a frame) for `mode`: unchanged for machine; for estimate and auto,
    /// with the frame started at the registration of `measurements`, or at the identity for
    /// fewer than 3 measurements, which cannot be registered (the identification then says
    /// how many it needs). A frame `model` already has is replaced.
    pub fn new(
        model: ErrorModel,
        mode: FrameMode,
        measurements: &[Measurement],
    ) -> Result<FramedModel, FrameError> {
        let model = model.without_frame();
        let model = match mode {
            FrameMode::Machine => model,
            FrameMode::Estimate | FrameMode::Auto if measurements.len() < 3 => {
                model.with_frame(Frame::identity())
            }
            FrameMode::Estimate | FrameMode::Auto => {
                let start = register_measurements(model.nominal_kinematics(), measurements)?;
                model.with_frame(start)
            }
        };
        Ok(FramedModel { model, mode })
    }

    /// The error model, with the frame's parameters where the mode estimates it.
    pub fn model(&self) -> &ErrorModel {
        &self.model
    }

    /// The frame choice.
    pub fn mode(&self) -> FrameMode {
        self.mode
    }

    /// The model and the mode.
    pub fn into_parts(self) -> (ErrorModel, FrameMode) {
        (self.model, self.mode)
    }
}
