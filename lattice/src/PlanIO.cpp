#include "latnav/lattice/PlanIO.hpp"

#include <cstdio>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Version.hpp"

namespace latnav::lattice {

std::string formatPlanCsv(const Plan& plan) {
  std::ostringstream ss;
  ss.precision(10);
  ss << "# latnav " << kVersion << " plan format_version " << kFormatVersion << " cost " << plan.cost << "\n";
  ss << "x,y,theta,primitive_id,cumulative_cost\n";
  // A baseline's plan (no lattice states) lists its poses with primitive -1 and the cumulative
  // cost where the planner gives one (else empty).
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    const auto& p = plan.poses[i];
    const bool lattice = i < plan.states.size() && (i == 0 || i - 1 < plan.primitives.size());
    ss << p.x << "," << p.y << "," << p.theta << "," << (lattice && i > 0 ? plan.primitives[i - 1] : -1) << ",";
    if (i < plan.cumulativeCost.size()) ss << plan.cumulativeCost[i];
    ss << "\n";
  }
  return ss.str();
}

core::Status writePlanCsv(const Plan& plan, const std::string& path) { return core::writeFileAtomic(path, formatPlanCsv(plan)); }

}  // namespace latnav::lattice
