"""Emit 1 M photons from a light field and histogram where they land on a plane, against the
light field's own projection there. The light field is read as every consumer reads it, its
non-negative field (docs/METHOD.md section 3.1): the photons a renderer gets are then the
projection up to their own noise, also for a measurement with negative coefficients (the demo's
Mag-Lite: 4.4 % of them). The same photons from the paper's clamped reading are shown beside:
they differ from the projection by what the clamp moves.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/histogram_photons.py out/maglite.lf.exr out/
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
n = 200_000 if quick else 1_000_000

lf = luxfield.LightField.open(path)  # reconstruction="nonnegative", the default
clamped = luxfield.LightField.open(path, reconstruction="clamped")
u = np.random.default_rng(1).random((n, 4))
distance, size, res = 0.25, 0.4, 40  # the plane z = 250 mm, 400 mm square
edges = np.linspace(-size / 2, size / 2, res + 1)


def histogram(field):
    origins, directions, powers = luxfield.EmissionSampler(field).sample(u)
    t = (distance - origins[:, 2]) / directions[:, 2]
    hit = origins + directions * t[:, None]
    counts, _, _ = np.histogram2d(hit[:, 1], hit[:, 0], bins=(edges, edges), weights=powers.mean(axis=1) / n)
    return counts[::-1] / (size / res) ** 2  # W/m^2, row 0 at the top (+y)


photons, photons_clamped = histogram(lf), histogram(clamped)
projected = lf.project(distance, size, res).mean(axis=2)


def rmse(a):
    return np.sqrt(((a - projected) ** 2).sum() / (projected ** 2).sum())


print(f"{n} photons against the projection at {distance * 1e3:.0f} mm: relative RMSE "
      f"{100 * rmse(photons):.1f} % (non-negative field), {100 * rmse(photons_clamped):.1f} % (clamped, the paper)")
fig, axes = plt.subplots(1, 3, figsize=(13, 4))
vmax = projected.max()
for ax, img, title in zip(axes, (photons, photons_clamped, projected),
                          (f"photons ({100 * rmse(photons):.1f} %)", f"photons of the clamp ({100 * rmse(photons_clamped):.1f} %)",
                           "projection")):
    ax.imshow(np.maximum(img, 0), vmin=0, vmax=vmax, cmap="inferno")
    ax.set_title(title)
fig.suptitle(f"{os.path.basename(path)} at {distance * 1e3:.0f} mm")
fig.savefig(os.path.join(out, "photon_histogram.png"), dpi=100)
