// latnav sim drive and latnav compare, end to end through the command-line tool.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "CliRun.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::experiments {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

const fs::path kSource(LATNAV_SOURCE_DIR);

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A PNG's size from its IHDR chunk (bytes 16-23, big-endian).
std::pair<std::uint32_t, std::uint32_t> pngSize(const fs::path& p) {
  const std::string s = slurp(p);
  if (s.size() < 24 || s.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be = [&](std::size_t i) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[i])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(s[i + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(s[i + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(s[i + 3]));
  };
  return {be(16), be(20)};
}

struct Fixture {
  fs::path dir, world, behaviour;
  core::Point2 a, b;
};

// One world (environment A, 80 m at 0.2 m) and one hand-weighted edge-of-road behaviour per process.
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    out.dir = fs::temp_directory_path() / ("latnav_sim_cli_" + std::to_string(::getpid()));
    fs::remove_all(out.dir);
    fs::create_directories(out.dir);
    out.world = out.dir / "w";
    const auto r = runLatnav("--json sim world --kind intersection --size 80 --resolution 0.2 --seed 3 --out " + q(out.world));
    EXPECT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
    out.a = {j["waypoints"]["A"][0].get<double>(), j["waypoints"]["A"][1].get<double>()};
    out.b = {j["waypoints"]["B"][0].get<double>(), j["waypoints"]["B"][1].get<double>()};
    // 80 m at the default 2 px/m would be 160 px: enlarged by a whole factor to >= 600 px.
    EXPECT_EQ(pngSize(out.world / "world.png"), (std::pair<std::uint32_t, std::uint32_t>{640, 640}));
    learn::Behaviour b;
    b.name = "edge_of_road";
    b.featureSet = perception::FeatureSet::load((kSource / "features" / "edge_of_road.yaml").string()).value();
    // obstacle, obstacle_blur4, road, road_blur3, road_blur6, grass, grass_blur3, grass_blur6, grass_blur9, bias
    for (const auto& name : b.featureNames())
      b.weights.push_back(name == "road" ? -2.0 : name == "grass" ? 1.5 : name == "obstacle" ? 2.0 : 0.0);
    out.behaviour = out.dir / "edge_of_road.yaml";
    EXPECT_TRUE(b.save(out.behaviour.string()));
    return out;
  }();
  return f;
}

double distance(const core::Pose2& p, core::Point2 q) { return std::hypot(p.x - q.x, p.y - q.y); }

TEST(SimDriveCli, WritesADriveFromAToBAndItsScans) {
  const auto& f = fixture();
  const fs::path out = f.dir / "drive.csv", png = f.dir / "drive.png", scans = f.dir / "scans.csv";
  const auto r = runLatnav("sim drive --world " + q(f.world) + " --behaviour edge_of_road --from A --to B --seed 4 --out " +
                           q(out) + " --png " + q(png) + " --sensors-out " + q(scans));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("length:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zone samples:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("collision samples:"), std::string::npos) << r.out;
  auto t = core::readTrajectoryCsv(out.string());
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_GE(t->poses.size(), 10u);
  EXPECT_EQ(t->times.size(), t->poses.size());
  EXPECT_LT(distance(t->poses.front(), f.a), 0.5);
  EXPECT_LT(distance(t->poses.back(), f.b), 1.0);
  const auto [w, h] = pngSize(png);
  EXPECT_GE(std::min(w, h), 600u) << w << " x " << h;  // small crops are enlarged to stay readable
  auto log = io::readScanCsv(scans.string());
  ASSERT_TRUE(log) << log.error().message;
  EXPECT_GT(log->scans.size(), 5u);
}

TEST(SimDriveCli, CameraOutWritesWhatFeaturesBuildProjectsOntoTheWorldsTerrain) {
  const auto& f = fixture();
  const fs::path cam = f.dir / "cam", scans = f.dir / "cam_scans.csv", plainScans = f.dir / "plain_scans.csv";
  const std::string common =
      "sim drive --world " + q(f.world) + " --behaviour edge_of_road --from A --to B --seed 4 --out " + q(f.dir / "cam.csv");
  const auto r = runLatnav("--json " + common + " --sensors-out " + q(scans) + " --camera-out " + q(cam));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["camera_out"], cam.string());
  const int keyframes = j["keyframes"].get<int>();
  EXPECT_GT(keyframes, 10);  // one per 0.5 m of a drive of tens of metres
  for (const char* file : {"camera.yaml", "classes.yaml", "keyframes.yaml", "images/kf0000.png"})
    EXPECT_TRUE(fs::is_regular_file(cam / file)) << file;
  EXPECT_NE(slurp(cam / "camera.yaml").find("max_range_m: 15\n"), std::string::npos) << slurp(cam / "camera.yaml");
  // The camera has its own noise stream: the scans are the same bytes without it.
  const auto plain = runLatnav(common + " --sensors-out " + q(plainScans));
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_EQ(slurp(scans), slurp(plainScans));

  // features build takes the folder as written; the cells it labels road are road in the world.
  const fs::path site = f.dir / "cam_site";
  const auto b = runLatnav("--json features build --set " + q(kSource / "features" / "edge_of_road.yaml") +
                           " --resolution 0.25 --scans " + q(scans) + " --camera " + q(cam / "camera.yaml") +
                           " --classes " + q(cam / "classes.yaml") + " --keyframes " + q(cam / "keyframes.yaml") +
                           " --out " + q(site));
  ASSERT_EQ(b.code, 0) << b.out;
  const auto bj = nlohmann::json::parse(b.out.substr(b.out.find('{')));
  EXPECT_GT(bj["labelled_cells"].get<int>(), 500) << bj.dump();
  EXPECT_EQ(bj["unused_terrain_classes"], nlohmann::json::array());  // building, tree, obstacle: fused into obstacle
  EXPECT_EQ(bj["beyond_range_share"].get<double>(), 0.0);  // the images end at the range they were rendered to
  const auto world = sim::readWorld(f.world.string()).value();
  const auto layers = io::readLayerStack(site.string()).value();
  const auto& road = *layers.find("road");
  std::size_t roadCells = 0, onRoad = 0;
  for (int y = 0; y < road.geometry().height; ++y)
    for (int x = 0; x < road.geometry().width; ++x) {
      if (road(x, y) != 1.0f) continue;
      ++roadCells;
      const auto t = world.terrainAt(road.geometry().cellCenter(x, y));
      onRoad += t && isRoad(*t);
    }
  ASSERT_GT(roadCells, 100u);
  EXPECT_GT(static_cast<double>(onRoad) / static_cast<double>(roadCells), 0.9) << onRoad << " of " << roadCells;

  const auto bad = runLatnav(common + " --camera-out /proc/no_such_dir/cam");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--camera-out: /proc/no_such_dir/cam/images: cannot create the folder"), std::string::npos)
      << bad.out;
}

TEST(SimDriveCli, SameSeedSameBytesAndXyPlaces) {
  const auto& f = fixture();
  const fs::path one = f.dir / "seed1.csv", two = f.dir / "seed2.csv", xy = f.dir / "xy.csv";
  const std::string common = "sim drive --world " + q(f.world) + " --behaviour edge_of_road --from A --to B --seed 9 --out ";
  ASSERT_EQ(runLatnav(common + q(one)).code, 0);
  ASSERT_EQ(runLatnav(common + q(two)).code, 0);
  EXPECT_FALSE(slurp(one).empty());
  EXPECT_EQ(slurp(one), slurp(two));
  // The same places given as x,y drive the same.
  const auto r = runLatnav("--json sim drive --world " + q(f.world) + " --behaviour edge_of_road --from " + std::to_string(f.a.x) +
                           "," + std::to_string(f.a.y) + " --to " + std::to_string(f.b.x) + "," + std::to_string(f.b.y) +
                           " --seed 9 --out " + q(xy));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_TRUE(j["reached_goal"].get<bool>());
  EXPECT_GT(j["length_m"].get<double>(), 0.0);
}

TEST(SimDriveCli, BadInputExitsTwoNamingTheProblem) {
  const auto& f = fixture();
  const std::string base = "sim drive --world " + q(f.world) + " --behaviour edge_of_road --out " + q(f.dir / "bad.csv");
  auto r = runLatnav(base + " --from A --to Nowhere");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--to: unknown waypoint 'Nowhere'"), std::string::npos) << r.out;
  for (const char* name : {"A", "B", "C", "T1"}) EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("known: "), std::string::npos) << r.out;
  r = runLatnav(base + " --from 1,x --to B");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--from: expected a waypoint name or x,y"), std::string::npos) << r.out;
  r = runLatnav("sim drive --world " + q(f.dir / "no_such_world") + " --behaviour edge_of_road --from A --to B --out " +
                q(f.dir / "bad.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--world"), std::string::npos) << r.out;
  r = runLatnav(base + " --from A --to B --behaviour sideways");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(f.dir / "bad.csv"));
}

TEST(SimDriveCli, PlacesOnSolidCellsOrOffTheMap) {
  const auto& f = fixture();
  auto world = sim::readWorld(f.world.string());
  ASSERT_TRUE(world) << world.error().message;
  const auto& g = world->geometry();
  std::optional<core::Point2> solid;
  for (int y = 0; y < g.height && !solid; ++y)
    for (int x = 0; x < g.width && !solid; ++x)
      if (sim::isSolid(world->cell(x, y))) solid = g.cellCenter(x, y);
  ASSERT_TRUE(solid.has_value());
  const std::string xy = std::to_string(solid->x) + "," + std::to_string(solid->y);
  const std::string base = "sim drive --world " + q(f.world) + " --behaviour edge_of_road --out " + q(f.dir / "solid.csv");
  auto r = runLatnav(base + " --from " + xy + " --to B");
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_NE(r.out.find("from"), std::string::npos) << r.out;
  r = runLatnav(base + " --from A --to " + xy);
  EXPECT_EQ(r.code, 5) << r.out;
  r = runLatnav(base + " --from A --to 500,500");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("off the map"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(f.dir / "solid.csv"));
}

TEST(CompareCli, WorldModeExecutesBothProfiles) {
  const auto& f = fixture();
  const fs::path out = f.dir / "cmp", png = f.dir / "cmp.png";
  const std::string args = "compare --profiles " + q(kSource / "profiles" / "baseline.yaml") + " " +
                           q(kSource / "profiles" / "ioc.yaml") + " --behaviour " + q(f.behaviour) + " --world " +
                           q(f.world) + " --from A --to B --out " + q(out) + " --png " + q(png);
  const auto r = runLatnav(args);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("MHD [m]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("baseline"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ioc"), std::string::npos) << r.out;
  const auto [w, h] = pngSize(png);
  EXPECT_GT(h, 0u);
  EXPECT_GT(w, h) << "two panels side by side";
  EXPECT_TRUE(fs::exists(out / "gt_trial1.csv"));
  EXPECT_TRUE(fs::exists(out / "1-baseline_trial1.csv"));
  EXPECT_TRUE(fs::exists(out / "2-ioc_trial1.csv"));

  const auto js = runLatnav("--json " + args);
  ASSERT_EQ(js.code, 0) << js.out;
  const auto j = nlohmann::json::parse(js.out.substr(js.out.find('{')));
  EXPECT_EQ(j["mode"], "world");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["profile"], "baseline");
  EXPECT_EQ(j["runs"][1]["profile"], "ioc");
  for (const auto& run : j["runs"]) {
    ASSERT_TRUE(run["mhd_m"].is_number()) << run.dump();
    EXPECT_TRUE(std::isfinite(run["mhd_m"].get<double>()));
    EXPECT_GE(run["mhd_m"].get<double>(), 0.0);
    EXPECT_GT(run["length_m"].get<double>(), 0.0);
  }
  // A given ground truth replaces the demonstrator: one run per profile, scored against it.
  const auto gt = runLatnav("--json " + args + " --gt " + q(out / "gt_trial1.csv") + " --trials 3");
  ASSERT_EQ(gt.code, 0) << gt.out;
  const auto jg = nlohmann::json::parse(gt.out.substr(gt.out.find('{')));
  EXPECT_EQ(jg["runs"].size(), 2u);
}

// Any number of profiles, the baselines among them: one row and one colour per profile, every
// planner on the same problem and time budget, each scored against the same ground truth.
TEST(CompareCli, WorldModeComparesThreeProfilesIncludingTheGridBaseline) {
  const auto& f = fixture();
  const fs::path out = f.dir / "cmp3", png = f.dir / "cmp3.png";
  const std::string args = "compare --profiles " + q(kSource / "profiles" / "baseline.yaml") + " " +
                           q(kSource / "profiles" / "ioc.yaml") + " " + q(kSource / "profiles" / "grid.yaml") +
                           " --behaviour " + q(f.behaviour) + " --world " + q(f.world) +
                           " --from A --to B --time-limit 5 --out " + q(out) + " --png " + q(png);
  const auto r = runLatnav(args);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("cost"), std::string::npos) << r.out;
  for (const char* name : {"baseline", "ioc", "grid"}) {
    EXPECT_NE(r.out.find(std::string(name) + ": mean MHD"), std::string::npos) << name << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find(": mean MHD - m"), std::string::npos) << "a profile without a finite MHD\n" << r.out;
  EXPECT_TRUE(fs::exists(out / "3-grid_trial1.csv"));
  const auto [w, h] = pngSize(png);
  EXPECT_GT(h, 0u);
  EXPECT_GT(w, h);

  const auto j = nlohmann::json::parse(slurp(out / "results.json"));
  ASSERT_EQ(j["profiles"].size(), 3u);
  EXPECT_EQ(j["time_limit_s"], 5.0);
  ASSERT_EQ(j["runs"].size(), 3u);
  const std::vector<std::string> names{"baseline", "ioc", "grid"};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& run = j["runs"][k];
    EXPECT_EQ(run["profile"], names[k]);
    EXPECT_EQ(run["status"], "solved") << run.dump();
    ASSERT_TRUE(run["mhd_m"].is_number()) << run.dump();
    EXPECT_TRUE(std::isfinite(run["mhd_m"].get<double>()));
    ASSERT_TRUE(run["cost"].is_number()) << run.dump();
    EXPECT_GT(run["cost"].get<double>(), 0.0);
    EXPECT_GT(run["length_m"].get<double>(), 0.0);
    EXPECT_TRUE(run["plan_seconds"].is_number());
    ASSERT_TRUE(j["summary"][k]["mean_mhd_m"].is_number()) << j["summary"][k].dump();
  }
  // Fewer than two profiles is refused, naming the option.
  const auto one = runLatnav("compare --profiles " + q(kSource / "profiles" / "grid.yaml") + " --behaviour " +
                             q(f.behaviour) + " --world " + q(f.world) + " --from A --to B");
  EXPECT_EQ(one.code, 2) << one.out;
  EXPECT_NE(one.out.find("--profiles: expected two or more"), std::string::npos) << one.out;
}

TEST(CompareCli, BadInputExitsTwo) {
  const auto& f = fixture();
  const std::string profiles = "compare --profiles " + q(kSource / "profiles" / "baseline.yaml") + " " +
                               q(kSource / "profiles" / "ioc.yaml") + " --behaviour " + q(f.behaviour);
  auto r = runLatnav(profiles + " --map " + q(kSource / "examples" / "maps" / "campus.yaml") +
                     " --start 2,2,0 --goal 10,10,0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--gt"), std::string::npos) << r.out;
  r = runLatnav(profiles + " --world " + q(f.world) + " --from A --to Nowhere");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown waypoint 'Nowhere'"), std::string::npos) << r.out;
  r = runLatnav(profiles + " --world " + q(f.world) + " --map " + q(kSource / "examples" / "maps" / "campus.yaml") +
                " --from A --to B");
  EXPECT_EQ(r.code, 2) << r.out;
  r = runLatnav("compare --profiles " + q(kSource / "profiles" / "baseline.yaml") + " --behaviour " + q(f.behaviour) +
                " --world " + q(f.world) + " --from A --to B");
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST(CompareCli, MapModeScoresPlansAgainstTheGroundTruth) {
  const auto& f = fixture();
  const fs::path gt = f.dir / "map_gt.csv", png = f.dir / "map.png";
  {
    std::ofstream o(gt);
    o << "x,y\n2,2\n6,6\n10,10\n";
  }
  const auto map = q(kSource / "examples" / "maps" / "campus.yaml");
  const fs::path site = f.dir / "campus_site";
  const auto built = runLatnav("features build --set " + q(kSource / "features" / "edge_of_road.yaml") + " --maps " + map +
                               ":obstacle --missing-empty --out " + q(site));
  ASSERT_EQ(built.code, 0) << built.out;
  const auto r = runLatnav("--json compare --profiles " + q(kSource / "profiles" / "baseline.yaml") + " " +
                           q(kSource / "profiles" / "ioc.yaml") + " " + q(kSource / "profiles" / "grid.yaml") +
                           " --behaviour " + q(f.behaviour) + " --map " + map +
                           " --site " + q(site) + " --start 2,2,0 --goal 10,10,0 --gt " + q(gt) + " --png " + q(png) +
                           " --out " + q(f.dir / "map_cmp"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["mode"], "map");
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][0]["profile"], "baseline");
  EXPECT_EQ(j["runs"][1]["profile"], "ioc");
  EXPECT_EQ(j["runs"][2]["profile"], "grid");
  EXPECT_TRUE(fs::exists(f.dir / "map_cmp" / "3-grid_plan.csv"));
  EXPECT_TRUE(fs::exists(f.dir / "map_cmp" / "2-ioc_plan.csv"));
  EXPECT_TRUE(fs::exists(f.dir / "map_cmp" / "results.json"));
  for (const auto& run : j["runs"]) {
    ASSERT_TRUE(run["mhd_m"].is_number()) << run.dump();
    EXPECT_LT(run["mhd_m"].get<double>(), 2.0);  // the straight diagonal is the plan's way too
    ASSERT_TRUE(run["cost"].is_number()) << run.dump();
    EXPECT_GT(run["cost"].get<double>(), 0.0);
  }
  const auto [w, h] = pngSize(png);
  EXPECT_GT(w, h);
}

// `experiment run paper --seeds`: list errors exit 2 naming the option, the entry and what was
// expected, before anything runs or is written.
TEST(ExperimentCli, SeedsBadInputExitsTwoNamingTheProblem) {
  const fs::path out = fs::temp_directory_path() / ("latnav_seeds_cli_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string base = "experiment run paper --quick --out " + q(out);
  struct Bad {
    std::string args, part;
  };
  for (const Bad& bad : {
           Bad{" --seeds 1,,2", "--seeds: entry 2 is empty; expected a comma-separated list of distinct seeds"},
           Bad{" --seeds 1,2,", "--seeds: entry 3 is empty"},
           Bad{" --seeds ''", "--seeds: entry 1 is empty"},
           Bad{" --seeds 1,x", "--seeds: entry 2 'x' is not a seed; expected a comma-separated list"},
           Bad{" --seeds 2,3,2", "--seeds: entry 3: seed 2 is given twice"},
           Bad{" --seed 3 --seeds 1,2", "--seed and --seeds together: expected one of them"},
           Bad{" --seeds 1,2 --seed 3", "--seed and --seeds together"},
       }) {
    SCOPED_TRACE(bad.args);
    const auto r = runLatnav(base + bad.args);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("latnav: error: " + bad.part), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
  const auto r = runLatnav("experiment run custom --seeds 1,2 --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--seeds: only for the paper suite"), std::string::npos) << r.out;
}

// One seed in --seeds is --seed: the suite as today (errors unprefixed); several seeds name the
// seed whose suite failed. An unknown experiment fails at once, before any world is generated.
TEST(ExperimentCli, OneSeedRunsAsTodaySeveralNameTheSeed) {
  const fs::path out = fs::temp_directory_path() / ("latnav_seeds_cli1_" + std::to_string(::getpid()));
  const std::string base = "experiment run paper --quick --only nonsense --out " + q(out);
  auto r = runLatnav(base + " --seeds 7");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("latnav: error: experiment 'nonsense' is not one of"), std::string::npos) << r.out;
  r = runLatnav(base + " --seeds 7,8");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("experiment: seed 7 (1 of 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("latnav: error: seed 7: experiment 'nonsense' is not one of"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "report.md"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace latnav::experiments
