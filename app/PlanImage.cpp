#include "PlanImage.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "latnav/perception/Annotations.hpp"

namespace latnav::app {

core::Status writePlanImage(const std::string& path, const core::CostGrid& costs,
                            const std::vector<const lattice::Plan*>& plans, const PlanImageOptions& options) {
  const auto& g = costs.geometry();
  if (g.width <= 0 || g.height <= 0) return core::makeError(path + ": cannot draw an empty map");
  // Scale: at most maxSide_px, at least 1 px per cell when small maps are magnified.
  const double longest = std::max(g.width, g.height);
  double scale = std::min(4.0, options.maxSide_px / longest);
  if (longest * scale < 400) scale = 400.0 / longest;
  const int w = std::max(1, static_cast<int>(std::lround(g.width * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(g.height * scale)));

  float maxFinite = 0.0f;
  for (float c : costs.values())
    if (std::isfinite(c)) maxFinite = std::max(maxFinite, c);
  cv::Mat cells(g.height, g.width, CV_8UC3);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const float c = costs(x, y);
      unsigned char v = 0;
      if (std::isfinite(c)) v = static_cast<unsigned char>(255 - (maxFinite > 0 ? 175.0f * c / maxFinite : 0.0f));
      cells.at<cv::Vec3b>(g.height - 1 - y, x) = cv::Vec3b(v, v, v);
    }
  cv::Mat img;
  cv::resize(cells, img, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  auto toPx = [&](double wx, double wy) {
    const double cx = (wx - g.origin.x) / g.resolution_m * scale;
    const double cy = (wy - g.origin.y) / g.resolution_m * scale;
    return cv::Point(static_cast<int>(std::lround(cx)), static_cast<int>(std::lround(h - cy)));
  };
  for (const auto& e : options.expanded) {
    const cv::Point p = toPx(e.x, e.y);
    if (p.x >= 0 && p.y >= 0 && p.x < w && p.y < h) {
      cv::Vec3b& px = img.at<cv::Vec3b>(p.y, p.x);
      px = cv::Vec3b(static_cast<unsigned char>(std::min(255, px[0] + 0)), static_cast<unsigned char>(px[1] * 0.85),
                     static_cast<unsigned char>(px[2] * 0.6));
    }
  }
  const cv::Scalar colours[] = {{40, 40, 220}, {200, 90, 20}, {30, 160, 30}, {160, 30, 160}};
  bool anyPlan = false;
  const int thick = std::max(1, static_cast<int>(std::lround(std::min(w, h) / 400.0)));
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const lattice::Plan* plan = plans[k];
    if (!plan || plan->empty()) continue;
    anyPlan = true;
    if (!options.footprint.empty()) {
      for (std::size_t i = 0; i < plan->poses.size(); i += static_cast<std::size_t>(std::max(1, options.footprintEvery))) {
        const core::Polygon fp = options.footprint.transformed(plan->poses[i]);
        std::vector<cv::Point> pts;
        for (const auto& v : fp.vertices()) pts.push_back(toPx(v.x, v.y));
        cv::polylines(img, pts, true, cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
      }
    }
    std::vector<cv::Point> line;
    for (const auto& p : plan->densePoses) line.push_back(toPx(p.x, p.y));
    if (line.size() >= 2) cv::polylines(img, line, false, colours[k % 4], thick + 1, cv::LINE_AA);
    cv::circle(img, toPx(plan->poses.front().x, plan->poses.front().y), 3 * thick + 3, cv::Scalar(0, 170, 0), -1);
    cv::circle(img, toPx(plan->poses.back().x, plan->poses.back().y), 3 * thick + 3, cv::Scalar(200, 60, 0), -1);
  }
  // Title, legend, scale bar, and the grey ramp's meaning.
  const perception::PictureView view{img.cols, img.rows, img.ptr<std::uint8_t>(0), img.step[0]};
  const perception::Annotation title = perception::drawTitle(view, options.title);
  std::vector<perception::LegendEntry> legend;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    if (!plans[k] || plans[k]->empty()) continue;
    const cv::Scalar& c = colours[k % 4];
    const std::string label = k < options.planLabels.size() ? options.planLabels[k]
                              : plans.size() > 1           ? "plan " + std::to_string(k + 1)
                                                           : "plan";
    legend.push_back({label, static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]), static_cast<std::uint8_t>(c[2])});
  }
  if (anyPlan) {
    if (!options.footprint.empty()) legend.push_back({"footprint", 0, 140, 255});
    legend.push_back({"start", 0, 170, 0, perception::Swatch::Patch});
    legend.push_back({"goal", 200, 60, 0, perception::Swatch::Patch});
  }
  if (!options.expanded.empty()) legend.push_back({"expanded states", 255, 217, 153, perception::Swatch::Patch});
  perception::drawLegend(view, legend, {perception::Corner::TopLeft, 0, title.box.empty() ? 0 : title.box.height + 2});
  perception::drawScaleBar(view, scale / g.resolution_m);
  std::vector<perception::Bgr> ramp;
  for (int i = 0; i <= 175; ++i) {
    const auto v = static_cast<std::uint8_t>(255 - i);
    ramp.push_back({v, v, v});
  }
  perception::drawColourBar(view, {ramp, "0", perception::formatLabelValue(maxFinite), "cost per cell (black: lethal)"});
  try {
    if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) return core::makeError(path + ": cannot create the folder '" + dir.string() + "': " + ec.message());
    }
    if (!cv::imwrite(path, img)) return core::makeError(path + ": cannot write PNG");
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot write PNG: " + e.what());
  }
  return core::Ok{};
}

}  // namespace latnav::app
