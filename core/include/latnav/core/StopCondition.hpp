#pragma once
//! StopCondition: when a long operation (search, training) must stop: a deadline, a maximum
//! number of iterations, or a cancel flag set from another thread. Cheap to poll; the clock is
//! read only every `checkInterval` calls to shouldStop().
//!
//!   std::atomic<bool> cancel{false};
//!   StopCondition stop = StopCondition::afterSeconds(0.5).withMaxIterations(1'000'000).withCancel(&cancel);
//!   while (!stop.shouldStop(expansions)) { ... }
#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>

namespace latnav::core {

enum class StopReason { None, Deadline, MaxIterations, Cancelled };

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;

  StopCondition() = default;
  static StopCondition afterSeconds(double seconds) {
    StopCondition s;
    s.setDeadlineSeconds(seconds);
    return s;
  }
  static StopCondition never() { return StopCondition{}; }

  StopCondition& setDeadlineSeconds(double seconds) {
    if (seconds >= 0 && seconds < 1e9) {
      deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
      hasDeadline_ = true;
    }
    return *this;
  }
  StopCondition withMaxIterations(std::uint64_t n) {
    maxIterations_ = n;
    return *this;
  }
  StopCondition withCancel(const std::atomic<bool>* flag) {
    cancel_ = flag;
    return *this;
  }
  //! This condition, and also `seconds` from now (> 0; else no limit) and `maxIterations` (> 0;
  //! else no limit): whichever comes first. Planners add their configured budget this way.
  StopCondition within(double seconds, std::uint64_t maxIterations) const {
    StopCondition s = *this;
    if (seconds > 0 && seconds < 1e9) {
      const auto d = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
      if (!s.hasDeadline_ || d < s.deadline_) s.deadline_ = d;
      s.hasDeadline_ = true;
    }
    if (maxIterations > 0 && maxIterations < s.maxIterations_) s.maxIterations_ = maxIterations;
    return s;
  }
  StopCondition withCheckInterval(std::uint32_t n) {
    checkInterval_ = n == 0 ? 1 : n;
    return *this;
  }

  //! True once any condition holds; `iterations` is the caller's count so far.
  bool shouldStop(std::uint64_t iterations) {
    if (reason_ != StopReason::None) return true;
    if (iterations >= maxIterations_) {
      reason_ = StopReason::MaxIterations;
      return true;
    }
    // The first call checks at once, then every checkInterval_ calls.
    if (sinceCheck_ > 0) {
      --sinceCheck_;
      return false;
    }
    sinceCheck_ = checkInterval_ - 1;
    return checkNow();
  }
  //! Checks deadline and cancel flag immediately.
  bool checkNow() {
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      reason_ = StopReason::Cancelled;
      return true;
    }
    if (hasDeadline_ && Clock::now() >= deadline_) {
      reason_ = StopReason::Deadline;
      return true;
    }
    return false;
  }
  StopReason reason() const { return reason_; }
  bool hasDeadline() const { return hasDeadline_; }
  double secondsLeft() const {
    if (!hasDeadline_) return std::numeric_limits<double>::infinity();
    return std::chrono::duration<double>(deadline_ - Clock::now()).count();
  }

 private:
  Clock::time_point deadline_{};
  bool hasDeadline_ = false;
  std::uint64_t maxIterations_ = std::numeric_limits<std::uint64_t>::max();
  const std::atomic<bool>* cancel_ = nullptr;
  std::uint32_t checkInterval_ = 256;
  std::uint32_t sinceCheck_ = 0;
  StopReason reason_ = StopReason::None;
};

}  // namespace latnav::core
