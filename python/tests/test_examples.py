"""The examples in examples/python run headless (small sizes through LUXFIELD_EXAMPLE_QUICK)."""
import os
import subprocess
import sys

import pytest

from conftest import SOURCE

EXAMPLES = os.path.join(SOURCE, "examples", "python")


@pytest.mark.parametrize("script", sorted(f for f in os.listdir(EXAMPLES) if f.endswith(".py")))
def test_example_runs(script, synth_path, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", LUXFIELD_EXAMPLE_QUICK="1")
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), synth_path, str(tmp_path)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert any(tmp_path.iterdir()), "the example writes its figure"
