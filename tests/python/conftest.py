# Shared set-up of the Python tests (run by ctest: label python; PYTHONPATH names the build's module folder).
import os
import pathlib

import numpy as np
import pytest

import riskspace as rs

SOURCE_DIR = pathlib.Path(os.environ.get("RISKSPACE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("RISKSPACE_CLI", "")


@pytest.fixture(scope="session")
def ur5e():
    return rs.load_robot("ur5e")


def ball_scene(radius=0.05):
    scene = rs.Scene()
    scene.add(rs.EnvironmentBody("ball", rs.Sphere(np.zeros(3), radius)))
    return scene


def translation(p):
    T = np.eye(4)
    T[:3, 3] = p
    return T
