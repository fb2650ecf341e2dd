// What the Python module's parts share (python/*.cpp): Python values to the library's (numbers,
// lengths, sizes, resolutions, planes; wrong types raise TypeError naming the parameter, values
// out of range luxfield.Error), images and rows to numpy arrays, and the light field's handle.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "luxfield/image/image.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/error.h"
#include "luxfield/util/json.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/units.h"

namespace py = pybind11;

namespace luxfield::python {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// JSON <-> Python through the json module (dicts, lists, numbers, strings as they are).
inline py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}
inline nlohmann::json toJson(const py::handle& o) {
  return parseJsonText(py::module_::import("json").attr("dumps")(o).cast<std::string>(),
                       "a Python value");
}

// Arguments of the wrong type raise TypeError naming the parameter and what it got (never
// pybind11's "Unable to cast"); values of the right type but out of range raise luxfield.Error.
[[noreturn]] inline void typeError(const py::handle& v, const char* what, const char* expected) {
  throw py::type_error(
      fmt::format("{}: expected {}, got {} {}", what, expected,
                  py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(),
                  py::repr(v).cast<std::string>()));
}

// A real number: a Python or numpy int or float (not a bool, not a string).
inline double real(const py::handle& v, const char* what, const char* expected = "a number") {
  if (v.is_none() || py::isinstance<py::bool_>(v) || py::isinstance<py::str>(v) ||
      !PyNumber_Check(v.ptr()))
    typeError(v, what, expected);
  const double x = PyFloat_AsDouble(v.ptr());
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    fail("{}: {} is beyond a double", what, py::repr(v).cast<std::string>());
  }
  return x;
}

// A whole number in [lo, hi]: a Python or numpy integer (a float, even 3.0, is a TypeError).
inline long long integer64(const py::handle& v, const char* what, long long lo, long long hi) {
  if (v.is_none() || py::isinstance<py::bool_>(v) || !PyIndex_Check(v.ptr()))
    typeError(v, what, "an integer");
  int overflow = 0;
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  const long long n = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || n < lo || n > hi)
    fail("{}: {} is outside {} .. {}", what, py::repr(v).cast<std::string>(), lo, hi);
  return n;
}
inline int integer(const py::handle& v, const char* what, long long lo, long long hi) {
  return static_cast<int>(integer64(v, what, lo, hi));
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
inline double length(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) return parseLength(v.cast<std::string>(), what);
  const double x = real(v, what, "a length (metres, or a string such as '30mm')");
  if (!std::isfinite(x)) fail("{}: must be finite, got {}", what, x);
  return x;
}
// A size: one length (square) or two.
inline std::pair<double, double> size2(const py::handle& v, const char* what) {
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
inline std::pair<int, int> res2(const py::handle& v) {
  if (py::isinstance<py::sequence>(v) && !py::isinstance<py::str>(v)) {
    const auto seq = v.cast<py::sequence>();
    if (seq.size() != 2) fail("res: give one count of pixels or two");
    return {integer(seq[0], "res", 1, kMaxImageSide), integer(seq[1], "res", 1, kMaxImageSide)};
  }
  const int n = integer(v, "res", 1, kMaxImageSide);
  return {n, n};
}

inline ProjectionSpec plane(const py::handle& distance, const py::handle& size,
                            const py::handle& res, const py::handle& centre) {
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
inline py::array_t<float> imageArray(const Image& img) {
  py::array_t<float> out({static_cast<py::ssize_t>(img.height()),
                          static_cast<py::ssize_t>(img.width()),
                          static_cast<py::ssize_t>(img.channels())});
  std::copy(img.data().begin(), img.data().end(), out.mutable_data());
  return out;
}

// (N, 3) rows of an array, checked.
inline const double* rows3(const Doubles& a, const char* what, size_t& n) {
  if (a.ndim() != 2 || a.shape(1) != 3) fail("{}: must be an (N, 3) array", what);
  n = static_cast<size_t>(a.shape(0));
  return a.data();
}

inline py::array_t<double> colorRows(const std::vector<Color>& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.size()), py::ssize_t{3}});
  double* o = out.mutable_data();
  for (size_t i = 0; i < c.size(); ++i)
    for (size_t k = 0; k < 3; ++k) o[3 * i + k] = c[i][k];
  return out;
}

inline py::tuple colorTuple(const Color& c) { return py::make_tuple(c.r, c.g, c.b); }

// Ctrl-C: progress loops ask, at most every 50 ms on the main thread, whether Python has a signal.
inline bool pythonInterrupted() {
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

inline std::vector<Color> radianceOf(const std::function<Color(Vec3, Vec3)>& f,
                                     const Doubles& origins, const Doubles& directions) {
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

void bindLightField(py::module_& mod);
void bindFormats(py::module_& mod);
void bindLuminaires(py::module_& mod);
void bindCommands(py::module_& mod);

}  // namespace luxfield::python
