#pragma once
//! Trajectory metrics of the paper's evaluation (Wigness et al. §4.5).
//!
//!   double h = modifiedHausdorff(iocTrajectory, groundTruth);   // [m]
#include <vector>

#include "latnav/core/Pose2.hpp"

namespace latnav::core {

//! The (directed) modified Hausdorff distance h(A, B) = (1/|A|) sum_{a in A} min_{b in B} |a - b|
//! [m]: the mean distance of the trajectory under test A to the reference B, as the paper reports
//! it (A the baseline's or the IOC planner's trajectory, B the ground truth). Trajectories are
//! compared as the point sets given (resample them to a common spacing first for a fair mean).
//! NaN when either is empty.
double modifiedHausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b);
double modifiedHausdorff(const std::vector<Pose2>& a, const std::vector<Pose2>& b);
//! max(h(A, B), h(B, A)): Dubuisson and Jain's symmetric form.
double symmetricModifiedHausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b);

//! Points every `spacing` metres along the polyline (first and last point kept).
std::vector<Point2> resamplePolyline(const std::vector<Point2>& points, double spacing);

//! The spacing every trajectory is resampled at before its MHD is taken in latnav's evaluations
//! (the paper suite, custom experiments, the on-line scenario, `latnav sim compare`) [m].
inline constexpr double kMhdSpacing_m = 0.1;

//! modifiedHausdorff of the two pose sequences' positions, both first resampled every `spacing`
//! metres of arc length (so that the mean weighs the path, not where the logger happened to sample).
double resampledModifiedHausdorff(const std::vector<Pose2>& test, const std::vector<Pose2>& reference,
                                  double spacing = kMhdSpacing_m);

}  // namespace latnav::core
