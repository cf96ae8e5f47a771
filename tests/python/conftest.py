"""Shared fixtures of the Python tests: the repository, the CLI, Panda.

Run from the repository root after a build:
    PYTHONPATH=build/python python3 -m pytest -q tests/python
"""
import json
import os
import pathlib
import subprocess

import pytest

import innik

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("INNIK_BUILD_DIR", ROOT / "build"))
PANDA_URDF = str(ROOT / "robots" / "panda.urdf")
PANDA_MODEL = str(ROOT / "models" / "panda-conditional.innik")


@pytest.fixture(scope="session")
def panda():
    return innik.load_urdf(PANDA_URDF)


def run_cli(*args):
    """The innik CLI's JSON answer to args (skips when the CLI is not built)."""
    cli = BUILD / "apps" / "innik"
    if not cli.exists():
        pytest.skip(f"{cli} not built")
    out = subprocess.run([str(cli), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)
