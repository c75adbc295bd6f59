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

std::string param_error_of(const std::string& yaml) {
  try {
    Params::validate(kSpecs, YAML::Load(yaml), kWhere, "dev");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Params, DevicesDoNotShareADefaultsNode) {
  // the defaults are parsed once for all devices; a Yaml one is each device's own copy
  Params a = Params::validate(kSpecs, YAML::Load("{port: 1}"), kWhere, "a");
  Params b = Params::validate(kSpecs, YAML::Load("{port: 2}"), kWhere, "b");
  YAML::Node track = a.get_yaml("track");
  track["changed"] = 1;
  EXPECT_EQ(b.get_yaml("track").size(), 0u);
  EXPECT_EQ(Params::validate(kSpecs, YAML::Load("{port: 3}"), kWhere, "c").get_yaml("track").size(), 0u);
  EXPECT_EQ(b.get_vec3("size"), Vec3(1, 2, 3));
}

TEST(Params, DefaultsAndValues) {
  Params p =
      Params::validate(kSpecs, YAML::Load("{port: 9000, speed: 2, names: [x], track: {a: [1, 2]}}"), kWhere, "dev");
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
  EXPECT_EQ(param_error_of("{port: 1, sped: 2}"),
            "scene.yaml:1: device 'dev': parameter 'sped': unknown parameter (this type takes: count, enabled, label, "
            "names, points, port, size, speed, track)");
  EXPECT_EQ(param_error_of("{}"), "scene.yaml:7: device 'dev': parameter 'port': required, no default (required)");
  EXPECT_EQ(param_error_of("{port: 1, speed: fast}"), "scene.yaml:1: device 'dev': parameter 'speed': expected double");
  EXPECT_EQ(param_error_of("{port: 1, speed: .nan}"), "scene.yaml:1: device 'dev': parameter 'speed': must be finite");
  EXPECT_EQ(param_error_of("{port: 1.5}"), "scene.yaml:1: device 'dev': parameter 'port': expected int");
  EXPECT_EQ(param_error_of("{port: 1, size: [1, 2]}"), "scene.yaml:1: device 'dev': parameter 'size': expected vec3");
  EXPECT_EQ(param_error_of("{port: 1, enabled: maybe}"),
            "scene.yaml:1: device 'dev': parameter 'enabled': expected bool");
  EXPECT_EQ(param_error_of("[1, 2]"), "scene.yaml:7: device 'dev': params must be a map of key: value");
}

TEST(Params, ADeviceRefusingAValueReadsLikeTheValidation) {
  Params p = Params::validate(kSpecs, YAML::Load("{port: 70000,\n speed: -1}"), kWhere, "dev");
  EXPECT_STREQ(p.invalid("speed", "must be positive").what(),
               "scene.yaml:2: device 'dev': parameter 'speed': must be positive");
  // a default points at the device's line
  EXPECT_STREQ(p.invalid("count", "must be even").what(),
               "scene.yaml:7: device 'dev': parameter 'count': must be even");
}

// Issue 14: declared ranges instead of hand-written checks, the same for scenes and requests.
TEST(Params, DeclaredRangesAreCheckedOnEveryNumberAndShown) {
  const std::vector<ParamSpec> specs = {
      ParamSpec{"speed", ParamType::Double, "0.2", "m/s"}.in(0, 5),
      ParamSpec{"size", ParamType::Vec3, "[1, 1, 1]", "m"}.above_zero(100),
      ParamSpec{"gains", ParamType::DoubleList, "[]", ""},
      ParamSpec{"mode", ParamType::String, "a", ""}.one_of({"a", "b"}),
      ParamSpec{"count", ParamType::Int, "1", ""}.at_least(1),
  };
  auto err = [&](const std::string& y) {
    try {
      Params::validate(specs, YAML::Load(y), kWhere, "dev");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err("{speed: 7}"), "scene.yaml:1: device 'dev': parameter 'speed': must be in [0, 5], not 7");
  EXPECT_EQ(err("{size: [1, 0, 1]}"),
            "scene.yaml:1: device 'dev': parameter 'size': each value must be positive and at most 100, not 0");
  EXPECT_EQ(err("{gains: [1, 1e308]}"),
            "scene.yaml:1: device 'dev': parameter 'gains': each value must be in [-1e+09, 1e+09], not 1e+308");
  EXPECT_EQ(err("{mode: c}"), "scene.yaml:1: device 'dev': parameter 'mode': must be one of a, b, not 'c'");
  EXPECT_EQ(err("{count: 0}"), "scene.yaml:1: device 'dev': parameter 'count': must be >= 1, not 0");
  EXPECT_NE(
      err("{speed: }")
          .find("parameter 'speed': no value given (null): write one, or leave the key out for the default (0.2)"),
      std::string::npos);
  EXPECT_EQ(err("{speed: 5, size: [100, 1, 1], mode: b, count: 9}"), "");
  EXPECT_EQ(specs[0].range_text(), "in [0, 5]");
  EXPECT_EQ(specs[1].range_text(), "in (0, 100]");
  EXPECT_EQ(specs[2].range_text(), "");
  EXPECT_EQ(specs[3].range_text(), "one of a, b");
  EXPECT_EQ(specs[4].range_text(), ">= 1");
  // a runtime request is held to the same range
  const Params p = Params::validate(specs, YAML::Load("{}"), kWhere, "dev");
  EXPECT_EQ(p.check("speed", 2.0), "");
  EXPECT_EQ(p.check("speed", 1e308), "speed: must be in [0, 5], not 1e+308");
  EXPECT_EQ(p.check("speed", NAN), "speed: must be finite, not nan");
  EXPECT_EQ(p.check("mode", std::string("z")), "mode: must be one of a, b, not 'z'");
}
