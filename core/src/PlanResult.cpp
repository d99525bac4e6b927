#include "latnav/core/PlanResult.hpp"

#include <cmath>

namespace latnav::core {

const char* toString(PlannerStatus s) {
  switch (s) {
    case PlannerStatus::Solved: return "solved";
    case PlannerStatus::Approximate: return "approximate";
    case PlannerStatus::Timeout: return "timeout";
    case PlannerStatus::StartInCollision: return "start_in_collision";
    case PlannerStatus::GoalInCollision: return "goal_in_collision";
    case PlannerStatus::NoPath: return "no_path";
    case PlannerStatus::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

int exitCode(PlannerStatus s) {
  switch (s) {
    case PlannerStatus::Solved: return 0;
    case PlannerStatus::Approximate: return 1;
    case PlannerStatus::InvalidInput: return 2;
    case PlannerStatus::Timeout: return 3;
    case PlannerStatus::StartInCollision: return 4;
    case PlannerStatus::GoalInCollision: return 5;
    case PlannerStatus::NoPath: return 6;
  }
  return 2;
}

double polylineLength(const std::vector<Pose2>& poses) {
  double sum = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) sum += std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
  return sum;
}

}  // namespace latnav::core
