// latnav costmap export end to end: the exported codes are the master plan --profile searches.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "CliRun.hpp"
#include "latnav/costlayers/Nav2Costmap.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/navstack/Profile.hpp"

namespace latnav::navstack {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

// A 30 x 20 map at 0.1 m: an occupied block (10..12, 8..10), unknown columns x >= 27, free
// elsewhere; a profile with static + inflation layers and unknown cost 40.
struct Files {
  fs::path dir, map, profile;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = fs::temp_directory_path() / ("latnav_costmap_cli_" + std::to_string(::getpid()));
    fs::create_directories(out.dir);
    core::Grid<float> occupancy(core::GridGeometry{30, 20, 0.1, {-1.0, 0.5}}, 0.0f);
    for (int y = 8; y <= 10; ++y)
      for (int x = 10; x <= 12; ++x) occupancy(x, y) = 1.0f;
    for (int y = 0; y < 20; ++y)
      for (int x = 27; x < 30; ++x) occupancy(x, y) = std::numeric_limits<float>::quiet_NaN();
    out.map = out.dir / "map.yaml";
    EXPECT_TRUE(io::writeRosMap(occupancy, out.map.string()));
    out.profile = out.dir / "profile.yaml";
    std::ofstream(out.profile) << "format_version: 1\nname: export\nvehicle: {footprint_box: [0.4, 0.3]}\n"
                                  "primitives: {generate: {model: diff, turning_radius: 0.3}}\n"
                                  "layers:\n"
                                  "  - {name: static, type: static, file: map.yaml}\n"
                                  "  - {name: inflation, type: inflation, inflation_radius_m: 0.5, "
                                  "cost_scaling_factor: 3.0, max_cost: 100}\n"
                                  "cost: {unknown_cost: 40}\n";
    return out;
  }();
  return f;
}

TEST(CostmapCli, ExportsTheMasterThePlannerSearches) {
  const Files& f = files();
  const std::string out = (f.dir / "master.yaml").string();
  const auto r =
      runLatnav("costmap export --profile " + f.profile.string() + " --map " + f.map.string() + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(out + " + " + (f.dir / "master.pgm").string() +
                       ": master of profile 'export', 30 x 20 cells at 0.1 m/cell\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("lethal (254) 9, unknown (255) 60\n"), std::string::npos) << r.out;

  auto profile = loadProfile(f.profile.string());
  ASSERT_TRUE(profile) << profile.error().message;
  auto stack = buildStack(*profile, {f.map.string()});
  ASSERT_TRUE(stack) << stack.error().message;
  const core::CostGrid& master = *stack->costMap().master();
  auto back = io::readRosMap(out);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->nav2Costs.has_value());
  ASSERT_EQ(back->occupancy.geometry(), master.geometry());
  auto codes = costlayers::toNav2Costmap(stack->costMap(), {});
  ASSERT_TRUE(codes);
  const double half = codes->scale.costPerLevel / 2;
  std::size_t inscribed = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 30; ++x) {
      const float decoded = (*back->nav2Costs)(x, y);
      if (x >= 27) {
        EXPECT_TRUE(std::isnan(decoded)) << x << "," << y;  // unknown: 255
        EXPECT_FLOAT_EQ(master(x, y), 40.0f);               // the planner's unknown cost
      } else if (x >= 10 && x <= 12 && y >= 8 && y <= 10) {
        EXPECT_EQ(decoded, std::numeric_limits<float>::infinity());
      } else if (codes->codes(x, y) == io::kNav2InscribedInflatedObstacle) {
        ++inscribed;  // within 0.15 m (the box's inscribed radius) of the block
        EXPECT_FLOAT_EQ(master(x, y), 100.0f);
        EXPECT_FLOAT_EQ(decoded, 100.0f);
      } else {
        EXPECT_NEAR(decoded, master(x, y), half) << x << "," << y;
      }
    }
  EXPECT_EQ(inscribed, 16u);  // the ring around the block: 0.1 m, and 0.14 m at its corners
}

TEST(CostmapCli, OneLayerAndJson) {
  const Files& f = files();
  const std::string out = (f.dir / "inflation.yaml").string();
  const auto r = runLatnav("--json costmap export --profile " + f.profile.string() + " --layer inflation --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["source"], "layers inflation");
  EXPECT_EQ(j["profile"], "export");
  EXPECT_EQ(j["cells"]["lethal"], 9);
  EXPECT_EQ(j["cells"]["inscribed"], 16);
  EXPECT_EQ(j["cells"]["free"], 0);  // the inflation layer has no information beyond its radius
  EXPECT_NEAR(j["cost_max"].get<double>(), 100.0 * std::exp(-3.0 * (0.2 - 0.15)), 1e-4);  // 0.2 m out
  std::ifstream yaml(out);
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("latnav_costmap_source: \"layers inflation\"\n"), std::string::npos) << text;
}

TEST(CostmapCli, BadInputNamesTheOption) {
  const Files& f = files();
  const std::string p = " --profile " + f.profile.string();
  const std::string out = " --out " + (f.dir / "x.yaml").string();
  struct Case {
    std::string args, expected;
  };
  const Case cases[] = {
      {p + " --out " + (f.dir / "x.pgm").string(),
       "latnav: error: --out: expected a .yaml file (the PGM is written beside it), got '" +
           (f.dir / "x.pgm").string() + "'"},
      {p + " --layer nope" + out,
       "latnav: error: --layer: layer 'nope': no such layer (expected one of: static, inflation)"},
      {p + " --learned-only" + out,
       "latnav: error: --learned-only: profile 'export' (" + f.profile.string() +
           ") has no ioc_reward layer; its layers: static (static), inflation (inflation)"},
      {p + " --learned-only --layer static" + out, "latnav: error: --learned-only and --layer: give one of them"},
      {p + " --site " + f.dir.string() + out, "latnav: error: --site needs --behaviour (its feature set)"},
  };
  for (const auto& c : cases) {
    const auto r = runLatnav("costmap export" + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace latnav::navstack
