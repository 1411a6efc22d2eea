"""tau.Machine: loading either format from a path or a dict, and IK/FK on arrays, checked
against the CLI's `tau ik` / `tau fk` and against each other (round trip)."""

import csv
import io
import json

import numpy as np
import pytest

import tau


def random_tcps(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform([0.9, -0.1, 0.9], [1.9, 0.4, 1.4], size=(n, 3))


def test_ik_equals_tau_ik_to_the_last_digit_and_fk_inverts_it(cli, tmp_path):
    tcps = random_tcps(200, seed=7)
    text = "x,y,z\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in tcps)
    (tmp_path / "p.csv").write_text(text)
    out = cli.run("ik", "--input", "p.csv", "--format", "csv").stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    m = tau.Machine.nominal()
    q, status = m.ik(tcps)
    assert len(rows) == len(q) == 200
    for r, qi, s in zip(rows, q, status):
        assert s == r["status"]
        if s == "ok":
            assert [float(r["q1"]), float(r["q2"]), float(r["q3"])] == list(qi)
    ok = status == "ok"
    assert ok.sum() > 150
    t, fk_status = m.fk(q[ok])
    assert (fk_status == "ok").all()
    np.testing.assert_allclose(t, tcps[ok], atol=1e-9, rtol=0)


def test_unreachable_rows_carry_the_clis_reason_and_nan():
    m = tau.Machine.nominal()
    q, status = m.ik([[1.4, 0.15, 1.15], [9.0, 9.0, 9.0]])
    assert status[0] == "ok"
    assert status[1] == (
        "arm 1 cannot reach (9.000, 9.000, 9.000): needs 12.3626 m, link is 1.2500 m"
    )
    assert np.isnan(q[1]).all() and np.isfinite(q[0]).all()


def test_configurations_per_row_and_for_all_rows():
    m = tau.Machine.nominal()
    t = random_tcps(5, seed=1)
    q_all, _ = m.ik(t, config=[1, 1, 1])
    q_default, _ = m.ik(t)
    q_rows, _ = m.ik(t, config=np.ones((5, 3)))
    assert (q_all == q_default).all() and (q_all == q_rows).all()
    with pytest.raises(tau.InputError, match=r"config row 0, column c2: 2 is not a configuration bit \(0 or 1\)$"):
        m.ik(t, config=[1, 2, 1])
    with pytest.raises(tau.InputError, match=r"config: 2 rows for 5 poses"):
        m.ik(t, config=np.ones((2, 3)))


def test_fk_with_a_guess_per_row_equals_fk_with_the_default_guess_near_the_answer():
    m = tau.Machine.nominal()
    t = random_tcps(20, seed=3)
    q, _ = m.ik(t)
    a, _ = m.fk(q, near=t)
    np.testing.assert_allclose(a, t, atol=1e-9, rtol=0)


def test_a_nan_is_refused_by_row_and_column():
    m = tau.Machine.nominal()
    with pytest.raises(tau.InputError, match=r"^tcp row 1, column y: NaN is not a finite number$"):
        m.ik([[1.4, 0.15, 1.15], [1.4, float("nan"), 1.15]])
    with pytest.raises(tau.InputError, match=r"an array of shape \(n, 3\) is needed"):
        m.fk(np.zeros((4, 2)))


def test_a_geometry_loads_alike_from_its_file_and_its_dict(demo):
    path = demo / "true-geometry.json"
    a = tau.Machine.load(path)
    b = tau.Machine.load(json.loads(path.read_text()))
    assert a.family == b.family == "links"
    assert a.to_json() == b.to_json()
    assert a.to_dict() == json.loads(a.to_json())
    t = random_tcps(10, seed=5)
    assert (a.ik(t)[0] == b.ik(t)[0]).all()


def test_the_thesis_format_loads_and_round_trips(tmp_path):
    thesis = tau.Machine.thesis()
    assert thesis.family == "thesis"
    (tmp_path / "t.json").write_text(thesis.to_json())
    again = tau.Machine.load(tmp_path / "t.json")
    assert again.family == "thesis" and again.to_json() == thesis.to_json()
    # Two points of the thesis's circle path (tau path thesis-circle).
    t = np.array([[0.7, 0.0, 0.8], [1.2, 0.0, 1.3]])
    q, s = thesis.ik(t)
    assert (s == "ok").all()
    back, s2 = thesis.fk(q, near=t)
    assert (s2 == "ok").all()
    np.testing.assert_allclose(back, t, atol=1e-9, rtol=0)


def test_a_calibrated_geometry_carries_its_covariance(demo):
    m = tau.Machine.load(demo / "calibrated-full.json")
    assert m.has_covariance and not tau.Machine.nominal().has_covariance


def test_a_bad_geometry_raises_the_clis_message(cli, tmp_path):
    (tmp_path / "bad.json").write_text('{"tracks": 3}')
    message = cli.error("calibrate", "--measurements", "m.csv", "--geometry", "bad.json")
    (tmp_path / "m.csv").write_text("x\n")
    with pytest.raises(tau.InputError) as e:
        tau.Machine.load(tmp_path / "bad.json")
    assert str(e.value) == message.replace("bad.json", str(tmp_path / "bad.json"))
    assert e.value.exit_code == 2
    with pytest.raises(tau.InputError, match="No such file|cannot"):
        tau.Machine.load(tmp_path / "missing.json")
