// EULUMDAT: the shared real and template files, every symmetry on a hand-made file whose answer
// is known, and hostile files refused naming the line.
#include "luxfield/photometry/eulumdat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/math.h"

namespace luxfield {
namespace {

namespace fs = std::filesystem;

// An independent integral of a file's own grid: trapezoids in gamma of I sin(gamma) and in C over
// the stored planes, the symmetry's copies counted by weight (cd/klm times the lamps' klm).
double trapezoidFlux(const EulumdatFile& f) {
  const double toRad = kPi / 180, klm = f.lampFlux() / 1000 * f.conversionFactor;
  const auto planeIntegral = [&](int k) {  // integral over gamma of I sin(gamma)
    double s = 0;
    for (size_t g = 0; g + 1 < f.gamma.size(); ++g) {
      const double a = f.gamma[g] * toRad, b = f.gamma[g + 1] * toRad;
      const double ia = f.values[static_cast<size_t>(k) * f.gamma.size() + g],
                   ib = f.values[static_cast<size_t>(k) * f.gamma.size() + g + 1];
      s += 0.5 * (ia * std::sin(a) + ib * std::sin(b)) * (b - a);
    }
    return s;
  };
  const int n = f.storedPlanes();
  if (n == 1) return 2 * kPi * planeIntegral(0) * klm;
  std::vector<double> c;  // the stored planes' C angles, unwrapped and increasing
  for (int k = 0; k < n; ++k) {
    double a = f.c[static_cast<size_t>((f.firstPlane() + k) % f.planes)];
    if (!c.empty() && a < c.back()) a += 360;
    c.push_back(a);
  }
  double flux = 0;
  for (int k = 0; k + 1 < n; ++k)
    flux += 0.5 * (planeIntegral(k) + planeIntegral(k + 1)) * (c[k + 1] - c[k]) * toRad;
  if (f.symmetry == 0)  // the last plane back to C360 = C0
    flux += 0.5 * (planeIntegral(n - 1) + planeIntegral(0)) * (360 - c.back()) * toRad;
  const double copies = f.symmetry == 0 ? 1 : f.symmetry == 4 ? 4 : 2;
  return flux * copies * klm;
}

// A minimal file: Mc planes 360 / Mc apart, gamma 0..180 every `dg` degrees, the stored planes'
// intensities from value(C, gamma), one lamp set of `lampFlux` lm (`lamps` lamps).
std::string makeLdt(int isym, int mc, double dg, const std::function<double(double, double)>& value,
                    double lampFlux = 1000, int lamps = 1) {
  const int ng = static_cast<int>(std::lround(180 / dg)) + 1;
  std::ostringstream o;
  o.precision(17);
  o << "luxfield test\n3\n"
    << isym << "\n"
    << mc << "\n"
    << 360.0 / mc << "\n"
    << ng << "\n"
    << dg << "\n";
  o << "report\nname\nnumber\nfile.ldt\n2026-12-24\n";
  for (int i = 0; i < 9; ++i) o << "100\n";
  o << "50\n80\n1\n0\n";  // DFF, LORL, conversion factor, tilt
  o << "1\n" << lamps << "\nLED\n" << lampFlux << "\n4000K\n80\n10\n";
  for (int i = 0; i < 10; ++i) o << "0.5\n";
  for (int k = 0; k < mc; ++k) o << 360.0 * k / mc << "\n";
  for (int g = 0; g < ng; ++g) o << dg * g << "\n";
  EulumdatFile shape;
  shape.symmetry = isym;
  shape.planes = mc;
  for (int k = 0; k < shape.storedPlanes(); ++k) {
    const double c = 360.0 * ((shape.firstPlane() + k) % mc) / mc;
    for (int g = 0; g < ng; ++g) o << value(c, dg * g) << "\n";
  }
  return o.str();
}

}  // namespace

// Every file of the shared set reads; its flux (luxfield's exact integral of the bilinear
// interpolant) is a trapezoid integral of its own grid within 1 %, and the two measured files'
// flux is their stated light output ratio of the lamps' flux within 0.5 %.
TEST(Eulumdat, EveryFileOfTheSharedSetReads) {
  const fs::path dir = fs::path(LUXFIELD_TEST_DATA) / "ldt";
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".ldt") continue;
    ++files;
    const std::string name = e.path().filename().string();
    ASSERT_EQ(inputKind(e.path()), InputKind::Eulumdat) << name;
    const EulumdatFile f = readEulumdat(e.path());
    const IesProfile p = readFarField(e.path());
    const double flux = p.totalFlux(), reference = trapezoidFlux(f);
    EXPECT_NEAR(flux, reference, 0.01 * reference) << name;
    if (name.rfind("40580", 0) == 0) {
      EXPECT_NEAR(100 * flux / f.lampFlux(), f.lightOutputRatio, 0.5) << name;
    }
  }
  EXPECT_EQ(files, 7);
}

// A constant I0 cd/klm gives I0 times the lamps' klm in every direction, whatever the symmetry:
// 4 pi of it over the sphere.
TEST(Eulumdat, EverySymmetryOfAConstantGivesFourPiOfIt) {
  for (int isym = 0; isym <= 4; ++isym) {
    const IesProfile p = eulumdatProfile(parseEulumdat(makeLdt(
        isym, 24, 5, [](double, double) { return 300; }, 2000)));
    EXPECT_NEAR(p.totalFlux(), 4 * kPi * 600, 1e-9 * 4 * kPi * 600) << "Isym " << isym;
    for (Vec3 d : {Vec3{0, 0, 1}, Vec3{0.3, -0.5, 0.4}, Vec3{-1, 0.2, -0.7}})
      EXPECT_NEAR(p.intensity(d), 600, 1e-9) << "Isym " << isym;
  }
}

// The symmetries' copies fall where they belong: intensity cos(C) + 2 (varying with C, the same
// at C and -C) read through Isym 0, 2, 3 and 4 agrees with the formula at every azimuth where the
// symmetry holds it: Isym 2 mirrors C to 360 - C, Isym 3 C to 180 - C, Isym 4 both.
TEST(Eulumdat, TheSymmetriesMirrorTheStoredPlanes) {
  const double toRad = kPi / 180;
  const auto at = [&](const IesProfile& p, double c, double gamma) {
    const double s = std::sin(gamma * toRad);
    return p.intensity({s * std::cos(c * toRad), s * std::sin(c * toRad), std::cos(gamma * toRad)});
  };
  // cos(C) is symmetric about C0-C180 (C -> -C); |sin(C)| about C90-C270 (C -> 180 - C); |cos(C)|
  // about both.
  struct Case {
    int isym;
    std::function<double(double)> f;
  };
  for (const Case& k :
       {Case{0,
             [](double c) { return 2 + std::cos(c * kPi / 180) + 0.5 * std::sin(c * kPi / 180); }},
        Case{2, [](double c) { return 2 + std::cos(c * kPi / 180); }},
        Case{3, [](double c) { return 2 + std::sin(c * kPi / 180); }},
        Case{4, [](double c) { return 2 + std::abs(std::cos(c * kPi / 180)); }}}) {
    const IesProfile p = eulumdatProfile(
        parseEulumdat(makeLdt(k.isym, 72, 10, [&](double c, double) { return k.f(c); })));
    for (double c = 0; c < 360; c += 5)  // on the planes: exact
      EXPECT_NEAR(at(p, c, 40), k.f(c), 1e-9) << "Isym " << k.isym << " C " << c;
  }
}

// Comma decimals, CRLF line ends, empty text lines and a negative lamp count (absolute
// photometry) read as the plain form does.
TEST(Eulumdat, CommaDecimalsCrlfAndAbsolutePhotometry) {
  const std::string plain = makeLdt(
      1, 1, 2.5, [](double, double g) { return 100 + g; }, 1234.5);
  std::string dos;
  for (char ch : plain) {
    if (ch == '\n') dos += '\r';
    dos += ch == '.' ? ',' : ch;
  }
  const IesProfile a = eulumdatProfile(parseEulumdat(plain)),
                   b = eulumdatProfile(parseEulumdat(dos));
  EXPECT_DOUBLE_EQ(a.totalFlux(), b.totalFlux());
  const EulumdatFile absolute = parseEulumdat(makeLdt(
      1, 1, 2.5, [](double, double g) { return 100 + g; }, 1234.5, -1));
  EXPECT_EQ(absolute.lamps.front().count, -1);
  EXPECT_DOUBLE_EQ(eulumdatProfile(absolute).totalFlux(), a.totalFlux());
}

// Hostile files: each refused naming the file and the line, none read past its end.
TEST(Eulumdat, HostileFilesAreRefusedNamingTheLine) {
  const std::string good = makeLdt(4, 24, 5, [](double, double) { return 1; });
  const auto lineOf = [&](int n) {  // the offset of line n (1-based)
    size_t at = 0;
    for (int i = 1; i < n; ++i) at = good.find('\n', at) + 1;
    return at;
  };
  const auto replaceLine = [&](int n, const std::string& text) {
    std::string s = good;
    const size_t a = lineOf(n), b = s.find('\n', a);
    return s.replace(a, b - a, text);
  };
  const auto refused = [&](const std::string& text, const std::string& expect) {
    try {
      (void)parseEulumdat(text, "hostile.ldt");
      ADD_FAILURE() << "accepted; expected: " << expect;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("hostile.ldt"), std::string::npos) << e.what();
    }
  };
  refused(good.substr(0, good.size() / 2), "the file ends before");
  refused(replaceLine(4, "1000000000"), "line 4: the number of C planes Mc");
  refused(replaceLine(6, "nan"), "line 6");
  refused(replaceLine(3, "7"), "line 3: the symmetry indicator");
  refused(replaceLine(4, "26"), "cannot hold symmetry 4");
  refused(good + "5\n", "after the last intensity");
  // The second C angle below the first; a negative intensity.
  const int cFirst = 2 + 5 + 5 + 9 + 4 + 7 + 10 + 1;  // line of C angle 0
  refused(replaceLine(cFirst + 1, "-3"), "the C angles");
  refused(replaceLine(cFirst + 24 + 37 + 5, "-1"), "is negative");
}

}  // namespace luxfield

namespace luxfield {
namespace {

// The largest relative difference of two profiles' intensities at a's own grid angles, and of
// their flux.
std::pair<double, double> difference(const IesProfile& a, const IesProfile& b) {
  const double toRad = kPi / 180;
  double peak = 0, worst = 0;
  for (double v : a.candela) peak = std::max(peak, v * a.scale());
  for (double h : a.horizontal)
    for (double g : a.vertical) {
      const double s = std::sin(g * toRad);
      const Vec3 d{s * std::cos(h * toRad), s * std::sin(h * toRad), std::cos(g * toRad)};
      worst = std::max(worst, std::abs(a.intensity(d) - b.intensity(d)) / peak);
    }
  return {worst, std::abs(a.totalFlux() - b.totalFlux()) / a.totalFlux()};
}

}  // namespace

// LDT -> IES -> LDT keeps every shared file's symmetry, flux (0.5 %) and intensities at its own
// angles (0.1 % of the peak); IES -> LDT -> IES the same for the five real IES files.
TEST(Eulumdat, RoundTripsKeepTheFarField) {
  const fs::path data(LUXFIELD_TEST_DATA);
  for (const auto& e : fs::directory_iterator(data / "ldt")) {
    if (e.path().extension() != ".ldt") continue;
    const EulumdatFile f = readEulumdat(e.path());
    const IesProfile p = eulumdatProfile(f);
    const IesProfile ies = parseIes(formatIes(p));
    const EulumdatFile back = parseEulumdat(formatEulumdat(eulumdatFromProfile(ies)));
    // The symmetry the data has: the file's, or more where the data has more (the two minimal
    // templates are constant: about the axis).
    if (back.symmetry != f.symmetry) {
      EXPECT_EQ(back.symmetry, 1) << e.path().filename();
      EXPECT_EQ(*std::min_element(f.values.begin(), f.values.end()),
                *std::max_element(f.values.begin(), f.values.end()))
          << e.path().filename();
    }
    const auto [worst, flux] = difference(p, eulumdatProfile(back));
    EXPECT_LT(worst, 1e-3) << e.path().filename();
    EXPECT_LT(flux, 5e-3) << e.path().filename();
  }
  for (int i = 1; i <= 5; ++i) {
    const IesProfile p = readIes(data / "ies" / (std::to_string(i) + ".ies"));
    const EulumdatFile ldt = parseEulumdat(formatEulumdat(eulumdatFromProfile(p)));
    const IesProfile back = parseIes(formatIes(eulumdatProfile(ldt)));
    const auto [worst, flux] = difference(p, back);
    EXPECT_LT(worst, 1e-3) << i << ".ies";
    EXPECT_LT(flux, 5e-3) << i << ".ies";
    // The light output ratio written is the data's: zonal flux over the lamps' flux.
    if (p.lumensPerLamp > 0) {
      EXPECT_NEAR(ldt.lightOutputRatio, 100 * p.totalFlux() / (p.lamps * p.lumensPerLamp), 1e-3);
    }
  }
}

// The symmetry written is the one the data has: a full circle of a rotationally symmetric far
// field is Isym 1, of one symmetric about C0-C180 only Isym 2, of none Isym 0; the downward flux
// fraction of a field that shines only downwards is 100 %.
TEST(Eulumdat, TheSymmetryWrittenIsTheDatas) {
  const auto profile = [](const std::function<double(double, double)>& cd) {
    IesProfile p;
    for (int g = 0; g <= 180; g += 10) p.vertical.push_back(g);
    for (int h = 0; h <= 360; h += 15) p.horizontal.push_back(h);
    for (double h : p.horizontal)
      for (double g : p.vertical) p.candela.push_back(cd(h, g));
    return p;
  };
  const double toRad = kPi / 180;
  const auto down = [&](double g) { return g <= 90 ? 100 * std::cos(g * toRad) + 1 : 0.0; };
  const EulumdatFile round =
      eulumdatFromProfile(profile([&](double, double g) { return down(g); }));
  EXPECT_EQ(round.symmetry, 1);
  EXPECT_NEAR(round.downwardFraction, 100, 1e-9);
  EXPECT_EQ(round.lamps.front().count, -1);  // absolute photometry: no lamps stated
  EXPECT_NEAR(round.lightOutputRatio, 100, 1e-9);
  const auto bilateral = [&](double h, double g) { return down(g) * (2 + std::cos(h * toRad)); };
  EXPECT_EQ(eulumdatFromProfile(profile(bilateral)).symmetry, 2);
  const auto none = [&](double h, double g) {
    return down(g) * (2 + std::cos(h * toRad) + 0.5 * std::sin(h * toRad));
  };
  const EulumdatFile asym = eulumdatFromProfile(profile(none));
  EXPECT_EQ(asym.symmetry, 0);
  EXPECT_EQ(asym.planes, 24);
  EXPECT_DOUBLE_EQ(asym.planeStep, 15);
  // Type B is refused.
  IesProfile b = profile(none);
  b.photometricType = 2;
  EXPECT_THROW(eulumdatFromProfile(b), Error);
}

}  // namespace luxfield
