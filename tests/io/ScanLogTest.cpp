// CARMEN FLASER / ROBOTLASER1 reading (plain and gzip), the scan CSV round trip, and the error
// messages for malformed lines.
#include "latnav/io/ScanLog.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace latnav::io {
namespace {

namespace fs = std::filesystem;

std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}
std::string fixture(const std::string& name) { return std::string(LATNAV_SOURCE_DIR) + "/tests/data/carmen/" + name; }
fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "latnav_scanlog_test";
  fs::create_directories(dir);
  return dir / name;
}

// Expects an error whose message contains every fragment.
template <typename T>
void expectError(const core::Expected<T>& r, std::initializer_list<const char*> fragments) {
  ASSERT_FALSE(r) << "expected an error";
  for (const char* f : fragments) EXPECT_NE(r.error().message.find(f), std::string::npos) << r.error().message << "\n  lacks: " << f;
}

std::string flaserLine(int n, const std::string& ranges, const std::string& pose = "1.5 -2.25 0.5") {
  return "FLASER " + std::to_string(n) + " " + ranges + " " + pose + " 1.5 -2.25 0.5 1134863807.5 host 3.25";
}

TEST(ScanLog, RealCarmenLogsLoadWithTheirPublishedShapes) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the CARMEN logs are not available";
  auto aces = readCarmenLog(data() + "/lidar/aces-corrected.log.gz");
  ASSERT_TRUE(aces) << aces.error().message;
  ASSERT_EQ(aces->scans.size(), 440u);
  EXPECT_EQ(aces->skippedLines, 7814u + 440u + 4u) << "ODOM, NEFF and PARAM lines";
  for (const auto& s : aces->scans) {
    ASSERT_EQ(s.ranges_m.size(), 180u);
    EXPECT_DOUBLE_EQ(s.angleMin_rad, -core::kPi / 2);
    EXPECT_DOUBLE_EQ(s.angleIncrement_rad, core::kPi / 180);
    EXPECT_DOUBLE_EQ(s.rangeMax_m, 50.0) << "aces has no robot_front_laser_max: the 50 m default";
  }
  const LaserScan& a0 = aces->scans.front();
  EXPECT_FLOAT_EQ(a0.ranges_m[0], 6.66f);
  EXPECT_DOUBLE_EQ(a0.sensorPose.x, 0.89706);
  EXPECT_DOUBLE_EQ(a0.sensorPose.y, -0.180771);
  EXPECT_DOUBLE_EQ(a0.sensorPose.theta, -0.454003);
  EXPECT_DOUBLE_EQ(a0.time_s, 21.0199);

  auto csail = readCarmenLog(data() + "/lidar/csail-corrected.log.gz");
  ASSERT_TRUE(csail) << csail.error().message;
  ASSERT_EQ(csail->scans.size(), 406u);
  EXPECT_EQ(csail->skippedLines, 2394u + 406u + 119u);
  for (const auto& s : csail->scans) {
    ASSERT_EQ(s.ranges_m.size(), 361u);
    EXPECT_DOUBLE_EQ(s.angleIncrement_rad, core::kPi / 360);
    EXPECT_DOUBLE_EQ(s.rangeMax_m, 50.0) << "from PARAM robot_front_laser_max 50";
  }
  EXPECT_DOUBLE_EQ(csail->scans.front().sensorPose.theta, 0.562729);
  // The SICK's no-return code 81.91 is at or beyond the range max.
  std::size_t noReturn = 0;
  for (const auto& s : csail->scans)
    for (float r : s.ranges_m) noReturn += r >= s.rangeMax_m ? 1 : 0;
  EXPECT_EQ(noReturn, 3907u);
  // An explicit maximum overrides the log's.
  auto capped = readCarmenLog(data() + "/lidar/csail-corrected.log.gz", {.maxRange_m = 30.0});
  ASSERT_TRUE(capped);
  EXPECT_DOUBLE_EQ(capped->scans[10].rangeMax_m, 30.0);
}

TEST(ScanLog, FlaserBeamAnglesFollowTheBeamCount) {
  auto expectFan = [](int n, double increment) {
    std::string ranges;
    for (int i = 0; i < n; ++i) ranges += (i ? " " : "") + std::to_string(1.0 + i * 0.01);
    auto log = parseCarmenLog(flaserLine(n, ranges) + "\n", "fan.log");
    ASSERT_TRUE(log) << log.error().message;
    ASSERT_EQ(log->scans.size(), 1u);
    const LaserScan& s = log->scans[0];
    EXPECT_DOUBLE_EQ(s.angleMin_rad, -core::kPi / 2) << n;
    EXPECT_DOUBLE_EQ(s.angleIncrement_rad, increment) << n;
    EXPECT_DOUBLE_EQ(s.beamAngle(0), 0.5 - core::kPi / 2) << n;
    EXPECT_DOUBLE_EQ(s.sensorPose.x, 1.5);
    EXPECT_DOUBLE_EQ(s.sensorPose.y, -2.25);
    EXPECT_DOUBLE_EQ(s.time_s, 1134863807.5);
    EXPECT_FLOAT_EQ(s.ranges_m[static_cast<std::size_t>(n - 1)], static_cast<float>(1.0 + (n - 1) * 0.01));
  };
  expectFan(180, core::kPi / 180);
  expectFan(181, core::kPi / 180);
  expectFan(360, core::kPi / 360);
  expectFan(361, core::kPi / 360);
  expectFan(91, core::kPi / 90);  // other counts: a 180-degree fan
}

TEST(ScanLog, RobotLaser1FixtureFollowsCarmensLayout) {
  auto log = readCarmenLog(fixture("robotlaser1.log"));
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->scans.size(), 2u);
  EXPECT_EQ(log->skippedLines, 5u) << "2 PARAM, 2 ODOM, 1 RAWLASER1";
  const LaserScan& a = log->scans[0];
  ASSERT_EQ(a.ranges_m.size(), 5u);
  EXPECT_DOUBLE_EQ(a.angleMin_rad, -core::kPi / 2);
  EXPECT_DOUBLE_EQ(a.angleIncrement_rad, core::kPi / 4);
  EXPECT_DOUBLE_EQ(a.rangeMax_m, 8.0) << "its maximum_range field, not the PARAM";
  EXPECT_DOUBLE_EQ(a.sensorPose.x, 1.175) << "the laser pose, not the robot pose";
  EXPECT_DOUBLE_EQ(a.sensorPose.y, 2.096);
  EXPECT_DOUBLE_EQ(a.sensorPose.theta, 0.5);
  EXPECT_DOUBLE_EQ(a.time_s, 100.25);
  EXPECT_FLOAT_EQ(a.ranges_m[1], 2.0f);
  EXPECT_TRUE(std::isnan(a.ranges_m[3]));
  const LaserScan& b = log->scans[1];  // 4 beams and 4 remissions
  ASSERT_EQ(b.ranges_m.size(), 4u);
  EXPECT_DOUBLE_EQ(b.angleMin_rad, -0.75 * core::kPi);
  EXPECT_DOUBLE_EQ(b.angleIncrement_rad, core::kPi / 2);
  EXPECT_DOUBLE_EQ(b.rangeMax_m, 20.0);
  EXPECT_TRUE(std::isinf(b.ranges_m[3]));
  EXPECT_DOUBLE_EQ(b.sensorPose.x, -3.5);
  EXPECT_DOUBLE_EQ(b.sensorPose.theta, -1.0);
  EXPECT_DOUBLE_EQ(b.beamAngle(3), -1.0 - 0.75 * core::kPi + 1.5 * core::kPi);
  auto capped = readCarmenLog(fixture("robotlaser1.log"), {.maxRange_m = 5.0});
  ASSERT_TRUE(capped);
  EXPECT_DOUBLE_EQ(capped->scans[1].rangeMax_m, 5.0);
}

TEST(ScanLog, FlaserMaxRangeComesFromTheLogsParam) {
  auto log = readCarmenLog(fixture("flaser_small.log"));
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->scans.size(), 2u);
  EXPECT_DOUBLE_EQ(log->scans[0].rangeMax_m, 8.0);
  EXPECT_DOUBLE_EQ(log->scans[0].angleIncrement_rad, core::kPi / 3);
  EXPECT_EQ(log->skippedLines, 3u);
}

TEST(ScanLog, GzipAndPlainReadTheSame) {
  const std::string text = "# a comment\r\n" + flaserLine(3, "1 2 3") + "\r\nODOM 0 0 0 0 0 0 1 h 1\n" +
                           flaserLine(3, "4 5 nan", "0 0 0") + "\n";
  const std::string plain = tmp("plain.log").string(), packed = tmp("packed.log.gz").string();
  std::ofstream(plain, std::ios::binary) << text;
  gzFile f = gzopen(packed.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(f);
  auto a = readCarmenLog(plain), b = readCarmenLog(packed);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_EQ(a->scans.size(), 2u);
  EXPECT_EQ(a->scans, b->scans);
  EXPECT_EQ(a->skippedLines, 1u);
  expectError(readCarmenLog(tmp("missing.log").string()), {"missing.log: cannot open (No such file or directory)"});
}

TEST(ScanLog, MalformedCarmenLinesNameLineFieldExpectedAndActual) {
  const std::string good = flaserLine(4, "1 2 3 4");
  auto parse = [&](const std::string& bad) { return parseCarmenLog("# header\n" + good + "\n" + bad + "\n", "bad.log"); };
  // Too few ranges: 4 declared, 3 given, so the pose shifts and the line ends early.
  expectError(parse(flaserLine(4, "1 2 3")),
              {"bad.log:3: FLASER field 'logger_timestamp' (token 15)", "expected 15 tokens",
               "got the end of the line after 14 tokens"});
  expectError(parse("FLASER 180 1 2 3"), {"bad.log:3: FLASER field 'r_4' (token 6)", "expected 191 tokens"});
  expectError(parse(flaserLine(4, "1 2 3 4 5")), {"bad.log:3: FLASER: expected 15 tokens", "got 16"});
  expectError(parse(flaserLine(4, "1 2 x3 4")),
              {"bad.log:3: FLASER field 'r_3' (token 5): expected a range in metres >= 0 (inf or nan: no return), got 'x3'"});
  expectError(parse(flaserLine(4, "1 2 -3 4")), {"field 'r_3' (token 5)", "got '-3'"});
  expectError(parse(flaserLine(4, "1 2 3 4", "nan 2 0")), {"bad.log:3: FLASER field 'x' (token 7): expected a finite position in metres within +-1e7, got 'nan'"});
  // A corrupted coordinate (1e308 crashed the ray casting of a fixed grid).
  expectError(parse(flaserLine(4, "1 2 3 4", "1e308 2 0")),
              {"bad.log:3: FLASER field 'x' (token 7): expected a finite position in metres within +-1e7, got '1e308'"});
  expectError(parse(flaserLine(4, "1 2 3 4", "1 2 inf")), {"field 'theta' (token 9): expected a finite angle, got 'inf'"});
  expectError(parse("FLASER many 1 2"), {"bad.log:3: FLASER field 'num_readings' (token 2): expected a beam count", "got 'many'"});
  expectError(parse("FLASER -2 1 2"), {"field 'num_readings' (token 2)", "got '-2'"});
  // ROBOTLASER1: bad header fields, too few trailing fields, a non-finite laser pose.
  const std::string rl = "ROBOTLASER1 0 -1.5 3.14 0.785 8.0 0.01 0 3 1 2 3 0 ";
  const std::string tail = " 0 0 0.5 0.3 0 100.5 host 0.5";
  EXPECT_TRUE(parse(rl + "1 2 0.5 1 2 0.5" + tail));
  expectError(parse("ROBOTLASER1 0 -1.5 3.14 0.785 0 0.01 0 3 1 2 3 0 1 2 0.5 1 2 0.5" + tail),
              {"bad.log:3: ROBOTLASER1 field 'maximum_range' (token 6): expected a range in metres > 0, got '0'"});
  expectError(parse(rl + "1 2 0.5 1 2"),
              {"bad.log:3: ROBOTLASER1 field 'robot_pose_theta' (token 19)", "expected 27 tokens", "got the end of the line"});
  expectError(parse(rl + "nan 2 0.5 1 2 0.5" + tail),
              {"ROBOTLASER1 field 'laser_pose_x' (token 14): expected a finite position in metres within +-1e7, got 'nan'"});
  expectError(parse("ROBOTLASER1 0 -1.5 3.14 0.785 8.0 0.01 0 3 1 2 3 2 7"),
              {"ROBOTLASER1 field 'remission_2' (token 15): expected a finite number, got the end of the line"});
  expectError(parse("PARAM robot_front_laser_max far"), {"bad.log:3: PARAM field 'robot_front_laser_max' (token 3)", "got 'far'"});
  // The good line before each bad one was fine.
  auto ok = parseCarmenLog(good + "\n", "good.log");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->scans.size(), 1u);
}

// Issue 19 (fuzzing): ROBOTLASER1 took NaN and infinite remissions, field of view and accuracy
// silently; every numeric field of the line must be finite.
TEST(ScanLog, RobotLaserNonFiniteRemissionsAndHeaderFieldsAreErrors) {
  auto parse = [](const std::string& line) { return parseCarmenLog("# header\n" + line + "\n", "rl.log"); };
  const std::string head = "ROBOTLASER1 0 -1.5 3.14 0.785 8.0 0.01 0 3 1 2 3 ";
  const std::string tail = " 1 2 0.5 1 2 0.5 0 0 0.5 0.3 0 100.5 host 0.5";
  ASSERT_TRUE(parse(head + "2 7 8" + tail));
  expectError(parse(head + "2 7 nan" + tail),
              {"rl.log:2: ROBOTLASER1 field 'remission_2' (token 15): expected a finite number, got 'nan'"});
  expectError(parse(head + "2 -inf 8" + tail),
              {"rl.log:2: ROBOTLASER1 field 'remission_1' (token 14): expected a finite number, got '-inf'"});
  expectError(parse("ROBOTLASER1 0 -1.5 nan 0.785 8.0 0.01 0 3 1 2 3 0" + tail),
              {"rl.log:2: ROBOTLASER1 field 'field_of_view' (token 4): expected a finite angle in radians, got 'nan'"});
  expectError(parse("ROBOTLASER1 0 -1.5 3.14 0.785 8.0 inf 0 3 1 2 3 0" + tail),
              {"rl.log:2: ROBOTLASER1 field 'accuracy' (token 7): expected a finite number, got 'inf'"});
}

ScanLogData syntheticLog() {
  ScanLogData log;
  log.source = "synthetic";
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  LaserScan a;
  a.time_s = 1134863807.123456;
  a.sensorPose = {-12.345678901234567, 0.1, core::kPi / 3};
  a.angleMin_rad = -core::kPi / 2;
  a.angleIncrement_rad = core::kPi / 360;
  a.rangeMax_m = 81.91;
  a.ranges_m = {0.1f, 1.0f / 3.0f, 81.91f, inf, nan, 1e-30f, 49.99f};
  LaserScan b;  // no beams, negative increment, tiny numbers
  b.time_s = 0.0;
  b.sensorPose = {1e-300, -0.0, -3.0};
  b.angleMin_rad = 2.0;
  b.angleIncrement_rad = -0.001;
  b.rangeMax_m = 5.0;
  log.scans = {a, b, a};
  return log;
}

TEST(ScanLog, CsvRoundTripsExactly) {
  const ScanLogData log = syntheticLog();
  const std::string path = tmp("scans.csv").string();
  ASSERT_TRUE(writeScanCsv(log, path));
  const std::string text = formatScanCsv(log);
  EXPECT_EQ(text.rfind(std::string(kScanCsvVersionLine) + "\n" + std::string(kScanCsvHeader) + "\n", 0), 0u) << text;
  auto back = readScanCsv(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->scans.size(), 3u);
  EXPECT_EQ(back->scans, log.scans);
  EXPECT_TRUE(std::isnan(back->scans[0].ranges_m[4]));
  EXPECT_TRUE(back->scans[1].ranges_m.empty());
  EXPECT_EQ(formatScanCsv(*back), text) << "a second write gives the same bytes";
  // readScanLog tells a CSV from a CARMEN log by its first line.
  auto detected = readScanLog(path, {.maxRange_m = 7.0});
  ASSERT_TRUE(detected) << detected.error().message;
  EXPECT_DOUBLE_EQ(detected->scans[0].rangeMax_m, 7.0);
  auto carmen = readScanLog(fixture("robotlaser1.log"));
  ASSERT_TRUE(carmen);
  EXPECT_EQ(carmen->scans.size(), 2u);
}

TEST(ScanLog, SeveralLogsReadAsOneInTheOrderGiven) {
  const ScanLogData log = syntheticLog();
  ScanLogData first = log, second = log;
  first.scans.resize(1);
  second.scans.erase(second.scans.begin());
  const std::string a = tmp("first.csv").string(), b = tmp("second.csv").string();
  ASSERT_TRUE(writeScanCsv(first, a));
  ASSERT_TRUE(writeScanCsv(second, b));
  auto both = readScanLogs({a, b});
  ASSERT_TRUE(both) << both.error().message;
  EXPECT_EQ(both->scans, log.scans);  // first's scan, then second's
  EXPECT_EQ(both->source, a + " + " + b);
  auto reversed = readScanLogs({b, a});
  ASSERT_TRUE(reversed);
  ASSERT_EQ(reversed->scans.size(), 3u);
  EXPECT_EQ(reversed->scans.back(), log.scans.front());
  // A CARMEN log and a CSV together; options apply to each.
  auto mixed = readScanLogs({fixture("robotlaser1.log"), a}, {.maxRange_m = 7.0});
  ASSERT_TRUE(mixed) << mixed.error().message;
  ASSERT_EQ(mixed->scans.size(), 3u);
  EXPECT_DOUBLE_EQ(mixed->scans[2].rangeMax_m, 7.0);
  EXPECT_TRUE(readScanLogs({})->scans.empty());
  auto missing = readScanLogs({a, tmp("no_such.csv").string(), b});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no_such.csv"), std::string::npos) << missing.error().message;
}

TEST(ScanLog, RealLogRoundTripsThroughCsv) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the CARMEN logs are not available";
  auto aces = readCarmenLog(data() + "/lidar/aces-corrected.log.gz");
  ASSERT_TRUE(aces) << aces.error().message;
  const std::string path = tmp("aces.csv").string();
  ASSERT_TRUE(writeScanCsv(*aces, path));
  auto back = readScanLog(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->scans, aces->scans);
}

TEST(ScanLog, MalformedCsvNamesLineFieldExpectedAndActual) {
  const std::string head = std::string(kScanCsvVersionLine) + "\n" + std::string(kScanCsvHeader) + "\n";
  const std::string row = "0.5,1,2,0.1,-1.5,0.01,30,1;2;3\n";
  EXPECT_TRUE(parseScanCsv(head + row, "s.csv"));
  // Cut off mid-row (no line end, fewer ranges than the row before) is an error, not a short scan;
  // a complete last row without its line end still reads.
  {
    const std::string two = head + "0,0,0,0,0,0.1,30,1;2;3;4\n1,0,0,0,0,0.1,30,1;2;3;4";
    auto whole = parseScanCsv(two, "s.csv");
    ASSERT_TRUE(whole) << whole.error().message;
    EXPECT_EQ(whole->scans.size(), 2u);
    expectError(parseScanCsv(two.substr(0, two.size() - 2), "s.csv"),
                {"s.csv:4: the last row has 3 ranges where the row before has 4 and no line end: the file looks cut off"});
  }
  expectError(parseScanCsv("# latnav scan csv format_version 2\n" + std::string(kScanCsvHeader) + "\n", "s.csv"),
              {"s.csv:1: unsupported scan CSV version: expected format_version 1, got '2'"});
  expectError(parseScanCsv("t,x,y\n", "s.csv"), {"s.csv:1: expected the version line"});
  expectError(parseScanCsv(std::string(kScanCsvVersionLine) + "\nt,x,y,theta\n", "s.csv"), {"s.csv:2: expected the header"});
  expectError(parseScanCsv(head + row + "0.5,1,2,abc,-1.5,0.01,30,1\n", "s.csv"),
              {"s.csv:4: field 'theta' (column 4): expected a finite number, got 'abc'"});
  expectError(parseScanCsv(head + "0.5,1,nan,0,-1.5,0.01,30,1\n", "s.csv"), {"s.csv:3: field 'y' (column 3)", "got 'nan'"});
  expectError(parseScanCsv(head + "0.5,1,2,0,-1.5,0.01,30\n", "s.csv"), {"s.csv:3: expected 8 comma-separated fields", "got 7"});
  expectError(parseScanCsv(head + "0.5,1,2,0,-1.5,0.01,0,1\n", "s.csv"), {"field 'range_max' (column 7): expected a range in metres > 0"});
  expectError(parseScanCsv(head + "0.5,1,2,0,-1.5,0.01,30,1;-2;3\n", "s.csv"), {"s.csv:3: field 'ranges' (column 8), range 2", "got '-2'"});
  expectError(parseScanCsv("", "s.csv"), {"s.csv: empty file"});
  ScanLogData bad = syntheticLog();
  bad.scans[1].sensorPose.x = std::nan("");
  expectError(writeScanCsv(bad, tmp("bad.csv").string()), {"bad.csv: scan 2 of 3: expected a finite time, pose and angles"});
}

}  // namespace
}  // namespace latnav::io
