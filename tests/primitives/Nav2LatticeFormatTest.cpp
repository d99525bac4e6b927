#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace latnav::primitives {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& sub) {
  const char* root = std::getenv("LATNAV_DATA");
  if (root == nullptr || *root == '\0') return {};
  return (fs::path(root) / sub).string();
}

constexpr const char* kNoData =
    "LATNAV_DATA is unset: set it to the shared data folder (e.g. /work/shared/data) to run the tests on real files";

// A small valid lattice: 4 uniform headings at 0.1 m, one primitive per line so that tests can
// break one by replacing a unique piece of text. Heading 3 uses yaw in (-pi, pi].
constexpr const char* kSynthetic = R"({
  "version": 1.0,
  "date_generated": "2024-01-01",
  "lattice_metadata": {
    "motion_model": "diff",
    "turning_radius": 0.5,
    "grid_resolution": 0.1,
    "stopping_threshold": 5,
    "num_of_headings": 4,
    "trajectory_distinctness_ratio": 0.9,
    "heading_angles": [0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469],
    "number_of_trajectories": 5
  },
  "primitives": [
    {"trajectory_id": 0, "start_angle_index": 0, "end_angle_index": 0, "left_turn": false, "trajectory_radius": 0.0, "trajectory_length": 0.2, "arc_length": 0.0, "straight_length": 0.2, "poses": [[0.1, 0.0, 0.0], [0.2, 0.0, 0.0]]},
    {"trajectory_id": 1, "start_angle_index": 0, "end_angle_index": 3, "left_turn": false, "trajectory_radius": 0.0, "trajectory_length": 0.0, "arc_length": 0.0, "straight_length": 0.0, "poses": [[0.0, 0.0, 0.0], [0.0, 0.0, -0.7853981633974483], [0.0, 0.0, -1.5707963267948966]]},
    {"trajectory_id": 2, "start_angle_index": 1, "end_angle_index": 1, "left_turn": true, "trajectory_radius": 0.0, "trajectory_length": 0.1, "arc_length": 0.0, "straight_length": 0.1, "poses": [[0.0, 0.05, 1.5707963267948966], [0.0, 0.1, 1.5707963267948966]]},
    {"trajectory_id": 3, "start_angle_index": 2, "end_angle_index": 2, "left_turn": true, "trajectory_radius": 0.0, "trajectory_length": 0.1, "arc_length": 0.0, "straight_length": 0.1, "poses": [[-0.05, 0.0, 3.141592653589793], [-0.1, 0.0, 3.141592653589793]]},
    {"trajectory_id": 4, "start_angle_index": 3, "end_angle_index": 3, "left_turn": true, "trajectory_radius": 0.0, "trajectory_length": 0.1, "arc_length": 0.0, "straight_length": 0.1, "poses": [[0.0, -0.05, -1.5707963267948966], [0.0, -0.1, -1.5707963267948966]]}
  ]
}
)";

//! kSynthetic with the one occurrence of `from` replaced by `to`.
std::string with(const std::string& from, const std::string& to) {
  std::string text = kSynthetic;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the synthetic JSON";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "test bug: '" << from << "' is not unique";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string errorOf(const std::string& text) {
  const core::Expected<MotionPrimitiveSet> set = parseNav2Lattice(text, "synthetic.json");
  return set ? std::string("<parsed without error>") : set.error().message;
}

void expectContains(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "message: " << message << "\nlacks: " << part;
}

void expectSamePrimitives(const MotionPrimitiveSet& a, const MotionPrimitiveSet& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.headings(), b.headings());
  EXPECT_DOUBLE_EQ(a.resolution(), b.resolution());
  EXPECT_EQ(a.motionModel, b.motionModel);
  EXPECT_EQ(a.minTurningRadius_m, b.minTurningRadius_m);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const MotionPrimitive& p = a.all()[i];
    const MotionPrimitive& q = b.all()[i];
    SCOPED_TRACE("trajectory_id " + std::to_string(p.id));
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.startHeading, q.startHeading);
    EXPECT_EQ(p.endHeading, q.endHeading);
    EXPECT_EQ(p.dx, q.dx);
    EXPECT_EQ(p.dy, q.dy);
    EXPECT_EQ(p.turningRadius_m, q.turningRadius_m);
    EXPECT_EQ(p.nav2ArcLength_m, q.nav2ArcLength_m);
    EXPECT_EQ(p.nav2StraightLength_m, q.nav2StraightLength_m);
    EXPECT_EQ(p.nav2LeftTurn, q.nav2LeftTurn);
    EXPECT_DOUBLE_EQ(p.length_m, q.length_m);
    ASSERT_EQ(p.poses.size(), q.poses.size());
    for (std::size_t k = 0; k < p.poses.size(); ++k) {
      EXPECT_EQ(p.poses[k].x, q.poses[k].x);
      EXPECT_EQ(p.poses[k].y, q.poses[k].y);
      EXPECT_EQ(p.poses[k].theta, q.poses[k].theta);
    }
  }
}

// ---------------------------------------------------------------- synthetic, always run

TEST(Nav2LatticeFormat, ParsesSynthetic) {
  const auto set = parseNav2Lattice(kSynthetic, "synthetic.json");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->size(), 5u);
  EXPECT_EQ(set->headingCount(), 4);
  EXPECT_TRUE(set->headings().isUniform());
  EXPECT_DOUBLE_EQ(set->resolution(), 0.1);
  EXPECT_EQ(set->motionModel, "diff");
  ASSERT_TRUE(set->minTurningRadius_m.has_value());
  EXPECT_DOUBLE_EQ(*set->minTurningRadius_m, 0.5);
  EXPECT_EQ(set->source, "synthetic.json");

  const MotionPrimitive& straight = set->primitivesFrom(0)[0];
  ASSERT_EQ(straight.poses.size(), 3u);  // the origin is prepended
  EXPECT_EQ(straight.poses[0].x, 0.0);
  EXPECT_EQ(straight.poses[0].theta, 0.0);
  EXPECT_EQ(straight.dx, 2);
  EXPECT_EQ(straight.dy, 0);
  EXPECT_NEAR(straight.length_m, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(straight.nav2StraightLength_m, 0.2);

  const MotionPrimitive& rotate = set->primitivesFrom(0)[1];
  EXPECT_EQ(rotate.kind, PrimitiveKind::TurnInPlace);
  EXPECT_EQ(rotate.endHeading, 3);

  const MotionPrimitive& north = set->primitivesFrom(1)[0];
  EXPECT_DOUBLE_EQ(north.poses[0].theta, 1.5707963267948966);  // heading_angles[start]
  EXPECT_TRUE(north.nav2LeftTurn);
  EXPECT_EQ(north.dy, 1);
}

TEST(Nav2LatticeFormat, RoundTripSynthetic) {
  const auto set = parseNav2Lattice(kSynthetic, "synthetic.json");
  ASSERT_TRUE(set) << set.error().message;
  const std::string json = formatNav2Lattice(*set);
  EXPECT_NE(json.find(std::string("\"generator\": \"latnav ") + kVersion + "\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"version\": 1.0"), std::string::npos);
  EXPECT_NE(json.find("\"stopping_threshold\": 5"), std::string::npos);
  EXPECT_NE(json.find("\"trajectory_distinctness_ratio\": 0.9"), std::string::npos);
  EXPECT_NE(json.find("\"number_of_trajectories\": 5"), std::string::npos);
  const auto again = parseNav2Lattice(json, "again.json");
  ASSERT_TRUE(again) << again.error().message;
  expectSamePrimitives(*set, *again);
}

TEST(Nav2LatticeFormat, NegativeHeadingTableIsNormalized) {
  const auto set = parseNav2Lattice(with("[0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469]",
                                         "[0.0, 1.5707963267948966, 3.141592653589793, -1.5707963267948966]"),
                                    "negative.json");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_NEAR(set->headings().angle(3), 4.71238898038469, 1e-12);
}

TEST(Nav2LatticeFormat, WritesNonUniformTableAndDerivesMissingNav2Fields) {
  // A set from SBPL: non-uniform headings, no Nav2 fields, no motion model.
  const HeadingSet headings = HeadingSet::gridAligned16();
  std::vector<MotionPrimitive> primitives;
  for (int h = 0; h < 16; ++h) {
    MotionPrimitive p;
    p.id = 0;
    p.startHeading = h;
    p.endHeading = h;
    p.poses = {{0, 0, headings.angle(h)}, {0, 0, headings.angle(h)}};
    computeDerivedFields(p);
    primitives.push_back(p);
  }
  MotionPrimitive left;
  left.id = 1;
  left.startHeading = 0;
  left.endHeading = 1;
  left.dx = 2;
  left.dy = 1;
  left.poses = {{0, 0, 0}, {0.05, 0.02, 0.3}, {0.1, 0.05, headings.angle(1)}};
  computeDerivedFields(left);
  primitives.push_back(left);
  const MotionPrimitiveSet set(0.05, headings, primitives);
  ASSERT_TRUE(set.validate()) << set.validate().error().message;

  const auto back = parseNav2Lattice(formatNav2Lattice(set), "derived.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->headings(), headings);
  EXPECT_EQ(back->motionModel, "ackermann");  // no rotation in place, no sideways motion
  const MotionPrimitive& turn = back->primitivesFrom(0)[1];
  EXPECT_TRUE(turn.nav2LeftTurn);
  EXPECT_DOUBLE_EQ(turn.nav2ArcLength_m, left.length_m);
  EXPECT_EQ(turn.nav2StraightLength_m, 0.0);
}

// ---------------------------------------------------------------- error messages

TEST(Nav2LatticeFormatErrors, LengthContradictsPoses) {
  expectContains(errorOf(with("\"trajectory_length\": 0.2,", "\"trajectory_length\": 0.25,")),
                 {"synthetic.json: primitives[0] (trajectory_id 0, start heading 0): trajectory_length says 0.25 m but "
                  "the poses are 0.2 m long"});
}

TEST(Nav2LatticeFormatErrors, LengthMustIncludeTheSegmentFromTheOrigin) {
  // 0.05 is the length without the first segment (origin -> first pose).
  expectContains(errorOf(with("\"trajectory_id\": 2, \"start_angle_index\": 1, \"end_angle_index\": 1, \"left_turn\": "
                              "true, \"trajectory_radius\": 0.0, \"trajectory_length\": 0.1",
                              "\"trajectory_id\": 2, \"start_angle_index\": 1, \"end_angle_index\": 1, \"left_turn\": "
                              "true, \"trajectory_radius\": 0.0, \"trajectory_length\": 0.05")),
                 {"synthetic.json: primitives[2] (trajectory_id 2, start heading 1): trajectory_length says 0.05 m but "
                  "the poses are 0.1 m long"});
}

TEST(Nav2LatticeFormatErrors, DeepNestingIsRejectedWithItsPosition) {
  // 10^5 levels: nlohmann parses them, but printing the value for the message would overflow the stack.
  std::string text = "{\n  \"lattice_metadata\": " + std::string(100000, '[') + std::string(100000, ']') + "\n}\n";
  EXPECT_EQ(errorOf(text), "synthetic.json:2:86: JSON nested deeper than 64 levels (a Nav2 lattice file nests 4)");
  // Brackets inside strings do not count.
  EXPECT_EQ(errorOf("{\"x\": \"" + std::string(200, '[') + "\"}"),
            "synthetic.json: missing key 'lattice_metadata' at the top level");
}

TEST(Nav2LatticeFormatErrors, LastPoseOffGrid) {
  expectContains(errorOf(with("[0.2, 0.0, 0.0]]", "[0.2, 0.01, 0.0]]")),
                 {"synthetic.json: primitives[0] (trajectory_id 0, start heading 0): last pose (0.2, 0.01) is not on "
                  "the 0.1 m grid: the nearest cell (2, 0) is at (0.2, 0), 0.01 m away"});
}

TEST(Nav2LatticeFormatErrors, PoseNotThreeNumbers) {
  expectContains(errorOf(with("[0.1, 0.0, 0.0]", "[0.1, \"a\", 0.0]")),
                 {"synthetic.json: primitives[0].poses[0]: expected [x, y, yaw] numbers, got [0.1,\"a\",0.0] (array)"});
  expectContains(errorOf(with("[-0.1, 0.0, 3.141592653589793]", "[-0.1, 0.0]")),
                 {"synthetic.json: primitives[3].poses[1]: expected [x, y, yaw] numbers, got [-0.1,0.0] (array)"});
  expectContains(errorOf(with("[0.0, -0.05, -1.5707963267948966]", "7")),
                 {"synthetic.json: primitives[4].poses[0]: expected [x, y, yaw] numbers, got 7 (number)"});
}

TEST(Nav2LatticeFormatErrors, MissingKey) {
  expectContains(errorOf(with("\"trajectory_length\": 0.0, \"arc_length\": 0.0, ", "\"trajectory_length\": 0.0, ")),
                 {"synthetic.json: primitives[1]: missing key 'arc_length'"});
  expectContains(errorOf(with("\"num_of_headings\": 4,", "")),
                 {"synthetic.json: lattice_metadata: missing key 'num_of_headings'"});
}

TEST(Nav2LatticeFormatErrors, WrongTypes) {
  expectContains(errorOf(with("\"grid_resolution\": 0.1", "\"grid_resolution\": \"0.1\"")),
                 {"synthetic.json: lattice_metadata.grid_resolution: expected a number, got \"0.1\" (string)"});
  expectContains(errorOf(with("\"trajectory_id\": 3,", "\"trajectory_id\": 3.5,")),
                 {"synthetic.json: primitives[3].trajectory_id: expected an integer, got 3.5 (number)"});
  expectContains(
      errorOf(with("\"trajectory_id\": 2, \"start_angle_index\": 1, \"end_angle_index\": 1, \"left_turn\": true",
                   "\"trajectory_id\": 2, \"start_angle_index\": 1, \"end_angle_index\": 1, \"left_turn\": 1")),
      {"synthetic.json: primitives[2].left_turn: expected true or false, got 1 (number)"});
  expectContains(errorOf(with("\"motion_model\": \"diff\"", "\"motion_model\": 3")),
                 {"synthetic.json: lattice_metadata.motion_model: expected a string, got 3 (number)"});
  expectContains(errorOf(with("\"primitives\": [", "\"primitives\": {\"a\": 1}, \"x\": [")),
                 {"synthetic.json: primitives: expected an array, got {\"a\":1} (object)"});
}

TEST(Nav2LatticeFormatErrors, CountsDisagree) {
  expectContains(errorOf(with("\"number_of_trajectories\": 5", "\"number_of_trajectories\": 6")),
                 {"synthetic.json: lattice_metadata.number_of_trajectories: says 6 but primitives has 5 entries"});
  expectContains(errorOf(with("\"num_of_headings\": 4", "\"num_of_headings\": 5")),
                 {"synthetic.json: lattice_metadata: num_of_headings is 5 but heading_angles has 4 entries"});
}

TEST(Nav2LatticeFormatErrors, IndexOutOfRange) {
  expectContains(
      errorOf(with("\"trajectory_id\": 4, \"start_angle_index\": 3", "\"trajectory_id\": 4, \"start_angle_index\": 4")),
      {"synthetic.json: primitives[4]: start_angle_index 4 out of range [0, 4)"});
  expectContains(
      errorOf(with("\"start_angle_index\": 2, \"end_angle_index\": 2",
                   "\"start_angle_index\": 2, \"end_angle_index\": -1")),
      {"synthetic.json: primitives[3] (trajectory_id 3, start heading 2): end_angle_index -1 out of range [0, 4)"});
}

TEST(Nav2LatticeFormatErrors, DuplicateTrajectoryIdWithinStartHeading) {
  expectContains(
      errorOf(with("\"trajectory_id\": 1,", "\"trajectory_id\": 0,")),
      {"synthetic.json: primitives[1] (trajectory_id 0, start heading 0): duplicate trajectory_id 0 for start "
       "heading 0 (first at primitives[0])"});
}

TEST(Nav2LatticeFormatErrors, FromValidateNamesTheJsonEntry) {
  // The last yaw 2.0 is 0.43 rad off heading 1: MotionPrimitiveSet::validate() says so.
  expectContains(errorOf(with("[0.0, 0.1, 1.5707963267948966]", "[0.0, 0.1, 2.0]")),
                 {"synthetic.json: primitives[2] (trajectory_id 2, start heading 1): last pose heading expected 1.5708 "
                  "(end bin 1)",
                  "got 2"});
}

TEST(Nav2LatticeFormatErrors, Metadata) {
  expectContains(errorOf(with("\"motion_model\": \"diff\"", "\"motion_model\": \"tank\"")),
                 {"synthetic.json: lattice_metadata.motion_model: expected \"diff\", \"ackermann\" or \"omni\", got "
                  "\"tank\""});
  expectContains(errorOf(with("\"grid_resolution\": 0.1", "\"grid_resolution\": 0")),
                 {"synthetic.json: lattice_metadata.grid_resolution: expected a resolution > 0 [m], got 0"});
  expectContains(errorOf(with("\"turning_radius\": 0.5", "\"turning_radius\": -0.5")),
                 {"synthetic.json: lattice_metadata.turning_radius: expected a radius >= 0 [m], got -0.5"});
  expectContains(errorOf(with("1.5707963267948966, 3.141592653589793, 4.71238898038469]",
                              "3.141592653589793, 1.5707963267948966, 4.71238898038469]")),
                 {"synthetic.json: lattice_metadata.heading_angles[2]: expected headings in increasing order (modulo "
                  "2pi), got 1.5708 after 3.14159"});
  expectContains(errorOf(with("\"heading_angles\": [0.0,", "\"heading_angles\": [null,")),
                 {"synthetic.json: lattice_metadata.heading_angles[0]: expected an angle [rad], got null (null)"});
}

TEST(Nav2LatticeFormatErrors, NotJson) {
  expectContains(errorOf(with("\"version\": 1.0,", "\"version\": 1.0")),
                 {"synthetic.json: invalid JSON: parse error at line 3, column 18: syntax error while parsing object"});
  expectContains(errorOf("[1, 2]"), {"synthetic.json: expected a JSON object at the top level, got [1,2] (array)"});
  expectContains(errorOf(""), {"synthetic.json: invalid JSON:"});
  expectContains(errorOf("{}"), {"synthetic.json: missing key 'lattice_metadata' at the top level"});
}

TEST(Nav2LatticeFormatErrors, ReadMissingFileNamesThePath) {
  const auto set = readNav2LatticeFile("/nonexistent/lattice.json");
  ASSERT_FALSE(set);
  expectContains(set.error().message, {"/nonexistent/lattice.json"});
}

// ---------------------------------------------------------------- Nav2's own files

const char* const kNav2Files[] = {"5cm_1m_turning_radius_diff.json", "5cm_1m_turning_radius_ackermann.json"};

TEST(Nav2LatticeFormatData, EveryFileLoadsAndValidates) {
  const std::string dir = dataPath("primitives/nav2");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const auto set = readPrimitiveFile(entry.path().string());
    ASSERT_TRUE(set) << set.error().message;
    const core::Status valid = (*set)->validate();
    EXPECT_TRUE(valid) << (valid ? "" : valid.error().message);
    for (const MotionPrimitive& p : (*set)->all()) {  // first pose is the origin with the start heading
      ASSERT_GE(p.poses.size(), 2u);
      EXPECT_EQ(p.poses[0].x, 0.0);
      EXPECT_EQ(p.poses[0].y, 0.0);
      EXPECT_EQ(p.poses[0].theta, (*set)->headings().angle(p.startHeading));
    }
    ++count;
  }
  EXPECT_GE(count, 2);
}

TEST(Nav2LatticeFormatData, Counts) {
  const std::string dir = dataPath("primitives/nav2");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  const auto diff = readNav2LatticeFile(dir + "/5cm_1m_turning_radius_diff.json");
  const auto ackermann = readNav2LatticeFile(dir + "/5cm_1m_turning_radius_ackermann.json");
  ASSERT_TRUE(diff) << diff.error().message;
  ASSERT_TRUE(ackermann) << ackermann.error().message;
  EXPECT_EQ((*diff)->size(), 88u);
  EXPECT_EQ((*ackermann)->size(), 56u);
  EXPECT_EQ((*diff)->motionModel, "diff");
  EXPECT_EQ((*ackermann)->motionModel, "ackermann");
  for (const MotionPrimitiveSetPtr& set : {*diff, *ackermann}) {
    EXPECT_EQ(set->headingCount(), 16);
    EXPECT_FALSE(set->headings().isUniform());
    EXPECT_DOUBLE_EQ(set->resolution(), 0.05);
    ASSERT_TRUE(set->minTurningRadius_m.has_value());
    EXPECT_DOUBLE_EQ(*set->minTurningRadius_m, 1.0);
  }
  // trajectory 0: right turn from heading 0 to 14, ending at (0.8, -0.3) m = (16, -6) cells.
  const MotionPrimitive& p0 = (*diff)->all()[0];
  EXPECT_EQ(p0.id, 0);
  EXPECT_EQ(p0.endHeading, 14);
  EXPECT_EQ(p0.dx, 16);
  EXPECT_EQ(p0.dy, -6);
  EXPECT_FALSE(p0.nav2LeftTurn);
  EXPECT_DOUBLE_EQ(p0.turningRadius_m, 1.02426);
  EXPECT_DOUBLE_EQ(p0.nav2ArcLength_m, 0.80445);
  EXPECT_DOUBLE_EQ(p0.nav2StraightLength_m, 0.07574);
  EXPECT_NEAR(p0.length_m, 0.88019, 1e-3);
  EXPECT_EQ(p0.poses.size(), 19u);  // 18 in the file plus the origin
}

TEST(Nav2LatticeFormatData, RoundTripGivesIdenticalPrimitives) {
  const std::string dir = dataPath("primitives/nav2");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  for (const char* name : kNav2Files) {
    SCOPED_TRACE(name);
    const auto set = readNav2LatticeFile(dir + "/" + name);
    ASSERT_TRUE(set) << set.error().message;
    const std::string path = testing::TempDir() + "/latnav_nav2_roundtrip.json";
    const core::Status written = writePrimitiveFile(**set, path);
    ASSERT_TRUE(written) << written.error().message;
    const auto again = readPrimitiveFile(path);
    ASSERT_TRUE(again) << again.error().message;
    expectSamePrimitives(**set, **again);
    fs::remove(path);
  }
}

TEST(Nav2LatticeFormatData, ConvertsToMprimAndBack) {
  const std::string dir = dataPath("primitives/nav2");
  if (dir.empty()) GTEST_SKIP() << kNoData;
  for (const char* name : kNav2Files) {
    SCOPED_TRACE(name);
    const auto set = readNav2LatticeFile(dir + "/" + name);
    ASSERT_TRUE(set) << set.error().message;
    const auto mprim = parseMprim(formatMprim(**set), "converted.mprim");
    ASSERT_TRUE(mprim) << mprim.error().message;
    ASSERT_EQ(mprim->size(), (*set)->size());
    ASSERT_EQ(mprim->headingCount(), 16);
    for (int h = 0; h < 16; ++h) EXPECT_NEAR(mprim->headings().angle(h), (*set)->headings().angle(h), 1e-12);
    ASSERT_TRUE(mprim->minTurningRadius_m.has_value());
    EXPECT_DOUBLE_EQ(*mprim->minTurningRadius_m, 1.0);
    for (std::size_t i = 0; i < mprim->size(); ++i) {
      const MotionPrimitive& p = (*set)->all()[i];
      const MotionPrimitive& q = mprim->all()[i];
      EXPECT_EQ(p.id, q.id);
      EXPECT_EQ(p.endHeading, q.endHeading);
      EXPECT_EQ(p.dx, q.dx);
      EXPECT_EQ(p.dy, q.dy);
      EXPECT_NEAR(p.turningRadius_m, q.turningRadius_m, 5e-5);
      ASSERT_EQ(p.poses.size(), q.poses.size());
      for (std::size_t k = 0; k < p.poses.size(); ++k) {
        EXPECT_NEAR(p.poses[k].x, q.poses[k].x, 5e-5);
        EXPECT_NEAR(p.poses[k].y, q.poses[k].y, 5e-5);
        EXPECT_NEAR(p.poses[k].theta, q.poses[k].theta, 5e-5);
      }
    }
  }
}

}  // namespace
}  // namespace latnav::primitives
