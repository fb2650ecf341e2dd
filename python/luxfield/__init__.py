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
import re
import tempfile
from typing import Any

from ._core import (  # noqa: F401
    EmissionSampler,
    Error,
    LightField,
    Luminaire,
    luminaire,
    luminaire_names,
    read_ies,
    read_image,
    read_tm25,
    run,
    set_quiet,
    set_threads,
    write_ies,
    write_tm25,
)
from . import _core

__all__ = [
    "EmissionSampler", "Error", "LightField", "Luminaire", "luminaire", "luminaire_names", "read_ies",
    "read_image", "read_tm25", "run", "set_quiet", "set_threads", "write_ies", "write_tm25", "command",
    "simulate", "process", "calibrate", "render", "project",
]

_LENGTH = re.compile(r"-?[0-9.]+(e-?[0-9]+)?(nm|um|mm|cm|m|in|ft)\b")
_options_cache: dict[str, dict[str, tuple]] = {}


def _options(name: str) -> dict[str, tuple]:
    if name not in _options_cache:
        _options_cache[name] = {o[0]: o for o in _core._options(name)}
    return _options_cache[name]


def _is_length(option: tuple) -> bool:
    _, _, default, description, _ = option
    text = default if default else description
    return bool(_LENGTH.search(text))


def _format(value: Any, length: bool) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, (tuple, list)):
        return "x".join(_format(v, length) for v in value)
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
    args = [name] + [str(p) for p in positionals]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if key == "params":
            for k, v in dict(value).items():
                args += ["--param", f"{k}={_format(v, False)}"]
            continue
        if flag not in known:
            raise Error(f"{name}: unknown option {flag} (luxfield {name} --help lists them)")
        option = known[flag]
        is_flag, repeatable = option[1], option[4]
        if value is None or value is False and is_flag:
            continue
        if is_flag:
            args.append(flag)
        elif repeatable and isinstance(value, list):
            args.append(flag)
            args += [_format(v, _is_length(option)) for v in value]
        else:
            args += [flag, _format(value, _is_length(option))]
    run(args)


def _with_out(name: str, suffix: str, positionals: tuple, options: dict, read):
    if options.get("out"):
        command(name, *positionals, **options)
        return read(str(options["out"]))
    with tempfile.TemporaryDirectory(prefix="luxfield_") as tmp:
        options["out"] = os.path.join(tmp, "out" + suffix)
        command(name, *positionals, **options)
        return read(options["out"])


def _open_copy(path: str) -> LightField:
    return LightField.open(path)


def simulate(**options: Any) -> LightField:
    """`luxfield simulate` with the same options as keywords; returns the measured light field
    (written to `out` when given, else to a temporary file)."""
    return _with_out("simulate", ".lf.exr", (), options, _open_copy)


def process(capture: str, **options: Any) -> LightField:
    """`luxfield process CAPTURE` (a capture folder, docs/CAPTURE.md); returns the light field."""
    return _with_out("process", ".lf.exr", (capture,), options, _open_copy)


def calibrate(capture: str, reference: str, out: str, **options: Any) -> dict:
    """`luxfield calibrate CAPTURE --reference REFERENCE --out OUT` (docs/CAPTURE.md 4b): writes the
    calibrated capture folder OUT and returns its capture.json's `calibration` record (the gain,
    per channel, the pixels used)."""
    command("calibrate", capture, reference=reference, out=out, **options)
    with open(os.path.join(str(out), "capture.json"), encoding="utf-8") as f:
        return json.load(f)["calibration"]


def render(scene: str, **options: Any):
    """`luxfield render SCENE` (docs/SCENE.md); returns the linear radiance image (H, W, 3)."""
    return _with_out("render", ".exr", (scene,), options, read_image)


def project(file: str, **options: Any):
    """`luxfield project FILE` (a light field, ray file or IES file); returns the irradiance (H, W, 3)."""
    return _with_out("project", ".exr", (file,), options, read_image)
