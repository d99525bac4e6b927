#include "latnav/baselines/MovingAi.hpp"

#include <limits>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/GridLimits.hpp"

namespace latnav::baselines {

namespace {
core::Error fail(const std::filesystem::path& file, int line, const std::string& what) {
  std::ostringstream s;
  s << file.string() << ":" << line << ": " << what;
  return core::makeError(s.str());
}
}  // namespace

core::Expected<core::CostGrid> readMovingAiMap(const std::filesystem::path& file) {
  const auto text = core::readFile(file.string());  // a folder is refused there, not thrown from getline
  if (!text) return core::makeError(file.string() + ": cannot open movingai map (" + text.error().message + ")");
  std::istringstream in(*text);
  int width = -1, height = -1, lineNo = 0;
  std::string line;
  bool sawType = false;
  while (std::getline(in, line)) {
    ++lineNo;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key.empty()) continue;
    if (key == "type") {
      std::string type;
      ls >> type;
      if (type != "octile") return fail(file, lineNo, "expected 'type octile', got 'type " + type + "'");
      sawType = true;
    } else if (key == "height") {
      if (!(ls >> height) || height <= 0) return fail(file, lineNo, "expected a positive height, got '" + line + "'");
    } else if (key == "width") {
      if (!(ls >> width) || width <= 0) return fail(file, lineNo, "expected a positive width, got '" + line + "'");
    } else if (key == "map") {
      break;
    } else {
      return fail(file, lineNo, "unexpected header line '" + line + "' (expected type, height, width or map)");
    }
  }
  if (!sawType || width < 0 || height < 0)
    return fail(file, lineNo, "header needs 'type octile', 'height' and 'width' before 'map'");
  if (const std::string p = core::gridCellLimitProblem(width, height); !p.empty())
    return fail(file, lineNo, "the map is " + p);
  core::CostGrid grid(core::GridGeometry{width, height, 1.0, {0.0, 0.0}}, 0.0f);
  for (int r = 0; r < height; ++r) {
    if (!std::getline(in, line))
      return fail(file, lineNo, "expected " + std::to_string(height) + " map rows, got " + std::to_string(r));
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<int>(line.size()) != width)
      return fail(file, lineNo, "expected a row of " + std::to_string(width) + " characters, got " +
                                    std::to_string(line.size()));
    const int y = height - 1 - r;
    for (int x = 0; x < width; ++x) {
      const char c = line[static_cast<std::size_t>(x)];
      const bool passable = c == '.' || c == 'G' || c == 'S';
      grid(x, y) = passable ? 0.0f : std::numeric_limits<float>::infinity();
    }
  }
  return grid;
}

core::Expected<std::vector<MovingAiScenario>> readMovingAiScenarios(const std::filesystem::path& file,
                                                                    const core::GridGeometry& geometry) {
  const auto text = core::readFile(file.string());
  if (!text) return core::makeError(file.string() + ": cannot open movingai scenario file (" + text.error().message + ")");
  std::istringstream in(*text);
  std::string line;
  int lineNo = 0;
  std::vector<MovingAiScenario> out;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (lineNo == 1) {
      if (line.rfind("version", 0) != 0) return fail(file, lineNo, "expected 'version 1', got '" + line + "'");
      continue;
    }
    std::istringstream ls(line);
    MovingAiScenario s;
    int w = 0, h = 0, sx = 0, sy = 0, gx = 0, gy = 0;
    if (!(ls >> s.bucket >> s.mapName >> w >> h >> sx >> sy >> gx >> gy >> s.optimalLength))
      return fail(file, lineNo, "expected 'bucket map W H sx sy gx gy optimal_length', got '" + line + "'");
    if (w != geometry.width || h != geometry.height)
      return fail(file, lineNo, "scenario map size " + std::to_string(w) + " x " + std::to_string(h) +
                                    " differs from the map's " + std::to_string(geometry.width) + " x " +
                                    std::to_string(geometry.height));
    s.start = {sx, h - 1 - sy};
    s.goal = {gx, h - 1 - gy};
    if (!geometry.contains(s.start) || !geometry.contains(s.goal))
      return fail(file, lineNo, "start or goal lies off the map");
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace latnav::baselines
