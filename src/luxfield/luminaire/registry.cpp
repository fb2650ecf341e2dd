// The luminaire registry: adding a model is one line here (plus its .h/.cpp and test).
#include <fmt/ranges.h>

#include "luxfield/luminaire/flashlights.h"
#include "luxfield/luminaire/luminaire.h"

#include "luxfield/luminaire/projector.h"
#include "luxfield/util/error.h"
#include "luxfield/util/json.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/units.h"

namespace luxfield {

Color meanSampledPower(const std::function<std::optional<EmittedRay>(Rng&)>& sample,
                       int64_t samples, uint64_t seed) {
  constexpr int64_t kChunk = 1 << 15;
  const int64_t chunks = (samples + kChunk - 1) / kChunk;
  std::vector<Color> partial(static_cast<size_t>(chunks), Color{0, 0, 0});
  parallelFor(0, chunks, [&](int64_t c) {
    Rng rng(seed, static_cast<uint64_t>(c));
    Color& s = partial[static_cast<size_t>(c)];
    const int64_t n = std::min(kChunk, samples - c * kChunk);
    for (int64_t i = 0; i < n; ++i)
      if (const auto ray = sample(rng))
        for (size_t k = 0; k < 3; ++k) s[k] += ray->power[k];
  });
  Color total{0, 0, 0};
  for (const Color& s : partial)
    for (size_t k = 0; k < 3; ++k) total[k] += s[k] / static_cast<double>(samples);
  return total;
}

const std::vector<LuminaireEntry>& luminaireRegistry() {
  static const std::vector<LuminaireEntry> r = {
      {"slide-projector", "ideal thin-lens slide projector (the paper's section 6.1)",
       makeSlideProjector},
      {"maglite", "incandescent filament in a parabolic reflector, flat glass (Mini Mag-Lite)",
       makeMaglite},
      {"led-flashlight", "three LEDs in parabolic cups: a triangular cone", makeLedFlashlight},
      {"bike-light", "50 x 25 mm opening, lenslet strips at its edges: vertical stripes",
       makeBikeLight},
  };
  return r;
}

std::unique_ptr<Luminaire> makeLuminaire(const std::string& name, const nlohmann::json& params) {
  std::vector<std::string> names;
  for (const auto& e : luminaireRegistry()) {
    if (e.name == name) return e.make(params);
    names.push_back(e.name);
  }
  fail("unknown luminaire '{}' (known: {})", name, fmt::join(names, ", "));
}

Params::Params(std::string luminaire, const nlohmann::json& j)
    : luminaire_(std::move(luminaire)), j_(j), node_(j_, "luminaire " + luminaire_) {
  if (!j_.is_object()) fail("luminaire {}: parameters must be a JSON object", luminaire_);
}

// The one reader's unit policy (util/json.h): "59mm" or a number in metres.
double Params::length(const std::string& key, double def) {
  used_.push_back(key);
  if (!node_.has(key)) return def;
  return node_.at(key).signedLength();
}

// Numbers may come as strings too ("1.5"), as the CLI's --param key=value writes them.
double Params::number(const std::string& key, double def) {
  used_.push_back(key);
  if (!node_.has(key)) return def;
  const JsonNode v = node_.at(key);
  if (v.json().is_string())
    return parseNumber(v.string(), fmt::format("luminaire {}: {}", luminaire_, key));
  return v.number();
}

std::string Params::text(const std::string& key, const std::string& def) {
  used_.push_back(key);
  return node_.text(key, def);
}

void Params::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (std::find(used_.begin(), used_.end(), it.key()) == used_.end())
      fail("luminaire {}: unknown parameter '{}' (known: {})", luminaire_, it.key(),
           fmt::join(used_, ", "));
}

// The model asked for a key it does not know: finish() lists the ones it read.
std::vector<std::string> luminaireParameterNames(const LuminaireEntry& entry) {
  const std::string probe = "(no such parameter)";
  try {
    entry.make({{probe, 0}});
  } catch (const Error& e) {
    const std::string m = e.what();
    const size_t at = m.find("(known: ");
    if (at == std::string::npos || m.back() != ')') throw;
    std::vector<std::string> names;
    std::string rest = m.substr(at + 8, m.size() - at - 9);
    for (size_t p; (p = rest.find(", ")) != std::string::npos; rest = rest.substr(p + 2))
      names.push_back(rest.substr(0, p));
    if (!rest.empty()) names.push_back(rest);
    return names;
  }
  LUXFIELD_CHECK(false);  // a model that takes any key
  return {};
}

}  // namespace luxfield
