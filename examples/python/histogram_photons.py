"""Emit 1 M photons from a light field and histogram where they land on a plane, against the
light field's own projection there: the sampler and the reconstruction agree.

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

lf = luxfield.LightField.open(path)
sampler = luxfield.EmissionSampler(lf)
origins, directions, powers = sampler.sample(np.random.default_rng(1).random((n, 4)))

distance, size, res = 0.25, 0.4, 40  # the plane z = 250 mm, 400 mm square
t = (distance - origins[:, 2]) / directions[:, 2]
hit = origins + directions * t[:, None]
edges = np.linspace(-size / 2, size / 2, res + 1)
power = powers.mean(axis=1) / n  # W per photon (mean of RGB)
counts, _, _ = np.histogram2d(hit[:, 1], hit[:, 0], bins=(edges, edges), weights=power)
photons = counts[::-1] / (size / res) ** 2  # W/m^2, row 0 at the top (+y)
projected = lf.project(distance, size, res).mean(axis=2)

err = np.sqrt(((photons - projected) ** 2).sum() / (projected ** 2).sum())
print(f"{n} photons against the projection at {distance * 1e3:.0f} mm: relative RMSE {100 * err:.1f} %")
fig, axes = plt.subplots(1, 2, figsize=(9, 4))
vmax = projected.max()
for ax, img, title in zip(axes, (photons, projected), ("photons", "projection")):
    ax.imshow(img, vmin=0, vmax=vmax, cmap="inferno")
    ax.set_title(title)
fig.suptitle(f"{os.path.basename(path)}: {100 * err:.1f} % apart")
fig.savefig(os.path.join(out, "photon_histogram.png"), dpi=100)
