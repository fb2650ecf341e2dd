// The light field file: round trips, and every kind of bad file rejected with a clear Error
// (never a crash): wrong magic, wrong version, missing keys, NaN, negative or huge sizes,
// inconsistent image, truncation, and a corpus of randomly mutated files.
#include "luxfield/lightfield/format.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <chrono>

#include <fstream>

#include "luxfield/image/io.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

LightFieldGeometry geometry() {
  LightFieldGeometry g;
  g.Nu = 4;
  g.Nv = 3;
  g.du = g.dv = 1e-3;
  g.W = 10;
  g.H = 8;
  g.ds = g.dt = 0.25e-3;
  g.sw = g.sh = 4;
  return g;
}

Color signedPattern(double u, double v, double s, double t) {
  return {static_cast<float>(1e3 * s + u), static_cast<float>(-2e3 * t + v),
          static_cast<float>(0.5 - 1e6 * s * t)};
}

}  // namespace

class LightFieldFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("luxfield_lffile_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // An EXR with the given header JSON and image size, bypassing our writer.
  fs::path rawFile(const std::string& name, const std::string& headerJson, int width, int height) {
    const fs::path p = dir / name;
    Imf::Header h(width, height);
    for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
    h.insert("luxfield", Imf::StringAttribute(headerJson));
    std::vector<float> px(static_cast<size_t>(width) * static_cast<size_t>(height) * 3, 1.0f);
    Imf::OutputFile f(p.c_str(), h);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(px.data());
    const size_t xs = 12, ys = 12 * static_cast<size_t>(width);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + 4, xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 8, xs, ys));
    f.setFrameBuffer(fb);
    f.writePixels(height);
    return p;
  }

  void expectRejected(const fs::path& p, const std::string& mention) {
    try {
      readLightField(p);
      ADD_FAILURE() << "accepted " << p << " (" << mention << ")";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p.filename().string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(mention), std::string::npos) << msg;
    }
  }

  fs::path dir;
};

TEST_F(LightFieldFile, Float32RoundTripIsBitExact) {
  LightFieldInfo info;
  info.description = "round trip";
  info.provenance = {{"luminaire", "test"}, {"seed", 7}};
  info.unit = "relative";
  const LightField lf = makeSpanLightField(geometry(), info, signedPattern);
  writeLightField(dir / "a.lf.exr", lf);
  const LightField back = readLightField(dir / "a.lf.exr");
  EXPECT_EQ(back.viewData(), lf.viewData());
  EXPECT_EQ(lightFieldHeader(back), lightFieldHeader(lf));
  EXPECT_EQ(back.info().provenance["seed"], 7);
}

TEST_F(LightFieldFile, MosaicDrawsTheViewsInThePlanesCoordinates) {
  // View (m, n) is the tile in column m, row Nv - 1 - n; window row j is tile row H - 1 - j.
  const LightField lf = makeSpanLightField(geometry(), {}, signedPattern);
  writeLightField(dir / "m.exr", lf);
  const Image mosaic = readImage(dir / "m.exr");
  const LightFieldGeometry& g = lf.geometry();
  ASSERT_EQ(mosaic.width(), g.Nu * g.W);
  ASSERT_EQ(mosaic.height(), g.Nv * g.H);
  const int m = 3, n = 0, k = 2, j = 1;
  EXPECT_EQ(mosaic.at(m * g.W + k, (g.Nv - 1 - n) * g.H + (g.H - 1 - j), 1), lf.E(m, n, k, j).g);
}

TEST_F(LightFieldFile, RgbeStorageRoundTripsWithinItsError) {
  const LightField lf = makeSpanLightField(geometry(), {}, signedPattern, StorageKind::SignedRgbe);
  writeLightField(dir / "r.exr", lf);
  const LightField back = readLightField(dir / "r.exr", StorageKind::SignedRgbe);
  const LightField exact = makeSpanLightField(geometry(), {}, signedPattern);
  const std::vector<float> a = back.viewData(), b = exact.viewData();
  for (size_t i = 0; i < a.size(); i += 3) {
    const double maxAbs = std::max({std::abs(b[i]), std::abs(b[i + 1]), std::abs(b[i + 2])});
    for (size_t c = 0; c < 3; ++c) ASSERT_LE(std::abs(a[i + c] - b[i + c]), maxAbs / 255.5 + 1e-30);
  }
  EXPECT_EQ(lightFieldHeader(back)["storage"], "rgbe");
}

TEST_F(LightFieldFile, RejectsBadHeaders) {
  const LightField lf = makeSpanLightField(geometry(), {}, signedPattern);
  const nlohmann::json good = lightFieldHeader(lf);
  const int w = 40, h = 24;
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j);
    return j.dump();
  };
  expectRejected(rawFile("magic.exr", with([](auto& j) { j["format"] = "something-else"; }), w, h),
                 "format");
  expectRejected(rawFile("version.exr", with([](auto& j) { j["version"] = 2; }), w, h),
                 "version 2");
  expectRejected(rawFile("nokey.exr", with([](auto& j) { j["geometry"].erase("d"); }), w, h),
                 "geometry: d: missing");
  expectRejected(rawFile("nan.exr", with([](auto& j) { j["geometry"]["d"] = nullptr; }), w, h),
                 "geometry: d: must be a number");
  expectRejected(rawFile("negative.exr", with([](auto& j) {
                           j["geometry"]["views"] = {-4, 3};
                         }),
                         w, h),
                 "views");
  expectRejected(rawFile("huge.exr", with([](auto& j) {
                           j["geometry"]["window"] = {100000, 8};
                         }),
                         w, h),
                 "window");
  expectRejected(rawFile("zero.exr", with([](auto& j) {
                           j["geometry"]["pitch"] = {0.0, 1e-4};
                         }),
                         w, h),
                 "pitch");
  expectRejected(rawFile("frac.exr", with([](auto& j) {
                           j["geometry"]["views"] = {4.5, 3};
                         }),
                         w, h),
                 "views");
  expectRejected(rawFile("mismatch.exr", good.dump(), w + 1, h), "41x24");
  // A shift that is neither a fixed sensor's 0 nor the moving window's spacing / pitch (4 here);
  // its windows would lie where the measurement did not put them.
  expectRejected(rawFile("shift.exr", with([](auto& j) {
                           j["geometry"]["shift"] = {3, 4};
                         }),
                         w, h),
                 "shift 3 along s");
  LightFieldGeometry skew = geometry();
  skew.sw = 2;
  EXPECT_THROW(writeLightField(dir / "skew.lf.exr", makeSpanLightField(skew, {}, signedPattern)),
               Error);
  EXPECT_FALSE(fs::exists(dir / "skew.lf.exr"));
  expectRejected(rawFile("basis.exr", with([](auto& j) { j["basis"] = "gauss"; }), w, h), "gauss");
  expectRejected(rawFile("prefilter.exr", with([](auto& j) { j["prefilter"] = "lens"; }), w, h),
                 "lens");
  expectRejected(rawFile("json.exr", "{not json", w, h), "header JSON: not valid JSON");
  expectRejected(rawFile("array.exr", "[1,2,3]", w, h), "header: (top level): must be an object");
  // A plain EXR without our attribute, and files that are not EXR at all.
  writeImage(dir / "plain.exr", Image(4, 4, 3));
  expectRejected(dir / "plain.exr", "not a luxfield light field");
  std::ofstream(dir / "text.exr") << "hello";
  expectRejected(dir / "text.exr", "text.exr");
  expectRejected(dir / "missing.exr", "no such file");
}

TEST_F(LightFieldFile, RejectsTruncatedAndMutatedFilesWithoutCrashing) {
  const LightField lf = makeSpanLightField(geometry(), {}, signedPattern);
  const fs::path good = dir / "good.exr";
  writeLightField(good, lf);
  const std::string bytes = readTextFile(good);
  int rejected = 0, accepted = 0;
  // Every truncation must fail.
  for (size_t len : {size_t{0}, size_t{3}, size_t{100}, bytes.size() / 4, bytes.size() / 2,
                     bytes.size() - 100, bytes.size() - 1}) {
    const fs::path p = dir / "trunc.exr";
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(len));
    EXPECT_THROW(readLightField(p), Error) << "truncated to " << len;
  }
  // Random byte flips anywhere: the reader either accepts (a flip inside pixel data) or throws
  // our Error; anything else (a crash, another exception type) fails the test.
  Rng rng(99);
  for (int i = 0; i < 300; ++i) {
    std::string mutated = bytes;
    const int flips = 1 + static_cast<int>(rng.uniformInt(4));
    for (int f = 0; f < flips; ++f)
      mutated[rng.uniformInt(static_cast<uint32_t>(mutated.size()))] =
          static_cast<char>(rng.uniformInt(256));
    const fs::path p = dir / "mut.exr";
    std::ofstream(p, std::ios::binary)
        .write(mutated.data(), static_cast<std::streamsize>(mutated.size()));
    try {
      readLightField(p);
      ++accepted;
    } catch (const Error&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 50);
  RecordProperty("mutations_accepted", accepted);
}

// The message readLightField refuses a file with ("" when it reads it).
static std::string refusalOf(const fs::path& file) {
  try {
    (void)readLightField(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Reproducers the fuzz campaign found (fuzz/, docs/RELIABILITY.md), each refused quickly now.
TEST_F(LightFieldFile, FuzzFindingsAreRefusedQuickly) {
  const fs::path fuzzDir = fs::path(LUXFIELD_TEST_DATA) / "fuzz";
  const auto start = std::chrono::steady_clock::now();
  // A string attribute declaring about 2 GB in a 1 kB file: OpenEXR resized a string to it
  // (timeout, then out of memory) before it noticed the file was short.
  const std::string huge = refusalOf(fuzzDir / "lightfield-huge-string-attribute.lf.exr");
  EXPECT_NE(huge.find("damaged EXR header"), std::string::npos) << huge;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  // A channel list whose entries run past its declared size: OpenEXR read on to its terminator,
  // so its reading of the header parted from ours and reached a string of 1.8 GB (19 s).
  const std::string overrun = refusalOf(fuzzDir / "lightfield-channel-list-overrun.lf.exr");
  EXPECT_NE(overrun.find("channel list"), std::string::npos) << overrun;
  // A lineOrder attribute declared 9 bytes long: OpenEXR reads the one byte its type has, and
  // its reading parted from ours again (13 s).
  const std::string fixed = refusalOf(fuzzDir / "lightfield-fixed-size-attribute.lf.exr");
  EXPECT_NE(fixed.find("lineOrder"), std::string::npos) << fixed;
}

TEST_F(LightFieldFile, WriteIsAtomic) {
  const LightField lf = makeSpanLightField(geometry(), {}, signedPattern);
  EXPECT_THROW(writeLightField(dir / "nodir" / "x.exr", lf), Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

// The writer refuses what the reader refuses: a value that is not finite as a float (1e39 is a
// finite double), a negative one in a field declared non-negative. Nothing is written.
TEST_F(LightFieldFile, TheWriterRefusesWhatTheReaderRefuses) {
  const LightField good = makeSpanLightField(geometry(), {}, signedPattern);
  std::vector<float> views = good.viewData();
  views[7] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(writeLightField(dir / "inf.lf.exr", LightField(good.geometry(), good.info(), views)),
               Error);
  views[7] = -1;
  LightFieldInfo info = good.info();
  info.coefficients = Coefficients::NonNegative;
  EXPECT_THROW(writeLightField(dir / "neg.lf.exr", LightField(good.geometry(), info, views)),
               Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace luxfield
