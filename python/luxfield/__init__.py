"""luxfield from Python: measured light fields, their importance sampler and the lighting
industry's formats as numpy arrays, and every command of the CLI as a function.

    import luxfield
    lf = luxfield.LightField.open("out/maglite.lf.exr")
    img = lf.project(0.75, 1.2, 256)            # (H, W, 3) W/m^2, row 0 at the top
    o, d, p = luxfield.EmissionSampler(lf).sample(numpy.random.rand(100000, 4))

Lengths are floats in metres or strings with their unit ("30mm"). Errors raise luxfield.Error
(a ValueError) with the CLI's message. Progress bars are off (set_quiet(False) turns them on).
docs/PYTHON.md.
"""

from __future__ import annotations

import json
import os
from typing import Any

from ._core import (  # noqa: F401
    EmissionSampler,
    Error,
    LightField,
    Luminaire,
    luminaire,
    luminaire_names,
    read_ies,
    read_ldt,
    read_image,
    read_tm25,
    run,
    set_quiet,
    set_threads,
    write_ies,
    write_ldt,
    write_tm25,
)
from . import _core

__all__ = [
    "EmissionSampler", "Error", "LightField", "Luminaire", "luminaire", "luminaire_names", "read_ies", "read_ldt",
    "read_image", "read_tm25", "run", "set_quiet", "set_threads", "write_ies", "write_ldt", "write_tm25", "command",
    "simulate", "process", "calibrate", "render", "project",
]

_options_cache: dict[str, dict[str, tuple]] = {}


def _options(name: str) -> dict[str, tuple]:
    if name not in _options_cache:
        _options_cache[name] = {o[0]: o for o in _core._options(name)}
    return _options_cache[name]


def _format(value: Any, kind: str) -> str:
    """A value as the CLI reads it; kind is the option's type: LENGTH, LENGTHxLENGTH or other."""
    if isinstance(value, str):
        return value
    length = kind.startswith("LENGTH")
    if isinstance(value, (tuple, list)):
        return "x".join(_format(v, kind) for v in value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) or (length and isinstance(value, int)):
        return f"{value!r}m" if length else repr(value)
    return str(value)


def command(name: str, *positionals: Any, **options: Any) -> None:
    """Runs `luxfield NAME POSITIONALS --OPTIONS` in this process.

    Keyword arguments are the command's options with '_' for '-' (dual_width="5mm" is
    --dual-width 5mm). True adds a flag, False and None leave it out; a length may be a float of
    metres; a pair becomes "AxB" (views=(9, 9), size=(1.2, 0.8)); a list repeats a repeatable
    option; params={"focus-offset": "1mm"} is --param focus-offset=1mm.
    """
    known = _options(name)
    if not known:
        raise Error(f"{name}: not a luxfield command (luxfield --help lists them)")
    args = [name] + [str(p) for p in positionals]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if key == "params":
            for k, v in dict(value).items():
                args += ["--param", f"{k}={_format(v, '')}"]
            continue
        if flag not in known:
            raise Error(f"{name}: unknown option {flag} (luxfield {name} --help lists them)")
        option = known[flag]
        is_flag, repeatable, kind = option[1], option[4], option[5]
        if value is None or value is False and is_flag:
            continue
        if is_flag:
            args.append(flag)
        elif repeatable and isinstance(value, list):
            args.append(flag)
            args += [_format(v, kind) for v in value]
        else:
            args += [flag, _format(value, kind)]
    run(args)


def simulate(**options: Any) -> LightField:
    """Measures a virtual luminaire as setup A or B would (`luxfield simulate`, in this process):
    the command's options as keywords (dual_width="20mm", views=(9, 9), sensor_res=(30, 20)),
    luminaire a name or a Luminaire, params a dict of its parameters. Returns the LightField;
    out="m.lf.exr" also writes it. The camera simulator and the error budget: command("simulate", ...)."""
    return _core.simulate(**options)


def process(capture: str, **options: Any) -> LightField:
    """A capture folder (docs/CAPTURE.md) into a light field, in memory (`luxfield process`):
    response, weighting, median, supersample, snap_pitch, resolution, accept_warnings, out.
    --resume and --stop-after: command("process", ...)."""
    return _core.process(capture, **options)


def calibrate(capture: str, reference: str, out: str, **options: Any) -> dict:
    """`luxfield calibrate CAPTURE --reference REFERENCE --out OUT` (docs/CAPTURE.md 4b): writes the
    calibrated capture folder OUT and returns its capture.json's `calibration` record (the gain,
    per channel, the pixels used)."""
    command("calibrate", capture, reference=reference, out=out, **options)
    with open(os.path.join(str(out), "capture.json"), encoding="utf-8") as f:
        return json.load(f)["calibration"]


def render(scene: str, **options: Any):
    """Renders a scene (docs/SCENE.md, `luxfield render`): integrator, spp, max_depth, seed, seeds,
    res, far_field and the photon map's photons, global_photons, caustic_photons, k, radius,
    gather, direct, kernel, photon_numbers; out also writes the EXR. Returns the linear radiance
    (H, W, 3), row 0 at the top."""
    return _core.render(scene, **options)


def project(file: str, distance: Any, size: Any, res: Any = 256, method: str = "exact", centre: Any = None,
            reconstruction: str = "nonnegative"):
    """The irradiance (H, W, 3) of a light field, ray file or IES file on the plane z = distance
    (`luxfield project`): size one length or two, res one count or (W, H), row 0 at the top."""
    return _core.project(file, distance, size, res, method, centre, reconstruction)
