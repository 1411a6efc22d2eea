"""tau.simulate, tau.plan, tau.observability, tau.validate and the measurement files, each
against the CLI command that calls the same library function."""

import json

import numpy as np
import pytest

import tau


def test_simulate_writes_what_tau_simulate_writes(demo, cli):
    poses = demo / "poses.csv"
    geometry = demo / "true-geometry.json"
    out = cli.run(
        "simulate", "--geometry", str(geometry), "--poses", str(poses), "--seed", "4",
        "--tracker-sigma-um", "5", "--encoder-sigma-um", "0.5",
    ).stdout
    ms = tau.simulate(poses, truth=geometry, seed=4, tracker_sigma_um=5, encoder_sigma_um=0.5)
    assert tau.write_measurements(ms) == out
    assert ms.shape == (len(out.splitlines()) - 1, 9)


def test_simulate_without_noise_measures_the_forward_kinematics():
    m = tau.Machine.nominal()
    t = np.array([[1.4, 0.15, 1.15], [1.2, 0.0, 1.0]])
    ms = tau.simulate(t, tracker_sigma_um=0, encoder_sigma_um=0)
    np.testing.assert_array_equal(ms[:, :3], t)
    q, _ = m.ik(t)
    np.testing.assert_array_equal(ms[:, 3:6], q)
    np.testing.assert_array_equal(ms[:, 6:], 1.0)


def test_an_unreachable_pose_raises_reach_error_with_the_clis_message(cli, tmp_path):
    (tmp_path / "p.csv").write_text("x,y,z\n1.4,0.15,1.15\n9,9,9\n")
    message = cli.error("simulate", "--poses", str(tmp_path / "p.csv"))
    with pytest.raises(tau.ReachError) as e:
        tau.simulate(tmp_path / "p.csv")
    assert str(e.value) == message
    assert e.value.exit_code == 1 and isinstance(e.value, tau.JobError)


def test_plan_chooses_the_poses_tau_plan_writes(cli):
    out = cli.run(
        "plan", "--error-model", "link6", "--candidates", "60", "--count", "12", "--seed", "3",
        "--quiet",
    ).stdout
    poses, selection = tau.plan(error_model="link6", candidates=60, count=12, seed=3)
    assert tau.write_poses(poses) == out
    assert poses.shape == (12, 6)
    assert selection["observability"]["poses"] == 12


def test_observability_equals_tau_observability(demo, cli):
    out = cli.run(
        "observability", "--poses", str(demo / "poses.csv"), "--error-model", "full",
        "--format", "json",
    ).stdout
    o = tau.observability(demo / "poses.csv", error_model="full")
    assert o == json.loads(out)
    assert o["rank"] + len(o["fixed"]) == 60


def test_validate_equals_tau_validate(demo, cli):
    out = cli.run(
        "validate", "--geometry", str(demo / "true-geometry.json"), "--measurements",
        str(demo / "validation.csv"), "--register", "--format", "json",
    ).stdout
    v = tau.validate(demo / "true-geometry.json", demo / "validation.csv", register=True)
    want = json.loads(out)
    assert v == {k: want[k] for k in v}
    assert v["registration"] == want["registration"]


def test_measurements_round_trip_through_their_csv(demo, tmp_path):
    ms = tau.read_measurements(demo / "validation.csv")
    (tmp_path / "m.csv").write_text(tau.write_measurements(ms))
    np.testing.assert_array_equal(tau.read_measurements(tmp_path / "m.csv"), ms)


def test_millimetres_are_read_as_declared_and_metres_declared_mm_refused(demo, tmp_path, cli):
    ms = tau.read_measurements(demo / "validation.csv")
    mm = ms.copy()
    mm[:, :6] *= 1000
    (tmp_path / "mm.csv").write_text(tau.write_measurements(mm))
    np.testing.assert_allclose(tau.read_measurements(tmp_path / "mm.csv", units="mm"), ms, rtol=1e-15)
    message = cli.error("validate", "--measurements", str(demo / "validation.csv"), "--units", "mm")
    with pytest.raises(tau.InputError) as e:
        tau.validate(tau.Machine.nominal(), demo / "validation.csv", units="mm")
    assert str(e.value) == message.replace("--units", "units")


def test_bad_planning_input_is_input_and_a_bad_region_names_its_corner():
    with pytest.raises(tau.InputError, match="candidates"):
        tau.plan(candidates=10, count=20)
    with pytest.raises(tau.InputError, match=r"^min: "):
        tau.plan(min=[900, -100, 900], max=[1900, 400, 1400])


def test_the_error_models_are_the_librarys_and_the_stubs(demo):
    # tau.ERROR_MODELS comes from tau_error::ErrorModelKind::ALL; the stub's literal must match.
    from conftest import REPO

    stub = (REPO / "crates/tau-py/python/tau/__init__.pyi").read_text()
    line = next(l for l in stub.splitlines() if l.startswith("ErrorModelName = Literal["))
    assert tuple(line.split('"')[1::2]) == tau.ERROR_MODELS
    assert tau.ERROR_MODELS == ("thesis3", "arm3", "link6", "link6-enc", "full")
    for name in tau.ERROR_MODELS:
        if name == "thesis3":
            continue  # the thesis machine's model: refused on the 6-link poses below
        o = tau.observability(demo / "poses.csv", error_model=name)
        assert o["rank"] > 0
    with pytest.raises(tau.InputError, match="expected one of thesis3, arm3, link6, link6-enc, full"):
        tau.observability(demo / "poses.csv", error_model="link7")
