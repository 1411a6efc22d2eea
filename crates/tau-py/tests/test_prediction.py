"""tau.plan(target_um=...) against `tau plan --target-um` and tau.validate's predicted RMS
against `tau validate --format json` on a calibrated geometry that carries its covariance."""

import json
import re
import shutil

import pytest

import tau

TARGET = ["--error-model", "link6", "--candidates", "100", "--seed", "3"]


def test_plan_to_a_target_chooses_the_poses_and_figures_tau_plan_target_um_reports(cli, tmp_path):
    r = cli.run("plan", "--target-um", "10", *TARGET, "--output", "p.csv", "--quiet")
    poses, p = tau.plan(error_model="link6", candidates=100, seed=3, target_um=10)
    assert tau.write_poses(poses) == (tmp_path / "p.csv").read_text()
    summary = re.match(
        r"(\d+) of 100 candidates chosen: predicted TCP error RMS over the workspace grid "
        r"\((\d+) poses\) ([0-9.]+) um <= target 10 um \(estimation part; tracker 10 um, "
        r"encoder 1 um; all candidates: ([0-9.]+) um\)\n",
        r.stderr,
    )
    assert summary, r.stderr
    assert int(summary[1]) == len(p["poses"]) == len(p["indices"]) == poses.shape[0]
    assert int(summary[2]) == p["grid_poses"]
    assert summary[3] == f"{p['predicted_rms_um']:.3f}"
    assert summary[4] == f"{p['all_candidates_rms_um']:.3f}"
    assert p["all_candidates_rms_um"] <= p["predicted_rms_um"] <= p["target_um"] == 10
    assert p["trace_um"][-1] == p["predicted_rms_um"]
    assert p["noise"]["tracker"]["sigma"] == 10 * 1e-6  # Noise::from_um: um * 1e-6
    # The plan's observability is the one `tau observability` computes for its poses.
    o = cli.run("observability", "--poses", "p.csv", "--error-model", "link6", "--format", "json")
    assert p["observability"] == json.loads(o.stdout)


def test_plan_to_a_target_takes_the_noise_as_tau_plan_does(cli, tmp_path):
    cli.run(
        "plan", "--target-um", "10", *TARGET, "--tracker-sigma-um", "20", "--encoder-sigma-um",
        "2", "--output", "p.csv", "--quiet",
    )
    poses, p = tau.plan(
        error_model="link6", candidates=100, seed=3, target_um=10, tracker_sigma_um=20,
        encoder_sigma_um=2,
    )
    assert tau.write_poses(poses) == (tmp_path / "p.csv").read_text()
    assert p["noise"]["tracker"]["sigma"] == 20 * 1e-6


def test_an_unreachable_target_raises_planning_error_with_the_clis_message(cli):
    message = cli.error("plan", "--target-um", "0.5", *TARGET, "--quiet")
    with pytest.raises(tau.PlanningError) as e:
        tau.plan(error_model="link6", candidates=100, seed=3, target_um=0.5)
    assert str(e.value) == message
    assert e.value.exit_code == 1


@pytest.mark.parametrize("target", [0.0, -1.0, float("nan"), float("inf")])
def test_a_bad_target_is_input(target, cli):
    assert cli.run("plan", "--target-um", str(target), ok=False).returncode == 2
    with pytest.raises(tau.InputError, match=r"target.*finite and positive"):
        tau.plan(target_um=target)


def test_target_settings_that_cannot_be_used_are_refused():
    with pytest.raises(tau.InputError, match="count and target_um"):
        tau.plan(target_um=10, count=20)
    with pytest.raises(tau.InputError, match="tracker_sigma_um .*needs target_um"):
        tau.plan(tracker_sigma_um=5)
    with pytest.raises(tau.InputError, match="encoder_sigma_um"):
        tau.plan(target_um=10, encoder_sigma_um=-1)


@pytest.fixture(scope="module")
def calibrated(demo, tmp_path_factory):
    """The demo's session calibrated with link6; g.json carries the covariance."""
    from conftest import Cli

    d = tmp_path_factory.mktemp("calibrated")
    for name in ["measurements.csv", "validation.csv", "true-geometry.json"]:
        shutil.copy(demo / name, d / name)
    Cli(d).run(
        "calibrate", "--measurements", "measurements.csv", "--error-model", "link6",
        "--output-geometry", "g.json", "--quiet",
    )
    return d


@pytest.mark.parametrize(
    "flags, kwargs",
    [
        ([], {}),
        (["--tracker-sigma-um", "5", "--encoder-sigma-um", "0.5"],
         {"tracker_sigma_um": 5, "encoder_sigma_um": 0.5}),
        (["--tracker-sigma-um", "0"], {"tracker_sigma_um": 0}),
    ],
)
def test_validate_predicts_the_rms_as_tau_validate_does(calibrated, flags, kwargs):
    from conftest import Cli

    out = Cli(calibrated).run(
        "validate", "--geometry", "g.json", "--measurements", "validation.csv", "--register",
        "--format", "json", *flags,
    ).stdout
    g = tau.Machine.load(calibrated / "g.json")
    assert g.has_covariance
    v = tau.validate(g, calibrated / "validation.csv", register=True, **kwargs)
    assert v == json.loads(out)
    assert v["predicted_rms_um"] == pytest.approx(
        (v["predicted_estimation_rms_um"] ** 2 + v["predicted_noise_rms_um"] ** 2) ** 0.5,
        rel=1e-12,
    )


def test_validate_without_a_covariance_predicts_nothing_and_refuses_a_noise(demo):
    v = tau.validate(demo / "true-geometry.json", demo / "validation.csv", register=True)
    assert "predicted_rms_um" not in v
    with pytest.raises(tau.InputError, match="carries no covariance"):
        tau.validate(
            demo / "true-geometry.json", demo / "validation.csv", register=True,
            tracker_sigma_um=10,
        )
    with pytest.raises(tau.InputError, match="encoder_sigma_um needs tracker_sigma_um"):
        tau.validate(demo / "true-geometry.json", demo / "validation.csv", encoder_sigma_um=1)
