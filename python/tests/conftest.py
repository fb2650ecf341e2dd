"""Shared fixtures: the CLI binary (the reference every binding is held against) and a small
synthetic light field written by it."""
import json
import os
import subprocess

import pytest

BIN = os.environ.get("LUXFIELD_BIN", "build/bin/luxfield")
SOURCE = os.environ.get("LUXFIELD_SOURCE", ".")
DATA = os.path.join(SOURCE, "tests", "data")


def cli(*args, check=True):
    """Runs the luxfield binary; returns (returncode, stdout, stderr)."""
    r = subprocess.run([BIN, "--quiet", *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"luxfield {' '.join(map(str, args))} failed: {r.stderr}")
    return r.returncode, r.stdout, r.stderr


def cli_json(*args):
    return json.loads(cli(*args)[1])


@pytest.fixture(scope="session")
def synth_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("lf") / "beam.lf.exr"
    cli("synth", "--views", "5x5", "--window", "24x24", "--spacing", "1mm", "--pitch", "0.5mm", "--out", path)
    return str(path)
