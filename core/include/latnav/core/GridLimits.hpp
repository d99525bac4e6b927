#pragma once
//! The one limit on grids whose size follows from input: a corrupted width or height in a map
//! YAML's image, a layer stack, an SBPL .cfg, a MovingAI map or runaway scan poses must not make
//! latnav allocate gigabytes (OpenCV allocates a whole image before it decodes a pixel). Every
//! reader and writer of grids checks against kMaxGridCells before allocating:
//!
//!   if (auto p = core::gridCellLimitProblem(header.width, header.height); !p.empty())
//!     return core::makeError(file + ": image " + name + " is " + p);
//!   // -> "map.yaml: image map.pgm is 32000 x 32000 cells, more than the limit of 200000000"
#include <cmath>
#include <cstddef>
#include <string>

#include "latnav/core/Format.hpp"

namespace latnav::core {

//! The most cells a grid read from or written to a file may have: 200 M cells, 763 MiB as float.
inline constexpr std::size_t kMaxGridCells = 200'000'000;

//! Empty when a width x height grid is within kMaxGridCells; otherwise
//! "W x H cells, more than the limit of 200000000". Doubles, so that sizes beyond any integer type
//! (a fuzzed "3e94") are checked before they are converted; NaN is never within the limit.
inline std::string gridCellLimitProblem(double width, double height) {
  if (width >= 0 && height >= 0 && width * height <= static_cast<double>(kMaxGridCells)) return {};
  const auto text = [](double v) {
    return std::fabs(v) < 1e15 && v == std::floor(v) ? std::to_string(static_cast<long long>(v)) : formatG(v);
  };
  return text(width) + " x " + text(height) + " cells, more than the limit of " + std::to_string(kMaxGridCells);
}

}  // namespace latnav::core
