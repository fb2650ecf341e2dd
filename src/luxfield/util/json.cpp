#include "luxfield/util/json.h"

#include "luxfield/util/limits.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/units.h"

namespace luxfield {

namespace {
constexpr double kMaxCoordinate =
    1e7;  // metres: a ray tracer in single precision has nothing to do with more
}  // namespace

JsonNode::JsonNode(const nlohmann::json& j, std::string file, std::string path)
    : j_(&j), file_(std::move(file)), path_(std::move(path)) {}

void JsonNode::error(const std::string& what) const {
  fail("{}: {}: {}", file_, path_.empty() ? "(top level)" : path_, what);
}

const JsonNode& JsonNode::object() const {
  if (!j_->is_object()) error("must be an object");
  return *this;
}

double JsonNode::number() const {
  if (!j_->is_number()) error(fmt::format("must be a number, got {}", j_->dump()));
  const double v = j_->get<double>();
  if (!std::isfinite(v)) error("must be finite");
  return v;
}

double JsonNode::positive() const {
  const double v = number();
  if (!(v > 0)) error(fmt::format("must be positive, got {}", v));
  return v;
}

double JsonNode::between(double lo, double hi, const char* unit) const {
  const double v = number();
  if (!(v >= lo && v <= hi))
    error(fmt::format("must be between {:g} and {:g}{}, got {:g}", lo, hi, unit, v));
  return v;
}

int JsonNode::integer(int lo, int hi) const {
  if (!j_->is_number_integer()) error(fmt::format("must be an integer, got {}", j_->dump()));
  // Read as what JSON holds (64-bit) before narrowing: 4294967297 must not wrap to 1.
  if (j_->is_number_unsigned() && j_->get<uint64_t>() > static_cast<uint64_t>(hi))
    error(fmt::format("must be in [{}, {}], got {}", lo, hi, j_->dump()));
  const auto v = j_->get<long long>();
  if (v < lo || v > hi) error(fmt::format("must be in [{}, {}], got {}", lo, hi, v));
  return static_cast<int>(v);
}

std::string JsonNode::string() const {
  if (!j_->is_string()) error(fmt::format("must be a string, got {}", j_->dump()));
  return j_->get<std::string>();
}

bool JsonNode::boolean() const {
  if (!j_->is_boolean()) error("must be true or false");
  return j_->get<bool>();
}

double JsonNode::signedLength() const {
  if (j_->is_number()) return number();
  if (!j_->is_string())
    error(fmt::format("must be a length such as \"30mm\" (or a number of metres), got {}",
                      j_->dump()));
  try {
    return parseLength(j_->get<std::string>(), path_);
  } catch (const Error& e) {
    fail("{}: {}", file_, e.what());
  }
}

double JsonNode::length() const {
  const double v = signedLength();
  if (!(v > 0)) error(fmt::format("must be a positive length, got {}", j_->dump()));
  return v;
}

Vec3 JsonNode::vec3() const {
  const nlohmann::json& v = *j_;
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    error("must be [x, y, z]");
  for (size_t i = 0; i < 3; ++i) {
    const double x = v[i].get<double>();
    if (!std::isfinite(x) || std::abs(x) > kMaxCoordinate)
      error(fmt::format("{} is not a coordinate (finite, at most {:g} m)", x, kMaxCoordinate));
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

size_t JsonNode::size() const {
  if (!j_->is_array()) error("must be an array");
  return j_->size();
}

JsonNode JsonNode::item(size_t i) const {
  if (!j_->is_array() || i >= j_->size()) error(fmt::format("needs an element [{}]", i));
  return {(*j_)[i], file_, fmt::format("{}[{}]", path_, i)};
}

bool JsonNode::has(const std::string& key) const { return j_->is_object() && j_->contains(key); }

const nlohmann::json& JsonNode::raw(const std::string& key) const {
  object();
  used_.insert(key);
  if (!j_->contains(key)) fail("{}: {}: missing", file_, pathOf(key));
  return j_->at(key);
}

template <typename T>
T JsonNode::defaulted(const std::string& key, T value) const {
  used_.insert(key);
  return value;
}

JsonNode JsonNode::at(const std::string& key) const { return {raw(key), file_, pathOf(key)}; }

double JsonNode::number(const std::string& key, std::optional<double> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).number();
}
double JsonNode::positive(const std::string& key, std::optional<double> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).positive();
}
double JsonNode::length(const std::string& key, std::optional<double> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).length();
}
bool JsonNode::boolean(const std::string& key, std::optional<bool> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).boolean();
}
std::string JsonNode::text(const std::string& key, std::optional<std::string> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).string();
}
Vec3 JsonNode::vec3(const std::string& key, std::optional<Vec3> def) const {
  if (!has(key) && def) return defaulted(key, *def);
  return at(key).vec3();
}

void JsonNode::onlyKeys(std::initializer_list<const char*> keys) const {
  object();
  for (const auto& item : j_->items()) {
    const std::string& k = item.key();
    if (std::find_if(keys.begin(), keys.end(), [&](const char* a) { return k == a; }) == keys.end())
      fail("{}: {}: unknown key", file_, pathOf(k));
  }
}

void JsonNode::finish() const {
  object();
  for (auto it = j_->begin(); it != j_->end(); ++it)
    if (!used_.count(it.key())) fail("{}: {}: unknown key", file_, pathOf(it.key()));
}

void checkJsonDepth(const std::string& text, const std::string& file) {
  int depth = 0, line = 1;
  bool inString = false, escaped = false;
  for (char c : text) {
    if (c == '\n') ++line;
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"')
      inString = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        fail("{}: line {}: nested deeper than {} levels of arrays and objects", file, line,
             kMaxJsonDepth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

nlohmann::json parseJsonText(const std::string& text, const std::string& file) {
  checkJsonDepth(text, file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON ({})", file, e.what());
  }
}

}  // namespace luxfield
