#pragma once
//! What every latnav subcommand shares: the exit codes (docs/cli.md, "Exit codes") and the one way
//! an error reaches the user, "latnav: error: <message>" on stderr with exit code 2.
#include <iostream>
#include <string>

namespace latnav::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitApproximate = 1;
inline constexpr int kExitInvalid = 2;
inline constexpr int kExitTimeout = 3;
inline constexpr int kExitStartInCollision = 4;
inline constexpr int kExitGoalInCollision = 5;
inline constexpr int kExitNoPath = 6;
inline constexpr int kExitInfeasible = 7;

//! Prints the error and returns kExitInvalid: `return fail("--x: expected ..., got ...");`
inline int fail(const std::string& message) {
  std::cerr << "latnav: error: " << message << "\n";
  return kExitInvalid;
}

}  // namespace latnav::app
