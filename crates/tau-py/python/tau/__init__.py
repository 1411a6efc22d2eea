"""tau: kinematics and calibration of a Gantry-Tau parallel kinematic machine.

The library layer of tau on numpy arrays and files: load a geometry (either format, from a
path or a dict), inverse and forward kinematics on ``(n, 3)`` arrays, simulate measurements,
plan poses, observability, calibrate with every error model and option of ``tau calibrate``,
validate. Errors raise :class:`TauError` subclasses with the CLI's messages.
"""

from ._tau import (
    ERROR_MODELS,
    CalibrationError,
    Calibration,
    InputError,
    JobError,
    Machine,
    PlanningError,
    ReachError,
    TauError,
    __version__,
    calibrate,
    observability,
    plan,
    read_measurements,
    simulate,
    validate,
    write_measurements,
    write_poses,
)

__all__ = [
    "ERROR_MODELS",
    "Calibration",
    "CalibrationError",
    "InputError",
    "JobError",
    "Machine",
    "PlanningError",
    "ReachError",
    "TauError",
    "__version__",
    "calibrate",
    "observability",
    "plan",
    "read_measurements",
    "simulate",
    "validate",
    "write_measurements",
    "write_poses",
]
