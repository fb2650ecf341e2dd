#include "luxfield/photometry/eulumdat.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

constexpr int kMaxPlanes = 3600, kMaxIntensities = 3600, kMaxLampSets = 100;

// The file's lines (CRLF or LF), read one after another, each number naming its line when it is
// not one.
class LdtLines {
 public:
  LdtLines(const std::string& text, std::string name) : name_(std::move(name)) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(line);
    }
  }
  const std::string& name() const { return name_; }
  size_t next() const { return at_; }  // 0-based index of the next line

  std::string text(const char* what) {
    if (at_ >= lines_.size()) fail("{}: line {}: the file ends before {}", name_, at_ + 1, what);
    std::string s = lines_[at_++];
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  // A number, with a comma or a point for its decimals.
  double number(const char* what) {
    const std::string s = text(what);
    std::string t = s;
    std::replace(t.begin(), t.end(), ',', '.');
    double v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v))
      fail("{}: line {}: {} '{}' is not a number", name_, at_, what, s);
    return v;
  }
  int integer(const char* what, int lo, int hi) {
    const double v = number(what);
    if (v != std::floor(v) || v < lo || v > hi)
      fail("{}: line {}: {} is {}, not a whole number in {} .. {}", name_, at_, what, v, lo, hi);
    return static_cast<int>(v);
  }
  // What is left must be empty lines.
  void finish() const {
    for (size_t i = at_; i < lines_.size(); ++i)
      if (lines_[i].find_first_not_of(" \t") != std::string::npos)
        fail("{}: line {}: '{}' after the last intensity (the counts say the file ends at line {})",
             name_, i + 1, lines_[i], at_);
  }

 private:
  std::string name_;
  std::vector<std::string> lines_;
  size_t at_ = 0;
};

void readLdtHeader(LdtLines& in, EulumdatFile& f) {
  f.company = in.text("the company line");
  f.type = in.integer("the type indicator Ityp", 0, 3);
  f.symmetry = in.integer("the symmetry indicator Isym", 0, 4);
  f.planes = in.integer("the number of C planes Mc", 1, kMaxPlanes);
  f.planeStep = in.number("the C plane distance Dc");
  f.intensities = in.integer("the number of intensities per plane Ng", 1, kMaxIntensities);
  f.gammaStep = in.number("the intensity distance Dg");
  if (f.planeStep < 0 || f.gammaStep < 0)
    fail("{}: the C plane distance {} and the intensity distance {} must be >= 0", in.name(),
         f.planeStep, f.gammaStep);
  if ((f.symmetry == 2 && f.planes % 2 != 0) ||
      ((f.symmetry == 3 || f.symmetry == 4) && f.planes % 4 != 0))
    fail("{}: line 4: {} C planes cannot hold symmetry {} (it needs a multiple of {})", in.name(),
         f.planes, f.symmetry, f.symmetry == 2 ? 2 : 4);
  f.reportNumber = in.text("the measurement report number");
  f.luminaireName = in.text("the luminaire name");
  f.luminaireNumber = in.text("the luminaire number");
  f.fileName = in.text("the file name");
  f.dateUser = in.text("the date and user");
  f.length = in.number("the luminaire's length");
  f.width = in.number("the luminaire's width");
  f.height = in.number("the luminaire's height");
  f.areaLength = in.number("the luminous area's length");
  f.areaWidth = in.number("the luminous area's width");
  for (double& h : f.areaHeight) h = in.number("a luminous area height");
  f.downwardFraction = in.number("the downward flux fraction");
  f.lightOutputRatio = in.number("the light output ratio");
  f.conversionFactor = in.number("the intensities' conversion factor");
  if (!(f.conversionFactor > 0))
    fail("{}: line {}: the conversion factor {} must be positive", in.name(), in.next(),
         f.conversionFactor);
  f.tilt = in.number("the tilt");
}

void readLdtLamps(LdtLines& in, EulumdatFile& f) {
  const int n = in.integer("the number of lamp sets", 1, kMaxLampSets);
  f.lamps.resize(static_cast<size_t>(n));
  for (EulumdatLampSet& l : f.lamps) {
    l.count = in.integer("a lamp set's number of lamps", -1000000, 1000000);
    if (l.count == 0) fail("{}: line {}: a lamp set of 0 lamps", in.name(), in.next());
  }
  for (EulumdatLampSet& l : f.lamps) l.type = in.text("a lamp set's type");
  for (EulumdatLampSet& l : f.lamps) {
    l.flux = in.number("a lamp set's flux");
    if (!(l.flux > 0))
      fail("{}: line {}: a lamp set's flux {} lm must be positive", in.name(), in.next(), l.flux);
  }
  for (EulumdatLampSet& l : f.lamps) l.colour = in.text("a lamp set's colour");
  for (EulumdatLampSet& l : f.lamps) l.colourRendering = in.text("a lamp set's colour rendering");
  for (EulumdatLampSet& l : f.lamps) l.watts = in.number("a lamp set's wattage");
  for (double& r : f.directRatios) r = in.number("a direct ratio");
}

// Increasing angles within [lo, hi], their first at lo.
void readAngles(LdtLines& in, std::vector<double>& out, int count, const char* what, double lo,
                double hi) {
  out.resize(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    out[static_cast<size_t>(i)] = in.number(what);
    const double a = out[static_cast<size_t>(i)];
    if (a < lo - 1e-9 || a > hi + 1e-9)
      fail("{}: line {}: {} {} is outside {} .. {} degrees", in.name(), in.next(), what, a, lo, hi);
    if (i > 0 && !(a > out[static_cast<size_t>(i) - 1]))
      fail("{}: line {}: {} are not increasing ({} then {})", in.name(), in.next(), what,
           out[static_cast<size_t>(i) - 1], a);
  }
  if (std::abs(out.front() - lo) > 1e-9)
    fail("{}: {} begin at {}, not {} degrees", in.name(), what, out.front(), lo);
}

// The stored planes span what their symmetry says: C0 to C180 (Isym 2), C270 through C0 to C90
// (3), C0 to C90 (4).
void checkStoredPlanes(const EulumdatFile& f, const std::string& name) {
  const auto at = [&](int k) { return f.c[static_cast<size_t>(k % f.planes)]; };
  const int first = f.firstPlane(), last = first + f.storedPlanes() - 1;
  const auto expect = [&](int k, double angle) {
    if (std::abs(at(k) - angle) > 1e-6)
      fail("{}: symmetry {} stores the planes from C{} to C{}, but the C angles give {} to {}",
           name, f.symmetry, f.symmetry == 3 ? 270 : 0, f.symmetry == 2 ? 180 : 90, at(first),
           at(last));
  };
  if (f.symmetry == 2) expect(last, 180);
  if (f.symmetry == 3) {
    expect(first, 270);
    expect(last, 90);
  }
  if (f.symmetry == 4) expect(last, 90);
}

}  // namespace

int EulumdatFile::firstPlane() const { return symmetry == 3 ? 3 * planes / 4 : 0; }

int EulumdatFile::storedPlanes() const {
  switch (symmetry) {
    case 1:
      return 1;
    case 2:
    case 3:
      return planes / 2 + 1;
    case 4:
      return planes / 4 + 1;
    default:
      return planes;
  }
}

EulumdatFile parseEulumdat(const std::string& text, const std::string& name) {
  LdtLines in(text, name);
  EulumdatFile f;
  readLdtHeader(in, f);
  readLdtLamps(in, f);
  readAngles(in, f.c, f.planes, "the C angles", 0, 360 - 1e-9);
  readAngles(in, f.gamma, f.intensities, "the gamma angles", 0, 180);
  checkStoredPlanes(f, name);
  const size_t count = static_cast<size_t>(f.storedPlanes()) * static_cast<size_t>(f.intensities);
  f.values.resize(count);
  for (size_t i = 0; i < count; ++i) {
    f.values[i] = in.number("an intensity");
    if (f.values[i] < 0)
      fail("{}: line {}: intensity {} is negative ({} cd/klm)", name, in.next(), i + 1,
           f.values[i]);
  }
  in.finish();
  return f;
}

EulumdatFile readEulumdat(const std::filesystem::path& path) {
  return parseEulumdat(readTextFile(path), path.string());
}

IesProfile eulumdatProfile(const EulumdatFile& f) {
  IesProfile p;
  p.photometricType = 1;
  p.unitsType = 2;
  p.vertical = f.gamma;
  const EulumdatLampSet& lamp = f.lamps.front();
  p.lamps = std::abs(lamp.count);
  p.lumensPerLamp = lamp.count < 0 ? -1 : lamp.flux / lamp.count;
  p.multiplier = lamp.flux / 1000 * f.conversionFactor;  // cd/klm -> cd
  p.width = f.areaWidth > 0 ? f.areaWidth / 1000 : f.areaLength / 1000;
  p.length = f.areaLength / 1000;
  p.height = f.areaHeight[0] / 1000;
  p.inputWatts = lamp.watts;
  for (const auto& [key, value] : {std::pair<const char*, const std::string&>{"MANUFAC", f.company},
                                   {"LUMINAIRE", f.luminaireName},
                                   {"LUMCAT", f.luminaireNumber},
                                   {"TEST", f.reportNumber},
                                   {"ISSUEDATE", f.dateUser},
                                   {"LAMP", lamp.type}})
    if (!value.empty()) p.keywords.emplace_back(key, value);
  const size_t ng = f.gamma.size(), first = static_cast<size_t>(f.firstPlane()),
               stored = static_cast<size_t>(f.storedPlanes()), mc = f.c.size();
  const auto plane = [&](size_t k) {  // the k-th stored plane's intensities
    return std::vector<double>(f.values.begin() + static_cast<long>(k * ng),
                               f.values.begin() + static_cast<long>((k + 1) * ng));
  };
  std::vector<std::vector<double>> rows;
  if (f.symmetry == 3) {
    // Stored C270 .. C360 = C0 .. C90 (angles c); LM-63's 90 .. 270 is the mirror image about the
    // C90-C270 plane: h = 180 - c, ascending when the stored planes go in reverse.
    for (size_t k = stored; k-- > 0;) {
      double c = f.c[(first + k) % mc];
      if (c >= 180) c -= 360;  // C270 .. C360 as -90 .. 0
      p.horizontal.push_back(180 - c);
      rows.push_back(plane(k));
    }
  } else {
    for (size_t k = 0; k < stored; ++k) {
      p.horizontal.push_back(f.symmetry == 1 ? 0.0 : f.c[k]);
      rows.push_back(plane(k));
    }
    if (f.symmetry == 0) {  // LM-63 closes the circle: 360 holds C0's intensities
      p.horizontal.push_back(360);
      rows.push_back(plane(0));
    }
  }
  for (size_t k = 1; k < p.horizontal.size(); ++k)
    if (!(p.horizontal[k] > p.horizontal[k - 1]))
      fail("EULUMDAT: C angles {} and {} of the stored planes are not increasing",
           p.horizontal[k - 1], p.horizontal[k]);
  for (const std::vector<double>& r : rows) p.candela.insert(p.candela.end(), r.begin(), r.end());
  return p;
}

IesProfile readFarField(const std::filesystem::path& path) {
  if (inputKind(path) == InputKind::Eulumdat) return eulumdatProfile(readEulumdat(path));
  return readIes(path);
}

namespace {

// The full circle of C angles (below 360) that a profile's horizontal angles and their images
// under its symmetry give.
std::vector<double> fullCircle(const IesProfile& p) {
  const std::vector<double>& h = p.horizontal;
  std::vector<double> c;
  const auto add = [&](double a) {
    a = std::fmod(a + 720, 360);
    if (a > 360 - 1e-9) a = 0;
    c.push_back(a);
  };
  const double h0 = h.front(), h1 = h.back();
  for (double a : h) {
    add(a);
    if (h.size() == 1) break;
    if (std::abs(h1 - 90) < 1e-6 && std::abs(h0) < 1e-6) {  // quadrants
      add(180 - a);
      add(180 + a);
      add(360 - a);
    } else if (std::abs(h1 - 180) < 1e-6) {  // about C0-C180
      add(360 - a);
    } else if (std::abs(h0 - 90) < 1e-6) {  // about C90-C270
      add(180 - a);
    }
  }
  std::sort(c.begin(), c.end());
  c.erase(
      std::unique(c.begin(), c.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
      c.end());
  return c;
}

// Whether the data has symmetry `isym` on the circle c (within tol cd): the circle must hold the
// mirror image of every plane and the stored planes where the format puts them.
bool hasSymmetry(const IesProfile& p, const std::vector<double>& c, int isym, double tol) {
  const int mc = static_cast<int>(c.size());
  const auto index = [&](double a) {
    a = std::fmod(a + 720, 360);
    for (int i = 0; i < mc; ++i)
      if (std::abs(c[static_cast<size_t>(i)] - a) < 1e-6 ||
          std::abs(c[static_cast<size_t>(i)] - a + 360) < 1e-6)
        return i;
    return -1;
  };
  if (isym == 2 && (mc % 2 != 0 || index(180) != mc / 2)) return false;
  if ((isym == 3 || isym == 4) && (mc % 4 != 0 || index(90) != mc / 4 || index(270) != 3 * mc / 4))
    return false;
  for (double a : c) {
    std::vector<double> images;
    if (isym == 1) images = {0};
    if (isym == 2 || isym == 4) images.push_back(360 - a);
    if (isym == 3 || isym == 4) images.push_back(180 - a);
    for (double b : images) {
      if (isym != 1 && index(b) < 0) return false;
      for (double g : p.vertical)
        if (std::abs(p.intensityAt(a, g) - p.intensityAt(b, g)) > tol) return false;
    }
  }
  return true;
}

bool equidistant(const std::vector<double>& a, double& step) {
  step = a.size() > 1 ? a[1] - a[0] : 0;
  for (size_t i = 1; i < a.size(); ++i)
    if (std::abs(a[i] - a[i - 1] - step) > 1e-6) return false;
  return a.size() > 1;
}

}  // namespace

EulumdatFile eulumdatFromProfile(const IesProfile& p, double tolerance) {
  if (p.photometricType != 1)
    fail("EULUMDAT: only type C photometry can be written (the profile is type {})",
         p.photometricType == 2 ? "B" : "A");
  EulumdatFile f;
  f.c = fullCircle(p);
  f.gamma = p.vertical;
  f.planes = static_cast<int>(f.c.size());
  f.intensities = static_cast<int>(f.gamma.size());
  double peak = 0;
  for (double v : p.candela) peak = std::max(peak, v * p.scale());
  for (int isym : {1, 4, 2, 3, 0})
    if (isym == 0 || hasSymmetry(p, f.c, isym, tolerance * peak)) {
      f.symmetry = isym;
      break;
    }
  if (f.symmetry == 1) {  // one plane: the circle is not needed
    f.c = {0};
    f.planes = 1;
  }
  f.type = f.symmetry == 1 ? 1 : 3;
  if (!equidistant(f.c, f.planeStep)) f.planeStep = 0;
  if (!equidistant(f.gamma, f.gammaStep)) f.gammaStep = 0;
  const double total = p.totalFlux();
  EulumdatLampSet lamp;
  if (p.lumensPerLamp > 0) {
    lamp.count = p.lamps;
    lamp.flux = p.lampFlux();
  } else {
    lamp.count = -1;  // absolute photometry: the luminaire's own flux
    lamp.flux = total;
  }
  if (!(lamp.flux > 0)) fail("EULUMDAT: the far field carries no flux");
  lamp.type = p.keyword("LAMP").empty() ? "unknown" : p.keyword("LAMP");
  lamp.watts = p.inputWatts;
  f.lamps = {lamp};
  const double klm = lamp.flux / 1000;
  for (int k = 0; k < f.storedPlanes(); ++k) {
    const double c = f.c[static_cast<size_t>((f.firstPlane() + k) % f.planes)];
    for (double g : f.gamma) f.values.push_back(p.intensityAt(c, g) / klm);
  }
  // The downward fraction: the flux at gamma up to 90 degrees (nadir is 0).
  IesProfile down = p;
  for (size_t h = 0; h < p.horizontal.size(); ++h)
    for (size_t v = 0; v < p.vertical.size(); ++v)
      if (p.vertical[v] > 90 + 1e-9) down.candela[h * p.vertical.size() + v] = 0;
  f.downwardFraction = total > 0 ? 100 * down.totalFlux() / total : 0;
  f.lightOutputRatio = 100 * total / lamp.flux;
  const double toMm = p.unitsType == 1 ? 304.8 : 1000;
  f.length = f.areaLength = p.length * toMm;
  f.width = f.areaWidth = p.width * toMm;
  f.height = p.height * toMm;
  f.company = p.keyword("MANUFAC").empty() ? "luxfield" : p.keyword("MANUFAC");
  f.luminaireName = p.keyword("LUMINAIRE");
  f.luminaireNumber = p.keyword("LUMCAT");
  f.reportNumber = p.keyword("TEST");
  f.dateUser = p.keyword("ISSUEDATE");
  return f;
}

std::string formatEulumdat(const EulumdatFile& f) {
  std::string o;
  // A text field on one line of at most 78 characters (line breaks of a keyword's [MORE] become
  // spaces).
  const auto line = [&](std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\r', ' ');
    if (s.size() > 78) s.resize(78);
    o += s + "\r\n";
  };
  const auto num = [&](double v) { line(fmt::format("{:.7g}", v)); };
  line(f.company);
  line(std::to_string(f.type));
  line(std::to_string(f.symmetry));
  line(std::to_string(f.planes));
  num(f.planeStep);
  line(std::to_string(f.intensities));
  num(f.gammaStep);
  for (const std::string* s :
       {&f.reportNumber, &f.luminaireName, &f.luminaireNumber, &f.fileName, &f.dateUser})
    line(*s);
  for (double v : {f.length, f.width, f.height, f.areaLength, f.areaWidth}) num(v);
  for (double v : f.areaHeight) num(v);
  for (double v : {f.downwardFraction, f.lightOutputRatio, f.conversionFactor, f.tilt}) num(v);
  line(std::to_string(f.lamps.size()));
  for (const EulumdatLampSet& l : f.lamps) line(std::to_string(l.count));
  for (const EulumdatLampSet& l : f.lamps) line(l.type);
  for (const EulumdatLampSet& l : f.lamps) num(l.flux);
  for (const EulumdatLampSet& l : f.lamps) line(l.colour);
  for (const EulumdatLampSet& l : f.lamps) line(l.colourRendering);
  for (const EulumdatLampSet& l : f.lamps) num(l.watts);
  for (double v : f.directRatios) num(v);
  for (double v : f.c) num(v);
  for (double v : f.gamma) num(v);
  for (double v : f.values) num(v);
  return o;
}

void writeEulumdat(const std::filesystem::path& path, EulumdatFile f) {
  if (lowerExtension(path) != ".ldt")
    fail("{}: an EULUMDAT file's name ends in .ldt", path.string());
  f.fileName = path.filename().string();
  const std::string text = formatEulumdat(f);
  (void)parseEulumdat(text, path.string());  // luxfield never writes what it would refuse to read
  writeTextFileAtomic(path, text);
}

}  // namespace luxfield
