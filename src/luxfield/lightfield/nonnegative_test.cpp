// The non-negative light field (nonnegative.h): no negative coefficient, the flux kept exactly,
// negative light moved only to its nearest light, and the truth restored where a measurement's
// ringing is a dipole along the stencil.
#include "luxfield/lightfield/nonnegative.h"

#include <gtest/gtest.h>

#include <fstream>

#include <unistd.h>
#include <algorithm>
#include <filesystem>

#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

LightFieldGeometry geometry() {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = 0.03;
  g.Nu = 6;
  g.Nv = 5;
  g.du = g.dv = 2e-3;
  g.W = 14;
  g.H = 12;
  g.ds = g.dt = 1e-3;
  g.sw = g.sh = 2;
  return g;
}

LightFieldInfo info() {
  LightFieldInfo i;
  i.basis = "bellq";
  i.dualSpec = makeBasis("bellq").defaultDualSpec();
  return i;
}

// Coloured, about a quarter of the coefficients negative.
std::vector<float> noisyViews(const LightFieldGeometry& g, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(g.viewCount() * g.pixelsPerView() * 3);
  for (size_t i = 0; i < v.size(); i += 3) {
    const double base = 0.05 + rng.uniform(), sign = rng.uniform() < 0.25 ? -0.5 : 1.0;
    for (size_t c = 0; c < 3; ++c)
      v[i + c] = static_cast<float>(sign * base * (0.6 + 0.4 * rng.uniform()));
  }
  return v;
}

TEST(NonNegative, KeepsEveryChannelsFluxAndLeavesNoNegativeCoefficient) {
  const LightFieldGeometry g = geometry();
  for (StorageKind storage : {StorageKind::Float32, StorageKind::Half}) {
    const LightField measured(g, info(), noisyViews(g, 3), storage);
    NonNegativeStats stats;
    const LightField nn = makeNonNegative(measured, &stats);
    EXPECT_EQ(nn.info().coefficients, Coefficients::NonNegative);
    EXPECT_EQ(nn.storageKind(), storage);
    EXPECT_GT(stats.negativeCoefficients, stats.coefficients / 6);
    EXPECT_LT(stats.mostNegative, -0.3);
    for (size_t i = 0; i < g.viewCount() * g.pixelsPerView(); ++i)
      for (size_t c = 0; c < 3; ++c) ASSERT_GE(nn.coefficient(i)[c], 0.0) << i;
    const Color a = measured.totalFlux(), b = nn.totalFlux();
    const double tol = storage == StorageKind::Half ? 1e-3 : 1e-6;
    for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(b[c], a[c], tol * a[c]) << c;
    // Reproducible, and a non-negative field is its own non-negative field.
    EXPECT_EQ(makeNonNegative(measured).viewData(), nn.viewData());
    EXPECT_EQ(makeNonNegative(nn).viewData(), nn.viewData());
    EXPECT_EQ(fieldFor(measured, FieldReconstruction::Clamped).viewData(), measured.viewData());
    EXPECT_EQ(fieldFor(measured, FieldReconstruction::NonNegative).viewData(), nn.viewData());
  }
}

TEST(NonNegative, LeavesAFieldWithoutNegativeCoefficientsAsItIs) {
  LightFieldGeometry g = geometry();
  const LightField beam = makeSpanLightField(g, info(), beamCoefficients(4e-3, 0.25, g.d, 0.05, 0));
  NonNegativeStats stats;
  const LightField nn = makeNonNegative(beam, &stats);
  EXPECT_EQ(stats.negativeCoefficients, 0u);
  EXPECT_EQ(nn.viewData(), beam.viewData());
}

// One negative coefficient in a uniform field: its light comes from its eight stencil neighbours
// alike (the same window pixel of the four neighbouring views, and those views one pixel back
// towards the same absolute pixel), nothing else changes.
TEST(NonNegative, MovesANegativeCoefficientOnlyToItsNearestLight) {
  const LightFieldGeometry g = geometry();
  std::vector<float> v(g.viewCount() * g.pixelsPerView() * 3, 1.0f);
  LightField probe(g, info(), v);
  const int m = 2, n = 2, k = 6, j = 5;
  for (size_t c = 0; c < 3; ++c) v[3 * probe.index(m, n, k, j) + c] = -0.4f;
  const LightField measured(g, info(), v);
  const LightField nn = makeNonNegative(measured);
  std::vector<size_t> near = {probe.index(m - 1, n, k, j),     probe.index(m + 1, n, k, j),
                              probe.index(m, n - 1, k, j),     probe.index(m, n + 1, k, j),
                              probe.index(m - 1, n, k + 1, j), probe.index(m + 1, n, k - 1, j),
                              probe.index(m, n - 1, k, j + 1), probe.index(m, n + 1, k, j - 1)};
  // The 0.4 is taken from the eight alike: the channel's sum is unchanged.
  for (size_t i = 0; i < g.viewCount() * g.pixelsPerView(); ++i) {
    const double expected = i == probe.index(m, n, k, j)                           ? 0.0
                            : std::find(near.begin(), near.end(), i) != near.end() ? 1.0 - 0.4 / 8
                                                                                   : 1.0;
    ASSERT_NEAR(nn.coefficient(i)[1], expected, 1e-6) << i;
  }
}

// Known truth: isolated lit coefficients, measured with ringing (each one overshoots by a and its
// stencil neighbour, dark in the truth, undershoots by -a: the flux is the truth's). The
// non-negative field is the truth again, and so are its projections, where the signed field's
// are not.
TEST(NonNegative, ReturnsTheTruthWhereRingingIsADipoleOnTheStencil) {
  const LightFieldGeometry g = geometry();
  std::vector<float> truth(g.viewCount() * g.pixelsPerView() * 3, 0.0f);
  const LightField probe(g, info(), truth);
  std::vector<float> measured = truth;
  struct Lit {
    int m, n, k, j, dm, dn;
  };
  for (const Lit& l : {Lit{1, 1, 3, 3, 1, 0}, Lit{4, 1, 10, 4, 0, 1}, Lit{2, 3, 6, 9, -1, 0},
                       Lit{4, 3, 11, 8, 0, -1}}) {
    const size_t i = probe.index(l.m, l.n, l.k, l.j),
                 q = probe.index(l.m + l.dm, l.n + l.dn, l.k, l.j);
    for (size_t c = 0; c < 3; ++c) {
      truth[3 * i + c] = 1.0f + 0.5f * static_cast<float>(c);
      measured[3 * i + c] = truth[3 * i + c] + 0.35f;
      measured[3 * q + c] = -0.35f;
    }
  }
  const LightField t(g, info(), truth), signedField(g, info(), measured);
  const LightField nn = makeNonNegative(signedField);
  for (size_t i = 0; i < truth.size() / 3; ++i)
    for (size_t c = 0; c < 3; ++c)
      ASSERT_NEAR(nn.coefficient(i)[c], t.coefficient(i)[c], 1e-6) << i;
  ProjectionSpec p;
  p.distance = 0.1;
  p.width = p.height = 0.06;
  p.resX = p.resY = 24;
  p.clamp = false;
  const Image a = project(t, p), b = project(nn, p), c = project(signedField, p);
  double errNn = 0, errSigned = 0;
  for (size_t i = 0; i < a.data().size(); ++i) {
    errNn = std::max(errNn, static_cast<double>(std::abs(b.data()[i] - a.data()[i])));
    errSigned = std::max(errSigned, static_cast<double>(std::abs(c.data()[i] - a.data()[i])));
  }
  EXPECT_LT(errNn, 1e-6 * (1 + errSigned));
  EXPECT_GT(errSigned, 1e-3);
}

TEST(NonNegative, TheFileRecordsWhatItHoldsAndANegativeNonNegativeFileIsRefused) {
  const LightFieldGeometry g = geometry();
  const auto dir =
      std::filesystem::temp_directory_path() / ("luxfield_nn_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const LightField measured(g, info(), noisyViews(g, 5));
  writeLightField(dir / "m.lf.exr", measured);
  writeLightField(dir / "nn.lf.exr", makeNonNegative(measured));
  EXPECT_EQ(lightFieldHeader(measured)["coefficients"], "measured");
  const LightField back = readLightField(dir / "nn.lf.exr");
  EXPECT_EQ(back.info().coefficients, Coefficients::NonNegative);
  EXPECT_EQ(readLightField(dir / "m.lf.exr").info().coefficients, Coefficients::Measured);
  EXPECT_EQ(readLightField(dir / "m.lf.exr", StorageKind::Float32, FieldReconstruction::NonNegative)
                .viewData(),
            back.viewData());
  // A header that claims non-negative coefficients over negative ones.
  // luxfield does not write one (the writer refuses it): made by editing a measured file's header
  // in place, "measured" plus a 3-letter description into "nonnegative" and an empty one.
  LightFieldInfo lie = info();
  EXPECT_THROW(writeLightField(dir / "lie.lf.exr",
                               [&] {
                                 LightFieldInfo claim = lie;
                                 claim.coefficients = Coefficients::NonNegative;
                                 return LightField(g, claim, noisyViews(g, 5));
                               }()),
               Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "lie.lf.exr"));
  lie.description = "xxx";
  writeLightField(dir / "lie.lf.exr", LightField(g, lie, noisyViews(g, 5)));
  {
    std::string bytes;
    {
      std::ifstream in(dir / "lie.lf.exr", std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::string from = R"("coefficients":"measured","description":"xxx")",
                      to = R"("coefficients":"nonnegative","description":"")";
    const size_t at = bytes.find(from);
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, from.size(), to);
    std::ofstream(dir / "lie.lf.exr", std::ios::binary) << bytes;
  }
  try {
    (void)readLightField(dir / "lie.lf.exr");
    ADD_FAILURE() << "a negative coefficient in a non-negative file was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nonnegative"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parseFieldReconstruction("positive"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace luxfield
