// GPS (lat, lon) trajectories through the command-line tool: `latnav evaluate mhd --gps-origin`.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "CliRun.hpp"
#include "latnav/core/Gps.hpp"

namespace latnav::core {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

fs::path testDir() {
  const fs::path d = fs::temp_directory_path() / ("latnav_gps_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(GpsCli, EvaluateMhdReadsLatLonLogsAsMetresFromTheOrigin) {
  const fs::path dir = testDir();
  const LatLon origin{40.4433, -79.9436};
  GpsOptions opt;
  opt.origin = GpsOptions::Origin::LatLon;
  opt.originLatLon = origin;
  const UtmFrame frame = makeUtmFrame(origin, opt).value();
  // The same three points [m], once as x,y and once as lat,lon; a second run 1 m to the north.
  const double pts[3][2] = {{0.0, 0.0}, {10.0, 0.0}, {20.0, 5.0}};
  std::ofstream xy(dir / "gt.csv"), gps(dir / "gps.csv"), north(dir / "north.csv");
  xy << "x,y\n";
  gps << "t,lat,lon\n";
  north << "lat,lon\n";
  char line[128];
  for (int i = 0; i < 3; ++i) {
    xy << pts[i][0] << "," << pts[i][1] << "\n";
    const LatLon a = localToLatLon({pts[i][0], pts[i][1]}, frame).value();
    std::snprintf(line, sizeof line, "%d,%.12f,%.12f\n", i, a.lat_deg, a.lon_deg);
    gps << line;
    const LatLon b = localToLatLon({pts[i][0], pts[i][1] + 1.0}, frame).value();
    std::snprintf(line, sizeof line, "%.12f,%.12f\n", b.lat_deg, b.lon_deg);
    north << line;
  }
  xy.close();
  gps.close();
  north.close();
  const std::string base = "--json evaluate mhd --spacing 0 --reference " + (dir / "gt.csv").string() +
                           " --trajectories same=" + (dir / "gps.csv").string() + " north=" + (dir / "north.csv").string();
  const auto r = runLatnav(base + " --gps-origin 40.4433,-79.9436");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["results"][0]["mhd_m"].get<double>(), 0.0, 1e-6);
  // Every point of "north" is 1 m north of the polyline (the nearest reference vertex is further).
  EXPECT_GT(j["results"][1]["mhd_m"].get<double>(), 0.99);
  EXPECT_LT(j["results"][1]["mhd_m"].get<double>(), 1.5);

  // Without an origin the GPS log is absolute UTM: hundreds of kilometres from the x,y reference.
  const auto abs = runLatnav(base);
  ASSERT_EQ(abs.code, 0) << abs.out;
  EXPECT_GT(nlohmann::json::parse(abs.out)["results"][0]["mhd_m"].get<double>(), 1e5);

  const auto badOrigin = runLatnav(base + " --gps-origin 95,10");
  EXPECT_EQ(badOrigin.code, 2);
  EXPECT_NE(badOrigin.out.find("--gps-origin: latitude"), std::string::npos) << badOrigin.out;

  std::ofstream(dir / "bad.csv") << "lat,lon\n40.1,-79.9\n40.1,-190\n";
  const auto bad = runLatnav("evaluate mhd --reference " + (dir / "gt.csv").string() + " --trajectories " +
                             (dir / "bad.csv").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("bad.csv:3: column 'lon'"), std::string::npos) << bad.out;
  fs::remove_all(dir);
}

// Waypoints as GPS: `latnav plan --gps-origin` takes --start and --goal as lat,lon[,theta].
TEST(GpsCli, PlanTakesGpsWaypoints) {
  const fs::path dir = testDir();
  const LatLon origin{40.0, -80.0};
  GpsOptions opt;
  opt.origin = GpsOptions::Origin::LatLon;
  opt.originLatLon = origin;
  const UtmFrame frame = makeUtmFrame(origin, opt).value();
  const LatLon start = localToLatLon({3.0, 3.0}, frame).value(), goal = localToLatLon({30.0, 20.0}, frame).value();
  char args[512];
  std::snprintf(args, sizeof args,
                "plan --profile %s/profiles/baseline.yaml --gps-origin 40.0,-80.0 --start %.10f,%.10f,0 "
                "--goal %.10f,%.10f,1.5707963 --out %s",
                LATNAV_SOURCE_DIR, start.lat_deg, start.lon_deg, goal.lat_deg, goal.lon_deg,
                (dir / "plan.csv").string().c_str());
  const auto r = runLatnav(args);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(dir / "plan.csv");
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  double x = 0, y = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf", &x, &y), 2) << last;
  EXPECT_NEAR(x, 30.0, 0.1);  // the goal cell's centre (0.1 m cells)
  EXPECT_NEAR(y, 20.0, 0.1);
  const auto bad = runLatnav("plan --profile " + std::string(LATNAV_SOURCE_DIR) +
                             "/profiles/baseline.yaml --gps-origin 40.0,-80.0 --start 95,-80,0 --goal 40.0001,-80,0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--start"), std::string::npos) << bad.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::core
