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

# 3. The light field's radiance and the emission pdf (per m^2 of S and per steradian) for rays the
#    renderer holds. Over rays drawn from that pdf, L cos / pdf is an unbiased estimate of the
#    flux (importance sampling): the loop's own check. On the non-negative field (the default)
#    the sampler is exact, so it is the flux on every ray and its standard error is rounding
#    (1e-24 W for the demo's Mag-Lite, whose flux is 2.27e-6 W).
n = 10000 if os.environ.get("LUXFIELD_EXAMPLE_QUICK") else 200000
o, d, _ = sampler.sample(rng.random((n, 4)))
L = lf.radiance(o, d)
pdf = sampler.pdf(o, d)
cos = d[:, 2]
estimate = np.where(pdf > 0, L.mean(axis=1) * cos / np.where(pdf > 0, pdf, 1), 0)
# Rays found by other means (here: photons jittered a little) are asked the same way; their
# L cos / pdf does not average to the flux, as they were not drawn from the pdf.
dj = d + rng.normal(0, 0.01, d.shape)
dj /= np.linalg.norm(dj, axis=1, keepdims=True)
jittered_radiance, jittered_pdf = lf.radiance(o, dj), sampler.pdf(o, dj)

result = {
    "light_field": path,
    "photons": batch * batches,
    "emitted_power_W": emitted.tolist(),
    "light_field_flux_W": list(lf.total_flux),
    "light_field_flux_mean_W": float(np.mean(lf.total_flux)),
    "flux_from_radiance_over_pdf_W": float(estimate.mean()),
    "its_standard_error_W": float(estimate.std() / np.sqrt(n)),
    "jittered_rays_with_light": int(np.count_nonzero(jittered_pdf > 0)),
}
print(json.dumps(result, indent=1))
with open(os.path.join(out, "emitter_loop.json"), "w") as f:
    json.dump(result, f, indent=1)
