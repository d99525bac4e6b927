#include "latnav/lattice/LatticePlanner.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>
#include <sstream>

#include "latnav/lattice/AnytimeSearch-inl.hpp"
#include "latnav/lattice/Heuristic.hpp"

namespace latnav::lattice {

const char* toString(PlannerParams::Algorithm a) {
  switch (a) {
    case PlannerParams::Algorithm::AStar: return "astar";
    case PlannerParams::Algorithm::WeightedAStar: return "wastar";
    case PlannerParams::Algorithm::ARAStar: return "arastar";
  }
  return "unknown";
}

core::Expected<PlannerParams::Algorithm> parseAlgorithm(const std::string& name) {
  if (name == "astar") return PlannerParams::Algorithm::AStar;
  if (name == "wastar") return PlannerParams::Algorithm::WeightedAStar;
  if (name == "arastar") return PlannerParams::Algorithm::ARAStar;
  return core::makeError("planner algorithm: expected one of astar, wastar, arastar, got '" + name + "'");
}

namespace {

// The x-y-heading lattice as a search space: state = (y * width + x) * headings + heading.
// Backward: successors are the lattice's predecessors, the root is the goal and the "goal" the
// start (passed as `goal` with a zero radius).
template <bool Backward>
class LatticeSpace {
 public:
  LatticeSpace(const LatticeEnvironment& env, LatticeHeuristic& h, LatticeState goal, double goalRadiusCells,
               std::vector<std::uint8_t> goalHeadings)
      : env_(env),
        h_(h),
        w_(static_cast<std::uint32_t>(env.width())),
        nh_(static_cast<std::uint32_t>(env.headingCount())),
        goal_(goal),
        goalRadius2_(goalRadiusCells * goalRadiusCells),
        goalHeadings_(std::move(goalHeadings)) {
    turnBound_.assign(nh_, 0.0);
    for (std::uint32_t t = 0; t < nh_; ++t) {
      double best = std::numeric_limits<double>::infinity();
      for (std::uint32_t gh = 0; gh < nh_; ++gh)
        if (goalHeadings_[gh]) best = std::min(best, env.turnCostLowerBound(static_cast<int>(t), static_cast<int>(gh)));
      turnBound_[t] = best;
    }
    // Heading counts are usually powers of two (8, 16, 32): then a state's cell and heading
    // are a shift and a mask, not an integer division per generated successor.
    if ((nh_ & (nh_ - 1)) == 0) {
      headingShift_ = static_cast<std::uint32_t>(std::countr_zero(nh_));
      headingMask_ = nh_ - 1;
    }
    // An exact goal (radius below one cell) is one cell: isGoal compares the cell index.
    if (goalRadius2_ < 1.0) goalCell_ = static_cast<std::uint32_t>(goal_.y) * w_ + static_cast<std::uint32_t>(goal_.x);
  }

  std::uint32_t stateCount() const {
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(env_.width()) * env_.height() * nh_);
  }
  std::uint32_t index(int x, int y, int heading) const {
    return (static_cast<std::uint32_t>(y) * w_ + static_cast<std::uint32_t>(x)) * nh_ + static_cast<std::uint32_t>(heading);
  }
  std::uint32_t cellOf(std::uint32_t s) const { return headingMask_ != kNoMask ? s >> headingShift_ : s / nh_; }
  std::uint32_t headingOf(std::uint32_t s) const { return headingMask_ != kNoMask ? s & headingMask_ : s % nh_; }
  LatticeState decode(std::uint32_t s) const {
    const std::uint32_t cell = cellOf(s);
    return {static_cast<int>(cell % w_), static_cast<int>(cell / w_), static_cast<int>(headingOf(s))};
  }
  double heuristic(std::uint32_t s) {
    const std::uint32_t cell = cellOf(s);
    const double h2d = h_.usesDijkstra() ? h_.valueAtCell(cell)
                                         : h_.value(static_cast<int>(cell % w_), static_cast<int>(cell / w_));
    const double turn = turnBound_[headingOf(s)];
    return h2d > turn ? h2d : turn;
  }
  //! The squared distance [cells^2] to the goal cell: only compared, to find the closest state.
  double goalDistance(std::uint32_t s) const {
    const LatticeState st = decode(s);
    const double dx = st.x - goal_.x, dy = st.y - goal_.y;
    return dx * dx + dy * dy;
  }
  bool isGoal(std::uint32_t s) const {
    if (goalCell_ != kNoCell) return cellOf(s) == goalCell_ && goalHeadings_[headingOf(s)];
    const LatticeState st = decode(s);
    const double dx = st.x - goal_.x, dy = st.y - goal_.y;
    return dx * dx + dy * dy <= goalRadius2_ && goalHeadings_[static_cast<std::size_t>(st.heading)];
  }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) const {
    const std::uint32_t cell = cellOf(s);
    const int x = static_cast<int>(cell % w_), y = static_cast<int>(cell / w_);
    const int heading = static_cast<int>(headingOf(s));
    if constexpr (Backward) {
      const int w = env_.width(), h = env_.height();
      const std::uint32_t end = env_.incomingBegin(heading + 1);
      for (std::uint32_t k = env_.incomingBegin(heading); k < end; ++k) {
        const std::uint32_t a = env_.incomingAction(k);
        const Action& act = env_.action(a);
        const int sx = x - act.dx, sy = y - act.dy;
        if (sx < 0 || sy < 0 || sx >= w || sy >= h) continue;
        const double c = env_.actionCost(sx, sy, act);
        if (c == std::numeric_limits<double>::infinity()) continue;
        f(index(sx, sy, act.startHeading), c, static_cast<std::uint16_t>(a));
      }
      return;
    }
    const std::uint32_t end = env_.actionBegin(heading + 1);
    for (std::uint32_t a = env_.actionBegin(heading); a < end; ++a) {
      const Action& act = env_.action(a);
      const double c = env_.actionCost(x, y, act);
      if (c == std::numeric_limits<double>::infinity()) continue;
      f(index(x + act.dx, y + act.dy, act.endHeading), c, static_cast<std::uint16_t>(a));
    }
  }
  std::uint32_t predecessor(std::uint32_t s, std::uint16_t tag) const {
    const LatticeState st = decode(s);
    const Action& a = env_.action(tag);
    if constexpr (Backward) return index(st.x + a.dx, st.y + a.dy, a.endHeading);
    return index(st.x - a.dx, st.y - a.dy, a.startHeading);
  }

 private:
  const LatticeEnvironment& env_;
  LatticeHeuristic& h_;
  std::uint32_t w_, nh_;
  LatticeState goal_;
  double goalRadius2_;
  std::vector<std::uint8_t> goalHeadings_;
  std::vector<double> turnBound_;
  static constexpr std::uint32_t kNoMask = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint32_t kNoCell = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t headingShift_ = 0, headingMask_ = kNoMask;
  std::uint32_t goalCell_ = kNoCell;
};

bool finitePose(const core::Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta); }

std::string describe(const char* what, const core::Pose2& p) {
  std::ostringstream ss;
  ss << what << " (" << p.x << ", " << p.y << ", " << p.theta << ")";
  return ss.str();
}

}  // namespace

std::optional<LatticeState> LatticePlanner::snap(const core::Pose2& pose) const {
  if (!finitePose(pose)) return std::nullopt;
  const auto cell = env_.geometry().worldToCell({pose.x, pose.y});
  if (!cell) return std::nullopt;
  return LatticeState{cell->x, cell->y, env_.primitives().headings().nearestBin(pose.theta)};
}

core::Pose2 LatticePlanner::statePose(const LatticeState& s) const {
  const auto c = env_.geometry().cellCenter(s.x, s.y);
  return {c.x, c.y, env_.primitives().headings().angle(s.heading)};
}

PlanResult LatticePlanner::plan(const core::Pose2& start, const core::Pose2& goal, const PlannerParams& params,
                                const std::atomic<bool>* cancel) const {
  return plan(start, goal, params, core::StopCondition{}.withCancel(cancel).within(params.timeLimit_s, params.maxExpansions));
}

PlanResult LatticePlanner::plan(const core::Pose2& start, const core::Pose2& goal, const PlannerParams& params,
                                core::StopCondition stop) const {
  PlanResult bad;
  bad.status = PlannerStatus::InvalidInput;
  const auto& geo = env_.geometry();
  std::ostringstream bounds;
  bounds << "the map spans x [" << geo.origin.x << ", " << geo.origin.x + geo.widthMeters() << "), y [" << geo.origin.y
         << ", " << geo.origin.y + geo.heightMeters() << ") m";
  if (!finitePose(start)) return bad.message = describe("start pose is not finite:", start), bad;
  if (!finitePose(goal)) return bad.message = describe("goal pose is not finite:", goal), bad;
  auto s = snap(start);
  if (!s) return bad.message = describe("start", start) + " is off the map: " + bounds.str(), bad;
  auto g = snap(goal);
  if (!g) return bad.message = describe("goal", goal) + " is off the map: " + bounds.str(), bad;
  return plan(*s, *g, params, stop);
}

namespace {

std::string stateText(const LatticeState& st) {
  return "cell (" + std::to_string(st.x) + ", " + std::to_string(st.y) + ") heading " + std::to_string(st.heading);
}

//! What plan() refuses before searching: poses off the lattice, bad parameters, a start in
//! collision. False with the result's status and message set.
bool checkRequest(const LatticeEnvironment& env, const LatticeState& start, const LatticeState& goal,
                  const PlannerParams& params, PlanResult& result) {
  const auto& geo = env.geometry();
  const int nh = env.headingCount();
  for (const auto* st : {&start, &goal}) {
    if (!geo.contains(st->x, st->y) || st->heading < 0 || st->heading >= nh) {
      result.status = PlannerStatus::InvalidInput;
      result.message = std::string(st == &start ? "start " : "goal ") + stateText(*st) + " is outside the lattice (" +
                       std::to_string(geo.width) + " x " + std::to_string(geo.height) + " cells, " + std::to_string(nh) +
                       " headings)";
      return false;
    }
  }
  if (!(params.epsilon >= 1.0) || !(params.finalEpsilon >= 1.0) || !(params.epsilonStep > 0) ||
      !(params.goalTolerance_m >= 0) || !(params.goalHeadingTolerance_rad >= 0) || !(params.timeLimit_s >= 0)) {
    result.status = PlannerStatus::InvalidInput;
    result.message = "planner parameters: epsilon and final epsilon must be >= 1, epsilon step > 0, tolerances and "
                     "time limit >= 0";
    return false;
  }
  if (params.backward && (params.goalTolerance_m > 0 || params.goalHeadingTolerance_rad > 0 || params.allowApproximate)) {
    result.status = PlannerStatus::InvalidInput;
    result.message = "planner parameters: backward search needs an exact goal (goal tolerances 0) and no approximate plans";
    return false;
  }
  if (!env.stateValid(start.x, start.y, start.heading)) {
    result.status = PlannerStatus::StartInCollision;
    result.message = "start " + stateText(start) + " is in collision";
    return false;
  }
  return true;
}

//! The goal region: cells within the tolerance of the goal cell, headings within the tolerance.
struct GoalRegion {
  double radiusCells = 0.0;
  std::vector<std::uint8_t> headings;  //!< per heading bin: in the region
  std::vector<std::uint32_t> cells;    //!< cell indices
  bool anyValid = false;               //!< some state of the region is collision-free
};
GoalRegion goalRegion(const LatticeEnvironment& env, const LatticeState& goal, const PlannerParams& params) {
  const auto& geo = env.geometry();
  const int nh = env.headingCount();
  GoalRegion g;
  const double res = geo.resolution_m;
  // A tolerance beyond the map's diagonal takes in every cell, as the diagonal does (and keeps
  // the cell arithmetic below in range).
  const double radiusCells = g.radiusCells = std::min(params.goalTolerance_m / res, std::hypot(geo.width, geo.height) + 1.0);
  const auto& headings = env.primitives().headings();
  auto& goalHeadings = g.headings;
  goalHeadings.assign(static_cast<std::size_t>(nh), 0);
  for (int h = 0; h < nh; ++h)
    goalHeadings[static_cast<std::size_t>(h)] =
        h == goal.heading ||
        core::angleDistance(headings.angle(h), headings.angle(goal.heading)) <= params.goalHeadingTolerance_rad + 1e-12;
  auto& goalCells = g.cells;
  bool& anyGoalValid = g.anyValid;
  const int r = static_cast<int>(std::floor(radiusCells));
  for (int dy = std::max(-r, -goal.y); dy <= std::min(r, geo.height - 1 - goal.y); ++dy)
    for (int dx = std::max(-r, -goal.x); dx <= std::min(r, geo.width - 1 - goal.x); ++dx) {
      if (dx * dx + dy * dy > radiusCells * radiusCells) continue;
      const int x = goal.x + dx, y = goal.y + dy;
      if (!geo.contains(x, y)) continue;
      goalCells.push_back(static_cast<std::uint32_t>(geo.index(x, y)));
      for (int h = 0; h < nh && !anyGoalValid; ++h)
        if (goalHeadings[static_cast<std::size_t>(h)] && env.stateValid(x, y, h)) anyGoalValid = true;
    }
  return g;
}

}  // namespace


PlanResult LatticePlanner::plan(const LatticeState& start, const LatticeState& goal, const PlannerParams& params,
                                core::StopCondition stop) const {
  PlanResult result;
  const auto& geo = env_.geometry();
  if (!checkRequest(env_, start, goal, params, result)) return result;
  const double res = geo.resolution_m;
  const GoalRegion region = goalRegion(env_, goal, params);
  const double radiusCells = region.radiusCells;
  const auto& goalHeadings = region.headings;
  const auto& goalCells = region.cells;
  if (!region.anyValid) {
    result.status = PlannerStatus::GoalInCollision;
    result.message = "goal " + stateText(goal) + " is in collision" +
                     (params.goalTolerance_m > 0 ? " (and so is every state within the goal tolerance)" : "");
    return result;
  }
  // Euclidean part measured from the goal cell centre, in lattice coordinates (origin at 0).
  bool useDijkstra = params.useDijkstraHeuristic;
  if (useDijkstra && params.allowApproximate) {
    // The relaxed-lattice Dijkstra prunes every state that cannot reach the goal; an approximate
    // plan needs those explored, so when the start is cut off fall back to the Euclidean bound.
    LatticeHeuristic probe(env_, goalCells, {(goal.x + 0.5) * res, (goal.y + 0.5) * res}, params.goalTolerance_m, true);
    probe.stopWith(&stop);
    if (!std::isfinite(probe.value(start.x, start.y))) useDijkstra = false;
  }
  SearchParams sp;
  switch (params.algorithm) {
    case PlannerParams::Algorithm::AStar: sp = {1.0, 1.0, params.epsilonStep, false}; break;
    case PlannerParams::Algorithm::WeightedAStar: sp = {params.epsilon, params.epsilon, params.epsilonStep, false}; break;
    case PlannerParams::Algorithm::ARAStar:
      sp = {params.epsilon, params.finalEpsilon, params.epsilonStep, true};
      break;
  }
  // Runs the search in one direction; returns the outcome and fills `states` (start ... end).
  std::vector<LatticeState> states;
  std::vector<std::uint16_t> tags;
  auto runSearch = [&](auto backwardTag) {
    constexpr bool kBackward = decltype(backwardTag)::value;
    const LatticeState root = kBackward ? goal : start;
    const LatticeState target = kBackward ? start : goal;
    std::vector<std::uint32_t> roots;
    if (kBackward) roots.push_back(static_cast<std::uint32_t>(geo.index(start.x, start.y)));
    LatticeHeuristic heuristic(env_, kBackward ? roots : goalCells,
                               {(target.x + 0.5) * res, (target.y + 0.5) * res},
                               kBackward ? 0.0 : params.goalTolerance_m, useDijkstra, kBackward);
    // The relaxed-lattice Dijkstra grows inside the search: its set-up counts against the budget.
    heuristic.stopWith(&stop);
    std::vector<std::uint8_t> targetHeadings = goalHeadings;
    if (kBackward) {
      std::fill(targetHeadings.begin(), targetHeadings.end(), 0);
      targetHeadings[static_cast<std::size_t>(start.heading)] = 1;
    }
    LatticeSpace<kBackward> space(env_, heuristic, target, kBackward ? 1e-9 : radiusCells + 1e-9,
                                  std::move(targetHeadings));
    AnytimeSearch<LatticeSpace<kBackward>> search;
    std::vector<std::uint32_t> expanded;
    const SearchOutcome o = search.run(space, space.index(root.x, root.y, root.heading), sp, stop, result.stats,
                                       params.recordExpansions ? &expanded : nullptr);
    result.expanded.reserve(expanded.size());
    for (std::uint32_t e : expanded) result.expanded.push_back(space.decode(e));
    result.stats.heuristicCells = heuristic.settledCells();
    const bool approximate = !o.hasSolution && params.allowApproximate && !kBackward &&
                             o.kind != SearchOutcome::Kind::Found;
    if (o.hasSolution || approximate) {
      std::vector<std::uint32_t> ids;
      search.path(o.hasSolution ? o.goal : o.closest, space, ids, tags);
      if (kBackward) {
        // The search ran goal -> start; the plan runs start -> goal.
        std::reverse(ids.begin(), ids.end());
        std::reverse(tags.begin(), tags.end());
      }
      for (std::uint32_t id : ids) states.push_back(space.decode(id));
    }
    return o;
  };
  const SearchOutcome out = params.backward ? runSearch(std::true_type{}) : runSearch(std::false_type{});

  bool havePlan = out.hasSolution;
  if (out.kind == SearchOutcome::Kind::Found) {
    result.status = PlannerStatus::Solved;
    result.stats.epsilonReached = out.epsilon;
    result.message = "solved";
  } else if (out.kind == SearchOutcome::Kind::Stopped) {
    result.status = PlannerStatus::Timeout;
    result.stats.epsilonReached = out.epsilon;
    result.message = std::string("stopped by ") +
                     (stop.reason() == core::StopReason::MaxIterations ? "the expansion limit"
                      : stop.reason() == core::StopReason::Cancelled   ? "cancellation"
                                                                       : "the time limit") +
                     (havePlan ? "; returning the best plan so far" : " before any plan was found");
  } else {
    result.status = PlannerStatus::NoPath;
    result.message = "no path: the goal " + stateText(goal) + " cannot be reached from the start " + stateText(start);
  }
  if (!havePlan && !states.empty()) {
    havePlan = true;
    result.status = PlannerStatus::Approximate;
    result.message += "; approximate plan to the closest state reached";
  }
  if (!havePlan) return result;
  assemblePlan(states, tags, result.plan);
  return result;
}

void LatticePlanner::assemblePlan(const std::vector<LatticeState>& states, const std::vector<std::uint16_t>& tags,
                                  Plan& plan) const {
  const auto& geo = env_.geometry();
  const auto& prims = env_.primitives().all();
  double cumulative = 0.0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const LatticeState st = states[i];
    plan.states.push_back(st);
    plan.poses.push_back(statePose(st));
    if (i > 0) {
      const Action& a = env_.action(tags[i - 1]);
      const LatticeState& prev = plan.states[i - 1];
      cumulative += env_.actionCost(prev.x, prev.y, a);
      plan.primitives.push_back(a.primitive);
      const auto& p = prims[a.primitive];
      const core::Point2 origin = geo.cellCenter(prev.x, prev.y);
      for (std::size_t k = (i == 1 ? 0 : 1); k < p.poses.size(); ++k)
        plan.densePoses.push_back({origin.x + p.poses[k].x, origin.y + p.poses[k].y, p.poses[k].theta});
    } else if (states.size() == 1) {
      plan.densePoses.push_back(plan.poses.front());
    }
    plan.cumulativeCost.push_back(cumulative);
  }
  plan.cost = cumulative;
  plan.length_m = core::polylineLength(plan.densePoses);
}


double LatticePlanner::recomputeCost(const Plan& plan) const {
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < plan.states.size(); ++i) {
    const auto& s = plan.states[i];
    const auto& t = plan.states[i + 1];
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t a = env_.actionBegin(s.heading); a < env_.actionBegin(s.heading + 1); ++a) {
      const Action& act = env_.action(a);
      if (act.primitive != static_cast<std::uint16_t>(plan.primitives[i])) continue;
      if (s.x + act.dx != t.x || s.y + act.dy != t.y || act.endHeading != t.heading) return std::numeric_limits<double>::infinity();
      best = env_.actionCost(s.x, s.y, act);
    }
    total += best;
  }
  return total;
}

}  // namespace latnav::lattice
