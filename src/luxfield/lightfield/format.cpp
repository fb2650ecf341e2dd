#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/nonnegative.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <cmath>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"

namespace luxfield {
namespace {

// A stored field's windows either stay (shift 0: a fixed sensor) or move with their views (the
// moving window: spacing / pitch pixels per grid step), along each axis with more than one view
// (docs/FORMAT.md); a header whose shift is anything else places every window somewhere the
// measurement did not put it.
void checkStoredShift(const LightFieldGeometry& g) {
  for (const auto& [axis, views, step, pitch, shift] :
       {std::tuple{"s", g.Nu, g.du, g.ds, g.sw}, std::tuple{"t", g.Nv, g.dv, g.dt, g.sh}}) {
    if (views < 2 || shift == 0) continue;
    const double expected = step / pitch;
    if (!(std::abs(shift - expected) <= 1e-6 * std::max(1.0, expected)))
      fail(
          "geometry: shift {} along {} is neither 0 (a fixed sensor) nor spacing / pitch = {:g} / "
          "{:g} = {:.6g} pixels "
          "(the window moving with the view)",
          shift, axis, step, pitch, expected);
  }
}

using nlohmann::json;

// The header's members through the one JSON reader (util/json.h); `where` is "file: header".
const json& key(const json& j, const char* name, const std::string& where) {
  return JsonNode(j, where).raw(name);
}

double number(const json& j, const char* name, const std::string& where) {
  return JsonNode(j, where).at(name).number();
}

std::pair<double, double> numberPair(const json& j, const char* name, const std::string& where) {
  const JsonNode v = JsonNode(j, where).at(name);
  if (v.size() != 2) v.error("must be an array of two numbers");
  return {v.item(0).number(), v.item(1).number()};
}

std::pair<int, int> intPair(const json& j, const char* name, const std::string& where) {
  const JsonNode v = JsonNode(j, where).at(name);
  if (v.size() != 2) v.error("must be an array of two integers");
  return {v.item(0).integer(-(1 << 20), 1 << 20), v.item(1).integer(-(1 << 20), 1 << 20)};
}

std::string text(const json& j, const char* name, const std::string& where) {
  return JsonNode(j, where).at(name).string();
}

}  // namespace

json lightFieldHeader(const LightField& lf) {
  const LightFieldGeometry& g = lf.geometry();
  const LightFieldInfo& i = lf.info();
  return {
      {"format", kLightFieldFormat},
      {"version", kLightFieldVersion},
      {"units", "metres"},
      {"geometry",
       {{"zS", g.zS},
        {"d", g.d},
        {"views", {g.Nu, g.Nv}},
        {"spacing", {g.du, g.dv}},
        {"centre", {g.centre.x, g.centre.y}},
        {"window", {g.W, g.H}},
        {"pitch", {g.ds, g.dt}},
        {"shift", {g.sw, g.sh}},
        {"mCentre", {g.mCentre.x, g.mCentre.y}}}},
      {"basis", i.basis},
      {"dual",
       {{"halfWidth", i.dualSpec.halfWidth},
        {"degree", i.dualSpec.degree},
        {"continuity", i.dualSpec.continuity},
        {"knotsPerGridStep", i.dualSpec.knotsPerUnit},
        {"criterion", toString(i.dualSpec.criterion)},
        {"partitionOfUnity", i.dualSpec.partitionOfUnity}}},
      {"prefilter", toString(i.prefilter)},
      {"coefficients", toString(i.coefficients)},
      {"channels", i.channels},
      {"unit", i.unit},
      {"absoluteScale", i.absoluteScale},
      {"storage", toString(lf.storageKind())},
      {"provenance", i.provenance},
      {"description", i.description},
  };
}

void checkLightFieldOutput(const fs::path& path) {
  // A light field is an OpenEXR file: its name says so (an output's extension matches what is
  // written).
  if (lowerExtension(path) != ".exr")
    fail("{}: a light field is written as OpenEXR; name it .exr (e.g. lamp.lf.exr)", path.string());
  checkOutputFile(path);
}

void writeLightField(const fs::path& path, const LightField& lf) {
  checkLightFieldOutput(path);
  const LightFieldGeometry& g = lf.geometry();
  withContext(path.string(), [&] { checkStoredShift(g); });
  const int width = g.Nu * g.W, height = g.Nv * g.H;
  // Mosaic in image order: tile (m, Nv - 1 - n), row H - 1 - j within the tile.
  std::vector<float> mosaic(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (int j = 0; j < g.H; ++j) {
        const size_t y = static_cast<size_t>((g.Nv - 1 - n) * g.H + (g.H - 1 - j));
        for (int k = 0; k < g.W; ++k) {
          const Color e = lf.E(m, n, k, j);
          float* p =
              &mosaic[(y * static_cast<size_t>(width) + static_cast<size_t>(m * g.W + k)) * 3];
          p[0] = static_cast<float>(e.r);
          p[1] = static_cast<float>(e.g);
          p[2] = static_cast<float>(e.b);
          // What the reader refuses is not written.
          for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(p[c]))
              fail("{}: cannot write view ({}, {}) pixel ({}, {}): {:g} is not finite as a float",
                   path.string(), m, n, k, j,
                   c == 0   ? e.r
                   : c == 1 ? e.g
                            : e.b);
            if (p[c] < 0 && lf.info().coefficients == Coefficients::NonNegative)
              fail(
                  "{}: cannot write view ({}, {}) pixel ({}, {}): {} in a field of non-negative "
                  "coefficients",
                  path.string(), m, n, k, j, p[c]);
          }
        }
      }
  AtomicOutput out(path);
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    header.insert("luxfield", Imf::StringAttribute(lightFieldHeader(lf).dump()));
    Imf::OutputFile file(out.tempPath().c_str(), header);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(mosaic.data());
    const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(width);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + 4, xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 8, xs, ys));
    file.setFrameBuffer(fb);
    file.writePixels(height);
  } catch (const std::exception& e) {
    fail("{}: cannot write light field: {}", path.string(), e.what());
  }
  out.commit();
}

namespace {

// The header's geometry, validated.
LightFieldGeometry readStoredGeometry(const json& j, const std::string& hw,
                                      const std::string& where) {
  const json& jg = key(j, "geometry", hw);
  const std::string gw = hw + ": geometry";
  LightFieldGeometry g;
  g.zS = number(jg, "zS", gw);
  g.d = number(jg, "d", gw);
  std::tie(g.Nu, g.Nv) = intPair(jg, "views", gw);
  std::tie(g.du, g.dv) = numberPair(jg, "spacing", gw);
  const auto [cx, cy] = numberPair(jg, "centre", gw);
  g.centre = {cx, cy};
  std::tie(g.W, g.H) = intPair(jg, "window", gw);
  std::tie(g.ds, g.dt) = numberPair(jg, "pitch", gw);
  std::tie(g.sw, g.sh) = intPair(jg, "shift", gw);
  const auto [mx, my] = numberPair(jg, "mCentre", gw);
  g.mCentre = {mx, my};
  try {
    g.validate();
    checkStoredShift(g);
  } catch (const Error& e) {
    throw e.in(where);
  }

  return g;
}

// The header's basis, dual, prefilter, coefficients, channels, unit and provenance.
LightFieldInfo readStoredInfo(const json& j, const std::string& hw) {
  LightFieldInfo info;
  info.basis = text(j, "basis", hw);
  const json& jd = key(j, "dual", hw);
  const std::string dw = hw + ": dual";
  info.dualSpec.halfWidth = number(jd, "halfWidth", dw);
  info.dualSpec.degree = static_cast<int>(number(jd, "degree", dw));
  info.dualSpec.continuity = static_cast<int>(number(jd, "continuity", dw));
  info.dualSpec.knotsPerUnit = static_cast<int>(number(jd, "knotsPerGridStep", dw));
  info.dualSpec.criterion =
      withContext(dw, [&] { return parseDualCriterion(text(jd, "criterion", dw)); });
  info.dualSpec.partitionOfUnity = JsonNode(jd, dw).at("partitionOfUnity").boolean();
  info.prefilter = withContext(hw, [&] { return parsePrefilter(text(j, "prefilter", hw)); });
  // Files before the non-negative reconstruction hold the measurement.
  if (j.contains("coefficients"))
    info.coefficients =
        withContext(hw, [&] { return parseCoefficients(text(j, "coefficients", hw)); });
  const json& ch = key(j, "channels", hw);
  if (!ch.is_array() || ch.size() != 3) fail("{}: 'channels' must name three channels", hw);
  for (size_t c = 0; c < 3; ++c) {
    if (!ch[c].is_string()) fail("{}: 'channels' must be strings", hw);
    info.channels[c] = ch[c].get<std::string>();
  }
  info.unit = text(j, "unit", hw);
  info.absoluteScale = number(j, "absoluteScale", hw);
  if (j.contains("provenance")) info.provenance = j["provenance"];
  if (j.contains("description") && j["description"].is_string())
    info.description = j["description"];

  return info;
}

// The image must be the mosaic the header describes, and the file large enough to hold it.
void checkMosaicImage(const Imf::Header& h, const LightFieldGeometry& g, uintmax_t fileSize,
                      const std::string& where) {
  const Imath::Box2i dw2 = h.dataWindow();
  const long width = static_cast<long>(dw2.max.x) - dw2.min.x + 1,
             height = static_cast<long>(dw2.max.y) - dw2.min.y + 1;
  if (width != static_cast<long>(g.Nu) * g.W || height != static_cast<long>(g.Nv) * g.H)
    fail("{}: image is {}x{} pixels but {}x{} views of {}x{} need {}x{}", where, width, height,
         g.Nu, g.Nv, g.W, g.H, static_cast<long>(g.Nu) * g.W, static_cast<long>(g.Nv) * g.H);
  for (const char* c : {"R", "G", "B"}) {
    const Imf::Channel* channel = h.channels().findChannel(c);
    if (!channel) fail("{}: channel {} is missing", where, c);
    if (channel->xSampling != 1 || channel->ySampling != 1)
      fail("{}: channel {} is subsampled", where, c);
  }
  const double raw = static_cast<double>(width) * static_cast<double>(height) * 12.0;
  if (raw > 1100.0 * static_cast<double>(fileSize))  // zlib cannot compress beyond ~1032:1
    fail("{}: {} bytes cannot hold {}x{} float pixels (truncated?)", where, fileSize, width,
         height);
}

// The mosaic's pixels (R, G, B floats, row 0 at the top).
std::vector<float> readMosaic(Imf::InputFile& file, const std::string& where) {
  const Imath::Box2i dw2 = file.header().dataWindow();
  const long width = static_cast<long>(dw2.max.x) - dw2.min.x + 1,
             height = static_cast<long>(dw2.max.y) - dw2.min.y + 1;
  std::vector<float> mosaic(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  Imf::FrameBuffer fb;
  const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(width);
  char* base = reinterpret_cast<char*>(mosaic.data()) -
               (static_cast<long>(dw2.min.x) * static_cast<long>(xs)) -
               (static_cast<long>(dw2.min.y) * static_cast<long>(ys));
  fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
  fb.insert("G", Imf::Slice(Imf::FLOAT, base + 4, xs, ys));
  fb.insert("B", Imf::Slice(Imf::FLOAT, base + 8, xs, ys));
  file.setFrameBuffer(fb);
  if (!file.isComplete()) fail("{}: file is incomplete (truncated)", where);
  file.readPixels(dw2.min.y, dw2.max.y);

  return mosaic;
}

// The mosaic as views (view (0, 0) at the bottom left, window rows from the bottom), each value
// finite and, in a non-negative field, not negative.
std::vector<float> mosaicToViews(const std::vector<float>& mosaic, const LightFieldGeometry& g,
                                 const LightFieldInfo& info, const std::string& where) {
  const size_t width = static_cast<size_t>(g.Nu) * static_cast<size_t>(g.W);
  std::vector<float> views(mosaic.size());
  size_t i = 0;
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (int jj = 0; jj < g.H; ++jj) {
        const size_t y = static_cast<size_t>((g.Nv - 1 - n) * g.H + (g.H - 1 - jj));
        for (int k = 0; k < g.W; ++k) {
          const float* p = &mosaic[(y * width + static_cast<size_t>(m * g.W + k)) * 3];
          for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(p[c]))
              fail("{}: non-finite value in view ({}, {}) pixel ({}, {})", where, m, n, k, jj);
            if (p[c] < 0 && info.coefficients == Coefficients::NonNegative)
              fail(
                  "{}: header: coefficients: 'nonnegative' but view ({}, {}) pixel ({}, {}) "
                  "holds {}",
                  where, m, n, k, jj, p[c]);
            views[i++] = p[c];
          }
        }
      }
  return views;
}

}  // namespace

LightField readLightField(const fs::path& path, StorageKind storage) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    fail("{}: {}", where,
         fs::exists(path, ec) ? "not a regular file (a folder or a device)" : "no such file");
  const auto fileSize = fs::file_size(path, ec);
  checkExrHeader(path);
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    const auto* attr = h.findTypedAttribute<Imf::StringAttribute>("luxfield");
    if (!attr) fail("{}: not a luxfield light field (no 'luxfield' header attribute)", where);
    const json j = parseJsonText(attr->value(), where + ": header JSON");
    const std::string hw = where + ": header";
    if (text(j, "format", hw) != kLightFieldFormat)
      fail("{}: 'format' is not '{}'", hw, kLightFieldFormat);
    const double version = number(j, "version", hw);
    if (version != kLightFieldVersion)
      fail("{}: version {} is not supported (this build reads version {})", hw, version,
           kLightFieldVersion);

    const LightFieldGeometry g = readStoredGeometry(j, hw, where);
    const LightFieldInfo info = readStoredInfo(j, hw);
    checkMosaicImage(h, g, fileSize, where);
    const std::vector<float> views = mosaicToViews(readMosaic(file, where), g, info, where);
    try {
      return LightField(g, info, views, storage);
    } catch (const Error& e) {
      throw e.in(where);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: cannot read light field: {}", where, e.what());
  }
}

LightField readLightField(const fs::path& path, StorageKind storage,
                          FieldReconstruction reconstruction) {
  LightField lf = readLightField(path, storage);
  try {
    return fieldFor(std::move(lf), reconstruction);
  } catch (const Error& e) {
    throw e.in(path.string());
  }
}

}  // namespace luxfield
