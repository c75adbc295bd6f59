// Declared parameters: defaults, types, unknown keys, and where the errors point.
#include <gtest/gtest.h>

#include "emulator/params.hpp"

using namespace emu;

namespace {
const std::vector<ParamSpec> kSpecs = {
    {"speed", ParamType::Double, "0.5", "m/s"},
    {"count", ParamType::Int, "3", "how many"},
    {"enabled", ParamType::Bool, "true", "on or off"},
    {"label", ParamType::String, "''", "a name"},
    {"size", ParamType::Vec3, "[1, 2, 3]", "extents"},
    {"points", ParamType::DoubleList, "[]", "numbers"},
    {"names", ParamType::StringList, "[a, b]", "strings"},
    {"track", ParamType::Yaml, "{}", "anything"},
    {"port", ParamType::Int, "", "required"},
};
const SourceLoc kWhere{"scene.yaml", 7};

std::string error_of(const std::string& yaml) {
  try {
    Params::validate(kSpecs, YAML::Load(yaml), kWhere, "dev");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Params, DefaultsAndValues) {
  Params p = Params::validate(kSpecs, YAML::Load("{port: 9000, speed: 2, names: [x], track: {a: [1, 2]}}"), kWhere, "dev");
  EXPECT_EQ(p.get_int("port"), 9000);
  EXPECT_DOUBLE_EQ(p.get_double("speed"), 2.0);  // an int is a fine double
  EXPECT_EQ(p.get_int("count"), 3);
  EXPECT_TRUE(p.get_bool("enabled"));
  EXPECT_EQ(p.get_string("label"), "");
  EXPECT_EQ(p.get_vec3("size"), Vec3(1, 2, 3));
  EXPECT_TRUE(p.get_list("points").empty());
  EXPECT_EQ(p.get_strings("names"), std::vector<std::string>{"x"});
  EXPECT_EQ(p.get_yaml("track")["a"][1].as<int>(), 2);
  EXPECT_EQ(p.where("speed").line, 1);
  EXPECT_EQ(p.where("count").line, 7);  // a default points at the device
}

TEST(Params, ErrorsNameTheKey) {
  EXPECT_EQ(error_of("{port: 1, sped: 2}"),
            "scene.yaml:1: device 'dev': parameter 'sped': unknown parameter (this type takes: count, enabled, label, "
            "names, points, port, size, speed, track)");
  EXPECT_EQ(error_of("{}"), "scene.yaml:7: device 'dev': parameter 'port': required, no default (required)");
  EXPECT_EQ(error_of("{port: 1, speed: fast}"), "scene.yaml:1: device 'dev': parameter 'speed': expected double");
  EXPECT_EQ(error_of("{port: 1, speed: .nan}"), "scene.yaml:1: device 'dev': parameter 'speed': must be finite");
  EXPECT_EQ(error_of("{port: 1.5}"), "scene.yaml:1: device 'dev': parameter 'port': expected int");
  EXPECT_EQ(error_of("{port: 1, size: [1, 2]}"), "scene.yaml:1: device 'dev': parameter 'size': expected vec3");
  EXPECT_EQ(error_of("{port: 1, enabled: maybe}"), "scene.yaml:1: device 'dev': parameter 'enabled': expected bool");
  EXPECT_EQ(error_of("[1, 2]"), "scene.yaml:7: device 'dev': params must be a map of key: value");
}

TEST(Params, ADeviceRefusingAValueReadsLikeTheValidation) {
  Params p = Params::validate(kSpecs, YAML::Load("{port: 70000,\n speed: -1}"), kWhere, "dev");
  EXPECT_STREQ(p.invalid("speed", "must be positive").what(), "scene.yaml:2: device 'dev': parameter 'speed': must be positive");
  // a default points at the device's line
  EXPECT_STREQ(p.invalid("count", "must be even").what(), "scene.yaml:7: device 'dev': parameter 'count': must be even");
}
