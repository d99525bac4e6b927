#pragma once
//! Plans as CSV: a comment line with latnav's version, the format version, status and cost,
//! then `x,y,theta,primitive_id,cumulative_cost` per state (primitive_id: the primitive that
//! reached the state, -1 at the start). Written atomically.
//!
//!   Status s = writePlanCsv(result.plan, "plan.csv");
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/lattice/PlannerTypes.hpp"

namespace latnav::lattice {

std::string formatPlanCsv(const Plan& plan);
core::Status writePlanCsv(const Plan& plan, const std::string& path);

}  // namespace latnav::lattice
