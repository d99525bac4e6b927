#include "latnav/core/Gps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace latnav::core {
namespace {

namespace fs = std::filesystem;

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "latnav_gps_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

TEST(Gps, KnownUtmConversion) {
  // GeographicLib's GeoConvert documentation: 33.3 44.4 -> 38n 444140.54 3684706.36.
  const UtmFrame f = makeUtmFrame({33.3, 44.4}, {}).value();
  EXPECT_EQ(f.zone, 38);
  EXPECT_TRUE(f.northp);
  const Point2 p = latLonToLocal({33.3, 44.4}, f).value();
  EXPECT_NEAR(p.x, 444140.54, 0.01);
  EXPECT_NEAR(p.y, 3684706.36, 0.01);
  // Round trip through the inverse.
  const LatLon back = localToLatLon(p, f).value();
  EXPECT_NEAR(back.lat_deg, 33.3, 1e-9);
  EXPECT_NEAR(back.lon_deg, 44.4, 1e-9);
}

TEST(Gps, MillidegreeOfLatitudeIsAbout111Metres) {
  GpsOptions opt;
  opt.origin = GpsOptions::Origin::LatLon;
  opt.originLatLon = {40.4433, -79.9436};  // Pittsburgh (zone 17N)
  const UtmFrame f = makeUtmFrame({0, 0}, opt).value();
  EXPECT_EQ(f.zone, 17);
  const Point2 o = latLonToLocal(opt.originLatLon, f).value();
  EXPECT_NEAR(o.x, 0.0, 1e-6);
  EXPECT_NEAR(o.y, 0.0, 1e-6);
  const Point2 n = latLonToLocal({40.4443, -79.9436}, f).value();
  EXPECT_NEAR(std::hypot(n.x, n.y), 111.05, 0.2);  // a meridian degree at 40 N is 111.05 km
  EXPECT_GT(n.y, 110.0);
  EXPECT_LT(std::fabs(n.x), 2.0);  // north, up to the grid convergence
  const LatLon back = localToLatLon(n, f).value();
  EXPECT_NEAR(back.lat_deg, 40.4443, 1e-9);
  EXPECT_NEAR(back.lon_deg, -79.9436, 1e-9);
}

TEST(Gps, OnePointsZoneAcrossAZoneBorder) {
  // 6 E is the border of zones 31 and 32: both points are projected in the first one's zone, so
  // 0.002 degrees of longitude stay ~170 m apart instead of jumping by hundreds of kilometres.
  const UtmFrame f = makeUtmFrame({45.0, 5.999}, {}).value();
  EXPECT_EQ(f.zone, 31);
  const Point2 a = latLonToLocal({45.0, 5.999}, f).value();
  const Point2 b = latLonToLocal({45.0, 6.001}, f).value();
  EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y), 157.5, 1.0);  // 0.002 deg * 78.85 km/deg at 45 N
  // Crossing the equator keeps northings continuous in the frame's hemisphere.
  const UtmFrame e = makeUtmFrame({0.0005, 9.0}, {}).value();
  const Point2 s = latLonToLocal({-0.0005, 9.0}, e).value();
  const Point2 nn = latLonToLocal({0.0005, 9.0}, e).value();
  EXPECT_NEAR(nn.y - s.y, 110.6, 0.5);
}

TEST(Gps, CsvWithLatLonReadsIntoMetres) {
  const std::string text =
      "# a GPS log\n"
      "t,Latitude,Longitude,alt\n"
      "0,40.4433,-79.9436,300\n"
      "1,40.4442,-79.9436,300\n"
      "2,40.4442,-79.9424,300\n";
  EXPECT_TRUE(isGpsTrajectoryCsv(text));
  EXPECT_FALSE(isGpsTrajectoryCsv("t,x,y\n0,1,2\n"));
  GpsOptions opt;
  opt.origin = GpsOptions::Origin::FirstPoint;
  UtmFrame frame;
  const Trajectory t = parseGpsTrajectoryCsv(text, "gps.csv", opt, &frame).value();
  ASSERT_EQ(t.poses.size(), 3u);
  ASSERT_EQ(t.times.size(), 3u);
  EXPECT_EQ(t.times[2], 2.0);
  EXPECT_EQ(frame.zone, 17);
  EXPECT_NEAR(t.poses[0].x, 0.0, 1e-6);
  EXPECT_NEAR(t.poses[0].y, 0.0, 1e-6);
  EXPECT_NEAR(t.poses[1].y, 99.9, 0.3);                 // 0.0009 deg north
  EXPECT_NEAR(t.poses[2].x - t.poses[1].x, 101.5, 0.5);  // 0.0012 deg east at 40.44 N
  EXPECT_NEAR(t.poses[0].theta, 1.57, 0.03);             // heading: north, then east
  EXPECT_NEAR(t.poses[2].theta, 0.0, 0.03);
  // The automatic reader picks the GPS parser by the header, and x,y files stay as they were.
  const Trajectory a = readTrajectoryCsvAuto(writeFile("gps.csv", text), opt).value();
  EXPECT_NEAR(a.poses[1].y, t.poses[1].y, 1e-9);
  const Trajectory m = readTrajectoryCsvAuto(writeFile("xy.csv", "x,y\n1,2\n3,2\n")).value();
  EXPECT_EQ(m.poses[1].x, 3.0);
  // Absolute UTM without an origin.
  const Trajectory abs = parseGpsTrajectoryCsv(text, "gps.csv", {}).value();
  EXPECT_GT(abs.poses[0].x, 500000.0);
  EXPECT_GT(abs.poses[0].y, 4'000'000.0);
}

TEST(Gps, BadValuesNameLineAndColumn) {
  auto bad = parseGpsTrajectoryCsv("lat,lon\n40.1,-79.9\n91.5,-79.9\n", "demo.csv", {});
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("demo.csv:3: column 'lat'"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("[-90, 90]"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("91.5"), std::string::npos) << bad.error().message;
  auto lon = parseGpsTrajectoryCsv("lat,lon\n40.1,-180.5\n", "demo.csv", {});
  ASSERT_FALSE(lon.hasValue());
  EXPECT_NE(lon.error().message.find("demo.csv:2: column 'lon'"), std::string::npos) << lon.error().message;
  auto nan = parseGpsTrajectoryCsv("lat,lon\nnan,1\n", "demo.csv", {});
  ASSERT_FALSE(nan.hasValue());
  EXPECT_NE(nan.error().message.find("demo.csv:2: column 'lat': expected a finite number, got 'nan'"),
            std::string::npos)
      << nan.error().message;
  auto header = parseGpsTrajectoryCsv("t,lat\n0,1\n", "demo.csv", {});
  ASSERT_FALSE(header.hasValue());
  EXPECT_NE(header.error().message.find("demo.csv:1: header"), std::string::npos) << header.error().message;
  auto far = parseGpsTrajectoryCsv("lat,lon\n45,5.9\n45,20\n", "demo.csv", {});
  ASSERT_FALSE(far.hasValue());
  EXPECT_NE(far.error().message.find("demo.csv:3:"), std::string::npos) << far.error().message;
  auto origin = parseLatLon("40.1", "--gps-origin");
  ASSERT_FALSE(origin.hasValue());
  EXPECT_NE(origin.error().message.find("--gps-origin: expected 'lat,lon'"), std::string::npos);
  EXPECT_NEAR(parseLatLon("40.5, -79.25", "--gps-origin").value().lon_deg, -79.25, 1e-12);
}

}  // namespace
}  // namespace latnav::core
