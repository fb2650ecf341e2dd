"""A light field's irradiance at three distances, side by side (matplotlib).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/plot_projections.py out/maglite.lf.exr out/
"""
import os
import sys

import matplotlib

matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import luxfield  # noqa: E402

path = sys.argv[1] if len(sys.argv) > 1 else "out/maglite.lf.exr"
out = sys.argv[2] if len(sys.argv) > 2 else "out"
quick = os.environ.get("LUXFIELD_EXAMPLE_QUICK") == "1"

lf = luxfield.LightField.open(path)
res = 48 if quick else 256
fig, axes = plt.subplots(1, 3, figsize=(12, 4))
for ax, distance in zip(axes, (0.1, 0.25, 0.75)):
    size = 0.1 + 1.2 * distance  # metres; the beam widens with distance
    e = lf.project(distance, size, res)
    y = e @ np.array([0.2126, 0.7152, 0.0722])  # luminance of linear RGB
    h = size / 2 * 1e3
    im = ax.imshow(y, extent=(-h, h, -h, h), cmap="inferno")  # row 0 at the top: +y up
    ax.set_title(f"{distance * 1e3:.0f} mm")
    ax.set_xlabel("x (mm)")
    fig.colorbar(im, ax=ax, label=f"E ({lf.unit})")
axes[0].set_ylabel("y (mm)")
fig.suptitle(os.path.basename(path))
fig.tight_layout()
fig.savefig(os.path.join(out, "projections.png"), dpi=100)
print("wrote", os.path.join(out, "projections.png"))
