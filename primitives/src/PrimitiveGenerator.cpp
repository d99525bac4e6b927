#include "latnav/primitives/PrimitiveGenerator.hpp"

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <optional>
#include <sstream>
#include <tuple>
#include <vector>

#include "latnav/core/Format.hpp"

namespace latnav::primitives {

namespace {

namespace ob = ompl::base;
using core::kPi;
using core::Pose2;
using Dubins = ob::DubinsStateSpace;
using ReedsShepp = ob::ReedsSheppStateSpace;

//! "Simple curve": the arcs' total heading change equals the bin difference within this [rad].
constexpr double kSimpleCurveTolerance_rad = 1e-3;
//! A lattice step whose direction is this close to a bin angle is exactly along it [rad].
constexpr double kExactDirection_rad = 1e-9;
//! The sampled end of a curve must be this close to its lattice target before it is snapped [m].
constexpr double kEndpointCheck_m = 1e-6;
constexpr double kEndpointCheck_rad = 1e-6;
//! Automatic maxLength_m: this many turning radii, at least this many cells.
constexpr double kAutoMaxLengthRadii = 3.0;
constexpr double kAutoMaxLengthCells = 10.0;
constexpr int kMaxHeadingCount = 1024;
constexpr double kLengthSlack_m = 1e-9;

struct Cell {
  int dx = 0;
  int dy = 0;
};

//! An OMPL SE2 state owned by (and freed through) its space.
class OwnedState {
 public:
  OwnedState(const ob::StateSpace& space, const Pose2& pose) : space_(space), state_(space.allocState()) {
    se2()->setXY(pose.x, pose.y);
    se2()->setYaw(core::normalizeAngle(pose.theta));
  }
  OwnedState(const OwnedState&) = delete;
  OwnedState& operator=(const OwnedState&) = delete;
  ~OwnedState() { space_.freeState(state_); }

  ob::State* get() const { return state_; }
  ob::SE2StateSpace::StateType* se2() const { return state_->as<ob::SE2StateSpace::StateType>(); }
  Pose2 pose() const { return {se2()->getX(), se2()->getY(), core::normalizeAnglePositive(se2()->getYaw())}; }

 private:
  const ob::StateSpace& space_;
  ob::State* state_;
};

int sampleCount(double length_m, double spacing_m) {
  return std::max(1, static_cast<int>(std::ceil(length_m / spacing_m - 1e-9)));
}

//! Poses along a curve of `space` from `start` to the lattice target `end`, sampled with the
//! space's interpolate at <= spacing. The path is passed in (firstTime = false) so OMPL samples
//! exactly this curve: OMPL 1.5's Dubins interpolate may otherwise pick the path from `end` to
//! `start` driven backwards when that one is shorter. Empty when the curve misses `end`.
template <typename Space, typename Path>
std::vector<Pose2> sampleCurve(const Space& space, Path path, double length_m, const Pose2& start, const Pose2& end,
                               double spacing_m) {
  OwnedState from(space, start);
  OwnedState to(space, end);
  OwnedState state(space, start);
  const int steps = sampleCount(length_m, spacing_m);
  std::vector<Pose2> poses;
  poses.reserve(static_cast<std::size_t>(steps) + 1);
  poses.push_back(start);
  bool firstTime = false;
  for (int i = 1; i <= steps; ++i) {
    space.interpolate(from.get(), to.get(), static_cast<double>(i) / steps, firstTime, path, state.get());
    poses.push_back(state.pose());
  }
  const Pose2& last = poses.back();
  if (std::hypot(last.x - end.x, last.y - end.y) > kEndpointCheck_m ||
      core::angleDistance(last.theta, end.theta) > kEndpointCheck_rad)
    return {};
  poses.back() = end;
  return poses;
}

//! A forward Dubins curve ending on a lattice cell.
struct Turn {
  int endHeading = 0;
  Cell cell;
  double radius_m = 0.0;
  Dubins::DubinsPath path;
  double length_m = 0.0;  // along the curve
  std::vector<Pose2> poses;
};

bool isTurnSegment(Dubins::DubinsPathSegmentType t) { return t != Dubins::DUBINS_STRAIGHT; }

double arcLength(const Dubins::DubinsPath& path) {  // normalised by the radius: radians
  double arcs = 0.0;
  for (int i = 0; i < 3; ++i)
    if (isTurnSegment(path.type_[i])) arcs += path.length_[i];
  return arcs;
}

//! Turns one way only (arcs of the other way have zero length) by |delta| in total: no loops.
bool isSimple(const Dubins::DubinsPath& path, double delta) {
  const auto wrongWay = delta > 0 ? Dubins::DUBINS_RIGHT : Dubins::DUBINS_LEFT;
  for (int i = 0; i < 3; ++i)
    if (path.type_[i] == wrongWay && path.length_[i] > 1e-9) return false;
  return std::fabs(arcLength(path) - std::fabs(delta)) <= kSimpleCurveTolerance_rad;
}

//! The same curve driven backwards with the vehicle turned around: a forward left arc becomes a
//! backward right arc (the yaw still increases), lengths negative.
std::optional<ReedsShepp::ReedsSheppPath> backwardOf(const Dubins::DubinsPath& path) {
  std::array<ReedsShepp::ReedsSheppPathSegmentType, 3> want{};
  for (int i = 0; i < 3; ++i) {
    switch (path.type_[i]) {
      case Dubins::DUBINS_LEFT: want[static_cast<std::size_t>(i)] = ReedsShepp::RS_RIGHT; break;
      case Dubins::DUBINS_RIGHT: want[static_cast<std::size_t>(i)] = ReedsShepp::RS_LEFT; break;
      case Dubins::DUBINS_STRAIGHT: want[static_cast<std::size_t>(i)] = ReedsShepp::RS_STRAIGHT; break;
    }
  }
  for (const auto& type : ReedsShepp::reedsSheppPathType) {
    if (type[0] == want[0] && type[1] == want[1] && type[2] == want[2] && type[3] == ReedsShepp::RS_NOP &&
        type[4] == ReedsShepp::RS_NOP)
      return ReedsShepp::ReedsSheppPath(type, -path.length_[0], -path.length_[1], -path.length_[2]);
  }
  return std::nullopt;
}

//! Calls f(dx, dy) for the cells at Chebyshev distance k from the origin.
template <typename F>
void forRing(int k, F&& f) {
  for (int i = -k; i <= k; ++i) {
    f(i, -k);
    f(i, k);
  }
  for (int j = -k + 1; j <= k - 1; ++j) {
    f(-k, j);
    f(k, j);
  }
}

class Generator {
 public:
  Generator(const GeneratorParams& params, HeadingSet headings)
      : params_(params),
        headings_(std::move(headings)),
        res_(params.resolution_m),
        radius_(params.turningRadius_m),
        maxLength_(effectiveMaxLength(params)),
        spacing_(effectivePoseSpacing(params)),
        cellRadius_(static_cast<int>(std::floor(maxLength_ / res_ + 1e-9))) {}

  core::Expected<MotionPrimitiveSet> run();

 private:
  std::optional<Cell> findStraight(double direction) const;
  std::optional<Turn> findTurn(int start, int end) const;
  std::optional<Turn> findSingleArcTurn(int start, int end, double delta) const;
  std::optional<Turn> findDubinsTurn(int start, int end, double delta) const;
  Pose2 target(Cell cell, int heading) const { return {cell.dx * res_, cell.dy * res_, headings_.angle(heading)}; }
  MotionPrimitive straight(int start, Cell cell, bool backward) const;
  MotionPrimitive turnInPlace(int start, int end) const;
  MotionPrimitive forwardTurn(int start, const Turn& turn) const;
  std::optional<MotionPrimitive> backwardTurn(int start, const Turn& forward) const;
  double straightTolerance() const {
    return params_.gridAlignedHeadings ? kExactDirection_rad : params_.uniformEndTolerance_rad;
  }
  std::string headingName(int bin) const {
    return "heading " + std::to_string(bin) + " (" + core::formatG(headings_.angle(bin)) + " rad)";
  }

  const GeneratorParams& params_;
  HeadingSet headings_;
  double res_;
  double radius_;
  double maxLength_;
  double spacing_;
  int cellRadius_;
};

std::optional<Cell> Generator::findStraight(double direction) const {
  std::optional<Cell> best;
  double bestLength = 0.0;
  double bestError = 0.0;
  for (int k = 1; k <= cellRadius_; ++k) {
    if (best && bestLength < k * res_) break;  // every cell further out is longer
    forRing(k, [&](int i, int j) {
      const double length = std::hypot(i, j) * res_;
      if (length > maxLength_ + kLengthSlack_m) return;
      const double error = core::angleDistance(std::atan2(j, i), direction);
      if (error > straightTolerance()) return;
      if (!best || length < bestLength - 1e-12 || (length < bestLength + 1e-12 && error < bestError)) {
        best = Cell{i, j};
        bestLength = length;
        bestError = error;
      }
    });
  }
  return best;
}

std::optional<Turn> Generator::findTurn(int start, int end) const {
  const double delta = core::normalizeAngle(headings_.angle(end) - headings_.angle(start));
  if (std::fabs(delta) < 1e-9 || std::fabs(delta) > kPi - 1e-6) return std::nullopt;
  if (auto turn = findSingleArcTurn(start, end, delta)) return turn;
  return findDubinsTurn(start, end, delta);
}

// A single arc plus straight: the start line (origin, direction us) and the end line (cell,
// direction ue) meet at I = d1 * us = E - d2 * ue. An arc tangent to both is d = r tan(|delta|/2)
// from I along each; with d = min(d1, d2) one straight has zero length, so the curve is the
// Dubins word L S L (or R S R) with t or q zero, in a Dubins space of radius r.
std::optional<Turn> Generator::findSingleArcTurn(int start, int end, double delta) const {
  const double ts = headings_.angle(start);
  const double te = headings_.angle(end);
  const double ux = std::cos(ts), uy = std::sin(ts), vx = std::cos(te), vy = std::sin(te);
  const double cross = std::sin(delta);
  const double tanHalf = std::tan(0.5 * std::fabs(delta));
  struct Candidate {
    double length, straight;
    Cell cell;
    double d1, d2;
  };
  std::vector<Candidate> candidates;
  double bestLength = 0.0;
  for (int k = 1; k <= cellRadius_; ++k) {
    if (!candidates.empty() && bestLength < k * res_) break;
    forRing(k, [&](int i, int j) {
      const double ex = i * res_, ey = j * res_;
      if (std::hypot(ex, ey) > maxLength_ + kLengthSlack_m) return;
      const double d1 = (ex * vy - ey * vx) / cross;
      const double d2 = (ux * ey - uy * ex) / cross;
      if (d1 <= 1e-9 || d2 <= 1e-9) return;  // the cell is not between the two headings
      const double r = std::min(d1, d2) / tanHalf;
      if (r < radius_ * (1 - 1e-12)) return;
      const double length = r * std::fabs(delta) + std::fabs(d1 - d2);
      if (length > maxLength_ + kLengthSlack_m) return;
      candidates.push_back({length, std::fabs(d1 - d2), Cell{i, j}, d1, d2});
      if (candidates.size() == 1 || length < bestLength) bestLength = length;
    });
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.length, a.straight, a.cell.dx, a.cell.dy) < std::tie(b.length, b.straight, b.cell.dx, b.cell.dy);
  });
  const auto* word = Dubins::dubinsPathType[delta > 0 ? 0 : 1];  // L S L or R S R
  for (const Candidate& c : candidates) {
    const double r = std::min(c.d1, c.d2) / tanHalf;
    const double straight = std::fabs(c.d1 - c.d2) / r;
    Turn turn;
    turn.endHeading = end;
    turn.cell = c.cell;
    turn.radius_m = r;
    turn.path = c.d1 <= c.d2 ? Dubins::DubinsPath(word, std::fabs(delta), straight, 0.0)
                             : Dubins::DubinsPath(word, 0.0, straight, std::fabs(delta));
    turn.length_m = turn.path.length() * r;
    Dubins space(r);
    turn.poses = sampleCurve(space, turn.path, turn.length_m, {0.0, 0.0, ts}, target(c.cell, end), spacing_);
    if (!turn.poses.empty()) return turn;
  }
  return std::nullopt;
}

// The shortest simple Dubins path at the minimum radius (two arcs and a straight in general).
std::optional<Turn> Generator::findDubinsTurn(int start, int end, double delta) const {
  const double ts = headings_.angle(start);
  const double te = headings_.angle(end);
  const double ux = std::cos(ts), uy = std::sin(ts), vx = std::cos(te), vy = std::sin(te);
  const double cross = std::sin(delta);
  Dubins space(radius_);
  OwnedState from(space, {0.0, 0.0, ts});
  struct Candidate {
    double length;
    Cell cell;
    Dubins::DubinsPath path;
  };
  std::vector<Candidate> candidates;
  double bestLength = 0.0;
  for (int k = 1; k <= cellRadius_; ++k) {
    if (!candidates.empty() && bestLength < k * res_) break;
    forRing(k, [&](int i, int j) {
      const double ex = i * res_, ey = j * res_;
      if (std::hypot(ex, ey) > maxLength_ + kLengthSlack_m) return;
      // A simple curve turning less than pi ends between its start and end headings.
      if ((ex * vy - ey * vx) / cross <= 1e-9 || (ux * ey - uy * ex) / cross <= 1e-9) return;
      OwnedState to(space, {ex, ey, te});
      const Dubins::DubinsPath path = space.dubins(from.get(), to.get());
      const double length = path.length() * radius_;
      if (length > maxLength_ + kLengthSlack_m || !isSimple(path, delta)) return;
      candidates.push_back({length, Cell{i, j}, path});
      if (candidates.size() == 1 || length < bestLength) bestLength = length;
    });
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.length, a.cell.dx, a.cell.dy) < std::tie(b.length, b.cell.dx, b.cell.dy);
  });
  for (const Candidate& c : candidates) {
    Turn turn;
    turn.endHeading = end;
    turn.cell = c.cell;
    turn.radius_m = radius_;
    turn.path = c.path;
    turn.length_m = c.length;
    turn.poses = sampleCurve(space, turn.path, turn.length_m, {0.0, 0.0, ts}, target(c.cell, end), spacing_);
    if (!turn.poses.empty()) return turn;
  }
  return std::nullopt;
}

MotionPrimitive finish(MotionPrimitive p) {
  computeDerivedFields(p);
  return p;
}

// Straights are sampled directly: a zero-length Dubins arc can come out of OMPL as 2 pi minus
// rounding, a loop.
MotionPrimitive Generator::straight(int start, Cell cell, bool backward) const {
  const double ex = cell.dx * res_, ey = cell.dy * res_;
  double yaw = core::normalizeAnglePositive(std::atan2(ey, ex) + (backward ? kPi : 0.0));
  if (core::angleDistance(yaw, headings_.angle(start)) <= kExactDirection_rad) yaw = headings_.angle(start);
  MotionPrimitive p;
  p.startHeading = start;
  p.endHeading = headings_.nearestBin(yaw);
  p.dx = cell.dx;
  p.dy = cell.dy;
  p.costMultiplier = backward ? params_.reverseCostMultiplier : 1.0;
  const double length = std::hypot(ex, ey);
  const int steps = sampleCount(length, spacing_);
  for (int i = 0; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    p.poses.push_back({f * ex, f * ey, yaw});
  }
  p.poses.back() = {ex, ey, yaw};
  p.nav2StraightLength_m = length;
  return finish(std::move(p));
}

MotionPrimitive Generator::turnInPlace(int start, int end) const {
  const double ts = headings_.angle(start);
  const double delta = core::normalizeAngle(headings_.angle(end) - ts);
  MotionPrimitive p;
  p.startHeading = start;
  p.endHeading = end;
  p.costMultiplier = params_.turnInPlaceCostMultiplier;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::fabs(delta) / kTurnInPlaceStep_rad - 1e-9)));
  for (int i = 0; i <= steps; ++i)
    p.poses.push_back({0.0, 0.0, core::normalizeAnglePositive(ts + delta * i / steps)});
  p.poses.front().theta = ts;
  p.poses.back().theta = headings_.angle(end);
  p.nav2LeftTurn = delta > 0;
  return finish(std::move(p));
}

MotionPrimitive Generator::forwardTurn(int start, const Turn& turn) const {
  MotionPrimitive p;
  p.startHeading = start;
  p.endHeading = turn.endHeading;
  p.dx = turn.cell.dx;
  p.dy = turn.cell.dy;
  p.costMultiplier = params_.turnCostMultiplier;
  p.turningRadius_m = turn.radius_m;
  p.poses = turn.poses;
  p.nav2ArcLength_m = arcLength(turn.path) * turn.radius_m;
  p.nav2StraightLength_m = turn.length_m - p.nav2ArcLength_m;
  p.nav2LeftTurn = core::normalizeAngle(headings_.angle(turn.endHeading) - headings_.angle(start)) > 0;
  return finish(std::move(p));
}

// `forward` starts at the opposite heading; driven backwards from `start` it ends on the same cell
// with the opposite of its end heading.
std::optional<MotionPrimitive> Generator::backwardTurn(int start, const Turn& forward) const {
  const auto path = backwardOf(forward.path);
  if (!path) return std::nullopt;
  const int end = headings_.wrap(forward.endHeading + headings_.count() / 2);
  ReedsShepp space(forward.radius_m);
  MotionPrimitive p;
  p.poses = sampleCurve(space, *path, forward.length_m, {0.0, 0.0, headings_.angle(start)}, target(forward.cell, end),
                        spacing_);
  if (p.poses.empty()) return std::nullopt;
  p.startHeading = start;
  p.endHeading = end;
  p.dx = forward.cell.dx;
  p.dy = forward.cell.dy;
  p.costMultiplier = params_.reverseCostMultiplier * params_.turnCostMultiplier;
  p.turningRadius_m = forward.radius_m;
  p.nav2ArcLength_m = arcLength(forward.path) * forward.radius_m;
  p.nav2StraightLength_m = forward.length_m - p.nav2ArcLength_m;
  p.nav2LeftTurn = core::normalizeAngle(headings_.angle(end) - headings_.angle(start)) > 0;
  return finish(std::move(p));
}

core::Expected<MotionPrimitiveSet> Generator::run() {
  const int n = headings_.count();
  const DriveModel model = params_.model;
  const std::string limitsText = "turningRadius_m " + core::formatG(radius_) + ", maxLength_m " + core::formatG(maxLength_) +
                                 (params_.maxLength_m > 0 ? "" : " (automatic)");

  // Forward turns of every heading first: the reverse turns of heading s mirror those of s + n/2.
  std::vector<std::vector<Turn>> turns(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    for (int offset : {1, -1, 2, -2}) {
      const int e = headings_.wrap(s + offset);
      std::optional<Turn> turn = std::abs(offset) * 2 < n ? findTurn(s, e) : std::nullopt;
      if (turn) {
        turns[static_cast<std::size_t>(s)].push_back(std::move(*turn));
      } else if (std::abs(offset) == 1) {
        return core::makeError("no valid turn from " + headingName(s) + " to " + headingName(e) + " (" +
                               (offset > 0 ? "+1" : "-1") + " bin): no simple forward Dubins curve with turning radius >= " +
                               core::formatG(radius_) + " m ends on a lattice cell within maxLength " + core::formatG(maxLength_) + " m (" +
                               limitsText + "); increase maxLength_m or decrease turningRadius_m");
      }
    }
  }

  std::vector<MotionPrimitive> all;
  for (int s = 0; s < n; ++s) {
    std::vector<MotionPrimitive> prims;
    const double ts = headings_.angle(s);
    const std::optional<Cell> step = findStraight(ts);
    if (!step) {
      return core::makeError("no straight primitive for " + headingName(s) + ": no lattice cell within maxLength " +
                             core::formatG(maxLength_) + " m lies " +
                             (params_.gridAlignedHeadings ? std::string("exactly along the heading")
                                                          : "within uniformEndTolerance_rad " +
                                                                core::formatG(params_.uniformEndTolerance_rad) + " of the heading") +
                             " (" + limitsText + ")");
    }
    prims.push_back(straight(s, *step, false));
    // The longer straight: a multiple of the step about as long as the +-1 turns.
    const auto& own = turns[static_cast<std::size_t>(s)];
    const double stepLength = std::hypot(step->dx, step->dy) * res_;
    const double turnLength = 0.5 * (own[0].length_m + own[1].length_m);
    int multiple = std::max(2, static_cast<int>(std::lround(turnLength / stepLength)));
    while (multiple >= 2 && multiple * stepLength > maxLength_ + kLengthSlack_m) --multiple;
    if (multiple >= 2) prims.push_back(straight(s, Cell{multiple * step->dx, multiple * step->dy}, false));
    for (const Turn& turn : own) prims.push_back(forwardTurn(s, turn));

    if (model == DriveModel::Differential) {
      prims.push_back(turnInPlace(s, headings_.wrap(s + 1)));
      prims.push_back(turnInPlace(s, headings_.wrap(s - 1)));
    }
    if (model != DriveModel::CarForward) {
      const std::optional<Cell> back = findStraight(ts + kPi);
      if (!back) return core::makeError("no backward straight primitive for " + headingName(s) + " (" + limitsText + ")");
      prims.push_back(straight(s, *back, true));
    }
    if (model == DriveModel::ReedsShepp) {
      for (const Turn& forward : turns[static_cast<std::size_t>(headings_.wrap(s + n / 2))]) {
        std::optional<MotionPrimitive> p = backwardTurn(s, forward);
        if (!p)
          return core::makeError("internal error: the reverse counterpart of a turn to " + headingName(forward.endHeading) +
                                 " does not reach its lattice cell for " + headingName(s));
        prims.push_back(std::move(*p));
      }
    }
    for (std::size_t i = 0; i < prims.size(); ++i) prims[i].id = static_cast<int>(i);
    std::move(prims.begin(), prims.end(), std::back_inserter(all));
  }

  MotionPrimitiveSet set(res_, headings_, std::move(all));
  set.minTurningRadius_m = radius_;
  set.motionModel = (model == DriveModel::Differential || model == DriveModel::DifferentialNoTurnInPlace) ? "diff"
                                                                                                         : "ackermann";
  set.source = std::string("generated ") + toString(model);
  const double tolerance = params_.gridAlignedHeadings ? 1e-6 : params_.uniformEndTolerance_rad + 1e-9;
  if (core::Status ok = set.validate(tolerance); !ok)
    return core::makeError("internal error: the generated set does not validate: " + ok.error().message);
  return set;
}

}  // namespace

const char* toString(DriveModel model) {
  switch (model) {
    case DriveModel::Differential: return "diff";
    case DriveModel::DifferentialNoTurnInPlace: return "diff_no_turn_in_place";
    case DriveModel::CarForward: return "car";
    case DriveModel::ReedsShepp: return "reeds_shepp";
  }
  return "unknown";
}

core::Expected<DriveModel> parseDriveModel(std::string_view name) {
  for (DriveModel m : {DriveModel::Differential, DriveModel::DifferentialNoTurnInPlace, DriveModel::CarForward,
                       DriveModel::ReedsShepp})
    if (name == toString(m)) return m;
  return core::makeError("unknown drive model '" + std::string(name) +
                         "': expected one of diff, diff_no_turn_in_place, car, reeds_shepp");
}

double effectiveMaxLength(const GeneratorParams& params) {
  if (params.maxLength_m > 0) return params.maxLength_m;
  return std::max(kAutoMaxLengthRadii * params.turningRadius_m, kAutoMaxLengthCells * params.resolution_m);
}

double effectivePoseSpacing(const GeneratorParams& params) {
  return params.poseSpacing_m > 0 ? params.poseSpacing_m : 0.5 * params.resolution_m;
}

VehicleLimits vehicleLimitsFor(const GeneratorParams& params) {
  VehicleLimits limits;
  limits.minTurningRadius_m = params.turningRadius_m;
  limits.reverseAllowed = params.model != DriveModel::CarForward;
  limits.turnInPlaceAllowed = params.model == DriveModel::Differential;
  limits.sidewaysAllowed = false;
  return limits;
}

core::Status validate(const GeneratorParams& params) {
  auto positive = [](const char* field, double v) -> core::Status {
    if (!(v > 0) || !std::isfinite(v)) return core::makeError(std::string(field) + ": expected > 0, got " + core::formatG(v));
    return core::Ok{};
  };
  if (auto ok = positive("resolution_m", params.resolution_m); !ok) return ok;
  const int n = params.headingCount;
  if (params.gridAlignedHeadings && (n < 8 || n % 8 != 0))
    return core::makeError("headingCount: expected a positive multiple of 8 for grid-aligned headings, got " +
                           std::to_string(n));
  if (!params.gridAlignedHeadings && (n < 4 || n % 2 != 0))
    return core::makeError("headingCount: expected an even number >= 4 for uniform headings, got " + std::to_string(n));
  if (n > kMaxHeadingCount)
    return core::makeError("headingCount: expected <= " + std::to_string(kMaxHeadingCount) + ", got " + std::to_string(n));
  if (!params.gridAlignedHeadings) {
    const double halfBin = kPi / n;
    if (!(params.uniformEndTolerance_rad > 0) || params.uniformEndTolerance_rad > halfBin)
      return core::makeError("uniformEndTolerance_rad: expected in (0, pi / headingCount = " + core::formatG(halfBin) + "], got " +
                             core::formatG(params.uniformEndTolerance_rad));
  }
  if (auto ok = positive("turningRadius_m", params.turningRadius_m); !ok) return ok;
  if (!std::isfinite(params.maxLength_m) || params.maxLength_m < 0 ||
      (params.maxLength_m > 0 && params.maxLength_m < params.resolution_m))
    return core::makeError("maxLength_m: expected 0 (automatic) or >= resolution_m (" + core::formatG(params.resolution_m) +
                           "), got " + core::formatG(params.maxLength_m));
  switch (params.model) {
    case DriveModel::Differential:
    case DriveModel::DifferentialNoTurnInPlace:
    case DriveModel::CarForward:
    case DriveModel::ReedsShepp: break;
    default: return core::makeError("model: expected one of diff, diff_no_turn_in_place, car, reeds_shepp, got " +
                                    std::to_string(static_cast<int>(params.model)));
  }
  if (!std::isfinite(params.poseSpacing_m) || params.poseSpacing_m < 0)
    return core::makeError("poseSpacing_m: expected 0 (automatic: resolution_m / 2) or > 0, got " +
                           core::formatG(params.poseSpacing_m));
  if (auto ok = positive("turnInPlaceCostMultiplier", params.turnInPlaceCostMultiplier); !ok) return ok;
  if (auto ok = positive("reverseCostMultiplier", params.reverseCostMultiplier); !ok) return ok;
  if (auto ok = positive("turnCostMultiplier", params.turnCostMultiplier); !ok) return ok;
  return core::Ok{};
}

core::Expected<MotionPrimitiveSet> generatePrimitives(const GeneratorParams& params) {
  if (core::Status ok = validate(params); !ok) return ok.error();
  core::Expected<HeadingSet> headings = params.gridAlignedHeadings ? HeadingSet::gridAligned(params.headingCount)
                                                                   : core::Expected<HeadingSet>(
                                                                         HeadingSet::uniform(params.headingCount));
  if (!headings) return headings.error();
  Generator generator(params, std::move(*headings));
  return generator.run();
}

}  // namespace latnav::primitives
