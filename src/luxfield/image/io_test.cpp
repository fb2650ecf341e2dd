#include "luxfield/image/io.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "luxfield/image/plot.h"
#include "luxfield/image/polar.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/rng.h"

namespace luxfield {

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("luxfield_imageio_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  static Image randomImage(int w, int h, int c, double lo, double hi, uint64_t seed) {
    Image img(w, h, c);
    Rng rng(seed);
    for (float& v : img.data()) v = static_cast<float>(lo + (hi - lo) * rng.uniform());
    return img;
  }
  fs::path dir;
};

TEST_F(ImageIo, ExrRoundTripIsExactForEveryChannelCount) {
  for (int c : {1, 2, 3, 4, 5}) {
    const Image img = randomImage(37, 23, c, -2.0, 50.0, static_cast<uint64_t>(c));
    const fs::path p = dir / ("img" + std::to_string(c) + ".exr");
    writeExr(p, img);
    const Image back = readExr(p);
    ASSERT_EQ(back.width(), 37);
    ASSERT_EQ(back.height(), 23);
    ASSERT_EQ(back.channels(), c);
    EXPECT_EQ(back.channelNames(), img.channelNames());
    EXPECT_EQ(back.data(), img.data());  // float32 stored as float32: bit exact, signs kept
  }
}

TEST_F(ImageIo, PfmRoundTripIsExactAndRowsAreFlipped) {
  for (int c : {1, 3}) {
    Image img = randomImage(19, 11, c, -1.0, 1e6, 9);
    img.at(0, 0, 0) = 123.0f;  // top-left
    const fs::path p = dir / "img.pfm";
    writePfm(p, img);
    EXPECT_EQ(readPfm(p).data(), img.data());
  }
  EXPECT_THROW(writePfm(dir / "x.pfm", Image(2, 2, 2)), Error);
}

TEST_F(ImageIo, PngRoundTripWithinQuantization) {
  for (int bits : {8, 16})
    for (int c : {1, 2, 3, 4}) {
      const Image img = randomImage(31, 17, c, 0.0, 1.0, static_cast<uint64_t>(bits * 10 + c));
      const fs::path p = dir / "img.png";
      writePng(p, img, {.bitDepth = bits});
      PngInfo info;
      const Image back = readPng(p, &info);
      ASSERT_EQ(back.channels(), c);
      EXPECT_EQ(info.bitDepth, bits);
      const double step = 1.0 / ((1 << bits) - 1);
      for (size_t i = 0; i < img.data().size(); ++i)
        ASSERT_NEAR(back.data()[i], img.data()[i], 0.5 * step + 1e-7) << bits << " bit, " << c;
    }
}

TEST_F(ImageIo, TiffRoundTripFor8And16BitAndFloat) {
  for (int bits : {8, 16, 32})
    for (int c : {1, 3, 4}) {
      const Image img = randomImage(29, 13, c, 0.0, 1.0, static_cast<uint64_t>(bits * 7 + c));
      const fs::path p = dir / ("img" + std::to_string(bits) + "_" + std::to_string(c) + ".tif");
      writeTiff(p, img, bits);
      TiffInfo info;
      const Image back = readTiff(p, &info);
      ASSERT_EQ(back.width(), 29);
      ASSERT_EQ(back.height(), 13);
      ASSERT_EQ(back.channels(), c);
      EXPECT_EQ(info.bitDepth, bits);
      EXPECT_EQ(info.isFloat, bits == 32);
      const double tol = bits == 32 ? 0 : 0.5 / ((1 << bits) - 1) + 1e-7;
      for (size_t i = 0; i < img.data().size(); ++i)
        ASSERT_NEAR(back.data()[i], img.data()[i], tol);
    }
  // The same through readImage, and a damaged file names itself.
  writeTiff(dir / "a.tiff", randomImage(8, 8, 3, 0, 1, 3), 16);
  EXPECT_EQ(readImage(dir / "a.tiff").width(), 8);
  std::ofstream(dir / "bad.tif") << "II*\0 garbage";
  try {
    readImage(dir / "bad.tif");
    ADD_FAILURE() << "read a damaged TIFF";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tif"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writeTiff(dir / "x.tif", Image(2, 2, 3), 12), Error);
}

TEST_F(ImageIo, PngSrgbEncodingAndClamping) {
  Image img(3, 1, 1);
  img.at(0, 0) = 0.18f;
  img.at(1, 0) = -1.0f;
  img.at(2, 0) = 7.0f;
  const fs::path p = dir / "s.png";
  writePng(p, img, {.bitDepth = 16, .srgbEncode = true});
  const Image back = readPng(p);
  EXPECT_NEAR(srgbToLinear(back.at(0, 0)), 0.18, 1e-4);
  EXPECT_EQ(back.at(1, 0), 0.0f);
  EXPECT_EQ(back.at(2, 0), 1.0f);
}

TEST_F(ImageIo, PngRecordsDpiInPhys) {
  const fs::path p = dir / "dpi.png";
  writePng(p, Image(8, 8, 1, 0.5f), {.bitDepth = 16, .dpi = 1016});
  PngInfo info;
  readPng(p, &info);
  ASSERT_TRUE(info.hasPhys);
  EXPECT_EQ(info.pixelsPerMetreX, 40000u);  // 1016 dpi = 40000 pixels per metre exactly
  EXPECT_EQ(info.pixelsPerMetreY, 40000u);
  EXPECT_NEAR(info.dpiX, 1016, 1e-9);
}

TEST_F(ImageIo, CorruptOrMissingFilesFailWithTheirName) {
  const fs::path junk = dir / "junk.png";
  std::ofstream(junk) << "not an image at all";
  for (const fs::path& p : {junk, dir / "missing.png", dir / "missing.exr"}) {
    try {
      readImage(p);
      ADD_FAILURE() << "read " << p;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos) << e.what();
    }
  }
  // A truncated PNG and a truncated PFM.
  writePng(dir / "t.png", randomImage(64, 64, 3, 0, 1, 1), {.bitDepth = 16});
  fs::resize_file(dir / "t.png", fs::file_size(dir / "t.png") / 2);
  EXPECT_THROW(readPng(dir / "t.png"), Error);
  writePfm(dir / "t.pfm", randomImage(8, 8, 3, 0, 1, 1));
  fs::resize_file(dir / "t.pfm", fs::file_size(dir / "t.pfm") - 4);
  EXPECT_THROW(readPfm(dir / "t.pfm"), Error);
  std::ofstream(dir / "huge.pfm") << "PF\n100000000 100000000\n-1.0\n";
  EXPECT_THROW(readPfm(dir / "huge.pfm"), Error);
  std::ofstream(dir / "t.exr") << "v/1\x01 not really";
  EXPECT_THROW(readExr(dir / "t.exr"), Error);
  EXPECT_THROW(writeImage(dir / "x.bmp", Image(2, 2, 1)), Error);
}

// The header's size is known and checked before anything is decoded (a 2.6 MB PNG that
// declared 30000 x 30000 pixels was decoded in full, 15-20 s, then bad_alloc).
TEST_F(ImageIo, HeadersAreReadAloneAndHugeImagesRefusedBeforeDecoding) {
  for (const char* name : {"h.png", "h.exr", "h.pfm"})
    writeImage(dir / name, randomImage(13, 7, 3, 0, 1, 2));
  writeTiff(dir / "h.tif", randomImage(13, 7, 3, 0, 1, 2), 16);
  for (const char* name : {"h.png", "h.exr", "h.pfm", "h.tif"}) {
    const ImageHeader h = readImageHeader(dir / name);
    EXPECT_EQ(h.width, 13) << name;
    EXPECT_EQ(h.height, 7) << name;
  }
  // A PNG whose IHDR says 30000 x 30000 (the CRC made right, so libpng accepts the chunk).
  std::string png;
  {
    std::ifstream in(dir / "h.png", std::ios::binary);
    png.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto be32 = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i)
      png[at + static_cast<size_t>(i)] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
  };
  be32(16, 30000);
  be32(20, 30000);
  uint32_t crc = 0xffffffffu;  // CRC-32 of "IHDR" and its 13 data bytes
  for (size_t i = 12; i < 12 + 4 + 13; ++i) {
    crc ^= static_cast<unsigned char>(png[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  be32(29, ~crc);
  std::ofstream(dir / "huge.png", std::ios::binary)
      .write(png.data(), static_cast<std::streamsize>(png.size()));
  for (auto read : {+[](const fs::path& p) { (void)readImageHeader(p); },
                    +[](const fs::path& p) { (void)readPng(p); }}) {
    try {
      read(dir / "huge.png");
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("huge.png"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("30000x30000"), std::string::npos) << e.what();
    }
  }
  // 10000 x 10000 is under the pixel limit, but no 500-byte file holds it (fuzzing found such
  // headers allocating and zeroing gigabytes before the reader noticed the data missing).
  be32(16, 10000);
  be32(20, 10000);
  crc = 0xffffffffu;
  for (size_t i = 12; i < 12 + 4 + 13; ++i) {
    crc ^= static_cast<unsigned char>(png[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  be32(29, ~crc);
  std::ofstream(dir / "big.png", std::ios::binary)
      .write(png.data(), static_cast<std::streamsize>(png.size()));
  try {
    (void)readPng(dir / "big.png");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than a file of"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "huge.pfm") << "PF\n30000 30000\n-1.0\n";
  EXPECT_THROW(readImageHeader(dir / "huge.pfm"), Error);
  std::ofstream(dir / "junk.img") << "neither";
  EXPECT_THROW(readImageHeader(dir / "junk.img"), Error);
}

// Fuzz findings (fuzz/, docs/RELIABILITY.md): EXR headers whose channel list or attribute sizes
// made OpenEXR allocate and zero gigabytes (over 10 s each) before failing; refused at once now.
TEST_F(ImageIo, FuzzFoundExrHeadersAreRefusedAtOnce) {
  for (const char* name : {"image-slow-exr-header-1.exr", "image-slow-exr-header-2.exr"}) {
    const fs::path file = fs::path(LUXFIELD_TEST_DATA) / "fuzz" / name;
    const auto start = std::chrono::steady_clock::now();
    EXPECT_THROW((void)readExr(file), Error) << name;
    EXPECT_THROW((void)readImageHeader(file), Error) << name;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0)
        << name;
  }
}

TEST_F(ImageIo, FailedWriteLeavesNothingBehind) {
  EXPECT_THROW(writeExr(dir / "nodir" / "a.exr", Image(4, 4, 3)), Error);
  EXPECT_THROW(writePng(dir / "a.png", Image(4, 4, 3), {.bitDepth = 12}), Error);
  EXPECT_THROW(writePng(dir / "b.png", Image(4, 4, 5)), Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(ImageIo, BoxDownsampleAveragesBlocks) {
  Image img(4, 2, 1);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) img.at(x, y) = static_cast<float>(x + 10 * y);
  const Image d = img.downsampleBox(2, 2);
  ASSERT_EQ(d.width(), 2);
  EXPECT_FLOAT_EQ(d.at(0, 0), 5.5f);
  EXPECT_FLOAT_EQ(d.at(1, 0), 7.5f);
  EXPECT_THROW(img.downsampleBox(3, 1), Error);
}

TEST_F(ImageIo, PlotsAreWrittenAsSvgAndPng) {
  Plot plot;
  plot.title = "test";
  plot.xLabel = "x (mm)";
  plot.yLabel = "y";
  PlotSeries s;
  s.label = "line";
  for (int i = 0; i < 100; ++i) {
    s.x.push_back(i);
    s.y.push_back(std::sin(i * 0.1));
  }
  plot.series = {s};
  writePlot(dir / "p.svg", plot);
  writePlot(dir / "p.png", plot);
  EXPECT_NE(readTextFile(dir / "p.svg").find("<svg"), std::string::npos);
  const Image png = readPng(dir / "p.png");
  EXPECT_EQ(png.width(), 800);
  EXPECT_EQ(png.height(), 500);
  // Not blank: the curve and the axes put dark pixels on the white page.
  int dark = 0;
  for (int y = 0; y < png.height(); ++y)
    for (int x = 0; x < png.width(); ++x) dark += png.at(x, y, 0) < 0.5f;
  EXPECT_GT(dark, 1000);
  EXPECT_THROW(writePlot(dir / "p.jpg", plot), Error);
}

// The polar diagram's orientation: angle 0 (the nadir) straight down, +90 to the right; the rings
// round values above the data.
TEST_F(ImageIo, PolarDiagramsPointTheNadirDownAndPositiveAnglesRight) {
  EXPECT_EQ(polarOuterRing(1267), 1500);
  EXPECT_EQ(polarOuterRing(0.0204), 0.025);
  EXPECT_EQ(polarOuterRing(400), 400);
  EXPECT_NEAR(polarRingStep(1500), 500, 1e-9);
  EXPECT_NEAR(polarRingStep(400), 100, 1e-9);
  EXPECT_NEAR(polarRingStep(0.025), 0.005, 1e-12);
  PolarPlot plot;
  plot.rMax = 10;
  plot.series = {{{0, 90}, {0, 10}, "", 0xff0000, 3, false},  // centre to the right
                 {{0, 0}, {0, 10}, "", 0x0000ff, 3, false}};  // centre downwards
  writePolarPlot(dir / "polar.png", plot);
  writePolarPlot(dir / "polar.svg", plot);
  EXPECT_NE(readTextFile(dir / "polar.svg").find("<svg"), std::string::npos);
  const Image png = readPng(dir / "polar.png");
  const double cx = png.width() / 2.0;
  int red = 0, blue = 0, redLeft = 0, blueAside = 0, redRow = -1;
  double blueTop = 1e9;
  for (int y = 0; y < png.height(); ++y)
    for (int x = 0; x < png.width(); ++x) {
      const float r = png.at(x, y, 0), g = png.at(x, y, 1), b = png.at(x, y, 2);
      if (r > 0.9f && g < 0.1f && b < 0.1f) {
        ++red;
        redLeft += x < cx - 3;
        redRow = y;
      }
      if (b > 0.9f && r < 0.1f && g < 0.1f) {
        ++blue;
        blueAside += std::abs(x - cx) > 3;
        blueTop = std::min(blueTop, static_cast<double>(y));
      }
    }
  EXPECT_GT(red, 300);
  EXPECT_GT(blue, 300);
  EXPECT_EQ(redLeft, 0);
  EXPECT_EQ(blueAside, 0);
  EXPECT_GE(blueTop, redRow - 3);  // the blue line starts where the red one runs: the centre
  EXPECT_THROW(writePolarPlot(dir / "polar.jpg", plot), Error);
}

}  // namespace luxfield
