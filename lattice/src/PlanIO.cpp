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
  for (std::size_t i = 0; i < plan.states.size(); ++i) {
    const auto& p = plan.poses[i];
    ss << p.x << "," << p.y << "," << p.theta << "," << (i == 0 ? -1 : plan.primitives[i - 1]) << ","
       << plan.cumulativeCost[i] << "\n";
  }
  return ss.str();
}

core::Status writePlanCsv(const Plan& plan, const std::string& path) { return core::writeFileAtomic(path, formatPlanCsv(plan)); }

}  // namespace latnav::lattice
