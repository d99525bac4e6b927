#include "latnav/learn/OnlineTrainer.hpp"

namespace latnav::learn {

OnlineTrainer::OnlineTrainer(std::vector<double> initialWeights, OnlineOptions options, Deploy deploy)
    : options_(std::move(options)), deploy_(std::move(deploy)), deployed_(initialWeights), warm_(std::move(initialWeights)) {
  thread_ = std::thread([this] { loop(); });
}

OnlineTrainer::~OnlineTrainer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
    cancel_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void OnlineTrainer::addDemonstration(Demonstration demo) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    demos_.push_back(std::move(demo));
    pending_ = true;
    if (running_) cancel_ = true;  // restart with the new demonstration, warm from this run's best
  }
  wake_.notify_all();
}

void OnlineTrainer::waitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return !pending_ && !running_; });
}

bool OnlineTrainer::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}
std::vector<double> OnlineTrainer::deployedWeights() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return deployed_;
}
std::size_t OnlineTrainer::demonstrationCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return demos_.size();
}
int OnlineTrainer::runsCompleted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(completed_.size());
}
int OnlineTrainer::runsCancelled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cancelledRuns_;
}
std::vector<TrainResult> OnlineTrainer::completedRuns() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return completed_;
}

void OnlineTrainer::loop() {
  for (;;) {
    std::vector<Demonstration> demos;
    std::vector<double> start;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return quit_ || pending_; });
      if (quit_) return;
      pending_ = false;
      running_ = true;
      cancel_ = false;
      demos = demos_;  // a snapshot: the run trains on what was there when it started
      start = warm_;
    }
    auto stop = core::StopCondition::afterSeconds(options_.budgetSeconds).withCancel(&cancel_);
    auto result = trainMaxEnt(demos, start, options_.train, stop);
    std::vector<double> deployNow;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      if (!result) {
        // Nothing to deploy (e.g. demonstrations on different feature sets); keep the old weights.
      } else if (result->status == TrainStatus::Cancelled) {
        ++cancelledRuns_;
        warm_ = result->theta;  // the next run (already pending) starts from this run's best
      } else {
        deployed_ = result->theta;
        warm_ = result->theta;
        completed_.push_back(*result);
        deployNow = deployed_;
      }
    }
    if (!deployNow.empty() && deploy_) deploy_(deployNow, *result);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!pending_ && !running_) idle_.notify_all();
    }
  }
}

}  // namespace latnav::learn
