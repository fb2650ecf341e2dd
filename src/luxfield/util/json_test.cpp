// The one JSON reader and the one enum-name mechanism: paths in every message, the unit policy,
// unknown keys refused, and names both ways.
#include "luxfield/util/json.h"

#include <gtest/gtest.h>

#include <functional>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonNode, LengthsCarryTheirUnitOrAreMetres) {
  const nlohmann::json j = {
      {"gap", "20mm"}, {"d", 0.75}, {"inch", "2in"}, {"bare", "20"}, {"neg", "-3cm"}};
  const JsonNode n(j, "capture.json");
  EXPECT_DOUBLE_EQ(n.length("gap"), 0.02);
  EXPECT_DOUBLE_EQ(n.length("d"), 0.75);
  EXPECT_DOUBLE_EQ(n.length("inch"), 0.0508);
  EXPECT_DOUBLE_EQ(n.at("neg").signedLength(), -0.03);
  EXPECT_DOUBLE_EQ(n.length("missing", 1.5), 1.5);
  EXPECT_NE(errorOf([&] { (void)n.length("bare"); }).find("capture.json: "), std::string::npos);
  EXPECT_NE(errorOf([&] { (void)n.length("neg"); }).find("neg: must be a positive length"),
            std::string::npos);
}

TEST(JsonNode, EveryMessageNamesTheFileAndThePath) {
  const nlohmann::json j = {{"camera", {{"fov", "wide"}, {"eye", {0, 1}}}}, {"list", {1, 2}}};
  const JsonNode top(j, "scene.json");
  EXPECT_EQ(errorOf([&] { (void)top.at("camera").number("fov"); }),
            "scene.json: camera.fov: must be a number, got \"wide\"");
  EXPECT_EQ(errorOf([&] { (void)top.at("camera").vec3("eye"); }),
            "scene.json: camera.eye: must be [x, y, z]");
  EXPECT_EQ(errorOf([&] { (void)top.at("camera").at("up"); }), "scene.json: camera.up: missing");
  EXPECT_EQ(errorOf([&] { (void)top.at("list").item(2); }),
            "scene.json: list: needs an element [2]");
  EXPECT_EQ(errorOf([&] { (void)top.at("list").item(1).string(); }),
            "scene.json: list[1]: must be a string, got 2");
  EXPECT_EQ(errorOf([&] { (void)top.at("list").object(); }), "scene.json: list: must be an object");
}

TEST(JsonNode, IntegersAreCheckedBeforeTheyNarrow) {
  const nlohmann::json j = {{"n", 4294967297ULL}, {"m", -3}, {"f", 1.5}};
  const JsonNode n(j, "f.json");
  EXPECT_NE(errorOf([&] { (void)n.at("n").integer(1, 4096); }).find("must be in [1, 4096]"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { (void)n.at("m").integer(0, 10); }).find("got -3"), std::string::npos);
  EXPECT_NE(errorOf([&] { (void)n.at("f").integer(0, 10); }).find("must be an integer"),
            std::string::npos);
}

TEST(JsonNode, UnknownKeysAreRefused) {
  const nlohmann::json j = {{"radius", 1}, {"colour", 2}};
  const JsonNode n(j, "scene.json", "shapes[0]");
  (void)n.number("radius");
  EXPECT_EQ(errorOf([&] { n.finish(); }), "scene.json: shapes[0].colour: unknown key");
  (void)n.number("colour", 0.0);
  n.finish();  // every key read now
  EXPECT_EQ(errorOf([&] { n.onlyKeys({"radius"}); }), "scene.json: shapes[0].colour: unknown key");
}

enum class Fruit { Apple, Pear, Plum };
constexpr EnumNames<Fruit, 3> kFruitNames{
    "fruit", {{{Fruit::Apple, "apple"}, {Fruit::Pear, "pear"}, {Fruit::Plum, "plum"}}}};

TEST(EnumNames, BothWaysAndOneErrorNamingTheQuantity) {
  for (const auto& [value, name] : kFruitNames.names) {
    EXPECT_EQ(kFruitNames.parse(name), value);
    EXPECT_EQ(kFruitNames.name(value), name);
  }
  try {
    (void)kFruitNames.parse("kiwi");
    ADD_FAILURE() << "kiwi accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.parameter(), "fruit");
    EXPECT_STREQ(e.what(), "fruit: unknown fruit 'kiwi' (use apple, pear or plum)");
  }
  // From a file, the parameter is the file's problem, not a flag's.
  try {
    (void)withContext("x.json: fruit", [&] { return kFruitNames.parse("kiwi"); });
  } catch (const ParameterError&) {
    ADD_FAILURE() << "still a ParameterError";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "x.json: fruit: fruit: unknown fruit 'kiwi' (use apple, pear or plum)");
  }
}

// Nesting beyond kMaxJsonDepth is refused before parsing, naming the file and the line: 50,000
// levels crashed the reader (and anything walking the document) with a stack overflow. Brackets
// inside strings do not count.
TEST(Json, DeepNestingIsRefusedBeforeParsing) {
  const std::string deep = "{\"a\":\n" + std::string(50000, '[') + std::string(50000, ']') + "}";
  try {
    parseJsonText(deep, "deep.json");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("deep.json: line 2: nested deeper than 128 levels"),
              std::string::npos)
        << e.what();
  }
  const std::string objects = [] {
    std::string t;
    for (int i = 0; i < 200; ++i) t += "{\"a\":";
    t += "1";
    for (int i = 0; i < 200; ++i) t += "}";
    return t;
  }();
  EXPECT_THROW(parseJsonText(objects, "o.json"), Error);
  // 128 levels, and brackets in strings (escaped quotes too), are fine.
  EXPECT_NO_THROW(parseJsonText(std::string(128, '[') + std::string(128, ']'), "ok.json"));
  EXPECT_NO_THROW(parseJsonText("{\"a\": \"" + std::string(500, '[') + "\\\"\"}", "s.json"));
}

}  // namespace
}  // namespace luxfield
