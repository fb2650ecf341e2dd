// luxfield._core: the virtual luminaires with their ground truth.
#include "convert.h"
#include "luxfield/luminaire/groundtruth.h"

using namespace pybind11::literals;

namespace luxfield::python {

// A virtual luminaire with its parameters as keywords ('_' for '-'); an unknown name raises the
// registry's message under the keyword.
PyLuminaire makeLuminaireFromKeywords(const std::string& name, const py::kwargs& params) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : params) {
    std::string key = py::str(k).cast<std::string>();
    std::replace(key.begin(), key.end(), '_', '-');
    j[key] = toJson(v);
  }
  const auto& known = luminaireRegistry();
  if (std::none_of(known.begin(), known.end(), [&](const auto& e) { return e.name == name; }))
    named("name",
          [&] { return makeLuminaire(name, j); });  // the registry's message, under the keyword
  py::gil_scoped_release release;
  return PyLuminaire{std::shared_ptr<const Luminaire>(makeLuminaire(name, j))};
}

void bindLuminaires(py::module_& mod) {
  py::class_<PyLuminaire>(mod, "Luminaire",
                          "A virtual luminaire with ground truth (docs/LUMINAIRES.md).")
      .def_property_readonly("name", [](const PyLuminaire& l) { return l.lum->name(); })
      .def_property_readonly(
          "parameters", [](const PyLuminaire& l) { return toPython(l.lum->parameters()); },
          "Every parameter with its value, as the model read it.")
      .def_property_readonly(
          "total_flux", [](const PyLuminaire& l) { return colorTuple(l.lum->totalFlux()); },
          "(R, G, B): the model's own flux (W).")
      .def(
          "radiance",
          [](const PyLuminaire& l, const Doubles& origins, const Doubles& directions) {
            const Luminaire& lum = *l.lum;
            return colorRows(radianceOf([&](Vec3 o, Vec3 w) { return lum.radiance(o, w); }, origins,
                                        directions));
          },
          "origins"_a, "directions"_a,
          "The model's radiance (N, 3) along rays in its frame (backward tracing).")
      .def(
          "project",
          [](const PyLuminaire& l, const py::object& distance, const py::object& size,
             const py::object& res, double accuracy, const std::string& method, uint64_t seed,
             const py::object& centre) {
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
          "distance"_a, "size"_a, "res"_a = 256, "accuracy"_a = 0.005, "method"_a = "forward",
          "seed"_a = 1, "centre"_a = py::none(),
          "Ground-truth irradiance (H, W, 3) on the plane z = distance, to the given relative RMSE "
          "('forward' photons "
          "or 'backward' traced radiance), row 0 at the top.");
  mod.def(
      "luminaire", &makeLuminaireFromKeywords, "name"_a,
      "A virtual luminaire ('slide-projector', 'maglite', 'led-flashlight', 'bike-light') with its "
      "parameters as "
      "keywords (focus_offset='0.8mm' is --param focus-offset=0.8mm).");
  mod.def("luminaire_names", [] {
    std::vector<std::string> names;
    for (const auto& e : luminaireRegistry()) names.push_back(e.name);
    return names;
  });
}

}  // namespace luxfield::python
