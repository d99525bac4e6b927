#pragma once
//! The plan request's result types, as the lattice module names them: they live in
//! core/PlanResult.hpp, shared with the baselines; these names keep lattice code reading as
//! before.
//!
//!   lattice::PlanResult r = planner.plan(start, goal, params);
//!   if (r.status == lattice::PlannerStatus::Solved) writePlanCsv(r.plan, "plan.csv");
#include "latnav/core/PlanResult.hpp"

namespace latnav::lattice {

using core::exitCode;
using core::IterationStats;
using core::LatticeState;
using core::Plan;
using core::PlannerStats;
using core::PlannerStatus;
using core::PlanResult;
using core::toString;

}  // namespace latnav::lattice
