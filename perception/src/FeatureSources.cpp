#include "latnav/perception/FeatureSources.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "latnav/io/ImageHeader.hpp"

namespace latnav::perception {

core::Expected<core::Grid<std::uint8_t>> obstacleFromScans(const io::ScanLogData& log, const core::GridGeometry& geometry,
                                                           const ObstacleFromScansParams& params) {
  costlayers::LogOddsLayer layer("obstacle", params.layer);
  if (auto s = layer.configure(geometry); !s) return core::makeError(log.source + ": " + s.error().message);
  for (const io::LaserScan& scan : log.scans) layer.integrateScan(scan);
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

//! Counts the image's ids that the class table does not list.
void countUnlisted(const LabelImage& image, const TerrainClassTable& classes, const std::string& where,
                   TerrainMaps& out) {
  std::map<std::uint16_t, std::size_t> here;
  std::uint16_t last = LabelImage::kUnlabelled;
  bool lastListed = true;
  for (const std::uint16_t id : image.ids) {
    if (id != last) {
      last = id;
      lastListed = classes.listed(id);
    }
    if (!lastListed) ++here[id];
  }
  for (const auto& [id, pixels] : here) {
    UnlistedLabel& u = out.unlisted[id];
    if (u.images == 0) u.first = where;
    u.pixels += pixels;
    ++u.images;
  }
}

//! Counts, over a sample of the image's pixels, those with a class that see the ground and those
//! of them beyond the projection's range (TerrainMaps::beyondRangeShare).
void sampleRange(const GroundProjection& projection, const LabelImage& image, const CameraPose& pose, TerrainMaps& out) {
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  int step = 1;
  while (pixels / (static_cast<std::size_t>(step) * static_cast<std::size_t>(step)) > kRangeSamplesPerImage) ++step;
  const PosedCamera camera(projection.camera(), pose);
  const double range = projection.params().maxRange_m, ground = projection.params().groundHeight_m;
  const TerrainClassTable& classes = projection.classes();
  for (int v = step / 2; v < image.height; v += step)
    for (int u = step / 2; u < image.width; u += step) {
      if (classes.classOf(image(u, v)) == TerrainClassTable::kNoClass) continue;
      const auto p = camera.groundPoint({static_cast<double>(u), static_cast<double>(v)}, ground);
      if (!p) continue;
      ++out.groundPixelsSampled;
      if (std::hypot(p->x - pose.x, p->y - pose.y) > range) ++out.beyondRangePixelsSampled;
    }
}

//! Adds one keyframe and counts it as off the grid when none of its pixels landed on a cell.
core::Status addOne(GroundProjection& projection, const LabelImage& image, const CameraPose& pose,
                    const std::string& where, TerrainMaps& out) {
  auto id = projection.addKeyframe(image, pose);
  if (!id) return core::makeError(where + ": " + id.error().message);
  ++out.keyframes;
  sampleRange(projection, image, pose, out);
  const auto* votes = projection.keyframeVotes(*id);
  if (!votes || !votes->empty()) return core::Ok{};
  // No votes: either no pixel lands on the grid, or those that do vote for no class (ignored).
  // Cast once more with every pixel of a class to tell (only for such keyframes).
  const TerrainClassTable& classes = projection.classes();
  for (std::uint32_t label = 0; label < LabelImage::kUnlabelled; ++label) {
    if (classes.classOf(static_cast<std::uint16_t>(label)) == TerrainClassTable::kNoClass) continue;
    std::vector<GroundProjection::Vote> all;
    if (auto s = projection.castVotes(LabelImage(image.width, image.height, static_cast<std::uint16_t>(label)), pose,
                                      all);
        !s)
      return core::makeError(where + ": " + s.error().message);
    if (!all.empty()) return core::Ok{};
    break;
  }
  if (out.keyframesOffGrid++ == 0) out.firstOffGrid = where;
  return core::Ok{};
}

void collectMaps(const GroundProjection& projection, const TerrainClassTable& classes, TerrainMaps& out) {
  out.labels = projection.labels();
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
    countUnlisted(read->image, classes, k.where, out);
    if (auto s = addOne(*projection, read->image, k.pose, k.where, out); !s) return s.error();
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
    countUnlisted(k.image, classes, k.where, out);
    if (auto s = addOne(*projection, k.image, k.pose, k.where, out); !s) return s.error();
  }
  collectMaps(*projection, classes, out);
  return out;
}

std::string describeUnlistedLabels(const std::map<std::uint16_t, UnlistedLabel>& unlisted, std::size_t limit) {
  std::string text;
  std::size_t n = 0;
  for (const auto& [id, u] : unlisted) {
    if (n++ == limit) {
      text += " and " + std::to_string(unlisted.size() - limit) + " more";
      break;
    }
    text += (text.empty() ? "" : ", ") + std::to_string(id) + " (" + std::to_string(u.pixels) + " px in " +
            std::to_string(u.images) + (u.images == 1 ? " image" : " images") + ", first " + u.first + ")";
  }
  return text;
}

core::Status checkUnlistedLabels(const TerrainMaps& terrain, const TerrainClassTable& classes, std::string& warning) {
  warning.clear();
  if (terrain.unlisted.empty()) return core::Ok{};
  const std::string table = classes.source().empty() ? std::string("the terrain class table") : classes.source();
  std::size_t pixels = 0;
  for (const auto& [id, u] : terrain.unlisted) pixels += u.pixels;
  const std::string ids = std::to_string(terrain.unlisted.size()) +
                          (terrain.unlisted.size() == 1 ? " label id" : " label ids") + " in the images (" +
                          std::to_string(pixels) + " px) in no class and not in 'ignore': " +
                          describeUnlistedLabels(terrain.unlisted);
  if (classes.unlistedIgnored()) {
    warning = table + ": " + ids + "; their pixels vote for no class ('unlisted: ignore')";
    return core::Ok{};
  }
  return core::makeError(table + ": expected every label id of the images in a class or in 'ignore', got " + ids +
                         " (add them to a class or to 'ignore', or set 'unlisted: ignore' to drop them with a "
                         "warning)");
}

core::Expected<core::Grid<std::uint8_t>> readMaskImage(const std::string& path, const core::GridGeometry& geometry) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return core::makeError(path + ": no such mask image");
  if (auto s = io::checkImageFileSize(path); !s) return s.error();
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

}  // namespace latnav::perception
