#include "luxfield/photometry/tm25.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {

static_assert(std::endian::native == std::endian::little,
              "TM-25 I/O assumes a little-endian machine");

namespace {

constexpr size_t kDescriptionChars = 1000, kColumnChars = 128;

std::u32string toUtf32(const std::string& s) {
  std::u32string out;
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    char32_t cp = c;
    size_t len = 1;
    if (c >= 0xf0 && i + 3 < s.size()) {
      cp = c & 0x07u;
      len = 4;
    } else if (c >= 0xe0 && i + 2 < s.size()) {
      cp = c & 0x0fu;
      len = 3;
    } else if (c >= 0xc0 && i + 1 < s.size()) {
      cp = c & 0x1fu;
      len = 2;
    }
    for (size_t k = 1; k < len; ++k)
      cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3fu);
    out.push_back(cp);
    i += len;
  }
  return out;
}

std::string toUtf8(const std::u32string& s) {
  std::string out;
  for (char32_t c : s) {
    if (c == 0) break;
    // What is not a Unicode scalar value (past U+10FFFF, or a surrogate) becomes U+FFFD, so that
    // the text is valid UTF-8 wherever it goes (JSON, the light field's provenance).
    if (c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff)) c = 0xfffd;
    if (c < 0x80)
      out.push_back(static_cast<char>(c));
    else if (c < 0x800) {
      out.push_back(static_cast<char>(0xc0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    } else if (c < 0x10000) {
      out.push_back(static_cast<char>(0xe0 | (c >> 12)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    } else {
      out.push_back(static_cast<char>(0xf0 | (c >> 18)));
      out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    }
  }
  return out;
}

class Writer {
 public:
  explicit Writer(std::ofstream& out) : out_(out) {}
  template <typename T>
  void put(T v) {
    out_.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s, size_t chars, const char* what) {
    std::u32string u = toUtf32(s);
    if (u.size() > chars)
      fail("TM-25: {} has {} characters, the field holds {}", what, u.size(), chars);
    u.resize(chars, U'\0');
    out_.write(reinterpret_cast<const char*>(u.data()), static_cast<std::streamsize>(chars * 4));
  }
  void zeros(size_t n) {
    const std::vector<char> z(n, 0);
    out_.write(z.data(), static_cast<std::streamsize>(n));
  }

 private:
  std::ofstream& out_;
};

class Reader {
 public:
  Reader(const std::filesystem::path& path, std::ifstream& in) : path_(path), in_(in) {}
  template <typename T>
  T get(const char* what) {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in_) fail("{}: truncated in {}", path_.string(), what);
    return v;
  }
  std::string text(size_t chars, const char* what) {
    std::u32string u(chars, U'\0');
    in_.read(reinterpret_cast<char*>(u.data()), static_cast<std::streamsize>(chars * 4));
    if (!in_) fail("{}: truncated in {}", path_.string(), what);
    return toUtf8(u);
  }
  void skip(size_t n, const char* what) {
    in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
    if (!in_) fail("{}: truncated in {}", path_.string(), what);
  }

 private:
  const std::filesystem::path& path_;
  std::ifstream& in_;
};

}  // namespace

int Tm25Header::itemsPerRay() const {
  return 6 + radiantFluxFlag + wavelengthFlag + luminousFluxFlag + 3 * stokesFlag +
         2 * tristimulusFlag + spectrumIndexFlag + additionalItems;
}

int Tm25Header::luminousFluxItem() const {
  return luminousFluxFlag ? 6 + radiantFluxFlag + wavelengthFlag : -1;
}

Vec3 RaySet::position(size_t i) const {
  const float* r = &data[i * static_cast<size_t>(header.itemsPerRay())];
  return Vec3(r[0], r[1], r[2]) * 1e-3;
}

Vec3 RaySet::direction(size_t i) const {
  const float* r = &data[i * static_cast<size_t>(header.itemsPerRay())];
  return normalize(Vec3(r[3], r[4], r[5]));
}

double RaySet::flux(size_t i) const {
  const int item = header.radiantFluxFlag ? header.radiantFluxItem() : header.luminousFluxItem();
  return data[i * static_cast<size_t>(header.itemsPerRay()) + static_cast<size_t>(item)];
}

RayList RaySet::rayList() const {
  RayList r;
  r.origins.reserve(size());
  r.directions.reserve(size());
  r.flux.reserve(size());
  for (size_t i = 0; i < size(); ++i) {
    r.origins.push_back(position(i));
    r.directions.push_back(direction(i));
    const double f = flux(i);
    r.flux.push_back({f, f, f});
  }
  return r;
}

double RaySet::totalFlux() const {
  double sum = 0;
  for (size_t i = 0; i < size(); ++i) sum += flux(i);
  return sum;
}

// Every ray as the reader requires it (the writer checks the same: luxfield writes no ray file it
// would refuse to read): finite positions within 1,000 km (finite is not enough: 3e38 mm
// overflows every ray built from it), a direction, a finite flux of at least 0.
void checkRays(const std::filesystem::path& path, const RaySet& rays) {
  const Tm25Header& h = rays.header;
  const size_t items = static_cast<size_t>(h.itemsPerRay());
  const int fluxItem = h.radiantFluxFlag ? h.radiantFluxItem() : h.luminousFluxItem();
  for (uint64_t i = 0; i < h.rayCount; ++i) {
    const float* ray = &rays.data[i * items];
    for (int k = 0; k < 6; ++k)
      if (!std::isfinite(ray[k]))
        fail("{}: ray {} has a non-finite position or direction", path.string(), i);
    for (int k = 0; k < 3; ++k)
      if (std::abs(ray[k]) > 1e9f)
        fail("{}: ray {} has a position of {} mm (more than 1,000 km)", path.string(), i, ray[k]);
    if (ray[3] * ray[3] + ray[4] * ray[4] + ray[5] * ray[5] < 1e-12f)
      fail("{}: ray {} has no direction", path.string(), i);
    if (!(ray[fluxItem] >= 0) || !std::isfinite(ray[fluxItem]))
      fail("{}: ray {} has flux {}", path.string(), i, ray[fluxItem]);
  }
}

void writeTm25(const std::filesystem::path& path, const RaySet& rays) {
  const Tm25Header& h = rays.header;
  const size_t items = static_cast<size_t>(h.itemsPerRay());
  if (rays.data.size() != h.rayCount * items)
    fail("{}: {} values for {} rays of {} items", path.string(), rays.data.size(), h.rayCount,
         items);
  if (!h.radiantFluxFlag && !h.luminousFluxFlag)
    fail("{}: a ray file needs radiant or luminous flux", path.string());
  if (h.dateTime.size() > 28)
    fail("{}: the date '{}' is longer than 28 characters", path.string(), h.dateTime);
  if (h.spectralTables != 0 || static_cast<size_t>(h.additionalItems) != h.additionalColumns.size())
    fail("{}: spectral tables are not written; additional columns need names", path.string());
  checkRays(path, rays);
  if (!std::isfinite(h.luminousFlux) || !std::isfinite(h.radiantFlux) || h.luminousFlux < 0 ||
      h.radiantFlux < 0)
    fail("{}: the header's flux ({} lm, {} W) is not finite and at least 0", path.string(),
         h.luminousFlux, h.radiantFlux);
  AtomicOutput output(path);
  {
    std::ofstream out(output.tempPath(), std::ios::binary);
    Writer w(out);
    out.write("TM25", 4);
    w.put<int32_t>(2013);
    w.put<int32_t>(h.creationMethod);
    w.put<float>(h.luminousFlux);
    w.put<float>(h.radiantFlux);
    w.put<uint64_t>(h.rayCount);
    char date[28] = {};
    std::memcpy(date, h.dateTime.data(), h.dateTime.size());
    out.write(date, 28);
    w.put<int32_t>(h.startPosition);
    w.put<int32_t>(h.spectralId);
    w.put<float>(h.wavelength);
    w.put<float>(h.wavelengthMin);
    w.put<float>(h.wavelengthMax);
    w.put<int32_t>(h.spectralTables);
    w.put<int32_t>(h.additionalItems);
    std::u32string text = toUtf32(h.additionalText);
    text.resize((text.size() + 7) / 8 * 8, U'\0');  // a multiple of 32 bytes
    w.put<int32_t>(static_cast<int32_t>(text.size() * 4));
    w.zeros(168);
    for (int flag : {1, 1, int{h.radiantFluxFlag}, int{h.wavelengthFlag}, int{h.luminousFluxFlag},
                     int{h.stokesFlag}, int{h.tristimulusFlag}, int{h.spectrumIndexFlag}})
      w.put<int32_t>(flag);
    static const char* names[9] = {
        "name",          "manufacturer", "model creator",          "ray file creator",
        "equipment",     "camera",       "light source operation", "additional information",
        "data reference"};
    for (size_t i = 0; i < 9; ++i) w.text(h.description[i], kDescriptionChars, names[i]);
    for (const std::string& c : h.additionalColumns)
      w.text(c, kColumnChars, "additional column name");
    out.write(reinterpret_cast<const char*>(text.data()),
              static_cast<std::streamsize>(text.size() * 4));
    out.write(reinterpret_cast<const char*>(rays.data.data()),
              static_cast<std::streamsize>(rays.data.size() * 4));
    if (!out) fail("{}: write failed", path.string());
  }
  output.commit();
}

// The header block's fixed fields (version to the text block's size), each checked; returns the
// text block's size in bytes.
int32_t readTm25Fields(Reader& r, std::ifstream& in, const std::filesystem::path& path,
                       uint64_t fileSize, Tm25Header& h) {
  const auto version = r.get<int32_t>("version");
  if (version != 2013)
    fail("{}: file version {} (TM-25-13 files say 2013)", path.string(), version);
  h.creationMethod = r.get<int32_t>("creation method");
  h.luminousFlux = r.get<float>("luminous flux");
  h.radiantFlux = r.get<float>("radiant flux");
  h.rayCount = r.get<uint64_t>("ray count");
  {
    char date[29] = {};
    in.read(date, 28);
    if (!in) fail("{}: truncated in the date", path.string());
    h.dateTime = date;
  }
  h.startPosition = r.get<int32_t>("start position");
  h.spectralId = r.get<int32_t>("spectral data identifier");
  if (h.spectralId < 0 || h.spectralId > 4)
    fail("{}: spectral data identifier {} (0 to 4)", path.string(), h.spectralId);
  h.wavelength = r.get<float>("wavelength");
  h.wavelengthMin = r.get<float>("minimum wavelength");
  h.wavelengthMax = r.get<float>("maximum wavelength");
  h.spectralTables = r.get<int32_t>("number of spectral tables");
  h.additionalItems = r.get<int32_t>("number of additional items");
  const auto textBytes = r.get<int32_t>("text block size");
  if (h.spectralTables < 0 || h.spectralTables > 1000000)
    fail("{}: {} spectral tables", path.string(), h.spectralTables);
  if (h.additionalItems < 0 || h.additionalItems > 1000)
    fail("{}: {} additional ray items", path.string(), h.additionalItems);
  if (textBytes < 0 || textBytes % 32 != 0)
    fail("{}: text block size {} (must be a non-negative multiple of 32)", path.string(),
         textBytes);
  if (static_cast<uint64_t>(textBytes) > fileSize)
    fail("{}: truncated: the text block of {} bytes is longer than the file", path.string(),
         textBytes);
  return textBytes;
}

// The eight data flags: which items each ray carries.
void readTm25Flags(Reader& r, const std::filesystem::path& path, Tm25Header& h) {
  const char* flagNames[8] = {"position flag",    "direction flag",     "radiant flux flag",
                              "wavelength flag",  "luminous flux flag", "Stokes flag",
                              "tristimulus flag", "spectrum index flag"};
  int flags[8];
  for (int i = 0; i < 8; ++i) {
    flags[i] = r.get<int32_t>(flagNames[i]);
    if (flags[i] != 0 && flags[i] != 1)
      fail("{}: {} is {} (0 or 1)", path.string(), flagNames[i], flags[i]);
  }
  if (flags[0] != 1 || flags[1] != 1)
    fail("{}: the position and direction flags must be 1", path.string());
  h.radiantFluxFlag = flags[2];
  h.wavelengthFlag = flags[3];
  h.luminousFluxFlag = flags[4];
  h.stokesFlag = flags[5];
  h.tristimulusFlag = flags[6];
  h.spectrumIndexFlag = flags[7];
  if (!h.radiantFluxFlag && !h.luminousFluxFlag)
    fail("{}: neither radiant nor luminous flux per ray", path.string());
}

// The spectral tables (skipped), the additional columns' names and the text block.
void readTm25Tables(Reader& r, const std::filesystem::path& path, uint64_t fileSize,
                    int32_t textBytes, Tm25Header& h) {
  uint64_t tableBytes = 0;
  for (int t = 0; t < h.spectralTables; ++t) {
    const auto pairs = r.get<int32_t>("a spectral table size");
    if (pairs <= 0 || static_cast<uint64_t>(pairs) * 8 > fileSize)
      fail("{}: spectral table {} has {} pairs", path.string(), t + 1, pairs);
    r.skip(static_cast<size_t>(pairs) * 8, "a spectral table");
    tableBytes += 4 + static_cast<uint64_t>(pairs) * 8;
  }
  if (tableBytes % 32) r.skip(32 - tableBytes % 32, "the spectral table padding");
  for (int c = 0; c < h.additionalItems; ++c)
    h.additionalColumns.push_back(r.text(kColumnChars, "an additional column name"));
  h.additionalText = r.text(static_cast<size_t>(textBytes) / 4, "the text block");
}

RaySet readTm25(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open", path.string());
  in.seekg(0, std::ios::end);
  const auto fileSize = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  Reader r(path, in);
  RaySet rays;
  Tm25Header& h = rays.header;
  char magic[4] = {};
  in.read(magic, 4);
  if (!in || std::memcmp(magic, "TM25", 4) != 0)
    fail("{}: not a TM-25 ray file (no 'TM25' at the start)", path.string());
  constexpr uint64_t kMinimum = 256 + 32 + 9 * kDescriptionChars * 4;
  if (fileSize < kMinimum)
    fail("{}: truncated: {} bytes, the header blocks of a TM-25 file alone take {}", path.string(),
         fileSize, kMinimum);
  const int32_t textBytes = readTm25Fields(r, in, path, fileSize, h);
  r.skip(168, "the reserved bytes");
  readTm25Flags(r, path, h);
  for (size_t i = 0; i < 9; ++i)
    h.description[i] = r.text(kDescriptionChars, "the description block");
  readTm25Tables(r, path, fileSize, textBytes, h);
  const auto items = static_cast<uint64_t>(h.itemsPerRay());
  const auto here = static_cast<uint64_t>(in.tellg());
  const uint64_t expected = here + h.rayCount * items * 4;
  if (h.rayCount > fileSize || fileSize != expected)
    fail("{}: {} rays of {} floats need {} bytes of ray data, the file has {}", path.string(),
         h.rayCount, items, h.rayCount * items * 4, fileSize - here);
  rays.data.resize(h.rayCount * items);
  in.read(reinterpret_cast<char*>(rays.data.data()),
          static_cast<std::streamsize>(rays.data.size() * 4));
  if (!in) fail("{}: truncated in the ray data", path.string());
  checkRays(path, rays);
  return rays;
}

std::string rayFluxUnit(const RaySet& set) { return set.header.radiantFluxFlag ? "W" : "lm"; }

nlohmann::json rayFileProvenance(const std::string& file, const RaySet& set) {
  const Tm25Header& h = set.header;
  static const char* names[9] = {
      "name",   "manufacturer",         "modelCreator",          "rayFileCreator", "equipment",
      "camera", "lightSourceOperation", "additionalInformation", "dataReference"};
  nlohmann::json desc = nlohmann::json::object();
  for (size_t i = 0; i < 9; ++i)
    if (!h.description[i].empty()) desc[names[i]] = h.description[i];
  return {{"source",
           {{"file", std::filesystem::path(file).filename().string()},
            {"format", "IES TM-25-13"},
            {"creationMethod", h.creationMethod == 0   ? "simulation"
                               : h.creationMethod == 1 ? "measurement"
                                                       : "other"},
            {"date", h.dateTime},
            {"rays", h.rayCount},
            {"luminousFluxHeader", h.luminousFlux},
            {"radiantFluxHeader", h.radiantFlux},
            {"fluxOfRays", set.totalFlux()},
            {"fluxUnit", rayFluxUnit(set)},
            {"description", desc}}}};
}

}  // namespace luxfield
