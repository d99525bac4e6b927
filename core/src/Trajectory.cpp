#include "latnav/core/Trajectory.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "CsvCells.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::core {

namespace {
using detail::splitCsv;
}  // namespace

Expected<Trajectory> parseTrajectoryCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    header = splitCsv(line);
    break;
  }
  if (header.empty()) return makeError(source + ": empty trajectory file (expected a header such as 't,x,y,theta')");
  int ix = -1, iy = -1, it = -1, ith = -1;
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    if (header[i] == "x") ix = i;
    if (header[i] == "y") iy = i;
    if (header[i] == "t") it = i;
    if (header[i] == "theta") ith = i;
  }
  if (ix < 0 || iy < 0)
    return makeError(source + ":" + std::to_string(lineNo) + ": header must name columns 'x' and 'y', got '" + line + "'");
  Trajectory traj;
  traj.hasTheta = ith >= 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const auto cells = splitCsv(line);
    if (cells.size() < header.size())
      return makeError(source + ":" + std::to_string(lineNo) + ": expected " + std::to_string(header.size()) +
                       " columns, got " + std::to_string(cells.size()));
    auto num = [&](int col, double& out) { return parseNumber(cells[col], out) && std::isfinite(out); };
    Pose2 p;
    double t = 0;
    for (int col : {ix, iy, it, ith}) {
      if (col < 0) continue;
      double v = 0;
      if (!num(col, v))
        return makeError(source + ":" + std::to_string(lineNo) + ": column '" + header[col] +
                         "': expected a finite number, got '" + cells[col] + "'");
      if (col == ix) p.x = v;
      if (col == iy) p.y = v;
      if (col == it) t = v;
      if (col == ith) p.theta = v;
    }
    traj.poses.push_back(p);
    if (it >= 0) traj.times.push_back(t);
  }
  if (traj.poses.empty()) return makeError(source + ": trajectory has a header but no poses");
  if (!traj.hasTheta && traj.poses.size() > 1) {
    for (std::size_t i = 0; i < traj.poses.size(); ++i) {
      const std::size_t a = i + 1 < traj.poses.size() ? i : i - 1;
      traj.poses[i].theta = std::atan2(traj.poses[a + 1].y - traj.poses[a].y, traj.poses[a + 1].x - traj.poses[a].x);
    }
  }
  return traj;
}

Expected<Trajectory> readTrajectoryCsv(const std::string& path) {
  auto text = readFile(path);
  if (!text) return text.error();
  return parseTrajectoryCsv(*text, path);
}

}  // namespace latnav::core
