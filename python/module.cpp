// The Python module's compiled core (luxfield._core): the light field, its sampler, the formats,
// the virtual luminaires and the command line, with numpy arrays in and out. The package
// python/luxfield/__init__.py re-exports it and adds the keyword wrappers of the commands.
// docs/PYTHON.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace luxfield::python {
namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// JSON <-> Python through the json module (dicts, lists, numbers, strings as they are).
py::object toPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }
nlohmann::json toJson(const py::handle& o) {
  return parseJsonText(py::module_::import("json").attr("dumps")(o).cast<std::string>(), "a Python value");
}

// Arguments of the wrong type raise TypeError naming the parameter and what it got (never
// pybind11's "Unable to cast"); values of the right type but out of range raise luxfield.Error.
[[noreturn]] void typeError(const py::handle& v, const char* what, const char* expected) {
  throw py::type_error(fmt::format("{}: expected {}, got {} {}", what, expected,
                                   py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(),
                                   py::repr(v).cast<std::string>()));
}

// A real number: a Python or numpy int or float (not a bool, not a string).
double real(const py::handle& v, const char* what, const char* expected = "a number") {
  if (v.is_none() || py::isinstance<py::bool_>(v) || py::isinstance<py::str>(v) || !PyNumber_Check(v.ptr()))
    typeError(v, what, expected);
  const double x = PyFloat_AsDouble(v.ptr());
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    fail("{}: {} is beyond a double", what, py::repr(v).cast<std::string>());
  }
  return x;
}

// A whole number in [lo, hi]: a Python or numpy integer (a float, even 3.0, is a TypeError).
int integer(const py::handle& v, const char* what, long long lo, long long hi) {
  if (v.is_none() || py::isinstance<py::bool_>(v) || !PyIndex_Check(v.ptr())) typeError(v, what, "an integer");
  int overflow = 0;
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  const long long n = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || n < lo || n > hi) fail("{}: {} is outside {} .. {}", what, py::repr(v).cast<std::string>(), lo, hi);
  return static_cast<int>(n);
}

// f's errors under the keyword's name ("method: unknown ground truth 'abc' ...").
template <typename F>
auto named(const char* key, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ParameterError& e) {
    throw ParameterError(key, e.problem());  // the library's name for it is not the keyword's
  } catch (const Error& e) {
    throw ParameterError(key, e.what());
  }
}

// A length: a number of metres or a string with its unit ("30mm").
double length(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) return parseLength(v.cast<std::string>(), what);
  const double x = real(v, what, "a length (metres, or a string such as '30mm')");
  if (!std::isfinite(x)) fail("{}: must be finite, got {}", what, x);
  return x;
}
// A size: one length (square) or two.
std::pair<double, double> size2(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) {
    const std::string s = v.cast<std::string>();
    if (s.find('x') != std::string::npos) return parseLengthPair(s, what);
    const double x = parseLength(s, what);
    return {x, x};
  }
  if (py::isinstance<py::sequence>(v)) {
    const auto seq = v.cast<py::sequence>();
    if (seq.size() != 2) fail("{}: give one length or two", what);
    // "1.2m" is one length; ["1.2m", "0.8m"] two.
    return {length(seq[0], what), length(seq[1], what)};
  }
  const double x = length(v, what);
  return {x, x};
}
std::pair<int, int> res2(const py::handle& v) {
  if (py::isinstance<py::sequence>(v) && !py::isinstance<py::str>(v)) {
    const auto seq = v.cast<py::sequence>();
    if (seq.size() != 2) fail("res: give one count of pixels or two");
    return {integer(seq[0], "res", 1, kMaxImageSide), integer(seq[1], "res", 1, kMaxImageSide)};
  }
  const int n = integer(v, "res", 1, kMaxImageSide);
  return {n, n};
}

ProjectionSpec plane(const py::handle& distance, const py::handle& size, const py::handle& res, const py::handle& centre) {
  ProjectionSpec p;
  p.distance = length(distance, "distance");
  std::tie(p.width, p.height) = size2(size, "size");
  std::tie(p.resX, p.resY) = res2(res);
  if (!(p.width > 0) || !(p.height > 0)) fail("size: must be positive");
  if (p.resX < 1 || p.resY < 1 || p.resX > kMaxImageSide || p.resY > kMaxImageSide)
    fail("res: {}x{} is not a resolution (1..{})", p.resX, p.resY, kMaxImageSide);
  if (!centre.is_none()) {
    const auto c = size2(centre, "centre");
    p.centre = {c.first, c.second};
  }
  return p;
}

// An image as an (H, W, C) float32 array (row 0 at the top), a copy.
py::array_t<float> imageArray(const Image& img) {
  py::array_t<float> out({static_cast<py::ssize_t>(img.height()), static_cast<py::ssize_t>(img.width()),
                          static_cast<py::ssize_t>(img.channels())});
  std::copy(img.data().begin(), img.data().end(), out.mutable_data());
  return out;
}

// (N, 3) rows of an array, checked.
const double* rows3(const Doubles& a, const char* what, size_t& n) {
  if (a.ndim() != 2 || a.shape(1) != 3) fail("{}: must be an (N, 3) array", what);
  n = static_cast<size_t>(a.shape(0));
  return a.data();
}

py::array_t<double> colorRows(const std::vector<Color>& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.size()), py::ssize_t{3}});
  double* o = out.mutable_data();
  for (size_t i = 0; i < c.size(); ++i)
    for (size_t k = 0; k < 3; ++k) o[3 * i + k] = c[i][k];
  return out;
}

py::tuple colorTuple(const Color& c) { return py::make_tuple(c.r, c.g, c.b); }

// Ctrl-C: progress loops ask, at most every 50 ms on the main thread, whether Python has a signal.
bool pythonInterrupted() {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

// ---- the light field and its sampler ----------------------------------------------------------

struct PyLightField {
  std::shared_ptr<const LightField> lf;
  std::string path;
  FieldReconstruction reconstruction = FieldReconstruction::NonNegative;
};

struct PySampler {
  std::shared_ptr<const LightField> lf;  // the sampler reads it: kept alive with it
  std::unique_ptr<EmissionSampler> sampler;
};

struct PyLuminaire {
  std::shared_ptr<const Luminaire> lum;
};

std::vector<Color> radianceOf(const std::function<Color(Vec3, Vec3)>& f, const Doubles& origins, const Doubles& directions) {
  size_t n = 0, m = 0;
  const double* o = rows3(origins, "origins", n);
  const double* d = rows3(directions, "directions", m);
  if (n != m) fail("origins and directions: {} and {} rows", n, m);
  std::vector<Color> out(n);
  py::gil_scoped_release release;
  parallelFor(0, static_cast<int64_t>(n), [&](int64_t i) {
    const Vec3 w = normalize(Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]));
    out[static_cast<size_t>(i)] = f(Vec3(o[3 * i], o[3 * i + 1], o[3 * i + 2]), w);
  });
  return out;
}

void bindLightField(py::module_& mod) {
  py::class_<PyLightField>(mod, "LightField", "A measured light field (docs/FORMAT.md): views of E_mn on M, reconstructed exactly.")
      .def_static(
          "open",
          [](const std::string& path, const std::string& storage, const std::string& reconstruction) {
            const StorageKind kind = named("storage", [&] { return parseStorageKind(storage); });
            const FieldReconstruction r = named("reconstruction", [&] { return parseFieldReconstruction(reconstruction); });
            py::gil_scoped_release release;
            return PyLightField{std::make_shared<const LightField>(readLightField(path, kind, r)), path, r};
          },
          "path"_a, "storage"_a = "float32", "reconstruction"_a = "nonnegative",
          "Reads a light field file (.lf.exr); storage 'float32', 'half' or 'rgbe'. reconstruction: the field every "
          "method reads (docs/METHOD.md section 3.1): 'nonnegative' (the measurement made non-negative, its flux kept: "
          "radiance, projections and photons agree), 'clamped' (the measured coefficients, clamped after each "
          "reconstruction: the paper) or 'signed' (as measured; projections keep negative irradiance, no sampler).")
      .def(
          "save",
          [](const PyLightField& self, const std::string& path) {
            py::gil_scoped_release release;
            writeLightField(path, *self.lf);
          },
          "path"_a, "Writes the light field (atomically; the folder must exist).")
      .def_property_readonly("path", [](const PyLightField& s) { return s.path; }, "The file it was opened from ('' if none).")
      .def_property_readonly("reconstruction", [](const PyLightField& s) { return toString(s.reconstruction); },
                             "The field read: 'nonnegative', 'clamped' or 'signed'.")
      .def_property_readonly("coefficient_kind", [](const PyLightField& s) { return toString(s.lf->info().coefficients); },
                             "What the coefficients are: 'measured' or 'nonnegative'.")
      .def_property_readonly("views", [](const PyLightField& s) { return py::make_tuple(s.lf->geometry().Nu, s.lf->geometry().Nv); },
                             "(Nu, Nv): the filter grid on S.")
      .def_property_readonly("window", [](const PyLightField& s) { return py::make_tuple(s.lf->geometry().W, s.lf->geometry().H); },
                             "(W, H): pixels of each view's window on M.")
      .def_property_readonly("pitch", [](const PyLightField& s) { return py::make_tuple(s.lf->geometry().ds, s.lf->geometry().dt); },
                             "(ds, dt): the pixel pitch on M, metres.")
      .def_property_readonly("spacing", [](const PyLightField& s) { return py::make_tuple(s.lf->geometry().du, s.lf->geometry().dv); },
                             "(du, dv): the grid step on S, metres.")
      .def_property_readonly("shift", [](const PyLightField& s) { return py::make_tuple(s.lf->geometry().sw, s.lf->geometry().sh); },
                             "(sw, sh): pixels the window moves per view.")
      .def_property_readonly("zS", [](const PyLightField& s) { return s.lf->geometry().zS; }, "S's distance from the front reference plane, metres.")
      .def_property_readonly("d", [](const PyLightField& s) { return s.lf->geometry().d; }, "S to M, metres.")
      .def_property_readonly("basis", [](const PyLightField& s) { return s.lf->info().basis; }, "The reconstruction basis ('bellq', 'hat', ...).")
      .def_property_readonly("prefilter", [](const PyLightField& s) { return toString(s.lf->info().prefilter); }, "'dual', 'box' or 'pinhole'.")
      .def_property_readonly("storage", [](const PyLightField& s) { return toString(s.lf->storageKind()); }, "'float32' or 'rgbe'.")
      .def_property_readonly("unit", [](const PyLightField& s) { return s.lf->info().unit; }, "Unit of E on M ('W/m^2', 'relative').")
      .def_property_readonly("total_flux", [](const PyLightField& s) { return colorTuple(s.lf->totalFlux()); },
                             "(R, G, B): Eq. 10's flux in closed form, in the unit of E times m^2.")
      .def_property_readonly(
          "coefficients",
          [](py::object self) {
            const PyLightField& s = self.cast<const PyLightField&>();
            const LightFieldGeometry& g = s.lf->geometry();
            const std::vector<py::ssize_t> shape = {g.Nv, g.Nu, g.H, g.W, 3};
            if (const float* data = s.lf->floatData()) {
              // No copy: a read-only view that keeps the light field alive.
              py::array_t<float> a(shape, data, self);
              py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
              return a;
            }
            const std::vector<float> v = s.lf->viewData();
            py::array_t<float> a(shape);
            std::copy(v.begin(), v.end(), a.mutable_data());
            return a;
          },
          "E_mn as an (Nv, Nu, H, W, 3) float32 array, rows from the bottom of the window: read-only and "
          "without a copy for float32 storage, a decoded copy for rgbe.")
      .def(
          "info", [](const PyLightField& s) { return toPython(cli::infoJson(*s.lf, s.path)); },
          "The header and summary as a dict: what `luxfield info --json` prints.")
      .def(
          "radiance",
          [](const PyLightField& s, const Doubles& origins, const Doubles& directions, const std::string& method) {
            const Reconstruction r = named("method", [&] { return parseReconstruction(method); });
            const LightField& lf = *s.lf;
            const bool clamp = s.reconstruction != FieldReconstruction::Signed;
            return colorRows(radianceOf(
                [&](Vec3 o, Vec3 w) {
                  if (clamp) return lf.radiance(o, w, r);
                  return w.z > 0 ? lf.radianceUnclamped(toTwoPlane(lf.geometry(), o, w), r) : Color{0, 0, 0};
                },
                origins, directions));
          },
          "origins"_a, "directions"_a, "method"_a = "exact",
          "Radiance (N, 3) along rays (N, 3 origins and directions in the luminaire frame, directions towards +z; "
          "normalised here): Eq. 8 ('exact') or Eq. 16 ('approx') of the field read (clamped at 0 unless 'signed').")
      .def(
          "project",
          [](const PyLightField& s, const py::object& distance, const py::object& size, const py::object& res,
             const std::string& method, const py::object& centre) {
            ProjectionSpec p = plane(distance, size, res, centre);
            p.method = named("method", [&] { return parseReconstruction(method); });
            p.clamp = s.reconstruction != FieldReconstruction::Signed;
            Image img;
            {
              py::gil_scoped_release release;
              img = project(*s.lf, p);
            }
            return imageArray(img);
          },
          "distance"_a, "size"_a, "res"_a = 256, "method"_a = "exact", "centre"_a = py::none(),
          "Irradiance (H, W, 3) on the plane z = distance (metres or '750mm'), size one length or two, res one "
          "count or (W, H); row 0 at the top, as `luxfield project` writes it (negative irradiance kept only for "
          "'signed').");

  py::class_<PySampler>(mod, "EmissionSampler", "Constant-time importance sampling of a light field's emission (docs/SAMPLING.md).")
      .def(py::init([](const PyLightField& lf, const std::string& lookup, const std::string& cell, const std::string& layout) {
             const SamplerOptions o{named("lookup", [&] { return parseLookup(lookup); }), named("cell", [&] { return parseCellSampling(cell); }),
                                   named("layout", [&] { return parseTableLayout(layout); })};
             if (lf.reconstruction == FieldReconstruction::Signed)
               fail("light_field: opened with reconstruction='signed', whose negative radiance photons cannot carry; "
                    "open it 'nonnegative' (the default) or 'clamped'");
             py::gil_scoped_release release;
             return PySampler{lf.lf, std::make_unique<EmissionSampler>(*lf.lf, o)};
           }),
           "light_field"_a, "lookup"_a = "alias", "cell"_a = "exact", "layout"_a = "views",
           "Builds the emission table; lookup 'alias', 'inverted' or 'binary', cell 'exact' or 'uniform', layout "
           "'views' (compact, batched; exact cell sampling) or 'cells' (the paper's 4D cell table).")
      .def(
          "sample",
          [](const PySampler& s, const Doubles& u) {
            if (u.ndim() != 2 || u.shape(1) != 4) fail("u: must be an (N, 4) array of uniform numbers in [0, 1)");
            const size_t n = static_cast<size_t>(u.shape(0));
            const double* p = u.data();
            for (size_t i = 0; i < 4 * n; ++i)
              if (!(p[i] >= 0 && p[i] < 1)) fail("u: {} is not in [0, 1)", p[i]);
            py::array_t<double> origins({static_cast<py::ssize_t>(n), py::ssize_t{3}}),
                directions({static_cast<py::ssize_t>(n), py::ssize_t{3}}), powers({static_cast<py::ssize_t>(n), py::ssize_t{3}});
            double *o = origins.mutable_data(), *d = directions.mutable_data(), *w = powers.mutable_data();
            {
              py::gil_scoped_release release;
              constexpr int64_t kBatch = 4096;  // photons emitted in batches (EmissionSampler::sample(span, span))
              parallelFor(0, (static_cast<int64_t>(n) + kBatch - 1) / kBatch, [&](int64_t b) {
                const size_t first = static_cast<size_t>(b * kBatch), last = std::min(n, first + kBatch);
                std::vector<Uniform4> batch(last - first);
                std::vector<EmissionSample> emitted(batch.size());
                for (size_t i = first; i < last; ++i) batch[i - first] = {p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]};
                s.sampler->sample(batch, emitted);
                for (size_t i = first; i < last; ++i) {
                  const EmissionSample& e = emitted[i - first];
                  for (size_t k = 0; k < 3; ++k) {
                    o[3 * i + k] = e.origin[static_cast<int>(k)];
                    d[3 * i + k] = e.direction[static_cast<int>(k)];
                    w[3 * i + k] = e.power[k];
                  }
                }
              });
            }
            return py::make_tuple(origins, directions, powers);
          },
          "u"_a,
          "Photons from uniform numbers u (N, 4): (origins, directions, powers), each (N, 3); origins on S in the "
          "luminaire frame, unit directions, powers in W per sample (emit N photons with power / N each). On the "
          "non-negative field (the default) they are equal-power photons whose histogram estimates its projection; "
          "on 'clamped' they carry the clamped reconstruction scaled onto Eq. 10's flux (docs/SAMPLING.md).")
      .def(
          "pdf",
          [](const PySampler& s, const Doubles& origins, const Doubles& directions) {
            size_t n = 0, m = 0;
            const double* o = rows3(origins, "origins", n);
            const double* d = rows3(directions, "directions", m);
            if (n != m) fail("origins and directions: {} and {} rows", n, m);
            py::array_t<double> out(static_cast<py::ssize_t>(n));
            double* r = out.mutable_data();
            py::gil_scoped_release release;
            parallelFor(0, static_cast<int64_t>(n), [&](int64_t i) {
              r[i] = s.sampler->pdf(Vec3(o[3 * i], o[3 * i + 1], o[3 * i + 2]),
                                    normalize(Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2])));
            });
            return out;
          },
          "origins"_a, "directions"_a, "The density (N,) of rays leaving S: per m^2 of S and per steradian.")
      .def_property_readonly("proposal_flux", [](const PySampler& s) { return s.sampler->proposalFlux(); },
                             "The proposal's integral (W, mean of RGB).")
      .def_property_readonly("cells", [](const PySampler& s) { return s.sampler->cellCount(); }, "Cells in the table.");
}

// ---- formats ----------------------------------------------------------------------------------

void bindFormats(py::module_& mod) {
  mod.def(
      "read_tm25",
      [](const std::string& path) {
        RaySet set;
        {
          py::gil_scoped_release release;
          set = readTm25(path);
        }
        const size_t n = set.size();
        py::array_t<double> pos({static_cast<py::ssize_t>(n), py::ssize_t{3}}), dir({static_cast<py::ssize_t>(n), py::ssize_t{3}}),
            flux(static_cast<py::ssize_t>(n));
        double *p = pos.mutable_data(), *d = dir.mutable_data(), *f = flux.mutable_data();
        for (size_t i = 0; i < n; ++i) {
          const Vec3 a = set.position(i), b = set.direction(i);
          for (int k = 0; k < 3; ++k) {
            p[3 * i + static_cast<size_t>(k)] = a[k];
            d[3 * i + static_cast<size_t>(k)] = b[k];
          }
          f[i] = set.flux(i);
        }
        py::dict out;
        out["positions"] = pos;
        out["directions"] = dir;
        out["flux"] = flux;
        out["flux_unit"] = rayFluxUnit(set);
        out["header"] = toPython(rayFileProvenance(path, set));
        return out;
      },
      "path"_a,
      "Reads an IES TM-25 ray file: a dict with positions (N, 3, metres), unit directions (N, 3), flux (N,), "
      "flux_unit ('W' or 'lm') and header (the file's fields).");
  mod.def(
      "write_tm25",
      [](const std::string& path, const Doubles& positions, const Doubles& directions, const Doubles& flux, bool luminous,
         const std::string& description) {
        if (!isRayFileExtension(path)) fail("path: {} must end in .tm25, .tm25ray or .ray (a ray file's names)", path);
        size_t n = 0, k = 0;
        const double* p = rows3(positions, "positions", n);
        const double* d = rows3(directions, "directions", k);
        if (k != n || flux.ndim() != 1 || static_cast<size_t>(flux.shape(0)) != n)
          fail("positions (N, 3), directions (N, 3) and flux (N,) must have the same N");
        RaySet set;
        set.header.radiantFluxFlag = !luminous;
        set.header.luminousFluxFlag = luminous;
        set.header.rayCount = n;
        set.header.description[0] = description;
        const int items = set.header.itemsPerRay();
        const int fluxItem = luminous ? set.header.luminousFluxItem() : set.header.radiantFluxItem();
        set.data.assign(n * static_cast<size_t>(items), 0.0f);
        double total = 0;
        for (size_t i = 0; i < n; ++i) {
          float* r = &set.data[i * static_cast<size_t>(items)];
          const Vec3 w = normalize(Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]));
          for (int c = 0; c < 3; ++c) {
            r[c] = static_cast<float>(p[3 * i + static_cast<size_t>(c)] * 1e3);  // the file's millimetres
            r[3 + c] = static_cast<float>(w[c]);
          }
          r[fluxItem] = static_cast<float>(flux.data()[i]);
          total += flux.data()[i];
        }
        (luminous ? set.header.luminousFlux : set.header.radiantFlux) = static_cast<float>(total);
        py::gil_scoped_release release;
        writeTm25(path, set);
      },
      "path"_a, "positions"_a, "directions"_a, "flux"_a, "luminous"_a = false, "description"_a = "",
      "Writes an IES TM-25 ray file (positions in metres, stored as the format's millimetres; flux in W, or lm "
      "with luminous=True).");
  mod.def(
      "read_ies",
      [](const std::string& path) {
        const IesProfile p = readIes(path);
        py::dict out;
        out["version"] = p.version;
        py::dict kw;
        for (const auto& [k, v] : p.keywords) kw[py::str(k)] = v;
        out["keywords"] = kw;
        out["vertical"] = py::array_t<double>(static_cast<py::ssize_t>(p.vertical.size()), p.vertical.data());
        out["horizontal"] = py::array_t<double>(static_cast<py::ssize_t>(p.horizontal.size()), p.horizontal.data());
        out["candela"] = py::array_t<double>({static_cast<py::ssize_t>(p.horizontal.size()), static_cast<py::ssize_t>(p.vertical.size())},
                                             p.candela.data());
        out["multiplier"] = p.multiplier;
        out["lumens_per_lamp"] = p.lumensPerLamp;
        out["lamps"] = p.lamps;
        out["photometric_type"] = p.photometricType == 1 ? "C" : p.photometricType == 2 ? "B" : "A";
        out["opening"] = py::make_tuple(p.width, p.length, p.height);
        out["units"] = p.unitsType == 1 ? "feet" : "metres";
        out["input_watts"] = p.inputWatts;
        out["lumens"] = p.totalFlux();
        return out;
      },
      "path"_a,
      "Reads an IES LM-63 file (1986-2019, types B and C): a dict with vertical and horizontal angles (degrees), "
      "candela (H, V), keywords, multiplier, photometric_type, opening, units and lumens (the exact integral).");
  mod.def(
      "write_ies",
      [](const std::string& path, const Doubles& vertical, const Doubles& horizontal, const Doubles& candela,
         const py::dict& keywords, double multiplier, double inputWatts) {
        if (lowerExtension(path) != ".ies") fail("path: {} must end in .ies", path);
        IesProfile p;
        if (vertical.ndim() != 1 || horizontal.ndim() != 1) fail("vertical and horizontal: must be 1D arrays of degrees");
        p.vertical.assign(vertical.data(), vertical.data() + vertical.shape(0));
        p.horizontal.assign(horizontal.data(), horizontal.data() + horizontal.shape(0));
        if (candela.ndim() != 2 || candela.shape(0) != horizontal.shape(0) || candela.shape(1) != vertical.shape(0))
          fail("candela: must be a (len(horizontal), len(vertical)) array");
        p.candela.assign(candela.data(), candela.data() + candela.size());
        for (const auto& [k, v] : keywords) p.keywords.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
        p.multiplier = multiplier;
        p.inputWatts = inputWatts;
        writeIes(path, p);
      },
      "path"_a, "vertical"_a, "horizontal"_a, "candela"_a, "keywords"_a = py::dict(), "multiplier"_a = 1.0,
      "input_watts"_a = 0.0, "Writes an IES LM-63-2019 file, type C, absolute photometry (candela (H, V)).");
  mod.def(
      "read_image",
      [](const std::string& path) {
        Image img;
        {
          py::gil_scoped_release release;
          img = readImage(path);
        }
        return imageArray(img);
      },
      "path"_a, "Reads an EXR, PFM, PNG or TIFF image as an (H, W, C) float32 array, row 0 at the top (PNG: sRGB decoded to [0, 1]).");
}

// ---- virtual luminaires -----------------------------------------------------------------------

void bindLuminaires(py::module_& mod) {
  py::class_<PyLuminaire>(mod, "Luminaire", "A virtual luminaire with ground truth (docs/LUMINAIRES.md).")
      .def_property_readonly("name", [](const PyLuminaire& l) { return l.lum->name(); })
      .def_property_readonly("parameters", [](const PyLuminaire& l) { return toPython(l.lum->parameters()); },
                             "Every parameter with its value, as the model read it.")
      .def_property_readonly("total_flux", [](const PyLuminaire& l) { return colorTuple(l.lum->totalFlux()); },
                             "(R, G, B): the model's own flux (W).")
      .def(
          "radiance",
          [](const PyLuminaire& l, const Doubles& origins, const Doubles& directions) {
            const Luminaire& lum = *l.lum;
            return colorRows(radianceOf([&](Vec3 o, Vec3 w) { return lum.radiance(o, w); }, origins, directions));
          },
          "origins"_a, "directions"_a, "The model's radiance (N, 3) along rays in its frame (backward tracing).")
      .def(
          "project",
          [](const PyLuminaire& l, const py::object& distance, const py::object& size, const py::object& res,
             double accuracy, const std::string& method, uint64_t seed, const py::object& centre) {
            GroundTruthSpec gt;
            gt.plane = plane(distance, size, res, centre);
            gt.method = named("method", [&] { return parseGroundTruthMethod(method); });
            gt.targetRelativeRmse = accuracy;
            gt.seed = seed;
            GroundTruthResult r;
            {
              py::gil_scoped_release release;
              r = projectLuminaire(*l.lum, gt);
            }
            return imageArray(r.irradiance);
          },
          "distance"_a, "size"_a, "res"_a = 256, "accuracy"_a = 0.005, "method"_a = "forward", "seed"_a = 1,
          "centre"_a = py::none(),
          "Ground-truth irradiance (H, W, 3) on the plane z = distance, to the given relative RMSE ('forward' photons "
          "or 'backward' traced radiance), row 0 at the top.");
  mod.def(
      "luminaire",
      [](const std::string& name, const py::kwargs& params) {
        nlohmann::json j = nlohmann::json::object();
        for (const auto& [k, v] : params) {
          std::string key = py::str(k).cast<std::string>();
          std::replace(key.begin(), key.end(), '_', '-');
          j[key] = toJson(v);
        }
        const auto& known = luminaireRegistry();
        if (std::none_of(known.begin(), known.end(), [&](const auto& e) { return e.name == name; }))
          named("name", [&] { return makeLuminaire(name, j); });  // the registry's message, under the keyword
        py::gil_scoped_release release;
        return PyLuminaire{std::shared_ptr<const Luminaire>(makeLuminaire(name, j))};
      },
      "name"_a,
      "A virtual luminaire ('slide-projector', 'maglite', 'led-flashlight', 'bike-light') with its parameters as "
      "keywords (focus_offset='0.8mm' is --param focus-offset=0.8mm).");
  mod.def("luminaire_names", [] {
    std::vector<std::string> names;
    for (const auto& e : luminaireRegistry()) names.push_back(e.name);
    return names;
  });
}

// ---- the command line -------------------------------------------------------------------------

void bindCli(py::module_& mod) {
  mod.def(
      "run",
      [](const std::vector<std::string>& args) {
        py::gil_scoped_release release;
        try {
          cli::run(args);
        } catch (const ParameterError& e) {
          throw Error(cli::errorMessage(e));  // the CLI's message: the --flag
        }
      },
      "args"_a,
      "Runs one luxfield command line (the arguments after 'luxfield'), in this process. Errors raise luxfield.Error "
      "with the CLI's message.");
  mod.def(
      "_options",
      [](const std::string& command) {
        auto app = cli::makeApp();
        CLI::App* sub = app->get_subcommand(command);
        py::list out;
        for (const CLI::Option* o : sub->get_options()) {
          if (o->get_lnames().empty()) continue;
          out.append(py::make_tuple("--" + o->get_lnames().front(), o->get_expected_max() == 0, o->get_default_str(),
                                    o->get_description(), o->get_expected_max() > 1));
        }
        return out;
      },
      "command"_a);
}

}  // namespace
}  // namespace luxfield::python

PYBIND11_MODULE(_core, m) {
  using namespace luxfield;
  m.doc() = "luxfield's compiled core; use the luxfield package.";
  // Progress bars are off in Python (luxfield.set_quiet(False) turns them on).
  setQuiet(true);
  setInterruptCheck(&python::pythonInterrupted);
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const ParameterError& e) {
      error(e.what());  // the keyword's name, not the CLI's --flag
    } catch (const Error& e) {
      error(cli::errorMessage(e).c_str());
    } catch (const CLI::CallForHelp&) {
      error("help was asked for: run luxfield --help in a shell");
    } catch (const CLI::Error& e) {
      error(e.what());
    }
  });
  m.def("set_quiet", &setQuiet, "quiet"_a, "Progress bars off (True, the default in Python) or on.");
  m.def("set_threads", [](int threads) { python::named("threads", [&] { setThreadCount(threads); }); }, "threads"_a, "Worker threads (0 = all cores).");
  python::bindLightField(m);
  python::bindFormats(m);
  python::bindLuminaires(m);
  python::bindCli(m);
}
