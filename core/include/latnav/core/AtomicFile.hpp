#pragma once
//! Crash-safe file writes: write to a temporary file beside the target, fsync it, rename it over
//! the target, then fsync the folder. A reader sees the old file or the new one, never a torn one.
//!
//!   Status s = writeFileAtomic("weights.yaml", text);
//!   if (!s) logError(s.error().message);
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"

namespace latnav::core {

Status writeFileAtomic(const std::string& path, std::string_view contents);
//! Reads a whole file; the error names the path and the OS reason.
Expected<std::string> readFile(const std::string& path);

}  // namespace latnav::core
