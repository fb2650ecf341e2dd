"""Every binding against the CLI binary's result for the same input: the same numbers."""
import json
import os

import numpy as np
import pytest

import luxfield
from conftest import DATA, cli, cli_json

TM25 = os.path.join(DATA, "tm25", "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY")
IES = os.path.join(DATA, "ies", "1.ies")


def test_light_field_attributes_and_info_are_the_clis(synth_path):
    lf = luxfield.LightField.open(synth_path)
    info = cli_json("info", synth_path, "--json")
    # The CLI adds the photometric summary of the far field (photons binned: --rays); the rest is
    # the same dict.
    assert "photometry" in info
    assert lf.info() == cli_json("info", synth_path, "--json", "--rays", "0")
    s = info["summary"]
    assert lf.views == tuple(s["views"]) == (5, 5)
    assert lf.window == tuple(s["window"])
    assert lf.spacing == pytest.approx(tuple(s["spacing"]))
    assert lf.pitch == pytest.approx(tuple(s["pitch"]))
    assert lf.shift == tuple(s["shift"])
    assert (lf.zS, lf.d) == pytest.approx((s["zS"], s["d"]))
    assert (lf.basis, lf.prefilter, lf.storage) == (s["basis"], s["prefilter"], "float32")
    assert lf.total_flux == pytest.approx(tuple(s["totalFlux"]), rel=1e-12)


def test_coefficients_are_the_stored_data_without_a_copy(synth_path):
    lf = luxfield.LightField.open(synth_path)
    a, b = lf.coefficients, lf.coefficients
    assert a.shape == (5, 5, 24, 24, 3) and a.dtype == np.float32
    assert np.shares_memory(a, b), "two reads of float32 storage must be views of the same memory"
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0, 0, 0, 0] = 1
    # Eq. 10 from the array: the flux is the sum of E times ds dt (integral phi)^2 = ds dt for bellq.
    ds, dt = lf.pitch
    assert a.sum(axis=(0, 1, 2, 3)) * ds * dt == pytest.approx(lf.total_flux, rel=1e-5)
    # The array outlives the Python object it came from.
    del lf
    assert np.isfinite(a).all()
    rgbe = luxfield.LightField.open(synth_path, storage="rgbe")
    c = rgbe.coefficients
    assert c.flags.owndata or c.base is not None
    assert np.abs(c - b).max() <= 0.01 * np.abs(b).max()


def test_projection_is_the_clis_pixel_for_pixel(synth_path, tmp_path):
    lf = luxfield.LightField.open(synth_path)
    out = tmp_path / "p.exr"
    cli("project", synth_path, "--distance", "100mm", "--size", "40mmx30mm", "--res", "32x24", "--out", out)
    ref = luxfield.read_image(str(out))
    for distance, size in ((0.1, (0.04, 0.03)), ("100mm", ("40mm", "30mm"))):
        img = lf.project(distance, size, (32, 24))
        assert img.shape == ref.shape == (24, 32, 3)
        np.testing.assert_allclose(img, ref, rtol=1e-6, atol=1e-9 * ref.max())
    approx = lf.project(0.1, (0.04, 0.03), (32, 24), method="approx")
    assert abs(approx.sum() / ref.sum() - 1) < 0.05


def test_radiance_is_vectorised_and_zero_backwards(synth_path):
    lf = luxfield.LightField.open(synth_path)
    rng = np.random.default_rng(3)
    n = 200
    origins = np.column_stack([rng.uniform(-2e-3, 2e-3, n), rng.uniform(-2e-3, 2e-3, n), np.zeros(n)])
    directions = np.column_stack([rng.normal(0, 0.05, n), rng.normal(0, 0.05, n), np.ones(n)])
    L = lf.radiance(origins, directions)
    assert L.shape == (n, 3) and (L >= 0).all() and L.max() > 0
    one = np.vstack([lf.radiance(origins[i:i + 1], directions[i:i + 1]) for i in range(n)])
    np.testing.assert_array_equal(L, one)
    # Directions are normalised; light never goes backwards.
    np.testing.assert_allclose(lf.radiance(origins, 7 * directions), L)
    assert (lf.radiance(origins, -directions) == 0).all()


def test_sampler_powers_add_up_to_the_flux_and_its_pdf_is_its_own(synth_path):
    lf = luxfield.LightField.open(synth_path)
    sampler = luxfield.EmissionSampler(lf)
    u = np.random.default_rng(7).random((200000, 4))
    o, d, p = sampler.sample(u)
    assert o.shape == d.shape == p.shape == (200000, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1, rtol=1e-9)
    np.testing.assert_allclose(o[:, 2], lf.zS, atol=1e-12)
    assert p.mean(axis=0) == pytest.approx(lf.total_flux, rel=0.02)
    # The same numbers give the same photons, in a batch or alone.
    o2, d2, p2 = sampler.sample(u[:50])
    np.testing.assert_array_equal(o2, o[:50])
    np.testing.assert_array_equal(p2, p[:50])
    # Power = L cos / pdf per photon (the estimator the C++ sampler documents).
    pdf = sampler.pdf(o[:2000], d[:2000])
    L = lf.radiance(o[:2000], d[:2000])
    ok = pdf > 0
    assert ok.mean() > 0.99
    est = (L[ok].mean(axis=1) * d[:2000][ok, 2] / pdf[ok])
    assert np.median(est / p[:2000][ok].mean(axis=1)) == pytest.approx(1, rel=0.05)
    with pytest.raises(luxfield.Error):
        sampler.sample(np.full((3, 4), 1.0))
    # The non-negative field's photons carry equal power.
    assert (lf.coefficients >= 0).all()
    np.testing.assert_allclose(p[:1000], np.broadcast_to(p[0], (1000, 3)), rtol=1e-9)
    # The signed reading has no sampler (photons cannot carry negative light).
    with pytest.raises(luxfield.Error, match="signed"):
        luxfield.EmissionSampler(luxfield.LightField.open(lf.path, reconstruction="signed"))


def test_photons_estimate_the_projection(synth_path):
    lf = luxfield.LightField.open(synth_path)
    o, d, p = luxfield.EmissionSampler(lf).sample(np.random.default_rng(5).random((400000, 4)))
    distance, size, res = 0.1, 0.03, 12
    t = (distance - o[:, 2]) / d[:, 2]
    hit = o + d * t[:, None]
    edges = np.linspace(-size / 2, size / 2, res + 1)
    counts, _, _ = np.histogram2d(hit[:, 1], hit[:, 0], bins=(edges, edges), weights=p.mean(axis=1) / len(p))
    photons = counts[::-1] / (size / res) ** 2
    projected = lf.project(distance, size, res).mean(axis=2)
    assert np.sqrt(((photons - projected) ** 2).sum() / (projected ** 2).sum()) < 0.03


def test_tm25_as_the_cli_reads_it_and_round_trip(tmp_path):
    rays = luxfield.read_tm25(TM25)
    info = cli_json("info", TM25, "--json")
    assert rays["positions"].shape == (100000, 3)
    assert len(rays["flux"]) == info["rays"]
    assert rays["flux"].sum() == pytest.approx(info["fluxOfRays"], rel=1e-6)
    assert rays["flux_unit"] == info["fluxUnit"]
    np.testing.assert_allclose(np.linalg.norm(rays["directions"], axis=1), 1, rtol=1e-5)
    out = tmp_path / "copy.tm25"
    luxfield.write_tm25(str(out), rays["positions"], rays["directions"], rays["flux"], luminous=rays["flux_unit"] == "lm")
    back = luxfield.read_tm25(str(out))
    np.testing.assert_allclose(back["positions"], rays["positions"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(back["flux"], rays["flux"], rtol=1e-6)
    assert cli_json("info", out, "--json")["rays"] == 100000


def test_ies_as_the_cli_reads_it_and_round_trip(tmp_path):
    ies = luxfield.read_ies(IES)
    info = cli_json("info", IES, "--json")
    assert ies["lumens"] == pytest.approx(info["zonalLumens"], rel=1e-9)
    assert ies["multiplier"] == pytest.approx(info["multiplier"])
    assert ies["candela"].shape == (len(ies["horizontal"]), len(ies["vertical"]))
    out = tmp_path / "copy.ies"
    luxfield.write_ies(str(out), ies["vertical"], ies["horizontal"], ies["candela"] * ies["multiplier"])
    again = luxfield.read_ies(str(out))
    assert again["lumens"] == pytest.approx(ies["lumens"], rel=1e-6)
    np.testing.assert_allclose(again["candela"] * again["multiplier"], ies["candela"] * ies["multiplier"], rtol=1e-5)


def test_writers_refuse_what_the_readers_refuse(tmp_path):
    """luxfield writes no file it would refuse to read, and only under its
    format's names: NaN positions, zero directions and negative flux; NaN candela and decreasing
    angles; a ray file over a light field's name."""
    pos = np.zeros((3, 3))
    dirs = np.tile([0.0, 0.0, 1.0], (3, 1))
    flux = np.ones(3)
    out = str(tmp_path / "r.tm25")
    bad_pos = pos.copy()
    bad_pos[1, 0] = np.nan
    with pytest.raises(luxfield.Error, match="ray 1 has a non-finite position"):
        luxfield.write_tm25(out, bad_pos, dirs, flux)
    bad_dirs = dirs.copy()
    bad_dirs[2] = 0
    with pytest.raises(luxfield.Error, match="ray 2"):
        luxfield.write_tm25(out, pos, bad_dirs, flux)
    with pytest.raises(luxfield.Error, match="ray 0 has flux -1"):
        luxfield.write_tm25(out, pos, dirs, -flux)
    with pytest.raises(luxfield.Error, match="must end in .tm25"):
        luxfield.write_tm25(str(tmp_path / "lamp.lf.exr"), pos, dirs, flux)
    assert not (tmp_path / "r.tm25").exists() and not (tmp_path / "lamp.lf.exr").exists()
    v, h = np.array([0.0, 45.0, 90.0]), np.array([0.0])
    with pytest.raises(luxfield.Error, match="not a number"):
        luxfield.write_ies(str(tmp_path / "a.ies"), v, h, np.array([[1.0, np.nan, 1.0]]))
    with pytest.raises(luxfield.Error, match="not increasing"):
        luxfield.write_ies(str(tmp_path / "a.ies"), v[::-1].copy(), h, np.ones((1, 3)))
    with pytest.raises(luxfield.Error, match="must end in .ies"):
        luxfield.write_ies(str(tmp_path / "a.txt"), v, h, np.ones((1, 3)))
    assert not (tmp_path / "a.ies").exists()
    luxfield.write_tm25(out, pos, dirs, flux)
    assert cli_json("info", out, "--json")["rays"] == 3


def test_simulate_from_keywords_is_the_clis_command(tmp_path):
    opts = dict(luminaire="led-flashlight", views=(3, 3), dual_width="8mm", sensor_res=(30, 20), snap_pitch=True,
                accuracy=0.05, seed=4, ideal_filter=False)
    lf = luxfield.simulate(**opts)
    out = tmp_path / "cli.lf.exr"
    cli("simulate", "--luminaire", "led-flashlight", "--views", "3x3", "--dual-width", "8mm", "--sensor-res", "30x20",
        "--snap-pitch", "--accuracy", "0.05", "--seed", "4", "--out", out)
    ref = luxfield.LightField.open(str(out))
    np.testing.assert_array_equal(lf.coefficients, ref.coefficients)
    # Lengths as floats of metres.
    lf2 = luxfield.simulate(**{**opts, "dual_width": 0.008})
    np.testing.assert_array_equal(lf2.coefficients, ref.coefficients)


def test_calibrate_returns_the_gain_it_wrote(tmp_path):
    cap, ref, cal = tmp_path / "cap", tmp_path / "ref", tmp_path / "cal"
    luxfield.command("simulate", luminaire="maglite", setup="A", views=(3, 3), dual_width="8mm", sensor="12mmx12mm",
                     sensor_res=(12, 12), max_samples=32, camera_res=(24, 24), capture_oversample=1, black_level=12,
                     write_capture=str(cap), write_reference=str(ref))
    record = luxfield.calibrate(str(cap), str(ref), str(cal))
    with open(cap / "capture.json", encoding="utf-8") as f:
        truth = json.load(f)["simulated"]["gain"]
    assert record["gain"] == pytest.approx(truth, rel=0.01)
    lf = luxfield.process(str(cal))
    assert lf.unit == "W/m^2"


def test_luminaire_ground_truth_and_parameters():
    names = luxfield.luminaire_names()
    assert set(names) >= {"slide-projector", "maglite", "led-flashlight", "bike-light"}
    m = luxfield.luminaire("maglite", focus_offset="1mm")
    assert m.name == "maglite"
    assert m.parameters["focus-offset"] == pytest.approx(0.001)
    img = m.project(0.75, 0.6, 24, accuracy=0.05)
    assert img.shape == (24, 24, 3) and img.max() > 0
    # Irradiance on a plane that catches nearly all of it integrates to at most the flux.
    ds = 0.6 / 24
    assert img.sum(axis=(0, 1)).mean() * ds * ds <= 1.02 * np.mean(m.total_flux)


def test_errors_are_luxfield_errors_with_the_clis_message(tmp_path):
    assert issubclass(luxfield.Error, ValueError)
    missing = str(tmp_path / "missing.lf.exr")
    with pytest.raises(luxfield.Error) as e:
        luxfield.LightField.open(missing)
    _, _, err = cli("rays", missing, "--out", tmp_path / "x.tm25", check=False)
    assert err.strip() == "luxfield: error: " + str(e.value)
    with pytest.raises(luxfield.Error) as e:
        luxfield.run(["simulate", "--luminaire", "maglite", "--max-photons", "5", "--integrator", "forward",
                      "--out", str(tmp_path / "x.lf.exr")])
    _, _, err = cli("simulate", "--luminaire", "maglite", "--max-photons", "5", "--integrator", "forward",
                    "--out", tmp_path / "x.lf.exr", check=False)
    assert err.strip() == "luxfield: error: " + str(e.value)
    assert not (tmp_path / "x.lf.exr").exists()
    with pytest.raises(luxfield.Error):
        luxfield.simulate(no_such_option=1)
    with pytest.raises(luxfield.Error):
        luxfield.luminaire("maglite", focal_lenght="1mm")
    with pytest.raises(luxfield.Error):
        luxfield.LightField.open(missing).project(0.1, 0.1)


def test_render_and_project_commands_return_the_image(tmp_path, synth_path):
    scene = str(tmp_path / "room.json")
    with open(scene, "w") as f:
        json.dump({"camera": {"eye": [0, 0, -2], "target": [0, 0, 0], "fov": 40},
                   "materials": {"white": {"type": "diffuse", "albedo": 0.8}},
                   "shapes": [{"type": "quad", "corner": [-1, -1, 0.5], "edge1": [2, 0, 0], "edge2": [0, 2, 0],
                               "material": "white"},
                              {"type": "sphere", "centre": [0, 0, 0], "radius": "20cm", "material": "white"}],
                   "lights": [{"type": "point", "position": [0.3, 0.5, -1], "power": 40}]}, f)
    out = tmp_path / "cli.exr"
    cli("render", scene, "--spp", "1", "--seed", "3", "--res", "64x48", "--out", out)
    ref = luxfield.read_image(str(out))
    img = luxfield.render(scene, spp=1, seed=3, res=(64, 48))
    np.testing.assert_array_equal(img, ref)
    p = luxfield.project(synth_path, distance=0.1, size=(0.04, 0.03), res=(32, 24))
    np.testing.assert_allclose(p, luxfield.LightField.open(synth_path).project(0.1, (0.04, 0.03), (32, 24)), rtol=1e-6)


BAD_VALUES = [None, float("nan"), float("inf"), 2**31, 2**70, -1, "abc", (1, 2, 3), [], {}, object()]


def test_wrong_argument_types_and_ranges_name_the_parameter(synth_path):
    """Every argument of the bound functions, replaced in turn by a value of the wrong type or range,
    raises luxfield.Error or TypeError with the parameter's name; never pybind11's "Unable to
    cast" (a RuntimeError), never a crash: project(..., res=2**31), res=None, NaN."""
    lf = luxfield.LightField.open(synth_path)
    lum = luxfield.luminaire("maglite")
    rays = np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0]])
    sampler = luxfield.EmissionSampler(lf)
    calls = [
        (lf.project, dict(distance=0.3, size=0.2, res=4, method="exact", centre=(0.0, 0.0))),
        (lum.project, dict(distance=0.3, size=0.2, res=2, accuracy=0.9, method="forward", seed=1, centre=None)),
        (lf.radiance, dict(origins=rays[0], directions=rays[1], method="exact")),
        (lum.radiance, dict(origins=rays[0], directions=rays[1])),
        (sampler.sample, dict(u=np.full((4, 4), 0.5))),
        (sampler.pdf, dict(origins=rays[0], directions=rays[1])),
        (luxfield.luminaire, dict(name="maglite")),
        (luxfield.set_threads, dict(threads=0)),
    ]
    for function, good in calls:
        function(**good)
        for key in good:
            for bad in BAD_VALUES:
                args = dict(good, **{key: bad})
                try:
                    function(**args)
                except (luxfield.Error, TypeError) as e:
                    message = str(e)
                    assert "Unable to cast" not in message, (function.__name__, key, bad, message)
                    assert key in message or "incompatible function arguments" in message, (function.__name__, key, bad, message)
                except RuntimeError as e:  # pybind11's cast error, or anything else unexplained
                    raise AssertionError((function.__name__, key, repr(bad), str(e)))


def test_the_typed_calls_name_their_keyword_before_any_work(tmp_path, synth_path):
    """simulate, process, render and project are library calls with typed keywords: a wrong type is a
    TypeError naming it, a wrong value a luxfield.Error naming it, an unknown keyword an error that
    lists the call's keywords; each is refused before any work and leaves no file."""
    small = dict(luminaire="led-flashlight", views=(3, 3), dual_width="8mm", sensor_res=(30, 20), snap_pitch=True,
                 accuracy=0.5, max_samples=16)
    for key, bad, error in [("views", 2**31, luxfield.Error), ("dual_width", float("nan"), luxfield.Error),
                            ("snap_pitch", "yes", TypeError), ("seed", 1.5, TypeError), ("setup", "C", luxfield.Error),
                            ("integrator", "abc", luxfield.Error), ("max_samples", 0, luxfield.Error),
                            ("max_samples", 8, luxfield.Error),
                            ("luminaire", "no-such-lamp", luxfield.Error), ("params", [1], TypeError)]:
        with pytest.raises(error, match=key):
            luxfield.simulate(**dict(small, **{key: bad}), out=str(tmp_path / "x.lf.exr"))
    with pytest.raises(luxfield.Error, match="unknown keyword write_capture.*dual_width.*command"):
        luxfield.simulate(**small, write_capture=str(tmp_path / "cap"))
    assert list(tmp_path.iterdir()) == []
    # The returned field is the one LightField.open reads from out; a Luminaire object is a luminaire.
    lf = luxfield.simulate(**dict(small, luminaire=luxfield.luminaire("led-flashlight")), out=str(tmp_path / "m.lf.exr"))
    again = luxfield.LightField.open(str(tmp_path / "m.lf.exr"))
    np.testing.assert_array_equal(lf.coefficients, again.coefficients)
    assert lf.path == str(tmp_path / "m.lf.exr") and lf.reconstruction == "nonnegative"
    signed = luxfield.simulate(**small, reconstruction="signed")
    assert signed.reconstruction == "signed" and signed.coefficients.min() < 0
    with pytest.raises(TypeError, match="spp"):
        luxfield.render(str(tmp_path / "missing.json"), spp=2.0)
    with pytest.raises(luxfield.Error, match="integrator"):
        luxfield.render(str(tmp_path / "missing.json"), integrator="abc")
    with pytest.raises(luxfield.Error, match="res"):
        luxfield.project(synth_path, 0.1, 0.04, res=2**31)
    with pytest.raises(luxfield.Error, match="unknown keyword resume"):
        luxfield.process(str(tmp_path), resume=True)


def test_command_formats_lengths_by_the_options_type():
    """command() knows a length option by its type (LENGTH, LENGTHxLENGTH in --help), not its help text."""
    options = luxfield._core._options("simulate")
    kinds = {o[0]: o[5] for o in options}
    assert kinds["--dual-width"] == "LENGTH" and kinds["--sensor"] == "LENGTHxLENGTH"
    assert kinds["--views"] != "LENGTH" and kinds["--accuracy"] != "LENGTH"
    assert luxfield._format(0.008, "LENGTH") == "0.008m" and luxfield._format((0.02, 0.01), "LENGTHxLENGTH") == "0.02mx0.01m"
    assert luxfield._format(3, "UINT") == "3"


def test_read_ldt_gives_the_header_and_the_far_field_the_cli_reads():
    """read_ldt: the file's header and stored planes, and its far field as candela on LM-63's
    angles, whose flux is what `luxfield info FILE.ldt --json` prints."""
    path = os.path.join(os.environ["LUXFIELD_SOURCE"], "tests", "data", "ldt", "road_luminaire.ldt")
    d = luxfield.read_ldt(path)
    info = cli_json("info", path, "--json")
    assert d["symmetry"] == 3 and d["lamps"][0]["flux"] == pytest.approx(33200)
    assert d["intensities"].shape == (52 // 2 + 1, len(d["gamma"]))
    assert d["horizontal"][0] == pytest.approx(90) and d["horizontal"][-1] == pytest.approx(270)
    assert d["lumens"] == pytest.approx(info["zonalLumens"], rel=1e-12)
    assert d["candela"].max() == pytest.approx(info["peakCandela"], rel=1e-12)
    with pytest.raises(luxfield.Error, match="road_luminaire"):
        luxfield.read_ldt(path.replace("road_luminaire.ldt", "road_luminaire.ies"))


def test_write_ldt_writes_what_read_ldt_gave_and_refuses_what_the_readers_refuse(tmp_path):
    """write_ldt of read_ldt's far field and header gives the same file again: the symmetry, the
    lamps, the flux and the intensities at the file's angles; bad arrays raise luxfield.Error
    and write nothing."""
    path = os.path.join(os.environ["LUXFIELD_SOURCE"], "tests", "data", "ldt", "road_luminaire.ldt")
    d = luxfield.read_ldt(path)
    out = str(tmp_path / "again.ldt")
    luxfield.write_ldt(out, d["vertical"], d["horizontal"], d["candela"], header=d)
    e = luxfield.read_ldt(out)
    assert e["symmetry"] == d["symmetry"] == 3
    assert e["luminaire"] == d["luminaire"] and e["company"] == d["company"]
    assert e["lamps"][0]["flux"] == pytest.approx(d["lamps"][0]["flux"])
    assert e["lumens"] == pytest.approx(d["lumens"], rel=1e-3)
    assert np.allclose(e["intensities"], d["intensities"], rtol=1e-3, atol=1e-3 * d["intensities"].max())
    # Without lamps: absolute photometry, the luminaire's own flux as the lamp set's.
    luxfield.write_ldt(str(tmp_path / "absolute.ldt"), d["vertical"], d["horizontal"], d["candela"])
    a = luxfield.read_ldt(str(tmp_path / "absolute.ldt"))
    assert a["lamps"][0]["count"] < 0 and a["lumens"] == pytest.approx(d["lumens"], rel=1e-3)
    bad = d["candela"].copy()
    bad[0, 3] = np.nan
    for args, match in [((d["vertical"][::-1], d["horizontal"], d["candela"]), "increasing"),
                        ((d["vertical"], d["horizontal"], bad), "nan|finite|number"),
                        ((d["vertical"], d["horizontal"], d["candela"][:, :3]), "candela")]:
        with pytest.raises(luxfield.Error, match=match):
            luxfield.write_ldt(str(tmp_path / "bad.ldt"), *args)
        assert not (tmp_path / "bad.ldt").exists()
    with pytest.raises(luxfield.Error, match="must end in .ldt"):
        luxfield.write_ldt(str(tmp_path / "x.ies"), d["vertical"], d["horizontal"], d["candela"])
