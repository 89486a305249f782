# examples/python/: the twins of the C++ examples, and the run-folder analysis script on a run of the CLI.
import os
import subprocess
import sys

import pytest

from conftest import CLI, SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run(*args, **kwargs):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, env=env, **kwargs)


def test_quickstart():
    out = run(EXAMPLES / "01_quickstart.py")
    assert out.returncode == 0, out.stderr
    assert "flange at" in out.stdout


def test_virtual_impedance():
    out = run(EXAMPLES / "02_virtual_impedance.py")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "closest approach" in out.stdout


def test_convert_recording(tmp_path):
    converted = tmp_path / "converted.csv"
    out = run(EXAMPLES / "03_convert_recording.py", SOURCE_DIR / "data/humans/openpose_table_assembly.txt", "--rate", "30", "-o", converted)
    assert out.returncode == 0, out.stderr
    assert "openpose3d: 1544 frames" in out.stderr
    back = run(EXAMPLES / "03_convert_recording.py", converted, "-o", tmp_path / "readback.csv")
    assert back.returncode == 0, back.stderr
    assert "riskspace_csv: 1544 frames, 51.433 s, nominal 30.000 Hz" in back.stderr
    bad = run(EXAMPLES / "03_convert_recording.py", tmp_path / "missing.csv")
    assert bad.returncode == 2 and "error:" in bad.stderr


@pytest.mark.skipif(not CLI, reason="the command line program is not built")
def test_plot_run(tmp_path):
    folder = tmp_path / "demo"
    subprocess.run([CLI, "run", str(SOURCE_DIR / "scenarios/demo.yaml"), "-o", str(folder), "-q", "--set", "duration=2",
                    "--set", "rates.control=4000"], check=True)
    figures = tmp_path / "figures"
    out = run(EXAMPLES / "plot_run.py", folder, figures)
    assert out.returncode == 0, out.stderr
    for name in ["distance_risk.png", "regions.png", "joints.png", "tool.png"]:
        png = figures / name
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000, name
