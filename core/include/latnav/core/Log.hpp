#pragma once
//! Minimal levelled logging to stderr. The level is process-wide and set once by the CLI.
//!
//!   setLogLevel(LogLevel::Debug);
//!   logWarn("demonstration " + name + ": 3 cells on lethal cost");
#include <string>
#include <string_view>

namespace latnav::core {

enum class LogLevel { Error = 0, Warn = 1, Info = 2, Debug = 3 };

void setLogLevel(LogLevel level);
LogLevel logLevel();
//! Parses "error", "warn", "info" or "debug".
bool parseLogLevel(std::string_view text, LogLevel& out);
void log(LogLevel level, std::string_view message);
inline void logError(std::string_view m) { log(LogLevel::Error, m); }
inline void logWarn(std::string_view m) { log(LogLevel::Warn, m); }
inline void logInfo(std::string_view m) { log(LogLevel::Info, m); }
inline void logDebug(std::string_view m) { log(LogLevel::Debug, m); }

}  // namespace latnav::core
