#include "latnav/sim/Demonstrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/core/YamlParams.hpp"

namespace latnav::sim {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string pt(core::Point2 p) { return "(" + core::formatG(p.x) + ", " + core::formatG(p.y) + ")"; }

//! Distance [m] from each cell centre to the nearest cell where `target` holds (to its edge:
//! the centre-to-centre distance less half a cell), by an exact Euclidean distance transform.
//! Without any target cell every distance is +inf.
std::vector<float> distanceTo(const World& world, const std::function<bool(Terrain)>& target) {
  const auto& g = world.geometry();
  cv::Mat src(g.height, g.width, CV_8U);
  bool any = false;
  for (int y = 0; y < g.height; ++y) {
    auto* row = src.ptr<std::uint8_t>(y);
    for (int x = 0; x < g.width; ++x) {
      const bool t = target(world.cell(x, y));
      any = any || t;
      row[x] = t ? 0 : 255;
    }
  }
  std::vector<float> out(g.cellCount(), kInf);
  if (!any) return out;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const float res = static_cast<float>(g.resolution_m);
  for (int y = 0; y < g.height; ++y) {
    const float* row = dist.ptr<float>(y);
    for (int x = 0; x < g.width; ++x) out[g.index(x, y)] = std::max(0.0f, (row[x] - 0.5f) * res);
  }
  return out;
}

struct Move {
  int dx, dy;
  std::ptrdiff_t off, mid1, mid2;  //!< index offsets of the target and the cells passed (0: none)
  int parts;                       //!< cells averaged (2 or 4)
  float length;                    //!< [m]
  bool diagonal;
  float ux = 0.0f, uy = 0.0f;      //!< the move's unit direction
};

}  // namespace

const char* toString(DemoBehaviour b) {
  switch (b) {
    case DemoBehaviour::EdgeOfRoad: return "edge_of_road";
    case DemoBehaviour::Covert: return "covert";
    case DemoBehaviour::ZoneAvoidance: return "zod";
    case DemoBehaviour::KeepRight: return "keep_right";
  }
  return "?";
}

core::Expected<DemoBehaviour> parseDemoBehaviour(std::string_view name) {
  for (auto b : {DemoBehaviour::EdgeOfRoad, DemoBehaviour::Covert, DemoBehaviour::ZoneAvoidance, DemoBehaviour::KeepRight})
    if (name == toString(b)) return b;
  return core::makeError("unknown demonstrator behaviour '" + std::string(name) +
                         "' (expected one of: edge_of_road, covert, zod, keep_right)");
}

core::Status DemonstratorParams::validate() const {
  auto bad = [](const char* key, const char* expected, double v) {
    return core::makeError(std::string("DemonstratorParams.") + key + ": expected " + expected + ", got " + core::formatG(v));
  };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(planResolution_m) && planResolution_m >= 0.0))
    return bad("planResolution_m", "0 or a resolution > 0 [m]", planResolution_m);
  if (!(finite(vehicleHalfWidth_m) && vehicleHalfWidth_m >= 0.0))
    return bad("vehicleHalfWidth_m", "a distance >= 0 [m]", vehicleHalfWidth_m);
  if (!(finite(edgeOffset_m) && edgeOffset_m >= 0.0)) return bad("edgeOffset_m", "a distance >= 0 [m]", edgeOffset_m);
  if (!(finite(edgeWeight) && edgeWeight >= 0.0)) return bad("edgeWeight", "a weight >= 0", edgeWeight);
  if (!(finite(edgeCostCap) && edgeCostCap >= 1.0)) return bad("edgeCostCap", "a cost >= 1", edgeCostCap);
  if (!(finite(grassCost) && grassCost >= 1.0)) return bad("grassCost", "a cost >= 1", grassCost);
  if (!(finite(coverDistance_m) && coverDistance_m >= 0.0))
    return bad("coverDistance_m", "a distance >= 0 [m]", coverDistance_m);
  if (!(finite(coverWeight) && coverWeight >= 0.0)) return bad("coverWeight", "a weight >= 0", coverWeight);
  if (!(finite(coverExponent) && coverExponent > 0.0)) return bad("coverExponent", "an exponent > 0", coverExponent);
  if (!(finite(coverCostCap) && coverCostCap >= 1.0)) return bad("coverCostCap", "a cost >= 1", coverCostCap);
  if (!(finite(zoneMargin_m) && zoneMargin_m >= 0.0)) return bad("zoneMargin_m", "a distance >= 0 [m]", zoneMargin_m);
  if (!(finite(zoneDecay_m) && zoneDecay_m > 0.0)) return bad("zoneDecay_m", "a distance > 0 [m]", zoneDecay_m);
  if (!(finite(zoneCost) && zoneCost >= 0.0)) return bad("zoneCost", "a cost >= 0", zoneCost);
  if (!(finite(wrongSideCost) && wrongSideCost >= 1.0)) return bad("wrongSideCost", "a cost >= 1", wrongSideCost);
  if (!(finite(pathSpacing_m) && pathSpacing_m > 0.0)) return bad("pathSpacing_m", "a spacing > 0 [m]", pathSpacing_m);
  if (smoothingIterations < 0) return bad("smoothingIterations", "a count >= 0", smoothingIterations);
  if (!(finite(smoothingWeight) && smoothingWeight >= 0.0 && smoothingWeight <= 1.0))
    return bad("smoothingWeight", "a weight in [0, 1]", smoothingWeight);
  return drive.validate();
}

core::Expected<DemonstratorParams> parseDemonstratorParams(const std::string& text, const std::string& sourceName) {
  auto doc = core::parseYaml(text, sourceName);
  if (!doc) return doc.error();
  const YAML::Node root = *doc;
  if (!root || !root.IsMap()) return core::makeError(sourceName + ": expected a mapping of keys to values");
  DemonstratorParams p;
  const std::string& f = sourceName;
  auto nonNeg = [](double v) { return v >= 0.0; };
  auto pos = [](double v) { return v > 0.0; };
  auto atLeast1 = [](double v) { return v >= 1.0; };

  core::ParamReader top(root, f, "");
  std::string format;
  int version = 0;
  top.require("format", format, "'latnav_demonstrator'", [](const std::string& s) { return s == "latnav_demonstrator"; })
      .require("format_version", version, "1", [](int v) { return v == 1; })
      .get("plan_resolution_m", p.planResolution_m, "0 or a resolution > 0 [m]", nonNeg)
      .get("vehicle_half_width_m", p.vehicleHalfWidth_m, "a distance >= 0 [m]", nonNeg)
      .allow("edge_of_road").allow("covert").allow("zone_avoidance").allow("keep_right").allow("smoothing").allow("drive");
  if (auto s = top.finish(); !s) return s.error();

  core::ParamReader edge(top.child("edge_of_road"), f, "edge_of_road");
  edge.get("offset_m", p.edgeOffset_m, "a distance >= 0 [m]", nonNeg)
      .get("weight", p.edgeWeight, "a weight >= 0", nonNeg)
      .get("cost_cap", p.edgeCostCap, "a cost >= 1", atLeast1)
      .get("grass_cost", p.grassCost, "a cost >= 1", atLeast1);
  if (auto s = edge.finish(); !s) return s.error();

  core::ParamReader cov(top.child("covert"), f, "covert");
  cov.get("distance_m", p.coverDistance_m, "a distance >= 0 [m]", nonNeg)
      .get("weight", p.coverWeight, "a weight >= 0", nonNeg)
      .get("exponent", p.coverExponent, "an exponent > 0", pos)
      .get("cost_cap", p.coverCostCap, "a cost >= 1", atLeast1);
  if (auto s = cov.finish(); !s) return s.error();

  core::ParamReader zod(top.child("zone_avoidance"), f, "zone_avoidance");
  zod.get("margin_m", p.zoneMargin_m, "a distance >= 0 [m]", nonNeg)
      .get("decay_m", p.zoneDecay_m, "a distance > 0 [m]", pos)
      .get("cost", p.zoneCost, "a cost >= 0", nonNeg);
  if (auto s = zod.finish(); !s) return s.error();

  core::ParamReader kr(top.child("keep_right"), f, "keep_right");
  kr.get("wrong_side_cost", p.wrongSideCost, "a cost >= 1", atLeast1);
  if (auto s = kr.finish(); !s) return s.error();

  core::ParamReader sm(top.child("smoothing"), f, "smoothing");
  sm.get("spacing_m", p.pathSpacing_m, "a spacing > 0 [m]", pos)
      .get("iterations", p.smoothingIterations, "a count >= 0", [](int v) { return v >= 0; })
      .get("weight", p.smoothingWeight, "a weight in [0, 1]", [](double v) { return v >= 0.0 && v <= 1.0; });
  if (auto s = sm.finish(); !s) return s.error();

  DriveParams& d = p.drive;
  core::ParamReader dr(top.child("drive"), f, "drive");
  dr.get("dt_s", d.dt_s, "a step > 0 [s]", pos)
      .get("log_rate_hz", d.logRate_hz, "a rate > 0 [Hz]", pos)
      .get("steering_noise_radps", d.steeringNoise_radps, "a sigma >= 0 [rad/s]", nonNeg)
      .get("speed_noise_mps", d.speedNoise_mps, "a sigma >= 0 [m/s]", nonNeg)
      .get("noise_correlation_s", d.noiseCorrelation_s, "a time > 0 [s]", pos)
      .get("time_limit_s", d.timeLimit_s, "a time > 0 [s]", pos)
      .allow("tracker");
  if (auto s = dr.finish(); !s) return s.error();

  navstack::PathTrackerParams& t = d.tracker;
  core::ParamReader tr(dr.child("tracker"), f, "drive.tracker");
  tr.get("lookahead_m", t.lookahead_m, "a distance > 0 [m]", pos)
      .get("lookahead_gain_s", t.lookaheadGain_s, "a gain >= 0 [s]", nonNeg)
      .get("max_lookahead_m", t.maxLookahead_m, "a distance > 0 [m]", pos)
      .get("max_speed_mps", t.maxSpeed_mps, "a speed > 0 [m/s]", pos)
      .get("min_speed_mps", t.minSpeed_mps, "a speed >= 0 [m/s]", nonNeg)
      .get("max_accel_mps2", t.maxAccel_mps2, "an acceleration > 0 [m/s^2]", pos)
      .get("max_decel_mps2", t.maxDecel_mps2, "a deceleration > 0 [m/s^2]", pos)
      .get("max_yaw_rate_radps", t.maxYawRate_radps, "a yaw rate > 0 [rad/s]", pos)
      .get("max_lateral_accel_mps2", t.maxLateralAccel_mps2, "an acceleration > 0 [m/s^2]", pos)
      .get("goal_tolerance_m", t.goalTolerance_m, "a distance > 0 [m]", pos)
      .get("stop_speed_mps", t.stopSpeed_mps, "a speed > 0 [m/s]", pos)
      .get("search_window_m", t.searchWindow_m, "a distance > 0 [m]", pos)
      .get("rotate_in_place_rad", t.rotateInPlace_rad, "an angle in [0, pi] [rad]", nonNeg)
      .get("curvature_window_m", t.curvatureWindow_m, "a distance > 0 [m]", pos);
  if (auto s = tr.finish(); !s) return s.error();

  if (auto s = p.validate(); !s) return core::makeError(f + ": " + s.error().message);
  return p;
}

core::Expected<DemonstratorParams> readDemonstratorParams(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parseDemonstratorParams(*text, path);
}

core::Expected<core::CostGrid> demonstratorCost(const World& world, DemoBehaviour behaviour,
                                                const DemonstratorParams& params) {
  if (auto s = params.validate(); !s) return s.error();
  const core::GridGeometry& g = world.geometry();
  if (g.width <= 0 || g.height <= 0 || !(g.resolution_m > 0.0))
    return core::makeError("demonstratorCost: the world's terrain grid is empty (" + std::to_string(g.width) + " x " +
                           std::to_string(g.height) + " cells)");
  int factor = 1;
  if (params.planResolution_m > 0.0) {
    const double r = params.planResolution_m / g.resolution_m;
    factor = static_cast<int>(std::lround(r));
    if (factor < 1 || std::fabs(r - factor) > 1e-6 * r)
      return core::makeError("DemonstratorParams.planResolution_m: expected 0 or an integer multiple of the world's "
                             "resolution " + core::formatG(g.resolution_m) + " m, got " + core::formatG(params.planResolution_m));
  }

  const std::vector<float> dSolid = distanceTo(world, [](Terrain t) { return isSolid(t); });
  const float halfWidth = static_cast<float>(params.vehicleHalfWidth_m);
  core::CostGrid fine(g, 1.0f);
  if (behaviour == DemoBehaviour::Covert) {
    const std::vector<float> dBuilding = distanceTo(world, [](Terrain t) { return t == Terrain::Building; });
    for (std::size_t i = 0; i < fine.size(); ++i) {
      const double excess = std::max(0.0, static_cast<double>(dBuilding[i]) - params.coverDistance_m);
      const double c = std::isfinite(excess) ? 1.0 + params.coverWeight * std::pow(excess, params.coverExponent) : kInf;
      fine[i] = static_cast<float>(std::min(params.coverCostCap, c));
    }
  } else {
    const std::vector<float> dEdge = distanceTo(world, [](Terrain t) { return !isRoad(t); });
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const std::size_t i = g.index(x, y);
        if (isRoad(world.cell(x, y))) {
          const double e = static_cast<double>(dEdge[i]) - params.edgeOffset_m;
          fine[i] = static_cast<float>(std::min(params.edgeCostCap, 1.0 + params.edgeWeight * e * e));
        } else {
          fine[i] = static_cast<float>(params.grassCost);
        }
      }
    if (behaviour == DemoBehaviour::ZoneAvoidance) {
      for (const auto& z : world.zones) {
        const double lethal = z.radius_m + params.zoneMargin_m, reach = lethal + params.zoneDecay_m;
        const core::CellIndex lo = g.worldToCellUnchecked({z.centre.x - reach, z.centre.y - reach});
        const core::CellIndex hi = g.worldToCellUnchecked({z.centre.x + reach, z.centre.y + reach});
        for (int y = std::max(0, lo.y); y <= std::min(g.height - 1, hi.y); ++y)
          for (int x = std::max(0, lo.x); x <= std::min(g.width - 1, hi.x); ++x) {
            const core::Point2 c = g.cellCenter(x, y);
            const double clearance = std::hypot(c.x - z.centre.x, c.y - z.centre.y) - lethal;
            float& v = fine(x, y);
            if (clearance < 0.0) {
              v = kInf;
            } else if (clearance < params.zoneDecay_m) {
              const double u = 1.0 - clearance / params.zoneDecay_m;
              v = static_cast<float>(v + params.zoneCost * u * u);
            }
          }
      }
    }
  }
  for (std::size_t i = 0; i < fine.size(); ++i) {
    if (!isDrivable(static_cast<Terrain>(world.terrain[i])) || dSolid[i] < halfWidth) fine[i] = kInf;
  }
  if (factor == 1) return fine;

  core::GridGeometry cg{(g.width + factor - 1) / factor, (g.height + factor - 1) / factor, g.resolution_m * factor,
                        g.origin};
  core::CostGrid coarse(cg, 0.0f);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      float& c = coarse(x / factor, y / factor);
      c = std::max(c, fine(x, y));
    }
  return coarse;
}

std::optional<bool> DirectionalCost::rightSide(core::Point2 p, double heading) const {
  const auto c = awayX.geometry().worldToCell(p);
  if (!c) return std::nullopt;
  const std::size_t i = awayX.geometry().index(c->x, c->y);
  if (awayX[i] == 0.0f && awayY[i] == 0.0f) return std::nullopt;
  const double cross = std::cos(heading) * awayY[i] - std::sin(heading) * awayX[i];
  if (cross == 0.0) return std::nullopt;
  return cross > 0.0;
}

core::Expected<std::optional<DirectionalCost>> demonstratorDirections(const World& world, DemoBehaviour behaviour,
                                                                      const DemonstratorParams& params) {
  if (behaviour != DemoBehaviour::KeepRight) return std::optional<DirectionalCost>{};
  auto base = demonstratorCost(world, behaviour, params);
  if (!base) return base.error();
  return demonstratorDirections(world, behaviour, params, *base);
}

core::Expected<std::optional<DirectionalCost>> demonstratorDirections(const World& world, DemoBehaviour behaviour,
                                                                      const DemonstratorParams& params,
                                                                      const core::CostGrid& cost) {
  if (behaviour != DemoBehaviour::KeepRight) return std::optional<DirectionalCost>{};
  const core::CostGrid* base = &cost;
  const core::GridGeometry& g = world.geometry();
  const core::GridGeometry& pg = base->geometry();
  const int factor = static_cast<int>(std::lround(pg.resolution_m / g.resolution_m));
  // The gradient of d_edge by central differences on road cells; 0 on the others.
  const std::vector<float> dEdge = distanceTo(world, [](Terrain t) { return !isRoad(t); });
  core::Grid<float> fx(g, 0.0f), fy(g, 0.0f);
  for (int y = 1; y + 1 < g.height; ++y)
    for (int x = 1; x + 1 < g.width; ++x) {
      if (!isRoad(world.cell(x, y))) continue;
      const float gx = dEdge[g.index(x + 1, y)] - dEdge[g.index(x - 1, y)];
      const float gy = dEdge[g.index(x, y + 1)] - dEdge[g.index(x, y - 1)];
      const float n = std::hypot(gx, gy);
      if (!(n > 1e-6f) || !std::isfinite(n)) continue;
      fx(x, y) = gx / n;
      fy(x, y) = gy / n;
    }
  DirectionalCost out{core::Grid<float>(pg, 0.0f), core::Grid<float>(pg, 0.0f), *base};
  // Planning cells merge blocks of fine cells: their mean direction.
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      out.awayX(x / factor, y / factor) += fx(x, y);
      out.awayY(x / factor, y / factor) += fy(x, y);
    }
  const float wrong = static_cast<float>(params.wrongSideCost);
  for (std::size_t i = 0; i < out.wrongSide.size(); ++i) {
    const float n = std::hypot(out.awayX[i], out.awayY[i]);
    if (n > 1e-6f) {
      out.awayX[i] /= n;
      out.awayY[i] /= n;
    } else {
      out.awayX[i] = out.awayY[i] = 0.0f;
    }
    out.wrongSide[i] = std::max(out.wrongSide[i], wrong);  // +inf stays lethal
  }
  return std::optional<DirectionalCost>(std::move(out));
}

core::Expected<std::vector<core::Pose2>> planOnCost(const core::CostGrid& cost, core::Point2 from, core::Point2 to,
                                                    const DemonstratorParams& params, const World* world,
                                                    const DirectionalCost* directions) {
  if (auto s = params.validate(); !s) return s.error();
  const core::GridGeometry& g = cost.geometry();
  if (g.width <= 0 || g.height <= 0) return core::makeError("planOnCost: the cost grid is empty");
  auto endpoint = [&](const char* name, core::Point2 p) -> core::Expected<core::CellIndex> {
    const auto c = g.worldToCell(p);
    if (!c)
      return core::makeError(std::string("demonstratorPlan: ") + name + " " + pt(p) + " lies off the map (expected x in [" +
                             core::formatG(g.origin.x) + ", " + core::formatG(g.origin.x + g.widthMeters()) + "], y in [" + core::formatG(g.origin.y) +
                             ", " + core::formatG(g.origin.y + g.heightMeters()) + "] m)");
    if (!std::isfinite(cost(c->x, c->y))) {
      std::string why = "on a lethal cell";
      if (world) {
        const auto t = world->terrainAt(p);
        const core::GridGeometry& wg = world->geometry();
        bool nearSolid = false;
        const double reach = params.vehicleHalfWidth_m + wg.resolution_m;
        const core::CellIndex lo = wg.worldToCellUnchecked({p.x - reach, p.y - reach});
        const core::CellIndex hi = wg.worldToCellUnchecked({p.x + reach, p.y + reach});
        for (int y = std::max(0, lo.y); y <= std::min(wg.height - 1, hi.y) && !nearSolid; ++y)
          for (int x = std::max(0, lo.x); x <= std::min(wg.width - 1, hi.x) && !nearSolid; ++x)
            nearSolid = isSolid(world->cell(x, y)) && core::distance(wg.cellCenter(x, y), p) <= reach;
        if (t && !isDrivable(*t)) why = std::string("on ") + toString(*t);
        else if (nearSolid) why = "within the vehicle's half-width (vehicleHalfWidth_m = " + core::formatG(params.vehicleHalfWidth_m) +
                                  " m) of a solid cell";
        else if (world->zoneClearance(p) < params.zoneMargin_m) why = "inside a zone of danger or its margin (zoneMargin_m = " +
                                                                      core::formatG(params.zoneMargin_m) + " m)";
      }
      return core::makeError(std::string("demonstratorPlan: ") + name + " " + pt(p) + " lies " + why +
                                 " (expected a drivable, non-lethal position)",
                             std::string(name) == "from" ? core::ErrorKind::StartInCollision
                                                         : core::ErrorKind::GoalInCollision);
    }
    return *c;
  };
  auto start = endpoint("from", from);
  if (!start) return start.error();
  auto goal = endpoint("to", to);
  if (!goal) return goal.error();

  // A* with preallocated arrays and a binary heap (lazy deletion); 16-connected moves.
  const std::size_t n = g.cellCount();
  const float res = static_cast<float>(g.resolution_m);
  float minCost = kInf;
  for (std::size_t i = 0; i < n; ++i) minCost = std::min(minCost, cost[i]);
  if (!(minCost >= 0.0f) || !std::isfinite(minCost)) minCost = 0.0f;
  std::vector<float> gScore(n, kInf);
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  struct Entry {
    float f;
    std::int32_t idx;
    bool operator>(const Entry& o) const { return f > o.f || (f == o.f && idx > o.idx); }
  };
  std::vector<Entry> heap;
  heap.reserve(1u << 16);

  const std::ptrdiff_t W = g.width;
  std::vector<Move> moves;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int ax = std::abs(dx), ay = std::abs(dy);
      if ((ax == 0 && ay == 0) || (ax == 2 && ay != 1) || (ay == 2 && ax != 1) || (ax == 0 && ay == 2) ||
          (ay == 0 && ax == 2))
        continue;
      const float norm = static_cast<float>(std::hypot(dx, dy));
      Move m{dx, dy, dy * W + dx, 0, 0, 2, static_cast<float>(std::hypot(dx, dy) * g.resolution_m), ax == 1 && ay == 1,
             static_cast<float>(dx) / norm, static_cast<float>(dy) / norm};
      const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
      if (ax == 2) {
        m.mid1 = sx;
        m.mid2 = sy * W + sx;
        m.parts = 4;
      } else if (ay == 2) {
        m.mid1 = sy * W;
        m.mid2 = sy * W + sx;
        m.parts = 4;
      } else if (m.diagonal) {
        m.mid1 = sx;
        m.mid2 = sy * W;
      }
      moves.push_back(m);
    }

  const int gx = goal->x, gy = goal->y;
  auto h = [&](int x, int y) {
    return minCost * res * std::sqrt(static_cast<float>((x - gx) * (x - gx) + (y - gy) * (y - gy)));
  };
  const auto s0 = static_cast<std::int32_t>(g.index(start->x, start->y));
  const auto goalIdx = static_cast<std::int32_t>(g.index(gx, gy));
  gScore[static_cast<std::size_t>(s0)] = 0.0f;
  heap.push_back({h(start->x, start->y), s0});
  const float* c = cost.data();
  bool found = false;
  std::size_t expanded = 0;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>{});
    const Entry e = heap.back();
    heap.pop_back();
    const auto u = static_cast<std::size_t>(e.idx);
    if (closed[u]) continue;
    closed[u] = 1;
    ++expanded;
    if (e.idx == goalIdx) {
      found = true;
      break;
    }
    const int ux = static_cast<int>(u % static_cast<std::size_t>(W)), uy = static_cast<int>(u / static_cast<std::size_t>(W));
    const float gu = gScore[u], cu = c[u];
    for (const Move& m : moves) {
      const int vx = ux + m.dx, vy = uy + m.dy;
      if (vx < 0 || vy < 0 || vx >= g.width || vy >= g.height) continue;
      const auto v = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + m.off);
      if (closed[v]) continue;
      const float cv = c[v];
      if (!std::isfinite(cv)) continue;
      float sum = cu + cv;
      if (directions) sum = directions->at(u, m.ux, m.uy, cu) + directions->at(v, m.ux, m.uy, cv);
      if (m.mid1 != 0) {
        const auto i1 = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + m.mid1);
        const auto i2 = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + m.mid2);
        float c1 = c[i1], c2 = c[i2];
        if (!std::isfinite(c1) || !std::isfinite(c2)) continue;
        if (directions) c1 = directions->at(i1, m.ux, m.uy, c1), c2 = directions->at(i2, m.ux, m.uy, c2);
        if (m.parts == 4) sum += c1 + c2;
      }
      const float ng = gu + m.length * sum / static_cast<float>(m.parts);
      if (ng < gScore[v]) {
        gScore[v] = ng;
        parent[v] = e.idx;
        heap.push_back({ng + h(vx, vy), static_cast<std::int32_t>(v)});
        std::push_heap(heap.begin(), heap.end(), std::greater<>{});
      }
    }
  }
  if (!found)
    return core::makeError("demonstratorPlan: no path from " + pt(from) + " to " + pt(to) +
                               ": the goal is unreachable (" + std::to_string(expanded) + " cells expanded)",
                           core::ErrorKind::NoPath);

  std::vector<core::Point2> cells;
  for (std::int32_t i = goalIdx; i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    const auto ui = static_cast<std::size_t>(i);
    cells.push_back(g.cellCenter(static_cast<int>(ui % static_cast<std::size_t>(W)),
                                 static_cast<int>(ui / static_cast<std::size_t>(W))));
    if (i == s0) break;
  }
  std::reverse(cells.begin(), cells.end());
  if (cells.size() == 1) cells.push_back(to);
  cells.front() = from;
  cells.back() = to;

  // Smoothing: Jacobi steps towards the neighbours' midpoint, never onto a lethal cell.
  std::vector<core::Point2> pts = core::resamplePolyline(cells, params.pathSpacing_m);
  std::vector<core::Point2> next = pts;
  auto lethal = [&](core::Point2 p) {
    const auto cc = g.worldToCell(p);
    return !cc || !std::isfinite(cost(cc->x, cc->y));
  };
  for (int it = 0; it < params.smoothingIterations && pts.size() > 2; ++it) {
    for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
      const core::Point2 mid{0.5 * (pts[i - 1].x + pts[i + 1].x), 0.5 * (pts[i - 1].y + pts[i + 1].y)};
      const core::Point2 q{pts[i].x + params.smoothingWeight * (mid.x - pts[i].x),
                           pts[i].y + params.smoothingWeight * (mid.y - pts[i].y)};
      next[i] = lethal(q) ? pts[i] : q;
    }
    std::swap(pts, next);
    next.front() = pts.front();
    next.back() = pts.back();
  }

  std::vector<core::Pose2> path(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const core::Point2 a = pts[i == 0 ? 0 : i - 1], b = pts[std::min(i + 1, pts.size() - 1)];
    const double th = (a.x == b.x && a.y == b.y) ? 0.0 : std::atan2(b.y - a.y, b.x - a.x);
    path[i] = {pts[i].x, pts[i].y, th};
  }
  return path;
}

core::Expected<std::vector<core::Pose2>> demonstratorPlan(const World& world, DemoBehaviour behaviour, core::Point2 from,
                                                          core::Point2 to, const DemonstratorParams& params) {
  auto cost = demonstratorCost(world, behaviour, params);
  if (!cost) return cost.error();
  auto directions = demonstratorDirections(world, behaviour, params, *cost);
  if (!directions) return directions.error();
  auto path = planOnCost(*cost, from, to, params, &world, *directions ? &**directions : nullptr);
  if (!path) return core::makeError(path.error().message + " [behaviour " + toString(behaviour) + "]", path.error().kind);
  return path;
}

core::Expected<DriveResult> demonstrate(const World& world, DemoBehaviour behaviour, core::Point2 from, core::Point2 to,
                                        const DemonstratorParams& params, std::uint64_t seed) {
  auto path = demonstratorPlan(world, behaviour, from, to, params);
  if (!path) return path.error();
  return drive(world, *path, params.drive, seed);
}

}  // namespace latnav::sim
