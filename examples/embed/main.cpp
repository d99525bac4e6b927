// Plans across a small corridor with a generated primitive set, using only the installed
// latnav::lattice target (which brings latnav::primitives and latnav::core).
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include <latnav/lattice/LatticePlanner.hpp>
#include <latnav/primitives/PrimitiveGenerator.hpp>

int main() {
  using namespace latnav;
  primitives::GeneratorParams gp;
  gp.resolution_m = 0.1;
  gp.turningRadius_m = 0.5;
  gp.model = primitives::DriveModel::CarForward;
  auto set = primitives::generatePrimitives(gp);
  if (!set) {
    std::cerr << set.error().message << "\n";
    return 1;
  }
  auto prims = std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*set));
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{80, 40, 0.1, {0.0, 0.0}}, 0.0f);
  for (int y = 0; y < 28; ++y) (*grid)(40, y) = std::numeric_limits<float>::infinity();  // a wall with a gap
  auto env = lattice::LatticeEnvironment::create(grid, prims, core::Polygon::rectangle(-0.2, 0.2, -0.15, 0.15),
                                                 lattice::CostMode::integralMode());
  if (!env) {
    std::cerr << env.error().message << "\n";
    return 1;
  }
  lattice::LatticePlanner planner(*env);
  lattice::PlanResult r = planner.plan(core::Pose2{1.0, 1.0, 0.0}, core::Pose2{7.0, 1.0, 0.0}, lattice::PlannerParams{});
  std::cout << "embedded latnav: " << lattice::toString(r.status) << ", cost " << r.plan.cost << ", "
            << r.plan.states.size() << " states, " << r.stats.expansions << " expansions\n";
  return r.status == lattice::PlannerStatus::Solved ? 0 : 1;
}
