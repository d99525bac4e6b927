#include "latnav/navstack/PlannerRegistry.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace latnav::navstack {

namespace {

class LatticePlannerAdapter final : public core::Planner {
 public:
  LatticePlannerAdapter(std::string name, const lattice::LatticeEnvironment& env, const lattice::PlannerParams& params)
      : name_(std::move(name)), planner_(env), params_(params) {}
  const std::string& name() const override { return name_; }
  core::PlanResult plan(const core::Pose2& start, const core::Pose2& goal, core::StopCondition stop) const override {
    return planner_.plan(start, goal, params_, stop.within(params_.timeLimit_s, params_.maxExpansions));
  }
  double recomputeCost(const core::Plan& plan) const override { return planner_.recomputeCost(plan); }
  bool optimal() const override {
    switch (params_.algorithm) {
      case lattice::PlannerParams::Algorithm::AStar: return true;
      case lattice::PlannerParams::Algorithm::WeightedAStar: return params_.epsilon == 1.0;
      // Solved means the final epsilon was reached.
      case lattice::PlannerParams::Algorithm::ARAStar: return params_.finalEpsilon == 1.0;
    }
    return false;
  }

 private:
  std::string name_;
  lattice::LatticePlanner planner_;
  lattice::PlannerParams params_;
};

class GridPlannerAdapter final : public core::Planner {
 public:
  GridPlannerAdapter(std::string name, std::shared_ptr<const core::CostGrid> costs, const baselines::GridPlannerParams& params)
      : name_(std::move(name)), costs_(std::move(costs)), planner_(*costs_), params_(params) {}
  const std::string& name() const override { return name_; }
  core::PlanResult plan(const core::Pose2& start, const core::Pose2& goal, core::StopCondition stop) const override {
    const auto r = planner_.plan(core::Point2{start.x, start.y}, core::Point2{goal.x, goal.y}, params_,
                                 stop.within(params_.timeLimit_s, params_.maxExpansions));
    return toPlanResult(r, start.theta);
  }
  double recomputeCost(const core::Plan& plan) const override {
    std::vector<core::CellIndex> cells;
    for (const auto& p : plan.poses) {
      const auto c = costs_->geometry().worldToCell({p.x, p.y});
      if (!c) return std::numeric_limits<double>::infinity();
      cells.push_back(*c);
    }
    return planner_.pathCost(cells, params_.baseCostPerMeter);
  }
  bool optimal() const override { return true; }  // octile heuristic times the least cell cost: admissible

 private:
  std::string name_;
  std::shared_ptr<const core::CostGrid> costs_;
  baselines::GridPlanner planner_;
  baselines::GridPlannerParams params_;
};

class OmplPlannerAdapter final : public core::Planner {
 public:
  OmplPlannerAdapter(std::string name, std::shared_ptr<const core::CostGrid> costs, const core::Polygon& footprint,
                     const baselines::OmplPlannerParams& params)
      : name_(std::move(name)), costs_(std::move(costs)), planner_(*costs_, footprint), params_(params) {}
  const std::string& name() const override { return name_; }
  core::PlanResult plan(const core::Pose2& start, const core::Pose2& goal, core::StopCondition stop) const override {
    // OMPL adds its own time and iteration limits.
    return toPlanResult(planner_.plan(start, goal, params_, stop));
  }
  double recomputeCost(const core::Plan& plan) const override { return planner_.objectiveCost(plan.poses, params_); }
  bool optimal() const override { return false; }  // asymptotically optimal only

 private:
  std::string name_;
  std::shared_ptr<const core::CostGrid> costs_;
  baselines::OmplPlanner planner_;
  baselines::OmplPlannerParams params_;
};

core::Expected<std::unique_ptr<core::Planner>> makeLattice(const std::string& name, const PlannerInputs& in,
                                                           lattice::PlannerParams params) {
  if (in.environment == nullptr) return core::makeError("planner '" + name + "': needs a lattice environment");
  return std::unique_ptr<core::Planner>(std::make_unique<LatticePlannerAdapter>(name, *in.environment, params));
}

core::Expected<std::unique_ptr<core::Planner>> makeGrid(const std::string& name, const PlannerInputs& in,
                                                        baselines::GridPlannerParams params, bool heuristic) {
  if (!in.costs) return core::makeError("planner '" + name + "': needs a cost grid");
  params.useHeuristic = heuristic;
  return std::unique_ptr<core::Planner>(std::make_unique<GridPlannerAdapter>(name, in.costs, params));
}

core::Expected<std::unique_ptr<core::Planner>> makeOmpl(const std::string& name, const PlannerInputs& in,
                                                        baselines::OmplPlannerParams params,
                                                        baselines::OmplPlannerParams::Algorithm algorithm) {
  if (!in.costs) return core::makeError("planner '" + name + "': needs a cost grid");
  params.algorithm = algorithm;
  return std::unique_ptr<core::Planner>(std::make_unique<OmplPlannerAdapter>(name, in.costs, in.footprint, params));
}

}  // namespace

core::PlanResult toPlanResult(const baselines::GridPlanResult& r, double startTheta) {
  core::PlanResult out;
  out.status = r.status;
  out.message = r.message;
  out.stats.expansions = r.expansions;
  out.stats.seconds = r.seconds;
  const auto& pts = r.path.points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::size_t j = i + 1 < pts.size() ? i + 1 : i;
    const std::size_t k = i + 1 < pts.size() ? i : (i > 0 ? i - 1 : i);
    const double theta = (j == k) ? startTheta : std::atan2(pts[j].y - pts[k].y, pts[j].x - pts[k].x);
    out.plan.poses.push_back({pts[i].x, pts[i].y, theta});
  }
  if (!out.plan.poses.empty()) {
    out.plan.poses.front().theta = startTheta;
    out.plan.densePoses = out.plan.poses;
    out.plan.cost = r.path.cost;
    out.plan.cumulativeCost = r.path.cumulativeCost;
    out.plan.length_m = r.path.length_m;
  }
  return out;
}

core::PlanResult toPlanResult(const baselines::OmplPlanResult& r) {
  core::PlanResult out;
  out.status = r.status;
  out.message = r.message;
  out.stats.seconds = r.seconds;
  out.plan.poses = r.poses;
  out.plan.densePoses = r.densePoses;
  out.plan.cost = r.cost;
  out.plan.length_m = r.length_m;
  return out;
}

std::optional<PlannerKind> builtinPlannerKind(const std::string& name) {
  if (name == "lattice" || name == "astar" || name == "wastar" || name == "arastar") return PlannerKind::Lattice;
  if (name == "grid" || name == "dijkstra") return PlannerKind::Grid;
  if (baselines::parseOmplAlgorithm(name)) return PlannerKind::Ompl;
  return std::nullopt;
}

PlannerRegistry PlannerRegistry::withBuiltins() {
  using Alg = lattice::PlannerParams::Algorithm;
  using Ompl = baselines::OmplPlannerParams::Algorithm;
  PlannerRegistry reg;
  reg.add("lattice", [](const std::string& n, const PlannerInputs& in, const PlannerConfig& c) {
    return makeLattice(n, in, c.lattice);
  });
  for (const auto& [name, alg] : {std::pair{"astar", Alg::AStar}, {"wastar", Alg::WeightedAStar}, {"arastar", Alg::ARAStar}})
    reg.add(name, [alg = alg](const std::string& n, const PlannerInputs& in, const PlannerConfig& c) {
      lattice::PlannerParams p = c.lattice;
      p.algorithm = alg;
      return makeLattice(n, in, p);
    });
  reg.add("grid", [](const std::string& n, const PlannerInputs& in, const PlannerConfig& c) {
    return makeGrid(n, in, c.grid, true);
  });
  reg.add("dijkstra", [](const std::string& n, const PlannerInputs& in, const PlannerConfig& c) {
    return makeGrid(n, in, c.grid, false);
  });
  for (const auto& [name, alg] : {std::pair{"rrtstar", Ompl::RRTStar}, {"bitstar", Ompl::BITStar}, {"prmstar", Ompl::PRMStar}})
    reg.add(name, [alg = alg](const std::string& n, const PlannerInputs& in, const PlannerConfig& c) {
      return makeOmpl(n, in, c.ompl, alg);
    });
  return reg;
}

const PlannerRegistry& PlannerRegistry::builtins() {
  static const PlannerRegistry reg = withBuiltins();
  return reg;
}

void PlannerRegistry::add(const std::string& name, PlannerFactory factory) { factories_[name] = std::move(factory); }

std::vector<std::string> PlannerRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, f] : factories_) out.push_back(name);
  return out;
}

core::Expected<std::unique_ptr<core::Planner>> PlannerRegistry::create(const std::string& name, const PlannerInputs& inputs,
                                                                       const PlannerConfig& config) const {
  const auto it = factories_.find(name);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    return core::makeError("unknown planner '" + name + "' (known: " + known + ")");
  }
  return it->second(name, inputs, config);
}

}  // namespace latnav::navstack
