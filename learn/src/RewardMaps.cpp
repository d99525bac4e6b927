#include "latnav/learn/RewardMaps.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/perception/Annotations.hpp"

namespace latnav::learn {

namespace {

core::Status checkArgs(const core::GridGeometry& g, const std::string& path, int scale) {
  if (g.cellCount() == 0) return core::makeError(path + ": nothing to draw (an empty grid)");
  if (scale < 1 || scale > 64)
    return core::makeError(path + ": expected a scale of 1 to 64 pixels per cell, got " + std::to_string(scale));
  if (std::filesystem::path(path).extension().string().empty())
    return core::makeError(path + ": the picture needs an extension (.png)");
  return core::Ok{};
}

//! Pictures are at least this wide or tall, so their labels stay readable: small grids are
//! magnified by a whole number of pixels per cell (nearest neighbour).
constexpr int kMinSide_px = 600;

int magnified(const core::GridGeometry& g, int scale) {
  const int longest = std::max(g.width, g.height);
  const int needed = (kMinSide_px + longest - 1) / longest;
  return std::clamp(needed, scale, 64);
}

perception::PictureView viewOf(cv::Mat& image) {
  return {image.cols, image.rows, image.ptr<std::uint8_t>(0), image.step[0]};
}

//! The ramp of an OpenCV colour map, lowest value first.
std::vector<perception::Bgr> rampOf(int colourMap) {
  cv::Mat grey(1, 256, CV_8UC1), colours;
  for (int i = 0; i < 256; ++i) grey.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
  cv::applyColorMap(grey, colours, colourMap);
  std::vector<perception::Bgr> ramp;
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = colours.at<cv::Vec3b>(0, i);
    ramp.push_back({c[0], c[1], c[2]});
  }
  return ramp;
}

float largestFinite(const core::Grid<float>& values) {
  float top = 0.0f;
  for (float v : values.values())
    if (std::isfinite(v)) top = std::max(top, v);
  return top;
}

//! Scale bar bottom-left, colour bar top-right.
void annotate(cv::Mat& image, const core::GridGeometry& g, int scale, const perception::ColourBar& bar) {
  perception::drawScaleBar(viewOf(image), scale / g.resolution_m);
  perception::drawColourBar(viewOf(image), bar);
}

void paintCell(cv::Mat& image, const core::GridGeometry& g, int x, int y, int scale, cv::Vec3b colour) {
  const int row0 = (g.height - 1 - y) * scale;
  for (int dy = 0; dy < scale; ++dy) {
    auto* px = image.ptr<cv::Vec3b>(row0 + dy) + x * scale;
    for (int dx = 0; dx < scale; ++dx) px[dx] = colour;
  }
}

void drawPaths(cv::Mat& image, const core::GridGeometry& g, int scale, const std::vector<DrawnPath>& paths) {
  for (const auto& p : paths) {
    std::vector<cv::Point> pts;
    pts.reserve(p.cells.size());
    for (const auto& c : p.cells) pts.emplace_back(c.x * scale + scale / 2, (g.height - 1 - c.y) * scale + scale / 2);
    if (pts.size() >= 2)
      cv::polylines(image, pts, false, cv::Scalar(p.colour.b, p.colour.g, p.colour.r), std::max(1, scale / 2),
                    cv::LINE_AA);
  }
}

core::Status encode(const cv::Mat& image, const std::string& path) {
  std::vector<unsigned char> bytes;
  const std::string ext = std::filesystem::path(path).extension().string();
  try {
    if (!cv::imencode(ext, image, bytes)) return core::makeError(path + ": OpenCV cannot encode a " + ext + " picture");
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot encode the picture: " + e.what());
  }
  return core::writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Mat logImage(const core::Grid<float>& values, float decades, float& top) {
  const auto& g = values.geometry();
  top = 0.0f;
  for (float v : values.values())
    if (std::isfinite(v)) top = std::max(top, v);
  cv::Mat grey(g.height, g.width, CV_8UC1, cv::Scalar(0));
  if (!(top > 0.0f)) return grey;
  const float lo = std::log10(top) - decades;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const float v = values(x, y);
      const float t = (v > 0.0f && std::isfinite(v)) ? (std::log10(v) - lo) / decades : 0.0f;
      grey.at<unsigned char>(g.height - 1 - y, x) = static_cast<unsigned char>(std::clamp(t, 0.0f, 1.0f) * 255.0f);
    }
  return grey;
}

cv::Mat costImage(const core::Grid<float>& cellCost, int scale, const std::vector<DrawnPath>& paths) {
  const auto& g = cellCost.geometry();
  float top = 0.0f;
  const cv::Mat grey = logImage(cellCost, 3.0f, top);
  cv::Mat small, image;
  cv::applyColorMap(grey, small, cv::COLORMAP_VIRIDIS);
  cv::resize(small, image, cv::Size(g.width * scale, g.height * scale), 0, 0, cv::INTER_NEAREST);
  drawPaths(image, g, scale, paths);
  return image;
}

}  // namespace

core::Status writeVisitationPng(const perception::BinaryMaps& overlay, const core::Grid<float>& visits,
                                const std::string& path, int scale, const std::vector<DrawnPath>& paths) {
  const auto& g = visits.geometry();
  if (auto s = checkArgs(g, path, scale); !s) return s;
  scale = magnified(g, scale);
  for (const auto& [name, grid] : overlay)
    if (!(grid.geometry() == g))
      return core::makeError(path + ": overlay map '" + name + "' is not on the visitation's geometry");
  cv::Mat image(g.height * scale, g.width * scale, CV_8UC3, cv::Scalar(255, 255, 255));
  std::size_t other = 0;
  // Pale terrain, avoidance, then obstacles (drawn last, so on top).
  std::vector<std::string> order;
  for (const auto& [name, grid] : overlay)
    if (name != "obstacle" && name != "avoidance") order.push_back(name);
  for (const char* last : {"avoidance", "obstacle"})
    if (overlay.count(last)) order.emplace_back(last);
  for (const auto& name : order) {
    const auto c = perception::featureColour(name, other++);
    const bool pale = name != "obstacle";
    const cv::Vec3b colour = pale ? cv::Vec3b(static_cast<unsigned char>(155 + c.b * 100 / 255),
                                              static_cast<unsigned char>(155 + c.g * 100 / 255),
                                              static_cast<unsigned char>(155 + c.r * 100 / 255))
                                  : cv::Vec3b(c.b, c.g, c.r);
    const auto& grid = overlay.at(name);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x)
        if (grid(x, y) != 0) paintCell(image, g, x, y, scale, colour);
  }
  float top = 0.0f;
  const cv::Mat grey = logImage(visits, 4.0f, top);
  cv::Mat heat;
  cv::applyColorMap(grey, heat, cv::COLORMAP_INFERNO);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const unsigned char t = grey.at<unsigned char>(y, x);
      if (t == 0) continue;
      const float a = 0.35f + 0.65f * static_cast<float>(t) / 255.0f;
      const cv::Vec3b h = heat.at<cv::Vec3b>(y, x);
      for (int dy = 0; dy < scale; ++dy) {
        auto* px = image.ptr<cv::Vec3b>(y * scale + dy) + x * scale;
        for (int dx = 0; dx < scale; ++dx)
          for (int ch = 0; ch < 3; ++ch)
            px[dx][ch] = static_cast<unsigned char>(a * static_cast<float>(h[ch]) + (1.0f - a) * static_cast<float>(px[dx][ch]));
      }
    }
  drawPaths(image, g, scale, paths);
  annotate(image, g, scale,
           {rampOf(cv::COLORMAP_INFERNO), top > 0.0f ? perception::formatLabelValue(top * 1e-4) : "0",
            perception::formatLabelValue(top), "expected visits (log)"});
  return encode(image, path);
}

core::Status writeCostPng(const core::Grid<float>& cellCost, const std::string& path, int scale,
                          const std::vector<DrawnPath>& paths) {
  const auto& g = cellCost.geometry();
  if (auto s = checkArgs(g, path, scale); !s) return s;
  scale = magnified(g, scale);
  cv::Mat image = costImage(cellCost, scale, paths);
  annotate(image, g, scale, costColourBar(cellCost));
  return encode(image, path);
}

perception::ColourBar costColourBar(const core::Grid<float>& cellCost) {
  const float top = largestFinite(cellCost);
  return {rampOf(cv::COLORMAP_VIRIDIS), top > 0.0f ? perception::formatLabelValue(top * 1e-3) : "0",
          perception::formatLabelValue(top), "cost per cell (log)"};
}

core::Expected<Picture> renderCostPicture(const core::Grid<float>& cellCost, int scale,
                                          const std::vector<DrawnPath>& paths) {
  const auto& g = cellCost.geometry();
  if (g.cellCount() == 0) return core::makeError("renderCostPicture: nothing to draw (an empty grid)");
  if (scale < 1 || scale > 64)
    return core::makeError("renderCostPicture: expected a scale of 1 to 64 pixels per cell, got " + std::to_string(scale));
  const cv::Mat image = costImage(cellCost, scale, paths);
  Picture p;
  p.width = image.cols;
  p.height = image.rows;
  p.bgr.resize(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height) * 3);
  for (int y = 0; y < p.height; ++y)
    std::copy_n(image.ptr<unsigned char>(y), static_cast<std::size_t>(p.width) * 3,
                p.bgr.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(p.width) * 3);
  return p;
}

}  // namespace latnav::learn
