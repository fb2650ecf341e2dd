// Virtual luminaires with ground truth (docs/LUMINAIRES.md), in the luminaire frame of the
// light field (z the emission axis, x right, y up, z = 0 the front reference plane: a
// projector's lens, a flashlight's glass). All light leaves through z = 0 towards +z.
//
// A luminaire answers two questions that must agree:
//  - backwards: the radiance of any ray leaving it (traced back through its optics);
//  - forwards: emitted rays sampled with their power, such that the mean power over all samples
//    (absorbed ones counting zero) is the total flux through z = 0.
// Models are data-driven (JSON parameters; lengths as "59mm" strings or metres) and registered
// in luminaire/registry.cpp, one line each.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "luxfield/image/color.h"
#include "luxfield/util/json.h"
#include "luxfield/util/math.h"
#include "luxfield/util/rng.h"

namespace luxfield {

struct EmittedRay {
  Vec3 origin;     // on z = 0
  Vec3 direction;  // unit, z > 0
  Color power;     // W (or model units) carried by this sample: flux / pdf of the whole path
  double pdf = 0;  // density of the emitter sample (area x projected solid angle measure)
};

// Where light crosses z = 0 (a rectangle containing every exiting ray) and how far from the axis
// it can point: used to size integration domains and projection planes.
struct ExitRegion {
  double xMin, xMax, yMin, yMax;
  double maxAngle;  // radians from +z
};

class Luminaire {
 public:
  virtual ~Luminaire() = default;
  virtual std::string name() const = 0;
  virtual nlohmann::json parameters() const = 0;

  // Radiance leaving along the line through `origin` with direction `w` (w.z > 0). The line is
  // what matters: origin may be anywhere on it.
  virtual Color radiance(Vec3 origin, Vec3 w) const = 0;
  // One emitted ray, or nothing when the sampled light is absorbed inside the luminaire.
  virtual std::optional<EmittedRay> sample(Rng& rng) const = 0;
  // Total flux through z = 0, computed by the model (analytically or by its own integration).
  virtual Color totalFlux() const = 0;
  virtual ExitRegion exitRegion() const = 0;
};

// Mean power of `samples` forward samples (absorbed ones count zero): the flux, by Monte Carlo.
// Deterministic for the seed (one Rng stream per chunk, whatever the threads).
Color meanSampledPower(const std::function<std::optional<EmittedRay>(Rng&)>& sample,
                       int64_t samples, uint64_t seed);

// The registry.
struct LuminaireEntry {
  std::string name, description;
  std::unique_ptr<Luminaire> (*make)(const nlohmann::json& params);
};
const std::vector<LuminaireEntry>& luminaireRegistry();
// The parameters a luminaire takes (--param key=value); its parameters() also reports values
// derived from them (the projector's slide distance, the Mag-Lite's filament position).
std::vector<std::string> luminaireParameterNames(const LuminaireEntry& entry);
std::unique_ptr<Luminaire> makeLuminaire(const std::string& name,
                                         const nlohmann::json& params = nlohmann::json::object());

// Parameter helpers for the models (on the one JSON reader, util/json.h): unknown keys are
// errors naming the luminaire and key.
class Params {
 public:
  Params(std::string luminaire, const nlohmann::json& j);
  Params(const Params&) = delete;
  Params& operator=(const Params&) = delete;
  double length(const std::string& key, double defaultMetres);  // "59mm" or a number in metres
  double number(const std::string& key, double defaultValue);
  std::string text(const std::string& key, const std::string& defaultValue);
  // Call after reading every key: fails on a key nobody read.
  void finish() const;

 private:
  std::string luminaire_;
  nlohmann::json j_;
  JsonNode node_;  // reads j_ (util/json.h: one reader, one unit policy)
  std::vector<std::string> used_;
};

}  // namespace luxfield
