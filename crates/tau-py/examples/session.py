"""A calibration study in Python, notebook style: simulate a machine with errors, plan poses,
calibrate, validate, and plot the validation errors (with matplotlib if it is installed).

    python crates/tau-py/examples/session.py [OUT_DIR]

Writes measurements.csv, result.json (what `tau calibrate --output` writes), calibrated.json
and, with matplotlib, validation.png into OUT_DIR (default tau-session).
"""

import json
import pathlib
import sys

import numpy as np

import tau

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "tau-session")
out.mkdir(exist_ok=True)

# 1. The "true" machine: the nominal geometry with link errors of a few millimetres.
nominal = tau.Machine.nominal()
geometry = nominal.to_dict()
for link, error_m in zip(geometry["links"], [1.5e-3, -0.8e-3, 2.0e-3, 0.4e-3, -1.2e-3, 0.9e-3]):
    link["length"] += error_m
truth = tau.Machine.load(geometry)

# 2. Plan 30 calibration poses for the link6 model, and 20 random validation poses.
poses, selection = tau.plan(error_model="link6", candidates=300, count=30, seed=1)
print(f"planned {len(poses)} poses, O1 = {selection['observability']['o1']:.3e}")
rng = np.random.default_rng(2)
validation_poses = rng.uniform([1.0, 0.0, 1.0], [1.8, 0.3, 1.3], size=(20, 3))

# 3. Measure both sets on the true machine (tracker 10 um, encoders 1 um), in the machine frame.
measurements = tau.simulate(poses, truth=truth, seed=3)
validation = tau.simulate(validation_poses, truth=truth, seed=4)
(out / "measurements.csv").write_text(tau.write_measurements(measurements))

# 4. Calibrate and validate.
result = tau.calibrate(measurements, validation=validation, error_model="link6", frame="machine")
print(result)
for name, estimate, std in zip(result.names, result.estimate, result.std):
    print(f"  {name:8s} {estimate:.6f} m  +- {std * 1e6:.1f} um")
before, after = result.validation
print(f"validation RMS: nominal {before['rms_um']:.1f} um -> calibrated {after['rms_um']:.1f} um")
(out / "result.json").write_text(result.to_json())
(out / "calibrated.json").write_text(result.geometry_json())

# 5. Plot the validation errors per pose, if matplotlib is installed.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for label, report in [("nominal", before), ("calibrated", after)]:
        errors = np.linalg.norm(np.array(report["per_pose_um"]), axis=1)
        ax.plot(errors, "o-", label=f"{label} (RMS {report['rms_um']:.1f} um)")
    ax.set_xlabel("validation pose")
    ax.set_ylabel("TCP error (um)")
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "validation.png", dpi=100)
    print(f"plot: {out / 'validation.png'}")
print(json.dumps({"rank": result.rank, "fixed": result.fixed}))
