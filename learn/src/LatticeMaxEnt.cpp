#include "latnav/learn/LatticeMaxEnt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

#include "TrainLoop.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"

namespace latnav::learn {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
//! States whose hard cost through them exceeds the demonstration's by more than this are left out.
constexpr double kRelevantNats = 30.0;

enum Term : std::size_t { kLength = 0, kTurn = 1, kTurnInPlace = 2, kReverse = 3 };

std::size_t stateIndex(int x, int y, int h, int w, int hgt) {
  return (static_cast<std::size_t>(h) * static_cast<std::size_t>(hgt) + static_cast<std::size_t>(y)) *
             static_cast<std::size_t>(w) +
         static_cast<std::size_t>(x);
}

double inPlaceTurn(const primitives::MotionPrimitive& p) { return p.length_m < 1e-9 ? p.turn_rad : 0.0; }

//! Distance from p to the segment ab, and the parameter of the nearest point.
double segmentDistance(double px, double py, const core::Pose2& a, const core::Pose2& b) {
  const double vx = b.x - a.x, vy = b.y - a.y;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0.0 ? ((px - a.x) * vx + (py - a.y) * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = a.x + t * vx - px, dy = a.y + t * vy - py;
  return std::sqrt(dx * dx + dy * dy);
}

double pointToPolyline(double px, double py, const std::vector<core::Pose2>& line) {
  if (line.size() == 1) return std::hypot(px - line[0].x, py - line[0].y);
  double best = kInf;
  for (std::size_t i = 1; i < line.size(); ++i) best = std::min(best, segmentDistance(px, py, line[i - 1], line[i]));
  return best;
}

}  // namespace

const char* primitiveTermName(std::size_t term) {
  static const char* const kNames[kPrimitiveTerms] = {"length", "turn", "turn_in_place", "reverse"};
  return term < kPrimitiveTerms ? kNames[term] : "?";
}

const char* primitiveTermUnit(std::size_t term) {
  return term == kTurn || term == kTurnInPlace ? "nats per rad" : "nats per cell length";
}

std::array<double, kPrimitiveTerms> primitiveMeasures(const primitives::MotionPrimitive& p, double resolution_m) {
  std::array<double, kPrimitiveTerms> m{};
  const double cells = p.length_m / resolution_m;
  const double inPlace = inPlaceTurn(p);
  m[kLength] = cells;
  m[kTurn] = p.turn_rad - inPlace;
  m[kTurnInPlace] = inPlace;
  m[kReverse] = p.kind == primitives::PrimitiveKind::Reverse ? cells : 0.0;
  return m;
}

double primitiveFixedCost(const std::array<double, kPrimitiveTerms>& measures, const double* terms,
                          double minTurnInPlaceCost) {
  double c = minTurnInPlaceCost * measures[kTurnInPlace];
  for (std::size_t j = 0; j < kPrimitiveTerms; ++j) c += terms[j] * measures[j];
  return c;
}

double floorRowSum(const primitives::MotionPrimitiveSet& primitives, const LatticeModelOptions& model) {
  double worst = 0.0;
  for (int h = 0; h < primitives.headingCount(); ++h) {
    double sum = 0.0;
    for (const auto& p : primitives.primitivesFrom(h))
      sum += std::exp(-(model.minStepCost * p.length_m / primitives.resolution() + model.minTurnInPlaceCost * inPlaceTurn(p)));
    worst = std::max(worst, sum);
  }
  return worst;
}

std::size_t latticeParameterCount(const perception::FeatureStack& stack, const LatticeModelOptions& model) {
  return stack.count() + kPrimitiveTerms + model.headingFeatures.size();
}

int LatticeDemonstration::startHeading() const {
  return steps.empty() ? 0 : env->action(steps.front().action).startHeading;
}

std::vector<core::Pose2> LatticeDemonstration::poses() const {
  std::vector<core::Pose2> out;
  const auto& g = env->geometry();
  for (const auto& st : steps) {
    const auto& a = env->action(st.action);
    const auto& p = env->primitives().all()[a.primitive];
    const core::Point2 c = g.cellCenter(st.x, st.y);
    for (std::size_t i = out.empty() ? 0 : 1; i < p.poses.size(); ++i)
      out.push_back({c.x + p.poses[i].x, c.y + p.poses[i].y, p.poses[i].theta});
  }
  return out;
}

core::Expected<LatticeDemonstration> makeLatticeDemonstration(
    std::string name, const core::Trajectory& trajectory, std::shared_ptr<const perception::FeatureStack> stack,
    const core::Grid<std::uint8_t>& lethal, primitives::MotionPrimitiveSetPtr primitives,
    const core::Polygon& footprint, const LatticeProjectionOptions& options, const LatticeModelOptions& model,
    const DemonstrationOptions& gridOptions) {
  if (!primitives) return core::makeError("demonstration " + name + ": no motion primitives");
  if (!stack) return core::makeError("demonstration " + name + ": no feature stack");
  auto gridDemo = makeDemonstration(name, trajectory, stack, lethal, gridOptions);
  if (!gridDemo) return gridDemo.error();
  return projectDemonstration(std::move(*gridDemo), trajectory, std::move(primitives), footprint, options, model);
}

namespace {

//! What projectDemonstration refuses before it starts, with why.
core::Status checkProjection(const std::string& name, const primitives::MotionPrimitiveSetPtr& primitives,
                             const core::GridGeometry& geo, const LatticeProjectionOptions& options,
                             const LatticeModelOptions& model, double band, double maxFit) {
  const double res = geo.resolution_m;
  if (!primitives) return core::makeError("demonstration " + name + ": no motion primitives");
  if (std::fabs(primitives->resolution() - res) > 1e-9 * res)
    return core::makeError("demonstration " + name + ": the motion primitives are for " +
                           core::formatG(primitives->resolution()) + " m cells, the feature stack has " +
                           core::formatG(res) + " m (expected the same resolution)");
  if (!(model.minStepCost > 0.0) || !(model.minTurnInPlaceCost > 0.0) || !std::isfinite(model.minStepCost) ||
      !std::isfinite(model.minTurnInPlaceCost))
    return core::makeError("lattice model: the floors (min step cost, min turn-in-place cost) must be finite and > 0");
  if (const double rowSum = floorRowSum(*primitives, model); !(rowSum < 1.0))
    return core::makeError("lattice model: with min step cost " + core::formatG(model.minStepCost) +
                           " and min turn-in-place cost " + core::formatG(model.minTurnInPlaceCost) +
                           " nats/rad the primitives' floor costs sum to " + core::formatG(rowSum) +
                           " (sum of exp(-cost) from one heading; expected < 1, or the soft values diverge)");
  if (!std::isfinite(band) || !std::isfinite(maxFit) || !std::isfinite(options.headingWeight) || options.headingWeight < 0.0)
    return core::makeError("demonstration " + name + ": the projection's band, fit bound and heading weight must be finite");
  return core::Ok{};
}

//! Per cell near the trajectory (within `band` and a cell): the distance of its centre to the
//! trajectory, and the trajectory's heading at the nearest segment; +inf elsewhere.
struct Corridor {
  std::vector<double> dist, yaw;
};
Corridor corridorAround(const std::vector<core::Pose2>& line, const core::GridGeometry& geo, double band) {
  const double res = geo.resolution_m;
  const int w = geo.width, hgt = geo.height;
  const int reach = static_cast<int>(std::ceil(band / res)) + 1;
  Corridor out{std::vector<double>(geo.cellCount(), kInf), std::vector<double>(geo.cellCount(), 0.0)};
  auto& dist = out.dist;
  auto& yaw = out.yaw;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const core::Pose2& a = line[i];
    const core::Pose2& b = line[std::min(i + 1, line.size() - 1)];
    const auto ca = geo.worldToCellUnchecked({a.x, a.y}), cb = geo.worldToCellUnchecked({b.x, b.y});
    const int x0 = std::max(0, std::min(ca.x, cb.x) - reach), x1 = std::min(w - 1, std::max(ca.x, cb.x) + reach);
    const int y0 = std::max(0, std::min(ca.y, cb.y) - reach), y1 = std::min(hgt - 1, std::max(ca.y, cb.y) + reach);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const core::Point2 c = geo.cellCenter(x, y);
        const double d = segmentDistance(c.x, c.y, a, b);
        const std::size_t k = geo.index(x, y);
        if (d < dist[k]) {
          dist[k] = d;
          yaw[k] = a.theta;
        }
      }
  }
  return out;
}

//! The cheapest chain of the lattice's actions from the start state to the goal cell whose centre
//! cells stay in the corridor (Dijkstra over the lattice's states), as steps; empty: none.
std::vector<LatticeDemonstration::Step> cheapestChain(const lattice::LatticeEnvironment& E, const Corridor& corridor,
                                                      core::CellIndex start, int startH, core::CellIndex goal,
                                                      double band, double headingWeight) {
  const auto& geo = E.grid().geometry();
  const double res = geo.resolution_m;
  const int w = geo.width, hgt = geo.height;
  const auto& primitives = E.primitives();
  const auto& dist = corridor.dist;
  const auto& yaw = corridor.yaw;
  const int nh = E.headingCount();
  const std::size_t nStates = static_cast<std::size_t>(w) * static_cast<std::size_t>(hgt) * static_cast<std::size_t>(nh);
  std::vector<double> best(nStates, kInf);
  std::vector<std::uint32_t> parentAction(nStates, kNone);
  std::vector<std::uint32_t> parentState(nStates, kNone);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const std::size_t s0 = stateIndex(start.x, start.y, startH, w, hgt);
  best[s0] = 0.0;
  open.push({0.0, s0});
  std::size_t reached = kNone;
  while (!open.empty()) {
    const auto [d, s] = open.top();
    open.pop();
    if (d > best[s]) continue;
    const int x = static_cast<int>(s % static_cast<std::size_t>(w));
    const int y = static_cast<int>((s / static_cast<std::size_t>(w)) % static_cast<std::size_t>(hgt));
    const int h = static_cast<int>(s / (static_cast<std::size_t>(w) * static_cast<std::size_t>(hgt)));
    if (x == goal.x && y == goal.y && s != s0) {
      reached = s;
      break;
    }
    for (std::uint32_t ai = E.actionBegin(h); ai < E.actionBegin(h + 1); ++ai) {
      const auto& a = E.action(ai);
      if (!std::isfinite(E.actionCost(x, y, a))) continue;
      double c = 0.0;
      const auto cells = E.centerCells(a);
      const auto lens = E.centerLengths(a);
      bool inBand = true;
      for (std::size_t k = 0; k < cells.size() && inBand; ++k) {
        const std::size_t idx = geo.index(x + cells[k].dx, y + cells[k].dy);
        if (!(dist[idx] <= band)) inBand = false;
        const double q = dist[idx] / band;
        c += (0.1 + q * q) * static_cast<double>(lens[k]) / res;
      }
      const int ex = x + a.dx, ey = y + a.dy;
      const std::size_t endIdx = geo.index(ex, ey);
      if (!inBand || !(dist[endIdx] <= band)) continue;
      const double dh = core::normalizeAngle(primitives.headings().angle(a.endHeading) - yaw[endIdx]);
      c += headingWeight * dh * dh + 0.1 * inPlaceTurn(primitives.all()[a.primitive]);
      const std::size_t t = stateIndex(ex, ey, a.endHeading, w, hgt);
      if (d + c < best[t]) {
        best[t] = d + c;
        parentAction[t] = ai;
        parentState[t] = static_cast<std::uint32_t>(s);
        open.push({d + c, t});
      }
    }
  }
  std::vector<LatticeDemonstration::Step> steps;
  if (reached == kNone) return steps;
  for (std::size_t s = reached; s != s0;) {
    const std::size_t p = parentState[s];
    steps.push_back({static_cast<int>(p % static_cast<std::size_t>(w)),
                         static_cast<int>((p / static_cast<std::size_t>(w)) % static_cast<std::size_t>(hgt)),
                         parentAction[s]});
    s = p;
  }
  std::reverse(steps.begin(), steps.end());
  return steps;
}

}  // namespace

core::Expected<LatticeDemonstration> projectDemonstration(Demonstration gridDemo, const core::Trajectory& trajectory,
                                                          primitives::MotionPrimitiveSetPtr primitives,
                                                          const core::Polygon& footprint,
                                                          const LatticeProjectionOptions& options,
                                                          const LatticeModelOptions& model) {
  const std::string name = gridDemo.name;
  const auto stack = gridDemo.stack;
  const auto& geo = stack->geometry();
  const double res = geo.resolution_m;
  const double band = options.band_m > 0.0 ? options.band_m : 3.0 * res;
  const double maxFit = options.maxFitError_m > 0.0 ? options.maxFitError_m : 1.5 * res;
  if (auto ok = checkProjection(name, primitives, geo, options, model, band, maxFit); !ok) return ok.error();
  LatticeDemonstration out;
  if (!model.headingFeatures.empty()) {
    auto hf = computeHeadingFeatures(*stack, model.headingFeatures, primitives->headings());
    if (!hf) return core::makeError("demonstration " + name + ": " + hf.error().message);
    out.heading = std::make_shared<const HeadingFeatures>(std::move(*hf));
  }
  out.grid = std::move(gridDemo);
  auto passGrid = std::make_shared<core::CostGrid>(geo, 0.0f);
  for (std::size_t i = 0; i < passGrid->size(); ++i)
    if (!out.grid.passable[i]) (*passGrid)[i] = std::numeric_limits<float>::infinity();
  auto env = lattice::LatticeEnvironment::create(passGrid, primitives, footprint, lattice::CostMode::integralMode());
  if (!env) return core::makeError("demonstration " + name + ": " + env.error().message);
  out.env = std::make_shared<const lattice::LatticeEnvironment>(std::move(*env));
  out.validity = std::make_shared<const std::vector<std::uint64_t>>(out.env->actionValidity());
  const auto& E = *out.env;

  // The trajectory up to its first visit of the goal cell (as the grid demonstration cuts it).
  const core::CellIndex goal = out.grid.goal();
  out.goalX = goal.x;
  out.goalY = goal.y;
  std::vector<core::Pose2> line;
  for (const auto& p : trajectory.poses) {
    line.push_back(p);
    const auto c = geo.worldToCell({p.x, p.y});
    if (c && c->x == goal.x && c->y == goal.y) break;
  }
  const core::CellIndex start = out.grid.start();
  out.steps = cheapestChain(E, corridorAround(line, geo, band), start,
                            primitives->headings().nearestBin(line.front().theta), goal, band, options.headingWeight);
  if (out.steps.empty())
    return core::makeError("demonstration " + name + ": no chain of the motion primitives (" + primitives->source +
                           ") stays within " + core::formatG(band) + " m of the trajectory from cell (" +
                           std::to_string(start.x) + ", " + std::to_string(start.y) + ") to the goal cell (" +
                           std::to_string(goal.x) + ", " + std::to_string(goal.y) +
                           ") (a wider band, or primitives that can follow it)");
  // The fit, both resampled at a quarter cell (the trajectory's poses may be far apart).
  const auto chain = out.poses();
  const auto points = [](const std::vector<core::Pose2>& poses) {
    std::vector<core::Point2> p;
    p.reserve(poses.size());
    for (const auto& q : poses) p.push_back({q.x, q.y});
    return p;
  };
  out.fitMhd_m = core::modifiedHausdorff(core::resamplePolyline(points(chain), res / 4.0),
                                         core::resamplePolyline(points(line), res / 4.0));
  for (const auto& p : chain) out.fitMax_m = std::max(out.fitMax_m, pointToPolyline(p.x, p.y, line));
  if (out.fitMhd_m > maxFit)
    return core::makeError("demonstration " + name + ": its primitive chain fits the trajectory to " +
                           core::formatG(out.fitMhd_m) + " m (modified Hausdorff distance; expected at most " +
                           core::formatG(maxFit) + " m)");
  return out;
}

namespace {

// One evaluation of a lattice demonstration (evaluateLatticeDemonstration), step by step: the
// model's costs, the states kept (from hard costs, or an earlier evaluation's), the edges among
// them, the backward and forward passes, the warm start for the next evaluation, the gradient.
class LatticeSolve {
 public:
  //! How a step ended: go on, fail (ev says why), or solve again from a cold start.
  enum class Step { Next, Failed, ColdInstead };

  LatticeSolve(const std::vector<double>& paramsIn, const LatticeDemonstration& demoIn, LatticeWorkspace& wsIn,
               const LatticeModelOptions& modelIn, const SolverOptions& solverIn, LatticeEvaluation& evIn)
      : params(paramsIn), demo(demoIn), ws(wsIn), model(modelIn), solver(solverIn), ev(evIn), E(*demoIn.env),
        stack(*demoIn.grid.stack), geo(stack.geometry()), w(geo.width), hgt(geo.height), nh(E.headingCount()),
        nCells(geo.cellCount()), nf(stack.count()), nA(E.actions().size()),
        nStates(nCells * static_cast<std::size_t>(nh)), res(geo.resolution_m), hf(demoIn.heading.get()),
        nhf(hf ? hf->count() : 0), goalCell(geo.index(demoIn.goalX, demoIn.goalY)),
        startState(static_cast<std::size_t>(demoIn.startHeading()) * nCells +
                   geo.index(demoIn.steps.front().x, demoIn.steps.front().y)) {}

  //! Cell costs (per travel bin with heading features), the per-primitive weights, each action's
  //! map-independent cost and its centre-line table. False: params too short for the model.
  bool prepareCosts() {
    const auto& prims = E.primitives().all();
    // Cell costs and the per-primitive weights.
    ws.expU.resize(nCells);
    ws.cellCost.resize(nCells);
    for (std::size_t c = 0; c < nCells; ++c) {
      const double u = rewardExponent(params.data(), stack.features(c), nf);
      const double e = learnedCostPart(u);  // the gradient's factor; c = modelCellCost(u, c_min)
      ws.expU[c] = u < kMaxExponent ? e : 0.0;
      ws.cellCost[c] = model.minStepCost + e;
    }
    // Heading features: the cell costs per (travel bin, cell).
    if (hf && params.size() < nf + kPrimitiveTerms + nhf) return false;
    // Heading terms exp(eta_H) per cell length where psi = 1, outside the exponent like the
    // primitive terms (positive, so the floors keep the model well posed).
    headingWeight.assign(nhf, 0.0);
    headingExp.assign(nhf, 0.0);
    for (std::size_t f = 0; f < nhf; ++f) {
      const double u = params[nf + kPrimitiveTerms + f];
      headingWeight[f] = learnedCostPart(u);
      headingExp[f] = u < kMaxExponent ? headingWeight[f] : 0.0;
    }
    if (hf) {
      const std::size_t nb = static_cast<std::size_t>(hf->headingCount);
      ws.cellCostH.resize(nb * nCells);
      for (std::size_t b = 0; b < nb; ++b)
        for (std::size_t c = 0; c < nCells; ++c) {
          double cost = ws.cellCost[c];
          for (std::size_t f = 0; f < nhf; ++f) cost += headingWeight[f] * static_cast<double>(hf->at(f, static_cast<int>(b), c));
          ws.cellCostH[b * nCells + c] = cost;
        }
    }
    for (std::size_t j = 0; j < kPrimitiveTerms; ++j) {
      const double u = params[nf + j];
      termWeight[j] = learnedCostPart(u);
      termExp[j] = u < kMaxExponent ? termWeight[j] : 0.0;
    }
    // Per action: the part of its cost that does not depend on the map.
    ws.fixedCost.resize(nA);
    ws.measures.resize(nA);
    for (std::size_t ai = 0; ai < nA; ++ai) {
      ws.measures[ai] = primitiveMeasures(prims[E.action(static_cast<std::uint32_t>(ai)).primitive], res);
      ws.fixedCost[ai] = primitiveFixedCost(ws.measures[ai], termWeight.data(), model.minTurnInPlaceCost);
    }
    // Per centre-line entry: its weight (cell lengths) and its cell's offset in the cost table.
    std::uint32_t centerEntries = 0;
    for (std::size_t ai = 0; ai < nA; ++ai) centerEntries = std::max(centerEntries, E.action(static_cast<std::uint32_t>(ai)).centerEnd);
    ws.centerWeight.resize(centerEntries);
    ws.centerOffset.resize(centerEntries);
    for (std::size_t ai = 0; ai < nA; ++ai) {
      const auto& a = E.action(static_cast<std::uint32_t>(ai));
      const auto cells = E.centerCells(a);
      const auto lens = E.centerLengths(a);
      const auto bins = E.centerTravelBins(a);
      for (std::size_t k = 0; k < cells.size(); ++k) {
        ws.centerWeight[a.centerBegin + k] = static_cast<double>(lens[k]) / res;
        ws.centerOffset[a.centerBegin + k] = static_cast<std::ptrdiff_t>(cells[k].dy) * w + cells[k].dx +
                                             (hf ? static_cast<std::ptrdiff_t>(bins[k]) * static_cast<std::ptrdiff_t>(nCells) : 0);
      }
    }
    costTable = hf ? ws.cellCostH.data() : ws.cellCost.data();
    validBits = demo.validity && demo.validity->size() == nCells * E.validityWords() ? demo.validity->data() : nullptr;
    validWords = E.validityWords();
    return true;
  }

  //! C(s, a) from cell (x, y) (inside the map); +inf where the planner's action is invalid.
  double edgeCost(int x, int y, std::uint32_t ai) const {
    const auto& a = E.action(ai);
    const std::size_t cell = geo.index(x, y);
    if (validBits != nullptr) {
      if (((validBits[cell * validWords + ai / 64] >> (ai % 64)) & 1u) == 0) return kInf;
    } else if (!std::isfinite(E.actionCost(x, y, a))) {
      return kInf;
    }
    double c = ws.fixedCost[ai];
    const double* at = costTable + cell;
    for (std::uint32_t k = a.centerBegin; k < a.centerEnd; ++k) c += ws.centerWeight[k] * at[ws.centerOffset[k]];
    return c;
  }

  //! The states kept, cold: hard values B (Dijkstra backwards from the goal cell, every heading,
  //! absorbing) and F from the start within `limit`, the tighter bound, sorted by B (the
  //! potential). False: the start is beyond the bound.
  bool coldStates(double limit) {
    // Hard values B: Dijkstra backwards from the goal cell (every heading; absorbing).
    ws.hard.assign(nStates, kInf);
    auto& heap = ws.heap;
    heap.clear();
    const auto push = [&](double d, std::size_t s) { heap.push(d, static_cast<std::uint32_t>(s)); };
    for (int h = 0; h < nh; ++h) {
      ws.hard[static_cast<std::size_t>(h) * nCells + goalCell] = 0.0;
      push(0.0, static_cast<std::size_t>(h) * nCells + goalCell);
    }
    // A state's cost from the start is at least its straight-line distance from the start cell in
    // cell lengths times the cheapest cost per cell length, c_min + the length term (a primitive's
    // centre line is at least as long as its displacement; every other term is >= 0). States whose
    // B plus that bound exceeds the limit cannot be kept, and no kept state's optimal path to the
    // goal passes through one (F + B never decreases along it), so the search leaves them out: an
    // ellipse round start and goal instead of a disc round the goal.
    const int startX = demo.steps.front().x, startY = demo.steps.front().y;
    const double boundPerCell = (model.minStepCost + termWeight[kLength]) * (1.0 - 1e-9);
    while (!heap.empty()) {
      const auto [d, s] = heap.pop();
      if (d > ws.hard[s]) continue;
      if (d > limit) break;
      int x, y, h;
      decode(s, x, y, h);
      for (std::uint32_t k = E.incomingBegin(h); k < E.incomingBegin(h + 1); ++k) {
        const std::uint32_t ai = E.incomingAction(k);
        const auto& a = E.action(ai);
        const int sx = x - a.dx, sy = y - a.dy;
        if (sx < 0 || sy < 0 || sx >= w || sy >= hgt) continue;
        if (sx == demo.goalX && sy == demo.goalY) continue;
        const std::size_t src = static_cast<std::size_t>(a.startHeading) * nCells + geo.index(sx, sy);
        const double c = edgeCost(sx, sy, ai);
        const double nd = d + c;
        if (nd < ws.hard[src]) {
          const double ddx = sx - startX, ddy = sy - startY;
          if (nd + boundPerCell * std::sqrt(ddx * ddx + ddy * ddy) > limit)
            continue;
          ws.hard[src] = nd;
          push(nd, src);
        }
      }
    }
    if (!(ws.hard[startState] <= limit)) return false;
    // Hard costs F from the start, over the states within the bound: they are the states kept.
    ws.fromStart.assign(nStates, kInf);
    ws.fromStart[startState] = 0.0;
    push(0.0, startState);
    ws.order.clear();
    while (!heap.empty()) {
      const auto [d, s] = heap.pop();
      if (d > ws.fromStart[s]) continue;
      ws.order.push_back(static_cast<std::uint32_t>(s));
      if (isGoal(s)) continue;
      int x, y, h;
      decode(s, x, y, h);
      for (std::uint32_t ai = E.actionBegin(h); ai < E.actionBegin(h + 1); ++ai) {
        const auto& a = E.action(ai);
        const int ex = x + a.dx, ey = y + a.dy;
        if (ex < 0 || ey < 0 || ex >= w || ey >= hgt) continue;
        const std::size_t t = static_cast<std::size_t>(a.endHeading) * nCells + geo.index(ex, ey);
        if (!(ws.hard[t] < kInf)) continue;
        const double c = edgeCost(x, y, ai);
        if (d + c < ws.fromStart[t] && d + c + ws.hard[t] <= limit) {
          ws.fromStart[t] = d + c;
          push(d + c, t);
        }
      }
    }
    // Now that F is known, the tighter bound the grid learner uses: 30 nats above the largest
    // F + B among the start and the demonstration's states (F <= the chain's prefix cost).
    if (!solver.wholeMap) {
      double tight = ws.hard[startState];
      for (const auto& st : demo.steps) {
        const std::size_t s = static_cast<std::size_t>(E.action(st.action).startHeading) * nCells + geo.index(st.x, st.y);
        tight = std::max(tight, ws.fromStart[s] + ws.hard[s]);
      }
      tight += kRelevantNats;
      ws.order.erase(std::remove_if(ws.order.begin(), ws.order.end(),
                                    [&](std::uint32_t s) { return !(ws.fromStart[s] + ws.hard[s] <= tight); }),
                     ws.order.end());
    }
    // The kept states by increasing B: the reference potential.
    std::sort(ws.order.begin(), ws.order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return ws.hard[a] < ws.hard[b] || (ws.hard[a] == ws.hard[b] && a < b);
    });
    ws.potential.resize(ws.order.size());
    for (std::size_t r = 0; r < ws.order.size(); ++r) ws.potential[r] = ws.hard[ws.order[r]];
    return true;
  }

  //! The edges among the kept states by rank, with their coefficients exp(P(s) - P(t) - C).
  void buildEdges() {
    const std::size_t n = ws.order.size();
    ws.rowBegin.assign(n + 1, 0);
    ws.edgeTo.clear();
    ws.edgeFrom.clear();
    ws.edgeIndex.clear();
    ws.coef.clear();
    for (std::size_t r = 0; r < n; ++r) {
      ws.rowBegin[r] = static_cast<std::uint32_t>(ws.edgeTo.size());
      const std::size_t s = ws.order[r];
      if (isGoal(s)) continue;
      int x, y, h;
      decode(s, x, y, h);
      const std::size_t cell = s % nCells;
      for (std::uint32_t ai = E.actionBegin(h); ai < E.actionBegin(h + 1); ++ai) {
        const auto& a = E.action(ai);
        const int ex = x + a.dx, ey = y + a.dy;
        if (ex < 0 || ey < 0 || ex >= w || ey >= hgt) continue;
        const std::size_t t = static_cast<std::size_t>(a.endHeading) * nCells + geo.index(ex, ey);
        if (ws.rank[t] == kNone) continue;
        const double c = edgeCost(x, y, ai);
        if (!std::isfinite(c)) continue;
        ws.edgeTo.push_back(ws.rank[t]);
        ws.edgeFrom.push_back(static_cast<std::uint32_t>(r));
        ws.edgeIndex.push_back(static_cast<std::uint32_t>(cell * nA + ai));
        ws.coef.push_back(std::exp(ws.potential[r] - ws.potential[ws.rank[t]] - c));
      }
    }
    ws.rowBegin[n] = static_cast<std::uint32_t>(ws.edgeTo.size());
  }

  //! A pass limit or deadline that is reached is reported (LL NaN), never used.
  bool outOfPasses(int sweep, int& passes) {
    if (sweep <= solver.maxSweeps && core::StopCondition::Clock::now() <= solver.deadline) return false;
    ev.status = sweep > solver.maxSweeps ? SolveStatus::NotConverged : SolveStatus::Aborted;
    ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
    passes = sweep - 1;
    return true;
  }

  Step backward(bool warmStart) {
    const std::size_t n = ws.order.size();
    // Backward: y = exp(B - W) by Gauss-Seidel in rank order from y = 1.
    ws.scaled.assign(n, 1.0);
    for (int sweep = 1;; ++sweep) {
      if (outOfPasses(sweep, ev.backwardSweeps)) return Step::Failed;
      // The largest and smallest v / y of the pass: its change is the larger of their logs' sizes,
      // two logs per pass (cold, y only grows: the smallest stays 1).
      double up = 1.0, down = 1.0;
      for (std::size_t r = 0; r < n; ++r) {
        const std::uint32_t b = ws.rowBegin[r], e = ws.rowBegin[r + 1];
        if (b == e) continue;
        double v = 0.0;
        for (std::uint32_t k = b; k < e; ++k) v += ws.coef[k] * ws.scaled[ws.edgeTo[k]];
        const double q = v / ws.scaled[r];
        up = std::max(up, q);
        down = std::min(down, q);
        ws.scaled[r] = v;
      }
      const double change = std::max(std::log(up), -std::log(down));
      ev.backwardSweeps = sweep;
      if (warmStart && !std::isfinite(change)) return Step::ColdInstead;  // y under- or overflowed
      const double ys = ws.scaled[ws.rank[startState]];
      if (!(ys < solver.scaledLimit) || !(ys > 1.0 / solver.scaledLimit)) {
        if (warmStart) return Step::ColdInstead;  // W moved too far from the potential for y
        ev.status = SolveStatus::NotConverged;
        ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
        return Step::Failed;
      }
      if (change < solver.tolerance) break;
    }
    if (warmStart)
      for (std::size_t r = 0; r < n; ++r)
        if (!(ws.scaled[r] > 0.0) || !std::isfinite(ws.scaled[r])) return Step::ColdInstead;
    for (std::size_t r = 0; r < n; ++r) ws.value[ws.order[r]] = ws.potential[r] - std::log(ws.scaled[r]);
    return Step::Next;
  }

  Step forward(bool warmStart, const LatticeWarmStart* warm) {
    const std::size_t n = ws.order.size();
    // Forward: G = D / y solves G(t) = [t = start] / y(t) + sum_{edges s -> t} G(s) coef, by
    // Gauss-Seidel in decreasing rank order (the mass flows towards the goal), pushed along the
    // rows' own edges instead of pulled through a transposed copy: acc(t) collects G(s) coef from
    // the sources before t in the pass, and from those after it in the pass before; t takes it when
    // its turn comes, so each pass is exactly a Gauss-Seidel pass of the transposed system.
    const std::uint32_t startRank = ws.rank[startState];
    ws.flow.assign(n, 0.0);
    ws.acc.assign(n, 0.0);
    if (warmStart) {
      // G from the earlier D (same ranks); the sources after t in the order reach t from it.
      for (std::size_t r = 0; r < n; ++r) ws.flow[r] = warm->visits[r] / ws.scaled[r];
      for (std::size_t r = 0; r < n; ++r)
        for (std::uint32_t k = ws.rowBegin[r]; k < ws.rowBegin[r + 1]; ++k)
          if (ws.edgeTo[k] > r) ws.acc[ws.edgeTo[k]] += ws.flow[r] * ws.coef[k];
    }
    for (int sweep = 1;; ++sweep) {
      if (outOfPasses(sweep, ev.forwardSweeps)) return Step::Failed;
      double change = 0.0;
      for (std::size_t r = n; r-- > 0;) {
        const double g = (r == startRank ? 1.0 / ws.scaled[r] : 0.0) + ws.acc[r];
        ws.acc[r] = 0.0;
        change = std::max(change, std::fabs(g - ws.flow[r]) * ws.scaled[r]);
        ws.flow[r] = g;
        for (std::uint32_t k = ws.rowBegin[r]; k < ws.rowBegin[r + 1]; ++k) ws.acc[ws.edgeTo[k]] += g * ws.coef[k];
      }
      ev.forwardSweeps = sweep;
      if (change < solver.tolerance) break;
    }
    for (std::size_t r = 0; r < n; ++r) {
      ws.visits[ws.order[r]] = ws.flow[r] * ws.scaled[r];
      if (isGoal(ws.order[r])) ev.absorbed += ws.visits[ws.order[r]];
    }
    return Step::Next;
  }

  //! The states by their new W, with W and D, for the next evaluation.
  void saveWarmStart(LatticeWarmStart& warmOut, bool warmStart) const {
    LatticeWarmStart* warm = &warmOut;
    const std::size_t n = ws.order.size();
    // The states by their new W, with W and D, for the next evaluation.
    ws.byValue.resize(n);
    for (std::uint32_t r = 0; r < n; ++r) ws.byValue[r] = r;
    std::sort(ws.byValue.begin(), ws.byValue.end(), [&](std::uint32_t a, std::uint32_t b) {
      const double va = ws.value[ws.order[a]], vb = ws.value[ws.order[b]];
      return va < vb || (va == vb && ws.order[a] < ws.order[b]);
    });
    warm->states.resize(n);
    warm->value.resize(n);
    warm->visits.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t s = ws.order[ws.byValue[k]];
      warm->states[k] = s;
      warm->value[k] = ws.value[s];
      warm->visits[k] = ws.visits[s];
    }
    warm->age = warmStart ? warm->age + 1 : 0;
  }

  //! Adds expected minus demonstrated dC/dparameter to g.
  void gradient(std::vector<double>& g) {
    // Gradient: expected minus demonstrated dC/dparameter.
    const std::size_t nBins = hf ? static_cast<std::size_t>(hf->headingCount) : 1;
    ws.cellEntries.assign(nBins * nCells, 0.0);  // per (bin, cell) with heading features
    std::array<double, kPrimitiveTerms> termGrad{};
    const auto addAction = [&](std::size_t cell, std::uint32_t ai, double count) {
      const auto& a = E.action(ai);
      const auto cells = E.centerCells(a);
      const auto lens = E.centerLengths(a);
      const auto bins = E.centerTravelBins(a);
      const int x = static_cast<int>(cell % static_cast<std::size_t>(w)), y = static_cast<int>(cell / static_cast<std::size_t>(w));
      for (std::size_t k = 0; k < cells.size(); ++k)
        ws.cellEntries[(hf ? bins[k] * nCells : 0) + geo.index(x + cells[k].dx, y + cells[k].dy)] +=
            count * static_cast<double>(lens[k]) / res;
      const auto& m = ws.measures[ai];
      for (std::size_t j = 0; j < kPrimitiveTerms; ++j) termGrad[j] += count * termExp[j] * m[j];
    };
    for (std::size_t k = 0; k < ws.edgeTo.size(); ++k) {
      const double count = ws.flow[ws.edgeFrom[k]] * ws.coef[k] * ws.scaled[ws.edgeTo[k]];
      if (count == 0.0) continue;
      addAction(ws.edgeIndex[k] / nA, static_cast<std::uint32_t>(ws.edgeIndex[k] % nA), count);
    }
    for (const auto& st : demo.steps) addAction(geo.index(st.x, st.y), st.action, -1.0);
    for (std::size_t b = 0; b < nBins; ++b)
      for (std::size_t c = 0; c < nCells; ++c) {
        const std::size_t i = b * nCells + c;
        const double entries = ws.cellEntries[i];
        if (entries == 0.0) continue;
        for (std::size_t f = 0; f < nhf; ++f)
          g[nf + kPrimitiveTerms + f] += entries * headingExp[f] * static_cast<double>(hf->at(f, static_cast<int>(b), c));
        const double m = entries * ws.expU[c];
        if (m == 0.0) continue;
        const float* phi = stack.features(c);
        for (std::size_t f = 0; f < nf; ++f) g[f] += m * static_cast<double>(phi[f]);
      }
    for (std::size_t j = 0; j < kPrimitiveTerms; ++j) g[nf + j] += termGrad[j];
  }

  bool isGoal(std::size_t s) const { return s % nCells == goalCell; }
  void decode(std::size_t s, int& x, int& y, int& h) const {
    const std::size_t cell = s % nCells;
    h = static_cast<int>(s / nCells);
    x = static_cast<int>(cell % static_cast<std::size_t>(w));
    y = static_cast<int>(cell / static_cast<std::size_t>(w));
  }

  const std::vector<double>& params;
  const LatticeDemonstration& demo;
  LatticeWorkspace& ws;
  const LatticeModelOptions& model;
  const SolverOptions& solver;
  LatticeEvaluation& ev;
  const lattice::LatticeEnvironment& E;
  const perception::FeatureStack& stack;
  const core::GridGeometry& geo;
  const int w, hgt, nh;
  const std::size_t nCells, nf, nA, nStates;
  const double res;
  const HeadingFeatures* hf;
  const std::size_t nhf;
  const std::size_t goalCell, startState;
  std::vector<double> headingWeight, headingExp;  //!< exp(eta_H) per heading feature; 0 where clamped
  std::array<double, kPrimitiveTerms> termWeight{}, termExp{};
  const double* costTable = nullptr;
  const std::uint64_t* validBits = nullptr;
  std::size_t validWords = 0;
};

}  // namespace

LatticeEvaluation evaluateLatticeDemonstration(const std::vector<double>& params, const LatticeDemonstration& demo,
                                               LatticeWorkspace& ws, const LatticeModelOptions& model,
                                               const SolverOptions& solver, std::vector<double>* gradient,
                                               LatticeWarmStart* warm) {
  LatticeEvaluation ev;
  // A warm start is used when it has states and is not due for a cold refresh.
  const bool warmStart = warm != nullptr && !warm->states.empty() && warm->age < kWarmRefresh &&
                         warm->value.size() == warm->states.size() && warm->visits.size() == warm->states.size();
  const auto coldInstead = [&] {
    warm->clear();
    return evaluateLatticeDemonstration(params, demo, ws, model, solver, gradient, warm);
  };
  const auto failed = [&](LatticeEvaluation e) {
    if (warm != nullptr) warm->clear();
    return e;
  };
  LatticeSolve S(params, demo, ws, model, solver, ev);
  if (!S.prepareCosts()) {
    ev.status = SolveStatus::NotConverged;
    ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
    return failed(ev);
  }
  // The states solved for: those whose hard cost from the start through them to the goal is at
  // most the demonstration's cost + 30 nats (SolverOptions::wholeMap: every state reachable from
  // the start). Paths through the others weigh < exp(-30) Z(start) each. F + B never decreases
  // along a path, so both searches stop at the bound exactly.
  for (const auto& st : demo.steps) ev.pathCost += S.edgeCost(st.x, st.y, st.action);
  const double limit = solver.wholeMap ? kInf : ev.pathCost + kRelevantNats;
  ws.value.assign(S.nStates, kInf);
  ws.visits.assign(S.nStates, 0.0);
  if (warmStart) {
    // The earlier evaluation's states, by its W, with that W as the potential.
    ev.warm = true;
    ws.order = warm->states;
    ws.potential = warm->value;
  } else if (!S.coldStates(limit)) {
    ev.status = SolveStatus::Unreachable;
    ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
    return failed(ev);
  }
  const std::size_t n = ws.order.size();
  ev.states = n;
  ws.rank.assign(S.nStates, kNone);
  for (std::size_t r = 0; r < n; ++r) ws.rank[ws.order[r]] = static_cast<std::uint32_t>(r);
  if (ws.rank[S.startState] == kNone) {  // warm: a start outside the earlier states (cold keeps it)
    if (warmStart) return coldInstead();
    ev.status = SolveStatus::Unreachable;
    ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
    return failed(ev);
  }
  S.buildEdges();
  using Step = LatticeSolve::Step;
  if (const Step step = S.backward(warmStart); step != Step::Next)
    return step == Step::ColdInstead ? coldInstead() : failed(ev);
  if (const Step step = S.forward(warmStart, warm); step != Step::Next)
    return step == Step::ColdInstead ? coldInstead() : failed(ev);
  ev.softValue = ws.value[S.startState];
  ev.logLikelihood = ev.softValue - ev.pathCost;
  if (!std::isfinite(ev.logLikelihood)) {
    ev.status = SolveStatus::NotConverged;
    return failed(ev);
  }
  if (warm != nullptr) S.saveWarmStart(*warm, warmStart);
  if (gradient != nullptr) S.gradient(*gradient);
  return ev;
}

HeadingFeatureUse headingFeatureUse(const std::vector<double>& params, const LatticeDemonstration& demo,
                                    LatticeWorkspace& ws, const LatticeModelOptions& model, const SolverOptions& solver) {
  HeadingFeatureUse out;
  const std::size_t nhf = model.headingFeatures.size();
  out.demonstrated.assign(nhf, 0.0);
  out.expected.assign(nhf, std::numeric_limits<double>::quiet_NaN());
  if (nhf == 0 || !demo.heading) return out;
  const auto& E = *demo.env;
  const auto& geo = demo.grid.stack->geometry();
  for (const auto& st : demo.steps) {
    const auto& a = E.action(st.action);
    const auto cells = E.centerCells(a);
    const auto lens = E.centerLengths(a);
    const auto bins = E.centerTravelBins(a);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const std::size_t cell = geo.index(st.x + cells[k].dx, st.y + cells[k].dy);
      for (std::size_t f = 0; f < nhf; ++f)
        out.demonstrated[f] += static_cast<double>(demo.heading->at(f, bins[k], cell)) * static_cast<double>(lens[k]) /
                               geo.resolution_m;
    }
  }
  // The gradient's heading entries are exp(eta_f) (expected - demonstrated).
  std::vector<double> g(params.size(), 0.0);
  const auto ev = evaluateLatticeDemonstration(params, demo, ws, model, solver, &g);
  out.status = ev.status;
  if (ev.status != SolveStatus::Converged) return out;
  const std::size_t first = demo.grid.stack->count() + kPrimitiveTerms;
  for (std::size_t f = 0; f < nhf && first + f < params.size(); ++f)
    out.expected[f] = out.demonstrated[f] + g[first + f] / std::exp(std::min(params[first + f], kMaxExponent));
  return out;
}

core::Grid<float> latticeVisitationGrid(const LatticeWorkspace& ws, const core::GridGeometry& geometry) {
  core::Grid<float> out(geometry, 0.0f);
  const std::size_t cells = geometry.cellCount();
  for (std::size_t s = 0; s < ws.visits.size(); ++s) out[s % cells] += static_cast<float>(ws.visits[s]);
  return out;
}

core::Expected<TrainResult> trainLatticeMaxEnt(const std::vector<LatticeDemonstration>& demos,
                                               const std::vector<double>& params0, const LatticeModelOptions& model,
                                               const TrainOptions& options, core::StopCondition stop) {
  if (demos.empty()) return core::makeError("lattice training: no demonstrations (at least one is needed)");
  const auto names = demos.front().grid.stack->names();
  for (const auto& d : demos)
    if (d.grid.stack->names() != names)
      return core::makeError("lattice training: demonstration " + d.grid.name + " has features that differ from those of " +
                             demos.front().grid.name + " (all demonstrations need the same feature set)");
  const std::size_t nhf = model.headingFeatures.size();
  for (const auto& d : demos)
    if ((d.heading ? d.heading->specs : std::vector<HeadingFeatureSpec>{}) != model.headingFeatures)
      return core::makeError("lattice training: demonstration " + d.grid.name +
                             " was projected with other heading features than the model's");
  const std::size_t np = names.size() + kPrimitiveTerms + nhf;
  if (params0.size() != np)
    return core::makeError("lattice training: initial parameters: expected " + std::to_string(np) + " (" +
                           std::to_string(names.size()) + " features" + (nhf ? ", " : " and ") + std::to_string(kPrimitiveTerms) +
                           " primitive terms" + (nhf ? " and " + std::to_string(nhf) + " heading features" : std::string()) +
                           "), got " + std::to_string(params0.size()));
  for (double t : params0)
    if (!std::isfinite(t)) return core::makeError("lattice training: initial parameters contain a value that is not finite");
  // Whitened cell features (as the grid learner), the primitive terms as they are.
  const auto ni = static_cast<Eigen::Index>(np), nfi = static_cast<Eigen::Index>(names.size());
  Eigen::MatrixXd transform = Eigen::MatrixXd::Identity(ni, ni);
  if (options.whiten) {
    std::vector<Demonstration> grids;
    for (const auto& d : demos) grids.push_back(d.grid);
    transform.topLeftCorner(nfi, nfi) = whiteningTransform(grids, options.l2);
  }
  // Demonstrations in parallel (one workspace per thread), each warm-started from its own last
  // evaluation, their gradients summed in order (the same result for any thread count).
  DemoPool pool(std::max(1, std::min<int>(options.threads, static_cast<int>(demos.size()))));
  std::vector<LatticeWorkspace> workspaces(static_cast<std::size_t>(pool.threads()));
  std::vector<LatticeWarmStart> warm(demos.size());
  std::vector<std::vector<double>> gradients;
  std::vector<LatticeEvaluation> results;
  bool useWarm = true;
  const Evaluator evaluate = [&](const std::vector<double>& params, const SolverOptions& solver,
                                 std::vector<double>* gradient) {
    return evaluateOnPool(pool, demos.size(), np, gradient, gradients, results,
                          [&](std::size_t i, int t, std::vector<double>* g) {
                            return evaluateLatticeDemonstration(params, demos[i], workspaces[static_cast<std::size_t>(t)],
                                                                model, solver, g, useWarm ? &warm[i] : nullptr);
                          });
  };
  // Warm-started solves are dropped (from then on cold) when a line search fails.
  const auto dropWarm = [&] {
    if (!useWarm) return false;
    useWarm = false;
    return true;
  };
  return runLbfgsTraining(params0, transform, static_cast<double>(demos.size()), options, stop, evaluate, dropWarm);
}

Behaviour latticeBehaviour(std::string name, const perception::FeatureSet& featureSet, const std::vector<double>& params,
                           const LatticeModelOptions& model) {
  const std::size_t nf = featureSet.featureCount();
  Behaviour b;
  b.name = std::move(name);
  b.featureSet = featureSet;
  b.model = "lattice";
  b.minStepCost = model.minStepCost;
  b.weights.assign(params.begin(), params.begin() + static_cast<std::ptrdiff_t>(std::min(nf, params.size())));
  b.minTurnInPlaceCost = model.minTurnInPlaceCost;
  for (std::size_t j = 0; j < kPrimitiveTerms && nf + j < params.size(); ++j)
    b.primitiveTerms.push_back(std::exp(std::min(params[nf + j], kMaxExponent)));
  b.headingFeatures = model.headingFeatures;
  for (std::size_t k = 0; k < model.headingFeatures.size() && nf + kPrimitiveTerms + k < params.size(); ++k)
    b.headingTerms.push_back(std::exp(std::min(params[nf + kPrimitiveTerms + k], kMaxExponent)));
  return b;
}

}  // namespace latnav::learn
