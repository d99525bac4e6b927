#pragma once
//! GroundProjection: terrain class maps from camera label images, by projecting the ground grid
//! into each keyframe's image (Wigness et al. §3.2; ../shared/DESIGN.md, "Terrain from images").
//! For a keyframe, the rays of the image border are intersected with a flat ground plane to bound
//! the cells in view (clipped to a maximum range and to the grid); each candidate cell's four
//! corners are projected into the image; every pixel whose centre lies in the resulting quad
//! votes its terrain class into that cell. Votes add up over keyframes, per cell and class, and
//! each cell takes the class with most votes, so the class maps are disjoint; closer views weigh
//! more because a near cell covers more pixels. Each keyframe keeps its own (sparse) votes and
//! label image, so a corrected keyframe pose (a pose-graph update) re-renders only that keyframe.
//!
//!   auto proj = GroundProjection::create(grid, camera, classes, {}).value();
//!   auto id = proj.addKeyframe(labelImage, CameraPose{x, y, 1.0, 0.0, 15 * kPi / 180, yaw}).value();
//!   proj.updateKeyframePose(id, corrected);  auto road = proj.classMask(classes.classIndex("road"));
//!
//! Frames (REP 103). World: the grid's x, y on the ground, z up [m]. Camera body: x forward, y
//! left, z up; its pose is x, y, z of the optical centre and roll, pitch, yaw with
//! R_world_body = Rz(yaw) Ry(pitch) Rx(roll): yaw counter-clockwise from world +x (like
//! Pose2::theta), pitch > 0 tilts the view DOWN, roll > 0 lowers the right side. Optical frame:
//! z forward (= body x), x right (= body -y), y down (= body -z). A point (X, Y, Z) in the optical
//! frame is seen at pixel u = fx * xd + cx, v = fy * yd + cy, with (xd, yd) OpenCV's
//! radial-tangential distortion of (X / Z, Y / Z); u grows to the right, v downwards, and pixel
//! centres are at integer (u, v), so a W x H image spans [-0.5, W - 0.5] x [-0.5, H - 0.5]
//! (OpenCV's convention: a centred principal point is cx = (W - 1) / 2).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/perception/LabelImage.hpp"

namespace latnav::io {
class LayerStack;
}

namespace latnav::perception {

//! Pinhole intrinsics with OpenCV's distortion model (k1, k2, p1, p2, k3; "plumb bob").
struct CameraIntrinsics {
  int width = 0;                        //!< [px]
  int height = 0;                       //!< [px]
  double fx = 0.0, fy = 0.0;            //!< focal lengths [px]
  double cx = 0.0, cy = 0.0;            //!< principal point [px]
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;  //!< radial distortion
  double p1 = 0.0, p2 = 0.0;            //!< tangential distortion

  bool hasDistortion() const { return k1 != 0.0 || k2 != 0.0 || k3 != 0.0 || p1 != 0.0 || p2 != 0.0; }
  //! Errors: size < 1 px, focal lengths not finite and > 0, anything not finite.
  core::Status validate() const;
};

//! The camera body's pose in the world (frames in the file comment).
struct CameraPose {
  double x = 0.0, y = 0.0, z = 0.0;           //!< optical centre [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  //!< [rad]
};

struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;  //!< [m]
};

struct PixelPoint {
  double u = 0.0, v = 0.0;  //!< [px], pixel centres at integers
};

//! A calibrated camera at a pose: world points to pixels and pixels to rays. The projection and
//! ray casting GroundProjection uses, public for tests and tools.
class PosedCamera {
 public:
  PosedCamera(const CameraIntrinsics& intrinsics, const CameraPose& pose);

  //! Optical-frame coordinates of a world point [m].
  Point3 toOptical(const Point3& world) const;
  //! Pixel of a world point; nullopt behind the camera (optical z <= kMinDepth_m) or where the
  //! distortion polynomial folds over (normalised radius beyond maxNormalisedRadius()).
  std::optional<PixelPoint> project(const Point3& world) const;
  //! Unit direction in the world of the ray through a pixel (the distortion inverted by Newton's
  //! method); nullopt where the inversion does not converge inside maxNormalisedRadius().
  std::optional<Point3> ray(const PixelPoint& pixel) const;
  //! Where the ray through a pixel meets the plane z = groundHeight_m; nullopt at or above the
  //! horizon, or when the camera is not above the plane.
  std::optional<core::Point2> groundPoint(const PixelPoint& pixel, double groundHeight_m) const;

  //! Largest normalised image radius sqrt((X/Z)^2 + (Y/Z)^2) at which the radial distortion is
  //! still monotonic (where it folds over, far-off points would land back inside the image);
  //! infinity without distortion.
  double maxNormalisedRadius() const { return maxRadius_; }
  //! R_world_optical, row-major: its columns are the optical axes in the world.
  const double* rotation() const { return r_; }
  const CameraIntrinsics& intrinsics() const { return k_; }
  const CameraPose& pose() const { return pose_; }

  //! Points closer than this in front of the optical centre are "behind" [m].
  static constexpr double kMinDepth_m = 1e-6;

 private:
  CameraIntrinsics k_;
  CameraPose pose_;
  double r_[9];  //!< R_world_optical, row-major
  double maxRadius_;
};

//! Says when to take a keyframe: the first pose, then whenever the ground distance travelled
//! (sum of the x-y steps between offered poses) since the last keyframe reaches a threshold.
//!
//!   KeyframePolicy policy;  // 0.5 m, as the paper's LiDAR keyframes
//!   for (const auto& p : odometry) if (policy.offer(p)) projection.addKeyframe(segment(p), p);
class KeyframePolicy {
 public:
  static constexpr double kDefaultTravel_m = 0.5;
  explicit KeyframePolicy(double minTravel_m = kDefaultTravel_m) : minTravel_m_(minTravel_m) {}

  //! Offer every pose, in time order; true when this one should be a keyframe.
  bool offer(const CameraPose& pose);
  //! Travel since the last keyframe [m].
  double travelSinceKeyframe_m() const { return travel_m_; }
  double minTravel_m() const { return minTravel_m_; }
  void reset() {
    last_.reset();
    travel_m_ = 0.0;
  }

 private:
  double minTravel_m_;
  std::optional<CameraPose> last_;  //!< last offered pose
  double travel_m_ = 0.0;
};

//! GroundProjection's tunables (outside the class so it can be a default argument).
struct GroundProjectionParams {
  //! Cells whose centre lies farther than this from the camera (on the ground) get no votes [m].
  double maxRange_m = 15.0;
  //! The ground is the plane z = groundHeight_m [m].
  double groundHeight_m = 0.0;
};

class GroundProjection {
 public:
  using Params = GroundProjectionParams;
  using KeyframeId = std::uint32_t;
  //! Pixels of one class that landed in one cell.
  struct Vote {
    std::uint32_t cell = 0;    //!< GridGeometry::index(x, y)
    std::uint32_t pixels = 0;  //!< > 0
    std::uint8_t classIndex = 0;
    bool operator==(const Vote&) const = default;
  };

  //! Errors: a grid without cells or with a bad resolution, invalid intrinsics, a max range not
  //! finite and > 0, a distortion that folds over inside the image.
  static core::Expected<GroundProjection> create(core::GridGeometry grid, CameraIntrinsics camera,
                                                 TerrainClassTable classes, Params params = {});

  //! Projects a label image (segmenter ids, mapped through the class table) taken from `pose` and
  //! adds its votes. The keyframe keeps its image (1 byte per pixel) for re-projection. Errors:
  //! an image whose size is not the camera's, a pose that is not finite.
  core::Expected<KeyframeId> addKeyframe(const LabelImage& labels, const CameraPose& pose);
  //! Re-projects one keyframe from a corrected pose: its old votes are taken out, the new ones
  //! put in; every other keyframe's votes stay as they are. Errors: no such keyframe, a pose that
  //! is not finite.
  core::Status updateKeyframePose(KeyframeId id, const CameraPose& pose);
  core::Status removeKeyframe(KeyframeId id);
  std::size_t keyframeCount() const { return keyframes_.size(); }
  //! nullptr when there is no such keyframe.
  const CameraPose* keyframePose(KeyframeId id) const;
  //! A keyframe's votes, sorted by cell, then class; nullptr when there is no such keyframe.
  const std::vector<Vote>* keyframeVotes(KeyframeId id) const;

  //! The votes an image would cast from `pose`, without keeping them: `out` is cleared and
  //! refilled, sorted by cell, then class (reuse it across calls). Each pixel votes at most once.
  core::Status castVotes(const LabelImage& labels, const CameraPose& pose, std::vector<Vote>& out) const;

  //! Pixels of class `classIndex` accumulated in cell (x, y) over all keyframes.
  std::uint32_t votes(int x, int y, int classIndex) const;
  //! Per cell the class with most votes (ties: the lower class index), -1 where no pixel voted.
  const core::Grid<std::int16_t>& labels() const { return labels_; }
  //! 1 where the cell's label is `classIndex`, else 0 (unknown cells are 0).
  core::Grid<std::uint8_t> classMask(int classIndex) const;
  //! classMask for every class, in class-index order.
  std::vector<core::Grid<std::uint8_t>> classMasks() const;
  //! Adds one "binary" layer per class (named after the class; 0 / 1, unknown cells 0) and one
  //! "label" layer `labelLayer` (the class index, NaN unknown) to a stack on the same geometry,
  //! and metadata terrain_classes = the class names in index order, comma-separated.
  core::Status addToLayerStack(io::LayerStack& stack, const std::string& labelLayer = "terrain_label") const;

  //! Ground points of the rays through the image border (16 per side, clockwise from the top-left
  //! corner), each clipped to the max range: where a ray passes the horizon or lands farther,
  //! the point at max range in its direction. Empty when the camera is not above the ground.
  std::vector<core::Point2> viewFootprint(const CameraPose& pose) const;

  const core::GridGeometry& geometry() const { return grid_; }
  const CameraIntrinsics& camera() const { return camera_; }
  const TerrainClassTable& classes() const { return classes_; }
  const Params& params() const { return params_; }

 private:
  struct Keyframe {
    CameraPose pose;
    std::vector<std::uint8_t> classes;  //!< the label image mapped to class indices
    std::vector<Vote> votes;
  };

  GroundProjection(core::GridGeometry grid, CameraIntrinsics camera, TerrainClassTable classes, Params params);
  template <typename ClassAt>
  void castVotesImpl(const CameraPose& pose, ClassAt classAt, std::vector<Vote>& out) const;
  void apply(const std::vector<Vote>& votes, bool add);

  core::GridGeometry grid_;
  CameraIntrinsics camera_;
  TerrainClassTable classes_;
  Params params_;
  std::vector<std::uint32_t> counts_;  //!< cellCount x classCount, cell-major (4 bytes each)
  core::Grid<std::int16_t> labels_;
  std::map<KeyframeId, Keyframe> keyframes_;
  KeyframeId nextId_ = 0;
};

}  // namespace latnav::perception
