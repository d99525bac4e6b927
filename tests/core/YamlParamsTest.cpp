#include "latnav/core/YamlParams.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

using latnav::core::ParamReader;
using latnav::core::parseYaml;

namespace {

struct Params {
  double radius_m = 1.0;
  int count = 3;
  bool enabled = false;
  float cost = 0.0f;
  std::string name = "default";
};

latnav::core::Status read(const std::string& text, Params& p) {
  auto node = parseYaml(text, "p.yaml");
  if (!node) return node.error();
  ParamReader r(*node, "p.yaml", "layer");
  r.get("radius_m", p.radius_m, "a radius in metres >= 0", [](double v) { return v >= 0; })
      .get("count", p.count, "an integer")
      .get("enabled", p.enabled, "true or false")
      .get("cost", p.cost, "a cost >= 0 (.inf: lethal)")
      .require("name", p.name, "a name");
  return r.finish();
}

std::string error(const std::string& text) {
  Params p;
  auto s = read(text, p);
  EXPECT_FALSE(s) << text;
  return s ? std::string() : s.error().message;
}

// A reader over an absent section (a profile without `vehicle:`) has no children: child() is
// false, as for an absent key of a present section (it was a defined null, which tests true).
TEST(YamlParams, ChildrenOfAnAbsentSectionAreAbsent) {
  auto node = parseYaml("name: t\nvehicle: {footprint_box: [0.6, 0.4]}\n", "p.yaml");
  ASSERT_TRUE(node);
  ParamReader top(*node, "p.yaml", "");
  ParamReader vehicle(top.child("vehicle"), "p.yaml", "vehicle");
  EXPECT_TRUE(vehicle.child("footprint_box"));
  EXPECT_FALSE(vehicle.child("footprint"));
  ParamReader missing(top.child("primitives"), "p.yaml", "primitives");
  EXPECT_FALSE(top.child("primitives"));
  EXPECT_FALSE(missing.child("generate"));
  ParamReader scalar(top.child("name"), "p.yaml", "name");
  EXPECT_FALSE(scalar.child("x"));
}

}  // namespace

TEST(YamlParams, ReadsKeysAndKeepsDefaultsOfAbsentOnes) {
  Params p;
  ASSERT_TRUE(read("name: road\nradius_m: 0.5\nenabled: true\ncost: .inf\n", p));
  EXPECT_EQ(p.name, "road");
  EXPECT_DOUBLE_EQ(p.radius_m, 0.5);
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.cost, std::numeric_limits<float>::infinity());
  EXPECT_EQ(p.count, 3);
}

TEST(YamlParams, ErrorsNameFileLineKeyExpectedAndFound) {
  EXPECT_EQ(error("name: a\nradius_m: -1\n"), "p.yaml:2: layer.radius_m: expected a radius in metres >= 0, got '-1'");
  EXPECT_EQ(error("name: a\n\ncount: many\n"), "p.yaml:3: layer.count: expected an integer, got 'many'");
  EXPECT_EQ(error("enabled: yes\nname: a\n"), "p.yaml:1: layer.enabled: expected true or false, got 'yes'");
  EXPECT_EQ(error("name: a\nradius_m: .inf\n"), "p.yaml:2: layer.radius_m: expected a radius in metres >= 0, got '.inf'");
}

TEST(YamlParams, MissingUnknownAndRepeatedKeys) {
  EXPECT_EQ(error("radius_m: 1\n"), "p.yaml:1: layer: missing key 'name' (expected a name)");
  EXPECT_EQ(error("name: a\nradius: 1\n"),
            "p.yaml:2: layer.radius: unknown key 'radius' (expected one of: cost, count, enabled, name, radius_m)");
  EXPECT_EQ(error("name: a\ncount: 1\ncount: 2\n"), "p.yaml:3: layer.count: key 'count' appears twice");
}

TEST(YamlParams, MalformedYamlAndNonMappings) {
  auto bad = parseYaml("a: [1, 2\n", "p.yaml");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message.rfind("p.yaml:", 0), 0u) << bad.error().message;
  EXPECT_NE(bad.error().message.find("malformed YAML"), std::string::npos) << bad.error().message;
  EXPECT_EQ(error("- 1\n- 2\n"), "p.yaml:1: layer: expected a mapping of keys to values, got '- 1 - 2'");
  auto missing = latnav::core::loadYamlFile("/nonexistent/latnav/p.yaml");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message, "/nonexistent/latnav/p.yaml: cannot open");
}
