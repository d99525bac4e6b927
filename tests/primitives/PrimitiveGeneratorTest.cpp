#include "latnav/primitives/PrimitiveGenerator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "latnav/primitives/Feasibility.hpp"

namespace latnav::primitives {
namespace {

using core::angleDistance;
using core::normalizeAngle;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

//! Signed bin difference end - start in (-n/2, n/2].
int binOffset(const MotionPrimitiveSet& set, const MotionPrimitive& p) {
  const int n = set.headingCount();
  int d = (p.endHeading - p.startHeading) % n;
  if (d < 0) d += n;
  return d > n / 2 ? d - n : d;
}

//! Largest |dtheta| / ds over the moving segments of a pose sequence [1/m].
double maxCurvature(const std::vector<core::Pose2>& poses) {
  double worst = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double ds = std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
    if (ds < 1e-9) continue;
    worst = std::max(worst, std::fabs(normalizeAngle(poses[i].theta - poses[i - 1].theta)) / ds);
  }
  return worst;
}

struct Config {
  DriveModel model;
  int headingCount;
  bool gridAligned;
};

std::vector<Config> allConfigs() {
  std::vector<Config> configs;
  for (DriveModel m : {DriveModel::Differential, DriveModel::DifferentialNoTurnInPlace, DriveModel::CarForward,
                       DriveModel::ReedsShepp}) {
    configs.push_back({m, 8, true});
    configs.push_back({m, 16, true});
    configs.push_back({m, 16, false});
  }
  return configs;
}

GeneratorParams paramsFor(const Config& c) {
  GeneratorParams p;
  p.model = c.model;
  p.headingCount = c.headingCount;
  p.gridAlignedHeadings = c.gridAligned;
  return p;
}

//! The limits each model's set is meant for, spelled out rather than taken from vehicleLimitsFor.
VehicleLimits limitsFor(const GeneratorParams& p) {
  VehicleLimits limits;
  limits.minTurningRadius_m = p.turningRadius_m;
  limits.reverseAllowed = p.model != DriveModel::CarForward;
  limits.turnInPlaceAllowed = p.model == DriveModel::Differential;
  limits.sidewaysAllowed = false;
  return limits;
}

class PrimitiveGeneratorModelTest : public ::testing::TestWithParam<Config> {
 protected:
  void SetUp() override {
    params_ = paramsFor(GetParam());
    auto set = generatePrimitives(params_);
    ASSERT_TRUE(set) << set.error().message;
    set_ = std::make_shared<MotionPrimitiveSet>(std::move(*set));
  }
  double headingTolerance() const { return params_.gridAlignedHeadings ? 1e-9 : params_.uniformEndTolerance_rad; }
  //! A straight along a uniform heading that is not a lattice direction: its yaw is the travelled direction.
  bool isApproximateStraight(const MotionPrimitive& p) const {
    return !params_.gridAlignedHeadings && p.turn_rad == 0.0 && (p.dx != 0 || p.dy != 0);
  }

  GeneratorParams params_;
  std::shared_ptr<MotionPrimitiveSet> set_;
};

TEST_P(PrimitiveGeneratorModelTest, SetValidatesAndCarriesMetadata) {
  core::Status ok = set_->validate(params_.gridAlignedHeadings ? 1e-6 : params_.uniformEndTolerance_rad);
  EXPECT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(set_->headingCount(), params_.headingCount);
  const HeadingSet expected = params_.gridAlignedHeadings ? HeadingSet::gridAligned(params_.headingCount).value()
                                                           : HeadingSet::uniform(params_.headingCount);
  EXPECT_TRUE(set_->headings() == expected);
  ASSERT_TRUE(set_->minTurningRadius_m.has_value());
  EXPECT_DOUBLE_EQ(*set_->minTurningRadius_m, params_.turningRadius_m);
  const bool diff = params_.model == DriveModel::Differential || params_.model == DriveModel::DifferentialNoTurnInPlace;
  EXPECT_EQ(set_->motionModel, diff ? "diff" : "ackermann");
  for (int h = 0; h < set_->headingCount(); ++h) {
    const auto prims = set_->primitivesFrom(h);
    for (std::size_t i = 0; i < prims.size(); ++i) EXPECT_EQ(prims[i].id, static_cast<int>(i)) << "heading " << h;
  }
}

TEST_P(PrimitiveGeneratorModelTest, EveryHeadingHasStraightsAndAdjacentTurns) {
  for (int h = 0; h < set_->headingCount(); ++h) {
    int straights = 0;
    bool left = false, right = false;
    for (const MotionPrimitive& p : set_->primitivesFrom(h)) {
      if (p.kind == PrimitiveKind::Straight) {
        ++straights;
        EXPECT_EQ(p.endHeading, h);
        // Along the heading: exactly for lattice directions, within the tolerance otherwise.
        EXPECT_LE(angleDistance(std::atan2(p.dy, p.dx), set_->headings().angle(h)), headingTolerance() + 1e-12);
      }
      if (p.kind == PrimitiveKind::Turn && binOffset(*set_, p) == 1) left = true;
      if (p.kind == PrimitiveKind::Turn && binOffset(*set_, p) == -1) right = true;
    }
    EXPECT_GE(straights, 2) << "heading " << h << ": a short and a longer straight";
    EXPECT_TRUE(left) << "heading " << h << " has no +1 turn";
    EXPECT_TRUE(right) << "heading " << h << " has no -1 turn";
  }
}

TEST_P(PrimitiveGeneratorModelTest, StartAndEndPosesAreExactlyOnTheLattice) {
  const double res = set_->resolution();
  for (const MotionPrimitive& p : set_->all()) {
    SCOPED_TRACE("primitive " + std::to_string(p.id) + " from heading " + std::to_string(p.startHeading));
    ASSERT_GE(p.poses.size(), 2u);
    const core::Pose2& first = p.poses.front();
    const core::Pose2& last = p.poses.back();
    EXPECT_EQ(first.x, 0.0);
    EXPECT_EQ(first.y, 0.0);
    EXPECT_NEAR(last.x, p.dx * res, 1e-9);
    EXPECT_NEAR(last.y, p.dy * res, 1e-9);
    if (isApproximateStraight(p)) {
      const double travelled = std::atan2(p.dy, p.dx) + (p.kind == PrimitiveKind::Reverse ? core::kPi : 0.0);
      for (const core::Pose2& q : p.poses) EXPECT_NEAR(angleDistance(q.theta, travelled), 0.0, 1e-9);
      EXPECT_LE(angleDistance(last.theta, set_->headings().angle(p.endHeading)), params_.uniformEndTolerance_rad);
    } else {
      EXPECT_NEAR(angleDistance(first.theta, set_->headings().angle(p.startHeading)), 0.0, 1e-12);
      EXPECT_NEAR(angleDistance(last.theta, set_->headings().angle(p.endHeading)), 0.0, 1e-9);
    }
  }
}

TEST_P(PrimitiveGeneratorModelTest, TurnsAreSimpleCurvesNoTighterThanTheTurningRadius) {
  const double radius = params_.turningRadius_m;
  for (const MotionPrimitive& p : set_->all()) {
    SCOPED_TRACE("primitive " + std::to_string(p.id) + " from heading " + std::to_string(p.startHeading));
    if (p.kind == PrimitiveKind::TurnInPlace || p.turn_rad == 0.0) continue;
    // Curvature of the sampled poses; chords make it exceed 1/r by ~dtheta^2/24.
    EXPECT_LE(maxCurvature(p.poses), (1.0 / radius) * (1 + 1e-3));
    EXPECT_GE(p.turningRadius_m, radius * (1 - 1e-9));
    // No loops: the heading changes by exactly the bin difference.
    const double binChange = angleDistance(set_->headings().angle(p.endHeading), set_->headings().angle(p.startHeading));
    EXPECT_NEAR(p.turn_rad, binChange, 1e-9);
  }
}

TEST_P(PrimitiveGeneratorModelTest, LengthsAndPoseSpacingStayWithinLimits) {
  const double maxLength = effectiveMaxLength(params_);
  const double spacing = effectivePoseSpacing(params_);
  EXPECT_DOUBLE_EQ(maxLength, 3.0);  // defaults: 3 turning radii
  EXPECT_DOUBLE_EQ(spacing, 0.025);
  for (const MotionPrimitive& p : set_->all()) {
    EXPECT_LE(p.length_m, maxLength + 1e-9);
    for (std::size_t i = 1; i < p.poses.size(); ++i)
      EXPECT_LE(std::hypot(p.poses[i].x - p.poses[i - 1].x, p.poses[i].y - p.poses[i - 1].y), spacing + 1e-9);
  }
}

TEST_P(PrimitiveGeneratorModelTest, PassesFeasibilityWithMatchingLimits) {
  const VehicleLimits limits = limitsFor(params_);
  const FeasibilityReport report = checkPrimitiveSet(*set_, limits);
  EXPECT_TRUE(report.feasible()) << report.summary();
  const VehicleLimits derived = vehicleLimitsFor(params_);
  EXPECT_EQ(derived.minTurningRadius_m, limits.minTurningRadius_m);
  EXPECT_EQ(derived.reverseAllowed, limits.reverseAllowed);
  EXPECT_EQ(derived.turnInPlaceAllowed, limits.turnInPlaceAllowed);
  EXPECT_EQ(derived.sidewaysAllowed, limits.sidewaysAllowed);
}

TEST_P(PrimitiveGeneratorModelTest, KindsMatchTheDriveModel) {
  for (int h = 0; h < set_->headingCount(); ++h) {
    std::map<PrimitiveKind, int> kinds;
    std::set<int> reverseOffsets;
    for (const MotionPrimitive& p : set_->primitivesFrom(h)) {
      ++kinds[p.kind];
      if (p.kind == PrimitiveKind::TurnInPlace) {
        EXPECT_EQ(p.dx, 0);
        EXPECT_EQ(p.dy, 0);
        EXPECT_EQ(p.length_m, 0.0);
        EXPECT_EQ(std::abs(binOffset(*set_, p)), 1);
        EXPECT_EQ(p.costMultiplier, params_.turnInPlaceCostMultiplier);
      }
      if (p.kind == PrimitiveKind::Reverse) {
        reverseOffsets.insert(binOffset(*set_, p));
        EXPECT_EQ(p.costMultiplier, params_.reverseCostMultiplier * (p.turn_rad > 0 ? params_.turnCostMultiplier : 1.0));
      }
      if (p.kind == PrimitiveKind::Turn) {
        EXPECT_EQ(p.costMultiplier, params_.turnCostMultiplier);
      }
      if (p.kind == PrimitiveKind::Straight) {
        EXPECT_EQ(p.costMultiplier, 1.0);
      }
      EXPECT_NE(p.kind, PrimitiveKind::Sideways);
    }
    switch (params_.model) {
      case DriveModel::CarForward:
        EXPECT_EQ(kinds[PrimitiveKind::Reverse], 0);
        EXPECT_EQ(kinds[PrimitiveKind::TurnInPlace], 0);
        break;
      case DriveModel::Differential:
        EXPECT_EQ(kinds[PrimitiveKind::TurnInPlace], 2);
        EXPECT_EQ(reverseOffsets, std::set<int>{0});
        break;
      case DriveModel::DifferentialNoTurnInPlace:
        EXPECT_EQ(kinds[PrimitiveKind::TurnInPlace], 0);
        EXPECT_EQ(reverseOffsets, std::set<int>{0});
        break;
      case DriveModel::ReedsShepp:
        EXPECT_EQ(kinds[PrimitiveKind::TurnInPlace], 0);
        EXPECT_TRUE(reverseOffsets.count(0) && reverseOffsets.count(1) && reverseOffsets.count(-1))
            << "heading " << h << ": backward straight and backward +-1 turns";
        // One backward counterpart per forward straight-short and turn.
        EXPECT_EQ(kinds[PrimitiveKind::Reverse], kinds[PrimitiveKind::Turn] + 1);
        break;
    }
  }
}

std::string configName(const ::testing::TestParamInfo<Config>& info) {
  return std::string(toString(info.param.model)) + "_" + std::to_string(info.param.headingCount) +
         (info.param.gridAligned ? "_grid" : "_uniform");
}

INSTANTIATE_TEST_SUITE_P(PrimitiveGenerator, PrimitiveGeneratorModelTest, ::testing::ValuesIn(allConfigs()), configName);

TEST(PrimitiveGeneratorTest, DifferentialSixteenGridAlignedLayout) {
  GeneratorParams params;  // defaults: diff, 16 grid-aligned headings, 0.05 m, radius 1 m
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->size(), 16u * 9u);
  const auto h0 = set->primitivesFrom(0);
  ASSERT_EQ(h0.size(), 9u);
  // Short straight: one cell; the longer one a multiple of it.
  EXPECT_EQ(h0[0].kind, PrimitiveKind::Straight);
  EXPECT_EQ(h0[0].dx, 1);
  EXPECT_EQ(h0[0].dy, 0);
  EXPECT_EQ(h0[1].kind, PrimitiveKind::Straight);
  EXPECT_GE(h0[1].dx, 2);
  EXPECT_EQ(h0[1].dy, 0);
  // +-1 and +-2 turns mirror each other.
  EXPECT_EQ(h0[2].endHeading, 1);
  EXPECT_EQ(h0[3].endHeading, 15);
  EXPECT_EQ(h0[4].endHeading, 2);
  EXPECT_EQ(h0[5].endHeading, 14);
  for (int i : {2, 4}) {
    EXPECT_EQ(h0[static_cast<std::size_t>(i)].dx, h0[static_cast<std::size_t>(i) + 1].dx);
    EXPECT_EQ(h0[static_cast<std::size_t>(i)].dy, -h0[static_cast<std::size_t>(i) + 1].dy);
    EXPECT_GT(h0[static_cast<std::size_t>(i)].dy, 0);
  }
  EXPECT_EQ(h0[6].kind, PrimitiveKind::TurnInPlace);
  EXPECT_EQ(h0[7].kind, PrimitiveKind::TurnInPlace);
  EXPECT_EQ(h0[8].kind, PrimitiveKind::Reverse);
  EXPECT_EQ(h0[8].dx, -1);
  EXPECT_EQ(h0[8].dy, 0);
  // The other short steps of the 16 grid-aligned headings.
  EXPECT_EQ(set->primitivesFrom(1)[0].dx, 2);
  EXPECT_EQ(set->primitivesFrom(1)[0].dy, 1);
  EXPECT_EQ(set->primitivesFrom(2)[0].dx, 1);
  EXPECT_EQ(set->primitivesFrom(2)[0].dy, 1);
  EXPECT_EQ(set->primitivesFrom(3)[0].dx, 1);
  EXPECT_EQ(set->primitivesFrom(3)[0].dy, 2);
}

TEST(PrimitiveGeneratorTest, GridAlignedSetIsSymmetricUnderQuarterTurns) {
  auto set = generatePrimitives(GeneratorParams{});
  ASSERT_TRUE(set) << set.error().message;
  for (int h = 0; h < 16; ++h) {
    const auto a = set->primitivesFrom(h);
    const auto b = set->primitivesFrom(h + 4);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(b[i].dx, -a[i].dy) << "heading " << h << " primitive " << i;
      EXPECT_EQ(b[i].dy, a[i].dx) << "heading " << h << " primitive " << i;
      EXPECT_EQ(b[i].endHeading, (a[i].endHeading + 4) % 16);
      EXPECT_NEAR(b[i].length_m, a[i].length_m, 1e-9);
    }
  }
}

TEST(PrimitiveGeneratorTest, TurnsPreferASingleArcPlusStraight) {
  auto set = generatePrimitives(GeneratorParams{});
  ASSERT_TRUE(set) << set.error().message;
  for (const MotionPrimitive& p : set->all()) {
    if (p.kind != PrimitiveKind::Turn) continue;
    // One arc: the curved segments are contiguous and the curve's arc length is r * |delta|.
    EXPECT_NEAR(p.nav2ArcLength_m, p.turningRadius_m * p.turn_rad, 1e-9);
    EXPECT_NEAR(p.nav2ArcLength_m + p.nav2StraightLength_m, p.length_m, 0.01 * p.length_m);
    EXPECT_EQ(p.nav2LeftTurn, binOffset(*set, p) > 0);
  }
}

TEST(PrimitiveGeneratorTest, FallsBackToTwoArcDubinsAtTheMinimumRadius) {
  // A coarse lattice: a single arc to (2, 1) needs r = 2.41 m and 2.31 m of length; within 2.3 m only
  // the shortest OMPL Dubins path at 0.3 m (arc, straight, arc) fits.
  GeneratorParams params;
  params.resolution_m = 1.0;
  params.turningRadius_m = 0.3;
  params.maxLength_m = 2.3;
  params.headingCount = 8;
  params.model = DriveModel::CarForward;
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  const auto h0 = set->primitivesFrom(0);
  ASSERT_GE(h0.size(), 4u);
  for (std::size_t i : {2u, 3u}) {
    EXPECT_EQ(h0[i].kind, PrimitiveKind::Turn);
    EXPECT_EQ(h0[i].dx, 2);
    EXPECT_EQ(std::abs(h0[i].dy), 1);
    EXPECT_DOUBLE_EQ(h0[i].turningRadius_m, 0.3);
    EXPECT_NEAR(h0[i].turn_rad, core::kPi / 4, 1e-9);
    EXPECT_LE(h0[i].length_m, 2.3);
    EXPECT_LE(maxCurvature(h0[i].poses), (1 / 0.3) * 1.01);  // coarse samples: chord error
    // Curved at both ends, straight in the middle.
    const auto& q = h0[i].poses;
    EXPECT_GT(angleDistance(q[1].theta, q[0].theta), 1e-6);
    EXPECT_GT(angleDistance(q[q.size() - 1].theta, q[q.size() - 2].theta), 1e-6);
  }
  EXPECT_TRUE(checkPrimitiveSet(*set, vehicleLimitsFor(params)).feasible());
}

TEST(PrimitiveGeneratorTest, UniformHeadingStraightsCarryTheTravelledDirection) {
  GeneratorParams params;
  params.gridAlignedHeadings = false;  // 22.5 degree steps
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  const MotionPrimitive& s = set->primitivesFrom(1)[0];
  EXPECT_EQ(s.kind, PrimitiveKind::Straight);
  EXPECT_EQ(s.dx, 2);
  EXPECT_EQ(s.dy, 1);
  EXPECT_EQ(s.endHeading, 1);
  for (const core::Pose2& q : s.poses) EXPECT_DOUBLE_EQ(q.theta, std::atan2(1.0, 2.0));
  // 0.0709 rad from 22.5 degrees: validates with the documented tolerance, not with a tight one.
  EXPECT_TRUE(set->validate(params.uniformEndTolerance_rad));
  EXPECT_FALSE(set->validate(0.05));
  // Turns still start and end on the exact bin angles.
  const MotionPrimitive& t = set->primitivesFrom(1)[2];
  EXPECT_EQ(t.kind, PrimitiveKind::Turn);
  EXPECT_DOUBLE_EQ(t.poses.front().theta, core::kPi / 8);
  EXPECT_DOUBLE_EQ(t.poses.back().theta, set->headings().angle(t.endHeading));
}

TEST(PrimitiveGeneratorTest, ReverseTurnsMirrorTheOppositeHeading) {
  GeneratorParams params;
  params.model = DriveModel::ReedsShepp;
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  // Heading 0's backward turns are heading 8's forward turns, same cells, yaw turned around.
  std::vector<const MotionPrimitive*> forward8, backward0;
  for (const auto& p : set->primitivesFrom(8))
    if (p.kind == PrimitiveKind::Turn) forward8.push_back(&p);
  for (const auto& p : set->primitivesFrom(0))
    if (p.kind == PrimitiveKind::Reverse && p.turn_rad > 0) backward0.push_back(&p);
  ASSERT_EQ(forward8.size(), backward0.size());
  ASSERT_FALSE(forward8.empty());
  for (std::size_t i = 0; i < forward8.size(); ++i) {
    const MotionPrimitive& f = *forward8[i];
    const MotionPrimitive& b = *backward0[i];
    EXPECT_EQ(b.dx, f.dx);
    EXPECT_EQ(b.dy, f.dy);
    EXPECT_EQ(b.endHeading, (f.endHeading + 8) % 16);
    ASSERT_EQ(b.poses.size(), f.poses.size());
    for (std::size_t k = 0; k < b.poses.size(); ++k) {
      EXPECT_NEAR(b.poses[k].x, f.poses[k].x, 1e-9);
      EXPECT_NEAR(b.poses[k].y, f.poses[k].y, 1e-9);
      EXPECT_NEAR(angleDistance(b.poses[k].theta, f.poses[k].theta + core::kPi), 0.0, 1e-9);
    }
  }
  // Forward-only limits flag exactly the reverse primitives.
  VehicleLimits forwardOnly = vehicleLimitsFor(params);
  forwardOnly.reverseAllowed = false;
  const FeasibilityReport report = checkPrimitiveSet(*set, forwardOnly);
  std::size_t reverseCount = 0;
  for (const auto& p : set->all()) reverseCount += p.kind == PrimitiveKind::Reverse;
  ASSERT_EQ(report.violations.size(), reverseCount) << report.summary();
  for (const auto& v : report.violations) {
    EXPECT_EQ(v.type, FeasibilityViolation::Type::Reverse);
    EXPECT_EQ(set->primitivesFrom(v.startHeading)[static_cast<std::size_t>(v.primitiveId)].kind, PrimitiveKind::Reverse);
  }
}

TEST(PrimitiveGeneratorTest, TurnInPlaceIsFeasibleOnlyWhenAllowed) {
  GeneratorParams params;  // Differential
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  VehicleLimits limits = vehicleLimitsFor(params);
  EXPECT_TRUE(checkPrimitiveSet(*set, limits).feasible());
  limits.turnInPlaceAllowed = false;
  const FeasibilityReport report = checkPrimitiveSet(*set, limits);
  ASSERT_EQ(report.violations.size(), 2u * 16u) << report.summary();
  for (const auto& v : report.violations) {
    EXPECT_EQ(v.type, FeasibilityViolation::Type::TurnInPlace);
    const MotionPrimitive& p = set->primitivesFrom(v.startHeading)[static_cast<std::size_t>(v.primitiveId)];
    EXPECT_EQ(p.kind, PrimitiveKind::TurnInPlace);
    EXPECT_TRUE(contains(v.message, "primitive " + std::to_string(p.id) + " (start heading " +
                                        std::to_string(p.startHeading)))
        << v.message;
  }
}

TEST(PrimitiveGeneratorTest, CarLimitFlagsTheTurnsOfATighterSetAsCurvature) {
  GeneratorParams params;
  params.model = DriveModel::CarForward;
  params.turningRadius_m = 0.5;
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  VehicleLimits car;
  car.minTurningRadius_m = 2.0;
  car.reverseAllowed = false;
  car.turnInPlaceAllowed = false;
  const FeasibilityReport report = checkPrimitiveSet(*set, car);
  std::set<std::pair<int, int>> flagged;
  for (const auto& v : report.violations) {
    EXPECT_EQ(v.type, FeasibilityViolation::Type::Curvature) << v.message;
    EXPECT_NEAR(v.limit, 0.5, 1e-12);
    EXPECT_GT(v.value, 0.5 * 1.05);
    EXPECT_TRUE(contains(v.message, "primitive " + std::to_string(v.primitiveId) + " (start heading " +
                                        std::to_string(v.startHeading)))
        << v.message;
    flagged.insert({v.startHeading, v.primitiveId});
  }
  std::set<std::pair<int, int>> turns;
  for (const auto& p : set->all())
    if (p.kind == PrimitiveKind::Turn) turns.insert({p.startHeading, p.id});
  EXPECT_EQ(flagged, turns);
  EXPECT_TRUE(contains(report.summary(), "curvature " + std::to_string(turns.size()))) << report.summary();
}

TEST(PrimitiveGeneratorTest, CostMultipliersAndPoseSpacingAreApplied) {
  GeneratorParams params;
  params.model = DriveModel::ReedsShepp;
  params.turnCostMultiplier = 3;
  params.reverseCostMultiplier = 5;
  params.poseSpacing_m = 0.01;
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  for (const auto& p : set->all()) {
    if (p.kind == PrimitiveKind::Turn) {
      EXPECT_EQ(p.costMultiplier, 3);
    }
    if (p.kind == PrimitiveKind::Reverse) {
      EXPECT_EQ(p.costMultiplier, p.turn_rad > 0 ? 15 : 5);
    }
    for (std::size_t i = 1; i < p.poses.size(); ++i)
      EXPECT_LE(std::hypot(p.poses[i].x - p.poses[i - 1].x, p.poses[i].y - p.poses[i - 1].y), 0.01 + 1e-9);
  }
  params.model = DriveModel::Differential;
  params.turnInPlaceCostMultiplier = 4;
  auto diff = generatePrimitives(params);
  ASSERT_TRUE(diff) << diff.error().message;
  for (const auto& p : diff->all())
    if (p.kind == PrimitiveKind::TurnInPlace) {
      EXPECT_EQ(p.costMultiplier, 4);
    }
}

TEST(PrimitiveGeneratorTest, MaxLengthCapsEveryPrimitive) {
  GeneratorParams params;
  params.maxLength_m = 0.7;
  auto set = generatePrimitives(params);
  ASSERT_TRUE(set) << set.error().message;
  for (const auto& p : set->all()) EXPECT_LE(p.length_m, 0.7 + 1e-9);
  // +-2 turns (0.83 m from heading 0) no longer fit; +-1 turns do.
  for (const auto& p : set->primitivesFrom(0)) EXPECT_LE(std::abs(binOffset(*set, p)), 1);
}

TEST(PrimitiveGeneratorTest, NoValidTurnIsAnErrorNamingHeadingRadiusAndMaxLength) {
  GeneratorParams params;
  params.maxLength_m = 0.3;  // a 26.6 degree turn at 1 m needs at least 0.46 m
  auto set = generatePrimitives(params);
  ASSERT_FALSE(set);
  const std::string& m = set.error().message;
  EXPECT_TRUE(contains(m, "heading 0")) << m;
  EXPECT_TRUE(contains(m, "heading 1")) << m;
  EXPECT_TRUE(contains(m, "turningRadius_m 1")) << m;
  EXPECT_TRUE(contains(m, "maxLength_m 0.3")) << m;
}

TEST(PrimitiveGeneratorTest, BadParamsNameTheField) {
  struct Case {
    std::function<void(GeneratorParams&)> change;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](GeneratorParams& p) { p.resolution_m = 0; }, "resolution_m: expected > 0, got 0"},
      {[](GeneratorParams& p) { p.headingCount = 12; },
       "headingCount: expected a positive multiple of 8 for grid-aligned headings, got 12"},
      {[](GeneratorParams& p) {
         p.gridAlignedHeadings = false;
         p.headingCount = 7;
       },
       "headingCount: expected an even number >= 4 for uniform headings, got 7"},
      {[](GeneratorParams& p) {
         p.gridAlignedHeadings = false;
         p.uniformEndTolerance_rad = 0.5;
       },
       "uniformEndTolerance_rad: expected in (0, pi / headingCount = 0.19635], got 0.5"},
      {[](GeneratorParams& p) { p.turningRadius_m = -1; }, "turningRadius_m: expected > 0, got -1"},
      {[](GeneratorParams& p) { p.turningRadius_m = std::nan(""); }, "turningRadius_m: expected > 0, got nan"},
      {[](GeneratorParams& p) { p.maxLength_m = -2; }, "maxLength_m: expected 0 (automatic) or >= resolution_m (0.05), got -2"},
      {[](GeneratorParams& p) { p.maxLength_m = 0.01; }, "maxLength_m: expected 0 (automatic) or >= resolution_m (0.05), got 0.01"},
      {[](GeneratorParams& p) { p.poseSpacing_m = -0.1; }, "poseSpacing_m: expected 0 (automatic: resolution_m / 2) or > 0, got -0.1"},
      {[](GeneratorParams& p) { p.turnInPlaceCostMultiplier = 0; }, "turnInPlaceCostMultiplier: expected > 0, got 0"},
      {[](GeneratorParams& p) { p.reverseCostMultiplier = -1; }, "reverseCostMultiplier: expected > 0, got -1"},
      {[](GeneratorParams& p) { p.turnCostMultiplier = 0; }, "turnCostMultiplier: expected > 0, got 0"},
      {[](GeneratorParams& p) { p.model = static_cast<DriveModel>(9); },
       "model: expected one of diff, diff_no_turn_in_place, car, reeds_shepp, got 9"},
  };
  EXPECT_TRUE(validate(GeneratorParams{}));
  for (const Case& c : cases) {
    GeneratorParams params;
    c.change(params);
    core::Status ok = validate(params);
    ASSERT_FALSE(ok) << c.message;
    EXPECT_EQ(ok.error().message, c.message);
    auto set = generatePrimitives(params);
    ASSERT_FALSE(set);
    EXPECT_EQ(set.error().message, c.message);
  }
}

TEST(PrimitiveGeneratorTest, DriveModelNamesRoundTrip) {
  for (DriveModel m : {DriveModel::Differential, DriveModel::DifferentialNoTurnInPlace, DriveModel::CarForward,
                       DriveModel::ReedsShepp}) {
    auto parsed = parseDriveModel(toString(m));
    ASSERT_TRUE(parsed) << toString(m);
    EXPECT_EQ(*parsed, m);
  }
  EXPECT_STREQ(toString(DriveModel::DifferentialNoTurnInPlace), "diff_no_turn_in_place");
  auto bad = parseDriveModel("tank");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "unknown drive model 'tank': expected one of diff, diff_no_turn_in_place, car, reeds_shepp");
}

}  // namespace
}  // namespace latnav::primitives
