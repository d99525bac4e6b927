#include "latnav/io/ImageHeader.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "latnav/core/GridLimits.hpp"

namespace latnav::io {

std::optional<ImageSize> imageHeaderSize(const std::vector<unsigned char>& b) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 24 && std::equal(kPng, kPng + 8, b.begin()) && std::equal(b.begin() + 12, b.begin() + 16, "IHDR")) {
    const auto be32 = [&](std::size_t i) {
      return static_cast<double>((std::uint32_t{b[i]} << 24) | (std::uint32_t{b[i + 1]} << 16) |
                                 (std::uint32_t{b[i + 2]} << 8) | std::uint32_t{b[i + 3]});
    };
    return ImageSize{be32(16), be32(20)};
  }
  if (b.size() < 3 || b[0] != 'P' || b[1] < '1' || b[1] > '6') return std::nullopt;
  std::size_t i = 2;
  double dims[2] = {0, 0};
  for (double& d : dims) {
    while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#')
        while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
      else
        ++i;
    }
    if (i >= b.size() || !std::isdigit(b[i])) return std::nullopt;
    while (i < b.size() && std::isdigit(b[i])) d = d * 10 + (b[i++] - '0');
    // "600 1e308": OpenCV read the height as 1 and went on; a size must end at whitespace.
    if (i < b.size() && !std::isspace(b[i]) && b[i] != '#') return ImageSize{-1, -1};
  }
  return ImageSize{dims[0], dims[1]};
}

core::Status checkImageFileSize(const std::string& path) {
  // A directory opens as a stream on Linux, and reading it throws from inside the stream buffer.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return core::makeError(path + ": expected an image file, got a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::Ok{};
  std::vector<unsigned char> head(4096);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  const auto size = imageHeaderSize(head);
  if (!size) return core::Ok{};
  if (size->width < 0)
    return core::makeError(path + ": malformed image header (expected the width and the height as whole numbers)");
  if (const std::string p = core::gridCellLimitProblem(size->width, size->height); !p.empty())
    return core::makeError(path + ": the image is " + p);
  return core::Ok{};
}

}  // namespace latnav::io
