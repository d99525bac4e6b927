#include "latnav/core/Metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace latnav::core {
namespace {

TEST(Metrics, ModifiedHausdorffIsTheMeanNearestDistance) {
  const std::vector<Point2> b{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<Point2> a{{0, 1}, {1, 2}, {5, 0}};  // nearest: 1, 2, 2
  EXPECT_DOUBLE_EQ(modifiedHausdorff(a, b), 5.0 / 3.0);
  // Directed: B to A is another number.
  EXPECT_NEAR(modifiedHausdorff(b, a), (1.0 + std::sqrt(2.0) + std::sqrt(5.0) + 2.0) / 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(symmetricModifiedHausdorff(a, b), 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(modifiedHausdorff(b, b), 0.0);
  EXPECT_TRUE(std::isnan(modifiedHausdorff({}, b)));
  const std::vector<Pose2> pa{{0, 1, 0.3}, {1, 2, 0.0}, {5, 0, 1.0}}, pb{{0, 0, 0}, {3, 0, 0}};
  EXPECT_NEAR(modifiedHausdorff(pa, pb), (1.0 + std::sqrt(5.0) + 2.0) / 3.0, 1e-12);
}

TEST(Metrics, ResamplingKeepsTheEndsAndTheSpacing) {
  const auto r = resamplePolyline({{0, 0}, {1, 0}, {1, 1.5}}, 0.5);
  ASSERT_EQ(r.size(), 6u);  // 0, 0.5, 1 | 1.5, 2, 2.5 along the line
  EXPECT_DOUBLE_EQ(r[2].x, 1.0);
  EXPECT_DOUBLE_EQ(r[3].y, 0.5);
  EXPECT_DOUBLE_EQ(r.back().y, 1.5);
  const auto r2 = resamplePolyline({{0, 0}, {1.2, 0}}, 0.5);
  ASSERT_EQ(r2.size(), 4u);  // 0, 0.5, 1.0, 1.2
  EXPECT_DOUBLE_EQ(r2.back().x, 1.2);
}

TEST(Metrics, ParallelOffsetGivesTheOffsetWithinTheResamplingError) {
  // Two 20 m trajectories d apart, logged at different rates, resampled at 0.1 m as the suite does.
  for (double d : {0.25, 1.0, 3.0}) {
    std::vector<Point2> gt, test;
    for (int i = 0; i <= 40; ++i) gt.push_back({0.5 * i, 0.0});
    for (int i = 0; i <= 27; ++i) test.push_back({20.0 * i / 27.0, d});
    const auto a = resamplePolyline(test, 0.1), b = resamplePolyline(gt, 0.1);
    // The nearest ground-truth point is at most 0.05 m along the line from the foot of the normal.
    EXPECT_GE(modifiedHausdorff(a, b), d - 1e-12);
    EXPECT_LE(modifiedHausdorff(a, b), std::hypot(d, 0.05) + 1e-12);
  }
  // Directedness: a short test trajectory along part of a long ground truth is close to it, not
  // the other way round.
  std::vector<Point2> longGt, shortTest;
  for (int i = 0; i <= 100; ++i) longGt.push_back({0.1 * i, 0.0});
  for (int i = 0; i <= 10; ++i) shortTest.push_back({0.1 * i, 0.0});
  EXPECT_DOUBLE_EQ(modifiedHausdorff(shortTest, longGt), 0.0);
  EXPECT_GT(modifiedHausdorff(longGt, shortTest), 4.0);
}

// The evaluations' MHD resamples both trajectories first: how densely the test trajectory was
// logged does not change it, where the raw MHD of the same poses does.
TEST(Metrics, ResampledMhdDoesNotDependOnHowTheTrajectoriesWereSampled) {
  const std::vector<Pose2> reference{{0.0, 0.0, 0.0}, {10.0, 0.0, 0.0}};  // y = 0, its two ends only
  std::vector<Pose2> dense;
  for (int i = 0; i <= 200; ++i) dense.push_back({0.05 * i, 1.0, 0.0});  // y = 1, every 5 cm
  const std::vector<Pose2> sparse{{0.0, 1.0, 0.0}, {10.0, 1.0, 0.0}};
  EXPECT_NEAR(resampledModifiedHausdorff(dense, reference), 1.0, 1e-9);
  EXPECT_NEAR(resampledModifiedHausdorff(sparse, reference), 1.0, 1e-9);
  EXPECT_GT(modifiedHausdorff(dense, reference), 2.5);  // raw: most points are far from both ends
  EXPECT_DOUBLE_EQ(resampledModifiedHausdorff(dense, reference, 0.5), 1.0);
  EXPECT_EQ(kMhdSpacing_m, 0.1);
}

}  // namespace
}  // namespace latnav::core
