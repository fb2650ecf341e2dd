#include "luxfield/photometry/ies.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {

namespace {

constexpr double kDeg = kPi / 180;

std::string trim(std::string s) {
  const auto notSpace = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), notSpace));
  s.erase(std::find_if(s.rbegin(), s.rend(), notSpace).base(), s.end());
  return s;
}

// Linear interpolation of values on increasing nodes; 0 outside [front, back] (a single node
// covers only itself).
double interpolate(const std::vector<double>& nodes, double x, size_t& i0, double& t) {
  if (nodes.size() == 1) {
    i0 = 0;
    t = 0;
    return std::abs(x - nodes[0]) < 1e-9 ? 1 : 0;
  }
  if (x < nodes.front() - 1e-9 || x > nodes.back() + 1e-9) return 0;
  const auto it = std::upper_bound(nodes.begin(), nodes.end(), x);
  i0 = static_cast<size_t>(
      std::clamp<long>(it - nodes.begin() - 1, 0, static_cast<long>(nodes.size()) - 2));
  t = std::clamp((x - nodes[i0]) / (nodes[i0 + 1] - nodes[i0]), 0.0, 1.0);
  return 1;
}

bool near(double a, double b) { return std::abs(a - b) < 1e-6; }

}  // namespace

double IesProfile::intensityAt(double c, double gamma) const {
  gamma = std::clamp(gamma, 1e-7, 180 - 1e-7);
  const double toRad = kPi / 180, s = std::sin(gamma * toRad);
  return intensity({s * std::cos(c * toRad), s * std::sin(c * toRad), std::cos(gamma * toRad)});
}

double IesProfile::scale() const {
  double s = multiplier * ballastFactor;
  if (version.find("2019") == std::string::npos)
    s *= futureUse;  // the ballast-lamp photometric factor
  if (tilt.mode == "INCLUDE" && !tilt.angles.empty()) {
    size_t i = 0;
    double t = 0;
    if (interpolate(tilt.angles, 0.0, i, t) > 0) {
      s *= tilt.angles.size() == 1 ? tilt.factors[0]
                                   : tilt.factors[i] * (1 - t) + tilt.factors[i + 1] * t;
    }
  }
  return s;
}

std::string IesProfile::keyword(const std::string& key) const {
  for (const auto& [k, v] : keywords)
    if (k == key) return v;
  return "";
}

namespace {

// The horizontal angle of the table a luminaire-frame horizontal angle reads (symmetry).
double foldHorizontalC(const std::vector<double>& h, double c) {
  c = std::fmod(c, 360.0);
  if (c < 0) c += 360;
  const double first = h.front(), last = h.back();
  if (h.size() == 1) return first;
  if (near(first, 0) && near(last, 90)) {
    if (c > 180) c = 360 - c;
    if (c > 90) c = 180 - c;
  } else if (near(first, 0) && near(last, 180)) {
    if (c > 180) c = 360 - c;
  } else if (near(first, 90) && near(last, 270)) {
    if (c < 90)
      c = 180 - c;
    else if (c > 270)
      c = 540 - c;
  }
  return c;
}

}  // namespace

double IesProfile::intensity(Vec3 d) const {
  const double len = luxfield::length(d);
  if (!(len > 0)) return 0;
  d = d / len;
  double hAngle, vAngle;
  if (photometricType == 1) {
    vAngle = std::acos(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    hAngle = foldHorizontalC(horizontal, std::atan2(d.y, d.x) / kDeg);
  } else {
    hAngle = std::atan2(d.x, d.z) / kDeg;
    vAngle = std::asin(std::clamp(d.y, -1.0, 1.0)) / kDeg;
    if (horizontal.front() >= 0) hAngle = std::abs(hAngle);
    if (vertical.front() >= 0) vAngle = std::abs(vAngle);
  }
  size_t hi = 0, vi = 0;
  double ht = 0, vt = 0;
  if (interpolate(horizontal, hAngle, hi, ht) == 0 || interpolate(vertical, vAngle, vi, vt) == 0)
    return 0;
  const size_t nv = vertical.size();
  auto at = [&](size_t h, size_t v) { return candela[h * nv + v]; };
  auto column = [&](size_t h) {
    return nv == 1 ? at(h, 0) : at(h, vi) * (1 - vt) + at(h, vi + 1) * vt;
  };
  const double value =
      horizontal.size() == 1 ? column(0) : column(hi) * (1 - ht) + column(hi + 1) * ht;
  return value * scale();
}

Vec3 IesProfile::centre() const {
  const std::string c = keyword("_LUXFIELD_CENTRE");
  if (c.empty()) return {0, 0, 0};
  std::istringstream in(c);
  Vec3 v;
  if (!(in >> v.x >> v.y >> v.z))
    fail("IES keyword [_LUXFIELD_CENTRE] '{}' is not three numbers (metres)", c);
  return v;
}

double IesProfile::irradiance(double distance, double x, double y) const {
  const Vec3 p = Vec3(x, y, distance) - centre();
  if (!(p.z > 0)) return 0;
  const double r2 = dot(p, p);
  return intensity(p) * (p.z / std::sqrt(r2)) / r2;
}

double IesProfile::totalFlux() const {
  // Intensities at the vertical nodes for a (folded) horizontal angle: linear in it.
  const size_t nv = vertical.size(), nh = horizontal.size();
  auto columnAt = [&](double hAngle) {
    std::vector<double> col(nv, 0.0);
    size_t hi = 0;
    double ht = 0;
    if (interpolate(horizontal, hAngle, hi, ht) == 0) return col;
    for (size_t v = 0; v < nv; ++v)
      col[v] =
          nh == 1 ? candela[v] : candela[hi * nv + v] * (1 - ht) + candela[(hi + 1) * nv + v] * ht;
    return col;
  };
  std::vector<double> breaks;
  double total = 0;
  if (photometricType == 1) {
    // G(C) = integral of I(gamma, C) sin gamma over gamma, exact for I linear between nodes.
    auto G = [&](double c) {
      const std::vector<double> col = columnAt(foldHorizontalC(horizontal, c));
      double g = 0;
      for (size_t v = 0; v + 1 < nv; ++v) {
        const double a = vertical[v] * kDeg, b = vertical[v + 1] * kDeg, w = b - a;
        const double ds = std::sin(b) - std::sin(a);
        g += (col[v] * (w * std::cos(a) - ds) + col[v + 1] * (ds - w * std::cos(b))) / w;
      }
      return g;
    };
    if (nh == 1) return 2 * kPi * G(0) * scale();
    for (double h : horizontal)
      for (double c : {h, 180 - h, 180 + h, 360 - h, 540 - h})
        if (c >= 0 && c <= 360) breaks.push_back(c);
    breaks.push_back(0);
    breaks.push_back(360);
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(
        std::unique(breaks.begin(), breaks.end(), [](double x, double y) { return near(x, y); }),
        breaks.end());
    for (size_t i = 0; i + 1 < breaks.size(); ++i) {
      // Just inside each sub-interval's ends, so folds at 90 or 180 read the right side.
      const double a = breaks[i], b = breaks[i + 1];
      total += 0.5 * (b - a) * kDeg * (G(a + 1e-9 * (b - a)) + G(b - 1e-9 * (b - a)));
    }
    return total * scale();
  } else {
    // Type B: G(H) = integral of I(H, V) cos V over V on the (mirrored) vertical nodes.
    std::vector<double> vnodes = vertical;
    const bool mirrorV = vertical.front() >= 0 && vertical.back() > 0;
    if (mirrorV)
      for (double v : vertical)
        if (v > 0) vnodes.push_back(-v);
    std::sort(vnodes.begin(), vnodes.end());
    vnodes.erase(std::unique(vnodes.begin(), vnodes.end()), vnodes.end());
    auto G = [&](double hAngle) {
      const std::vector<double> col = columnAt(horizontal.front() >= 0 ? std::abs(hAngle) : hAngle);
      auto value = [&](double v) {
        size_t vi = 0;
        double vt = 0;
        const double va = mirrorV ? std::abs(v) : v;
        if (interpolate(vertical, va, vi, vt) == 0) return 0.0;
        return nv == 1 ? col[0] : col[vi] * (1 - vt) + col[vi + 1] * vt;
      };
      double g = 0;
      for (size_t v = 0; v + 1 < vnodes.size(); ++v) {
        const double a = vnodes[v] * kDeg, b = vnodes[v + 1] * kDeg, w = b - a;
        const double dc = std::cos(a) - std::cos(b);
        g += (value(vnodes[v]) * (dc - w * std::sin(a)) +
              value(vnodes[v + 1]) * (w * std::sin(b) - dc)) /
             w;
      }
      return g;
    };
    for (double h : horizontal) {
      breaks.push_back(h);
      if (horizontal.front() >= 0) breaks.push_back(-h);
    }
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
    for (size_t i = 0; i + 1 < breaks.size(); ++i)
      total += 0.5 * (breaks[i + 1] - breaks[i]) * kDeg * (G(breaks[i]) + G(breaks[i + 1]));
    return total * scale();
  }
}

Image projectIes(const IesProfile& ies, const ProjectionSpec& p) {
  Image img(p.resX, p.resY, 3);
  const QuadratureRule& q = gaussLegendre(3);
  const double pw = p.width / p.resX, ph = p.height / p.resY;
  for (int r = 0; r < p.resY; ++r)
    for (int c = 0; c < p.resX; ++c) {
      double e = 0;
      for (size_t i = 0; i < 3; ++i)
        for (size_t k = 0; k < 3; ++k) {
          const double x = p.centre.x - p.width / 2 + (c + 0.5 + 0.5 * q.nodes[i]) * pw;
          const double y = p.centre.y + p.height / 2 - (r + 0.5 + 0.5 * q.nodes[k]) * ph;
          e += 0.25 * q.weights[i] * q.weights[k] * ies.irradiance(p.distance, x, y);
        }
      for (int ch = 0; ch < 3; ++ch) img.at(c, r, ch) = static_cast<float>(e);
    }
  return img;
}

// ---- parsing -------------------------------------------------------------------------------

namespace {

// The lines of a file, without their CR.
std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// The format line and the keywords, up to the TILT= line; returns that line's index.
size_t readIesHeader(const std::vector<std::string>& lines, const std::string& name,
                     IesProfile& p) {
  size_t i = 0;
  if (!lines.empty()) {
    const std::string first = trim(lines[0]);
    if (first.rfind("IESNA:LM-63-", 0) == 0 || first.rfind("IES:LM-63-", 0) == 0 ||
        first.rfind("IESNA91", 0) == 0) {
      p.version = first;
      i = 1;
    } else if (first.rfind("IES", 0) == 0 && first.find("LM-63") != std::string::npos) {
      fail("{}: unknown format line '{}'", name, first);
    }
  }
  for (; i < lines.size(); ++i) {
    const std::string line = trim(lines[i]);
    if (line.rfind("TILT=", 0) == 0 || line.rfind("TILT =", 0) == 0) break;
    if (line.empty()) continue;
    if (line[0] == '[') {
      const size_t close = line.find(']');
      if (close == std::string::npos)
        fail("{}: line {}: keyword without ']': '{}'", name, i + 1, line);
      const std::string key = line.substr(1, close - 1), value = trim(line.substr(close + 1));
      if (key == "MORE" && !p.keywords.empty())
        p.keywords.back().second += "\n" + value;
      else
        p.keywords.emplace_back(key, value);
    } else {
      p.keywords.emplace_back("", line);  // LM-63-1986 free text
    }
  }
  if (i == lines.size()) fail("{}: no TILT= line", name);
  return i;
}

// The numbers after the TILT= line, in order, each checked, and handed out one by one with what
// they are for the message of a file that ends too soon.
struct IesNumbers {
  std::vector<double> values;
  size_t pos = 0;
  const std::string& name;

  IesNumbers(const std::vector<std::string>& lines, size_t first, const std::string& file)
      : name(file) {
    for (size_t k = first; k < lines.size(); ++k) {
      std::string line = lines[k];
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream in(line);
      std::string token;
      while (in >> token) {
        double v = 0;
        const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
        if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v))
          fail("{}: line {}: '{}' is not a number", name, k + 1, token);
        values.push_back(v);
      }
    }
  }
  double next(const char* what) {
    if (pos >= values.size()) fail("{}: the file ends before {}", name, what);
    return values[pos++];
  }
  int count(const char* what, double limit) {
    const double v = next(what);
    if (v != std::floor(v) || v < 1 || v > limit) fail("{}: {} is {}", name, what, v);
    return static_cast<int>(v);
  }
};

// The tilt table, the photometric values and the candela table.
void readIesValues(IesNumbers& in, IesProfile& p) {
  const std::string& name = in.name;
  if (p.tilt.mode == "INCLUDE") {
    p.tilt.lampGeometry = in.count("the tilt lamp-to-luminaire geometry", 3);
    const int n = in.count("the number of tilt angles", 10000);
    for (int k = 0; k < n; ++k) p.tilt.angles.push_back(in.next("the tilt angles"));
    for (int k = 0; k < n; ++k) p.tilt.factors.push_back(in.next("the tilt factors"));
    if (!std::is_sorted(p.tilt.angles.begin(), p.tilt.angles.end()))
      fail("{}: tilt angles are not increasing", name);
  }
  p.lamps = in.count("the number of lamps", 1e6);
  p.lumensPerLamp = in.next("the lumens per lamp");
  p.multiplier = in.next("the candela multiplier");
  const int nv = in.count("the number of vertical angles", 100000),
            nh = in.count("the number of horizontal angles", 100000);
  p.photometricType = in.count("the photometric type", 3);
  if (p.photometricType == 3)
    fail("{}: photometric type A is not supported (types C and B are)", name);
  p.unitsType = in.count("the units type", 2);
  p.width = in.next("the width");
  p.length = in.next("the length");
  p.height = in.next("the height");
  p.ballastFactor = in.next("the ballast factor");
  p.futureUse = in.next("the ballast-lamp factor / file generation type");
  p.inputWatts = in.next("the input watts");
  if (static_cast<int64_t>(nv) * nh > 10000000)
    fail("{}: {} x {} candela values is too many", name, nv, nh);
  for (int k = 0; k < nv; ++k) p.vertical.push_back(in.next("the vertical angles"));
  for (int k = 0; k < nh; ++k) p.horizontal.push_back(in.next("the horizontal angles"));
  for (int k = 0; k < nv * nh; ++k) {
    const double c = in.next("the candela values");
    if (c < 0) fail("{}: candela value {} is negative ({})", name, k + 1, c);
    p.candela.push_back(c);
  }
  if (in.pos != in.values.size())
    fail("{}: {} numbers after the candela table", name, in.values.size() - in.pos);
  if (!(p.multiplier > 0)) fail("{}: candela multiplier {} must be positive", name, p.multiplier);
}

// The angles: increasing, and spanning what the photometric type and LM-63's symmetries allow.
void checkIesAngles(const IesProfile& p, const std::string& name) {
  auto increasing = [&](const std::vector<double>& a, const char* what) {
    for (size_t k = 1; k < a.size(); ++k)
      if (!(a[k] > a[k - 1]))
        fail("{}: {} angles are not increasing ({} then {})", name, what, a[k - 1], a[k]);
  };
  increasing(p.vertical, "vertical");
  increasing(p.horizontal, "horizontal");
  const size_t nh = p.horizontal.size();
  const double h0 = p.horizontal.front(), h1 = p.horizontal.back(), v0 = p.vertical.front(),
               v1 = p.vertical.back();
  if (p.photometricType == 1) {
    if (v0 < -1e-6 || v1 > 180 + 1e-6)
      fail("{}: type C vertical angles {}..{} leave 0..180", name, v0, v1);
    const bool ok = (near(h0, 0) && (nh == 1 || near(h1, 90) || near(h1, 180) || near(h1, 360))) ||
                    (near(h0, 90) && near(h1, 270));
    if (!ok)
      fail(
          "{}: type C horizontal angles {}..{} fit no LM-63 symmetry (0, 0-90, 0-180, 0-360, "
          "90-270)",
          name, h0, h1);
  } else {
    if (v0 < -90 - 1e-6 || v1 > 90 + 1e-6 || !(near(v0, -90) || near(v0, 0)))
      fail("{}: type B vertical angles {}..{} (need -90..90 or 0..90)", name, v0, v1);
    if (!(near(h0, -90) || near(h0, 0)) || !near(h1, 90))
      fail("{}: type B horizontal angles {}..{} (need -90..90 or 0..90)", name, h0, h1);
  }
}

}  // namespace

IesProfile parseIes(const std::string& text, const std::string& name) {
  IesProfile p;
  p.version.clear();
  const std::vector<std::string> lines = splitLines(text);
  const size_t tilt = readIesHeader(lines, name, p);
  const std::string tiltLine = trim(lines[tilt]);
  p.tilt.mode = trim(tiltLine.substr(tiltLine.find('=') + 1));
  if (p.tilt.mode != "NONE" && p.tilt.mode != "INCLUDE")
    fail("{}: TILT={} refers to an external tilt file, which is not supported (use TILT=INCLUDE)",
         name, p.tilt.mode);
  IesNumbers numbers(lines, tilt + 1, name);
  readIesValues(numbers, p);
  checkIesAngles(p, name);
  return p;
}

IesProfile readIes(const std::filesystem::path& path) {
  return parseIes(readTextFile(path), path.string());
}

std::string formatIes(const IesProfile& p) {
  std::string out = "IES:LM-63-2019\n";
  for (const auto& [k, v] : p.keywords) {
    std::istringstream lines(v);
    std::string line;
    bool first = true;
    while (std::getline(lines, line)) {
      out += fmt::format("[{}] {}\n", first ? k : "MORE", line);
      first = false;
    }
    if (first) out += fmt::format("[{}]\n", k);
  }
  out += "TILT=NONE\n";
  out += fmt::format("{} {} {} {} {} {} {} {} {} {}\n", p.lamps, p.lumensPerLamp, p.multiplier,
                     p.vertical.size(), p.horizontal.size(), p.photometricType, p.unitsType,
                     p.width, p.length, p.height);
  out += fmt::format("{} {:.5f} {}\n", p.ballastFactor, p.futureUse, p.inputWatts);
  auto list = [&](const double* v, size_t n) {
    for (size_t k = 0; k < n; ++k)
      out += fmt::format("{:.7g}{}", v[k], (k + 1) % 10 == 0 || k + 1 == n ? "\n" : " ");
  };
  list(p.vertical.data(), p.vertical.size());
  list(p.horizontal.data(), p.horizontal.size());
  for (size_t h = 0; h < p.horizontal.size(); ++h)
    list(&p.candela[h * p.vertical.size()], p.vertical.size());
  return out;
}

void writeIes(const std::filesystem::path& path, const IesProfile& profile) {
  if (profile.candela.size() != profile.vertical.size() * profile.horizontal.size())
    fail("{}: {} candela values for {} x {} angles", path.string(), profile.candela.size(),
         profile.vertical.size(), profile.horizontal.size());
  // luxfield writes no file it would refuse to read: the text is read back first (NaN candela,
  // decreasing angles, a multiplier of 0 are refused here, naming the file).
  const std::string text = formatIes(profile);
  withContext(path.string() + ": not written", [&] { (void)parseIes(text, "the profile"); });
  writeTextFileAtomic(path, text);
}

}  // namespace luxfield
