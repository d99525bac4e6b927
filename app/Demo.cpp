#include "Demo.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "CliSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/PlanIO.hpp"
#include "PlanImage.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace latnav::app {

namespace {
constexpr float kLethal = std::numeric_limits<float>::infinity();
constexpr double kStartX = 3.0, kStartY = 3.0;
}  // namespace

core::CostGrid makeDemoSite(const DemoOptions& o) {
  const int w = static_cast<int>(std::lround(o.width_m / o.resolution_m));
  const int h = static_cast<int>(std::lround(o.height_m / o.resolution_m));
  const double res = o.resolution_m;
  std::mt19937 rng(o.seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  cv::Mat occupied(h, w, CV_8UC1, cv::Scalar(0));
  cv::Mat rough(h, w, CV_32FC1, cv::Scalar(0.0f));
  auto px = [&](double m) { return static_cast<int>(std::lround(m / res)); };
  const double goalX = o.width_m - 3.0, goalY = o.height_m - 3.0;
  auto nearEnds = [&](double x, double y, double r) {
    return std::hypot(x - kStartX, y - kStartY) < r + 3.0 || std::hypot(x - goalX, y - goalY) < r + 3.0;
  };
  // Buildings.
  for (int i = 0; i < 14; ++i) {
    const double bw = uni(4.0, 10.0), bh = uni(3.0, 8.0);
    const double x = uni(2.0, o.width_m - bw - 2.0), y = uni(2.0, o.height_m - bh - 2.0);
    if (nearEnds(x + bw / 2, y + bh / 2, std::max(bw, bh))) continue;
    cv::rectangle(occupied, cv::Point(px(x), px(y)), cv::Point(px(x + bw), px(y + bh)), cv::Scalar(255), cv::FILLED);
  }
  // Trees.
  for (int i = 0; i < 60; ++i) {
    const double x = uni(1.0, o.width_m - 1.0), y = uni(1.0, o.height_m - 1.0), r = uni(0.3, 0.8);
    if (nearEnds(x, y, r)) continue;
    cv::circle(occupied, cv::Point(px(x), px(y)), std::max(1, px(r)), cv::Scalar(255), cv::FILLED);
  }
  // Rough ground: ellipses with a traversal cost of 2..6 per metre on top of the base.
  for (int i = 0; i < 10; ++i) {
    const double x = uni(0.0, o.width_m), y = uni(0.0, o.height_m);
    cv::ellipse(rough, cv::Point(px(x), px(y)), cv::Size(px(uni(3.0, 8.0)), px(uni(2.0, 5.0))), uni(0.0, 180.0), 0, 360,
                cv::Scalar(uni(2.0, 6.0)), cv::FILLED);
  }
  // Clearance cost: exponential decay with the distance to the nearest obstacle (1 m scale).
  cv::Mat freeMask = occupied == 0;
  cv::Mat dist;
  cv::distanceTransform(freeMask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  core::CostGrid grid(core::GridGeometry{w, h, res, {0.0, 0.0}}, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (occupied.at<unsigned char>(y, x)) {
        grid(x, y) = kLethal;
        continue;
      }
      const double d_m = dist.at<float>(y, x) * res;
      grid(x, y) = rough.at<float>(y, x) + static_cast<float>(d_m < 1.5 ? 4.0 * std::exp(-d_m / 0.5) : 0.0);
    }
  return grid;
}

core::Expected<DemoReport> runDemo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.outputDir, ec);
  if (ec) return core::makeError(o.outputDir + ": cannot create the output folder: " + ec.message());

  auto grid = std::make_shared<core::CostGrid>(makeDemoSite(o));
  primitives::GeneratorParams gp;
  gp.resolution_m = o.resolution_m;
  gp.headingCount = 16;
  gp.turningRadius_m = 1.0;
  gp.model = primitives::DriveModel::Differential;
  gp.turnInPlaceCostMultiplier = 2.0;
  auto generated = primitives::generatePrimitives(gp);
  if (!generated) return generated.error();
  auto prims = std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*generated));
  if (auto s = primitives::writePrimitiveFile(*prims, (fs::path(o.outputDir) / "primitives.json").string()); !s)
    return s.error();

  const core::Polygon footprint = core::Polygon::rectangle(-0.35, 0.35, -0.25, 0.25);
  auto env = lattice::LatticeEnvironment::create(grid, prims, footprint, lattice::CostMode::integralMode({1.0, 0.5}));
  if (!env) return env.error();
  lattice::LatticePlanner planner(*env);
  const core::Pose2 start{kStartX, kStartY, 0.0};
  const core::Pose2 goal{o.width_m - 3.0, o.height_m - 3.0, core::kPi / 2};

  struct Run {
    std::string name;
    lattice::PlannerParams params;
  };
  std::vector<Run> runs(3);
  runs[0].name = "astar";
  runs[1].name = "wastar_eps2";
  runs[1].params.algorithm = lattice::PlannerParams::Algorithm::WeightedAStar;
  runs[1].params.epsilon = 2.0;
  runs[2].name = "arastar_eps3";
  runs[2].params.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  runs[2].params.epsilon = 3.0;
  for (auto& r : runs) {
    r.params.timeLimit_s = 20.0;
    r.params.recordExpansions = true;
  }

  std::ostringstream table;
  table << "| planner | status | cost | epsilon | expansions | first solution [s] | time [s] | length [m] |\n"
        << "|---|---|---|---|---|---|---|---|\n";
  nlohmann::json results = nlohmann::json::array();
  std::vector<lattice::PlanResult> outcomes;
  DemoReport report;
  report.allSolved = true;
  for (const auto& run : runs) {
    lattice::PlanResult r = planner.plan(start, goal, run.params);
    double length = 0.0;
    for (std::size_t i = 1; i < r.plan.densePoses.size(); ++i)
      length += std::hypot(r.plan.densePoses[i].x - r.plan.densePoses[i - 1].x,
                           r.plan.densePoses[i].y - r.plan.densePoses[i - 1].y);
    report.allSolved = report.allSolved && r.status == lattice::PlannerStatus::Solved;
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %s | %.3f | %.2f | %llu | %.3f | %.3f | %.2f |\n", run.name.c_str(),
                  lattice::toString(r.status), r.plan.cost, r.stats.epsilonReached,
                  static_cast<unsigned long long>(r.stats.expansions), r.stats.firstSolutionSeconds, r.stats.seconds, length);
    table << line;
    results.push_back({{"planner", run.name},
                       {"status", lattice::toString(r.status)},
                       {"cost", r.plan.cost},
                       {"epsilon", r.stats.epsilonReached},
                       {"expansions", r.stats.expansions},
                       {"seconds", r.stats.seconds},
                       {"first_solution_seconds", r.stats.firstSolutionSeconds},
                       {"length_m", length}});
    if (!r.plan.empty()) {
      if (auto s = lattice::writePlanCsv(r.plan, (fs::path(o.outputDir) / ("plan_" + run.name + ".csv")).string()); !s)
        return s.error();
    }
    outcomes.push_back(std::move(r));
  }
  // Picture 1: the optimal plan with its footprints and the states A* expanded.
  PlanImageOptions img;
  img.footprint = footprint;
  img.footprintEvery = 3;
  for (const auto& s : outcomes[0].expanded) {
    const auto c = grid->geometry().cellCenter(s.x, s.y);
    img.expanded.push_back(c);
  }
  img.title = "latnav " + std::string(kVersion) + " demo: A* (eps 1), footprint 0.7 x 0.5 m";
  img.planLabels = {"A* (eps 1)"};
  if (auto s = writePlanImage((fs::path(o.outputDir) / "demo_astar.png").string(), *grid, {&outcomes[0].plan}, img); !s)
    return s.error();
  // Picture 2: the three planners' paths (red A*, blue weighted A*, green ARA*).
  PlanImageOptions cmp;
  cmp.title = "latnav " + std::string(kVersion) + " demo: three planners, one problem";
  cmp.planLabels = {"A*", "weighted A* (eps 2)", "ARA* (eps 3 -> 1)"};
  if (auto s = writePlanImage((fs::path(o.outputDir) / "demo_planners.png").string(), *grid,
                              {&outcomes[0].plan, &outcomes[1].plan, &outcomes[2].plan}, cmp);
      !s)
    return s.error();

  nlohmann::json doc = {{"latnav_version", kVersion},
                        {"format_version", kFormatVersion},
                        {"site", {{"width_m", o.width_m}, {"height_m", o.height_m}, {"resolution_m", o.resolution_m}, {"seed", o.seed}}},
                        {"primitives", prims->size()},
                        {"runs", results}};
  report.table = table.str();
  report.json = doc.dump(2);
  if (auto s = core::writeFileAtomic((fs::path(o.outputDir) / "results.md").string(), report.table); !s) return s.error();
  if (auto s = core::writeFileAtomic((fs::path(o.outputDir) / "results.json").string(), report.json + "\n"); !s)
    return s.error();
  return report;
}

struct DemoCommands {
  CLI::App* demo = nullptr;
  DemoOptions options;
};

std::shared_ptr<DemoCommands> addDemoCommands(CLI::App& app) {
  auto c = std::make_shared<DemoCommands>();
  c->demo = app.add_subcommand("demo", "the main job on an embedded site: plans, pictures, tables");
  c->demo->add_option("--out", c->options.outputDir, "output folder")->capture_default_str();
  c->demo->add_option("--seed", c->options.seed, "site seed")->check(kWholeNumber)->capture_default_str();
  return c;
}

int runDemoCommands(const DemoCommands& c, bool jsonOut) {
  if (!*c.demo) return -1;
  auto report = runDemo(c.options);
  if (!report) return fail(report.error().message);
  std::cout << (jsonOut ? report->json : report->table) << "\n";
  if (!jsonOut) std::cout << "pictures, plans and tables in " << c.options.outputDir << "/\n";
  return report->allSolved ? kExitOk : 1;
}

}  // namespace latnav::app
