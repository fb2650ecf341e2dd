#include "luxfield/process/hdr.h"

#include <Eigen/Dense>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

constexpr int kLevels = 256;
constexpr int kMid = 128;

void checkShots(const std::vector<Shot>& shots, const char* who) {
  if (shots.size() < 2) fail("{}: needs at least 2 exposures, got {}", who, shots.size());
  for (const Shot& s : shots) {
    if (s.codes.width() != shots[0].codes.width() || s.codes.height() != shots[0].codes.height())
      fail("{}: the exposures differ in size", who);
    if (!(s.exposure > 0)) fail("{}: exposure {} is not positive", who, s.exposure);
    for (float z : s.codes.data())
      if (!(z >= 0 && z <= kLevels - 1 + 1e-3))
        fail("{}: code {} is not 8-bit (the response is recovered from 8-bit images)", who, z);
  }
}

int codeAt(const Shot& s, size_t pixel, int c) {
  const int nc = s.codes.channels();
  return static_cast<int>(
      s.codes.data()[pixel * static_cast<size_t>(nc) + static_cast<size_t>(nc == 1 ? 0 : c)] +
      0.5f);
}

double hat(int z) { return std::min(z, kLevels - 1 - z) + 1.0; }

// Monotone and positive: a response is increasing; noise in rarely seen codes must not fold it.
void makeMonotone(std::vector<std::array<double, 3>>& lin) {
  for (int c = 0; c < 3; ++c) {
    auto at = [&](int z) -> double& { return lin[static_cast<size_t>(z)][static_cast<size_t>(c)]; };
    for (int z = kMid + 1; z < kLevels; ++z) at(z) = std::max(at(z), at(z - 1) * (1 + 1e-9));
    for (int z = kMid - 1; z >= 0; --z)
      at(z) = std::max(1e-12, std::min(at(z), at(z + 1) * (1 - 1e-9)));
  }
}

}  // namespace

void ResponseSamples::add(const std::vector<Shot>& shots, int count, bool spreadCodes,
                          uint64_t seed) {
  checkShots(shots, "response recovery");
  const size_t n = shots[0].codes.pixelCount();
  std::vector<double> X;
  for (const Shot& s : shots) X.push_back(s.exposure);
  Rng rng(seed, 0x5a3 + brackets);
  ++brackets;
  for (int c = 0; c < 3; ++c) {
    std::vector<size_t> chosen;
    if (!spreadCodes) {
      for (int i = 0; i < count; ++i)
        chosen.push_back(count >= static_cast<int>(n) ? static_cast<size_t>(i) % n
                                                      : rng.uniformInt(static_cast<uint32_t>(n)));
    } else {
      // Debevec & Malik's advice: pixels whose codes cover the whole range. For each shot in
      // turn, one random pixel per code bin, from random candidates.
      const int bins = std::max(4, count / static_cast<int>(shots.size()));
      std::vector<std::vector<std::vector<size_t>>> candidates(
          shots.size(), std::vector<std::vector<size_t>>(static_cast<size_t>(bins)));
      const size_t probes = std::min<size_t>(n, static_cast<size_t>(count) * 400);
      for (size_t p = 0; p < probes; ++p) {
        const size_t i = probes == n ? p : rng.uniformInt(static_cast<uint32_t>(n));
        for (size_t j = 0; j < shots.size(); ++j) {
          const int z = codeAt(shots[j], i, c);
          if (z <= 2 || z >= kLevels - 3) continue;
          auto& list = candidates[j][static_cast<size_t>(std::min(bins - 1, z * bins / kLevels))];
          if (list.size() < 8) list.push_back(i);
        }
      }
      std::vector<char> taken(n, 0);
      for (size_t round = 0; round < 8 && static_cast<int>(chosen.size()) < count; ++round)
        for (int b = 0; b < bins && static_cast<int>(chosen.size()) < count; ++b)
          for (size_t j = 0; j < shots.size() && static_cast<int>(chosen.size()) < count; ++j) {
            const auto& list = candidates[j][static_cast<size_t>(b)];
            if (round < list.size() && !taken[list[round]]) {
              taken[list[round]] = 1;
              chosen.push_back(list[round]);
            }
          }
    }
    for (size_t i : chosen) {
      Series s{X, {}};
      for (const Shot& shot : shots) s.z.push_back(codeAt(shot, i, c));
      series[static_cast<size_t>(c)].push_back(std::move(s));
    }
  }
}

ResponseCurve recoverResponseDebevec(const ResponseSamples& data, const ResponseOptions& opt) {
  if (!(opt.smoothness >= 0)) fail("Debevec-Malik: the smoothness must be >= 0");
  ResponseCurve curve;
  curve.method = "debevec";
  curve.levels = kLevels;
  curve.linear.assign(kLevels, {0, 0, 0});
  for (int c = 0; c < 3; ++c) {
    const auto& S = data.series[static_cast<size_t>(c)];
    if (S.size() < 16)
      fail("Debevec-Malik: only {} usable pixels (the exposures are all saturated or black)",
           S.size());
    const auto N = static_cast<Eigen::Index>(S.size());
    Eigen::Index obs = 0;
    for (const auto& s : S) obs += static_cast<Eigen::Index>(s.z.size());
    const Eigen::Index rows = obs + 1 + (kLevels - 2), cols = kLevels + N;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < N; ++i) {
      const auto& s = S[static_cast<size_t>(i)];
      for (size_t j = 0; j < s.z.size(); ++j) {
        const int z = s.z[j];
        const double w = hat(z);
        A(k, z) = w;
        A(k, kLevels + i) = -w;
        b(k) = w * std::log(s.X[j]);
        ++k;
      }
    }
    A(k, kMid) = 1;  // g(mid) = 0
    ++k;
    // The smoothness weight scales with the data term's size so that lambda means the same for
    // any sample count.
    const double lambda = opt.smoothness * std::sqrt(static_cast<double>(obs) / 256.0);
    for (int z = 1; z < kLevels - 1; ++z) {
      const double w = lambda * hat(z);
      A(k, z - 1) = w;
      A(k, z) = -2 * w;
      A(k, z + 1) = w;
      ++k;
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    for (int z = 0; z < kLevels; ++z)
      curve.linear[static_cast<size_t>(z)][static_cast<size_t>(c)] = std::exp(x(z));
  }
  makeMonotone(curve.linear);
  return curve;
}

ResponseCurve recoverResponseRobertson(const ResponseSamples& data, const ResponseOptions& opt) {
  if (opt.iterations < 1) fail("Robertson: at least one iteration");
  // Robertson's weight: a Gaussian centred on the middle code, zero at the extremes.
  std::array<double, kLevels> w{};
  for (int z = 0; z < kLevels; ++z) {
    const double t = (z - 127.5) / 127.5;
    w[static_cast<size_t>(z)] = (z <= 1 || z >= kLevels - 2) ? 0 : std::exp(-4 * t * t);
  }
  ResponseCurve curve;
  curve.method = "robertson";
  curve.levels = kLevels;
  curve.linear.assign(kLevels, {0, 0, 0});
  for (int c = 0; c < 3; ++c) {
    const auto& S = data.series[static_cast<size_t>(c)];
    if (S.size() < 16) fail("Robertson: only {} usable pixels", S.size());
    std::array<double, kLevels> I{};
    for (int z = 0; z < kLevels; ++z) I[static_cast<size_t>(z)] = (z + 0.5) / kMid;  // linear start
    std::vector<double> E(S.size());
    for (int it = 0; it < opt.iterations; ++it) {
      for (size_t i = 0; i < S.size(); ++i) {
        double num = 0, den = 0;
        for (size_t j = 0; j < S[i].z.size(); ++j) {
          const auto z = static_cast<size_t>(S[i].z[j]);
          num += w[z] * S[i].X[j] * I[z];
          den += w[z] * S[i].X[j] * S[i].X[j];
        }
        E[i] = den > 0 ? num / den : -1;
      }
      std::array<double, kLevels> sum{};
      std::array<size_t, kLevels> cnt{};
      for (size_t i = 0; i < S.size(); ++i) {
        if (E[i] < 0) continue;
        for (size_t j = 0; j < S[i].z.size(); ++j) {
          const auto z = static_cast<size_t>(S[i].z[j]);
          sum[z] += E[i] * S[i].X[j];
          ++cnt[z];
        }
      }
      for (size_t z = 0; z < kLevels; ++z)
        if (cnt[z] > 0) I[z] = sum[z] / static_cast<double>(cnt[z]);
      // Codes never observed: linear interpolation between observed neighbours.
      int last = -1;
      for (int z = 0; z < kLevels; ++z) {
        if (cnt[static_cast<size_t>(z)] == 0) continue;
        if (last >= 0 && z - last > 1)
          for (int q = last + 1; q < z; ++q)
            I[static_cast<size_t>(q)] = I[static_cast<size_t>(last)] +
                                        (I[static_cast<size_t>(z)] - I[static_cast<size_t>(last)]) *
                                            (q - last) / (z - last);
        last = z;
      }
      // A light smoothing of ln I (a 5-tap binomial over codes): the fixed point is not unique
      // along slowly varying distortions of the curve (exactly so for constant exposure ratios,
      // Grossberg & Nayar's ambiguity), along which the plain iteration barely moves.
      for (int pass = 0; pass < 2 && opt.smoothness > 0; ++pass) {
        std::array<double, kLevels> lnI{};
        for (size_t z = 0; z < kLevels; ++z) lnI[z] = std::log(std::max(I[z], 1e-12));
        for (int z = 2; z < kLevels - 2; ++z) {
          const auto at = [&](int q) { return lnI[static_cast<size_t>(q)]; };
          I[static_cast<size_t>(z)] =
              std::exp((at(z - 2) + 4 * at(z - 1) + 6 * at(z) + 4 * at(z + 1) + at(z + 2)) / 16);
        }
      }
      const double mid = I[kMid];
      if (!(mid > 0)) fail("Robertson: the middle code is never observed");
      for (double& v : I) v /= mid;
    }
    for (int z = 0; z < kLevels; ++z)
      curve.linear[static_cast<size_t>(z)][static_cast<size_t>(c)] = I[static_cast<size_t>(z)];
  }
  makeMonotone(curve.linear);
  return curve;
}

ResponseCurve recoverResponseDebevec(const std::vector<Shot>& shots, const ResponseOptions& opt) {
  if (opt.samples < 16) fail("Debevec-Malik: at least 16 samples");
  ResponseSamples data;
  data.add(shots, opt.samples, true, opt.seed);
  return recoverResponseDebevec(data, opt);
}

ResponseCurve recoverResponseRobertson(const std::vector<Shot>& shots, const ResponseOptions& opt) {
  ResponseSamples data;
  data.add(shots, std::max(opt.samples, 16) * 100, false, opt.seed);
  return recoverResponseRobertson(data, opt);
}

void anchorAtBlack(ResponseCurve& curve, double black) {
  if (!(black >= 0)) fail("response: the black level {} is negative", black);
  if (curve.linear.empty()) {
    curve.black = black;
    return;
  }
  const int levels = static_cast<int>(curve.linear.size());
  if (!(black < kMid))
    fail("response: the black level {} is not below the middle code {}", black, kMid);
  const int z0 = static_cast<int>(std::floor(black));
  const double f = black - z0;
  for (size_t c = 0; c < 3; ++c) {
    const double rb =
        curve.linear[static_cast<size_t>(z0)][c] * (1 - f) +
        (f > 0 && z0 + 1 < levels ? curve.linear[static_cast<size_t>(z0 + 1)][c] * f : 0.0);
    const double scale = curve.linear[kMid][c] - rb;
    if (!(scale > 0))
      fail("response: the curve does not rise from the black level {} to the middle code", black);
    for (auto& v : curve.linear) v[c] = (v[c] - rb) / scale;
  }
}

nlohmann::json responseToJson(const ResponseCurve& curve) {
  nlohmann::json j = {{"format", "luxfield-response"},
                      {"version", 1},
                      {"method", curve.method},
                      {"levels", curve.levels}};
  nlohmann::json table = nlohmann::json::array();
  for (const auto& v : curve.linear) table.push_back({v[0], v[1], v[2]});
  j["linear"] = table;
  return j;
}

ResponseCurve readResponseFile(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (!std::filesystem::is_regular_file(file)) fail("{}: no such response file", name);
  const nlohmann::json j = parseJsonText(readTextFile(file), name);
  const JsonNode root(j, name);
  root.onlyKeys({"format", "version", "method", "levels", "linear", "note"});
  if (root.at("format").string() != "luxfield-response")
    root.at("format").error("must be \"luxfield-response\"");
  if (root.at("version").integer(1, 1000) != 1) root.at("version").error("only version 1 is known");
  ResponseCurve curve;
  curve.method = root.at("method").string();
  curve.levels = root.at("levels").integer(kLevels, kLevels);
  const JsonNode table = root.at("linear");
  if (table.size() != static_cast<size_t>(kLevels))
    table.error(fmt::format("must hold {} entries, one per code", kLevels));
  for (size_t z = 0; z < table.size(); ++z) {
    const JsonNode e = table.item(z);
    if (e.size() != 3) e.error("must be [r, g, b]");
    curve.linear.push_back({e.item(0).number(), e.item(1).number(), e.item(2).number()});
  }
  for (size_t z = 1; z < curve.linear.size(); ++z)
    for (size_t c = 0; c < 3; ++c)
      if (!(curve.linear[z][c] > curve.linear[z - 1][c]))
        table.item(z).error(
            fmt::format("channel {} does not increase from code {} to {}", c, z - 1, z));
  return curve;
}

constexpr EnumNames<MergeWeighting, 3> kMergeWeightingNames{
    "weighting",
    {{{MergeWeighting::Hat, "hat"},
      {MergeWeighting::HatExposure, "exposure"},
      {MergeWeighting::Robertson, "robertson"}}}};
MergeWeighting parseMergeWeighting(const std::string& s) { return kMergeWeightingNames.parse(s); }
std::string toString(MergeWeighting w) { return kMergeWeightingNames.name(w); }

Image mergeHdr(const std::vector<Shot>& shots, const ResponseCurve& response,
               const std::vector<const Image*>& darks, const MergeOptions& opt, MergeStats* stats) {
  if (shots.empty()) fail("HDR merge: no exposures");
  if (!darks.empty() && darks.size() != shots.size())
    fail("HDR merge: {} dark frames for {} exposures", darks.size(), shots.size());
  const int W = shots[0].codes.width(), H = shots[0].codes.height();
  for (size_t j = 0; j < shots.size(); ++j) {
    if (shots[j].codes.width() != W || shots[j].codes.height() != H)
      fail("HDR merge: the exposures differ in size");
    if (!darks.empty() && darks[j] && (darks[j]->width() != W || darks[j]->height() != H))
      fail("HDR merge: a dark frame is {}x{}, the images {}x{}", darks[j]->width(),
           darks[j]->height(), W, H);
  }
  size_t shortest = 0, longest = 0;
  for (size_t j = 0; j < shots.size(); ++j) {
    if (shots[j].exposure < shots[shortest].exposure) shortest = j;
    if (shots[j].exposure > shots[longest].exposure) longest = j;
  }
  const bool hatWeights = !opt.linearInputs;
  Image out(W, H, 3);
  std::atomic<size_t> sat{0}, under{0};
  parallelFor(0, H, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    size_t s = 0, u = 0;
    for (int x = 0; x < W; ++x) {
      bool saturatedChannel = false, darkChannel = false;
      double num[3] = {0, 0, 0}, den[3] = {0, 0, 0};
      for (size_t j = 0; j < shots.size(); ++j) {
        const Image& img = shots[j].codes;
        const double X = shots[j].exposure;
        for (int c = 0; c < 3; ++c) {
          const double z = img.at(x, y, img.channels() == 1 ? 0 : c);
          const bool valid = z > opt.underexposed && z < opt.saturated;
          if (!valid) continue;
          double v = response.value(z, c);
          if (!darks.empty() && darks[j]) {
            const Image& d = *darks[j];
            v -= response.value(d.at(x, y, d.channels() == 1 ? 0 : c), c);
          }
          // Hat weights (Debevec): each valid estimate v / X weighed by the code's distance
          // from the ends. Linear inputs: w = X, i.e. sum v / sum X (Poisson maximum likelihood).
          if (hatWeights) {
            double w =
                response.linear.empty() ? 1.0 : std::min(z - opt.underexposed, opt.saturated - z);
            if (opt.weighting == MergeWeighting::HatExposure)
              w *= X;
            else if (opt.weighting == MergeWeighting::Robertson)
              w *= X * X;
            num[c] += w * v / X;
            den[c] += w;
          } else {
            num[c] += v;
            den[c] += X;
          }
        }
      }
      float* o = out.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        if (den[c] > 0) {
          o[c] = static_cast<float>(num[c] / den[c]);
          continue;
        }
        // No valid exposure in this channel: saturated -> the shortest exposure, dark -> the
        // longest.
        const Image& sh = shots[shortest].codes;
        const bool saturated = sh.at(x, y, sh.channels() == 1 ? 0 : c) >= opt.saturated;
        (saturated ? saturatedChannel : darkChannel) = true;
        const size_t j = saturated ? shortest : longest;
        const Image& img = shots[j].codes;
        double v = response.value(img.at(x, y, img.channels() == 1 ? 0 : c), c);
        if (!darks.empty() && darks[j])
          v -= response.value(darks[j]->at(x, y, darks[j]->channels() == 1 ? 0 : c), c);
        o[c] = static_cast<float>(v / shots[j].exposure);
      }
      if (saturatedChannel)
        ++s;
      else if (darkChannel)
        ++u;
    }
    sat += s;
    under += u;
  });
  if (stats) *stats = {static_cast<size_t>(W) * H, sat.load(), under.load()};
  return out;
}

}  // namespace luxfield
