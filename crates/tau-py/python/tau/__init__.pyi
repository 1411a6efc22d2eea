"""Type stubs of tau: kinematics and calibration of a Gantry-Tau. Lengths in metres, angles in
radians, unless a name says otherwise (``_um`` micrometres, ``_mm`` millimetres)."""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
#: Measurements: a CSV file as ``tau calibrate`` reads it, or an ``(n, 9)`` array of
#: x, y, z, q1, q2, q3 (metres), c1, c2, c3.
Measurements = Union[PathLike, ArrayLike]
#: Poses: a CSV file ``x,y,z[,c1,c2,c3]``, or an ``(n, 3)`` / ``(n, 6)`` array.
Poses = Union[PathLike, ArrayLike]
Geometry = Union["Machine", PathLike, Dict[str, Any]]
#: The error models' names, as ``tau_error::ErrorModelKind::ALL`` lists them (the tests of
#: the tau-cli crate check this literal against that list).
ErrorModelName = Literal["thesis3", "arm3", "link6", "link6-enc", "full"]
#: The error models' names, from the library: the values ``error_model`` takes.
ERROR_MODELS: Tuple[ErrorModelName, ...]
Units = Literal["m", "mm"]

class TauError(Exception):
    """Base class of every error tau raises."""

class InputError(TauError):
    """Unusable input or settings (the CLI's exit code 2)."""
    exit_code: int

class JobError(TauError):
    """The job could not be done although the input was usable (exit code 1)."""
    exit_code: int

class ReachError(JobError):
    """A pose out of reach, or readings outside a track's range."""

class CalibrationError(JobError):
    """An identification, validation or registration that could not be done."""

class PlanningError(JobError):
    """Poses that could not be planned."""

class Machine:
    """A geometry (thesis 3-DOF or 6-link) and its kinematics."""

    @staticmethod
    def nominal() -> Machine:
        """The built-in nominal 6-link machine."""
    @staticmethod
    def thesis(angles: Optional[Literal["radians", "thesis-degrees"]] = None) -> Machine:
        """The thesis machine."""
    @staticmethod
    def load(
        source: Union[PathLike, Dict[str, Any]],
        angles: Optional[Literal["radians", "thesis-degrees"]] = None,
    ) -> Machine:
        """A geometry file (either format, with or without a covariance) or a dict of one."""
    @property
    def family(self) -> Literal["thesis", "links"]: ...
    @property
    def has_covariance(self) -> bool: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def ik(
        self, tcp: ArrayLike, config: Optional[ArrayLike] = None
    ) -> Tuple[FloatArray, npt.NDArray[np.object_]]:
        """Encoder readings ``(n, 3)`` of tool points ``(n, 3)`` (NaN rows where unsolved) and
        each row's status (``"ok"`` or why not)."""
    def fk(
        self,
        readings: ArrayLike,
        config: Optional[ArrayLike] = None,
        near: Optional[ArrayLike] = None,
    ) -> Tuple[FloatArray, npt.NDArray[np.object_]]:
        """Tool points ``(n, 3)`` of encoder readings ``(n, 3)`` and each row's status."""

class Calibration:
    """The result of :func:`calibrate`."""

    @property
    def names(self) -> List[str]: ...
    @property
    def estimate(self) -> FloatArray: ...
    @property
    def nominal(self) -> FloatArray: ...
    @property
    def std(self) -> FloatArray:
        """Standard deviations, NaN for fixed parameters."""
    @property
    def correlation(self) -> FloatArray:
        """Correlation matrix, NaN in the rows and columns of fixed parameters."""
    @property
    def fixed(self) -> List[Tuple[str, str]]:
        """The parameters held at nominal: (name, reason)."""
    @property
    def rank(self) -> int: ...
    @property
    def solver(self) -> Dict[str, Any]: ...
    @property
    def rms(self) -> Tuple[float, float]:
        """RMS residual at nominal and at the estimate, metres."""
    @property
    def validation(self) -> Optional[Tuple[Dict[str, Any], Dict[str, Any]]]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def calibrated(self) -> Machine: ...
    def to_json(self) -> str:
        """What ``tau calibrate --output`` writes, byte for byte."""
    def to_dict(self) -> Dict[str, Any]: ...
    def geometry_json(self) -> str:
        """What ``tau calibrate --output-geometry`` writes."""
    def frame_json(self) -> Optional[str]:
        """What ``tau calibrate --output-frame`` writes (the identity, with its test, where
        ``frame="auto"`` held it there); None with ``frame="machine"``."""

def calibrate(
    measurements: Measurements,
    *,
    geometry: Optional[Geometry] = None,
    validation: Optional[Measurements] = None,
    units: Units = "m",
    error_model: Optional[ErrorModelName] = None,
    frame: Optional[Literal["auto", "estimate", "machine"]] = None,
    solver: Literal["lm", "complex", "hybrid"] = "lm",
    residual: Literal["joint", "cartesian"] = "joint",
    restarts: int = 1,
    seed: Optional[int] = None,
    bounds: Optional[PathLike] = None,
    bound_half_width_mm: Optional[float] = None,
    tracker_sigma_um: Optional[float] = None,
    tracker_mpe: Optional[str] = None,
    encoder_sigma_um: Optional[float] = None,
    outliers: Optional[Literal["off", "flag", "remove"]] = None,
    prior: Optional[Literal["documented", "estimated", "off"]] = None,
) -> Calibration:
    """``tau calibrate``: the same settings, defaults, refusals and result."""

def simulate(
    poses: Poses,
    *,
    truth: Optional[Geometry] = None,
    units: Units = "m",
    tracker_sigma_um: float = 10.0,
    encoder_sigma_um: float = 1.0,
    encoder_resolution_um: float = 0.0,
    seed: int = 1,
    tracker_frame: Optional[PathLike] = None,
) -> FloatArray:
    """``tau simulate``: measurements ``(n, 9)``."""

def validate(
    machine: Geometry,
    measurements: Measurements,
    *,
    units: Units = "m",
    frame: Optional[PathLike] = None,
    register: bool = False,
    tracker_sigma_um: Optional[float] = None,
    encoder_sigma_um: Optional[float] = None,
) -> Dict[str, Any]:
    """``tau validate --format json``'s figures (and ``registration`` with register). For a
    geometry that carries its calibration's covariance also ``predicted_rms_um``,
    ``predicted_estimation_rms_um``, ``predicted_noise_rms_um`` (and ``predicted_left_out``),
    the shots' noise given by ``tracker_sigma_um`` (and ``encoder_sigma_um``), else the one the
    calibration recorded; a noise for a geometry without a covariance raises InputError."""

def plan(
    machine: Optional[Geometry] = None,
    *,
    error_model: Optional[ErrorModelName] = None,
    candidates: int = 400,
    count: Optional[int] = None,
    seed: int = 1,
    min: Sequence[float] = (0.9, -0.1, 0.9),
    max: Sequence[float] = (1.9, 0.4, 1.4),
    config: Sequence[int] = (1, 1, 1),
    max_condition: float = 100.0,
    residual: Literal["joint", "cartesian"] = "joint",
    target_um: Optional[float] = None,
    tracker_sigma_um: Optional[float] = None,
    encoder_sigma_um: Optional[float] = None,
) -> Tuple[FloatArray, Dict[str, Any]]:
    """``tau plan``: the chosen poses ``(n, 6)`` and the selection (with its observability);
    ``count`` defaults to 40. With ``target_um``, ``tau plan --target-um``: poses chosen one
    by one until the predicted TCP error RMS over the workspace grid is at most the target,
    for the noise ``tracker_sigma_um`` (default 10) and ``encoder_sigma_um`` (default 1); the
    plan's ``predicted_rms_um``, ``all_candidates_rms_um``, ``grid_poses``, ``indices``,
    ``noise``, ``trace_um`` and ``observability``. A target the candidates cannot reach
    raises PlanningError; ``count`` with ``target_um``, or a target that is not finite and
    positive, InputError."""

def observability(
    poses: Poses,
    *,
    machine: Optional[Geometry] = None,
    error_model: Optional[ErrorModelName] = None,
    residual: Literal["joint", "cartesian"] = "joint",
    units: Units = "m",
) -> Dict[str, Any]:
    """``tau observability --format json``."""

def read_measurements(
    path: PathLike, *, units: Units = "m", machine: Optional[Geometry] = None
) -> FloatArray: ...
def write_measurements(measurements: ArrayLike) -> str: ...
def write_poses(poses: ArrayLike) -> str: ...
