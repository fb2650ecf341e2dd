// The emission table's file format (FILE.sampler beside a light field): save, validate, load,
// and open (load or build and save).
#include <cstring>
#include <fstream>

#include "luxfield/sampling/emission.h"
#include "luxfield/sampling/emission_internal.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/hash.h"

namespace luxfield {

// Layout: magic, version, lookup, key (the light field's data hash), the total weight, then the
// proposal and per level the cumulative table, the alias entries and the guide table (each as a
// 64-bit count and its entries), then a 64-bit checksum of everything after the key. A table
// is a cache: load() validates it completely (every count, every value's range, every index, the
// checksum, no trailing bytes) before anything samples from it, and open() rebuilds a damaged one.

namespace {

template <typename V>
void writeVector(std::ofstream& out, const V& v, uint64_t& checksum) {
  using T = std::remove_cvref_t<decltype(v[0])>;
  const uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  checksum = hashBytes(v.data(), n * sizeof(T), mixBits(checksum ^ n));
}

template <typename T>
void readVector(std::ifstream& in, Buffer<T>& v, size_t expected, const std::string& what,
                const std::filesystem::path& path, uint64_t& checksum) {
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in) fail("{}: truncated before {}", path.string(), what);
  if (n != expected)
    fail("{}: {} has {} entries, the light field needs {}", path.string(), what, n, expected);
  v.allocate(expected);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(expected * sizeof(T)));
  if (!in) fail("{}: truncated in {}", path.string(), what);
  checksum = hashBytes(v.data(), expected * sizeof(T), mixBits(checksum ^ n));
}

}  // namespace

void EmissionSampler::save(const std::filesystem::path& path) const {
  if (key_ == 0) key_ = dataKey(*lf_);
  AtomicOutput output(path);
  {
    std::ofstream out(output.tempPath(), std::ios::binary);
    out.write(detail::kTableMagic, sizeof detail::kTableMagic);
    const uint32_t version = detail::kTableVersion, lookup = static_cast<uint32_t>(options_.lookup),
                   layout = static_cast<uint32_t>(options_.layout);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    out.write(reinterpret_cast<const char*>(&lookup), sizeof lookup);
    out.write(reinterpret_cast<const char*>(&layout), sizeof layout);
    out.write(reinterpret_cast<const char*>(&key_), sizeof key_);
    out.write(reinterpret_cast<const char*>(&totalWeight_), sizeof totalWeight_);
    uint64_t checksum = hashBytes(&totalWeight_, sizeof totalWeight_, key_);
    writeVector(out, proposal_, checksum);
    for (const Level& l : levels_) {
      writeVector(out, l.cdf, checksum);
      writeVector(out, l.alias, checksum);
      writeVector(out, l.guide, checksum);
    }
    out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
    if (!out) fail("{}: write failed", path.string());
  }
  output.commit();
}

// Every value sample() and pdf() read, checked against what buildTables() makes: proposal
// coefficients finite and >= 0; per distribution a cumulative table finite, non-decreasing,
// in [0, 1] and ending at 1; alias probabilities in [0, 1] and alias or guide indices inside
// their own distribution. Empty when valid, else what is wrong.
std::string EmissionSampler::validate() const {
  if (!std::isfinite(totalWeight_) || totalWeight_ < 0)
    return fmt::format("total weight {} is not finite and >= 0", totalWeight_);
  for (size_t i = 0; i < proposal_.size(); ++i)
    if (!(proposal_[i] >= 0) || !std::isfinite(proposal_[i]))
      return fmt::format("proposal entry {} is {} (must be finite and >= 0)", i, proposal_[i]);
  std::string problem;
  forEachDistribution([&](int level, size_t offset, size_t n) {
    if (!problem.empty() || n == 0) return;
    const Level& l = levels_[static_cast<size_t>(level)];
    const bool cumulative = levelHasCumulative(level), lookup = levelHasLookup(level);
    const bool alias = lookup && options_.lookup == Lookup::Alias;
    double previous = 0;
    for (size_t i = 0; i < n; ++i) {
      if (cumulative) {
        const double c = l.cdf[offset + i];
        if (!(c >= previous) || !(c <= 1)) {
          problem = fmt::format("level {} cumulative entry {} is {} (must rise from 0 to 1)", level,
                                offset + i, c);
          return;
        }
        previous = c;
      }
      if (alias) {
        const float q = l.alias[offset + i].probability;
        if (!(q >= 0 && q <= 1)) {
          problem = fmt::format("level {} alias probability {} is {} (must be in [0, 1])", level,
                                offset + i, q);
          return;
        }
      }
      const uint32_t index = !lookup ? 0 : alias ? l.alias[offset + i].alias : l.guide[offset + i];
      if (index >= n) {
        problem = fmt::format("level {} {} index {} is {} (the distribution has {} entries)", level,
                              alias ? "alias" : "guide", offset + i, index, n);
        return;
      }
    }
    if (cumulative && previous != 1)
      problem =
          fmt::format("level {} distribution at {} ends at {}, not 1", level, offset, previous);
  });
  return problem;
}

std::optional<EmissionSampler> EmissionSampler::load(const LightField& lf,
                                                     const std::filesystem::path& path,
                                                     SamplerOptions options, bool* stale) {
  if (stale) *stale = false;
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open", path.string());
  char magic[8];
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, detail::kTableMagic, sizeof magic) != 0)
    fail("{}: not a luxfield emission table", path.string());
  uint32_t version = 0, lookup = 0, layout = 0;
  uint64_t key = 0;
  double total = 0;
  in.read(reinterpret_cast<char*>(&version), sizeof version);
  in.read(reinterpret_cast<char*>(&lookup), sizeof lookup);
  if (in && version == detail::kTableVersion)
    in.read(reinterpret_cast<char*>(&layout), sizeof layout);
  in.read(reinterpret_cast<char*>(&key), sizeof key);
  in.read(reinterpret_cast<char*>(&total), sizeof total);
  if (!in) fail("{}: truncated header", path.string());
  EmissionSampler s(lf, options, false);
  // Another version's table, another light field's, lookup's or layout's: out of date, not damaged.
  if (version != detail::kTableVersion || key != dataKey(lf) ||
      lookup != static_cast<uint32_t>(options.lookup) ||
      layout != static_cast<uint32_t>(s.options_.layout)) {
    if (stale) *stale = true;
    return std::nullopt;
  }
  s.key_ = key;
  s.totalWeight_ = total;
  uint64_t checksum = hashBytes(&total, sizeof total, key);
  readVector(in, s.proposal_,
             s.views() ? 0 : lf.geometry().viewCount() * lf.geometry().pixelsPerView(),
             "the proposal", path, checksum);
  for (size_t i = 0; i < 4; ++i) {
    Level& l = s.levels_[i];
    const size_t n = l.cdf.size(), lookups = s.lookupEntries(static_cast<int>(i));
    readVector(in, l.cdf, n, fmt::format("level {} cumulative table", i), path, checksum);
    readVector(in, l.alias, options.lookup == Lookup::Alias ? lookups : 0,
               fmt::format("level {} alias table", i), path, checksum);
    readVector(in, l.guide, options.lookup == Lookup::Inverted ? lookups : 0,
               fmt::format("level {} guide table", i), path, checksum);
  }
  uint64_t stored = 0;
  in.read(reinterpret_cast<char*>(&stored), sizeof stored);
  if (!in) fail("{}: truncated before its checksum", path.string());
  if (in.peek() != std::char_traits<char>::eof())
    fail("{}: trailing bytes after the table", path.string());
  if (const std::string problem = s.validate(); !problem.empty())
    fail("{}: damaged table: {}", path.string(), problem);
  if (stored != checksum) fail("{}: damaged table: checksum mismatch", path.string());
  s.proposalFlux_ = total * lf.geometry().ds * lf.geometry().dt / s.weightScale();
  s.computeViewMass();
  s.computeFluxScale();
  return s;
}

EmissionSampler EmissionSampler::open(const LightField& lf, const std::filesystem::path& tablePath,
                                      SamplerOptions options, std::string* status) {
  bool stale = false;
  std::string damage;
  try {
    if (std::optional<EmissionSampler> s = load(lf, tablePath, options, &stale)) {
      if (status) *status = fmt::format("loaded {}", tablePath.string());
      return std::move(*s);
    }
  } catch (const Error& e) {
    damage = e.what();  // a damaged cache: rebuilt and replaced below
  }
  EmissionSampler s(lf, options);
  std::string note = !damage.empty() ? fmt::format("damaged table replaced ({})", damage)
                     : stale         ? "stale table replaced"
                                     : "built";
  try {
    s.save(tablePath);
    note += fmt::format(", saved {}", tablePath.string());
  } catch (const Error& e) {
    note += fmt::format(" (not saved: {})", e.what());
  }
  if (status) *status = fmt::format("emission table {} in {:.3f} s", note, s.buildSeconds());
  return s;
}

bool isEmissionTableFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof detail::kTableMagic];
  in.read(magic, sizeof magic);
  return in && std::memcmp(magic, detail::kTableMagic, sizeof magic) == 0;
}

}  // namespace luxfield
