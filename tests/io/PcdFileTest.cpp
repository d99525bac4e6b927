// PCD point-cloud files: ascii and binary round trips, the VIEWPOINT pose, skipped fields and
// NaN points, a wall read from a file gives the same layer as the cloud integrated directly,
// and the error message of each malformed file (truncated, wrong counts, missing keys,
// non-numeric values) - never a crash.
#include "latnav/io/PcdFile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>


namespace latnav::io {
namespace {

namespace fs = std::filesystem;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "latnav_pcd_test";
  fs::create_directories(dir);
  return dir / name;
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = tmp(name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

template <typename T>
void expectError(const core::Expected<T>& r, std::initializer_list<const char*> fragments) {
  ASSERT_FALSE(r) << "expected an error";
  for (const char* f : fragments) EXPECT_NE(r.error().message.find(f), std::string::npos) << r.error().message << "\n  lacks: " << f;
}

double angleDiff(double a, double b) { return std::remainder(a - b, 2.0 * core::kPi); }

PointCloud sampleCloud() {
  PointCloud c;
  c.frame = PointCloud::Frame::Sensor;
  c.sensorPose = {12.5, -3.25, 2.75};
  c.sensorHeight_m = 0.8;
  c.points = {{1.0f, 0.0f, 0.0f}, {0.1f, -2.3333333f, 1e-7f}, {-4.0f, 5.5f, -0.75f}, {9999999.0f, -1.17549435e-38f, 7.0f}};
  return c;
}

void expectSamePoints(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].x, b.points[i].x) << i;
    EXPECT_EQ(a.points[i].y, b.points[i].y) << i;
    EXPECT_EQ(a.points[i].z, b.points[i].z) << i;
  }
}

TEST(PcdFile, AsciiAndBinaryRoundTrip) {
  const PointCloud c = sampleCloud();
  for (PcdData data : {PcdData::Ascii, PcdData::Binary}) {
    const std::string path = tmp(data == PcdData::Ascii ? "round_ascii.pcd" : "round_binary.pcd").string();
    ASSERT_TRUE(writePcd(c, path, data));
    auto r = readPcd(path);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->source, path);
    EXPECT_EQ(r->points, 4u);
    EXPECT_EQ(r->skippedPoints, 0u);
    EXPECT_EQ(r->cloud.frame, PointCloud::Frame::Sensor);
    EXPECT_EQ(r->cloud.sensorPose.x, 12.5);
    EXPECT_EQ(r->cloud.sensorPose.y, -3.25);
    EXPECT_NEAR(angleDiff(r->cloud.sensorPose.theta, 2.75), 0.0, 1e-12);
    EXPECT_EQ(r->cloud.sensorHeight_m, 0.8);
    expectSamePoints(r->cloud, c);  // exactly: shortest round-trip text, raw float32 bytes
  }
}

TEST(PcdFile, WrittenHeaderIsPcl07) {
  const std::string text = formatPcd(sampleCloud(), PcdData::Ascii);
  EXPECT_EQ(text.substr(0, text.find("\nVIEWPOINT")),
            std::string(kPcdCommentLine) +
                "\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1");
  EXPECT_NE(text.find("\nPOINTS 4\nDATA ascii\n1 0 0\n"), std::string::npos) << text;
  const std::string binary = formatPcd(sampleCloud(), PcdData::Binary);
  const std::size_t data = binary.find("DATA binary\n") + 12;
  EXPECT_EQ(binary.size() - data, 4u * 12u) << "packed float32 x y z";
}

TEST(PcdFile, WorldFrameCloudsAreWrittenInTheSensorFrame) {
  PointCloud w;
  w.sensorPose = {1.0, 2.0, core::kPi / 2};
  w.sensorHeight_m = 0.5;
  w.points = {{1.0f, 3.0f, 0.75f}};  // 1 m ahead of a sensor facing +y, 0.25 m above it
  ASSERT_TRUE(writePcd(w, tmp("world.pcd").string(), PcdData::Ascii));
  auto r = readPcd(tmp("world.pcd").string());
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->cloud.points.size(), 1u);
  EXPECT_NEAR(r->cloud.points[0].x, 1.0f, 1e-6);
  EXPECT_NEAR(r->cloud.points[0].y, 0.0f, 1e-6);
  EXPECT_NEAR(r->cloud.points[0].z, 0.25f, 1e-6);
  EXPECT_EQ(r->cloud.sensorHeight_m, 0.5);
}

TEST(PcdFile, OtherFieldsAreSkippedBySizeTypeAndCount) {
  // A PCL-style cloud: float64 x, a padding field, rgb, 2 intensities, uint8 ring.
  std::string header =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION .7\n"
      "FIELDS rgb x _ y z intensity ring\n"
      "SIZE 4 8 2 4 4 2 1\n"
      "TYPE U F I F F U U\n"
      "COUNT 1 1 3 1 1 2 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";
  auto ascii = parsePcd(header + "DATA ascii\n7 1.5 0 0 0 2.5 3.5 9 9 1\n\n8 -1 1 2 3 nan 0 0 0 2\n", "a.pcd");
  ASSERT_TRUE(ascii) << ascii.error().message;
  ASSERT_EQ(ascii->cloud.points.size(), 1u);
  EXPECT_EQ(ascii->skippedPoints, 1u) << "the NaN y";
  EXPECT_EQ(ascii->points, 2u);
  EXPECT_EQ(ascii->cloud.points[0].x, 1.5f);
  EXPECT_EQ(ascii->cloud.points[0].y, 2.5f);
  EXPECT_EQ(ascii->cloud.points[0].z, 3.5f);

  std::string binary = header + "DATA binary\n";
  auto put = [&](const void* p, std::size_t n) { binary.append(static_cast<const char*>(p), n); };
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t rgb = 0xff00ffu;
    const double x = 0.25 + i;
    const std::int16_t pad[3] = {1, 2, 3};
    const float y = -1.5f, z = i == 0 ? 2.0f : kNaN;
    const std::uint16_t intensity[2] = {7, 8};
    const std::uint8_t ring = 3;
    put(&rgb, 4), put(&x, 8), put(pad, 6), put(&y, 4), put(&z, 4), put(intensity, 4), put(&ring, 1);
  }
  auto b = parsePcd(binary, "b.pcd");
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_EQ(b->cloud.points.size(), 1u);
  EXPECT_EQ(b->skippedPoints, 1u);
  EXPECT_EQ(b->cloud.points[0].x, 0.25f);
  EXPECT_EQ(b->cloud.points[0].y, -1.5f);
  EXPECT_EQ(b->cloud.points[0].z, 2.0f);
}

TEST(PcdFile, ViewpointGivesThePoseAndLevelsTiltedSensors) {
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n";
  // Yaw 90 degrees: qw = qz = sqrt(1/2). No COUNT: all 1.
  auto yaw = parsePcd(header + "VIEWPOINT 3 4 1.25 0.7071067811865476 0 0 0.7071067811865476\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "yaw.pcd");
  ASSERT_TRUE(yaw) << yaw.error().message;
  EXPECT_EQ(yaw->cloud.sensorPose.x, 3.0);
  EXPECT_EQ(yaw->cloud.sensorPose.y, 4.0);
  EXPECT_NEAR(yaw->cloud.sensorPose.theta, core::kPi / 2, 1e-12);
  EXPECT_EQ(yaw->cloud.sensorHeight_m, 1.25);
  EXPECT_EQ(yaw->cloud.points[0].x, 1.0f) << "a pure yaw leaves the points as stored";
  // Pitched 60 degrees about y (qw = cos 30, qy = sin 30): a point 2 m along the sensor's z
  // axis is sqrt(3) m ahead and 1 m above it. Then the same with a yaw of 90 degrees first
  // (q = qz(90) * qy(60)): the same point, turned to face +y.
  auto pitch = parsePcd(header + "VIEWPOINT 0 0 1 0.8660254037844387 0 0.5 0\nPOINTS 1\nDATA ascii\n0 0 2\n", "pitch.pcd");
  ASSERT_TRUE(pitch) << pitch.error().message;
  EXPECT_NEAR(pitch->cloud.sensorPose.theta, 0.0, 1e-12);
  EXPECT_NEAR(pitch->cloud.points[0].x, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(pitch->cloud.points[0].y, 0.0, 1e-6);
  EXPECT_NEAR(pitch->cloud.points[0].z, 1.0, 1e-6);
  const double h = std::sqrt(0.5);
  const double qw = h * 0.8660254037844387, qx = -h * 0.5, qy = h * 0.5, qz = h * 0.8660254037844387;
  auto both = parsePcd(header + "VIEWPOINT 0 0 1 " + std::to_string(qw) + " " + std::to_string(qx) + " " +
                           std::to_string(qy) + " " + std::to_string(qz) + "\nPOINTS 1\nDATA ascii\n0 0 2\n",
                       "both.pcd");
  ASSERT_TRUE(both) << both.error().message;
  const double th = both->cloud.sensorPose.theta;
  const Point3f q = both->cloud.points[0];
  EXPECT_NEAR(std::cos(th) * q.x - std::sin(th) * q.y, 0.0, 1e-5) << "world x";
  EXPECT_NEAR(std::sin(th) * q.x + std::cos(th) * q.y, std::sqrt(3.0), 1e-5) << "world y";
  EXPECT_NEAR(q.z, 1.0, 1e-5);
  EXPECT_NEAR(th, core::kPi / 2, 1e-5);
  // No VIEWPOINT: the identity.
  auto none = parsePcd(header + "POINTS 1\nDATA ascii\n1 2 3\n", "none.pcd");
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->cloud.sensorPose.theta, 0.0);
  EXPECT_EQ(none->cloud.sensorHeight_m, 0.0);
}

TEST(PcdFile, MalformedFilesNameFileLineKeyExpectedAndActual) {
  const std::string ok =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  ASSERT_TRUE(parsePcd(ok, "ok.pcd"));
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = ok;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  expectError(parsePcd(with("FIELDS x y z", "FIELDS x y intensity"), "cloud.pcd"),
              {"cloud.pcd:3: FIELDS: expected x y z among the fields, found 'x y intensity'"});
  expectError(parsePcd(with("FIELDS x y z", "FIELDS x y x"), "cloud.pcd"),
              {"cloud.pcd:3: FIELDS: expected x y z among the fields"});
  expectError(parsePcd(with("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1", "FIELDS x y z x\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1"), "c.pcd"),
              {"c.pcd:3: FIELDS: expected each of x y z once, found 'x y z x'"});
  expectError(parsePcd(with("VERSION 0.7", "VERSION 0.6"), "c.pcd"), {"c.pcd:2: VERSION: expected 0.7, got '0.6'"});
  expectError(parsePcd(with("SIZE 4 4 4", "SIZE 4 4"), "c.pcd"),
              {"c.pcd:4: SIZE: expected 3 values (one per field: x y z), got 2"});
  expectError(parsePcd(with("SIZE 4 4 4", "SIZE 4 4 3"), "c.pcd"),
              {"c.pcd:4: SIZE: field 'z': expected 1, 2, 4 or 8 (bytes), got '3'"});
  expectError(parsePcd(with("TYPE F F F", "TYPE F I F"), "c.pcd"),
              {"c.pcd:5: TYPE: field 'y': expected F (float32 or float64) for x y z, got I"});
  expectError(parsePcd(with("TYPE F F F", "TYPE F F D"), "c.pcd"), {"c.pcd:5: TYPE: field 'z': expected I, U or F, got 'D'"});
  expectError(parsePcd(with("COUNT 1 1 1", "COUNT 1 2 1"), "c.pcd"), {"c.pcd:6: COUNT: field 'y': expected 1 for x y z, got 2"});
  expectError(parsePcd(with("COUNT 1 1 1", "COUNT 1 1 zero"), "c.pcd"),
              {"c.pcd:6: COUNT: field 'z': expected a count in [1, 1000000], got 'zero'"});
  expectError(parsePcd(with("WIDTH 2", "WIDTH two"), "c.pcd"), {"c.pcd:7: WIDTH: expected an integer in [0, 4294967295], got 'two'"});
  expectError(parsePcd(with("POINTS 2", "POINTS 3"), "c.pcd"),
              {"c.pcd:10: POINTS: expected WIDTH * HEIGHT = 2 * 1 = 2 points, got 3"});
  expectError(parsePcd(with("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1 0 0"), "c.pcd"),
              {"c.pcd:9: VIEWPOINT: expected 7 numbers (tx ty tz qw qx qy qz), got 6"});
  expectError(parsePcd(with("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 north 0 1 0 0 0"), "c.pcd"),
              {"c.pcd:9: VIEWPOINT: ty (value 2): expected a position in metres within +-1e7, got 'north'"});
  // 1e308 gave an error naming neither file nor key (from the log-odds layer), or "0 beams".
  expectError(parsePcd(with("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 1e308 0 0 1 0 0 0"), "c.pcd"),
              {"c.pcd:9: VIEWPOINT: tx (value 1): expected a position in metres within +-1e7, got '1e308'"});
  expectError(parsePcd(with("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 2 0 0 0"), "c.pcd"),
              {"c.pcd:9: VIEWPOINT: expected a unit quaternion qw qx qy qz (length 1 within 1e-3), got length 2"});
  expectError(parsePcd(with("DATA ascii", "DATA binary_compressed"), "c.pcd"),
              {"c.pcd:11: DATA: expected ascii or binary, got 'binary_compressed' (not supported"});
  expectError(parsePcd(with("DATA ascii", "DATA text"), "c.pcd"), {"c.pcd:11: DATA: expected ascii or binary, got 'text'"});
  expectError(parsePcd(with("HEIGHT 1\n", ""), "c.pcd"),
              {"c.pcd: header: expected the key HEIGHT (required: VERSION FIELDS SIZE TYPE WIDTH HEIGHT POINTS DATA), "
               "not found before DATA (line 10)"});
  expectError(parsePcd(with("HEIGHT 1\n", "HEIGHT 1\nHEIGHT 1\n"), "c.pcd"),
              {"c.pcd:9: HEIGHT: expected once, but it was already given on line 8"});
  expectError(parsePcd(with("HEIGHT 1\n", "HEIGHT 1\nDEPTH 1\n"), "c.pcd"),
              {"c.pcd:9: expected a header key (VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA), got 'DEPTH'"});
  expectError(parsePcd(ok.substr(0, ok.find("DATA")), "c.pcd"),
              {"c.pcd: header: expected the key DATA", "got the end of the file after line 10"});
  expectError(parsePcd("", "c.pcd"), {"c.pcd: empty file: expected a PCD header"});
  expectError(parsePcd("\x89PNG\r\n", "c.pcd"), {"c.pcd:1: expected a header key", "(not a PCD file?)"});
  // Ascii data.
  expectError(parsePcd(with("4 5 6\n", "4 five 6\n"), "c.pcd"), {"c.pcd:13: point 2 of 2, field 'y': expected a number, got 'five'"});
  expectError(parsePcd(with("4 5 6\n", "4 5\n"), "c.pcd"), {"c.pcd:13: point 2 of 2: expected 3 values (x y z), got 2"});
  expectError(parsePcd(with("4 5 6\n", ""), "c.pcd"),
              {"c.pcd: DATA ascii: expected 2 points (POINTS), the file ends after 1 (line 12)"});
  expectError(parsePcd(ok + "7 8 9\n", "c.pcd"), {"c.pcd:14: expected 2 points (POINTS), found more data: '7 8 9'"});
}

TEST(PcdFile, TruncatedOrCorruptBinaryDataIsAnErrorNeverACrash) {
  const std::string full = formatPcd(sampleCloud(), PcdData::Binary);
  const std::size_t data = full.find("DATA binary\n") + 12;
  ASSERT_TRUE(parsePcd(full, "c.pcd"));
  expectError(parsePcd(full.substr(0, full.size() - 5), "c.pcd"),
              {"c.pcd: DATA binary: expected 4 points (POINTS) of 12 bytes (x y z) after the header, found 43 bytes: "
               "the data ends in point 4 of 4"});
  expectError(parsePcd(full + "x", "c.pcd"),
              {"c.pcd: DATA binary: expected 4 points (POINTS) of 12 bytes (x y z) = 48 bytes after the header, found 49 bytes"});
  // Every shorter prefix: an error (in the header or the data), never a crash or a hang.
  for (std::size_t n = 0; n < full.size(); ++n) EXPECT_FALSE(parsePcd(full.substr(0, n), "c.pcd")) << n << " of " << full.size();
  for (std::size_t n = data; n < full.size(); ++n)
    expectError(parsePcd(full.substr(0, n), "c.pcd"), {"DATA binary: expected 4 points"});
  // Random corruption of the header and the ascii text: any outcome but a crash.
  std::mt19937 rng(5);
  const std::string ascii = formatPcd(sampleCloud(), PcdData::Ascii);
  for (const std::string* base : {&full, &ascii})
    for (int trial = 0; trial < 2000; ++trial) {
      std::string s = *base;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) s[rng() % s.size()] = static_cast<char>(rng() % 256);
      auto r = parsePcd(s, "c.pcd");
      if (r) EXPECT_LE(r->cloud.points.size(), r->points);
      else EXPECT_EQ(r.error().message.rfind("c.pcd", 0), 0u) << r.error().message;
    }
}

TEST(PcdFile, ReadAndWriteErrorsNameThePath) {
  expectError(readPcd(tmp("missing.pcd").string() + ".none"), {"missing.pcd.none: cannot open"});
  PointCloud bad = sampleCloud();
  bad.sensorPose.x = std::numeric_limits<double>::infinity();
  expectError(writePcd(bad, tmp("bad.pcd").string()), {"bad.pcd: expected a finite sensor pose and height"});
  EXPECT_FALSE(fs::exists(tmp("bad.pcd")));
  const std::string path = writeText("huge_count.pcd",
                                     "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967295\nHEIGHT 1\n"
                                     "POINTS 4294967295\nDATA binary\n\x01\x02");
  expectError(readPcd(path), {"huge_count.pcd: DATA binary: expected 4294967295 points", "found 2 bytes"});
}

}  // namespace
}  // namespace latnav::io
