#pragma once
// Runs the latnav tool (LATNAV_BIN from ctest, else the build's) and captures its output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace latnav::testing {

struct CliRun {
  int code = -1;
  std::string out;  // stdout + stderr
};

inline CliRun runLatnav(const std::string& args) {
  const char* bin = std::getenv("LATNAV_BIN");
#ifdef LATNAV_BIN_DEFAULT
  const std::string exe = bin ? bin : LATNAV_BIN_DEFAULT;
#else
  const std::string exe = bin ? bin : "latnav";
#endif
  const std::string cmd = exe + " " + args + " 2>&1";
  CliRun r;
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
