#pragma once
//! What every latnav fuzz harness shares: the input as text, a scratch folder for readers that
//! take a path, and the one property checked: a reader returns a value or a latnav error with a
//! message, and nothing escapes (an exception, a crash, a hang, undefined behaviour or a leak is
//! what libFuzzer and the sanitizers report).
//!
//!   extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
//!     latnav::fuzz::check(latnav::primitives::parseMprim(latnav::fuzz::text(data, size), "in.mprim"));
//!     return 0;
//!   }
//!
//! LATNAV_FUZZ_VERBOSE=1 prints the reader's error (or "ok"): for checking a seed by hand.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"

namespace latnav::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

//! A folder of this process's own, emptied on first use (readers that take a path).
inline const std::filesystem::path& scratchFolder() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("latnav_fuzz_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

//! Writes `contents` to `name` in the scratch folder and returns its path.
inline std::string writeScratch(const std::string& name, std::string_view contents) {
  const std::filesystem::path p = scratchFolder() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p.string();
}

inline bool verbose() {
  static const bool v = std::getenv("LATNAV_FUZZ_VERBOSE") != nullptr;
  return v;
}

//! A value, or an error whose message says something; anything else aborts (a finding).
template <typename T>
void check(const core::Expected<T>& result) {
  if (result) {
    if (verbose()) std::fprintf(stderr, "ok\n");
    return;
  }
  if (result.error().message.empty()) {
    std::fprintf(stderr, "fuzz: an error without a message\n");
    std::abort();
  }
  if (verbose()) std::fprintf(stderr, "error: %s\n", result.error().message.c_str());
}

}  // namespace latnav::fuzz
