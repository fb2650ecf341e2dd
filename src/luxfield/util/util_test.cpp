// RNG, maths, quadrature, parallel loops, errors and progress.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>
#include <vector>

#include "luxfield/util/error.h"
#include "luxfield/util/math.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"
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

// The unscrambled points are the published ones (Joe and Kuo's direction numbers, natural order).
TEST(SobolSequence, UnscrambledPointsAreSobols) {
  const std::array<std::array<double, 8>, 6> expected = {
      {{0, .5, .25, .75, .125, .625, .375, .875},
       {0, .5, .75, .25, .625, .125, .375, .875},
       {0, .5, .75, .25, .375, .875, .625, .125},
       {0, .5, .75, .25, .125, .625, .875, .375},
       {0, .5, .25, .75, .125, .625, .375, .875},
       {0, .5, .25, .75, .375, .875, .125, .625}}};
  for (int d = 0; d < 6; ++d)
    for (uint32_t i = 0; i < 8; ++i)
      EXPECT_EQ(SobolSequence::unscrambled(i, d) * 0x1.0p-32, expected[d][i]) << d << " " << i;
  // Beyond the initial direction numbers (the recurrence), as SciPy's scipy.stats.qmc.Sobol gives
  // them (its points in Gray-code order: index 16 is its point 31, index 1000 its point 688).
  const std::array<double, 6> at16 = {0.03125, 0.53125, 0.90625, 0.96875, 0.96875, 0.78125};
  const std::array<double, 6> at1000 = {95 / 1024.0,  165 / 1024.0,  461 / 1024.0,
                                        931 / 1024.0, 1017 / 1024.0, 167 / 1024.0};
  for (int d = 0; d < 6; ++d) {
    EXPECT_EQ(SobolSequence::unscrambled(16, d) * 0x1.0p-32, at16[d]) << d;
    EXPECT_EQ(SobolSequence::unscrambled(1000, d) * 0x1.0p-32, at1000[d]) << d;
  }
}

// Scrambled, every aligned block of 2^m indices is still a net: one point in each 2^-m interval
// of every dimension and in each elementary box of dimensions 0 and 1 (t = 0); other keys give
// other points.
TEST(SobolSequence, ScrambledBlocksAreNets) {
  constexpr int m = 10;
  constexpr uint32_t n = 1u << m;
  const SobolSequence q(12345), other(12346);
  for (uint32_t block : {0u, 3u, 1000u}) {
    const uint32_t first = block * n;
    for (int d = 0; d < 6; ++d) {
      std::vector<int> count(n, 0);
      for (uint32_t i = first; i < first + n; ++i) {
        const double x = q(i, d);
        ASSERT_GE(x, 0.0);
        ASSERT_LT(x, 1.0);
        ++count[static_cast<size_t>(x * n)];
      }
      EXPECT_EQ(*std::min_element(count.begin(), count.end()), 1)
          << "dimension " << d << ", block " << block;
    }
    for (int a = 0; a <= m; ++a) {
      std::vector<int> count(n, 0);
      for (uint32_t i = first; i < first + n; ++i)
        ++count[(static_cast<size_t>(q(i, 0) * (1 << a)) << (m - a)) |
                static_cast<size_t>(q(i, 1) * (1 << (m - a)))];
      EXPECT_EQ(*std::min_element(count.begin(), count.end()), 1)
          << "boxes 2^-" << a << " x 2^-" << m - a << ", block " << block;
    }
  }
  int differ = 0;
  for (uint32_t i = 0; i < 1000; ++i) differ += q(i, 2) != other(i, 2);
  EXPECT_GT(differ, 990);
  // A run in Gray-code order is the points i ^ (i >> 1), from any start.
  for (uint32_t first : {0u, 4096u, 12345u}) {
    std::vector<double> run(3000);
    for (int d = 0; d < 6; ++d) {
      q.grayCodeRun(first, d, run);
      for (uint32_t j = 0; j < run.size(); ++j) {
        const uint32_t i = first + j;
        ASSERT_EQ(run[j], q(i ^ (i >> 1), d)) << "dimension " << d << ", index " << i;
      }
    }
  }
}

// The scrambling makes each point uniform: one point's coordinate over many keys has the moments
// and the spread of a uniform variable (an unscrambled or merely shifted digit pattern would not).
TEST(SobolSequence, EachScrambledPointIsUniform) {
  constexpr int keys = 20000;
  for (int d : {0, 3, 5})
    for (uint32_t i : {0u, 5u, 777u}) {
      double sum = 0, sumSq = 0;
      std::vector<int> bins(16, 0);
      for (int k = 0; k < keys; ++k) {
        const double x = SobolSequence(static_cast<uint64_t>(k) * 7919 + 1)(i, d);
        sum += x;
        sumSq += x * x;
        ++bins[static_cast<size_t>(x * 16)];
      }
      EXPECT_NEAR(sum / keys, 0.5, 6 * std::sqrt(1.0 / 12 / keys)) << d << " " << i;
      EXPECT_NEAR(sumSq / keys - (sum / keys) * (sum / keys), 1.0 / 12, 4e-3) << d << " " << i;
      double chi2 = 0;
      for (int c : bins) chi2 += (c - keys / 16.0) * (c - keys / 16.0) / (keys / 16.0);
      EXPECT_LT(chi2, 45.0) << d << " " << i;  // 15 degrees of freedom: p ~ 1e-4
    }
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

// An index that throws stops the other threads at their next index (the loop then rethrows). oneTBB
// hands each thread runs of about 1/128 of the range; before, a thread finished its run after the
// throw: some thousands of the indices below (Ctrl-C in a long simulation waited for minutes).
// What is counted is the indices whose body ran while the loop was already cancelling: with the
// check at every index that is at most one per thread (the cancel landing between the check and
// the body), whatever the machine's load; a count of the indices after the throw (as this test
// once did) also counts the time the thrower takes to unwind, which a loaded machine stretches.
TEST(Parallel, AThrowStopsTheOtherThreadsAtTheirNextIndex) {
  if (threadCount() < 2) GTEST_SKIP() << "one thread";
  std::atomic<int64_t> whileCancelling{0};
  std::atomic<int64_t> ran{0};
  EXPECT_THROW(parallelFor(0, 12800000,
                           [&](int64_t i) {
                             if (i == 0) {
                               std::this_thread::sleep_for(
                                   std::chrono::milliseconds(20));  // the others are running
                               throw Error("stop");
                             }
                             if (parallelCancelled()) ++whileCancelling;
                             ++ran;
                             volatile double x = 0;  // about two microseconds of work
                             for (int k = 0; k < 600; ++k) x = x + k;
                           }),
               Error);
  EXPECT_LE(whileCancelling.load(), threadCount());  // before, the rest of a run of 100,000
  EXPECT_LT(ran.load(), 12800000 - 1);               // the loop did stop early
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
