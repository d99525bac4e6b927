#include "latnav/core/Log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace latnav::core {
namespace {
std::atomic<int> gLevel{static_cast<int>(LogLevel::Warn)};
std::mutex gMutex;
constexpr const char* kNames[] = {"error", "warn", "info", "debug"};
}  // namespace

void setLogLevel(LogLevel level) { gLevel.store(static_cast<int>(level)); }
LogLevel logLevel() { return static_cast<LogLevel>(gLevel.load()); }

bool parseLogLevel(std::string_view text, LogLevel& out) {
  for (int i = 0; i < 4; ++i) {
    if (text == kNames[i]) {
      out = static_cast<LogLevel>(i);
      return true;
    }
  }
  return false;
}

void log(LogLevel level, std::string_view message) {
  if (static_cast<int>(level) > gLevel.load(std::memory_order_relaxed)) return;
  std::lock_guard<std::mutex> lock(gMutex);
  std::fprintf(stderr, "[latnav %s] %.*s\n", kNames[static_cast<int>(level)], static_cast<int>(message.size()),
               message.data());
}

}  // namespace latnav::core
