"""tau.calibrate against `tau calibrate`: the result document byte for byte on the demo's
data for link6 and full (but for what only the CLI knows: the command line it was given and
the files it wrote), the result object against its own document, settings refused with the
CLI's messages, determinism."""

import json
import math
import shutil

import numpy as np
import pytest

import tau


def without_the_cli_only(text):
    """A result document without what only the CLI records: its command line (the inputs'
    `command`, which Python gives as `tau calibrate`) and the files it wrote
    (`deployable`), written back as the CLI writes JSON (two-space indent)."""
    d = json.loads(text)
    d.pop("deployable", None)
    d["inputs"] = [kv for kv in d["inputs"] if kv[0] != "command"]
    return json.dumps(d, indent=2, ensure_ascii=False)


def copy_demo(demo, tmp_path):
    for name in ["measurements.csv", "validation.csv", "true-geometry.json"]:
        shutil.copy(demo / name, tmp_path / name)


@pytest.mark.parametrize("model", ["link6", "full"])
def test_the_result_equals_tau_calibrates_result_json_byte_for_byte(demo, cli, tmp_path, model):
    copy_demo(demo, tmp_path)
    cli.run(
        "calibrate", "--measurements", "measurements.csv", "--validation", "validation.csv",
        "--error-model", model, "--output", "r.json", "--output-geometry", "g.json",
        "--output-frame", "f.json", "--quiet",
    )
    # The CLI names its files as typed; give Python the same relative names.
    import os

    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        c = tau.calibrate("measurements.csv", validation="validation.csv", error_model=model)
    finally:
        os.chdir(here)
    assert without_the_cli_only(c.to_json()) == without_the_cli_only((tmp_path / "r.json").read_text())
    assert dict(json.loads(c.to_json())["inputs"])["command"] == "tau calibrate"
    assert c.geometry_json() == (tmp_path / "g.json").read_text()
    assert c.frame_json() == (tmp_path / "f.json").read_text()


def test_the_result_object_reads_what_its_document_says(demo):
    c = tau.calibrate(demo / "measurements.csv", validation=demo / "validation.csv", error_model="full")
    d = json.loads(c.to_json())
    params = d["parameters"]
    assert c.names == [p["name"] for p in params]
    assert list(c.estimate) == [p["estimate"] for p in params]
    assert list(c.nominal) == [p["nominal"] for p in params]
    for s, p in zip(c.std, params):
        assert (math.isnan(s) and p["std"] is None) or s == p["std"]
    assert c.fixed == [(f["name"], f["reason"]) for f in d["fixed"]]
    assert c.rank == d["rank"] == sum(1 for p in params if not p["fixed"])
    assert c.solver == d["stats"]
    assert c.rms == (d["rms_before"], d["rms_after"])
    r = c.correlation
    free = ~np.isnan(c.std)
    want = np.array([[np.nan if v is None else v for v in row] for row in d["correlation"]])
    np.testing.assert_array_equal(r, want)
    np.testing.assert_allclose(np.diag(r)[free], 1.0, rtol=0, atol=1e-15)
    block = r[np.ix_(free, free)]
    np.testing.assert_allclose(block, block.T, rtol=0, atol=1e-15)
    assert np.isnan(r[~free]).all()
    before, after = c.validation
    assert (before, after) == (d["validation_before"], d["validation_after"])
    assert after["rms_um"] < before["rms_um"]


def test_the_calibrated_machine_validates_as_the_result_says(demo):
    c = tau.calibrate(demo / "measurements.csv", validation=demo / "validation.csv", error_model="link6")
    # The validation set is in the tracker frame: register=True fits it, as the calibration did.
    assert c.calibrated.has_covariance
    v = tau.validate(c.calibrated, demo / "validation.csv", register=True)
    assert v["poses"] == c.validation[1]["poses"]
    assert v["rms_um"] <= c.validation[1]["rms_um"] * 1.01


def test_arrays_calibrate_as_their_files_do(demo):
    ms = tau.read_measurements(demo / "measurements.csv")
    assert ms.shape[1] == 9
    from_file = tau.calibrate(demo / "measurements.csv", error_model="link6")
    from_array = tau.calibrate(ms, error_model="link6")
    assert list(from_file.estimate) == list(from_array.estimate)
    inputs = dict(json.loads(from_array.to_json())["inputs"])
    assert inputs["measurements"] == "numpy array" and "measurements sha256" not in inputs


def test_every_setting_of_the_cli_is_honoured_as_the_cli_honours_it(demo, cli, tmp_path):
    copy_demo(demo, tmp_path)
    (tmp_path / "b.csv").write_text("name,lower,upper\nL1,1.2,1.3\n")
    cli.run(
        "calibrate", "--measurements", "measurements.csv", "--geometry", "true-geometry.json",
        "--error-model", "link6-enc", "--frame", "estimate", "--solver", "hybrid",
        "--residual", "cartesian", "--restarts", "2", "--seed", "5", "--bounds", "b.csv",
        "--bound-half-width-mm", "10", "--tracker-sigma-um", "10", "--encoder-sigma-um", "1",
        "--outliers", "flag", "--prior", "documented", "--output", "r.json", "--quiet",
    )
    import os

    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        c = tau.calibrate(
            "measurements.csv", geometry="true-geometry.json", error_model="link6-enc",
            frame="estimate", solver="hybrid", residual="cartesian", restarts=2, seed=5,
            bounds="b.csv", bound_half_width_mm=10, tracker_sigma_um=10, encoder_sigma_um=1,
            outliers="flag", prior="documented",
        )
    finally:
        os.chdir(here)
    assert without_the_cli_only(c.to_json()) == without_the_cli_only((tmp_path / "r.json").read_text())


def test_the_tracker_mpe_is_the_clis(demo, cli, tmp_path):
    copy_demo(demo, tmp_path)
    cli.run(
        "calibrate", "--measurements", "measurements.csv", "--error-model", "link6",
        "--tracker-mpe", "15um+6um/m", "--output", "r.json", "--quiet",
    )
    c = tau.calibrate(tmp_path / "measurements.csv", error_model="link6", tracker_mpe="15um+6um/m")
    assert json.loads(c.to_json())["noise_estimate"] == json.loads((tmp_path / "r.json").read_text())["noise_estimate"]
    assert list(c.estimate) == [p["estimate"] for p in json.loads((tmp_path / "r.json").read_text())["parameters"]]
    with pytest.raises(tau.InputError) as e:
        tau.calibrate(tmp_path / "measurements.csv", tracker_mpe="15mm")
    assert "does not end in um" in str(e.value)


def test_settings_without_effect_are_refused_with_the_clis_message(demo, cli, tmp_path):
    copy_demo(demo, tmp_path)
    m = str(tmp_path / "measurements.csv")
    cases = [
        (["--seed", "3"], dict(seed=3)),
        (["--encoder-sigma-um", "1"], dict(encoder_sigma_um=1.0)),
        (["--tracker-mpe", "15um", "--tracker-sigma-um", "10"], dict(tracker_mpe="15um", tracker_sigma_um=10.0)),
        (["--tracker-mpe", "15um", "--frame", "machine"], dict(tracker_mpe="15um", frame="machine")),
        (["--solver", "complex", "--outliers", "remove"], dict(solver="complex", outliers="remove")),
        (["--solver", "complex", "--prior", "estimated"], dict(solver="complex", prior="estimated")),
        (["--geometry", "true-geometry.json", "--frame", "machine", "--error-model", "thesis3"], None),
    ]
    for flags, kwargs in cases:
        message = cli.error("calibrate", "--measurements", m, *flags)
        if kwargs is None:
            continue
        with pytest.raises(tau.InputError) as e:
            tau.calibrate(m, **kwargs)
        assert str(e.value) == message
        assert e.value.exit_code == 2


def test_a_malformed_measurement_file_names_file_line_and_value(cli, tmp_path):
    (tmp_path / "m.csv").write_text("x,y,z,q1,q2,q3,c1,c2,c3\n1.4,0.1,abc,0.1,0.2,0.3,1,1,1\n")
    message = cli.error("calibrate", "--measurements", str(tmp_path / "m.csv"))
    with pytest.raises(tau.InputError) as e:
        tau.calibrate(tmp_path / "m.csv")
    assert str(e.value) == message
    with pytest.raises(tau.InputError, match=r"^measurements row 0, column q2: inf is not a finite number$"):
        tau.calibrate(np.array([[1.4, 0.1, 1.1, 0.1, math.inf, 0.3, 1, 1, 1]]))
    with pytest.raises(tau.InputError, match="unknown error model"):
        tau.calibrate(tmp_path / "m.csv", error_model="link7")


def test_too_few_measurements_are_input_and_the_message_is_the_clis(cli, tmp_path, demo):
    lines = (demo / "measurements.csv").read_text().splitlines()
    (tmp_path / "few.csv").write_text("\n".join(lines[:3]) + "\n")
    message = cli.error("calibrate", "--measurements", str(tmp_path / "few.csv"))
    with pytest.raises(tau.TauError) as e:
        tau.calibrate(tmp_path / "few.csv")
    assert str(e.value) == message


def test_calibration_is_deterministic(demo):
    a = tau.calibrate(demo / "measurements.csv", error_model="full", solver="hybrid", restarts=2, seed=1)
    b = tau.calibrate(demo / "measurements.csv", error_model="full", solver="hybrid", restarts=2, seed=1)
    assert a.to_json() == b.to_json()
