#include "luxfield/luminaire/groundtruth.h"

#include <cmath>
#include <mutex>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {
namespace {

constexpr int kReplicates = 8;

}  // namespace

constexpr EnumNames<GroundTruthMethod, 2> kGroundTruthNames{
    "ground truth",
    {{{GroundTruthMethod::Forward, "forward"}, {GroundTruthMethod::Backward, "backward"}}}};
std::string toString(GroundTruthMethod m) { return kGroundTruthNames.name(m); }
GroundTruthMethod parseGroundTruthMethod(const std::string& s) {
  return kGroundTruthNames.parse(s);
}

namespace {

void checkPlane(const ProjectionSpec& p) {
  if (!(p.distance > 0) || !std::isfinite(p.distance))
    failParameter("distance",
                  "the ground truth needs a plane in front of the luminaire (z > 0), got {} m",
                  p.distance);
  if (!(p.width > 0) || !(p.height > 0)) failParameter("size", "must be positive");
  if (p.resX < 1 || p.resY < 1 || p.resX > kMaxImageSide || p.resY > kMaxImageSide)
    failParameter("plane resolution", "must be between 1x1 and {}x{}", kMaxImageSide,
                  kMaxImageSide);
}

// Mean and standard error per pixel from K replicate images; relative RMSE of the mean.
GroundTruthResult combine(const std::vector<Image>& reps, int64_t samples) {
  GroundTruthResult r;
  const Image& first = reps.front();
  r.irradiance = Image(first.width(), first.height(), 3);
  r.standardError = Image(first.width(), first.height(), 3);
  const double K = static_cast<double>(reps.size());
  double sumVar = 0, sumSq = 0;
  for (size_t i = 0; i < first.data().size(); ++i) {
    double m = 0, m2 = 0;
    for (const Image& im : reps) {
      m += im.data()[i];
      m2 += static_cast<double>(im.data()[i]) * im.data()[i];
    }
    m /= K;
    const double var = std::max(0.0, m2 / K - m * m) / (K - 1);
    r.irradiance.data()[i] = static_cast<float>(m);
    r.standardError.data()[i] = static_cast<float>(std::sqrt(var));
    sumVar += var;
    sumSq += m * m;
  }
  r.relativeRmse = sumSq > 0 ? std::sqrt(sumVar / sumSq) : 0;
  r.samples = samples;
  return r;
}

GroundTruthResult projectForward(const Luminaire& lum, const GroundTruthSpec& spec) {
  const ProjectionSpec& p = spec.plane;
  if (spec.minPhotons < kReplicates || spec.maxPhotons < spec.minPhotons)
    fail("ground truth: photon counts invalid");
  std::vector<Image> reps(kReplicates, Image(p.resX, p.resY, 3));
  int64_t perRep = spec.minPhotons / kReplicates, done = 0;
  GroundTruthResult result;
  Progress progress("ground truth (forward)", 1);
  for (int round = 0;; ++round) {
    for (int k = 0; k < kReplicates; ++k) {
      // A fresh seed per round and replicate; the accumulated image is the photon-weighted mean.
      const Image add = splatLuminaire(
          lum, p, perRep,
          mixBits(spec.seed ^ mixBits(static_cast<uint64_t>(round * kReplicates + k))));
      const double wOld = static_cast<double>(done) / static_cast<double>(done + perRep);
      for (size_t i = 0; i < add.data().size(); ++i)
        reps[static_cast<size_t>(k)].data()[i] = static_cast<float>(
            wOld * reps[static_cast<size_t>(k)].data()[i] + (1 - wOld) * add.data()[i]);
    }
    done += perRep;
    result = combine(reps, done * kReplicates);
    if (result.relativeRmse <= spec.targetRelativeRmse || 2 * done * kReplicates > spec.maxPhotons)
      break;
    perRep = done;
  }
  progress.done();
  return result;
}

}  // namespace

// The replicate images of the sums so far (each over `done` samples a pixel).
std::vector<Image> replicateImages(const std::vector<double>& sum, const ProjectionSpec& p,
                                   int done) {
  const size_t pixels = static_cast<size_t>(p.resX) * static_cast<size_t>(p.resY);
  std::vector<Image> reps(kReplicates, Image(p.resX, p.resY, 3));
  for (size_t pix = 0; pix < pixels; ++pix)
    for (int rep = 0; rep < kReplicates; ++rep)
      for (int c = 0; c < 3; ++c)
        reps[static_cast<size_t>(rep)].data()[pix * 3 + static_cast<size_t>(c)] =
            static_cast<float>(
                sum[(pix * kReplicates + static_cast<size_t>(rep)) * 3 + static_cast<size_t>(c)] /
                done);
  return reps;
}

GroundTruthResult projectLuminaire(const Luminaire& lum, const GroundTruthSpec& spec) {
  checkPlane(spec.plane);
  // 0, a negative or NaN target would run to the photon budget before stopping.
  if (!(spec.targetRelativeRmse > 0 && spec.targetRelativeRmse <= 1))
    failParameter("accuracy", "must be a relative RMSE in (0, 1], got {}", spec.targetRelativeRmse);
  if (spec.method == GroundTruthMethod::Forward) return projectForward(lum, spec);
  const ProjectionSpec& p = spec.plane;
  if (spec.minSamplesPerPixel < kReplicates || spec.maxSamplesPerPixel < spec.minSamplesPerPixel)
    fail("ground truth: samples per pixel must be >= {} and max >= min", kReplicates);
  const ExitRegion ex = lum.exitRegion();
  const double exitArea = (ex.xMax - ex.xMin) * (ex.yMax - ex.yMin);
  const double px = p.width / p.resX, py = p.height / p.resY;
  const double x0 = p.centre.x - 0.5 * p.width, y0 = p.centre.y - 0.5 * p.height, z = p.distance;
  const size_t pixels = static_cast<size_t>(p.resX) * static_cast<size_t>(p.resY);

  // Per pixel and replicate: running sums of the estimator (3 channels).
  std::vector<double> sum(pixels * kReplicates * 3, 0.0);
  int done = 0;  // samples per replicate so far
  int perReplicate = spec.minSamplesPerPixel / kReplicates;
  GroundTruthResult result;
  Progress progress("ground truth", 1);
  for (;;) {
    const int from = done, to = done + perReplicate;
    parallelFor(0, p.resY, [&](int64_t Y) {
      for (int X = 0; X < p.resX; ++X) {
        const size_t pix =
            static_cast<size_t>(Y) * static_cast<size_t>(p.resX) + static_cast<size_t>(X);
        for (int rep = 0; rep < kReplicates; ++rep) {
          const R4Sequence seq(
              mixBits(spec.seed ^ mixBits(pix * kReplicates + static_cast<uint64_t>(rep))));
          double acc[3] = {0, 0, 0};
          for (int i = from; i < to; ++i) {
            const double u0 = seq(i, 0), u1 = seq(i, 1), u2 = seq(i, 2), u3 = seq(i, 3);
            // x in the pixel (image row 0 is the top: +y), q in the exit region.
            const Vec3 x(x0 + (X + u0) * px, y0 + p.height - (static_cast<double>(Y) + u1) * py, z);
            const Vec3 q(ex.xMin + u2 * (ex.xMax - ex.xMin), ex.yMin + u3 * (ex.yMax - ex.yMin), 0);
            const Vec3 d = x - q;
            const double R2 = dot(d, d);
            const Color L = lum.radiance(q, d / std::sqrt(R2));
            if (L[0] == 0 && L[1] == 0 && L[2] == 0) continue;
            const double geo = z * z / (R2 * R2) * exitArea;  // cos^2 / R^2 over the uniform pdf
            for (int c = 0; c < 3; ++c) acc[c] += L[static_cast<size_t>(c)] * geo;
          }
          double* s = &sum[(pix * kReplicates + static_cast<size_t>(rep)) * 3];
          for (int c = 0; c < 3; ++c) s[c] += acc[c];
        }
      }
    });
    done = to;
    // The replicate images so far, and their combined estimate.
    const std::vector<Image> reps = replicateImages(sum, p, done);
    result = combine(reps, static_cast<int64_t>(done) * kReplicates);
    if (result.relativeRmse <= spec.targetRelativeRmse ||
        2 * result.samples > spec.maxSamplesPerPixel)
      break;
    perReplicate = done;  // double
  }
  progress.done();
  return result;
}

Image splatLuminaire(const Luminaire& lum, const ProjectionSpec& p, int64_t photons,
                     uint64_t seed) {
  if (!(p.distance > 0)) fail("splat: plane must be at z > 0");
  constexpr int64_t kChunk = 1 << 16;
  const int64_t chunks = (photons + kChunk - 1) / kChunk;
  const double px = p.width / p.resX, py = p.height / p.resY;
  const double x0 = p.centre.x - 0.5 * p.width, yTop = p.centre.y + 0.5 * p.height;
  std::vector<double> acc(static_cast<size_t>(p.resX) * static_cast<size_t>(p.resY) * 3, 0.0);
  std::mutex mutex;
  parallelFor(0, chunks, [&](int64_t chunk) {
    Rng rng(seed, static_cast<uint64_t>(chunk));
    std::vector<double> local(acc.size(), 0.0);
    const int64_t n = std::min(kChunk, photons - chunk * kChunk);
    for (int64_t i = 0; i < n; ++i) {
      const auto ray = lum.sample(rng);
      if (!ray) continue;
      const double t = p.distance / ray->direction.z;
      const double x = ray->origin.x + ray->direction.x * t,
                   y = ray->origin.y + ray->direction.y * t;
      const int X = static_cast<int>(std::floor((x - x0) / px)),
                Y = static_cast<int>(std::floor((yTop - y) / py));
      if (X < 0 || X >= p.resX || Y < 0 || Y >= p.resY) continue;
      double* a =
          &local[(static_cast<size_t>(Y) * static_cast<size_t>(p.resX) + static_cast<size_t>(X)) *
                 3];
      for (int c = 0; c < 3; ++c) a[c] += ray->power[static_cast<size_t>(c)];
    }
    std::lock_guard lock(mutex);
    for (size_t i = 0; i < acc.size(); ++i) acc[i] += local[i];
  });
  Image img(p.resX, p.resY, 3);
  const double norm = 1.0 / (static_cast<double>(photons) * px * py);
  for (size_t i = 0; i < acc.size(); ++i) img.data()[i] = static_cast<float>(acc[i] * norm);
  return img;
}

}  // namespace luxfield
