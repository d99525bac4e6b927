#include "latnav/core/Progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

namespace latnav::core {

namespace {

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Progress::Progress(std::ostream& out, std::string label, bool terminal, Clock clock)
    : out_(out), label_(std::move(label)), terminal_(terminal), clock_(clock ? std::move(clock) : Clock(steadySeconds)) {
  start_s_ = clock_();
}

Progress::~Progress() { finish(); }

bool Progress::stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

std::string Progress::formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[48];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%ld s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%ld min %ld s", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", s / 3600, (s % 3600) / 60);
  return buf;
}

std::string Progress::barText(std::size_t done, std::size_t total, double elapsed_s) {
  const std::size_t shown = total > 0 ? std::min(done, total) : 0;
  const int filled =
      total > 0 ? static_cast<int>(std::floor(static_cast<double>(shown) / static_cast<double>(total) * kBarWidth)) : 0;
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(kBarWidth - filled), '-') + "] " + countText(done, total, elapsed_s);
}

std::string Progress::countText(std::size_t done, std::size_t total, double elapsed_s) {
  done = total > 0 ? std::min(done, total) : done;
  const double share = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
  std::string text = std::to_string(done) + "/" + (total > 0 ? std::to_string(total) : std::string("?"));
  if (total == 0) return text;
  text += " " + std::to_string(static_cast<int>(std::floor(100.0 * share))) + " %";
  if (done == total) return text + ", done in " + formatDuration(elapsed_s);
  if (done > 0)
    text += ", about " + formatDuration(elapsed_s / static_cast<double>(done) * static_cast<double>(total - done)) +
            " left";
  return text;
}

void Progress::clearBar() {
  if (barShown_) out_ << "\r\033[K";
  barShown_ = false;
}

void Progress::draw(bool force) {
  if (finished_ || !terminal_) return;
  const double now = clock_();
  if (now - start_s_ < kShowAfter_s) return;
  if (!force && now - lastDraw_s_ < kRedrawInterval_s) return;
  lastDraw_s_ = now;
  out_ << "\r\033[K" << label_ << " " << barText(done_, total_, now - start_s_) << std::flush;
  barShown_ = true;
}

void Progress::message(const std::string& line) {
  if (terminal_ && !finished_) {
    clearBar();
    out_ << line << "\n";
    draw(true);
    out_ << std::flush;
    return;
  }
  out_ << line << "\n";
}

void Progress::count(std::size_t done, std::size_t total) {
  if (finished_) return;
  const bool moved = done != done_ || total != total_;
  done_ = done;
  total_ = total;
  if (terminal_) {
    draw(false);
    return;
  }
  if (moved) out_ << label_ << ": " << countText(done_, total_, clock_() - start_s_) << "\n";
}

void Progress::finish() {
  if (finished_) return;
  clearBar();
  out_ << std::flush;
  finished_ = true;
}

}  // namespace latnav::core
