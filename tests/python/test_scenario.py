# A scenario run from Python gives the CLI's summary and time series; a scenario built in Python runs; a run
# folder reads back.
import csv
import json
import math
import subprocess

import numpy as np
import pytest

import riskspace as rs
from conftest import CLI, SOURCE_DIR, translation

# Short enough for the tests: the demo's first second at 4 kHz.
OVERRIDES = {"duration": "1.0", "rates.control": "4000"}
# What depends on the machine (timings), not on the run.
MACHINE = {"wall_time_s", "realtime_factor", "cycle_time_us"}


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(k in MACHINE or same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    if not CLI:
        pytest.skip("the command line program is not built")
    out = tmp_path_factory.mktemp("cli") / "demo"
    args = [CLI, "run", str(SOURCE_DIR / "scenarios/demo.yaml"), "-o", str(out), "-q"]
    for k, v in OVERRIDES.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True)
    return out


def test_summary_and_series_match_the_cli(cli_run):
    result = rs.run_scenario(str(SOURCE_DIR / "scenarios/demo.yaml"), OVERRIDES)
    cli_summary = json.loads((cli_run / "summary.json").read_text())
    assert cli_summary["control_cycles"] >= 4000  # 1 s at 4 kHz: the overrides took
    assert same(result.summary, cli_summary), (result.summary, cli_summary)
    with open(cli_run / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(result.series.keys()) == header
    assert len(body) == len(result.series["t"])
    for i, name in enumerate(header):
        column = [r[i] for r in body]
        if name in ("status", "region"):
            assert result.series[name] == column
        else:
            # The file holds 9 significant digits.
            np.testing.assert_allclose(result.series[name], np.array(column, dtype=float), rtol=1e-8, atol=1e-300, err_msg=name)
    assert result.array().shape == (len(body), len(header) - 2)


def test_run_folder_reads_back(cli_run):
    folder = rs.read_run_folder(str(cli_run))
    assert same(folder["summary"], json.loads((cli_run / "summary.json").read_text()))
    run = json.loads((cli_run / "run.json").read_text())
    assert folder["run"]["dof_names"] == run["dof_names"]
    assert [p["name"] for p in folder["run"]["pairs"]] == [p["name"] for p in run["pairs"]]
    with open(cli_run / "timeseries.csv") as f:
        assert len(folder["series"]["t"]) == sum(1 for _ in f) - 1
    np.testing.assert_allclose(folder["series"]["t"], rs.run_scenario(str(SOURCE_DIR / "scenarios/demo.yaml"), OVERRIDES).series["t"], rtol=1e-8)


def test_bad_run_folder(tmp_path):
    with pytest.raises(rs.InputError):
        rs.read_run_folder(str(tmp_path))


def test_scenario_built_in_python(ur5e):
    config = rs.SimulationConfig(ur5e)
    config.duration = 1.5
    config.rates.control = 2000
    config.avoidance = "vic"
    config.nominal.kind = "joint_impedance"
    config.nominal.joint = rs.JointImpedance.critical(ur5e.dof, 4.0)
    # A ball flies at the elbow along a straight path.
    path = rs.Trajectory(np.array([[-0.8, 0.13, 0.62], [0.5, 0.13, 0.62]]), [0.0, 1.5], "rest_to_rest")
    config.add_body(rs.EnvironmentBody("ball", rs.Sphere(np.zeros(3), 0.05)), rs.BodyScript(path))
    with_avoidance = rs.simulate(config)
    config.avoidance = "none"
    without = rs.simulate(config)
    assert with_avoidance.summary["controller"] == "vic" and without.summary["controller"] == "none"
    # Without avoidance the ball passes through the arm; with it the arm gets out of the way.
    assert without.summary["environment_contact"]["events"] > 0
    assert with_avoidance.summary["environment_contact"]["events"] == 0
    assert with_avoidance.summary["min_distance_m"] > 0
    assert "ball_ax" in with_avoidance.series
    pairs = with_avoidance.pairs
    assert pairs is not None and len(pairs["t"]) > 0 and pairs["point_a"].shape == (len(pairs["t"]), 3)
    names = set(with_avoidance.pair_names[i] for i in pairs["pair"])
    assert any("ball" in n for n in names)


def test_recorded_person_in_python(ur5e):
    rec = rs.read_recording(str(SOURCE_DIR / "data/humans/kinect2_reach_toward_sensor.csv"))
    options = rs.HumanTrackOptions()
    options.placement.sensor = translation([1.8, 0.0, 0.0])
    track = rs.HumanTrack(rec, options)
    config = rs.SimulationConfig(ur5e)
    config.duration = 0.5
    config.rates.control = 2000
    config.nominal.joint = rs.JointImpedance.critical(ur5e.dof, 4.0)
    person = config.add_person("alice", track)
    assert len(person.bodies) == len(track.segments) and config.num_people == 1
    result = rs.simulate(config)
    assert result.summary["human_frames_used"] > 0
    assert f"alice/{track.segments[0].segment}_ax" in result.series
