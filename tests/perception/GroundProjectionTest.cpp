#include "latnav/perception/GroundProjection.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "latnav/io/LayerStack.hpp"

namespace latnav::perception {
namespace {

using core::kPi;

constexpr double kDeg = kPi / 180.0;
constexpr std::uint16_t kSkyId = 9;  // a segmenter label the class table ignores

enum Terrain : std::int16_t { kRoad = 0, kGrass = 1, kGravel = 2, kBuilding = 3 };

TerrainClassTable classes() { return TerrainClassTable::identity({"road", "grass", "gravel", "building"}).value(); }

CameraIntrinsics vga() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 450.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

CameraIntrinsics distortedVga() {
  CameraIntrinsics k = vga();
  k.k1 = -0.28;
  k.k2 = 0.07;
  k.p1 = 0.001;
  k.p2 = -0.0005;
  return k;
}

//! Camera 1 m above the ground, looking along `yaw`, pitched down 15 degrees.
CameraPose robotCamera(double x, double y, double yaw) { return {x, y, 1.0, 0.0, 15.0 * kDeg, yaw}; }

const core::GridGeometry kGrid{200, 200, 0.25, {-25.0, -25.0}};

//! Ground truth: a road band, gravel discs, building blocks, grass elsewhere (seeded).
core::Grid<std::int16_t> groundTruth() {
  core::Grid<std::int16_t> gt(kGrid, kGrass);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-22.0, 22.0), radius(1.0, 3.0), side(2.0, 5.0);
  struct Disc {
    double x, y, r;
  };
  struct Box {
    double x, y, w, h;
  };
  std::vector<Disc> discs;
  std::vector<Box> boxes;
  for (int i = 0; i < 25; ++i) discs.push_back({pos(rng), pos(rng), radius(rng)});
  for (int i = 0; i < 12; ++i) boxes.push_back({pos(rng), pos(rng), side(rng), side(rng)});
  for (int cy = 0; cy < kGrid.height; ++cy)
    for (int cx = 0; cx < kGrid.width; ++cx) {
      const core::Point2 c = kGrid.cellCenter(cx, cy);
      std::int16_t label = kGrass;
      for (const auto& d : discs)
        if (std::hypot(c.x - d.x, c.y - d.y) < d.r) label = kGravel;
      for (const auto& b : boxes)
        if (std::fabs(c.x - b.x) < b.w / 2 && std::fabs(c.y - b.y) < b.h / 2) label = kBuilding;
      if (std::fabs(c.y - 0.3 * c.x - 1.0) < 2.0) label = kRoad;
      gt(cx, cy) = label;
    }
  return gt;
}

//! R_world_optical from the documented convention, built independently of the library.
Eigen::Matrix3d worldFromOptical(const CameraPose& p) {
  const Eigen::Matrix3d worldFromBody =
      (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Matrix3d bodyFromOptical;
  bodyFromOptical.col(0) = -Eigen::Vector3d::UnitY();  // optical x: right
  bodyFromOptical.col(1) = -Eigen::Vector3d::UnitZ();  // optical y: down
  bodyFromOptical.col(2) = Eigen::Vector3d::UnitX();   // optical z: forward
  return worldFromBody * bodyFromOptical;
}

struct Rendered {
  LabelImage image;
  std::vector<int> hitCell;      //!< per pixel: the ground-truth cell index its ray hits, -1 none
  std::vector<double> hitRange;  //!< per pixel: ground distance of the hit [m], +inf none
};

//! The test's own renderer: for each pixel centre, undistort with OpenCV, cast the ray to z = 0
//! and look up the ground-truth cell.
Rendered render(const core::Grid<std::int16_t>& gt, const CameraIntrinsics& k, const CameraPose& pose) {
  std::vector<cv::Point2d> pixels, normalised;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) pixels.emplace_back(u, v);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> D = {k.k1, k.k2, k.p1, k.p2, k.k3};
  if (k.hasDistortion()) {
    cv::undistortPoints(pixels, normalised, K, D, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  } else {
    for (const auto& p : pixels) normalised.emplace_back((p.x - k.cx) / k.fx, (p.y - k.cy) / k.fy);
  }
  const Eigen::Matrix3d R = worldFromOptical(pose);
  const Eigen::Vector3d c(pose.x, pose.y, pose.z);
  Rendered out{LabelImage(k.width, k.height), std::vector<int>(pixels.size(), -1),
               std::vector<double>(pixels.size(), std::numeric_limits<double>::infinity())};
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3d d = R * Eigen::Vector3d(normalised[i].x, normalised[i].y, 1.0);
    if (d.z() >= 0) {
      out.image.ids[i] = kSkyId;
      continue;
    }
    const Eigen::Vector3d hit = c + (-c.z() / d.z()) * d;
    out.hitRange[i] = std::hypot(hit.x() - c.x(), hit.y() - c.y());
    const auto cell = gt.geometry().worldToCell({hit.x(), hit.y()});
    if (!cell) continue;  // off the map: unlabelled
    out.hitCell[i] = static_cast<int>(gt.geometry().index(cell->x, cell->y));
    out.image.ids[i] = static_cast<std::uint16_t>(gt[static_cast<std::size_t>(out.hitCell[i])]);
  }
  return out;
}

GroundProjection makeProjection(const CameraIntrinsics& k, double range = 15.0) {
  GroundProjection::Params p;
  p.maxRange_m = range;
  return GroundProjection::create(kGrid, k, classes(), p).value();
}

//! All 8 neighbours have the cell's ground-truth label.
bool interior(const core::Grid<std::int16_t>& gt, int x, int y) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (!gt.geometry().contains(x + dx, y + dy) || gt(x + dx, y + dy) != gt(x, y)) return false;
  return true;
}

struct Recovery {
  std::size_t seen = 0, seenCorrect = 0, interiorSeen = 0, interiorCorrect = 0;
  double interiorRate() const { return static_cast<double>(interiorCorrect) / static_cast<double>(interiorSeen); }
  double rate() const { return static_cast<double>(seenCorrect) / static_cast<double>(seen); }
};

Recovery compare(const core::Grid<std::int16_t>& gt, const core::Grid<std::int16_t>& labels) {
  Recovery r;
  for (int y = 0; y < gt.height(); ++y)
    for (int x = 0; x < gt.width(); ++x) {
      if (labels(x, y) < 0) continue;
      const bool ok = labels(x, y) == gt(x, y);
      ++r.seen, r.seenCorrect += ok;
      if (interior(gt, x, y)) ++r.interiorSeen, r.interiorCorrect += ok;
    }
  return r;
}

std::uint64_t totalPixels(const std::vector<GroundProjection::Vote>& votes) {
  std::uint64_t n = 0;
  for (const auto& v : votes) n += v.pixels;
  return n;
}

// ---------------------------------------------------------------------------------------------

TEST(PosedCamera, FramesFollowTheDocumentedConvention) {
  const CameraIntrinsics k = vga();
  const PosedCamera cam(k, robotCamera(0, 0, 0));
  // The optical axis: forward, 15 degrees down.
  const auto axis = cam.project({10 * std::cos(15 * kDeg), 0.0, 1.0 - 10 * std::sin(15 * kDeg)});
  ASSERT_TRUE(axis);
  EXPECT_NEAR(axis->u, k.cx, 1e-9);
  EXPECT_NEAR(axis->v, k.cy, 1e-9);
  const auto centreGround = cam.groundPoint({k.cx, k.cy}, 0.0);
  ASSERT_TRUE(centreGround);
  EXPECT_NEAR(centreGround->x, 1.0 / std::tan(15 * kDeg), 1e-9);
  EXPECT_NEAR(centreGround->y, 0.0, 1e-9);
  // World +y (left) is image left; a far ground point is above the axis, a near one below.
  EXPECT_LT(cam.project({5.0, 1.0, 0.0})->u, k.cx);
  EXPECT_GT(cam.project({5.0, -1.0, 0.0})->u, k.cx);
  EXPECT_LT(cam.project({5.0, 0.0, 0.0})->v, k.cy);
  EXPECT_GT(cam.project({2.0, 0.0, 0.0})->v, k.cy);
  // Behind the camera: nothing.
  EXPECT_FALSE(cam.project({-3.0, 0.0, 0.0}));
  // Above the horizon: no ground point.
  EXPECT_FALSE(cam.groundPoint({k.cx, 0.0}, 0.0));
  // Yaw 90 degrees looks along +y.
  const PosedCamera left(k, robotCamera(0, 0, kPi / 2));
  const auto ahead = left.project({0.0, 10 * std::cos(15 * kDeg), 1.0 - 10 * std::sin(15 * kDeg)});
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->u, k.cx, 1e-9);
  EXPECT_NEAR(ahead->v, k.cy, 1e-9);
  // Roll > 0 lowers the right side: a point to the right at camera height appears higher.
  const PosedCamera rolled(k, {0, 0, 1.0, 10 * kDeg, 0.0, 0.0});
  EXPECT_LT(rolled.project({5.0, -1.0, 1.0})->v, k.cy);
  EXPECT_GT(rolled.project({5.0, 1.0, 1.0})->v, k.cy);
}

TEST(PosedCamera, ProjectionIsOpenCvsAndRaysInvertIt) {
  const CameraIntrinsics k = distortedVga();
  const CameraPose pose{1.0, -2.0, 1.3, 2 * kDeg, 17 * kDeg, 40 * kDeg};
  const PosedCamera cam(k, pose);
  const Eigen::Matrix3d R = worldFromOptical(pose);
  const Eigen::Matrix3d Rcw = R.transpose();
  const Eigen::Vector3d t = -Rcw * Eigen::Vector3d(pose.x, pose.y, pose.z);
  cv::Matx33d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = Rcw(i, j);
  cv::Vec3d rvec;
  cv::Rodrigues(rot, rvec);
  const cv::Vec3d tvec(t.x(), t.y(), t.z());
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> D = {k.k1, k.k2, k.p1, k.p2, k.k3};

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, k.width - 1.0), v(0.0, k.height - 1.0), depth(0.5, 30.0);
  std::vector<cv::Point3d> world;
  std::vector<PixelPoint> pixels;
  for (int i = 0; i < 200; ++i) {
    const PixelPoint px{u(rng), v(rng)};
    const auto d = cam.ray(px);
    ASSERT_TRUE(d);
    EXPECT_NEAR(d->x * d->x + d->y * d->y + d->z * d->z, 1.0, 1e-12);
    const double s = depth(rng);
    world.emplace_back(pose.x + s * d->x, pose.y + s * d->y, pose.z + s * d->z);
    pixels.push_back(px);
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(world, rvec, tvec, K, D, projected);
  for (std::size_t i = 0; i < world.size(); ++i) {
    const auto px = cam.project({world[i].x, world[i].y, world[i].z});
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->u, projected[i].x, 1e-8);
    EXPECT_NEAR(px->v, projected[i].y, 1e-8);
    EXPECT_NEAR(px->u, pixels[i].u, 1e-7);  // ray() inverted the distortion
    EXPECT_NEAR(px->v, pixels[i].v, 1e-7);
  }
  EXPECT_TRUE(std::isinf(PosedCamera(vga(), pose).maxNormalisedRadius()));
  EXPECT_EQ(cam.maxNormalisedRadius(), 10.0);  // this distortion is monotonic as far as searched
}

TEST(KeyframePolicy, AcceptsEveryHalfMetreOfTravel) {
  KeyframePolicy policy;
  EXPECT_EQ(policy.minTravel_m(), 0.5);
  std::vector<int> accepted;
  for (int i = 0; i <= 20; ++i)
    if (policy.offer({0.125 * i, 0.0, 1.0, 0.0, 0.0, 0.0})) accepted.push_back(i);
  EXPECT_EQ(accepted, (std::vector<int>{0, 4, 8, 12, 16, 20}));
  // Turning on the spot or changing height is no travel.
  EXPECT_FALSE(policy.offer({2.5, 0.0, 1.2, 0.0, 0.2, 1.0}));
  EXPECT_EQ(policy.travelSinceKeyframe_m(), 0.0);
  // A path that doubles back still counts its length.
  KeyframePolicy metre(1.0);
  EXPECT_TRUE(metre.offer({0, 0, 0, 0, 0, 0}));
  EXPECT_FALSE(metre.offer({0.5, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(metre.offer({0, 0, 0, 0, 0, 0}));
  metre.reset();
  EXPECT_TRUE(metre.offer({5, 5, 0, 0, 0, 0}));
}

TEST(GroundProjection, RecoversARenderedTerrainMap) {
  const auto gt = groundTruth();
  const CameraIntrinsics k = vga();
  auto proj = makeProjection(k);
  // One keyframe first: every in-range pixel that hits a labelled cell votes exactly once.
  const CameraPose first = robotCamera(-12.0, -2.0, 20 * kDeg);
  const Rendered r = render(gt, k, first);
  auto id = proj.addKeyframe(r.image, first);
  ASSERT_TRUE(id) << id.error().message;
  std::uint64_t expectedPixels = 0;
  std::size_t beyondRange = 0;
  for (std::size_t i = 0; i < r.hitCell.size(); ++i) {
    if (r.hitCell[i] < 0) continue;
    const int cx = r.hitCell[i] % kGrid.width, cy = r.hitCell[i] / kGrid.width;
    const core::Point2 c = kGrid.cellCenter(cx, cy);
    if (std::hypot(c.x - first.x, c.y - first.y) <= 15.0)
      ++expectedPixels;
    else
      ++beyondRange;
  }
  const std::uint64_t voted = totalPixels(*proj.keyframeVotes(*id));
  std::cout << "one keyframe: " << voted << " pixels voted, the renderer expects " << expectedPixels << " ("
            << beyondRange << " see beyond the range)\n";
  EXPECT_GT(beyondRange, 10000u);
  EXPECT_NEAR(static_cast<double>(voted), static_cast<double>(expectedPixels),
              1e-4 * static_cast<double>(expectedPixels));
  const Recovery one = compare(gt, proj.labels());
  std::cout << "one keyframe: " << one.seen << " cells seen, " << 100.0 * one.rate() << " % right; " << one.interiorSeen
            << " away from boundaries, " << 100.0 * one.interiorRate() << " % right\n";
  EXPECT_GT(one.seen, 2000u);
  EXPECT_GE(one.interiorRate(), 0.999);
  EXPECT_GE(one.rate(), 0.99);

  // A drive of keyframes 0.5 m apart along the road, then a turn.
  KeyframePolicy policy;
  for (int i = 0; i <= 80; ++i) {
    const double x = -12.0 + 0.25 * i;
    const CameraPose p = robotCamera(x, 0.3 * x + 1.0, std::atan(0.3) + (i > 60 ? 0.05 * (i - 60) : 0.0));
    if (!policy.offer(p)) continue;
    ASSERT_TRUE(proj.addKeyframe(render(gt, k, p).image, p));
  }
  // Steps of 0.25 m in x are 0.261 m of travel: every second one reaches 0.5 m.
  EXPECT_EQ(proj.keyframeCount(), 1u + 41u);
  const Recovery drive = compare(gt, proj.labels());
  std::cout << "drive: " << drive.seen << " cells seen, " << 100.0 * drive.rate() << " % right; " << drive.interiorSeen
            << " away from boundaries, " << 100.0 * drive.interiorRate() << " % right\n";
  EXPECT_GT(drive.seen, 8000u);
  EXPECT_GE(drive.interiorRate(), 0.999);
  EXPECT_GE(drive.rate(), 0.99);
  // The class maps are disjoint and cover exactly the labelled cells.
  const auto masks = proj.classMasks();
  ASSERT_EQ(masks.size(), 4u);
  for (std::size_t i = 0; i < kGrid.cellCount(); ++i) {
    const int sum = masks[0][i] + masks[1][i] + masks[2][i] + masks[3][i];
    ASSERT_EQ(sum, proj.labels()[i] >= 0 ? 1 : 0);
  }
}

TEST(GroundProjection, ACloseViewOutvotesAFarOne) {
  const CameraIntrinsics k = vga();
  auto proj = makeProjection(k);
  const LabelImage road(k.width, k.height, kRoad), grass(k.width, k.height, kGrass);
  // Cell at (5.1, 0.1): 2 m ahead of the near camera, 12 m ahead of the far one.
  const auto cell = kGrid.worldToCell({5.1, 0.1}).value();
  const CameraPose nearPose = robotCamera(3.0, 0.0, 0.0), farPose = robotCamera(-7.0, 0.0, 0.0);
  auto farId = proj.addKeyframe(grass, farPose);
  ASSERT_TRUE(farId);
  EXPECT_EQ(proj.labels()(cell.x, cell.y), kGrass);
  ASSERT_TRUE(proj.addKeyframe(road, nearPose));
  const std::uint32_t nearVotes = proj.votes(cell.x, cell.y, kRoad), farVotes = proj.votes(cell.x, cell.y, kGrass);
  std::cout << "cell seen from 2 m: " << nearVotes << " px, from 12 m: " << farVotes << " px\n";
  EXPECT_GT(farVotes, 0u);
  EXPECT_GT(nearVotes, 20 * farVotes);
  EXPECT_EQ(proj.labels()(cell.x, cell.y), kRoad);
  // 0.9 m ahead of the near camera is below its image: only the far camera votes there.
  const auto under = kGrid.worldToCell({3.9, 0.1}).value();
  EXPECT_EQ(proj.votes(under.x, under.y, kRoad), 0u);
  EXPECT_GT(proj.votes(under.x, under.y, kGrass), 0u);
  EXPECT_EQ(proj.labels()(under.x, under.y), kGrass);
  // A cell nobody saw is -1; votes outside the grid or the classes are 0.
  EXPECT_EQ(proj.labels()(0, 0), -1);
  EXPECT_EQ(proj.votes(0, 0, kRoad), 0u);
  EXPECT_EQ(proj.votes(-1, 0, kRoad), 0u);
  EXPECT_EQ(proj.votes(0, 0, 7), 0u);
}

TEST(GroundProjection, CorrectingAKeyframePoseRerendersOnlyThatKeyframe) {
  const auto gt = groundTruth();
  const CameraIntrinsics k = vga();
  const std::vector<CameraPose> truth = {robotCamera(-3.0, 0.0, 10 * kDeg), robotCamera(-1.0, 0.5, 15 * kDeg),
                                         robotCamera(1.0, 1.2, 25 * kDeg)};
  std::vector<LabelImage> images;
  for (const auto& p : truth) images.push_back(render(gt, k, p).image);

  auto proj = makeProjection(k);
  CameraPose wrong = truth[1];
  wrong.x += 0.6, wrong.y -= 0.3, wrong.yaw += 3 * kDeg;
  const auto id0 = proj.addKeyframe(images[0], truth[0]).value();
  const auto id1 = proj.addKeyframe(images[1], wrong).value();
  const auto id2 = proj.addKeyframe(images[2], truth[2]).value();
  const auto votes0 = *proj.keyframeVotes(id0), votes2 = *proj.keyframeVotes(id2);

  auto scratch = makeProjection(k);
  for (std::size_t i = 0; i < truth.size(); ++i) ASSERT_TRUE(scratch.addKeyframe(images[i], truth[i]));
  EXPECT_FALSE(proj.labels() == scratch.labels());  // the wrong pose shows

  ASSERT_TRUE(proj.updateKeyframePose(id1, truth[1]));
  EXPECT_EQ(proj.keyframePose(id1)->x, truth[1].x);
  EXPECT_EQ(*proj.keyframeVotes(id0), votes0);
  EXPECT_EQ(*proj.keyframeVotes(id2), votes2);
  std::vector<GroundProjection::Vote> fresh;
  ASSERT_TRUE(proj.castVotes(images[1], truth[1], fresh));
  EXPECT_EQ(*proj.keyframeVotes(id1), fresh);
  EXPECT_TRUE(proj.labels() == scratch.labels());
  for (int y = 0; y < kGrid.height; ++y)
    for (int x = 0; x < kGrid.width; ++x)
      for (int c = 0; c < 4; ++c) ASSERT_EQ(proj.votes(x, y, c), scratch.votes(x, y, c)) << x << ", " << y;

  // Removing a keyframe equals never having added it.
  ASSERT_TRUE(proj.removeKeyframe(id1));
  auto without = makeProjection(k);
  ASSERT_TRUE(without.addKeyframe(images[0], truth[0]));
  ASSERT_TRUE(without.addKeyframe(images[2], truth[2]));
  EXPECT_TRUE(proj.labels() == without.labels());
  EXPECT_EQ(proj.keyframeCount(), 2u);
  EXPECT_EQ(proj.keyframeVotes(id1), nullptr);
  EXPECT_EQ(proj.keyframePose(id1), nullptr);
  auto gone = proj.updateKeyframePose(id1, truth[1]);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().message, "ground projection: no keyframe 1 to move");
  EXPECT_FALSE(proj.removeKeyframe(id1));
}

TEST(GroundProjection, NoVotesBehindTheCameraOrBeyondTheRange) {
  const auto gt = groundTruth();
  const CameraIntrinsics k = vga();
  const double range = 12.0;
  auto proj = makeProjection(k, range);
  const CameraPose pose = robotCamera(0.0, 0.0, 30 * kDeg);
  const Rendered r = render(gt, k, pose);
  std::size_t farPixels = 0;
  for (double d : r.hitRange) farPixels += std::isfinite(d) && d > range + 1.0;
  EXPECT_GT(farPixels, 10000u);  // the image does see past the range
  const auto id = proj.addKeyframe(r.image, pose).value();
  const auto& votes = *proj.keyframeVotes(id);
  ASSERT_FALSE(votes.empty());
  double farthest = 0.0;
  for (const auto& v : votes) {
    const core::Point2 c =
        kGrid.cellCenter(static_cast<int>(v.cell % kGrid.width), static_cast<int>(v.cell / kGrid.width));
    const double dx = c.x - pose.x, dy = c.y - pose.y;
    ASSERT_LE(std::hypot(dx, dy), range);
    ASSERT_GT(dx * std::cos(pose.yaw) + dy * std::sin(pose.yaw), 0.0);  // in front
    farthest = std::max(farthest, std::hypot(dx, dy));
  }
  EXPECT_GT(farthest, range - 0.5);  // the range, not the footprint, cut it
  // The footprint: 64 points within the range, the top corners (above the horizon) at it.
  const auto fp = proj.viewFootprint(pose);
  ASSERT_EQ(fp.size(), 64u);
  for (const auto& p : fp) EXPECT_LE(std::hypot(p.x - pose.x, p.y - pose.y), range + 1e-9);
  EXPECT_NEAR(std::hypot(fp[0].x - pose.x, fp[0].y - pose.y), range, 1e-9);
  // The bottom side's middle sample (index 40) is just under 1.1 m ahead: tan(15 + 28.07 deg).
  EXPECT_NEAR(std::hypot(fp[40].x - pose.x, fp[40].y - pose.y), 1.0 / std::tan(15 * kDeg + std::atan(240.0 / 450.0)),
              1e-9);

  // Looking up at the sky, or from under the ground: no votes.
  std::vector<GroundProjection::Vote> none;
  const LabelImage road(k.width, k.height, kRoad);
  ASSERT_TRUE(proj.castVotes(road, {0, 0, 1.0, 0.0, -40 * kDeg, 0.0}, none));
  EXPECT_TRUE(none.empty());
  ASSERT_TRUE(proj.castVotes(road, {0, 0, -0.5, 0.0, 15 * kDeg, 0.0}, none));
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(proj.viewFootprint({0, 0, -0.5, 0.0, 15 * kDeg, 0.0}).empty());
  // Off the grid entirely: no votes.
  ASSERT_TRUE(proj.castVotes(road, robotCamera(100.0, 100.0, 0.0), none));
  EXPECT_TRUE(none.empty());
  // Looking straight down from 2 m: the whole image lands on the ground under the camera.
  ASSERT_TRUE(proj.castVotes(road, {0, 0, 2.0, 0.0, 90 * kDeg, 0.0}, none));
  EXPECT_EQ(totalPixels(none), static_cast<std::uint64_t>(k.width) * static_cast<std::uint64_t>(k.height));
}

TEST(GroundProjection, DistortedAndUndistortedCamerasGiveTheSameMap) {
  const auto gt = groundTruth();
  const CameraIntrinsics pinhole = vga(), distorted = distortedVga();
  auto a = makeProjection(pinhole), b = makeProjection(distorted), wrongModel = makeProjection(pinhole);
  for (int i = 0; i < 6; ++i) {
    const CameraPose p = robotCamera(-8.0 + 1.5 * i, -3.0 + 0.4 * i, (10.0 + 8.0 * i) * kDeg);
    ASSERT_TRUE(a.addKeyframe(render(gt, pinhole, p).image, p));
    const LabelImage bent = render(gt, distorted, p).image;
    ASSERT_TRUE(b.addKeyframe(bent, p));
    ASSERT_TRUE(wrongModel.addKeyframe(bent, p));  // distorted pixels read as a pinhole's
  }
  std::size_t both = 0, differ = 0, wrongBoth = 0, wrongDiffer = 0, onlyA = 0, onlyB = 0;
  for (std::size_t i = 0; i < kGrid.cellCount(); ++i) {
    const int la = a.labels()[i], lb = b.labels()[i], lw = wrongModel.labels()[i];
    if (la >= 0 && lb >= 0) ++both, differ += la != lb;
    onlyA += la >= 0 && lb < 0;
    onlyB += la < 0 && lb >= 0;
    if (la >= 0 && lw >= 0) ++wrongBoth, wrongDiffer += la != lw;
  }
  const Recovery rb = compare(gt, b.labels());
  std::cout << "distortion: " << both << " cells in both maps, " << differ << " differ ("
            << 100.0 * static_cast<double>(differ) / static_cast<double>(both) << " %); only pinhole " << onlyA
            << ", only distorted " << onlyB << "; distorted map " << 100.0 * rb.interiorRate()
            << " % right away from boundaries; ignoring the distortion: " << wrongDiffer << " of " << wrongBoth
            << " differ\n";
  EXPECT_GT(both, 4000u);
  EXPECT_LE(static_cast<double>(differ), 0.01 * static_cast<double>(both));
  EXPECT_GE(rb.interiorRate(), 0.98);
  EXPECT_GT(static_cast<double>(wrongDiffer), 0.1 * static_cast<double>(wrongBoth));  // the model matters
}

TEST(GroundProjection, WritesClassLayersAndALabelLayerToALayerStack) {
  const CameraIntrinsics k = vga();
  auto proj = makeProjection(k);
  LabelImage img(k.width, k.height, kGrass);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width / 2; ++u) img(u, v) = kRoad;  // left half road
  ASSERT_TRUE(proj.addKeyframe(img, robotCamera(0.0, 0.0, 0.0)));
  io::LayerStack stack(kGrid);
  ASSERT_TRUE(stack.add({"obstacle", "binary", "1"}, core::Grid<float>(kGrid, 0.0f)));
  ASSERT_TRUE(proj.addToLayerStack(stack));
  ASSERT_EQ(stack.size(), 6u);
  EXPECT_EQ(stack.layers()[1].name, "road");
  EXPECT_EQ(stack.layers()[1].type, "binary");
  EXPECT_EQ(stack.layers()[5].name, "terrain_label");
  EXPECT_EQ(stack.layers()[5].type, "label");
  EXPECT_EQ(stack.metadata.at("terrain_classes"), "road,grass,gravel,building");
  const auto left = kGrid.worldToCell({5.1, 1.1}).value(), right = kGrid.worldToCell({5.1, -1.1}).value();
  EXPECT_EQ((*stack.find("road"))(left.x, left.y), 1.0f);
  EXPECT_EQ((*stack.find("grass"))(left.x, left.y), 0.0f);
  EXPECT_EQ((*stack.find("grass"))(right.x, right.y), 1.0f);
  EXPECT_EQ((*stack.find("terrain_label"))(right.x, right.y), 1.0f);
  EXPECT_TRUE(std::isnan((*stack.find("terrain_label"))(0, 0)));
  EXPECT_EQ((*stack.find("road"))(0, 0), 0.0f);
  // A second time: the names are taken, and the stack is left as it was.
  auto again = proj.addToLayerStack(stack);
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().message, "ground projection: the layer stack already has a layer 'road'");
  EXPECT_EQ(stack.size(), 6u);
  io::LayerStack other(core::GridGeometry{10, 10, 0.25, {0.0, 0.0}});
  auto mismatch = proj.addToLayerStack(other);
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("is not the projection's"), std::string::npos) << mismatch.error().message;
}

TEST(GroundProjection, BadInputIsAnError) {
  const CameraIntrinsics k = vga();
  auto proj = makeProjection(k);
  auto small = proj.addKeyframe(LabelImage(320, 240, kRoad), robotCamera(0, 0, 0));
  ASSERT_FALSE(small);
  EXPECT_EQ(small.error().message,
            "ground projection: expected a 640 x 480 px label image (the camera's), got 320 x 240 px");
  EXPECT_EQ(proj.keyframeCount(), 0u);
  auto nan = proj.addKeyframe(LabelImage(k.width, k.height, kRoad), robotCamera(std::nan(""), 0, 0));
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("expected a finite camera pose, got x nan"), std::string::npos)
      << nan.error().message;
  const auto id = proj.addKeyframe(LabelImage(k.width, k.height, kRoad), robotCamera(0, 0, 0)).value();
  EXPECT_FALSE(proj.updateKeyframePose(id, robotCamera(0, 0, std::numeric_limits<double>::infinity())));
  EXPECT_EQ(proj.keyframePose(id)->yaw, 0.0);  // unchanged
  GroundProjection::Params p;
  p.maxRange_m = 0.0;
  auto range = GroundProjection::create(kGrid, k, classes(), p);
  ASSERT_FALSE(range);
  EXPECT_EQ(range.error().message, "ground projection: expected a finite max range > 0 m, got 0");
  CameraIntrinsics noFocal = k;
  noFocal.fx = 0.0;
  auto focal = GroundProjection::create(kGrid, noFocal, classes());
  ASSERT_FALSE(focal);
  EXPECT_EQ(focal.error().message,
            "ground projection: camera: expected finite focal lengths fx, fy > 0 px, got 0, 450");
  EXPECT_FALSE(GroundProjection::create(core::GridGeometry{0, 10, 0.25, {0.0, 0.0}}, k, classes()));
  // k1 = -1 folds over at a normalised radius of 1 / sqrt(3) = 0.577, inside the image's corners.
  CameraIntrinsics folding = k;
  folding.k1 = -1.0;
  auto fold = GroundProjection::create(kGrid, folding, classes());
  ASSERT_FALSE(fold);
  EXPECT_NE(fold.error().message.find("folds over inside the image"), std::string::npos) << fold.error().message;
}

}  // namespace
}  // namespace latnav::perception
