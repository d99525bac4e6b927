#pragma once
// Runs the built latnav tool for the CLI tests: LATNAV_BIN (set by ctest) or the build's binary.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace latnav::testing {

struct CliRun {
  int code;
  std::string out;  // stdout + stderr
};

inline CliRun runLatnav(const std::string& args) {
  const char* bin = std::getenv("LATNAV_BIN");
  const std::string cmd = std::string(bin ? bin : LATNAV_BIN_DEFAULT) + " " + args + " 2>&1";
  CliRun r{-1, {}};
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace latnav::testing
