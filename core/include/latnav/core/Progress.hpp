#pragma once
//! Progress of a long run for a person watching (issue 18): on a terminal a bar with the share
//! done and an estimate of the time left, kept on the last line below the run's own messages;
//! elsewhere (a log file, a pipe, CI) the messages as plain lines and, when the count moves, a
//! plain line with the count and the estimate ("experiment: 3/12 25 %, about 1 min 20 s left"). It writes only to the stream it is given (the
//! tool gives stderr), so `--json` output on stdout stays one document.
//!
//!   core::Progress progress(std::cerr, "experiment", core::Progress::stderrIsTerminal());
//!   progress.message("experiment: covert: site (P, Q)");   // printed as given
//!   progress.count(3, 12);                                  // 3 of 12 steps done
//!   progress.finish();                                      // the bar's line cleared
//!
//! Granularity: callers report coarse steps (a trial, a training iteration, a benchmark run), never
//! from a search's or a solver's inner loop; each call costs one clock read and, at most every
//! kRedrawInterval_s on a terminal, one write.
#include <chrono>
#include <cmath>
#include <cstddef>
#include <functional>
#include <future>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>

namespace latnav::core {

class Progress {
 public:
  //! A monotonic clock in seconds (tests pass their own).
  using Clock = std::function<double()>;
  //! On a terminal the bar appears only once a run has taken this long: short runs stay quiet.
  static constexpr double kShowAfter_s = 2.0;
  //! Least time between two redraws of the bar.
  static constexpr double kRedrawInterval_s = 0.1;
  //! Characters of the bar between its brackets.
  static constexpr int kBarWidth = 24;

  //! `label` names the run in the count lines ("experiment: 3 of 12 steps, about 1 min left").
  Progress(std::ostream& out, std::string label, bool terminal, Clock clock = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  //! Whether standard error is a terminal (isatty).
  static bool stderrIsTerminal();

  //! Whether it draws a bar (a terminal) or writes plain lines.
  bool terminal() const { return terminal_; }
  //! A line of the run's own, printed as given (on a terminal above the bar).
  void message(const std::string& line);
  //! `done` of `total` steps are done (done <= total; total 0: not known).
  void count(std::size_t done, std::size_t total);
  //! Clears the bar (terminal); later calls print nothing more of it.
  void finish();

  //! The bar's text for a state: "[#########---------------] 3/12 25 %, about 1 min 20 s left"
  //! (no estimate before the first step is done, "done" at the end).
  static std::string barText(std::size_t done, std::size_t total, double elapsed_s);
  //! The same without the bar ("3/12 25 %, about 1 min 20 s left"): the plain lines' text.
  static std::string countText(std::size_t done, std::size_t total, double elapsed_s);
  //! "45 s", "3 min 20 s", "1 h 05 min".
  static std::string formatDuration(double seconds);

 private:
  void draw(bool force);
  void clearBar();

  std::ostream& out_;
  std::string label_;
  bool terminal_;
  Clock clock_;
  double start_s_ = 0.0, lastDraw_s_ = -1e300;
  std::size_t done_ = 0, total_ = 0;
  bool barShown_ = false, finished_ = false;
};

//! Runs `work`, one long call that reports nothing itself (a single plan), and on a terminal
//! shows the seconds it has taken against `budget_s` (0: no budget, the seconds alone) as a
//! Progress bar until it returns: the call runs on a worker thread, the caller's thread only
//! waits and draws (every Progress::kRedrawInterval_s; nothing in the call's own loops). Not on a
//! terminal it simply calls `work`. Its result, or its exception, is passed on.
template <typename Work>
std::invoke_result_t<Work&> runTimed(Work work, std::ostream& out, const std::string& label, bool terminal,
                                     double budget_s, Progress::Clock clock = {}) {
  if (!terminal) return work();
  auto done = std::async(std::launch::async, std::move(work));
  Progress progress(out, label, true, clock);
  const auto t0 = std::chrono::steady_clock::now();
  const auto step = std::chrono::duration<double>(Progress::kRedrawInterval_s);
  const std::size_t total = budget_s > 0.0 && std::isfinite(budget_s) ? static_cast<std::size_t>(std::ceil(budget_s)) : 0;
  while (done.wait_for(step) != std::future_status::ready) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto seconds = static_cast<std::size_t>(s);
    progress.count(total > 0 ? std::min(seconds, total) : seconds, total);
  }
  progress.finish();
  return done.get();
}

}  // namespace latnav::core
