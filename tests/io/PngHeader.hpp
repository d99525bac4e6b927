#pragma once
// Test support: the first bytes of a PNG claiming a size, written to a temporary file, for the
// image-size checks that run before decoding (io::checkImageFileSize and the readers using it).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace latnav::testing {

//! The first 33 bytes of a PNG (signature, IHDR) claiming width x height; no image data follows.
inline std::vector<unsigned char> pngHeader(std::uint32_t width, std::uint32_t height) {
  std::vector<unsigned char> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (std::uint32_t v : {width, height})
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(v >> s));
  for (unsigned char c : {8, 0, 0, 0, 0, 0, 0, 0, 0}) b.push_back(c);
  return b;
}

//! `bytes` in a file of the temporary folder named after the process and `name`; its path.
inline std::string writeTempFile(const std::string& name, const std::vector<unsigned char>& bytes) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("latnav_imagehdr_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

}  // namespace latnav::testing
