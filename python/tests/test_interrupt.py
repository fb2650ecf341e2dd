"""Ctrl-C stops a long call (the GIL is released, the progress loops ask Python for signals)
with KeyboardInterrupt, and leaves no half-written output."""
import os
import signal
import subprocess
import sys
import time

SCRIPT = """
import luxfield, sys
print("started", flush=True)
luxfield.simulate(luminaire="maglite", views=(15, 15), dual_width="20mm", snap_pitch=True, accuracy=0.0005,
                  max_photons=1 << 36, integrator="forward", out=sys.argv[1])
print("finished", flush=True)
"""


def test_ctrl_c_stops_a_long_simulation(tmp_path):
    out = tmp_path / "long.lf.exr"
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=dict(os.environ))
    assert p.stdout.readline().strip() == "started"
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    start = time.monotonic()
    try:
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert time.monotonic() - start < 30, "the interrupt took effect late"
    assert p.returncode != 0
    assert "KeyboardInterrupt" in err, err
    assert not out.exists()
    assert not [f for f in tmp_path.iterdir() if f.name.startswith("long")], list(tmp_path.iterdir())
