#pragma once
// The optimiser both MaxEnt learners share (private to learn/): L-BFGS ascent on a total
// log-likelihood in coordinates z with theta = T z, a backtracking (Armijo) line search, the
// solver's tolerance loosened while far from the optimum, the time budget kept, and the best
// weights so far returned with a status (see trainMaxEnt in MaxEntIoc.hpp); and the pool of
// workers both evaluate their demonstrations on.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "latnav/core/StopCondition.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {

//! Workers that evaluate demonstrations; created once per training run.
class DemoPool {
 public:
  explicit DemoPool(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~DemoPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
      ++generation_;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }
  DemoPool(const DemoPool&) = delete;
  DemoPool& operator=(const DemoPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  //! Runs job(item, thread) for item in [0, count) on all threads; returns when all are done.
  template <typename Job>
  void run(std::size_t count, Job& job) {
    if (workers_.empty()) {
      for (std::size_t i = 0; i < count; ++i) job(i, 0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      count_ = count;
      next_.store(0);
      pending_ = workers_.size();
      task_ = [&job](std::size_t i, int t) { job(i, t); };
      ++generation_;
    }
    cv_.notify_all();
    work(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  void work(int thread) {
    for (std::size_t i = next_.fetch_add(1); i < count_; i = next_.fetch_add(1)) task_(i, thread);
  }
  void loop(int thread) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (quit_) return;
      }
      work(thread);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable cv_, done_;
  std::function<void(std::size_t, int)> task_;
  std::atomic<std::size_t> next_{0};
  std::size_t count_ = 0;
  std::size_t pending_ = 0;
  std::uint64_t generation_ = 0;
  bool quit_ = false;
};

//! Evaluates demonstrations 0 .. count - 1 on the pool, evaluate(i, thread, gradient or nullptr)
//! returning demonstration i's evaluation (logLikelihood, backwardSweeps, forwardSweeps, status;
//! its gradient ADDED to the buffer given), and sums them in order: each demonstration has its own
//! gradient buffer, so the result does not depend on the thread count. Both learners use it.
template <typename Evaluation, typename Evaluate>
Objective evaluateOnPool(DemoPool& pool, std::size_t count, std::size_t parameters, std::vector<double>* gradient,
                         std::vector<std::vector<double>>& gradients, std::vector<Evaluation>& results,
                         const Evaluate& evaluate) {
  gradients.resize(count);
  results.resize(count);
  auto job = [&](std::size_t i, int thread) {
    auto& g = gradients[i];
    g.assign(parameters, 0.0);
    results[i] = evaluate(i, thread, gradient != nullptr ? &g : nullptr);
  };
  pool.run(count, job);
  Objective obj;
  if (gradient != nullptr) gradient->assign(parameters, 0.0);
  for (std::size_t i = 0; i < count; ++i) {
    const auto& r = results[i];
    obj.logLikelihood += r.logLikelihood;
    obj.worstSweeps = std::max({obj.worstSweeps, r.backwardSweeps, r.forwardSweeps});
    if (r.status != SolveStatus::Converged) obj.converged = false;
    if (gradient != nullptr)
      for (std::size_t j = 0; j < parameters; ++j) (*gradient)[j] += gradients[i][j];
  }
  if (!std::isfinite(obj.logLikelihood)) obj.converged = false;
  return obj;
}

//! The total LL of the demonstrations at theta under the solver's options, and (when `gradient`
//! is given) its gradient, resized to theta.
using Evaluator = std::function<Objective(const std::vector<double>& theta, const SolverOptions& solver,
                                          std::vector<double>* gradient)>;

//! T = (M + (l2 / N) I)^(-1/2), M the second moment of the demonstrations' features (MaxEntTraining.cpp).
Eigen::MatrixXd whiteningTransform(const std::vector<Demonstration>& demos, double l2);

//! `transform` is T (symmetric; the identity for no whitening); `demoCount` scales the gradient
//! tolerance and the adaptive solver tolerance; `dropWarmStart` (may be empty) is called when a
//! line search fails: it returns true when it turned warm-started solves off, and the iteration
//! is then redone from a cold evaluation.
TrainResult runLbfgsTraining(const std::vector<double>& theta0, const Eigen::MatrixXd& transform, double demoCount,
                             const TrainOptions& options, core::StopCondition stop, const Evaluator& evaluate,
                             const std::function<bool()>& dropWarmStart);

}  // namespace latnav::learn
