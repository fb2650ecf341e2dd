// luxfield._core: the lighting industry's formats (IES TM-25 ray files, IES LM-63) and images as
// numpy arrays.
#include "convert.h"
#include "luxfield/image/io.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/util/fileio.h"

using namespace pybind11::literals;

namespace luxfield::python {

// The arrays as a TM-25 ray set: positions in metres (the format's millimetres), unit directions,
// flux in W or lm.
void writeRayArrays(const std::string& path, const Doubles& positions, const Doubles& directions,
                    const Doubles& flux, bool luminous, const std::string& description) {
  if (!isRayFileExtension(path))
    fail("path: {} must end in .tm25, .tm25ray or .ray (a ray file's names)", path);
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
}

void bindRayFiles(py::module_& mod) {
  mod.def(
      "read_tm25",
      [](const std::string& path) {
        RaySet set;
        {
          py::gil_scoped_release release;
          set = readTm25(path);
        }
        const size_t n = set.size();
        py::array_t<double> pos({static_cast<py::ssize_t>(n), py::ssize_t{3}}),
            dir({static_cast<py::ssize_t>(n), py::ssize_t{3}}), flux(static_cast<py::ssize_t>(n));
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
      "Reads an IES TM-25 ray file: a dict with positions (N, 3, metres), unit directions (N, 3), "
      "flux (N,), "
      "flux_unit ('W' or 'lm') and header (the file's fields).");
  mod.def(
      "write_tm25", &writeRayArrays, "path"_a, "positions"_a, "directions"_a, "flux"_a,
      "luminous"_a = false, "description"_a = "",
      "Writes an IES TM-25 ray file (positions in metres, stored as the format's millimetres; flux "
      "in W, or lm "
      "with luminous=True).");
}

// An EULUMDAT file as a dict: its header as the file states it, the stored planes' intensities
// (cd/klm), and its far field as read_ies gives one (candela on LM-63's angles).
py::dict readLdtDict(const std::string& path) {
  const EulumdatFile f = readEulumdat(path);
  const IesProfile p = eulumdatProfile(f);
  const auto array = [](const std::vector<double>& v) {
    return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
  };
  py::dict out;
  out["company"] = f.company;
  out["luminaire"] = f.luminaireName;
  out["luminaire_number"] = f.luminaireNumber;
  out["report_number"] = f.reportNumber;
  out["date"] = f.dateUser;
  out["type"] = f.type;
  out["symmetry"] = f.symmetry;
  out["c"] = array(f.c);
  out["gamma"] = array(f.gamma);
  out["intensities"] = py::array_t<double>(
      {static_cast<py::ssize_t>(f.storedPlanes()), static_cast<py::ssize_t>(f.gamma.size())},
      f.values.data());
  py::list lamps;
  for (const EulumdatLampSet& l : f.lamps)
    lamps.append(py::dict("count"_a = l.count, "type"_a = l.type, "flux"_a = l.flux,
                          "colour"_a = l.colour, "colour_rendering"_a = l.colourRendering,
                          "watts"_a = l.watts));
  out["lamps"] = lamps;
  out["light_output_ratio"] = f.lightOutputRatio;
  out["downward_flux_fraction"] = f.downwardFraction;
  out["conversion_factor"] = f.conversionFactor;
  out["luminaire_mm"] = py::make_tuple(f.length, f.width, f.height);
  out["luminous_area_mm"] = py::make_tuple(f.areaLength, f.areaWidth);
  out["vertical"] = array(p.vertical);
  out["horizontal"] = array(p.horizontal);
  std::vector<double> candela(p.candela.size());
  for (size_t i = 0; i < candela.size(); ++i) candela[i] = p.candela[i] * p.scale();
  out["candela"] = py::array_t<double>(
      {static_cast<py::ssize_t>(p.horizontal.size()), static_cast<py::ssize_t>(p.vertical.size())},
      candela.data());
  out["lumens"] = p.totalFlux();
  return out;
}

// A far field in candela (H, V) on LM-63's angles, written as EULUMDAT with the header's fields
// (read_ldt's keys: company, luminaire, luminaire_number, report_number, date, lamps; the first
// lamp set's flux makes the file's cd/klm, else its photometry is absolute).
void writeLdtArrays(const std::string& path, const Doubles& vertical, const Doubles& horizontal,
                    const Doubles& candela, const py::dict& header) {
  if (lowerExtension(path) != ".ldt") fail("path: {} must end in .ldt", path);
  if (vertical.ndim() != 1 || horizontal.ndim() != 1)
    fail("vertical and horizontal: must be 1D arrays of degrees");
  if (candela.ndim() != 2 || candela.shape(0) != horizontal.shape(0) ||
      candela.shape(1) != vertical.shape(0))
    fail("candela: must be a (len(horizontal), len(vertical)) array");
  IesProfile p;
  p.vertical.assign(vertical.data(), vertical.data() + vertical.shape(0));
  p.horizontal.assign(horizontal.data(), horizontal.data() + horizontal.shape(0));
  p.candela.assign(candela.data(), candela.data() + candela.size());
  const auto text = [&](const char* key) {
    return header.contains(key) ? py::str(header[key]).cast<std::string>() : std::string();
  };
  std::optional<EulumdatLampSet> lamp;
  if (header.contains("lamps") && py::len(header["lamps"]) > 0) {
    const py::dict l = header["lamps"].cast<py::list>()[0].cast<py::dict>();
    lamp = EulumdatLampSet{};
    lamp->count = l.contains("count") ? l["count"].cast<int>() : 1;
    lamp->flux = l.contains("flux") ? l["flux"].cast<double>() : 0;
    lamp->type = l.contains("type") ? py::str(l["type"]).cast<std::string>() : "";
    lamp->watts = l.contains("watts") ? l["watts"].cast<double>() : 0;
    if (lamp->count > 0 && !(lamp->flux > 0 && std::isfinite(lamp->flux)))
      fail("header: lamps[0].flux: a positive flux in lm, got {}", lamp->flux);
    if (lamp->count > 0) {
      p.lamps = lamp->count;
      p.lumensPerLamp = lamp->flux / lamp->count;
    }
    if (!lamp->type.empty()) p.keywords.emplace_back("LAMP", lamp->type);
    p.inputWatts = lamp->watts;
  }
  // Checked as an LM-63 file of it would be (angles increasing and spanning a symmetry, candela
  // finite and not negative), before the conversion reads it.
  p = parseIes(formatIes(p), path);
  EulumdatFile f = eulumdatFromProfile(p);
  f.company = text("company");
  f.luminaireName = text("luminaire");
  f.luminaireNumber = text("luminaire_number");
  f.reportNumber = text("report_number");
  f.dateUser = text("date");
  writeEulumdat(path, f);
}

void bindLdtFiles(py::module_& mod) {
  mod.def("read_ldt", &readLdtDict, "path"_a,
          "Reads an EULUMDAT file (every symmetry): a dict with its header (company, luminaire, "
          "symmetry, lamps, light_output_ratio, ...), c and gamma angles, the stored planes' "
          "intensities (planes, gamma) in cd/klm, and its far field as read_ies gives one: "
          "vertical and horizontal angles, candela (H, V) and lumens.");
  mod.def("write_ldt", &writeLdtArrays, "path"_a, "vertical"_a, "horizontal"_a, "candela"_a,
          "header"_a = py::dict(),
          "Writes a far field (candela (H, V) on vertical and horizontal angles, as read_ies and "
          "read_ldt give it) as EULUMDAT: the symmetry it has, cd/klm of header['lamps'][0]'s "
          "flux (else absolute photometry), the header's company, luminaire, luminaire_number, "
          "report_number and date (read_ldt's keys). The file is read back before it is written.");
}

void bindIesFiles(py::module_& mod) {
  mod.def(
      "read_ies",
      [](const std::string& path) {
        const IesProfile p = readIes(path);
        py::dict out;
        out["version"] = p.version;
        py::dict kw;
        for (const auto& [k, v] : p.keywords) kw[py::str(k)] = v;
        out["keywords"] = kw;
        out["vertical"] =
            py::array_t<double>(static_cast<py::ssize_t>(p.vertical.size()), p.vertical.data());
        out["horizontal"] =
            py::array_t<double>(static_cast<py::ssize_t>(p.horizontal.size()), p.horizontal.data());
        out["candela"] = py::array_t<double>({static_cast<py::ssize_t>(p.horizontal.size()),
                                              static_cast<py::ssize_t>(p.vertical.size())},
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
      "Reads an IES LM-63 file (1986-2019, types B and C): a dict with vertical and horizontal "
      "angles (degrees), "
      "candela (H, V), keywords, multiplier, photometric_type, opening, units and lumens (the "
      "exact integral).");
  mod.def(
      "write_ies",
      [](const std::string& path, const Doubles& vertical, const Doubles& horizontal,
         const Doubles& candela, const py::dict& keywords, double multiplier, double inputWatts) {
        if (lowerExtension(path) != ".ies") fail("path: {} must end in .ies", path);
        IesProfile p;
        if (vertical.ndim() != 1 || horizontal.ndim() != 1)
          fail("vertical and horizontal: must be 1D arrays of degrees");
        p.vertical.assign(vertical.data(), vertical.data() + vertical.shape(0));
        p.horizontal.assign(horizontal.data(), horizontal.data() + horizontal.shape(0));
        if (candela.ndim() != 2 || candela.shape(0) != horizontal.shape(0) ||
            candela.shape(1) != vertical.shape(0))
          fail("candela: must be a (len(horizontal), len(vertical)) array");
        p.candela.assign(candela.data(), candela.data() + candela.size());
        for (const auto& [k, v] : keywords)
          p.keywords.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
        p.multiplier = multiplier;
        p.inputWatts = inputWatts;
        writeIes(path, p);
      },
      "path"_a, "vertical"_a, "horizontal"_a, "candela"_a, "keywords"_a = py::dict(),
      "multiplier"_a = 1.0, "input_watts"_a = 0.0,
      "Writes an IES LM-63-2019 file, type C, absolute photometry (candela (H, V)).");
}

void bindImages(py::module_& mod) {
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
      "path"_a,
      "Reads an EXR, PFM, PNG or TIFF image as an (H, W, C) float32 array, row 0 at the top (PNG: "
      "sRGB decoded to [0, 1]).");
}

void bindFormats(py::module_& mod) {
  bindRayFiles(mod);
  bindIesFiles(mod);
  bindLdtFiles(mod);
  bindImages(mod);
}

}  // namespace luxfield::python
