"""A minimal emitter loop, as another renderer would drive luxfield's sampler: uniform numbers
in, photons (origin, direction, power) out, and for any ray of that renderer (here: the
photons themselves, jittered) the light field's radiance and the sampler's pdf back, the two
numbers a renderer with multiple importance sampling needs.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/emitter_loop.py out/maglite.lf.exr out/
"""
import json
import os
import sys

import numpy as np

import luxfield

path = sys.argv[1] if len(sys.argv) > 1 else "out/maglite.lf.exr"
out = sys.argv[2] if len(sys.argv) > 2 else "out"
quick = os.environ.get("LUXFIELD_EXAMPLE_QUICK") == "1"

lf = luxfield.LightField.open(path)
sampler = luxfield.EmissionSampler(lf)
rng = np.random.default_rng(2024)

batch, batches = (10_000, 4) if quick else (100_000, 10)
emitted = np.zeros(3)
for _ in range(batches):
    # 1. The renderer's random numbers -> photons in the luminaire's frame.
    origins, directions, powers = sampler.sample(rng.random((batch, 4)))
    # 2. (The renderer transforms them into its scene and traces them.)
    emitted += powers.sum(axis=0) / (batch * batches)

# 3. Rays the renderer found by other means (here: photons jittered a little) get the light
#    field's radiance and the emission pdf, per m^2 of S and per steradian.
o, d, _ = sampler.sample(rng.random((1000, 4)))
d = d + rng.normal(0, 0.01, d.shape)
d /= np.linalg.norm(d, axis=1, keepdims=True)
L = lf.radiance(o, d)
pdf = sampler.pdf(o, d)
# One-sample estimate of the flux through these rays: L cos / pdf, averaging to the total.
cos = d[:, 2]
estimate = np.where(pdf > 0, L.mean(axis=1) * cos / np.where(pdf > 0, pdf, 1), 0)

result = {
    "light_field": path,
    "photons": batch * batches,
    "emitted_power_W": emitted.tolist(),
    "light_field_flux_W": list(lf.total_flux),
    "flux_from_radiance_over_pdf_W": float(estimate.mean()),
}
print(json.dumps(result, indent=1))
with open(os.path.join(out, "emitter_loop.json"), "w") as f:
    json.dump(result, f, indent=1)
