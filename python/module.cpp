// The Python module's compiled core (luxfield._core): the light field, its sampler, the formats,
// the virtual luminaires and the command line, with numpy arrays in and out. The package
// python/luxfield/__init__.py re-exports it and adds the keyword wrappers of the commands.
// docs/PYTHON.md.
#include "cli.h"
#include "commands.h"
#include "convert.h"
#include "luxfield/util/progress.h"

using namespace pybind11::literals;

namespace luxfield::python {

using LightFieldClass = py::class_<PyLightField>;

// Opening and saving.
void addLightFieldFiles(LightFieldClass& cls) {
  cls.def_static(
         "open",
         [](const std::string& path, const std::string& storage,
            const std::string& reconstruction) {
           const StorageKind kind = named("storage", [&] { return parseStorageKind(storage); });
           const FieldReconstruction r =
               named("reconstruction", [&] { return parseFieldReconstruction(reconstruction); });
           py::gil_scoped_release release;
           return PyLightField{std::make_shared<const LightField>(readLightField(path, kind, r)),
                               path, r};
         },
         "path"_a, "storage"_a = "float32", "reconstruction"_a = "nonnegative",
         "Reads a light field file (.lf.exr); storage 'float32', 'half' or 'rgbe'. reconstruction: "
         "the field every "
         "method reads (docs/METHOD.md section 3.1): 'nonnegative' (the measurement made "
         "non-negative, its flux kept: "
         "radiance, projections and photons agree), 'clamped' (the measured coefficients, clamped "
         "after each "
         "reconstruction: the paper) or 'signed' (as measured; projections keep negative "
         "irradiance, no sampler).")
      .def(
          "save",
          [](const PyLightField& self, const std::string& path) {
            py::gil_scoped_release release;
            writeLightField(path, *self.lf);
          },
          "path"_a, "Writes the light field (atomically; the folder must exist).");
}

// The geometry and header.
// The geometry: the views on S, the windows on M, their pitch, spacing and shift.
void addLightFieldProperties(LightFieldClass& cls) {
  cls.def_property_readonly(
         "path", [](const PyLightField& s) { return s.path; },
         "The file it was opened from ('' if none).")
      .def_property_readonly(
          "reconstruction", [](const PyLightField& s) { return toString(s.reconstruction); },
          "The field read: 'nonnegative', 'clamped' or 'signed'.")
      .def_property_readonly(
          "coefficient_kind",
          [](const PyLightField& s) { return toString(s.lf->info().coefficients); },
          "What the coefficients are: 'measured' or 'nonnegative'.")
      .def_property_readonly(
          "views",
          [](const PyLightField& s) {
            return py::make_tuple(s.lf->geometry().Nu, s.lf->geometry().Nv);
          },
          "(Nu, Nv): the filter grid on S.")
      .def_property_readonly(
          "window",
          [](const PyLightField& s) {
            return py::make_tuple(s.lf->geometry().W, s.lf->geometry().H);
          },
          "(W, H): pixels of each view's window on M.")
      .def_property_readonly(
          "pitch",
          [](const PyLightField& s) {
            return py::make_tuple(s.lf->geometry().ds, s.lf->geometry().dt);
          },
          "(ds, dt): the pixel pitch on M, metres.")
      .def_property_readonly(
          "spacing",
          [](const PyLightField& s) {
            return py::make_tuple(s.lf->geometry().du, s.lf->geometry().dv);
          },
          "(du, dv): the grid step on S, metres.")
      .def_property_readonly(
          "shift",
          [](const PyLightField& s) {
            return py::make_tuple(s.lf->geometry().sw, s.lf->geometry().sh);
          },
          "(sw, sh): pixels the window moves per view.");
}

// The planes' distances and the header: the basis, the prefilter, the storage, the unit, the flux.
void addLightFieldHeader(LightFieldClass& cls) {
  cls.def_property_readonly(
         "zS", [](const PyLightField& s) { return s.lf->geometry().zS; },
         "S's distance from the front reference plane, metres.")
      .def_property_readonly(
          "d", [](const PyLightField& s) { return s.lf->geometry().d; }, "S to M, metres.")
      .def_property_readonly(
          "basis", [](const PyLightField& s) { return s.lf->info().basis; },
          "The reconstruction basis ('bellq', 'hat', ...).")
      .def_property_readonly(
          "prefilter", [](const PyLightField& s) { return toString(s.lf->info().prefilter); },
          "'dual', 'box' or 'pinhole'.")
      .def_property_readonly(
          "storage", [](const PyLightField& s) { return toString(s.lf->storageKind()); },
          "'float32' or 'rgbe'.")
      .def_property_readonly(
          "unit", [](const PyLightField& s) { return s.lf->info().unit; },
          "Unit of E on M ('W/m^2', 'relative').")
      .def_property_readonly(
          "total_flux", [](const PyLightField& s) { return colorTuple(s.lf->totalFlux()); },
          "(R, G, B): Eq. 10's flux in closed form, in the unit of E times m^2.");
}

// The coefficients, the header as a dict, radiance and projections.
// E_mn as an (Nv, Nu, H, W, 3) array: a read-only view without a copy for float32 storage (it
// keeps the light field alive), a decoded copy otherwise.
py::array_t<float> coefficientArray(py::object self) {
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
}

void addLightFieldQueries(LightFieldClass& cls) {
  cls.def_property_readonly(
         "coefficients", &coefficientArray,
         "E_mn as an (Nv, Nu, H, W, 3) float32 array, rows from the bottom of the window: "
         "read-only and "
         "without a copy for float32 storage, a decoded copy for rgbe.")
      .def(
          "info", [](const PyLightField& s) { return toPython(cli::infoJson(*s.lf, s.path)); },
          "The header and summary as a dict: what `luxfield info --json` prints.")
      .def(
          "radiance",
          [](const PyLightField& s, const Doubles& origins, const Doubles& directions,
             const std::string& method) {
            const Reconstruction r = named("method", [&] { return parseReconstruction(method); });
            const LightField& lf = *s.lf;
            const bool clamp = s.reconstruction != FieldReconstruction::Signed;
            return colorRows(radianceOf(
                [&](Vec3 o, Vec3 w) {
                  if (clamp) return lf.radiance(o, w, r);
                  return w.z > 0 ? lf.radianceUnclamped(toTwoPlane(lf.geometry(), o, w), r)
                                 : Color{0, 0, 0};
                },
                origins, directions));
          },
          "origins"_a, "directions"_a, "method"_a = "exact",
          "Radiance (N, 3) along rays (N, 3 origins and directions in the luminaire frame, "
          "directions towards +z; "
          "normalised here): Eq. 8 ('exact') or Eq. 16 ('approx') of the field read (clamped at 0 "
          "unless 'signed').")
      .def(
          "project",
          [](const PyLightField& s, const py::object& distance, const py::object& size,
             const py::object& res, const std::string& method, const py::object& centre) {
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
          "Irradiance (H, W, 3) on the plane z = distance (metres or '750mm'), size one length or "
          "two, res one "
          "count or (W, H); row 0 at the top, as `luxfield project` writes it (negative irradiance "
          "kept only for "
          "'signed').");
}

// Photons from uniform numbers u (N, 4): (origins, directions, powers), each (N, 3), emitted in
// batches in parallel.
py::tuple samplePhotons(const PySampler& s, const Doubles& u) {
  if (u.ndim() != 2 || u.shape(1) != 4)
    fail("u: must be an (N, 4) array of uniform numbers in [0, 1)");
  const size_t n = static_cast<size_t>(u.shape(0));
  const double* p = u.data();
  for (size_t i = 0; i < 4 * n; ++i)
    if (!(p[i] >= 0 && p[i] < 1)) fail("u: {} is not in [0, 1)", p[i]);
  py::array_t<double> origins({static_cast<py::ssize_t>(n), py::ssize_t{3}}),
      directions({static_cast<py::ssize_t>(n), py::ssize_t{3}}),
      powers({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  double *o = origins.mutable_data(), *d = directions.mutable_data(), *w = powers.mutable_data();
  {
    py::gil_scoped_release release;
    constexpr int64_t kBatch =
        4096;  // photons emitted in batches (EmissionSampler::sample(span, span))
    parallelFor(0, (static_cast<int64_t>(n) + kBatch - 1) / kBatch, [&](int64_t b) {
      const size_t first = static_cast<size_t>(b * kBatch), last = std::min(n, first + kBatch);
      std::vector<Uniform4> batch(last - first);
      std::vector<EmissionSample> emitted(batch.size());
      for (size_t i = first; i < last; ++i)
        batch[i - first] = {p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]};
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
}

void bindSampler(py::module_& mod) {
  py::class_<PySampler>(
      mod, "EmissionSampler",
      "Constant-time importance sampling of a light field's emission (docs/SAMPLING.md).")
      .def(
          py::init([](const PyLightField& lf, const std::string& lookup, const std::string& cell,
                      const std::string& layout) {
            const SamplerOptions o{named("lookup", [&] { return parseLookup(lookup); }),
                                   named("cell", [&] { return parseCellSampling(cell); }),
                                   named("layout", [&] { return parseTableLayout(layout); })};
            if (lf.reconstruction == FieldReconstruction::Signed)
              fail(
                  "light_field: opened with reconstruction='signed', whose negative radiance "
                  "photons cannot carry; "
                  "open it 'nonnegative' (the default) or 'clamped'");
            py::gil_scoped_release release;
            return PySampler{lf.lf, std::make_unique<EmissionSampler>(*lf.lf, o)};
          }),
          "light_field"_a, "lookup"_a = "alias", "cell"_a = "exact", "layout"_a = "views",
          "Builds the emission table; lookup 'alias', 'inverted' or 'binary', cell 'exact' or "
          "'uniform', layout "
          "'views' (compact, batched; exact cell sampling) or 'cells' (the paper's 4D cell table).")
      .def(
          "sample", &samplePhotons, "u"_a,
          "Photons from uniform numbers u (N, 4): (origins, directions, powers), each (N, 3); "
          "origins on S in the "
          "luminaire frame, unit directions, powers in W per sample (emit N photons with power / N "
          "each). On the "
          "non-negative field (the default) they are equal-power photons whose histogram estimates "
          "its projection; "
          "on 'clamped' they carry the clamped reconstruction scaled onto Eq. 10's flux "
          "(docs/SAMPLING.md).")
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
          "origins"_a, "directions"_a,
          "The density (N,) of rays leaving S: per m^2 of S and per steradian.")
      .def_property_readonly(
          "proposal_flux", [](const PySampler& s) { return s.sampler->proposalFlux(); },
          "The proposal's integral (W, mean of RGB).")
      .def_property_readonly(
          "cells", [](const PySampler& s) { return s.sampler->cellCount(); },
          "Cells in the table.");
}

void bindLightField(py::module_& mod) {
  LightFieldClass cls(
      mod, "LightField",
      "A measured light field (docs/FORMAT.md): views of E_mn on M, reconstructed exactly.");
  addLightFieldFiles(cls);
  addLightFieldProperties(cls);
  addLightFieldHeader(cls);
  addLightFieldQueries(cls);
  bindSampler(mod);
}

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
      "Runs one luxfield command line (the arguments after 'luxfield'), in this process. Errors "
      "raise luxfield.Error "
      "with the CLI's message.");
  mod.def(
      "_options",
      [](const std::string& command) {
        auto app = cli::makeApp();
        CLI::App* sub = app->get_subcommand(command);
        py::list out;
        for (const CLI::Option* o : sub->get_options()) {
          if (o->get_lnames().empty()) continue;
          out.append(py::make_tuple("--" + o->get_lnames().front(), o->get_expected_max() == 0,
                                    o->get_default_str(), o->get_description(),
                                    o->get_expected_max() > 1, o->get_type_name()));
        }
        return out;
      },
      "command"_a);
}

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
  m.def("set_quiet", &setQuiet, "quiet"_a,
        "Progress bars off (True, the default in Python) or on.");
  m.def(
      "set_threads",
      [](int threads) { python::named("threads", [&] { setThreadCount(threads); }); }, "threads"_a,
      "Worker threads (0 = all cores).");
  python::bindLightField(m);
  python::bindFormats(m);
  python::bindLuminaires(m);
  python::bindCommands(m);
  python::bindCli(m);
}
