# The GIL is released while a simulation (and an MCAP export) runs: another Python thread keeps running;
# export_mcap writes what `riskspace export` writes.
import subprocess
import threading
import time

import pytest

import riskspace as rs
from conftest import CLI, SOURCE_DIR


def largest_gap_while(work):
    """Runs work() in a thread while this thread records the time as often as it can; returns the largest
    gap between two records while work ran, and how long it ran."""
    stamps = []
    window = {}
    done = threading.Event()

    def worker():
        window["start"] = time.perf_counter()
        work()
        window["end"] = time.perf_counter()
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
    t.join()
    start, end = window["start"], window["end"]
    inside = [start] + [s for s in stamps if start <= s <= end] + [end]
    return max(b - a for a, b in zip(inside, inside[1:])), end - start


def test_another_thread_runs_while_a_simulation_runs():
    config = rs.load_scenario(str(SOURCE_DIR / "scenarios/demo.yaml"), {"duration": "3"})
    gap, took = largest_gap_while(lambda: rs.simulate(config))
    assert took > 0.2, f"the simulation took {took:.3f} s, too short to tell"
    # Held, the GIL would stop this thread for the whole simulation (gap = took); released, it only waits for
    # the interpreter's switch interval and the scheduler.
    assert gap < 0.5 * took, f"the other thread stood still {gap:.3f} s of the simulation's {took:.3f} s"


def test_export_mcap_writes_what_the_cli_writes(tmp_path):
    if not CLI:
        pytest.skip("RISKSPACE_CLI not set")
    run = tmp_path / "run"
    subprocess.run([CLI, "run", str(SOURCE_DIR / "scenarios/demo.yaml"), "--set", "duration=1", "-q", "-o", str(run)], check=True)
    r = rs.export_mcap(str(run), str(tmp_path / "py.mcap"))
    subprocess.run([CLI, "export", str(run), "--mcap", str(tmp_path / "cli.mcap"), "-q"], check=True, capture_output=True)
    assert (tmp_path / "py.mcap").read_bytes() == (tmp_path / "cli.mcap").read_bytes()
    rows = len(rs.read_run_folder(str(run))["series"]["t"])
    assert r["rows"] == rows
    assert r["topics"]["/robot/bodies"] == {"schema": "foxglove.SceneUpdate", "messages": r["scene_rows"]}
    assert r["topics"]["/series/distance"]["messages"] == rows
    assert r["scene_rows"] == (rows - 1) // 4 + 1 + (1 if (rows - 1) % 4 else 0)  # 200 Hz log, 50 Hz scene
    every = rs.export_mcap(str(run), str(tmp_path / "every.mcap"), scene_rate=0)
    assert every["topics"]["/robot/bodies"]["messages"] == rows
    assert r["topics"]["/summary"]["messages"] == 1
    assert r["bytes"] == (tmp_path / "py.mcap").stat().st_size
    assert r["messages"] == sum(t["messages"] for t in r["topics"].values())


def test_export_mcap_of_no_run_folder_is_an_input_error(tmp_path):
    with pytest.raises(rs.InputError):
        rs.export_mcap(str(tmp_path / "nothing"), str(tmp_path / "x.mcap"))
