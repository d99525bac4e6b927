#include "latnav/costlayers/FeatureSources.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace latnav::costlayers {

core::Expected<core::Grid<std::uint8_t>> obstacleFromScans(const ScanLogData& log, const core::GridGeometry& geometry,
                                                           const ObstacleFromScansParams& params) {
  LogOddsLayer layer("obstacle", params.layer);
  if (auto s = layer.configure(geometry); !s) return core::makeError(log.source + ": " + s.error().message);
  for (const LaserScan& scan : log.scans) layer.integrateScan(scan);
  return layer.occupancy();
}

namespace {

core::Expected<GroundProjection> projectionFor(const core::GridGeometry& geometry, const CameraConfig& camera,
                                               const TerrainClassTable& classes) {
  GroundProjection::Params params;
  if (camera.maxRange_m) params.maxRange_m = *camera.maxRange_m;
  auto projection = GroundProjection::create(geometry, camera.intrinsics, classes, params);
  if (!projection) return core::makeError((camera.file.empty() ? "" : camera.file + ": ") + projection.error().message);
  return projection;
}

std::string sizeMismatch(const CameraConfig& camera, const LabelImage& image) {
  return "expected the camera's " + std::to_string(camera.intrinsics.width) + " x " +
         std::to_string(camera.intrinsics.height) + " px" + (camera.file.empty() ? "" : " (" + camera.file + ")") +
         ", got " + std::to_string(image.width) + " x " + std::to_string(image.height) + " px";
}

void collectMaps(const GroundProjection& projection, const TerrainClassTable& classes, TerrainMaps& out) {
  for (const std::int16_t label : projection.labels().values()) out.labelledCells += label >= 0;
  std::vector<core::Grid<std::uint8_t>> masks = projection.classMasks();
  for (std::size_t i = 0; i < masks.size(); ++i) out.maps.emplace(classes.classNames()[i], std::move(masks[i]));
}

}  // namespace

core::Expected<TerrainMaps> terrainFromKeyframes(const core::GridGeometry& geometry, const CameraConfig& camera,
                                                 const KeyframeList& keyframes, const TerrainClassTable& classes,
                                                 const ColourTable* colours) {
  auto projection = projectionFor(geometry, camera, classes);
  if (!projection) return projection.error();
  TerrainMaps out;
  for (const KeyframeEntry& k : keyframes.keyframes) {
    auto read = colours ? readColourLabelImage(k.image, *colours) : readClassIdImage(k.image);
    if (!read) return core::makeError(k.where + ".image: " + read.error().message);
    if (read->image.width != camera.intrinsics.width || read->image.height != camera.intrinsics.height)
      return core::makeError(k.where + ".image: " + k.image + ": " + sizeMismatch(camera, read->image));
    out.unknownPixels += read->unknownPixels;
    if (auto id = projection->addKeyframe(read->image, k.pose); !id)
      return core::makeError(k.where + ": " + id.error().message);
  }
  collectMaps(*projection, classes, out);
  return out;
}

core::Expected<TerrainMaps> terrainFromLabelImages(const core::GridGeometry& geometry, const CameraConfig& camera,
                                                   const std::vector<LabelKeyframe>& keyframes,
                                                   const TerrainClassTable& classes) {
  auto projection = projectionFor(geometry, camera, classes);
  if (!projection) return projection.error();
  TerrainMaps out;
  for (const LabelKeyframe& k : keyframes) {
    if (k.image.width != camera.intrinsics.width || k.image.height != camera.intrinsics.height)
      return core::makeError(k.where + ": " + sizeMismatch(camera, k.image));
    if (auto id = projection->addKeyframe(k.image, k.pose); !id)
      return core::makeError(k.where + ": " + id.error().message);
  }
  collectMaps(*projection, classes, out);
  return out;
}

core::Expected<core::Grid<std::uint8_t>> readMaskImage(const std::string& path, const core::GridGeometry& geometry) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return core::makeError(path + ": no such mask image");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot read the mask image (" + e.what() + ")");
  }
  if (m.empty()) return core::makeError(path + ": cannot read the mask image (not an image OpenCV decodes)");
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    return core::makeError(path + ": expected an 8- or 16-bit mask image, got depth " + std::to_string(m.depth()));
  if (m.cols != geometry.width || m.rows != geometry.height)
    return core::makeError(path + ": expected a mask of " + std::to_string(geometry.width) + " x " +
                           std::to_string(geometry.height) + " px (one per cell of the grid), got " +
                           std::to_string(m.cols) + " x " + std::to_string(m.rows) + " px");
  core::Grid<std::uint8_t> out(geometry, 0);
  const int channels = m.channels();
  for (int row = 0; row < m.rows; ++row) {
    const int y = geometry.height - 1 - row;  // row 0 is the top of the map
    for (int x = 0; x < m.cols; ++x) {
      bool set = false;
      for (int c = 0; c < channels; ++c)
        set = set || (m.depth() == CV_8U ? m.ptr<std::uint8_t>(row)[x * channels + c] != 0
                                         : m.ptr<std::uint16_t>(row)[x * channels + c] != 0);
      out(x, y) = set ? 1 : 0;
    }
  }
  return out;
}

}  // namespace latnav::costlayers
