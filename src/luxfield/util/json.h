// The one reader of the JSON files a user writes (scenes, capture.json, luminaire parameters,
// the light field's metadata): a value with the file and key path it came from, so that every
// problem reads "file: key.path: problem", and the one unit policy:
//
//   a length is a string with its unit ("30mm", "0.75m", "2in"; util/units.h) or a bare number,
//   read as metres. Angles are numbers in degrees where a key says so (docs/SCENE.md).
//
// Objects remember which keys were read, so finish() (or onlyKeys) can refuse the unknown ones:
// a misspelt key is an error, never silently ignored.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "luxfield/util/math.h"

namespace luxfield {

class JsonNode {
 public:
  JsonNode(const nlohmann::json& j, std::string file, std::string path = "");

  const nlohmann::json& json() const { return *j_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  // The path of a member ("camera.fov").
  std::string pathOf(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  // "file: path: what"
  [[noreturn]] void error(const std::string& what) const;

  // This value as ... (each fails with its path and what it got).
  const JsonNode& object() const;  // must be an object
  double number() const;           // finite
  double positive() const;         // > 0
  // In [lo, hi] (a range whose products stay finite); unit: appended to the bounds (" W/m^2").
  double between(double lo, double hi, const char* unit = "") const;
  int integer(int lo, int hi) const;
  std::string string() const;
  bool boolean() const;
  double length() const;        // > 0, with the unit policy above
  double signedLength() const;  // any sign
  Vec3 vec3() const;            // [x, y, z], finite, within 10,000 km (a coordinate)
  size_t size() const;          // of an array
  JsonNode item(size_t i) const;

  // Members of an object; every one read is marked as known.
  bool has(const std::string& key) const;
  JsonNode at(const std::string& key) const;  // missing: "file: path.key: missing"
  const nlohmann::json& raw(const std::string& key) const;
  // Members with a default (nullopt: required).
  double number(const std::string& key, std::optional<double> def = std::nullopt) const;
  double positive(const std::string& key, std::optional<double> def = std::nullopt) const;
  double length(const std::string& key, std::optional<double> def = std::nullopt) const;
  bool boolean(const std::string& key, std::optional<bool> def = std::nullopt) const;
  std::string text(const std::string& key, std::optional<std::string> def = std::nullopt) const;
  Vec3 vec3(const std::string& key, std::optional<Vec3> def = std::nullopt) const;

  // Every key of the object is in `keys` / has been read.
  void onlyKeys(std::initializer_list<const char*> keys) const;
  void finish() const;

 private:
  template <typename T>
  T defaulted(const std::string& key, T value) const;
  const nlohmann::json* j_;
  std::string file_, path_;
  mutable std::set<std::string> used_;
};

// Parses JSON text, failing with the file's name; text nested deeper than kMaxJsonDepth
// (limits.h) is refused first (checkJsonDepth), naming the line.
nlohmann::json parseJsonText(const std::string& text, const std::string& file);
void checkJsonDepth(const std::string& text, const std::string& file);

}  // namespace luxfield
