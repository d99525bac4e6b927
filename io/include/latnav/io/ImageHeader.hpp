#pragma once
//! An image file's width and height from its header, before any decoder allocates it: OpenCV
//! allocates the whole image first, so a header claiming a huge image must be refused by size
//! (core::kMaxGridCells) before cv::imread / cv::imdecode is called.
//!
//!   if (auto s = io::checkImageFileSize(path); !s) return s.error();   // then cv::imread(path)
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::io {

struct ImageSize {
  double width = 0, height = 0;
};

//! A PGM/PPM/PBM's (Netpbm: magic, width, height, whitespace and # comments) or a PNG's (IHDR,
//! the first chunk, at a fixed offset) width and height. std::nullopt for other formats or a
//! header too short to say: the decoder then decides, and the decoded size is checked after. A
//! Netpbm size that does not end at whitespace ("1e308") gives width and height -1 (malformed).
std::optional<ImageSize> imageHeaderSize(const std::vector<unsigned char>& bytes);

//! Reads the first bytes of `path` and refuses, naming the file, a header whose size is past the
//! grid cell limit or malformed. Ok when the header does not say (or the file cannot be read:
//! the caller's decoder reports that).
core::Status checkImageFileSize(const std::string& path);

}  // namespace latnav::io
