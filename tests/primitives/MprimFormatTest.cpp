#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/primitives/MprimFormat.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace latnav::primitives {
namespace {

namespace fs = std::filesystem;

//! $LATNAV_DATA/<sub>, or empty when LATNAV_DATA is unset.
std::string dataPath(const std::string& sub) {
  const char* root = std::getenv("LATNAV_DATA");
  if (root == nullptr || *root == '\0') return {};
  return (fs::path(root) / sub).string();
}

constexpr const char* kNoData =
    "LATNAV_DATA is unset: set it to the shared data folder (e.g. /work/shared/data) to run the tests on real files";

std::vector<std::string> mprimFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".mprim") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// A small valid set: 4 headings at 0.1 m, one straight step per heading plus a right turn in
// place from heading 0 whose end bin SBPL-style is written -1. Line numbers are used below.
constexpr const char* kTiny =
    "resolution_m: 0.100000\n"       // 1
    "numberofangles: 4\n"            // 2
    "totalnumberofprimitives: 5\n"   // 3
    "primID: 0\n"                    // 4
    "startangle_c: 0\n"              // 5
    "endpose_c: 1 0 0\n"             // 6
    "additionalactioncostmult: 1\n"  // 7
    "intermediateposes: 3\n"         // 8
    "0.0000 0.0000 0.0000\n"         // 9
    "0.0500 0.0000 0.0000\n"         // 10
    "0.1000 0.0000 0.0000\n"         // 11
    "primID: 1\n"                    // 12
    "startangle_c: 0\n"              // 13
    "endpose_c: 0 0 -1\n"            // 14
    "additionalactioncostmult: 5\n"  // 15
    "intermediateposes: 3\n"         // 16
    "0.0000 0.0000 0.0000\n"         // 17
    "0.0000 0.0000 -0.7854\n"        // 18
    "0.0000 0.0000 -1.5708\n"        // 19
    "primID: 0\n"                    // 20
    "startangle_c: 1\n"              // 21
    "endpose_c: 0 1 1\n"             // 22
    "additionalactioncostmult: 1\n"  // 23
    "intermediateposes: 3\n"         // 24
    "0.0000 0.0000 1.5708\n"         // 25
    "0.0000 0.0500 1.5708\n"         // 26
    "0.0000 0.1000 1.5708\n"         // 27
    "primID: 0\n"                    // 28
    "startangle_c: 2\n"              // 29
    "endpose_c: -1 0 2\n"            // 30
    "additionalactioncostmult: 1\n"  // 31
    "intermediateposes: 3\n"         // 32
    "0.0000 0.0000 3.1416\n"         // 33
    "-0.0500 0.0000 3.1416\n"        // 34
    "-0.1000 0.0000 3.1416\n"        // 35
    "primID: 0\n"                    // 36
    "startangle_c: 3\n"              // 37
    "endpose_c: 0 -1 3\n"            // 38
    "additionalactioncostmult: 1\n"  // 39
    "intermediateposes: 3\n"         // 40
    "0.0000 0.0000 4.7124\n"         // 41
    "0.0000 -0.0500 4.7124\n"        // 42
    "0.0000 -0.1000 4.7124\n";       // 43

//! kTiny with line `number` (1-based) replaced by `content`; an empty content removes it.
std::string withLine(int number, const std::string& content) {
  std::istringstream in(kTiny);
  std::string out;
  std::string line;
  for (int i = 1; std::getline(in, line); ++i) {
    if (i == number) {
      if (!content.empty()) out += content + "\n";
    } else {
      out += line + "\n";
    }
  }
  return out;
}

//! The error message of parsing `text`, or a marker when it parses.
std::string errorOf(const std::string& text) {
  const core::Expected<MotionPrimitiveSet> set = parseMprim(text, "tiny.mprim");
  return set ? std::string("<parsed without error>") : set.error().message;
}

void expectContains(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "message: " << message << "\nlacks: " << part;
}

//! Text modulo trailing whitespace on each line and at the end.
std::string normalized(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    out += line + "\n";
  }
  while (out.size() >= 2 && out[out.size() - 1] == '\n' && out[out.size() - 2] == '\n') out.pop_back();
  return out;
}

void expectSamePrimitives(const MotionPrimitiveSet& a, const MotionPrimitiveSet& b, double poseTolerance) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.headingCount(), b.headingCount());
  EXPECT_DOUBLE_EQ(a.resolution(), b.resolution());
  for (int h = 0; h < a.headingCount(); ++h) EXPECT_NEAR(a.headings().angle(h), b.headings().angle(h), 1e-9);
  EXPECT_EQ(a.minTurningRadius_m.has_value(), b.minTurningRadius_m.has_value());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const MotionPrimitive& p = a.all()[i];
    const MotionPrimitive& q = b.all()[i];
    SCOPED_TRACE("primitive " + std::to_string(p.id) + " (start heading " + std::to_string(p.startHeading) + ")");
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.startHeading, q.startHeading);
    EXPECT_EQ(p.endHeading, q.endHeading);
    EXPECT_EQ(p.dx, q.dx);
    EXPECT_EQ(p.dy, q.dy);
    EXPECT_DOUBLE_EQ(p.costMultiplier, q.costMultiplier);
    EXPECT_NEAR(p.turningRadius_m, q.turningRadius_m, 1e-4);
    EXPECT_EQ(p.kind, q.kind);
    ASSERT_EQ(p.poses.size(), q.poses.size());
    for (std::size_t k = 0; k < p.poses.size(); ++k) {
      EXPECT_NEAR(p.poses[k].x, q.poses[k].x, poseTolerance);
      EXPECT_NEAR(p.poses[k].y, q.poses[k].y, poseTolerance);
      EXPECT_NEAR(p.poses[k].theta, q.poses[k].theta, poseTolerance);
    }
  }
}

// ---------------------------------------------------------------- synthetic, always run

TEST(MprimFormat, ParsesTinySet) {
  const auto set = parseMprim(kTiny, "tiny.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->headingCount(), 4);
  EXPECT_TRUE(set->headings().isUniform());
  EXPECT_EQ(set->size(), 5u);
  EXPECT_DOUBLE_EQ(set->resolution(), 0.1);
  EXPECT_EQ(set->source, "tiny.mprim");
  EXPECT_FALSE(set->minTurningRadius_m.has_value());
  ASSERT_EQ(set->primitivesFrom(0).size(), 2u);
  const MotionPrimitive& turn = set->primitivesFrom(0)[1];
  EXPECT_EQ(turn.id, 1);
  EXPECT_EQ(turn.endHeading, 3);  // -1 wrapped
  EXPECT_EQ(turn.kind, PrimitiveKind::TurnInPlace);
  EXPECT_DOUBLE_EQ(turn.costMultiplier, 5.0);
  ASSERT_EQ(turn.poses.size(), 3u);
  EXPECT_DOUBLE_EQ(turn.poses[2].theta, -1.5708);
  const MotionPrimitive& back = set->primitivesFrom(2)[0];
  EXPECT_EQ(back.dx, -1);
  EXPECT_NEAR(back.length_m, 0.1, 1e-12);
}

TEST(MprimFormat, FormatReproducesTinyTextExactly) {
  const auto set = parseMprim(kTiny, "tiny.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(formatMprim(*set), kTiny);  // incl. the end bin written as -1
}

TEST(MprimFormat, ToleratesBlankLinesAndCrLf) {
  std::string text;
  for (char c : std::string(kTiny)) text += c == '\n' ? std::string(" \r\n\n") : std::string(1, c);
  const auto set = parseMprim(text, "crlf.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(formatMprim(*set), kTiny);
}

TEST(MprimFormat, NonUniformVariantRoundTrip) {
  // 4 headings given by an explicit non-uniform table, min turning radius and turning_radius.
  std::string text =
      "resolution_m: 0.100000\n"
      "min_turning_radius_m: 0.500000\n"
      "numberofangles: 4\n"
      "angle:0 0.00000000\n"
      "angle:1 1.00000000\n"
      "angle:2 3.14159265\n"
      "angle:3 4.00000000\n"
      "totalnumberofprimitives: 4\n";
  const double angles[4] = {0.0, 1.0, 3.14159265, 4.0};
  for (int h = 0; h < 4; ++h) {
    const double a = angles[h];
    std::ostringstream p;
    p.setf(std::ios::fixed);
    p.precision(4);
    p << "primID: 0\nstartangle_c: " << h << "\nendpose_c: 0 0 " << h << "\nadditionalactioncostmult: 2\n"
      << "turning_radius: -0.5000\nintermediateposes: 2\n"
      << 0.0 << " " << 0.0 << " " << a << "\n"
      << 0.0 << " " << 0.0 << " " << a << "\n";
    text += p.str();
  }
  const auto set = parseMprim(text, "table.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_FALSE(set->headings().isUniform());
  EXPECT_DOUBLE_EQ(set->headings().angle(1), 1.0);
  ASSERT_TRUE(set->minTurningRadius_m.has_value());
  EXPECT_DOUBLE_EQ(*set->minTurningRadius_m, 0.5);
  EXPECT_DOUBLE_EQ(set->all()[0].turningRadius_m, -0.5);
  EXPECT_EQ(formatMprim(*set), text);
}

TEST(MprimFormat, UniformTableIsReadAsExactUniformSet) {
  std::string text = withLine(2,
                              "numberofangles: 4\nangle:0 0.00000000\nangle:1 1.57079633\nangle:2 3.14159265\n"
                              "angle:3 4.71238898");
  const auto set = parseMprim(text, "t.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_TRUE(set->headings().isUniform());
  EXPECT_EQ(set->headings(), HeadingSet::uniform(4));
}

TEST(MprimFormat, FractionalCostMultiplierRoundTrips) {
  const auto set = parseMprim(withLine(7, "additionalactioncostmult: 1.5"), "t.mprim");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_DOUBLE_EQ(set->all()[0].costMultiplier, 1.5);
  EXPECT_NE(formatMprim(*set).find("additionalactioncostmult: 1.5\n"), std::string::npos);
}

// ---------------------------------------------------------------- error messages

TEST(MprimFormatErrors, KeyWithoutColon) {
  expectContains(
      errorOf(withLine(8, "intermediateposes 3")),
      {"tiny.mprim:8: primitive 0 (start heading 0): expected 'intermediateposes:' got 'intermediateposes'"});
}

TEST(MprimFormatErrors, PoseNotThreeNumbers) {
  expectContains(errorOf(withLine(10, "0.0500 abc")),
                 {"tiny.mprim:10: primitive 0 (start heading 0): pose 2 of 3: expected 3 numbers 'x y theta', got "
                  "'0.0500 abc'"});
  expectContains(errorOf(withLine(26, "0.0000 0.0500 1.5708 7")),
                 {"tiny.mprim:26:", "primitive 0 (start heading 1)", "got '0.0000 0.0500 1.5708 7'"});
}

TEST(MprimFormatErrors, FileEndsBeforeAllPrimitives) {
  expectContains(errorOf(withLine(3, "totalnumberofprimitives: 6")),
                 {"tiny.mprim:3: totalnumberofprimitives says 6 but the file ends after 5 primitives"});
}

TEST(MprimFormatErrors, MorePrimitivesThanDeclared) {
  expectContains(errorOf(withLine(3, "totalnumberofprimitives: 4")),
                 {"tiny.mprim:36:", "totalnumberofprimitives (line 3) says 4", "more follows: 'primID: 0'"});
}

TEST(MprimFormatErrors, FileEndsInsidePoses) {
  std::string text = kTiny;
  text.resize(text.rfind("0.0000 -0.1000 4.7124"));
  expectContains(errorOf(text), {"tiny.mprim:", "primitive 0 (start heading 3): pose 3 of 3", "the file ends",
                                 "intermediateposes says 3, 2 follow"});
}

TEST(MprimFormatErrors, StartAngleOutOfRange) {
  expectContains(errorOf(withLine(37, "startangle_c: 4")),
                 {"tiny.mprim:37: primitive 0: startangle_c 4 out of range [0, 4)"});
  expectContains(errorOf(withLine(37, "startangle_c: -1")), {"tiny.mprim:37:", "startangle_c -1 out of range [0, 4)"});
}

TEST(MprimFormatErrors, NotAnInteger) {
  expectContains(errorOf(withLine(21, "startangle_c: 1.5")),
                 {"tiny.mprim:21: primitive 0: expected an integer after 'startangle_c:', got '1.5'"});
  expectContains(errorOf(withLine(20, "primID:")),
                 {"tiny.mprim:20:", "expected an integer after 'primID:', got nothing"});
}

TEST(MprimFormatErrors, EndPoseNeedsThreeIntegers) {
  expectContains(errorOf(withLine(22, "endpose_c: 0 1")),
                 {"tiny.mprim:22: primitive 0 (start heading 1): expected 3 integers 'dx dy thetabin' after "
                  "'endpose_c:', got '0 1'"});
  expectContains(errorOf(withLine(22, "endpose_c: 0 1.0 1")), {"tiny.mprim:22:", "got '0 1.0 1'"});
}

TEST(MprimFormatErrors, ResolutionMustBePositive) {
  expectContains(errorOf(withLine(1, "resolution_m: 0")), {"tiny.mprim:1: resolution_m must be > 0, got 0"});
  expectContains(errorOf(withLine(1, "resolution_m: -0.1")), {"tiny.mprim:1: resolution_m must be > 0, got -0.1"});
}

TEST(MprimFormatErrors, NaNValues) {
  expectContains(errorOf(withLine(1, "resolution_m: nan")),
                 {"tiny.mprim:1: resolution_m must be a finite number, got 'nan'"});
  expectContains(errorOf(withLine(26, "0.0000 nan 1.5708")),
                 {"tiny.mprim:26: primitive 0 (start heading 1): pose 2 of 3: 'nan' is not a finite number"});
  expectContains(errorOf(withLine(7, "additionalactioncostmult: inf")),
                 {"tiny.mprim:7:", "additionalactioncostmult must be a finite number, got 'inf'"});
}

TEST(MprimFormatErrors, DuplicatePrimIdWithinStartHeading) {
  expectContains(errorOf(withLine(12, "primID: 0")),
                 {"tiny.mprim:12: primitive 0 (start heading 0): duplicate primID 0 for start heading 0 (first defined "
                  "at line 4)"});
}

TEST(MprimFormatErrors, LastPoseNotOnEndPose) {  // from MotionPrimitiveSet::validate()
  expectContains(errorOf(withLine(6, "endpose_c: 2 0 0")),
                 {"tiny.mprim:4: primitive 0 (start heading 0): last pose expected on the end offset (2, 0) cells",
                  "got (0.1, 0)"});
}

// Issue 19 (scripts/mutate-cli.py): an intermediate pose at -1e308 made `plan` run without end;
// every pose must lie near the start (validate()).
TEST(MprimFormatErrors, APoseFarFromTheStartIsAnError) {
  expectContains(errorOf(withLine(10, "-1e308 0.0000 0.0000")),
                 {"tiny.mprim:4: primitive 0 (start heading 0): pose 1 (-1e+308, 0) is 1e+308 m from the start, "
                  "expected at most 4 x (end offset + 8 cells) = 3.6 m"});
  expectContains(errorOf(withLine(18, "0.0000 500.0 -0.7854")),
                 {"tiny.mprim:12: primitive 1 (start heading 0): pose 1 (0, 500) is 500 m from the start"});
}

// Issue 19 (scripts/mutate-cli.py): a cost multiplier of 1e308 overflowed the costs and `plan`
// ran without end.
TEST(MprimFormatErrors, AHugeCostMultiplierIsAnError) {
  expectContains(errorOf(withLine(15, "additionalactioncostmult: 1e308")),
                 {"tiny.mprim:15: primitive 1 (start heading 0): additionalactioncostmult must be at most 10000, got "
                  "1e+308"});
}

TEST(MprimFormatErrors, FirstPoseHeadingWrong) {  // from validate(), with the primID line added
  expectContains(errorOf(withLine(25, "0.0000 0.0000 2.0000")),
                 {"tiny.mprim:20: primitive 0 (start heading 1): first pose heading expected 1.5708", "got 2"});
}

TEST(MprimFormatErrors, LastPoseHeadingOffItsBin) {
  expectContains(errorOf(withLine(11, "0.1000 0.0000 0.2000")),
                 {"tiny.mprim:4: primitive 0 (start heading 0): last pose heading expected 0 (end bin 0)", "got 0.2"});
}

TEST(MprimFormatErrors, HeadingWithoutPrimitives) {
  expectContains(errorOf(withLine(2, "numberofangles: 8")), {"tiny.mprim: heading", "has no primitives"});
}

TEST(MprimFormatErrors, PoseCountTooHigh) {
  expectContains(errorOf(withLine(8, "intermediateposes: 4")),
                 {"tiny.mprim:12: primitive 0 (start heading 0): pose 4 of 4: expected 3 numbers 'x y theta', got "
                  "'primID: 1'",
                  "intermediateposes says 4 but only 3 follow"});
}

TEST(MprimFormatErrors, PoseCountTooLow) {
  expectContains(errorOf(withLine(8, "intermediateposes: 2")),
                 {"tiny.mprim:11: primitive 2 of 5: expected 'primID:' got '0.1000'",
                  "intermediateposes says 2 but more poses follow"});
}

TEST(MprimFormatErrors, TooFewPoses) {
  expectContains(errorOf(withLine(8, "intermediateposes: 1")),
                 {"tiny.mprim:8: primitive 0 (start heading 0): intermediateposes must be at least 2", "got 1"});
}

TEST(MprimFormatErrors, CostMultiplierMustBePositive) {
  expectContains(errorOf(withLine(15, "additionalactioncostmult: 0")),
                 {"tiny.mprim:15: primitive 1 (start heading 0): additionalactioncostmult must be > 0, got 0"});
}

TEST(MprimFormatErrors, NumberOfAngles) {
  expectContains(errorOf(withLine(2, "numberofangles: 0")),
                 {"tiny.mprim:2: numberofangles must be in [1, 65536], got 0"});
  expectContains(errorOf(withLine(2, "numberofangles: sixteen")),
                 {"tiny.mprim:2: expected an integer after 'numberofangles:', got 'sixteen'"});
}

TEST(MprimFormatErrors, MissingHeaderKey) {
  expectContains(errorOf(withLine(2, "")), {"tiny.mprim:2: expected 'numberofangles:' got 'totalnumberofprimitives:'"});
  expectContains(errorOf(""), {"tiny.mprim:1: expected 'resolution_m:' but the file ends"});
}

TEST(MprimFormatErrors, AngleTable) {
  const std::string table = "numberofangles: 4\nangle:0 0.0\nangle:1 1.5\nangle:2 3.1\n";
  expectContains(errorOf(withLine(2, table + "angle:3 3.0")),
                 {"tiny.mprim:6: angle:3 (3) must be greater than angle:2 (3.1)"});
  expectContains(errorOf(withLine(2, table + "angle:4 4.7")),
                 {"tiny.mprim:6: expected 'angle:3' (the table lists headings 0..3 in order), got 'angle:4'"});
  expectContains(errorOf(withLine(2, table.substr(0, table.size() - 1))),
                 {"tiny.mprim:6: the angle table has 3 of the 4 entries numberofangles asks for: expected 'angle:3', "
                  "got 'totalnumberofprimitives:'"});
  expectContains(errorOf(withLine(2, table + "angle:3 7.0")), {"tiny.mprim:6: angle:3 must be in [0, 2pi), got 7"});
}

TEST(MprimFormatErrors, ReadMissingFileNamesThePath) {
  const auto set = readMprimFile("/nonexistent/dir/none.mprim");
  ASSERT_FALSE(set);
  expectContains(set.error().message, {"/nonexistent/dir/none.mprim"});
}

// ---------------------------------------------------------------- writing and dispatch

TEST(MprimFormat, WriteThenReadThroughDispatch) {
  const auto set = parseMprim(kTiny, "tiny.mprim");
  ASSERT_TRUE(set) << set.error().message;
  const std::string path = testing::TempDir() + "/latnav_mprim_format_test.mprim";
  const core::Status written = writePrimitiveFile(*set, path);
  ASSERT_TRUE(written) << written.error().message;
  const auto text = core::readFile(path);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, kTiny);
  const auto back = readPrimitiveFile(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ((*back)->source, path);
  expectSamePrimitives(*set, **back, 0.0);
  fs::remove(path);
}

TEST(MprimFormat, DispatchRejectsUnknownExtension) {
  const auto set = readPrimitiveFile("robot/prims.yaml");
  ASSERT_FALSE(set);
  expectContains(set.error().message,
                 {"robot/prims.yaml: unknown primitive file extension '.yaml': expected .mprim (SBPL) or .json"});
  const auto tiny = parseMprim(kTiny, "tiny.mprim");
  ASSERT_TRUE(tiny);
  const core::Status s = writePrimitiveFile(*tiny, testing::TempDir() + "/prims");
  ASSERT_FALSE(s);
  expectContains(s.error().message, {"unknown primitive file extension (none)"});
}

TEST(MprimFormat, WriteRefusesInvalidSet) {
  MotionPrimitive p;
  p.dx = 1;
  p.poses = {{0, 0, 0}, {0.05, 0, 0}};  // does not reach the end cell at 0.1 m
  computeDerivedFields(p);
  MotionPrimitiveSet set(0.1, HeadingSet::uniform(1), {p});
  const std::string path = testing::TempDir() + "/latnav_invalid.mprim";
  const core::Status s = writeMprimFile(set, path);
  ASSERT_FALSE(s);
  expectContains(s.error().message, {"not writing '" + path + "'", "last pose expected on the end offset"});
  EXPECT_FALSE(fs::exists(path));
}

// ---------------------------------------------------------------- SBPL's own files

TEST(MprimFormatData, EveryFileLoadsAndValidates) {
  const std::string dir = dataPath("sbpl/mprim");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  const std::vector<std::string> files = mprimFiles(dir);
  EXPECT_GE(files.size(), 5u);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const auto set = readMprimFile(file);
    ASSERT_TRUE(set) << set.error().message;
    const core::Status valid = (*set)->validate();
    EXPECT_TRUE(valid) << (valid ? "" : valid.error().message);
    EXPECT_EQ((*set)->source, file);
  }
}

TEST(MprimFormatData, Counts) {
  const std::string dir = dataPath("sbpl/mprim");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  const auto pr2 = readMprimFile(dir + "/pr2.mprim");
  ASSERT_TRUE(pr2) << pr2.error().message;
  EXPECT_EQ((*pr2)->headingCount(), 16);
  EXPECT_TRUE((*pr2)->headings().isUniform());
  EXPECT_EQ((*pr2)->size(), 112u);
  EXPECT_DOUBLE_EQ((*pr2)->resolution(), 0.025);
  EXPECT_FALSE((*pr2)->minTurningRadius_m.has_value());
  // primID 4 from heading 0 is written "endpose_c: 8 -1 -1": bin -1 wraps to 15.
  const MotionPrimitive& p4 = (*pr2)->primitivesFrom(0)[4];
  EXPECT_EQ(p4.id, 4);
  EXPECT_EQ(p4.dx, 8);
  EXPECT_EQ(p4.dy, -1);
  EXPECT_EQ(p4.endHeading, 15);

  const auto pr2_10cm = readMprimFile(dir + "/pr2_10cm.mprim");
  ASSERT_TRUE(pr2_10cm) << pr2_10cm.error().message;
  EXPECT_EQ((*pr2_10cm)->size(), 256u);
  EXPECT_DOUBLE_EQ((*pr2_10cm)->resolution(), 0.1);

  const auto nonUniform = readMprimFile(dir + "/non_uniform_res01_rad3_err005.mprim");
  ASSERT_TRUE(nonUniform) << nonUniform.error().message;
  EXPECT_EQ((*nonUniform)->size(), 160u);
  EXPECT_EQ((*nonUniform)->headingCount(), 16);
  ASSERT_TRUE((*nonUniform)->minTurningRadius_m.has_value());
  EXPECT_DOUBLE_EQ(*(*nonUniform)->minTurningRadius_m, 3.0);
  EXPECT_FALSE((*nonUniform)->headings().isUniform());
  EXPECT_NEAR((*nonUniform)->headings().angle(1), 0.46364761, 1e-8);
  // The table is SBPL's grid-aligned set printed with 8 decimals; it is read as the exact set.
  EXPECT_EQ((*nonUniform)->headings(), HeadingSet::gridAligned16());
  bool anyTurningRadius = false;
  for (const MotionPrimitive& p : (*nonUniform)->all()) anyTurningRadius |= std::fabs(p.turningRadius_m) > 3.0;
  EXPECT_TRUE(anyTurningRadius);
}

TEST(MprimFormatData, FormatReproducesEveryFileText) {
  const std::string dir = dataPath("sbpl/mprim");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  for (const std::string& file : mprimFiles(dir)) {
    SCOPED_TRACE(file);
    const auto text = core::readFile(file);
    ASSERT_TRUE(text) << text.error().message;
    const auto set = parseMprim(*text, file);
    ASSERT_TRUE(set) << set.error().message;
    const std::string formatted = formatMprim(*set);
    EXPECT_EQ(normalized(formatted), normalized(*text));
  }
}

TEST(MprimFormatData, RoundTripGivesIdenticalPrimitives) {
  const std::string dir = dataPath("sbpl/mprim");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  for (const std::string& file : mprimFiles(dir)) {
    SCOPED_TRACE(file);
    const auto set = readMprimFile(file);
    ASSERT_TRUE(set) << set.error().message;
    const auto again = parseMprim(formatMprim(**set), "again.mprim");
    ASSERT_TRUE(again) << again.error().message;
    expectSamePrimitives(**set, *again, 1e-4);
    EXPECT_EQ((*set)->headings(), again->headings());
  }
}

TEST(MprimFormatData, ConvertsToNav2AndBack) {
  const std::string dir = dataPath("sbpl/mprim");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  for (const std::string& file : mprimFiles(dir)) {
    SCOPED_TRACE(file);
    const auto set = readMprimFile(file);
    ASSERT_TRUE(set) << set.error().message;
    const auto nav2 = parseNav2Lattice(formatNav2Lattice(**set), "converted.json");
    ASSERT_TRUE(nav2) << nav2.error().message;
    // Nav2 has no cost multiplier; compare the geometry.
    ASSERT_EQ(nav2->size(), (*set)->size());
    for (std::size_t i = 0; i < nav2->size(); ++i) {
      const MotionPrimitive& p = (*set)->all()[i];
      const MotionPrimitive& q = nav2->all()[i];
      EXPECT_EQ(p.id, q.id);
      EXPECT_EQ(p.dx, q.dx);
      EXPECT_EQ(p.dy, q.dy);
      EXPECT_EQ(p.endHeading, q.endHeading);
      EXPECT_NEAR(p.length_m, q.length_m, 1e-3);
      ASSERT_EQ(p.poses.size(), q.poses.size());
      EXPECT_NEAR(p.poses.back().x, q.poses.back().x, 1e-12);
    }
  }
}

}  // namespace
}  // namespace latnav::primitives
