// RNG, maths, quadrature, parallel loops, errors and progress.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <set>

#include "luxfield/util/error.h"
#include "luxfield/util/math.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/quadrature.h"
#include "luxfield/util/rng.h"

namespace luxfield {

TEST(Rng, SameSeedSameSequenceOtherSeedOther) {
  Rng a(42), b(42), c(43), d(42, 7);
  int same = 0, differC = 0, differD = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t x = a.nextU32();
    same += x == b.nextU32();
    differC += x != c.nextU32();
    differD += x != d.nextU32();
  }
  EXPECT_EQ(same, 1000);
  EXPECT_GT(differC, 990);
  EXPECT_GT(differD, 990);
}

TEST(Rng, AdvanceMatchesStepping) {
  Rng a(7), b(7);
  for (int i = 0; i < 12345; ++i) a.nextU32();
  b.advance(12345);
  EXPECT_EQ(a.nextU32(), b.nextU32());
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(1);
  double sum = 0, sumSq = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sumSq += u * u;
  }
  // Mean 1/2 and variance 1/12, each within ~6 standard errors.
  EXPECT_NEAR(sum / n, 0.5, 6 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sumSq / n - (sum / n) * (sum / n), 1.0 / 12, 3e-3);
  std::set<uint32_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t k = r.uniformInt(7);
    ASSERT_LT(k, 7u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(Math, TransformInverseAndComposition) {
  const Transform t = Transform::translate({1, 2, 3}) * Transform::rotate(0.7, {1, 1, 0}) *
                      Transform::scale({2, 3, 0.5});
  const Vec3 p(0.3, -1.2, 4.0);
  const Vec3 back = t.inverse().point(t.point(p));
  EXPECT_NEAR(length(back - p), 0, 1e-12);
  // Normals stay perpendicular to transformed tangents.
  const Vec3 n(0, 0, 1), tangent(1, 1, 0);
  EXPECT_NEAR(dot(t.normal(n), t.vector(tangent)), 0, 1e-12);
  EXPECT_THROW(Transform::scale({1, 0, 1}), Error);
}

TEST(Math, RotationAndLookAt) {
  const Vec3 r = Transform::rotate(kPi / 2, {0, 0, 1}).vector({1, 0, 0});
  EXPECT_NEAR(r.x, 0, 1e-15);
  EXPECT_NEAR(r.y, 1, 1e-15);
  const Transform cam = Transform::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  const Vec3 forward = cam.vector({0, 0, 1});
  EXPECT_NEAR(forward.z, -1, 1e-15);
  EXPECT_NEAR(length(cam.point({0, 0, 0}) - Vec3(0, 0, 5)), 0, 1e-15);
}

TEST(Math, FrameIsOrthonormal) {
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 n = normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    const Frame f = Frame::fromNormal(n);
    EXPECT_NEAR(dot(f.s, f.t), 0, 1e-12);
    EXPECT_NEAR(dot(f.s, f.n), 0, 1e-12);
    EXPECT_NEAR(length(f.s), 1, 1e-12);
    EXPECT_NEAR(length(f.t), 1, 1e-12);
    EXPECT_NEAR(length(cross(f.s, f.t) - f.n), 0, 1e-12);
  }
}

TEST(Quadrature, GaussLegendreIsExactToDegree2nMinus1) {
  for (int n = 1; n <= 12; ++n)
    for (int deg = 0; deg <= 2 * n - 1; ++deg) {
      const double exact = (std::pow(2.0, deg + 1) - std::pow(-1.0, deg + 1)) / (deg + 1);
      EXPECT_NEAR(integrateGauss([&](double x) { return std::pow(x, deg); }, -1, 2, n), exact,
                  1e-12 * std::max(1.0, std::abs(exact)))
          << "n=" << n << " degree=" << deg;
    }
  // A kink at 0.3 is integrated exactly when it is a breakpoint.
  EXPECT_NEAR(integratePiecewise([](double x) { return std::abs(x - 0.3); }, 0, 1, {0.3}, 2),
              0.5 * (0.09 + 0.49), 1e-15);
}

TEST(Parallel, CoversEveryIndexOnce) {
  std::vector<std::atomic<int>> hits(10007);
  parallelFor(0, 10007, [&](int64_t i) { hits[static_cast<size_t>(i)]++; });
  for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
  setThreadCount(1);
  EXPECT_EQ(threadCount(), 1);
  setThreadCount(0);
  EXPECT_THROW(setThreadCount(-1), Error);
}

TEST(Progress, SilentWhenQuietOrNotATerminal) {
  setQuiet(true);
  EXPECT_FALSE(progressEnabled());
  testing::internal::CaptureStderr();
  {
    Progress p("work", 10);
    for (int i = 0; i < 10; ++i) p.advance();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  setQuiet(false);
}

TEST(Error, CarriesContextAndChecksAreLogicErrors) {
  try {
    try {
      fail("bad value {}", 3);
    } catch (const Error& e) {
      throw e.in("scene.json: lights[2]");
    }
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "scene.json: lights[2]: bad value 3");
  }
  EXPECT_THROW(LUXFIELD_CHECK(1 + 1 == 3), std::logic_error);
}

}  // namespace luxfield
