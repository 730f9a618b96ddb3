"""Fixtures of the Python package's tests (ctest runs them with the build tree's package
on PYTHONPATH, TVSIM_SOURCE_DIR the repository and TVSIM_BIN the tvsim command)."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(os.environ.get("TVSIM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SCENES = REPO / "scenes"
FIXTURES = REPO / "tests" / "fixtures"


@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def tvsim_bin():
    b = os.environ.get("TVSIM_BIN")
    if not b:
        pytest.skip("TVSIM_BIN (the tvsim command) is not set")
    return b


def cli(tvsim_bin, *args, cwd=None):
    """Runs the command; returns (exit code, stdout, stderr)."""
    p = subprocess.run([tvsim_bin, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr
